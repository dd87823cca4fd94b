"""Benchmark: a 600 s mission on the 6-DOF REMUS at 20 Hz, one run and a Monte Carlo of them.

One run prints every figure beside its goal and the reference it is a ratio
of, both measured in this run, so that the ratios hold on any machine.

The goals (issue 21): one 600 s mission with the autopilot at 20 Hz in under
10 s, and a 1,000-run Monte Carlo of it in the compiled engine, with its cost
per run beside the compiled limit of the same equations.

The mission: :func:`fly_mission` of the built-in survey in a 0.3 m/s current
across its legs (ILOS, reference model, finned ISMC, sliding-mode depth and
speed autopilots; the plant, the rudder, stern-plane and propeller actuators),
the autopilot sampled every 0.05 s, output every 0.5 s, 600 s: 12,000
samples, each an RK45 solve of the plant side over the sample interval.

- **one run, end to end**: ``fly_mission(..., T=600, engine=...)`` in this
  process, the compiled kernel already in the cache (its first compile is
  timed apart): building the parts, the trim start, the simulation and the
  signals; wall time, the minimum of the repeats;
- **the compiled limit**: the same loop's sampled kernel alone, per run: a
  batch of 100 runs of the nominal vehicle
  (``simulate_sampled_batch(..., engine='compiled')`` on the parts and start
  of the run above), CPU time over 100 (what the machine code costs a run,
  without the mission's set-up and metrics);
- **the Monte Carlo**: ``mission_monte_carlo(N, ...)`` over the ±20 % box of
  the hydrodynamic coefficients and currents of up to 0.3 m/s in any
  direction, in the compiled engine, batches of 100 runs; wall time per run,
  beside the limit.

Agreement (the exit status is 1 if a check fails): the compiled run equals
the numpy run to 1e-7 of each signal's largest magnitude (on 60 s with
``--quick``, 600 s otherwise).

Usage::

    python benchmarks/bench_mission.py [--quick] [--runs N] [--out FILE]

``--quick`` (for CI) runs the agreement check on 60 s and a Monte Carlo of 4
runs, and prints no speed figure. The docs include
``docs/_static/bench_mission.txt``, written with ``--out``.
"""

import argparse
import os
import platform
import sys
import time

import numpy as np

from auv_control import (
    fly_mission,
    mission_monte_carlo,
    ocean_current,
    simulate_sampled_batch,
)
from auv_control.studies.mission import _initial_state

CURRENT = ocean_current(0.3, np.pi / 2)
PERIOD = 0.05


def _wall(function, *args, **kwargs):
    start = time.perf_counter()
    value = function(*args, **kwargs)
    return time.perf_counter() - start, value


def _agree(a, b):
    worst = 0.0
    for key in a.signals:
        scale = max(np.max(np.abs(a.signals[key])), 1e-12)
        worst = max(worst, float(np.max(np.abs(a.signals[key] - b.signals[key]))) / scale)
    return worst


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true",
                        help="agreement only, on 60 s and 4 runs (no speed figures)")
    parser.add_argument("--runs", type=int, default=1000, help="Monte Carlo runs (default 1000)")
    parser.add_argument("--repeats", type=int, default=3, help="repeats of the single run")
    parser.add_argument("--out", help="also write the report to this file")
    args = parser.parse_args()
    lines = []

    def say(text=""):
        print(text, flush=True)
        lines.append(text)

    horizon = 60.0 if args.quick else 600.0
    say(f"bench_mission: the built-in survey, 0.3 m/s across, autopilot at {1 / PERIOD:g} Hz, "
        f"{horizon:g} s ({horizon / PERIOD:.0f} samples); python {platform.python_version()}, "
        f"{os.cpu_count()} CPUs" + ("; --quick: agreement only" if args.quick else ""))
    first, compiled = _wall(fly_mission, current=CURRENT, T=horizon, engine="compiled")
    numpy_time, numpy_run = _wall(fly_mission, current=CURRENT, T=horizon, engine="numpy")
    worst = _agree(compiled, numpy_run)
    ok = worst <= 1e-7
    say(f"agreement, compiled vs numpy: {worst:.2e} of each signal's largest magnitude "
        f"(bound 1e-7): {'ok' if ok else 'FAILED'}")
    runs = 4 if args.quick else args.runs
    if args.quick:
        batch = mission_monte_carlo(runs, current=CURRENT, T=horizon, engine="compiled")
        say(f"Monte Carlo of {runs} runs: {len(batch)} metric rows")
        return 0 if ok else 1

    say(f"first compiled run (compiles the loop or loads it from the cache): {first:.1f} s")
    single = min(_wall(fly_mission, current=CURRENT, T=horizon, engine="compiled")[0]
                 for _ in range(args.repeats))
    say(f"one run, end to end, compiled: {single:.2f} s wall (goal < 10 s: "
        f"{'met' if single < 10 else 'NOT met'}); numpy: {numpy_time:.1f} s "
        f"({numpy_time / single:.0f}x)")
    parts = compiled.parts
    start = _initial_state(parts)
    labels = parts.loop().state_labels
    x0 = [start.get(label, 0.0) for label in labels]
    n_limit = 100
    nominal = {"V_c": np.full(n_limit, CURRENT.speed),
               "beta_c": np.full(n_limit, CURRENT.direction)}
    cpu = []
    for _ in range(args.repeats):
        t0 = time.process_time()
        simulate_sampled_batch(parts.plant, list(parts.controllers), compiled.time,
                               period=PERIOD, actuator=list(parts.actuators), x0=x0,
                               inputs=parts.inputs, params=nominal, engine="compiled")
        cpu.append(time.process_time() - t0)
    limit = min(cpu) / n_limit
    say(f"the compiled limit (the sampled kernel alone, a batch of {n_limit}): {limit:.4f} s "
        "CPU per run")
    wall, batch = _wall(mission_monte_carlo, runs, current=CURRENT, T=horizon,
                        engine="compiled")
    per_run = wall / runs
    rms = np.array([m["cross_track_rms"] for m in batch])
    say(f"Monte Carlo, {runs} runs (±20 % box, currents to 0.3 m/s in any direction), "
        f"compiled: {wall:.0f} s wall, {per_run:.4f} s per run = {per_run / limit:.2f}x the "
        f"limit (the rest: the draws, the batches' set-up, the metrics of each run)")
    say(f"  cross-track RMS after acquisition over the runs: median {np.median(rms):.2f} m, "
        f"95th percentile {np.percentile(rms, 95):.2f} m, largest {np.max(rms):.2f} m")
    if args.out:
        with open(args.out, "w", encoding="utf-8") as file:
            file.write("\n".join(lines) + "\n")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
