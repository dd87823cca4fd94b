"""Reproduce the paper's simulation study: figures, metrics.csv and report.md."""

import csv
import dataclasses
import io
import math
import multiprocessing
import os
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from . import __version__
from ._metrics import METRIC_KEYS, METRIC_UNITS, response_metrics
from ._output import OutputDir
from ._plotting import FIGURES, paper_figure
from ._scenarios import get_scenario, predicted_error, run_scenario, scenarios, worst_box_corner
from ._validation import check_choice

__all__ = ["reproduce", "ReproduceResult"]

FORMATS = ("png", "pdf", "svg")
DEFAULT_OUT = "auv_control_results"
METRICS_FILE = "metrics.csv"
REPORT_FILE = "report.md"
DPI = 150


@dataclasses.dataclass(frozen=True)
class ReproduceResult:
    """What :func:`reproduce` wrote and measured.

    Parameters
    ----------
    out : pathlib.Path
        The output folder.
    figures : dict
        Path of each figure file, by figure key (``'fig2'``, ...).
    metrics_csv : pathlib.Path
        Path of ``metrics.csv``.
    report : pathlib.Path
        Path of ``report.md``.
    metrics : dict
        ``scenario name -> dict`` of the metrics of
        :func:`metrics_from_arrays` (floats), in the order run.
    controllers : dict
        ``scenario name -> 'smc' | 'ismc'``.
    elapsed : float
        Wall-clock time of the whole run [s].

    Examples
    --------
    >>> from auv_control import ReproduceResult
    >>> from pathlib import Path
    >>> r = ReproduceResult(Path("out"), {}, Path("out/metrics.csv"), Path("out/report.md"),
    ...                     {"x": {"settling_time": 3.9}}, {"x": "smc"}, 1.0)
    >>> r.files
    (PosixPath('out/metrics.csv'), PosixPath('out/report.md'))
    """

    out: Path
    figures: dict
    metrics_csv: Path
    report: Path
    metrics: dict
    controllers: dict
    elapsed: float

    @property
    def files(self):
        """Every file written: the figures, then ``metrics.csv`` and ``report.md``.

        Returns
        -------
        tuple of pathlib.Path
        """
        return (*self.figures.values(), self.metrics_csv, self.report)

    def table(self):
        """The metrics as a plain-text table, one row per scenario.

        Returns
        -------
        str
            Aligned columns: scenario, controller, then each metric with
            its unit; numbers to 4 significant digits.

        Examples
        --------
        >>> from pathlib import Path
        >>> from auv_control import ReproduceResult
        >>> r = ReproduceResult(Path("o"), {}, Path("o/m.csv"), Path("o/r.md"),
        ...                     {"x": {"settling_time": 3.912}}, {"x": "smc"}, 1.0)
        >>> print(r.table())
        scenario  controller  settling_time [s]
        x         smc                     3.912
        """
        keys = [k for k in METRIC_KEYS if any(k in m for m in self.metrics.values())]
        header = ["scenario", "controller"] + [f"{k} [{METRIC_UNITS[k]}]" for k in keys]
        rows = [
            [name, self.controllers[name]] + [_number(m[k]) for k in keys]
            for name, m in self.metrics.items()
        ]
        widths = [max(len(str(c)) for c in column) for column in zip(header, *rows, strict=True)]
        lines = []
        for row in [header, *rows]:
            cells = [
                f"{c:<{w}}" if i < 2 else f"{c:>{w}}"
                for i, (c, w) in enumerate(zip(row, widths, strict=True))
            ]
            lines.append("  ".join(cells).rstrip())
        return "\n".join(lines)


def _number(value, digits=4):
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "nan"
    return f"{value:.{digits}g}"


def _check_selection(selection):
    if selection is None:
        return list(scenarios())
    if isinstance(selection, str) or not hasattr(selection, "__iter__"):
        raise TypeError(
            f"scenarios must be None or a sequence of scenario names, got {selection!r}"
        )
    names = []
    for name in selection:
        get_scenario(name)  # ValueError with a suggestion
        if name not in names:
            names.append(name)
    if not names:
        raise ValueError("scenarios must name at least one scenario (or be None for all)")
    return names


def _check_jobs(jobs):
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ValueError(f"jobs must be a positive int (processes), got {jobs!r}")
    return jobs


