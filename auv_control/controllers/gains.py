r"""Sliding-mode gains a finned vehicle can fly: the reaching condition within the fin's authority.

On the REMUS 100 the yaw acceleration is affine in the rudder,
:math:`\dot r = a(v, r) + b\,\delta + c\,d` (:func:`remus_yaw_acceleration`),
and the finned law (:func:`fin_sliding_mode_law`) commands
:math:`\delta = (\nu - \beta\,\mathrm{sat}(S/\varepsilon) - \hat a)/\hat b`
with :math:`\nu = \ddot\psi_d - a_1\dot e_1 - a_2 e_1`. On the true plant,
with :math:`k = b/\hat b > 0`,

.. math::

    \dot S = \dot r - \nu
           = -k\beta\,\mathrm{sat}(S/\varepsilon)
             + \underbrace{(a - k\hat a) + (k - 1)\,\nu + c\,d}_{\Delta}.

Outside the layer the reaching condition :math:`S\dot S \le -\eta |S|`
holds when :math:`k\beta \ge |\Delta| + \eta` for every plant of the box and
every state the loop visits. The helper bounds :math:`|\Delta|` over an
*envelope* :math:`|v| \le v_{max}`, :math:`|r| \le r_{max}` (by default the
shaped reference's rate limit, 5°/s, and the sway of the linear steady turn
at that rate, :math:`v_{max} = |(Y_{ur} - m)/Y_{uv}|\,r_{max}`) and over the
box. In the envelope :math:`|\dot e_1| \le 2 r_{max}` and, the error wrapped,
:math:`|e_1| \le \pi`, so
:math:`|\nu| \le \nu_{max} = \dot r_{d,max} + 2 a_1 r_{max} + a_2 \pi`
(:math:`a_2 = 0` for the SMC; :math:`a_2\pi` is the ISMC's
:math:`|k - 1|\,a_2 |e_1|`). The hydrodynamic coefficients enter :math:`a`
linearly: with :math:`M` fixed,
:math:`a = (M_{11} N_h - M_{21} Y_h)/\det M` where :math:`Y_h, N_h` are the
hull's sway force and yaw moment (:func:`remus_forces` without the rudder),
so the most a box of relative size :math:`\rho` on each of
:math:`Y_{v|v|}, Y_{r|r|}, Y_{uv}, Y_{ur}, N_{v|v|}, N_{r|r|}, N_{uv}, N_{ur}`
adds is :math:`\rho\sum_i |\partial a/\partial h_i\, h_i|`. At each corner of
the box of the mass-matrix and rudder coefficients (the only ones in
:math:`k` and :math:`c`) and each point of an envelope grid,

.. math::

    \sup|\Delta| = |a_0 - k\hat a| + \rho \sum_i \left|
        \frac{\partial a}{\partial h_i} h_i\right| + |k - 1|\,\nu_{max} + |c|\,d_{max},
    \qquad
    \beta \ge \beta_{min} = \max_{box,\ envelope} \frac{\sup|\Delta| + \eta}{k},

with :math:`a_0` the corner's :math:`a` at the nominal hydrodynamics. On
the straight course (:math:`v = r = 0`) only :math:`|k-1|\nu_{max}` and
:math:`|c|\,d_{max}` remain; in a turn the cross-flow drag
:math:`Y_{v|v|} v|v|`, the Munk moment in :math:`N_{uv}` and the rest of
the hull dominate.

The fin must also deliver what the law asks: there the switching term alone
asks :math:`|\delta| = \beta/|\hat b|`, so with a share :math:`\sigma` of the
authority :math:`|\hat b|\,\delta_{max}` given to it (the rest is kept for
the equivalent control, which cancels :math:`\hat a(v, r)` once the vehicle
turns),

.. math::

    \beta \le \beta_{max} = \sigma\,|\hat b|\,\delta_{max}.

When :math:`\beta_{min} > \beta_{max}` no gain can keep the sliding-mode
guarantee within the fin's authority: a larger disturbance bound, a larger
box, a lower speed (:math:`|\hat b| \propto u_0^2`) or a smaller fin
limit cannot be flown.

The layer width follows from the fin's lag :math:`T`: inside the layer
:math:`\dot S = -(\beta/\varepsilon) S` through the lag
:math:`1/(T s + 1)`, whose characteristic polynomial
:math:`T s^2 + s + \beta/\varepsilon` has damping
:math:`\zeta = 1/(2\sqrt{T\beta/\varepsilon})`; :math:`\zeta = 1/\sqrt 2`
gives :math:`\varepsilon = 2 T \beta`. A thinner layer raises the loop gain
:math:`\beta/\varepsilon` beyond what the lagging fin follows (the fin
oscillates: chattering); a wider one leaves a larger heading error, since a
constant residual :math:`\Delta` holds :math:`S` at
:math:`\varepsilon\Delta/(k\beta)` inside the layer, a heading error
:math:`e_1 = \varepsilon\Delta/(k\beta a_1)` for the SMC (the ISMC's
integral removes it).
"""

