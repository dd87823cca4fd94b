"""Benchmark: the compiled sampled (hybrid) loop at 1 kHz, against the same loop by hand.

One run prints every figure beside its goal and the reference it is a ratio
of, both measured in this run, so that the ratios hold on any machine.

The goals (issue 22, "Speed"): the compiled hybrid loop's cost per sample
within 1.5x of a hand-written compiled sampled loop of the same equations,
and the 1 kHz single run (20 s at 1 kHz) in under 1 s end to end.

The cases: the paper's steering plant (``steering_plant()``) from
``psi = 1 rad`` at rest, 20 s, the controller sampled every 1 ms (20,001
samples, the last at the final time), the plant states output every 0.01 s
(2,001 output times; the commands, and the controller's state, are recorded
at every sample), under

- (a) ``smc_controller()``, ``discretization='explicit'`` (forward Euler, the
  switching value at the measured ``S``);
- (b) ``smc_controller()``, ``'implicit'`` (the same law with ``eps + T beta``);
- (c) ``sta_controller()``, ``'implicit'`` (the super-twisting in
  Brogliato, Polyakov and Efimov's closed form, one state ``z``);
- (d) ``ismc_controller()``, ``'implicit'`` (the integral ``z`` by forward
  Euler, the widened boundary layer).

What is timed, per case:

- ``simulate_sampled(..., engine='compiled')`` end to end (the sides built
  and traced, the generated module found, the kernel, the range check, the
  response); its first call, which compiles the loop into an empty cache
  directory, is reported apart; the figure is the best of the later calls;
- the compiled kernel alone: the generated ``integrate`` called on the
  arguments ``simulate_sampled`` gave it (captured once by wrapping
  ``CompiledSampled.integrator`` in this process), and the difference, end to
  end less the kernel: what the Python around the kernel costs a call (the
  sides, the kernel's arguments, the response);
- the hand-written reference: the same equations written anew as scalar
  numba functions on floats (the plant's right-hand side, eq. (18) of
  ``vehicles/dynamics.py``, on its parameters; each law on the sampled
  ``v, r, psi``, the nominal model closed over as constants, the gains as
  parameters), in a sample loop written for this loop alone: at each sample
  the command from the sampled state, held on the plant's input, the plant
  integrated over the interval by the kernel's own RK45 parts
  (``kernel._rk45``, built as the hybrid kernel builds them, ``inline=False``)
  with ``solve_ivp``'s restart per interval (its initial step, the states at
  the output times by the dense output, the interval's last value the dense
  output at its end), the states and commands recorded, the same divergence
  checks (commands at the samples, states at every step). No table is read
  (the disturbance is the constant 0, as in the compiled kernel, which takes
  its constant inputs without ``kernel._interval``).

RK45 at the package's tolerance (rtol 1e-7, atol 1e-9, simulate_sampled's
defaults). Times are CPU time (``time.process_time``), the minimum over
repeats, interleaved (this machine is shared: CPU time depends less on its
load than wall time); the process is pinned to one core
(``sched_setaffinity``, where there is one) and BLAS to one thread.

Agreement (the exit status is 1 if a check fails): the hand-written loop
and the compiled kernel take the same steps (equal right-hand-side
evaluations) and agree on the plant states at the output times and the
commands and controller states at the samples to 1e-9 of each signal's
largest magnitude; ``simulate_sampled``'s response (its states and its
``samples``) agrees with the hand-written loop to the same bound.

Run:  python benchmarks/bench_hybrid.py [--repeats 7] [--quick] [--out FILE]

``--quick`` (for CI) runs the agreement checks on 2 s, case (c)
only (each compiled loop compiles some 10 s on a fresh cache), and prints no
speed figures. With ``--out`` the same lines are also written to FILE; the
docs include ``docs/_static/bench_hybrid.txt``, written that way.
"""

import os

# One thread for BLAS and friends, set before numpy is imported.
for _name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
              "NUMEXPR_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ[_name] = "1"

import argparse  # noqa: E402
import contextlib  # noqa: E402
import functools  # noqa: E402
import inspect  # noqa: E402
import platform  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402

