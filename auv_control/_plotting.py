"""Figures of the simulation study, one per paper figure, in one consistent style.

:func:`plot_responses` draws any set of closed-loop responses as stacked
panels sharing the time axis (heading and errors in degrees, time in seconds,
moment in N·m); :data:`FIGURES` specifies the paper's figures as data
(:class:`FigureSpec`) and :func:`paper_figure` draws one of them, running the
scenarios it needs.
"""

import dataclasses
from collections.abc import Mapping

import control as ct
import matplotlib.pyplot as plt
import numpy as np

from ._scenarios import get_scenario, predicted_error, run_scenario
from ._validation import check_choice, check_real, suggest

__all__ = ["FigureSpec", "figure_specs", "plot_responses", "paper_figure"]

#: Panels :func:`plot_responses` can draw: (signal, y label, scale to the unit).
PANELS = {
    "psi": ("psi", "heading ψ [deg]", np.degrees),
    "e1": ("e1", "heading error e₁ [deg]", np.degrees),
    "e1-zoom": ("e1", "heading error e₁ [deg]\n(zoom)", np.degrees),
    "r": ("r", "yaw-rate error ė₁ = r [deg/s]", np.degrees),
    "tau": ("tau", "yaw moment τ [N·m]", lambda x: x),
    "s": ("s", "sliding variable S [rad/s]", lambda x: x),
}

#: Legend labels of the registry's scenarios.
LABELS = {
    "nominal-smc": "SMC, nominal plant",
    "nominal-ismc": "ISMC, nominal plant",
    "perturbed+20": "SMC, plant +20 %",
    "perturbed-20": "SMC, plant −20 %",
    "worst-corner": "SMC, worst ±20 % corner",
    "constant-smc": "SMC, d₁ = 2 N·m",
    "constant-ismc": "ISMC, d₁ = 2 N·m",
    "cosine-smc": "SMC, d₁ = 2 cos t N·m",
    "cosine-ismc": "ISMC, d₁ = 2 cos t N·m",
    "combined-ismc": "ISMC, +20 % and d₁ = 2 + 2 cos t",
    "printed-law": "law (14) as printed",
}

#: One colour per line, in order (colour-blind-safe Okabe-Ito palette).
COLOURS = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9")

STYLE = {
    "font.size": 11,
    "axes.titlesize": 12,
    "axes.labelsize": 11,
    "legend.fontsize": 9,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "lines.linewidth": 1.8,
}


@dataclasses.dataclass(frozen=True)
class FigureSpec:
    """What one of the paper's figures shows and claims.

    Parameters
    ----------
    key : str
        File stem and command-line name (``'fig5'``).
    paper_figure : str
        The paper's figure (``'Fig. 5'``) or ``'errata'``.
    title : str
        The figure's title.
    scenarios : tuple of str
        Names of the scenarios drawn, one line each (see :func:`scenarios`).
    panels : tuple of str
        Panels, top to bottom: ``'psi'``, ``'e1'``, ``'e1-zoom'`` (error from
        `zoom_from` on, with the closed forms of :func:`predicted_error`),
        ``'r'``, ``'tau'``, ``'s'``.
    claim : str
        What the paper says the figure shows.
    zoom_from : float, optional
        Start [s] of the time window that sets the zoom panel's limits
        (default 5).
    labels : tuple of (str, str), optional
        Legend labels by scenario name that replace the package's default
        ones in this figure only (default none).
    symlog : tuple of (str, float), optional
        Panels drawn on a symmetric-log y axis, with the half-width of the
        linear region around zero in the panel's unit (``(('tau', 200.0),)``:
        linear within +-200 N·m); default none.

    Examples
    --------
    >>> from auv_control import figure_specs
    >>> spec = figure_specs()["fig5"]
    >>> spec.scenarios, spec.panels
    (('constant-smc', 'constant-ismc'), ('psi', 'e1-zoom'))
    """

    key: str
    paper_figure: str
    title: str
    scenarios: tuple
    panels: tuple
    claim: str
    zoom_from: float = 5.0
    labels: tuple = ()
    symlog: tuple = ()


