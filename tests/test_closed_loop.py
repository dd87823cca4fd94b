import control as ct
import numpy as np
import pytest

from auv_control import (
    SimulationError,
    SteeringParameters,
    closed_loop,
    ismc_controller,
    simulate,
    sliding_mode_law,
    smc_controller,
    steering_plant,
)

P = SteeringParameters.paper()
SWAY_POLE = P.Y_v / (P.m - P.Y_vdot)  # -131 / 76
M_R = P.I_z - P.N_rdot  # 8.35
T = np.linspace(0.0, 12.0, 241)


def _loop(controller):
    return closed_loop(steering_plant(), controller)


def test_signals_and_state_order():
    loop = _loop(ismc_controller())
    assert loop.input_labels == ["psi_d", "d"]
    assert loop.output_labels == ["psi", "r", "v", "tau", "s", "e1"]
    assert loop.state_labels == ["auv_v", "auv_r", "auv_psi", "ismc_z"]
    assert set(loop.params) == set(P.fields()) | {"a1", "a2", "beta", "eps"}


def test_feedforward_inputs_are_loop_inputs():
    loop = _loop(smc_controller(feedforward=True))
    assert loop.input_labels == ["psi_d", "d", "r_d", "rdot_d"]


@pytest.mark.parametrize(
    ("a1", "beta", "eps"), [(1.0, 20.0, 0.5), (0.3, 5.0, 1.0), (4.0, 50.0, 0.1)]
)
def test_smc_linearised_poles_closed_form(a1, beta, eps):
    loop = _loop(smc_controller(a1=a1, beta=beta, eps=eps))
    lin = ct.linearize(loop, np.zeros(3), [0.0, 0.0])
    np.testing.assert_allclose(np.sort(np.linalg.eigvals(lin.A).real),
                               np.sort([-a1, -beta / eps, SWAY_POLE]), rtol=1e-9)


@pytest.mark.parametrize(("a1", "a2"), [(1.0, 0.25), (2.0, 5.0), (0.5, 0.0)])
def test_ismc_linearised_poles_closed_form(a1, a2):
    loop = _loop(ismc_controller(a1=a1, a2=a2))
    lin = ct.linearize(loop, np.zeros(4), [0.0, 0.0])
    expected = np.concatenate([np.roots([1.0, a1, a2]), [-40.0, SWAY_POLE]])
    got = np.linalg.eigvals(lin.A)
    np.testing.assert_allclose(np.sort_complex(got), np.sort_complex(expected), atol=1e-6)


@pytest.mark.parametrize("controller", [smc_controller, ismc_controller])
def test_nominal_loop_converges_from_one_radian(controller):
    times = np.linspace(0.0, 30.0, 61)  # the ISMC's double pole at -a1/2 = -0.5 is slow
    resp = simulate(_loop(controller()), times, psi_d=0.2, x0=[0.0, 0.0, 1.0])
    psi = resp.outputs["psi"]
    assert psi[0] == 1.0
    assert abs(psi[-1] - 0.2) < 2e-3
    assert abs(resp.outputs["tau"][-1]) < 0.1


def test_smc_constant_disturbance_offset_closed_form_and_ismc_removes_it():
    d, a1, beta, eps = 2.0, 1.0, 20.0, 0.5
    times = np.linspace(0.0, 40.0, 41)
    smc = simulate(_loop(smc_controller(a1=a1, beta=beta, eps=eps)), times, d=d, x0=[0, 0, 1.0])
    # Inside the layer at rest: tau = -d = -M_r beta S / eps, and S = a1 e1.
    offset = eps * d / (a1 * beta * M_R)
    np.testing.assert_allclose(smc.outputs["e1"][-1], offset, rtol=1e-6)
    ismc = simulate(_loop(ismc_controller(a1=a1, a2=0.25)), times, d=d, x0=[0, 0, 1.0])
    assert abs(ismc.outputs["e1"][-1]) < 1e-2 * offset


