r"""The compiled batch kernel: any traceable block, integrated run by run in machine code.

:func:`trace_block` writes a loop's equations as straight-line scalar code;
this module compiles that code with numba, together with an integrator that
is scipy's ``RK45`` step for step (the Dormand–Prince 5(4) pair, scipy's
initial step, error norm, step-size control and dense output at the output
times), and runs it on each run of a batch with that run's own steps. So a
run gets the steps a single ``solve_ivp(method='RK45')`` of it would take,
up to the rounding of the error estimate's sums (~1e-9 of a step; at a kink,
such as a saturation, that can flip one step's acceptance, after which the
steps differ while both meet the tolerance), and the tolerances mean what
they mean for one run. Input ``k`` of run ``i`` is

    c[i, k] + a[i, k] cos(w[i, k] t) + table_ik(t),

where ``table_ik`` interpolates the values ``uv[i, k]`` linearly on a time
grid ``tu`` shared by all runs, in python-control's convention (on the
interval ``(tu[j], tu[j + 1]]`` holding ``t``, which each run finds by moving
from the last one; beyond the grid, the end intervals' lines); a grid of one
time makes it the constant ``uv[i, k, 0]``. So :func:`simulate_batch` bakes
any loop input into the kernel: constants and the disturbance's cosine in
``(c, a, w)``, inputs that vary in time as their table on the output times.
The states and outputs are checked against the divergence bound at every
output time, in the kernel. A batch without a table runs an integrator
compiled without the table's code (the interpolation, kept in and skipped at
run time, cost the paper's loop half its speed); the variant with the table
is a module of its own, compiled at the first batch that has one.

The generated module is written once to a cache directory (``AUV_CONTROL_CACHE``,
else ``$XDG_CACHE_HOME/auv_control`` or ``~/.cache/auv_control``), under a
name that hashes the traced code, this file and the numba version; numba
caches its machine code beside it, so another process (a Monte Carlo worker)
loads it instead of compiling again.

numba is optional (``pip install auv_control[fast]``); without it, or for a
block that cannot be traced, :func:`simulate_batch` uses the numpy engine.
"""

import functools
import hashlib
import importlib.util
import os
import pathlib
import sys
import tempfile

import numpy as np

from ..blocks.trace import trace_block

__all__ = ["compiled_available", "compile_loop", "CompiledLoop"]

