"""The 6-DOF REMUS under three autopilots and three actuators, built by closed_loop (issue 20).

Heading, depth and speed controllers drive the rudder, the stern plane and the
propeller through their actuators, joined by the loop rule; the loop starts at
its trim (trim_start), is linearised by control.linearize, and a user's LQR on
the plant's linearisation closes the loop with no interconnect of the user's own.
"""

import control as ct
import numpy as np
import pytest

from auv_control import (
    Block,
    closed_loop,
    compiled_available,
    loop_margins,
    loop_transfer,
    remus6dof_depth_controller,
    remus6dof_heading_controller,
    remus6dof_linearize,
    remus6dof_plant,
    remus6dof_speed_controller,
    remus6dof_trim,
    rudder_actuator,
    simulate,
    simulate_batch,
    simulate_sampled,
    thrust_actuator,
    trim_start,
)

PLANT = remus6dof_plant()
LIMIT = PLANT.params["delta_max"]
U_TRIM = float(remus6dof_trim(PLANT).states[0])
INPUTS = {"psi_d": 0.0, "z_d": 0.0, "u_d": U_TRIM}


def _actuators():
    return [rudder_actuator(name="rudder", input="delta_r_c", output="delta_r", max_angle=LIMIT),
            rudder_actuator(name="stern", input="delta_s_c", output="delta_s", max_angle=LIMIT),
            thrust_actuator()]


def _loop():
    controllers = [remus6dof_heading_controller(u0=U_TRIM), remus6dof_depth_controller(),
                   remus6dof_speed_controller()]
    return closed_loop(PLANT, controllers, actuators=_actuators(), name="remus_loop")


LOOP = _loop()


def test_three_autopilots_drive_three_commands_through_their_actuators():
    assert LOOP.input_labels == ["psi_d", "d", "z_d", "u_d"]
    assert LOOP.structure.commands == (
        ("delta_r", "heading.delta_r", "rudder.delta_r_c"),
        ("delta_s", "depth.delta_s", "stern.delta_s_c"),
        ("thrust", "speed.thrust", "propeller.thrust_c"),
    )
    assert LOOP.state_labels[12:] == ["rudder_delta_r", "stern_delta_s", "propeller_thrust",
                                      "depth_z_int", "speed_u_int"]
    # The commands beside the actuators' outputs keep their controllers' names with _c.
    assert {"delta_r", "delta_r_c", "delta_s", "delta_s_c", "thrust", "thrust_c"} <= set(
        LOOP.output_labels)


def test_the_trim_start_is_the_plant_trim_with_the_actuators_at_its_commands():
    start = trim_start(LOOP, inputs=INPUTS)
    assert start.residual < 1e-9
    trim = remus6dof_trim(PLANT)
    x = start.by_name
    # Everything but the heading (at the law's steady offset) is the plant's own trim.
    plant_states = np.array([x[f"remus6dof_{s}"] for s in PLANT.state_labels])
    keep = [i for i, s in enumerate(PLANT.state_labels) if s != "psi"]
    np.testing.assert_allclose(plant_states[keep], trim.states[keep], atol=1e-7)
    # Each actuator sits at the plant input of the trim: fins at delta*, thrust at X_prop
    # plus the axial part of the buoyancy the speed integrator takes up.
    assert x["rudder_delta_r"] == pytest.approx(trim.inputs[0], abs=1e-8)
    assert x["stern_delta_s"] == pytest.approx(trim.inputs[1], abs=1e-8)
    assert x["propeller_thrust"] == pytest.approx(trim.inputs[2], abs=1e-6)
    # Started there, the loop stays there (x and y move at the trim's speed).
    resp = simulate(LOOP, np.linspace(0.0, 5.0, 6), x0=start.states, inputs=INPUTS)
    still = [i for i, s in enumerate(LOOP.state_labels) if s not in ("remus6dof_x", "remus6dof_y")]
    np.testing.assert_allclose(resp.states[still], np.repeat(start.states[still, None], 6, 1),
                               atol=1e-6)


def test_linearised_loop_is_the_composed_loop_linearised_and_stable():
    start = trim_start(LOOP, inputs=INPUTS)
    u = [INPUTS.get(k, 0.0) for k in LOOP.input_labels]
    lin = ct.linearize(LOOP, start.states, u)
    fused = ct.linearize(LOOP.block.nlsys(), start.states, u)  # compose, not interconnect
    np.testing.assert_allclose(lin.A, fused.A, rtol=1e-9, atol=1e-9)
    poles = np.linalg.eigvals(lin.A)
    # Two zero poles: the north and east positions, which nothing feeds back.
    assert np.sum(np.abs(poles) < 1e-9) == 2
    assert np.max(poles[np.abs(poles) > 1e-9].real) < 0  # yaw, pitch, heave stabilised


