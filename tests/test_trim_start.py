"""The trim start of a whole 6-DOF loop: the plant's trim, its integrators where they hold it."""

import control as ct
import numpy as np
import pytest

from auv_control import (
    Block,
    OperatingPointError,
    Remus6DOFParameters,
    block_of,
    compose,
    remus6dof_depth_controller,
    remus6dof_heading_controller,
    remus6dof_loop,
    remus6dof_plant,
    remus6dof_speed_controller,
    remus6dof_steering_matrices,
    remus6dof_trim,
    simulate,
    trim_start,
)
from auv_control.vehicles.remus6dof import STATES

P = Remus6DOFParameters.prestero()
PLANT = remus6dof_plant()
TRIM = remus6dof_trim(PLANT)
U_STAR = float(TRIM.states[0])  # 1.477 m/s at the nominal thrust X_prop
#: find_operating_point's root finder (MINPACK's hybrd) stops when its step is below
#: xtol = 1.49e-8 relative to the norm of the solution: two solutions of the same
#: equations agree to about that.
XTOL = 1.49012e-08


def _loop():
    """The plant and the heading, depth and speed autopilots, composed by signal name."""
    return compose(
        [block_of(PLANT), block_of(remus6dof_heading_controller(P, U_STAR)),
         block_of(remus6dof_depth_controller()), block_of(remus6dof_speed_controller())],
        inplist=["psi_d", "z_d", "u_d", "d"], name="loop6",
    ).nlsys()


LOOP = _loop()
INPUTS = {"psi_d": 0.3, "z_d": 10.0, "u_d": U_STAR}
XY = [STATES.index("x"), STATES.index("y")]


def _xy_rates(s):
    """x' and y' of the ZYX kinematics (Fossen 1994, eq. 2.18), from the state by name."""
    u, v, w, phi, theta, psi = (s[f"remus6dof_{k}"] for k in ("u", "v", "w", "phi", "theta",
                                                               "psi"))
    cf, sf, ct_, st, cp, sp = (np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta),
                               np.cos(psi), np.sin(psi))
    return np.array([
        cp * ct_ * u + (cp * st * sf - sp * cf) * v + (cp * st * cf + sp * sf) * w,
        sp * ct_ * u + (sp * st * sf + cp * cf) * v + (sp * st * cf - cp * sf) * w,
    ])


@pytest.fixture(scope="module")
def start():
    return trim_start(LOOP, inputs=INPUTS)


def test_every_derivative_but_the_positions_is_zero(start):
    labels = LOOP.state_labels
    assert labels[-2:] == ["depth_z_int", "speed_u_int"]
    assert start.moving == ("remus6dof_x", "remus6dof_y")
    assert list(start.by_name) == labels
    np.testing.assert_array_equal(list(start.by_name.values()), start.states)
    np.testing.assert_array_equal(start.inputs, [0.3, 10.0, U_STAR, 0.0])
    dx = LOOP.dynamics(0.0, start.states, start.inputs)
    fixed = np.delete(dx, XY)
    np.testing.assert_allclose(fixed, 0.0, atol=1e-9)
    assert start.residual == np.max(np.abs(fixed)) and start.residual <= 1e-9
    assert start.result.success
    # The positions keep their start (0) and drift with the velocity, through J(eta).
    assert (start.by_name["remus6dof_x"], start.by_name["remus6dof_y"]) == (0.0, 0.0)
    np.testing.assert_allclose(dx[XY], _xy_rates(start.by_name), rtol=1e-12)


