"""Run the ``auv-control`` command line: ``python -m auv_control``."""

from ._cli import run

run()
