r"""Performance metrics of a heading response, vectorised over runs.

Every metric is computed from the sampled signals of one run (arrays of shape
``(n_t,)``) or of a batch of runs (shape ``(N, n_t)``, one row per run) on a
common time grid; nothing loops over runs in Python. Signals between samples
are taken as linear (the same convention as the trapezoidal rule).
"""

import numbers

import control as ct
import numpy as np

from .._validation import check_real, check_times

__all__ = ["metrics_from_arrays", "response_metrics"]

#: Names of the metrics, in the order of the columns of a metrics table.
METRIC_KEYS = (
    "settling_time",
    "overshoot",
    "steady_state_error_mean",
    "steady_state_error_max",
    "reaching_time",
    "peak_moment",
    "control_energy",
    "chattering",
)

#: Unit of each metric.
METRIC_UNITS = {
    "settling_time": "s",
    "overshoot": "%",
    "steady_state_error_mean": "rad",
    "steady_state_error_max": "rad",
    "reaching_time": "s",
    "peak_moment": "N·m",
    "control_energy": "N²·m²·s",
    "chattering": "N·m/s",
}

#: Half-width of the settling band, as a fraction of ``|e1(0)|``.
SETTLING_BAND = 0.02

#: Column of each metric in the CSV files the commands write: its name and its
#: unit as an identifier (``settling_time_s``, ``overshoot_pct``,
#: ``control_energy_N2m2s``, ``chattering_Nm_per_s``).
METRIC_COLUMNS = {
    key: key + "_" + unit.translate({ord("%"): "pct", ord("·"): "", ord("²"): "2",
                                     ord("/"): "_per_"})
    for key, unit in METRIC_UNITS.items()
}


def _check_signal(name, value, n_t):
    try:
        x = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(
            f"{name} must be an array of numbers, got {type(value).__name__}"
        ) from None
    if x.ndim not in (1, 2) or x.shape[-1] != n_t:
        raise ValueError(
            f"{name} must have shape (n_t,) or (N, n_t) with n_t = {n_t} (the length of "
            f"time), got shape {x.shape}"
        )
    if not np.all(np.isfinite(x)):
        raise ValueError(f"{name} must hold finite values; it has NaN or inf")
    return x


def _check_eps(eps, batch):
    if isinstance(eps, numbers.Real) and not isinstance(eps, bool):
        return check_real("eps", eps, nonnegative=True)  # 0: the relay, reached at S = 0
    try:
        e = np.asarray(eps, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"eps must be a number >= 0 [rad/s], got {eps!r}") from None
    if e.shape not in ((), (batch,)):
        raise ValueError(
            f"eps must be a number or an array of shape ({batch},), one per run; "
            f"got shape {e.shape}"
        )
    if not np.all(np.isfinite(e) & (e >= 0)):
        raise ValueError(f"eps must be finite and >= 0 [rad/s], got {eps!r}")
    return e


def _trapezoid(y, t):
    """Trapezoidal integral of `y` over `t` along the last axis."""
    return np.sum(0.5 * (y[..., 1:] + y[..., :-1]) * np.diff(t), axis=-1)


def _crossing(t, a, b, level, k):
    """Time where the line from ``(t[k], a)`` to ``(t[k+1], b)`` reaches `level`."""
    with np.errstate(divide="ignore", invalid="ignore"):
        fraction = np.where(a != b, (a - level) / (a - b), 0.0)
    return t[k] + np.clip(fraction, 0.0, 1.0) * (t[k + 1] - t[k])


def _settling_time(t, abs_e1, band):
    outside = abs_e1 > band[..., None]
    n_t = t.size
    # Index of the last sample outside the band (-1 if none).
    last = n_t - 1 - np.argmax(outside[..., ::-1], axis=-1)
    last = np.where(outside.any(axis=-1), last, -1)
    k = np.clip(last, 0, n_t - 2)
    a = np.take_along_axis(abs_e1, k[..., None], axis=-1)[..., 0]
    b = np.take_along_axis(abs_e1, (k + 1)[..., None], axis=-1)[..., 0]
    settle = _crossing(t, a, b, band, k)
    settle = np.where(last < 0, t[0], settle)
    return np.where(last == n_t - 1, np.nan, settle)


def _reaching_time(t, s, eps):
    # |S| reaching the layer; for a relay (eps = 0) S reaching or crossing zero: S taken
    # with the sign that makes it positive at the start, so it reaches 0 from above
    relay = (eps == 0)[:, None]
    x = np.where(relay, s * np.sign(s[:, :1]), np.abs(s))
    inside = x <= eps[:, None]
    first = np.argmax(inside, axis=-1)
    k = np.clip(first - 1, 0, t.size - 2)
    a = np.take_along_axis(x, k[..., None], axis=-1)[..., 0]
    b = np.take_along_axis(x, (k + 1)[..., None], axis=-1)[..., 0]
    reach = np.where(first == 0, t[0], _crossing(t, a, b, eps, k))
    return np.where(inside.any(axis=-1), reach, np.nan)