def test_the_integrators_hold_the_trim_as_the_closed_forms_say(start):
    s = start.by_name
    y = dict(zip(LOOP.output_labels, LOOP.output(0.0, start.states, start.inputs), strict=True))
    # At rest in pitch (q = 0) and on depth (z = z_d), the depth PID's output is
    # -ki_z z_int + k_theta theta*: the study's z_int0 = (k_theta theta* - delta_s*) / ki_z.
    assert s["remus6dof_z"] == pytest.approx(10.0, abs=1e-12)
    assert s["depth_z_int"] == pytest.approx((2.0 * s["remus6dof_theta"] - y["delta_s"]) / 0.05,
                                             rel=1e-12)
    # On speed (u = u_d), the thrust is the feedforward -X_uu u_d² less ki_u u_int.
    assert s["remus6dof_u"] == pytest.approx(U_STAR, rel=1e-12)
    feedforward = -P.X_uu * U_STAR**2
    assert s["speed_u_int"] == pytest.approx((feedforward - y["thrust"]) / 2.8, rel=1e-12)
    # The surge balance with the buoyancy's axial part: X_uu u² + thrust - (W - B) sin(theta)
    # = 0 (q = r = 0), so the integral supplies (W - B) sin(theta*) = 0.33 N.
    W = P.m * P.g
    assert y["thrust"] - feedforward == pytest.approx((W - P.B) * np.sin(s["remus6dof_theta"]),
                                                      rel=1e-9)
    assert y["thrust"] - feedforward == pytest.approx(0.33, abs=0.005)
    # Inside the boundary layer (r = 0), the heading law's steady offset: rdot_d =
    # -(beta / eps) a1 e = B_r delta_r* + A_rv v*, the plane's matrices at U_STAR.
    A, B = remus6dof_steering_matrices(P, U_STAR)
    offset = -0.2 / (0.2 * 0.2) * (B[1, 0] * y["delta_r"] + A[1, 0] * s["remus6dof_v"])
    assert s["remus6dof_psi"] - 0.3 == pytest.approx(offset, rel=1e-9)
    assert 0 < offset < np.radians(1.0)


def test_the_loop_trim_is_the_plants_own_trim(start):
    # The plant's part is remus6dof_trim at the loop's heading and the commanded depth:
    # its fins are what the autopilots command, its thrust is X_prop (u_d = u* of X_prop).
    s = start.by_name
    op = remus6dof_trim(PLANT, psi=s["remus6dof_psi"], z=10.0)
    tol = XTOL * np.linalg.norm(np.concatenate([op.states, op.inputs]))
    np.testing.assert_allclose(start.states[:12], op.states, rtol=0, atol=tol)
    y = dict(zip(LOOP.output_labels, LOOP.output(0.0, start.states, start.inputs), strict=True))
    np.testing.assert_allclose([y["delta_r"], y["delta_s"]], op.inputs[:2], rtol=0, atol=tol)
    # u_d = u* is known to tol, so the thrust that holds it to 2 |X_uu| u* tol.
    assert y["thrust"] == pytest.approx(P.X_prop, abs=tol * 2 * abs(P.X_uu) * U_STAR)
    # So the study's closed forms hold with the plant trim's values too.
    theta, delta_s = op.states[STATES.index("theta")], op.inputs[1]
    z_int0 = (2.0 * theta - delta_s) / 0.05
    assert s["depth_z_int"] == pytest.approx(z_int0, abs=3 * tol / 0.05)
    assert s["speed_u_int"] == pytest.approx((-P.X_uu * U_STAR**2 - P.X_prop) / 2.8,
                                             abs=tol * 2 * abs(P.X_uu) * U_STAR / 2.8)


def test_a_run_from_the_trim_start_stays_put(start):
    t = np.linspace(0.0, 5.0, 51)
    resp = simulate(LOOP, t, x0=start.states, inputs=INPUTS, max_step=0.05)
    drift = resp.states - start.states[:, None]
    np.testing.assert_allclose(np.delete(drift, XY, axis=0), 0.0, atol=1e-6)
    # x and y grow at their constant rates, u* cos(psi*) ... (about 1.41 and 0.45 m/s).
    rates = _xy_rates(start.by_name)
    np.testing.assert_allclose(drift[XY], rates[:, None] * t, atol=1e-6)
    np.testing.assert_allclose(rates, [1.408, 0.451], atol=5e-4)


