"""Waypoint guidance: LOS, integral LOS and 3-D adaptive LOS, against hand calculations.

The closed loops use a kinematic vehicle written here as a block: speed ``U``
through the water along the commanded heading (and pitch), plus a constant
current, so that the steady states of the guidance laws have closed forms.
"""

import control as ct
import numpy as np
import pytest

from auv_control import (
    Block,
    alos_guidance,
    block_of,
    compose,
    lawnmower,
    los_guidance,
    read_waypoints,
    simulate,
    trace_block,
)

U = 1.5  # [m/s], the vehicle's speed through the water
DELTA = 20.0  # [m], MSS's REMUS look-ahead
RADIUS = 5.0  # [m], MSS's switching radius
LINE = [[0.0, 0.0, 10.0], [5000.0, 0.0, 10.0]]  # one long leg north at 10 m


def _plane(t, x, u, p):
    psi = u[0]
    return [p["U"] * np.cos(psi) + p["V_n"], p["U"] * np.sin(psi) + p["V_e"]]


def _spatial(t, x, u, p):
    psi, theta = u
    return [p["U"] * np.cos(theta) * np.cos(psi) + p["V_n"],
            p["U"] * np.cos(theta) * np.sin(psi) + p["V_e"],
            -p["U"] * np.sin(theta) + p["V_d"]]


def _vehicle(current=(0.0, 0.0)):
    """A vehicle with a perfect heading loop: it steers psi = psi_d at once."""
    return Block("veh", ["psi_d"], ["x", "y"], states=["x", "y"], update=_plane,
                 params={"U": U, "V_n": current[0], "V_e": current[1]})


def _vehicle3(current=(0.0, 0.0, 0.0)):
    """A vehicle with perfect heading and pitch loops, in a current (north, east, down)."""
    return Block("veh", ["psi_d", "theta_d"], ["x", "y", "z"], states=["x", "y", "z"],
                 update=_spatial, params={"U": U, "V_n": current[0], "V_e": current[1],
                                          "V_d": current[2]})


def _fly(vehicle, guidance, T, x0=None):
    loop = compose([vehicle, block_of(guidance)], name="kinematic").nlsys()
    return loop, simulate(loop, T, x0=x0)


def _final(loop, resp):
    return dict(zip(loop.state_labels, resp.states[:, -1], strict=True))


# -- LOS on a leg, by hand ------------------------------------------------------


def test_los_heading_and_cross_track_error_on_a_leg_in_closed_form():
    # A leg at 45° from (10, 20); the point (50, 70) is 40 m north, 50 m east of its start.
    los = los_guidance([[10, 20], [110, 120]], DELTA)
    psi_d, y_e, leg = los.output(0.0, [0.0], [50.0, 70.0])
    expected_y_e = (-40.0 + 50.0) * np.sqrt(0.5)  # -dx sin(pi/4) + dy cos(pi/4)
    np.testing.assert_allclose(y_e, expected_y_e, rtol=1e-14)
    np.testing.assert_allclose(psi_d, np.pi / 4 - np.arctan(expected_y_e / DELTA), rtol=1e-14)
    assert leg == 0.0


def test_cross_track_error_is_positive_to_starboard():
    north = los_guidance([[0, 0], [100, 0]], DELTA)  # east is starboard of a leg north
    east = los_guidance([[0, 0], [0, 100]], DELTA)  # south is starboard of a leg east
    assert north.output(0.0, [0.0], [50.0, 3.0])[1] == pytest.approx(3.0)
    assert east.output(0.0, [0.0], [-3.0, 50.0])[1] == pytest.approx(3.0)
    # ...and the heading turns back to port (smaller psi) of the path angle.
    assert north.output(0.0, [0.0], [50.0, 3.0])[0] < 0.0
    assert east.output(0.0, [0.0], [-3.0, 50.0])[0] < np.pi / 2


