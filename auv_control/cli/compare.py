"""``auv-control compare``: every heading controller on the same scenarios, continuous, sampled."""

import argparse
import csv
import io
import math

from .common import Progress, UsageError, add_output_arguments, positive, seed

__all__: list[str] = []

#: Figures of the continuous cases written, by file stem: the scenario each shows.
FIGURES = {"nominal": "nominal", "disturbance": "d = 2 cos t", "noise": "noise"}

#: The scenario of the sampled cases' figures, one per period (``sampled_<ms>ms``).
SAMPLED_FIGURE = "d = 2 cos t"

CONTROLLER_NAMES = ("smc", "ismc", "sta", "pid", "lqr")

#: ``studies.compare.DEFAULT_PERIODS`` [s] and ``DISCRETIZATIONS``, as the parser shows them.
DEFAULT_PERIODS = (0.02, 0.05, 0.1)
DISCRETIZATIONS = ("explicit", "implicit")


def register(subparsers):
    """Add the ``compare`` command to the ``auv-control`` parser."""
    parser = subparsers.add_parser(
        "compare",
        help="run SMC, ISMC, super-twisting, PID and LQR on the same scenarios, "
        "continuous and sampled",
        description="Run each heading controller (tuned as the comparison guide says) on "
        "the same scenarios (nominal, box corners, constant and 2 cos t disturbance, "
        "measurement noise, an actuator limit), continuous (adaptive RK45; the "
        "super-twisting, which switches, sampled at 1 ms, implicit) and sampled at each of "
        "--periods with each of --discretization, and write compare.md, metrics.csv and "
        "figures of the heading error and moment. There is no --dt: no case has a fixed "
        "integration step to set.",
    )
    parser.add_argument(
        "--controllers", default=",".join(CONTROLLER_NAMES), metavar="LIST",
        help=f"comma-separated subset of {','.join(CONTROLLER_NAMES)} (default: all)",
    )
    parser.add_argument("--duration", type=positive, default=30.0, metavar="T",
                        help="length of each run [s], > 4 pi (the final window of the "
                        "steady metrics; default 30)")
    parser.add_argument(
        "--periods", default=",".join(f"{p:g}" for p in DEFAULT_PERIODS), metavar="LIST",
        help="comma-separated sampling periods [s] of the sampled cases (default: "
        f"{','.join(f'{p:g}' for p in DEFAULT_PERIODS)}); 'none' for the continuous cases "
        "only",
    )
    parser.add_argument(
        "--discretization", default=",".join(DISCRETIZATIONS), metavar="LIST",
        help=f"comma-separated subset of {','.join(DISCRETIZATIONS)}: how the sampled cases "
        "discretise the controllers (default: both; the PID and LQR have no implicit form, "
        "so no implicit cases)",
    )
    parser.add_argument("--seed", type=seed, default=0,
                        help="seed of the measurement noise (default 0)")
    parser.add_argument("--dt", default=None, help=argparse.SUPPRESS)  # gone: a clear error
    add_output_arguments(parser, "auv_control_compare")
    parser.set_defaults(func=run)
    return parser


def _names(option, text, choices):
    names = [name.strip() for name in text.split(",") if name.strip()]
    unknown = [name for name in names if name not in choices]
    if unknown or not names or len(set(names)) != len(names):
        raise UsageError(
            f"{option} must be a comma-separated list of distinct names from "
            f"{', '.join(choices)}; got {text!r}"
        )
    return names


def _controllers(text):
    names = _names("--controllers", text, CONTROLLER_NAMES)
    from ..studies.compare import compare_controllers

    tuned = compare_controllers()
    return {name: tuned[name] for name in names}


def _periods(text):
    if text.strip().lower() == "none":
        return ()
    periods = []
    for item in text.split(","):
        try:
            value = float(item)
        except ValueError:
            value = math.nan
        if not (math.isfinite(value) and value > 0) or value in periods:
            raise UsageError(f"--periods must be 'none' or a comma-separated list of distinct "
                             f"sampling periods [s] > 0, such as 0.02,0.05; got {text!r}")
        periods.append(value)
    return tuple(periods)


def _csv(result):
    from ..studies.compare import COMPARE_METRICS

    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(["case", "controller", "discretization", "period", "scenario", "metric",
                     "value", "unit"])
    for label, metrics in result.metrics.items():
        case = result.cases[label]
        period = "" if case["period"] is None else f"{case['period']:g}"
        for j, scenario in enumerate(result.scenarios):
            for key, unit in COMPARE_METRICS.items():
                value = "diverged" if metrics["diverged"][j] else f"{metrics[key][j]:.12g}"
                writer.writerow([label, case["controller"],
                                 case["discretization"] or "continuous", period, scenario,
                                 key, value, unit])
    return buffer.getvalue()


def _sampled_stem(period):
    return f"sampled_{period * 1e3:g}ms"


def run(args):
    """Run ``compare`` with parsed arguments; return the exit status."""
    import matplotlib.pyplot as plt

    from ..plotting.compare import plot_compare
    from ..studies.compare import DEFAULT_WINDOW, compare, compare_markdown
    from ..studies.output import OutputDir

    if args.dt is not None:
        raise UsageError("--dt is gone: the continuous cases are integrated by adaptive RK45 "
                         "(simulate_batch), the sampled ones at --periods; no case has a "
                         "fixed step to set")
    controllers = _controllers(args.controllers)
    periods = _periods(args.periods)
    discretizations = tuple(_names("--discretization", args.discretization, DISCRETIZATIONS))
    if args.duration <= DEFAULT_WINDOW:
        raise UsageError(f"--duration must exceed the 4 pi s final window of the steady "
                         f"metrics, got {args.duration!r}")
    if any(p >= args.duration for p in periods):
        raise UsageError(f"--periods must be shorter than --duration = {args.duration:g} s, "
                         f"got {args.periods!r}")
    from ..blocks.protocol import block_of

    figured = periods  # the periods with sampled cases: none without one
    if "explicit" not in discretizations and not any(
            block_of(c).implicit is not None for c in controllers.values()):
        figured = ()  # none of these controllers has an implicit form
    out = OutputDir(args.out, force=args.force, command="compare")
    stems = dict(FIGURES) | {_sampled_stem(p): SAMPLED_FIGURE for p in figured}
    names = ["compare.md", "metrics.csv"] + [f"{stem}.{args.format}" for stem in stems]
    out.check(names)
    result = compare(controllers, T=args.duration, periods=periods,
                     discretizations=discretizations, seed=args.seed,
                     progress=Progress("compare", "cases"))
    out.write_text("compare.md", compare_markdown(result))
    out.write_text("metrics.csv", _csv(result))
    for stem, scenario in FIGURES.items():
        figure = plot_compare(result, scenario)
        out.save_figure(f"{stem}.{args.format}", figure, dpi=120)
        plt.close(figure)
    for period in figured:
        cases = [label for label, case in result.cases.items()
                 if case["group"] == "sampled" and case["period"] == period]
        figure = plot_compare(result, SAMPLED_FIGURE, cases=cases)
        out.save_figure(f"{_sampled_stem(period)}.{args.format}", figure, dpi=120)
        plt.close(figure)
    out.prune()
    print(f"wrote {', '.join(names)} to {out.path}")
    return 0
