"""Benchmark: how long ``import auv_control`` and ``auv-control --help`` take, beside the goal.

Each figure is a whole fresh interpreter (``python -c ...``), started by this
script and measured from outside, ``--repeat`` runs after one warm-up run: the
minimum and the median of its wall time (what a user waits, the goal's
measure) and the median of its CPU time (user + system, which depends less on
what else the machine runs). Measured in the same run:

- the interpreter alone (``python -c pass``), the floor under every figure;
- ``import auv_control`` and ``auv-control --help`` (``python -m auv_control
  --help``), each against the goal of 0.5 s;
- ``import control`` (python-control with scipy and matplotlib), the reference:
  what ``import auv_control`` cost before its top level became lazy;
- the first use of a name (``auv_control.simulate``) and of every public name
  (the subpackages all imported, as ``import auv_control`` did before).

It also checks (and exits with status 1 if not) that neither ``import
auv_control`` nor ``auv-control --help`` loads python-control, scipy,
matplotlib or numba; ``--quick`` (two runs each) is that check with rough
figures, for CI.

Run (Linux or macOS: the CPU times come from ``resource``):

    python benchmarks/bench_import.py [--repeat 9] [--quick] [--out FILE]

The package imported is this checkout's (its folder goes first on the
subprocesses' ``PYTHONPATH``). With ``--out`` the same lines are also written
to FILE; the docs include ``docs/_static/bench_import.txt``, written that way.
"""

import argparse
import importlib.metadata
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

from _report import Report, cpu_model  # noqa: E402  (benchmarks/, the script's folder)

ROOT = Path(__file__).resolve().parent.parent
GOAL = 0.5  # [s], issue 16, goal 5
HEAVY = ("control", "scipy", "matplotlib", "numba")

#: label, the interpreter's arguments, the goal (None: a reference, not a goal).
CASES = (
    ("python -c pass (the interpreter alone)", ["-c", "pass"], None),
    ("import auv_control", ["-c", "import auv_control"], GOAL),
    ("auv-control --help", ["-m", "auv_control", "--help"], GOAL),
    ("import control (the reference)", ["-c", "import control"], None),
    ("import auv_control; auv_control.simulate",
     ["-c", "import auv_control; auv_control.simulate"], None),
    ("every public name (all subpackages)",
     ["-c", "import auv_control; [getattr(auv_control, n) for n in auv_control.__all__]"],
     None),
)

#: What each checked step leaves in sys.modules (printed by the subprocess as JSON).
CHECKS = {
    "import auv_control": "import auv_control",
    "auv-control --help": (
        "import contextlib, io\nfrom auv_control.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    try:\n        main(['--help'])\n    except SystemExit:\n        pass"
    ),
}


def environment():
    """The subprocesses' environment: this checkout first on the path."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), env.get("PYTHONPATH")]))
    return env


def run_times(arguments, repeat, env):
    """Wall and CPU seconds of `repeat` fresh interpreters running `arguments`, after a warm-up.

    The CPU time (user + system, from the operating system's account of the
    finished child) hardly depends on what else the machine runs; the wall
    time is what a user waits.
    """
    wall, cpu = [], []
    for k in range(repeat + 1):
        used = resource.getrusage(resource.RUSAGE_CHILDREN)
        start = time.perf_counter()
        subprocess.run([sys.executable, *arguments], env=env, check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        if k:
            wall.append(time.perf_counter() - start)
            now = resource.getrusage(resource.RUSAGE_CHILDREN)
            cpu.append(now.ru_utime - used.ru_utime + now.ru_stime - used.ru_stime)
    return wall, cpu


def heavy_modules(code, env):
    """The heavy modules in ``sys.modules`` after `code` ran in a fresh interpreter."""
    report = f"\nimport json, sys\nprint(json.dumps([m for m in {HEAVY!r} if m in sys.modules]))"
    done = subprocess.run([sys.executable, "-c", code + report], env=env, check=True,
                          capture_output=True, text=True)
    return json.loads(done.stdout.splitlines()[-1])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=9, help="runs of each (default 9)")
    parser.add_argument("--quick", action="store_true",
                        help="two runs of each: the module check, rough figures (for CI)")
    parser.add_argument("--out", default=None, help="also write the output to this file")
    args = parser.parse_args()
    repeat = 2 if args.quick else args.repeat
    report = Report()
    print = report.print  # noqa: A001 - every line to stdout and to --out

    env = environment()
    version = importlib.metadata.version
    print(f"machine: {cpu_model()}, {os.cpu_count()} CPUs (nproc), "
          f"load average {os.getloadavg()[0]:.1f}, Python {platform.python_version()}, "
          f"python-control {version('control')}, NumPy {version('numpy')}, "
          f"SciPy {version('scipy')}, Matplotlib {version('matplotlib')}")
    print(f"each figure: a fresh interpreter, {repeat} runs after a warm-up; wall time min "
          "and median, CPU time (user + system) median; the ratio: of the wall medians")
    print()
    width = max(len(label) for label, _, _ in CASES)
    rows = [f"{'':<{width}}  {'wall [s]: min':>13}  {'median':>6}  {'cpu [s]':>7}  "
            f"{'/ import control':>16}  goal (wall median)"]
    figures = {}
    for label, arguments, _ in CASES:
        wall, cpu = run_times(arguments, repeat, env)
        figures[label] = (min(wall), statistics.median(wall), statistics.median(cpu))
    reference = figures["import control (the reference)"][1]
    for label, _, goal in CASES:
        best, median, cpu = figures[label]
        verdict = ""
        if goal is not None:
            verdict = (f"< {goal:g} s, {'met' if median < goal else 'NOT met'}: "
                       f"{median / goal:.2f} of it")
        rows.append(f"{label:<{width}}  {best:13.3f}  {median:6.3f}  {cpu:7.3f}  "
                    f"{median / reference:16.2f}  {verdict}".rstrip())
    print(rows[0])
    print("-" * max(map(len, rows)))
    for row in rows[1:]:
        print(row)
    print()
    failed = False
    for label, code in CHECKS.items():
        loaded = heavy_modules(code, env)
        failed |= bool(loaded)
        print(f"after {label}: {', '.join(loaded) or 'none'} of {', '.join(HEAVY)} imported")
    report.write(args.out)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