def test_ilos_integral_derivative_and_heading_by_hand():
    kappa, y_int = 0.5, 3.0
    ilos = los_guidance([[0, 0], [100, 0]], DELTA, integral_gain=kappa)
    assert ilos.state_labels == ["leg", "y_int"]
    assert ilos.params == {"los_lookahead": DELTA, "los_switch_rate": 1.0, "los_kappa": kappa}
    y_e = 4.0
    dleg, dy_int = ilos.dynamics(0.0, [0.0, y_int], [30.0, y_e])
    assert dleg == 0.0
    np.testing.assert_allclose(dy_int, DELTA * y_e / (DELTA**2 + (y_e + kappa * y_int)**2),
                               rtol=1e-14)
    psi_d = ilos.output(0.0, [0.0, y_int], [30.0, y_e])[0]
    np.testing.assert_allclose(psi_d, -np.arctan((y_e + kappa * y_int) / DELTA), rtol=1e-14)
    # Pure LOS has no integral state.
    assert los_guidance([[0, 0], [100, 0]], DELTA).state_labels == ["leg"]


def test_path_angles_are_unwrapped_where_the_path_turns_past_south():
    # Leg 0 heads 174° (south-south-east... west of south), leg 1 heads 191° (past south).
    points = [[0, 0], [-100, 10], [-200, -10]]
    los = los_guidance(points, DELTA)
    on_leg1 = los.output(0.0, [1.0], [-150.0, 0.0])
    assert on_leg1[2] == 1.0 and on_leg1[1] == pytest.approx(0.0, abs=1e-12)
    np.testing.assert_allclose(on_leg1[0], 2 * np.pi + np.arctan2(-20.0, -100.0), rtol=1e-14)
    # initial_heading picks the branch within pi of the vehicle's heading.
    shifted = los_guidance(points, DELTA, initial_heading=-np.pi)
    np.testing.assert_allclose(shifted.output(0.0, [1.0], [-150.0, 0.0])[0],
                               np.arctan2(-20.0, -100.0), rtol=1e-14)


def test_linearization_on_a_leg_matches_the_derivatives_by_hand():
    angle, kappa, y_int, rate = np.deg2rad(30.0), 0.4, 2.0, 1.0
    start = np.array([5.0, -3.0])
    end = start + 300 * np.array([np.cos(angle), np.sin(angle)])
    ilos = los_guidance([start, end], DELTA, integral_gain=kappa)
    # A point 100 m along the leg and 6 m to starboard.
    along, y_e = 100.0, 6.0
    position = start + along * np.array([np.cos(angle), np.sin(angle)]) \
        + y_e * np.array([-np.sin(angle), np.cos(angle)])
    lin = ct.linearize(ilos, [0.0, y_int], position)
    e = y_e + kappa * y_int
    slope = 1.0 / (DELTA * (1.0 + (e / DELTA) ** 2))  # d atan(e / Delta) / de
    # psi_d = pi_h - atan(e / Delta), e = y_e + kappa y_int, y_e = -dx sin + dy cos.
    np.testing.assert_allclose(lin.D[0], [np.sin(angle) * slope, -np.cos(angle) * slope],
                               rtol=1e-5)
    np.testing.assert_allclose(lin.C[0], [0.0, -kappa * slope], rtol=1e-5, atol=1e-9)
    np.testing.assert_allclose(lin.D[1], [-np.sin(angle), np.cos(angle)], rtol=1e-6)
    # y_int' = Delta y_e / (Delta^2 + e^2).
    denominator = DELTA**2 + e**2
    d_dy_e = DELTA / denominator - 2 * DELTA * y_e * e / denominator**2
    d_dy_int = -2 * DELTA * y_e * e * kappa / denominator**2
    np.testing.assert_allclose(lin.A, [[-rate, 0.0], [0.0, d_dy_int]], rtol=1e-5, atol=1e-9)
    np.testing.assert_allclose(lin.B[1], [-np.sin(angle) * d_dy_e, np.cos(angle) * d_dy_e],
                               rtol=1e-5)
    np.testing.assert_allclose(lin.B[0], [0.0, 0.0], atol=1e-9)


