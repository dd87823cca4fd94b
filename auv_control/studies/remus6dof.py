r"""Does the decoupled heading design hold on the 6-DOF REMUS? Heading steps, both models.

The heading autopilot is designed on the steering plane (sway, yaw, heading
at constant speed). Here it flies the full 6-DOF vehicle of
:func:`remus6dof_plant`, with a constant-depth stern-plane loop, from the
straight, level trim; the same autopilot on :func:`remus6dof_steering_plane`
(the same coefficients restricted to the plane at the trim's speed) is the
prediction the design relied on. The box corners scale groups of the
6-DOF plant's steering coefficients by 0.8 or 1.2 while the controller keeps
its nominal model; the corners run as one batch (:func:`batch_derivatives`).
"""

import dataclasses
import itertools

import numpy as np
from scipy.integrate import solve_ivp

from .._validation import check_box, check_real
from ..analysis.trim import remus6dof_trim, trim_start
from ..blocks.compose import batch_derivatives
from ..blocks.loop import closed_loop
from ..blocks.protocol import block_of
from ..controllers.remus6dof_autopilot import (
    remus6dof_depth_controller,
    remus6dof_heading_controller,
)
from ..simulation.response import DEFAULT_SOLVER, SimulationError, simulate
from ..vehicles.remus6dof import (
    ModelRangeError,
    check_remus6dof,
    remus6dof_plant,
    remus6dof_steering_plane,
)

__all__ = [
    "remus6dof_loop",
    "simulate_remus6dof",
    "remus6dof_heading_step",
    "HeadingStepResult",
]

#: Groups of steering coefficients scaled together at a box corner.
BOX_GROUPS = {
    "lift": ("Y_uv", "N_uv"),
    "damping": ("Y_ur", "N_ur"),
    "rudder": ("Y_uudr", "N_uudr"),
    "cross-flow": ("Y_vv", "N_rr"),
}

#: Solver settings for the 6-DOF loops: the package's RK45 tolerances and a
#: step bound well below the lightly damped roll mode's period (1.28 s at trim).
SOLVER = {**DEFAULT_SOLVER, "max_step": 0.05}


def remus6dof_loop(
    params=None, model=None, u0=None, heading=None, depth=None, name="remus6dof_loop",
):
    """Join the 6-DOF REMUS, the interim heading autopilot and the depth PID by the loop rule.

    :func:`closed_loop` of :func:`remus6dof_plant` and the two autopilots:
    the rudder and the stern plane are driven, the thrust stays an input
    (add :func:`remus6dof_speed_controller` and the actuators with
    :func:`closed_loop` for a loop that holds the speed too).

    Parameters
    ----------
    params : Remus6DOFParameters, optional
        The plant; default :meth:`Remus6DOFParameters.prestero`.
    model : Remus6DOFParameters, optional
        The controllers' nominal vehicle (closed over); default `params`.
    u0 : float, optional
        Speed [m/s] of the heading law's linear model; default the trim's.
    heading : dict, optional
        Gains for :func:`remus6dof_heading_controller` (``a1``, ``beta``, ``eps``).
    depth : dict, optional
        Gains for :func:`remus6dof_depth_controller` (``kp_z``, ``ki_z``,
        ``k_theta``, ``k_q``).
    name : str, optional
        System name (default ``'remus6dof_loop'``).

    Returns
    -------
    control.InterconnectedSystem
        Inputs ``psi_d`` [rad], ``thrust`` [N], ``d`` [N·m], ``z_d`` [m];
        states ``remus6dof_u`` ... ``remus6dof_psi`` and ``depth_z_int``;
        outputs the plant's states (last first, as :func:`closed_loop`
        orders them) and the controllers' outputs (``delta_r``, ``s``,
        ``e1``, ``delta_s``, ``e_z``); its ``block`` is the composed loop.

    Raises
    ------
    TypeError
        If `params` or `model` is not a Remus6DOFParameters, or a gain dict
        is not a dict.
    ValueError
        If a gain is invalid.

    Examples
    --------
    >>> from auv_control import remus6dof_loop
    >>> loop = remus6dof_loop()
    >>> loop.input_labels, loop.nstates
    (['psi_d', 'thrust', 'd', 'z_d'], 13)
    """
    params = check_remus6dof("params", params)
    model = params if model is None else check_remus6dof("model", model)
    for label, gains in (("heading", heading), ("depth", depth)):
        if gains is not None and not isinstance(gains, dict):
            raise TypeError(f"{label} must be a dict of gains, got {gains!r}")
    if u0 is None:
        u0 = float(remus6dof_trim(remus6dof_plant(model)).states[0])
    controllers = [remus6dof_heading_controller(model, u0, **(heading or {})),
                   remus6dof_depth_controller(model, **(depth or {}))]
    return closed_loop(remus6dof_plant(params), controllers, name=name)


