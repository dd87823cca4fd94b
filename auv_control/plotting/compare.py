"""Figures of the controller comparison: heading error and moment of each case."""

from collections.abc import Sequence

import numpy as np

from .style import COLOURS, STYLE

__all__ = ["plot_compare"]


def _shown(result, cases):
    """The labels to draw and, per label, its controller and discretisation."""
    known = dict(getattr(result, "cases", None) or {})
    for label in result.psi:  # an older result: every label a continuous case
        known.setdefault(label, {"controller": label, "discretization": None,
                                 "period": None, "group": "continuous"})
    if cases is None:
        return [k for k, c in known.items() if c["group"] == "continuous"
                and k in result.psi], known
    if (isinstance(cases, str) or not isinstance(cases, Sequence)
            or not all(isinstance(c, str) for c in cases)):
        raise TypeError(f"cases must be a sequence of case labels, got {cases!r}")
    unknown = [c for c in cases if c not in result.psi]
    if unknown or not cases:
        raise ValueError(f"cases must be labels of the result's cases ({', '.join(result.psi)}), "
                         f"at least one; got {list(cases)!r}")
    return list(cases), known


def plot_compare(result, scenario="nominal", *, cases=None, tau_limits=None, window=None):
    """Heading error (log scale) and moment of the comparison's cases on one scenario.

    Parameters
    ----------
    result : CompareResult
        As :func:`compare` returns (any object with ``scenarios``,
        ``time``, ``psi`` and ``tau`` of that form, and optionally
        ``cases``).
    scenario : str, optional
        Scenario name (default ``'nominal'``).
    cases : sequence of str, optional
        Labels of the cases to draw (keys of ``result.psi``: ``'smc'``,
        ``'smc implicit 20 ms'``, ...). Default: the continuous case of
        every controller (with the sampled stand-in of a discontinuous one).
    tau_limits : (float, float), optional
        Limits of the moment axis [N·m]; default the data's range.
    window : float, optional
        Length [s] of the final window shown enlarged in the third panel,
        where the steady metrics are measured (default the result's
        ``settings['window']``, else the whole run).

    Returns
    -------
    matplotlib.figure.Figure
        Three panels: ``|e1|`` [rad] on a log scale and ``tau`` [N·m] over
        the run, and ``tau`` over the final `window`. One colour per
        controller; an explicit sampled case dashed.

    Raises
    ------
    ValueError
        If `scenario` is not one of the result's scenarios, or `cases` is
        empty or names a case the result lacks.
    TypeError
        If `cases` is not a sequence of str.

    Examples
    --------
    >>> import numpy as np
    >>> from auv_control import CompareResult, plot_compare
    >>> t = np.linspace(0, 5, 51)
    >>> r = CompareResult(["nominal"], {}, t, {"smc": np.exp(-t)[:, None]},
    ...                   {"smc": -np.exp(-t)[:, None]}, {})
    >>> fig = plot_compare(r)
    >>> [ax.get_ylabel() for ax in fig.axes]
    ['|e1| [rad]', 'tau [N·m]', 'tau [N·m]']
    """
    import matplotlib.pyplot as plt

    if scenario not in result.scenarios:
        raise ValueError(f"scenario must be one of {result.scenarios}, got {scenario!r}")
    labels, known = _shown(result, cases)
    j = list(result.scenarios).index(scenario)
    if window is None:
        window = result.settings.get("window", result.time[-1] - result.time[0])
    controllers = list(dict.fromkeys(known[label]["controller"] for label in labels))
    with plt.rc_context(STYLE):
        fig, (ax_e, ax_tau, ax_end) = plt.subplots(3, 1, figsize=(8, 8.5),
                                                   layout="constrained")
        end = result.time >= result.time[-1] - window
        for label in labels:
            case = known[label]
            colour = COLOURS[controllers.index(case["controller"]) % len(COLOURS)]
            style = "--" if case["discretization"] == "explicit" else "-"
            psi = np.asarray(result.psi[label])[:, j]
            tau = np.asarray(result.tau[label])[:, j]
            ax_e.semilogy(result.time, np.maximum(np.abs(psi), 1e-9), style, color=colour,
                          label=label)
            ax_tau.plot(result.time, tau, style, color=colour, label=label)
            ax_end.plot(result.time[end], tau[end], style, color=colour, label=label, lw=1.2)
        ax_e.set_ylabel("|e1| [rad]")
        ax_e.set_ylim(1e-8, 2.0)
        ax_e.set_title(f"Heading error and moment, scenario: {scenario}")
        ax_e.legend(ncols=min(len(labels), 3), loc="lower left")
        ax_tau.set_ylabel("tau [N·m]")
        ax_tau.set_xlabel("time [s]")
        ax_end.set_ylabel("tau [N·m]")
        ax_end.set_xlabel("time [s]")
        ax_end.set_title(f"Moment over the last {window:.3g} s (where chattering is measured)")
        if tau_limits is not None:
            ax_tau.set_ylim(*tau_limits)
    return fig