# -- switching ------------------------------------------------------------------


def test_the_active_leg_switches_exactly_at_the_switching_radius():
    los = los_guidance([[0, 0], [100, 0], [100, 100]], DELTA, switch_radius=RADIUS)
    outside, inside = 100.0 - RADIUS - 1e-9, 100.0 - RADIUS + 1e-9
    assert los.output(0.0, [0.0], [outside, 2.0])[2] == 0.0
    assert los.output(0.0, [0.0], [inside, 2.0])[2] == 1.0
    # The state follows at switch_rate; on the active leg it is at rest.
    np.testing.assert_allclose(los.dynamics(0.0, [0.0], [inside, 2.0]), [1.0])
    np.testing.assert_allclose(los.dynamics(0.0, [1.0], [inside, 2.0]), [0.0])


def test_a_switch_holds_once_the_state_has_moved_and_the_last_leg_is_kept():
    los = los_guidance([[0, 0], [100, 0], [100, 100]], DELTA)
    back = [80.0, 0.0]  # along-track distance to go 20 m > the radius
    assert los.output(0.0, [0.05], back)[2] == 0.0  # not yet committed: reverts
    assert los.output(0.0, [0.2], back)[2] == 1.0  # committed
    assert los.output(0.0, [0.6], back)[2] == 1.0  # rounded to leg 1
    # Past the last waypoint the last leg's line is followed.
    beyond = los.output(0.0, [1.0], [90.0, 300.0])
    assert beyond[2] == 1.0 and beyond[1] == pytest.approx(10.0)
    np.testing.assert_allclose(los.dynamics(0.0, [1.0], [90.0, 300.0]), [0.0])


def test_lawnmower_legs_switch_in_order_at_the_switching_radius():
    points = lawnmower(legs=4, length=200.0, spacing=50.0, depth=15.0)
    los = los_guidance(points, DELTA, switch_radius=RADIUS)
    dt = 0.2
    loop, resp = _fly(_vehicle(), los, np.arange(0.0, 700.0, dt))
    leg, x, y = (resp.outputs[k] for k in ("leg", "x", "y"))
    switches = np.flatnonzero(np.diff(leg)) + 1
    np.testing.assert_array_equal(leg[switches], np.arange(1, len(points) - 1))
    for i in switches:
        k = int(leg[i - 1])
        direction = (points[k + 1, :2] - points[k, :2]) / np.hypot(*(points[k + 1, :2]
                                                                     - points[k, :2]))
        length = np.hypot(*(points[k + 1, :2] - points[k, :2]))

        def to_go(j, k=k, direction=direction, length=length):
            return length - (np.array([x[j], y[j]]) - points[k, :2]) @ direction

        # Exact switch: the last sample before is outside the radius, the first after inside,
        # both within one sample's travel.
        assert RADIUS < to_go(i - 1) <= RADIUS + U * dt + 1e-9
        assert RADIUS - U * dt < to_go(i) < RADIUS
        # The state passes the half-way point ln(2) / switch_rate after the switch.
        state = resp.states[loop.state_labels.index("los_leg")]
        half = np.argmax((np.arange(leg.size) >= i) & (state > leg[i] - 0.5))
        assert resp.time[half] - resp.time[i] == pytest.approx(np.log(2.0), abs=dt)
    assert leg[-1] == len(points) - 2


def test_under_forward_euler_the_state_lands_on_the_next_leg_when_h_rate_is_one():
    los = los_guidance([[0, 0], [100, 0], [100, 100], [200, 100]], DELTA)
    block = block_of(los)

    def euler(h, steps, position):
        leg, history = 0.0, []
        for _ in range(steps):
            leg = leg + h * block.update(0.0, [leg], position, dict(block.params))[0]
            history.append(float(block.output(0.0, [leg], position, dict(block.params))[2]))
        return leg, history

    inside = [97.0, 0.0]  # within the radius of leg 0's end, far from leg 1's
    leg, history = euler(1.0, 5, inside)  # h * switch_rate = 1: deadbeat
    assert leg == 1.0 and history == [1.0] * 5
    leg, history = euler(0.5, 20, inside)  # h * switch_rate < 1: monotone
    assert history == [1.0] * 20 and leg == pytest.approx(1.0, abs=1e-5) and leg <= 1.0
    leg, history = euler(1.3, 3, inside)  # beyond the admissible period: skips a leg
    assert history[-1] == 2.0


