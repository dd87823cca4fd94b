r"""A mission on the 6-DOF REMUS 100: guidance in front of heading, depth and speed autopilots.

The loop is built by the rule of :func:`closed_loop` from parts that exist on
their own:

- the plant, :func:`remus6dof_plant`, in an ocean current (:func:`ocean_current`:
  the current moves the vehicle through the water, DESIGN §10);
- three actuators: the rudder and the stern planes (:func:`rudder_actuator`,
  0.1 s lags limited to the model's ``delta_max``) and the propeller
  (:func:`thrust_actuator`);
- the guidance (:func:`los_guidance`, integral LOS, or :func:`alos_guidance`)
  giving ``psi_d`` from the position;
- the heading autopilot: the finned ISMC or SMC (:func:`ismc_controller`) on
  the steering coefficients of the 6-DOF model, with gains from
  :func:`design_sliding_gains`;
- the depth autopilot: the sliding-mode :func:`depth_smc_controller` or the
  successive-loop :func:`depth_pid_controller`;
- the speed autopilot :func:`remus6dof_speed_controller`.

The autopilot computer (guidance and the three autopilots) runs sampled, as a
vehicle computer runs it (:func:`simulate_sampled`, default 20 Hz); the
plant and the actuators are integrated between the samples. The vehicle
starts at the first waypoint on the first leg's course, at the loop's own
trim (:func:`trim_start`).
"""

import dataclasses

import numpy as np

from .._validation import check_box, check_choice, check_count, check_real
from ..analysis.trim import trim_start
from ..blocks.loop import closed_loop
from ..blocks.protocol import block_of
from ..controllers.depth import depth_pid_controller, depth_smc_controller
from ..controllers.gains import design_sliding_gains
from ..controllers.guidance import _check_waypoints as check_waypoints
from ..controllers.guidance import alos_guidance, lawnmower, los_guidance
from ..controllers.pid import pid_controller
from ..controllers.reference import reference_model
from ..controllers.remus6dof_autopilot import remus6dof_speed_controller
from ..controllers.sliding_mode import ismc_controller, smc_controller
from ..simulation.hybrid import simulate_sampled
from ..simulation.sampled import check_discretization
from ..vehicles.actuators import rudder_actuator, thrust_actuator
from ..vehicles.current import OceanCurrent
from ..vehicles.remus6dof import check_remus6dof, remus6dof_plant
from ..vehicles.remus6dof_trim import remus6dof_trim

__all__ = [
    "MissionParts", "mission_parts", "fly_mission", "MissionResult", "survey_waypoints",
    "mission_monte_carlo", "ilos_gain",
]

GUIDANCE = ("los", "ilos", "alos")
#: The sliding surfaces ``(a1 [1/s], a2 [1/s²])`` of the finned heading autopilots: a 3.3 s
#: time constant (``a1``), and the ISMC's integral a critically damped pair, ``a2 = a1² / 4``.
HEADING_SURFACE = {"smc": (0.3, 0.0), "ismc": (0.3, 0.0225)}
HEADING = ("smc", "ismc", "pid")
DEPTH = ("smc", "pid")

#: Look-ahead distance of the guidance [m]: half MSS's 20 m (DESIGN §10), which leaves a
#: cross-track transient of about 3 m when a 0.3 m/s cross current sets in (the peak of
#: ``V t exp(-U t / (2 Delta))``, module :func:`ilos_gain`), 1.5 m at 10 m.
LOOKAHEAD = 10.0
#: The reference model between the LOS heading and the heading autopilot: natural frequency
#: [rad/s] and yaw-rate limit [rad/s] (None: no reference model).
REFERENCE = {"omega": 1.0, "max_rate": float(np.radians(15.0))}
#: The sliding-mode depth autopilot's poles for the mission [1/s] (faster than
#: :func:`depth_smc_controller`'s defaults, which let a turn's roll and speed loss move the
#: depth by up to 0.9 m on the survey; these hold it within 0.2 m). Flown, not certified:
#: with them and the controller's switching gain (eta = 2 m/s) :func:`design_depth_gains`
#: refuses the design even for the nominal model (the switching part alone exceeds the fin
#: left beside the trim); the guide says what that means.
DEPTH_POLES = {"poles": (-0.4, -0.6, -0.8), "integral_pole": -0.2}
#: The relative uncertainty the heading gains are designed for (:func:`design_sliding_gains`).
DESIGN_BOX = 0.08
#: Switching radius [m]: twice MSS's 5 m (DESIGN §10), about the turning radius at the
#: reference's 15°/s (1.48 m/s / 0.26 rad/s = 5.6 m) plus the turn's lag.
SWITCH_RADIUS = 10.0


