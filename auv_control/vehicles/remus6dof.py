r"""The 6-DOF REMUS 100 of Prestero (2001): equations written once, and its plant block.

State ``(u, v, w, p, q, r, x, y, z, phi, theta, psi)``: body velocities
[m/s, rad/s] (x forward, y starboard, z down, origin at the centre of
buoyancy) **relative to the water**, and the earth-fixed NED position [m]
and ZYX Euler angles [rad] (Fossen 1994, section 2.2; Prestero 2001,
chapter 3). Inputs ``delta_r`` (rudder), ``delta_s`` (stern planes) [rad],
``thrust`` [N] and the disturbance yaw moment ``d`` [N·m].

.. math::

    M \dot\nu = \tau_{RB}(\nu) + \tau_{HS}(\eta) + \tau_{H}(\nu, \delta) + \tau_{prop}
        + (0, 0, 0, 0, 0, d), \qquad \dot\eta = J(\eta)\,\nu + (v_c^n, 0, 0, 0)

An ocean current (:func:`ocean_current`) enters only the position
kinematics, as its NED velocity ``v_c^n = (V_c cos beta_c, V_c sin beta_c,
w_c)`` (:func:`current_ned`; the parameters ``V_c``, ``beta_c``, ``w_c``,
zero in still water): with ``nu`` the velocity through the water the
equations of motion are the still-water ones, exact for a constant
irrotational current (the relative-velocity formulation; what it neglects
for a varying current is in :mod:`.current`).

- :math:`M` (:func:`remus6dof_mass_matrix`): rigid body with the CG offset
  plus added mass; constant, inverted by Gauss–Jordan elimination written out
  entry by entry (the same operations on numbers, batch arrays and traced
  values), cached for numbers.
- :math:`\tau_{RB}`: the rigid body's Coriolis and centripetal terms moved
  to the right-hand side, ``-m[nu2 x nu1 + nu2 x (nu2 x r_g)]`` and
  ``-nu2 x (I_o nu2) - m r_g x (nu2 x nu1)`` (Fossen 1994, eq. 2.93-2.94).
- :math:`\tau_{HS}`: weight ``W = m g`` at ``r_g`` and buoyancy ``B`` at
  ``r_b``, as forces and moments ``r x f`` in body axes.
- :math:`\tau_H`: Prestero's combined coefficients (thesis Table B.1; the
  added-mass Coriolis terms are inside them), e.g. for yaw
  ``N_vv v|v| + N_rr r|r| + N_uv u v + N_ur u r + N_wp w p + N_pq p q +
  N_uudr u² delta_r``.
- :math:`\tau_{prop}`: the thrust along x and its roll torque
  ``(K_prop / X_prop) thrust``.

These terms reproduce Prestero's combined equations of motion (as
transcribed line by line in Ariza Ramirez's ``REMUS.m``,
github.com/ArizaWilmerUTAS/Path-Following): e.g. sway ``(Y_ur - m) u r +
(Y_wp + m) w p - m z_g q r + (Y_pq - m x_g) p q``, heave ``(Z_uq + m) u q +
(Z_vp - m) v p + m z_g (p² + q²)``, roll ``-(I_zz - I_yy) q r + m z_g (u r -
w p) - z_g W cos(theta) sin(phi)``. Five terms differ in sign from that
transcription, all zero for Prestero's vehicle (``x_g = y_g = x_b = y_b =
0``): the ``y_g`` term of the roll restoring moment, both restoring terms of
the yaw equation (``x_g``/``x_b`` and ``y_g``/``y_b``), and the two ``m x_g``
terms of the yaw equation (``w p`` and ``u r``); here they come from the
vector forms above (``r x f``, and ``(N_ur - m x_g) u r`` as in DESIGN
§1b), as in Prestero's eq. (3.8) and (4.2).

Inputs are checked where it costs little: the shapes of ``x`` and
``inputs`` and the finiteness of the four inputs (one ``isfinite`` each),
in :func:`remus6dof_forces` and :func:`remus6dof_derivatives`. The plant
block keeps them apart: its ``update`` is the pure equations (which
:func:`trace_block` compiles), its ``check`` the range checks.
"""

