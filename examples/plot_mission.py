"""
A survey mission on the 6-DOF REMUS 100 in a cross current
==========================================================

The built-in survey (:func:`~auv_control.survey_waypoints`: four 200 m legs
50 m apart at 15 m depth) flown by Prestero's 6-DOF REMUS 100 in a constant
0.3 m/s current toward the east, across the long legs: integral LOS guidance
(earth-frame integral) and a reference model in front of the finned ISMC
heading autopilot, the sliding-mode depth autopilot and the speed PI, all
sampled at 20 Hz (:func:`~auv_control.fly_mission`). Then the same survey
under plain LOS, whose steady offset is held against its closed form, and
under the successive-loop depth PID instead of the sliding-mode one. Every
number below is computed when the docs are built; the definitions of the
metrics are on the :ref:`guide-missions` page.
"""

# %%
# The survey
# ----------
# :func:`~auv_control.fly_mission` builds the parts
# (:func:`~auv_control.mission_parts`), starts the vehicle at the first
# waypoint on the first leg's course at the autopilots' trim, and runs the
# autopilot computer sampled (:func:`~auv_control.simulate_sampled`; a
# survey this long runs on the compiled engine).

import matplotlib.pyplot as plt
import numpy as np

from auv_control import design_depth_gains, fly_mission, ocean_current
from auv_control.plotting.style import COLOURS, STYLE
from auv_control.studies.mission import DEPTH_POLES
from auv_control.studies.mission_metrics import MISSION_UNITS

current = ocean_current(0.3, np.pi / 2)  # 0.3 m/s toward the east
survey = fly_mission(current=current)  # ILOS, ISMC, SMC depth, speed PI at 20 Hz
parts = survey.parts
print("blocks:", ", ".join(c.name for c in parts.controllers), "| actuators:",
      ", ".join(a.name for a in parts.actuators))
print(f"look-ahead {parts.lookahead:g} m, switching radius {parts.switch_radius:g} m, "
      f"trim speed {parts.u_trim:.3f} m/s, sampled every {survey.period:g} s")
print("heading gains:", ", ".join(f"{k} = {v:.4g}" for k, v in parts.gains.items()))


def table(columns):
    """Print the metrics of several runs side by side, one row per metric with its unit."""
    names = list(columns)
    print(f"{'metric':<22} {'unit':<5}" + "".join(f"{n:>16}" for n in names))
    for key, unit in MISSION_UNITS.items():
        print(f"{key:<22} {unit:<5}" + "".join(f"{columns[n][key]:>16.4g}" for n in names))


metrics = survey.metrics()
table({"survey": metrics})

# %%
# The plan view and the signals (:meth:`~auv_control.MissionResult.plot`,
# the figures ``auv-control mission`` writes). The turns onto the 50 m
# cross legs are flown with the rudder at its limit for a few seconds; the
# cross-track error jumps to the switching radius at each switch (the new
# leg's error as the old one is left) and is counted by the metrics only
# once the vehicle is within the acquisition band of the new leg. The roll
# rings after each turn (the 6-DOF's roll pair is lightly damped), and the
# stern planes carry the same ripple. After the last waypoint the vehicle
# keeps to the last leg's line until the horizon (the path's length at the
# trim speed plus 60 s).

plan, signals = survey.plot()
# The current's label sits above the plan's axes, under its title: move the title up.
plan.axes[0].set_title(plan.axes[0].get_title(), pad=22)
plt.show()

# %%
# LOS against ILOS
# ----------------
# The same survey under plain LOS (``guidance="los"``). With a perfect
# heading loop, LOS in a constant current :math:`V_\perp` across a leg
# settles where the speed through the water :math:`U` cancels it,
# :math:`U \sin\operatorname{atan}(y_e/\Delta) = V_\perp`, that is
# :math:`y_e = \Delta V_\perp / \sqrt{U^2 - V_\perp^2}` (:doc:`/theory`).
# On each long leg the mean cross-track error of the last 40 s before its
# switch is set beside that closed form, with :math:`U` the mean surge
# speed through the water over the same window and :math:`V_\perp` the
# current's component along the leg's starboard normal.

los = fly_mission(current=current, guidance="los")


def leg_windows(result, length=40.0):
    """(leg, mask of the last `length` seconds on it) for each long leg (even index)."""
    legs = np.round(result.signals["leg"]).astype(int)
    for leg in range(0, len(result.parts.waypoints) - 1, 2):
        on = np.flatnonzero(legs == leg)
        end = result.time[on[-1]]
        yield leg, (legs == leg) & (result.time > end - length)


v_c = np.asarray(current.velocity_ned[:2])
points = parts.waypoints
print(f"{'leg':<4} {'V_perp [m/s]':>13} {'U [m/s]':>8} {'closed form [m]':>16} "
      f"{'LOS [m]':>9} {'ILOS [m]':>9}")
