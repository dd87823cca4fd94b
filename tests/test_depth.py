"""Depth autopilots of the 6-DOF REMUS: the sliding-mode law, its gain helper, MSS's PID."""

import control as ct
import numpy as np
import pytest

from auv_control import (
    block_of,
    closed_loop,
    ismc_controller,
    remus6dof_linearize,
    remus6dof_plant,
    remus6dof_speed_controller,
    remus6dof_trim,
    rudder_actuator,
    simulate,
    thrust_actuator,
    trace_block,
    trim_start,
)
from auv_control.controllers.depth import (
    DepthGains,
    _design,
    depth_pid_controller,
    depth_smc_controller,
    design_depth_gains,
)

PLANT = remus6dof_plant()
LIMIT = PLANT.params["delta_max"]
TRIM = remus6dof_trim(PLANT)
U_TRIM = float(TRIM.states[0])
ROWS = [PLANT.state_labels.index(s) for s in ("w", "q", "theta", "z")]


def _linear(integral):
    lin = remus6dof_linearize(PLANT)
    A, b = lin.A[np.ix_(ROWS, ROWS)], lin.B[ROWS, 1]
    if integral:
        A = np.block([[A, np.zeros((4, 1))], [np.eye(4)[3:], np.zeros((1, 1))]])
        b = np.append(b, 0.0)
    return A, b


@pytest.mark.parametrize("integral_pole", [None, -0.1])
def test_the_surface_carries_the_placed_poles(integral_pole):
    d = _design(None, None, (-0.2, -0.3, -0.4), integral_pole)
    A, b = _linear(integral_pole is not None)
    np.testing.assert_allclose(d["A"], A, atol=1e-12)
    closed = np.sort(np.linalg.eigvals(A - np.outer(b, d["k"])).real)
    expected = np.sort([0.0, -0.2, -0.3, -0.4] + ([-0.1] if integral_pole else []))
    np.testing.assert_allclose(closed, expected, atol=1e-8)
    np.testing.assert_allclose(d["s"] @ (A - np.outer(b, d["k"])), 0.0, atol=1e-9)
    assert d["s"][3] == 1.0
    assert d["delta_star"] == pytest.approx(TRIM.inputs[1])
    assert np.degrees(d["delta_star"]) == pytest.approx(-9.33, abs=0.01)


def test_sigma_rate_is_minus_eta_sat_on_the_nominal_linear_model():
    depth = depth_smc_controller()  # integral action by default
    p = depth.params
    A, b = _linear(True)
    w0, th0 = TRIM.states[2], TRIM.states[10]
    rng = np.random.default_rng(3)
    for _ in range(20):
        dx = rng.normal(scale=[0.002, 0.002, 0.005, 0.5, 1.0])  # |e_z| < 2 m, fin unclipped
        z_d = 15.0
        u = [z_d, w0 + dx[0], dx[1], th0 + dx[2], z_d + dx[3]]
        delta, sigma, e_z = depth.output(0.0, [dx[4]], u)
        s = np.array([p["s_w"], p["s_q"], p["s_theta"], p["s_z"], p["s_int"]])
        assert sigma == pytest.approx(s @ dx)
        assert abs(delta) < LIMIT
        rate = s @ (A @ dx + b * (delta - TRIM.inputs[1]))
        expected = -p["eta_z"] * np.clip(sigma / p["phi_z"], -1, 1)
        assert rate == pytest.approx(expected, rel=1e-9, abs=1e-9)


def test_the_fin_budget_by_hand_and_the_refusal():
    g = design_depth_gains(box=0.0)
    assert isinstance(g, DepthGains)
    d = _design(None, None, g.poles[:3], g.poles[3])
    bounds = [0.005, np.radians(0.5), np.radians(1.0), 2.0, 2.0 / 0.1]
    assert g.equivalent == pytest.approx(np.abs(d["k"]) @ bounds)
    assert g.switching == pytest.approx(g.eta / abs(d["s"] @ d["b"]))
    assert g.margin == pytest.approx(LIMIT - abs(TRIM.inputs[1]) - g.equivalent - g.switching)
    assert g.phi == pytest.approx(0.2 * g.eta)
    assert "fin's lag" in g.assumptions and "roll" in g.assumptions
    with pytest.raises(ValueError, match=r"within ±13.6°: on the tight side, nose up "
                                         r"\(negative\), the trim takes 9.33°"):
        design_depth_gains(box=0.2)
    assert np.degrees(g.margin) == pytest.approx(0.24, abs=0.01)
    assert np.degrees(g.dive_pitch) == pytest.approx(12.03, abs=0.01)
    with pytest.raises(ValueError, match="eta = 0.1 m/s is below"):
        design_depth_gains(box=0.0, eta=0.1)


