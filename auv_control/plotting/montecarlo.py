"""Figures of a Monte Carlo study: the heading envelope and the metric histograms."""

import numpy as np

from .._validation import check_count, check_real
from .style import COLOURS, styled

__all__ = ["plot_envelope", "plot_histograms"]


@styled
def plot_envelope(result, reference=None):
    """Plot the heading envelope of a Monte Carlo study, in degrees over seconds.

    Parameters
    ----------
    result : MonteCarloResult
        The study, from :func:`monte_carlo`.
    reference : float, optional
        Desired heading [rad], drawn dashed; default the study's ``psi_d``
        (a number, or its values over time for a study that had a reference
        over time).

    Returns
    -------
    matplotlib.figure.Figure
        Two axes sharing the time axis. Top: the heading [deg], min-max
        band, 5-95 % and 25-75 % bands, the median and the worst-settling
        run when the headings were kept (else the mean +- 2 std), and the
        reference; all over the runs that did not diverge (their number is
        in the title). Bottom, log scale: the largest ``|psi - reference|`` over
        the runs [deg] (from the min-max envelope) and, when kept, the
        median.

    Raises
    ------
    TypeError
        If `result` is not a MonteCarloResult or `reference` not a number.

    Examples
    --------
    >>> from auv_control import monte_carlo, plot_envelope
    >>> fig = plot_envelope(monte_carlo(10, seed=0, duration=10.0))
    >>> fig.axes[0].get_ylabel(), fig.axes[1].get_yscale()
    ('heading ψ [deg]', 'log')
    """
    import matplotlib.pyplot as plt

    _check_result(result)
    env = result.envelope
    t, deg = env["time"], np.degrees
    if reference is None and np.ndim(result.settings["psi_d"]) > 0:
        # A reference over time: its values at the study's output times, on the grid.
        reference = np.interp(t, result.settings["reference_time"], result.settings["psi_d"])
    else:
        reference = check_real(
            "reference", result.settings["psi_d"] if reference is None else reference)
    fig, (ax, ax_err) = plt.subplots(
        2, 1, figsize=(7.5, 6.5), sharex=True, layout="constrained",
        gridspec_kw={"height_ratios": [3, 2]},
    )
    ax.fill_between(t, deg(env["min"]), deg(env["max"]), color=COLOURS[0], alpha=0.15,
                    label="min - max")
    worst_error = np.maximum(np.abs(env["min"] - reference), np.abs(env["max"] - reference))
    tiny = np.finfo(float).tiny
    ax_err.semilogy(t, np.maximum(deg(worst_error), tiny), color=COLOURS[1], lw=1.5,
                    label="largest over the runs")
    if "percentiles" in env:
        p = env["percentiles"]
        ax.fill_between(t, deg(p[5.0]), deg(p[95.0]), color=COLOURS[0], alpha=0.3,
                        label="5 - 95 %")
        ax.fill_between(t, deg(p[25.0]), deg(p[75.0]), color=COLOURS[0], alpha=0.5,
                        label="25 - 75 %")
        ax.plot(t, deg(p[50.0]), color=COLOURS[0], lw=1.5, label="median")
        # The slowest run that has a heading (a diverged run has none).
        settling = np.where(np.isnan(result.metrics["settling_time"]), np.inf,
                            result.metrics["settling_time"])
        worst = int(np.argmax(np.where(result.diverged, -np.inf, settling)))
        if np.isfinite(settling[worst]):
            label = f"slowest to settle (run {worst}, {settling[worst]:.3g} s)"
        elif np.all(np.isinf(settling[~result.diverged])):
            label = f"run {worst} (none settled)"
        else:
            label = f"run {worst}, never settled"
        ax.plot(t, deg(result.psi[worst]), color=COLOURS[1], lw=1.0, ls="-.", label=label)
        median_error = np.median(np.abs(result.psi - reference), axis=0)
        ax_err.semilogy(t, np.maximum(deg(median_error), tiny), color=COLOURS[0], lw=1.5,
                        label="median")
    else:
        ax.fill_between(t, deg(env["mean"] - 2 * env["std"]), deg(env["mean"] + 2 * env["std"]),
                        color=COLOURS[0], alpha=0.35, label="mean ± 2 std")
        ax.plot(t, deg(env["mean"]), color=COLOURS[0], lw=1.5, label="mean")
    ax.plot(t, np.broadcast_to(deg(reference), t.shape), color="k", ls="--", lw=1.0,
            label="reference ψ_d")
    threshold = np.degrees(result.settings["threshold"])
    ax_err.axhline(threshold, color="k", ls=":", lw=1.0,
                   label=f"convergence threshold {threshold:.2g} deg")
    positive = worst_error[worst_error > 0]
    if positive.size:
        ax_err.set_ylim(bottom=max(deg(positive.min()) / 3, 1e-12))
    s = result.settings
    ax.set_title(
        f"{s['controller'].upper()}, {result.n_runs} runs, ±{100 * s['box']:.0f} % box "
        f"({s['sampler']}), scenario {s['scenario']}{_diverged_note(result)}", fontsize=11,
    )
    if np.all(np.isnan(env["mean"])):  # every run diverged: nothing sets the limits
        ax.set_xlim(t[0], t[-1])
    ax.set_ylabel("heading ψ [deg]", fontsize=11)
    ax_err.set_ylabel("|ψ - ψ_d| [deg]", fontsize=11)
    ax_err.set_xlabel("time t [s]", fontsize=11)
    # Fixed places (the step settles high, its error decays): matplotlib's "best" search is
    # slow on thousands of runs and warns when it is.
    for axes, place in ((ax, "lower right"), (ax_err, "upper right")):
        axes.grid(True, alpha=0.3)
        axes.legend(fontsize=9, loc=place)
    return fig


