r"""The compiled sampled loop: the hybrid loop of :func:`simulate_sampled` in machine code.

The plant side (the plant and its actuators, the held commands among its
inputs) and the controller side (the sampled computer's map of one sample:
its outputs and its next state, forward Euler and the delay's shift register
included) are traced by :func:`trace_block` and compiled with numba, with the
whole sample loop: at each sample ``t_k`` the plant side's outputs, the
controller side's inputs (measurements, and the references at ``t_k``), its
outputs (checked against the divergence bound) and next state, the commands
held on the plant side's inputs (``offset`` seconds late, for a fraction of a
period of delay), then the plant side integrated over the sample interval by
the kernel's RK45 (``kernel._rk45``, scipy's step for step), restarted at each
sample as one ``solve_ivp`` per interval restarts, with the states recorded
at the output times by the dense output and the interval's last value the
dense output at its end, as ``solve_ivp``'s ``t_eval`` gives it. So a run
takes the steps the numpy engine's ``solve_ivp`` calls take, and its states
agree with them to the rounding of the error estimate's sums (~1e-9 and
below; at a kink, such as a fin's saturation, that can flip one step's
acceptance, after which both still meet the tolerance).

Each run of a batch is integrated on its own with the tolerances as given
(the numpy engine integrates a batch as one flat state with the tolerances
divided by ``sqrt(N)``): a run of the compiled batch is the compiled single
run with its values.

The plant side's free inputs (a disturbance) are constants per run, or a
table on the output times interpolated linearly (``np.interp``); the
controller side's (the references) are read at the samples only, so any
signal, a callable too, is evaluated there before the run. A callable that
feeds the plant side does not compile (it is evaluated between the samples).

The module is generated once per loop and cached on disk as the continuous
kernel's (``kernel.load_source``).
"""

import functools

import numpy as np

from ..blocks.protocol import ModelRangeError
from ..blocks.trace import TraceError, trace_block
from ._hybrid_sides import signal_over
from .kernel import (
    DIVERGED,
    FINISHED,
    TOO_SMALL_STEP,
    _interval,
    _rk45,
    compiled_available,
    load_source,
)
from .response import SimulationError

__all__: list[str] = []

#: Run status of a command beyond the divergence bound (the others: kernel.py's).
COMMAND = 3

#: Solver options the compiled engine takes (and ``method`` only as ``'RK45'``).
OPTIONS = ("rtol", "atol", "max_step", "method")


