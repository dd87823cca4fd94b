"""The ``auv-control`` command line (also ``python -m auv_control``).

Each command lives in its own module with a ``register(subparsers)`` function
that adds its parser and sets ``func`` to a callable taking the parsed
arguments and returning an exit status. This module only dispatches and turns
failures into one-line messages:

- a user's mistake (bad argument, bad value, unusable output folder): exit 2;
- a failed simulation: exit 1;
- Ctrl-C: exit 130.
"""

import argparse
import sys

from . import __version__
from ._output import FORMATS, OutputError
from ._simulation import SimulationError

__all__: list[str] = []


class UsageError(Exception):
    """A mistake in the command line that argparse could not catch."""


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line, with a pointer to ``--help``."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def add_output_arguments(parser, default_out, format_dest="format"):
    """Add the options every writing command shares: ``--out``, ``--format``, ``--force``."""
    parser.add_argument("--out", metavar="DIR", default=default_out,
                        help=f"output folder, created if missing (default: ./{default_out})")
    parser.add_argument("--format", dest=format_dest, choices=FORMATS, default="png",
                        help="figure format (default: png)")
    parser.add_argument("--force", action="store_true",
                        help="overwrite files in --out that auv-control did not write")


def _commands():
    # Imported here so that ``auv-control --help`` stays quick.
    from . import _cmd_analyze, _cmd_montecarlo, _cmd_reproduce

    return (_cmd_reproduce, _cmd_montecarlo, _cmd_analyze)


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
        args = parser.parse_args(argv)
        return args.func(args)
    except KeyboardInterrupt:
        print("auv-control: interrupted", file=sys.stderr)
        return 130
    except (UsageError, OutputError, ValueError, TypeError) as exc:
        print(f"auv-control: error: {exc}", file=sys.stderr)
        return 2
    except SimulationError as exc:
        print(f"auv-control: simulation failed: {exc}", file=sys.stderr)
        return 1


def run():
    """Entry point of the ``auv-control`` console script."""
    sys.exit(main())
