"""Arguments of the batch engine, checked: per-run numbers or arrays, and the loop's inputs.

Per-run arguments are numbers or arrays of shape (N,). The loop's inputs
(:class:`BatchInputs`) are, for run ``i`` and input ``k``, a constant, plus a
cosine (the disturbance's ``d_amplitude cos(d_frequency t)``), plus a table
over the output times interpolated linearly (python-control's convention),
or for ``d`` a callable evaluated where the solver asks (the numpy engine's).
"""

import numbers
from collections.abc import Mapping, Sequence

import numpy as np

from .._validation import check_names, check_real
from ..vehicles.parameters import SteeringParameters

__all__ = []  # helpers of simulate_batch and monte_carlo

#: What ``simulate_batch(inputs=...)`` accepts for an input, for the messages.
SIGNAL_FORMS = ("a number, an array of shape (N,) (one per run), (n_t,) or (N, n_t) (over the "
                "times T), or a callable f(t) returning a number or an array of shape (N,)")

def per_run(name, value, n_runs=None, *, positive=False, nonnegative=False):
    """Return `value` as a float or a 1-D float array (one per run), checked."""
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        return check_real(name, value, positive=positive, nonnegative=nonnegative)
    if isinstance(value, (str, bytes, bool)) or value is None:
        raise TypeError(
            f"{name} must be a number or an array of numbers (one per run), got {value!r}"
        )
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(
            f"{name} must be a number or an array of numbers (one per run), "
            f"got {type(value).__name__}"
        ) from None
    if array.ndim == 0:
        return check_real(name, float(array), positive=positive, nonnegative=nonnegative)
    if array.ndim != 1 or array.size == 0:
        raise ValueError(
            f"{name} must be a number or a 1-D array with one value per run, "
            f"got shape {array.shape}"
        )
    if n_runs is not None and array.size != n_runs:
        raise ValueError(f"{name} has {array.size} values but the batch has {n_runs} runs")
    bad = ~np.isfinite(array)
    if positive:
        bad |= ~(array > 0)
    if nonnegative:
        bad |= ~(array >= 0)
    if np.any(bad):
        i = int(np.argmax(bad))
        need = " and > 0" if positive else " and >= 0" if nonnegative else ""
        raise ValueError(f"{name}[{i}] = {float(array[i])!r} is invalid; need finite{need}")
    return array


def steering_coefficients(name, value, base):
    """Coefficients by field name, each a float or an array of shape (N,)."""
    fields = SteeringParameters.fields()
    if value is None:
        value = base
    if isinstance(value, SteeringParameters):
        return value.as_dict()
    if isinstance(value, Mapping):
        check_names(name, value, fields)
        defaults = base.as_dict()
        coefficients = {
            f: per_run(f"{name}[{f!r}]", value[f]) if f in value else defaults[f]
            for f in fields
        }
    elif isinstance(value, Sequence) and not isinstance(value, str):
        if not value or not all(isinstance(p, SteeringParameters) for p in value):
            raise TypeError(
                f"{name} as a list must hold SteeringParameters (one per run), "
                f"got {[type(p).__name__ for p in value][:3]}"
            )
        coefficients = {f: np.array([getattr(p, f) for p in value]) for f in fields}
        return coefficients  # each already validated
    else:
        raise TypeError(
            f"{name} must be a SteeringParameters, a list of them (one per run) or a dict "
            f"of coefficient arrays by field name; got {type(value).__name__}"
        )
    # The constraints of SteeringParameters, run by run.
    arrays = np.broadcast_arrays(*coefficients.values())
    rows = dict(zip(fields, arrays, strict=True))
    checks = (
        ("m", rows["m"], "m must be > 0 kg"),
        ("I_z", rows["I_z"], "I_z must be > 0 kg·m²"),
        ("Y_vdot", rows["m"] - rows["Y_vdot"], "the sway inertia m - Y_vdot must be > 0"),
        ("N_rdot", rows["I_z"] - rows["N_rdot"], "the yaw inertia I_z - N_rdot must be > 0"),
    )
    for field, quantity, need in checks:
        bad = np.atleast_1d(~(quantity > 0))
        if np.any(bad):
            i = int(np.argmax(bad))
            raise ValueError(
                f"{name}[{field!r}] makes run {i} invalid: {need}, got "
                f"{float(np.atleast_1d(quantity)[i])!r}"
            )
    return coefficients


