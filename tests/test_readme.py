"""The README's example runs as written, and CI runs the README's test command."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def _blocks(language):
    return re.findall(rf"```{language}\n(.*?)```", README, flags=re.S)


def test_readme_example_runs(monkeypatch, capsys):
    import matplotlib.pyplot as plt

    monkeypatch.setattr(plt, "show", lambda: None)
    example, analysis, sampled = _blocks("python")
    exec(compile(example, "README.md", "exec"), {})
    printed = capsys.readouterr().out
    assert "heading after 20 s" in printed
    assert "-40." in printed and "-1.724" in printed
    exec(compile(analysis, "README.md", "exec"), {})
    printed = capsys.readouterr().out
    assert "phase margin  103.7 deg at 30.7" in printed and "peak |T|" in printed
    exec(compile(sampled, "README.md", "exec"), {})
    swings = dict(re.findall(r"(\w+): moment swing over the last 5 s (\S+) N·m",
                             capsys.readouterr().out))
    assert float(swings["explicit"]) > 100.0 > 1.0 > float(swings["implicit"])


def test_ci_runs_the_readme_test_command_verbatim():
    install_and_run, test_command = (block.strip() for block in _blocks("bash")[:2])
    assert "auv-control reproduce" in install_and_run
    assert "pytest" in test_command
    ci = (ROOT / ".ci" / "run").read_text().splitlines()
    assert test_command in ci
