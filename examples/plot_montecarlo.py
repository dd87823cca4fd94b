"""
Monte Carlo over the ±20 % box
==============================

The paper shows one perturbed run. Here 300 plants are drawn by Latin hypercube
sampling from the whole ±20 % box of coefficients (every coefficient but the
speed), each steered by the SMC built on the *nominal* model, all in one
vectorised integration.
"""

# %%
# Run the study. The seed makes it reproducible; ``summary`` holds the fraction
# converged and the worst cases with their coefficients.
import matplotlib.pyplot as plt

from auv_control import monte_carlo, plot_envelope, plot_histograms

mc = monte_carlo(300, box=0.2, sampler="lhs", seed=1, controller="smc")
summary = mc.summary
print(f"converged: {summary['fraction_converged']:.0%} of {mc.n_runs} runs")
worst = summary["worst_settling_time"]
print(f"worst settling time: {worst['value']:.3f} s (run {worst['run']})")
print("its coefficients, as factors of the nominal ones:")
print({name: round(factor, 3) for name, factor in worst["factors"].items()})

# %%
# The heading envelope: every run, its percentiles and the slowest one.
plot_envelope(mc)
plt.show()

# %%
# Histograms of the metrics of the 300 runs.
plot_histograms(mc)
plt.show()
