"""The traced equations and the compiled batch engine: exactness, scipy's steps, fallbacks."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import auv_control as ac
from auv_control import (
    Block,
    RemusParameters,
    SimulationError,
    SteeringParameters,
    TraceError,
    batch_derivatives,
    block_of,
    closed_loop,
    compile_loop,
    simulate_batch,
    trace_block,
)
from auv_control.simulation import batch as batch_module
from auv_control.simulation import kernel as kernel_module

P = SteeringParameters.paper()
R = RemusParameters.prestero()
PD = Block("pd", inputs=["psi_d", "r", "psi"], outputs=["tau"],
           output=lambda t, x, u, p: [-p["kp"] * (u[2] - u[0]) - p["kd"] * u[1]],
           params={"kp": 60.0, "kd": 30.0})


def _loops():
    plant = ac.steering_plant()
    return {
        "smc": closed_loop(plant, ac.smc_controller()),
        "ismc": closed_loop(plant, ac.ismc_controller()),
        "ismc-wrap-tanh-printed": closed_loop(
            plant, ac.ismc_controller(wrap=True, boundary="tanh", law="printed")),
        "sta": closed_loop(plant, ac.sta_controller()),
        "pid": closed_loop(plant, ac.pid_controller(60.0, 5.0, 30.0)),
        "lqr": closed_loop(plant, ac.lqr_controller(plant, [0, 0, 1, 0.25], 1e-4)),
        "smc-moment-actuator": closed_loop(plant, ac.smc_controller(),
                                           actuator=ac.moment_actuator(100.0)),
        "remus-smc-fin": closed_loop(ac.remus_steering_plant(R), ac.smc_controller(R),
                                     actuator=ac.rudder_actuator()),
        "remus-ismc-fin-rate": closed_loop(ac.remus_steering_plant(R), ac.ismc_controller(R),
                                           actuator=ac.rudder_actuator(max_rate=0.5)),
        "user-pd": closed_loop(plant, PD.nlsys()),
    }


LOOPS = _loops()


@pytest.mark.parametrize("name", sorted(LOOPS))
def test_traced_code_is_the_numpy_equations_to_the_bit(name):
    # The traced code performs the same floating-point operations in the same order as
    # the block's numpy functions, so both give identical numbers, states and outputs,
    # at random points (inside and outside every saturation).
    block = block_of(LOOPS[name])
    functions = trace_block(block).functions()
    rng = np.random.default_rng(7)
    p = np.array([float(v) for v in block.params.values()])
    for _ in range(25):
        x = rng.normal(scale=2.0, size=len(block.states))
        u = rng.normal(size=len(block.inputs))
        t = float(rng.uniform(0, 10))
        dx, y = np.empty(len(block.states)), np.empty(len(block.outputs))
        functions["update"](t, x, u, p, dx)
        functions["output"](t, x, u, p, y)
        np.testing.assert_array_equal(dx, np.asarray(block.update(t, x, list(u),
                                                                  dict(block.params)), float))
        np.testing.assert_array_equal(y, np.asarray(block.outputs_of(t, x, list(u),
                                                                     dict(block.params)), float))


@pytest.mark.parametrize(
    ("output", "match"),
    [
        (lambda t, x, u, p: [1.0 if u[0] > 0 else -1.0], "Python control flow on a signal"),
        (lambda t, x, u, p: [float(u[0])], "converted to a Python number"),
        (lambda t, x, u, p: [np.interp(u[0], [0, 1], [0, 1])], "np.interp is not among"),
        (lambda t, x, u, p: [u[0], u[0]], "returned 2 entries for 1"),
        (lambda t, x, u, p: [u[0].conjugate()], "AttributeError on a traced value"),
    ],
)
def test_untraceable_equations_are_refused_with_the_reason(output, match):
    block = Block("odd", ["e"], ["u"], output=output)
    with pytest.raises(TraceError, match=f"block 'odd' cannot be compiled: .*{match}"):
        trace_block(block)


def _run_params(loop, n_runs, seed):
    rng = np.random.default_rng(seed)
    names = trace_block(loop).params
    values = np.tile([float(loop.params[k]) for k in names], (n_runs, 1))
    for j, name in enumerate(names):
        if name in SteeringParameters.fields() and name not in ("m", "u0"):
            values[:, j] *= rng.uniform(0.9, 1.1, n_runs)
    return names, values


@pytest.mark.parametrize("name", ["smc", "ismc", "remus-smc-fin"])
def test_compiled_runs_take_scipy_rk45_steps(name):
    # Each run is integrated as one solve_ivp(method='RK45') of it would be: the same
    # number of right-hand-side evaluations, and the same states to 1e-9 (rounding in
    # the sums of the error estimate, which cancel to 1e-7 of their terms, moves a step
    # by ~1e-9 of itself; a different step sequence would differ by the tolerance).
    loop = block_of(LOOPS[name])
    kernel = compile_loop(loop)
    names, params = _run_params(loop, 6, seed=3)
    x0 = np.zeros((6, len(loop.states)))
    x0[:, loop.states.index(loop.states[0].split("_")[0] + "_psi")] = 1.0
    times = np.linspace(0.0, 10.0, 101)
    constant = np.zeros((6, len(loop.inputs)))
    constant[:, loop.inputs.index("psi_d")] = 0.3
    inputs = (constant, np.zeros_like(constant), np.zeros_like(constant))
    states, outputs, nfev, status, _ = kernel.run(times, x0, params, inputs,
                                                  rtol=1e-7, atol=1e-9)
    assert np.all(status == 0)
    for i in range(6):
        rhs = batch_derivatives(loop, 1, lambda t, i=i: list(constant[i]),
                                {k: params[i, j] for j, k in enumerate(names)})
        ref = solve_ivp(rhs, (0.0, 10.0), x0[i], t_eval=times, rtol=1e-7, atol=1e-9)
        assert nfev[i] == ref.nfev
        np.testing.assert_allclose(states[i], ref.y, rtol=0, atol=1e-9)
        y = loop.outputs_of(times, ref.y, [constant[i, k] for k in range(len(loop.inputs))],
                            {k: params[i, j] for j, k in enumerate(names)})
        for k in range(len(loop.outputs)):
            np.testing.assert_allclose(outputs[i, k], np.broadcast_to(y[k], times.shape),
                                       rtol=1e-8, atol=1e-8)


LAG = Block("lag", ["u"], ["y"], states=["y"],
            update=lambda t, x, u, p: [(u[0] - x[0]) / p["T"]], params={"T": 0.5})


def test_a_table_is_interpolated_as_python_control_does_with_scipys_steps():
    # Three lags driven by c + a cos(w t) plus a table on an uneven grid (kinks inside
    # steps), against solve_ivp(RK45) with python-control's linear interpolation of the
    # table (fused.input_function). At a kink the rounding of the error estimate can flip
    # a step's acceptance (the module notes), and then the two take other steps: whether
    # one does depends on the compiler's arithmetic (it did with numba 0.68, LLVM's
    # contractions), not on the interpolation. So each is held to the exact solution (a
    # run at rtol 1e-13 with 0.01 s steps) within what RK45 at rtol 1e-7 reaches on this
    # input: both are within 1e-5 of it (measured: 2.5e-6 to 8.3e-6 and 1.7e-6 to
    # 7.1e-6), and the kernel takes about scipy's number of steps.
    from auv_control.simulation.fused import input_function

    kernel = compile_loop(LAG)
    rng = np.random.default_rng(5)
    tu = np.array([0.0, 0.3, 0.5, 1.2, 2.0, 3.0])
    uv = rng.normal(size=(3, 1, tu.size))
    c, a, w = np.array([[0.5], [0.0], [-1.0]]), np.array([[0.0], [2.0], [1.0]]), np.ones((3, 1))
    times, x0, params = np.linspace(0.0, 3.0, 31), np.zeros((3, 1)), np.array([[0.5]] * 3)
    states, outputs, nfev, status, _ = kernel.run(times, x0, params, (c, a, w),
                                                  table=(tu, uv), rtol=1e-7, atol=1e-9)
    assert np.all(status == 0)
    for i in range(3):
        table = input_function(tu, uv[i])

        def rhs(t, y, i=i, table=table):
            u = c[i, 0] + a[i, 0] * np.cos(w[i, 0] * t) + table(t)[0]
            return [(u - y[0]) / 0.5]

        ref = solve_ivp(rhs, (0.0, 3.0), x0[i], t_eval=times, rtol=1e-7, atol=1e-9)
        exact = solve_ivp(rhs, (0.0, 3.0), x0[i], t_eval=times, rtol=1e-13, atol=1e-14,
                          max_step=0.01)
        assert abs(nfev[i] - ref.nfev) <= 0.1 * ref.nfev
        np.testing.assert_allclose(ref.y, exact.y, rtol=0, atol=1e-5)
        np.testing.assert_allclose(states[i], exact.y, rtol=0, atol=1e-5)
        np.testing.assert_array_equal(outputs[i], states[i])
    # A table of one time adds a constant: 0.5 y' = u - y from rest, y = c (1 - exp(-2 t)).
    one = np.full((1, 1, 1), 0.75)
    zero = np.zeros((1, 1))
    states, *_ = kernel.run(times, zero, np.array([[0.5]]), (zero, zero, zero),
                            table=(tu[:1], one), rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(states[0, 0], 0.75 * (1 - np.exp(-2 * times)), rtol=0,
                               atol=1e-9)


@pytest.mark.parametrize(
    ("table", "match"),
    [
        ((np.array([0.0, 1.0]), np.zeros((2, 1, 3))), r"table: the values must have the shape "
         r"\(N, n_u, n_tu\) = \(1, 1, 2\) of the runs, inputs and times tu \(shape \(n_tu,\)\), "
         r"got \(2, 1, 3\) for tu of shape \(2,\)"),
        ((np.zeros((1, 2)), np.zeros((1, 1, 2))), r"got \(1, 1, 2\) for tu of shape \(1, 2\)"),
        ((np.array([0.0, 1.0, 1.0]), np.zeros((1, 1, 3))),
         r"table: the times tu must be strictly increasing, got \[0. 1. 1.\]"),
    ],
)
def test_a_table_of_the_wrong_shape_or_times_is_refused(table, match):
    zero = np.zeros((1, 1))
    with pytest.raises(ValueError, match=match):
        compile_loop(LAG).run(np.array([0.0, 1.0]), zero, np.array([[0.5]]),
                              (zero, zero, zero), table=table, rtol=1e-7, atol=1e-9)


@pytest.mark.parametrize("controller", ["smc", "ismc"])
def test_compiled_engine_is_accurate_to_its_tolerance(controller):
    # Against DOP853 at 1e-12 (the numpy engine), both engines at rtol 1e-10 are within
    # 1e-8 in every state and output (global error of a contracting loop over 10 s), with
    # a constant and a cosine disturbance and a different plant per run.
    times = np.linspace(0.0, 10.0, 201)
    runs = {"N_r": P.N_r * np.array([0.8, 1.0, 1.2]), "Y_v": P.Y_v * np.array([1.2, 1.0, 0.8])}
    common = {"controller": controller, "x0": [0, 0, 1.0], "psi_d": [0.0, 0.5, -0.5],
              "d": [0.0, 1.0, -2.0], "d_amplitude": 2.0}
    ref = simulate_batch(times, runs, method="DOP853", rtol=1e-12, atol=1e-14,
                         engine="numpy", **common)
    res = simulate_batch(times, runs, rtol=1e-10, atol=1e-12, engine="compiled", **common)
    assert res.engine == "compiled" and ref.engine == "numpy"
    np.testing.assert_allclose(res.states, ref.states, rtol=0, atol=1e-8)
    for name in ref.outputs:
        scale = max(1.0, float(np.max(np.abs(ref.outputs[name]))))
        np.testing.assert_allclose(res.outputs[name], ref.outputs[name], rtol=0,
                                   atol=1e-8 * scale, err_msg=name)


def test_auto_uses_the_compiled_engine_when_it_can_and_says_so():
    many = {"psi_d": np.zeros(batch_module.AUTO_COMPILED_RUNS)}
    assert simulate_batch([0.0, 0.5], **many).engine == "compiled"
    assert simulate_batch([0.0, 0.5], psi_d=np.zeros(999)).engine == "numpy"  # not worth it
    assert simulate_batch(1.0, engine="compiled").engine == "compiled"
    assert simulate_batch(0.5, method="DOP853", **many).engine == "numpy"
    assert simulate_batch(0.5, tolerance="pooled", **many).engine == "numpy"
    assert simulate_batch(0.5, d=lambda t: 0.0, **many).engine == "numpy"
    # A table look-up: valid numpy equations, but np.interp is not traced.
    table = Block("table", ["psi_d", "r", "psi"], ["tau"],
                  output=lambda t, x, u, p: [np.interp(u[2] - u[0], [-1, 1], [20, -20])])
    res = simulate_batch([0.0, 0.5], controller=table, x0=[0, 0, 0.1], **many)
    assert res.engine == "numpy"
    with pytest.raises(ValueError, match="engine='compiled' cannot run this batch: block "
                       "'batch' cannot be compiled: np.interp is not among"):
        simulate_batch(1.0, controller=table, engine="compiled")
    with pytest.raises(ValueError, match=r"method='DOP853' \(it integrates with RK45\).*"
                       r"a callable d"):
        simulate_batch(1.0, method="DOP853", d=lambda t: 0.0, engine="compiled")
    with pytest.raises(ValueError, match="engine must be one of"):
        simulate_batch(1.0, engine="fast")
    with pytest.raises(ValueError, match=r"cannot run a sampled controller \(period\)"):
        simulate_batch(1.0, period=0.05, engine="compiled")


def test_a_monte_carlo_runs_one_engine_for_all_its_chunks(monkeypatch):
    # 1,200 runs in chunks of 400: 'auto' compiles for the study (n >= 1,000), so every
    # chunk runs compiled although each is below the batch threshold; a sampled study
    # and engine='numpy' run numpy; the engines' metrics agree to the tolerance.
    engines = []
    real = ac.studies.montecarlo.simulate_batch

    def spy(*args, **kwargs):
        result = real(*args, **kwargs)
        engines.append(result.engine)
        return result

    monkeypatch.setattr(ac.studies.montecarlo, "simulate_batch", spy)
    short = {"duration": 6.0, "tail": 1.0, "chunk_size": 400, "seed": 3}
    compiled = ac.monte_carlo(1200, **short)
    assert engines == ["compiled"] * 3
    engines.clear()
    numpy = ac.monte_carlo(1200, engine="numpy", **short)
    assert engines == ["numpy"] * 3
    np.testing.assert_allclose(compiled.metrics["settling_time"],
                               numpy.metrics["settling_time"], rtol=0, atol=1e-3)
    with pytest.raises(ValueError, match="cannot run a sampled controller"):
        ac.monte_carlo(4, period=0.05, engine="compiled")


def test_without_numba_the_numpy_engine_runs(monkeypatch):
    monkeypatch.setattr(batch_module, "compiled_available", lambda: False)
    assert simulate_batch([0.0, 0.5], psi_d=np.zeros(1000)).engine == "numpy"
    with pytest.raises(ValueError, match=r"numba, which is not installed \(pip install "
                       r"'auv_control\[fast\]'\)"):
        simulate_batch(1.0, engine="compiled")
    monkeypatch.setitem(__import__("sys").modules, "numba", None)
    with pytest.raises(ImportError, match="the compiled engine needs numba"):
        compile_loop(block_of(LOOPS["user-pd"]))


def test_a_diverging_run_is_named_by_the_compiled_engine():
    # Run 1's PD has a negative heading gain: psi grows like exp(t) past the bound.
    with pytest.raises(SimulationError, match="run 1 diverged"):
        simulate_batch(30.0, {"kp": np.array([60.0, -60.0, 60.0])}, controller=PD,
                       x0=[0, 0, 1.0], limit=1e3, engine="compiled")


def test_the_kernel_is_written_once_and_cached(monkeypatch, tmp_path):
    monkeypatch.setenv("AUV_CONTROL_CACHE", str(tmp_path))
    monkeypatch.setattr(kernel_module, "_LOADED", {})
    loop = block_of(LOOPS["user-pd"])
    first = compile_loop(loop)
    assert first.path.parent == tmp_path / "kernels" and first.path.exists()
    stamp = first.path.stat().st_mtime_ns
    monkeypatch.setattr(kernel_module, "_LOADED", {})
    second = compile_loop(loop)  # a new process would do the same: load, not rewrite
    assert second.path == first.path and second.path.stat().st_mtime_ns == stamp
    assert "def update(t, x, u, p, out):" in first.path.read_text()


def test_an_unwritable_cache_falls_back_to_one_private_directory(monkeypatch, tmp_path):
    blocked = tmp_path / "file"
    blocked.write_text("")  # a file where the directory should be: mkdir fails
    monkeypatch.setenv("AUV_CONTROL_CACHE", str(blocked))
    monkeypatch.setattr(kernel_module, "_PRIVATE", None)
    first, second = kernel_module._cache_dir(), kernel_module._cache_dir()
    assert first == second and first.is_dir() and blocked not in first.parents
