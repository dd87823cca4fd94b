"""Figures of the sampled loop: the chatter map, chatter against the period (explicit
and implicit side by side) and held-command time responses."""

import control as ct
import numpy as np

from .style import COLOURS, STYLE

__all__ = ["plot_chatter_map", "plot_chatter_comparison", "plot_sampled_responses"]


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
        fig.suptitle(f"Chatter of the sampled SMC, {cmap.discretization} (β = "
                     f"{cmap.beta:.4g} rad/s², ψ(0) = {cmap.psi0:.3g} rad, "
                     f"{cmap.duration:g} s runs)")
    return fig


#: How a command is shown: (factor from its unit, the unit shown).
_SHOWN = {"tau": (1.0, "N·m"), "delta_c": (180.0 / np.pi, "deg")}


def _check_rows(rows):
    """``[(title, [ChatterMap, ...]), ...]`` from the mapping, each row's maps checked."""
    from ..analysis.chatter import ChatterMap

    if not hasattr(rows, "items") or not rows:
        raise TypeError("rows must be a non-empty mapping of a title to a sequence of "
                        f"ChatterMaps, got {type(rows).__name__}")
    checked = []
    for title, maps in rows.items():
        maps = [maps] if isinstance(maps, ChatterMap) else list(maps)
        if not maps or not all(isinstance(m, ChatterMap) for m in maps):
            raise TypeError(f"rows[{title!r}] must be ChatterMaps (chatter_map()), got "
                            f"{[type(m).__name__ for m in maps]}")
        first = maps[0]
        for m in maps[1:]:
            if m.delays != first.delays or m.signal != first.signal:
                raise ValueError(
                    f"the maps of rows[{title!r}] must share delays and command: "
                    f"{first.delays}, {first.signal!r} against {m.delays}, {m.signal!r}")
        checked.append((str(title), maps))
    return checked


def plot_chatter_comparison(rows, eps_index=0):
    """Plot chatter against the sampling period: several maps (explicit, implicit) side by side.

    One pair of panels per row (a plant) and delay: above, the swing of the
    command over the final window against the period, one line per map
    (its discretisation), with the spread over the box's corners shaded,
    the threshold (dashed) and the period where the linearised loop's
    spectral radius reaches 1 (dotted); below, the heading bias of the same
    runs (the mean heading error over the final window), so that a limit
    cycle's offset is read beside its swing.

    Parameters
    ----------
    rows : mapping of str to sequence of ChatterMap
        Title of each row (e.g. ``'paper preset'``) and the maps drawn in it
        (:func:`chatter_map`, e.g. ``discretization='explicit'`` and
        ``'implicit'``), which share their delays and command.
    eps_index : int, optional
        Which boundary layer of each map to draw (default 0, the first).

    Returns
    -------
    matplotlib.figure.Figure
        Two rows of axes per row of `rows` (swing on a log scale in N·m for
        ``'tau'``, deg for the rudder command ``'delta_c'``, down to 1e-4
        times the threshold, smaller swings drawn on the bottom edge; heading
        bias [deg]), one column per delay, sharing the sampling period [s],
        and one legend below. A period at which a run diverged is marked at
        the top of its panel (a triangle).

    Raises
    ------
    TypeError
        If `rows` is not a mapping of ChatterMaps.
    ValueError
        If the maps of a row differ in delays or command, or `eps_index` is
        out of range for one of them.

    Examples
    --------
    >>> from auv_control import chatter_map, plot_chatter_comparison
    >>> maps = [chatter_map([0.05, 0.1], [0.5], duration=6.0, discretization=d)
    ...         for d in ("explicit", "implicit")]
    >>> fig = plot_chatter_comparison({"paper preset": maps})
    >>> fig.axes[1].get_xlabel(), fig.axes[1].get_ylabel()
    ('sampling period T [s]', 'heading bias\\n[deg]')
    """
    import matplotlib.pyplot as plt

    rows = _check_rows(rows)
    for title, maps in rows:
        for m in maps:
            if not 0 <= eps_index < m.eps_values.size:
                raise ValueError(f"eps_index = {eps_index} is out of range for a map of "
                                 f"rows[{title!r}] with {m.eps_values.size} boundary layers")
    columns = max(len(maps[0].delays) for _, maps in rows)
    colours = {"explicit": COLOURS[0], "implicit": COLOURS[1]}  # as the lines in order
    with plt.rc_context(STYLE):
        fig = plt.figure(figsize=(5.6 * columns, 4.4 * len(rows) + 0.9), layout="constrained")
        grid = fig.add_gridspec(2 * len(rows), columns, height_ratios=[2.2, 1.0] * len(rows))
        handles = {}
        for r, (title, maps) in enumerate(rows):
            factor, unit = _SHOWN.get(maps[0].signal, (1.0, "-"))
            for c, n in enumerate(maps[0].delays):
                ax = fig.add_subplot(grid[2 * r, c])
                ax_b = fig.add_subplot(grid[2 * r + 1, c], sharex=ax)
                _comparison_panels(ax, ax_b, maps, c, eps_index, factor, colours)
                boxes = sorted({(m.box, m.coefficients) for m in maps if m.box})
                spread = "; ".join(f"±{100 * b:g} % box of {', '.join(names)}"
                                   for b, names in boxes)
                ax.set_title(f"{title}: {n} sample{'s' if n != 1 else ''} of delay"
                             + (f"\n{spread}" if spread else ""))
                ax.set_ylabel(f"swing of {maps[0].signal},\nlast {maps[0].window:g} s "
                              f"[{unit}]")
                ax_b.set_ylabel("heading bias\n[deg]")
                ax_b.set_xlabel("sampling period T [s]")
                ax.tick_params(labelbottom=False)
                for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
                    handles.setdefault(label, handle)
        fig.legend(handles.values(), handles.keys(), loc="outside lower center",
                   ncols=min(len(handles), 3), framealpha=0.9)
        fig.suptitle("The sampled loop, explicit against implicit: the command's swing and "
                     "the heading bias\n(lines: the nominal plant; bands: over the box's "
                     "corners)")
    return fig