def _sampled_integrator(update, output, c_update, c_output, njit, module, n_side_outputs,
                        table=False):
    """The sample loop over a batch's runs, calling the compiled sides' functions.

    `update` and `output` are the plant side's (derivative, outputs),
    `c_update` and `c_output` the controller side's (next state, outputs);
    `n_side_outputs` is the number of the plant side's outputs. Without
    `table` the plant side's free inputs are constants (``uv[i, m, 0]``), with
    it they are interpolated on the times ``tu`` (at least two). The functions
    are moved into `module` before they are compiled (see ``kernel._integrator``).
    """

    def jit(function, **options):
        function.__module__ = module
        return njit(function, error_model="numpy", **options)

    @functools.partial(jit, inline="always")
    def constants(t, u, free, i, tu, uv, at):
        for m in range(free.size):
            u[free[m]] = uv[i, m, 0]

    interval = _interval(jit)

    @jit
    def tabled(t, u, free, i, tu, uv, at):
        j, x = interval(t, tu, at)
        for m in range(free.size):
            u[free[m]] = uv[i, m, j] * (1.0 - x) + uv[i, m, j + 1] * x

    inputs = tabled if table else constants

    @functools.partial(jit, inline="always")
    def rhs(t, y, out, args):
        u, free, i, tu, uv, at, pp = args
        inputs(t, u, free, i, tu, uv, at)
        update(t, y, u, pp[i], out)

    first_step, step, dense_coefficients, dense = _rk45(rhs, jit, inline=False)

    @functools.partial(jit, inline="always")  # per sample: a call's argument passing costs
    def advance(t_a, t_b, last, y, times, done, states, i, rtol, atol, max_step, limit, work,
                args):
        """Integrate from `t_a` to `t_b` (one solve_ivp); `y` becomes the state at `t_b`.

        The output times ``times[done:stop]`` (`stop`: all left if `last`, else
        those before `t_b`) are recorded. Returns ``(status, stop, calls)``,
        `stop` the output times recorded so far.
        """
        K, Q, f, y_new, y_tmp, scale, err, y_at = work
        nt = times.size
        stop = nt if last else np.searchsorted(times, t_b)
        if t_b - t_a <= 1e-12 * max(1.0, abs(t_b)):  # the last sample is the final time
            for j in range(done, stop):
                states[i, :, j] = y
            return FINISHED, stop, 0
        t = t_a
        rhs(t, y, f, args)
        h_abs = first_step(t, y, f, t_b, rtol, atol, max_step, K[1], scale, err, y_tmp, args)
        calls = 2
        j = done
        while t != t_b:
            ok, t_new, h, h_abs, made = step(t, y, f, h_abs, t_b, rtol, atol, max_step, K,
                                             y_new, y_tmp, scale, err, args)
            calls += made
            if not ok:
                return TOO_SMALL_STEP, j, calls
            end = t_new == t_b
            if end or (j < stop and times[j] <= t_new):
                dense_coefficients(K, Q)
            while j < stop and times[j] <= t_new:
                dense((times[j] - t) / h, h, y, Q, y_at)
                states[i, :, j] = y_at
                j += 1
            for k in range(y.size):
                if not abs(y_new[k]) <= limit:  # beyond the bound, or not a number
                    return DIVERGED, j, calls
            if end:  # solve_ivp's last value at t_eval = t_b: the dense output there
                dense((t_b - t) / h, h, y, Q, y_at)
                y[:] = y_at
                break
            t = t_new
            y[:] = y_new
            f[:] = K[6]
        return FINISHED, j, calls

    def run(times, samples, bounds, offset, x0p, x0c, pp, pc, drive, measured, free, tu, uv,
            cref, rtol, atol, max_step, limit, states, held, cstates, cinputs, nfev, status,
            stop, where):
        n_runs, nxp = x0p.shape
        nxc = x0c.shape[1]
        ns = samples.size
        nup, nuc, ny = drive.size, measured.size, held.shape[1]
        work = (np.empty((7, nxp)), np.empty((nxp, 4)), np.empty(nxp), np.empty(nxp),
                np.empty(nxp), np.empty(nxp), np.empty(nxp), np.empty(nxp))
        y = np.empty(nxp)
        up, yp = np.zeros(nup), np.empty(n_side_outputs)
        uc, cmd = np.empty(nuc), np.empty(ny)
        xc, xc_new = np.empty(nxc), np.empty(nxc)
        at = np.zeros(1, dtype=np.int64)  # the table's interval of the last input time
        record = cinputs.shape[2] > 0
        for i in range(n_runs):
            args = (up, free, i, tu, uv, at, pp)
            y[:] = x0p[i]
            xc[:] = x0c[i]
            up[:] = 0.0  # zero commands before the first arrives
            at[0] = 0
            done, calls, state, t_end = 0, 0, FINISHED, times[-1]
            k = 0
            for k in range(ns):
                tk = samples[k]
                where[i] = y
                inputs(tk, up, free, i, tu, uv, at)
                output(tk, y, up, pp[i], yp)
                for m in range(nuc):
                    uc[m] = yp[measured[m]] if measured[m] >= 0 else cref[i, m, k]
                c_output(tk, xc, uc, pc[i], cmd)
                for m in range(ny):
                    if not abs(cmd[m]) <= limit:
                        state = COMMAND
                if state != FINISHED:
                    t_end = tk
                    break
                held[i, :, k] = cmd
                cstates[i, :, k] = xc
                if record:
                    cinputs[i, :, k] = uc
                if nxc:
                    c_update(tk, xc, uc, pc[i], xc_new)
                    xc[:] = xc_new
                last = k == ns - 1
                arrival = min(tk + offset, bounds[k])
                if offset:  # the previous commands until this sample's arrive
                    state, done, made = advance(tk, arrival, last and arrival == bounds[k], y,
                                                times, done, states, i, rtol, atol, max_step,
                                                limit, work, args)
                    calls += made
                    if state != FINISHED:
                        t_end = tk
                        break
                    where[i] = y
                for m in range(nup):
                    if drive[m] >= 0:
                        up[m] = cmd[drive[m]]
                if arrival < bounds[k] or not offset:
                    state, done, made = advance(arrival, bounds[k], last, y, times, done,
                                                states, i, rtol, atol, max_step, limit, work,
                                                args)
                    calls += made
                    if state != FINISHED:
                        t_end = arrival
                        break
            if state != FINISHED:  # NaN from the first point not reached, sample not run
                states[i, :, done:] = np.nan
                held[i, :, k:] = np.nan
                cstates[i, :, k:] = np.nan
                if record:
                    cinputs[i, :, k:] = np.nan
            nfev[i] = calls
            status[i] = state
            stop[i] = t_end

    return jit(run)


