"""The ``auv-control`` command line (also ``python -m auv_control``).

Each command lives in its own module with a ``register(subparsers)`` function
that adds its parser and sets ``func`` to a callable taking the parsed
arguments and returning an exit status. This module only dispatches and turns
failures into one-line messages:

- a user's mistake (bad argument, bad value, unusable output folder): exit 2;
- a failed simulation: exit 1;
- Ctrl-C: exit 130.

Building the parser imports no study (no python-control, scipy or matplotlib):
a command imports what it runs when it runs, so ``auv-control --help`` and
``auv-control <command> --help`` are quick.
"""

import sys

from .._version import __version__
from .common import UsageError, _Parser

__all__: list[str] = []


def _commands():
    from . import (
        analyze,
        compare,
        mission,
        montecarlo,
        remus,
        remus6dof,
        reproduce,
        sampled,
    )

    return (reproduce, montecarlo, analyze, remus, remus6dof, mission, compare, sampled)


def build_parser():
    """Return the argparse parser of ``auv-control`` with every command."""
    parser = _Parser(
        prog="auv-control",
        description="Sliding-mode heading control of an AUV (Mudassir & Memon 2020), "
        "reproduced and analysed with python-control.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    subparsers = parser.add_subparsers(
        title="commands", dest="command", required=True, parser_class=_Parser
    )
    for module in _commands():
        module.register(subparsers)
    return parser


def main(argv=None):
    """Run the command line; return the exit status."""
    try:
        parser = build_parser()
        argv = sys.argv[1:] if argv is None else list(argv)
        if not argv:  # a bare ``auv-control``: what it can do, not an error
            parser.print_help()
            return 0
        args = parser.parse_args(argv)
        return args.func(args)
    except KeyboardInterrupt:
        print("auv-control: interrupted", file=sys.stderr)
        return 130
    except (UsageError, ValueError, TypeError) as exc:
        print(f"auv-control: error: {exc}", file=sys.stderr)
        return 2
    except Exception as exc:
        # A study's own failures: imported here, not at the top, so that
        # building the parser imports no study (a command that raised them has).
        from ..simulation.response import SimulationError
        from ..studies.output import OutputError

        if isinstance(exc, OutputError):
            print(f"auv-control: error: {exc}", file=sys.stderr)
            return 2
        if isinstance(exc, SimulationError):
            print(f"auv-control: simulation failed: {exc}", file=sys.stderr)
            return 1
        raise


def run():
    """Entry point of the ``auv-control`` console script."""
    sys.exit(main())
