"""The implicit discretisation of the sliding-mode laws, against its closed forms.

On the controller's nominal model discretised by forward Euler (the map the
implicit law is derived on), the boundary-layer laws give, inside the layer,

    S_{k+1} = S_k eps / (eps + T beta)        (implicit)
    S_{k+1} = S_k (1 - T beta / eps)          (explicit)

and the implicit relay (eps = 0) is dead-beat; the implicit super-twisting
reaches S = 0 exactly and, under a constant disturbance delta = d / M, holds
S = T delta. On the continuous plants, the implicit laws stay calm where the
explicit ones chatter.
"""

import numpy as np
import pytest

import auv_control as ac
from auv_control.controllers.super_twisting import implicit_twisting
from auv_control.vehicles.dynamics import yaw_inertia

PAPER = ac.SteeringParameters.paper()
M = yaw_inertia(PAPER.as_dict())
REMUS = ac.RemusParameters.prestero()


def euler_loop(plant, controller, period, x0, steps, d=0.0, xc0=None):
    """The sampled controller on the forward-Euler map of its plant: S at each sample.

    The plant's first input is the command, its second the disturbance.
    """
    x = np.array(x0, dtype=float)
    xc = np.zeros(controller.nstates) if xc0 is None else np.array(xc0, dtype=float)
    s, zs = [], []
    for k in range(steps):
        t = k * period
        u = [0.0] + list(x)  # psi_d = 0, then v, r, psi
        command, s_k, _ = controller.output(t, xc, u)
        s.append(float(s_k))
        zs.append(xc.copy())
        if controller.nstates:
            xc = np.asarray(controller.dynamics(t, xc, u), dtype=float)
        x = x + period * np.asarray(plant.dynamics(t, x, [command, d]), dtype=float)
    return np.array(s), np.array(zs)


@pytest.mark.parametrize("period", [0.02, 0.1, 0.3])
@pytest.mark.parametrize("factory", [ac.smc_controller, ac.ismc_controller])
def test_implicit_law_contracts_s_by_eps_over_eps_plus_t_beta(factory, period):
    beta, eps = 20.0, 0.5
    ctrl = ac.sampled_controller(factory(beta=beta, eps=eps), period,
                                 discretization="implicit")
    # psi(0) = 0.05 rad: S(0) = 0.05, inside the widened layer eps + T beta
    s, _ = euler_loop(ac.steering_plant(), ctrl, period, [0.0, 0.0, 0.05], 6)
    np.testing.assert_allclose(s[1:] / s[:-1], eps / (eps + period * beta), rtol=1e-9)


def test_explicit_law_has_the_one_minus_t_beta_over_eps_map():
    period, beta, eps = 0.04, 20.0, 0.5  # 1 - T beta / eps = -0.6: alternates, decays
    ctrl = ac.sampled_controller(ac.smc_controller(beta=beta, eps=eps), period)
    s, _ = euler_loop(ac.steering_plant(), ctrl, period, [0.0, 0.0, 0.01], 8)
    np.testing.assert_allclose(s[1:] / s[:-1], 1.0 - period * beta / eps, rtol=1e-9)


def test_finned_implicit_law_has_the_same_map_on_remus():
    period = 0.5
    g = ac.design_sliding_gains(REMUS, 1.5, np.radians(15), box=0.1)
    ctrl = ac.sampled_controller(
        ac.smc_controller(REMUS, a1=0.3, beta=g.beta, eps=g.eps, u0=1.5), period,
        discretization="implicit")
    plant = ac.remus_steering_plant(REMUS, 1.5)
    s, _ = euler_loop(plant, ctrl, period, [0.0, 0.0, 0.01], 8)
    np.testing.assert_allclose(s[1:] / s[:-1], g.eps / (g.eps + period * g.beta), rtol=1e-9)


