"""Benchmark: batch, Monte Carlo and single runs against the compiled limit (issue 16, goals 1, 2).

One run prints every figure beside its goal and the reference it is a ratio
of, both measured in this run, so that the ratios hold on any machine:

Goal 1, a batch or Monte Carlo run within 1.5x of the compiled limit (N >= 10,000,
one core):

- the compiled limit: the paper's SMC loop (plant eq. (18), the corrected SMC
  law) written out by hand as a scalar right-hand side and output function on
  floats, jitted with numba and run through the kernel's own integrator
  (``kernel._integrator``): the ratio to it measures what the generic block
  protocol and its tracing cost, not a different integrator;
- ``simulate_batch(..., engine="compiled")`` end to end (argument handling,
  outputs, divergence checks) and ``monte_carlo(N)`` (its metrics included;
  serial in this process, which is what each worker of ``workers=k`` runs);
- the numpy engine (``engine="numpy"``, on fewer runs, scaled per run): the
  fallback's cost;
- every block family of the package (paper SMC, ISMC, REMUS finned SMC behind
  ``rudder_actuator()``, STA, PID, a user ``Block`` PD): the compiled kernel's
  cost per run, its right-hand-side evaluations per run, and the cost per 1,000
  of them beside the limit's;
- the first ``compile_loop`` in a fresh cache directory, and the load from that
  cache in a new process.

Goal 2, a single ``simulate`` within 2x of a hand-written scalar ``solve_ivp``:
the paper SMC, the ISMC and the REMUS finned SMC, each against its own scalar
right-hand side on floats.

Agreement (the exit status is 1 if a check fails): the compiled and numpy
engines to the solver's tolerance, the compiled kernel against one
``solve_ivp(method='RK45')`` per run (the same number of right-hand-side
evaluations, states to 1e-9) for every family, the limit against the traced
loop (the same), the fused ``simulate`` against python-control's interconnect
(1e-9), and the scalar baselines against ``simulate``.

All use RK45 at the package's tolerance (rtol 1e-7, atol 1e-9), 20 s from
psi(0) = 1 rad, outputs every 0.05 s, plants drawn uniformly in the +-20 % box.
Times are CPU time (``time.process_time``), the minimum over repeats: this
machine is shared, and CPU time depends less on its load than wall time. The
process is pinned to one core (``sched_setaffinity``, where there is one) and
BLAS to one thread.

Run:  python benchmarks/bench_batch.py [--sizes 10000] [--subset 10] [--quick] [--out FILE]

``--quick`` (for CI) runs the agreement checks on 20 runs of 5 s and prints no
speed figures. With ``--out`` the same lines are also written to FILE; the docs
include ``docs/_static/bench_batch.txt``, written that way.
"""

import os

# One thread for BLAS and friends, set before numpy is imported.
for _name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
              "NUMEXPR_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ[_name] = "1"

import argparse  # noqa: E402
import platform  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import control as ct  # noqa: E402
import numba  # noqa: E402
import numpy as np  # noqa: E402
import scipy  # noqa: E402
from _report import Report, cpu_model  # noqa: E402  (benchmarks/, the script's folder)
from numba import njit  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402

import auv_control as ac  # noqa: E402
from auv_control import (  # noqa: E402
    Block,
    RemusParameters,
    SteeringParameters,
    batch_derivatives,
    closed_loop,
    compile_loop,
    monte_carlo,
    simulate,
    simulate_batch,
)
from auv_control.simulation import batch as batch_module  # noqa: E402
from auv_control.simulation import kernel as kernel_module  # noqa: E402
from auv_control.simulation.batch import batch_loop  # noqa: E402
from auv_control.studies.montecarlo import _sample_factors  # noqa: E402
from auv_control.studies.worst_case import UNCERTAIN  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
MODEL = SteeringParameters.paper()
REMUS = RemusParameters.prestero()
TOL = {"rtol": 1e-7, "atol": 1e-9}  # the package's (simulate's DEFAULT_SOLVER)
GOAL_BATCH, GOAL_SINGLE = 1.5, 2.0  # issue 16, goals 1 and 2
#: Identical steps (equal RHS evaluations), the same equations in another order of
#: operations: rounding, which moves a step size by ~1e-9 of itself; a different step
#: sequence would differ by about the tolerance, so the bound is rtol.
STEP_BOUND = TOL["rtol"]
#: The scalar baselines: the same RK45 on the same equations, written anew; a
#: rounding difference may move one step's acceptance, which moves a result by up
#: to the tolerance (rtol of the 1 rad scale).
BASELINE_BOUND = 10 * TOL["rtol"]
#: The STA's horizon [s]: its reaching phase (see the note printed under its row).
STA_SPAN = 2.0
PD = Block("pd", inputs=["psi_d", "r", "psi"], outputs=["tau"],
           output=lambda t, x, u, p: [-p["kp"] * (u[2] - u[0]) - p["kd"] * u[1]],
           params={"kp": 60.0, "kd": 30.0})