import functools
import operator

import numpy as np

from .._validation import check_name, check_real
from ..blocks.protocol import Block, ModelRangeError
from .current import check_current, current_ned
from .remus6dof_parameters import MASS_FIELDS, Remus6DOFParameters, mass_rows

__all__ = [
    "remus6dof_forces",
    "remus6dof_derivatives",
    "remus6dof_steering_matrices",
    "remus6dof_plant",
    "remus6dof_steering_plane",
]

#: States of the 6-DOF plant, in order.
STATES = ("u", "v", "w", "p", "q", "r", "x", "y", "z", "phi", "theta", "psi")
#: Inputs of the 6-DOF plant, in order.
INPUTS = ("delta_r", "delta_s", "thrust", "d")

#: Largest pitch angle the Euler-angle model accepts [rad]: 85°. Near ±90°
#: ``tan(theta)`` and ``1/cos(theta)`` in the attitude kinematics blow up (the
#: ZYX singularity); the model raises :class:`ModelRangeError` instead.
THETA_MAX = np.radians(85.0)


def _cross(a, b):
    """Cross product of 3-vectors stacked along the first axis (entries numbers or arrays)."""
    return (
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    )


def remus6dof_forces(x, inputs, p):
    r"""Generalised force on the REMUS (the right-hand side of ``M nu' = ...``) [N, N·m].

    Parameters
    ----------
    x : array_like, shape (12,) or (12, N)
        State ``(u, v, w, p, q, r, x, y, z, phi, theta, psi)`` [m/s, rad/s,
        m, rad]; one column per run for a batch.
    inputs : sequence, length 4
        ``(delta_r, delta_s, thrust, d)``: rudder and stern-plane angles
        [rad], propeller thrust [N], disturbance yaw moment [N·m]; numbers
        or arrays of shape ``(N,)``.
    p : Mapping
        Coefficients by name (see :class:`Remus6DOFParameters`); values may
        be arrays of shape ``(N,)``.

    Returns
    -------
    ndarray, shape (6,) or (6, N)
        ``(X, Y, Z, K, M, N)``: rigid-body Coriolis terms, hydrostatics,
        Prestero's combined hydrodynamic terms, propeller and fins, and ``d``.

    Raises
    ------
    ValueError
        If `x` does not have 12 rows or `inputs` 4 entries, or an input is
        not finite.

    Examples
    --------
    At the speed where the thrust equals the axial drag, the surge force
    balances: ``X_uu u|u| + X_prop = 0`` for ``u = sqrt(-X_prop / X_uu)``.

    >>> import numpy as np
    >>> from auv_control import Remus6DOFParameters, remus6dof_forces
    >>> p = Remus6DOFParameters.prestero().as_dict()
    >>> u0 = np.sqrt(-p["X_prop"] / p["X_uu"])
    >>> F = remus6dof_forces([u0] + [0.0] * 11, [0.0, 0.0, p["X_prop"], 0.0], p)
    >>> bool(abs(F[0]) < 1e-12), float(F[2].round(1)), float(F[3].round(3))  # W - B; K_prop
    (True, -7.0, -0.543)
    """
    _check_shapes(x, inputs)
    _check_inputs(inputs)
    return _stack(_forces(x, inputs, p))


