"""Chattering predicted by describing functions, checked against a delayed simulation."""

import control as ct
import numpy as np
import pytest

from auv_control import (
    SteeringParameters,
    ismc_controller,
    predict_chattering,
    simulate_delayed,
    simulate_sampled,
    sliding_mode_law,
    smc_controller,
    sta_controller,
    steering_plant,
)
from auv_control.analysis.describing import _saturation_cycles, _switching_split


def _cycle(time, s, window):
    """Half peak-to-peak and frequency (from the upward zero crossings) over the last window."""
    keep = time >= time[-1] - window
    t, s = time[keep], s[keep]
    c = s - s.mean()
    up = np.nonzero((c[:-1] < 0) & (c[1:] >= 0))[0]
    crossings = t[up] - c[up] * (t[up + 1] - t[up]) / (c[up + 1] - c[up])
    return (s.max() - s.min()) / 2, 2 * np.pi / np.mean(np.diff(crossings))


def test_switching_split_is_the_laws():
    # tau = linear part + G sat(S/eps) with G = -(I_z - N_rdot) beta for the corrected law.
    smc = smc_controller(beta=12.0, eps=0.3)
    assert _switching_split(smc, smc.input_labels) == pytest.approx(-8.35 * 12.0)
    printed = smc_controller(law="printed")
    assert _switching_split(printed, printed.input_labels) == pytest.approx(+8.35 * 20.0)
    model = SteeringParameters.paper().as_dict()
    tau_lin = sliding_mode_law(0, 0, 0, 0.1, 0.2, 0.3, 0, model, 1.0, 0, 0.0, 0.5)[0]
    tau = sliding_mode_law(0, 0, 0, 0.1, 0.2, 0.3, 0, model, 1.0, 0, 20.0, 0.5)[0]
    assert tau == pytest.approx(tau_lin - 8.35 * 20.0 * np.clip(0.5 / 0.5, -1, 1))
    with pytest.raises(ValueError, match="needs boundary='sat'"):
        predict_chattering(steering_plant(), smc_controller(boundary="tanh"))
    with pytest.raises(ValueError, match="has no boundary layer"):
        predict_chattering(steering_plant(), sta_controller())


def test_no_limit_cycle_below_the_delay_margin():
    plant, smc = steering_plant(), smc_controller()
    for delay in (0.0, 0.03, 0.058):  # the delay margin is 58.9 ms
        assert predict_chattering(plant, smc, delay=delay).amplitude is None
    assert predict_chattering(plant, smc, delay=0.06).frequency == pytest.approx(30.7, rel=0.02)
    resp = simulate_delayed(plant, smc, 4.0, delay=0.05, x0={"psi": 0.05})
    s, t = np.abs(resp.outputs["s"]), resp.time
    assert np.max(s[t > 3.0]) < 0.1 * np.max(s[(t > 1.0) & (t < 2.0)])  # dies out


@pytest.mark.parametrize("delay", [0.07, 0.1])
def test_limit_cycle_above_the_margin_matches_simulation(delay):
    plant, smc = steering_plant(), smc_controller()
    predicted = predict_chattering(plant, smc, delay=delay)
    resp = simulate_delayed(plant, smc, 5.0, delay=delay, x0={"psi": 0.05})
    amplitude, frequency = _cycle(resp.time, resp.outputs["s"], 2.0)
    assert predicted.amplitude == pytest.approx(amplitude, rel=0.10)
    assert predicted.frequency == pytest.approx(frequency, rel=0.10)
    assert predicted.amplitude > 0.5  # S leaves the boundary layer (eps = 0.5)


def test_discrete_time_workaround():
    # H(z) = k / (z (z - 1)): phase -3 theta / 2 - pi / 2 reaches -pi at theta = w T = pi / 3,
    # where |H| = k; a saturation then cycles at w = pi / (3 T) with N(a) = 1 / k.
    T, k = 0.1, 2.0
    Hd = ct.tf([k], [1, -1, 0], dt=T)
    omega = np.linspace(0.01, 0.999 * np.pi / T, 1000)
    _, found = _saturation_cycles(-Hd(np.exp(1j * omega * T)), omega)
    (a, w), = found
    assert w == pytest.approx(np.pi / (3 * T), rel=1e-3)
    df = ct.describing_function(ct.saturation_nonlinearity(1.0), a)
    assert df == pytest.approx(1 / k, rel=1e-3)


