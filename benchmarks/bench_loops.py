"""Benchmark: a loop of many blocks on the 6-DOF REMUS, compiled, against the same code by hand.

One run prints every figure beside its goal and the reference it is a ratio
of, both measured in this run, so that the ratios hold on any machine.

The goal: a loop of many blocks (guidance, heading, depth and speed
autopilots on the 6-DOF plant) in the compiled engine within 2x of a
hand-written numba kernel of the same equations, per run, at N >= 1,000.

The loop: ``closed_loop(remus6dof_plant(), [guidance, heading, depth, speed])``,
joined by signal name. The guidance is line of sight to the north axis
(``psi_d = -arctan(y / Delta)``, ``Delta`` = 10 m, a parameter), a Block
written here; heading, depth and speed are the package's
``remus6dof_heading_controller`` (at the trim's speed),
``remus6dof_depth_controller`` and ``remus6dof_speed_controller``. 14 states
(the plant's 12, the depth and speed integrals), 69 parameters, 20 outputs.
Each run starts at the plant's straight, level trim (``remus6dof_trim``),
5 m east of the line, with the integrals at the values that hold the trim's
stern plane and thrust, and runs 30 s, outputs every 0.1 s; the plant's
``Y_uv`` and ``N_uv`` are drawn per run, uniformly within +-20 %, as
parameters.

- the hand-written reference: the same equations written anew as scalar
  numba functions ``update(t, x, u, p, out)`` and ``output(...)`` on floats
  (Prestero's 6-DOF model of ``remus6dof_forces`` / ``remus6dof_derivatives``,
  the guidance and the three laws), integrated by the kernel's own integrator
  (``kernel._integrator``), so that the ratio measures the equations' code,
  not the integrator. The mass matrix is constant in a run: the reference is
  given its inverse, computed once per run outside, as 36 parameters;
- the compiled engine as it comes: ``compile_loop(loop.block).run``, whose
  traced 6-DOF inverts the mass matrix from the mass parameters in every
  right-hand-side evaluation (the plant's Gauss-Jordan elimination, written
  out);
- the compiled engine given the same freedom as the reference: the same loop
  with the plant's update reading the inverse from 36 parameters (computed
  once per run, as for the reference), traced and compiled the same way;
- ``simulate_batch(..., engine="compiled")`` end to end, the loop as it comes
  (the plant, and the four controllers composed into one).

A second figure: the rule of many blocks adds nothing measurable to the
single-command loops of ``bench_batch.py``. With ``--compare-base PATH`` (a
checkout of an earlier commit, e.g. ``git worktree add /tmp/base 6be9463``,
before the rule), ``simulate_batch`` of the paper's SMC loop (bench_batch's
call: N = 1000, 20 s, 401 output times, plants in the +-20 % box, both
engines) and that loop's compiled kernel alone run in fresh processes that
import this checkout (A) and PATH (B) in turn, A B A B ...; each process
reports its own CPU time per run (the minimum over repeated calls, the
compile or cache load excluded), and the ratio A/B is taken pair by pair, so
that a change of the machine's speed during the comparison hits both sides of
a pair alike. Beside it, whether the loop's traced code is the same in A and
B (a digest of ``trace_block``'s source).

Agreement (the exit status is 1 if a check fails): the hand-written kernel
and each compiled one take the same steps (equal right-hand-side evaluations)
and agree on the states and outputs to 1e-9 of each signal's largest
magnitude in its run; the loop given the inverse agrees with the loop as it
comes, and ``simulate_batch`` with ``compile_loop``, to the same bound.

RK45 at the package's tolerance (rtol 1e-7, atol 1e-9). Times are CPU time
(``time.process_time``), the minimum over repeats, interleaved: this machine
is shared, and CPU time depends less on its load than wall time. The process
is pinned to one core (``sched_setaffinity``, where there is one) and BLAS to
one thread.

A third figure: the sampled (hybrid) loop, ``simulate_sampled`` with
``engine='numpy'`` (one ``solve_ivp`` per sample interval) against
``engine='compiled'`` (the whole sample loop in machine code,
``simulation/_hybrid_kernel.py``): the 6-DOF under three autopilots (the
ISMC on the heading, ``remus6dof_depth_controller``,
``remus6dof_speed_controller``) behind two fins and the thrust actuator, at
20 Hz for 600 s (outputs at the samples; goal: compiled under 10 s); and
the paper's steering plant under the SMC sampled at 1 kHz for 20 s (goal:
compiled under 1 s). The compiled engine's first call, which compiles the
loop into an empty cache directory, is reported apart; its time is the best
of the later calls (the cache warm). numpy runs once (it takes minutes).
Agreement: compiled vs numpy states and outputs, max |difference| over the
signals and times in units of each signal's largest magnitude, <= 1e-7.

Run:  python benchmarks/bench_loops.py [--runs 1000] [--compare-base PATH] [--pairs 10]
      [--quick] [--out FILE]

``--quick`` (for CI) runs the agreement checks on 8 runs (the sampled loops
on 5 s and 1 s) and prints no speed figures. With ``--out`` the same lines
are also written to FILE; the docs include ``docs/_static/bench_loops.txt``, written that way.
"""