#: The one signature of a generated ``integrate`` (see kernel.py's ``_SIGNATURE``).
_SIGNATURE = ("void(f8[::1], f8[::1], f8[::1], f8, f8[:, ::1], f8[:, ::1], f8[:, ::1], "
              "f8[:, ::1], i8[::1], i8[::1], i8[::1], f8[::1], f8[:, :, ::1], f8[:, :, ::1], "
              "f8, f8, f8, f8, f8[:, :, ::1], f8[:, :, ::1], f8[:, :, ::1], f8[:, :, ::1], "
              "i8[::1], i8[::1], f8[::1], f8[:, ::1])")


def _controller_source(traced):
    """The controller side's traced source, its functions named ``c_update`` and ``c_output``."""
    source = traced.source.replace("def update(", "def c_update(").replace(
        "def output(", "def c_output(")
    if not traced.n_states:
        source = "def c_update(t, x, u, p, out):\n    pass\n\n" + source
    return source


def _module_source(plant, controller, table):
    return (
        "# Generated by auv_control.simulation._hybrid_kernel from a traced sampled loop; "
        "do not edit.\n"
        "import numpy as np\n"
        "from numba import njit\n\n"
        "from auv_control.simulation._hybrid_kernel import _sampled_integrator\n\n"
        f"{plant.source}\n"
        f"{_controller_source(controller)}\n"
        "update = njit(update, error_model='numpy')\n"
        "output = njit(output, error_model='numpy')\n"
        "c_update = njit(c_update, error_model='numpy')\n"
        "c_output = njit(c_output, error_model='numpy')\n"
        "_run = _sampled_integrator(update, output, c_update, c_output, njit, __name__, "
        f"{plant.n_outputs}, table={table!r})\n\n\n"
        f"@njit({_SIGNATURE!r}, cache=True, error_model='numpy')\n"
        "def integrate(times, samples, bounds, offset, x0p, x0c, pp, pc, drive, measured, free,\n"
        "              tu, uv, cref, rtol, atol, max_step, limit, states, held, cstates,\n"
        "              cinputs, nfev, status, stop, where):\n"
        "    _run(times, samples, bounds, offset, x0p, x0c, pp, pc, drive, measured, free, tu,\n"
        "         uv, cref, rtol, atol, max_step, limit, states, held, cstates, cinputs, nfev,\n"
        "         status, stop, where)\n"
    )


class CompiledSampled:
    """The two sides of a sampled loop, traced, and their compiled sample loop.

    Parameters
    ----------
    plant, controller : TracedBlock
        The traced plant side and controller side.
    """

    def __init__(self, plant, controller):
        self.plant = plant
        self.controller = controller
        self._integrators = {}

    def integrator(self, table):
        """The compiled ``integrate`` (with or without the table), loaded on first use."""
        if table not in self._integrators:
            source = _module_source(self.plant, self.controller, table)
            module = load_source(source, "sampled", (__file__, _rk45.__code__.co_filename))
            self._integrators[table] = module.integrate
        return self._integrators[table]