def test_a_users_lqr_on_the_plant_linearisation_needs_no_interconnect():
    # Designed on remus6dof_linearize at trim (yaw and pitch unstable there), without the
    # positions x, y (nothing depends on them) and with the heading and depth errors.
    trim = remus6dof_trim(PLANT)
    lin = remus6dof_linearize(PLANT)
    keep = [i for i, s in enumerate(PLANT.state_labels) if s not in ("x", "y")]
    A, B = lin.A[np.ix_(keep, keep)], lin.B[keep, :3]
    K, _, _ = ct.lqr(A, B, np.eye(len(keep)), np.diag([100.0, 100.0, 1.0]))
    x_trim, u_trim = trim.states[keep], trim.inputs[:3]
    names = [PLANT.state_labels[i] for i in keep]

    def lqr_output(t, x, u, p):
        dx = [u[i] - x_trim[i] for i in range(len(names))]
        return [u_trim[k] - sum(K[k, i] * dx[i] for i in range(len(names))) for k in range(3)]

    lqr = Block("lqr", inputs=names, outputs=["delta_r", "delta_s", "thrust"],
                output=lqr_output)
    loop = closed_loop(PLANT, lqr)
    assert loop.input_labels == ["d"]  # every other plant input is driven
    x0 = trim.states
    closed = ct.linearize(loop, x0, [0.0])
    expected = np.linalg.eigvals(A - B @ K)
    got = np.linalg.eigvals(closed.A[np.ix_(keep, keep)])
    np.testing.assert_allclose(np.sort_complex(got), np.sort_complex(expected), rtol=1e-5,
                               atol=1e-6)


CONTROLLERS = [remus6dof_heading_controller(u0=U_TRIM), remus6dof_depth_controller(),
               remus6dof_speed_controller()]
#: A 20° turn and a 2 m dive at once, from the trim start; tight tolerances so that the
#: comparisons measure the engines, not the solver.
STEP = {**INPUTS, "psi_d": np.radians(20.0), "z_d": 2.0}
TIGHT = {"rtol": 1e-9, "atol": 1e-11, "max_step": 0.05}


@pytest.mark.parametrize("engine", ["numpy", "compiled"])
def test_simulate_batch_is_simulate_on_both_engines(engine):
    if engine == "compiled" and not compiled_available():
        pytest.skip("the compiled engine needs numba (pip install 'auv_control[fast]')")
    start = trim_start(LOOP, inputs=INPUTS)
    times = np.linspace(0.0, 10.0, 51)
    one = simulate(LOOP, times, x0=start.states, inputs=STEP, **TIGHT)
    # Three runs: the nominal plant, and its yaw damping N_rr 20 % low and high.
    factors = np.array([1.0, 0.8, 1.2])
    res = simulate_batch(times, {"N_rr": PLANT.params["N_rr"] * factors}, plant=PLANT,
                         controller=CONTROLLERS, actuator=_actuators(), x0=start.states,
                         inputs=STEP, engine=engine, **TIGHT)
    assert res.engine == engine
    assert res.output_labels == tuple(LOOP.output_labels)
    for name in ("psi", "z", "u", "theta", "phi", "delta_r", "delta_s", "thrust"):
        np.testing.assert_allclose(res.outputs[name][0], one.outputs[name], rtol=0, atol=1e-7,
                                   err_msg=name)
    other = simulate(LOOP, times, x0=start.states, inputs=STEP,
                     params={"N_rr": 1.2 * PLANT.params["N_rr"]}, **TIGHT)
    np.testing.assert_allclose(res.psi[2], other.outputs["psi"], rtol=0, atol=1e-7)
    assert np.max(np.abs(res.psi[1] - res.psi[2])) > 1e-3  # the runs differ


def test_simulate_sampled_is_the_sampled_batch_and_converges_to_the_continuous_loop():
    start = trim_start(LOOP, inputs=INPUTS)
    times = np.linspace(0.0, 10.0, 51)
    continuous = simulate(LOOP, times, x0=start.states, inputs=STEP, **TIGHT)
    errors = {}
    for period in (0.04, 0.02):
        one = simulate_sampled(PLANT, CONTROLLERS, times, period=period, actuator=_actuators(),
                               x0=start.states, inputs=STEP, **TIGHT)
        assert one.output_labels == LOOP.output_labels
        batch = simulate_batch(times, plant=PLANT, controller=CONTROLLERS, actuator=_actuators(),
                               x0=start.states, inputs=STEP, period=period, **TIGHT)
        for name in ("psi", "z", "u", "delta_r", "delta_s", "thrust"):
            np.testing.assert_allclose(batch.outputs[name][0], one.outputs[name], rtol=0,
                                       atol=1e-7, err_msg=name)
        errors[period] = np.max(np.abs(one.outputs["psi"] - continuous.outputs["psi"]))
    # A zero-order hold converges at first order in the period: halving it halves the error.
    assert errors[0.02] < errors[0.04]
    assert errors[0.04] / errors[0.02] == pytest.approx(2.0, rel=0.25)


def test_loop_at_a_time_each_command_closes_back_to_the_loop():
    # Broken at any one command (the others closed) and closed again with unity
    # feedback, L gives back the loop's own poles, less the two positions x, y that
    # nothing reads (loop_transfer drops them: they would be poles at the origin).
    start = trim_start(LOOP, inputs=INPUTS)
    lin = ct.linearize(LOOP, start.states, start.inputs)
    poles = np.linalg.eigvals(lin.A)
    expected = np.sort_complex(poles[np.abs(poles) > 1e-9])
    margins = loop_margins(PLANT, CONTROLLERS, actuator=_actuators(), operating_point=start)
    assert list(margins) == ["delta_r", "delta_s", "thrust"]
    for command in margins:
        L = loop_transfer(PLANT, CONTROLLERS, at=command, actuator=_actuators(),
                          operating_point=start)
        assert "remus6dof_x" not in L.state_labels and "remus6dof_y" not in L.state_labels
        closed = np.linalg.eigvals(ct.feedback(L, 1).A)
        np.testing.assert_allclose(np.sort_complex(closed), expected, rtol=1e-6, atol=1e-8)
        assert margins[command].closed_loop_stable
