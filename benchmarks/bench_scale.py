"""Benchmark: parallel efficiency of monte_carlo on a process pool and on a dask cluster.

The same study (the paper's nominal case, SMC, plants uniform in the +-20 % box,
seed 0) is run three ways, in one run of this script:

(1) serially, in this process (``monte_carlo(n)``): T1;
(w) with ``workers=2`` (a process pool that the call starts and stops): Tw;
(k) on a dask ``LocalCluster`` of 2 worker processes, 1 thread each, started before
    the timing as an existing cluster would be (``executor=client.get_executor()``;
    its workers import the package at their first chunk, inside the timing): Tk.

Parallel efficiency is T1 / (2 T2), wall-clock, beside the goal (85 %). The three
results are checked identical (every metric, bitwise): the chunks carry no random
state, so the executor cannot change a number. The machine's load average is
printed before and after: on a shared machine the others' work lowers the
efficiency, so run it on a quiet one.

Run:  python benchmarks/bench_scale.py [-n 100000] [--out FILE]
      python benchmarks/bench_scale.py --quick   (CI: a tiny study, agreement only)

With ``--out`` the same lines are also written to FILE; the docs include
``docs/_static/bench_scale.txt``, written that way, instead of typing numbers.
"""

import argparse
import builtins
import os
import platform
import sys
import time

import numpy as np

from auv_control import monte_carlo
from auv_control.studies.metrics import METRIC_KEYS

GOAL = 0.85
WORKERS = 2
SEED = 0


def same(a, b):
    """Whether two studies have bitwise the same per-run results."""
    return (np.array_equal(a.factors, b.factors)
            and np.array_equal(a.diverged, b.diverged)
            and np.array_equal(a.final_error, b.final_error, equal_nan=True)
            and all(np.array_equal(a.metrics[k], b.metrics[k], equal_nan=True)
                    for k in METRIC_KEYS))


def timed(function, *args, **kwargs):
    start = time.perf_counter()
    result = function(*args, **kwargs)
    return time.perf_counter() - start, result


def cpu_model():
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as stream:
            for line in stream:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-n", type=int, default=100_000, help="runs of the study")
    parser.add_argument("--quick", action="store_true",
                        help="a tiny study: check that the three agree, time nothing")
    parser.add_argument("--out", default=None, help="also write the output to this file")
    args = parser.parse_args()
    import distributed  # the optional extra: pip install auv-control[distributed]

    n = 48 if args.quick else args.n
    study = {"seed": SEED, "duration": 10.0, "chunk_size": 8} if args.quick else {"seed": SEED}
    lines = []

    def print(text=""):  # noqa: A001 - every line to stdout and to --out
        lines.append(text)
        builtins.print(text, flush=True)

    print(f"machine: {cpu_model()}, {os.cpu_count()} CPUs (nproc), "
          f"load average {os.getloadavg()[0]:.1f} before, Python {platform.python_version()}, "
          f"NumPy {np.__version__}, dask.distributed {distributed.__version__}")
    monte_carlo(8, seed=SEED, duration=10.0)  # warm this process up (first-call costs)
    t1, serial = timed(monte_carlo, n, **study)
    tw, pooled = timed(monte_carlo, n, workers=WORKERS, **study)
    with distributed.LocalCluster(n_workers=WORKERS, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        tk, clustered = timed(monte_carlo, n, executor=client.get_executor(), **study)
    agree = same(serial, pooled) and same(serial, clustered)
    chunk = serial.settings["chunk_size"]
    print(f"study: {n} runs in {-(-n // chunk)} chunks of {chunk}, seed {SEED}; "
          f"serial, workers and dask results identical: {'yes' if agree else 'NO'}")
    if not args.quick:
        print()
        header = (f"{'how':<28} {'wall [s]':>9} {'ms/run':>8} {'efficiency':>11} "
                  f"{'goal':>6}")
        print(header)
        print("-" * len(header))
        print(f"{'(1) serial':<28} {t1:9.2f} {1e3 * t1 / n:8.3f}")
        for label, t in ((f"(w) workers={WORKERS}", tw),
                         (f"(k) dask LocalCluster, {WORKERS}", tk)):
            print(f"{label:<28} {t:9.2f} {1e3 * t / n:8.3f} {t1 / (WORKERS * t):10.1%} "
                  f"{GOAL:6.0%}")
        print(f"load average {os.getloadavg()[0]:.1f} after")
    if args.out:
        with open(args.out, "w", encoding="utf-8") as stream:
            stream.write("\n".join(lines) + "\n")
    return 0 if agree else 1


if __name__ == "__main__":
    sys.exit(main())