import os

# One thread for BLAS and friends, set before numpy is imported.
for _name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
              "NUMEXPR_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ[_name] = "1"

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import functools  # noqa: E402
import json  # noqa: E402
import operator  # noqa: E402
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

from auv_control import (  # noqa: E402
    Block,
    RemusParameters,
    block_of,
    closed_loop,
    compile_loop,
    compose,
    ismc_controller,
    remus6dof_depth_controller,
    remus6dof_heading_controller,
    remus6dof_plant,
    remus6dof_speed_controller,
    remus6dof_steering_matrices,
    remus6dof_trim,
    rudder_actuator,
    simulate_batch,
    simulate_sampled,
    smc_controller,
    steering_plant,
    thrust_actuator,
)
from auv_control.blocks.trace import TracedBlock  # noqa: E402
from auv_control.simulation import kernel as kernel_module  # noqa: E402
from auv_control.vehicles import remus6dof as remus6dof_module  # noqa: E402
from auv_control.vehicles.actuators import THRUST_FACTOR  # noqa: E402
from auv_control.vehicles.remus6dof_parameters import MASS_FIELDS  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
TOL = {"rtol": 1e-7, "atol": 1e-9}  # the package's (simulate's DEFAULT_SOLVER)
GOAL = 2.0  # the compiled engine within 2x of the hand-written kernel
#: Hand-written and traced take the same steps; their equations differ in the order
#: of operations, whose rounding (~1e-16) the steps carry on: 1e-9 of a signal's
#: largest magnitude in its run.
RELATIVE = 1e-9
HORIZON, SAMPLE = 30.0, 0.1  # [s]
Y0, DELTA, BOX = 5.0, 10.0, 0.2  # start east of the line [m], look-ahead [m], +-20 %
SCALED = ("Y_uv", "N_uv")

PLANT = remus6dof_plant()
NOMINAL = dict(PLANT.params)
TRIM = remus6dof_trim(PLANT)
U_TRIM = float(TRIM.states[0])
GUIDANCE = Block("guidance", inputs=["y"], outputs=["psi_d"],
                 output=lambda t, x, u, p: [-np.arctan(u[0] / p["Delta"])],
                 params={"Delta": DELTA})


def controllers():
    """Guidance, heading, depth and speed, in that order (the heading's model at the trim)."""
    return [GUIDANCE, remus6dof_heading_controller(u0=U_TRIM), remus6dof_depth_controller(),
            remus6dof_speed_controller()]


#: The inverse mass matrix as 36 parameters, row by row.
INVERSE = tuple(f"Minv_{i}{j}" for i in range(6) for j in range(6))


def _given_inverse(t, x, inputs, p):
    """The plant's update with ``M^-1`` read from the parameters `INVERSE`, not computed."""
    tau = remus6dof_module._forces(x, inputs, p)
    nu_dot = [functools.reduce(operator.add, [p[INVERSE[6 * i + j]] * tau[j]
                                              for j in range(6)]) for i in range(6)]
    # The kinematics as the plant has them; the trace keeps only what the results
    # need, so the unused elimination there is not in the compiled code.
    return nu_dot + list(remus6dof_module._equations(t, x, inputs, p)[6:])


def loops():
    """The loop as it comes, and the same loop whose plant is given the inverse mass matrix."""
    plant = block_of(PLANT)
    given = dataclasses.replace(
        plant, update=_given_inverse, check=None,
        params={**plant.params, **dict(zip(INVERSE, inverse_of(NOMINAL), strict=True))})
    return (closed_loop(PLANT, controllers(), name="loop").block,
            closed_loop(given, controllers(), name="loop").block)


def inverse_of(values):
    """The 36 entries of ``M^-1`` of one coefficient set, by the plant's own elimination."""
    rows = remus6dof_module._inverse_mass(values)
    return [0.0 if e is None else float(e) for row in rows for e in row]


