"""Figures of the sampled loop: the chatter map and held-command time responses."""

import control as ct
import numpy as np

from .style import COLOURS, STYLE

__all__ = ["plot_chatter_map", "plot_sampled_responses"]


def plot_chatter_map(cmap):
    """Plot a chatter map: amplitude over period and boundary layer, one panel per delay.

    Parameters
    ----------
    cmap : ChatterMap
        From :func:`chatter_map`.

    Returns
    -------
    matplotlib.figure.Figure
        One panel per computation delay: the chatter amplitude [N·m] as a
        colour over the sampling period [ms] and the boundary layer ``eps``
        [rad/s], the sufficient bound :func:`chatter_bound` (dashed), the
        stability boundary of the linearised sampled loop (spectral radius 1,
        solid, from ``linear_boundary``) and the runs that chatter (crosses).

    Raises
    ------
    TypeError
        If `cmap` is not a ChatterMap.

    Examples
    --------
    >>> from auv_control import chatter_map, plot_chatter_map
    >>> fig = plot_chatter_map(chatter_map([0.02, 0.08], [0.5, 1.0], duration=6.0))
    >>> fig.axes[0].get_xlabel()
    'sampling period T [ms]'
    """
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm

    from ..analysis.chatter import ChatterMap

    if not isinstance(cmap, ChatterMap):
        raise TypeError(f"cmap must be a ChatterMap (chatter_map()), got {type(cmap).__name__}")
    ms = 1e3 * cmap.periods
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(1, len(cmap.delays), figsize=(5.2 * len(cmap.delays), 4.4),
                                 sharey=True, layout="constrained", squeeze=False)
        floor = max(1e-3, float(np.min(cmap.amplitude[cmap.amplitude > 0], initial=1.0)))
        norm = LogNorm(vmin=floor, vmax=max(floor * 10, float(cmap.amplitude.max())))
        for ax, n, amp, linear, chat, bound in zip(
            axes[0], cmap.delays, cmap.amplitude, cmap.linear_boundary, cmap.chattering,
            cmap.bound, strict=True,
        ):
            mesh = ax.pcolormesh(ms, cmap.eps_values, np.maximum(amp.T, floor), norm=norm,
                                 shading="nearest", cmap="viridis")
            g = bound[0] * cmap.beta / cmap.eps_values[0]
            ax.plot(1e3 * bound, cmap.eps_values, "w--", lw=2,
                    label=f"bound βT/ε = {g:.3g}")
            ax.plot(1e3 * linear, cmap.eps_values, "o-", color="C1", lw=2, ms=4,
                    label="linear ZOH loop: |z| = 1")
            i, j = np.nonzero(chat)
            ax.plot(ms[i], cmap.eps_values[j], "x", color="w", ms=6, label="chatters")
            ax.set_title(f"{n} sample{'s' if n != 1 else ''} of delay")
            ax.set_xlabel("sampling period T [ms]")
            ax.set_xlim(ms[0], ms[-1])
            ax.legend(loc="best", framealpha=0.8)
        axes[0, 0].set_ylabel(r"boundary layer $\varepsilon$ [rad/s]")
        axes[0, 0].set_yscale("log")
        axes[0, 0].set_yticks(cmap.eps_values, [f"{e:.3g}" for e in cmap.eps_values])
        axes[0, 0].minorticks_off()
        unit = "N·m" if cmap.signal == "tau" else "rad" if cmap.signal == "delta_c" else "-"
        fig.colorbar(mesh, ax=axes[0].tolist(),
                     label=f"peak-to-peak {cmap.signal}, last {cmap.window:g} s [{unit}]")
        fig.suptitle(f"Chatter of the sampled SMC (β = {cmap.beta:.4g} rad/s², "
                     f"ψ(0) = {cmap.psi0:.3g} rad, {cmap.duration:g} s runs)")
    return fig


def plot_sampled_responses(responses, labels=None, signal="tau"):
    """Plot the heading and a held command of sampled runs, one line each.

    Parameters
    ----------
    responses : sequence of control.TimeResponseData
        From :func:`simulate_sampled`.
    labels : sequence of str, optional
        Legend entries; default the period and delay of each run.
    signal : str, optional
        The command to plot under the heading (default ``'tau'`` [N·m]),
        drawn as the staircase the computer holds.

    Returns
    -------
    matplotlib.figure.Figure
        Two axes sharing time [s]: heading [deg], and `signal` (in its
        unit for ``'tau'``, ``'s'``, ``'e1'``; by name otherwise).

    Raises
    ------
    TypeError
        If an entry does not come from :func:`simulate_sampled`.
    ValueError
        If the number of labels differs from the number of responses.

    Examples
    --------
    >>> from auv_control import plot_sampled_responses, simulate_sampled
    >>> from auv_control import smc_controller, steering_plant
    >>> resp = simulate_sampled(steering_plant(), smc_controller(), 2.0, period=0.05,
    ...                         x0={"psi": 1.0})
    >>> fig = plot_sampled_responses([resp])
    >>> fig.axes[1].get_ylabel()
    'yaw moment τ [N·m]'
    """
    import matplotlib.pyplot as plt

    responses = list(responses)
    for k, resp in enumerate(responses):
        if not (isinstance(resp, ct.TimeResponseData) and hasattr(resp, "samples")):
            raise TypeError(f"responses[{k}] must come from simulate_sampled")
    if labels is None:
        labels = [f"T = {1e3 * r.period:g} ms, delay {r.delay}" for r in responses]
    labels = list(labels)
    if len(labels) != len(responses):
        raise ValueError(f"{len(labels)} labels for {len(responses)} responses")
    names = {"tau": "yaw moment τ [N·m]", "s": "sliding variable S [rad/s]",
             "e1": "heading error e1 [rad]"}
    with plt.rc_context(STYLE):
        fig, (ax, ax_u) = plt.subplots(2, 1, figsize=(7.5, 6.0), sharex=True,
                                       layout="constrained")
        for k, (resp, label) in enumerate(zip(responses, labels, strict=True)):
            colour = COLOURS[k % len(COLOURS)]
            ax.plot(resp.time, np.degrees(resp.outputs["psi"]), color=colour, label=label)
            samples = resp.samples
            values = samples.outputs[samples.output_labels.index(signal)]
            ax_u.step(samples.time, values, where="post", color=colour, lw=1.2, label=label)
        ax.set_ylabel("heading ψ [deg]")
        ax.legend()
        ax_u.set_ylabel(names.get(signal, signal))
        ax_u.set_xlabel("time t [s]")
        ax.set_title("Sampled SMC: heading and the held command")
    return fig
