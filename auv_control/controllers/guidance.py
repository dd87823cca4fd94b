r"""Waypoint guidance: line-of-sight (LOS), integral LOS and 3-D adaptive LOS blocks.

The path is a chain of straight legs between waypoints :math:`p_k = (x_k, y_k,
z_k)` in NED (north, east, down) [m]. On leg :math:`k` (from :math:`p_k` to
:math:`p_{k+1}`) the horizontal path angle is :math:`\pi_h = \operatorname{atan2}(y_{k+1} -
y_k,\ x_{k+1} - x_k)`; the vehicle at :math:`(x, y)` has the along-track and
cross-track errors

.. math::

    x_e = (x - x_k)\cos\pi_h + (y - y_k)\sin\pi_h, \qquad
    y_e = -(x - x_k)\sin\pi_h + (y - y_k)\cos\pi_h,

:math:`y_e > 0` to starboard of the path (east of a leg heading north).

**LOS** (Fossen, *Handbook of Marine Craft Hydrodynamics and Motion Control*,
2nd ed., Wiley 2021, ch. 12): steer at a point the look-ahead distance
:math:`\Delta` down the path, :math:`\psi_d = \pi_h - \operatorname{atan}(y_e/\Delta)`.
With a perfect heading loop at speed :math:`U` the cross-track error obeys
:math:`\dot y_e = -U y_e / \sqrt{\Delta^2 + y_e^2}` and goes to zero; in a
constant current :math:`V_\perp` across the path it settles at
:math:`y_e = \Delta V_\perp / \sqrt{U^2 - V_\perp^2}`.

**Integral LOS** (Børhaug, Pavlov & Pettersen, "Integral LOS control for path
following of underactuated marine surface vessels in the presence of constant
ocean currents", Proc. 47th IEEE CDC, 2008, pp. 4984-4991) removes that offset:
:math:`\psi_d = \pi_h - \operatorname{atan}((y_e + \kappa y_{int})/\Delta)` with
:math:`\dot y_{int} = \Delta y_e / (\Delta^2 + (y_e + \kappa y_{int})^2)`; at rest
:math:`y_e = 0` and :math:`\kappa y_{int} = \Delta V_\perp / \sqrt{U^2 - V_\perp^2}`.

**Adaptive LOS in 3-D** (Fossen & Aguiar, "A uniformly semiglobally
exponentially stable adaptive line-of-sight (ALOS) guidance law for 3-D path
following", *Automatica* 163, 2024, 111556). The leg also has the elevation
:math:`\pi_v = \operatorname{atan2}(-(z_{k+1} - z_k),\ \text{horizontal length})`
(positive climbing); the errors are :math:`(x_e, y_e, z_e)^\top = R_y(\pi_v)^\top
R_z(\pi_h)^\top (p - p_k)`, :math:`z_e > 0` below the path. The laws

.. math::

    \psi_{ref} = \pi_h - \hat\beta_c - \operatorname{atan}(y_e/\Delta_h), \qquad
    \theta_d = \pi_v + \hat\alpha_c + \operatorname{atan}(z_e/\Delta_v),

    \dot{\hat\beta}_c = \gamma_h \frac{\Delta_h\, y_e}{\sqrt{\Delta_h^2 + y_e^2}}, \qquad
    \dot{\hat\alpha}_c = \gamma_v \frac{\Delta_v\, z_e}{\sqrt{\Delta_v^2 + z_e^2}},

estimate the horizontal and vertical crab angles (the angles between the
heading and the course, the pitch and the flight-path angle, that a current
causes): in a constant current across a level path at speed :math:`U`,
:math:`\hat\beta_c \to \arcsin(V_\perp / U_h)` with the horizontal speed
:math:`U_h = U\cos\theta`, and a vertical current :math:`w_c` (down) gives
:math:`\hat\alpha_c \to \arcsin(w_c/U)`. The signs are MSS's ``ALOS3D.m``. The
estimates are kept within :math:`\pm M_\theta` by MSS's projection (the
adaptation stops when an estimate beyond the bound would grow further). The
heading command is filtered by MSS's LOS observer (``LOSobserver.m``, Fossen
2021), in continuous time

.. math::

    \dot\psi_d = T_f\, r_d + K_f (\psi_{ref} - \psi_d), \qquad
    \dot r_d = (\dot\psi_d - r_d) / T_f, \qquad T_f = 1/(1 + \sqrt{K_f})^2,

so that :math:`\psi_d/\psi_{ref} = \omega_n^2 (T_f s + 1)/(s + \omega_n)^2`,
:math:`\omega_n = K_f + \sqrt{K_f}`, and :math:`r_d = s/(T_f s + 1)\,\psi_d` is the
derivative of :math:`\psi_d` through the differentiator's lag :math:`T_f`. (MSS's
``LOSrate`` is :math:`T_f r_d`: its filtered differentiator is :math:`T_f s/(T_f s +
1)`; the dynamics of :math:`\psi_d` here are MSS's, and :math:`r_d` is in rad/s.)

**Path angles** are unwrapped over the legs when the block is built
(``np.unwrap`` of the legs' ``atan2``), so :math:`\psi_d` has no :math:`2\pi` jump
where the path turns past south; the plant's heading is unwrapped too.

**Waypoint switching.** Leg :math:`k` is left when the along-track distance to
its end waypoint, :math:`L_k - x_e` (:math:`L_k` the leg's length), falls below the
switching radius :math:`R` (MSS's ``ILOSpsi.m`` criterion). A continuous-time
python-control system cannot hold an integer, so the leg is remembered by a
continuous state ``leg``; its value rounded, :math:`k = \operatorname{round}(leg)`
(clipped to :math:`[0, n-2]`), is the *committed* leg. The *active* leg, which
the outputs use, is

.. math::

    a = k + 1 \ \text{if}\ \big(L_k - x_e^{(k)} < R \ \text{or}\ leg - k > 0.1\big)
    \ \text{and}\ k < n - 2, \qquad a = k \ \text{otherwise},

and the state follows it, :math:`\dot{leg} = \lambda\,(a - leg)` (:math:`\lambda` the
``switch_rate``). The outputs therefore switch *at the instant* the criterion
first holds, in continuous time as under any sampling (at the first sample
where it holds), whatever :math:`\lambda`; the state only has to remember the
switch. (Outputs that read the rounded state itself would switch
:math:`\ln 2/\lambda` after the criterion, a lag that depends on the rate and,
under sampling, on the period.) Once it has moved 0.1 past :math:`k` (after
:math:`\ln(1/0.9)/\lambda \approx 0.105/\lambda` s, or one sample of a sampled
controller with :math:`h\lambda \ge 0.1`), the switch holds even if the
vehicle backs out of the switching zone; it passes :math:`k + 1/2` (and the
committed leg becomes :math:`k + 1`) after :math:`\ln 2/\lambda` and settles on
:math:`k + 1` from below, where the criterion of leg :math:`k+1` takes over. Under
a sampled controller the state is stepped by forward Euler,
:math:`leg_{j+1} = leg_j + h\lambda(a_j - leg_j)` (``simulate_sampled``): for
:math:`h\lambda \le 1` it approaches :math:`k+1` monotonically (at
:math:`h\lambda = 1` it lands on it in one sample), while for :math:`h\lambda >
1` it overshoots :math:`k + 1` by :math:`h\lambda - 1`, and past 0.1 that commits
to the leg after, skipping one. Hence the admissible periods :math:`h \le
1/\lambda`: up to 1 s at the default :math:`\lambda = 1` s⁻¹, far longer than
the 0.02-0.05 s of REMUS autopilots (DESIGN §7); :math:`\lambda = 1/h` makes the memory exact
in one sample. A larger :math:`\lambda` does not make the switch earlier (it is
already exact); it only shortens the commitment and stiffens the ODE. After
the last waypoint the vehicle keeps following the last leg's line (a 3-D
mission should end on a level leg).

All equations are numpy elementwise code with no branch on a value, so the
blocks evaluate a batch of ``N`` runs with arrays of shape ``(N,)`` and trace
to scalar code (:func:`trace_block`). A leg's constants are picked by
indexing a table with the leg's number; a traced leg, which cannot index,
picks the same constants through a chain of ``np.where`` over the legs (the
tests hold the two equal).
"""