# -- the hand-written reference: the same equations, by hand, on floats -------------------
STATES = tuple(f"remus6dof_{k}" for k in remus6dof_module.STATES) + ("depth_z_int",
                                                                     "speed_u_int")
INPUTS = ("z_d", "d", "u_d")
OUTPUTS = ("psi", "theta", "phi", "z", "y", "x", "r", "q", "p", "w", "v", "u",
           "psi_d", "delta_r", "s", "e1", "delta_s", "e_z", "thrust", "e_u")
#: The reference's parameters, in the order of its vector p.
HAND_PARAMS = (
    "m", "g", "B", "I_xx", "I_yy", "I_zz", "x_g", "y_g", "z_g", "x_b", "y_b", "z_b",  # 0-11
    "X_uu", "X_wq", "X_qq", "X_vr", "X_rr",  # 12-16
    "Y_vv", "Y_rr", "Y_uv", "Y_ur", "Y_wp", "Y_pq", "Y_uudr",  # 17-23
    "Z_ww", "Z_qq", "Z_uw", "Z_uq", "Z_vp", "Z_rp", "Z_uuds",  # 24-30
    "K_pp", "K_prop", "X_prop",  # 31-33
    "M_ww", "M_qq", "M_uw", "M_uq", "M_vp", "M_rp", "M_uuds",  # 34-40
    "N_vv", "N_rr", "N_uv", "N_ur", "N_wp", "N_pq", "N_uudr",  # 41-47
    "Delta", "a1", "beta", "eps", "kp_z", "ki_z", "k_theta", "k_q", "kp_u", "ki_u",  # 48-57
) + INVERSE  # 58-93
_MINV = HAND_PARAMS.index(INVERSE[0])
# What the controllers close over: the heading law's linear steering model at the trim's
# speed, the fin limit, the speed law's drag and thrust limit.
_A, _B = remus6dof_steering_matrices(u0=U_TRIM)
_A_RV, _A_RR, _B_R = float(_A[1, 0]), float(_A[1, 1]), float(_B[1, 0])
_FIN = float(NOMINAL["delta_max"])
_DRAG, _THRUST_MAX = float(NOMINAL["X_uu"]), THRUST_FACTOR * float(NOMINAL["X_prop"])


@njit(error_model="numpy")
def _hand_commands(x, u, p):
    """Guidance and the three autopilots: psi_d, delta_r, s, e1, delta_s, e_z, thrust, e_u."""
    surge, v, q, r = x[0], x[1], x[4], x[5]
    y, z, theta, psi, z_int, u_int = x[7], x[8], x[10], x[11], x[12], x[13]
    z_d, u_d = u[0], u[2]
    psi_d = -np.arctan(y / p[48])
    a1, beta, eps = p[49], p[50], p[51]
    e1 = psi - psi_d
    s = a1 * e1 + r
    rdot_d = -a1 * r - beta * min(max(s / eps, -1.0), 1.0)
    delta_r = min(max((rdot_d - _A_RV * v - _A_RR * r) / _B_R, -_FIN), _FIN)
    e_z = z - z_d
    delta_s = min(max(-p[52] * e_z - p[53] * z_int + p[54] * theta + p[55] * q, -_FIN), _FIN)
    e_u = surge - u_d
    thrust = min(max(-_DRAG * u_d * abs(u_d) - p[56] * e_u - p[57] * u_int, 0.0), _THRUST_MAX)
    return psi_d, delta_r, s, e1, delta_s, e_z, thrust, e_u


@njit(error_model="numpy")
def _row(p, k, f0, f1, f2, f3, f4, f5):
    """Row k of M^-1 (from p[k]) times the generalised force."""
    return p[k] * f0 + p[k + 1] * f1 + p[k + 2] * f2 + p[k + 3] * f3 + p[k + 4] * f4 \
        + p[k + 5] * f5


