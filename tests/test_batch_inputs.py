"""simulate_batch's `inputs`: any loop input, constant or varying in time, on both engines.

The references are single runs of :func:`simulate` on the IO closed loop, which
samples its inputs at the output times and interpolates them linearly, as
python-control's ``input_output_response`` does; the batch must do the same.
"""

import dataclasses

import numpy as np
import pytest

from auv_control import (
    Block,
    ModelRangeError,
    SimulationError,
    closed_loop,
    compiled_available,
    simulate,
    simulate_batch,
    smc_controller,
    steering_plant,
)
from auv_control.simulation import batch as batch_module

T = np.linspace(0.0, 3.0, 61)
#: Tighter than test_batch.py's 1e-10: an input interpolated linearly has a kink at every
#: time of T, where the solver's error estimate is optimistic; at 1e-10 simulate's own
#: moment tau (~350 x the yaw rate's error) is 5e-6 N m off a DOP853 solve at 1e-13.
TIGHT = {"rtol": 1e-11, "atol": 1e-13}
#: Agreement with simulate (max abs difference in each output's unit, plus AGREE_REL of
#: the value for the moment tau, ~100 N m), as in test_batch.py.
AGREE, AGREE_REL = 1e-6, 1e-8
OUTPUTS = ("psi", "r", "v", "tau", "s", "e1")
X0 = [0.0, 0.0, 0.3]
ENGINES = ["numpy", pytest.param("compiled", marks=pytest.mark.skipif(
    not compiled_available(), reason="the compiled engine needs numba, which is not installed"))]
HAS_CHECK = "check" in {field.name for field in dataclasses.fields(Block)}

# A PD law with a feedforward moment u_ff [N m]: an input of the loop that is neither a
# reference nor the disturbance.
PD_FF = Block("pdff", inputs=["psi_d", "r", "psi", "u_ff"], outputs=["tau"],
              output=lambda t, x, u, p: [-p["kp"] * (u[2] - u[0]) - p["kd"] * u[1] + u[3]],
              params={"kp": 60.0, "kd": 30.0})


def ramp(t):
    return 0.2 * t


def smooth_step(t):  # from 0 to 1 rad around t = 1 s, within some 0.5 s
    return 0.5 * (1.0 + np.tanh((t - 1.0) / 0.2))


def _agree(res, i, ref, outputs=OUTPUTS):
    for name in outputs:
        np.testing.assert_allclose(getattr(res, name)[i], ref.outputs[name], rtol=AGREE_REL,
                                   atol=AGREE, err_msg=name)


# Each form: the batch's inputs, and run i's psi_d for simulate (a callable stays one).
FORMS = {
    "array over time": (lambda: ramp(T), lambda i: ramp(T)),
    "callable": (lambda: smooth_step, lambda i: smooth_step),
    "callable per run": (lambda: lambda t: np.array([ramp(t), smooth_step(t)]),
                         lambda i: (ramp, smooth_step)[i]),
    "table per run": (lambda: np.stack([ramp(T), smooth_step(T)]),
                      lambda i: (ramp(T), smooth_step(T))[i]),
}


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("form", sorted(FORMS))
def test_a_reference_over_time_agrees_with_simulate_run_by_run(form, engine):
    batch_value, run_value = FORMS[form]
    a1 = np.array([1.0, 2.0])
    res = simulate_batch(T, {"a1": a1}, x0=X0, inputs={"psi_d": batch_value()}, engine=engine,
                         **TIGHT)
    assert res.engine == engine and res.psi.shape == (2, T.size)
    for i in range(2):
        loop = closed_loop(steering_plant(), smc_controller(a1=a1[i]))
        _agree(res, i, simulate(loop, T, psi_d=run_value(i), x0=X0, **TIGHT))


@pytest.mark.parametrize("engine", ENGINES)
def test_chunks_take_their_own_rows_of_the_tables(engine):
    # One run per solve: each chunk gets its row of the tables; the compiled engine steps
    # every run on its own (the same numbers), the numpy engine's per-run tolerance is then
    # a single run's: two solves at 1e-11 whose global errors differ (2e-9 measured).
    table = np.stack([ramp(T), smooth_step(T), -ramp(T)])
    common = {"x0": X0, "inputs": {"psi_d": table, "d": lambda t: np.array([0.0, 1.0, 2.0]) * t},
              "engine": engine, **TIGHT}
    whole, chunked = simulate_batch(T, **common), simulate_batch(T, chunk=1, **common)
    np.testing.assert_allclose(chunked.states, whole.states, rtol=0,
                               atol=0 if engine == "compiled" else 1e-8)


