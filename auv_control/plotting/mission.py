"""Figures of a mission: the plan view, and the signals against their references and limits."""

import numpy as np

from .style import COLOURS, STYLE

__all__ = ["plot_mission"]


def _plan(ax, result):
    s, parts = result.signals, result.parts
    points = parts.waypoints
    ax.plot(points[:, 1], points[:, 0], "--", color="0.5", lw=1.2, label="path")
    ax.plot(points[:, 1], points[:, 0], "o", color="0.3", ms=4, label="waypoints")
    for north, east in points[1:, :2]:
        ax.add_patch(_circle(east, north, parts.switch_radius))
    ax.plot(s["y"], s["x"], color=COLOURS[0], label="vehicle")
    ax.plot(s["y"][0], s["x"][0], "o", color=COLOURS[0], ms=6, label="start")
    current = parts.current
    if current is not None and current.speed > 0:
        # The current in the legend: an arrow marker turned to where it flows (the plan's
        # angle from east, counterclockwise, is 90° minus the direction from north).
        from matplotlib.markers import MarkerStyle
        from matplotlib.transforms import Affine2D

        direction = np.degrees(current.direction)
        arrow = MarkerStyle("$\u2192$", transform=Affine2D().rotate_deg(90.0 - direction))
        ax.plot([], [], linestyle="none", marker=arrow, ms=14, color=COLOURS[1],
                label=f"current {current.speed:g} m/s toward {direction % 360:.0f}°")
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title(f"plan view: {parts.controllers[0].name.upper()} guidance, switching "
                 f"circles of {parts.switch_radius:g} m")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.09), ncols=3)


def _circle(x, y, radius):
    from matplotlib.patches import Circle

    return Circle((x, y), radius, fill=False, color="0.5", lw=0.8)


def plot_mission(result):
    """Plot a mission: the plan view, and the signals with their references and limits.

    Parameters
    ----------
    result : MissionResult
        From :func:`fly_mission`.

    Returns
    -------
    plan : matplotlib.figure.Figure
        North against east [m]: the path, its waypoints and switching
        circles, the vehicle's track, and the current as an arrow.
    signals : matplotlib.figure.Figure
        Six rows sharing the time axis [s]: depth z and its reference [m]
        (down positive, drawn downward); cross-track error y_e [m]; heading
        ψ and ψ_d [deg]; pitch θ and roll φ [deg]; the rudder and stern-plane angles
        with the fin limit [deg]; the thrust [N].

    Raises
    ------
    TypeError
        If `result` is not a MissionResult.

    Examples
    --------
    >>> from auv_control import fly_mission, plot_mission
    >>> plan, signals = plot_mission(fly_mission([[0, 0, 15], [60, 0, 15]], T=10.0))
    >>> plan.axes[0].get_xlabel(), signals.axes[-1].get_xlabel()
    ('east [m]', 'time [s]')
    """
    import matplotlib.pyplot as plt

    if not all(hasattr(result, key) for key in ("signals", "parts", "time", "period")):
        raise TypeError(f"result must be a MissionResult (fly_mission), got "
                        f"{type(result).__name__}")
    s, t = result.signals, result.time
    limit = np.degrees(result.parts.plant.params["delta_max"])
    with plt.rc_context(STYLE):
        plan, ax = plt.subplots(figsize=(7.5, 7.5), layout="constrained")
        _plan(ax, result)
        signals, axes = plt.subplots(6, 1, figsize=(10.5, 12.0), sharex=True,
                                     layout="constrained")
        axes[0].plot(t, s["z"], label="depth z")
        axes[0].plot(t, s["z_d"], ":", color="k", label="reference z_d")
        axes[0].invert_yaxis()
        axes[0].set_ylabel("depth [m]")
        axes[1].plot(t, s["y_e"], label="cross-track y_e")
        axes[1].set_ylabel("cross-track [m]")
        axes[2].plot(t, np.degrees(s["psi"]), label="heading ψ")
        axes[2].plot(t, np.degrees(s["psi_d"]), ":", color="k", label="reference ψ_d")
        axes[2].set_ylabel("heading [deg]")
        axes[3].plot(t, np.degrees(s["theta"]), label="pitch θ")
        axes[3].plot(t, np.degrees(s["phi"]), label="roll φ")
        axes[3].set_ylabel("attitude [deg]")
        axes[4].plot(t, np.degrees(s["delta_r"]), label="rudder δr")
        axes[4].plot(t, np.degrees(s["delta_s"]), label="stern planes δs")
        for sign in (-1, 1):
            axes[4].axhline(sign * limit, color="k", ls="--", lw=1,
                            label=f"limit ±{limit:.1f}°" if sign > 0 else None)
        axes[4].set_ylabel("fins [deg]")
        axes[5].plot(t, s["thrust"], label="thrust")
        axes[5].set_ylabel("thrust [N]")
        axes[5].set_xlabel("time [s]")
        for a in axes:
            a.legend(loc="upper right", ncols=3)
        signals.suptitle(f"mission: autopilot sampled every {result.period:g} s")
    return plan, signals