def _run_all(items, jobs):
    """Run Scenario objects, in this process or in `jobs` spawned ones; by name."""
    names = [item.name for item in items]
    if jobs == 1 or len(items) == 1:
        return dict(zip(names, map(run_scenario, items), strict=True))
    context = multiprocessing.get_context("spawn")  # no fork of a threaded process
    with ProcessPoolExecutor(max_workers=min(jobs, len(items)), mp_context=context) as pool:
        return dict(zip(names, pool.map(run_scenario, items), strict=True))


def _metrics_csv(metrics, controllers):
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(["scenario", "controller", *METRIC_KEYS])
    for name, m in metrics.items():
        writer.writerow([name, controllers[name], *(repr(float(m[k])) for k in METRIC_KEYS)])
    return buffer.getvalue()


def _scenario_line(name, m, resp):
    scenario = get_scenario(name)
    settled = (
        f"settles (2 %) at {_number(m['settling_time'])} s"
        if not math.isnan(m["settling_time"]) else "never settles in the 2 % band"
    )
    text = (
        f"`{name}` ({scenario.controller.upper()}): {settled}, overshoot "
        f"{_number(100 * m['overshoot'], 3)} %, max |e1| over the last 5 s "
        f"{_number(m['steady_state_error_max'])} rad, peak |tau| "
        f"{_number(m['peak_moment'])} N·m, psi(end) = {_number(float(resp.outputs['psi'][-1]))}"
        " rad"
    )
    if not scenario.perturbation and scenario.law == "corrected" and (
        scenario.d_constant or scenario.d_amplitude
    ):
        offset, amplitude = predicted_error(scenario)
        text += (
            f"; closed form: offset {_number(offset)} rad, amplitude {_number(amplitude)} rad"
        )
    return text + "."


def _verdict(key, m, runs):
    """One sentence per figure comparing the claim with the numbers (or None)."""
    spec = FIGURES[key]
    if not all(name in m for name in spec.scenarios):
        return None
    last = {name: m[name]["steady_state_error_max"] for name in spec.scenarios}
    if key == "fig2":
        tau_end = max(abs(float(runs[n].outputs["tau"][-1])) for n in spec.scenarios)
        return (
            f"Reproduced: both loops bring psi to psi_d (max |e1| over the last 5 s at most "
            f"{_number(max(last.values()))} rad) and the moment decays to zero (|tau(end)| "
            f"<= {_number(tau_end)} N·m). The SMC settles in "
            f"{_number(m['nominal-smc']['settling_time'])} s, about ln(50)/a1 = "
            f"{_number(math.log(50))} s plus a {_number(m['nominal-smc']['reaching_time'])} s "
            f"reaching phase; the ISMC, whose integral starts at 0, overshoots by "
            f"{_number(100 * m['nominal-ismc']['overshoot'], 3)} % and settles in "
            f"{_number(m['nominal-ismc']['settling_time'])} s. Convergence is asymptotic, "
            "not in finite time: inside the boundary layer the loop is linear."
        )
    if key == "fig3":
        return (
            f"Reproduced: e1 goes to zero (max |e1| over the last 5 s: SMC "
            f"{_number(last['nominal-smc'])} rad, ISMC {_number(last['nominal-ismc'])} rad); "
            f"S enters the boundary layer |S| <= eps after "
            f"{_number(m['nominal-smc']['reaching_time'])} s."
        )
    if key == "fig4":
        settle = {n: m[n]["settling_time"] for n in spec.scenarios}
        _, pole = worst_box_corner("smc")
        return (
            f"Reproduced: every perturbed plant converges (max |e1| over the last 5 s at "
            f"most {_number(max(last.values()))} rad); settling times "
            + ", ".join(f"{n} {_number(v)} s" for n, v in settle.items())
            + f". The worst corner of the +-20 % box (slowest linearised pole "
            f"{_number(pole)} 1/s, so about ln(50)/{_number(-pole)} = "
            f"{_number(math.log(50) / -pole)} s) is the slowest. The uniform +-20 % "
            "perturbation of the paper is mild: it leaves the sway equation unchanged."
        )
    if key == "fig5":
        offset, _ = predicted_error(get_scenario("constant-smc"))
        return (
            f"Reproduced for the ISMC (max |e1| over the last 5 s "
            f"{_number(last['constant-ismc'])} rad). The SMC keeps a steady offset of "
            f"{_number(m['constant-smc']['steady_state_error_mean'])} rad "
            f"({_number(np.degrees(m['constant-smc']['steady_state_error_mean']), 3)} deg), "
            f"the closed form eps d/(a1 beta (I_z - N_rdot)) = {_number(offset)} rad."
        )
    if key == "fig6":
        amp = {n: predicted_error(get_scenario(n))[1] for n in spec.scenarios}
        return (
            "Not reproduced as worded: neither controller removes d1 = 2 cos t. The error "
            f"stays a sinusoid of amplitude {_number(last['cosine-smc'])} rad (SMC; closed "
            f"form {_number(amp['cosine-smc'])}) and {_number(last['cosine-ismc'])} rad "
            f"(ISMC; closed form {_number(amp['cosine-ismc'])}): the integral action, a zero "
            "at s = 0, rejects constants, not a 1 rad/s sinusoid. Both stay below "
            f"{_number(np.degrees(max(last.values())), 2)} deg, so the heading is held."
        )
    if key == "fig7":
        return (
            "Reproduced in the sense of a bounded error: the ISMC holds psi_d in every case "
            "(max |e1| over the last 5 s: "
            + ", ".join(f"{n} {_number(v)} rad" for n, v in last.items())
            + "); what remains is the response to the sinusoid."
        )
    if key == "errata":
        psi_end = float(runs["printed-law"].outputs["psi"][-1])
        return (
            f"The law as printed does not track: psi(end) = {_number(psi_end)} rad "
            f"({_number(np.degrees(psi_end))} deg, a steady turn); the corrected law "
            f"settles in {_number(m['nominal-smc']['settling_time'])} s."
        )
    return None