@pytest.mark.parametrize("engine", ENGINES)
def test_a_disturbance_table_adds_to_the_cosine_and_a_reference_table(engine):
    # simulate() samples the whole d, cosine included, at T: on a 2.5 ms grid its
    # interpolation error of 2 cos t is below 2 dt^2 / 8 = 1.6e-6 N m (test_batch.py).
    times = np.linspace(0.0, 2.0, 801)
    res = simulate_batch(times, x0=X0, d_amplitude=2.0, engine=engine, **TIGHT,
                         inputs={"psi_d": ramp(times), "d": 3.0 * smooth_step(times)})
    loop = closed_loop(steering_plant(), smc_controller())
    ref = simulate(loop, times, psi_d=ramp, d=lambda t: 3.0 * smooth_step(t) + 2.0 * np.cos(t),
                   x0=X0, **TIGHT)
    _agree(res, 0, ref)


@pytest.mark.parametrize("engine", ENGINES)
def test_a_feedforward_input_of_a_controller_block_is_driven(engine):
    feedforward = np.stack([5.0 * np.sin(2.0 * T), 10.0 * smooth_step(T)])
    res = simulate_batch(T, controller=PD_FF, x0=X0, inputs={"u_ff": feedforward},
                         engine=engine, **TIGHT)
    loop = closed_loop(steering_plant(), PD_FF.nlsys())
    for i in range(2):
        ref = simulate(loop, T, x0=X0, inputs={"u_ff": feedforward[i]}, **TIGHT)
        _agree(res, i, ref, ("psi", "r", "v", "tau"))
    # A feedforward that cancels a constant disturbance leaves the undisturbed run; an
    # input not given is 0.
    cancelled = simulate_batch(T, controller=PD_FF, x0=X0, d=[2.0, -1.0], engine=engine,
                               inputs={"u_ff": [-2.0, 1.0]}, **TIGHT)
    quiet = simulate_batch(T, controller=PD_FF, x0=X0, engine=engine, **TIGHT)
    np.testing.assert_allclose(cancelled.psi, np.repeat(quiet.psi, 2, axis=0), rtol=0,
                               atol=1e-9)


@pytest.mark.parametrize("engine", ENGINES)
def test_the_rate_fed_forward_removes_the_ramps_lag(engine):
    # With r_d = psi_d' and rdot_d = psi_d'' = 0 the nominal loop's surface obeys
    # s' = -(beta/eps) s inside the layer, e1' = -a1 e1 + s: the error decays to 0, while
    # without r_d it settles at -0.1 (1/a1 + eps/beta) (simulate_batch's example).
    times = np.linspace(0.0, 20.0, 201)
    ff = smc_controller(feedforward=True)
    res = simulate_batch(times, controller=ff, engine=engine,
                         inputs={"psi_d": lambda t: 0.1 * t, "r_d": [0.0, 0.1]})
    np.testing.assert_allclose(res.e1[:, -1], [-0.1 * (1.0 + 0.5 / 20.0), 0.0], rtol=0,
                               atol=1e-6)


@pytest.mark.parametrize("engine", ENGINES)
def test_a_pulse_between_coarse_times_is_not_stepped_over(engine):
    # A one-sample pulse of psi_d (a triangle 0.2 s wide) after 1.5 s at rest: by default
    # the largest step is T's spacing, as in simulate, so the loop responds as simulate's.
    times = np.linspace(0.0, 3.0, 31)
    pulse = np.where(np.isclose(times, 1.5), 1.0, 0.0)
    res = simulate_batch(times, inputs={"psi_d": pulse}, engine=engine, **TIGHT)
    ref = simulate(closed_loop(steering_plant(), smc_controller()), times, psi_d=pulse, **TIGHT)
    _agree(res, 0, ref)
    assert np.max(res.psi) > 0.05


def test_a_callable_in_inputs_is_seen_only_at_the_times_of_T():
    # A 100 N m pulse strictly between two times of T (spacing 0.05 s): sampled at T, as
    # simulate samples it, it is all zeros, and the run is the undisturbed one, bitwise.
    # The argument d, a callable of the numpy engine, is evaluated where the solver asks:
    # with steps of at most 0.01 s it feels the pulse.
    def pulse(t):
        return 100.0 if 1.01 < t < 1.04 else 0.0

    sampled = simulate_batch(T, x0=X0, inputs={"d": pulse})
    np.testing.assert_array_equal(sampled.states, simulate_batch(T, x0=X0).states)
    exact = simulate_batch(T, x0=X0, d=pulse, max_step=0.01)
    assert np.max(np.abs(exact.r - sampled.r)) > 0.1


def _with_check(monkeypatch, check):
    """Make simulate_batch's loop carry `check` (what a block's check becomes in a loop)."""
    real = batch_module.batch_loop

    def batch_loop(*args, **kwargs):
        loop, name, command = real(*args, **kwargs)
        return dataclasses.replace(loop, check=check), name, command

    monkeypatch.setattr(batch_module, "batch_loop", batch_loop)


