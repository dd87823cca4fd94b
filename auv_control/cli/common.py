"""What the commands share: the parser class, the usage error and the output options.

The parsers import no study (see ``app.py``): the few values of the studies
that they show are copied here and in the command modules, each checked
against its source by ``tests/test_cli.py``.
"""

import argparse
import math
import os
import sys
import time

__all__: list[str] = []

#: Figure formats, ``studies.output.FORMATS``.
FORMATS = ("png", "pdf", "svg")

#: The sliding-mode controllers by name, the keys of ``controllers.sliding_mode.CONTROLLERS``.
SLIDING_MODE_CONTROLLERS = ("smc", "ismc")


class UsageError(Exception):
    """A mistake in the command line that argparse could not catch."""


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line, with a pointer to ``--help``."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def _number(kind, text):
    try:
        return kind(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"must be {'an int' if kind is int else 'a number'}, got {text!r}"
        ) from None


def count(text):
    """argparse type: an int >= 1 (so the error names the flag, not a parameter)."""
    value = _number(int, text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be an int >= 1, got {value}")
    return value


def seed(text):
    """argparse type: an int >= 0."""
    value = _number(int, text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be an int >= 0, got {value}")
    return value


def positive(text):
    """argparse type: a finite number > 0."""
    value = _number(float, text)
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"must be a number > 0, got {text}")
    return value


def fraction(text):
    """argparse type: a number strictly between 0 and 1."""
    value = _number(float, text)
    if not 0 < value < 1:
        raise argparse.ArgumentTypeError(f"must be a number with 0 < value < 1, got {text}")
    return value


def box_below(upper):
    """argparse type: a box's relative half-width, ``0 <= value < upper``."""

    def box(text):
        value = _number(float, text)
        if not 0 <= value < upper:
            raise argparse.ArgumentTypeError(
                f"must be a number with 0 <= value < {upper:g}, got {text}")
        return value

    return box


def add_workers_argument(parser, what):
    """Add ``--workers N`` (and ``--jobs``, a hidden alias kept for older scripts)."""
    parser.add_argument(
        "--workers", metavar="N", type=count, default=1,
        help=f"run {what} in N processes (default: 1, in this process; this machine has "
        f"{os.cpu_count()} CPUs)",
    )
    parser.add_argument("--jobs", dest="workers", type=count, help=argparse.SUPPRESS)


def add_output_arguments(parser, default_out, format_dest="format"):
    """Add the options every writing command shares: ``--out``, ``--format``, ``--force``."""
    parser.add_argument("--out", metavar="DIR", default=default_out,
                        help=f"output folder, created if missing (default: ./{default_out})")
    parser.add_argument("--format", dest=format_dest, choices=FORMATS, default="png",
                        help="figure format (default: png)")
    parser.add_argument("--force", action="store_true",
                        help="overwrite files in --out that auv-control did not write")


class Progress:
    """Progress of a study, ``progress(done, total)``, on standard error.

    On a terminal one line is rewritten in place (``\\r``) and ended when the
    work is done; elsewhere (a log file, a pipe) each report is a plain line.
    Each gives the count, the percentage, the rate and the time left,
    estimated from the rate so far.

    Parameters
    ----------
    label : str
        What is counted, e.g. ``'montecarlo'``.
    unit : str
        The unit of the count (``'runs'``).
    stream : file, optional
        Default ``sys.stderr``.
    clock : callable, optional
        Seconds, monotonic (default ``time.perf_counter``).
    """

    def __init__(self, label, unit, stream=None, clock=time.perf_counter):
        self.label, self.unit = label, unit
        self.stream = sys.stderr if stream is None else stream
        self.clock = clock
        self.start = clock()
        isatty = getattr(self.stream, "isatty", None)
        self.terminal = bool(isatty and isatty())

    def line(self, done, total):
        """The text of one report (without line end)."""
        elapsed = self.clock() - self.start
        text = f"{self.label}: {done}/{total} {self.unit} ({100 * done / total:.0f} %)"
        if done and elapsed > 0:
            rate = done / elapsed
            text += f", {rate:.3g} {self.unit}/s"
            if done < total:
                text += f", about {_duration((total - done) / rate)} left"
            else:
                text += f", done in {_duration(elapsed)}"
        return text

    def __call__(self, done, total):
        text = self.line(done, total)
        if self.terminal:
            end = "\n" if done >= total else ""
            self.stream.write(f"\r{text}\x1b[K{end}")  # \x1b[K: clear the rest of the line
        else:
            self.stream.write(text + "\n")
        self.stream.flush()


def _duration(seconds):
    """``'42 s'``, ``'3 min 5 s'`` or ``'1 h 02 min'``."""
    seconds = int(round(seconds))
    if seconds < 60:
        return f"{seconds} s"
    if seconds < 3600:
        return f"{seconds // 60} min {seconds % 60} s"
    return f"{seconds // 3600} h {seconds % 3600 // 60:02d} min"