def ilos_gain(speed):
    r"""The integral LOS gain that damps the cross-track error critically: ``kappa = U / 4``.

    With a perfect heading loop, a straight leg and small errors, LOS with the
    integral of Børhaug, Pavlov & Pettersen (2008) gives
    :math:`\dot y_e = -U (y_e + \kappa y_{int}) / \Delta + V_\perp` and
    :math:`\dot y_{int} = y_e / \Delta`, so
    :math:`\ddot y_e + (U/\Delta) \dot y_e + (U\kappa/\Delta^2) y_e = 0`:
    a double pole at :math:`-U / (2\Delta)` for :math:`\kappa = U / 4`,
    whatever the look-ahead.

    Parameters
    ----------
    speed : float
        The vehicle's speed through the water [m/s], > 0.

    Returns
    -------
    float
        ``kappa`` [m/s].

    Examples
    --------
    >>> from auv_control import ilos_gain
    >>> ilos_gain(1.5)
    0.375
    """
    return check_real("speed", speed, positive=True) / 4.0


def survey_waypoints():
    """The built-in survey: four 200 m legs, 50 m apart, at 15 m depth.

    Returns
    -------
    ndarray, shape (n, 3)
        North, east, depth [m] of :func:`lawnmower` with four legs of 200 m
        and 50 m spacing at 15 m, starting at the origin heading north.

    Examples
    --------
    >>> from auv_control import survey_waypoints
    >>> survey_waypoints()[:3]
    array([[  0.,   0.,  15.],
           [200.,   0.,  15.],
           [200.,  50.,  15.]])
    """
    return lawnmower(legs=4, length=200.0, spacing=50.0, depth=15.0)


@dataclasses.dataclass(frozen=True)
class MissionParts:
    """The parts of a mission loop, ready for :func:`simulate_sampled` or :func:`closed_loop`.

    Built by :func:`mission_parts`; every field is also an argument of the
    constructor, in this order.

    Parameters
    ----------
    plant : control.NonlinearIOSystem
        :func:`remus6dof_plant` in the current.
    controllers : tuple
        Guidance, heading, depth and speed autopilots, in that order.
    actuators : tuple
        Rudder, stern planes and propeller.
    inputs : dict
        The loop inputs the mission holds constant: ``u_d`` [m/s] (the
        trim's speed); the guidance gives ``z_d``.
    waypoints : ndarray, shape (n, 3)
        North, east, depth [m].
    current : OceanCurrent or None
        The current the plant is in.
    gains : dict
        The heading autopilot's gains (``a1``, ``a2``, ``beta``, ``eps``).
    u_trim : float
        The trim's surge speed [m/s].
    lookahead : float
        The guidance's look-ahead distance [m].
    switch_radius : float
        The waypoint switching radius [m].
    model : Remus6DOFParameters
        The autopilots' nominal vehicle.

    Examples
    --------
    >>> from auv_control import mission_parts
    >>> parts = mission_parts()
    >>> [a.name for a in parts.actuators], parts.lookahead, parts.switch_radius
    (['rudder', 'stern', 'propeller'], 10.0, 10.0)
    """

    plant: object
    controllers: tuple
    actuators: tuple
    inputs: dict
    waypoints: np.ndarray
    current: object
    gains: dict
    u_trim: float
    lookahead: float
    switch_radius: float
    model: object

    def loop(self, name="mission"):
        """The continuous loop of the same parts (:func:`closed_loop`), for analysis.

        Parameters
        ----------
        name : str, optional
            System name (default ``'mission'``).

        Returns
        -------
        control.InterconnectedSystem
            The plant, the actuators and the controllers joined by the loop
            rule, with the controllers continuous (not sampled).

        Examples
        --------
        >>> from auv_control import mission_parts
        >>> loop = mission_parts().loop()
        >>> loop.input_labels
        ['u_d', 'd']
        """
        return closed_loop(self.plant, list(self.controllers), name=name,
                           actuators=list(self.actuators))