def batch_size(named):
    """Common length of the per-run arrays in `named` (a dict), or 1."""
    sizes = {}
    for label, value in named.items():
        if isinstance(value, np.ndarray) and value.ndim >= 1:
            sizes.setdefault(value.shape[0], label)
    if len(sizes) > 1:
        (n1, a), (n2, b) = list(sizes.items())[:2]
        raise ValueError(
            f"per-run arguments disagree on the number of runs: {a} has {n1}, {b} has {n2}"
        )
    return next(iter(sizes), 1)


def initial_array(x0, sized):
    """`x0` as a float array (None stays None); a 2-D one joins `sized` to fix N."""
    if x0 is None:
        return None
    try:
        x0 = np.asarray(x0, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(
            f"x0 must be an array of initial states, shape (k,) or (N, k); got {x0!r}"
        ) from None
    if x0.ndim == 2:
        sized["x0"] = x0
    return x0


def initial_states(x0, n_runs, labels):
    """Initial states, shape (nx, N): the first k states from `x0`, the others 0."""
    nx = len(labels)
    if x0 is None:
        return np.zeros((nx, n_runs))
    array = x0
    if array.ndim == 1:
        array = np.broadcast_to(array, (n_runs, array.size))
    if array.ndim != 2 or array.shape[0] != n_runs or not 1 <= array.shape[1] <= nx:
        raise ValueError(
            f"x0 must have shape (k,) or ({n_runs}, k) with 1 <= k <= {nx} (states "
            f"{', '.join(labels)}; missing ones are 0), got {array.shape}"
        )
    if not np.all(np.isfinite(array)):
        raise ValueError("x0 must be finite; it has NaN or inf")
    state = np.zeros((nx, n_runs))
    state[: array.shape[1]] = array.T
    return state


def rows_of(value, runs):
    """The rows `runs` (a slice) of a per-run array (N,) or table (N, n_t); numbers as they are."""
    return value[runs] if isinstance(value, np.ndarray) and value.ndim >= 1 else value


def _column(value):
    """A per-run array (N,) as a column (N, 1), against a grid of times; the rest as it is."""
    return value[:, None] if np.ndim(value) == 1 else value


def _samples(key, value, times):
    """``inputs[key]`` as ``(kind, value)``: a number, per run (N,), over time or a table.

    The kind is ``'number'``, ``'runs'`` (N,), ``'time'`` (n_t,) (a callable's
    numbers), ``'table'`` (N, n_t), or ``'time?'`` for an array of ``n_t``
    values, which is over time unless N is ``n_t`` too (:meth:`BatchInputs.of`).
    """
    label = f"inputs[{key!r}]"
    if callable(value):  # sampled at the output times, as simulate samples a callable
        samples = [value(t) for t in times]
        try:
            array = np.asarray(samples, dtype=float)
        except (TypeError, ValueError):
            raise TypeError(
                f"{label}: the callable must return a number or an array of shape (N,) at "
                f"every time t of T, got {samples[0]!r} at t = {times[0]}"
            ) from None
        if array.ndim not in (1, 2):
            raise ValueError(
                f"{label}: the callable must return a number or an array of shape (N,), "
                f"got shape {array.shape[1:]}"
            )
        kind, array = ("time", array) if array.ndim == 1 else ("table", array.T)
    else:
        if isinstance(value, (str, bytes, bool)) or value is None:
            raise TypeError(f"{label} must be {SIGNAL_FORMS}; got {value!r}")
        try:
            array = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise TypeError(
                f"{label} must be {SIGNAL_FORMS}; got {type(value).__name__}"
            ) from None
        if array.ndim > 2 or array.size == 0 or (array.ndim == 2 and array.shape[1] != times.size):
            raise ValueError(
                f"{label} must be {SIGNAL_FORMS}, with n_t = {times.size} (the times T); "
                f"got shape {array.shape}"
            )
        kind = ("number", "time?" if array.size == times.size else "runs", "table")[array.ndim]
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{label} has non-finite values")
    return kind, float(array) if kind == "number" else array


def given_inputs(names, times, inputs, psi_d, d):
    """The loop's inputs that the caller gives, by name, and the arrays among them that fix N.

    Returns ``(given, sized)``: `given` maps an input to ``(kind, value)``
    (see :func:`_samples`; the arguments `psi_d` and `d` are ``'number'`` or
    ``'runs'``, a callable `d` is ``'exact'``), `sized` the arrays (N,) and
    (N, n_t) by label, for :func:`batch_size`.
    """
    if inputs is None:
        inputs = {}
    if not isinstance(inputs, Mapping):
        raise TypeError(
            f"inputs must be a mapping of the loop's input names to signals, got "
            f"{type(inputs).__name__}"
        )
    check_names("inputs", inputs, names)
    given = {key: _samples(key, value, times) for key, value in inputs.items()}
    sized = {f"inputs[{k!r}]": v for k, (kind, v) in given.items() if kind in ("runs", "table")}
    if callable(psi_d):
        raise TypeError(
            "psi_d must be a number or an array of numbers (one per run); for a reference "
            "that varies in time give inputs={'psi_d': psi_d}"
        )
    for key, value in (("psi_d", psi_d), ("d", d)):
        if value is None:
            continue
        if key in given:
            raise ValueError(f"{key} is given twice: as the argument {key} and in inputs")
        value = value if callable(value) else per_run(key, value)
        if key not in names:
            if callable(value) or np.any(value != 0):  # 0 is what a loop without it gets
                raise ValueError(
                    f"{key} = {value!r} is given, but the loop has no input {key!r} (its "
                    f"inputs: {', '.join(names) or 'none'})"
                )
            continue
        given[key] = ("exact" if callable(value) else "number" if np.ndim(value) == 0
                      else "runs", value)
        if given[key][0] == "runs":
            sized[key] = value
    return given, sized


class BatchInputs:
    """The inputs of the runs of a batch, in the order of the loop's inputs.

    Input ``k`` of a run is ``constant[k] + amplitude[k] cos(frequency[k] t)
    + table_k(t)`` (the cosine is the disturbance's, the table interpolated
    linearly on the output times `times` as python-control does), or, for an
    input given as a callable of the numpy engine (the argument ``d``), that
    callable plus its cosine. Each term is a number or an array of shape
    (N,); a table is (n_t,) (shared) or (N, n_t). Use :meth:`of` to build one.
    """

    def __init__(self, names, times, n_runs, constant, cosine, tables, exact):
        self.names, self.times, self.n_runs = tuple(names), times, n_runs
        self.constant, self.cosine, self.tables, self.exact = constant, cosine, tables, exact

    @classmethod
    def of(cls, names, times, given, n_runs, d_amplitude, d_frequency):
        """The inputs of `n_runs` runs from :func:`given_inputs`' `given` and the cosine."""
        amplitude = per_run("d_amplitude", d_amplitude, n_runs)
        frequency = per_run("d_frequency", d_frequency, n_runs, nonnegative=True)
        constant, tables, exact = {}, {}, {}
        for key, (kind, value) in given.items():
            if kind == "time?" and n_runs == times.size:
                raise ValueError(
                    f"inputs[{key!r}] has {value.size} values, as many as the runs and as "
                    f"the times T: give it as an array of shape (N, n_t) = "
                    f"({n_runs}, {times.size}), one row per run"
                )
            if kind == "exact":
                exact[key] = _callable_d(value, n_runs, times[0])
            elif kind in ("number", "runs"):
                constant[key] = value
            elif np.all(value == value[..., :1]):  # a table constant in time: no table
                constant[key] = value[..., 0] if value.ndim == 2 else float(value[0])
            else:
                tables[key] = value
        cosine = {}
        if np.any(amplitude != 0):
            if "d" not in names:
                raise ValueError(
                    f"d_amplitude = {d_amplitude!r} is given, but the loop has no input 'd' "
                    f"(its inputs: {', '.join(names) or 'none'})"
                )
            cosine["d"] = (amplitude, frequency)
        return cls(names, times, n_runs, constant, cosine, tables, exact)

    @property
    def varies(self):
        """Whether an input is a table that varies in time (the default `max_step` then)."""
        return bool(self.tables)

    def rows(self, runs):
        """The inputs of the runs `runs` (a slice) alone."""
        def exact(f):
            return lambda t: rows_of(np.asarray(f(t), dtype=float), runs)

        return BatchInputs(
            self.names, self.times, len(range(self.n_runs)[runs]),
            {k: rows_of(v, runs) for k, v in self.constant.items()},
            {k: (rows_of(a, runs), rows_of(w, runs)) for k, (a, w) in self.cosine.items()},
            {k: v[runs] if v.ndim == 2 else v for k, v in self.tables.items()},
            {k: exact(f) for k, f in self.exact.items()},
        )

    def function(self):
        """``u(t)``: the inputs at `t`, one entry per input (a number or an array (N,)).

        Tables are interpolated with their slopes computed here, one
        ``np.searchsorted`` per call; inputs constant in time are one list for
        every call (blocks never mutate it).
        """
        index = {k: i for i, k in enumerate(self.names)}
        base = [self.constant.get(k, 0.0) for k in self.names]
        cosine = [(index[k], a, w) for k, (a, w) in self.cosine.items()]
        exact = [(index[k], f) for k, f in self.exact.items()]
        if not (cosine or exact or self.tables):
            return lambda t: base
        slots = [index[k] for k in self.tables]
        grid, last = self.times, self.times.size - 1
        if slots:
            values = np.stack(np.broadcast_arrays(*self.tables.values()))
            slopes = np.diff(values, axis=-1) / np.diff(grid)

        def inputs(t):
            u = list(base)
            for k, a, w in cosine:
                u[k] = u[k] + a * np.cos(w * t)
            for k, f in exact:
                u[k] = u[k] + np.asarray(f(t), dtype=float)
            if slots:  # on (grid[j], grid[j + 1]] holding t, as python-control finds it
                j = min(max(int(np.searchsorted(grid, t)), 1), last) - 1
                now = values[..., j] + slopes[..., j] * (t - grid[j])
                for i, k in enumerate(slots):
                    u[k] = u[k] + now[i]
            return u

        return inputs

    def grid(self):
        """The inputs at every output time: numbers, columns (N, 1), rows (n_t,) or (N, n_t)."""
        times, shape = self.times, (self.n_runs,)
        u = [_column(self.constant.get(k, 0.0)) for k in self.names]
        for i, k in enumerate(self.names):
            if k in self.cosine:
                a, w = self.cosine[k]
                u[i] = u[i] + _column(a) * np.cos(_column(w) * times)
            if k in self.exact:
                f = self.exact[k]
                u[i] = u[i] + np.stack([np.broadcast_to(np.asarray(f(t), dtype=float), shape)
                                        for t in times], axis=1)
            if k in self.tables:
                u[i] = u[i] + self.tables[k]
        return u

    def kernel_arrays(self):
        """``(c, a, w)`` and the table ``(tu, uv)`` of :meth:`CompiledLoop.run`."""
        shape = (self.n_runs, len(self.names))
        c, a, w = np.zeros(shape), np.zeros(shape), np.zeros(shape)
        uv = np.zeros(shape + (self.times.size if self.tables else 1,))
        for i, k in enumerate(self.names):
            c[:, i] = self.constant.get(k, 0.0)
            if k in self.cosine:
                a[:, i], w[:, i] = self.cosine[k]
            if k in self.tables:
                uv[:, i] = self.tables[k]
        return (c, a, w), (self.times if self.tables else self.times[:1], uv)


def _callable_d(d, n_runs, t0):
    """The callable `d` of the numpy engine, checked at `t0`."""
    try:
        sample = np.asarray(d(t0), dtype=float)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"d(t) must return a number or an array of shape (N,): {exc}") from None
    if sample.shape not in ((), (n_runs,)) or not np.all(np.isfinite(sample)):
        raise ValueError(
            f"d(t) must return a finite number or an array of shape ({n_runs},), "
            f"got {sample!r} at t = {t0}"
        )
    return d