def _loop(depth):
    heading = ismc_controller(a1=0.3, a2=0.0225, beta=0.18, eps=0.036, u0=U_TRIM,
                              model=__import__("auv_control").Remus6DOFParameters.prestero(),
                              output="delta_r_c")
    actuators = [
        rudder_actuator(name="rudder", input="delta_r_c", output="delta_r", max_angle=LIMIT),
        rudder_actuator(name="stern", input="delta_s_c", output="delta_s", max_angle=LIMIT),
        thrust_actuator()]
    return closed_loop(PLANT, [heading, depth, remus6dof_speed_controller()],
                       actuators=actuators)


INPUTS = {"psi_d": 0.0, "z_d": 15.0, "u_d": U_TRIM}


def _run(loop, x0=None, final=150.0):
    start = trim_start(loop, inputs=INPUTS, x0=x0)
    times = np.linspace(0.0, final, int(final * 2) + 1)
    held = simulate(loop, times[:41], x0=start.states, inputs=INPUTS, max_step=0.1)
    dive = simulate(loop, times, x0=start.states, inputs={**INPUTS, "z_d": 20.0}, max_step=0.05)
    return held, dive


def test_the_sliding_mode_autopilot_holds_15_m_and_dives_5_m_within_the_fin():
    held, dive = _run(_loop(depth_smc_controller()))
    assert np.max(np.abs(held.outputs["z"] - 15.0)) < 1e-6
    z = dive.outputs["z"]
    assert abs(z[-1] - 20.0) < 0.01  # measured 0.2 mm at 150 s
    assert np.max(np.abs(dive.outputs["delta_s"])) < LIMIT  # measured 9.8°: never clipped
    assert np.max(z) < 20.6  # measured overshoot 0.43 m


def test_mss_successive_loop_pid_holds_and_dives_with_its_own_numbers():
    # The integrators hold the trim: theta* T_z / kp_z and (delta* - k_w w*) / ki_theta.
    guess = {"depth_z_int": TRIM.states[10] * 100 / 0.1,
             "depth_theta_int": (TRIM.inputs[1] - 5.0 * TRIM.states[2]) / 0.3}
    held, dive = _run(_loop(depth_pid_controller()), x0=guess)
    assert np.max(np.abs(held.outputs["z"] - 15.0)) < 1e-6
    z = dive.outputs["z"]
    assert np.max(np.abs(dive.outputs["delta_s"])) <= LIMIT  # it reaches the limit: clipped
    assert abs(z[-1] - 20.0) < 0.1  # T_z = 100 s: 9 cm left at 150 s, still falling
    assert abs(z[-1] - 20.0) < abs(z[-60] - 20.0)


def test_mss_sign_is_turned():
    pid = depth_pid_controller()
    # Too deep and level: nose up, a negative stern plane here (positive in MSS).
    delta, theta_d, _ = pid.output(0.0, [0.0, 0.0], [15.0, 0.0, 0.0, 0.0, 15.1])
    assert theta_d == pytest.approx(0.01) and delta == pytest.approx(-5.0 * 0.01)


@pytest.mark.parametrize("make", [depth_smc_controller, depth_pid_controller])
def test_traced_and_batch_equal_the_numpy_law(make):
    block = block_of(make())
    functions = trace_block(block).functions()
    p = np.array([float(v) for v in block.params.values()])
    rng = np.random.default_rng(5)
    xs = rng.normal(size=(len(block.states), 8))
    us = np.array([15.0, -0.07, 0.0, -0.05, 15.0])[:, None] + rng.normal(
        scale=[[3.0], [0.05], [0.05], [0.2], [3.0]], size=(5, 8))
    batch = block.outputs_of(0.0, xs, list(us), dict(block.params))
    for j in range(8):
        y = np.empty(len(block.outputs))
        functions["output"](0.0, xs[:, j], us[:, j], p, y)
        one = np.asarray(block.outputs_of(0.0, xs[:, j], list(us[:, j]), dict(block.params)))
        np.testing.assert_array_equal(y, one)
        np.testing.assert_allclose([b[j] for b in batch], one, rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"poles": (-0.2, -0.3)}, ValueError, "poles must be 3 real numbers < 0"),
        ({"poles": (-0.2, -0.3, 0.4)}, ValueError, "poles must be 3 real numbers < 0"),
        ({"integral_pole": -0.2}, ValueError, "must be distinct"),
        ({"eta": 0.0}, ValueError, "eta"),
        ({"depth_error": -1.0}, ValueError, "depth_error"),
        ({"model": "prestero"}, TypeError, "model must be a Remus6DOFParameters"),
        ({"name": 3}, TypeError, "name must be a non-empty str"),
    ],
)
def test_argument_errors(kwargs, error, match):
    with pytest.raises(error, match=match):
        depth_smc_controller(**kwargs)


def test_helper_and_pid_argument_errors():
    with pytest.raises(ValueError, match=r"box must be in \[0, 1\)"):
        design_depth_gains(box=1.0)
    with pytest.raises(ValueError, match="T_z"):
        depth_pid_controller(T_z=0.0)
    with pytest.raises(ValueError, match="kp_z"):
        depth_pid_controller(kp_z=-1.0)
    assert ct.__version__.startswith("0.10")