def metrics_from_arrays(time, e1, s, tau, eps, tail=5.0):
    r"""Performance metrics of one heading response or of a batch of them.

    Parameters
    ----------
    time : array_like, shape (n_t,)
        Sample times [s], strictly increasing, common to all runs.
    e1 : array_like, shape (n_t,) or (N, n_t)
        Heading error ``psi - psi_d`` [rad], one row per run for a batch.
    s : array_like, shape like `e1`
        Sliding variable [rad/s].
    tau : array_like, shape like `e1`
        Control yaw moment [N·m].
    eps : float or array_like, shape (N,)
        Boundary-layer width [rad/s], >= 0, for the reaching time; one per run
        if it differs between runs.
    tail : float, optional
        Length [s] of the final window over which the steady-state error is
        measured, ``0 < tail <= time[-1] - time[0]`` (default 5 s).

    Returns
    -------
    dict
        One entry per metric below, in this order; each value is a float for
        one run, or an ndarray of shape ``(N,)`` for a batch. With
        :math:`t_0, t_f` the first and last times, :math:`T = t_f - t_0`, and
        signals linear between samples:

        ``'settling_time'`` [s]
            The 2 % settling time: the last time :math:`|e_1|` crosses into
            the band :math:`|e_1| \le 0.02\,|e_1(t_0)|` (linearly interpolated
            between the last sample outside the band and the next one);
            ``t0`` if no sample is outside; ``nan`` (never settled) if the
            last sample is outside.
        ``'overshoot'`` [%]
            How far the error crosses past zero beyond the error the loop
            keeps at the end, in percent of the initial error:
            :math:`100\,\max(0, \max_t(-\operatorname{sign}(e_1(t_0))\,e_1(t))
            - E) / |e_1(t_0)|`, with :math:`E` the ``'steady_state_error_max'``
            below. A response that settles onto zero has :math:`E \approx 0`
            and this is the usual overshoot; a ripple that stays (a
            sinusoidal disturbance) is not counted as an overshoot: only an
            excursion past it is. 0 if the error never crosses; ``nan`` if
            :math:`e_1(t_0) = 0`.
        ``'steady_state_error_mean'``, ``'steady_state_error_max'`` [rad]
            Time average (trapezoidal, divided by the window's length) and
            maximum of :math:`|e_1|` over the samples with
            :math:`t \ge t_f - \text{tail}`.
        ``'reaching_time'`` [s]
            The first time :math:`|s| \le \varepsilon` (the boundary layer is
            reached), linearly interpolated; ``t0`` if it starts inside;
            ``nan`` if never. For :math:`\varepsilon = 0` (the relay) the
            first time :math:`s` reaches or crosses zero (a sampled relay
            crosses it between samples and rarely lands on it).
        ``'peak_moment'`` [N·m]
            :math:`\max_t |\tau(t)|`.
        ``'control_energy'`` [N²·m²·s]
            :math:`\int_{t_0}^{t_f} \tau^2\,dt` by the trapezoidal rule.
        ``'chattering'`` [N·m/s]
            Total variation of :math:`\tau` per second,
            :math:`\sum_k |\tau_{k+1} - \tau_k| / T`; for a smooth
            :math:`\tau` it tends to the mean of :math:`|\dot\tau|`, so it is
            large when the moment switches rapidly.

    Raises
    ------
    TypeError
        If an argument is not numeric.
    ValueError
        If ``time`` is not 1-D and strictly increasing, the signals' shapes do
        not match it or one another, a value is not finite, `eps` is negative,
        or `tail` is not in ``(0, time[-1] - time[0]]``.

    See Also
    --------
    response_metrics : the same from a simulated closed loop.

    Examples
    --------
    An error decaying as ``exp(-t)`` settles at ``ln 50 = 3.91`` s:

    >>> import numpy as np
    >>> from auv_control import metrics_from_arrays
    >>> t = np.linspace(0.0, 10.0, 10001)
    >>> e1 = np.exp(-t)
    >>> m = metrics_from_arrays(t, e1, s=0 * t, tau=2 * e1, eps=0.5)
    >>> round(m["settling_time"], 3), m["overshoot"], round(m["control_energy"], 3)
    (3.912, 0.0, 2.0)

    A batch of two runs gives arrays:

    >>> m = metrics_from_arrays(t, np.stack([e1, -e1]), 0 * t[None], 0 * t[None], eps=0.5)
    >>> m["settling_time"].round(3)
    array([3.912, 3.912])
    """
    t = check_times("time", time)
    e1 = _check_signal("e1", e1, t.size)
    s = _check_signal("s", s, t.size)
    tau = _check_signal("tau", tau, t.size)
    try:
        shape = np.broadcast_shapes(e1.shape, s.shape, tau.shape)
    except ValueError:
        raise ValueError(
            f"e1, s and tau must have the same number of runs, got shapes "
            f"{e1.shape}, {s.shape}, {tau.shape}"
        ) from None
    batched = len(shape) == 2
    n = shape[0] if batched else 1
    e1, s, tau = (np.broadcast_to(x, (n, t.size)) for x in (e1, s, tau))
    eps = _check_eps(eps, n)
    duration = t[-1] - t[0]
    tail = check_real("tail", tail, positive=True)
    if tail > duration * (1 + 1e-12):
        raise ValueError(
            f"tail must be at most the duration of the response, "
            f"{float(duration)!r} s; got {tail!r}"
        )

    abs_e1 = np.abs(e1)
    initial = abs_e1[:, 0]
    window = t >= t[-1] - tail
    t_tail, e_tail = t[window], abs_e1[:, window]
    if t_tail.size >= 2:
        ss_mean = _trapezoid(e_tail, t_tail) / (t_tail[-1] - t_tail[0])
    else:
        ss_mean = e_tail[:, -1]
    ss_max = e_tail.max(axis=-1)

    crossing = (-np.sign(e1[:, :1]) * e1).max(axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        overshoot = 100.0 * np.maximum(0.0, crossing - ss_max) / initial
    overshoot = np.where(initial > 0, overshoot, np.nan)

    result = {
        "settling_time": _settling_time(t, abs_e1, SETTLING_BAND * initial),
        "overshoot": overshoot,
        "steady_state_error_mean": ss_mean,
        "steady_state_error_max": ss_max,
        "reaching_time": _reaching_time(t, s, np.broadcast_to(eps, (n,))),
        "peak_moment": np.abs(tau).max(axis=-1),
        "control_energy": _trapezoid(tau**2, t),
        "chattering": np.sum(np.abs(np.diff(tau, axis=-1)), axis=-1) / duration,
    }
    if batched:
        return result
    return {key: float(value[0]) for key, value in result.items()}


def response_metrics(response, eps=None, tail=5.0):
    """Performance metrics of a simulated heading loop.

    Parameters
    ----------
    response : control.TimeResponseData
        A response of a closed loop (:func:`closed_loop` through
        :func:`simulate`) with the outputs ``'e1'`` [rad], ``'s'`` [rad/s] and
        ``'tau'`` [N·m].
    eps : float, optional
        Boundary-layer width [rad/s], >= 0 (0: the relay, reached at S = 0).
        Default: ``response.params['eps']``
        (set when the gains were passed as ``params`` to :func:`simulate`, as
        :func:`run_scenario` does).
    tail : float, optional
        Length [s] of the final window of the steady-state error (default 5).

    Returns
    -------
    dict
        The metrics of :func:`metrics_from_arrays`, as floats.

    Raises
    ------
    TypeError
        If `response` is not a ``control.TimeResponseData``.
    ValueError
        If it lacks one of the outputs, `eps` is not given and not in its
        params, or an argument is invalid (see :func:`metrics_from_arrays`).

    Examples
    --------
    >>> import numpy as np
    >>> from auv_control import (closed_loop, response_metrics, simulate,
    ...                          smc_controller, steering_plant)
    >>> loop = closed_loop(steering_plant(), smc_controller())
    >>> resp = simulate(loop, np.linspace(0, 10, 201), x0=[0, 0, 1.0])
    >>> m = response_metrics(resp, eps=0.5)
    >>> round(m["settling_time"], 1), m["overshoot"]  # about ln(50) / a1 = 3.9 s
    (3.9, 0.0)
    """
    if not isinstance(response, ct.TimeResponseData):
        raise TypeError(
            f"response must be a control.TimeResponseData, got {type(response).__name__}"
        )
    labels = list(response.output_labels or [])
    missing = [name for name in ("e1", "s", "tau") if name not in labels]
    if missing:
        raise ValueError(
            f"response lacks the output(s) {', '.join(map(repr, missing))} "
            f"(it has {', '.join(map(repr, labels)) or 'none'}); simulate a closed loop"
        )
    if eps is None:
        params = response.params or {}
        if "eps" not in params:
            raise ValueError(
                "eps is not given and not in response.params; pass eps= (the "
                "boundary-layer width [rad/s]) or simulate with params={'eps': ...}"
            )
        eps = params["eps"]
    outputs = np.atleast_2d(response.outputs)
    signal = {name: outputs[labels.index(name)] for name in ("e1", "s", "tau")}
    return metrics_from_arrays(response.time, signal["e1"], signal["s"], signal["tau"], eps, tail)