def test_perturbed_plant_through_params_leaves_the_controller_model_alone():
    loop = _loop(smc_controller())
    nominal = simulate(loop, T, x0=[0, 0, 1.0])
    perturbed = simulate(loop, T, x0=[0, 0, 1.0], params={"N_r": -60.0, "Y_v": -100.0})
    assert np.max(np.abs(perturbed.outputs["tau"] - nominal.outputs["tau"])) > 1.0
    y = perturbed.outputs
    tau_nominal_model, _, _ = sliding_mode_law(0, 0, 0, y["v"], y["r"], y["psi"], 0,
                                               P.as_dict(), 1.0, 0.0, 20.0, 0.5)
    tau_perturbed_model, _, _ = sliding_mode_law(
        0, 0, 0, y["v"], y["r"], y["psi"], 0,
        P.replace(N_r=-60.0, Y_v=-100.0).as_dict(), 1.0, 0.0, 20.0, 0.5)
    np.testing.assert_allclose(y["tau"], tau_nominal_model, rtol=1e-12, atol=1e-12)
    assert np.max(np.abs(y["tau"] - tau_perturbed_model)) > 1.0


def test_printed_law_fails_and_corrected_tracks():
    times = np.linspace(0.0, 20.0, 41)
    printed = simulate(_loop(smc_controller(law="printed")), times, x0=[0, 0, 1.0])
    corrected = simulate(_loop(smc_controller()), times, x0=[0, 0, 1.0])
    assert abs(corrected.outputs["psi"][-1]) < 1e-6
    # As printed, the vehicle settles into a steady turn (psi ~ 18 rad after 20 s).
    assert printed.outputs["psi"][-1] > 15.0
    r_tail = printed.outputs["r"][-10:]
    np.testing.assert_allclose(r_tail, r_tail.mean(), rtol=1e-3)
    assert r_tail.mean() > 0.5
    # Mending only the sign makes it diverge within a fraction of a second.
    with pytest.raises(SimulationError) as info:
        simulate(_loop(smc_controller(law="sign-fixed")), times, x0=[0, 0, 1.0])
    assert info.value.time < 0.2
    assert abs(info.value.state["auv_r"]) > 10.0


@pytest.mark.parametrize(
    ("plant", "controller", "error", "match"),
    [
        (None, smc_controller(), TypeError, "plant must be a python-control IO system"),
        (steering_plant(), "smc", TypeError, "controllers must be a python-control IO system"),
        (steering_plant(name="smc"), smc_controller(), ValueError, "share the name 'smc'"),
        # Any controller may join the loop (issue 10), so a missing 's' is no longer an
        # error; a missing command is, and the message names it. A reference or a plant
        # input that nothing drives is an input of the loop (issue 20), not an error.
        (steering_plant(), ct.nlsys(None, lambda t, x, u, p: u[:1],
                                    inputs=["psi_d", "v", "r", "psi"], outputs=["s"], name="c"),
         ValueError, r"no controller drives plant 'auv': controller 'c' lacks the output\(s\) "
         r"'tau' \(or 'tau_c'\)"),
        (steering_plant(), ct.nlsys(None, lambda t, x, u, p: u[:1], params={"N_r": 1.0},
                                    inputs=["psi_d", "psi"], outputs=["tau"], name="c"),
         ValueError, r"plant and controller both have the parameter 'N_r'"),
    ],
)
def test_closed_loop_rejections(plant, controller, error, match):
    with pytest.raises(error, match=match):
        closed_loop(plant, controller)


def test_ismc_started_on_its_surface_follows_the_closed_form():
    # With S_R(0) = 0 on the nominal plant, S_R stays 0 and e1'' + a1 e1' + a2 e1 = 0:
    # for a1 = 1, a2 = 1/4 (double root -1/2) from e1(0) = 1, e1'(0) = 0,
    # e1(t) = (1 + t/2) exp(-t/2), and tau starts at -(I_z - N_rdot) a2 e1(0).
    from auv_control import ismc_initial_integral

    times = np.linspace(0.0, 10.0, 101)
    z0 = ismc_initial_integral(1.0, a1=1.0, a2=0.25)
    resp = simulate(_loop(ismc_controller(a1=1.0, a2=0.25)), times, x0={"psi": 1.0, "z": z0},
                    rtol=1e-10, atol=1e-12)  # tight, so that the test measures the law
    np.testing.assert_allclose(resp.outputs["e1"], (1 + times / 2) * np.exp(-times / 2),
                               rtol=1e-6, atol=1e-8)
    np.testing.assert_allclose(resp.outputs["s"], 0.0, atol=1e-8)
    np.testing.assert_allclose(resp.outputs["tau"][0], -M_R * 0.25, rtol=1e-12)