@pytest.mark.skipif(not HAS_CHECK, reason="Block has no check field yet")
def test_the_compiled_engine_checks_the_range_at_every_output_time(monkeypatch):
    calls = []
    _with_check(monkeypatch, lambda t, x, u, p: calls.append((t, np.array(x),
                                                              [np.array(v) for v in u], p)))
    table = np.stack([ramp(T), smooth_step(T)])
    res = simulate_batch(T, {"a1": [1.0, 2.0]}, x0=X0, inputs={"psi_d": table},
                         engine="compiled")
    assert [c[0] for c in calls] == T.tolist()
    for j, (_, x, u, p) in enumerate(calls):
        np.testing.assert_array_equal(x, res.states[:, :, j].T)
        np.testing.assert_array_equal(u[0], table[:, j])  # psi_d, then d = 0
        np.testing.assert_array_equal(u[1], [0.0, 0.0])
        np.testing.assert_array_equal(p["a1"], [1.0, 2.0])


@pytest.mark.skipif(not HAS_CHECK, reason="Block has no check field yet")
@pytest.mark.parametrize("engine", ENGINES)
def test_a_run_out_of_range_is_a_simulation_error_on_both_engines(monkeypatch, engine):
    # psi follows the ramp 0.2 t, 0.205 rad behind (the doc example's lag), past 0.3 rad
    # near 2.5 s: a range error, not a divergence. The compiled engine checks at the output
    # times, the numpy engine at every evaluation of the right-hand side.
    free = simulate_batch(T, inputs={"psi_d": ramp(T)}, engine=engine)
    first = int(np.argmax(free.psi[0] > 0.3))

    def check(t, x, u, p):
        if np.any(np.abs(x[2]) > 0.3):
            raise ModelRangeError("|psi| > 0.3 rad", t, {"psi": float(np.max(x[2]))})

    _with_check(monkeypatch, check)
    with pytest.raises(SimulationError, match=r"batched simulation: \|psi\| > 0.3 rad: a run "
                       "left the model's range") as info:
        simulate_batch(T, inputs={"psi_d": ramp(T)}, engine=engine)
    assert T[first - 1] < info.value.time <= T[first] and info.value.state["psi"] > 0.3
    if engine == "compiled":
        assert info.value.time == T[first]


@pytest.mark.skipif(not HAS_CHECK, reason="Block has no check field yet")
@pytest.mark.skipif(not compiled_available(), reason="the compiled engine needs numba")
def test_the_range_check_sees_the_runs_up_to_the_first_that_stopped(monkeypatch):
    # Run 1's PD has a negative heading gain: its yaw rate runs away and passes the bound
    # 1e3 near 1.02 s. A range of 5 rad/s is left first: the range error is raised, at
    # the first output time past it; with a range of 1e4 rad/s the divergence is, and the
    # check never sees the NaN states of the stopped run.
    pd = Block("pd", inputs=["psi_d", "r", "psi"], outputs=["tau"],
               output=lambda t, x, u, p: [-p["kp"] * (u[2] - u[0]) - p["kd"] * u[1]],
               params={"kp": 60.0, "kd": 30.0})
    batch = {"controller": pd, "x0": [0, 0, 1.0], "engine": "compiled"}
    gains = {"kp": np.array([60.0, -60.0])}
    free = simulate_batch(1.0, gains, **batch)
    first = int(np.argmax(np.abs(free.r[1]) > 5.0))
    seen, bound = [], {"r": 5.0}

    def check(t, x, u, p):
        seen.append(np.array(x))
        if np.any(np.abs(x[1]) > bound["r"]):
            raise ModelRangeError(f"|r| > {bound['r']:g} rad/s", t)

    _with_check(monkeypatch, check)
    with pytest.raises(SimulationError, match=r"\|r\| > 5 rad/s: a run left") as info:
        simulate_batch(30.0, gains, limit=1e3, **batch)
    assert 0.5 < info.value.time == free.time[first]
    bound["r"], seen[:] = 1e4, []
    with pytest.raises(SimulationError, match="run 1 diverged"):
        simulate_batch(30.0, gains, limit=1e3, **batch)
    assert seen and all(np.all(np.isfinite(x)) for x in seen)


# A loop whose controller reads psi_ref, not psi_d, on a plant without d.
YAW = Block("yaw", ["tau"], ["r", "psi"], states=["r", "psi"],
            update=lambda t, x, u, p: [u[0] - x[0], x[0]])
