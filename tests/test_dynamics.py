import numpy as np
import pytest

from auv_control import (
    SteeringParameters,
    steering_derivatives,
    sway_force,
    sway_inertia,
    yaw_inertia,
    yaw_moment,
)

P = SteeringParameters.paper().as_dict()


def test_inertias():
    assert sway_inertia(P) == pytest.approx(76.0)
    assert yaw_inertia(P) == pytest.approx(8.35)


def test_forces_by_hand():
    # v = 0.5 m/s, r = 0.2 rad/s with Table II (+ I_z, N_r):
    # sway: (-0.9 - 40)*10*0.2 + (-131)*0.5 + (-0.632)*0.2 = -81.8 - 65.5 - 0.1264
    assert sway_force(0.5, 0.2, P) == pytest.approx(-147.4264, rel=1e-14)
    # yaw: (-36 + 0.9)*0.5*0.2 + 1.93*10*0.2 + (-3.2)*0.5 + (-94)*0.2
    #    = -3.51 + 3.86 - 1.6 - 18.8
    assert yaw_moment(0.5, 0.2, P) == pytest.approx(-20.05, rel=1e-14)


def test_derivatives_by_hand():
    xdot = steering_derivatives([0.5, 0.2, 1.0], 10.0, 2.0, P)
    np.testing.assert_allclose(xdot, [-147.4264 / 76.0, (-20.05 + 10.0 + 2.0) / 8.35, 0.2],
                               rtol=1e-14)


def test_batched_states_and_coefficients_match_one_by_one():
    rng = np.random.default_rng(1)
    n = 7
    x = rng.normal(size=(3, n))
    tau = rng.normal(size=n) * 10
    d = rng.normal(size=n)
    scale = rng.uniform(0.8, 1.2, size=n)
    batch = {k: v * scale if k != "u0" else np.full(n, v) for k, v in P.items()}
    out = steering_derivatives(x, tau, d, batch)
    assert out.shape == (3, n)
    for i in range(n):
        one = {k: v[i] for k, v in batch.items()}
        np.testing.assert_allclose(out[:, i], steering_derivatives(x[:, i], tau[i], d[i], one),
                                   rtol=1e-14)


def test_scalar_inputs_broadcast_over_a_batch_of_states():
    x = np.zeros((3, 4))
    out = steering_derivatives(x, 8.35, 0.0, P)
    np.testing.assert_allclose(out, [[0] * 4, [1] * 4, [0] * 4], atol=1e-15)
