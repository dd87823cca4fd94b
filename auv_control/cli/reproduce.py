"""``auv-control reproduce``: the paper's simulation study, figures, metrics and report."""

import textwrap

from .common import add_output_arguments, add_workers_argument

__all__: list[str] = []

#: ``studies.reproduce.DEFAULT_OUT``, as the parser shows it (see ``common``).
DEFAULT_OUT = "auv_control_results"


def register(subparsers):
    """Add the ``reproduce`` command to the ``auv-control`` parser."""
    parser = subparsers.add_parser(
        "reproduce",
        help="run the paper's simulation study (Fig. 2-7): figures, metrics.csv, report.md",
        description="Run the scenarios of the paper's Sections IV-V (nominal, perturbed, "
        "constant and sinusoidal disturbance, SMC and ISMC, and the law as printed) and "
        "write one figure per paper figure, metrics.csv (one row per scenario) and "
        "report.md (each figure beside the paper's claim and the measured numbers). "
        "Prints the metrics as a table.",
    )
    add_output_arguments(parser, DEFAULT_OUT, format_dest="fmt")
    parser.add_argument(
        "--scenario", metavar="NAME", nargs="+", action="extend", dest="scenarios",
        help="run only these scenarios (see --list); default: all",
    )
    parser.add_argument(
        "--list", action="store_true", help="list the scenarios and exit without running",
    )
    add_workers_argument(parser, "the scenarios")
    parser.set_defaults(func=run)
    return parser


def _list():
    from ..studies.scenario import scenarios

    registry = scenarios()
    width = max(map(len, registry))
    print(f"{'scenario':<{width}}  controller  figure     description")
    for name, scenario in registry.items():
        print(
            f"{name:<{width}}  {scenario.controller:<10}  {scenario.paper_figure:<9}  "
            f"{scenario.description}"
        )
    return 0


def run(args):
    """Run ``reproduce`` with parsed arguments; return the exit status."""
    if args.list:
        return _list()
    from ..studies.reproduce import TABLE_WIDTH, reproduce

    result = reproduce(
        args.out, fmt=args.fmt, scenarios=args.scenarios, force=args.force, workers=args.workers
    )
    print(result.table())
    print(f"wrote {len(result.files)} files to {result.out} in {result.elapsed:.1f} s:")
    print(textwrap.fill(", ".join(p.name for p in result.files), width=TABLE_WIDTH,
                        initial_indent="  ", subsequent_indent="  ", break_on_hyphens=False))
    print(f"read {result.report}")
    return 0
