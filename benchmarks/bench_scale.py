"""Benchmark: parallel efficiency of monte_carlo on a process pool and on a dask cluster.

The same study (the paper's nominal case, SMC, plants uniform in the +-20 % box,
seed 0) is run three ways, in one run of this script:

(1) serially, in this process (``monte_carlo(n)``): T1;
(w) with ``workers=2`` (a process pool that the call starts and stops): Tw;
(k) on a dask ``LocalCluster`` of 2 worker processes, 1 thread each, started before
    the timing as an existing cluster would be (``executor=client.get_executor()``;
    its workers import the package at their first chunk, inside the timing): Tk;
(k2) the same call again on the same cluster, its workers warm.

Parallel efficiency is T1 / (2 T2), wall-clock, beside the goal (85 %). The
results are checked identical (every metric, bitwise): the chunks carry no random
state, so the executor cannot change a number. The CPU seconds of the calling
process and of the workers say what the parallel runs add to the serial work; the
machine's load average is printed before and after: on a shared machine the
others' work lowers the efficiency, so run it on a quiet one.

With ``--memory N`` it measures instead the peak resident memory (the kernel's
``ru_maxrss``) of two fresh processes: ``monte_carlo(N, workers=2)`` (the parent's
peak and the largest worker's) and ``simulate_batch`` of N runs over 20 s keeping only
the heading on 101 output times (``keep=("psi",)``), beside the goal (2 GB).

Run:  python benchmarks/bench_scale.py [-n 100000] [--out FILE]
      python benchmarks/bench_scale.py --memory 1000000 [--out FILE]
      python benchmarks/bench_scale.py --quick   (CI: a tiny study, agreement only)

With ``--out`` the same lines are also written to FILE; the docs include
``docs/_static/bench_scale.txt``, written that way, instead of typing numbers.
"""

import argparse
import builtins
import os
import platform
import resource
import subprocess
import sys
import time

import numpy as np
from _report import Report, cpu_model  # noqa: E402  (benchmarks/, the script's folder)

# The package is imported inside the functions, not here: dask's worker processes
# start by importing this script (multiprocessing's spawn), and an existing
# cluster's workers import the package only at their first chunk.
GOAL = 0.85
MEMORY_GOAL = 2 * 1024**3  # bytes
WORKERS = 2
SEED = 0


def same(a, b):
    """Whether two studies have bitwise the same per-run results."""
    from auv_control.studies.metrics import METRIC_KEYS

    return (np.array_equal(a.factors, b.factors)
            and np.array_equal(a.diverged, b.diverged)
            and np.array_equal(a.final_error, b.final_error, equal_nan=True)
            and all(np.array_equal(a.metrics[k], b.metrics[k], equal_nan=True)
                    for k in METRIC_KEYS))


def children():
    """CPU seconds of this process's reaped children (the pool's workers)."""
    t = os.times()
    return t.children_user + t.children_system


def measured(function, workers_cpu=None):
    """Wall seconds, CPU seconds of this process and of the workers, and the result."""
    cpu0, w0, start = time.process_time(), workers_cpu() if workers_cpu else 0.0, \
        time.perf_counter()
    result = function()
    wall = time.perf_counter() - start
    workers = workers_cpu() - w0 if workers_cpu else 0.0
    return wall, time.process_time() - cpu0, workers, result


def peak_bytes(who):
    """Peak resident memory [bytes] of this process or of its largest waited-for child."""
    return resource.getrusage(who).ru_maxrss * 1024  # Linux reports KiB


def child(kind, n):
    """In a fresh process: run one job of N runs, print its peaks and what it keeps."""
    from auv_control import SteeringParameters, monte_carlo, simulate_batch
    from auv_control.studies.worst_case import UNCERTAIN

    start = time.perf_counter()
    if kind == "study":
        mc = monte_carlo(n, seed=SEED, workers=2)
        per_run = (mc.factors.nbytes + mc.final_error.nbytes + mc.converged.nbytes
                   + mc.diverged.nbytes + sum(v.nbytes for v in mc.params.values())
                   + sum(v.nbytes for v in mc.metrics.values())) / n
        what = (f"monte_carlo({n}, workers=2), engine 'auto': result's per-run arrays "
                f"{per_run:.0f} bytes/run, headings kept: {mc.psi is not None}")
    else:
        rng = np.random.default_rng(SEED)
        p = SteeringParameters.paper()
        params = {f: getattr(p, f) * (1 + 0.2 * (2 * rng.random(n) - 1)) for f in UNCERTAIN}
        res = simulate_batch(np.linspace(0.0, 20.0, 101), params, x0=[0, 0, 1.0],
                             keep=("psi",))
        what = (f"simulate_batch({n} runs, 101 output times, keep=('psi',)), "
                f"{res.engine} engine: kept {res.psi.nbytes / 2**20:.0f} MiB")
    builtins.print(f"{what}|{time.perf_counter() - start:.1f}|"
                   f"{peak_bytes(resource.RUSAGE_SELF)}|{peak_bytes(resource.RUSAGE_CHILDREN)}")