import control as ct  # noqa: E402
import numba  # noqa: E402
import numpy as np  # noqa: E402
import scipy  # noqa: E402
from _report import Report, cpu_model  # noqa: E402  (benchmarks/, the script's folder)
from numba import njit  # noqa: E402

from auv_control import (  # noqa: E402
    SteeringParameters,
    ismc_controller,
    simulate_sampled,
    smc_controller,
    sta_controller,
    steering_plant,
)
from auv_control.simulation import _hybrid_kernel  # noqa: E402
from auv_control.simulation import kernel as kernel_module  # noqa: E402

TOL = {"rtol": 1e-7, "atol": 1e-9}  # the package's (simulate_sampled's defaults)
GOAL = 1.5  # the compiled hybrid loop within 1.5x of the hand-written loop, per sample
GOAL_RUN = 1.0  # [s], the 1 kHz single run of 20 s, end to end
#: Same steps; the equations differ in the order of operations, whose rounding (~1e-16)
#: the steps carry on: 1e-9 of a signal's largest magnitude.
RELATIVE = 1e-9
PERIOD, OUTPUT = 1e-3, 0.01  # [s]: the controller's sample period, the output times' step
HORIZON, QUICK_HORIZON = 20.0, 2.0  # [s]
X0 = (0.0, 0.0, 1.0)  # v, r, psi: at rest, 1 rad off
PSI_D = 0.0
LIMIT = 1e6  # simulate_sampled's divergence bound

PLANT = steering_plant()
PLANT_PARAMS = ("m", "I_z", "X_udot", "Y_vdot", "Y_rdot", "N_rdot", "Y_v", "Y_r", "N_v",
                "N_r", "u0")  # the hand-written right-hand side's p, in this order

# -- the hand-written reference: the same equations, by hand, on floats -------------------
# The controllers' nominal model (the paper's), closed over as the controllers close over it:
# the yaw inertia and the coefficients of the hydrodynamic yaw moment f(v, r).
_MODEL = SteeringParameters.paper().as_dict()
_M = _MODEL["I_z"] - _MODEL["N_rdot"]
_F_VR = _MODEL["Y_vdot"] - _MODEL["X_udot"]
_F_R = _MODEL["Y_rdot"] * _MODEL["u0"] + _MODEL["N_r"]
_F_V = _MODEL["N_v"]
_HAND_MODULE = "bench_hybrid_hand"
FINISHED, TOO_SMALL_STEP, DIVERGED = (kernel_module.FINISHED, kernel_module.TOO_SMALL_STEP,
                                      kernel_module.DIVERGED)
COMMAND = _hybrid_kernel.COMMAND  # a command beyond the divergence bound


def _jit(function, **options):
    """numba's njit as the kernels use it (error_model numpy), under one module name."""
    function.__module__ = _HAND_MODULE
    return njit(function, error_model="numpy", **options)


@functools.partial(_jit, inline="always")
def hand_plant(t, y, out, args):
    """Eq. (18): sway, yaw and heading of the paper's plant; ``args = (u, p)``, u = (tau, d)."""
    u, p = args
    m, i_z, x_ud, y_vd, y_rd = p[0], p[1], p[2], p[3], p[4]
    n_rd, y_v, y_r, n_v, n_r, u0 = p[5], p[6], p[7], p[8], p[9], p[10]
    v, r = y[0], y[1]
    out[0] = ((x_ud - m) * u0 * r + y_v * v + y_r * r) / (m - y_vd)
    out[1] = ((y_vd - x_ud) * v * r + y_rd * u0 * r + n_v * v + n_r * r + u[0] + u[1]) \
        / (i_z - n_rd)
    out[2] = r


@_jit
def _moment(v, r):
    """The controllers' model of the hydrodynamic yaw moment f(v, r)."""
    return _F_VR * v * r + _F_R * r + _F_V * v


@_jit
def _sat(x):
    return min(max(x, -1.0), 1.0)


# Each law: (psi_d, v, r, psi, z, gains, period) -> (tau, s, e1, z at the next sample).
@_jit
def smc_explicit(psi_d, v, r, psi, z, g, period):
    a1, beta, eps = g[0], g[1], g[2]
    e1 = psi - psi_d
    s = a1 * e1 + r
    return _M * (-a1 * r - beta * _sat(s / eps)) - _moment(v, r), s, e1, z