@pytest.mark.skipif(
    tuple(int(p) for p in ct.__version__.split(".")[:3]) > (0, 10, 2),
    reason="the discrete-time frequency bug is checked in python-control 0.10.2; a later "
    "version may have fixed it (our workaround, tested above, does not depend on it)",
)
def test_python_control_misreads_discrete_frequencies():
    # python-control 0.10.2 itself reads the contour's imaginary part, sin(w T), as w
    # (the reason for the workaround above), on H(z) = k / (z (z - 1)).
    T, k = 0.1, 2.0
    Hd = ct.tf([k], [1, -1, 0], dt=T)
    omega = np.linspace(0.01, 0.999 * np.pi / T, 1000)
    raw = ct.describing_function_response(Hd, ct.saturation_nonlinearity(1.0),
                                          np.linspace(1, 5, 100), omega=omega, refine=False)
    assert raw.intersections[0][1] == pytest.approx(np.sin(np.pi / 3), rel=1e-3)


def test_sampled_smc_prediction_against_a_held_simulation():
    # S_{k+1} = (1 - beta T / eps) S_k inside the layer with exact cancellation: stable up
    # to T = 2 eps / beta = 50 ms. The plant's damping moves the bound to 62-65 ms (H(-1)
    # reaches 1 there); beyond it S alternates from sample to sample, at pi / T.
    plant, smc = steering_plant(), smc_controller()
    assert predict_chattering(plant, smc, period=0.05).amplitude is None
    quiet = simulate_delayed(plant, smc, 4.0, hold=0.05, x0={"psi": 0.05})
    assert np.max(np.abs(quiet.outputs["s"][quiet.time > 3.0])) < 1e-4
    # A period-2 sequence S_k = (-1)^k a with a > eps has sat(S_k / eps) = (-1)^k exactly,
    # so a = eps H(-1): no describing-function approximation (the held simulation's S
    # between samples differs by under 1 %).
    for T in (0.08, 0.1):
        alternating = predict_chattering(plant, smc, period=T)
        assert alternating.frequency == pytest.approx(np.pi / T)
        resp = simulate_delayed(plant, smc, 4.0, hold=T, x0={"psi": 0.05})
        amplitude, frequency = _cycle(resp.time, resp.outputs["s"], 2.0)
        assert frequency == pytest.approx(np.pi / T, rel=0.01)
        assert alternating.amplitude == pytest.approx(amplitude, rel=0.01)


@pytest.mark.parametrize(("T", "rel"), [(0.04, 0.10), (0.045, 0.15), (0.05, 0.20)])
def test_sampled_smc_with_one_period_of_delay(T, rel):
    # One sample of computation delay: a cycle from 40 ms (none predicted at 35 ms). The
    # frequency holds to 2 %; the describing function underestimates the amplitude more as
    # T grows (the cycle's shape is less sinusoidal): within 10 % only at 40 ms.
    plant, smc = steering_plant(), smc_controller()
    delayed = predict_chattering(plant, smc, period=T, delay=T)
    resp = simulate_delayed(plant, smc, 4.0, hold=T, delay=T, x0={"psi": 0.05})
    amplitude, frequency = _cycle(resp.time, resp.outputs["s"], 2.0)
    assert delayed.frequency == pytest.approx(frequency, rel=0.02)
    assert delayed.amplitude == pytest.approx(amplitude, rel=rel)
    assert delayed.amplitude < amplitude


def test_sampled_delay_must_be_whole_periods():
    plant, smc = steering_plant(), smc_controller()
    with pytest.raises(ValueError, match="whole number of periods"):
        predict_chattering(plant, smc, period=0.02, delay=0.03)


def test_ismc_has_the_smcs_margin_order():
    plant = steering_plant()
    assert predict_chattering(plant, ismc_controller(), delay=0.04).amplitude is None
    assert predict_chattering(plant, ismc_controller(), delay=0.1).amplitude is not None