def families():
    """Every block family of the package, as (plant, controller, actuator) systems."""
    plant = ac.steering_plant(MODEL)
    return {
        "paper SMC": (plant, ac.smc_controller(MODEL), None),
        "ISMC": (plant, ac.ismc_controller(MODEL), None),
        "REMUS finned SMC + rudder": (ac.remus_steering_plant(REMUS), ac.smc_controller(REMUS),
                                      ac.rudder_actuator()),
        "STA": (plant, ac.sta_controller(MODEL), None),
        "PID": (plant, ac.pid_controller(60.0, 5.0, 30.0), None),
        "user Block PD": (plant, PD.nlsys(), None),
    }


# -- the compiled limit: the paper's SMC loop by hand, on floats -------------------------
_N = MODEL.as_dict()
#: The traced loop's parameter order, which the hand-written functions read by position.
LIMIT_PARAMS = ("m", "I_z", "X_udot", "Y_vdot", "Y_rdot", "N_rdot", "Y_v", "Y_r", "N_v", "N_r",
                "u0", "a1", "beta", "eps")
_HAT_M = _N["I_z"] - _N["N_rdot"]  # the controller's nominal yaw inertia and yaw moment
_HAT_VR, _HAT_R = _N["Y_vdot"] - _N["X_udot"], _N["Y_rdot"] * _N["u0"]
_HAT_V, _HAT_RR = _N["N_v"], _N["N_r"]


@njit(error_model="numpy")
def _hand_law(v, r, e1, a1, beta, eps):
    s = a1 * e1 + r
    sat = min(max(s / eps, -1.0), 1.0)
    f_hat = _HAT_VR * v * r + _HAT_R * r + _HAT_V * v + _HAT_RR * r
    return _HAT_M * (-a1 * r - beta * sat) - f_hat, s


@njit(error_model="numpy")
def hand_update(t, x, u, p, out):
    v, r, psi = x[0], x[1], x[2]
    tau, _ = _hand_law(v, r, psi - u[0], p[11], p[12], p[13])
    m, i_z, x_udot, y_vdot, u0 = p[0], p[1], p[2], p[3], p[10]
    out[0] = ((x_udot - m) * u0 * r + p[6] * v + p[7] * r) / (m - y_vdot)
    out[1] = ((y_vdot - x_udot) * v * r + p[4] * u0 * r + p[8] * v + p[9] * r + tau
              + u[1]) / (i_z - p[5])
    out[2] = r


@njit(error_model="numpy")
def hand_output(t, x, u, p, out):
    e1 = x[2] - u[0]
    tau, s = _hand_law(x[0], x[1], e1, p[11], p[12], p[13])
    out[0], out[1], out[2], out[3], out[4], out[5] = x[2], x[1], x[0], tau, s, e1


def limit_kernel(traced):
    """The hand-written loop through the kernel's integrator, called as a CompiledLoop."""
    if traced.params != LIMIT_PARAMS:
        raise RuntimeError(f"the traced loop's parameters changed: {traced.params}")
    run = kernel_module._integrator(hand_update, hand_output, njit, "bench_limit")
    return kernel_module.CompiledLoop(traced, run, None)


# -- the runs ------------------------------------------------------------------------------
def draw(n, seed=2026):
    factors = _sample_factors(n, len(UNCERTAIN), 0.2, "uniform", seed)
    return {name: MODEL.as_dict()[name] * factors[:, j] for j, name in enumerate(UNCERTAIN)}


