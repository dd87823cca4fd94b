"""``auv-control sampled``: files written, numbers printed, flags checked."""

import csv
import re

import pytest

from auv_control.cli.app import main


def test_sampled_command_writes_the_response_and_the_samples(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["sampled", "--period", "0.08", "--duration", "4", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "(chatters)" in text and "(unstable)" in text  # 80 ms: |z| = 1.37 > 1
    assert (out / "response.png").stat().st_size > 0
    with open(out / "samples.csv", newline="") as f:
        rows = list(csv.reader(f))
    assert rows[0] == ["t [s]", "tau [N·m]", "s [rad/s]", "e1 [rad]"]
    assert len(rows) == 1 + 51  # samples at 0, 0.08, ..., 4.0 s
    assert float(rows[1][1]) == pytest.approx(-167.0)  # t = 0: -beta (I_z - N_rdot), saturated


@pytest.mark.parametrize(("flag", "value"), [("--period", "0"), ("--delay", "-1"),
                                             ("--delay", "0.5")])
def test_sampled_command_rejects_bad_flags(flag, value, capsys):
    with pytest.raises(SystemExit) as info:
        main(["sampled", flag, value])
    assert info.value.code == 2
    assert flag in capsys.readouterr().err


def test_sampled_command_runs_the_implicit_law(tmp_path, capsys):
    # 200 ms, four times the explicit bound: the implicit law settles, its linear loop
    # is stable, and its bound (beta T / (eps + T beta) < 1) is no limit.
    out = tmp_path / "run"
    assert main(["sampled", "--period", "0.2", "--discretization", "implicit",
                 "--duration", "6", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "delay 0, implicit" in text
    assert "(chatter-free)" in text and "(stable)" in text
    assert re.search(r"bound on beta T / \(eps \+ T beta\)\)\s+inf\s+s\n", text)


def test_the_commands_discretizations_are_the_libraries():
    from auv_control.cli.sampled import DISCRETIZATIONS
    from auv_control.simulation.sampled import DISCRETIZATIONS as LIBRARY

    assert DISCRETIZATIONS == LIBRARY


def test_sampled_command_rejects_an_unknown_discretization(capsys):
    with pytest.raises(SystemExit) as info:
        main(["sampled", "--discretization", "backward"])
    assert info.value.code == 2
    assert "--discretization" in capsys.readouterr().err
