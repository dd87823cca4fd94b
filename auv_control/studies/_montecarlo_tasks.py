"""The chunks of a Monte Carlo study (private): layout, shipping, merge, and the result.

:func:`monte_carlo` splits its runs into chunks (:func:`chunk_bounds`), runs
them here or on an executor (:func:`collect`), merges their heading
statistics (:func:`merge_envelope`) and returns a :class:`MonteCarloResult`.

A chunk goes to an executor's worker process as bytes: its function and task
pickled with ``cloudpickle`` (:class:`_Shipped`), which pickles lambdas and
closures (the functions of a user's :class:`Block` and those of this
package's factories) by value, and which the worker reads back with the
standard ``pickle.loads``. The calling process has turned every system into
its block, so no python-control system travels.
"""

import concurrent.futures
import dataclasses
import io
import pickle
import signal

import cloudpickle
import numpy as np

from .metrics import METRIC_COLUMNS, METRIC_KEYS

__all__: list[str] = []


@dataclasses.dataclass(frozen=True, eq=False)
class MonteCarloResult:
    """Per-run parameters and metrics of a Monte Carlo study, and its summary.

    Returned by :func:`monte_carlo`; all arrays have one entry (row) per run.

    Parameters
    ----------
    coefficients : tuple of str
        Names of the uncertain coefficients, the columns of `factors`.
    factors : ndarray, shape (n, k)
        Factor applied to each uncertain coefficient, in ``[1 - box, 1 + box]``.
    params : dict of ndarray
        Every plant coefficient by field name, shape ``(n,)``, in its SI unit.
    metrics : dict of ndarray
        The metrics of :func:`metrics_from_arrays` by name, shape ``(n,)``.
    final_error : ndarray, shape (n,)
        ``|e1|`` at the end of the horizon [rad].
    converged : ndarray of bool, shape (n,)
        Whether the run converged (see :func:`monte_carlo`).
    diverged : ndarray of bool, shape (n,)
        Whether the run diverged: its integration failed, or a state, ``s``
        or ``tau`` passed the divergence bound of :func:`simulate`. Its
        metrics and final error are ``nan`` and its heading is left out of
        the envelope: it is counted, never averaged.
    summary : dict
        Fraction converged and the worst cases; see :func:`monte_carlo`.
    envelope : dict
        ``'time'`` [s] of the coarse grid and, over the runs at each time,
        ``'min'``, ``'max'``, ``'mean'``, ``'std'`` of the heading [rad], and
        ``'percentiles'`` (dict: percentile [%] -> array [rad]) when the
        headings were kept.
    psi : ndarray, shape (n, n_grid) or None
        Heading of every run on the coarse grid [rad], if kept.
    settings : dict
        The study's arguments (``n``, ``box``, ``sampler``, ``seed``,
        ``controller``, ``scenario`` (its name), ``coefficients``,
        ``duration`` [s], ``dt`` [s], ``tail`` [s], ``threshold`` [rad],
        ``chunk_size`` (the runs of the largest chunk), ``psi_d`` [rad]).

    Examples
    --------
    >>> from auv_control import monte_carlo
    >>> mc = monte_carlo(8, seed=1, duration=10.0)
    >>> mc.factors.shape, mc.summary["fraction_converged"]
    ((8, 10), 1.0)
    """

    coefficients: tuple
    factors: np.ndarray
    params: dict
    metrics: dict
    final_error: np.ndarray
    converged: np.ndarray
    diverged: np.ndarray
    summary: dict
    envelope: dict
    psi: np.ndarray | None
    settings: dict

    @property
    def n_runs(self):
        """Number of runs."""
        return self.factors.shape[0]

    def to_csv(self):
        """Return the runs as CSV text, one row per run.

        Returns
        -------
        str
            Columns ``run``, ``converged``, the factor of each uncertain
            coefficient (``factor_<name>``), every coefficient's value, the
            final error ``final_error_rad``, the metrics (their units in
            the header: ``settling_time_s``, ...) and ``diverged`` (1 if the
            run's integration failed; its numbers are then ``nan``).

        Examples
        --------
        >>> from auv_control import monte_carlo
        >>> text = monte_carlo(2, seed=0, duration=10.0).to_csv()
        >>> text.splitlines()[0].split(",")[:3]
        ['run', 'converged', 'factor_m']
        """
        columns = {"run": np.arange(self.n_runs), "converged": self.converged.astype(int)}
        for j, name in enumerate(self.coefficients):
            columns[f"factor_{name}"] = self.factors[:, j]
        columns |= self.params
        columns["final_error_rad"] = self.final_error
        for key in METRIC_KEYS:
            columns[METRIC_COLUMNS[key]] = self.metrics[key]
        columns["diverged"] = self.diverged.astype(int)
        buffer = io.StringIO()
        buffer.write(",".join(columns) + "\n")
        table = np.column_stack([np.asarray(c, dtype=float) for c in columns.values()])
        for row in table:
            buffer.write(",".join(_format(x) for x in row) + "\n")
        return buffer.getvalue()


