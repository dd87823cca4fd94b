r"""Actuators: a first-order lag toward the saturated command, with an optional rate limit.

One equation serves the rudder (angles), a yaw-moment actuator (N·m) and the
propeller (N):

.. math::

    \dot\delta = \mathrm{clip}\!\left(
        \frac{\mathrm{clip}(\delta_c, \delta_{min}, \delta_{max}) - \delta}{T},
        -\dot\delta_{max}, \dot\delta_{max}\right),

with ``delta_min = -delta_max`` for the fins and the moment (symmetric
limits) and ``delta_min = 0`` for the propeller, whose thrust has no
negative side (REMUS does not reverse its propeller; Prestero's model has
only forward thrust).

The right-hand side is continuous and piecewise smooth (two clips, no
switching on a sign), so an adaptive solver steps through the limits without
crawling; and since the lag moves ``delta`` toward a value inside the limits,
``delta_min <= delta <= delta_max`` holds for all time once it holds at the
start.

The solver's own steps keep to that (RK45 at its default tolerances, on a
square-wave command well past the limit). The values python-control
*reports* between steps need not: they come from RK45's dense-output
polynomial, and once the fin rests at its target the steps grow to the edge
of RK45's stability region (``h`` about 3 ``T``), where that polynomial
overshoots the limit, by milliradians at the default tolerances (the gallery
example ``plot_remus_steering.py`` prints the numbers). So the output is the
state clipped to the limits: what the plant and the figures get never
exceeds them.
"""

import numpy as np

from .._validation import check_name, check_real
from ..blocks.protocol import Block
from .remus6dof_parameters import FIELDS

__all__ = ["rudder_actuator", "moment_actuator", "thrust_actuator"]

#: The REMUS fin limit of Python Vehicle Simulator [rad] (15°).
FIN_LIMIT = float(np.radians(15.0))

#: The propeller's thrust limit as a multiple of Prestero's nominal thrust
#: ``X_prop`` (3.86 N at 1500 rpm). Three times it holds ``sqrt(3)`` times the
#: nominal speed against the axial drag ``X_uu u|u|``: 2.67 m/s for Prestero's
#: vehicle, just above the REMUS 100's top speed of 2.5 m/s (Fossen's MSS and
#: Python Vehicle Simulator, ``remus100``), so that the top speed is reachable
#: with 1.5 N to spare for accelerating. The propeller's roll torque at the
#: limit, ``3 |K_prop|`` = 1.63 N·m, is well inside the restoring moment
#: ``z_g W`` = 5.86 N·m (a trim exists up to 41.7 N: :func:`remus6dof_trim`).
THRUST_FACTOR = 3.0

#: The propeller's thrust limit [N] for Prestero's vehicle, ``THRUST_FACTOR * X_prop`` = 11.58 N.
THRUST_LIMIT = THRUST_FACTOR * FIELDS["X_prop"][0]


def clip(x, low, high):
    """``np.clip(x, low, high)``, cheap on one run's scalars (private helper).

    On floats it is Python's ``min(max(x, low), high)``: the same number as
    numpy's (a NaN stays NaN) at a tenth of the cost of a numpy call on a
    scalar, which matters on a right-hand side called thousands of times per
    run. Anything else (a batch's arrays) goes to ``np.minimum`` and
    ``np.maximum``, which is what ``np.clip`` computes.
    """
    if isinstance(x, float) and isinstance(low, float) and isinstance(high, float):
        return min(max(x, low), high)
    return np.minimum(np.maximum(x, low), high)


def check_max_angle(max_angle, name="max_angle"):
    """Return `max_angle` [rad] if it is a fin limit in (0, pi/2); else raise (private helper).

    The one check of a fin limit, used by :func:`rudder_actuator`, the
    finned controllers and :func:`design_sliding_gains`.
    """
    max_angle = check_real(name, max_angle, positive=True)
    if not max_angle < np.pi / 2:
        raise ValueError(
            f"{name} must be an angle in (0, pi/2) rad, got {max_angle!r} rad "
            f"= {np.degrees(max_angle):.4g}°; give radians (np.radians(15))"
        )
    return max_angle


def _check_rate(max_rate):
    if max_rate is None:
        return np.inf
    return check_real("max_rate", max_rate, positive=True)