def _renamed(system, old, new):
    """The same block with its output `old` named `new` (to put a reference model after it)."""
    block = block_of(system)
    outputs = tuple(new if name == old else name for name in block.outputs)
    return dataclasses.replace(block, outputs=outputs).nlsys()


def _waypoints(waypoints):
    if waypoints is None:
        return survey_waypoints()
    points = check_waypoints("waypoints", waypoints, (3,))  # shape, finite, distinct legs
    if np.any(points[:, 2] < 0):
        row = int(np.argmax(points[:, 2] < 0))
        raise ValueError(f"waypoints must have depths >= 0 m (below the surface); "
                         f"waypoints[{row}] = {points[row].tolist()}")
    return points


def mission_parts(
    waypoints=None, *, params=None, model=None, current=None, guidance="ilos", heading="ismc",
    depth="smc", lookahead=LOOKAHEAD, switch_radius=SWITCH_RADIUS,
    reference=REFERENCE, depth_options=None, design_box=None,
):
    """Build the plant, guidance, autopilots and actuators of a mission.

    Parameters
    ----------
    waypoints : array_like, shape (n, 3), optional
        North, east, depth [m]; default :func:`survey_waypoints`.
    params : Remus6DOFParameters, optional
        The vehicle; default :meth:`Remus6DOFParameters.prestero`.
    model : Remus6DOFParameters, optional
        The autopilots' nominal vehicle; default `params`.
    current : OceanCurrent, optional
        The ocean current (:func:`ocean_current`); default none.
    guidance : {'los', 'ilos', 'alos'}, optional
        Line of sight, integral LOS (default) or 3-D adaptive LOS.
    heading : {'smc', 'ismc', 'pid'}, optional
        The finned heading autopilot (default ``'ismc'``; ``'pid'`` is
        :func:`pid_controller` on the model, its default gains).
    depth : {'smc', 'pid'}, optional
        The depth autopilot: sliding mode (default) or the successive-loop PID.
    lookahead : float, optional
        Look-ahead distance [m], > 0 (default ``LOOKAHEAD``, 10).
    switch_radius : float, optional
        Waypoint switching radius [m], > 0 (default ``SWITCH_RADIUS``, 10).
    reference : dict or None, optional
        :func:`reference_model`'s ``omega`` [rad/s] and ``max_rate`` [rad/s]
        between the LOS heading (renamed ``psi_ref``) and the heading
        autopilot, which then takes its ``psi_d``, ``r_d`` and ``rdot_d``
        (feedforward); default ``REFERENCE`` (1 rad/s, 15°/s). None: the
        LOS heading drives the autopilot directly. ALOS has its own observer
        and takes none.
    depth_options : dict, optional
        Keywords of the depth autopilot's builder; default
        ``DEPTH_POLES`` for ``depth='smc'``, none for ``'pid'``.
    design_box : float, optional
        The relative uncertainty the heading gains are designed for, in
        [0, 1) (default ``DESIGN_BOX`` = 0.08, about the largest the helper
        accepts for the ISMC at the trim speed; see :func:`design_sliding_gains`). A Monte
        Carlo over a wider box flies gains not designed for it.

    Returns
    -------
    MissionParts

    Raises
    ------
    TypeError
        If `params`, `model` or `current` is of the wrong type.
    ValueError
        If a choice or a number is invalid, or the gain helper refuses the
        design.

    Examples
    --------
    >>> from auv_control import mission_parts
    >>> parts = mission_parts()
    >>> [c.name for c in parts.controllers]
    ['ilos', 'ref', 'ismc', 'depth', 'speed']
    """
    points = _waypoints(waypoints)
    params = check_remus6dof("params", params)
    model = params if model is None else check_remus6dof("model", model)
    if current is not None and not isinstance(current, OceanCurrent):
        raise TypeError(f"current must be an OceanCurrent (ocean_current(...)) or None, got "
                        f"{type(current).__name__}")
    check_choice("guidance", guidance, GUIDANCE)
    check_choice("heading", heading, HEADING)
    check_choice("depth", depth, DEPTH)
    lookahead = check_real("lookahead", lookahead, positive=True)
    switch_radius = check_real("switch_radius", switch_radius, positive=True)

    plant = remus6dof_plant(params, current=current)
    u_trim = float(remus6dof_trim(remus6dof_plant(model)).states[0])
    limit = params.delta_max  # the fins' own limit (the controllers know the model's)
    # Every guidance gives psi_d (or psi_ref) and the path's depth z_d; the speed is held.
    inputs = {"u_d": u_trim}
    if guidance == "alos":
        guide = alos_guidance(points, lookahead, switch_radius=switch_radius)
    else:
        integral = {"integral_gain": ilos_gain(u_trim), "integral_frame": "earth"}
        guide = los_guidance(points, lookahead, switch_radius=switch_radius, depth=True,
                             name=guidance, **(integral if guidance == "ilos" else {}))
    command = {"output": "delta_r_c"}
    smooth = reference is not None and guidance != "alos"
    if smooth:
        guide = _renamed(guide, "psi_d", "psi_ref")
        command["feedforward"] = True
    if heading == "pid":
        pilot = pid_controller(model=model, u0=u_trim, name="pid", **command)
        gains = dict(pilot.params)
    else:
        a1, a2 = HEADING_SURFACE[heading]
        design_box = DESIGN_BOX if design_box is None else design_box
        design = design_sliding_gains(model, u0=u_trim, box=design_box, a1=a1, a2=a2)
        gains = {"a1": a1, "beta": design.beta, "eps": design.eps}
        if heading == "ismc":
            gains["a2"] = a2
            pilot = ismc_controller(model, u0=u_trim, **gains, **command)
        else:
            pilot = smc_controller(model, u0=u_trim, **gains, **command)
    if depth == "smc":
        deep = depth_smc_controller(model, u0=u_trim, **(depth_options or DEPTH_POLES))
    else:
        deep = depth_pid_controller(model, **(depth_options or {}))
    actuators = (
        rudder_actuator(name="rudder", input="delta_r_c", output="delta_r", max_angle=limit),
        rudder_actuator(name="stern", input="delta_s_c", output="delta_s", max_angle=limit),
        thrust_actuator(),
    )
    front = (guide, reference_model(**reference)) if smooth else (guide,)
    return MissionParts(plant, (*front, pilot, deep, remus6dof_speed_controller(model)),
                        actuators, inputs, points, current, gains, u_trim, lookahead,
                        switch_radius, model)