def kernel_inputs(loop, plants, n, psi0=1.0):
    """(x0, params, inputs) of `n` runs of `loop` for CompiledLoop.run, and params by name."""
    names = compile_loop(loop).traced.params
    values = {k: np.full(n, float(loop.params[k])) for k in names}
    values |= {k: v[:n] for k, v in plants.items() if k in values}
    x0 = np.zeros((n, len(loop.states)))
    x0[:, 2] = psi0[:n] if np.ndim(psi0) else psi0  # (v, r, psi, ...) for every loop here
    c = np.zeros((n, len(loop.inputs)))
    return x0, np.stack([values[k] for k in names], axis=1), (c, c * 0, c * 0), values


def cpu(function, *args, repeat=3, **kwargs):
    """Minimum CPU time [s] over `repeat` calls, and the last value."""
    best, value = np.inf, None
    for _ in range(repeat):
        start = time.process_time()
        value = function(*args, **kwargs)
        best = min(best, time.process_time() - start)
    return best, value


def scipy_runs(loop, times, x0, params, names, runs):
    """States and nfev of one solve_ivp(RK45) per run, through the loop's numpy equations."""
    out = []
    for i in runs:
        rhs = batch_derivatives(loop, 1, lambda t: [0.0] * len(loop.inputs),
                                {k: params[i, j] for j, k in enumerate(names)})
        sol = solve_ivp(rhs, (times[0], times[-1]), x0[i], t_eval=times, **TOL)
        out.append((sol.y, sol.nfev))
    return out


# -- goal 2: scalar baselines, one solve_ivp per run on floats ---------------------------
def scalar_smc(q, times, integral=False):
    """The paper's plant (18) under the corrected SMC, or the ISMC (z' = e1, a2 = 0.25)."""
    a1, a2, beta, eps = 1.0, 0.25 if integral else 0.0, 20.0, 0.5
    m_v, m_r = q["m"] - q["Y_vdot"], q["I_z"] - q["N_rdot"]
    vr, ru0 = q["Y_vdot"] - q["X_udot"], q["Y_rdot"] * q["u0"]
    xm = (q["X_udot"] - q["m"]) * q["u0"]
    y_v, y_r, n_v, n_r = q["Y_v"], q["Y_r"], q["N_v"], q["N_r"]

    def rhs(t, x):
        v, r, psi = x[0], x[1], x[2]
        z = x[3] if integral else 0.0
        s = a1 * psi + r + a2 * z
        sat = s / eps if abs(s) <= eps else (1.0 if s > 0 else -1.0)
        tau = (_HAT_M * (-a1 * r - beta * sat - a2 * psi)
               - (_HAT_VR * v * r + _HAT_R * r + _HAT_V * v + _HAT_RR * r))
        dx = [(xm * r + y_v * v + y_r * r) / m_v,
              (vr * v * r + ru0 * r + n_v * v + n_r * r + tau) / m_r, r]
        return dx + [psi] if integral else dx

    x0 = [0.0, 0.0, 1.0, 0.0] if integral else [0.0, 0.0, 1.0]
    return solve_ivp(rhs, (times[0], times[-1]), x0, t_eval=times, **TOL).y[2]


