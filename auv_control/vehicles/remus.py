r"""The REMUS 100 steering plane (Prestero 2001), written once, and its plant.

Surge speed ``u = u0`` constant, no heave, roll or pitch; ``delta`` the rudder
angle (Prestero's sign: positive ``delta`` gives a negative yaw moment),
``d`` a yaw-moment disturbance:

.. math::

    \begin{bmatrix} m - Y_{\dot v} & m x_g - Y_{\dot r} \\
                    m x_g - N_{\dot v} & I_z - N_{\dot r} \end{bmatrix}
    \begin{bmatrix} \dot v \\ \dot r \end{bmatrix} =
    \begin{bmatrix}
      Y_{v|v|} v|v| + Y_{r|r|} r|r| + Y_{uv} u v + (Y_{ur} - m) u r + Y_{uu\delta_r} u^2 \delta \\
      N_{v|v|} v|v| + N_{r|r|} r|r| + N_{uv} u v + (N_{ur} - m x_g) u r
        + N_{uu\delta_r} u^2 \delta + d
    \end{bmatrix}, \qquad \dot\psi = r.

The 2x2 mass matrix is solved in closed form (Cramer's rule), so every
function takes numbers or arrays of shape ``(N,)`` alike.

``v`` and ``u0`` are velocities **relative to the water**. With a position
(``remus_steering_plant(position=True)``, or with a ``current``) the plant
also integrates the NED position ``x`` (north), ``y`` (east) by
:func:`plane_kinematics`, where an ocean current enters, and only there
(the relative-velocity formulation of :mod:`.current`).
"""

from .._validation import check_name, check_real
from ..blocks.protocol import Block
from .current import check_current, plane_kinematics
from .dynamics import STATES, stacked
from .remus_parameters import check_remus, mass_matrix

__all__ = ["remus_forces", "remus_derivatives", "remus_yaw_acceleration", "remus_steering_plant"]


def remus_forces(v, r, delta, p):
    """Sway force and yaw moment of the steering plane, the right-hand side before ``d`` [N, N·m].

    Parameters
    ----------
    v : float or ndarray
        Sway velocity [m/s].
    r : float or ndarray
        Yaw rate [rad/s].
    delta : float or ndarray
        Rudder angle [rad].
    p : Mapping
        Coefficients by field name (a :class:`RemusParameters`' ``as_dict()``)
        and the surge speed ``'u0'`` [m/s]; values may be arrays.

    Returns
    -------
    Y, N : float or ndarray
        ``Y_vv v|v| + Y_rr r|r| + Y_uv u v + (Y_ur - m) u r + Y_uudr u² delta``
        [N] and ``N_vv v|v| + N_rr r|r| + N_uv u v + (N_ur - m x_g) u r +
        N_uudr u² delta`` [N·m].

    Examples
    --------
    >>> from auv_control import RemusParameters, remus_forces
    >>> p = RemusParameters.prestero().as_dict() | {"u0": 1.0}
    >>> [round(float(f), 6) for f in remus_forces(0.0, 0.0, 1.0, p)]  # the rudder's alone
    [9.64, -6.15]
    """
    u = p["u0"]
    Y = (
        p["Y_vv"] * v * abs(v) + p["Y_rr"] * r * abs(r) + p["Y_uv"] * u * v
        + (p["Y_ur"] - p["m"]) * u * r + p["Y_uudr"] * u * u * delta
    )
    N = (
        p["N_vv"] * v * abs(v) + p["N_rr"] * r * abs(r) + p["N_uv"] * u * v
        + (p["N_ur"] - p["m"] * p["x_g"]) * u * r + p["N_uudr"] * u * u * delta
    )
    return Y, N


def _solve(matrix, Y, N):
    """``(v', r')`` from ``M [v', r'] = [Y, N]`` by Cramer's rule (``matrix = mass_matrix(p)``)."""
    m11, m12, m21, m22 = matrix
    det = m11 * m22 - m12 * m21
    return (m22 * Y - m12 * N) / det, (m11 * N - m21 * Y) / det