@dataclasses.dataclass(frozen=True)
class MissionResult:
    """One mission flown: the signals on the output times and the plan.

    Built by :func:`fly_mission` (and, one per run, by
    :func:`mission_monte_carlo`); every field is also an argument of the
    constructor, in this order.

    Parameters
    ----------
    time : ndarray
        Output times [s].
    signals : dict of ndarray
        By name: ``x``, ``y``, ``z`` [m], ``psi``, ``theta``, ``phi`` [rad],
        ``u`` [m/s], ``psi_d`` [rad], ``z_d`` [m], ``y_e`` [m] (cross-track
        error), ``delta_r``, ``delta_s`` [rad] (the fins) and
        ``delta_r_c``, ``delta_s_c`` [rad] (their commands), ``thrust`` [N],
        ``leg``.
    parts : MissionParts
    period : float
        The autopilot's sampling period [s].
    response : control.TimeResponseData or None
        The whole response of :func:`simulate_sampled` (None for a run of a
        Monte Carlo).

    Examples
    --------
    >>> from auv_control import fly_mission
    >>> res = fly_mission([[0, 0, 15], [60, 0, 15]], T=5.0)
    >>> res.time[-1], sorted(res.signals)[:4]
    (np.float64(5.0), ['delta_r', 'delta_r_c', 'delta_s', 'delta_s_c'])
    """

    time: np.ndarray
    signals: dict
    parts: MissionParts
    period: float
    response: object

    def metrics(self, acquisition=1.0, dwell=5.0):
        """The mission's numbers (:func:`mission_metrics`).

        Parameters
        ----------
        acquisition : float, optional
            The cross-track band [m] that marks a leg as acquired (default 1).
        dwell : float, optional
            How long [s] the error must stay in the band (default 5).

        Returns
        -------
        dict
            As :func:`mission_metrics`.

        Examples
        --------
        >>> from auv_control import fly_mission
        >>> m = fly_mission([[0, 0, 15], [60, 0, 15]], T=5.0).metrics()
        >>> m["cross_track_max_all"] < 0.1
        True
        """
        from .mission_metrics import mission_metrics

        return mission_metrics(self, acquisition=acquisition, dwell=dwell)

    def plot(self):
        """The plan view and the signals (:func:`plot_mission`).

        Returns
        -------
        plan, signals : matplotlib.figure.Figure
            As :func:`plot_mission`.

        Examples
        --------
        >>> from auv_control import fly_mission
        >>> plan, signals = fly_mission([[0, 0, 15], [60, 0, 15]], T=5.0).plot()
        >>> len(signals.axes)
        6
        """
        from ..plotting.mission import plot_mission

        return plot_mission(self)


