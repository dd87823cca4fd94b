"""Ocean currents (issue 21, item 1): the current, its Gauss–Markov speed, and both plants.

Closed forms throughout: a straight run drifts by the current's velocity times
the time; the velocities relative to the water, and so the attitude and
heading, follow the same equations with or without a current; the
Gauss–Markov series has the stationary mean, std and one-step correlation it
states, within tolerances derived from the process itself.
"""

import dataclasses
import pickle

import control as ct
import numpy as np
import pytest

from auv_control import (
    OceanCurrent,
    Remus6DOFParameters,
    RemusParameters,
    batch_derivatives,
    block_of,
    current_ned,
    ocean_current,
    plane_kinematics,
    remus6dof_derivatives,
    remus6dof_plant,
    remus6dof_trim,
    remus_steering_plant,
    rudder_actuator,
    simulate,
    simulate_batch,
    smc_controller,
    trace_block,
)
from auv_control.vehicles.remus6dof import STATES as STATES_6DOF

R = RemusParameters.prestero()
P6 = Remus6DOFParameters.prestero()
TIGHT = {"rtol": 1e-10, "atol": 1e-12}
#: Standard errors a statistic may be off by: a false failure has probability < 1e-6.
Z = 5.0


# --- the current itself ------------------------------------------------------------------


def test_ned_velocity_and_params_of_the_convention():
    # Toward east (+pi/2, clockwise from north), sinking at 0.1 m/s.
    c = ocean_current(0.5, np.pi / 2, vertical=0.1)
    np.testing.assert_allclose(c.velocity_ned, (0.0, 0.5, 0.1), atol=1e-15)
    assert c.params() == {"V_c": 0.5, "beta_c": np.pi / 2, "w_c": 0.1}
    assert not c.varying and c.time_constant is None and c.sigma == 0.0
    # MSS's REMUS mission current: 0.5 m/s toward 150° (south-south-east).
    north, east, down = ocean_current(0.5, np.radians(150.0)).velocity_ned
    assert north == pytest.approx(-0.5 * np.sqrt(3) / 2) and east == pytest.approx(0.25)
    assert down == 0.0
    # Array equations: one entry per run.
    V, beta = np.array([0.0, 0.2, 0.4]), np.array([0.0, np.pi, -np.pi / 2])
    n, e, d = current_ned(V, beta, 0.05)
    np.testing.assert_allclose(n, [0.0, -0.2, 0.0], atol=1e-15)
    np.testing.assert_allclose(e, [0.0, 0.0, -0.4], atol=1e-15)
    assert d == 0.05


def test_current_is_frozen_and_rebuilt_the_same():
    c = ocean_current(0.5, 1.0, time_constant=30.0, sigma=0.05, seed=7)
    with pytest.raises(dataclasses.FrozenInstanceError):
        c.speed = 1.0
    assert OceanCurrent(0.5, 1.0, 0.0, 30.0, 0.05, 7) == c
    assert pickle.loads(pickle.dumps(c)) == c


def test_plane_kinematics_closed_form_and_batch():
    rng = np.random.default_rng(5)
    psi, u, v, V, beta = (rng.uniform(-4, 4, 7), rng.uniform(0.5, 2, 7), rng.normal(0, .2, 7),
                          rng.uniform(0, 1, 7), rng.uniform(-4, 4, 7))
    x_dot, y_dot = plane_kinematics(psi, u, v, V, beta)
    for k in range(7):  # one vehicle at a time, by the rotation matrix
        rot = np.array([[np.cos(psi[k]), -np.sin(psi[k])], [np.sin(psi[k]), np.cos(psi[k])]])
        ground = rot @ [u[k], v[k]] + V[k] * np.array([np.cos(beta[k]), np.sin(beta[k])])
        np.testing.assert_allclose([x_dot[k], y_dot[k]], ground, rtol=0, atol=1e-14)
    # Still water by default.
    assert plane_kinematics(0.0, 1.5, 0.0) == (1.5, 0.0)


