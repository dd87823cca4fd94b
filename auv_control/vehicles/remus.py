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
"""

from .._validation import check_name, check_real
from ..blocks.protocol import Block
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


def remus_steering_plant(params=None, u0=1.5, name="remus"):
    """Build the REMUS 100 steering plant (Prestero 2001) as a python-control IO system.

    Parameters
    ----------
    params : RemusParameters, optional
        The coefficients; default :meth:`RemusParameters.prestero`.
    u0 : float, optional
        Surge speed [m/s], > 0 (default 1.5, REMUS 100's cruise speed). It is
        a python-control parameter, ``'u0'``, so one run can change it.
    name : str, optional
        System name (default ``'remus'``).

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``delta`` (rudder angle [rad], positive gives a negative yaw
        moment) and ``d`` (disturbance yaw moment [N·m]); states and outputs
        ``v`` [m/s], ``r`` [rad/s], ``psi`` [rad]; parameters the coefficients
        under their field names and ``u0``.

    Raises
    ------
    TypeError
        If `params` is not a :class:`RemusParameters` (a
        :class:`SteeringParameters` included), `u0` not a number or `name`
        not a str.
    ValueError
        If `u0` is not finite and positive.

    See Also
    --------
    RemusParameters, remus_derivatives, rudder_actuator

    Examples
    --------
    The straight course is unstable: one eigenvalue of the linearisation is
    positive.

    >>> import control as ct, numpy as np
    >>> from auv_control import remus_steering_plant
    >>> lin = ct.linearize(remus_steering_plant(), [0, 0, 0], [0, 0])
    >>> np.sort(lin.poles().real).round(3)
    array([-2.274,  0.   ,  0.995])
    """
    params = check_remus("params", params)
    u0 = check_real("u0", u0, positive=True)
    return Block(
        check_name("name", name),
        inputs=("delta", "d"),
        outputs=STATES,
        states=STATES,
        update=_plant_update,
        params=params.as_dict() | {"u0": u0},
    ).nlsys()
