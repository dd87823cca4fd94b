r"""The numbers of a mission: path-following errors, completion, fin use and energy.

Every number is computed from the signals on the output times of a
:class:`MissionResult` (or of one run of a batch): an integral by the
trapezoidal rule, an RMS as the root of the mean over the output times
(the time average on :func:`fly_mission`'s uniform grid):

- **cross-track error** ``y_e`` [m], the guidance's own (distance to the
  active leg's line, positive to starboard of the path). A leg's error is
  counted from its *acquisition*, the first output time on that leg from
  which ``|y_e| <= acquisition`` (default 1 m) holds for ``dwell`` seconds
  (default 5 s, measured to the first output time out of the band or to the
  leg's last output time), to the switch to
  the next leg; before it the vehicle is turning onto the leg (or learning
  the current). ``cross_track_rms`` and ``cross_track_max`` are over the
  acquired parts of every leg, whatever the error does there afterwards;
  ``cross_track_max_all`` is over the whole run, turns included, so that
  nothing is hidden; ``acquisition_time_max`` is the longest time a leg took
  to be acquired. A leg never acquired counts its whole time (and makes
  ``acquisition_time_max`` infinite). ``legs_acquired`` of ``legs_total``
  (the path's legs; one the run never reached is not acquired).
- **depth error** ``z - z_d`` [m]: its largest size after the first
  acquisition, and its RMS.
- **time to complete** [s]: the first output time at which the vehicle is
  on the last leg within the switching radius of its along-track end (NaN
  if the run ends before).
- **fins**: the largest angle of each fin [deg] and the time its *command*
  is at or beyond the limit ``delta_max`` [s] (the fin, a first-order lag,
  only approaches the limit; the command says when the autopilot asks for
  more than the fin gives).
- **thrust work** [J]: ``∫ thrust · u dt`` (thrust times the speed through
  the water; no propeller efficiency) until the mission completes, or the
  run ends.
"""

import numpy as np

__all__ = ["mission_metrics"]

#: Units of the entries of :func:`mission_metrics`, by key.
MISSION_UNITS = {
    "cross_track_rms": "m",
    "cross_track_max": "m",
    "cross_track_max_all": "m",
    "acquisition_time_max": "s",
    "depth_error_max": "m",
    "depth_error_rms": "m",
    "time_to_complete": "s",
    "rudder_max": "deg",
    "rudder_time_at_limit": "s",
    "stern_max": "deg",
    "stern_time_at_limit": "s",
    "thrust_work": "J",
    "legs_acquired": "-",
    "legs_total": "-",
}


def _integral(values, time):
    from scipy.integrate import trapezoid

    return float(trapezoid(values, time))


def _time_where(mask, time):
    """The time a boolean signal holds [s] (each output interval counted at its start)."""
    dt = np.diff(time, append=time[-1])
    return float(np.sum(dt[mask]))


def _acquired(inside, time, dwell):
    """Index into `inside` (a leg's in-band flags) where `dwell` seconds in the band start."""
    for start in np.flatnonzero(inside):
        leaves = np.flatnonzero(~inside[start:])
        end = time[start + leaves[0]] if leaves.size else time[-1]
        if end - time[start] >= dwell:
            return start
    return None


def mission_metrics(result, acquisition=1.0, dwell=5.0):
    """The numbers of one flown mission (module notes), with units in ``MISSION_UNITS``.

    Parameters
    ----------
    result : MissionResult
        From :func:`fly_mission`.
    acquisition : float, optional
        The cross-track band [m], > 0, that marks a leg as acquired (default 1).
    dwell : float, optional
        How long [s], >= 0, the error must stay in the band (default 5).

    Returns
    -------
    dict
        The numbers by the keys of ``MISSION_UNITS``.

    Raises
    ------
    ValueError
        If `acquisition` is not a positive number or `dwell` is negative.

    Examples
    --------
    >>> import numpy as np
    >>> from auv_control import fly_mission, mission_metrics
    >>> res = fly_mission([[0, 0, 15], [100, 0, 15]], T=40.0)
    >>> m = mission_metrics(res)
    >>> m["cross_track_rms"] < 0.1, m["rudder_max"] < 13.6
    (True, True)
    """
    from .._validation import check_real

    acquisition = check_real("acquisition", acquisition, positive=True)
    dwell = check_real("dwell", dwell, nonnegative=True)
    s, time = result.signals, result.time
    points = result.parts.waypoints
    limit = result.parts.plant.params["delta_max"]
    legs = np.clip(np.round(s["leg"]), 0, len(points) - 2).astype(int)
    y_e = np.abs(s["y_e"])
    counted = np.zeros(time.size, dtype=bool)
    acquire = []
    for leg in np.unique(legs):
        on = np.flatnonzero(legs == leg)
        start = _acquired(y_e[on] <= acquisition, time[on], dwell)
        if start is None:
            counted[on] = True
            acquire.append(np.inf)
            continue
        counted[on[start:]] = True
        acquire.append(time[on[start]] - time[on[0]])
    acquired = int(np.sum(np.isfinite(acquire)))
    first = np.flatnonzero(counted)
    after = np.zeros(time.size, dtype=bool)
    if first.size:
        after[first[0]:] = True
    depth_error = s["z"] - s["z_d"]

    start, end = points[-2, :2], points[-1, :2]
    tangent = (end - start) / np.linalg.norm(end - start)
    to_go = np.linalg.norm(end - start) - (
        (s["x"] - start[0]) * tangent[0] + (s["y"] - start[1]) * tangent[1])
    done = np.flatnonzero((legs == len(points) - 2) & (to_go < result.parts.switch_radius))
    until = time <= (time[done[0]] if done.size else time[-1])

    def at_limit(name, fallback):
        command = s.get(name)
        if command is None:  # a result without the commands: the fin at its limit
            return _time_where(np.abs(s[fallback]) >= limit - 1e-6, time)
        return _time_where(np.abs(command) >= limit, time)

    return {
        "cross_track_rms": float(np.sqrt(np.mean(y_e[counted] ** 2))),
        "cross_track_max": float(np.max(y_e[counted])),
        "cross_track_max_all": float(np.max(y_e)),
        "acquisition_time_max": float(np.max(acquire)),
        "depth_error_max": float(np.max(np.abs(depth_error[after]))),
        "depth_error_rms": float(np.sqrt(np.mean(depth_error[after] ** 2))),
        "time_to_complete": float(time[done[0]]) if done.size else float("nan"),
        "rudder_max": float(np.degrees(np.max(np.abs(s["delta_r"])))),
        "rudder_time_at_limit": at_limit("delta_r_c", "delta_r"),
        "stern_max": float(np.degrees(np.max(np.abs(s["delta_s"])))),
        "stern_time_at_limit": at_limit("delta_s_c", "delta_s"),
        "thrust_work": _integral((s["thrust"] * s["u"])[until], time[until]),
        "legs_acquired": acquired,
        "legs_total": len(points) - 1,
    }