FIGURES = {
    spec.key: spec
    for spec in (
        FigureSpec(
            "fig2", "Fig. 2", "Yaw angle and control input, nominal plant",
            ("nominal-smc", "nominal-ismc"), ("psi", "tau"),
            "The law stabilises the yaw at ψ_d in finite time; the control input goes "
            "to zero when the yaw reaches ψ_d.",
        ),
        FigureSpec(
            "fig3", "Fig. 3", "Tracking error of yaw, nominal plant",
            ("nominal-smc", "nominal-ismc"), ("e1", "s"),
            "The tracking error e1 = ψ − ψ_d goes to zero.",
        ),
        FigureSpec(
            "fig4", "Fig. 4", "Yaw angle and yaw-rate error, perturbed plant",
            ("nominal-smc", "perturbed+20", "perturbed-20", "worst-corner"), ("psi", "r"),
            "With the parameters perturbed by 20 % the law still reaches the desired yaw "
            "in finite time with zero tracking error.",
        ),
        FigureSpec(
            "fig5", "Fig. 5", "Yaw angle with the constant disturbance d₁ = 2 N·m",
            ("constant-smc", "constant-ismc"), ("psi", "e1-zoom"),
            "The ISMC rejects the constant disturbance and stabilises the AUV at ψ_d.",
            zoom_from=15.0,
        ),
        FigureSpec(
            "fig6", "Fig. 6", "Yaw angle with the sinusoidal disturbance d₁ = 2 cos t N·m",
            ("cosine-smc", "cosine-ismc"), ("psi", "e1-zoom"),
            "The ISMC compensates the sinusoidal disturbance and stabilises the AUV at ψ_d.",
            zoom_from=15.0,
        ),
        FigureSpec(
            "fig7", "Fig. 7", "Yaw angle under a variety of conditions (ISMC)",
            ("nominal-ismc", "constant-ismc", "cosine-ismc", "combined-ismc"),
            ("psi", "e1-zoom"),
            "In all cases (unperturbed, perturbed, constant and sinusoidal disturbance) "
            "the controller works very well.", zoom_from=15.0,
        ),
        FigureSpec(
            "errata", "errata", "The law (14) as printed against the corrected law",
            ("nominal-smc", "printed-law"), ("psi", "tau"),
            "Not a figure of the paper: the paper gives eq. (14) (and (22) for the ISMC) "
            "as the law behind its Fig. 2-7.",
            labels=(("nominal-smc", "corrected law"), ("printed-law", "law (14) as printed")),
            symlog=(("tau", 200.0),),  # the printed law's +-3600 N·m spike, 167 N·m reaching
        ),
    )
}


def figure_specs():
    """The specifications of the paper's figures, by key.

    Returns
    -------
    dict
        :class:`FigureSpec` by key: ``'fig2'`` ... ``'fig7'`` and
        ``'errata'`` (the printed law against the corrected one). A new dict
        each call.

    Examples
    --------
    >>> from auv_control import figure_specs
    >>> list(figure_specs())
    ['fig2', 'fig3', 'fig4', 'fig5', 'fig6', 'fig7', 'errata']
    """
    return dict(FIGURES)


def _check_responses(responses):
    if not isinstance(responses, Mapping) or not responses:
        raise TypeError(
            "responses must be a non-empty mapping of label -> control.TimeResponseData, "
            f"got {type(responses).__name__}"
        )
    for label, resp in responses.items():
        if not isinstance(label, str):
            raise TypeError(f"responses: labels must be str, got {label!r}")
        if not isinstance(resp, ct.TimeResponseData):
            raise TypeError(
                f"responses[{label!r}] must be a control.TimeResponseData, "
                f"got {type(resp).__name__}"
            )


def _signal(resp, name, label):
    labels = list(resp.output_labels or [])
    if name not in labels:
        raise ValueError(
            f"responses[{label!r}] has no output {name!r} (it has {', '.join(labels)})"
        )
    return np.atleast_2d(resp.outputs)[labels.index(name)]


def _reference(resp):
    labels = list(resp.input_labels or [])
    if "psi_d" in labels:
        return np.atleast_2d(resp.inputs)[labels.index("psi_d")]
    return np.zeros_like(resp.time)