def test_the_study_loop_starts_where_the_study_starts_it():
    # remus6dof_heading_step starts its loop at the plant trim with z_int0 =
    # (k_theta theta* - delta_s*) / ki_z; trim_start finds that state with the heading's offset.
    loop = remus6dof_loop(u0=U_STAR)
    start = trim_start(loop, inputs={"psi_d": 0.2, "thrust": P.X_prop})
    g = loop.params
    tol = XTOL * np.linalg.norm(np.concatenate([TRIM.states, TRIM.inputs]))
    z_int0 = (g["k_theta"] * TRIM.states[STATES.index("theta")] - TRIM.inputs[1]) / g["ki_z"]
    assert start.by_name["depth_z_int"] == pytest.approx(z_int0, abs=3 * tol / g["ki_z"])
    others = [i for i in range(12) if STATES[i] != "psi"]
    np.testing.assert_allclose(start.states[others], TRIM.states[others], rtol=0, atol=tol)


def test_the_plant_alone_at_its_trim_fins_is_remus6dof_trim():
    # All inputs fixed at the trim's: heading and depth are pinned by nothing, so they
    # stay at x0's values; the rest is the trim.
    op = remus6dof_trim(PLANT, z=3.0, psi=0.2)
    inputs = dict(zip(PLANT.input_labels, op.inputs.tolist(), strict=True))
    start = trim_start(PLANT, inputs=inputs, x0={"z": 3.0, "psi": 0.2})
    tol = XTOL * np.linalg.norm(np.concatenate([op.states, op.inputs]))
    np.testing.assert_allclose(start.states, op.states, rtol=0, atol=tol)
    assert start.moving == ("x", "y") and start.residual <= 1e-8


def test_x0_as_an_array_or_by_name(start):
    again = trim_start(LOOP, inputs=INPUTS, x0=start.states)
    np.testing.assert_allclose(again.states, start.states, rtol=0, atol=1e-12)
    # By name (short or full), over the default start; the moving states keep them.
    moved = trim_start(LOOP, inputs=INPUTS, x0={"x": 4.0, "remus6dof_y": -2.0})
    assert (moved.by_name["remus6dof_x"], moved.by_name["remus6dof_y"]) == (4.0, -2.0)
    np.testing.assert_allclose(np.delete(moved.states, XY), np.delete(start.states, XY),
                               rtol=0, atol=1e-9)
    # moving by full name is the same.
    full = trim_start(LOOP, inputs=INPUTS, moving=["remus6dof_x", "remus6dof_y"])
    np.testing.assert_allclose(full.states, start.states, rtol=0, atol=1e-12)


def _discrete():
    return ct.nlsys(lambda t, x, u, p: x, None, inputs=1, states=1, dt=0.1, name="disc")


@pytest.mark.parametrize(
    ("system", "kwargs", "error", "match"),
    [
        ("loop", {}, TypeError, "system must be a python-control nonlinear IO system"),
        (_discrete(), {}, ValueError, r"system 'disc' must be continuous-time \(dt = 0\)"),
        (LOOP, {"inputs": [1.0]}, TypeError, r"inputs must be a dict of numbers by input name"),
        (LOOP, {"inputs": {"ud": 1.5}}, ValueError,
         r"inputs has unknown name 'ud' \(did you mean 'u_d'\?\); accepted: d, psi_d, u_d, z_d"),
        (LOOP, {"inputs": {"u_d": np.nan}}, ValueError, r"inputs\['u_d'\] must be finite"),
        (LOOP, {"moving": "x"}, TypeError, r"moving must be a tuple of state names \(str\)"),
        (LOOP, {"moving": (3,)}, TypeError, "moving must name states by str, got 3"),
        (LOOP, {"moving": ("xx",)}, ValueError,
         r"moving names 'xx', which is no state .* the states are remus6dof_u, "),
        (LOOP, {"moving": ("int",)}, ValueError,
         r"moving names 'int', which is ambiguous: it ends the states depth_z_int, "
         r"speed_u_int; give the full name"),
        (LOOP, {"moving": tuple(LOOP.state_labels)}, ValueError, "moving names every state"),
        (LOOP, {"x0": [1.0, 2.0]}, ValueError, r"x0 must hold 14 finite numbers, one per state"),
        (LOOP, {"x0": "abc"}, TypeError, "x0 must be a sequence of numbers or a dict"),
        (LOOP, {"x0": {"speed_int": 1.0}}, ValueError, r"x0 names 'speed_int', which is no state"),
        (LOOP, {"x0": {"z": np.inf}}, ValueError, r"x0\['z'\] must be finite"),
        (LOOP, {"params": {"kp": 1.0}}, ValueError, r"params has unknown name 'kp'"),
        (LOOP, {"params": [1.0]}, TypeError, "params must be a dict of parameter values"),
    ],
)
def test_argument_errors(system, kwargs, error, match):
    with pytest.raises(error, match=match):
        trim_start(system, **kwargs)


