"""
Splicing a rudder lag or a delay into the loop, and what it does to the margins
===============================================================================

The heading loop of :func:`~auv_control.closed_loop` is an ordinary
python-control interconnection, so another block goes into it with
``control.interconnect``: here a first-order rudder (actuator) lag and a
transport delay by Padé approximation, both between the controller's
moment command and the vehicle. :func:`~auv_control.loop_transfer` breaks the
new loop at the command and :func:`~auv_control.margins` shows what each block
costs; a nonlinear simulation checks the delay margin's prediction, and the
boundary-layer study shows how ``beta / eps`` trades speed for delay margin.
"""

# %%
# The loop as the paper has it
# ----------------------------
# Broken at the plant input, linearised at rest (inside the boundary layer):
# gain crossover near ``beta/eps = 40`` rad/s, no phase crossover, and a
# delay margin of about 59 ms.

import control as ct
import matplotlib.pyplot as plt
import numpy as np

from auv_control import (
    boundary_layer_plot,
    boundary_layer_study,
    closed_loop,
    loop_transfer,
    margins,
    simulate,
    smc_controller,
    steering_plant,
)

plant = steering_plant()
smc = smc_controller(a1=1.0, beta=20.0, eps=0.5)
L0 = loop_transfer(plant, smc)
m0 = margins(L0)
print(f"paper loop: PM = {m0.phase_margin:.1f} deg at {m0.gain_crossover:.1f} rad/s, "
      f"GM = {m0.gain_margin}, delay margin = {1e3 * m0.delay_margin:.1f} ms")


# %%
# Splicing a block between the controller and the vehicle
# -------------------------------------------------------
# A block with input ``tau_c`` (the command) and output ``tau`` (the moment on
# the hull) is joined to the plant; the result has the plant's signal names
# (inputs ``tau, d``, outputs ``v, r, psi``), so every function of the package
# takes it in place of the plant.


def spliced(block):
    """The plant behind `block` (input ``tau_c``, output ``tau``), as a new plant."""
    return ct.interconnect(
        [block, plant], connections=[["auv.tau", f"{block.name}.tau"]],
        inplist=[f"{block.name}.tau_c", "auv.d"], inputs=["tau", "d"],
        outlist=["auv.v", "auv.r", "auv.psi"], outputs=["v", "r", "psi"],
        name=f"auv_{block.name}",
    )


def rudder(T_r):
    """First-order rudder lag 1 / (T_r s + 1), T_r in seconds."""
    return ct.tf2ss([1.0], [T_r, 1.0], inputs="tau_c", outputs="tau", name="rudder")


def delay(seconds, order=2):
    """Transport delay exp(-seconds s) by a Padé approximation."""
    num, den = ct.pade(seconds, order)
    return ct.tf2ss(num, den, inputs="tau_c", outputs="tau", name="delay")


print(f"{'block':<22}{'PM [deg]':>10}{'w_gc [rad/s]':>14}{'DM [ms]':>10}{'Ms':>7}  stable")
loops = {"paper (no block)": L0}
for T_r in (0.02, 0.1):
    loops[f"rudder lag {T_r:g} s"] = loop_transfer(spliced(rudder(T_r)), smc)
for fraction in (0.5, 1.2):
    loops[f"delay {fraction:g} x DM"] = loop_transfer(
        spliced(delay(fraction * m0.delay_margin)), smc)
for label, L in loops.items():
    m = margins(L)
    print(f"{label:<22}{m.phase_margin:>10.1f}{m.gain_crossover:>14.2f}"
          f"{1e3 * m.delay_margin:>10.1f}{m.peak_sensitivity:>7.2f}  {m.closed_loop_stable}")

# %%
# A lag costs phase but never destabilises this loop (``L`` stays above
# -180°, so the gain margin stays infinite); a delay longer than the delay
# margin does: with 1.2 times the margin the phase margin is negative and the
# closed loop has two unstable poles. python-control draws the loops on one
# Bode plot (the dots mark each gain crossover, where the phase margin is read):