PD_REF = Block("pdref", inputs=["psi_ref", "r", "psi"], outputs=["tau"],
               output=lambda t, x, u, p: [-4.0 * (u[2] - u[0]) - 2.0 * u[1]])


def test_zero_reference_and_disturbance_suit_a_loop_without_them():
    res = simulate_batch(T, plant=YAW, controller=PD_REF, psi_d=0.0, d=0.0, x0=[0.0, 1.0],
                         inputs={"psi_ref": smooth_step}, **TIGHT)
    ref = simulate(closed_loop(YAW, PD_REF), T, inputs={"psi_ref": smooth_step},
                   x0=[0.0, 1.0], **TIGHT)
    np.testing.assert_allclose(res.psi[0], ref.outputs["psi"], rtol=0, atol=1e-6)


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"inputs": [("psi_d", 1.0)]}, TypeError,
         "inputs must be a mapping of the loop's input names to signals, got list"),
        ({"inputs": {"psi_r": 1.0}}, ValueError,
         "inputs has unknown name 'psi_r' \\(did you mean 'psi_d'\\?\\); accepted: d, psi_d"),
        ({"inputs": {"psi_d": "1"}}, TypeError,
         r"inputs\['psi_d'\] must be a number, an array of shape \(N,\) \(one per run\), "
         r"\(n_t,\) or \(N, n_t\) \(over the times T\), or a callable f\(t\).*got '1'"),
        ({"inputs": {"psi_d": None}}, TypeError, r"inputs\['psi_d'\] must be .*got None"),
        ({"inputs": {"psi_d": [1.0, "x"]}}, TypeError, r"inputs\['psi_d'\] must be .*got list"),
        ({"inputs": {"psi_d": np.zeros((2, 5))}}, ValueError,
         r"inputs\['psi_d'\] must be .*with n_t = 2 \(the times T\); got shape \(2, 5\)"),
        ({"inputs": {"psi_d": np.zeros((1, 1, 2))}}, ValueError, r"got shape \(1, 1, 2\)"),
        ({"inputs": {"psi_d": []}}, ValueError, r"got shape \(0,\)"),
        ({"inputs": {"d": [0.0, np.nan]}}, ValueError, r"inputs\['d'\] has non-finite values"),
        ({"inputs": {"d": lambda t: np.inf}}, ValueError, r"inputs\['d'\] has non-finite"),
        ({"inputs": {"psi_d": lambda t: "x"}}, TypeError,
         r"inputs\['psi_d'\]: the callable must return a number or an array of shape \(N,\) "
         r"at every time t of T, got 'x' at t = 0.0"),
        ({"inputs": {"psi_d": lambda t: np.zeros((2, 2))}}, ValueError,
         r"inputs\['psi_d'\]: the callable must return a number or an array of shape \(N,\), "
         r"got shape \(2, 2\)"),
        ({"psi_d": 1.0, "inputs": {"psi_d": 1.0}}, ValueError,
         "psi_d is given twice: as the argument psi_d and in inputs"),
        ({"d": 1.0, "inputs": {"d": np.ones(2)}}, ValueError,
         "d is given twice: as the argument d and in inputs"),
        ({"psi_d": np.sin}, TypeError,
         r"psi_d must be a number .*; for a reference that varies in time give "
         r"inputs=\{'psi_d': psi_d\}"),
        ({"params": {"a1": [1.0, 2.0]}, "inputs": {"psi_d": [0.0, 1.0]}}, ValueError,
         r"inputs\['psi_d'\] has 2 values, as many as the runs and as the times T: give it as "
         r"an array of shape \(N, n_t\) = \(2, 2\)"),
        ({"params": {"a1": [1.0, 2.0]}, "inputs": {"psi_d": np.zeros((3, 2))}}, ValueError,
         r"disagree on the number of runs: params\['a1'\] has 2, inputs\['psi_d'\] has 3"),
        ({"plant": YAW, "controller": PD_REF, "psi_d": 0.5}, ValueError,
         r"psi_d = 0.5 is given, but the loop has no input 'psi_d' \(its inputs: psi_ref\)"),
        ({"plant": YAW, "controller": PD_REF, "d": [0.0, 1.0]}, ValueError,
         r"d = array\(\[0., 1.\]\) is given, but the loop has no input 'd'"),
        ({"plant": YAW, "controller": PD_REF, "d": lambda t: 0.0}, ValueError,
         r"d = <function .*> is given, but the loop has no input 'd'"),
        ({"plant": YAW, "controller": PD_REF, "d_amplitude": 2.0}, ValueError,
         r"d_amplitude = 2.0 is given, but the loop has no input 'd' \(its inputs: psi_ref\)"),
    ],
)
def test_rejections(kwargs, error, match):
    with pytest.raises(error, match=match):
        simulate_batch([0.0, 0.1], **kwargs)