def _comparison_panels(ax, ax_b, maps, i, k, factor, colours):
    """One delay's swing and bias panels of :func:`plot_chatter_comparison`."""
    swings = np.concatenate([factor * m.amplitude_range[:, i, :, k].ravel() for m in maps])
    finite = swings[np.isfinite(swings)]
    threshold = factor * maps[0].threshold
    top = 3.0 * max(float(finite.max(initial=threshold)), threshold)
    floor = 1e-4 * threshold  # what is smaller is drawn on the bottom edge
    for j, m in enumerate(maps):
        colour = colours.get(m.discretization, COLOURS[(j + 2) % len(COLOURS)])
        T = m.periods
        low, high = (np.clip(factor * v, floor, top) for v in m.amplitude_range[:, i, :, k])
        nominal = np.clip(factor * m.amplitude[i, :, k], floor, top)
        ax.fill_between(T, low, high, color=colour, alpha=0.2, lw=0)
        ax.plot(T, nominal, "o-", color=colour, ms=4, label=m.discretization)
        gone = ~np.isfinite(m.amplitude_range[1, i, :, k])
        ax.plot(T[gone], np.full(gone.sum(), top * 0.5**j), "^", color=colour, ms=8, mec="k",
                mew=0.6, label=f"{m.discretization}: a run diverged" if gone.any() else None)
        if np.isfinite(m.linear_boundary[i, k]):
            ax.axvline(m.linear_boundary[i, k], color=colour, ls=":", lw=1.6,
                       label=f"{m.discretization}: linear loop |z| = 1")
        b_low, b_high = (np.degrees(v) for v in m.bias_range[:, i, :, k])
        ax_b.fill_between(T, b_low, b_high, color=colour, alpha=0.2, lw=0)
        ax_b.plot(T, np.degrees(m.bias[i, :, k]), "o-", color=colour, ms=4)
    ax.axhline(factor * maps[0].threshold, color="0.4", ls="--", lw=1.2, label="threshold")
    ax.set_yscale("log")
    ax.set_ylim(0.8 * floor, 1.5 * top)
    ax_b.axhline(0.0, color="0.4", lw=0.8)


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
