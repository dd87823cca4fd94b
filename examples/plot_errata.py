"""
The printed control law fails, the corrected one tracks
=======================================================

The paper prints its sliding mode law (14) with the whole bracket, the
hydrodynamic moment ``f(v, r)`` included, multiplied by the yaw inertia
``I_z - N_rdot``, and with ``+beta`` in front of the switching term. Both are
errors (see :doc:`../errata`). This example runs the paper's case
(Table II, ``a1 = 1``, ``psi(0) = 1 rad``, ``psi_d = 0``) with three variants
of :func:`~auv_control.sliding_mode_law`, selected by the ``law`` argument of
:func:`~auv_control.smc_controller`:

- ``'corrected'``: the law that the Lyapunov step (16) needs;
- ``'printed'``: (14) exactly as printed;
- ``'sign-fixed'``: (14) with only the sign of the switching term mended.
"""

# %%
# Simulate the three laws
# -----------------------

import matplotlib.pyplot as plt
import numpy as np
from scipy.optimize import brentq

from auv_control import (
    SimulationError,
    SteeringParameters,
    closed_loop,
    simulate,
    sliding_mode_law,
    smc_controller,
    steering_plant,
    sway_force,
    yaw_moment,
)

T = np.linspace(0.0, 20.0, 1001)


def loop(law):
    """The paper's loop with the given variant of the law."""
    return closed_loop(steering_plant(), smc_controller(a1=1.0, beta=20.0, eps=0.5, law=law))


corrected = simulate(loop("corrected"), T, psi_d=0.0, x0={"psi": 1.0})
printed = simulate(loop("printed"), T, psi_d=0.0, x0={"psi": 1.0})
print(f"corrected: psi(20 s) = {corrected.outputs['psi'][-1]:.2e} rad")
print(f"printed:   psi(20 s) = {printed.outputs['psi'][-1]:.2f} rad")

# %%
# The sign-fixed law does not get far: the integration breaks down and
# :func:`~auv_control.simulate` raises :class:`~auv_control.SimulationError`,
# which carries the time and state where it happened.

try:
    simulate(loop("sign-fixed"), T, psi_d=0.0, x0={"psi": 1.0})
except SimulationError as exc:
    failure = exc
    print("sign-fixed:", exc)
    print(f"  state at t = {exc.time:.3f} s:",
          {name: f"{value:.3g}" for name, value in exc.state.items()})

# Its trajectory up to just before the failure:
t_fail = failure.time
sign_fixed = simulate(loop("sign-fixed"), np.linspace(0.0, 0.9 * t_fail, 200),
                      psi_d=0.0, x0={"psi": 1.0})

# %%
# Why the printed law turns for ever
# ----------------------------------
# ``+beta`` drives ``S`` away from zero, so ``S`` leaves the boundary layer
# and the switching term saturates at ``+beta``; multiplying ``f`` by
# ``I_z - N_rdot = 8.35`` feeds the hydrodynamic moment back with the wrong
# gain instead of cancelling it. What is left is a constant moment that holds
# the vehicle in a steady turn. In that turn ``v' = 0`` fixes ``v`` in
# proportion to ``r`` and ``r' = 0`` balances the moments: the yaw rate
# ``r*`` is the root of ``f(v, r) + tau_printed(v, r) = 0``, found here with
# the package's own functions (nothing re-typed), and the heading grows as
# ``r* t``.

p = SteeringParameters.paper().as_dict()


def sway_at_rest(r):
    """Sway velocity with v' = 0 at yaw rate r (the sway force is linear in v)."""
    return -sway_force(0.0, r, p) / sway_force(1.0, 0.0, p)


def yaw_balance(r):
    """Net yaw moment in a steady turn under the printed law, S saturated (> eps)."""
    v = sway_at_rest(r)
    tau, s, _ = sliding_mode_law(0.0, 0.0, 0.0, v, r, 100.0, 0.0, p, 1.0, 0.0, 20.0, 0.5,
                                 law="printed")
    assert s > 0.5
    return yaw_moment(v, r, p) + tau


r_star = brentq(yaw_balance, 0.1, 2.0)
late = T >= 5.0
slope = np.polyfit(T[late], printed.outputs["psi"][late], 1)[0]
print(f"steady turn: r* = {r_star:.4f} rad/s; simulated dpsi/dt after 5 s = {slope:.4f} rad/s")

fig, axes = plt.subplots(2, 2, figsize=(10, 6.5), layout="constrained")
ax = axes[0, 0]
ax.plot(T, corrected.outputs["psi"], label="corrected")
ax.plot(T, printed.outputs["psi"], label="printed (14)")
ax.set_ylabel("heading ψ [rad]")
ax.set_title("heading")
ax = axes[0, 1]
ax.plot(T, corrected.outputs["r"], label="corrected")
ax.plot(T, printed.outputs["r"], label="printed (14)")
ax.axhline(r_star, color="k", ls="--", lw=1, label=f"steady turn r* = {r_star:.3f} rad/s")
ax.set_ylim(-1.2, 2.0)
ax.set_ylabel("yaw rate r [rad/s]")
peak = printed.outputs["r"].max()
ax.set_title(f"yaw rate (printed law's first spike, {peak:.0f} rad/s, clipped)")
ax = axes[1, 0]
first = T <= 2.0
ax.plot(T[first], corrected.outputs["tau"][first], label="corrected")
ax.plot(T[first], printed.outputs["tau"][first], label="printed (14)")
ax.set_yscale("symlog", linthresh=10.0)
ax.set_ylabel("yaw moment τ [N·m] (symlog)")
ax.set_title("control, first 2 s")
ax = axes[1, 1]
ax.semilogy(sign_fixed.time, np.abs(sign_fixed.outputs["r"]), color="C3",
            label="sign-fixed: |r|")
ax.axvline(t_fail, color="k", ls=":", label=f"SimulationError at t = {t_fail:.3f} s")
ax.set_ylabel("|yaw rate r| [rad/s]")
ax.set_title("sign-fixed law, until it fails")
for ax in axes.flat:
    ax.set_xlabel("time t [s]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
fig.suptitle("SMC on the paper's case: corrected vs printed vs sign-fixed law (14)")

# %%
# The sign-fixed law fails faster still: with ``f`` scaled by
# ``I_z - N_rdot``, the net yaw moment is ``(1 - (I_z - N_rdot)) f``, which
# turns the yaw damping ``(N_r + Y_rdot u0) r`` into anti-damping. Once the
# switching term saturates, ``r`` grows at the rate
# ``(I_z - N_rdot - 1) |N_r + Y_rdot u0| / (I_z - N_rdot) - a1``, about 65
# per second, and the quadratic term ``(Y_vdot - X_udot) v r`` makes it
# escape in finite time.
# The corrected law cancels ``f`` and gives ``S' = -beta sat(S/eps)``: the
# closed forms behind it are derived on the :doc:`../theory` page.
