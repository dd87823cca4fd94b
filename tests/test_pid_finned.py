"""The PID heading autopilot on a finned vehicle: a yaw acceleration over the rudder's gain."""

import control as ct
import numpy as np
import pytest

from auv_control import (
    Remus6DOFParameters,
    RemusParameters,
    closed_loop,
    pid_controller,
    remus6dof_steering_matrices,
    remus6dof_steering_plane,
    remus_yaw_acceleration,
)

MODEL6 = Remus6DOFParameters.prestero()


def test_finned_output_is_the_pid_law_over_b_and_clipped_at_the_fin():
    model = RemusParameters.prestero()
    pid = pid_controller(2.0, 0.5, 1.0, model=model, u0=1.2)
    b = remus_yaw_acceleration(0.0, 0.0, model.as_dict() | {"u0": 1.2})[1]
    z, e1, r = 0.3, 0.02, 0.01
    delta, err = pid.output(0, [z], [0.0, r, e1])
    assert delta == pytest.approx(-(2.0 * e1 + 0.5 * z + 1.0 * r) / b, rel=1e-12)
    assert err == e1 and pid.output_labels == ["delta_c", "e1"]
    # Far off, the command is the fin limit: 15° for RemusParameters, delta_max for 6-DOF.
    assert abs(pid.output(0, [0.0], [0.0, 0.0, 3.0])[0]) == pytest.approx(np.radians(15))
    six = pid_controller(model=MODEL6)
    assert abs(six.output(0, [0.0], [0.0, 0.0, 3.0])[0]) == pytest.approx(MODEL6.delta_max)
    assert six.params == {"kp": 3.0, "ki": 1.0, "kd": 3.0}  # (s + 1)^3


def test_linearised_loop_is_the_hand_built_one():
    u0 = 1.5
    plane = remus6dof_steering_plane(MODEL6, u0)
    pid = pid_controller(model=MODEL6, u0=u0, output="delta_r")
    loop = closed_loop(plane, pid)
    lin = ct.linearize(loop, np.zeros(loop.nstates), [0.0, 0.0])
    A, B = remus6dof_steering_matrices(MODEL6, u0)
    b = B[1, 0]
    kp, ki, kd = 3.0, 1.0, 3.0
    # x = (v, r, psi, z), delta = -(kp psi + ki z + kd r) / b, z' = psi (psi_d = 0).
    gain = -np.array([0.0, kd, kp, ki]) / b
    closed = np.zeros((4, 4))
    closed[:2, :2] = A
    closed[:2] += np.outer(B[:, 0], gain)
    closed[2, 1] = closed[3, 2] = 1.0
    np.testing.assert_allclose(np.sort_complex(lin.poles()),
                               np.sort_complex(np.linalg.eigvals(closed)), rtol=1e-5, atol=1e-6)
    assert lin.poles().real.max() < 0


def test_finned_pid_errors():
    with pytest.raises(TypeError, match="model must be a RemusParameters or a Remus6DOFPar"):
        pid_controller(1.0, 0.0, 1.0, model="remus")
    with pytest.raises(ValueError, match="u0 = 1.5 applies with a model"):
        pid_controller(1.0, 0.0, 1.0, u0=1.5)
    with pytest.raises(ValueError, match="output = 'delta_c' applies with a model"):
        pid_controller(1.0, 0.0, 1.0, output="delta_c")
    with pytest.raises(ValueError, match="must not be 'e1'"):
        pid_controller(model=MODEL6, output="e1")
    with pytest.raises(TypeError, match="needs kp, kd"):
        pid_controller(ki=1.0)
    with pytest.raises(ValueError, match="max_output"):
        pid_controller(model=MODEL6, max_output=2.0)