def compile_sampled(side, ctrl):
    """The compiled sampled loop of the two sides, or raise naming why it cannot be.

    Raises
    ------
    TraceError
        If a side is not made of blocks (python-control systems), or its
        equations do not trace.
    ImportError
        If numba is not installed.
    """
    if side.block is None:
        raise TraceError("the plant or an actuator is a python-control system, not a Block "
                         "(its equations do not trace)")
    if ctrl.block is None:
        raise TraceError("a controller is a python-control system, not a Block (its "
                         "equations do not trace)")
    if not compiled_available():
        raise ImportError("the compiled engine needs numba: pip install 'auv_control[fast]' "
                          "(or use engine='numpy')")
    return CompiledSampled(trace_block(side.block), trace_block(ctrl.block))


def engine_reasons(options):
    """Why the compiled engine cannot take these solver options (empty: it can)."""
    reasons = [f"solver option {k!r} (it takes {', '.join(OPTIONS)} only)"
               for k in options if k not in OPTIONS]
    if options.get("method", "RK45") != "RK45":
        reasons.append(f"method={options['method']!r} (it integrates with RK45)")
    return reasons


def side_inputs(wiring, columns, times, n_runs):
    """``(free, tu, uv)`` of the plant side's free inputs for the kernel.

    `columns` maps each loop input that feeds the plant side to a constant per
    run (a number or an array (N,)) or ``('table', values on times)``.
    """
    free = np.array(sorted(wiring.side_free), dtype=np.int64)
    tabled = any(isinstance(columns[wiring.side_free[i]], tuple) for i in free)
    tu = np.array(times, dtype=float) if tabled else np.array(times[:1], dtype=float)
    uv = np.empty((n_runs, free.size, tu.size))
    for m, i in enumerate(free):
        value = columns[wiring.side_free[i]]
        if isinstance(value, tuple):
            uv[:, m, :] = np.asarray(value[1], dtype=float)[None, :]
        else:
            uv[:, m, :] = np.broadcast_to(np.asarray(value, dtype=float), (n_runs,))[:, None]
    return free, tu, uv