@njit(error_model="numpy")
def hand_update(t, x, u, p, out):
    su, v, w, pr, q, r = x[0], x[1], x[2], x[3], x[4], x[5]
    phi, theta, psi = x[9], x[10], x[11]
    _, delta_r, _, _, delta_s, e_z, thrust, e_u = _hand_commands(x, u, p)
    m, g, buoyancy = p[0], p[1], p[2]
    i_xx, i_yy, i_zz = p[3], p[4], p[5]
    xg, yg, zg, xb, yb, zb = p[6], p[7], p[8], p[9], p[10], p[11]
    # Rigid body: -m [nu2 x nu1 + nu2 x (nu2 x r_g)], -nu2 x (I nu2) - m r_g x (nu2 x nu1).
    a0, a1, a2 = q * w - r * v, r * su - pr * w, pr * v - q * su
    h0, h1, h2 = q * zg - r * yg, r * xg - pr * zg, pr * yg - q * xg
    fx = -m * (a0 + q * h2 - r * h1)
    fy = -m * (a1 + r * h0 - pr * h2)
    fz = -m * (a2 + pr * h1 - q * h0)
    mk = -((i_zz - i_yy) * q * r + m * (yg * a2 - zg * a1))
    mm = -((i_xx - i_zz) * r * pr + m * (zg * a0 - xg * a2))
    mn = -((i_yy - i_xx) * pr * q + m * (xg * a1 - yg * a0))
    # Hydrostatics: (W - B) k and (W r_g - B r_b) x k, k the earth's z in body axes.
    st, ct_ = np.sin(theta), np.cos(theta)
    sf, cf = np.sin(phi), np.cos(phi)
    k0, k1, k2 = -st, ct_ * sf, ct_ * cf
    weight = m * g
    net = weight - buoyancy
    c0, c1, c2 = weight * xg - buoyancy * xb, weight * yg - buoyancy * yb, \
        weight * zg - buoyancy * zb
    fx += net * k0
    fy += net * k1
    fz += net * k2
    mk += c1 * k2 - c2 * k1
    mm += c2 * k0 - c0 * k2
    mn += c0 * k1 - c1 * k0
    # Prestero's combined hydrodynamic terms, propeller and fins.
    uu = su * su
    fx += p[12] * su * abs(su) + p[13] * w * q + p[14] * q * q + p[15] * v * r \
        + p[16] * r * r + thrust
    fy += p[17] * v * abs(v) + p[18] * r * abs(r) + p[19] * su * v + p[20] * su * r \
        + p[21] * w * pr + p[22] * pr * q + p[23] * uu * delta_r
    fz += p[24] * w * abs(w) + p[25] * q * abs(q) + p[26] * su * w + p[27] * su * q \
        + p[28] * v * pr + p[29] * r * pr + p[30] * uu * delta_s
    mk += p[31] * pr * abs(pr) + p[32] / p[33] * thrust
    mm += p[34] * w * abs(w) + p[35] * q * abs(q) + p[36] * su * w + p[37] * su * q \
        + p[38] * v * pr + p[39] * r * pr + p[40] * uu * delta_s
    mn += p[41] * v * abs(v) + p[42] * r * abs(r) + p[43] * su * v + p[44] * su * r \
        + p[45] * w * pr + p[46] * pr * q + p[47] * uu * delta_r + u[1]
    for i in range(6):
        out[i] = _row(p, _MINV + 6 * i, fx, fy, fz, mk, mm, mn)
    # ZYX Euler kinematics.
    cp, sp = np.cos(psi), np.sin(psi)
    out[6] = cp * ct_ * su + (cp * st * sf - sp * cf) * v + (cp * st * cf + sp * sf) * w
    out[7] = sp * ct_ * su + (sp * st * sf + cp * cf) * v + (sp * st * cf - cp * sf) * w
    out[8] = -st * su + ct_ * sf * v + ct_ * cf * w
    out[9] = pr + (sf * q + cf * r) * st / ct_
    out[10] = cf * q - sf * r
    out[11] = (sf * q + cf * r) / ct_
    out[12] = e_z
    out[13] = e_u


@njit(error_model="numpy")
def hand_output(t, x, u, p, out):
    for k in range(12):  # psi, theta, phi, z, y, x, r, q, p, w, v, u
        out[k] = x[11 - k]
    psi_d, delta_r, s, e1, delta_s, e_z, thrust, e_u = _hand_commands(x, u, p)
    out[12], out[13], out[14], out[15] = psi_d, delta_r, s, e1
    out[16], out[17], out[18], out[19] = delta_s, e_z, thrust, e_u


def hand_kernel():
    """The hand-written loop through the kernel's integrator, called as a CompiledLoop."""
    run = kernel_module._integrator(hand_update, hand_output, njit, "bench_loops_hand")
    traced = TracedBlock("hand", HAND_PARAMS, "(written by hand: hand_update, hand_output)",
                         len(STATES), len(INPUTS), len(OUTPUTS))
    return kernel_module.CompiledLoop(traced, run, None)