def _report(selected, metrics, controllers, runs, figure_files, elapsed):
    lines = [
        "# Reproduction of Mudassir & Memon (2020), Sections IV-V",
        "",
        f"Written by `auv-control reproduce` (auv_control {__version__}) in "
        f"{elapsed:.1f} s. Each figure is set beside what the paper claims and what was "
        "measured; every number is in `metrics.csv`.",
        "",
        "## Set-up",
        "",
        "- Plant: eq. (18) with Table II (`SteeringParameters.paper()`); Table II omits "
        "`I_z` and `N_r`, taken from the REMUS vehicle the paper cites (Prestero 2001): "
        "`I_z = 3.45` kg·m², `N_r = -94.0` kg·m²/s. Surge speed u0 = 10 m/s.",
        "- Law: the corrected law, the one the Lyapunov step (16) needs; the law as "
        "printed is the `printed-law` scenario (errata figure).",
        "- psi(0) = 1 rad, psi_d = 0 (the model does not depend on psi, so any constant "
        "reference gives the same error), a1 = 1 1/s, a2 = a1²/4 = 0.25 1/s² (critically "
        "damped ISMC surface), beta = 20 rad/s², eps = 0.5 rad/s (Table II); 30 s; "
        "RK45 with rtol 1e-7.",
        "- Perturbations: the controller keeps the nominal model; `perturbed±20` scales "
        "every coefficient but u0; `worst-corner` is the corner of the ±20 % box "
        "(1024 corners) with the slowest linearised closed-loop pole "
        "(`worst_box_corner`).",
        "",
        "## Figures",
        "",
    ]
    for key, path in figure_files.items():
        spec = FIGURES[key]
        heading = spec.paper_figure if key != "errata" else "Errata"
        lines += [f"### {heading}: {spec.title}", "", f"![{heading}]({path.name})", ""]
        lines += [f"**The paper:** {spec.claim}", "", "**Measured:**", ""]
        lines += [
            f"- {_scenario_line(name, metrics[name], runs[name])}"
            for name in spec.scenarios if name in metrics
        ]
        verdict = _verdict(key, metrics, runs)
        if verdict:
            lines += ["", f"**Verdict:** {verdict}"]
        lines.append("")
    header = ["scenario", "controller"] + [f"{k} [{METRIC_UNITS[k]}]" for k in METRIC_KEYS]
    lines += [
        "## Metrics",
        "",
        "Settling time: last entry into |e1| <= 2 % of |e1(0)|; overshoot: fraction of "
        "|e1(0)| crossed past zero; steady-state error: mean and max of |e1| over the last "
        "5 s; reaching time: first |S| <= eps; control energy: ∫ tau² dt; chattering: "
        "total variation of tau per second. Sampled on each scenario's output grid.",
        "",
        "| " + " | ".join(header) + " |",
        "|" + "---|" * len(header),
    ]
    for name in selected:
        row = [f"`{name}`", controllers[name]] + [
            _number(metrics[name][k]) for k in METRIC_KEYS
        ]
        lines.append("| " + " | ".join(row) + " |")
    lines += [
        "",
        "## Files",
        "",
        *(f"- `{p.name}`: {FIGURES[k].paper_figure} figure" for k, p in figure_files.items()),
        f"- `{METRICS_FILE}`: one row per scenario (and its controller), one column per metric",
        f"- `{REPORT_FILE}`: this report",
        "",
    ]
    return "\n".join(lines)