def test_implicit_relay_is_dead_beat():
    period, beta = 0.1, 20.0  # T beta = 2 rad/s of S per sample
    ctrl = ac.sampled_controller(ac.smc_controller(beta=beta, eps=0.0), period,
                                 discretization="implicit")
    # S(0) = 5: down by T beta = 2 per sample while outside, then exactly 0
    s, _ = euler_loop(ac.steering_plant(), ctrl, period, [0.0, 0.0, 5.0], 8)
    np.testing.assert_allclose(s[:3], [5.0, 3.0, 1.0], rtol=1e-12)
    assert np.max(np.abs(s[3:])) < 1e-12


def test_explicit_relay_chatters_by_t_beta():
    period, beta = 0.1, 20.0
    ctrl = ac.sampled_controller(ac.smc_controller(beta=beta, eps=0.0), period)
    s, _ = euler_loop(ac.steering_plant(), ctrl, period, [0.0, 0.0, 5.0], 12)
    # 5, 3, 1, then -1, 1, -1, ...: a period-2 cycle of amplitude T beta / 2
    np.testing.assert_allclose(s[3:], [(-1.0) ** (k + 1) for k in range(9)], rtol=1e-9)


def test_implicit_twisting_solves_its_generalised_equation():
    period, k1, k2 = 0.05, 2.0, 1.5
    for s_k, z_k in [(0.3, -0.2), (-1.0, 0.5), (1e-4, 0.0), (0.0, 1e-3)]:
        z_next, nu = implicit_twisting(s_k, z_k, k1, k2, period)
        s_next = s_k + period * nu
        sigma = np.sign(s_next) if s_next else (z_k - z_next) / (period * k2)
        assert abs(sigma) <= 1.0 + 1e-12
        # S_{k+1} = S_k + T(-k1 |S_{k+1}|^(1/2) sigma + z_{k+1}), z_{k+1} = z_k - T k2 sigma
        assert s_next == pytest.approx(
            s_k + period * (-k1 * np.sqrt(abs(s_next)) * sigma + z_next), abs=1e-14)
        assert z_next == pytest.approx(z_k - period * k2 * sigma, abs=1e-14)


def test_implicit_super_twisting_reaches_zero_and_holds_t_delta():
    period = 0.05
    ctrl = ac.sampled_controller(ac.sta_controller(), period, discretization="implicit")
    s, _ = euler_loop(ac.steering_plant(), ctrl, period, [0.0, 0.0, 0.2], 200)
    assert np.max(np.abs(s[-100:])) < 1e-12  # exactly on the surface, finite time
    # A constant disturbance: inside the region S_{k+1} = T d / M, z -> -d / M
    d = 1.5
    s, z = euler_loop(ac.steering_plant(), ctrl, period, [0.0, 0.0, 0.2], 400, d=d)
    np.testing.assert_allclose(s[-50:], period * d / M, rtol=1e-9)
    np.testing.assert_allclose(z[-50:, 0], -d / M, rtol=1e-9)


def tail(resp, seconds, signal):
    return resp.outputs[signal][resp.time >= resp.time[-1] - seconds]


@pytest.mark.parametrize("period", [0.1, 0.2, 0.3])
@pytest.mark.parametrize("factory", [ac.smc_controller, ac.ismc_controller])
def test_paper_preset_implicit_is_calm_where_explicit_chatters(factory, period):
    # 30 s: the ISMC's slow mode, (s + 0.5)^2 inside the layer, has then settled
    plant, times = ac.steering_plant(), np.linspace(0.0, 30.0, 301)
    runs = {
        disc: ac.simulate_sampled(plant, factory(), times, period=period, x0=[0, 0, 1.0],
                                  discretization=disc, engine="numpy")
        for disc in ("explicit", "implicit")
    }
    assert np.ptp(tail(runs["explicit"], 4.0, "tau")) > 100.0  # chatters (~245 N·m)
    assert np.ptp(tail(runs["implicit"], 4.0, "tau")) < 1.0  # the calm
    assert np.max(np.abs(tail(runs["implicit"], 4.0, "psi"))) < 1e-3  # and converged