def _format(x):
    if np.isnan(x):
        return "nan"
    if float(x).is_integer() and abs(x) < 1e15:
        return str(int(x))
    return repr(float(x))


def chunk_bounds(n, chunk_size, default):
    """Indices where the chunks of `n` runs start, and `n`: from `n` and `chunk_size` only.

    Without a `chunk_size`, ``ceil(n / default)`` chunks as even as can be.
    """
    if chunk_size is None:
        return np.linspace(0, n, -(-n // default) + 1).round().astype(int)
    return np.append(np.arange(0, n, chunk_size), n)


def nearest(times, targets):
    """Indices of the distinct samples of `times` nearest to each of `targets`."""
    right = np.clip(np.searchsorted(times, targets), 1, times.size - 1)
    left = right - 1
    index = np.where(targets - times[left] <= times[right] - targets, left, right)
    return np.unique(index)


class _Shipped:
    """``function(task)`` of one chunk, which pickles with cloudpickle whatever pickles it.

    An executor that sends it to another process pickles it (with the
    standard pickle, or dask's); its ``__reduce__`` hands over the bytes of
    ``cloudpickle.dumps((function, task))``, which the standard
    ``pickle.loads`` reads in the worker (:func:`_unship`). The bytes are
    made as the executor sends the chunk, so pending chunks hold no copy of
    their runs; a thread pool calls it as it is.
    """

    def __init__(self, function, task):
        self.function, self.task = function, task

    def __call__(self):
        return self.function(self.task)

    def __reduce__(self):
        return _unship, (cloudpickle.dumps((self.function, self.task)),)


def _unship(payload):
    """The :class:`_Shipped` chunk pickled in `payload` (bytes), in the worker."""
    return _Shipped(*pickle.loads(payload))


def _ignore_interrupt():
    """Worker initializer: leave Ctrl-C to the parent, which cancels the chunks."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def collect(function, tasks, n, progress, executor=None, workers=None):
    """``function(task)`` of each task, in order: here, on `executor` or on `workers`.

    An executor (or the process pool of `workers` processes) gets each as a
    :class:`_Shipped` chunk. After each chunk, ``progress(done, n)`` with the
    runs done (its ``'runs'``).
    """
    if workers is not None:
        with concurrent.futures.ProcessPoolExecutor(
            max_workers=workers, initializer=_ignore_interrupt
        ) as pool:
            return collect(function, tasks, n, progress, executor=pool)
    done, chunks = 0, []
    if executor is None:
        results = map(function, tasks)
    else:
        futures = [executor.submit(_Shipped(function, task)) for task in tasks]
        results = (future.result() for future in futures)
    try:
        for chunk in results:
            chunks.append(chunk)
            done += chunk["runs"]
            if progress is not None:
                progress(done, n)
    except BaseException:
        if executor is not None:
            for future in futures:
                future.cancel()
        raise
    return chunks


def merge_envelope(chunks, time):
    """Min, max, mean and std over the runs that did not diverge, merged chunk by chunk.

    The mean and the sum of squared deviations are merged exactly (Chan et al.);
    with no run left every statistic is ``nan``.
    """
    count, mean, m2 = 0, np.zeros(time.size), np.zeros(time.size)
    low, high = np.full(time.size, np.inf), np.full(time.size, -np.inf)
    for c in chunks:
        if not c["count"]:
            continue
        total = count + c["count"]
        delta = c["mean"] - mean
        mean = mean + delta * c["count"] / total
        m2 = m2 + c["m2"] + delta**2 * count * c["count"] / total
        count = total
        low, high = np.minimum(low, c["min"]), np.maximum(high, c["max"])
    if not count:
        nan = np.full(time.size, np.nan)
        return {"time": time, "min": nan, "max": nan, "mean": nan, "std": nan}
    return {"time": time, "min": low, "max": high, "mean": mean, "std": np.sqrt(m2 / count)}