import dataclasses
import itertools

import numpy as np

from .._validation import check_box, check_real
from ..vehicles.actuators import FIN_LIMIT, check_max_angle
from ..vehicles.remus import remus_forces, remus_yaw_acceleration
from ..vehicles.remus6dof_parameters import Remus6DOFParameters
from ..vehicles.remus_parameters import check_remus, mass_matrix
from .sliding_mode import steering_parameters

__all__ = ["design_sliding_gains", "SlidingGains"]

#: The coefficients whose box corners are enumerated: those of the mass
#: matrix and the rudder (the only ones in ``b`` and ``c``; ``x_g = 0`` is not
#: scaled).
BOX_FIELDS = ("m", "I_z", "Y_vdot", "Y_rdot", "N_vdot", "N_rdot", "Y_uudr", "N_uudr")
#: The hydrodynamic coefficients, linear in ``a``: bounded in closed form.
HULL_FIELDS = ("Y_vv", "Y_rr", "Y_uv", "Y_ur", "N_vv", "N_rr", "N_uv", "N_ur")
#: The shaped reference's rate and acceleration limits (:func:`heading_reference`).
REFERENCE_RATE = float(np.radians(5.0))
REFERENCE_ACCELERATION = float(np.radians(2.0))
#: Points per axis of the envelope grid.
GRID = 21


@dataclasses.dataclass(frozen=True)
class SlidingGains:
    """Gains for a finned sliding-mode controller, from :func:`design_sliding_gains`.

    Parameters
    ----------
    beta : float
        Switching gain [rad/s²].
    eps : float
        Boundary-layer width [rad/s].
    beta_min : float
        Least ``beta`` for the reaching condition over the box and the
        envelope [rad/s²].
    beta_max : float
        Largest ``beta`` within the share of the fin's authority [rad/s²].
    authority : float
        ``|b| max_angle``, the yaw acceleration the whole fin gives on the
        straight course of the nominal model [rad/s²].
    gain_ratio : tuple of float
        Smallest and largest ``k = b / b_nominal`` over the box.

    Examples
    --------
    >>> import numpy as np
    >>> from auv_control import design_sliding_gains
    >>> g = design_sliding_gains(u0=1.5, box=0.1, max_angle=np.radians(15))
    >>> g.beta <= g.beta_max, g.beta_min <= g.beta
    (True, True)
    """

    beta: float
    eps: float
    beta_min: float
    beta_max: float
    authority: float
    gain_ratio: tuple