def _forces(x, inputs, p):
    """:func:`remus6dof_forces` without the checks, as a list of six entries."""
    u, v, w, pr, q, r, _, _, _, phi, theta, _ = x
    delta_r, delta_s, thrust, d = inputs
    m = p["m"]
    nu1, nu2 = (u, v, w), (pr, q, r)
    r_g, r_b = (p["x_g"], p["y_g"], p["z_g"]), (p["x_b"], p["y_b"], p["z_b"])

    # Rigid body, Coriolis and centripetal terms moved to the right-hand side.
    a = _cross(nu2, nu1)
    b = _cross(nu2, _cross(nu2, r_g))
    inertia = (p["I_xx"] * pr, p["I_yy"] * q, p["I_zz"] * r)
    c = _cross(nu2, inertia)
    e = _cross(r_g, a)
    rb = [-m * (a[i] + b[i]) for i in range(3)] + [-(c[i] + m * e[i]) for i in range(3)]

    # Hydrostatics: weight at r_g, buoyancy at r_b, along the earth's z in body axes.
    k = (-np.sin(theta), np.cos(theta) * np.sin(phi), np.cos(theta) * np.cos(phi))
    weight, buoyancy = m * p["g"], p["B"]
    f_g = tuple(weight * ki for ki in k)
    f_b = tuple(-buoyancy * ki for ki in k)
    mg, mb = _cross(r_g, f_g), _cross(r_b, f_b)
    hs = [f_g[i] + f_b[i] for i in range(3)] + [mg[i] + mb[i] for i in range(3)]

    # Prestero's combined hydrodynamic coefficients, propeller and fins.
    uu = u * u
    hydro = (
        p["X_uu"] * u * np.abs(u) + p["X_wq"] * w * q + p["X_qq"] * q * q
        + p["X_vr"] * v * r + p["X_rr"] * r * r + thrust,
        p["Y_vv"] * v * np.abs(v) + p["Y_rr"] * r * np.abs(r) + p["Y_uv"] * u * v
        + p["Y_ur"] * u * r + p["Y_wp"] * w * pr + p["Y_pq"] * pr * q
        + p["Y_uudr"] * uu * delta_r,
        p["Z_ww"] * w * np.abs(w) + p["Z_qq"] * q * np.abs(q) + p["Z_uw"] * u * w
        + p["Z_uq"] * u * q + p["Z_vp"] * v * pr + p["Z_rp"] * r * pr
        + p["Z_uuds"] * uu * delta_s,
        p["K_pp"] * pr * np.abs(pr) + p["K_prop"] / p["X_prop"] * thrust,
        p["M_ww"] * w * np.abs(w) + p["M_qq"] * q * np.abs(q) + p["M_uw"] * u * w
        + p["M_uq"] * u * q + p["M_vp"] * v * pr + p["M_rp"] * r * pr
        + p["M_uuds"] * uu * delta_s,
        p["N_vv"] * v * np.abs(v) + p["N_rr"] * r * np.abs(r) + p["N_uv"] * u * v
        + p["N_ur"] * u * r + p["N_wp"] * w * pr + p["N_pq"] * pr * q
        + p["N_uudr"] * uu * delta_r + d,
    )
    return [rb[i] + hs[i] + hydro[i] for i in range(6)]


def _gauss_jordan(rows):
    """Inverse of a matrix by rows (None a structural zero), by Gauss–Jordan elimination."""
    # No pivoting (the mass matrix is positive definite); plain arithmetic on the
    # entries, so numbers, arrays over a batch and traced values all work.
    n = len(rows)
    a = [list(row) + [1.0 if j == i else None for j in range(n)] for i, row in enumerate(rows)]
    for k in range(n):
        scale = 1.0 / a[k][k]
        a[k] = [None if j <= k or e is None else e * scale for j, e in enumerate(a[k])]
        for i in range(n):
            f = a[i][k]
            if i == k or f is None:
                continue
            a[i] = [None if j <= k else e if b is None else -(f * b) if e is None else e - f * b
                    for j, (e, b) in enumerate(zip(a[i], a[k], strict=True))]
    return [row[n:] for row in a]


@functools.lru_cache(maxsize=64)
def _cached_inverse(values):
    return _gauss_jordan(mass_rows(dict(zip(MASS_FIELDS, values, strict=True))))


def _inverse_mass(p):
    """``M^{-1}`` by rows (None for a structural zero); cached when the values are numbers."""
    values = tuple(p[k] for k in MASS_FIELDS)
    if all(isinstance(v, float) for v in values):  # numpy's float64 is a float too
        return _cached_inverse(values)
    return _gauss_jordan(mass_rows(p))


def _first(bad, t, states=None):
    """Time and state by name of the first run where `bad` holds (`t` shared or one per run)."""
    k = int(np.argmax(np.reshape(bad, -1)))
    named = None if states is None else dict(zip(STATES, states[:, k].tolist(), strict=True))
    return (t if np.ndim(t) == 0 else float(np.reshape(t, -1)[k])), named