for (leg, window), (_, window_ilos) in zip(leg_windows(los), leg_windows(survey), strict=True):
    north, east = points[leg + 1, :2] - points[leg, :2]
    angle = np.arctan2(east, north)  # the leg's path angle
    normal = np.array([-np.sin(angle), np.cos(angle)])  # the leg's starboard normal
    v_perp = float(normal @ v_c)
    speed = float(np.mean(los.signals["u"][window]))
    closed = parts.lookahead * v_perp / np.sqrt(speed**2 - v_perp**2)
    print(f"{leg:<4} {v_perp:>13.3f} {speed:>8.4f} {closed:>16.4f} "
          f"{np.mean(los.signals['y_e'][window]):>9.4f} "
          f"{np.mean(survey.signals['y_e'][window_ilos]):>9.4f}")

table({"ILOS": metrics, "LOS": los.metrics()})

# %%
# The cross-track errors of the two runs; the dashed lines are LOS's closed
# form at the trim speed. On the long legs LOS sits at its offset, on the
# opposite side on the legs flown south; ILOS brings the error back to zero,
# and on a reversed leg its earth-frame integral starts already compensated
# (the integral turns with the path), so the error after a turn is a short
# transient rather than a new offset to integrate away. On the 50 m cross
# legs the current runs along the path and neither law has an offset. The
# axis is cut at four times the offset: the jumps to the switching radius at
# the switches run off it (the signals figure above shows them whole).

offset = parts.lookahead * current.speed / np.sqrt(parts.u_trim**2 - current.speed**2)
with plt.rc_context(STYLE):
    fig, ax = plt.subplots(figsize=(10.5, 4.2), layout="constrained")
    ax.plot(los.time, los.signals["y_e"], color=COLOURS[1], label="LOS")
    ax.plot(survey.time, survey.signals["y_e"], color=COLOURS[0], label="ILOS (earth frame)")
    for sign in (-1, 1):
        ax.axhline(sign * offset, color="k", ls="--", lw=1,
                   label="LOS closed form ±ΔV/√(U²−V²)" if sign > 0 else None)
    ax.set_ylim(-4 * offset, 4 * offset)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("cross-track error y_e [m]")
    ax.set_title("LOS against ILOS on the survey, 0.3 m/s current across the long legs")
    fig.legend(loc="outside lower center", ncols=3)
plt.show()

# %%
# The depth autopilots
# --------------------
# The same survey under the successive-loop depth PID (MSS's gains, the
# stern-plane sign turned to Prestero's) instead of the sliding-mode law.
# The survey is level, so the depth reference never moves: what the depth
# autopilots meet are the turns, whose roll, pitch and speed loss push the
# vehicle off its depth. The two are not tuned to an equal measure: the
# PID has MSS's gains (tuned on MSS's model), the sliding-mode law the
# mission's poles (``DEPTH_POLES``) with its default switching gain and
# layer; each has its own limits (the fin's ±13.6° and, for the sliding
# mode, the bounded depth error) and anti-windup. Read the table and the
# figure as two designs on the same survey, not as a ranking.

pid = fly_mission(current=current, depth="pid")
table({"SMC depth": metrics, "PID depth": pid.metrics()})

with plt.rc_context(STYLE):
    fig, axes = plt.subplots(3, 1, figsize=(10.5, 8.0), sharex=True, layout="constrained")
    for res, label, colour in ((survey, "sliding mode", COLOURS[0]),
                               (pid, "successive-loop PID", COLOURS[2])):
        s = res.signals
        axes[0].plot(res.time, s["z"] - s["z_d"], color=colour, label=label)
        axes[1].plot(res.time, np.degrees(s["delta_s"]), color=colour, label=label)
        axes[2].plot(res.time, np.degrees(s["phi"]), color=colour, label=label)
    axes[0].set_ylabel("depth error z − z_d [m]")
    axes[1].set_ylabel("stern planes δs [deg]")
    axes[2].set_ylabel("roll φ [deg]")
    axes[2].set_xlabel("time [s]")
    for ax in axes:
        ax.legend(loc="upper right", ncols=2)
    fig.suptitle("depth autopilots on the survey (down positive: a positive error is too deep)")
plt.show()

# %%
# What the depth helper certifies
# -------------------------------
# :func:`~auv_control.design_depth_gains` checks the sliding-mode law's fin
# budget and reaching condition on the nominal model in a depth-holding
# envelope, under the assumptions it returns. Its own design (the default
# poles, ``eta = eta_min`` and its layer) passes; the controller's default
# switching gain does not, with the default poles or with the mission's
# faster ones: the survey's depth autopilot is flown, not certified.

eta = parts.controllers[-2].params["eta_z"]  # the mission's depth block's switching gain
certified = design_depth_gains(u0=parts.u_trim, box=0.0)
print(f"the helper's design: eta = eta_min = {certified.eta:.4g} m/s, phi = "
      f"{certified.phi:.4g} m, margin on the tight side {np.degrees(certified.margin):.2f} deg")
for label, poles in (("default poles", {}), ("mission poles", DEPTH_POLES)):
    try:
        design_depth_gains(u0=parts.u_trim, box=0.0, eta=eta, **poles)
        print(f"{label}, eta = {eta:g} m/s: certified")
    except ValueError as err:
        print(f"{label}, eta = {eta:g} m/s: refused: {err}")
print("assumptions:", certified.assumptions)