# -- the runs ------------------------------------------------------------------------------
def draw(loop, n, seed=2026):
    """Parameters by name of `n` runs (every name any kernel here reads), and x0 (n, 14)."""
    factors = np.random.default_rng(seed).uniform(1 - BOX, 1 + BOX, (n, len(SCALED)))
    values = {k: np.full(n, float(v)) for k, v in loop.params.items()}
    for j, name in enumerate(SCALED):
        values[name] = values[name] * factors[:, j]
    inverse = np.array([inverse_of({k: float(values[k][i]) for k in MASS_FIELDS})
                        for i in range(n)])  # once per run, outside the kernel
    values |= dict(zip(INVERSE, inverse.T, strict=True))
    # The trim, 5 m east of the line, the integrals where the laws give the trim's stern
    # plane and thrust (no transient of their own).
    trim = dict(zip(remus6dof_module.STATES, TRIM.states, strict=True))
    delta_s, thrust = TRIM.inputs[1], TRIM.inputs[2]
    gains = loop.params
    z_int = (gains["k_theta"] * trim["theta"] + gains["k_q"] * trim["q"] - delta_s) \
        / gains["ki_z"]
    u_int = (-_DRAG * U_TRIM * abs(U_TRIM) - thrust) / gains["ki_u"]
    x0 = np.tile(np.concatenate([TRIM.states, [z_int, u_int]]), (n, 1))
    x0[:, remus6dof_module.STATES.index("y")] = Y0
    return values, x0


def run(kernel, times, values, x0):
    """`kernel`.run on the runs: its parameters stacked in its own order; u_d the trim's."""
    params = np.stack([values[k] for k in kernel.traced.params], axis=1)
    c = np.zeros((x0.shape[0], len(INPUTS)))
    c[:, INPUTS.index("u_d")] = U_TRIM
    return kernel.run(times, x0, params, (c, c * 0, c * 0), **TOL)


def batch(times, values, x0):
    """simulate_batch, compiled, of the loop as it comes: the plant and the four controllers."""
    return simulate_batch(times, {k: values[k] for k in SCALED}, plant=PLANT,
                          controller=compose(controllers(), name="autopilots"), x0=x0,
                          inputs={"u_d": U_TRIM}, engine="compiled", **TOL)


def cpu(function, *args):
    """CPU time [s] of one call, and its value."""
    start = time.process_time()
    value = function(*args)
    return time.process_time() - start, value


def relative(a, b):
    """max |a - b| over runs, signals and times, in units of each signal's largest |b| in a run."""
    scale = np.maximum(np.abs(b).max(axis=2, keepdims=True), TOL["atol"])
    return float((np.abs(a - b) / scale).max())


# -- the paper's SMC loop, before and after the rule of many blocks ------------------------
#: Run by `python -c` in a fresh process that imports the tree `argv[1]`: bench_batch's
#: simulate_batch call on the paper's SMC loop, both engines, and the compiled kernel of
#: that loop alone (``compile_loop(batch_loop()[0]).run``, the same runs); the CPU time per
#: run of each (minimum of `argv[2]` calls each, interleaved, after one call that compiles
#: or loads), and a digest of the loop's traced code.
SMC_CODE = r"""
import hashlib, json, sys, time
import numpy as np
import auv_control
from auv_control import SteeringParameters, compile_loop, simulate_batch, trace_block
from auv_control.simulation.batch import batch_loop
tree, repeats = sys.argv[1], int(sys.argv[2])
assert auv_control.__file__.startswith(tree), (auv_control.__file__, tree)
model = SteeringParameters.paper().as_dict()
names = [k for k in SteeringParameters.fields() if k != "u0"]
n = 1000
factors = np.random.default_rng(2026).uniform(0.8, 1.2, (n, len(names)))
plants = {k: model[k] * factors[:, j] for j, k in enumerate(names)}
times = np.linspace(0.0, 20.0, 401)
loop = batch_loop()[0]
kernel = compile_loop(loop)
values = {k: np.full(n, float(loop.params[k])) for k in kernel.traced.params} | plants
params = np.stack([values[k] for k in kernel.traced.params], axis=1)
x0 = np.zeros((n, 3))
x0[:, 2] = 1.0
zero = np.zeros((n, len(loop.inputs)))
calls = {
    "compiled": lambda: simulate_batch(times, plants, x0=[0.0, 0.0, 1.0], engine="compiled",
                                       rtol=1e-7, atol=1e-9),
    "numpy": lambda: simulate_batch(times, plants, x0=[0.0, 0.0, 1.0], engine="numpy",
                                    rtol=1e-7, atol=1e-9),
    "kernel": lambda: kernel.run(times, x0, params, (zero, zero, zero), rtol=1e-7, atol=1e-9),
}
best = dict.fromkeys(calls, np.inf)
for call in calls.values():
    call()
for _ in range(repeats):
    for name, call in calls.items():
        start = time.process_time()
        call()
        best[name] = min(best[name], (time.process_time() - start) / n)
best["trace"] = hashlib.sha256(trace_block(loop).source.encode()).hexdigest()[:12]
print(json.dumps(best))
"""