@pytest.mark.parametrize(
    ("system", "kwargs", "match"),
    [
        # 2.8 m/s needs -X_uu 2.8² = 12.7 N, above the 11.58 N thrust limit.
        (LOOP, {"inputs": {"u_d": 2.8}}, r"found at psi_d = 0.0, z_d = 0.0, u_d = 2.8, d = 0.0 "),
        # At 1 m/s the stern planes (u² delta_s) cannot hold the 7 N of buoyancy (the
        # plant's own trim at that speed needs more than 13.6°).
        (LOOP, {"inputs": {"u_d": 1.0}}, r"found at psi_d = 0.0, z_d = 0.0, u_d = 1.0, d = 0.0 "),
        # No inputs: u_d = 0, a stopped vehicle that floats up.
        (LOOP, {}, r"found at psi_d = 0.0, z_d = 0.0, u_d = 0.0, d = 0.0 \("),
        # Fins at zero: nothing holds the plant straight and level.
        (PLANT, {"inputs": {"thrust": 3.86}},
         r"'remus6dof' found at delta_r = 0.0, delta_s = 0.0, thrust = 3.86, d = 0.0 "),
        # Nothing moving: x' = u cos(psi) ... cannot vanish.
        (LOOP, {"inputs": {"u_d": U_STAR}, "moving": ()}, r"no trim start of 'loop6' found"),
        # A start beyond 85° of pitch: the model's range.
        (LOOP, {"inputs": {"u_d": U_STAR}, "x0": {"theta": 1.5}},
         r"\(the search left the model's range: pitch \|theta\| = 85.9° is beyond 85°"),
    ],
)
def test_no_trim_start_names_the_inputs(system, kwargs, match):
    with pytest.raises(OperatingPointError, match=match) as info:
        trim_start(system, **kwargs)
    assert "a command beyond an actuator's limit" in str(info.value)


def test_no_plant_trim_to_start_from():
    # Without the Munk moment the plant's own trim needs 18.3° of stern plane: the search
    # has no start (a loop with the nominal model's controllers).
    loop = remus6dof_loop(Remus6DOFParameters.prestero(munk=False), model=P, u0=U_STAR)
    with pytest.raises(OperatingPointError,
                       match=r"no trim start of 'remus6dof_loop' found at psi_d = 0.0, "
                             r"thrust = 3.86, d = 0.0, z_d = 0.0: the 6-DOF plant's own trim, "
                             r"the search's start, fails \(.*beyond the fin limit ±13.6°\); "
                             r"give x0"):
        trim_start(loop, inputs={"thrust": 3.86})


def test_a_system_without_inputs_or_equilibrium():
    drift = Block("drift", inputs=(), outputs=("s",), states=("s",),
                  update=lambda t, x, u, p: [1.0 + 0.0 * x[0]]).nlsys()
    with pytest.raises(OperatingPointError, match=r"no trim start of 'drift' found at no inputs"):
        trim_start(drift, moving=())