def simulate_remus6dof(system, T, x0=None, inputs=None, params=None, **solver_options):
    """Simulate a 6-DOF REMUS system; leaving the model's range raises SimulationError.

    :func:`simulate` with the 6-DOF solver settings (``max_step`` 0.05 s),
    and :class:`ModelRangeError` from the plant (a non-finite state, pitch
    beyond 85°) turned into :class:`SimulationError` with its time and state.

    Parameters
    ----------
    system : control.NonlinearIOSystem
        :func:`remus6dof_plant`, :func:`remus6dof_loop` or another system
        containing the plant.
    T : array_like or float
        Output times [s], or the final time (sampled every 0.01 s).
    x0 : array_like or dict, optional
        Initial state, as :func:`simulate` takes it.
    inputs : dict, optional
        Inputs by name (numbers, arrays or callables of ``t``).
    params : dict, optional
        Parameter values by name.
    **solver_options
        Passed to ``scipy.integrate.solve_ivp``, over the defaults.

    Returns
    -------
    control.TimeResponseData
        As :func:`simulate`.

    Raises
    ------
    SimulationError
        If the integration fails, or the state leaves the model's range.
    TypeError, ValueError
        As :func:`simulate`; ValueError also for a fin input beyond its limit.

    Examples
    --------
    Started at 83° of pitch and pitching up, the vehicle passes 85°, where
    the model stops:

    >>> from auv_control import SimulationError, remus6dof_plant, simulate_remus6dof
    >>> try:
    ...     simulate_remus6dof(remus6dof_plant(), 2.0, x0={"u": 1.5, "theta": 1.45, "q": 1.0},
    ...                        inputs={"thrust": 3.86})
    ... except SimulationError as err:
    ...     print(str(err)[:35], "...", round(err.time, 3))
    pitch |theta| = 85.0° is beyond 85° ... 0.053
    """
    options = {**SOLVER, **solver_options}
    return simulate(system, T, x0=x0, params=params, inputs=inputs, **options)


@dataclasses.dataclass(frozen=True, eq=False)
class HeadingStepResult:
    """A heading step on the 6-DOF REMUS and on its steering plane (the study's result).

    Parameters
    ----------
    step : float
        The heading step [rad].
    time : ndarray, shape (n_t,)
        Output times [s].
    trim : dict
        The straight, level trim (states and fins by name).
    six_dof : dict of ndarray
        The nominal 6-DOF run: ``psi``, ``phi``, ``theta`` [rad], ``z`` [m],
        ``u`` [m/s], ``r`` [rad/s], ``delta_r``, ``delta_s`` [rad].
    plane : dict of ndarray
        The steering-plane prediction: ``psi``, ``r``, ``v``, ``delta_r``.
    corners : dict
        ``factors`` (n_c, n_groups) of the box corners, and ``psi``, ``phi``,
        ``theta``, ``z``, ``u`` (n_c, n_t) of the 6-DOF corners and ``psi_plane``
        of the plane's.
    groups : tuple of str
        The names of the coefficient groups, in the order of ``factors``.

    Examples
    --------
    >>> from auv_control import HeadingStepResult
    >>> "plane" in HeadingStepResult.__dataclass_fields__
    True
    """

    step: float
    time: np.ndarray
    trim: dict
    six_dof: dict
    plane: dict
    corners: dict
    groups: tuple


def _batch(block, n, x0, inputs, params, times):
    rhs = batch_derivatives(block, n, lambda t: inputs, params)
    y0 = np.repeat(np.asarray(x0, dtype=float)[:, None], n, axis=1).reshape(-1)
    try:
        sol = solve_ivp(rhs, (times[0], times[-1]), y0, t_eval=times, **SOLVER)
    except ModelRangeError as err:
        raise SimulationError(
            err.reason, err.time or 0.0, err.state,
            hint="a box corner left the 6-DOF model's range",
        ) from err
    if not sol.success:
        raise SimulationError(f"a batch of {block.name!r} failed ({sol.message})", sol.t[-1], {})
    return sol.y.reshape(len(block.states), n, -1)


