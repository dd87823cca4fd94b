"""
Explicit against implicit: the sampled SMC without numerical chattering
=======================================================================

Sampled explicitly (forward Euler), the boundary-layer SMC takes its switching
value from the sliding variable it measures, ``sat(S_k / eps)``. Inside the
layer that gives ``S_{k+1} = (1 - T beta / eps) S_k``, which flips sign past
``T = 2 eps / beta`` and ends in a limit cycle. The implicit discretisation
(Acary & Brogliato 2010) takes the switching value from the *predicted*
``S_{k+1}``. That is the same law with ``eps + T beta`` in place of ``eps``:
``S_{k+1} = S_k eps / (eps + T beta)`` on the nominal model, for every period
(:func:`auv_control.sampled_controller` with ``discretization='implicit'``;
:doc:`/theory` derives it).

Here both run on the paper preset and on the REMUS 100 behind its fin, without
delay and with one sample of it, over a grid of periods. A box of the plant's
coefficients runs with them (the controller keeps its nominal model), so each
limit comes as a spread (:func:`auv_control.chatter_map` with ``box=``).
"""

# %%
# One period, 0.1 s (twice the explicit bound of the paper's gains): the
# explicit moment swings between its limits, and the heading settles off its
# reference. The implicit moment settles.
import matplotlib.pyplot as plt
import numpy as np

from auv_control import (
    RemusParameters,
    chatter_map,
    design_sliding_gains,
    plot_chatter_comparison,
    plot_sampled_responses,
    remus_steering_plant,
    rudder_actuator,
    simulate_sampled,
    smc_controller,
    steering_plant,
)

plant, smc = steering_plant(), smc_controller()
runs = [simulate_sampled(plant, smc, 8.0, period=0.1, x0={"psi": 1.0}, discretization=d)
        for d in ("explicit", "implicit")]
plot_sampled_responses(runs, ["explicit, T = 100 ms", "implicit, T = 100 ms"])
plt.show()

# %%
# The maps. Paper preset: 12 s from ψ(0) = 1 rad, the moment's swing and the
# heading's mean over the last 3 s, a ±20 % box of the yaw inertia ``I_z``
# and the yaw damping ``N_r``. REMUS 100 at 1.5 m/s (the finned SMC with
# the gains of :func:`auv_control.design_sliding_gains` over a ±10 % box,
# ``a1 = 0.3``): 40 s from 0.3 rad, the fin command's swing over the last
# 10 s (it counts as chattering above 0.5°), a ±10 % box of the Munk moment
# ``N_uv`` and the fin's moment ``N_uudr``.
paper = {d: chatter_map([0.03, 0.05, 0.07, 0.1, 0.2, 0.3], [0.5], delays=(0, 1),
                        duration=12.0, window=3.0, discretization=d, box=0.2,
                        coefficients=("I_z", "N_r"))
         for d in ("explicit", "implicit")}

model, u0 = RemusParameters.prestero(), 1.5
fin = rudder_actuator()
gains = design_sliding_gains(model, u0, fin.params["rudder_max"], box=0.1)
fin_smc = smc_controller(model, a1=0.3, beta=gains.beta, eps=gains.eps, u0=u0)
remus = {d: chatter_map([0.1, 0.2, 0.3, 0.7, 1.0, 1.5], [gains.eps], delays=(0, 1),
                        plant=remus_steering_plant(model, u0), controller=fin_smc,
                        actuator=fin, psi0=0.3, duration=40.0, window=10.0,
                        threshold=np.radians(0.5), discretization=d, box=0.1,
                        coefficients=("N_uv", "N_uudr"))
         for d in ("explicit", "implicit")}

# %%
# Explicit and implicit side by side. Above each pair: the command's swing
# against the period (lines: nominal plant; bands: the box's corners; dashed:
# the threshold; dotted: where the linearised sampled loop's spectral radius
# reaches 1; triangles: a run of the box diverged). Below: the heading bias,
# the mean heading error over the same window. The explicit cycle has one;
# the implicit runs that settle have none.
plot_chatter_comparison({"Paper preset": list(paper.values()),
                         "REMUS 100": list(remus.values())})
plt.show()

# %%
# The limits, measured. "chatters from": the shortest period of the grid at
# which the nominal run chatters; over the box, the shortest at which some
# corner does ("some") and at which every corner does ("all"); "-": none.
# ``|z| = 1``: where the linear loop at rest loses stability, nominal and over
# the box. "bound": :func:`auv_control.chatter_bound` (inf: none).


def fixed(value, digits):
    return "-" if np.isnan(value) else f"{round(value, digits) + 0.0:.{digits}f}"  # no -0.00


print(f"{'plant':<7}{'discretisation':>15}{'delay':>6}{'chatters from [s]':>18}"
      f"{'some':>6}{'all':>6}{'|z| = 1 [s]':>12}{'box [s]':>14}{'bound [s]':>10}")
for name, maps in (("paper", paper), ("REMUS", remus)):
    for d, cmap in maps.items():
        for i, n in enumerate(cmap.delays):
            some, every = cmap.onset_range[:, i, 0]
            low, high = cmap.linear_boundary_range[:, i, 0]
            box = "-" if np.isnan(low) else f"{low:.3f}-{high:.3f}"
            print(f"{name:<7}{d:>15}{n:>6d}{fixed(cmap.onset[i, 0], 2):>18}"
                  f"{fixed(some, 2):>6}{fixed(every, 2):>6}"
                  f"{fixed(cmap.linear_boundary[i, 0], 3):>12}{box:>14}"
                  f"{cmap.bound[i, 0]:>10.3g}")

# %%
# The explicit cycle's swing beside its heading bias, and what the implicit
# law leaves at the same periods (nominal plant; the explicit bias over the
# box in brackets; "diverged": the run left the divergence bound).
print(f"{'plant':<7}{'delay':>6}{'T [s]':>7}{'explicit: swing':>17}{'bias [deg]':>11}"
      f"{'box [deg]':>17}{'implicit: swing':>17}{'bias [deg]':>11}")
for name, maps, unit, factor in (("paper", paper, "N·m", 1.0),
                                 ("REMUS", remus, "deg", np.degrees(1.0))):
    ex, im = maps["explicit"], maps["implicit"]
    for i, n in enumerate(ex.delays):
        for j, T in enumerate(ex.periods):
            if not ex.chattering[i, j, 0]:
                continue
            b_low, b_high = np.degrees(ex.bias_range[:, i, j, 0])
            swing, calm = (("diverged" if m.diverged[i, j, 0]
                            else f"{factor * m.amplitude[i, j, 0]:.3g} {unit}")
                           for m in (ex, im))
            bias, calm_bias = (fixed(np.degrees(m.bias[i, j, 0]), 2) for m in (ex, im))
            print(f"{name:<7}{n:>6d}{T:>7.2f}{swing:>17}{bias:>11}"
                  f"{f'{fixed(b_low, 2)} to {fixed(b_high, 2)}':>17}{calm:>17}"
                  f"{calm_bias:>11}")