plt.figure(figsize=(8, 7))
cp = ct.bode_plot(ct.frequency_response(list(loops.values()), np.logspace(-1, 3, 400)),
                  label=list(loops), title="Loop broken at the moment command")
for line, L in zip(cp.lines[0, 0], loops.values(), strict=True):
    m = margins(L)
    phase = np.degrees(np.angle(complex(L(1j * m.gain_crossover))))
    phase -= 360.0 * (phase > 0)
    cp.axes[0, 0].plot(m.gain_crossover, 1.0, "o", color=line.get_color())
    cp.axes[1, 0].plot(m.gain_crossover, phase, "o", color=line.get_color())
cp.axes[0, 0].axhline(1.0, color="k", linestyle=":", linewidth=1)
cp.axes[1, 0].axhline(-180.0, color="k", linestyle=":", linewidth=1)
cp.axes[0, 0].set_ylabel("|L| [-]")
cp.axes[1, 0].set_ylabel("phase of L [deg]")
cp.axes[1, 0].set_xlabel("frequency [rad/s]")

# %%
# The nonlinear loop agrees
# -------------------------
# A 0.1 rad heading step with the delay at 0.7 and at 1.3 times the delay
# margin: below the margin the heading settles; above it the loop oscillates
# and the sliding variable leaves the boundary layer (``|S| > eps``), where
# the law saturates and the linear analysis stops applying.

T = np.linspace(0.0, 1.5, 151)
fig, axes = plt.subplots(2, 1, sharex=True, figsize=(8, 6), layout="constrained")
for fraction in (0.7, 1.3):
    loop = closed_loop(spliced(delay(fraction * m0.delay_margin)), smc)
    resp = simulate(loop, T, psi_d=0.1, rtol=1e-5, atol=1e-7)
    label = f"delay {fraction:g} x DM = {1e3 * fraction * m0.delay_margin:.0f} ms"
    axes[0].plot(resp.time, resp.outputs["psi"], label=label)
    axes[1].plot(resp.time, resp.outputs["s"], label=label)
axes[0].axhline(0.1, color="k", linestyle=":", label=r"$\psi_d$ = 0.1 rad")
axes[0].set_ylabel(r"heading $\psi$ [rad]")
axes[1].axhspan(-smc.params["eps"], smc.params["eps"], color="C2", alpha=0.15,
                label=r"boundary layer $|S| < \varepsilon$")
axes[1].set_ylabel("sliding variable S [rad/s]")
axes[1].set_xlabel("time [s]")
for ax, where in zip(axes, ("lower right", "upper left"), strict=True):
    ax.grid(alpha=0.3)
    ax.legend(loc=where, fontsize="small")
axes[0].set_title("Nonlinear SMC loop with a Padé delay before the vehicle")

# %%
# How the boundary layer sets the margins
# ---------------------------------------
# Inside the layer the SMC is linear with the gain ``beta / eps`` on ``S``:
# the loop crosses over near ``beta / eps`` and its delay margin falls as
# ``1 / (beta / eps)``, while the heading bandwidth stays near ``a1``. A
# rudder or sensor that adds a few tens of milliseconds therefore bounds how
# thin the boundary layer may be made.

rows = boundary_layer_study(eps_values=(0.1, 0.25, 0.5, 1.0, 2.0, 5.0),
                            a1_values=(0.5, 1.0))
fig = boundary_layer_plot(rows)
print(f"{'eps':>5}{'a1':>5}{'beta/eps':>10}{'PM [deg]':>10}{'DM [ms]':>9}")
for row in rows:
    print(f"{row['eps']:>5g}{row['a1']:>5g}{row['layer_gain']:>10g}"
          f"{row['phase_margin']:>10.1f}{1e3 * row['delay_margin']:>9.1f}")

plt.show()
