"""Metrics against signals whose values are known by hand."""

import control as ct
import numpy as np
import pytest

from auv_control import (
    closed_loop,
    metrics_from_arrays,
    response_metrics,
    simulate,
    smc_controller,
    steering_plant,
)
from auv_control.studies.metrics import METRIC_COLUMNS, METRIC_KEYS, METRIC_UNITS

A = 2.0  # decay rate of the exponential [1/s]
T_END = 10.0
TIME = np.linspace(0.0, T_END, 10001)  # dt = 1 ms


def test_keys_and_units():
    m = metrics_from_arrays(TIME, np.exp(-TIME), 0 * TIME, 0 * TIME, eps=0.5)
    assert tuple(m) == METRIC_KEYS
    assert set(METRIC_UNITS) == set(METRIC_KEYS)
    assert all(isinstance(value, float) for value in m.values())


def test_exponential():
    e1 = np.exp(-A * TIME)
    tau = 3.0 * e1
    m = metrics_from_arrays(TIME, e1, s=e1, tau=tau, eps=0.5)
    # |e1| = 0.02 at t = ln(50)/a; the chord of the convex exponential over
    # one step of 1 ms moves the crossing by less than a dt²/8 = 2.5e-7 s.
    np.testing.assert_allclose(m["settling_time"], np.log(50.0) / A, atol=1e-6)
    assert m["overshoot"] == 0.0
    # s = e1 reaches eps = 0.5 at ln(2)/a.
    np.testing.assert_allclose(m["reaching_time"], np.log(2.0) / A, atol=1e-6)
    # Last 5 s: mean = (e^{-5a} - e^{-10a}) / (5a), max = e^{-5a}. The
    # trapezoid's relative error is about (a dt)^2 / 12 = 3e-7.
    tail = 5.0
    mean = (np.exp(-A * (T_END - tail)) - np.exp(-A * T_END)) / (A * tail)
    np.testing.assert_allclose(m["steady_state_error_mean"], mean, rtol=1e-6)
    np.testing.assert_allclose(m["steady_state_error_max"], np.exp(-A * (T_END - tail)))
    np.testing.assert_allclose(m["peak_moment"], 3.0)
    # Integral of 9 e^{-2at}: 9 (1 - e^{-2aT}) / (2a); trapezoid error (2a dt)^2/12 = 1.3e-6.
    energy = 9.0 * (1.0 - np.exp(-2 * A * T_END)) / (2 * A)
    np.testing.assert_allclose(m["control_energy"], energy, rtol=2e-6)
    # A monotone tau has total variation tau(0) - tau(T).
    np.testing.assert_allclose(m["chattering"], 3.0 * (1.0 - np.exp(-A * T_END)) / T_END)


def test_negative_initial_error_is_symmetric():
    e1 = np.exp(-A * TIME)
    plus = metrics_from_arrays(TIME, e1, e1, e1, eps=0.5)
    minus = metrics_from_arrays(TIME, -e1, -e1, -e1, eps=0.5)
    for key in METRIC_KEYS:
        np.testing.assert_allclose(minus[key], plus[key], err_msg=key)


def test_step():
    t = np.linspace(0.0, 4.0, 401)  # dt = 0.01 s
    k = 200  # last sample before the step, t = 2.0 s
    e1 = np.where(np.arange(t.size) <= k, 1.0, -0.3)
    tau = np.where(np.arange(t.size) <= k, 0.0, 5.0)
    s = np.where(np.arange(t.size) <= k, 2.0, 0.0)
    m = metrics_from_arrays(t, e1, s, tau, eps=0.5, tail=1.0)
    assert np.isnan(m["settling_time"])  # -0.3 stays outside the 2 % band
    # It crosses past zero by 0.3 and stays there: a steady-state error, not an overshoot.
    assert m["overshoot"] == 0.0
    np.testing.assert_allclose(m["steady_state_error_mean"], 0.3)
    np.testing.assert_allclose(m["steady_state_error_max"], 0.3)
    # |s| drops linearly from 2 to 0 over [2.00, 2.01]: it is 0.5 at 3/4 of it.
    np.testing.assert_allclose(m["reaching_time"], 2.0 + 0.75 * 0.01)
    np.testing.assert_allclose(m["peak_moment"], 5.0)
    # Trapezoid: 25 over [2.01, 4] plus the ramp's half-step 25 * 0.01 / 2.
    np.testing.assert_allclose(m["control_energy"], 25.0 * 1.99 + 12.5 * 0.01)
    np.testing.assert_allclose(m["chattering"], 5.0 / 4.0)


def test_step_to_zero_settles_between_samples():
    t = np.linspace(0.0, 4.0, 401)
    e1 = np.where(t <= 2.0 + 1e-9, 1.0, 0.0)
    m = metrics_from_arrays(t, e1, e1, e1, eps=0.5, tail=1.0)
    # Linear from 1 to 0 over [2.00, 2.01]: 0.02 at 98 % of the step.
    np.testing.assert_allclose(m["settling_time"], 2.0 + 0.98 * 0.01)
    assert m["overshoot"] == 0.0
    assert m["steady_state_error_max"] == 0.0