def test_remus_implicit_is_calm_up_to_the_plant_s_own_limit():
    g = ac.design_sliding_gains(REMUS, 1.5, np.radians(15), box=0.1)
    ctrl = ac.smc_controller(REMUS, a1=0.3, beta=g.beta, eps=g.eps, u0=1.5)
    plant, fin = ac.remus_steering_plant(REMUS, 1.5), ac.rudder_actuator()
    times = np.linspace(0.0, 60.0, 61)

    def swing(period, disc):
        resp = ac.simulate_sampled(plant, ctrl, times, period=period, x0=[0, 0, 0.3],
                                   actuator=fin, discretization=disc, engine="numpy")
        return np.ptp(tail(resp, 10.0, "delta_c"))

    limit = np.radians(1.0)  # a degree of rudder swing in the last 10 s
    assert swing(0.7, "explicit") > 10 * limit  # explicit chatters from 0.7 s
    assert swing(0.7, "implicit") < 1e-4
    assert swing(1.0, "implicit") < limit
    # The open-loop yaw mode (+1.0 /s at 1.5 m/s) grows by e^(1.5) over a 1.5 s
    # sample: the forward-Euler prediction is then too far off the plant.
    assert swing(1.5, "implicit") > limit


def test_implicit_super_twisting_rejects_2_cos_t_to_its_o_t_residue():
    period, times = 0.01, np.linspace(0.0, 20.0, 2001)
    resp = ac.simulate_sampled(ac.steering_plant(), ac.sta_controller(), times, period=period,
                               x0=[0, 0, 1.0], d=2.0 * np.cos(times),
                               discretization="implicit", engine="numpy")
    # S_k = T d_(k-1) / M (dead-beat on the model), e1 = S / (s + a1): amplitude
    # T (2 / M) / |j + 1| at the disturbance's 1 rad/s
    expected = period * (2.0 / M) / np.sqrt(2.0)
    amplitude = np.max(np.abs(tail(resp, 2 * np.pi, "e1")))
    assert amplitude == pytest.approx(expected, rel=0.1)
    # the moment is the disturbance's mirror, smooth: no sample-to-sample switching
    tau = tail(resp, 2 * np.pi, "tau")
    assert np.max(np.abs(np.diff(tau, 2))) < 1e-3


def test_implicit_equals_explicit_with_the_widened_layer():
    period = 0.2
    implicit = ac.sampled_controller(ac.ismc_controller(), period, discretization="implicit")
    widened = ac.sampled_controller(ac.ismc_controller(eps=0.5 + period * 20.0), period)
    u = [0.1, 0.02, -0.05, 0.4]
    np.testing.assert_array_equal(implicit.output(0.0, [0.3], u), widened.output(0.0, [0.3], u))
    np.testing.assert_array_equal(implicit.dynamics(0.0, [0.3], u),
                                  widened.dynamics(0.0, [0.3], u))


def test_implicit_reads_the_run_s_gains():
    # beta and eps are parameters: the widened layer follows a run's values
    ctrl = ac.sampled_controller(ac.smc_controller(), 0.1, discretization="implicit")
    u = [0.0, 0.0, 0.0, 0.05]
    tau = ctrl.output(0.0, [], u, params={"beta": 10.0, "eps": 1.0})[0]
    assert tau == pytest.approx(-M * 10.0 * 0.05 / (1.0 + 0.1 * 10.0), rel=1e-12)


@pytest.mark.parametrize(
    "build, match",
    [
        (lambda: ac.sampled_controller(ac.smc_controller(), 0.1, discretization="backward"),
         "discretization must be one of"),
        (lambda: ac.sampled_controller(ac.pid_controller(kp=1.0, ki=0.0, kd=1.0), 0.1,
                                       discretization="implicit"),
         "'pid' has no implicit discretisation.*smc_controller"),
        (lambda: ac.sampled_controller(ac.smc_controller(boundary="tanh"), 0.1,
                                       discretization="implicit"),
         "no implicit discretisation"),
        (lambda: ac.simulate_sampled(
            ac.steering_plant(), ac.sampled_controller(ac.smc_controller(), 0.1), 1.0,
            period=0.1, discretization="implicit"),
         "built with discretization='explicit'"),
    ],
)
def test_implicit_refusals(build, match):
    with pytest.raises(ValueError, match=match):
        build()


