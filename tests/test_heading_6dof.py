"""The finned ISMC on the 6-DOF REMUS: a 30° heading step with the depth held (issue 21)."""

import numpy as np
import pytest

from auv_control import (
    Remus6DOFParameters,
    RemusParameters,
    closed_loop,
    design_sliding_gains,
    ismc_controller,
    remus6dof_plant,
    remus6dof_speed_controller,
    remus6dof_steering_plane,
    remus6dof_trim,
    rudder_actuator,
    simulate,
    smc_controller,
    thrust_actuator,
    trim_start,
)
from auv_control.controllers.depth import depth_smc_controller
from auv_control.vehicles.remus_parameters import FIELDS

PLANT = remus6dof_plant()
LIMIT = PLANT.params["delta_max"]
U_TRIM = float(remus6dof_trim(PLANT).states[0])
MODEL = Remus6DOFParameters.prestero()
GAINS = design_sliding_gains(MODEL, u0=U_TRIM, box=0.1)
A1, A2 = 0.3, 0.0225


def _rudder():
    return rudder_actuator(name="rudder", input="delta_r_c", output="delta_r", max_angle=LIMIT)


def _ismc():
    return ismc_controller(MODEL, a1=A1, a2=A2, beta=GAINS.beta, eps=GAINS.eps, u0=U_TRIM,
                           output="delta_r_c")


def test_the_gain_helper_on_the_6dof_model_is_the_one_on_its_steering_coefficients():
    same = RemusParameters(**{f: getattr(MODEL, "I_zz" if f == "I_z" else f) for f in FIELDS})
    got = design_sliding_gains(MODEL, u0=U_TRIM, box=0.1)
    expected = design_sliding_gains(same, u0=U_TRIM, box=0.1, max_angle=MODEL.delta_max)
    assert got == expected  # the default fin limit of a 6-DOF model is its own 13.6°


def test_output_names_the_command_and_a_6dof_model_needs_its_steering_plane():
    ismc = _ismc()
    assert ismc.output_labels == ["delta_r_c", "s", "e1"]
    assert smc_controller(MODEL, beta=0.1, eps=0.02).output_labels == ["delta_c", "s", "e1"]
    with pytest.raises(ValueError, match="output must not be 's' or 'e1'"):
        ismc_controller(MODEL, output="s")
    with pytest.raises(ValueError, match="output applies to a finned model"):
        smc_controller(output="delta_r_c")
    # Without output=, 'delta_c' drives no 6-DOF actuator: the loop rule says so.
    with pytest.raises(ValueError, match="command ismc.delta_c drives nothing"):
        closed_loop(PLANT, ismc_controller(MODEL, beta=0.1, eps=0.02, u0=U_TRIM),
                    actuators=[_rudder()])


def test_a_30_degree_step_flies_to_zero_error_with_the_depth_held_as_the_plane_predicts():
    loop = closed_loop(PLANT, [_ismc(), depth_smc_controller(), remus6dof_speed_controller()],
                       actuators=[_rudder(), rudder_actuator(name="stern", input="delta_s_c",
                                                             output="delta_s", max_angle=LIMIT),
                                  thrust_actuator()])
    inputs = {"psi_d": 0.0, "z_d": 15.0, "u_d": U_TRIM}
    start = trim_start(loop, inputs=inputs)
    times = np.linspace(0.0, 80.0, 801)
    step = {**inputs, "psi_d": np.radians(30.0)}
    run = simulate(loop, times, x0=start.states, inputs=step, max_step=0.05)
    psi, z = run.outputs["psi"], run.outputs["z"]
    assert abs(psi[-1] - np.radians(30.0)) < np.radians(0.05)  # the integral removes it
    assert np.max(np.abs(z - 15.0)) < 0.1  # depth held through the turn
    assert np.max(np.abs(run.outputs["delta_r"])) <= LIMIT
    # The steering plane (the model the gains were designed on) at the trim's speed.
    plane = closed_loop(remus6dof_steering_plane(u0=U_TRIM),
                        ismc_controller(MODEL, a1=A1, a2=A2, beta=GAINS.beta, eps=GAINS.eps,
                                        u0=U_TRIM, output="delta_r_c"),
                        actuators=[_rudder()])
    predicted = simulate(plane, times, psi_d=np.radians(30.0), max_step=0.05).outputs["psi"]
    # What separates them: the heel (-5.3°) and its trim rudder (-0.9°, held by the 6-DOF
    # ISMC's integral), the speed lost in the turn (1.477 -> 1.463 m/s) and the pitch-yaw
    # coupling; measured 0.071° at most (at 5.5 s, 0.24 % of the step), the tolerance 0.2°.
    assert np.max(np.abs(psi - predicted)) < np.radians(0.2)