# -- LOS and ILOS in a current ----------------------------------------------------


@pytest.mark.parametrize("current_across", [0.3, -0.5])
def test_los_in_a_cross_current_settles_at_the_closed_form_offset(current_across):
    los = los_guidance(LINE, DELTA)
    loop, resp = _fly(_vehicle((0.2, current_across)), los, np.arange(0.0, 400.0, 0.5))
    expected = DELTA * current_across / np.sqrt(U**2 - current_across**2)
    np.testing.assert_allclose(resp.outputs["y_e"][-1], expected, rtol=0.01)


def test_ilos_in_a_cross_current_drives_the_offset_to_zero():
    kappa, current_across = 1.0, 0.3
    ilos = los_guidance(LINE, DELTA, integral_gain=kappa)
    loop, resp = _fly(_vehicle((0.2, current_across)), ilos, np.arange(0.0, 600.0, 0.5))
    offset = DELTA * current_across / np.sqrt(U**2 - current_across**2)
    assert abs(resp.outputs["y_e"][-1]) < 1e-3 * offset
    # At rest kappa y_int = Delta tan(asin(V / U)): the LOS offset, now in the integral.
    np.testing.assert_allclose(kappa * _final(loop, resp)["los_y_int"], offset, rtol=1e-3)


def test_los_depth_output_is_the_path_depth_along_the_leg():
    los = los_guidance([[0, 0, 10], [100, 0, 20], [100, 50, 20]], DELTA, depth=True)
    assert los.output_labels == ["psi_d", "y_e", "leg", "z_d"]
    # 30 m along the descending leg (10 m over 100 m), 2 m off it: 10 + 0.3 * 10.
    np.testing.assert_allclose(los.output(0.0, [0.0], [30.0, 2.0])[3], 13.0, rtol=1e-14)
    # Before the leg's start and on the level leg: the waypoints' depths.
    np.testing.assert_allclose(los.output(0.0, [0.0], [-20.0, 0.0])[3], 10.0, rtol=1e-14)
    np.testing.assert_allclose(los.output(0.0, [1.0], [100.0, 30.0])[3], 20.0, rtol=1e-14)
    with pytest.raises(ValueError, match=r"depth=True needs waypoints of shape \(n, 3\)"):
        los_guidance([[0, 0], [100, 0]], DELTA, depth=True)
    with pytest.raises(TypeError, match="depth must be True or False, got 1"):
        los_guidance([[0, 0, 1], [100, 0, 1]], DELTA, depth=1)