# --- Gauss–Markov speed --------------------------------------------------------------------


def test_speed_series_is_reproducible_for_a_seed():
    t = np.linspace(0.0, 100.0, 1001)
    a = ocean_current(0.5, 0.0, time_constant=20.0, sigma=0.05, seed=11)
    b = ocean_current(0.5, 0.0, time_constant=20.0, sigma=0.05, seed=11)
    np.testing.assert_array_equal(a.speed_series(t), b.speed_series(t))
    np.testing.assert_array_equal(a.speed_series(t), a.speed_series(t))
    other = ocean_current(0.5, 0.0, time_constant=20.0, sigma=0.05, seed=12)
    assert not np.array_equal(a.speed_series(t), other.speed_series(t))
    # seed=None draws one seed, kept: the same object always gives the same series.
    drawn = ocean_current(0.5, 0.0, time_constant=20.0, sigma=0.05)
    assert isinstance(drawn.seed, int) and drawn.seed >= 0
    np.testing.assert_array_equal(drawn.speed_series(t), drawn.speed_series(t))
    again = ocean_current(0.5, 0.0, time_constant=20.0, sigma=0.05, seed=drawn.seed)
    np.testing.assert_array_equal(drawn.speed_series(t), again.speed_series(t))
    # A constant current is its speed everywhere, whatever the seed.
    np.testing.assert_array_equal(ocean_current(0.3, 1.0).speed_series(t), np.full(t.size, 0.3))


def test_speed_series_mean_std_and_one_step_correlation():
    # Stationary AR(1) x_k with a = exp(-h/T), n samples (Priestley 1981, sec. 5.3):
    #   Var(mean) ~= sigma² (1 + a) / (n (1 - a)),
    #   Var(s²)   ~= 2 sigma⁴ (1 + a²) / (n (1 - a²)), so sd(s) ~= sd(s²) / (2 sigma),
    #   Var(r_1)  ~= (1 - a²) / n (Bartlett's formula for the lag-1 autocorrelation).
    mean, sigma, T, h, n = 0.5, 0.05, 20.0, 1.0, 100_000
    c = ocean_current(mean, 0.3, time_constant=T, sigma=sigma, seed=2024)
    V = c.speed_series(np.arange(n) * h)
    assert V.min() > 0  # 10 sigma above 0: no sample clipped
    a = np.exp(-h / T)
    se_mean = sigma * np.sqrt((1 + a) / (n * (1 - a)))
    se_std = np.sqrt(2 * (1 + a**2) / (n * (1 - a**2))) * sigma / 2
    se_r1 = np.sqrt((1 - a**2) / n)
    assert abs(V.mean() - mean) < Z * se_mean
    assert abs(V.std() - sigma) < Z * se_std
    dev = V - V.mean()
    r1 = np.dot(dev[:-1], dev[1:]) / np.dot(dev, dev)
    assert abs(r1 - a) < Z * se_r1


def test_speed_series_starts_stationary_and_steps_exactly_on_uneven_times():
    # Across independent seeds: V_0 ~ N(mean, sigma²), and corr(V_0, V_k) = exp(-t_k / T)
    # for uneven steps (the exact discretisation, no Euler step). sd of a sample
    # correlation rho over m pairs ~= (1 - rho²) / sqrt(m); of a sample std sigma/sqrt(2m).
    mean, sigma, T, m = 0.4, 0.1, 10.0, 4000
    t = np.array([0.0, 0.3, 2.0, 7.5, 20.0])
    V = np.array([ocean_current(mean, 0.0, time_constant=T, sigma=sigma, seed=s)
                  .speed_series(t) for s in range(m)])
    assert abs(V[:, 0].mean() - mean) < Z * sigma / np.sqrt(m)
    assert abs(V[:, 0].std() - sigma) < Z * sigma / np.sqrt(2 * m)
    for k in range(1, t.size):
        rho = np.exp(-t[k] / T)
        assert abs(np.corrcoef(V[:, 0], V[:, k])[0, 1] - rho) < Z * (1 - rho**2) / np.sqrt(m)
        assert abs(V[:, k].std() - sigma) < Z * sigma / np.sqrt(2 * m)


