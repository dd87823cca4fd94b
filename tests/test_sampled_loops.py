"""Sampled loops of many blocks: the 6-DOF REMUS under heading, depth and speed autopilots.

The controllers are written here, as a user would: a saturated PD on the
heading to the rudder command, a saturated PD on depth and pitch to the stern
plane command, a P on the surge speed to the thrust about the trim thrust;
two fin actuators between them and the plant (the thrust drives the plant
directly), and a line-of-sight guidance block in front of the heading
autopilot.
"""

import control as ct
import numpy as np
import pytest

from auv_control import (
    Block,
    closed_loop,
    remus6dof_plant,
    remus6dof_trim,
    rudder_actuator,
    simulate,
    simulate_sampled,
    simulate_sampled_batch,
)

PLANT = remus6dof_plant()
TRIM = remus6dof_trim(PLANT)
X_TRIM = dict(zip(PLANT.state_labels, TRIM.states, strict=True))
U_TRIM = dict(zip(PLANT.input_labels, TRIM.inputs, strict=True))
LIMIT = PLANT.params["delta_max"]  # the plant refuses fin angles beyond it
WAYPOINT = (20.0, 5.0)  # [m], north and east of the start


def _heading(t, x, u, p):
    psi_d, psi, r = u
    return [np.clip(p["heading_trim"] + p["heading_kp"] * (psi - psi_d) + p["heading_kd"] * r,
                    -LIMIT, LIMIT)]


def _depth(t, x, u, p):
    z_d, z, theta, q = u
    return [np.clip(p["depth_trim"] - p["depth_kz"] * (z - z_d)
                    + p["depth_ktheta"] * (theta - p["depth_theta"]) + p["depth_kq"] * q,
                    -LIMIT, LIMIT)]


def _speed(t, x, u, p):
    u_d, surge = u
    return [p["speed_trim"] - p["speed_kp"] * (surge - u_d)]


def _line_of_sight(t, x, u, p):
    north, east = u
    return [np.arctan2(p["los_y"] - east, p["los_x"] - north)]


HEADING = Block("heading", ["psi_d", "psi", "r"], ["delta_r_c"], output=_heading,
                params={"heading_kp": 1.0, "heading_kd": 1.0, "heading_trim": U_TRIM["delta_r"]})
DEPTH = Block("depth", ["z_d", "z", "theta", "q"], ["delta_s_c"], output=_depth,
              params={"depth_kz": 0.5, "depth_ktheta": 2.0, "depth_kq": 1.5,
                      "depth_trim": U_TRIM["delta_s"], "depth_theta": X_TRIM["theta"]})
SPEED = Block("speed", ["u_d", "u"], ["thrust"], output=_speed,
              params={"speed_kp": 14.0, "speed_trim": 3.86})
GUIDANCE = Block("los", ["x", "y"], ["psi_d"], output=_line_of_sight,
                 params={"los_x": WAYPOINT[0], "los_y": WAYPOINT[1]})
FINS = [rudder_actuator(max_angle=LIMIT, name="rudder", input="delta_r_c", output="delta_r"),
        rudder_actuator(max_angle=LIMIT, name="stern", input="delta_s_c", output="delta_s")]
X0 = list(TRIM.states) + [U_TRIM["delta_r"], U_TRIM["delta_s"]]  # the fins at trim too
DEPTH_STEP, TIGHT = {"z_d": 1.0, "u_d": X_TRIM["u"]}, {"rtol": 1e-9, "atol": 1e-11}
LOOPS = {"autopilots": ([HEADING, DEPTH, SPEED], {"psi_d": 0.3, **DEPTH_STEP}),
         "guided": ([GUIDANCE, HEADING, DEPTH, SPEED], DEPTH_STEP)}