def remus6dof_heading_step(step, T=60.0, dt=0.1, params=None, box=0.2, heading=None, depth=None):
    """Run a heading step on the 6-DOF REMUS and on its steering plane, with the box corners.

    Parameters
    ----------
    step : float
        Heading step [rad] from the trim heading 0 (e.g. ``np.radians(30)``).
    T : float, optional
        Final time [s], > 0; default 60.
    dt : float, optional
        Output spacing [s], > 0; default 0.1.
    params : Remus6DOFParameters, optional
        The nominal vehicle (plant and controllers' model); default Prestero's.
    box : float, optional
        Relative half-width of the box, in [0, 0.5); corners scale each group
        of :data:`BOX_GROUPS` by ``1 - box`` or ``1 + box`` (default 0.2, the
        ±20 %). 0 runs no corners. The corners start from the nominal
        trim (their own trims differ: the envelope holds that transient).
    heading : dict, optional
        Heading gains (see :func:`remus6dof_heading_controller`).
    depth : dict, optional
        Depth gains (see :func:`remus6dof_depth_controller`).

    Returns
    -------
    HeadingStepResult

    Raises
    ------
    TypeError, ValueError
        If an argument is invalid.
    SimulationError
        If a run fails or leaves the model's range.

    Examples
    --------
    >>> import numpy as np
    >>> from auv_control import remus6dof_heading_step
    >>> res = remus6dof_heading_step(np.radians(10), T=20.0, box=0.0)
    >>> round(float(np.degrees(res.six_dof["psi"][-1])), 1)  # the roll-coupled offset
    10.3
    """
    step = check_real("step", step)
    T = check_real("T", T, positive=True)
    dt = check_real("dt", dt, positive=True)
    box = check_box("box", box, upper=0.5)
    params = check_remus6dof("params", params)
    times = np.arange(0.0, T + dt / 2, dt)

    plant = remus6dof_plant(params)
    op = remus6dof_trim(plant)
    trim = dict(zip(plant.state_labels, op.states.tolist(), strict=True))
    trim.update(delta_r=float(op.inputs[0]), delta_s=float(op.inputs[1]))
    u_trim = trim["u"]
    loop = remus6dof_loop(params, u0=u_trim, heading=heading, depth=depth)
    # The loop's own trim start for a heading 0: the plant at its trim with the heading at
    # the law's steady offset, the depth integral where the PID gives the trim's stern plane.
    start = trim_start(loop, inputs={"z_d": trim["z"], "thrust": params.X_prop})
    x0 = start.states
    signals = {"psi_d": step, "z_d": trim["z"], "thrust": params.X_prop}
    resp = simulate_remus6dof(loop, times, x0=x0, inputs=signals)
    six = {k: resp.outputs[k] for k in ("psi", "phi", "theta", "z", "u", "r", "delta_r",
                                         "delta_s")}

    plane_sys = closed_loop(
        remus6dof_steering_plane(params, u_trim),
        remus6dof_heading_controller(params, u_trim, **(heading or {})), name="plane_loop",
    )
    # The plane starts from its own equilibrium (v = r = 0 with the rudder at zero), the
    # state a design on the plane assumes; the 6-DOF trim's small sway v* is not part of it.
    plane_x0 = [0.0, 0.0, 0.0]
    presp = simulate(plane_sys, times, x0=plane_x0, psi_d=step, **SOLVER)
    plane = {k: presp.outputs[k] for k in ("psi", "r", "v", "delta_r")}

    corners = {}
    groups = tuple(BOX_GROUPS)
    if box > 0:
        factors = np.array(list(itertools.product((1 - box, 1 + box), repeat=len(groups))))
        n = len(factors)
        scaled = {}
        for j, group in enumerate(groups):
            for name in BOX_GROUPS[group]:
                scaled[name] = getattr(params, name) * factors[:, j]
        loop_block = block_of(loop)
        states = loop_block.states
        given = {"psi_d": step, "z_d": trim["z"], "thrust": params.X_prop}
        inputs = [given.get(u, 0.0) for u in loop_block.inputs]
        y = _batch(loop_block, n, x0, inputs, scaled, times)
        plane_block = block_of(plane_sys)
        yp = _batch(plane_block, n, plane_x0, [step, 0.0], scaled, times)
        psi_plane = yp[plane_block.states.index("remus_plane_psi")]
        corners = {"factors": factors, "psi_plane": psi_plane}
        for key in ("psi", "phi", "theta", "z", "u"):
            corners[key] = y[states.index(f"remus6dof_{key}")]
    return HeadingStepResult(step, times, trim, six, plane, corners, groups)