def _horizon(waypoints, speed):
    """The path's length at `speed`, plus 60 s: :func:`fly_mission`'s default horizon [s]."""
    points = np.asarray(waypoints, dtype=float)
    length = float(np.sum(np.linalg.norm(np.diff(points, axis=0), axis=1)))
    return length / speed + 60.0


def _depth_guess(parts, autopilots):
    """Where the successive-loop depth PID's integrals hold the plant's trim (a start guess).

    At the trim ``theta_d = theta*`` (``kp_z z_int / T_z``, the depth error 0) and the
    stern plane ``delta_s* = ki_theta theta_int + k_w w*`` (``ssa(theta - theta_d) = 0``,
    ``q = 0``); :func:`trim_start` does not find them from zeros.
    """
    pid = [c for c in autopilots if {"z_int", "theta_int"} <= set(c.state_labels)]
    if not pid:
        return {}
    gains = pid[0].params
    if gains["kp_z"] == 0 or gains["ki_theta"] == 0:
        return {}  # no integral holds the trim there: trim_start searches from zeros
    current = parts.current
    plant = remus6dof_plant(parts.model, current=None if current is None or current.varying
                            else current)  # a vertical current changes the trim
    op = remus6dof_trim(plant)
    trim = dict(zip(plant.state_labels, op.states, strict=True))
    return {f"{pid[0].name}_z_int": trim["theta"] * gains["T_z"] / gains["kp_z"],
            f"{pid[0].name}_theta_int": (op.inputs[1] - gains["k_w"] * trim["w"])
            / gains["ki_theta"]}


def _initial_state(parts):
    """The autopilots' trim start at the first waypoint on the first leg's course, by name.

    The loop with its guidance has no isolated trim (any integral of the
    integral LOS is one: the heading follows it), so the trim is that of the
    autopilots alone with the course as their reference (:func:`trim_start`);
    the guidance starts on its first leg, with no integral, and an observer
    (ALOS) at the course.
    """
    first, second = parts.waypoints[0], parts.waypoints[1]
    course = float(np.arctan2(second[1] - first[1], second[0] - first[0]))
    guide, *autopilots = parts.controllers
    loop = closed_loop(parts.plant, autopilots, name="autopilots", actuators=list(parts.actuators))
    plant = parts.plant.name
    given = {f"{plant}_x": first[0], f"{plant}_y": first[1], f"{plant}_z": first[2],
             f"{plant}_psi": course}
    inputs = {name: course for name in ("psi_ref", "psi_d") if name in loop.input_labels}
    inputs.update(parts.inputs)
    if "z_d" not in inputs:
        inputs["z_d"] = float(first[2])
    given.update(_depth_guess(parts, autopilots))
    start = trim_start(loop, inputs=inputs, x0=given, moving=("x", "y"))
    states = dict(start.by_name)
    if "psi_d" in guide.state_labels:  # ALOS's observer, at rest on the course
        states[f"{guide.name}_psi_d"] = course
    return states