@pytest.mark.parametrize("loop", sorted(LOOPS))
def test_the_sampled_loop_tends_to_closed_loop_at_first_order_in_the_period(loop):
    # A zero-order hold delays each command by T/2 on average: the sampled
    # loop differs from the continuous one by O(T), so halving T halves the
    # difference, and the Richardson extrapolation 2 y(T/2) - y(T) of the two
    # runs is the continuous loop up to the O(T^2) remainder, an order below.
    controllers, references = LOOPS[loop]
    times = np.linspace(0.0, 2.0, 21)
    continuous = closed_loop(PLANT, controllers, actuators=FINS)
    exact = simulate(continuous, times, x0=X0, inputs=references, **TIGHT)
    runs = [simulate_sampled(PLANT, controllers, times, period=T, actuator=FINS, x0=X0,
                             inputs=references, **TIGHT) for T in (0.02, 0.01)]
    for run in runs:
        assert run.output_labels == continuous.output_labels
        assert run.state_labels == continuous.state_labels
        assert run.input_labels == continuous.input_labels
    for name in ("psi", "z", "u", "theta", "phi", "r", "q"):
        coarse, fine = (np.max(np.abs(r.outputs[name] - exact.outputs[name])) for r in runs)
        extrapolated = 2 * runs[1].outputs[name] - runs[0].outputs[name]
        assert coarse / fine == pytest.approx(2.0, rel=0.05), name
        assert np.max(np.abs(extrapolated - exact.outputs[name])) < 0.1 * fine, name
    for name in ("delta_r", "delta_s", "thrust"):  # the commands and fins: first order too
        coarse, fine = (np.max(np.abs(r.outputs[name] - exact.outputs[name])) for r in runs)
        assert coarse / fine == pytest.approx(2.0, rel=0.1), name


@pytest.mark.parametrize("delay", [0, 1])
def test_the_guidance_runs_at_the_samples_and_feeds_the_heading_within_the_sample(delay):
    T = 0.05
    resp = simulate_sampled(PLANT, [GUIDANCE, HEADING, DEPTH, SPEED], 1.0, period=T,
                            delay=delay, actuator=FINS, x0=X0, inputs=DEPTH_STEP)
    s = resp.samples
    assert s.input_labels == ["x", "y", "psi", "r", "z_d", "z", "theta", "q", "u_d", "u"]
    assert s.output_labels == ["psi_d", "delta_r_c", "delta_s_c", "thrust"]
    assert (s.state_labels or []) == [f"{y}_d1" for y in s.output_labels] * delay
    # The laws at sample k from the measurements at sample k; the heading
    # autopilot reads the psi_d of the same sample (no sample between them).
    p = resp.params
    psi_d = _line_of_sight(0, [], [s.inputs["x"], s.inputs["y"]], p)[0]
    laws = {"psi_d": psi_d,
            "delta_r_c": _heading(0, [], [psi_d, s.inputs["psi"], s.inputs["r"]], p)[0],
            "delta_s_c": _depth(0, [], [s.inputs[k] for k in ("z_d", "z", "theta", "q")], p)[0],
            "thrust": _speed(0, [], [s.inputs["u_d"], s.inputs["u"]], p)[0]}
    for name, law in laws.items():
        # computed at sample k, held from sample k + delay on (zero before)
        expected = np.concatenate([np.zeros(delay), law[: law.size - delay]])
        np.testing.assert_allclose(s.outputs[name], expected, rtol=0, atol=1e-14)
        # and held between the samples: the loop output at t is that of the last sample
        k = np.floor(resp.time / T + 1e-9).astype(int)
        np.testing.assert_allclose(resp.outputs[name], s.outputs[name][k], rtol=0, atol=0)
    assert resp.state_labels[14:] == [f"{c}_{y}_d1" for c, y in zip(
        ("los", "heading", "depth", "speed"), s.output_labels, strict=True)] * delay