def test_clipping_at_zero_does_not_feed_back():
    t = np.arange(0.0, 2000.0, 1.0)
    low = ocean_current(0.02, 0.0, time_constant=30.0, sigma=0.05, seed=9).speed_series(t)
    high = ocean_current(10.0, 0.0, time_constant=30.0, sigma=0.05, seed=9).speed_series(t)
    assert low.min() == 0.0 and np.mean(low == 0.0) > 0.1  # often clipped
    # The same process shifted by the mean, then clipped: the clipping changes no later sample.
    np.testing.assert_allclose(low, np.maximum(high - 10.0 + 0.02, 0.0), rtol=0, atol=1e-14)


# --- argument errors ---------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"speed": "0.5"}, TypeError, r"speed must be a real number, got '0.5' of type str"),
        ({"speed": -0.1}, ValueError, r"speed must be >= 0, got -0.1"),
        ({"speed": np.nan}, ValueError, r"speed must be finite, got nan"),
        ({"direction": None}, TypeError, r"direction must be a real number, got None"),
        ({"direction": np.inf}, ValueError, r"direction must be finite, got inf"),
        ({"vertical": True}, TypeError, r"vertical must be a real number, got True of type bool"),
        ({"sigma": -0.05}, ValueError, r"sigma must be >= 0, got -0.05"),
        ({"sigma": 0.05}, ValueError,
         r"time_constant must be given \(a correlation time > 0 s\) when sigma > 0; "
         r"got time_constant=None with sigma=0.05"),
        ({"sigma": 0.05, "time_constant": 0.0}, ValueError, r"time_constant must be > 0, got 0.0"),
        ({"time_constant": "60"}, TypeError, r"time_constant must be a real number, got '60'"),
        ({"seed": -1}, ValueError, r"seed must be an int >= 0 or None, got -1"),
        ({"seed": 1.5}, TypeError, r"seed must be an int >= 0 or None, got 1.5"),
        ({"seed": True}, TypeError, r"seed must be an int >= 0 or None, got True"),
    ],
)
def test_ocean_current_argument_errors(kwargs, error, match):
    arguments = {"speed": 0.5, "direction": 0.0} | kwargs
    speed, direction = arguments.pop("speed"), arguments.pop("direction")
    with pytest.raises(error, match=match):
        ocean_current(speed, direction, **arguments)
    with pytest.raises(error, match=match):  # the class checks the same way
        OceanCurrent(speed, direction, **arguments)


@pytest.mark.parametrize(
    ("times", "error", "match"),
    [
        ([0.0], ValueError, r"times must be a 1-D array of at least 2 times, got shape \(1,\)"),
        ([0.0, 2.0, 1.0], ValueError,
         r"times must be strictly increasing; times\[1\] = 2.0 >= times\[2\] = 1.0"),
        ([0.0, np.nan], ValueError, r"times must hold finite times"),
        ("abc", TypeError, r"times must be an array of times \[s\], got 'abc'"),
    ],
)
def test_speed_series_argument_errors(times, error, match):
    gusty = ocean_current(0.5, 0.0, time_constant=30.0, sigma=0.05, seed=1)
    with pytest.raises(error, match=match):
        gusty.speed_series(times)
    with pytest.raises(error, match=match):  # checked for a constant current too
        ocean_current(0.5, 0.0).speed_series(times)