def fly_mission(
    waypoints=None, *, current=None, guidance="ilos", heading="ismc", depth="smc",
    period=0.05, T=None, dt=0.5, params=None, model=None, engine="auto",
    discretization="explicit", **options,
):
    """Fly a mission on the 6-DOF REMUS 100, the autopilot sampled at `period`.

    Parameters
    ----------
    waypoints : array_like, shape (n, 3), optional
        North, east, depth [m]; default :func:`survey_waypoints`.
    current : OceanCurrent, optional
        The ocean current; default none.
    guidance, heading, depth : str, optional
        As :func:`mission_parts` (defaults ``'ilos'``, ``'ismc'``, ``'smc'``).
    period : float, optional
        The autopilot's sampling period [s], > 0 (default 0.05: 20 Hz).
    T : float, optional
        Final time [s], > 0; default the path's length at the trim speed,
        plus 60 s.
    dt : float, optional
        Spacing of the output times [s], > 0 (default 0.5).
    params, model : Remus6DOFParameters, optional
        The vehicle and the autopilots' nominal model (default Prestero's).
    engine : {'auto', 'numpy', 'compiled'}, optional
        The engine of :func:`simulate_sampled` (default ``'auto'``).
    discretization : {'explicit', 'implicit'}, optional
        How the sliding-mode autopilots (the heading SMC or ISMC, the depth
        SMC) are discretised (:func:`sampled_controller`); default
        ``'explicit'``. The guidance, the PID autopilots and the speed PI are
        continuous laws with only the explicit (forward-Euler) one, and run
        so either way.
    **options
        More keywords of :func:`mission_parts` (``lookahead``,
        ``switch_radius``, ``design_box``, ...).

    Returns
    -------
    MissionResult

    Raises
    ------
    TypeError, ValueError
        If an argument is invalid (see :func:`mission_parts`).
    SimulationError
        If the simulation fails.

    Examples
    --------
    >>> import numpy as np
    >>> from auv_control import fly_mission, ocean_current
    >>> res = fly_mission([[0, 0, 15], [150, 0, 15]], current=ocean_current(0.3, np.pi / 2),
    ...                   T=60.0)
    >>> bool(abs(res.signals["y_e"][-1]) < 1.0)
    True
    """
    parts = mission_parts(waypoints, params=params, model=model, current=current,
                          guidance=guidance, heading=heading, depth=depth, **options)
    period = check_real("period", period, positive=True)
    dt = check_real("dt", dt, positive=True)
    T = (_horizon(parts.waypoints, parts.u_trim) if T is None
         else check_real("T", T, positive=True))
    times = np.arange(0.0, T + dt / 2, dt)
    inputs = dict(parts.inputs)
    if current is not None and current.varying:  # the plant's input V_c: its seeded series
        inputs["V_c"] = current.speed_series(times)
    discretization = check_discretization(discretization)
    schemes = [discretization if block_of(c).implicit is not None else "explicit"
               for c in parts.controllers]
    resp = simulate_sampled(parts.plant, list(parts.controllers), times, period=period,
                            actuator=list(parts.actuators), x0=_initial_state(parts),
                            inputs=inputs, engine=engine, discretization=schemes)
    return MissionResult(times, _signals(resp), parts, period, resp)


#: The signals a MissionResult keeps, by their loop names (the fins' commands too).
_SIGNALS = ("x", "y", "z", "psi", "theta", "phi", "u", "delta_r", "delta_s", "thrust",
            "psi_d", "y_e", "leg", "z_d", "delta_r_c", "delta_s_c")


def _signals(resp):
    """The kept signals of a response (every guidance outputs ``z_d``)."""
    labels = resp.output_labels
    return {key: np.asarray(resp.outputs[labels.index(key)]) for key in _SIGNALS
            if key in labels}


def _hydrodynamic(params):
    """Names of the hydrodynamic coefficients the Monte Carlo's box scales (not the propeller)."""
    return [k for k in params.as_dict() if k[0] in "XYZKMN" and "_" in k
            and k not in ("X_prop", "K_prop")]