def test_the_batch_equals_single_runs_of_the_6dof_loop():
    controllers, references = LOOPS["autopilots"]
    gains = np.array([0.5, 1.5])
    batch = simulate_sampled_batch(PLANT, controllers, 1.0, period=0.05, actuator=FINS, x0=X0,
                                   inputs=references, params={"heading_kp": gains}, **TIGHT)
    assert batch.output_labels == tuple(
        closed_loop(PLANT, controllers, actuators=FINS).output_labels)
    for i, kp in enumerate(gains):
        one = simulate_sampled(PLANT, controllers, 1.0, period=0.05, actuator=FINS, x0=X0,
                               inputs=references, params={"heading_kp": float(kp)}, **TIGHT)
        np.testing.assert_allclose(batch.to_response().outputs[:, i], one.outputs, rtol=0,
                                   atol=1e-7)
        np.testing.assert_allclose(batch.commands[i], one.samples.outputs, rtol=0, atol=1e-7)


def _discrete(dt):
    """The speed law as a user's discrete python-control system."""
    return ct.nlsys(None, _speed, inputs=["u_d", "u"], outputs=["thrust"], dt=dt, name="speed",
                    params=dict(SPEED.params))


@pytest.mark.parametrize(("kwargs", "error", "match"), [
    ({"controller": [HEADING, DEPTH, _discrete(0.02)]}, ValueError,
     r"controller\[2\] 'speed' is discrete with dt = 0\.02 s, but period = 0\.05 s"),
    ({"controller": [HEADING, DEPTH, _discrete(0.05)], "delay": 1}, ValueError,
     r"a delay of 1 whole sample.* controller\[2\] 'speed' is already discrete"),
    ({"controller": [HEADING, DEPTH, "speed"]}, TypeError,
     r"controller\[2\] must be a python-control IO system or a Block, got str"),
    ({"controller": []}, ValueError, "controller is empty"),
    ({"actuator": [FINS[0], None]}, TypeError,
     r"actuator\[1\] must be a python-control IO system or a Block, got NoneType"),
    ({"actuator": [FINS[0], ct.ss([], [], [], [[1.0]], inputs="delta_s_c", outputs="delta_s",
                                  dt=0.05, name="stern")]}, ValueError,
     r"actuator\[1\] 'stern' must be continuous-time \(dt = 0\)"),
    ({"controller": [HEADING, DEPTH, SPEED, Block(
        "idle", ["psi"], ["yaw"], output=lambda t, x, u, p: [u[0]])]}, ValueError,
     "controller 'idle' drives nothing"),
    ({"inputs": {"z_dd": 1.0}}, ValueError, "unknown name 'z_dd'"),
])
def test_a_loop_that_does_not_fit_is_refused_with_the_argument_named(kwargs, error, match):
    arguments = {"controller": [HEADING, DEPTH, SPEED], "actuator": FINS, **kwargs}
    with pytest.raises(error, match=match):
        simulate_sampled(PLANT, arguments.pop("controller"), 0.1, period=0.05, x0=X0,
                         **arguments)


def test_the_batch_refuses_a_controller_without_array_equations():
    with pytest.raises(TypeError, match=r"controller\[2\] 'speed' is a discrete python-control "
                                        "system without array equations"):
        simulate_sampled_batch(PLANT, [HEADING, DEPTH, _discrete(0.05)], 0.1, period=0.05,
                               actuator=FINS)
    with pytest.raises(TypeError, match=r"actuator\[0\] must be a Block.*'lag'"):
        simulate_sampled_batch(PLANT, [HEADING, DEPTH, SPEED], 0.1, period=0.05, actuator=[
            ct.tf2ss(ct.tf([1], [0.1, 1]), inputs="delta_r_c", outputs="delta_r", name="lag"),
            FINS[1]])
    with pytest.raises(ValueError, match="unknown name 'z_dd'"):
        simulate_sampled_batch(PLANT, [HEADING, DEPTH, SPEED], 0.1, period=0.05, actuator=FINS,
                               inputs={"z_dd": 1.0})