def _lag(name, input, output, time_constant, limit, max_rate, lower=None):
    """The actuator block: a first-order lag toward the command clipped to its limits.

    The upper limit is the python-control parameter ``<name>_max``; the lower
    one is ``-<name>_max`` (symmetric: the fins and the moment) when `lower`
    is None, else the fixed number `lower` (the propeller's 0), closed over.
    """
    check_name("name", name)
    check_name("input", input)
    check_name("output", output)
    if input == output:
        raise ValueError(f"input and output must differ, both are {input!r}")
    keys = (f"{name}_time_constant", f"{name}_max", f"{name}_max_rate")

    if lower is None:
        def limits(p):
            return -p[keys[1]], p[keys[1]]
    else:
        def limits(p):
            return lower, p[keys[1]]

    def update(t, x, u, p):
        low, high = limits(p)
        target = clip(u[0], low, high)
        rate = p[keys[2]]
        return [clip((target - x[0]) / p[keys[0]], -rate, rate)]

    def clipped(t, x, u, p):
        # The exact solution and the solver's steps stay inside; RK45's dense
        # output between long steps may not (module notes): clip the output.
        return [clip(x[0], *limits(p))]

    return Block(
        name,
        inputs=(input,),
        outputs=(output,),
        states=(output,),
        update=update,
        output=clipped,
        feedthrough=False,
        params=dict(zip(keys, (time_constant, limit, max_rate), strict=True)),
    ).nlsys()


def rudder_actuator(
    time_constant=0.1, max_angle=FIN_LIMIT, max_rate=None, name="rudder", *,
    input="delta_c", output="delta",
):
    """Build a fin actuator: first-order lag, angle limit and optional rate limit.

    Parameters
    ----------
    time_constant : float, optional
        Time constant of the lag [s], > 0 (default 0.1, the REMUS fin's).
    max_angle : float, optional
        Fin limit [rad], in (0, pi/2) (default 15° = 0.2618 rad, Python
        Vehicle Simulator's REMUS; MSS uses 20°).
    max_rate : float, optional
        Rate limit [rad/s], > 0; default None (no rate limit, none is
        published for REMUS).
    name : str, optional
        System name (default ``'rudder'``); the python-control parameters are
        ``<name>_time_constant``, ``<name>_max`` and ``<name>_max_rate`` (inf
        without a rate limit), so one run can change them.
    input, output : str, optional
        Names of the command and of the fin angle (default ``'delta_c'`` and
        ``'delta'``).

    Returns
    -------
    control.NonlinearIOSystem
        Input the commanded angle [rad]; state and output the fin angle
        [rad] (the output clipped to ``max_angle``; the state keeps to it at
        the solver's steps, not always in its dense output: module notes).

    Raises
    ------
    TypeError
        If a number is not a real number or a name not a str.
    ValueError
        If `time_constant` or `max_rate` is not positive, `max_angle` is not
        in (0, pi/2), or `input` equals `output`.

    See Also
    --------
    moment_actuator, remus_steering_plant

    Examples
    --------
    >>> import numpy as np
    >>> from auv_control import rudder_actuator
    >>> fin = rudder_actuator(max_angle=np.radians(15))
    >>> fin.input_labels, fin.state_labels
    (['delta_c'], ['delta'])
    >>> round(float(fin.dynamics(0, [0.0], [1.0])[0]), 4)  # toward 15°, not 1 rad: 0.2618 / 0.1
    2.618
    """
    time_constant = check_real("time_constant", time_constant, positive=True)
    max_angle = check_max_angle(max_angle)
    return _lag(name, input, output, time_constant, max_angle, _check_rate(max_rate))


