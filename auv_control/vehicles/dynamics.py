r"""Equations of motion of the steering plane, eq. (5)/(18), written once.

Every function takes the coefficients as a mapping by field name (a
:class:`SteeringParameters`' ``as_dict()``, a python-control parameter dict, or
a dict of arrays for a batch) and states that are numbers or arrays; arrays
broadcast, so a batch of ``N`` vehicles is a state of shape ``(3, N)`` with
coefficient arrays of shape ``(N,)``. The IO systems, the controllers'
equivalent control and the batched simulator all call these functions.

.. math::

    (m - Y_{\dot v})\,\dot v &= (X_{\dot u} - m)\,u_0 r + Y_v v + Y_r r \\
    (I_z - N_{\dot r})\,\dot r &= f(v, r) + \tau + d, \quad
        f(v, r) = (Y_{\dot v} - X_{\dot u})\,v r + Y_{\dot r} u_0 r + N_v v + N_r r \\
    \dot\psi &= r
"""

import numpy as np

__all__ = [
    "steering_derivatives",
    "sway_force",
    "yaw_moment",
    "sway_inertia",
    "yaw_inertia",
]

#: Names of the plant's states, in order: sway velocity [m/s], yaw rate
#: [rad/s], heading [rad].
STATES = ("v", "r", "psi")


def sway_inertia(p):
    """Sway inertia ``m - Y_vdot`` [kg], the coefficient of ``v'`` in (5).

    Parameters
    ----------
    p : Mapping
        Coefficients by field name (see :class:`SteeringParameters`).

    Returns
    -------
    float or ndarray
        ``m - Y_vdot`` [kg].

    Examples
    --------
    >>> from auv_control import SteeringParameters, sway_inertia
    >>> sway_inertia(SteeringParameters.paper().as_dict())
    76.0
    """
    return p["m"] - p["Y_vdot"]


def yaw_inertia(p):
    """Yaw inertia ``I_z - N_rdot`` [kg·m²], the coefficient of ``r'`` in (5).

    Parameters
    ----------
    p : Mapping
        Coefficients by field name (see :class:`SteeringParameters`).

    Returns
    -------
    float or ndarray
        ``I_z - N_rdot`` [kg·m²].

    Examples
    --------
    >>> from auv_control import SteeringParameters, yaw_inertia
    >>> round(yaw_inertia(SteeringParameters.paper().as_dict()), 12)
    8.35
    """
    return p["I_z"] - p["N_rdot"]


def sway_force(v, r, p):
    """Right-hand side of the sway equation of (5) [N].

    Parameters
    ----------
    v : float or ndarray
        Sway velocity [m/s].
    r : float or ndarray
        Yaw rate [rad/s].
    p : Mapping
        Coefficients by field name (see :class:`SteeringParameters`).

    Returns
    -------
    float or ndarray
        ``(X_udot - m) u0 r + Y_v v + Y_r r`` [N], broadcast over `v`, `r`, `p`.

    Examples
    --------
    >>> from auv_control import SteeringParameters, sway_force
    >>> sway_force(1.0, 0.0, SteeringParameters.paper().as_dict())
    -131.0
    """
    return (p["X_udot"] - p["m"]) * p["u0"] * r + p["Y_v"] * v + p["Y_r"] * r


def yaw_moment(v, r, p):
    """Hydrodynamic yaw moment ``f(v, r)`` of (5), without the control and disturbance [N·m].

    Parameters
    ----------
    v : float or ndarray
        Sway velocity [m/s].
    r : float or ndarray
        Yaw rate [rad/s].
    p : Mapping
        Coefficients by field name (see :class:`SteeringParameters`).

    Returns
    -------
    float or ndarray
        ``(Y_vdot - X_udot) v r + Y_rdot u0 r + N_v v + N_r r`` [N·m].

    Examples
    --------
    >>> from auv_control import SteeringParameters, yaw_moment
    >>> round(yaw_moment(0.0, 1.0, SteeringParameters.paper().as_dict()), 6)
    -74.7
    """
    return (
        (p["Y_vdot"] - p["X_udot"]) * v * r
        + p["Y_rdot"] * p["u0"] * r
        + p["N_v"] * v
        + p["N_r"] * r
    )


def steering_derivatives(x, tau, d, p):
    """Time derivative of the steering state, eq. (18) (eq. (5) when ``d = 0``).

    Parameters
    ----------
    x : array_like, shape (3,) or (3, N)
        State ``(v, r, psi)``: sway velocity [m/s], yaw rate [rad/s],
        heading [rad]; one column per vehicle for a batch.
    tau : float or array_like, shape (N,)
        Control yaw moment [N·m].
    d : float or array_like, shape (N,)
        Disturbance yaw moment ``d1(t)`` [N·m].
    p : Mapping
        Coefficients by field name; values may be arrays of shape ``(N,)``.

    Returns
    -------
    ndarray, shape like `x`
        ``(v', r', psi')`` in [m/s², rad/s², rad/s].

    Examples
    --------
    >>> from auv_control import SteeringParameters, steering_derivatives
    >>> p = SteeringParameters.paper().as_dict()
    >>> steering_derivatives([0.0, 0.0, 1.0], 8.35, 0.0, p).round(12) + 0.0  # no -0.
    array([0., 1., 0.])
    """
    v, r = x[0], x[1]
    v_dot = sway_force(v, r, p) / sway_inertia(p)
    r_dot = (yaw_moment(v, r, p) + tau + d) / yaw_inertia(p)
    return stacked(v_dot, r_dot, r)


def stacked(*rows):
    """The derivatives as one array, shape ``(n,)`` for one run or ``(n, N)`` for a batch.

    Rows that are numbers or arrays of shape ``(N,)`` are broadcast against each
    other (private helper of the plants' right-hand sides; floats, one run's
    case, skip numpy's broadcasting).
    """
    for row in rows:
        if not isinstance(row, float):
            return np.stack(np.broadcast_arrays(*rows))
    return np.array(rows)