# The Dormand-Prince 5(4) tableau, as scipy.integrate.RK45 has it.
_C = np.array([0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1])
_A = np.array([
    [0, 0, 0, 0, 0],
    [1 / 5, 0, 0, 0, 0],
    [3 / 40, 9 / 40, 0, 0, 0],
    [44 / 45, -56 / 15, 32 / 9, 0, 0],
    [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0],
    [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656],
])
_B = np.array([35 / 384, 0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84])
_E = np.array([-71 / 57600, 0, 71 / 16695, -71 / 1920, 17253 / 339200, -22 / 525, 1 / 40])
_P = np.array([
    [1, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
    [0, 0, 0, 0],
    [0, 131558114200 / 32700410799, -68118460800 / 10900136933, 87487479700 / 32700410799],
    [0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
    [0, 127303824393 / 49829197408, -318862633887 / 49829197408,
     701980252875 / 199316789632],
    [0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
    [0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423],
])
_SAFETY, _MIN_FACTOR, _MAX_FACTOR = 0.9, 0.2, 10.0
_EXPONENT = -1 / 5  # -1 / (error estimator order + 1)

#: Run status written by the kernel.
FINISHED, TOO_SMALL_STEP, DIVERGED = 0, -1, 2


def compiled_available():
    """Whether the compiled engine can run here (numba imports).

    Returns
    -------
    bool

    Examples
    --------
    >>> from auv_control import compiled_available
    >>> isinstance(compiled_available(), bool)
    True
    """
    try:
        import numba  # noqa: F401
    except ImportError:
        return False
    return True


def _rk45(rhs, jit, inline=True):
    """scipy's ``RK45`` for the right-hand side ``rhs(t, y, out, args)``, as jitted parts.

    `args` is a tuple passed through to `rhs` unchanged (a kernel's inputs and
    parameters). Returns ``(first_step, step, dense_coefficients, dense)``:

    - ``first_step(t, y, f, t_bound, rtol, atol, max_step, work, scale, err, y_tmp, args)``:
      scipy's ``select_initial_step`` from ``f = rhs(t, y)``, with one more
      evaluation (into `work`); the first step's size;
    - ``step(t, y, f, h_abs, t_bound, rtol, atol, max_step, K, y_new, y_tmp, scale, err,
      args)``: scipy's ``RungeKutta._step_impl``, the Dormand-Prince pair, its
      error norm and step-size control, repeated until a step is accepted:
      ``(ok, t_new, h, h_abs, calls)``, the step ``y -> y_new`` over ``h`` to
      ``t_new`` (``K[6]`` the derivative there), the next step's size and the
      evaluations made; ``ok`` False if the step became too small (or not a
      number);
    - ``dense_coefficients(K, Q)``: scipy's ``RkDenseOutput``, ``Q = K^T P``,
      once per step;
    - ``dense(x, h, y, Q, out)``: the dense output at ``t + x h`` of the step
      from ``y`` at ``t``.

    With `inline` (default) ``step`` and ``dense`` are inlined into their
    callers by numba (faster for a small loop, slower to compile).

    Both integrators of the package (:func:`_integrator`, the continuous
    loop's, and ``_hybrid_kernel``'s, the sampled loop's) step with these.
    """

    @jit
    def norm(x):
        s = 0.0
        for k in range(x.size):
            s += x[k] * x[k]
        return np.sqrt(s) / np.sqrt(x.size)

    @jit
    def first_step(t, y, f, t_bound, rtol, atol, max_step, work, scale, err, y_tmp, args):
        # scipy.integrate._ivp.common.select_initial_step
        nx = y.size
        interval = abs(t_bound - t)
        for k in range(nx):
            scale[k] = atol + abs(y[k]) * rtol
            err[k] = y[k] / scale[k]
        d0 = norm(err)
        for k in range(nx):
            err[k] = f[k] / scale[k]
        d1 = norm(err)
        h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
        h0 = min(h0, interval)
        for k in range(nx):
            y_tmp[k] = y[k] + h0 * f[k]
        rhs(t + h0, y_tmp, work, args)
        for k in range(nx):
            err[k] = (work[k] - f[k]) / scale[k]
        d2 = norm(err) / h0
        if d1 <= 1e-15 and d2 <= 1e-15:
            h1 = max(1e-6, h0 * 1e-3)
        else:
            h1 = (0.01 / max(d1, d2)) ** (1 / 5)
        return min(100 * h0, h1, interval, max_step)

    @functools.partial(jit, inline="always" if inline else "never")
    def step(t, y, f, h_abs, t_bound, rtol, atol, max_step, K, y_new, y_tmp, scale, err, args):
        # scipy.integrate._ivp.rk.RungeKutta._step_impl
        nx = y.size
        calls = 0
        min_step = 10 * abs(np.nextafter(t, np.inf) - t)
        if h_abs > max_step:
            h_abs = max_step
        elif h_abs < min_step:
            h_abs = min_step
        accepted = rejected = False
        t_new = h = 0.0
        while not accepted:
            if not h_abs >= min_step:  # too small, or not a number
                return False, t, h, h_abs, calls
            t_new = t + h_abs
            if t_new - t_bound > 0:
                t_new = t_bound
            h = t_new - t
            h_abs = abs(h)
            K[0, :] = f
            for s in range(1, 6):
                for k in range(nx):
                    dy = 0.0
                    for m in range(s):
                        dy += K[m, k] * _A[s, m]
                    y_tmp[k] = y[k] + dy * h
                rhs(t + _C[s] * h, y_tmp, K[s], args)
            for k in range(nx):
                dy = 0.0
                for m in range(6):
                    dy += K[m, k] * _B[m]
                y_new[k] = y[k] + h * dy
            rhs(t + h, y_new, K[6], args)
            calls += 6
            for k in range(nx):
                scale[k] = atol + max(abs(y[k]), abs(y_new[k])) * rtol
                e = 0.0
                for m in range(7):
                    e += K[m, k] * _E[m]
                err[k] = e * h / scale[k]
            error_norm = norm(err)
            if error_norm < 1:
                if error_norm == 0:
                    factor = _MAX_FACTOR
                else:
                    factor = min(_MAX_FACTOR, _SAFETY * error_norm ** _EXPONENT)
                if rejected:
                    factor = min(1.0, factor)
                h_abs *= factor
                accepted = True
            elif error_norm >= 1:
                h_abs *= max(_MIN_FACTOR, _SAFETY * error_norm ** _EXPONENT)
                rejected = True
            else:  # not a number: the step left the finite
                h_abs *= _MIN_FACTOR
                rejected = True
        return True, t_new, h, h_abs, calls

    @jit
    def dense_coefficients(K, Q):
        # scipy's RkDenseOutput: Q = K^T P, once per step
        for k in range(Q.shape[0]):
            for m in range(4):
                q = 0.0
                for s in range(7):
                    q += K[s, k] * _P[s, m]
                Q[k, m] = q

    @functools.partial(jit, inline="always" if inline else "never")
    def dense(x, h, y, Q, out):
        for k in range(y.size):
            acc, p = 0.0, 1.0
            for m in range(4):
                p *= x
                acc += Q[k, m] * p
            out[k] = h * acc + y[k]

    return first_step, step, dense_coefficients, dense


def _interval(jit):
    """The compiled ``interval(t, tu, at) -> (j, x)`` of a table's linear interpolation.

    ``j`` is the interval ``(tu[j], tu[j + 1]]`` holding ``t``, as
    ``np.searchsorted(tu, t) - 1`` clipped to ``[0, n - 2]`` finds it
    (python-control's convention), moved there from the last one, ``at[0]``
    (the stages of a run move forward but for rejected steps); ``x`` is the
    fraction of the interval at ``t``. Shared by both kernels' tables.
    """

    @functools.partial(jit, inline="always")
    def interval(t, tu, at):
        n = tu.size
        j = at[0]
        while j < n - 2 and tu[j + 1] < t:
            j += 1
        while j > 0 and tu[j] >= t:
            j -= 1
        at[0] = j
        return j, (t - tu[j]) / (tu[j + 1] - tu[j])

    return interval


def _integrator(update, output, njit, module, table=False):
    """The per-run RK45 loop over a batch, calling the compiled `update` and `output`.

    Its functions are moved into `module` (the generated module's name) before
    they are compiled: numba names machine code by module and qualified name, and
    two loops' integrators loaded in one process must not share a symbol.
    Without `table` (the default) the inputs are the constants and cosines
    alone: the table's code is left out of the machine code, not skipped at run
    time (kept in, the interpolation cost the paper's loop about half its speed,
    measured by ``benchmarks/bench_loops.py``), and the table arguments are not
    read. With `table`, the table must have at least two times. The steps are
    those of :func:`_rk45`.
    """

    def jit(function, **options):
        function.__module__ = module
        return njit(function, error_model="numpy", **options)

    @functools.partial(jit, inline="always")
    def constants(t, u, i, uc, ua, uw, tu, uv, at):
        for k in range(u.size):
            u[k] = uc[i, k] + ua[i, k] * np.cos(uw[i, k] * t) if ua[i, k] != 0.0 else uc[i, k]

    interval = _interval(jit)

    @jit
    def tabled(t, u, i, uc, ua, uw, tu, uv, at):
        constants(t, u, i, uc, ua, uw, tu, uv, at)
        j, x = interval(t, tu, at)
        for k in range(u.size):
            u[k] += uv[i, k, j] * (1.0 - x) + uv[i, k, j + 1] * x

    inputs = tabled if table else constants

    @functools.partial(jit, inline="always")
    def rhs(t, y, out, args):
        u, i, uc, ua, uw, tu, uv, at, pv = args
        inputs(t, u, i, uc, ua, uw, tu, uv, at)
        update(t, y, u, pv[i], out)

    first_step, step, dense_coefficients, dense = _rk45(rhs, jit)

    def run(times, x0s, pv, uc, ua, uw, tu, uv, rtol, atol, max_step, limit, states, outputs,
            nfev, status, stop):
        n_runs, nx = x0s.shape
        nt = times.size
        t0, t_bound = times[0], times[-1]
        K, Q = np.empty((7, nx)), np.empty((nx, 4))
        y, y_new, y_tmp = np.empty(nx), np.empty(nx), np.empty(nx)
        f, scale, err = np.empty(nx), np.empty(nx), np.empty(nx)
        u = np.empty(uc.shape[1])
        at = np.zeros(1, dtype=np.int64)  # the table's interval of the last input time
        y_out, y_at = np.empty(outputs.shape[1]), np.empty(nx)
        for i in range(n_runs):
            args = (u, i, uc, ua, uw, tu, uv, at, pv)
            calls = 0
            t = t0
            y[:] = x0s[i]
            at[0] = 0
            rhs(t, y, f, args)
            h_abs = first_step(t, y, f, t_bound, rtol, atol, max_step, K[1], scale, err, y_tmp,
                               args)
            calls += 2

            j = 0
            t_end = t
            state = FINISHED
            while t != t_bound:
                ok, t_new, h, h_abs, made = step(t, y, f, h_abs, t_bound, rtol, atol, max_step,
                                                 K, y_new, y_tmp, scale, err, args)
                calls += made
                if not ok:
                    state = TOO_SMALL_STEP
                    break
                # Dense output at the output times in (t, t_new]; each point's states and
                # outputs checked against the bound there, as the numpy engine checks them
                # afterwards.
                if j < nt and times[j] <= t_new:
                    dense_coefficients(K, Q)
                while j < nt and times[j] <= t_new:
                    dense((times[j] - t) / h, h, y, Q, y_at)
                    states[i, :, j] = y_at
                    inputs(times[j], u, i, uc, ua, uw, tu, uv, at)
                    output(times[j], y_at, u, pv[i], y_out)
                    outputs[i, :, j] = y_out
                    for k in range(nx):
                        if not abs(y_at[k]) <= limit:  # beyond the bound, or not a number
                            state = DIVERGED
                    for k in range(y_out.size):
                        if not abs(y_out[k]) <= limit:
                            state = DIVERGED
                    j += 1
                    if state != FINISHED:  # kept: the point where it passed the bound
                        t_end = times[j - 1]
                        break
                if state != FINISHED:
                    break
                t = t_end = t_new
                y[:] = y_new
                f[:] = K[6]
                for k in range(nx):
                    if not abs(y[k]) <= limit:  # between output times
                        state = DIVERGED
                if state != FINISHED:
                    break
            # A stopped run: NaN from the first point it did not reach or passed the bound.
            states[i, :, j:] = np.nan
            outputs[i, :, j:] = np.nan
            nfev[i] = calls
            status[i] = state
            stop[i] = t_end

    return jit(run)


class CompiledLoop:
    """A loop block compiled to the kernel, from :func:`compile_loop`.

    Parameters
    ----------
    traced : TracedBlock
        The loop's traced equations.
    integrate : callable
        The compiled batch integrator.
    path : pathlib.Path
        The generated module's file.

    Examples
    --------
    >>> from auv_control import block_of, closed_loop, compile_loop, compiled_available
    >>> from auv_control import smc_controller, steering_plant
    >>> loop = block_of(closed_loop(steering_plant(), smc_controller()))
    >>> kernel = compile_loop(loop) if compiled_available() else None
    >>> kernel is None or kernel.traced.n_states == 3
    True
    """

    def __init__(self, traced, integrate, path):
        self.traced = traced
        self.integrate = integrate  # inputs c + a cos(w t) alone
        self.path = path
        self._tabled = None  # the variant with a table, compiled at its first use

    def _with_table(self):
        """The integrator whose inputs also interpolate a table (loaded on first use)."""
        if self._tabled is None:
            self._tabled = _load(self.traced, table=True)[0]
        return self._tabled

    def run(self, times, x0, params, inputs, *, table=None, rtol, atol, max_step=np.inf,
            limit=1e6):
        """Integrate every run of a batch with its own RK45 steps.

        Parameters
        ----------
        times : ndarray, shape (n_t,)
            Output times [s], increasing; the first is the initial time.
        x0 : ndarray, shape (N, nx)
            Initial states.
        params : ndarray, shape (N, n_params)
            Parameter values, in the order of ``traced.params``.
        inputs : tuple of three ndarrays, shape (N, n_u)
            ``(c, a, w)``: input ``k`` of run ``i`` is
            ``c[i, k] + a[i, k] cos(w[i, k] t)``, plus its `table`.
        table : tuple of two ndarrays, optional
            ``(tu, uv)``: times ``tu`` [s], shape (n_tu,), strictly
            increasing, shared by all runs, and values ``uv``, shape
            ``(N, n_u, n_tu)``, added to the inputs: input ``k`` of run ``i``
            gets ``uv[i, k]`` interpolated linearly at ``t``, as
            ``np.interp(t, tu, uv[i, k])`` within ``[tu[0], tu[-1]]`` (and by
            the end intervals' lines beyond). A single time (n_tu = 1) adds
            the constant ``uv[i, k, 0]`` (folded into `c` before the run, so
            that the kernel reads no table). Default: no table.
        rtol, atol : float
            Tolerances, as for one ``solve_ivp``.
        max_step : float, optional
            Largest step [s].
        limit : float, optional
            A run stops (status 2) once a state passes it in magnitude, or a
            state or output at an output time does (or is not a number).

        Returns
        -------
        states : ndarray, shape (N, nx, n_t)
            NaN after the last output time a run reached (for a run that
            passed `limit` at an output time, that time's values are kept).
        outputs : ndarray, shape (N, ny, n_t)
            The block's outputs at the output times; NaN after a run stopped.
        nfev : ndarray of int, shape (N,)
            Right-hand-side evaluations of each run.
        status : ndarray of int, shape (N,)
            0 finished, -1 step too small, 2 diverged.
        stop : ndarray, shape (N,)
            Time each run ended [s]: the final time, the output time at
            which it passed `limit`, or the step's end where it did.

        Raises
        ------
        ValueError
            If `table`'s values do not have the shape ``(N, n_u, n_tu)`` of
            the runs, inputs and times, or its times are not strictly
            increasing.

        Examples
        --------
        Two runs of ``y' = -y / T`` from 1, one with ``T = 1`` s and one with
        ``T = 0.5`` s, to ``t = 1`` s (``exp(-1)`` and ``exp(-2)``):

        >>> import numpy as np
        >>> from auv_control import Block, compile_loop, compiled_available
        >>> decay = Block("decay", [], ["y"], states=["y"],
        ...               update=lambda t, x, u, p: [-x[0] / p["T"]], params={"T": 1.0})
        >>> if compiled_available():
        ...     none = np.zeros((2, 0))
        ...     states, _, _, status, stop = compile_loop(decay).run(
        ...         np.array([0.0, 1.0]), np.ones((2, 1)), np.array([[1.0], [0.5]]),
        ...         (none, none, none), rtol=1e-10, atol=1e-12)
        ...     print(states[:, 0, -1].round(8), status, stop)
        ... else:
        ...     print("[0.36787944 0.13533528] [0 0] [1. 1.]")
        [0.36787944 0.13533528] [0 0] [1. 1.]

        A lag ``0.5 y' = u - y`` driven by a table: the ramp ``u = t`` on a
        grid of 0.5 s, linear between its points, so exactly ``u = t``, whose
        response from rest is ``y = t - 0.5 (1 - exp(-2 t))``, at 1 s 0.56766764:

        >>> lag = Block("lag", ["u"], ["y"], states=["y"],
        ...             update=lambda t, x, u, p: [(u[0] - x[0]) / p["T"]], params={"T": 0.5})
        >>> tu = np.array([0.0, 0.5, 1.0])
        >>> if compiled_available():
        ...     zero = np.zeros((1, 1))
        ...     states, _, _, _, _ = compile_loop(lag).run(
        ...         np.array([0.0, 1.0]), zero, np.array([[0.5]]), (zero, zero, zero),
        ...         table=(tu, tu.reshape(1, 1, 3)), rtol=1e-10, atol=1e-12)
        ...     print(round(float(states[0, 0, -1]), 8))
        ... else:
        ...     print(0.56766764)
        0.56766764
        """
        n_runs, nx = x0.shape
        states = np.empty((n_runs, nx, times.size))
        outputs = np.empty((n_runs, self.traced.n_outputs, times.size))
        nfev = np.zeros(n_runs, dtype=np.int64)
        status = np.zeros(n_runs, dtype=np.int64)
        stop = np.zeros(n_runs)
        # Fresh, writable, C-ordered float copies: the one signature compiled.
        c, a, w = (np.array(v, dtype=float, order="C") for v in inputs)
        if table is None:
            table = (np.zeros(0), np.zeros(c.shape + (0,)))
        tu, uv = (np.array(v, dtype=float, order="C") for v in table)
        if tu.ndim != 1 or uv.shape != c.shape + tu.shape:
            raise ValueError(
                f"table: the values must have the shape (N, n_u, n_tu) = {c.shape + tu.shape[:1]} "
                f"of the runs, inputs and times tu (shape (n_tu,)), got {uv.shape} for tu of "
                f"shape {tu.shape}"
            )
        if not np.all(np.diff(tu) > 0):
            raise ValueError(f"table: the times tu must be strictly increasing, got {tu}")
        if tu.size == 1:  # a constant: folded into c, so that the kernel reads no table
            c, tu, uv = c + uv[:, :, 0], np.zeros(0), np.zeros(c.shape + (0,))
        integrate = self.integrate if tu.size == 0 else self._with_table()
        with np.errstate(all="ignore"):
            integrate(np.array(times, dtype=float, order="C"),
                           np.array(x0, dtype=float, order="C"),
                           np.array(params, dtype=float, order="C"), c, a, w, tu, uv,
                           float(rtol), float(atol), float(max_step), float(limit),
                           states, outputs, nfev, status, stop)
        return states, outputs, nfev, status, stop


_LOADED = {}
_PRIVATE = None  # the directory used when the cache directory is not writable

#: The one signature of a generated ``integrate``: compiled when the module is
#: imported (or loaded from numba's cache), never again for other array types, so
#: that processes sharing the cache can only ever write the same machine code.
_SIGNATURE = ("void(f8[::1], f8[:, ::1], f8[:, ::1], f8[:, ::1], f8[:, ::1], f8[:, ::1], "
              "f8[::1], f8[:, :, ::1], f8, f8, f8, f8, f8[:, :, ::1], f8[:, :, ::1], i8[::1], "
              "i8[::1], f8[::1])")


def _cache_dir():
    root = os.environ.get("AUV_CONTROL_CACHE")
    if not root:
        base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
        root = os.path.join(base, "auv_control")
    path = pathlib.Path(root) / "kernels"
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe = path / f".probe-{os.getpid()}"
        probe.write_text("")
        probe.unlink()
    except OSError:  # not writable: compile in one private directory of this process
        global _PRIVATE
        if _PRIVATE is None:
            _PRIVATE = pathlib.Path(tempfile.mkdtemp(prefix="auv_control-kernels-"))
        path = _PRIVATE
    return path


def _module_source(traced, table):
    return (
        "# Generated by auv_control.simulation.kernel from a traced loop; do not edit.\n"
        "import numpy as np\n"
        "from numba import njit\n\n"
        "from auv_control.simulation.kernel import _integrator\n\n"
        f"{traced.source}\n"
        "update = njit(update, error_model='numpy')\n"
        "output = njit(output, error_model='numpy')\n"
        f"_run = _integrator(update, output, njit, __name__, table={table!r})\n\n\n"
        f"@njit({_SIGNATURE!r}, cache=True, error_model='numpy')\n"
        "def integrate(times, x0s, pv, uc, ua, uw, tu, uv, rtol, atol, max_step, limit,\n"
        "              states, outputs, nfev, status, stop):\n"
        "    _run(times, x0s, pv, uc, ua, uw, tu, uv, rtol, atol, max_step, limit, states,\n"
        "         outputs, nfev, status, stop)\n"
    )


def compile_loop(block):
    """Compile a block (a loop) to the batch kernel, or load it from the cache.

    Parameters
    ----------
    block : Block
        A block with states, usually a loop from :func:`compose` or
        :func:`closed_loop`'s ``.block``.

    Returns
    -------
    CompiledLoop

    Raises
    ------
    TraceError
        If the block's equations cannot be traced (see :func:`trace_block`).
    ImportError
        If numba is not installed.
    ValueError
        If the block has no states.

    Examples
    --------
    >>> import numpy as np
    >>> from auv_control import Block, compile_loop, compiled_available
    >>> lag = Block("lag", ["u"], ["y"], states=["y"],
    ...             update=lambda t, x, u, p: [(u[0] - x[0]) / p["T"]], params={"T": 0.5})
    >>> if compiled_available():
    ...     kernel = compile_loop(lag)
    ...     states, _, nfev, status, _ = kernel.run(
    ...         np.array([0.0, 1.0]), np.zeros((1, 1)), np.array([[0.5]]),
    ...         (np.ones((1, 1)), np.zeros((1, 1)), np.zeros((1, 1))), rtol=1e-10, atol=1e-12)
    ...     print(round(float(states[0, 0, -1]), 8), int(status[0]))  # 1 - exp(-2)
    ... else:
    ...     print(0.86466472, 0)
    0.86466472 0
    """
    if not block.states:
        raise ValueError(f"block {block.name!r} has no states: nothing to integrate")
    traced = trace_block(block)
    try:
        import numba  # noqa: F401  (the module imports it)
    except ImportError:
        raise ImportError(
            "the compiled engine needs numba: pip install 'auv_control[fast]' "
            "(or use engine='numpy')"
        ) from None
    return CompiledLoop(traced, *_load(traced, table=False))


def _load(traced, table):
    """``(integrate, path)`` of the traced loop's module (with or without the table)."""
    module = load_source(_module_source(traced, table), "loop", (__file__,))
    return module.integrate, pathlib.Path(module.__file__)


def load_source(source, prefix, files=()):
    """Import the generated module `source` from the cache directory (written once).

    Its name hashes `source`, the text of `files` (the modules its machine code
    comes from), numba's and numpy's versions; `prefix` starts the file's name.
    Shared with the sampled loop's kernel (``_hybrid_kernel.py``).
    """
    import numba

    digest = hashlib.sha256(
        "\0".join([source, *(pathlib.Path(f).read_text() for f in files), numba.__version__,
                   np.__version__]).encode()
    ).hexdigest()[:20]
    if (prefix, digest) in _LOADED:
        return _LOADED[prefix, digest]
    directory = _cache_dir()
    path = directory / f"{prefix}_{digest}.py"
    if not path.exists():  # written once: numba's cache keys on the file's time stamp
        temporary = directory / f".{prefix}_{digest}.{os.getpid()}.tmp"
        temporary.write_text(source)
        os.replace(temporary, path)
    name = f"auv_control_{'kernel' if prefix == 'loop' else prefix}_{digest}"
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    _LOADED[prefix, digest] = module
    return module