def mission_monte_carlo(
    n_runs, waypoints=None, *, current=None, box=0.2, seed=0, period=0.05, T=None, dt=0.5,
    params=None, engine="auto", progress=None, chunk=100, **options,
):
    """Fly a mission ``n_runs`` times over a box of coefficients and random currents.

    Run ``i`` scales every hydrodynamic coefficient of the plant (the ``X_``,
    ``Y_``, ``Z_``, ``K_``, ``M_``, ``N_`` fields but the propeller's) by its
    own factor drawn uniformly from ``[1 - box, 1 + box]``, and puts the
    vehicle in a current of speed drawn uniformly from ``[0, speed]`` (the
    speed of `current`) toward a direction drawn uniformly from the whole
    circle; the autopilots keep the nominal model. All runs start from the
    nominal trim and run as batches of `chunk` runs
    (:func:`simulate_sampled_batch`, whose compiled engine keeps every
    sample of a batch in memory: about 0.6 GB for 100 runs of 600 s at 20 Hz
    on the 6-DOF).

    Parameters
    ----------
    n_runs : int
        Number of runs, >= 1.
    waypoints : array_like, shape (n, 3), optional
        As :func:`fly_mission`.
    current : OceanCurrent, optional
        Its speed is the largest the runs draw (default none: still water).
    box : float, optional
        Relative half-width of the coefficients' box, in [0, 1) (default 0.2).
    seed : int, optional
        Seed of the draws (default 0).
    period, T, dt, params, engine
        As :func:`fly_mission`.
    progress : callable, optional
        ``progress(done, total)``, called after each batch.
    chunk : int, optional
        Runs per batch, >= 1 (default 100).
    **options
        More keywords of :func:`mission_parts`.

    Returns
    -------
    list of dict
        One :func:`mission_metrics` dict per run, plus the run's draws under
        ``'current_speed'`` [m/s] and ``'current_direction'`` [rad].

    Raises
    ------
    TypeError, ValueError
        If an argument is invalid.

    Examples
    --------
    >>> from auv_control import mission_monte_carlo, ocean_current
    >>> runs = mission_monte_carlo(2, [[0, 0, 15], [60, 0, 15]],
    ...                            current=ocean_current(0.2, 0.0), T=20.0)
    >>> len(runs), sorted(runs[0])[:2]
    (2, ['acquisition_time_max', 'cross_track_max'])
    """
    from ..simulation.sampled_batch import simulate_sampled_batch
    from .mission_metrics import mission_metrics

    n_runs = check_count("n_runs", n_runs)
    chunk = check_count("chunk", chunk)
    box = check_box("box", box)
    if current is not None and current.varying:
        raise ValueError(f"mission_monte_carlo draws constant currents (speed and direction "
                         f"per run); got a varying current (sigma = {current.sigma!r} m/s): "
                         "give ocean_current(speed, direction) or fly it with fly_mission")
    parts = mission_parts(waypoints, params=params, current=current, **options)
    period = check_real("period", period, positive=True)
    dt = check_real("dt", dt, positive=True)
    T = (_horizon(parts.waypoints, parts.u_trim) if T is None
         else check_real("T", T, positive=True))
    times = np.arange(0.0, T + dt / 2, dt)
    nominal = parts.plant.params
    rng = np.random.default_rng(seed)
    draws = {name: nominal[name] * rng.uniform(1 - box, 1 + box, n_runs)
             for name in _hydrodynamic(check_remus6dof("params", params))}
    top = 0.0 if current is None else current.speed
    speed = rng.uniform(0.0, top, n_runs)
    direction = rng.uniform(0.0, 2 * np.pi, n_runs)
    draws.update(V_c=speed, beta_c=direction)
    start = _initial_state(parts)
    labels = parts.loop().state_labels
    unknown = set(start) - set(labels)
    if unknown:  # pragma: no cover - the start is named after the loop's own states
        raise RuntimeError(f"the trim start names states the loop lacks: {sorted(unknown)}")
    x0 = [start.get(label, 0.0) for label in labels]
    runs = []
    for first in range(0, n_runs, chunk):
        part = slice(first, min(first + chunk, n_runs))
        res = simulate_sampled_batch(
            parts.plant, list(parts.controllers), times, period=period,
            actuator=list(parts.actuators), x0=x0, inputs=parts.inputs,
            params={name: values[part] for name, values in draws.items()}, engine=engine)
        for i in range(part.stop - part.start):
            signals = {key: np.asarray(res.outputs[key][i]) for key in _SIGNALS
                       if key in res.outputs}
            metrics = mission_metrics(MissionResult(times, signals, parts, period, None))
            metrics.update(current_speed=float(speed[first + i]),
                           current_direction=float(direction[first + i]))
            runs.append(metrics)
        if progress is not None:
            progress(len(runs), n_runs)
    return runs