def test_sine():
    # Three periods of 7 sin(2 pi t), sampled on its peaks (dt = 2.5 ms).
    t = np.linspace(0.0, 3.0, 1201)
    amplitude = 7.0
    tau = amplitude * np.sin(2 * np.pi * t)
    e1 = np.cos(2 * np.pi * t)
    m = metrics_from_arrays(t, e1, 0 * t, tau, eps=0.5, tail=1.0)
    # Total variation 4A per period, 3 periods in 3 s.
    np.testing.assert_allclose(m["chattering"], 4.0 * amplitude)
    # Trapezoid is exact for a trigonometric polynomial over whole periods.
    np.testing.assert_allclose(m["control_energy"], amplitude**2 * 3.0 / 2.0)
    np.testing.assert_allclose(m["peak_moment"], amplitude)
    # The cosine swings to -1 as far in the last second as before: a ripple, no overshoot.
    assert m["overshoot"] == 0.0
    assert np.isnan(m["settling_time"])
    # Mean of |cos| over a whole period is 2/pi (trapezoid error ~ dt^2).
    np.testing.assert_allclose(m["steady_state_error_mean"], 2.0 / np.pi, rtol=1e-4)
    assert m["reaching_time"] == 0.0  # s = 0 is inside the layer from the start


def test_overshoot_is_the_excursion_beyond_the_final_ripple():
    # Linear from 1 to -0.3 over [0, 1], back to 0 at t = 2, then a ripple 0.05 sin(2 pi t)
    # sampled on its peaks (dt = 2.5 ms). The ripple's max |e1| over the last 5 s is 0.05,
    # so the overshoot is (0.3 - 0.05) / 1 = 25 %.
    t = np.linspace(0.0, 10.0, 4001)
    e1 = np.interp(t, [0.0, 1.0, 2.0], [1.0, -0.3, 0.0])
    e1 = np.where(t > 2.0, 0.05 * np.sin(2 * np.pi * t), e1)
    m = metrics_from_arrays(t, e1, 0 * t, 0 * t, eps=0.5)
    np.testing.assert_allclose(m["steady_state_error_max"], 0.05)
    np.testing.assert_allclose(m["overshoot"], 25.0)
    assert METRIC_UNITS["overshoot"] == "%"


def test_a_ripple_that_stays_is_no_overshoot():
    # e^{-2t} + 0.01 cos(2 pi t): the error crosses zero only through the ripple, whose
    # crossings never exceed 0.01 - e^{-2t} < 0.01 <= max |e1| over the last 5 s.
    e1 = np.exp(-A * TIME) + 0.01 * np.cos(2 * np.pi * TIME)
    m = metrics_from_arrays(TIME, e1, 0 * TIME, 0 * TIME, eps=0.5)
    assert (-e1).max() > 0.009  # it does cross past zero, by almost the ripple's amplitude
    assert m["overshoot"] == 0.0


def test_csv_columns_carry_the_units():
    assert METRIC_COLUMNS["settling_time"] == "settling_time_s"
    assert METRIC_COLUMNS["overshoot"] == "overshoot_pct"
    assert METRIC_COLUMNS["control_energy"] == "control_energy_N2m2s"
    assert METRIC_COLUMNS["chattering"] == "chattering_Nm_per_s"
    assert list(METRIC_COLUMNS) == list(METRIC_KEYS)


def test_histogram_units_are_the_metrics_units():
    from auv_control.plotting.montecarlo import _PANELS

    for key, _, unit in _PANELS:
        assert unit == METRIC_UNITS[key], key


def test_zero_error_has_no_overshoot_fraction():
    zero = np.zeros_like(TIME)
    m = metrics_from_arrays(TIME, zero, zero, zero, eps=0.5)
    assert m["settling_time"] == 0.0
    assert np.isnan(m["overshoot"])


def test_never_reaches_layer():
    m = metrics_from_arrays(TIME, np.ones_like(TIME), 2 * np.ones_like(TIME), 0 * TIME, eps=0.5)
    assert np.isnan(m["reaching_time"])
    assert np.isnan(m["settling_time"])


def test_batched_equals_per_run():
    t = np.linspace(0.0, 6.0, 601)
    e1 = np.stack([np.exp(-t), -0.5 * np.exp(-0.3 * t) * np.cos(3 * t), np.ones_like(t)])
    s = np.stack([2.0 - t, np.sin(t), 0.1 * t])
    tau = np.stack([np.sin(5 * t), np.exp(-t), t**2])
    eps = np.array([0.5, 0.2, 0.3])
    batch = metrics_from_arrays(t, e1, s, tau, eps, tail=2.0)
    for key in METRIC_KEYS:
        assert batch[key].shape == (3,)
    for i in range(3):
        single = metrics_from_arrays(t, e1[i], s[i], tau[i], eps[i], tail=2.0)
        for key in METRIC_KEYS:
            np.testing.assert_allclose(batch[key][i], single[key], err_msg=key)