def test_earth_frame_integral_is_the_path_one_on_a_leg_and_turns_with_the_path():
    points = [[0.0, 0.0], [300.0, 0.0], [300.0, 50.0], [0.0, 50.0]]  # north, east, south
    kappa = 0.4
    path = los_guidance(points, DELTA, integral_gain=kappa)
    earth = los_guidance(points, DELTA, integral_gain=kappa, integral_frame="earth")
    assert earth.state_labels == ["leg", "w_n", "w_e"]
    # On leg 0 (north, starboard normal east) y_int is w_e: the same outputs and rates.
    position = [40.0, 3.0]
    np.testing.assert_allclose(earth.output(0.0, [0.0, 7.0, 2.0], position),
                               path.output(0.0, [0.0, 2.0], position), rtol=1e-14)
    rate = path.dynamics(0.0, [0.0, 2.0], position)
    np.testing.assert_allclose(earth.dynamics(0.0, [0.0, 7.0, 2.0], position),
                               [rate[0], 0.0, rate[1]], rtol=1e-14, atol=0.0)
    # On leg 2 (south, normal west) the same vector gives y_int = -w_e: what an east current
    # needs there, kappa y_int = -Delta V / sqrt(U^2 - V^2), is the leg-0 value turned.
    psi_d = earth.output(0.0, [2.0, 7.0, 2.0], [150.0, 50.0])[0]
    np.testing.assert_allclose(psi_d, np.pi - np.arctan(kappa * -2.0 / DELTA), rtol=1e-14)
    # Flown in an east current, the earth-frame integral settles on the north leg and the
    # south leg then starts compensated: its largest cross-track error after the turn is
    # smaller than the path frame's, which has to reverse its integral.
    current = 0.3
    worst = {}
    for frame in ("path", "earth"):
        guide = los_guidance(points, DELTA, integral_gain=kappa, integral_frame=frame)
        loop, resp = _fly(_vehicle((0.0, current)), guide, np.arange(0.0, 450.0, 0.5))
        on_last = (resp.outputs["leg"] == 2) & (resp.time > resp.time[
            np.argmax(resp.outputs["leg"] == 2)] + 40.0)
        worst[frame] = np.max(np.abs(resp.outputs["y_e"][on_last]))
    assert worst["earth"] < 0.2 * worst["path"]
    with pytest.raises(ValueError, match="integral_frame must be 'path' or 'earth', got 'ned'"):
        los_guidance(points, DELTA, integral_gain=kappa, integral_frame="ned")


# -- ALOS ---------------------------------------------------------------------------


def test_alos_errors_and_commands_on_a_sloped_leg_by_hand():
    start, end = np.array([0.0, 0.0, 0.0]), np.array([100.0, 0.0, 10.0])  # descending north
    alos = alos_guidance([start, end, [100.0, 100.0, 10.0]], DELTA, vertical_lookahead=10.0)
    point = np.array([50.0, 4.0, 7.0])
    out = dict(zip(alos.output_labels, alos.output(0.0, np.zeros(5), point), strict=True))
    # z_d: the depth of the point's orthogonal projection on the 3-D leg.
    d = end - start
    projection = start + (point - start) @ d / (d @ d) * d
    np.testing.assert_allclose(out["z_d"], projection[2], rtol=1e-13)
    pitch = -np.arctan(10.0 / 100.0)  # pi_v < 0: the leg descends, nose down
    # The vehicle lies z_e along the leg's "down" normal from its projection.
    np.testing.assert_allclose(out["z_e"], (point[2] - projection[2]) / np.cos(pitch),
                               rtol=1e-13)
    assert out["z_e"] > 0  # below the path...
    np.testing.assert_allclose(out["theta_d"], pitch + np.arctan(out["z_e"] / 10.0),
                               rtol=1e-13)  # ...pitch up from the path's angle
    np.testing.assert_allclose(out["y_e"], 4.0, rtol=1e-13)
    assert out["psi_d"] == 0.0 and out["r_d"] == 0.0 and out["leg"] == 0.0  # observer states
    # psi_ref = pi_h - beta_hat - atan(y_e / Delta_h) drives the observer.
    beta, gain = 0.05, 0.5
    lag = 1.0 / (gain + 2 * np.sqrt(gain) + 1)
    dx = alos.dynamics(0.0, [0.0, beta, 0.0, 0.0, 0.0], point)
    psi_ref = -beta - np.arctan(4.0 / DELTA)
    np.testing.assert_allclose(dx[3], gain * psi_ref, rtol=1e-13)
    np.testing.assert_allclose(dx[4], gain * psi_ref / lag, rtol=1e-13)
    np.testing.assert_allclose(dx[1], 0.001 * DELTA * 4.0 / np.hypot(DELTA, 4.0), rtol=1e-13)
    np.testing.assert_allclose(dx[2], 0.001 * 10.0 * out["z_e"] / np.hypot(10.0, out["z_e"]),
                               rtol=1e-13)