def plot_responses(responses, panels=("psi", "tau"), *, title=None, bounds=None,
                   zoom_from=5.0, figsize=None, symlog=None):
    r"""Draw closed-loop responses as stacked panels over a shared time axis.

    Parameters
    ----------
    responses : Mapping
        ``label -> control.TimeResponseData`` of closed loops (outputs
        ``psi``, ``r``, ``tau``, ``s``, ``e1`` as :func:`run_scenario`
        returns); one line per entry, in order, labelled in the legend.
    panels : sequence of str, optional
        Panels top to bottom (default ``('psi', 'tau')``): ``'psi'`` heading
        [deg] with the reference ``psi_d`` drawn; ``'e1'`` heading error [deg]
        with zero drawn; ``'e1-zoom'`` the error with its limits set by the
        values after `zoom_from` and the closed forms in `bounds`; ``'r'``
        yaw rate [deg/s] (the error's rate for a constant reference);
        ``'tau'`` yaw moment [N·m]; ``'s'`` sliding variable [rad/s].
    title : str, optional
        Figure title.
    bounds : Mapping, optional
        ``label -> (offset, amplitude)`` [rad] of :func:`predicted_error`;
        the zoom panel draws the offset (dashed, if not zero) and
        ``offset +- amplitude`` (dotted, if the amplitude is not zero) in the
        line's colour.
    zoom_from : float, optional
        Start [s] of the window that sets the zoom panel's limits (default 5).
    figsize : tuple of float, optional
        Width and height [inch]; default 10.5 wide (legends sit to the right of
        the panels), 2.4 per panel high.
    symlog : Mapping, optional
        ``panel -> linthresh``: panels drawn on a symmetric-log y axis, linear
        within ``+-linthresh`` (in the panel's unit, > 0) and logarithmic
        beyond; default none (every axis linear).

    Returns
    -------
    matplotlib.figure.Figure
        Each panel's legend lists only the entries not already in a legend
        above it (none if there are none); closed-form lines are labelled in
        their own colour and style.

    Raises
    ------
    TypeError
        If `responses` is not a non-empty mapping of str to
        ``TimeResponseData``, `panels` is a str, or `symlog` is not a mapping.
    ValueError
        If a panel name is unknown, a response lacks a signal a panel needs,
        a label in `bounds` is not in `responses`, or a `symlog` panel is not
        drawn or its threshold is not > 0.

    Examples
    --------
    >>> import dataclasses
    >>> from auv_control import get_scenario, plot_responses, run_scenario
    >>> scenario = dataclasses.replace(get_scenario("nominal-smc"), duration=5.0, dt=0.1)
    >>> fig = plot_responses({"SMC": run_scenario(scenario)}, ("psi", "e1", "tau"))
    >>> [ax.get_ylabel() for ax in fig.axes]
    ['heading ψ [deg]', 'heading error e₁ [deg]', 'yaw moment τ [N·m]']
    """
    _check_responses(responses)
    if isinstance(panels, str) or not panels:
        raise TypeError(f"panels must be a non-empty sequence of panel names, got {panels!r}")
    for panel in panels:
        check_choice("panel", panel, tuple(PANELS))
    bounds = {} if bounds is None else dict(bounds)
    unknown = [label for label in bounds if label not in responses]
    if unknown:
        raise ValueError(
            f"bounds has label {unknown[0]!r}{suggest(unknown[0], responses)} that is not "
            f"in responses ({', '.join(responses)})"
        )
    zoom_from = check_real("zoom_from", zoom_from, nonnegative=True)
    symlog = _check_symlog(symlog, panels)
    if figsize is None:
        figsize = (10.5, 0.6 + 2.4 * len(panels))

    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(
            len(panels), 1, sharex=True, figsize=figsize, squeeze=False, layout="constrained"
        )
        axes = axes[:, 0]
        shown = set()  # legend labels already in a panel above
        for ax, panel in zip(axes, panels, strict=True):
            _draw_panel(ax, panel, responses, bounds, zoom_from, shown)
            if panel in symlog:
                ax.set_yscale("symlog", linthresh=symlog[panel])
                unit = PANELS[panel][1].rsplit("[", 1)[-1].rstrip("]")
                ax.set_title(f"symmetric-log axis: linear within ±{symlog[panel]:g} {unit}",
                             fontsize=10)
        axes[-1].set_xlabel("time t [s]")
        end = max(float(resp.time[-1]) for resp in responses.values())
        axes[-1].set_xlim(0.0, end)
        if title:
            fig.suptitle(title)
    return fig


def _check_symlog(symlog, panels):
    if symlog is None:
        return {}
    if not isinstance(symlog, Mapping):
        raise TypeError(
            f"symlog must be a mapping of panel -> linthresh, got {type(symlog).__name__}"
        )
    for panel, linthresh in symlog.items():
        if panel not in panels:
            raise ValueError(
                f"symlog has panel {panel!r}{suggest(panel, panels)} that is not drawn "
                f"({', '.join(panels)})"
            )
        check_real(f"symlog[{panel!r}]", linthresh, positive=True)
    return {panel: float(linthresh) for panel, linthresh in symlog.items()}


