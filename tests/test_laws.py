import numpy as np
import pytest

from auv_control import (
    SteeringParameters,
    heading_error,
    sliding_mode_law,
    steering_derivatives,
    yaw_moment,
)

MODEL = SteeringParameters.paper().as_dict()
RNG = np.random.default_rng(7)
N = 50
# Random states, references and gains; s spans the inside and outside of the layer.
V, R, PSI = RNG.normal(0, 1, N), RNG.normal(0, 1, N), RNG.normal(0, 2, N)
PSI_D, Z = RNG.normal(0, 1, N), RNG.normal(0, 1, N)
R_D, RDOT_D = RNG.normal(0, 0.5, N), RNG.normal(0, 0.5, N)
A1, A2 = RNG.uniform(0.2, 3, N), RNG.uniform(0, 2, N)
BETA, EPS = RNG.uniform(1, 40, N), RNG.uniform(0.05, 2, N)


def _surface_rate(tau, a2, d=0.0):
    """S' = a1 e1' + e1'' + a2 e1 on the nominal plant, from the equations of motion."""
    r_dot = steering_derivatives(np.array([V, R, PSI]), tau, d, MODEL)[1]
    return A1 * (R - R_D) + (r_dot - RDOT_D) + a2 * (PSI - PSI_D)


@pytest.mark.parametrize("integral", [False, True])
def test_corrected_law_gives_the_reaching_law(integral):
    # The Lyapunov step (16) needs S' = -beta sat(S / eps) on the nominal plant.
    a2 = A2 if integral else 0.0
    tau, s, e1 = sliding_mode_law(PSI_D, R_D, RDOT_D, V, R, PSI, Z, MODEL, A1, a2, BETA, EPS)
    np.testing.assert_allclose(e1, PSI - PSI_D)
    np.testing.assert_allclose(s, A1 * e1 + (R - R_D) + a2 * Z)
    assert np.any(np.abs(s) > EPS) and np.any(np.abs(s) < EPS)
    np.testing.assert_allclose(_surface_rate(tau, a2), -BETA * np.clip(s / EPS, -1, 1),
                               rtol=1e-10, atol=1e-10)


def test_reused_law_leaves_the_integral_term():
    tau, s, _ = sliding_mode_law(PSI_D, R_D, RDOT_D, V, R, PSI, Z, MODEL, A1, A2, BETA, EPS,
                                 law="reused")
    expected = -BETA * np.clip(s / EPS, -1, 1) + A2 * (PSI - PSI_D)
    np.testing.assert_allclose(_surface_rate(tau, A2), expected, rtol=1e-10, atol=1e-10)


def test_printed_and_sign_fixed_laws_by_hand():
    v, r, psi, a1, beta, eps = 0.3, -0.2, 0.8, 1.0, 20.0, 0.5
    inertia, f = 8.35, yaw_moment(v, r, MODEL)
    s = a1 * psi + r
    sat = np.clip(s / eps, -1, 1)
    printed, *_ = sliding_mode_law(0, 0, 0, v, r, psi, 0, MODEL, a1, 0, beta, eps, law="printed")
    fixed, *_ = sliding_mode_law(0, 0, 0, v, r, psi, 0, MODEL, a1, 0, beta, eps, law="sign-fixed")
    # (14) as printed: tau = (I_z - N_rdot) [-f - a1 e1' + beta sat(S/eps)]
    assert printed == pytest.approx(inertia * (-f - a1 * r + beta * sat), rel=1e-12)
    assert fixed == pytest.approx(inertia * (-f - a1 * r - beta * sat), rel=1e-12)


def test_tanh_boundary_layer():
    tau, s, _ = sliding_mode_law(PSI_D, R_D, RDOT_D, V, R, PSI, 0, MODEL, A1, 0.0, BETA, EPS,
                                 boundary="tanh")
    np.testing.assert_allclose(_surface_rate(tau, 0.0), -BETA * np.tanh(s / EPS),
                               rtol=1e-10, atol=1e-10)


def test_heading_error_wraps_to_half_open_interval():
    e = heading_error(np.array([np.pi, -np.pi, 3 * np.pi, 0.5, -7.0]), 0.0, wrap=True)
    np.testing.assert_allclose(e, [np.pi, np.pi, np.pi, 0.5, -7.0 + 2 * np.pi])
    big = heading_error(RNG.uniform(-50, 50, 1000), 0.0, wrap=True)
    assert np.all((big > -np.pi) & (big <= np.pi))
    assert heading_error(3 * np.pi, 0.0) == 3 * np.pi


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [({"law": "corected"}, r"law must be one of .*did you mean 'corrected'"),
     ({"boundary": "sign"}, "boundary must be one of 'sat', 'tanh'")],
)
def test_unknown_law_or_boundary_is_named(kwargs, match):
    with pytest.raises(ValueError, match=match):
        sliding_mode_law(0, 0, 0, 0, 0, 1.0, 0, MODEL, 1.0, 0.0, 20.0, 0.5, **kwargs)