def test_alos_observer_has_a_double_pole_at_minus_omega_n():
    gain = 0.5
    alos = alos_guidance(LINE, DELTA, observer_gain=gain)
    lin = ct.linearize(alos, np.zeros(5), [100.0, 0.0, 10.0])
    observer = lin.A[3:, 3:]  # psi_d, r_d
    omega = gain + np.sqrt(gain)
    np.testing.assert_allclose(np.poly(observer), [1.0, 2 * omega, omega**2], rtol=1e-6)
    # r_d is the rate: psi_d' = T_f r_d + K_f (psi_ref - psi_d), the feedback of r_d is T_f.
    np.testing.assert_allclose(observer[0, 1], 1 / (1 + np.sqrt(gain)) ** 2, rtol=1e-6)


def test_alos_estimates_the_crab_angles_of_a_constant_current():
    current = (0.2, 0.3, 0.1)  # north, east (across the leg), down [m/s]
    alos = alos_guidance(LINE, DELTA)
    loop, resp = _fly(_vehicle3(current), alos, np.arange(0.0, 1500.0, 0.5),
                      x0={"veh_z": 10.0})
    final = _final(loop, resp)
    # Vertical: z' = -U sin(theta) + w_c = 0 on the level leg, so alpha_hat -> asin(w_c / U);
    # horizontal: U cos(theta) sin(psi - pi_h) + V_across = 0, psi = -beta_hat at y_e = 0.
    alpha = np.arcsin(current[2] / U)
    speed_h = np.sqrt(U**2 - current[2] ** 2)
    beta = np.arctan(current[1] / np.sqrt(speed_h**2 - current[1] ** 2))  # asin(V / U_h)
    np.testing.assert_allclose(final["alos_alpha_hat"], alpha, rtol=1e-4)
    np.testing.assert_allclose(final["alos_beta_hat"], beta, rtol=1e-4)
    assert abs(resp.outputs["y_e"][-1]) < 1e-3 and abs(resp.outputs["z_e"][-1]) < 1e-3
    np.testing.assert_allclose(final["alos_psi_d"], -beta, rtol=1e-4)


def test_alos_lawnmower_switches_in_order():
    points = lawnmower(legs=3, length=150.0, spacing=40.0, depth=15.0)
    alos = alos_guidance(points, DELTA)
    loop, resp = _fly(_vehicle3(), alos, np.arange(0.0, 500.0, 0.2), x0={"veh_z": 15.0})
    leg = resp.outputs["leg"]
    np.testing.assert_array_equal(np.unique(leg), np.arange(len(points) - 1))
    assert np.all(np.diff(leg) >= 0)
    np.testing.assert_allclose(resp.outputs["z_d"], 15.0)


def test_alos_projection_stops_the_estimate_beyond_the_bound():
    alos = alos_guidance(LINE, DELTA, max_crab=0.1)
    outward = alos.dynamics(0.0, [0.0, 0.2, 0.0, 0.0, 0.0], [100.0, 5.0, 10.0])
    inward = alos.dynamics(0.0, [0.0, 0.2, 0.0, 0.0, 0.0], [100.0, -5.0, 10.0])
    assert outward[1] == 0.0 and inward[1] < 0.0


# -- traced, batched ---------------------------------------------------------------


def _points(system, rng, count):
    """States and inputs spread over the lawnmower, with leg states near switches."""
    legs = rng.choice([0.0, 0.05, 0.2, 0.6, 1.0, 2.0, 3.0, 6.0], count)
    states = [legs] + [rng.normal(0, 0.3, count) for _ in system.state_labels[1:]]
    inputs = [rng.uniform(-10, 210, count), rng.uniform(-10, 160, count)]
    if system.ninputs == 3:
        inputs.append(rng.uniform(10, 20, count))
    return np.array(states), np.array(inputs)