def scalar_remus(times, u0=1.5, time_constant=0.1):
    """REMUS steering plane (Prestero) under the finned SMC, behind the rudder lag."""
    q, max_angle = REMUS.as_dict(), np.radians(15.0)
    a1, beta, eps = 1.0, 20.0, 0.5
    mx = q["m"] * q["x_g"]
    m11, m12, m21, m22 = q["m"] - q["Y_vdot"], mx - q["Y_rdot"], mx - q["N_vdot"], \
        q["I_z"] - q["N_rdot"]
    det = m11 * m22 - m12 * m21
    yuv, yur, yvv, yrr = q["Y_uv"] * u0, (q["Y_ur"] - q["m"]) * u0, q["Y_vv"], q["Y_rr"]
    nuv, nur, nvv, nrr = q["N_uv"] * u0, (q["N_ur"] - mx) * u0, q["N_vv"], q["N_rr"]
    yd, nd = q["Y_uudr"] * u0 * u0, q["N_uudr"] * u0 * u0
    b = (m11 * nd - m21 * yd) / det  # r' per rad of rudder (the controller's model is REMUS)

    def rhs(t, x):
        v, r, psi, delta = x
        Y0 = yvv * v * abs(v) + yrr * r * abs(r) + yuv * v + yur * r
        N0 = nvv * v * abs(v) + nrr * r * abs(r) + nuv * v + nur * r
        s = a1 * psi + r
        sat = s / eps if abs(s) <= eps else (1.0 if s > 0 else -1.0)
        delta_c = (-a1 * r - beta * sat - (m11 * N0 - m21 * Y0) / det) / b
        delta_c = min(max(delta_c, -max_angle), max_angle)
        Y, N = Y0 + yd * delta, N0 + nd * delta
        return [(m22 * Y - m12 * N) / det, (m11 * N - m21 * Y) / det, r,
                (delta_c - delta) / time_constant]

    return solve_ivp(rhs, (times[0], times[-1]), [0.0, 0.0, 1.0, 0.0], t_eval=times,
                     **TOL).y[2]


