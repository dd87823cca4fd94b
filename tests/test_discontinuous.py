"""A switching controller in a continuous loop is refused up front; sampled, it runs."""

import control as ct
import numpy as np
import pytest

import auv_control as ac
from auv_control import (
    Block,
    closed_loop,
    compose,
    ismc_controller,
    monte_carlo,
    simulate,
    simulate_batch,
    simulate_sampled,
    smc_controller,
    sta_controller,
    steering_plant,
)

STA_REASON = r"sgn S of the super-twisting \(z' = -k2 sgn S\)"
RELAY_REASON = r"eps = 0, the ideal relay sgn S"
WHY = r"an adaptive solver's step collapses at every sign change"
SIMULATE_REMEDY = (r"simulate_sampled\(plant, controller, T, period=0\.001, "
                   r"discretization='implicit'\)")
BATCH_REMEDY = r"simulate_batch\(\.\.\., period=0\.001\)"


@pytest.fixture
def no_integration(monkeypatch):
    """Every integrator of simulate, simulate_batch and monte_carlo fails the test if called."""
    def integrated(*args, **kwargs):
        raise AssertionError("integrated a loop that should have been refused")

    monkeypatch.setattr(ac.simulation.response, "fused_response", integrated)
    monkeypatch.setattr(ct, "input_output_response", integrated)
    monkeypatch.setattr(ac.simulation.batch, "solve_chunks", integrated)
    monkeypatch.setattr(ac.studies.montecarlo, "simulate_batch", integrated)


def bang_bang():
    """A user's relay on the heading error, which says it switches while its gain is > 0."""
    return Block(
        "bang", inputs=["psi_d", "psi"], outputs=["tau"],
        output=lambda t, x, u, p: [-p["k_bang"] * np.sign(u[1] - u[0])],
        params={"k_bang": 50.0},
        discontinuous=lambda p: ("sgn e1 of the bang-bang law"
                                 if np.any(np.asarray(p["k_bang"]) > 0) else None),
    )


@pytest.mark.parametrize("fused", [True, False])
def test_simulate_refuses_the_super_twisting_before_integrating(no_integration, fused):
    # The 20 s run that an adaptive RK45 does not finish in minutes: refused, on both
    # paths (the fused block and python-control's interconnection of subsystems).
    loop = closed_loop(steering_plant(), sta_controller())
    with pytest.raises(ValueError, match=(
            rf"simulate refuses system 'auv_loop': its block 'sta' switches discontinuously "
            rf"\({STA_REASON}\), and in a continuous simulation {WHY}.*{SIMULATE_REMEDY}")):
        simulate(loop, 20.0, x0=[0, 0, 1.0], fused=fused)


@pytest.mark.parametrize("controller", [smc_controller, ismc_controller])
def test_simulate_refuses_the_ideal_relay(no_integration, controller):
    loop = closed_loop(steering_plant(), controller(eps=0.0))
    with pytest.raises(ValueError, match=rf"block '{loop.syslist[1].name}' .*"
                                         rf"\({RELAY_REASON}\).*{SIMULATE_REMEDY}"):
        simulate(loop, 20.0, x0=[0, 0, 1.0])
    # The run's params decide, not the block's defaults: eps = 0 given for this run.
    with pytest.raises(ValueError, match=RELAY_REASON):
        simulate(closed_loop(steering_plant(), controller()), 20.0, params={"eps": 0.0})


def test_a_boundary_layer_given_for_the_run_is_simulated():
    # smc_controller(eps=0) with eps = 0.5 for this run is the default SMC: it runs, and
    # gives what the default SMC gives.
    plant = steering_plant()
    relay = simulate(closed_loop(plant, smc_controller(eps=0.0)), 1.0, x0=[0, 0, 1.0],
                     params={"eps": 0.5})
    layer = simulate(closed_loop(plant, smc_controller()), 1.0, x0=[0, 0, 1.0])
    np.testing.assert_allclose(relay.states, layer.states, rtol=0, atol=1e-12)


def test_simulate_batch_refuses_a_batch_with_one_relay_run(no_integration):
    with pytest.raises(ValueError, match=(
            rf"simulate_batch refuses the loop: its block 'smc' switches discontinuously "
            rf"\({RELAY_REASON}\).*{WHY}.*{BATCH_REMEDY}.*simulate_sampled_batch\(plant, "
            r"controller, T, period=0\.001, discretization='implicit'\)")):
        simulate_batch(20.0, {"eps": np.array([0.5, 0.0])}, x0=[0, 0, 1.0])
    with pytest.raises(ValueError, match=rf"block 'sta' .*\({STA_REASON}\).*{BATCH_REMEDY}"):
        simulate_batch(20.0, controller=sta_controller(), x0=[0, 0, 1.0])