def _check_shapes(x, inputs):
    """Raise ValueError unless `x` has 12 rows and `inputs` 4 entries."""
    shape = np.shape(x)
    if len(shape) not in (1, 2) or shape[0] != len(STATES):
        raise ValueError(
            f"x must have shape (12,) or (12, N), the states {', '.join(STATES)}; "
            f"got shape {shape}"
        )
    count = len(inputs) if hasattr(inputs, "__len__") and getattr(inputs, "ndim", 1) else None
    if count != len(INPUTS):
        raise ValueError(
            f"inputs must have 4 entries, ({', '.join(INPUTS)}); got "
            + (f"{count}" if count is not None else repr(inputs))
        )


def _check_inputs(inputs, t=None):
    """Raise ValueError naming the first input that is not finite (NaN or inf)."""
    for name, value in zip(INPUTS, inputs, strict=True):
        finite = np.isfinite(value)
        if not finite.all():
            time = _first(~finite, t)[0]
            raise ValueError(
                f"input {name!r} = {value!r} is not finite; {name} must be a finite number "
                f"[{_INPUT_UNITS[name]}]" + ("" if time is None else f" (at t = {time:.6g} s)")
            )


_INPUT_UNITS = {"delta_r": "rad", "delta_s": "rad", "thrust": "N", "d": "N·m"}


def _check(t, x, inputs, p):
    """The plant's check: raise if a shape is wrong, an input not finite, the state out of
    range or a fin beyond its limit (for a batch, naming the first such run's time and state)."""
    _check_shapes(x, inputs)
    _check_inputs(inputs, t)
    states = np.asarray(x, dtype=float).reshape(len(STATES), -1)
    finite = np.isfinite(states)
    if not finite.all():
        name = STATES[int(np.argmax(~finite.all(axis=1)))]
        raise ModelRangeError(f"state {name!r} is not finite",
                              *_first(~finite.all(axis=0), t, states))
    pitch = np.abs(states[10])
    if pitch.max() > THETA_MAX:
        raise ModelRangeError(
            f"pitch |theta| = {np.degrees(pitch.max()):.1f}° is beyond "
            f"{np.degrees(THETA_MAX):.0f}°, near the ±90° singularity of the ZYX Euler angles; "
            "the model does not cover it", *_first(pitch > THETA_MAX, t, states),
        )
    limit = p["delta_max"]
    for name, delta in zip(INPUTS[:2], inputs[:2], strict=True):
        beyond = np.abs(delta) > limit * (1 + 1e-9)
        if np.any(beyond):
            worst = float(np.max(np.abs(delta)))
            time = _first(beyond, t)[0]
            raise ValueError(
                f"input {name!r} = {worst:.4g} rad ({np.degrees(worst):.1f}°) is outside the fin "
                f"limit ±delta_max = {float(np.max(limit)):.4g} rad "
                f"({float(np.degrees(np.max(limit))):.3g}°); saturate the command"
                + ("" if time is None else f" (at t = {time:.6g} s)")
            )


def _stack(items):
    """Stack numbers or equal-shape arrays along a new first axis, broadcasting if needed."""
    try:
        return np.array(items, dtype=float)
    except ValueError:  # a mix of numbers and arrays
        return np.stack(np.broadcast_arrays(*items))