def smc_times(tree, repeats, cache):
    """CPU time per run of both engines in a fresh process importing `tree`."""
    env = dict(os.environ, PYTHONPATH=str(tree), AUV_CONTROL_CACHE=str(cache))
    done = subprocess.run([sys.executable, "-c", SMC_CODE, str(tree), str(repeats)], env=env,
                          check=True, capture_output=True, text=True, cwd=tempfile.gettempdir())
    return json.loads(done.stdout.splitlines()[-1])


def commit_of(tree):
    """The commit a checkout (or git worktree) at `tree` has checked out, read from its files."""
    try:
        git = Path(tree) / ".git"
        if git.is_file():  # a worktree: 'gitdir: <dir>'
            git = Path(git.read_text().split(":", 1)[1].strip())
        head = (git / "HEAD").read_text().strip()
        if head.startswith("ref:"):
            head = (git / head.split(None, 1)[1]).read_text().strip()
        return head[:7]
    except (OSError, IndexError):
        return "unknown commit"


def compare_base(print, base, pairs, repeats):
    """The paired A/B comparison of the paper's SMC loop: this checkout (A) against `base`."""
    with tempfile.TemporaryDirectory() as cache:
        for tree in (ROOT, base):  # a warm-up pair: compiles each tree's kernel into `cache`
            smc_times(tree, 1, cache)
        a, b = [], []
        for _ in range(pairs):
            a.append(smc_times(ROOT, repeats, cache))
            b.append(smc_times(base, repeats, cache))
    print()
    print(f"The rule of many blocks and the single-command loops: the paper's SMC loop in "
          f"bench_batch's call (N = 1000, 20 s, 401 output times), this checkout (A) against "
          f"{commit_of(base)}, before the rule (B)")
    print(f"  fresh processes A B A B ..., {pairs} pairs after a warm-up pair; each its own CPU "
          f"time per run, min of {repeats} calls (compile / cache load excluded); A/B pair by "
          "pair")
    head = (f"  {'':<36} {'A ms/run':>9} {'B ms/run':>9} {'A/B median':>10} {'min':>6} "
            f"{'max':>6}  verdict")
    print(head)
    print("  " + "-" * (len(head) - 2))
    labels = {"compiled": "simulate_batch(engine=compiled)",
              "numpy": "simulate_batch(engine=numpy)",
              "kernel": "its compiled kernel alone, .run"}
    measurable = {}
    for key, label in labels.items():
        ratios = np.array([x[key] / y[key] for x, y in zip(a, b, strict=True)])
        measurable[key] = not ratios.min() <= 1.0 <= ratios.max()
        verdict = ("1 outside the pairs' range: measurable" if measurable[key]
                   else "1 within the pairs' range: nothing measurable")
        print(f"  {label:<36} {1e3 * np.median([x[key] for x in a]):9.4f} "
              f"{1e3 * np.median([y[key] for y in b]):9.4f} {np.median(ratios):10.3f} "
              f"{ratios.min():6.3f} {ratios.max():6.3f}  {verdict}")
    same = {x["trace"] for x in a} == {y["trace"] for y in b}
    print(f"  the loop's traced code (trace_block): {'the same' if same else 'DIFFERENT'} in A "
          f"and B (sha256 {a[0]['trace']}" + ("" if same else f" and {b[0]['trace']}") + ")"
          + ("; so what the kernel row measures is the kernel's own (its integrator and "
             "inputs), not the loop the rule composes" if same and measurable["kernel"] else ""))


# -- the sampled (hybrid) loop: numpy against compiled -----------------------------------
SAMPLED_GOALS = {"6dof": 10.0, "smc": 1.0}  # [s], the compiled engine's goals
SAMPLED_RELATIVE = 1e-7