def test_depth_smc_has_an_implicit_map_with_the_widened_layer():
    depth = ac.depth_smc_controller()
    period = 0.05
    implicit = ac.sampled_controller(depth, period, discretization="implicit")
    p = depth.params
    widened = ac.sampled_controller(
        depth, period).output(0.0, [0.0], [15.0, -0.0689, 0.0, np.radians(-2.68), 15.05],
                              params={"phi_z": p["phi_z"] + period * p["eta_z"]})
    np.testing.assert_array_equal(
        implicit.output(0.0, [0.0], [15.0, -0.0689, 0.0, np.radians(-2.68), 15.05]), widened)


def test_discretization_per_controller():
    plant = ac.steering_plant()
    reference = ac.reference_model()  # no implicit map: it stays explicit
    smc = ac.smc_controller(feedforward=True)
    times = np.linspace(0.0, 2.0, 21)
    both = ac.simulate_sampled(plant, [reference, smc], times, period=0.2,
                               discretization=[None, "implicit"], inputs={"psi_ref": 0.5},
                               engine="numpy")
    by_hand = ac.simulate_sampled(
        plant, [reference, ac.sampled_controller(smc, 0.2, discretization="implicit")], times,
        period=0.2, inputs={"psi_ref": 0.5}, engine="numpy")
    np.testing.assert_array_equal(both.outputs["tau"], by_hand.outputs["tau"])
    with pytest.raises(ValueError, match="one per controller \\(2\\)"):
        ac.simulate_sampled(plant, [reference, smc], times, period=0.2,
                            discretization=["implicit"])


def test_the_relay_is_either_boundary_layer_s_limit():
    u = [0.0, 0.0, 0.0, 1e-3]  # S = 1e-3
    for boundary in ("sat", "tanh"):
        relay = ac.smc_controller(eps=0.0, boundary=boundary)
        assert relay.output(0.0, [], u)[0] == pytest.approx(-M * 20.0, rel=1e-12)  # -M beta
        batch = relay.block.output(0.0, [], [np.zeros(2), np.zeros(2), np.zeros(2),
                                               np.array([1e-3, -1e9])], relay.params)
        np.testing.assert_allclose(batch[0], [-M * 20.0, M * 20.0], rtol=1e-12)


def test_an_edited_block_keeps_its_edit_implicitly():
    # A limiter wrapped around the SMC's output (dataclasses.replace) stays in the
    # implicit map, which is built from the block it is attached to
    import dataclasses

    smc = ac.block_of(ac.smc_controller())

    def limited(t, x, u, p):
        tau, s, e1 = smc.output(t, x, u, p)
        return [np.clip(tau, -20.0, 20.0), s, e1]

    edited = dataclasses.replace(smc, output=limited, inputs=("psi_ref", "v", "r", "psi"))
    ctrl = ac.sampled_controller(edited, 0.2, discretization="implicit")
    assert ctrl.input_labels[0] == "psi_ref"
    tau = ctrl.output(0.0, [], [0.0, 0.0, 0.0, 1.0])[0]
    assert tau == -20.0  # -M beta sat(1 / 4.5) = -37 N·m, limited


def test_the_6dof_heading_law_is_implicit_with_the_widened_layer():
    heading = ac.remus6dof_heading_controller()
    period, p = 0.05, heading.params
    implicit = ac.sampled_controller(heading, period, discretization="implicit")
    u = [np.radians(10.0), 0.01, -0.02, 0.0]
    widened = heading.output(0.0, [], u, params={"eps": p["eps"] + period * p["beta"]})
    np.testing.assert_array_equal(implicit.output(0.0, [], u), widened)
