"""``auv-control compare``: every heading controller on the same scenarios."""

import csv
import io

from .common import Progress, UsageError, add_output_arguments, positive, seed

__all__: list[str] = []

#: Figures written, by file stem: the scenario each shows.
FIGURES = {"nominal": "nominal", "disturbance": "d = 2 cos t", "noise": "noise"}

CONTROLLER_NAMES = ("smc", "ismc", "sta", "pid", "lqr")


def register(subparsers):
    """Add the ``compare`` command to the ``auv-control`` parser."""
    parser = subparsers.add_parser(
        "compare",
        help="run SMC, ISMC, super-twisting, PID and LQR on the same scenarios",
        description="Run each heading controller (tuned as the comparison guide says) on "
        "the same scenarios (nominal, box corners, constant and 2 cos t disturbance, "
        "measurement noise, an actuator limit) and write compare.md, metrics.csv and "
        "figures of the heading error and moment.",
    )
    parser.add_argument(
        "--controllers", default=",".join(CONTROLLER_NAMES), metavar="LIST",
        help=f"comma-separated subset of {','.join(CONTROLLER_NAMES)} (default: all)",
    )
    parser.add_argument("--duration", type=positive, default=30.0, metavar="T",
                        help="length of each run [s], > 4 pi (the final window of the "
                        "steady metrics; default 30)")
    parser.add_argument("--dt", type=positive, default=2e-3,
                        help="fixed integration step [s] (default 0.002)")
    parser.add_argument("--seed", type=seed, default=0,
                        help="seed of the measurement noise (default 0)")
    add_output_arguments(parser, "auv_control_compare")
    parser.set_defaults(func=run)
    return parser


def _controllers(text):
    names = [name.strip() for name in text.split(",") if name.strip()]
    unknown = [name for name in names if name not in CONTROLLER_NAMES]
    if unknown or not names or len(set(names)) != len(names):
        raise UsageError(
            f"--controllers must be a comma-separated list of distinct names from "
            f"{', '.join(CONTROLLER_NAMES)}; got {text!r}"
        )
    from ..studies.compare import compare_controllers

    tuned = compare_controllers()
    return {name: tuned[name] for name in names}


def _csv(result):
    from ..studies.compare import COMPARE_METRICS

    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(["controller", "scenario", "metric", "value", "unit"])
    for name, metrics in result.metrics.items():
        for j, scenario in enumerate(result.scenarios):
            for key, unit in COMPARE_METRICS.items():
                value = "diverged" if metrics["diverged"][j] else f"{metrics[key][j]:.12g}"
                writer.writerow([name, scenario, key, value, unit])
    return buffer.getvalue()


def run(args):
    """Run ``compare`` with parsed arguments; return the exit status."""
    import matplotlib.pyplot as plt

    from ..plotting.compare import plot_compare
    from ..studies.compare import DEFAULT_WINDOW, compare, compare_markdown
    from ..studies.output import OutputDir

    controllers = _controllers(args.controllers)
    if args.duration <= DEFAULT_WINDOW:
        raise UsageError(f"--duration must exceed the 4 pi s final window of the steady "
                         f"metrics, got {args.duration!r}")
    out = OutputDir(args.out, force=args.force, command="compare")
    names = ["compare.md", "metrics.csv"] + [f"{stem}.{args.format}" for stem in FIGURES]
    out.check(names)
    result = compare(controllers, T=args.duration, dt=args.dt, seed=args.seed,
                     progress=Progress("compare", "controllers"))
    out.write_text("compare.md", compare_markdown(result))
    out.write_text("metrics.csv", _csv(result))
    for stem, scenario in FIGURES.items():
        figure = plot_compare(result, scenario)
        out.save_figure(f"{stem}.{args.format}", figure, dpi=120)
        plt.close(figure)
    out.prune()
    print(f"wrote {', '.join(names)} to {out.path}")
    return 0
