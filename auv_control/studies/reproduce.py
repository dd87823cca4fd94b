"""Reproduce the paper's simulation study: figures, metrics.csv and report.md."""

import dataclasses
import multiprocessing
import os
import textwrap
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import matplotlib.pyplot as plt

from .._validation import check_choice, check_count
from ..plotting.style import FIGURE_DPI
from ._reproduce_report import (
    METRICS_FILE,
    OVERSHOOT_FLOOR,
    REPORT_FILE,
    TAIL,
    _metrics_csv,
    _number,
    _report,
    _shown,
)
from .figures import FIGURES, paper_figure
from .metrics import METRIC_COLUMNS, METRIC_KEYS, response_metrics
from .output import FORMATS, OutputDir
from .scenario import get_scenario, run_scenario, scenarios

__all__ = ["reproduce", "ReproduceResult"]

DEFAULT_OUT = "auv_control_results"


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
        """The metrics as a plain-text table, one row per scenario, at most 100 columns wide.

        Returns
        -------
        str
            Aligned columns: scenario, controller (``ctrl``), then each metric
            under a short name with its unit on a second header line; numbers
            to 4 significant digits (3 in exponent notation), overshoots below
            ``OVERSHOOT_FLOOR`` (1e-4 %) printed as 0. Below the table, a key maps
            each short name to its column of ``metrics.csv`` (which keeps the
            raw values; the column names carry the units:
            ``settling_time_s``).

        Examples
        --------
        >>> from pathlib import Path
        >>> from auv_control import ReproduceResult
        >>> r = ReproduceResult(Path("o"), {}, Path("o/m.csv"), Path("o/r.md"),
        ...                     {"x": {"settling_time": 3.912}}, {"x": "smc"}, 1.0)
        >>> print(r.table())
        scenario  ctrl  settle
                           [s]
        x         smc    3.912
        settle = settling_time_s
        """
        keys = [k for k in METRIC_KEYS if any(k in m for m in self.metrics.values())]
        header = ["scenario", "ctrl"] + [SHORT_NAMES[k][0] for k in keys]
        units = ["", ""] + [SHORT_NAMES[k][1] for k in keys]
        rows = [
            [name, self.controllers[name]] + [_cell(_shown(k, m[k])) for k in keys]
            for name, m in self.metrics.items()
        ]
        table = [header, units, *rows]
        widths = [max(len(str(c)) for c in column) for column in zip(*table, strict=True)]
        lines = []
        for row in table:
            cells = [
                f"{c:<{w}}" if i < 2 else f"{c:>{w}}"
                for i, (c, w) in enumerate(zip(row, widths, strict=True))
            ]
            lines.append("  ".join(cells).rstrip())
        key = "; ".join(
            f"{SHORT_NAMES[k][0]} = {METRIC_COLUMNS[k]}" for k in keys
        )
        lines += textwrap.wrap(key, width=TABLE_WIDTH, break_on_hyphens=False)
        if "overshoot" in keys:
            lines.append(f"overshoots below {OVERSHOOT_FLOOR:g} % (integration noise) are "
                         "shown as 0; metrics.csv keeps the raw values")
        return "\n".join(lines)


#: Widest line of :meth:`ReproduceResult.table` [characters].
TABLE_WIDTH = 100

#: Short column name and unit of each metric in the printed table.
SHORT_NAMES = {
    "settling_time": ("settle", "[s]"),
    "overshoot": ("overshoot", "[%]"),
    "steady_state_error_mean": ("|e1|mean", "[rad]"),
    "steady_state_error_max": ("|e1|max", "[rad]"),
    "reaching_time": ("reach", "[s]"),
    "peak_moment": ("|tau|max", "[N·m]"),
    "control_energy": ("energy", "[N²m²s]"),
    "chattering": ("chatter", "[N·m/s]"),
}


def _cell(value):
    text = _number(value)
    return _number(value, 3) if "e" in text else text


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


def _run_all(items, workers):
    """Run Scenario objects, in this process or in `workers` spawned ones; by name."""
    names = [item.name for item in items]
    if workers == 1 or len(items) == 1:
        return dict(zip(names, map(run_scenario, items), strict=True))
    context = multiprocessing.get_context("spawn")  # no fork of a threaded process
    with ProcessPoolExecutor(max_workers=min(workers, len(items)), mp_context=context) as pool:
        return dict(zip(names, pool.map(run_scenario, items), strict=True))


def reproduce(out=DEFAULT_OUT, fmt="png", scenarios=None, force=False, *, workers=1):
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
    workers : int, optional
        Processes to run the scenarios in, >= 1 (default 1: in this process);
        the name :func:`monte_carlo` uses too.

    Returns
    -------
    ReproduceResult
        The paths written and the metrics by scenario.

    Raises
    ------
    TypeError
        If `out` is not a path, `scenarios` is not a sequence of names,
        `force` is not a bool, or `workers` is not an int.
    ValueError
        If `fmt` or a scenario name is unknown (with a suggestion), or
        `workers` is < 1.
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
    workers = check_count("workers", workers)

    keys = [k for k, spec in FIGURES.items() if any(n in selected for n in spec.scenarios)]
    names = [f"{k}.{fmt}" for k in keys] + [METRICS_FILE, REPORT_FILE]
    folder = OutputDir(out, force=force, command="reproduce")
    folder.check(names)  # refuse foreign files before any work

    runs = _run_all([get_scenario(name) for name in selected], workers)
    metrics = {name: response_metrics(resp, tail=TAIL) for name, resp in runs.items()}
    controllers = {name: get_scenario(name).controller for name in selected}

    figure_files = {}
    for key in keys:
        fig = paper_figure(key, runs, run_missing=False)
        try:
            figure_files[key] = folder.save_figure(f"{key}.{fmt}", fig, dpi=FIGURE_DPI)
        finally:
            plt.close(fig)
    metrics_csv = folder.write_text(METRICS_FILE, _metrics_csv(metrics, controllers))
    elapsed = time.perf_counter() - start
    report = folder.write_text(
        REPORT_FILE, _report(selected, metrics, controllers, runs, figure_files, elapsed)
    )
    folder.prune()  # the files of an earlier run that this one did not write again
    return ReproduceResult(
        out=folder.path, figures=figure_files, metrics_csv=metrics_csv, report=report,
        metrics=metrics, controllers=controllers, elapsed=time.perf_counter() - start,
    )