@_jit
def smc_implicit(psi_d, v, r, psi, z, g, period):
    a1, beta, eps = g[0], g[1], g[2]
    e1 = psi - psi_d
    s = a1 * e1 + r
    return _M * (-a1 * r - beta * _sat(s / (eps + period * beta))) - _moment(v, r), s, e1, z


@_jit
def sta_implicit(psi_d, v, r, psi, z, g, period):
    """The implicit super-twisting step: S_{k+1} and sigma from w = S_k + T z_k, closed form."""
    a1, k1, k2 = g[0], g[1], g[2]
    e1 = psi - psi_d
    s = a1 * e1 + r
    w = s + period * z
    c = period * period * k2
    sigma = _sat(w / c)
    q = 0.5 * (np.sqrt((period * k1) ** 2 + 4.0 * max(abs(w) - c, 0.0)) - period * k1)
    z_next = z - period * k2 * sigma
    nu = z_next - k1 * q * sigma  # (S_{k+1} - S_k) / T
    return _M * (-a1 * r + nu) - _moment(v, r), s, e1, z_next


@_jit
def ismc_implicit(psi_d, v, r, psi, z, g, period):
    a1, a2, beta, eps = g[0], g[1], g[2], g[3]
    e1 = psi - psi_d
    s = a1 * e1 + r + a2 * z
    tau = _M * (-a1 * r - beta * _sat(s / (eps + period * beta)) - a2 * e1) - _moment(v, r)
    return tau, s, e1, z + period * e1  # z' = e1, forward Euler


_FIRST_STEP, _STEP, _DENSE_COEFFICIENTS, _DENSE = kernel_module._rk45(hand_plant, _jit,
                                                                      inline=False)


@_jit
def hand_interval(t_a, t_b, last, y, times, done, states, rtol, atol, limit, work, args):
    """One solve_ivp over [t_a, t_b]: the states at the output times before t_b (all if
    `last`) by the dense output, `y` the dense output at t_b. -> (status, recorded, calls)."""
    K, Q, f, y_new, y_tmp, scale, err, y_at = work
    stop = times.size if last else np.searchsorted(times, t_b)
    j = done
    if t_b - t_a <= 1e-12 * max(1.0, abs(t_b)):  # the last sample is the final time
        while j < stop:
            states[:, j] = y
            j += 1
        return FINISHED, j, 0
    t = t_a
    hand_plant(t, y, f, args)
    h_abs = _FIRST_STEP(t, y, f, t_b, rtol, atol, np.inf, K[1], scale, err, y_tmp, args)
    calls = 2
    while True:
        ok, t_new, h, h_abs, made = _STEP(t, y, f, h_abs, t_b, rtol, atol, np.inf, K, y_new,
                                          y_tmp, scale, err, args)
        calls += made
        if not ok:
            return TOO_SMALL_STEP, j, calls
        end = t_new == t_b
        if end or (j < stop and times[j] <= t_new):
            _DENSE_COEFFICIENTS(K, Q)
        while j < stop and times[j] <= t_new:
            _DENSE((times[j] - t) / h, h, y, Q, y_at)
            states[:, j] = y_at
            j += 1
        if not (abs(y_new[0]) <= limit and abs(y_new[1]) <= limit and abs(y_new[2]) <= limit):
            return DIVERGED, j, calls
        if end:
            _DENSE((t_b - t) / h, h, y, Q, y_at)
            y[0], y[1], y[2] = y_at[0], y_at[1], y_at[2]
            return FINISHED, j, calls
        t = t_new
        y[0], y[1], y[2] = y_new[0], y_new[1], y_new[2]
        f[0], f[1], f[2] = K[6, 0], K[6, 1], K[6, 2]