def remus_derivatives(x, delta, d, p):
    """Time derivative of the REMUS steering state ``(v, r, psi)``.

    Parameters
    ----------
    x : array_like, shape (3,) or (3, N)
        Sway velocity [m/s], yaw rate [rad/s], heading [rad]; one column per
        vehicle for a batch.
    delta : float or array_like, shape (N,)
        Rudder angle [rad].
    d : float or array_like, shape (N,)
        Disturbance yaw moment [N·m].
    p : Mapping
        Coefficients by field name and ``'u0'`` [m/s] (arrays allowed).

    Returns
    -------
    ndarray, shape like `x`
        ``(v', r', psi')`` [m/s², rad/s², rad/s].

    Examples
    --------
    >>> from auv_control import RemusParameters, remus_derivatives
    >>> p = RemusParameters.prestero().as_dict() | {"u0": 1.5}
    >>> remus_derivatives([0.0, 0.0, 0.0], 0.0, 0.0, p) + 0.0  # straight: an equilibrium
    array([0., 0., 0.])
    """
    v, r = x[0], x[1]
    Y, N = remus_forces(v, r, delta, p)
    v_dot, r_dot = _solve(mass_matrix(p), Y, N + d)
    return stacked(v_dot, r_dot, r)


def remus_yaw_acceleration(v, r, p, rudder=None):
    r"""The yaw acceleration as affine in the rudder: ``r' = a(v, r) + b delta + c d``.

    From the second row of the solved mass matrix, so the rudder's sway force
    ``Y_uudr u² delta`` is accounted for through the coupling
    ``m x_g - N_vdot``:
    ``b = u² (M11 N_uudr - M21 Y_uudr) / det M``, ``c = M11 / det M``.

    Parameters
    ----------
    v : float or ndarray
        Sway velocity [m/s].
    r : float or ndarray
        Yaw rate [rad/s].
    p : Mapping
        Coefficients by field name and ``'u0'`` [m/s].
    rudder : tuple of two floats, optional
        ``(b, c)`` as this function returns them for the same `p`, computed
        once by the caller (they do not depend on ``v`` and ``r``): a
        controller's nominal model evaluates them at build time.

    Returns
    -------
    a : float or ndarray
        Yaw acceleration with the rudder at zero and no disturbance [rad/s²].
    b : float or ndarray
        Rudder effectiveness [rad/s² per rad]; negative (Prestero's sign).
    c : float or ndarray
        Effect of the disturbance moment [rad/s² per N·m].

    Examples
    --------
    >>> from auv_control import RemusParameters, remus_yaw_acceleration
    >>> p = RemusParameters.prestero().as_dict() | {"u0": 1.5}
    >>> a, b, c = remus_yaw_acceleration(0.0, 0.0, p)
    >>> round(float(b), 4), round(float(c), 4)
    (-1.5958, 0.1209)
    """
    matrix = mass_matrix(p)
    _, a = _solve(matrix, *remus_forces(v, r, 0.0, p))
    if rudder is not None:
        return (a, *rudder)
    zero = 0.0 * p["u0"]
    _, b = _solve(matrix, *remus_forces(zero, zero, 1.0, p))
    _, c = _solve(matrix, zero, 1.0 + zero)
    return a, b, c


def _plant_update(t, x, u, params):
    return remus_derivatives(x, u[0], u[1], params)


#: States of the steering plant with its NED position.
POSITION_STATES = STATES + ("x", "y")


def _positioned(x, delta, d, V_c, p):
    """``(v', r', psi', x', y')``: the steering plane and its kinematics in a current."""
    v, r, psi = x[0], x[1], x[2]
    Y, N = remus_forces(v, r, delta, p)
    v_dot, r_dot = _solve(mass_matrix(p), Y, N + d)
    x_dot, y_dot = plane_kinematics(psi, p["u0"], v, V_c, p["beta_c"])
    return stacked(v_dot, r_dot, r, x_dot, y_dot)


def _position_update(t, x, u, params):
    return _positioned(x, u[0], u[1], params["V_c"], params)


def _varying_update(t, x, u, params):
    return _positioned(x, u[0], u[1], u[2], params)