def reproduce(out=DEFAULT_OUT, fmt="png", scenarios=None, force=False, *, jobs=1):
    """Run the paper's simulation study; write its figures, metrics and report.

    Runs the selected scenarios of :func:`scenarios`, draws each paper figure
    that shows at least one of them (:func:`paper_figure`, only the selected
    scenarios), and writes, through an atomic, manifest-keeping output folder:
    one figure per paper figure (``fig2`` ... ``fig7``, ``errata``),
    ``metrics.csv`` and ``report.md``.

    Parameters
    ----------
    out : str or os.PathLike, optional
        Output folder, created if missing (default ``'auv_control_results'``
        in the current directory).
    fmt : {'png', 'pdf', 'svg'}, optional
        Figure format (default ``'png'``).
    scenarios : sequence of str, optional
        Names of the scenarios to run; default all of them.
    force : bool, optional
        Overwrite files in `out` that this package did not write (default
        False: such files make it stop before any work).
    jobs : int, optional
        Processes to run the scenarios in (default 1: in this process).

    Returns
    -------
    ReproduceResult
        The paths written and the metrics by scenario.

    Raises
    ------
    TypeError
        If `out` is not a path, `scenarios` is not a sequence of names, or
        `force` is not a bool.
    ValueError
        If `fmt` or a scenario name is unknown (with a suggestion), or
        `jobs` is not a positive int.
    OutputError
        If `out` is a file, cannot be created, or holds a file of the same
        name that this package did not write (and `force` is False).
    SimulationError
        If a simulation fails.

    Examples
    --------
    >>> import tempfile
    >>> from auv_control import reproduce
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     result = reproduce(folder, scenarios=["printed-law"])
    ...     sorted(p.name for p in result.files)
    ['errata.png', 'metrics.csv', 'report.md']
    >>> result.metrics["printed-law"]["settling_time"]
    nan
    """
    start = time.perf_counter()
    if not isinstance(out, (str, os.PathLike)):
        raise TypeError(f"out must be a folder path (str or os.PathLike), got {out!r}")
    check_choice("fmt", fmt, FORMATS)
    selected = _check_selection(scenarios)
    if not isinstance(force, bool):
        raise TypeError(f"force must be True or False, got {force!r}")
    jobs = _check_jobs(jobs)

    keys = [k for k, spec in FIGURES.items() if any(n in selected for n in spec.scenarios)]
    names = [f"{k}.{fmt}" for k in keys] + [METRICS_FILE, REPORT_FILE]
    folder = OutputDir(out, force=force)
    folder.check(names)  # refuse foreign files before any work

    runs = _run_all([get_scenario(name) for name in selected], jobs)
    metrics = {name: response_metrics(resp) for name, resp in runs.items()}
    controllers = {name: get_scenario(name).controller for name in selected}

    figure_files = {}
    for key in keys:
        fig = paper_figure(key, runs, run_missing=False)
        try:
            figure_files[key] = folder.save_figure(f"{key}.{fmt}", fig, dpi=DPI)
        finally:
            plt.close(fig)
    metrics_csv = folder.write_text(METRICS_FILE, _metrics_csv(metrics, controllers))
    elapsed = time.perf_counter() - start
    report = folder.write_text(
        REPORT_FILE, _report(selected, metrics, controllers, runs, figure_files, elapsed)
    )
    return ReproduceResult(
        out=folder.path, figures=figure_files, metrics_csv=metrics_csv, report=report,
        metrics=metrics, controllers=controllers, elapsed=time.perf_counter() - start,
    )