@pytest.mark.parametrize(
    ("build", "error", "match"),
    [
        (lambda: remus_steering_plant(current=ocean_current(0.3, 0.0), position=False),
         ValueError, r"position=False refuses a current: the current moves only the position"),
        (lambda: remus_steering_plant(current=0.3), TypeError,
         r"current must be an OceanCurrent \(from ocean_current\(\)\) or None for still "
         r"water, got float"),
        (lambda: remus_steering_plant(position="yes"), TypeError,
         r"position must be True, False or None, got 'yes'"),
        (lambda: remus_steering_plant(current=ocean_current(0.3, 0.0, vertical=0.1)),
         ValueError, r"current has a vertical component w_c = 0.1 m/s, which the steering "
         r"plane \(no depth state\) cannot carry"),
        (lambda: remus6dof_plant(current={"V_c": 0.3}), TypeError,
         r"current must be an OceanCurrent .* got dict"),
    ],
)
def test_plant_current_argument_errors(build, error, match):
    with pytest.raises(error, match=match):
        build()


def test_varying_6dof_plant_checks_its_current_input():
    plant = remus6dof_plant(current=ocean_current(0.3, 0.0, time_constant=30, sigma=0.05))
    x = np.zeros(12)
    x[0] = 1.5
    with pytest.raises(ValueError, match=r"input 'V_c' = nan is not finite; V_c must be a "
                                         r"finite current speed \[m/s\] \(at t = 2 s\)"):
        plant.dynamics(2.0, x, [0.0, 0.0, P6.X_prop, 0.0, np.nan])
    with pytest.raises(ValueError, match=r"input 'delta_r' = 1 rad .* outside the fin limit"):
        plant.dynamics(2.0, x, [1.0, 0.0, P6.X_prop, 0.0, 0.3])  # the plant's own checks stay


# --- the steering plane --------------------------------------------------------------------


def test_still_water_steering_plant_is_unchanged():
    for plant in (remus_steering_plant(), remus_steering_plant(position=False)):
        assert plant.state_labels == ["v", "r", "psi"] and plant.input_labels == ["delta", "d"]
        assert plant.params == R.as_dict() | {"u0": 1.5}
        assert block_of(plant).update is block_of(remus_steering_plant()).update
    positioned = remus_steering_plant(position=True)
    assert positioned.state_labels == ["v", "r", "psi", "x", "y"]
    assert positioned.params == R.as_dict() | {"u0": 1.5, "V_c": 0.0, "beta_c": 0.0}


@pytest.mark.parametrize(("psi0", "V_c", "beta_c"),
                         [(0.0, 0.3, np.pi / 2), (0.8, 0.5, np.radians(150.0)),
                          (-2.5, 0.2, -1.0), (1.2, 0.0, 0.0)])
def test_steering_plant_straight_run_drifts_with_the_current(psi0, V_c, beta_c):
    # Rudder at zero, v = r = 0: an equilibrium of the relative motion at any heading; the
    # ground track is the straight line (u0 cos psi + V_c cos beta, u0 sin psi + V_c sin beta) t.
    u0 = 1.7
    plant = remus_steering_plant(u0=u0, current=ocean_current(V_c, beta_c))
    t = np.linspace(0.0, 30.0, 61)
    run = simulate(plant, t, x0={"psi": psi0, "x": 3.0, "y": -4.0}, **TIGHT)
    np.testing.assert_allclose(run.states["x"], 3.0 + (u0 * np.cos(psi0)
                               + V_c * np.cos(beta_c)) * t, rtol=0, atol=1e-8)
    np.testing.assert_allclose(run.states["y"], -4.0 + (u0 * np.sin(psi0)
                               + V_c * np.sin(beta_c)) * t, rtol=0, atol=1e-8)
    np.testing.assert_array_equal(run.states["psi"], psi0)