@functools.cache
def hand_loop(law):
    """The hand-written sample loop of one law (compiled at its first call)."""

    @_jit
    def run(times, period, n_samples, x0, z0, p, g, psi_d, rtol, atol, limit, states, held,
            zs):
        """-> (status, RHS evaluations); states (3, n_t), held (3, n_s), zs (n_s,) filled."""
        work = (np.empty((7, 3)), np.empty((3, 4)), np.empty(3), np.empty(3), np.empty(3),
                np.empty(3), np.empty(3), np.empty(3))
        y = x0.copy()
        u = np.zeros(2)  # the held moment, and the disturbance d = 0
        args = (u, p)
        z = z0
        done = calls = 0
        t0, t_end = times[0], times[-1]
        for k in range(n_samples):
            tk = t0 + k * period
            tau, s, e1, z_next = law(psi_d, y[0], y[1], y[2], z, g, period)
            if not (abs(tau) <= limit and abs(s) <= limit and abs(e1) <= limit):
                return COMMAND, calls
            held[0, k], held[1, k], held[2, k] = tau, s, e1
            zs[k] = z
            z = z_next
            u[0] = tau
            last = k == n_samples - 1
            t_b = t_end if last else t0 + (k + 1) * period
            state, done, made = hand_interval(tk, t_b, last, y, times, done, states, rtol,
                                              atol, limit, work, args)
            calls += made
            if state != FINISHED:
                return state, calls
        return FINISHED, calls

    return run


def hand(law, gains, times, n_samples, with_state):
    """The hand-written loop's (states, held, controller states, nfev, status)."""
    states = np.empty((3, times.size))
    held = np.empty((3, n_samples))
    zs = np.empty(n_samples)
    p = np.array([float(PLANT.params[k]) for k in PLANT_PARAMS])
    status, nfev = hand_loop(law)(times, PERIOD, n_samples, np.array(X0), 0.0, p,
                                  np.array(gains, dtype=float), PSI_D, TOL["rtol"],
                                  TOL["atol"], LIMIT, states, held, zs)
    return states, held, zs[None] if with_state else zs[None, :0], nfev, status


# -- the cases ----------------------------------------------------------------------------
#: name -> (label, controller factory, discretization, hand-written law, the law's gains).
CASES = {
    "a": ("(a) SMC, explicit", smc_controller, "explicit", smc_explicit,
          ("a1", "beta", "eps")),
    "b": ("(b) SMC, implicit", smc_controller, "implicit", smc_implicit,
          ("a1", "beta", "eps")),
    "c": ("(c) STA, implicit", sta_controller, "implicit", sta_implicit, ("a1", "k1", "k2")),
    "d": ("(d) ISMC, implicit", ismc_controller, "implicit", ismc_implicit,
          ("a1", "a2", "beta", "eps")),
}
QUICK_CASES = ("c",)  # the implicit super-twisting: the explicit SMC is the tests'


def compiled_call(name, times):
    """simulate_sampled(engine='compiled') of case `name`, as a function of no arguments."""
    _, factory, discretization, _, _ = CASES[name]
    return functools.partial(simulate_sampled, PLANT, factory(), times, period=PERIOD,
                             x0=list(X0), psi_d=PSI_D, discretization=discretization,
                             engine="compiled", **TOL)


def capture_kernel(call):
    """Call `call` once with ``CompiledSampled.integrator`` wrapped: its value, the generated
    ``integrate``, a copy of the arguments it was given (its results written in), by name."""
    original = _hybrid_kernel.CompiledSampled.integrator
    seen = {}

    def spy(self, table):
        integrate = original(self, table)

        def wrapped(*args):
            integrate(*args)
            seen["integrate"] = integrate  # and the arguments, its results written in
            seen["args"] = [np.array(a) if isinstance(a, np.ndarray) else a for a in args]

        return wrapped

    _hybrid_kernel.CompiledSampled.integrator = spy
    try:
        value = call()
    finally:
        _hybrid_kernel.CompiledSampled.integrator = original
    integrate, args = seen["integrate"], seen["args"]
    names = list(inspect.signature(integrate.py_func).parameters)
    return value, integrate, args, dict(zip(names, args, strict=True))


def cpu(function, *args):
    """CPU time [s] of one call, and its value."""
    start = time.process_time()
    value = function(*args)
    return time.process_time() - start, value