def remus6dof_derivatives(x, inputs, p, t=None):
    r"""Time derivative of the 6-DOF REMUS state.

    ``nu' = M^{-1} tau`` (:func:`remus6dof_forces`, the mass matrix inverted
    once per coefficient set) and the ZYX Euler kinematics ``eta' = J(eta) nu``.

    Parameters
    ----------
    x : array_like, shape (12,) or (12, N)
        State ``(u, v, w, p, q, r, x, y, z, phi, theta, psi)``.
    inputs : sequence, length 4
        ``(delta_r, delta_s, thrust, d)`` [rad, rad, N, N·m].
    p : Mapping
        Coefficients by name; values may be arrays of shape ``(N,)``. It may
        also hold an ocean current's ``V_c`` [m/s], ``beta_c`` [rad] and
        ``w_c`` [m/s] (:meth:`OceanCurrent.params`; each 0 when absent),
        which add :func:`current_ned` to ``(x', y', z')``.
    t : float, optional
        Time [s], only for the error messages.

    Returns
    -------
    ndarray, shape like `x`
        ``(u', v', w', p', q', r', x', y', z', phi', theta', psi')``, the
        velocities relative to the water.

    Raises
    ------
    ModelRangeError
        If a state is not finite, or ``|theta| > 85°`` (near the ±90°
        singularity of the Euler angles).
    ValueError
        If `x` does not have 12 rows or `inputs` 4 entries, an input is not
        finite, or a fin angle is beyond ``±delta_max``.

    Examples
    --------
    Neutrally buoyant and without the propeller's torque, the straight run
    at the thrust-drag speed is an equilibrium:

    >>> import numpy as np
    >>> from auv_control import Remus6DOFParameters, remus6dof_derivatives
    >>> p = Remus6DOFParameters.prestero().replace(B=299.0088, K_prop=0.0).as_dict()
    >>> u0 = np.sqrt(-p["X_prop"] / p["X_uu"])
    >>> dx = remus6dof_derivatives([u0] + [0.0] * 11, [0, 0, p["X_prop"], 0], p)
    >>> float(dx[6].round(4)), bool(np.abs(np.delete(dx, 6)).max() < 1e-12)  # only x' = u
    (1.5436, True)
    """
    _check(t, x, inputs, p)
    return _stack(_equations(t, x, inputs, p))


def _equations(t, x, inputs, p):
    """The plant's update: :func:`remus6dof_derivatives` without the checks, as a list."""
    return _motion(x, inputs, p, p.get("V_c", 0.0))


def _varying_equations(t, x, inputs, p):
    """The update of the plant in a varying current: its speed is the fifth input."""
    delta_r, delta_s, thrust, d, speed = inputs
    return _motion(x, (delta_r, delta_s, thrust, d), p, speed)


def _varying_check(t, x, inputs, p):
    """:func:`_check` of the four plant inputs, and a finite current speed."""
    delta_r, delta_s, thrust, d, speed = inputs
    _check(t, x, (delta_r, delta_s, thrust, d), p)
    finite = np.isfinite(speed)
    if not np.all(finite):
        time = _first(~finite, t)[0]
        shown = float(speed) if np.ndim(speed) == 0 else speed
        raise ValueError(
            f"input 'V_c' = {shown!r} is not finite; V_c must be a finite current speed [m/s]"
            + ("" if time is None else f" (at t = {time:.6g} s)")
        )


def _motion(x, inputs, p, speed):
    """Equations of motion in the relative velocity, kinematics plus the current's velocity."""
    u, v, w, pr, q, r, _, _, _, phi, theta, psi = x
    tau = _forces(x, inputs, p)
    nu_dot = [functools.reduce(operator.add, [a * b for a, b in zip(row, tau, strict=True)
                                              if a is not None]) for row in _inverse_mass(p)]
    cf, sf = np.cos(phi), np.sin(phi)
    ct_, st = np.cos(theta), np.sin(theta)
    cp, sp = np.cos(psi), np.sin(psi)
    north, east, down = current_ned(speed, p.get("beta_c", 0.0), p.get("w_c", 0.0))
    eta_dot = [
        cp * ct_ * u + (cp * st * sf - sp * cf) * v + (cp * st * cf + sp * sf) * w + north,
        sp * ct_ * u + (sp * st * sf + cp * cf) * v + (sp * st * cf - cp * sf) * w + east,
        -st * u + ct_ * sf * v + ct_ * cf * w + down,
        pr + (sf * q + cf * r) * st / ct_,
        cf * q - sf * r,
        (sf * q + cf * r) / ct_,
    ]
    return nu_dot + eta_dot


def _plane_mass(p):
    """Steering-plane mass matrix ``M_s``, by rows (m - Y_vdot, m x_g - Y_rdot, ...)."""
    mx = p["m"] * p["x_g"]
    return p["m"] - p["Y_vdot"], mx - p["Y_rdot"], mx - p["N_vdot"], p["I_zz"] - p["N_rdot"]