def moment_actuator(
    max_moment, time_constant=0.1, max_rate=None, name="actuator", *,
    input="tau_c", output="tau",
):
    """Build a yaw-moment actuator for the paper's plant: lag, moment limit, rate limit.

    The equation of :func:`rudder_actuator`, in N·m: it puts a finite,
    lagging actuator between the paper's controller (output ``tau``) and its
    plant (input ``tau``).

    Parameters
    ----------
    max_moment : float
        Largest yaw moment [N·m], > 0.
    time_constant : float, optional
        Time constant of the lag [s], > 0 (default 0.1).
    max_rate : float, optional
        Rate limit [N·m/s], > 0; default None (none).
    name : str, optional
        System name (default ``'actuator'``); parameters ``<name>_time_constant``,
        ``<name>_max``, ``<name>_max_rate``.
    input, output : str, optional
        Names of the command and of the moment (default ``'tau_c'``, ``'tau'``).

    Returns
    -------
    control.NonlinearIOSystem
        Input the commanded moment [N·m]; state and output the delivered
        one (the output clipped to ``max_moment``).

    Raises
    ------
    TypeError
        If a number is not a real number or a name not a str.
    ValueError
        If a number is not positive, or `input` equals `output`.

    See Also
    --------
    rudder_actuator, thrust_actuator

    Examples
    --------
    >>> from auv_control import moment_actuator
    >>> act = moment_actuator(50.0)
    >>> act.input_labels, act.output_labels, act.params["actuator_max"]
    (['tau_c'], ['tau'], 50.0)
    """
    max_moment = check_real("max_moment", max_moment, positive=True)
    time_constant = check_real("time_constant", time_constant, positive=True)
    return _lag(name, input, output, time_constant, max_moment, _check_rate(max_rate))


def thrust_actuator(
    time_constant=1.0, max_thrust=THRUST_LIMIT, name="propeller", *,
    input="thrust_c", output="thrust",
):
    """Build the propeller: a first-order lag on the thrust, limited to [0, max_thrust].

    The equation of :func:`rudder_actuator`, in N, with a one-sided limit:
    the REMUS propeller only pushes (the plant's ``thrust`` and its roll
    torque ``(K_prop / X_prop) thrust`` are Prestero's forward-running
    propeller), so a negative command gives zero thrust, not a reverse one.
    No rate limit.

    Parameters
    ----------
    time_constant : float, optional
        Time constant of the lag [s], > 0. Default 1.0 s: a choice, since
        Prestero (2001) models the thrust as constant and gives none; it is
        the propeller time constant of Fossen's REMUS 100 (Python Vehicle
        Simulator's ``remus100``, ``T_n = 1`` s), which lags the propeller's
        revolutions; the thrust goes with their square, so a lag on the
        thrust is its small-signal equivalent about a running speed.
    max_thrust : float, optional
        Largest thrust [N], > 0. Default :data:`THRUST_LIMIT`, three times
        Prestero's ``X_prop`` (11.58 N): it holds 2.67 m/s against Prestero's
        axial drag, just above the REMUS 100's 2.5 m/s top speed.
    name : str, optional
        System name (default ``'propeller'``); the python-control parameters
        are ``<name>_time_constant``, ``<name>_max`` and ``<name>_max_rate``
        (inf: no rate limit).
    input, output : str, optional
        Names of the command and of the thrust (default ``'thrust_c'`` and
        ``'thrust'``, the 6-DOF plant's input).

    Returns
    -------
    control.NonlinearIOSystem
        Input the commanded thrust [N]; state and output the thrust [N]
        (the output clipped to ``[0, max_thrust]``).

    Raises
    ------
    TypeError
        If a number is not a real number or a name not a str.
    ValueError
        If `time_constant` or `max_thrust` is not positive, or `input`
        equals `output`.

    See Also
    --------
    rudder_actuator, remus6dof_speed_controller, remus6dof_plant

    Examples
    --------
    A reverse command drives the thrust toward 0, not below it; a command
    past the limit toward 11.58 N:

    >>> from auv_control import thrust_actuator
    >>> prop = thrust_actuator()
    >>> prop.input_labels, prop.output_labels
    (['thrust_c'], ['thrust'])
    >>> float(prop.dynamics(0, [2.0], [-5.0])[0])  # (0 - 2) / 1.0
    -2.0
    >>> round(float(prop.dynamics(0, [2.0], [50.0])[0]), 2)  # (11.58 - 2) / 1.0
    9.58
    """
    time_constant = check_real("time_constant", time_constant, positive=True)
    max_thrust = check_real("max_thrust", max_thrust, positive=True)
    return _lag(name, input, output, time_constant, max_thrust, np.inf, lower=0.0)