def remus_steering_plant(params=None, u0=1.5, name="remus", *, current=None, position=None):
    """Build the REMUS 100 steering plant (Prestero 2001) as a python-control IO system.

    Parameters
    ----------
    params : RemusParameters, optional
        The coefficients; default :meth:`RemusParameters.prestero`.
    u0 : float, optional
        Surge speed through the water [m/s], > 0 (default 1.5, REMUS 100's
        cruise speed). It is a python-control parameter, ``'u0'``, so one
        run can change it.
    name : str, optional
        System name (default ``'remus'``).
    current : OceanCurrent, optional
        An ocean current (:func:`ocean_current`), horizontal (``vertical =
        0``: the plane has no depth); default None, still water. It moves
        the position only: ``v`` and ``u0`` are relative to the water, and
        ``v, r, psi`` follow the same equations with or without it.
    position : bool, optional
        Whether the plant integrates its NED position ``x`` (north), ``y``
        (east) [m]. Default: True when a `current` is given, else False (the
        three-state plant, unchanged).

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``delta`` (rudder angle [rad], positive gives a negative yaw
        moment) and ``d`` (disturbance yaw moment [N·m]); states and outputs
        ``v`` [m/s], ``r`` [rad/s], ``psi`` [rad]; parameters the coefficients
        under their field names and ``u0``.

        With a position the states and outputs are ``v, r, psi, x, y``, with
        ``x' = u0 cos psi - v sin psi + V_c cos beta_c`` and ``y' = u0 sin
        psi + v cos psi + V_c sin beta_c`` (:func:`plane_kinematics`), and
        the parameters also ``V_c`` [m/s] and ``beta_c`` [rad] (the
        current's, or 0), so that a run or a batch can set them. A varying
        current (``sigma > 0``) makes the speed a third input ``V_c`` [m/s]
        instead of a parameter, fed over time, e.g. with
        ``current.speed_series(times)``.

    Raises
    ------
    TypeError
        If `params` is not a :class:`RemusParameters` (a
        :class:`SteeringParameters` included), `u0` not a number, `name`
        not a str, `current` not an OceanCurrent or None, or `position` not
        a bool or None.
    ValueError
        If `u0` is not finite and positive, `current` has a vertical
        component, or ``position=False`` is given with a `current`.

    See Also
    --------
    RemusParameters, remus_derivatives, rudder_actuator, ocean_current, plane_kinematics

    Examples
    --------
    The straight course is unstable: one eigenvalue of the linearisation is
    positive.

    >>> import control as ct, numpy as np
    >>> from auv_control import remus_steering_plant
    >>> lin = ct.linearize(remus_steering_plant(), [0, 0, 0], [0, 0])
    >>> np.sort(lin.poles().real).round(3)
    array([-2.274,  0.   ,  0.995])

    Heading north in a 0.3 m/s current toward east, the vehicle drifts east
    while its heading dynamics do not notice:

    >>> from auv_control import ocean_current, simulate
    >>> plant = remus_steering_plant(current=ocean_current(0.3, np.pi / 2))
    >>> plant.state_labels, plant.params["V_c"]
    (['v', 'r', 'psi', 'x', 'y'], 0.3)
    >>> resp = simulate(plant, 10.0)
    >>> [round(float(resp.states[k][-1]), 6) for k in ("x", "y")]  # m: u0 t north, V_c t east
    [15.0, 3.0]

    A varying current: its speed is an input, fed from the seeded series.

    >>> gusty = ocean_current(0.3, np.pi / 2, time_constant=60.0, sigma=0.05, seed=2)
    >>> plant = remus_steering_plant(current=gusty)
    >>> plant.input_labels, "V_c" in plant.params
    (['delta', 'd', 'V_c'], False)
    >>> t = np.linspace(0.0, 10.0, 101)
    >>> resp = simulate(plant, t, inputs={"V_c": gusty.speed_series(t)})
    >>> bool(abs(resp.states["y"][-1] - np.trapezoid(gusty.speed_series(t), t)) < 1e-5)
    True
    """
    params = check_remus("params", params)
    u0 = check_real("u0", u0, positive=True)
    name = check_name("name", name)
    current = check_current("current", current)
    if position is not None and not isinstance(position, bool):
        raise TypeError(f"position must be True, False or None, got {position!r}")
    if position is None:
        position = current is not None
    if current is not None and not position:
        raise ValueError(
            "position=False refuses a current: the current moves only the position "
            "(v, r, psi are relative to the water), so a plant without x, y cannot carry "
            "it; pass position=True or None, or current=None"
        )
    if current is not None and current.vertical != 0:
        raise ValueError(
            f"current has a vertical component w_c = {current.vertical!r} m/s, which the "
            "steering plane (no depth state) cannot carry; use ocean_current(..., "
            "vertical=0.0), or remus6dof_plant for a 3-D current"
        )
    values = params.as_dict() | {"u0": u0}
    if not position:
        return Block(name, inputs=("delta", "d"), outputs=STATES, states=STATES,
                     update=_plant_update, params=values).nlsys()
    flow = {"V_c": 0.0, "beta_c": 0.0} if current is None else {
        "V_c": current.speed, "beta_c": current.direction}
    varying = current is not None and current.varying
    if varying:
        del flow["V_c"]
    return Block(
        name,
        inputs=("delta", "d", "V_c") if varying else ("delta", "d"),
        outputs=POSITION_STATES,
        states=POSITION_STATES,
        update=_varying_update if varying else _position_update,
        params=values | flow,
    ).nlsys()