def test_steering_dynamics_are_the_same_with_and_without_a_current():
    still = remus_steering_plant()
    current = ocean_current(0.4, np.radians(200.0))
    drifting = remus_steering_plant(current=current)
    rng = np.random.default_rng(3)
    for _ in range(20):  # the right-hand sides, point by point, to the bit
        x = rng.normal(scale=[0.2, 0.1, 2.0, 50.0, 50.0])
        u = rng.normal(scale=[0.2, 1.0])
        d5 = drifting.dynamics(0.0, x, u)
        np.testing.assert_array_equal(d5[:3], still.dynamics(0.0, x[:3], u))
        np.testing.assert_allclose(d5[3:], np.add(plane_kinematics(x[2], 1.5, x[0]),
                                                  current.velocity_ned[:2]), rtol=0, atol=1e-15)
    # A turn under a rudder step: v, r, psi as in still water; x, y displaced by V_c t.
    t = np.linspace(0.0, 20.0, 201)
    rudder = np.where(t > 2.0, np.radians(5.0), 0.0)
    a = simulate(remus_steering_plant(position=True), t, inputs={"delta": rudder}, **TIGHT)
    b = simulate(drifting, t, inputs={"delta": rudder}, **TIGHT)
    for k in ("v", "r", "psi"):
        np.testing.assert_allclose(b.states[k], a.states[k], rtol=0, atol=1e-9, err_msg=k)
    north, east, _ = current.velocity_ned
    np.testing.assert_allclose(b.states["x"], a.states["x"] + north * t, rtol=0, atol=1e-7)
    np.testing.assert_allclose(b.states["y"], a.states["y"] + east * t, rtol=0, atol=1e-7)


@pytest.mark.parametrize(("psi0", "v0"), [(0.0, 0.0), (0.9, 0.0), (-2.0, 0.05)])
def test_linearised_positioned_plant_has_the_kinematic_rows_by_hand(psi0, v0):
    # x' = u0 cos psi - v sin psi + V_c cos beta: d/dv = -sin psi, d/dpsi = -u0 sin psi - v cos psi
    # y' = u0 sin psi + v cos psi + V_c sin beta: d/dv = cos psi, d/dpsi = u0 cos psi - v sin psi
    # (the constant current drops out); no r, x, y or input in either row.
    u0 = 2.0
    plant = remus_steering_plant(u0=u0, current=ocean_current(0.4, 1.0))
    lin = ct.linearize(plant, [v0, 0.0, psi0, 10.0, -5.0], [0.0, 0.0], copy_names=True)
    s, c = np.sin(psi0), np.cos(psi0)
    np.testing.assert_allclose(lin.A[3:], [[-s, 0, -u0 * s - v0 * c, 0, 0],
                                           [c, 0, u0 * c - v0 * s, 0, 0]], rtol=0, atol=1e-5)
    np.testing.assert_array_equal(lin.B[3:], np.zeros((2, 2)))
    three = ct.linearize(remus_steering_plant(u0=u0), [v0, 0.0, psi0], [0.0, 0.0])
    np.testing.assert_allclose(lin.A[:3, :3], three.A, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(lin.A[:3, 3:], np.zeros((3, 2)))  # position feeds nothing
    assert lin.state_labels == ["v", "r", "psi", "x", "y"]


def test_varying_current_steering_plant_takes_the_speed_as_input():
    gusty = ocean_current(0.3, np.radians(60.0), time_constant=40.0, sigma=0.05, seed=8)
    plant = remus_steering_plant(current=gusty)
    assert plant.input_labels == ["delta", "d", "V_c"]
    assert "V_c" not in plant.params and plant.params["beta_c"] == gusty.direction
    fixed = remus_steering_plant(current=ocean_current(0.37, gusty.direction))
    x, u = np.array([0.1, 0.02, 0.4, 1.0, 2.0]), [0.05, 0.3]
    np.testing.assert_array_equal(plant.dynamics(0.0, x, u + [0.37]), fixed.dynamics(0.0, x, u))
    # Inputs are interpolated linearly between samples: the drift is the trapezoid integral
    # (to the solver's accuracy across the input's kinks at the samples, about 3e-7 m).
    t = np.linspace(0.0, 60.0, 601)
    V = gusty.speed_series(t)
    run = simulate(plant, t, inputs={"V_c": V}, **TIGHT)
    drift = np.concatenate([[0.0], np.cumsum(np.diff(t) * (V[1:] + V[:-1]) / 2)])
    np.testing.assert_allclose(run.states["x"], 1.5 * t + np.cos(gusty.direction) * drift,
                               rtol=0, atol=1e-6)
    np.testing.assert_allclose(run.states["y"], np.sin(gusty.direction) * drift,
                               rtol=0, atol=1e-6)


def test_batch_of_heading_loops_varies_the_current_per_run():
    # Three runs of one positioned plant, the current set per run through params: the heading
    # response is the same in all (relative velocity), the track is shifted by V_c t.
    plant = remus_steering_plant(current=ocean_current(0.3, 0.0))
    t = np.linspace(0.0, 20.0, 101)
    V, beta = np.array([0.0, 0.3, 0.6]), np.array([0.0, 1.0, -2.0])
    res = simulate_batch(t, {"V_c": V, "beta_c": beta}, plant=plant, controller=smc_controller(R),
                         actuator=rudder_actuator(), psi_d=0.5, **TIGHT)
    for k in (1, 2):
        np.testing.assert_allclose(res.outputs["psi"][k], res.outputs["psi"][0], atol=1e-8)
        np.testing.assert_allclose(res.outputs["x"][k] - res.outputs["x"][0],
                                   V[k] * np.cos(beta[k]) * t, rtol=0, atol=1e-6)
        np.testing.assert_allclose(res.outputs["y"][k] - res.outputs["y"][0],
                                   V[k] * np.sin(beta[k]) * t, rtol=0, atol=1e-6)


# --- the 6-DOF plant -----------------------------------------------------------------------


def test_still_water_6dof_plant_has_the_current_parameters_at_zero():
    plant = remus6dof_plant()
    assert plant.params == P6.as_dict() | {"V_c": 0.0, "beta_c": 0.0, "w_c": 0.0}
    assert plant.input_labels == ["delta_r", "delta_s", "thrust", "d"]
    c = ocean_current(0.5, np.radians(150.0), vertical=0.1)
    assert remus6dof_plant(current=c).params == P6.as_dict() | c.params()


def _rotation(phi, theta, psi):
    """Body to NED, ZYX Euler angles: Rz(psi) Ry(theta) Rx(phi)."""
    cf, sf, ct_, st, cp, sp = (np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta),
                               np.cos(psi), np.sin(psi))
    Rz = np.array([[cp, -sp, 0], [sp, cp, 0], [0, 0, 1]])
    Ry = np.array([[ct_, 0, st], [0, 1, 0], [-st, 0, ct_]])
    Rx = np.array([[1, 0, 0], [0, cf, -sf], [0, sf, cf]])
    return Rz @ Ry @ Rx