def _draw_panel(ax, panel, responses, bounds, zoom_from, shown):
    name, ylabel, scale = PANELS[panel]
    window_values = []
    for i, (label, resp) in enumerate(responses.items()):
        colour = COLOURS[i % len(COLOURS)]
        values = scale(_signal(resp, name, label))
        ax.plot(resp.time, values, color=colour, label=label,
                linestyle="-" if i % 2 == 0 else "--")
        if panel != "e1-zoom":
            continue
        window_values.append(values[resp.time >= zoom_from])
        if label not in bounds:
            continue
        offset, amplitude = (float(np.degrees(b)) for b in bounds[label])
        window_values.append(np.array([offset - amplitude, offset + amplitude]))
        if offset != 0.0:
            ax.axhline(offset, color=colour, linestyle=(0, (5, 3)), linewidth=1.1,
                       label=f"{label}: closed-form offset")
        if amplitude > 0.0:
            for sign in (1.0, -1.0):
                ax.axhline(offset + sign * amplitude, color=colour, linestyle=":",
                           linewidth=1.4,
                           label=f"{label}: closed-form ±amplitude" if sign > 0 else None)
    first = next(iter(responses.values()))
    if panel == "psi":
        ax.plot(first.time, np.degrees(_reference(first)), color="black", linestyle=":",
                linewidth=1.4, label=r"reference $\psi_d$")
    else:
        ax.axhline(0.0, color="black", linestyle=":", linewidth=1.0)
    handles, labels = [], []
    for handle, text in zip(*ax.get_legend_handles_labels(), strict=True):
        if text not in shown:
            handles.append(handle)
            labels.append(text)
    shown.update(labels)
    if panel == "e1-zoom" and window_values:
        values = np.concatenate([np.ravel(v) for v in window_values])
        top = max(float(np.max(np.abs(values))) if values.size else 0.0, 1e-6)
        ax.set_ylim(-1.4 * top, 1.4 * top)
        ax.set_title(f"zoom: limits set by t ≥ {zoom_from:g} s", fontsize=10)
    ax.set_ylabel(ylabel)
    if handles:
        ax.legend(handles, labels, loc="upper left", bbox_to_anchor=(1.01, 1.0),
                  framealpha=0.9, borderaxespad=0.0)


def paper_figure(key, responses=None, *, run_missing=True):
    """Draw one of the paper's figures (see :func:`figure_specs`).

    Parameters
    ----------
    key : str
        ``'fig2'`` ... ``'fig7'`` or ``'errata'``.
    responses : Mapping, optional
        ``scenario name -> control.TimeResponseData`` already simulated;
        the scenarios of the figure not in it are run with
        :func:`run_scenario`.
    run_missing : bool, optional
        If False, draw only the figure's scenarios found in `responses`
        instead of running the others (default True).

    Returns
    -------
    matplotlib.figure.Figure
        Titled ``'<paper figure>: <title>'`` (``'Errata: ...'`` for the
        errata figure); on the zoom panels the closed
        forms of :func:`predicted_error` are drawn for the scenarios they
        hold for (nominal plant, corrected law).

    Raises
    ------
    ValueError
        If `key` is not a figure's key (with a suggestion), or `run_missing`
        is False and `responses` holds none of the figure's scenarios.
    TypeError
        If `responses` is not a mapping of str to ``TimeResponseData``, or
        `run_missing` is not a bool.

    Examples
    --------
    >>> import dataclasses
    >>> from auv_control import get_scenario, paper_figure, run_scenario
    >>> runs = {name: run_scenario(dataclasses.replace(get_scenario(name),
    ...                                                duration=6.0, dt=0.2))
    ...         for name in ("constant-smc", "constant-ismc")}
    >>> fig = paper_figure("fig5", runs)
    >>> fig.get_suptitle()
    'Fig. 5: Yaw angle with the constant disturbance d₁ = 2 N·m'
    """
    check_choice("figure", key, tuple(FIGURES))
    spec = FIGURES[key]
    given = {} if responses is None else responses
    if not isinstance(given, Mapping):
        raise TypeError(f"responses must be a mapping, got {type(given).__name__}")
    if given:
        _check_responses(given)
    if not isinstance(run_missing, bool):
        raise TypeError(f"run_missing must be True or False, got {run_missing!r}")
    names = [n for n in spec.scenarios if run_missing or n in given]
    if not names:
        raise ValueError(
            f"responses holds none of the scenarios of {key!r} "
            f"({', '.join(spec.scenarios)}) and run_missing is False"
        )
    runs, bounds = {}, {}
    own = dict(spec.labels)
    for name in names:
        label = own.get(name, LABELS.get(name, name))
        scenario = get_scenario(name)
        runs[label] = given[name] if name in given else run_scenario(scenario)
        if "e1-zoom" in spec.panels and not scenario.perturbation and (
            scenario.law == "corrected"
        ):
            bounds[label] = predicted_error(scenario)
    heading = spec.paper_figure[:1].upper() + spec.paper_figure[1:]
    return plot_responses(
        runs, spec.panels, title=f"{heading}: {spec.title}", bounds=bounds,
        zoom_from=spec.zoom_from, symlog=dict(spec.symlog),
    )