def test_simulate_delayed_names_bad_x0_and_batch_lengths():
    plant, smc = steering_plant(), smc_controller()
    with pytest.raises(TypeError, match=r"x0 must be a dict of state name .* got \[0, 0, 1\]"):
        simulate_delayed(plant, smc, 0.1, x0=[0, 0, 1])
    with pytest.raises(ValueError, match="x0 has unknown state 'yaw'"):
        simulate_delayed(plant, smc, 0.1, x0={"yaw": 1.0})
    with pytest.raises(ValueError, match=r"share one batch length.*beta.*: 2.*'d'.*: 3"):
        simulate_delayed(plant, smc, 0.1, params={"beta": np.array([10.0, 20.0])},
                         inputs={"d": lambda t: np.zeros(3)})


def test_a_held_delayed_run_of_a_static_law_is_the_sampled_loop_with_a_delay_in_seconds():
    # hold = T, delay = tau: the plant gets the moment computed at the last t_k
    # with t_k + tau <= t, which is simulate_sampled(period=T, delay_time=tau) for
    # a law without states. Two integrations (RK4 at 1 ms with a history buffer,
    # RK45 between the switching instants) agree to their own accuracy.
    plant, smc, T, tau = steering_plant(), smc_controller(), 0.05, 0.02
    fixed = simulate_delayed(plant, smc, 4.0, hold=T, delay=tau, x0={"psi": 0.5})
    sampled = simulate_sampled(plant, smc, 4.0, period=T, delay_time=tau, x0={"psi": 0.5},
                               rtol=1e-10, atol=1e-12)
    every = slice(None, None, 10)  # the 10 ms output grid of simulate_sampled
    np.testing.assert_allclose(sampled.outputs["psi"], fixed.states["psi"][every], atol=1e-9)
    np.testing.assert_allclose(sampled.outputs["tau"], fixed.outputs["tau_applied"][every],
                               atol=1e-6)
    # With a state the two differ: the hold samples only the command, the ISMC's
    # integral runs on continuously in simulate_delayed and by forward Euler at
    # the samples in simulate_sampled, a difference of order T in z.
    fixed = simulate_delayed(plant, ismc_controller(), 4.0, hold=T, delay=tau,
                             x0={"psi": 0.5})
    sampled = simulate_sampled(plant, ismc_controller(), 4.0, period=T, delay_time=tau,
                               x0={"psi": 0.5})
    gap = np.max(np.abs(sampled.states["ismc_z"] - fixed.states["ismc_z"][every]))
    assert 0.1 * T < gap < T


def test_a_fixed_step_response_is_a_python_control_response():
    plant, smc = steering_plant(), smc_controller()
    one = simulate_delayed(plant, smc, 0.2, delay=0.02, x0={"psi": 1.0})
    resp = one.to_response()
    assert resp.output_labels == ["tau", "s", "e1", "tau_applied"]
    assert resp.state_labels == ["v", "r", "psi"] and resp.ntraces == 0
    for name, values in (*one.outputs.items(), *one.states.items()):
        where = resp.outputs if name in one.outputs else resp.states
        np.testing.assert_array_equal(where[name], values)
    assert one.plot().axes.shape == (4, 1)
    # a batch: one trace per run, python-control's (signals, traces, times)
    batch = simulate_delayed(plant, smc, 0.2, delay=0.02, x0={"psi": 1.0},
                             params={"beta": np.array([10.0, 20.0, 30.0])})
    traces = batch.to_response()
    assert traces.ntraces == 3 and traces.trace_labels == ["run 0", "run 1", "run 2"]
    np.testing.assert_array_equal(traces.states["psi"], batch.states["psi"].T)
    np.testing.assert_array_equal(traces.outputs["tau"], batch.outputs["tau"].T)
    # run 1 has the default beta = 20: the single run
    np.testing.assert_allclose(traces.outputs["tau"][1], one.outputs["tau"], rtol=1e-12)


def test_a_fixed_step_response_goes_to_pandas():
    pandas = pytest.importorskip("pandas")
    batch = simulate_delayed(steering_plant(), smc_controller(), 0.1, delay=0.02,
                             x0={"psi": 1.0}, params={"beta": np.array([10.0, 20.0])})
    frame = batch.to_pandas()
    assert isinstance(frame, pandas.DataFrame) and len(frame) == 2 * batch.time.size
    np.testing.assert_array_equal(frame["psi"], batch.states["psi"].T.reshape(-1))