import csv
import numbers
import os

import numpy as np

from .._validation import check_count, check_name, check_real
from ..blocks.protocol import Block

__all__ = ["los_guidance", "alos_guidance", "lawnmower", "read_waypoints"]

#: How far past its committed leg [leg units] the state holds a switch on its own.
_COMMIT = 0.1
#: MSS's bound M_theta on the crab-angle estimates (SIMremus100.m) [rad].
_MAX_CRAB = float(np.deg2rad(20.0))


def _check_waypoints(argument, waypoints, columns):
    """`waypoints` as a float array (n, c), c in `columns`, n >= 2, legs of horizontal length."""
    shape = f"(n, {' or '.join(map(str, columns))})"
    fields = f"north, east{', depth' if 3 in columns else ''} [m]"
    try:
        points = np.array(waypoints, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(
            f"{argument} must be an array of numbers of shape {shape} ({fields}), "
            f"got {waypoints!r:.80}"
        ) from None
    if points.ndim != 2 or points.shape[1] not in columns or points.shape[0] < 2:
        raise ValueError(
            f"{argument} must have shape {shape} with n >= 2 ({fields}), got shape {points.shape}"
        )
    if not np.all(np.isfinite(points)):
        i = int(np.argmax(~np.all(np.isfinite(points), axis=1)))
        raise ValueError(f"{argument} must be finite; {argument}[{i}] = {points[i].tolist()}")
    horizontal = np.hypot(*np.diff(points[:, :2], axis=0).T)
    if np.any(horizontal == 0):
        i = int(np.argmax(horizontal == 0))
        raise ValueError(
            f"consecutive {argument} must differ in north or east: {argument}[{i}] and "
            f"{argument}[{i + 1}] are both at {points[i, :2].tolist()} (a leg needs a "
            "horizontal direction)"
        )
    return points


def _check_switch_radius(value, lengths):
    radius = check_real("switch_radius", value, positive=True)
    if radius >= np.min(lengths):
        i = int(np.argmin(lengths))
        raise ValueError(
            f"switch_radius must be smaller than every leg's length; leg {i} (waypoints {i} "
            f"to {i + 1}) is {lengths[i]:.6g} m long and switch_radius is {radius:.6g} m"
        )
    return radius


class _Path:
    """The legs' constants, one Python float per leg, and their selection by a leg value."""

    def __init__(self, points, initial_heading):
        start, delta = points[:-1], np.diff(points, axis=0)
        angle_h = np.unwrap(np.arctan2(delta[:, 1], delta[:, 0]))
        if initial_heading is not None:  # the branch within pi of the vehicle's heading
            angle_h = angle_h + 2 * np.pi * np.round((initial_heading - angle_h[0]) / (2 * np.pi))
        horizontal = np.hypot(delta[:, 0], delta[:, 1])
        self.count = len(delta)
        self.table = {
            "north": start[:, 0], "east": start[:, 1],
            "angle_h": angle_h, "cos_h": np.cos(angle_h), "sin_h": np.sin(angle_h),
            "length_h": horizontal,
        }
        if points.shape[1] == 3:
            angle_v = np.arctan2(-delta[:, 2], horizontal)
            self.table.update(
                down=start[:, 2], angle_v=angle_v, cos_v=np.cos(angle_v), sin_v=np.sin(angle_v),
                length=np.hypot(horizontal, delta[:, 2]),
            )
        self.table = {key: [float(v) for v in values] for key, values in self.table.items()}
        self.arrays = {key: np.array(values) for key, values in self.table.items()}
        self.constant = {key: all(v == values[0] for v in values)
                         for key, values in self.table.items()}

    def pick(self, leg, key):
        """The value of `key` on leg `leg` (an integer-valued number or array of them).

        Numbers index the table; a traced value (which cannot index) takes the
        same value through a chain of ``np.where`` over the legs.
        """
        values = self.table[key]
        if self.constant[key]:
            return values[0]
        if isinstance(leg, (numbers.Real, np.ndarray)):
            index = np.clip(np.asarray(leg).astype(np.intp), 0, self.count - 1)
            return self.arrays[key][index]
        picked = np.where(leg == 0, values[0], 0.0)
        for j in range(1, self.count):
            picked = picked + np.where(leg == j, values[j], 0.0)
        return picked

    def active(self, leg, to_go, radius):
        """The active leg from the state `leg` and ``to_go(k)``, the distance left on leg k."""
        last = self.count - 1
        committed = np.clip(np.floor(leg + 0.5), 0.0, last)
        advance = ((to_go(committed) < radius) | (leg - committed > _COMMIT)) & (committed < last)
        return committed + np.where(advance, 1.0, 0.0)


def _horizontal(path, leg, north, east):
    """Along-track and cross-track errors [m] on leg `leg`."""
    dx, dy = north - path.pick(leg, "north"), east - path.pick(leg, "east")
    c, s = path.pick(leg, "cos_h"), path.pick(leg, "sin_h")
    return dx * c + dy * s, -dx * s + dy * c


def _spatial(path, leg, north, east, down):
    """Along-, cross-, vertical-track errors [m] on leg `leg`: R_y(pi_v)' R_z(pi_h)' (p - p_k)."""
    along_h, cross = _horizontal(path, leg, north, east)
    dz = down - path.pick(leg, "down")
    c, s = path.pick(leg, "cos_v"), path.pick(leg, "sin_v")
    return c * along_h - s * dz, cross, s * along_h + c * dz


def _check_heading(value):
    return None if value is None else check_real("initial_heading", value)


def los_guidance(waypoints, lookahead, *, integral_gain=0.0, switch_radius=5.0, switch_rate=1.0,
                 initial_heading=None, integral_frame="path", depth=False, name="los"):
    r"""Build a LOS (or integral LOS) guidance block for straight legs between waypoints.

    Parameters
    ----------
    waypoints : array_like, shape (n, 2) or (n, 3)
        North, east [m] (and depth [m], read with `depth`) of the waypoints,
        ``n >= 2``; consecutive waypoints must differ in north or east.
    lookahead : float
        Look-ahead distance :math:`\Delta` [m], > 0 (typically 5-20 m for a
        1.6 m vehicle; MSS's REMUS mission uses 20 m).
    integral_gain : float, optional
        The integral LOS gain :math:`\kappa` [m/s], >= 0 (Børhaug et al.
        2008; :func:`ilos_gain` gives the one that damps the cross-track
        error critically). Default 0: pure LOS, without the integral.
    switch_radius : float, optional
        Switching radius :math:`R` [m], > 0 and smaller than every leg's
        length (default 5, MSS's): leg ``k`` is left when the along-track
        distance to its end waypoint falls below it.
    switch_rate : float, optional
        Rate :math:`\lambda` [1/s], > 0, at which the state ``leg`` follows the
        active leg (default 1). The outputs switch when the criterion holds,
        whatever the rate; under a sampled controller of period ``h`` (forward
        Euler) it must satisfy ``h * switch_rate <= 1``, so periods up to 1 s
        at the default (see the module's description).
    initial_heading : float, optional
        The vehicle's heading at the start [rad]: the unwrapped path angles
        are shifted by a multiple of :math:`2\pi` to the branch within
        :math:`\pi` of it, so the first turn is the short one. Default None:
        the first leg's angle in :math:`(-\pi, \pi]`.
    integral_frame : {'path', 'earth'}, optional
        Where the integral lives (with ``integral_gain > 0``). ``'path'``
        (default): Børhaug et al.'s one state ``y_int`` [s], which carries
        over a switch unchanged. ``'earth'``: two states ``w_n``, ``w_e``
        [s], a vector in the north-east plane whose component along the
        active leg's starboard normal :math:`n_k` is the integral,
        :math:`y_{int} = n_k \cdot w`, :math:`\dot w = n_k \dot y_{int}` (see
        Notes): on one leg the same law, but across a switch the integral
        turns with the path, so a current's cross component is already
        compensated on a reversed leg (its sign flips with :math:`n_k`) and
        on a leg along the current (where it is zero).
    depth : bool, optional
        Also output ``z_d`` [m], the depth of the path where the vehicle is
        along the active leg, :math:`z_k + \mathrm{clip}(x_e / L_k, 0, 1)
        (z_{k+1} - z_k)` (``L_k`` the leg's horizontal length), for a depth
        autopilot (default False); needs waypoints of shape ``(n, 3)``.
    name : str, optional
        System name (default ``'los'``).

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``x``, ``y`` (north, east position [m]); outputs ``psi_d``
        (desired heading [rad], unwrapped), ``y_e`` (cross-track error [m],
        positive to starboard of the path) and ``leg`` (index of the active
        leg, 0 to ``n - 2``, as a float), then ``z_d`` [m] with `depth`.
        States ``leg`` and, when
        ``integral_gain > 0``, ``y_int`` [s] (or ``w_n``, ``w_e`` [s] in the
        earth frame). Parameters ``los_lookahead``,
        ``los_switch_rate`` and, with the integral, ``los_kappa``. The outputs
        depend on the inputs directly (feedthrough); its ``block`` attribute
        is the :class:`Block`.

    Raises
    ------
    TypeError
        If `waypoints` is not numeric, a number is not a real number or
        `name` not a str.
    ValueError
        If `waypoints` has the wrong shape, is not finite or repeats a
        position, a number is out of range, or `switch_radius` is not smaller
        than every leg.

    See Also
    --------
    alos_guidance, lawnmower, reference_model

    Notes
    -----
    The desired heading and the integral are

    .. math::

        \psi_d = \pi_h - \operatorname{atan}\frac{y_e + \kappa y_{int}}{\Delta},
        \qquad \dot y_{int} = \frac{\Delta\, y_e}{\Delta^2 + (y_e + \kappa y_{int})^2},

    with :math:`\pi_h` and :math:`y_e` of the active leg. The output ``psi_d``
    steps when the leg switches: a heading autopilot that needs a smooth
    reference can take it through :func:`reference_model`. The integral
    carries over a switch (as MSS's ``ILOSpsi.m``): on a leg whose
    direction differs the current's cross component differs too, and the
    integral settles again. In the earth frame the integral is the vector
    :math:`w`, :math:`y_{int} = n_k \cdot w` with the starboard normal
    :math:`n_k = (-\sin\pi_h, \cos\pi_h)` of the active leg and
    :math:`\dot w = n_k\,\Delta y_e / (\Delta^2 + (y_e + \kappa y_{int})^2)`;
    on a leg, :math:`\dot y_{int} = n_k \cdot \dot w` is Børhaug et al.'s law
    (:math:`|n_k| = 1`), so their analysis holds leg by leg; at a switch
    :math:`y_{int}` becomes the new leg's component of :math:`w`. What the
    current needs on a leg, :math:`\kappa y_{int} = \Delta V_\perp/\sqrt{U^2 -
    V_\perp^2}` with :math:`V_\perp = n_k \cdot v_c`, is odd in :math:`n_k`: exact
    on reversed and parallel legs, approximate (then settled by the integral)
    on others. (An extension of this package's, not in the reference.)

    References
    ----------
    T. I. Fossen, *Handbook of Marine Craft Hydrodynamics and Motion
    Control*, 2nd ed., Wiley, 2021, ch. 12.

    E. Børhaug, A. Pavlov and K. Y. Pettersen, "Integral LOS control for
    path following of underactuated marine surface vessels in the presence
    of constant ocean currents", Proc. 47th IEEE Conference on Decision and
    Control, 2008, pp. 4984-4991.

    Examples
    --------
    On a leg heading north, 10 m east of it, with a 20 m look-ahead: steer
    back at ``atan(10/20)`` to port of north.

    >>> import numpy as np
    >>> from auv_control import los_guidance
    >>> los = los_guidance([[0, 0], [100, 0], [100, 100]], lookahead=20.0)
    >>> psi_d, y_e, leg = los.output(0.0, [0.0], [30.0, 10.0])
    >>> bool(np.isclose(psi_d, -np.arctan(0.5))), float(y_e), float(leg)
    (True, 10.0, 0.0)

    Within the switching radius of the end of leg 0, the next leg is active
    at once (and the state ``leg`` moves to it):

    >>> los.output(0.0, [0.0], [96.0, 0.0])[2], los.dynamics(0.0, [0.0], [96.0, 0.0])
    (np.float64(1.0), array([1.]))
    """
    points = _check_waypoints("waypoints", waypoints, (2, 3))
    lookahead = check_real("lookahead", lookahead, positive=True)
    kappa = check_real("integral_gain", integral_gain, nonnegative=True)
    if not isinstance(depth, bool):
        raise TypeError(f"depth must be True or False, got {depth!r}")
    if depth and points.shape[1] != 3:
        raise ValueError(f"depth=True needs waypoints of shape (n, 3) (north, east, depth "
                         f"[m]), got shape {points.shape}")
    path = _Path(points if depth else points[:, :2], _check_heading(initial_heading))
    radius = _check_switch_radius(switch_radius, path.table["length_h"])
    rate = check_real("switch_rate", switch_rate, positive=True)
    check_name("name", name)
    if integral_frame not in ("path", "earth"):
        raise ValueError(f"integral_frame must be 'path' or 'earth', got {integral_frame!r}")
    integral = kappa > 0
    earth = integral and integral_frame == "earth"

    def guide(x, u, p):
        leg, (north, east) = x[0], u

        def to_go(k):
            return path.pick(k, "length_h") - _horizontal(path, k, north, east)[0]

        active = path.active(leg, to_go, radius)
        y_e = _horizontal(path, active, north, east)[1]
        if earth:  # the starboard normal (-sin, cos) of the active leg, dotted with w
            normal = (-path.pick(active, "sin_h"), path.pick(active, "cos_h"))
            y_int = normal[0] * x[1] + normal[1] * x[2]
        else:
            normal, y_int = None, x[1] if integral else 0.0
        steer = y_e + p["los_kappa"] * y_int if integral else y_e
        return leg, active, y_e, steer, normal

    def update(t, x, u, p):
        leg, active, y_e, steer, normal = guide(x, u, p)
        derivatives = [p["los_switch_rate"] * (active - leg)]
        if integral:
            delta = p["los_lookahead"]
            rate_int = delta * y_e / (delta**2 + steer**2)
            derivatives += [normal[0] * rate_int, normal[1] * rate_int] if earth else [rate_int]
        return derivatives

    def output(t, x, u, p):
        leg, active, y_e, steer, _ = guide(x, u, p)
        psi_d = path.pick(active, "angle_h") - np.arctan(steer / p["los_lookahead"])
        if not depth:
            return [psi_d, y_e, active]
        # The leg's depth change is -sin(pi_v) times its 3-D length (pi_v > 0 climbing).
        along = _horizontal(path, active, u[0], u[1])[0] / path.pick(active, "length_h")
        change = -path.pick(active, "sin_v") * path.pick(active, "length")
        return [psi_d, y_e, active, path.pick(active, "down") + np.clip(along, 0.0, 1.0) * change]

    params = {"los_lookahead": lookahead, "los_switch_rate": rate}
    if integral:
        params["los_kappa"] = kappa
    return Block(
        name,
        inputs=["x", "y"],
        outputs=["psi_d", "y_e", "leg", *(("z_d",) if depth else ())],
        states=["leg", *(("w_n", "w_e") if earth else ("y_int",) if integral else ())],
        update=update,
        output=output,
        params=params,
    ).nlsys()


def alos_guidance(waypoints, lookahead, *, gains=(0.001, 0.001), vertical_lookahead=None,
                  switch_radius=5.0, observer_gain=0.5, max_crab=_MAX_CRAB, switch_rate=1.0,
                  initial_heading=None, name="alos"):
    r"""Build the 3-D adaptive LOS guidance block of Fossen & Aguiar (2024), with a LOS observer.

    Parameters
    ----------
    waypoints : array_like, shape (n, 3)
        North, east, depth [m] of the waypoints, ``n >= 2``; consecutive
        waypoints must differ in north or east.
    lookahead : float
        Horizontal look-ahead distance :math:`\Delta_h` [m], > 0 (MSS's REMUS
        mission: 20 m).
    gains : pair of float, optional
        Adaptation gains :math:`(\gamma_h, \gamma_v)` [1/(m·s)], each >= 0 (0
        freezes that estimate at 0: plain LOS in that plane). Default
        ``(0.001, 0.001)``, MSS's ``SIMremus100.m``.
    vertical_lookahead : float, optional
        Vertical look-ahead distance :math:`\Delta_v` [m], > 0; default
        `lookahead` (MSS: 20 m for both).
    switch_radius : float, optional
        Switching radius [m], > 0 and smaller than every leg's 3-D length
        (default 5, MSS's): leg ``k`` is left when the along-track distance
        (along the 3-D leg) to its end waypoint falls below it.
    observer_gain : float, optional
        Gain :math:`K_f` [1/s] of the LOS observer, > 0 (default 0.5, MSS's
        REMUS mission; MSS suggests 0.1-0.5).
    max_crab : float, optional
        Bound :math:`M_\theta` [rad] on the crab-angle estimates, > 0 (default
        20°, MSS's ``M_theta``): beyond it an estimate is not adapted further
        outward (MSS's projection).
    switch_rate : float, optional
        Rate [1/s] of the state ``leg``, > 0 (default 1); the same switching
        as :func:`los_guidance`: a sampled controller of period ``h`` needs
        ``h * switch_rate <= 1``.
    initial_heading : float, optional
        The vehicle's heading at the start [rad], to choose the branch of the
        unwrapped path angles (as in :func:`los_guidance`); default None.
    name : str, optional
        System name (default ``'alos'``).

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``x``, ``y``, ``z`` (NED position [m]). Outputs ``psi_d``
        [rad] and ``r_d`` [rad/s] (the LOS observer's heading and its rate),
        ``theta_d`` [rad] (pitch command), ``z_d`` [m] (the path's depth at
        the vehicle's along-track position, for a depth autopilot), ``y_e``
        [m] (cross-track, positive to starboard), ``z_e`` [m] (vertical-track,
        positive below the path) and ``leg``. States ``leg``, ``beta_hat``,
        ``alpha_hat`` [rad] (crab-angle estimates), ``psi_d`` [rad], ``r_d``
        [rad/s]; start the observer at rest on the vehicle's heading
        (``psi_d`` = heading, ``r_d`` = 0). Parameters ``alos_lookahead_h``,
        ``alos_lookahead_v``, ``alos_gamma_h``, ``alos_gamma_v``,
        ``alos_observer_gain``, ``alos_max_crab``, ``alos_switch_rate``. With
        feedthrough (every output but ``psi_d`` and ``r_d`` reads the position).

    Raises
    ------
    TypeError
        If `waypoints` is not numeric, a number is not a real number, `gains`
        not a pair or `name` not a str.
    ValueError
        If `waypoints` is not of shape (n, 3), is not finite or repeats a
        horizontal position, a number is out of range, or `switch_radius` is
        not smaller than every leg.

    See Also
    --------
    los_guidance, lawnmower

    Notes
    -----
    With :math:`\pi_h`, :math:`\pi_v`, :math:`y_e`, :math:`z_e` of the active leg,

    .. math::

        \psi_{ref} = \pi_h - \hat\beta_c - \operatorname{atan}(y_e/\Delta_h), \quad
        \theta_d = \pi_v + \hat\alpha_c + \operatorname{atan}(z_e/\Delta_v), \quad
        z_d = z_k - x_e \sin\pi_v,

    :math:`\dot{\hat\beta}_c = \gamma_h \Delta_h y_e/\sqrt{\Delta_h^2 + y_e^2}`,
    :math:`\dot{\hat\alpha}_c = \gamma_v \Delta_v z_e/\sqrt{\Delta_v^2 + z_e^2}`,
    and the observer :math:`\dot\psi_d = T_f r_d + K_f(\psi_{ref} - \psi_d)`,
    :math:`\dot r_d = (\dot\psi_d - r_d)/T_f`, :math:`T_f = 1/(1 + \sqrt{K_f})^2`: a
    double pole at :math:`-\omega_n`, :math:`\omega_n = K_f + \sqrt{K_f}` (1.21 rad/s
    at the default). The signs, the projection and the gains are MSS's
    (``GNC/ALOS3D.m``, ``GNC/LOSobserver.m``, ``CRAFT/AUV/SIMremus100.m``);
    two differences: MSS switches when the vehicle is within `switch_radius`
    of the next waypoint (a sphere), here by the along-track distance, as its
    ``ILOSpsi.m``; and MSS's ``LOSrate`` is :math:`T_f r_d` (its
    differentiator is :math:`T_f s/(T_f s + 1)`), here :math:`r_d` is the rate in
    rad/s. MSS also filters :math:`\theta_d` by an observer; here ``theta_d``
    is the law itself (its jumps at a switch are those of :math:`\pi_v`).

    References
    ----------
    T. I. Fossen and A. P. Aguiar, "A uniformly semiglobally exponentially
    stable adaptive line-of-sight (ALOS) guidance law for 3-D path
    following", *Automatica* 163, 2024, 111556.

    T. I. Fossen, *Handbook of Marine Craft Hydrodynamics and Motion
    Control*, 2nd ed., Wiley, 2021, ch. 12.

    Examples
    --------
    A level leg north at 15 m; the vehicle 10 m east of it and 2 m below,
    the estimates and the observer at zero:

    >>> import numpy as np
    >>> from auv_control import alos_guidance
    >>> alos = alos_guidance([[0, 0, 15], [200, 0, 15], [200, 50, 15]], 20.0)
    >>> y = dict(zip(alos.output_labels, alos.output(0.0, np.zeros(5), [50.0, 10.0, 17.0])))
    >>> float(y["y_e"]), float(y["z_e"]), float(y["z_d"])
    (10.0, 2.0, 15.0)
    >>> bool(np.isclose(y["theta_d"], np.arctan(2 / 20)))
    True
    """
    points = _check_waypoints("waypoints", waypoints, (3,))
    lookahead_h = check_real("lookahead", lookahead, positive=True)
    lookahead_v = (lookahead_h if vertical_lookahead is None
                   else check_real("vertical_lookahead", vertical_lookahead, positive=True))
    if (isinstance(gains, (str, bytes)) or not hasattr(gains, "__len__")) or len(gains) != 2:
        raise TypeError(f"gains must be a pair (gamma_h, gamma_v) of numbers, got {gains!r}")
    gamma_h = check_real("gains[0] (gamma_h)", gains[0], nonnegative=True)
    gamma_v = check_real("gains[1] (gamma_v)", gains[1], nonnegative=True)
    path = _Path(points, _check_heading(initial_heading))
    radius = _check_switch_radius(switch_radius, path.table["length"])
    observer = check_real("observer_gain", observer_gain, positive=True)
    bound = check_real("max_crab", max_crab, positive=True)
    rate = check_real("switch_rate", switch_rate, positive=True)
    check_name("name", name)

    def guide(x, u, p):
        leg, (north, east, down) = x[0], u

        def to_go(k):
            return path.pick(k, "length") - _spatial(path, k, north, east, down)[0]

        active = path.active(leg, to_go, radius)
        x_e, y_e, z_e = _spatial(path, active, north, east, down)
        return active, x_e, y_e, z_e

    def adapted(estimate, error, gain, delta, bound):
        held = (np.abs(estimate) > bound) & (estimate * error > 0)  # MSS's projection
        return np.where(held, 0.0, gain * delta * error / np.sqrt(delta**2 + error**2))

    def update(t, x, u, p):
        leg, beta, alpha, psi_d, r_d = x
        active, x_e, y_e, z_e = guide(x, u, p)
        psi_ref = (path.pick(active, "angle_h") - beta
                   - np.arctan(y_e / p["alos_lookahead_h"]))
        gain = p["alos_observer_gain"]
        lag = 1.0 / (1.0 + np.sqrt(gain)) ** 2
        dpsi = lag * r_d + gain * (psi_ref - psi_d)
        return [
            p["alos_switch_rate"] * (active - leg),
            adapted(beta, y_e, p["alos_gamma_h"], p["alos_lookahead_h"], p["alos_max_crab"]),
            adapted(alpha, z_e, p["alos_gamma_v"], p["alos_lookahead_v"], p["alos_max_crab"]),
            dpsi,
            (dpsi - r_d) / lag,
        ]

    def output(t, x, u, p):
        leg, beta, alpha, psi_d, r_d = x
        active, x_e, y_e, z_e = guide(x, u, p)
        theta_d = (path.pick(active, "angle_v") + alpha
                   + np.arctan(z_e / p["alos_lookahead_v"]))
        z_d = path.pick(active, "down") - x_e * path.pick(active, "sin_v")
        return [psi_d, r_d, theta_d, z_d, y_e, z_e, active]

    return Block(
        name,
        inputs=["x", "y", "z"],
        outputs=["psi_d", "r_d", "theta_d", "z_d", "y_e", "z_e", "leg"],
        states=["leg", "beta_hat", "alpha_hat", "psi_d", "r_d"],
        update=update,
        output=output,
        params={
            "alos_lookahead_h": lookahead_h, "alos_lookahead_v": lookahead_v,
            "alos_gamma_h": gamma_h, "alos_gamma_v": gamma_v,
            "alos_observer_gain": observer, "alos_max_crab": bound,
            "alos_switch_rate": rate,
        },
    ).nlsys()


def lawnmower(legs=4, length=200.0, spacing=50.0, depth=15.0, *, start=(0.0, 0.0), heading=0.0):
    """Waypoints of a lawnmower survey: parallel legs in alternating directions.

    Parameters
    ----------
    legs : int, optional
        Number of long legs, >= 1 (default 4).
    length : float, optional
        Length of each long leg [m], > 0 (default 200).
    spacing : float, optional
        Distance between neighbouring legs [m], nonzero (default 50): the
        crossing legs go to starboard of the first leg's direction for a
        positive spacing, to port for a negative one.
    depth : float, optional
        Depth of every waypoint [m] (default 15).
    start : pair of float, optional
        North, east of the first waypoint [m] (default the origin).
    heading : float, optional
        Direction of the first leg [rad] from north (default 0, north).

    Returns
    -------
    ndarray, shape (2 * legs, 3)
        North, east, depth [m] of the waypoints: the start and end of each
        long leg, in the order flown.

    Raises
    ------
    TypeError
        If `legs` is not an int, a number is not a real number or `start`
        not a pair.
    ValueError
        If `legs` < 1, `length` <= 0, `spacing` is zero or a number is not
        finite.

    See Also
    --------
    los_guidance, alos_guidance, read_waypoints

    Examples
    --------
    The mission's survey, four 200 m legs 50 m apart at 15 m depth:

    >>> from auv_control import lawnmower
    >>> lawnmower(legs=4, length=200.0, spacing=50.0, depth=15.0)
    array([[  0.,   0.,  15.],
           [200.,   0.,  15.],
           [200.,  50.,  15.],
           [  0.,  50.,  15.],
           [  0., 100.,  15.],
           [200., 100.,  15.],
           [200., 150.,  15.],
           [  0., 150.,  15.]])
    """
    legs = check_count("legs", legs)
    length = check_real("length", length, positive=True)
    spacing = check_real("spacing", spacing)
    if spacing == 0:
        raise ValueError("spacing must be nonzero (positive: legs to starboard), got 0.0")
    depth = check_real("depth", depth)
    if isinstance(start, (str, bytes)) or not hasattr(start, "__len__") or len(start) != 2:
        raise TypeError(f"start must be a pair (north, east) [m], got {start!r}")
    north0, east0 = (check_real(f"start[{i}]", v) for i, v in enumerate(start))
    heading = check_real("heading", heading)
    along = np.array([np.cos(heading), np.sin(heading)])
    across = np.array([-np.sin(heading), np.cos(heading)])  # 90° to starboard
    points = []
    for i in range(legs):
        first = np.array([north0, east0]) + i * spacing * across
        ends = [first, first + length * along]
        points += ends if i % 2 == 0 else ends[::-1]
    horizontal = np.array(points) + 0.0  # no negative zeros
    return np.column_stack([horizontal, np.full(len(points), depth)])


def _number(text):
    try:
        return float(text)
    except ValueError:
        return None


def read_waypoints(path):
    """Read waypoints from a CSV file of north, east and depth [m], one waypoint a line.

    Parameters
    ----------
    path : str or os.PathLike
        The file: comma-separated numbers, three (north, east, depth) or two
        (north, east) on every line; an optional header line first; blank
        lines and lines starting with ``#`` are skipped.

    Returns
    -------
    ndarray, shape (n, 3) or (n, 2)
        The waypoints, checked as :func:`los_guidance` checks them.

    Raises
    ------
    TypeError
        If `path` is not a path.
    FileNotFoundError
        If the file does not exist.
    ValueError
        If a line holds something other than numbers (the message names the
        file and the line), the lines have different numbers of columns, or
        the waypoints are not a path (fewer than two, or repeated
        positions).

    See Also
    --------
    lawnmower, los_guidance, alos_guidance

    Examples
    --------
    >>> import os, tempfile
    >>> from auv_control import read_waypoints
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     name = os.path.join(folder, "mission.csv")
    ...     with open(name, "w") as f:
    ...         _ = f.write("north,east,depth\\n0,0,10\\n100,0,10\\n100,40,12\\n")
    ...     read_waypoints(name)
    array([[  0.,   0.,  10.],
           [100.,   0.,  10.],
           [100.,  40.,  12.]])
    """
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path must be a str or os.PathLike, got {path!r}")
    rows, width, name = [], None, os.fspath(path)
    with open(path, newline="", encoding="utf-8") as file:
        for number, fields in enumerate(csv.reader(file), start=1):
            fields = [f.strip() for f in fields]
            if not any(fields) or fields[0].startswith("#"):
                continue
            values = [_number(f) for f in fields]
            if None in values:
                if not rows and width is None:  # the header
                    width = len(fields)
                    continue
                bad = fields[values.index(None)]
                raise ValueError(f"{name}, line {number}: {bad!r} is not a number "
                                 "(expected north, east[, depth] in metres)")
            if len(values) not in (2, 3) or (width is not None and len(values) != width):
                expected = "2 or 3" if width is None else str(width)
                raise ValueError(f"{name}, line {number}: {len(values)} columns, expected "
                                 f"{expected} (north, east[, depth] [m])")
            width = len(values)
            rows.append(values)
    if len(rows) < 2:
        raise ValueError(f"{name}: {len(rows)} waypoint(s); a path needs at least 2")
    return _check_waypoints(f"waypoints in {name}", rows, (2, 3))

