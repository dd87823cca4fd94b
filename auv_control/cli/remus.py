"""``auv-control remus``: REMUS 100 heading steps through the rudder: figures, metrics, report."""

from .common import add_output_arguments

__all__: list[str] = []

#: ``studies.remus.DEFAULT_OUT``, as the parser shows it (see ``common``).
DEFAULT_OUT = "auv_control_remus"


def register(subparsers):
    """Add the ``remus`` command to the ``auv-control`` parser."""
    parser = subparsers.add_parser(
        "remus",
        help="REMUS 100 heading steps through the rudder: figures, metrics.csv, report.md",
        description="Run heading steps of 30, 90 and 170 degrees at 1.5 and 2.5 m/s on "
        "Prestero's REMUS 100 steering plane with a +-15 degree rudder (0.1 s lag), the "
        "finned SMC and ISMC with gains from design_sliding_gains, nominal and four +-20 %% "
        "box corners, with a rate-limited reference and with the bare step; write one "
        "figure per speed and reference, metrics.csv (fin angle, fin rate, time at the "
        "limit) and report.md.",
    )
    add_output_arguments(parser, DEFAULT_OUT, format_dest="fmt")
    parser.set_defaults(func=run)
    return parser


def run(args):
    """Run ``remus`` with parsed arguments; return the exit status."""
    from ..studies.remus import remus_study

    result = remus_study(args.out, fmt=args.fmt, force=args.force)
    print(f"wrote {len(result['files'])} files to {args.out}:")
    for path in result["files"]:
        print(f"  {path.name}")
    return 0