def test_6dof_dynamics_are_the_same_with_and_without_a_current():
    still = remus6dof_plant()
    current = ocean_current(0.5, np.radians(150.0), vertical=0.1)
    drifting = remus6dof_plant(current=current)
    rng = np.random.default_rng(17)
    motion = [STATES_6DOF.index(s) for s in ("u", "v", "w", "p", "q", "r", "phi", "theta", "psi")]
    for _ in range(20):
        x = rng.normal(scale=0.3, size=12)
        x[0] += 1.5
        u = [*rng.uniform(-0.2, 0.2, size=2), P6.X_prop, rng.normal()]  # fins within 13.6°
        a, b = still.dynamics(0.0, x, u), drifting.dynamics(0.0, x, u)
        np.testing.assert_array_equal(b[motion], a[motion])
        ground = _rotation(x[9], x[10], x[11]) @ x[:3] + current.velocity_ned
        np.testing.assert_allclose(b[6:9], ground, rtol=0, atol=1e-14)
        # remus6dof_derivatives reads the current from its p too.
        np.testing.assert_array_equal(
            remus6dof_derivatives(x, u, P6.as_dict() | current.params()), b)


@pytest.mark.parametrize(("psi0", "V_c", "beta_c", "w_c"),
                         [(0.7, 0.4, np.radians(200.0), 0.05), (-1.5, 0.5, np.radians(150.0), 0.1),
                          (0.0, 0.3, 0.0, -0.02)])
