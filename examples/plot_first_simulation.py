"""
First simulation and first Bode plot
====================================

Build the paper's steering plant and the (corrected) sliding mode
controller, join them, turn the vehicle from ``psi = 1 rad`` to
``psi_d = 0`` and plot what happens; then linearise the loop at rest and draw
its Bode plot beside the closed form derived on the :doc:`theory <../theory>`
page.
"""

# %%
# Build and simulate
# ------------------
# :func:`~auv_control.steering_plant` is eq. (18) with Table II's
# coefficients (:meth:`~auv_control.SteeringParameters.paper`);
# :func:`~auv_control.smc_controller` is the corrected law (14) with
# ``a1 = 1``, ``beta = 20``, ``eps = 0.5``. :func:`~auv_control.simulate`
# returns a python-control ``TimeResponseData`` indexed by signal name.

import control as ct
import matplotlib.pyplot as plt
import numpy as np

from auv_control import closed_loop, linearize, simulate, smc_controller, steering_plant

a1, beta, eps = 1.0, 20.0, 0.5
loop = closed_loop(steering_plant(), smc_controller(a1=a1, beta=beta, eps=eps))
resp = simulate(loop, np.linspace(0.0, 10.0, 1001), psi_d=0.0, x0={"psi": 1.0})
t = resp.time
print(f"psi(10 s) = {resp.outputs['psi'][-1]:.2e} rad")
print(f"largest |tau| on the output grid (every 0.01 s) = "
      f"{np.max(np.abs(resp.outputs['tau'])):.1f} N·m")

# %%
# Inside the boundary layer ``|S| < eps`` the nominal loop obeys
# ``S' = -(beta/eps) S`` and then ``e1' = -a1 e1``: the dashed line is the
# closed form ``e1(t) = e1(t_b) exp(-a1 (t - t_b))`` from the first time
# ``t_b`` at which the loop is well inside the layer.

fig, axes = plt.subplots(2, 2, figsize=(9, 6), sharex=True, layout="constrained")
ax = axes[0, 0]
ax.plot(t, resp.outputs["psi"], label="simulated")
inside = np.flatnonzero(np.abs(resp.outputs["s"]) < 1e-3 * eps)[0]
t_b, e_b = t[inside], resp.outputs["e1"][inside]
ax.plot(t[inside:], e_b * np.exp(-a1 * (t[inside:] - t_b)), "k--",
        label=r"$e_1(t_b)\,e^{-a_1 (t - t_b)}$")
ax.set_ylabel("heading ψ [rad]")
ax.legend()
axes[0, 1].plot(t, resp.outputs["r"], label="yaw rate r")
axes[0, 1].plot(t, resp.outputs["v"], label="sway velocity v")
axes[0, 1].set_ylabel("r [rad/s], v [m/s]")
axes[0, 1].legend()
axes[1, 0].plot(t, resp.outputs["tau"], color="C2", label="yaw moment τ")
axes[1, 0].set_ylabel("τ [N·m]")
axes[1, 0].legend()
axes[1, 1].plot(t, resp.outputs["s"], color="C3", label="sliding variable S")
axes[1, 1].axhspan(-eps, eps, color="C3", alpha=0.15, label="boundary layer |S| < ε")
axes[1, 1].set_ylabel("S [rad/s]")
axes[1, 1].legend()
for ax in axes[1]:
    ax.set_xlabel("time t [s]")
for ax in axes.flat:
    ax.grid(True, alpha=0.3)
fig.suptitle("SMC, paper preset, ψ(0) = 1 rad → ψ_d = 0")

# %%
# Linearise and draw the Bode plot
# --------------------------------
# :func:`~auv_control.linearize` finds the operating point (here the rest
# state at ``psi_d = 0``) and calls ``control.linearize`` with
# ``copy_names=True``, so the channel from ``psi_d`` to ``psi`` is picked by
# name. At rest the sliding
# variable is inside the layer, the law is linear there and cancels the
# nominal ``f(v, r)`` exactly, so the heading channel is
# ``a1 (beta/eps) / ((s + a1)(s + beta/eps))``; the sway mode
# ``Y_v/(m - Y_vdot)`` does not reach ``psi``.

lin = linearize(loop, psi_d=0.0)
print("poles:", np.sort(lin.poles().real))
heading = lin["psi", "psi_d"]
omega = np.logspace(-2, 3, 400)
cplt = ct.bode_plot(heading, omega, label="linearised loop")
k = beta / eps
closed_form = a1 * k / ((1j * omega + a1) * (1j * omega + k))
mag_ax, phase_ax = cplt.axes[0, 0], cplt.axes[1, 0]
mag_ax.loglog(omega, np.abs(closed_form), "k--", label="closed form")
phase_ax.semilogx(omega, np.degrees(np.angle(closed_form)), "k--")
mag_ax.set_ylabel("|ψ/ψ_d|")
phase_ax.set_ylabel("phase [deg]")
phase_ax.set_xlabel("frequency ω [rad/s]")
mag_ax.legend()
cplt.figure.set_size_inches(7, 5.5)
cplt.set_plot_title("SMC heading loop ψ_d → ψ, linearised at rest")