def sampled_cases(quick):
    """name -> (label, horizon [s], simulate_sampled's arguments without engine)."""
    limit = PLANT.params["delta_max"]
    actuators = [rudder_actuator(name="rudder", input="delta_c", output="delta_r",
                                 max_angle=limit),
                 rudder_actuator(name="stern", input="delta_s_c", output="delta_s",
                                 max_angle=limit),
                 thrust_actuator()]
    autopilots = [ismc_controller(RemusParameters.prestero(), u0=U_TRIM, a1=0.3, a2=0.02,
                                  beta=0.1, eps=0.05, max_angle=limit),
                  remus6dof_depth_controller(), remus6dof_speed_controller()]
    six = 5.0 if quick else 600.0
    smc = 1.0 if quick else 20.0
    return {
        "6dof": (f"6-DOF, ISMC + depth + speed, 3 actuators, 20 Hz, {six:g} s", six,
                 dict(plant=PLANT, controller=autopilots, actuator=actuators,
                      T=np.linspace(0.0, six, round(six / 0.05) + 1), period=0.05,
                      inputs={"psi_d": 0.3, "z_d": 2.0, "u_d": U_TRIM})),
        "smc": (f"paper's steering plant, SMC, 1 kHz, {smc:g} s", smc,
                dict(plant=steering_plant(), controller=smc_controller(),
                     T=np.linspace(0.0, smc, round(smc / 0.01) + 1), period=1e-3,
                     x0=[0.0, 0.0, 1.0])),
    }


