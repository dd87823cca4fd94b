"""Property-based tests (hypothesis) of the sliding-mode design and the constructors.

Example counts are bounded and the search is derandomised, so CI is repeatable.
"""

import math

import numpy as np
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from auv_control import (
    SteeringParameters,
    closed_loop,
    ismc_controller,
    simulate,
    sliding_mode_law,
    smc_controller,
    steering_derivatives,
    steering_plant,
    yaw_inertia,
    yaw_moment,
)

SETTINGS = settings(max_examples=60, derandomize=True, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])
SLOW = settings(max_examples=8, derandomize=True, deadline=None,
                suppress_health_check=[HealthCheck.too_slow])

NOMINAL = SteeringParameters.paper()
UNCERTAIN = [f for f in SteeringParameters.fields() if f != "u0"]

factors = st.fixed_dictionaries({f: st.floats(0.8, 1.2) for f in UNCERTAIN})
gains = st.fixed_dictionaries({
    "a1": st.floats(0.1, 5.0), "a2": st.floats(0.0, 3.0),
    "beta": st.floats(1.0, 80.0), "eps": st.floats(0.05, 2.0),
})
states = st.tuples(st.floats(-3, 3), st.floats(-3, 3), st.floats(-4, 4), st.floats(-5, 5))


@SETTINGS
@given(factors, gains, states, st.floats(-5.0, 5.0), st.booleans())
def test_reaching_condition_outside_the_layer(scale, k, state, d, integral):
    """Outside the layer, s s' <= -eta |s| with the eta of the theory page.

    With the plant's f, M_r and the controller's model f^, M^_r,
    eta = (M^_r beta - |f - f^| - |M^_r - M_r| |w| - |d|) / M_r, where
    w = rdot_d - a1 e1' - a2 e1 is what the law asks of the yaw acceleration.
    The condition eta > 0 is the matching bound on the mismatch.
    """
    plant = NOMINAL.perturbed(**scale).as_dict()
    model = NOMINAL.as_dict()
    v, r, psi, z = state
    a2 = k["a2"] if integral else 0.0
    tau, s, e1 = sliding_mode_law(0.0, 0.0, 0.0, v, r, psi, z, model,
                                  k["a1"], a2, k["beta"], k["eps"])
    assume(abs(s) > k["eps"])
    m_r, m_hat = yaw_inertia(plant), yaw_inertia(model)
    w = -k["a1"] * r - a2 * e1
    mismatch = abs(yaw_moment(v, r, plant) - yaw_moment(v, r, model))
    eta = (m_hat * k["beta"] - mismatch - abs(m_hat - m_r) * abs(w) - abs(d)) / m_r
    assume(eta > 0)
    # s' from the true plant's equations of motion (independent of the bound's algebra).
    r_dot = steering_derivatives(np.array([v, r, psi]), tau, d, plant)[1]
    s_dot = k["a1"] * r + r_dot + a2 * e1
    assert s * s_dot <= -eta * abs(s) + 1e-9 * (1 + abs(s * s_dot))


@SLOW
@given(gains, st.floats(-3.0, 3.0), st.floats(-1.0, 1.0), st.booleans())
def test_lyapunov_function_decreases_until_the_layer(k, psi0, r0, integral):
    """V = s^2 / 2 decreases along nominal trajectories while |s| > eps."""
    controller = (ismc_controller(a1=k["a1"], a2=k["a2"], beta=k["beta"], eps=k["eps"])
                  if integral else smc_controller(a1=k["a1"], beta=k["beta"], eps=k["eps"]))
    loop = closed_loop(steering_plant(), controller)
    s0 = k["a1"] * psi0 + r0
    assume(abs(s0) > 1.5 * k["eps"])
    reach = (abs(s0) - k["eps"]) / k["beta"]  # |s| falls at exactly beta outside the layer
    times = np.linspace(0.0, 1.2 * reach, 41)
    s = simulate(loop, times, x0=[0.0, r0, psi0]).outputs["s"]
    outside = np.abs(s) > k["eps"]
    lyapunov = 0.5 * s[outside] ** 2
    assert np.all(np.diff(lyapunov) < 0)
    # And the rate is the closed form |s|(t) = |s0| - beta t there.
    np.testing.assert_allclose(np.abs(s[outside]), abs(s0) - k["beta"] * times[outside],
                               rtol=1e-5, atol=1e-6)
    assert not outside[-1]


@SLOW
@given(factors)
def test_perturbations_within_20_percent_never_diverge(scale):
    loop = closed_loop(steering_plant(), smc_controller())
    resp = simulate(loop, np.linspace(0.0, 12.0, 25), x0=[0.0, 0.0, 1.0],
                    params=NOMINAL.perturbed(**scale).as_dict())
    assert abs(resp.outputs["e1"][-1]) < 1e-2
    assert np.all(np.isfinite(resp.states))


values = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**6, 10**6))


@SETTINGS
@given(st.fixed_dictionaries({f: values for f in SteeringParameters.fields()}))
def test_parameters_accept_exactly_the_valid_values(candidate):
    finite = all(math.isfinite(v) for v in candidate.values())
    valid = (finite and candidate["m"] > 0 and candidate["I_z"] > 0
             and candidate["m"] - candidate["Y_vdot"] > 0
             and candidate["I_z"] - candidate["N_rdot"] > 0)
    try:
        SteeringParameters(**candidate)
    except ValueError:
        assert not valid
    else:
        assert valid


@SETTINGS
@given(st.fixed_dictionaries({k: values for k in ("a1", "a2", "beta", "eps")}))
def test_controllers_accept_exactly_the_valid_gains(k):
    finite = all(math.isfinite(v) for v in k.values())
    # eps = 0 is the relay sgn S (run sampled)
    valid = finite and k["a1"] > 0 and k["a2"] >= 0 and k["beta"] > 0 and k["eps"] >= 0
    try:
        ismc_controller(**k)
    except ValueError:
        assert not valid
    else:
        assert valid