def test_6dof_straight_run_from_trim_drifts_with_the_current(psi0, V_c, beta_c, w_c):
    # The still-water trim is the trim through the water; its ground velocity J(eta) nu (by the
    # rotation matrix), plus the current's, is the drift. 5 s: the trim is unstable in yaw and
    # pitch (DESIGN §11), and its residual (< 1e-8) grows no further than the tolerance.
    still = remus6dof_plant()
    op = remus6dof_trim(still, psi=psi0, z=5.0)
    x0 = np.array(op.states, dtype=float)
    ground = _rotation(*x0[9:12]) @ x0[:3]
    assert abs(ground[2]) < 1e-8  # level: the trim holds the depth
    current = ocean_current(V_c, beta_c, vertical=w_c)
    inputs = dict(zip(still.input_labels, op.inputs, strict=True))
    t = np.linspace(0.0, 5.0, 51)
    run = simulate(remus6dof_plant(current=current), t, x0=x0, inputs=inputs, max_step=0.05,
                   **TIGHT)
    velocity = ground + current.velocity_ned
    for k, name in enumerate(("x", "y", "z")):
        np.testing.assert_allclose(run.states[name], x0[6 + k] + velocity[k] * t,
                                   rtol=0, atol=1e-6, err_msg=name)
    ref = simulate(still, t, x0=x0, inputs=inputs, max_step=0.05, **TIGHT)
    for name in ("u", "v", "w", "p", "q", "r", "phi", "theta", "psi"):
        np.testing.assert_allclose(run.states[name], ref.states[name], rtol=0, atol=1e-10,
                                   err_msg=name)
        np.testing.assert_allclose(run.states[name], x0[STATES_6DOF.index(name)], rtol=0,
                                   atol=1e-6, err_msg=name)


def test_6dof_trim_in_a_current():
    # A horizontal current: the same trim through the water. A vertical one: the trim holds
    # the depth over ground, so the vehicle climbs through the water at w_c.
    still = remus6dof_trim(remus6dof_plant(), psi=0.4).states
    level = remus6dof_trim(remus6dof_plant(current=ocean_current(0.5, 2.0)), psi=0.4).states
    np.testing.assert_allclose(level, still, rtol=0, atol=1e-12)
    sinking = remus6dof_trim(remus6dof_plant(current=ocean_current(0.5, 2.0, vertical=0.1)),
                             psi=0.4).states
    relative = _rotation(*sinking[9:12]) @ sinking[:3]
    assert relative[2] == pytest.approx(-0.1, abs=1e-8)
    assert sinking[10] > 0 > still[10]  # nose up to climb, against the still-water trim's


def test_varying_current_6dof_plant_takes_the_speed_as_input():
    gusty = ocean_current(0.5, np.radians(150.0), vertical=0.1, time_constant=30.0, sigma=0.1,
                          seed=5)
    plant = remus6dof_plant(current=gusty)
    assert plant.input_labels == ["delta_r", "delta_s", "thrust", "d", "V_c"]
    assert "V_c" not in plant.params and plant.params["w_c"] == 0.1
    fixed = remus6dof_plant(current=ocean_current(0.42, gusty.direction, vertical=0.1))
    x = np.zeros(12)
    x[[0, 9, 10, 11]] = 1.5, 0.1, -0.05, 2.0
    u = [0.01, -0.02, P6.X_prop, 0.0]
    np.testing.assert_array_equal(plant.dynamics(0.0, x, u + [0.42]), fixed.dynamics(0.0, x, u))
    still = remus6dof_plant()
    op = remus6dof_trim(still)
    t = np.linspace(0.0, 5.0, 101)
    V = gusty.speed_series(t)
    inputs = dict(zip(still.input_labels, op.inputs, strict=True))
    run = simulate(plant, t, x0=op.states, inputs=inputs | {"V_c": V}, max_step=0.05, **TIGHT)
    ref = simulate(still, t, x0=op.states, inputs=inputs, max_step=0.05, **TIGHT)
    drift = np.concatenate([[0.0], np.cumsum(np.diff(t) * (V[1:] + V[:-1]) / 2)])  # trapezoid
    np.testing.assert_allclose(run.states["x"] - ref.states["x"],
                               np.cos(gusty.direction) * drift, rtol=0, atol=1e-6)
    np.testing.assert_allclose(run.states["y"] - ref.states["y"],
                               np.sin(gusty.direction) * drift, rtol=0, atol=1e-6)
    np.testing.assert_allclose(run.states["z"] - ref.states["z"], 0.1 * t, rtol=0, atol=1e-9)
    for name in ("u", "v", "w", "p", "q", "r", "phi", "theta", "psi"):
        np.testing.assert_allclose(run.states[name], ref.states[name], rtol=0, atol=1e-9,
                                   err_msg=name)