def test_sampled_batches_run_the_switching_laws_as_simulate_sampled_does():
    # simulate_batch(period=) and simulate_sampled run the same hybrid loop (the
    # controller's explicit map, the plant by solve_ivp between the samples): the same
    # numbers up to rounding, held here to 1e-12.
    plant, times, x0 = steering_plant(), np.linspace(0.0, 1.0, 101), [0.0, 0.0, 1.0]
    sta = sta_controller()
    batch = simulate_batch(times, controller=sta, x0=x0, period=0.01)
    single = simulate_sampled(plant, sta, times, period=0.01, x0=x0)
    np.testing.assert_allclose(batch.states[0], single.states, rtol=0, atol=1e-12)
    for name in ("psi", "r", "v", "tau", "s", "e1"):
        np.testing.assert_allclose(batch.outputs[name][0], single.outputs[name], rtol=0,
                                   atol=1e-12, err_msg=name)
    # The relay in one run of two: each run is simulate_sampled with its own eps. The two
    # runs share the solver's steps between the samples (at the per-run tolerance, rtol
    # 1e-7 / sqrt(2)), so they agree to the solver's tolerance, not bitwise: 1e-8 here.
    eps = np.array([0.5, 0.0])
    relays = simulate_batch(times, {"eps": eps}, x0=x0, period=0.01)
    for i, value in enumerate(eps):
        run = simulate_sampled(plant, smc_controller(), times, period=0.01, x0=x0,
                               params={"eps": value})
        np.testing.assert_allclose(relays.psi[i], run.outputs["psi"], rtol=0, atol=1e-8)
        np.testing.assert_allclose(relays.tau[i], run.outputs["tau"], rtol=1e-6, atol=1e-6)


def test_monte_carlo_refuses_a_continuous_study(no_integration):
    remedy = r"monte_carlo\(\.\.\., period=0\.001\)"
    with pytest.raises(ValueError, match=rf"monte_carlo refuses the study's loop: its block "
                                         rf"'sta' .*\({STA_REASON}\).*{WHY}.*{remedy}"):
        monte_carlo(4, seed=1, controller=sta_controller())
    with pytest.raises(ValueError, match=rf"block 'smc' .*\({RELAY_REASON}\).*{remedy}"):
        monte_carlo(4, seed=1, scenario={"gains": {"eps": 0.0}})


def test_monte_carlo_runs_the_super_twisting_sampled():
    mc = monte_carlo(2, seed=1, controller=sta_controller(), period=0.01, duration=2.0,
                     tail=1.0, grid=11)
    assert mc.settings["period"] == 0.01
    assert not mc.diverged.any()


def test_a_users_block_that_says_it_switches_is_refused(no_integration):
    bang = bang_bang()
    match = r"block 'bang' switches discontinuously \(sgn e1 of the bang-bang law\)"
    with pytest.raises(ValueError, match=match):
        simulate(closed_loop(steering_plant(), bang), 5.0, x0=[0, 0, 1.0])
    composed = r"block 'loop' switches discontinuously \(in its part 'bang': sgn e1 of the"
    with pytest.raises(ValueError, match=composed):  # a loop of compose(), as one system
        simulate(compose([ac.block_of(steering_plant()), bang], inplist=["psi_d", "d"]).nlsys(),
                 5.0)
    with pytest.raises(ValueError, match=match):
        simulate_batch(5.0, {"k_bang": np.array([10.0, 50.0])}, controller=bang)
    with pytest.raises(ValueError, match=match):
        monte_carlo(4, seed=1, controller=bang)


def test_a_users_block_that_does_not_switch_under_the_runs_params_runs():
    # Its discontinuous() gives None for k_bang = 0 (no switching term): simulated.
    resp = simulate(closed_loop(steering_plant(), bang_bang()), 0.5, x0=[0, 0, 1.0],
                    params={"k_bang": 0.0})
    assert np.all(resp.outputs["tau"] == 0.0)


def relay_actuator():
    return Block("relay", inputs=["tau_c"], outputs=["tau"],
                 output=lambda t, x, u, p: [30.0 * np.sign(u[0])],
                 discontinuous=lambda p: "sgn tau_c of the relay actuator")


def test_a_switching_actuator_is_refused_continuous(no_integration):
    with pytest.raises(ValueError, match=r"block 'relay' .*\(sgn tau_c of the relay "
                                         r"actuator\)"):
        simulate_batch(5.0, actuator=relay_actuator())


def test_a_switching_actuator_runs_sampled_as_in_simulate_sampled():
    # Driven by the held command it switches only at the samples: nothing grinds, and
    # simulate_batch(period=) runs it as simulate_sampled does.
    times = np.linspace(0.0, 1.0, 11)
    batch = simulate_batch(times, actuator=relay_actuator(), period=0.01, x0=[0, 0, 1.0])
    one = ac.simulate_sampled(steering_plant(), ac.smc_controller(), times, period=0.01,
                              actuator=relay_actuator(), x0=[0, 0, 1.0], engine="numpy")
    np.testing.assert_allclose(batch.outputs["psi"][0], one.outputs["psi"], rtol=0,
                               atol=1e-9)