def relative(a, b):
    """max |a - b| over signals and times, in units of each signal's largest |b|."""
    a, b = np.atleast_2d(a), np.atleast_2d(b)
    if a.shape != b.shape:
        return np.inf
    if not b.size:
        return 0.0
    scale = np.maximum(np.abs(b).max(axis=1, keepdims=True), TOL["atol"])
    return float((np.abs(a - b) / scale).max())


@contextlib.contextmanager
def empty_cache():
    """``AUV_CONTROL_CACHE`` an empty temporary directory within the block (restored after)."""
    previous = os.environ.get("AUV_CONTROL_CACHE")
    with tempfile.TemporaryDirectory() as fresh:
        os.environ["AUV_CONTROL_CACHE"] = fresh
        try:
            yield
        finally:
            if previous is None:
                del os.environ["AUV_CONTROL_CACHE"]
            else:
                os.environ["AUV_CONTROL_CACHE"] = previous


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7,
                        help="timed calls of each, interleaved (default 7)")
    parser.add_argument("--quick", action="store_true",
                        help=f"agreement checks only, {QUICK_HORIZON:g} s, cases "
                             f"{' and '.join(QUICK_CASES)}, no speed figures (CI)")
    parser.add_argument("--out", default=None, help="also write the output to this file")
    args = parser.parse_args()
    quick = args.quick
    horizon = QUICK_HORIZON if quick else HORIZON
    names = QUICK_CASES if quick else tuple(CASES)
    times = np.linspace(0.0, horizon, round(horizon / OUTPUT) + 1)
    n_samples = round(horizon / PERIOD) + 1
    report, failures = Report(), []
    print = report.print  # noqa: A001 - every line to stdout and to --out

    def check(label, value, bound, extra="", also=True):
        ok = value <= bound and also
        if not ok:
            failures.append(label)
        print(f"  {label:<62} {value:8.1e} <= {bound:.0e} {'ok' if ok else 'FAILED'}{extra}")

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
    print(f"the paper's steering plant from psi = {X0[2]:g} rad at rest, {horizon:g} s, "
          f"sampled every {1e3 * PERIOD:g} ms ({n_samples} samples), plant states output "
          f"every {OUTPUT:g} s ({times.size} times), commands at every sample; RK45, rtol "
          f"{TOL['rtol']:g}, atol {TOL['atol']:g}"
          + ("; --quick: agreement only, no speed figures" if quick else ""))

    # The first compiled call of each case (into an empty cache, but for --quick, which
    # takes the cache it is given), the kernel's arguments captured in it; the hand-written
    # loops' first calls (numba compiles them). Both timed apart.
    first, hand_first, calls, results = {}, {}, {}, {}
    for name in names:
        _, factory, _, law, gains = CASES[name]
        call = compiled_call(name, times)
        with contextlib.nullcontext() if quick else empty_cache():
            first[name], (resp, integrate, kernel_args, by_name) = cpu(capture_kernel, call)
        defaults = factory().params  # the controller's gains, those of the compiled run
        hand_call = functools.partial(hand, law, [defaults[k] for k in gains], times,
                                      n_samples, by_name["x0c"].shape[1] > 0)
        hand_first[name], hand_result = cpu(hand_call)
        calls[name] = {"compiled": call, "kernel": functools.partial(integrate, *kernel_args),
                       "hand": hand_call}
        results[name] = {"by_name": by_name, "compiled": resp, "hand": hand_result}

    best = {name: dict.fromkeys(calls[name], np.inf) for name in names}
    for _ in range(0 if quick else args.repeats):  # interleaved: load changes hit all alike
        for name in names:
            for what, call in calls[name].items():
                spent, value = cpu(call)
                best[name][what] = min(best[name][what], spent)
                results[name][what] = value

    if not quick:
        print()
        print(f"Goal: the compiled sampled loop <= {GOAL:g}x a hand-written numba sample loop "
              f"of the same equations (per sample), and the {1 / PERIOD:g} Hz run of "
              f"{horizon:g} s end to end < {GOAL_RUN:g} s")
        head = (f"  {'':<20} {'':<30} {'ms/run':>8} {'us/sample':>9} {'RHS/sample':>10} "
                f"{'/ hand':>7}  goal")
        print(head)
        print("  " + "-" * (len(head) - 2))
        rows = {"hand": "hand-written sample loop", "kernel": "compiled kernel alone",
                "compiled": "simulate_sampled, end to end"}
        for name in names:
            evaluations = {"hand": results[name]["hand"][3],
                           "kernel": int(results[name]["by_name"]["nfev"][0])}
            for what, row in rows.items():
                spent = best[name][what]
                ratio = spent / best[name]["hand"]
                if what == "hand":
                    goal = "(reference)"
                elif what == "kernel":
                    goal = f"<= {GOAL:g}: {'met' if ratio <= GOAL else 'NOT met'}"
                else:
                    goal = (f"<= {GOAL:g}: {'met' if ratio <= GOAL else 'NOT met'}; run < "
                            f"{GOAL_RUN:g} s: {'met' if spent < GOAL_RUN else 'NOT met'}")
                nfev = evaluations.get(what, evaluations["kernel"])
                print(f"  {CASES[name][0] if what == 'hand' else '':<20} {row:<30} "
                      f"{1e3 * spent:8.2f} {1e6 * spent / n_samples:9.3f} "
                      f"{nfev / n_samples:10.2f} {ratio:7.2f}  {goal}")
            outside = best[name]["compiled"] - best[name]["kernel"]
            print(f"  {'':<20} {'  of which outside the kernel':<30} {1e3 * outside:8.2f} "
                  f"{1e6 * outside / n_samples:9.3f}")
        print("  (CPU time, best of the calls after the first; us/sample: the run's whole "
              "cost over its samples, integration and recording included; outside the kernel: "
              "end to end less the kernel alone)")
        print()
        print("First calls (CPU s): the compiled loop into an empty cache directory "
              "(trace, generate, compile, run); the hand-written loop (numba compiles it)")
        for name in names:
            print(f"  {CASES[name][0]:<20} compiled, first call {first[name]:6.1f} s   "
                  f"hand-written, first call {hand_first[name]:6.1f} s")
        spent = best["a"]["compiled"]
        print()
        print(f"The {1 / PERIOD:g} Hz single run: {horizon:g} s of the paper's SMC, "
              f"{n_samples} samples, simulate_sampled(engine='compiled') end to end: "
              f"{spent:.3f} s CPU (goal < {GOAL_RUN:g} s: "
              f"{'met' if spent < GOAL_RUN else 'NOT met'})")

    # -- agreement ------------------------------------------------------------------------
    print()
    print(f"Agreement ({horizon:g} s; max |difference| over signals and times, in units of each "
          "signal's largest magnitude)")
    for name in names:
        label = CASES[name][0]
        states, held, zs, nfev, status = results[name]["hand"]
        by_name = results[name]["by_name"]  # the kernel's arrays, written by the timed calls
        k_nfev = int(by_name["nfev"][0])
        same = nfev == k_nfev
        ok = status == 0 and int(by_name["status"][0]) == 0
        check(f"{label}: kernel vs hand, plant states", relative(by_name["states"][0], states),
              RELATIVE, f"  (RHS evaluations {k_nfev} and {nfev}: "
              f"{'equal' if same else 'DIFFER'})", also=same and ok)
        check(f"{label}: kernel vs hand, commands", relative(by_name["held"][0], held),
              RELATIVE)
        if zs.size:
            check(f"{label}: kernel vs hand, controller state",
                  relative(by_name["cstates"][0], zs), RELATIVE)
        resp = results[name]["compiled"]
        check(f"{label}: simulate_sampled vs hand, plant states",
              relative(resp.states[:3], states), RELATIVE)
        check(f"{label}: simulate_sampled vs hand, samples' outputs",
              relative(resp.samples.outputs, held), RELATIVE)
        if zs.size:
            check(f"{label}: simulate_sampled vs hand, samples' states",
                  relative(resp.samples.states, zs), RELATIVE)
    print()
    print("all checks passed" if not failures else f"FAILED: {', '.join(failures)}")
    report.write(args.out)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