@pytest.mark.parametrize("build", [
    lambda w: los_guidance(w[:, :2], DELTA),
    lambda w: los_guidance(w, DELTA, integral_gain=0.3),
    lambda w: alos_guidance(w, DELTA, gains=(0.01, 0.02)),
], ids=["los", "ilos", "alos"])
def test_traced_and_batched_equations_equal_the_numpy_ones(build):
    system = build(lawnmower())
    block = block_of(system)
    functions = trace_block(block).functions()
    params = dict(block.params)
    vector = np.array([params[k] for k in block.params])
    states, inputs = _points(system, np.random.default_rng(21), 200)
    batch_dx = block.update(0.0, list(states), list(inputs), params)
    batch_y = block.output(0.0, list(states), list(inputs), params)
    for i in range(states.shape[1]):
        dx = np.asarray(system.dynamics(0.0, states[:, i], inputs[:, i]))
        y = np.asarray(system.output(0.0, states[:, i], inputs[:, i]))
        traced_dx, traced_y = np.empty(system.nstates), np.empty(system.noutputs)
        functions["update"](0.0, states[:, i], inputs[:, i], vector, traced_dx)
        functions["output"](0.0, states[:, i], inputs[:, i], vector, traced_y)
        np.testing.assert_allclose(traced_dx, dx, rtol=1e-13, atol=1e-15)
        np.testing.assert_allclose(traced_y, y, rtol=1e-13, atol=1e-15)
        np.testing.assert_allclose([v[i] for v in batch_dx], dx, rtol=1e-13, atol=1e-15)
        np.testing.assert_allclose([v[i] for v in batch_y], y, rtol=1e-13, atol=1e-15)
    assert {0.0, 1.0, 6.0} <= set(np.asarray(batch_y[-1]))  # several legs active


def test_a_batch_of_lookaheads_as_parameter_arrays():
    los = block_of(los_guidance([[0, 0], [100, 0]], DELTA))
    lookahead = np.array([5.0, 10.0, 20.0])
    psi_d = los.output(0.0, [np.zeros(3)], [np.full(3, 50.0), np.full(3, 2.0)],
                       {**los.params, "los_lookahead": lookahead})[0]
    np.testing.assert_allclose(psi_d, -np.arctan(2.0 / lookahead), rtol=1e-14)


# -- waypoints ------------------------------------------------------------------------


def test_lawnmower_alternates_and_rotates():
    np.testing.assert_allclose(lawnmower(legs=1, length=10.0, depth=3.0),
                               [[0, 0, 3], [10, 0, 3]])
    east = lawnmower(legs=2, length=100.0, spacing=-20.0, depth=5.0, start=(10.0, 20.0),
                     heading=np.pi / 2)
    # Legs east, the crossing to port of east (north), then back west.
    np.testing.assert_allclose(east, [[10, 20, 5], [10, 120, 5], [30, 120, 5], [30, 20, 5]],
                               atol=1e-12)


def test_read_waypoints_with_and_without_header(tmp_path):
    with_header = tmp_path / "a.csv"
    with_header.write_text("north, east, depth\n# a comment\n0, 0, 10\n\n100, 0, 12\n")
    np.testing.assert_array_equal(read_waypoints(with_header), [[0, 0, 10], [100, 0, 12]])
    bare = tmp_path / "b.csv"
    bare.write_text("0,0\n50,50\n")
    np.testing.assert_array_equal(read_waypoints(str(bare)), [[0, 0], [50, 50]])


