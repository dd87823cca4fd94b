"""
SMC, ISMC, super-twisting, PID and LQR compared, continuous and sampled
=======================================================================

Every controller of the package on the same scenarios, tuned as the
comparison guide says (the same first moment for the SMC, super-twisting,
PID and LQR, and the SMC's surface slope), run alike and measured alike:
continuous through :func:`simulate_batch` (adaptive RK45), and sampled
through :func:`simulate_sampled_batch` (the moment computed at the samples
and held), with the explicit and the implicit discretisation at each period.
The super-twisting switches (``z' = -k2 sgn S``), so it has no continuous
run: its continuous case is the implicit law sampled fast. This is what
``auv-control compare`` runs; every number below is computed when the
documentation is built.
"""

# %%
# The controllers, their gains and their first moment, 1 rad off at rest.
import matplotlib.pyplot as plt
import numpy as np

from auv_control import (
    SteeringParameters,
    closed_loop,
    compare,
    compare_controllers,
    compare_markdown,
    disturbance_response,
    loop_transfer,
    margins,
    plot_compare,
    predict_chattering,
    simulate_delayed,
    smc_controller,
    steering_plant,
    yaw_inertia,
)

controllers = compare_controllers()
at_rest = {"psi_d": 0.0, "v": 0.0, "r": 0.0, "psi": 1.0}
for name, controller in controllers.items():
    first = controller.output(0, np.zeros(controller.nstates),
                              [at_rest[u] for u in controller.input_labels])[0]
    print(f"{name:5s} first moment {first:7.1f} N·m",
          {k: round(v, 4) for k, v in controller.params.items()})

# %%
# Run the nine scenarios for every case: each controller continuous, then
# sampled at 100 ms, explicit and implicit (the PID and LQR, linear
# continuous laws, have no implicit form). ``auv-control compare`` samples at
# 20, 50 and 100 ms by default; 100 ms is where the explicit laws chatter.
result = compare(controllers, periods=(0.1,))
print("cases:", ", ".join(result.cases))
print(compare_markdown(result))

# %%
# The nominal step, continuous cases: the SMC's boundary layer and the
# super-twisting settle without overshoot; the integral of the ISMC, PID and
# LQR overshoots. With no disturbance the super-twisting slides on ``S = 0``:
# its error then decays at ``exp(-a1 t)`` with no floor (the ratio of two
# errors 5 s apart against ``exp(-5)``), and its moment goes to zero.
plot_compare(result, "nominal")
plt.show()

sta = next(k for k, c in result.cases.items()
           if c["controller"] == "sta" and c["group"] == "continuous")
t, j = result.time, result.scenarios.index("nominal")
e1 = result.psi[sta][:, j]
a, b = np.searchsorted(t, t[-1] - 10.0), np.searchsorted(t, t[-1] - 5.0)
print(f"{sta}: |e1| {abs(e1[a]):.2e} rad at {t[a]:.1f} s, {abs(e1[b]):.2e} rad at "
      f"{t[b]:.1f} s: ratio {e1[b] / e1[a]:.4f} (exp(-5) = {np.exp(-5.0):.4f}); "
      f"|tau| over the last 5 s <= {np.max(np.abs(result.tau[sta][b:, j])):.1e} N·m")

# %%
# The paper's disturbance ``2 cos t``. The SMC, linear inside its layer,
# keeps the amplitude ``2 |G(j)|`` of its disturbance response ``G``. The
# implicit super-twisting holds ``S_{k+1} = 0`` as its nominal model
# predicts it, and the disturbance moves ``S`` by ``T d / M`` over a sample:
# it leaves ``T (2 / M) / |j + a1|``, of order ``T``, where the continuous law
# would leave nothing.
plot_compare(result, "d = 2 cos t")
plt.show()

c = result.scenarios.index("d = 2 cos t")
G = disturbance_response(closed_loop(steering_plant(), controllers["smc"]))
print(f"smc: steady error {result.metrics['smc']['steady_state_error_max'][c]:.3e} rad, "
      f"2 |G(j)| = {2 * abs(complex(G(1j))):.3e} rad")
M = yaw_inertia(SteeringParameters.paper().as_dict())
for label, case in result.cases.items():
    if case["controller"] == "sta" and case["discretization"] == "implicit":
        T = case["period"]
        print(f"{label}: steady error {result.metrics[label]['steady_state_error_max'][c]:.3e} "
              f"rad, T (2/M) / |j + a1| = {T * 2 / M / abs(1j + 1.0):.3e} rad")

# %%
# Measurement noise on ``psi`` and ``r`` (independent draws every 10 ms,
# linear in between; a sampled controller reads them at its samples): the
# SMC's steep boundary layer (slope ``beta / eps``) passes it to the moment.
plot_compare(result, "noise")
plt.show()

# %%
# Sampled, explicit against implicit (explicit dashed), on ``2 cos t`` at
# each period, and the chattering metric of the sliding-mode laws on it: the
# explicit law switches at the measured sliding variable and chatters once
# ``beta T / eps`` is large (for the super-twisting, ``k1 |S|^(1/2)`` and
# ``k2`` switched at the samples); the implicit one computes its moment.
for period in result.settings["periods"]:
    cases = [k for k, c in result.cases.items()
             if c["group"] == "sampled" and c["period"] == period]
    plot_compare(result, "d = 2 cos t", cases=cases)
    plt.show()
for name in ("smc", "ismc", "sta"):
    for period in result.settings["periods"]:
        ms = f"{period * 1e3:g} ms"
        explicit = result.metrics[f"{name} explicit {ms}"]["chattering"][c]
        implicit = result.metrics[f"{name} implicit {ms}"]["chattering"][c]
        print(f"{name:4s} {ms:>6s}: chattering explicit {explicit:9.3g} N·m, "
              f"implicit {implicit:9.3g} N·m")

# %%
# Chattering predicted: a pure delay in the SMC loop. Below the linear
# loop's delay margin (printed first) the describing function finds no
# limit cycle; above it, the predicted amplitude of ``S`` and frequency
# against a simulation with the delay exactly (a history buffer).
plant, smc = steering_plant(), smc_controller()
print(f"delay margin {margins(loop_transfer(plant, smc)).delay_margin * 1e3:.1f} ms")
for delay in (0.05, 0.07, 0.1):
    predicted = predict_chattering(plant, smc, delay=delay)
    resp = simulate_delayed(plant, smc, 5.0, delay=delay, x0={"psi": 0.05})
    s = resp.outputs["s"][resp.time >= 3.0]
    if predicted.amplitude is None:
        print(f"delay {delay * 1e3:.0f} ms: no limit cycle predicted; "
              f"simulated |S| over the last 2 s <= {np.max(np.abs(s)):.1e} rad/s")
    else:
        print(f"delay {delay * 1e3:.0f} ms: predicted S amplitude {predicted.amplitude:.3f} "
              f"rad/s at {predicted.frequency:.1f} rad/s; simulated amplitude "
              f"{(s.max() - s.min()) / 2:.3f} rad/s")