def test_one_dimensional_signal_broadcasts_against_batch():
    t = np.linspace(0.0, 6.0, 61)
    e1 = np.stack([np.exp(-t), np.exp(-2 * t)])
    batch = metrics_from_arrays(t, e1, 0 * t, np.sin(t), 0.5)
    single = metrics_from_arrays(t, e1[1], 0 * t, np.sin(t), 0.5)
    for key in METRIC_KEYS:
        np.testing.assert_allclose(batch[key][1], single[key], err_msg=key)


def test_response_metrics_matches_arrays():
    loop = closed_loop(steering_plant(), smc_controller())
    t = np.linspace(0.0, 6.0, 121)
    resp = simulate(loop, t, x0=[0, 0, 1.0], params={"eps": 0.5})
    m = response_metrics(resp, tail=2.0)  # eps taken from resp.params
    out = resp.outputs
    expected = metrics_from_arrays(
        resp.time, out["e1"], out["s"], out["tau"], eps=0.5, tail=2.0
    )
    assert m == expected
    # Inside the layer e1 ~ exp(-a1 t) after a fast reaching phase (beta/eps = 40/s).
    np.testing.assert_allclose(m["settling_time"], np.log(50.0), atol=0.1)
    # Saturated start: tau(0) = -(I_z - N_rdot) beta = -167 N·m.
    assert m["peak_moment"] >= 167.0 - 1e-9


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"time": [[0.0, 1.0]]}, ValueError, r"time must be a 1-D array"),
        ({"time": [0.0, 2.0, 1.0]}, ValueError, r"time must be strictly increasing"),
        ({"time": [0.0, np.nan, 1.0]}, ValueError, r"time must hold finite"),
        ({"time": "abc"}, TypeError, r"time must be an array"),
        ({"e1": [1.0, 2.0]}, ValueError, r"e1 must have shape \(n_t,\) or \(N, n_t\)"),
        ({"s": np.zeros((2, 2, 3))}, ValueError, r"s must have shape"),
        ({"tau": [0.0, np.inf, 0.0]}, ValueError, r"tau must hold finite"),
        ({"e1": np.zeros((2, 3)), "s": np.zeros((3, 3))}, ValueError, r"same number of runs"),
        ({"eps": -0.1}, ValueError, r"eps must be >= 0"),
        ({"eps": "wide"}, TypeError, r"eps must be a number >= 0"),
        ({"eps": [0.5, 0.5]}, ValueError, r"eps must be a number or an array of shape \(1,\)"),
        ({"eps": np.array([-1.0])}, ValueError, r"eps must be finite and >= 0"),
        ({"tail": 3.0}, ValueError, r"tail must be at most the duration .* 2.0 s; got 3.0"),
        ({"tail": 0.0}, ValueError, r"tail must be > 0"),
        ({"tail": True}, TypeError, r"tail must be a real number"),
    ],
)
def test_rejections(kwargs, error, match):
    args = {"time": [0.0, 1.0, 2.0], "e1": [1.0, 0.5, 0.0], "s": [0.0] * 3,
            "tau": [0.0] * 3, "eps": 0.5, "tail": 1.0}
    args.update(kwargs)
    with pytest.raises(error, match=match):
        metrics_from_arrays(**args)


def test_response_metrics_rejections():
    with pytest.raises(TypeError, match=r"response must be a control.TimeResponseData, got dict"):
        response_metrics({"e1": [1.0]})
    plant_resp = simulate(steering_plant(), np.linspace(0, 1, 11), x0=[0, 0, 1.0])
    with pytest.raises(ValueError, match=r"response lacks the output\(s\) 'e1', 's', 'tau'"):
        response_metrics(plant_resp, eps=0.5)
    loop = closed_loop(steering_plant(), smc_controller())
    # python-control's own response records only call-time params: no eps in it.
    plain = ct.input_output_response(loop, np.linspace(0, 1, 11), 0.0, [0, 0, 1.0])
    with pytest.raises(ValueError, match=r"eps is not given and not in response.params"):
        response_metrics(plain, tail=0.5)
    # simulate() records every parameter of the run, so eps is found there.
    resp = simulate(loop, np.linspace(0, 1, 11), x0=[0, 0, 1.0])
    found, given = response_metrics(resp, tail=0.5), response_metrics(resp, eps=0.5, tail=0.5)
    np.testing.assert_equal(found, given)  # (nan == nan here: 1 s is too short to settle)


def test_the_relay_reaches_its_surface_where_s_crosses_zero():
    # eps = 0: |s| <= 0 is never met by a sampled relay, which crosses zero between
    # samples; the reaching time is the first crossing, interpolated: s = 1 - t, s = -1 + t
    t = np.linspace(0.0, 3.0, 7)  # every 0.5 s: both crossings fall between samples
    s = np.stack([1.0 - 1.1 * t, -1.0 + 0.8 * t])
    m = metrics_from_arrays(t, s, s, 0 * s, eps=0.0, tail=1.0)
    np.testing.assert_allclose(m["reaching_time"], [1.0 / 1.1, 1.0 / 0.8], rtol=1e-12)
