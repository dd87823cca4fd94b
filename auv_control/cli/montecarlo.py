"""The ``auv-control montecarlo`` command: a robustness study over the box (private)."""

import json
import math
import sys

import numpy as np

from .common import (
    SLIDING_MODE_CONTROLLERS,
    Progress,
    add_output_arguments,
    add_workers_argument,
    count,
    fraction,
    positive,
    seed,
)

__all__: list[str] = []

DEFAULT_OUT = "auv_control_montecarlo"

#: ``studies.montecarlo.SAMPLERS``, ``TAIL`` [s] and ``CHUNK_SIZE``, and
#: ``simulation.batch.ENGINES``, as the parser shows them (see ``common``).
SAMPLERS = ("uniform", "corners", "lhs")
TAIL = 5.0
CHUNK_SIZE = 2000
ENGINES = ("auto", "compiled", "numpy")


def register(subparsers):
    """Add the ``montecarlo`` command to the `subparsers` of ``auv-control``."""
    parser = subparsers.add_parser(
        "montecarlo",
        help="Monte Carlo robustness study over a box of plant coefficients",
        description="Draw N plants with every coefficient but u0 scaled by a factor in "
        "[1 - box, 1 + box], simulate the heading loop of each (the controller keeps the "
        "nominal model, psi(0) = 1 rad, 20 s), and write runs.csv (one row per run), "
        "summary.json and summary.md (fraction converged, worst cases and their "
        "parameters), and the heading envelope and metric histograms.",
    )
    parser.add_argument("-n", type=count, default=1000, help="number of runs (default 1000)")
    parser.add_argument("--seed", type=seed, default=0,
                        help="seed of the samples, >= 0 (default 0: the same runs every time)")
    parser.add_argument("--box", type=fraction, default=0.2,
                        help="relative half-width of the box, 0 < box < 1 (default 0.2)")
    parser.add_argument("--sampler", choices=SAMPLERS, default="uniform",
                        help="uniform in the box, its corners, or a Latin hypercube "
                        "(default uniform)")
    parser.add_argument("--controller", choices=SLIDING_MODE_CONTROLLERS, default=None,
                        help="controller (default smc, or the scenario's)")
    parser.add_argument("--scenario", default=None, metavar="NAME",
                        help="a scenario of 'auv-control reproduce' (its initial state, "
                        "disturbance, gains, horizon and controller); default the paper's "
                        "nominal case, 20 s")
    parser.add_argument("--tail", type=positive, default=TAIL, metavar="SECONDS",
                        help="final window of the steady-state error [s], at most half "
                        f"the horizon (default {TAIL:g})")
    add_workers_argument(parser, "the chunks")
    parser.add_argument("--chunk-size", type=count, default=None,
                        help="runs per batched solve (default: even chunks of at most "
                        f"{CHUNK_SIZE})")
    parser.add_argument("--engine", choices=ENGINES, default="auto",
                        help="batch engine (default auto: compiled with numba from 1000 runs "
                        "when installed, else numpy)")
    add_output_arguments(parser, DEFAULT_OUT)
    parser.set_defaults(func=run)
    return parser