#: Histogram panels: metric key, axis label, the metric's unit (that of
#: ``METRIC_UNITS``; plotting does not import the studies).
_PANELS = (
    ("settling_time", "2 % settling time", "s"),
    ("overshoot", "overshoot", "%"),
    ("steady_state_error_max", "steady-state error max |e1|", "rad"),
    ("reaching_time", "reaching time", "s"),
    ("peak_moment", "peak |τ|", "N·m"),
    ("control_energy", "control energy ∫τ² dt", "N²·m²·s"),
)


def _prefixed(values, unit):
    """Scale `values` by an SI prefix so that the largest is in [1, 1000)."""
    largest = np.max(np.abs(values)) if values.size else 0.0
    for factor, prefix in ((1.0, ""), (1e3, "m"), (1e6, "µ")):
        if largest * factor >= 1.0 or unit == "%":
            return values * factor, f"{prefix}{unit}"
    return values * 1e9, f"n{unit}"


@styled
def plot_histograms(result, bins=30):
    """Plot histograms of the per-run metrics of a Monte Carlo study.

    Parameters
    ----------
    result : MonteCarloResult
        The study, from :func:`monte_carlo`.
    bins : int, optional
        Bins per histogram, >= 1 (default 30).

    Returns
    -------
    matplotlib.figure.Figure
        Six panels: settling time [s], overshoot [%], steady-state error
        [rad, with an SI prefix], reaching time [s], peak moment [N·m] and
        control energy [N²·m²·s]. A run with an undefined metric (never
        settled, say) is left out and counted in the panel's title; a metric
        equal in every run is drawn as one bar and says so.

    Raises
    ------
    TypeError
        If `result` is not a MonteCarloResult or `bins` not an int.
    ValueError
        If `bins` < 1.

    Examples
    --------
    >>> from auv_control import monte_carlo, plot_histograms
    >>> fig = plot_histograms(monte_carlo(10, seed=0, duration=10.0))
    >>> len(fig.axes)
    6
    """
    import matplotlib.pyplot as plt

    _check_result(result)
    bins = check_count("bins", bins)
    fig, axes = plt.subplots(2, 3, figsize=(11, 6.5), layout="constrained")
    for ax, (key, label, unit) in zip(axes.ravel(), _PANELS, strict=True):
        values = result.metrics[key]
        finite, unit = _prefixed(values[np.isfinite(values)], unit)
        title = label
        if finite.size and np.ptp(finite) == 0:
            span = max(abs(finite[0]) * 0.5, 1.0)
            ax.bar(finite[0], finite.size, width=0.1 * span, color=COLOURS[0], alpha=0.8,
                   label=f"{finite.size} runs")
            ax.set_xlim(finite[0] - span, finite[0] + span)
            title += f" (all = {finite[0]:.4g})"
        else:
            ax.hist(finite, bins=bins, color=COLOURS[0], alpha=0.8, label=f"{finite.size} runs")
        missing = values.size - finite.size
        if missing:
            title += f" ({missing} undefined)"
        ax.set_title(title, fontsize=10)
        ax.set_xlabel(f"{label} [{unit}]", fontsize=10)
        ax.set_ylabel("runs", fontsize=10)
        ax.legend(fontsize=8, loc="upper right")
        ax.grid(True, alpha=0.3)
    s = result.settings
    fig.suptitle(f"{s['controller'].upper()}: metrics of {result.n_runs} runs, "
                 f"±{100 * s['box']:.0f} % box ({s['sampler']}), scenario {s['scenario']}"
                 f"{_diverged_note(result)}", fontsize=12)
    return fig


def _diverged_note(result):
    count = result.summary["diverged"]
    return f", {count} diverged" if count else ""


#: What the plots read of a study (duck typing: plotting does not import studies).
_RESULT_ATTRIBUTES = ("envelope", "settings", "metrics", "summary", "diverged", "psi", "n_runs")


def _check_result(result):
    if not all(hasattr(result, name) for name in _RESULT_ATTRIBUTES):
        raise TypeError(
            f"result must be a MonteCarloResult (from monte_carlo), got {type(result).__name__}"
        )
