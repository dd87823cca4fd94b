import importlib
import io
import subprocess
import sys

import pytest

from auv_control.cli.common import Progress, _duration
from auv_control.simulation.response import SimulationError
from auv_control.studies.output import OutputError

_cli = importlib.import_module("auv_control.cli.app")


def test_help_lists_commands(capsys):
    with pytest.raises(SystemExit) as info:
        _cli.main(["--help"])
    assert info.value.code == 0
    assert "reproduce" in capsys.readouterr().out


def test_version(capsys):
    import auv_control

    with pytest.raises(SystemExit) as info:
        _cli.main(["--version"])
    assert info.value.code == 0
    assert capsys.readouterr().out.strip() == f"auv-control {auv_control.__version__}"


def test_unknown_command_is_one_line_exit_2(capsys):
    with pytest.raises(SystemExit) as info:
        _cli.main(["fly"])
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "invalid choice: 'fly'" in err and "Traceback" not in err


class _Boom:
    """A stand-in command module whose command raises a given exception."""

    def __init__(self, exception):
        self.exception = exception

    def register(self, subparsers):
        parser = subparsers.add_parser("boom", help="raise")
        parser.set_defaults(func=self.run)

    def run(self, args):
        raise self.exception


@pytest.mark.parametrize(
    ("exception", "status", "text"),
    [
        (KeyboardInterrupt(), 130, "auv-control: interrupted"),
        (ValueError("eps must be > 0, got -1.0"), 2, "auv-control: error: eps must be > 0"),
        (TypeError("T must be a number"), 2, "auv-control: error: T must be"),
        (OutputError("x.csv was not written by auv-control"), 2, "x.csv was not"),
        (SimulationError("diverged", 1.0, {}), 1, "simulation failed: diverged at t = 1"),
    ],
)
def test_failures_become_exit_codes_and_one_line(monkeypatch, capsys, exception, status, text):
    monkeypatch.setattr(_cli, "_commands", lambda: (_Boom(exception),))
    assert _cli.main(["boom"]) == status
    err = capsys.readouterr().err
    assert text in err and err.count("\n") == 1 and "Traceback" not in err


@pytest.mark.parametrize(
    ("copy", "source"),
    [
        ("cli.common.FORMATS", "studies.output.FORMATS"),
        ("cli.common.SLIDING_MODE_CONTROLLERS", "controllers.sliding_mode.CONTROLLERS"),
        ("cli.montecarlo.SAMPLERS", "studies.montecarlo.SAMPLERS"),
        ("cli.montecarlo.TAIL", "studies.montecarlo.TAIL"),
        ("cli.montecarlo.CHUNK_SIZE", "studies.montecarlo.CHUNK_SIZE"),
        ("cli.montecarlo.ENGINES", "simulation.batch.ENGINES"),
        ("cli.remus.DEFAULT_OUT", "studies.remus.DEFAULT_OUT"),
        ("cli.reproduce.DEFAULT_OUT", "studies.reproduce.DEFAULT_OUT"),
        ("cli.remus6dof.BOX_GROUP_NAMES", "studies.remus6dof.BOX_GROUPS"),
        ("cli.mission.GUIDANCE", "studies.mission.GUIDANCE"),
        ("cli.mission.HEADING", "studies.mission.HEADING"),
        ("cli.mission.DEPTH", "studies.mission.DEPTH"),
        ("cli.mission.DESIGN_BOX", "studies.mission.DESIGN_BOX"),
    ],
)
def test_what_the_parsers_show_is_the_studies_own(copy, source):
    # The parsers import no study (tests/test_imports.py), so they hold copies.
    def value(path):
        module, name = path.rsplit(".", 1)
        value = getattr(importlib.import_module(f"auv_control.{module}"), name)
        return tuple(value) if isinstance(value, dict) else value

    assert value(copy) == value(source)


def test_python_dash_m_runs_the_command_line():
    done = subprocess.run([sys.executable, "-m", "auv_control", "--help"],
                          capture_output=True, text=True, check=False)
    assert done.returncode == 0 and "auv-control" in done.stdout


def test_bare_command_prints_the_help(capsys):
    assert _cli.main([]) == 0
    out = capsys.readouterr().out
    assert out.startswith("usage: auv-control") and all(
        name in out for name in ("reproduce", "montecarlo", "analyze"))


class _Clock:
    def __init__(self):
        self.now = 0.0

    def __call__(self):
        return self.now


class _Stream(io.StringIO):
    def __init__(self, terminal):
        super().__init__()
        self.terminal = terminal

    def isatty(self):
        return self.terminal


def _progress(terminal):
    clock, stream = _Clock(), _Stream(terminal)
    progress = Progress("montecarlo", "runs", stream=stream, clock=clock)
    for done in (500, 1000, 1500, 2000):
        clock.now += 2.0  # 500 runs every 2 s: 250 runs/s
        progress(done, 2000)
    return stream.getvalue()


def test_progress_on_a_terminal_is_one_updating_line_with_rate_and_time_left():
    text = _progress(terminal=True)
    assert text.count("\n") == 1 and text.endswith("\n") and text.count("\r") == 4
    first = text.split("\r")[1]
    # 500 of 2000 runs after 2 s: 250 runs/s, 1500 runs left: 6 s.
    assert first == "montecarlo: 500/2000 runs (25 %), 250 runs/s, about 6 s left\x1b[K"
    assert text.split("\r")[-1] == (
        "montecarlo: 2000/2000 runs (100 %), 250 runs/s, done in 8 s\x1b[K\n")


def test_progress_elsewhere_is_plain_lines():
    lines = _progress(terminal=False).splitlines()
    assert len(lines) == 4 and not any("\r" in x or "\x1b" in x for x in lines)
    assert lines[1] == "montecarlo: 1000/2000 runs (50 %), 250 runs/s, about 4 s left"


def test_durations_read_as_minutes_and_hours():
    assert [_duration(s) for s in (42.4, 185, 3725)] == ["42 s", "3 min 5 s", "1 h 02 min"]