def remus6dof_steering_matrices(params=None, u0=None, v0=0.0):
    r"""Closed-form linear steering plane of the 6-DOF coefficients at surge speed `u0`.

    Restricting Prestero's equations to the horizontal plane (``u = u0``,
    ``w = p = q = phi = theta = 0``) and linearising about a straight run
    with sway ``v0`` (``r = 0``) leaves

    .. math::

        M_s \begin{bmatrix}\dot v\\ \dot r\end{bmatrix} =
        \begin{bmatrix} Y_{uv} u_0 + 2 Y_{v|v|} |v_0| & (Y_{ur} - m) u_0 \\
                        N_{uv} u_0 + 2 N_{v|v|} |v_0| & (N_{ur} - m x_g) u_0 \end{bmatrix}
        \begin{bmatrix} v\\ r\end{bmatrix}
        + \begin{bmatrix} Y_{uu\delta_r} \\ N_{uu\delta_r}\end{bmatrix} u_0^2 \delta_r
        + \begin{bmatrix} 0 \\ 1 \end{bmatrix} d, \quad
        M_s = \begin{bmatrix} m - Y_{\dot v} & m x_g - Y_{\dot r} \\
                              m x_g - N_{\dot v} & I_{zz} - N_{\dot r}\end{bmatrix}

    (in deviations from ``v0``). The quadratic cross-flow terms have zero
    slope at ``v0 = 0`` (the default, the plane's own equilibrium); at the
    6-DOF trim the heel brings a small steady sway ``v*`` (6 mm/s for
    Prestero's vehicle), where the slope ``2 Y_vv |v*|`` is about 40 % of
    ``Y_uv u0`` with ``Y_vv = -1310``: pass ``v0 = v*`` to compare with the
    12-state linearisation.

    Parameters
    ----------
    params : Remus6DOFParameters, optional
        Default :meth:`Remus6DOFParameters.prestero`.
    u0 : float, optional
        Surge speed [m/s], > 0; default the speed where the nominal thrust
        equals the axial drag, ``sqrt(-X_prop / X_uu)``.
    v0 : float, optional
        Steady sway [m/s] of the run linearised about; default 0.

    Returns
    -------
    A : ndarray, shape (2, 2)
        ``M_s^{-1}`` times the damping matrix [1/s, m/s, 1/(m·s)], states
        ``(v, r)``.
    B : ndarray, shape (2, 2)
        ``M_s^{-1}`` times the input matrix, inputs ``(delta_r, d)``.

    Raises
    ------
    TypeError
        If `params` is not a Remus6DOFParameters.
    ValueError
        If `u0` is not a positive finite number, or `v0` not finite.

    Examples
    --------
    >>> import numpy as np
    >>> from auv_control import remus6dof_steering_matrices
    >>> A, B = remus6dof_steering_matrices()
    >>> np.linalg.eigvals(A).real.round(3)  # directionally unstable
    array([-2.34 ,  1.024])
    """
    params = check_remus6dof("params", params)
    p = params.as_dict()
    u0 = trim_speed(p) if u0 is None else check_real("u0", u0, positive=True)
    slope = 2.0 * abs(check_real("v0", v0))
    m, mx = p["m"], p["m"] * p["x_g"]
    M_s = np.reshape(_plane_mass(p), (2, 2))
    D = np.array([[p["Y_uv"] * u0 + p["Y_vv"] * slope, (p["Y_ur"] - m) * u0],
                  [p["N_uv"] * u0 + p["N_vv"] * slope, (p["N_ur"] - mx) * u0]])
    G = np.array([[p["Y_uudr"] * u0**2, 0.0], [p["N_uudr"] * u0**2, 1.0]])
    return np.linalg.solve(M_s, D), np.linalg.solve(M_s, G)


def trim_speed(p):
    """``sqrt(-X_prop / X_uu)``: the surge speed where the nominal thrust equals the axial drag."""
    return float(np.sqrt(-p["X_prop"] / p["X_uu"]))


def check_remus6dof(name, value):
    """Return `value` if a Remus6DOFParameters, Prestero's preset if None; else raise."""
    if value is None:
        return Remus6DOFParameters.prestero()
    if not isinstance(value, Remus6DOFParameters):
        raise TypeError(
            f"{name} must be a Remus6DOFParameters, got {type(value).__name__}; "
            "use Remus6DOFParameters.prestero()"
        )
    return value