def test_read_waypoints_errors_name_the_file_and_line(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("north,east,depth\n0,0,10\n100,x,10\n")
    with pytest.raises(ValueError, match=r"bad\.csv, line 3: 'x' is not a number"):
        read_waypoints(bad)
    ragged = tmp_path / "ragged.csv"
    ragged.write_text("0,0,10\n100,0\n")
    with pytest.raises(ValueError, match=r"ragged\.csv, line 2: 2 columns, expected 3"):
        read_waypoints(ragged)
    single = tmp_path / "single.csv"
    single.write_text("0,0,10\n")
    with pytest.raises(ValueError, match=r"single\.csv: 1 waypoint"):
        read_waypoints(single)
    repeated = tmp_path / "repeated.csv"
    repeated.write_text("0,0,10\n0,0,20\n")
    with pytest.raises(ValueError, match=r"waypoints in .*repeated\.csv\[0\] and"):
        read_waypoints(repeated)
    with pytest.raises(FileNotFoundError):
        read_waypoints(tmp_path / "missing.csv")
    with pytest.raises(TypeError, match="path must be a str"):
        read_waypoints(3)


# -- argument errors ---------------------------------------------------------------------


@pytest.mark.parametrize("kwargs, error, match", [
    ({"waypoints": [[0, 0]]}, ValueError, r"waypoints must have shape \(n, 2 or 3\) with n >= 2"),
    ({"waypoints": [0, 1, 2]}, ValueError, r"waypoints must have shape"),
    ({"waypoints": [["a", 0], [1, 1]]}, TypeError, "waypoints must be an array of numbers"),
    ({"waypoints": [[0, 0], [np.nan, 1]]}, ValueError,
     r"waypoints must be finite; waypoints\[1\]"),
    ({"waypoints": [[0, 0], [10, 0], [10, 0]]}, ValueError,
     r"waypoints\[1\] and waypoints\[2\] are both at \[10.0, 0.0\]"),
    ({"lookahead": 0.0}, ValueError, "lookahead must be > 0"),
    ({"lookahead": "20"}, TypeError, "lookahead must be a real number"),
    ({"integral_gain": -1.0}, ValueError, "integral_gain must be >= 0"),
    ({"switch_radius": 0.0}, ValueError, "switch_radius must be > 0"),
    ({"switch_radius": 10.0}, ValueError, r"smaller than every leg's length; leg 1 .* 10 m long"),
    ({"switch_rate": -1.0}, ValueError, "switch_rate must be > 0"),
    ({"initial_heading": np.inf}, ValueError, "initial_heading must be finite"),
    ({"name": ""}, TypeError, "name must be a non-empty str"),
])
def test_los_guidance_rejects_bad_arguments(kwargs, error, match):
    arguments = {"waypoints": [[0, 0], [100, 0], [100, 10]], "lookahead": DELTA, **kwargs}
    with pytest.raises(error, match=match):
        los_guidance(**arguments)


@pytest.mark.parametrize("kwargs, error, match", [
    ({"waypoints": [[0, 0], [100, 0]]}, ValueError, r"waypoints must have shape \(n, 3\)"),
    ({"waypoints": [[0, 0, 0], [0, 0, 50]]}, ValueError, "must differ in north or east"),
    ({"gains": 0.1}, TypeError, r"gains must be a pair \(gamma_h, gamma_v\)"),
    ({"gains": (0.1, -0.1)}, ValueError, r"gains\[1\] \(gamma_v\) must be >= 0"),
    ({"vertical_lookahead": -5.0}, ValueError, "vertical_lookahead must be > 0"),
    ({"observer_gain": 0.0}, ValueError, "observer_gain must be > 0"),
    ({"max_crab": 0.0}, ValueError, "max_crab must be > 0"),
    ({"switch_radius": 200.0}, ValueError, "smaller than every leg's length; leg 0"),
])
def test_alos_guidance_rejects_bad_arguments(kwargs, error, match):
    arguments = {"waypoints": [[0, 0, 5], [100, 0, 5], [100, 100, 5]], "lookahead": DELTA,
                 **kwargs}
    with pytest.raises(error, match=match):
        alos_guidance(**arguments)


@pytest.mark.parametrize("kwargs, error, match", [
    ({"legs": 0}, ValueError, "legs must be >= 1"),
    ({"legs": 2.0}, TypeError, "legs must be an int"),
    ({"length": -1.0}, ValueError, "length must be > 0"),
    ({"spacing": 0.0}, ValueError, "spacing must be nonzero"),
    ({"depth": np.nan}, ValueError, "depth must be finite"),
    ({"start": (0.0,)}, TypeError, r"start must be a pair \(north, east\)"),
    ({"heading": "north"}, TypeError, "heading must be a real number"),
])
def test_lawnmower_rejects_bad_arguments(kwargs, error, match):
    with pytest.raises(error, match=match):
        lawnmower(**kwargs)