def sampled_section(print, check, quick, repeats):
    """Time (unless `quick`) and check the sampled loops, numpy against compiled."""
    print()
    print("The sampled (hybrid) loop: simulate_sampled, engine='numpy' (solve_ivp per sample "
          "interval) vs 'compiled'")
    results = {}
    for name, (label, _, kwargs) in sampled_cases(quick).items():
        previous = os.environ.get("AUV_CONTROL_CACHE")
        with tempfile.TemporaryDirectory() as fresh:  # the first call compiles, timed apart
            os.environ["AUV_CONTROL_CACHE"] = fresh
            try:
                first, compiled = cpu(functools.partial(simulate_sampled, engine="compiled",
                                                        **kwargs))
            finally:
                if previous is None:
                    del os.environ["AUV_CONTROL_CACHE"]
                else:
                    os.environ["AUV_CONTROL_CACHE"] = previous
        warm = min(cpu(functools.partial(simulate_sampled, engine="compiled", **kwargs))[0]
                   for _ in range(1 if quick else repeats))
        spent, numpy_result = cpu(functools.partial(simulate_sampled, engine="numpy",
                                                    **kwargs))
        results[name] = (label, first, warm, spent, compiled, numpy_result)
    if not quick:
        head = f"  {'':<58} {'numpy s':>8} {'compiled s':>10} {'first s':>8} {'x':>6}  goal"
        print(head)
        print("  " + "-" * (len(head) - 2))
        for name, (label, first, warm, spent, _, _) in results.items():
            goal = SAMPLED_GOALS[name]
            print(f"  {label:<58} {spent:8.2f} {warm:10.3f} {first:8.1f} {spent / warm:6.0f}  "
                  f"compiled <= {goal:g} s: {'met' if warm <= goal else 'NOT met'}")
        print("  (CPU seconds; compiled: best of the calls after the first, the cache warm; "
              "first: the call that compiled the loop, into an empty cache)")
    print("  agreement, compiled vs numpy (units of each signal's largest magnitude):")
    for name, (label, _, _, _, compiled, reference) in results.items():
        for what in ("states", "outputs"):
            a, b = getattr(compiled, what), getattr(reference, what)
            check(f"{label.split(',')[0]}, {name}: {what}", relative(a[None], b[None]),
                  SAMPLED_RELATIVE)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=1000, help="runs N (default 1000)")
    parser.add_argument("--repeats", type=int, default=5,
                        help="timed calls of each kernel, interleaved (default 5)")
    parser.add_argument("--compare-base", metavar="PATH", default=None,
                        help="a checkout of the commit before the rule of many blocks: time the "
                             "paper's SMC loop against it, in pairs of fresh processes")
    parser.add_argument("--pairs", type=int, default=10,
                        help="process pairs of the comparison (default 10)")
    parser.add_argument("--quick", action="store_true",
                        help="agreement checks only, 8 runs, no speed figures (CI)")
    parser.add_argument("--out", default=None, help="also write the output to this file")
    args = parser.parse_args()
    quick = args.quick
    n = 8 if quick else args.runs
    times = np.linspace(0.0, HORIZON, round(HORIZON / SAMPLE) + 1)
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
    print(f"RK45, rtol {TOL['rtol']:g}, atol {TOL['atol']:g}; {HORIZON:g} s from the trim "
          f"({U_TRIM:.3f} m/s), y(0) = {Y0:g} m off the line, {times.size} output times; "
          f"{' and '.join(SCALED)} uniform in +-{100 * BOX:g} % per run"
          + ("; --quick: agreement only, no speed figures" if quick else ""))

    loop, given_loop = loops()
    if (loop.states, loop.inputs, loop.outputs) != (STATES, INPUTS, OUTPUTS):
        raise RuntimeError(f"the loop's signals changed: {loop.states}, {loop.inputs}, "
                           f"{loop.outputs}")
    values, x0 = draw(given_loop, n)
    kernels = {
        "hand": hand_kernel(),
        "traced": compile_loop(loop),
        "given": compile_loop(given_loop),
    }
    rows = {
        "hand": "hand-written, M^-1 given (36 params, once per run)",
        "traced": "compiled loop as it comes, M^-1 in every RHS",
        "given": "compiled loop, M^-1 given as the hand-written",
        "batch": "simulate_batch(engine=compiled), as it comes",
    }
    calls = {name: functools.partial(run, k, times, values, x0) for name, k in kernels.items()}
    calls["batch"] = functools.partial(batch, times, values, x0)
    for call in calls.values():  # warm-up: every compile and first call outside the timing
        call()
    best = dict.fromkeys(calls, np.inf)
    results = {}
    for _ in range(1 if quick else args.repeats):  # interleaved: load changes hit all alike
        for name, call in calls.items():
            spent, results[name] = cpu(call)
            best[name] = min(best[name], spent)

    nfev = {name: results[name][2] for name in kernels}
    if not quick:
        t_ref = best["hand"] / n
        print()
        print(f"Goal: a loop of many blocks in the compiled engine <= {GOAL:g}x a hand-written "
              f"numba kernel of the same equations (per run, N >= 1,000, one core)")
        print(f"  the loop: {len(loop.states)} states, {len(loop.params)} parameters, "
              f"{len(loop.outputs)} outputs; guidance (line of sight, Delta = {DELTA:g} m), "
              "heading SMC, depth PID, speed PI on Prestero's 6-DOF")
        head = (f"  {'':<52} {'N':>5} {'ms/run':>8} {'RHS/run':>8} {'ns/RHS':>7} "
                f"{'/ hand':>7}  goal")
        print(head)
        print("  " + "-" * (len(head) - 2))
        for name, label in rows.items():
            per_run = best[name] / n
            evals = float((nfev[name] if name in nfev else nfev["traced"]).mean())
            ratio = per_run / t_ref
            goal = ("(reference)" if name == "hand" else
                    f"<= {GOAL:g}: {'met' if ratio <= GOAL else 'NOT met'}")
            print(f"  {label:<52} {n:5d} {1e3 * per_run:8.4f} {evals:8.0f} "
                  f"{1e9 * per_run / evals:7.1f} {ratio:7.2f}  {goal}")
        print("  (ns/RHS: the run's whole cost, integrator and output times included, per "
              "right-hand-side evaluation)")

    if args.compare_base and not quick:
        compare_base(print, Path(args.compare_base).resolve(), args.pairs, args.repeats)

    sampled_section(print, check, quick, args.repeats)

    # -- agreement ------------------------------------------------------------------------
    print()
    print(f"Agreement ({n} runs; max |difference| over runs, signals and times, in units of "
          "each signal's largest magnitude in its run)")
    s_hand, y_hand = results["hand"][:2]
    for name in ("traced", "given"):
        s, y, evals, status = results[name][:4]
        same = np.array_equal(nfev["hand"], evals)
        check(f"hand-written vs {name}: states", relative(s_hand, s), RELATIVE,
              f"  (RHS evaluations {'equal' if same else 'DIFFER'})",
              also=same and not status.any())
        check(f"hand-written vs {name}: outputs", relative(y_hand, y), RELATIVE)
    same = np.array_equal(nfev["traced"], nfev["given"])
    check("M^-1 given vs in every RHS (compiled): states",
          relative(results["given"][0], results["traced"][0]), RELATIVE,
          f"  (RHS evaluations {'equal' if same else 'DIFFER'})", also=same)
    res = results["batch"]
    check("simulate_batch vs compile_loop(loop).run: states",
          relative(res.states, results["traced"][0]), RELATIVE,
          f"  (engine {res.engine})", also=res.engine == "compiled")
    print()
    print("all checks passed" if not failures else f"FAILED: {', '.join(failures)}")
    report.write(args.out)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
