"""The engines of :func:`simulate_batch` (private): chunks, solves, outputs, failures.

``solve_chunks`` splits the runs into chunks and solves each with one of
three engines: the numpy engine (``_run_numpy``: one ``solve_ivp`` over the
flat state of all the chunk's runs, its right-hand side the blocks' array
equations), the compiled kernel (``_run_compiled``: every run stepped on its
own by :func:`compile_loop`'s machine code), or the sampled-data loop
(``sampled_batch.sampled_batch``). It keeps what `keep` asked for, chunk by chunk, and
turns a failure into a :class:`SimulationError` that names the run by its index
in the whole batch. The arguments arrive checked (``batch.py``).
"""

import numpy as np
from scipy.integrate import solve_ivp

from ..blocks.compose import batch_derivatives
from ..blocks.protocol import ModelRangeError
from .batch_inputs import rows_of
from .kernel import DIVERGED, FINISHED, TOO_SMALL_STEP
from .response import SimulationError, beyond_limit
from .sampled_batch import sampled_batch

__all__: list[str] = []


def solve_chunks(loop, times, state0, values, signals, solver, per_run_tolerance, limit, chunk,
                 kept, sampled, kernel):
    """States, outputs by name and RHS evaluations of all runs, `chunk` runs per solve.

    `state0` (nx, N) are the initial states, `values` the runs' parameters
    (numbers or arrays (N,)), `signals` their :class:`BatchInputs`, `kept` the
    pair ``(outputs, states)`` to keep (None each: all), `sampled` the
    arguments of the sampled-data loop (or None), `kernel` the compiled loop
    (or None: the numpy engine).
    """
    n_runs = state0.shape[1]
    # Chunks of at most `chunk` runs, as even as can be; each is one solve.
    bounds = np.linspace(0, n_runs, -(-n_runs // chunk) + 1).round().astype(int)
    chunked = bounds.size > 2
    result = {"outputs": None, "states": None, "nfev": 0}
    for first, stop in zip(bounds[:-1], bounds[1:], strict=True):
        runs = slice(int(first), int(stop))
        states, outputs, nfev = _solve_chunk(
            loop, times, state0[:, runs], {k: rows_of(v, runs) for k, v in values.items()},
            signals.rows(runs), solver, per_run_tolerance, limit,
            int(first) if chunked else None, sampled, kernel)
        _assemble(result, runs, n_runs, states, outputs, *kept, loop.states, whole=not chunked)
        # numpy: the solves' evaluations add up; compiled: the most any run needed.
        result["nfev"] = max(result["nfev"], nfev) if kernel else result["nfev"] + nfev
    return result["states"], result["outputs"], int(result["nfev"])


def _solve_chunk(loop, times, state0, values, signals, solver, per_run_tolerance, limit, first,
                 sampled, kernel):
    """States (n, nx, n_t), outputs and RHS evaluations of the runs of one solve.

    `values` are the runs' parameters, `signals` their :class:`BatchInputs`;
    `first` is the index in the batch of the chunk's first run (None for a
    batch in one solve), so that errors name the run by its index in the batch.
    """
    n_runs = state0.shape[1]
    inputs = signals.function()
    if sampled is not None:
        parts, name, period, delay = sampled
        res = sampled_batch(*parts, loop, name, times, period, delay, inputs, values, state0,
                            solver, per_run_tolerance, limit, first=first)
        return res.states, dict(res.outputs), res.nfev
    offset = first or 0
    if kernel is not None:
        states, outputs, nfev = _run_compiled(
            kernel, loop, times, state0, values, signals, n_runs, solver["rtol"],
            solver["atol"], solver["max_step"], limit, offset)
    else:
        states, outputs, nfev = _run_numpy(
            loop, times, state0, values, signals, inputs, n_runs, solver["method"],
            solver["rtol"], solver["atol"], solver["max_step"], per_run_tolerance, offset)
        bad = beyond_limit(states, limit).any(axis=1)  # the kernel checks its own
        for value in outputs.values():
            bad |= beyond_limit(value, limit)
        if np.any(bad):
            run, k = np.unravel_index(int(np.argmax(bad.ravel())), bad.shape)
            _diverged(run, times, max(k - 1, 0), loop.states, states, limit, offset)
    return states, outputs, nfev


def _diverged(run, times, good, labels, states, limit, offset=0):
    """Raise the error of run `run` of a chunk whose first run is `offset` in the batch."""
    raise SimulationError(
        f"batched simulation: run {offset + run} diverged (a state or output is non-finite or "
        f"beyond {limit:g})",
        times[good], dict(zip(labels, states[run, :, good].tolist(), strict=True)),
        hint="the loop diverged; check params and gains",
    )


def _run_compiled(kernel, loop, times, state0, values, signals, n_runs, rtol, atol, max_step,
                 limit, offset=0):
    """States (N, nx, n_t), outputs by name (N, n_t) and nfev from the compiled kernel.

    After the runs, the loop's range check (its ``check``, if any) is called at
    each output time before the first run stopped (the numpy engine calls it in
    the right-hand side), so that a range error comes before a failure.
    """
    column = lambda v: np.broadcast_to(np.asarray(v, dtype=float), (n_runs,))  # noqa: E731
    p = {**loop.params, **values}
    params = np.stack([column(p[k]) for k in kernel.traced.params], axis=1)
    constants, table = signals.kernel_arrays()
    states, ys, nfev, status, stop = kernel.run(
        times, state0.T, params, constants, table=table, rtol=rtol, atol=atol,
        max_step=max_step, limit=limit)
    check = getattr(loop, "check", None)
    if check is not None:
        ended = stop[status != FINISHED]
        reached = int(np.searchsorted(times, ended.min(), side="left")) if ended.size else None
        u = [np.broadcast_to(value, (n_runs, times.size)) for value in signals.grid()]
        for j in range(times.size)[:reached]:
            try:
                check(times[j], states[:, :, j].T, [value[:, j] for value in u], p)
            except ModelRangeError as err:
                raise _left_range(err, times[j]) from err
    failed = np.flatnonzero(status == TOO_SMALL_STEP)
    if failed.size:
        run = int(failed[0])
        good = max(int(np.searchsorted(times, stop[run], side="right")) - 1, 0)
        raise SimulationError(
            f"batched integration failed (required step size is less than spacing between "
            f"numbers); run {offset + run} is the first that failed",
            float(stop[run]), dict(zip(loop.states, states[run, :, good].tolist(), strict=True)),
            hint="a perturbation or gains that make a loop diverge can cause this; "
            "check params and gains",
        )
    diverged = np.flatnonzero(status == DIVERGED)
    if diverged.size:  # the kernel checked every state and output at the output times
        run = int(diverged[0])
        first_bad = int(np.searchsorted(times, stop[run], side="left"))
        _diverged(run, times, max(first_bad - 1, 0), loop.states, states, limit, offset)
    outputs = {name: ys[:, j] for j, name in enumerate(loop.outputs)}
    return states, outputs, int(nfev.max(initial=0))


def _run_numpy(loop, times, state0, values, signals, inputs, n_runs, method, rtol, atol,
              max_step, per_run_tolerance, offset=0):
    """States (N, nx, n_t), outputs by name (N, n_t) and nfev from one solve_ivp."""
    labels = loop.states
    rhs = batch_derivatives(loop, n_runs, inputs, values)
    scale = np.sqrt(n_runs) if per_run_tolerance else 1.0
    try:
        with np.errstate(over="ignore", invalid="ignore"):
            sol = solve_ivp(
                rhs, (times[0], times[-1]), state0.ravel(), method=method, t_eval=times,
                rtol=rtol / scale, atol=atol / scale, max_step=max_step,
            )
    except ModelRangeError as err:  # a block's equations left their range
        raise _left_range(err, times[0]) from err
    nx = len(labels)
    # solve_ivp's y is an empty list (not an array) when no output time was reached
    if sol.status != 0 or np.shape(sol.y)[-1] != times.size:
        last = sol.y[:, -1].reshape(nx, n_runs) if np.size(sol.y) else state0
        run = int(np.argmax(np.nan_to_num(np.abs(last), nan=np.inf).max(axis=0)))
        raise SimulationError(
            f"batched integration failed ({sol.message}); run {offset + run} has the largest "
            "state",
            sol.t[-1] if sol.t.size else times[0],
            dict(zip(labels, last[:, run].tolist(), strict=True)),
            hint="a perturbation or gains that make a loop diverge can cause this; "
            "check params and gains",
        )
    states = sol.y.reshape(nx, n_runs, times.size).transpose(1, 0, 2)
    with np.errstate(over="ignore", invalid="ignore"):
        outputs = _outputs(loop, times, states, values, signals.grid())
    return states, outputs, int(sol.nfev)


def _left_range(err, time):
    """The SimulationError of a ModelRangeError `err`, at `time` if it has none."""
    return SimulationError(f"batched simulation: {err.reason}: a run left the model's range",
                           time if err.time is None else err.time, err.state)


def _row_of(value, states):
    """The index of the state whose row of `states` `value` is (a view), or None."""
    for j in range(states.shape[1]):
        row = states[:, j]
        if (value.__array_interface__["data"][0] == row.__array_interface__["data"][0]
                and value.strides == row.strides and value.shape == row.shape):
            return j
    return None


def _assemble(result, runs, n_runs, states, outputs, kept_outputs, kept_states, labels, whole):
    """Put what is kept of one chunk's `states` and `outputs` into `result`."""
    if whole:  # one solve: its arrays are the result (kept ones copied, the rest freed)
        if kept_outputs is None:
            result["states"], result["outputs"] = states, outputs
        else:
            result["states"] = states[:, [labels.index(k) for k in kept_states]]
            result["outputs"] = {k: np.array(outputs[k]) for k in kept_outputs}
        return
    rows = list(range(len(labels))) if kept_states is None else [
        labels.index(k) for k in kept_states]
    names = tuple(outputs) if kept_outputs is None else kept_outputs
    if result["outputs"] is None:  # the first chunk: allocate the whole batch
        n_t = states.shape[2]
        result["states"] = np.empty((n_runs, len(rows), n_t))
        result["outputs"] = {}
        for k in names:
            j = _row_of(outputs[k], states) if kept_outputs is None else None
            # As in one solve, an output that is a state's row is a view of `states`.
            result["outputs"][k] = (result["states"][:, j] if j is not None
                                    else np.empty((n_runs, n_t), dtype=outputs[k].dtype))
    result["states"][runs] = states[:, rows]
    for k in names:
        target = result["outputs"][k]
        if kept_outputs is not None or _row_of(target, result["states"]) is None:
            target[runs] = outputs[k]


def _outputs(loop, times, states, values, u):
    """The loop's outputs on the whole grid at once, shape (N, n_t) each; `u` its inputs there."""
    n_runs, nx, n_t = states.shape
    shape = (n_runs, n_t)
    column = lambda v: v[:, None] if np.ndim(v) == 1 else v  # noqa: E731
    p = {**loop.params, **{k: column(v) for k, v in values.items()}}
    x = states.transpose(1, 0, 2)
    y = loop.output(times, x, u, p)
    # A full-shaped output is kept as it is (a state's row is a view of `states`,
    # as before the protocol); numbers and per-run columns are broadcast.
    return {name: value if isinstance(value, np.ndarray) and value.shape == shape
            else np.broadcast_to(value, shape).copy()
            for name, value in zip(loop.outputs, y, strict=True)}