def remus6dof_plant(params=None, name="remus6dof", *, current=None):
    """Build Prestero's 6-DOF REMUS 100 as a block's python-control system.

    Parameters
    ----------
    params : Remus6DOFParameters, optional
        The vehicle; default :meth:`Remus6DOFParameters.prestero`.
    name : str, optional
        System name (default ``'remus6dof'``).
    current : OceanCurrent, optional
        An ocean current (:func:`ocean_current`); default None, still water.
        It adds its NED velocity to ``(x', y', z')`` and changes nothing
        else: the velocity states are relative to the water.

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``delta_r``, ``delta_s`` [rad] (fin angles, within
        ``±delta_max``), ``thrust`` [N] (Prestero's ``X_prop``; the roll
        torque ``(K_prop / X_prop) thrust`` comes with it) and ``d`` (a
        disturbance yaw moment [N·m]); states and outputs ``u, v, w, p, q,
        r, x, y, z, phi, theta, psi`` (full-state output; ``u`` to ``r``
        relative to the water, ``x, y, z`` north, east, down [m]). Its
        python-control parameters are the coefficients by field name and the
        current's ``V_c`` [m/s], ``beta_c`` [rad], ``w_c`` [m/s] (0 in still
        water, so a run or a Monte Carlo batch can set them by ``params=``);
        its ``block`` attribute is the :class:`Block`, for the batch engine.

        A varying current (``sigma > 0``) makes its speed a fifth input
        ``V_c`` [m/s] in place of the parameter, fed over time (e.g. from
        ``current.speed_series(times)``).

    Raises
    ------
    TypeError
        If `params` is not a Remus6DOFParameters, `name` not a str or
        `current` not an OceanCurrent or None.

    See Also
    --------
    Remus6DOFParameters, remus6dof_derivatives, remus6dof_trim

    Notes
    -----
    The block's ``check`` raises :class:`ModelRangeError` for a non-finite
    state or ``|theta| > 85°`` (the ZYX Euler angles are singular at ±90°;
    the model does not switch to quaternions), and ``ValueError`` for a
    non-finite input or a fin angle beyond its limit: a controller must
    saturate its command. The system's right-hand side calls it before the
    equations; the block's ``update`` is the equations alone, which
    :func:`trace_block` compiles.

    A horizontal current leaves the trim (:func:`remus6dof_trim`)
    unchanged, the same ``nu`` and attitude, and adds its velocity to the
    trim's ground track. A vertical current changes it: the trim holds the
    depth over ground, so the vehicle climbs through the water at ``w_c``
    (the down component of ``J(eta) nu`` is ``-w_c``). A plant with a
    varying current has the fifth input, which :func:`remus6dof_trim` does
    not take: trim the plant in the mean current instead.

    Examples
    --------
    >>> from auv_control import remus6dof_plant
    >>> plant = remus6dof_plant()
    >>> plant.input_labels
    ['delta_r', 'delta_s', 'thrust', 'd']
    >>> plant.nstates, plant.params["N_uudr"], plant.params["V_c"]
    (12, -6.15, 0.0)

    In MSS's mission current, 0.5 m/s toward 150° and 0.1 m/s down, a
    vehicle at rest through the water drifts with it:

    >>> import numpy as np
    >>> from auv_control import ocean_current, simulate
    >>> current = ocean_current(0.5, np.radians(150.0), vertical=0.1)
    >>> drift = simulate(remus6dof_plant(current=current), 2.0,
    ...                  params={"B": plant.params["m"] * plant.params["g"]})
    >>> [round(float(drift.states[k][-1]), 4) for k in ("x", "y", "z")]  # m after 2 s
    [-0.866, 0.5, 0.2]

    A varying current's speed is an input (the 6-DOF solver settings of
    :func:`simulate_remus6dof` suit longer runs):

    >>> gusty = ocean_current(0.5, np.radians(150.0), time_constant=60.0, sigma=0.05, seed=4)
    >>> varying = remus6dof_plant(current=gusty)
    >>> varying.input_labels, "V_c" in varying.params
    (['delta_r', 'delta_s', 'thrust', 'd', 'V_c'], False)
    >>> t = np.linspace(0.0, 2.0, 41)
    >>> run = simulate(varying, t, inputs={"V_c": gusty.speed_series(t)},
    ...                params={"B": plant.params["m"] * plant.params["g"]})
    >>> east = np.trapezoid(gusty.speed_series(t) * np.sin(gusty.direction), t)
    >>> bool(abs(run.states["y"][-1] - east) < 1e-6)
    True
    """
    params = check_remus6dof("params", params)
    name = check_name("name", name)
    current = check_current("current", current)
    flow = {"V_c": 0.0, "beta_c": 0.0, "w_c": 0.0} if current is None else current.params()
    varying = current is not None and current.varying
    if varying:
        del flow["V_c"]
    return Block(
        name,
        inputs=INPUTS + ("V_c",) if varying else INPUTS,
        outputs=STATES,
        states=STATES,
        update=_varying_equations if varying else _equations,
        params=params.as_dict() | flow,
        check=_varying_check if varying else _check,
    ).nlsys()