def _plain(value):
    """JSON-ready copy: numpy scalars to Python, NaN and inf to None."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    return value


def _markdown(result):
    from ..studies.metrics import METRIC_KEYS, METRIC_UNITS

    s, summary = result.settings, result.summary
    lines = [
        f"# Monte Carlo study: {s['controller'].upper()}, {s['n']} runs",
        "",
        f"- box: ±{100 * s['box']:g} % on {', '.join(s['coefficients'])} "
        f"(sampler `{s['sampler']}`, seed {s['seed']}); the controller keeps the nominal model",
        f"- scenario: {s['scenario']}, {s['duration']:g} s",
        f"- converged (final |e1| and max |e1| over the last {s['tail']:g} s "
        f"<= {s['threshold']:g} rad, and 2 % settled if e1(0) != 0): "
        f"{summary['converged']} of {summary['runs']} "
        f"({100 * summary['fraction_converged']:.1f} %)",
        f"- diverged (integration failed or ran away; counted, not in the statistics): "
        f"{summary['diverged']}",
        "",
        "| metric | unit | min | median | max |",
        "|---|---|---|---|---|",
    ]
    for key in METRIC_KEYS:
        values = result.metrics[key]
        finite = values[np.isfinite(values)]
        cells = (
            [f"{f(finite):.4g}" for f in (np.min, np.median, np.max)]
            if finite.size else ["-"] * 3
        )
        lines.append(f"| {key} | {METRIC_UNITS[key]} | " + " | ".join(cells) + " |")
    for title, key in (
        ("Worst settling time", "worst_settling_time"),
        ("Worst steady-state error", "worst_steady_state_error"),
    ):
        worst = summary[key]
        lines += [
            "",
            f"## {title}: {_worst_text(result, key, '.6g')}",
            "",
            "| coefficient | factor | value |",
            "|---|---|---|",
        ]
        for name, factor in worst["factors"].items():
            lines.append(f"| {name} | {factor:.4f} | {worst['params'][name]:.6g} |")
    return "\n".join(lines) + "\n"


#: Metric and unit of each worst case of the summary.
_WORST = {
    "worst_settling_time": ("settling_time", "s"),
    "worst_steady_state_error": ("steady_state_error_max", "rad"),
}


def _worst_text(result, key, spec):
    """The worst case `key` of the summary in words; a run with no value says why."""
    metric, unit = _WORST[key]
    values = result.metrics[metric]
    worst = result.summary[key]
    run = worst["run"]
    if np.all(np.isnan(values)):
        if np.all(result.diverged):
            return "none: every run diverged"
        return "none settled" if metric == "settling_time" else "none"
    if not math.isnan(worst["value"]):
        return f"{worst['value']:{spec}} {unit} (run {run})"
    if result.diverged[run]:
        return f"run {run} diverged"
    missing = int(np.sum(np.isnan(values) & ~result.diverged))
    return f"run {run} never settled ({missing} of {result.n_runs} runs did not settle)"


def run(args):
    """Run the study of the parsed `args` and write its files; return 0."""
    import matplotlib.pyplot as plt

    from ..plotting.montecarlo import plot_envelope, plot_histograms
    from ..plotting.style import FIGURE_DPI
    from ..studies.montecarlo import monte_carlo
    from ..studies.output import OutputDir

    out = OutputDir(args.out, force=args.force, command="montecarlo")
    figures = {"envelope": f"envelope.{args.format}", "histograms": f"histograms.{args.format}"}
    names = ["runs.csv", "summary.json", "summary.md", *figures.values()]
    out.check(names)  # refuse before the work, not after

    chunks = math.ceil(args.n / (args.chunk_size or CHUNK_SIZE))
    result = monte_carlo(
        args.n, box=args.box, sampler=args.sampler, seed=args.seed,
        controller=args.controller, scenario=args.scenario, tail=args.tail,
        workers=args.workers if args.workers > 1 else None, chunk_size=args.chunk_size,
        engine=args.engine, progress=Progress("montecarlo", "runs") if chunks > 1 else None,
    )
    out.write_text("runs.csv", result.to_csv())
    out.write_text(
        "summary.json",
        json.dumps(_plain({"settings": result.settings, "summary": result.summary}), indent=1),
    )
    out.write_text("summary.md", _markdown(result))
    for name, plot in (("envelope", plot_envelope), ("histograms", plot_histograms)):
        fig = plot(result)
        try:
            out.save_figure(figures[name], fig, dpi=FIGURE_DPI)
        finally:
            plt.close(fig)
    out.prune()  # the files of an earlier run that this one did not write again

    summary = result.summary
    print(
        f"{summary['converged']} of {summary['runs']} runs converged "
        f"({100 * summary['fraction_converged']:.1f} %); worst settling time: "
        f"{_worst_text(result, 'worst_settling_time', '.3f')}; worst steady-state error: "
        f"{_worst_text(result, 'worst_steady_state_error', '.3g')}"
        + (f"; {summary['diverged']} diverged" if summary["diverged"] else "")
    )
    print(f"wrote {', '.join(names)} to {out.path}", file=sys.stdout)
    return 0