def hybrid_compiled(kernel, side, ctrl, wiring, times, samples, signals, side_columns, xp0,
                    xc0, params, options, n_runs, limit, first=None, offset=0.0,
                    record_inputs=True):
    """The hybrid loop of `n_runs` runs in the compiled kernel: the values of ``_hybrid``.

    Returns plant states on `times` (nxp, N, n_t), held controller outputs,
    states and inputs at the samples ((n, N, n_samples) each; the inputs of
    shape (n, N, 0) without `record_inputs`), the sample times and the most
    right-hand-side evaluations a run needed. `signals` are the loop inputs as
    functions of time (read at the samples for the controller side),
    `side_columns` those of the plant side for :func:`side_inputs`; `params`
    by name, numbers or arrays (N,). After the runs the plant side's range
    check is called on the output times the runs reached; failures raise
    :class:`SimulationError` as the numpy engine's (naming the run in a batch).
    """
    named = n_runs > 1 or first is not None
    nxp, nxc, n_t, ns = len(side.states), len(ctrl.states), times.size, samples.size
    ny, nuc = len(ctrl.outputs), len(ctrl.inputs)
    column = lambda v: np.broadcast_to(np.asarray(v, dtype=float), (n_runs,))  # noqa: E731
    pp = np.stack([column(params[k]) for k in kernel.plant.params], axis=1) \
        if kernel.plant.params else np.zeros((n_runs, 0))
    pc = np.stack([column(params[k]) for k in kernel.controller.params], axis=1) \
        if kernel.controller.params else np.zeros((n_runs, 0))
    drive = np.full(len(side.inputs), -1, dtype=np.int64)
    for i, j in wiring.drives.items():
        drive[i] = j
    measured = np.full(nuc, -1, dtype=np.int64)
    cref = np.zeros((n_runs, nuc, ns))
    for j, i in wiring.measured.items():
        measured[j] = i
    for j, name in wiring.ctrl_free.items():  # the references, read at the samples
        values = np.asarray(signal_over(signals[name], samples), dtype=float)
        cref[:, j, :] = np.broadcast_to(values.reshape(ns, -1), (ns, n_runs)).T
    free, tu, uv = side_inputs(wiring, side_columns, times, n_runs)
    bounds = np.append(samples[1:], times[-1])
    states = np.empty((n_runs, nxp, n_t))
    held = np.empty((n_runs, ny, ns))
    cstates = np.empty((n_runs, nxc, ns))
    cinputs = np.empty((n_runs, nuc, ns if record_inputs else 0))
    nfev = np.zeros(n_runs, dtype=np.int64)
    status = np.zeros(n_runs, dtype=np.int64)
    stop = np.zeros(n_runs)
    where = np.zeros((n_runs, nxp))
    integrate = kernel.integrator(tu.size > 1)
    c = lambda a: np.ascontiguousarray(a, dtype=float)  # noqa: E731
    with np.errstate(all="ignore"):
        integrate(c(times), c(samples), c(bounds), float(offset),
                  c(np.asarray(xp0, dtype=float).reshape(nxp, n_runs).T),
                  c(np.asarray(xc0, dtype=float).reshape(nxc, n_runs).T), c(pp), c(pc), drive,
                  measured, free, c(tu), c(uv), cref, float(options["rtol"]),
                  float(options["atol"]), float(options.get("max_step", np.inf)),
                  float(limit), states, held, cstates, cinputs, nfev, status, stop, where)
    _check_range(side, wiring, times, samples, signals, side_columns, states, held, params,
                 n_runs, status, stop, offset)
    failed = np.flatnonzero(status != FINISHED)
    if failed.size:
        run = int(failed[0])
        state = dict(zip(side.names, where[run].tolist(), strict=True))
        which = f" in run {(first or 0) + run}" if named else ""
        if status[run] == COMMAND:
            raise SimulationError(
                f"the sampled controller's output passed the divergence bound {limit:g} "
                f"at the sample {stop[run]:.6g} s{which}", float(stop[run]), state,
                hint="the loop diverged; check period, params and gains",
            )
        why = ("a state passed the divergence bound" if status[run] == DIVERGED
               else "the required step size became too small")
        raise SimulationError(
            f"integration of the sampled loop failed in the interval from {stop[run]:.6g} s "
            f"({why}; compiled engine){which}", float(stop[run]), state,
            hint="the loop diverged: a period too long for the gains, or a "
            "perturbation that makes the plant unstable; check period, params and gains",
        )
    return (states.transpose(1, 0, 2), held.transpose(1, 0, 2), cstates.transpose(1, 0, 2),
            cinputs.transpose(1, 0, 2), samples, int(nfev.max(initial=0)))


def _check_range(side, wiring, times, samples, signals, side_columns, states, held, params,
                 n_runs, status, stop, offset):
    """The plant side's range check (its blocks' ``check``) at the output times reached.

    Called once on every (run, time) pair before the first run stopped, as
    columns, as the numpy engine's right-hand side calls it on the runs; a
    :class:`ModelRangeError` raises the numpy engine's :class:`SimulationError`.
    """
    check = getattr(side.block, "check", None)
    if check is None:
        return
    from .hybrid import _held, _in_force

    ended = stop[status != FINISHED]
    reached = int(np.searchsorted(times, ended.min(), side="left")) if ended.size else times.size
    if reached == 0:
        return
    t = times[:reached]
    commands = _held(held.transpose(1, 0, 2), _in_force(samples, t, offset))  # (ny, N, n)
    u = [None] * len(side.inputs)
    for i, j in wiring.drives.items():
        u[i] = commands[j].reshape(-1)
    for i, name in wiring.side_free.items():
        value = side_columns[name]
        if isinstance(value, tuple):
            u[i] = np.tile(np.asarray(value[1], dtype=float)[:reached], n_runs)
        else:
            u[i] = np.repeat(np.broadcast_to(np.asarray(value, dtype=float), (n_runs,)),
                             reached)
    per_point = {k: (np.repeat(v, reached) if isinstance(v, np.ndarray) and v.ndim else v)
                 for k, v in params.items()}
    x = states[:, :, :reached].transpose(1, 0, 2).reshape(len(side.states), -1)
    try:
        check(np.tile(t, n_runs), x, u, per_point)
    except ModelRangeError as err:
        raise SimulationError(
            f"the sampled loop: {err.reason}: a run left the model's range",
            float(t[0]) if err.time is None else err.time, err.state,
        ) from err