#: The states the steering plane keeps, and where they sit in the 6-DOF state.
PLANE_STATES = ("v", "r", "psi")


def _plane_update(t, x, u, params):
    v, r, psi = x
    delta_r, d = u
    zero = 0.0 * v
    full = (params["u0"] + zero, v, zero, zero, zero, r, zero, zero, zero, zero, zero, psi)
    tau = _forces(full, (delta_r, zero, zero, d), params)
    a, b, c, e = _plane_mass(params)
    det = a * e - b * c
    v_dot = (e * tau[1] - b * tau[5]) / det
    r_dot = (a * tau[5] - c * tau[1]) / det
    return _stack([v_dot, r_dot, r])


def remus6dof_steering_plane(params=None, u0=None, name="remus_plane"):
    """The 6-DOF equations restricted to the horizontal plane at constant surge speed.

    The decoupled model a heading design is made on, derived from the same
    coefficients and the same :func:`remus6dof_forces`: ``u = u0``, ``w = p
    = q = phi = theta = 0``, only the sway and yaw rows and the 2x2 mass
    matrix ``[[m - Y_vdot, m x_g - Y_rdot], [m x_g - N_vdot, I_zz -
    N_rdot]]`` (DESIGN §1b). Its nonlinear cross-flow terms are kept.

    Parameters
    ----------
    params : Remus6DOFParameters, optional
        Default :meth:`Remus6DOFParameters.prestero`.
    u0 : float, optional
        Surge speed [m/s], > 0; default ``sqrt(-X_prop / X_uu)``.
    name : str, optional
        System name (default ``'remus_plane'``).

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``delta_r`` [rad] and ``d`` [N·m]; states and outputs ``v``
        [m/s], ``r`` [rad/s], ``psi`` [rad]; parameters the coefficients and
        ``u0``.

    Raises
    ------
    TypeError
        If `params` is not a Remus6DOFParameters or `name` not a str.
    ValueError
        If `u0` is not a positive finite number.

    Examples
    --------
    Its linearisation at rest is the closed form of
    :func:`remus6dof_steering_matrices`:

    >>> import control as ct
    >>> import numpy as np
    >>> from auv_control import remus6dof_steering_matrices, remus6dof_steering_plane
    >>> lin = ct.linearize(remus6dof_steering_plane(), [0, 0, 0], [0, 0])
    >>> A, B = remus6dof_steering_matrices()
    >>> np.allclose(lin.A[:2, :2], A, atol=1e-4), np.allclose(lin.B[:2], B)  # finite differences
    (True, True)
    """
    params = check_remus6dof("params", params)
    values = params.as_dict()
    values["u0"] = trim_speed(values) if u0 is None else check_real("u0", u0, positive=True)
    return Block(
        check_name("name", name),
        inputs=("delta_r", "d"),
        outputs=PLANE_STATES,
        states=PLANE_STATES,
        update=_plane_update,
        params=values,
    ).nlsys()