def design_sliding_gains(
    model=None, u0=1.5, max_angle=None, box=0.2, d_max=0.0, *,
    beta=None, time_constant=0.1, eta=0.01, share=0.5,
    a1=0.3, a2=0.0, r_max=REFERENCE_RATE, v_max=None, r_dot_max=REFERENCE_ACCELERATION,
):
    r"""Choose (or check) ``beta`` and ``eps`` of a finned SMC/ISMC: box, envelope, fin.

    Parameters
    ----------
    model : RemusParameters or Remus6DOFParameters, optional
        The controller's nominal model (default :meth:`RemusParameters.prestero`).
        A 6-DOF model gives its steering-plane coefficients (the same names,
        ``I_z = I_zz``): the result is the one on the :class:`RemusParameters`
        with those numbers.
    u0 : float, optional
        Surge speed [m/s], > 0 (default 1.5).
    max_angle : float, optional
        Fin limit [rad], in (0, pi/2) (default 15°, :func:`rudder_actuator`'s;
        a 6-DOF model's own ``delta_max``, 13.6° for Prestero's).
    box : float, optional
        Relative uncertainty of every coefficient but ``x_g`` (mass matrix,
        rudder and hydrodynamics), in [0, 1) (default 0.2: ±20 %).
    d_max : float, optional
        Bound on the disturbance yaw moment [N·m], >= 0 (default 0).
    beta : float, optional
        A switching gain [rad/s²] to check instead of choosing one: refused
        unless ``beta_min <= beta <= authority``. It is checked against the
        whole fin, not ``beta_max``: `share` is this helper's split of the
        fin when it chooses; a gain given by hand may take a larger share,
        at the cost of the equivalent control's room.
    time_constant : float, optional
        The fin's time constant [s], > 0 (default 0.1); sets ``eps = 2 T beta``.
    eta : float, optional
        Reaching margin [rad/s²], > 0 (default 0.01): ``|S|`` falls at least
        this fast outside the layer.
    share : float, optional
        Share of the fin's authority given to the switching term, in (0, 1]
        (default 0.5; the rest is left for the equivalent control).
    a1, a2 : float, optional
        The surface's gains [1/s, 1/s²], a1 > 0, a2 >= 0 (default 0.3 and 0,
        the SMC of :func:`remus_study`; give the ISMC's a2).
    r_max : float, optional
        The envelope's yaw rate [rad/s], > 0 (default 5°/s, the rate limit of
        :func:`heading_reference`).
    v_max : float, optional
        The envelope's sway velocity [m/s], >= 0 (default
        ``|(Y_ur - m) / Y_uv| r_max``, the linear steady turn at ``r_max``).
    r_dot_max : float, optional
        Bound on the reference's yaw acceleration [rad/s²], >= 0 (default
        2°/s², :func:`heading_reference`'s).

    Returns
    -------
    SlidingGains
        ``beta`` (``beta_max``, the most the share allows, or the `beta` given),
        ``eps = 2 time_constant beta``, and the bounds behind them.

    Raises
    ------
    TypeError
        If `model` is not a :class:`RemusParameters` or a
        :class:`Remus6DOFParameters` (a :class:`SteeringParameters` included)
        or a number is not a real number.
    ValueError
        If a number is out of range; if ``beta_min > beta_max`` (the
        reaching condition cannot hold within the fin's authority); or if a
        given `beta` is below ``beta_min`` or beyond the fin's authority.

    See Also
    --------
    smc_controller, ismc_controller, fin_sliding_mode_law

    Notes
    -----
    The derivation is in the module's documentation (:doc:`/guide/remus`):
    ``beta_min`` is the largest ``(sup |Delta| + eta) / k`` over the corners
    of the box and a grid of the envelope, ``beta_max = share |b| max_angle``.

    Examples
    --------
    A ±20 % box cannot be flown at 1.5 m/s in a 5°/s turn; ±10 % can:

    >>> import numpy as np
    >>> from auv_control import design_sliding_gains
    >>> design_sliding_gains(u0=1.5)
    Traceback (most recent call last):
        ...
    ValueError: the reaching condition needs beta >= ... rad/s² (box = 0.2, ...
    >>> g = design_sliding_gains(u0=1.5, box=0.1, max_angle=np.radians(15))
    >>> g.beta_min < g.beta == g.beta_max
    True

    The paper's ``beta = 20`` asks 50 times what the fin gives at 1.5 m/s:

    >>> design_sliding_gains(u0=1.5, box=0.1, beta=20.0)
    Traceback (most recent call last):
        ...
    ValueError: beta = 20 rad/s² is beyond the fin's authority ... it asks 718.1° of rudder ...
    """
    if max_angle is None:
        max_angle = model.delta_max if isinstance(model, Remus6DOFParameters) else FIN_LIMIT
    model = check_remus("model", steering_parameters(model))
    u0 = check_real("u0", u0, positive=True)
    max_angle = check_max_angle(max_angle)
    box = check_box("box", box)
    d_max = check_real("d_max", d_max, nonnegative=True)
    time_constant = check_real("time_constant", time_constant, positive=True)
    eta = check_real("eta", eta, positive=True)
    share = check_real("share", share, positive=True)
    if share > 1:
        raise ValueError(f"share must be in (0, 1], got {share!r}")
    a1 = check_real("a1", a1, positive=True)
    a2 = check_real("a2", a2, nonnegative=True)
    r_max = check_real("r_max", r_max, positive=True)
    if v_max is None:
        v_max = abs((model.Y_ur - model.m) / model.Y_uv) * r_max
    v_max = check_real("v_max", v_max, nonnegative=True)
    r_dot_max = check_real("r_dot_max", r_dot_max, nonnegative=True)

    nominal = model.as_dict() | {"u0": u0}
    _, b_hat, _ = remus_yaw_acceleration(0.0, 0.0, nominal)
    # Axes: v, r, corner of the mass-matrix and rudder box.
    v = np.linspace(-v_max, v_max, GRID)[:, None, None]
    r = np.linspace(-r_max, r_max, GRID)[None, :, None]
    signs = np.array(list(itertools.product((-1.0, 1.0), repeat=len(BOX_FIELDS)))).T
    plants = dict(nominal)
    for name, sign in zip(BOX_FIELDS, signs, strict=True):
        plants[name] = nominal[name] * (1.0 + box * sign)
    a_hat, _, _ = remus_yaw_acceleration(v, r, nominal)
    a, b, c = remus_yaw_acceleration(v, r, plants)
    k = b / b_hat
    if np.any(k <= 0):
        raise ValueError(f"box = {box!r} lets the rudder's effect change sign; take a smaller box")
    # The hull's share of a, one coefficient at a time: a is linear in each.
    m11, m12, m21, m22 = mass_matrix(plants)
    det = m11 * m22 - m12 * m21
    hull = 0.0
    for name in HULL_FIELDS:
        one = dict.fromkeys(HULL_FIELDS, 0.0) | {"m": 0.0, "Y_uudr": 0.0, "N_uudr": 0.0,
                                                  "x_g": 0.0, "u0": u0, name: nominal[name]}
        Y, N = remus_forces(v, r, 0.0, one)
        hull = hull + np.abs((m11 * N - m21 * Y) / det)
    nu_max = r_dot_max + 2.0 * a1 * r_max + a2 * np.pi
    delta_sup = np.abs(a - k * a_hat) + box * hull + np.abs(k - 1.0) * nu_max + np.abs(c) * d_max
    beta_min = float(np.max((delta_sup + eta) / k))
    authority = float(abs(b_hat) * max_angle)
    beta_max = share * authority
    where = f"at u0 = {u0:g} m/s (max_angle = {np.degrees(max_angle):.4g}°)"
    envelope = (f"box = {box:g}, d_max = {d_max:g} N·m, |r| <= {np.degrees(r_max):.3g}°/s, "
                f"|v| <= {v_max:.3g} m/s")
    if beta is None:
        if beta_min > beta_max:
            raise ValueError(
                f"the reaching condition needs beta >= {beta_min:.4g} rad/s² ({envelope}) "
                f"but the fin gives at most {beta_max:.4g} rad/s² "
                f"{where} to the switching term (share = {share:g} of |b| max_angle = "
                f"{authority:.4g}): no gain can fly this; lower d_max, box or r_max, "
                "or go faster"
            )
        beta = beta_max
    else:
        beta = check_real("beta", beta, positive=True)
        if beta > authority:
            raise ValueError(
                f"beta = {beta:g} rad/s² is beyond the fin's authority |b| max_angle = "
                f"{authority:.4g} rad/s² {where}: it asks "
                f"{np.degrees(beta / abs(b_hat)):.1f}° of rudder on the straight course"
            )
        if beta < beta_min:
            raise ValueError(
                f"beta = {beta:g} rad/s² is below the {beta_min:.4g} rad/s² the reaching "
                f"condition needs ({envelope}) {where}"
            )
    return SlidingGains(
        beta=float(beta), eps=float(2.0 * time_constant * beta), beta_min=beta_min,
        beta_max=float(beta_max), authority=authority,
        gain_ratio=(float(np.min(k)), float(np.max(k))),
    )