def memory(n, print):  # noqa: A002 - the benchmark's own print
    header = f"{'process':<44} {'peak [MiB]':>11} {'goal [MiB]':>11}"
    for kind in ("study", "batch"):
        out = subprocess.run([sys.executable, __file__, "--child", kind, str(n)], check=True,
                             capture_output=True, text=True).stdout.strip().splitlines()[-1]
        what, wall, own, children = out.split("|")
        print(f"{what} ({float(wall):.0f} s)")
        if kind == "study":
            print(header)
            print("-" * len(header))
        rows = [("the calling process", int(own))]
        if kind == "study":
            rows.append(("the largest worker", int(children)))
        for label, peak in rows:
            print(f"  {label:<42} {peak / 2**20:11.0f} {MEMORY_GOAL / 2**20:11.0f}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-n", type=int, default=100_000, help="runs of the study")
    parser.add_argument("--quick", action="store_true",
                        help="a tiny study: check that the three agree, time nothing")
    parser.add_argument("--memory", type=int, default=None, metavar="N",
                        help="measure the peak memory of N runs instead")
    parser.add_argument("--child", nargs=2, default=None, help=argparse.SUPPRESS)
    parser.add_argument("--repeat", type=int, default=1,
                        help="interleaved repetitions; the fastest of each is reported")
    parser.add_argument("--out", default=None, help="also write the output to this file")
    args = parser.parse_args()
    if args.child:
        child(args.child[0], int(args.child[1]))
        return 0
    report = Report()
    print = report.print  # noqa: A001 - every line to stdout and to --out

    if args.memory:
        print(f"machine: {cpu_model()}, {os.cpu_count()} CPUs (nproc), "
              f"Python {platform.python_version()}, NumPy {np.__version__}")
        memory(args.memory, print)
        report.write(args.out)
        return 0
    import distributed  # the optional extra: pip install auv-control[distributed]

    from auv_control import monte_carlo

    n = 48 if args.quick else args.n
    study = {"seed": SEED, "duration": 10.0, "chunk_size": 8} if args.quick else {"seed": SEED}

    print(f"machine: {cpu_model()}, {os.cpu_count()} CPUs (nproc), "
          f"load average {os.getloadavg()[0]:.1f} before, Python {platform.python_version()}, "
          f"NumPy {np.__version__}, dask.distributed {distributed.__version__}")
    monte_carlo(8, seed=SEED, duration=10.0)  # warm this process up (first-call costs)
    runs = {"serial": [], "workers": [], "dask": [], "dask, again": []}
    with distributed.LocalCluster(n_workers=WORKERS, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        dask_cpu = lambda: sum(client.run(time.process_time).values())  # noqa: E731
        for _ in range(1 if args.quick else args.repeat):  # interleaved; the least disturbed
            runs["serial"].append(measured(lambda: monte_carlo(n, **study)))
            runs["workers"].append(measured(lambda: monte_carlo(n, workers=WORKERS, **study),
                                            children))
            for key in ("dask", "dask, again"):  # the workers' first call, then warm
                runs[key].append(measured(
                    lambda: monte_carlo(n, executor=client.get_executor(), **study), dask_cpu))
    best = {k: min(v, key=lambda m: m[0]) for k, v in runs.items()}
    t1, serial = best["serial"][0], best["serial"][-1]
    pooled, clustered = best["workers"][-1], best["dask"][-1]
    agree = same(serial, pooled) and same(serial, clustered)
    chunk = serial.settings["chunk_size"]
    worst = serial.summary["worst_settling_time"]
    from auv_control.simulation.kernel import compiled_available

    engine = "compiled" if compiled_available() else "numpy"
    print(f"study: {n} runs in chunks of at most {chunk}, seed {SEED}, {engine} engine: "
          f"{serial.summary['fraction_converged']:.1%} converged, worst settling time "
          f"{worst['value']:.3f} s (run {worst['run']}); serial, workers and dask results "
          f"identical: {'yes' if agree else 'NO'}")
    if not args.quick:
        print()
        print(f"best of {args.repeat} interleaved repetition(s); CPU: seconds used by the "
              "calling process (the dask scheduler's thread included) and by the workers; "
              "CPU/serial: the two over the serial run's CPU (the work the parallel run "
              "adds, whatever the machine's load)")
        header = (f"{'how':<28} {'wall [s]':>9} {'ms/run':>8} {'CPU calling':>12} "
                  f"{'CPU workers':>12} {'CPU/serial':>11} {'efficiency':>11} {'goal':>6}")
        print(header)
        print("-" * len(header))
        labels = ("(1) serial", f"(w) workers={WORKERS}", f"(k) dask, {WORKERS} workers",
                  "(k2) dask, the same again")
        cpu1 = best["serial"][1]
        for label, (wall, own, workers, _) in zip(labels, best.values(), strict=True):
            line = (f"{label:<28} {wall:9.2f} {1e3 * wall / n:8.3f} {own:12.2f} "
                    f"{workers:12.2f} {(own + workers) / cpu1:11.2f}")
            if workers:
                line += f" {t1 / (WORKERS * wall):10.1%} {GOAL:6.0%}"
            print(line)
        print(f"load average {os.getloadavg()[0]:.1f} after")
    report.write(args.out)
    return 0 if agree else 1


if __name__ == "__main__":
    sys.exit(main())