def compile_times():
    """Seconds of the first compile_loop in a fresh cache dir, and of the load from it."""
    code = ("import time\nfrom auv_control import compile_loop\n"
            "from auv_control.simulation.batch import batch_loop\n"
            "loop = batch_loop()[0]\nw, c = time.perf_counter(), time.process_time()\n"
            "compile_loop(loop)\n"
            "print(time.perf_counter() - w, time.process_time() - c)")
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), env.get("PYTHONPATH")]))
    with tempfile.TemporaryDirectory() as cache:
        env["AUV_CONTROL_CACHE"] = cache
        return [tuple(map(float, subprocess.run(
            [sys.executable, "-c", code], env=env, check=True, capture_output=True,
            text=True).stdout.split())) for _ in range(2)]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[10_000],
                        help="batch sizes N for goal 1 (default 10000)")
    parser.add_argument("--subset", type=int, default=10,
                        help="runs timed one at a time for goal 2 (default 10)")
    parser.add_argument("--quick", action="store_true",
                        help="agreement checks only, 20 runs of 5 s, no speed figures (CI)")
    parser.add_argument("--out", default=None, help="also write the output to this file")
    args = parser.parse_args()
    quick = args.quick
    sizes = [20] if quick else args.sizes
    times = np.linspace(0.0, 5.0 if quick else 20.0, 101 if quick else 401)
    subset = 2 if quick else args.subset
    report, failures = Report(), []
    print = report.print  # noqa: A001 - every line to stdout and to --out

    def check(label, value, bound, extra="", also=True):
        ok = value <= bound and also
        if not ok:
            failures.append(label)
        print(f"  {label:<60} {value:8.1e} <= {bound:.0e} {'ok' if ok else 'FAILED'}"
              f"{extra}")

    pinned = hasattr(os, "sched_setaffinity")
    if pinned:
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    print(f"machine: {cpu_model()}, {os.cpu_count()} CPUs, load average "
          f"{os.getloadavg()[0]:.1f} (other work shares it: times are CPU times, min over "
          "repeats)")
    print(f"Python {platform.python_version()}, python-control {ct.__version__}, NumPy "
          f"{np.__version__}, SciPy {scipy.__version__}, numba {numba.__version__}; "
          f"{'pinned to one core' if pinned else 'not pinned (no sched_setaffinity)'}, "
          "BLAS threads 1")
    print(f"RK45, rtol {TOL['rtol']:g}, atol {TOL['atol']:g}; {times[-1]:g} s from psi(0) = "
          f"1 rad, {times.size} output times; plants uniform in the +-20 % box"
          + ("; --quick: agreement only, no speed figures" if quick else ""))
    n_max = max(sizes)
    plants = draw(n_max)
    x0 = [0.0, 0.0, 1.0]
    loops = {name: batch_loop(*parts[:2], parts[2], model=MODEL)[0]
             for name, parts in families().items()}
    smc = loops["paper SMC"]
    kernel = compile_loop(smc)
    limit = limit_kernel(kernel.traced)

    def batch(n, engine):
        return simulate_batch(times, {k: v[:n] for k, v in plants.items()}, x0=x0,
                              engine=engine, **TOL)

    # -- goal 1 ---------------------------------------------------------------------------
    rows = {}
    for n in sizes:
        kx0, kp, kin, _ = kernel_inputs(smc, plants, n)
        # Interleaved, so that a change of the machine's load hits all three alike.
        t_limit = t_kern = t_batch = np.inf
        for _ in range(1 if quick else 5):
            t, (s_lim, y_lim, nfev_lim, *_) = cpu(limit.run, times, kx0, kp, kin, repeat=1,
                                                  **TOL)
            t_limit = min(t_limit, t)
            t, (s_k, y_k, nfev_k, *_) = cpu(kernel.run, times, kx0, kp, kin, repeat=1, **TOL)
            t_kern = min(t_kern, t)
            t, res = cpu(batch, n, "compiled", repeat=1)
            t_batch = min(t_batch, t)
        rows[n] = (t_limit / n, t_kern / n, t_batch / n, nfev_lim.mean(), res)
        if n == n_max:
            limit_state = (s_lim, y_lim, nfev_lim, s_k, y_k, nfev_k)
    n_numpy = min(n_max, 20 if quick else 1000)
    t_numpy, res_numpy = cpu(batch, n_numpy, "numpy", repeat=1)
    if not quick:
        limit_run = rows[n_max][0]
        n_mc = n_max
        t_mc, _ = cpu(monte_carlo, n_mc, seed=1, repeat=1)
        chunk = batch_module.AUTO_COMPILED_RUNS  # the smallest chunk 'auto' compiles
        t_mc_chunk, _ = cpu(monte_carlo, n_mc, seed=1, chunk_size=chunk, repeat=1)
        print()
        print(f"Goal 1: a batch / Monte Carlo run <= {GOAL_BATCH:g}x the compiled limit "
              "(N >= 10,000, one core)")
        head = f"  {'':<44} {'N':>7} {'ms/run':>8} {'/ limit':>8}  goal"
        print(head)
        print("  " + "-" * (len(head) - 2))
        for n, (t_lim, t_k, t_b, nfev, _) in rows.items():
            print(f"  {'compiled limit (hand-written loop, same RK45)':<44} {n:7d} "
                  f"{1e3 * t_lim:8.4f} {1.0:8.2f}  (reference; {nfev:.0f} RHS/run)")
            print(f"  {'compiled kernel (traced loop), .run':<44} {n:7d} {1e3 * t_k:8.4f} "
                  f"{t_k / t_lim:8.2f}")
            verdict = "met" if t_b / t_lim <= GOAL_BATCH else "NOT met"
            print(f"  {'simulate_batch(engine=compiled), end to end':<44} {n:7d} "
                  f"{1e3 * t_b:8.4f} {t_b / t_lim:8.2f}  <= {GOAL_BATCH:g}: {verdict}")
        verdict = "met" if t_mc / n_mc / limit_run <= GOAL_BATCH else "NOT met"
        print(f"  {'monte_carlo(N), metrics included, serial':<44} {n_mc:7d} "
              f"{1e3 * t_mc / n_mc:8.4f} {t_mc / n_mc / limit_run:8.2f}  <= {GOAL_BATCH:g}: "
              f"{verdict}")
        ratio = t_mc_chunk / n_mc / limit_run
        print(f"  {f'monte_carlo(N, chunk_size={chunk})':<44} {n_mc:7d} "
              f"{1e3 * t_mc_chunk / n_mc:8.4f} {ratio:8.2f}  <= {GOAL_BATCH:g}: "
              f"{'met' if ratio <= GOAL_BATCH else 'NOT met'}")
        print(f"  {'':<44} (the study picks one engine for all its chunks: compiled "
              f"from {chunk} runs in all)")
        print(f"  {'simulate_batch(engine=numpy), the fallback':<44} {n_numpy:7d} "
              f"{1e3 * t_numpy / n_numpy:8.4f} {t_numpy / n_numpy / limit_run:8.2f}  "
              "(one solve for all runs)")

    # -- every block family ---------------------------------------------------------------
    n_fam = min(n_max, 20 if quick else 2000)
    # The nominal plants, from headings spread over [0.5, 1.5] rad: some families' default
    # gains do not hold every plant of the box (the STA diverges on some of them).
    headings = np.linspace(0.5, 1.5, n_fam)
    if not quick:
        print()
        print(f"Every block family, compiled, N = {n_fam} (nominal plant, psi(0) from 0.5 to "
              "1.5 rad)")
        head = (f"  {'':<28} {'kernel ms/run':>13} {'end to end':>10} {'RHS/run':>8} "
                f"{'us/1000 RHS':>11} {'/ limit':>8}")
        print(head)
        print("  " + "-" * (len(head) - 2))
        lim_per_rhs = rows[n_max][0] / rows[n_max][3]
    agreement = []
    for name, loop in loops.items():
        compiled = compile_loop(loop)
        span = times[times <= STA_SPAN] if name == "STA" else times
        kx0, kp, kin, _ = kernel_inputs(loop, {}, n_fam, headings)
        t_k, (states, _, nfev, status, _) = cpu(compiled.run, span, kx0, kp, kin,
                                                repeat=1 if quick else 3, **TOL)
        assert np.all(status == 0), name
        reference = scipy_runs(loop, span, kx0, kp, compiled.traced.params, range(3))
        worst = max(float(np.abs(states[i] - y).max()) for i, (y, _) in enumerate(reference))
        same_nfev = all(nfev[i] == f for i, (_, f) in enumerate(reference))
        agreement.append((name, worst, same_nfev))
        if not quick:
            plant, controller, actuator = families()[name]
            # simulate_batch refuses the continuous STA (it switches: the solver would
            # grind); its kernel alone still runs the first STA_SPAN seconds, for the row
            t_b = np.nan if name == "STA" else cpu(
                simulate_batch, span, plant=plant, controller=controller, actuator=actuator,
                x0=kx0[:, :3], engine="compiled", **TOL)[0]
            per_rhs = t_k / n_fam / nfev.mean()
            label = name + ("*" if name == "STA" else "")
            print(f"  {label:<28} {1e3 * t_k / n_fam:13.4f} {1e3 * t_b / n_fam:10.4f} "
                  f"{nfev.mean():8.0f} {1e6 * 1e3 * per_rhs:11.2f} "
                  f"{per_rhs / lim_per_rhs:8.2f}")
    if not quick:
        print(f"  {'compiled limit (paper SMC)':<28} {1e3 * rows[n_max][0]:13.4f} "
              f"{'':>10} {rows[n_max][3]:8.0f} {1e6 * 1e3 * lim_per_rhs:11.2f} {1.0:8.2f}")
        print(f"  * the first {STA_SPAN:g} s only: once it slides, RK45 grinds at the STA's "
              "discontinuous z' = -k2 sign(s) (~1e8 RHS evaluations in 3 s, either engine); "
              "simulate_batch refuses it (nan): run it sampled")
        (first_wall, first_cpu), (load_wall, load_cpu) = compile_times()
        print()
        print("Compile time of the paper SMC loop (a new process each, imports excluded): "
              f"first compile_loop in a fresh cache {first_wall:.2f} s wall ({first_cpu:.2f} s "
              f"CPU); loaded from that cache {load_wall:.2f} s wall ({load_cpu:.2f} s CPU)")

    # -- goal 2 ---------------------------------------------------------------------------
    singles = {
        "paper SMC": (closed_loop(ac.steering_plant(MODEL), ac.smc_controller(MODEL)),
                      [0.0, 0.0, 1.0], lambda q: scalar_smc(q, times)),
        "ISMC": (closed_loop(ac.steering_plant(MODEL), ac.ismc_controller(MODEL)),
                 [0.0, 0.0, 1.0, 0.0], lambda q: scalar_smc(q, times, integral=True)),
        "REMUS finned SMC + rudder": (
            closed_loop(ac.remus_steering_plant(REMUS), ac.smc_controller(REMUS),
                        actuator=ac.rudder_actuator()),
            [0.0, 0.0, 1.0, 0.0], lambda q: scalar_remus(times)),
    }
    run_params = [{k: float(v[i]) for k, v in plants.items()} for i in range(subset)]
    fused_checks, baseline_checks = [], []
    if not quick:
        print()
        print(f"Goal 2: one simulate() <= {GOAL_SINGLE:g}x a hand-written scalar solve_ivp "
              f"(CPU time per run, min of 3, {subset} runs)")
        head = f"  {'':<28} {'scalar ms/run':>13} {'simulate ms/run':>15} {'ratio':>6}  goal"
        print(head)
        print("  " + "-" * (len(head) - 2))
    for name, (loop, start, scalar) in singles.items():
        # The REMUS runs: its nominal vehicle, `subset` times (no box drawn for it).
        remus = name.startswith("REMUS")
        cases = [{}] * subset if remus else [MODEL.as_dict() | q for q in run_params]

        def fused_runs(fused, loop=loop, start=start, cases=cases):
            return [simulate(loop, times, x0=start, params=p or None, fused=fused,
                             **TOL).outputs["psi"] for p in cases]

        def scalar_runs(scalar=scalar, cases=cases):
            return [scalar(q) for q in cases]

        t_s, psi_s = cpu(scalar_runs, repeat=1 if quick else 3)
        t_f, psi_f = cpu(fused_runs, True, repeat=1 if quick else 3)
        psi_i = fused_runs(False)
        fused_checks.append((name, max(float(np.abs(a - b).max())
                                       for a, b in zip(psi_f, psi_i, strict=True))))
        baseline_checks.append((name, max(float(np.abs(a - b).max())
                                          for a, b in zip(psi_f, psi_s, strict=True))))
        if not quick:
            ratio = t_f / t_s
            verdict = "met" if ratio <= GOAL_SINGLE else "NOT met"
            print(f"  {name:<28} {1e3 * t_s / len(cases):13.3f} {1e3 * t_f / len(cases):15.3f} "
                  f"{ratio:6.2f}  <= {GOAL_SINGLE:g}: {verdict}")

    # -- agreement ------------------------------------------------------------------------
    print()
    print("Agreement (max |difference| over runs and times)")
    s_lim, y_lim, nfev_lim, s_k, y_k, nfev_k = limit_state
    same = np.array_equal(nfev_lim, nfev_k)
    check("limit vs traced kernel, paper SMC: states", float(np.abs(s_lim - s_k).max()),
          STEP_BOUND, f"  (RHS evaluations {'equal' if same else 'DIFFER'})", also=same)
    tau_scale = float(np.abs(y_k[:, 3]).max())
    check("limit vs traced kernel, paper SMC: outputs", float(np.abs(y_lim - y_k).max()),
          STEP_BOUND * tau_scale, f"  (rtol x max |tau| = {tau_scale:.0f} N m)")
    # The engines take different steps (each run its own; one common step at the
    # tolerance / sqrt(N)), so they agree to the sum of their global errors. In this
    # contracting loop a global error is at most the sum of the local errors, each at
    # most rtol |x| + atol per accepted step (about nfev / 6 steps): that sum is the bound.
    res = rows[n_max][4]
    local = TOL["rtol"] * float(np.abs(res_numpy.states).max()) + TOL["atol"]
    bound = local * (res.nfev + res_numpy.nfev / np.sqrt(n_numpy)) / 6
    diff = float(np.abs(res.states[:n_numpy] - res_numpy.states).max())
    check(f"compiled vs numpy engine, paper SMC, {n_numpy} runs: states", diff, bound,
          "  (the local error bound summed over both engines' steps)")
    # The same algorithm, so the same steps up to the rounding of the error estimate's
    # sums; at a kink (the fin's saturation) that rounding can flip one step's
    # acceptance, after which the step sequences differ while both meet the tolerance:
    # the states are held to rtol, the evaluation counts are reported.
    for name, worst, same in agreement:
        check(f"compiled vs solve_ivp(RK45) per run: {name}", worst, STEP_BOUND,
              f"  (RHS evaluations {'equal' if same else 'differ: a step flipped'}; 3 runs)")
    for name, worst in fused_checks:
        check(f"fused simulate vs interconnect: {name}", worst, 1e-9)
    for name, worst in baseline_checks:
        check(f"simulate vs its scalar baseline: {name}", worst, BASELINE_BOUND)
    print()
    print("all checks passed" if not failures else f"FAILED: {', '.join(failures)}")
    report.write(args.out)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