# --- array equations: batches, traces, pickles ------------------------------------------------


def _plants():
    gusty = ocean_current(0.3, 1.0, time_constant=30.0, sigma=0.05, seed=1)
    return {
        "plane": remus_steering_plant(current=ocean_current(0.3, 1.0)),
        "plane-varying": remus_steering_plant(current=gusty),
        "6dof": remus6dof_plant(current=ocean_current(0.3, 1.0, vertical=0.05)),
        "6dof-varying": remus6dof_plant(current=gusty),
    }


def _points(block, n, seed):
    """n random states and inputs of `block`, inside the 6-DOF's range and fin limits."""
    rng = np.random.default_rng(seed)
    x = rng.normal(scale=0.2, size=(len(block.states), n))
    x[0] += 1.5
    u = rng.normal(scale=0.05, size=(len(block.inputs), n))
    if "thrust" in block.inputs:
        u[block.inputs.index("thrust")] += P6.X_prop
    if "V_c" in block.inputs:
        u[block.inputs.index("V_c")] = rng.uniform(0.0, 0.6, n)
    return x, u


@pytest.mark.parametrize("key", ["plane", "plane-varying", "6dof", "6dof-varying"])
def test_plants_in_a_current_are_batchable_traceable_and_pickle(key):
    plant = _plants()[key]
    block = block_of(plant)
    n = 6
    x, u = _points(block, n, seed=23)
    params = dict(block.params) | {"beta_c": np.linspace(-3.0, 3.0, n)}
    if "V_c" in block.params:
        params["V_c"] = np.linspace(0.0, 0.5, n)
    batch = np.asarray(block.update(0.0, x, list(u), params))
    assert batch.shape == (len(block.states), n)
    for k in range(n):  # column k is run k
        one = {name: (v[k] if np.ndim(v) else v) for name, v in params.items()}
        np.testing.assert_allclose(batch[:, k], block.update(0.0, x[:, k], list(u[:, k]), one),
                                   rtol=1e-15, atol=1e-15)
    # The batch engine's right-hand side calls the check and the update.
    f = batch_derivatives(block, n, lambda t: list(u), params)
    np.testing.assert_allclose(f(0.0, x.reshape(-1)), batch.reshape(-1), rtol=1e-15, atol=1e-15)
    # Traced to straight-line code: the same numbers, to the bit.
    functions = trace_block(block).functions()
    p = np.array([float(v) for v in block.params.values()])
    for k in range(n):
        dx = np.empty(len(block.states))
        functions["update"](0.0, x[:, k], u[:, k], p, dx)
        np.testing.assert_array_equal(
            dx, np.asarray(block.update(0.0, x[:, k], list(u[:, k]), dict(block.params))))
    copy = pickle.loads(pickle.dumps(block))
    np.testing.assert_array_equal(copy.update(0.0, x, list(u), params), batch)
