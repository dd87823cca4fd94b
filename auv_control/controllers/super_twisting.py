r"""The super-twisting (second-order sliding mode) heading controller.

On the SMC's surface :math:`S = a_1 e_1 + \dot e_1` the law asks for the yaw
acceleration

.. math::

    \dot r_{cmd} = \ddot\psi_d - a_1 \dot e_1 + w, \quad
    w = -k_1 |S|^{1/2}\,\mathrm{sgn}\,S + z, \quad \dot z = -k_2\,\mathrm{sgn}\,S,

and a model-inversion step turns it into the moment,
:math:`\tau = (\hat I_z - \hat N_{\dot r})\,\dot r_{cmd} - \hat f(v, r)`
(hats: the controller's nominal model). On the plant (18),
:math:`\dot S = w + d/M` with :math:`M = I_z - N_{\dot r}`: with
:math:`\zeta = z + d/M` this is the super-twisting algorithm
:math:`\dot S = -k_1 |S|^{1/2}\mathrm{sgn}\,S + \zeta`,
:math:`\dot\zeta = -k_2\,\mathrm{sgn}\,S + \tfrac{d}{dt}(d/M)`. If
:math:`|\tfrac{d}{dt}(d/M)| \le L`, ``S`` and ``S'`` reach zero in finite
time for gains above a bound: ``k2 > L`` is necessary (otherwise the
perturbation can hold ``zeta`` away from zero). The sufficient condition
checked here is Moreno & Osorio's (IEEE TAC 57, 1035-1040, 2012): their
quadratic Lyapunov function exists when the linear part of the algorithm in
their coordinates, :math:`G(s) = \tfrac12 / (s^2 + \tfrac{k_1}{2} s +
\tfrac{k_2}{2})`, satisfies the bounded-real condition
:math:`\|G\|_\infty < 1/L`. With :math:`x = \omega^2`,
:math:`|G(j\omega)|^{-2} = 4[(k_2/2 - x)^2 + k_1^2 x / 4]`, whose minimum over
``x >= 0`` is :math:`k_2^2` when :math:`k_1^2 \ge 4 k_2` and
:math:`k_1^2 k_2 / 2 - k_1^4 / 16` otherwise; the condition is then ``k2 > L``
and :math:`k_1^4 - 8 k_2 k_1^2 + 16 L^2 < 0`, i.e.

.. math::

    k_2 > L, \qquad k_1 > 2\sqrt{k_2 - \sqrt{k_2^2 - L^2}}.

At Levant's ``k2 = 1.1 L`` (Levant 2003, Int. J. Control 76, 924-941) this
asks for ``k1 > 1.602 sqrt(L)``: Levant's ``k1 = 1.5 sqrt(L)`` is not
certified by it, so the default is ``k1 = 1.7 sqrt(L)``. The
moment is continuous (``z`` is a state, ``|S|^{1/2}`` is continuous), so the
boundary layer's chattering-versus-accuracy trade-off is gone: a Lipschitz
disturbance is rejected exactly, not to within ``eps / (a1 beta)``.

The yaw-acceleration command and the inversion are separate functions
(:func:`super_twisting_acceleration`, and ``tau`` from
:func:`~auv_control.yaw_moment` and :func:`~auv_control.yaw_inertia`) so that
a plant driven by a fin angle needs only another inversion.
"""

import numpy as np

from .._validation import check_name, check_real
from ..blocks.protocol import Block
from ..vehicles.actuators import clip
from ..vehicles.dynamics import yaw_inertia, yaw_moment
from ..vehicles.parameters import check_parameters
from .laws import heading_error

__all__ = ["sta_controller", "sta_gains", "super_twisting_acceleration"]

#: Default bound on the disturbance moment's rate |d'| [N·m/s]: the paper's
#: d1 = 2 cos t has |d1'| <= 2.
DEFAULT_DISTURBANCE_RATE = 2.0


def sta_gains(disturbance_rate, model=None):
    """Super-twisting gains for a bound on the disturbance moment's rate.

    Parameters
    ----------
    disturbance_rate : float
        Bound on ``|d'(t)|`` [N·m/s], > 0 (for ``d = A sin(w t)`` it is
        ``A w``).
    model : SteeringParameters, optional
        The nominal model whose yaw inertia ``M = I_z - N_rdot`` scales the
        bound to ``L = disturbance_rate / M`` [rad/s³]; default
        :meth:`SteeringParameters.paper`.

    Returns
    -------
    k1 : float
        ``1.7 sqrt(L)`` [rad^(1/2)/s^(3/2)], above Moreno & Osorio's
        ``1.602 sqrt(L)`` at this `k2` (see the module's notes).
    k2 : float
        ``1.1 L`` [rad/s³] (Levant).
    L : float
        The bound on ``|d/dt (d / M)|`` [rad/s³].

    Raises
    ------
    TypeError
        If `disturbance_rate` is not a real number or `model` not a
        SteeringParameters.
    ValueError
        If `disturbance_rate` is not finite and > 0.

    Examples
    --------
    The paper's ``d1 = 2 cos t`` on the paper preset (``M = 8.35`` kg·m²):

    >>> from auv_control import sta_gains
    >>> [round(g, 4) for g in sta_gains(2.0)]
    [0.832, 0.2635, 0.2395]
    """
    rate = check_real("disturbance_rate", disturbance_rate, positive=True)
    bound = rate / yaw_inertia(check_parameters("model", model).as_dict())
    return float(1.7 * np.sqrt(bound)), 1.1 * bound, bound


def _k1_bound(k2, bound):
    """Moreno & Osorio's lower bound on k1 for k2 > L (module notes)."""
    return float(2.0 * np.sqrt(k2 - np.sqrt(k2**2 - bound**2)))


def super_twisting_acceleration(psi_d, r_d, rdot_d, r, psi, z, a1, k1, wrap=False):
    r"""Yaw-acceleration command of the super-twisting law, before model inversion.

    Parameters
    ----------
    psi_d, r_d, rdot_d : float or ndarray
        Desired heading [rad], its rate [rad/s] and acceleration [rad/s²].
    r, psi : float or ndarray
        Measured yaw rate [rad/s] and heading [rad].
    z : float or ndarray
        The integral term [rad/s²] (the controller's state).
    a1 : float or ndarray
        Surface slope [1/s], > 0.
    k1 : float or ndarray
        Gain of the ``|S|^(1/2)`` term [rad^(1/2)/s^(3/2)], > 0.
    wrap : bool, optional
        Wrap the heading error to ``(-pi, pi]``; default False.

    Returns
    -------
    acceleration : float or ndarray
        ``rdot_d - a1 e1' - k1 |S|^(1/2) sgn(S) + z`` [rad/s²].
    s : float or ndarray
        Sliding variable ``a1 e1 + e1'`` [rad/s].
    e1 : float or ndarray
        Heading error [rad].

    Examples
    --------
    >>> from auv_control import super_twisting_acceleration
    >>> acc, s, e1 = super_twisting_acceleration(0, 0, 0, 0.0, 0.25, 0.0, 1.0, 2.0)
    >>> float(acc), float(s), float(e1)
    (-1.0, 0.25, 0.25)
    """
    e1 = heading_error(psi, psi_d, wrap)
    e1_dot = r - r_d
    s = a1 * e1 + e1_dot
    acceleration = rdot_d - a1 * e1_dot - k1 * np.sqrt(np.abs(s)) * np.sign(s) + z
    return acceleration, s, e1


def implicit_twisting(s, z, k1, k2, period):
    r"""One implicit step of the super-twisting algorithm, in closed form (private helper).

    Brogliato, Polyakov & Efimov (IEEE TAC 65(8), 2020) discretise
    :math:`\dot S = -k_1|S|^{1/2}\mathrm{sgn}\,S + z`,
    :math:`\dot z = -k_2\,\mathrm{sgn}\,S` backward in time:

    .. math::

        S_{k+1} = S_k + T\,(-k_1 |S_{k+1}|^{1/2}\sigma_{k+1} + z_{k+1}),\quad
        z_{k+1} = z_k - T k_2 \sigma_{k+1},\quad \sigma_{k+1} \in \mathrm{Sgn}(S_{k+1}).

    With :math:`w = S_k + T z_k` the generalised equation has one solution:
    :math:`S_{k+1} = 0` and :math:`\sigma = w / (T^2 k_2)` when :math:`|w|
    \le T^2 k_2`; otherwise :math:`\sigma = \mathrm{sgn}\,w` and
    :math:`q = |S_{k+1}|^{1/2}` is the positive root of :math:`q^2 + T k_1 q
    - (|w| - T^2 k_2) = 0`. Written without branches (``clip`` and
    ``maximum``), for floats, arrays and the tracer.

    Returns
    -------
    z_next : the integral term at the next sample [rad/s²].
    nu : the rate ``(S_{k+1} - S_k) / T`` asked of the sliding variable over
        the sample [rad/s²], ``-k1 |S_{k+1}|^{1/2} sgn S_{k+1} + z_{k+1}``.
    """
    w = s + period * z
    c = period * period * k2
    sigma = clip(w / c, -1.0, 1.0)
    excess = np.maximum(np.abs(w) - c, 0.0)
    q = 0.5 * (np.sqrt((period * k1) ** 2 + 4.0 * excess) - period * k1)
    z_next = z - period * k2 * sigma
    return z_next, z_next - k1 * q * sigma


def _switching(params):
    """Why the super-twisting is discontinuous (its Block's ``discontinuous``)."""
    return "sgn S of the super-twisting (z' = -k2 sgn S)"


def sta_controller(
    model=None, a1=1.0, k1=None, k2=None, *, disturbance_rate=None, wrap=False,
    feedforward=False, name="sta",
):
    """Build the super-twisting heading controller (a continuous second-order sliding mode).

    ``tau = -f + (I_z - N_rdot) [rdot_d - a1 e1' - k1 |S|^(1/2) sgn S + z]``,
    ``z' = -k2 sgn S``, on ``S = a1 e1 + e1'``, with the nominal model's ``f``
    and inertia (see the module's notes for the derivation).

    Parameters
    ----------
    model : SteeringParameters, optional
        The controller's nominal model, closed over (default
        :meth:`SteeringParameters.paper`).
    a1 : float, optional
        Surface slope [1/s], > 0 (default 1.0, as the SMC).
    k1 : float, optional
        Gain of ``|S|^(1/2) sgn S`` [rad^(1/2)/s^(3/2)], > 0; default
        ``1.7 sqrt(L)`` (:func:`sta_gains`); with `disturbance_rate` it must
        exceed ``2 sqrt(k2 - sqrt(k2^2 - L^2))`` (Moreno & Osorio).
    k2 : float, optional
        Gain of the integral term [rad/s³], > 0 and > ``L`` when
        `disturbance_rate` is given; default ``1.1 L``.
    disturbance_rate : float, optional
        The bound on ``|d'|`` [N·m/s] the gains are chosen for, ``L =
        disturbance_rate / (I_z - N_rdot)``; default 2 (the paper's
        ``2 cos t``) when a gain is left to its default, else no check.
    wrap : bool, optional
        Wrap the heading error to ``(-pi, pi]``; default False.
    feedforward : bool, optional
        If True, add the inputs ``r_d`` [rad/s] and ``rdot_d`` [rad/s²];
        default False (both 0).
    name : str, optional
        System name (default ``'sta'``).

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``psi_d`` [rad] (then ``r_d``, ``rdot_d`` with `feedforward`),
        ``v`` [m/s], ``r`` [rad/s], ``psi`` [rad]; outputs ``tau`` [N·m],
        ``s`` [rad/s], ``e1`` [rad]; one state ``z`` [rad/s²], the integral
        term (it converges to ``-d/M``, the disturbance estimate). Parameters
        ``a1``, ``k1``, ``k2``.

    Raises
    ------
    TypeError
        If an argument has the wrong type.
    ValueError
        If a gain is not finite and > 0, or, for the stated
        `disturbance_rate`, ``k2 <= L`` (the super-twisting cannot then hold
        ``S = 0``) or `k1` fails Moreno & Osorio's condition.

    See Also
    --------
    sta_gains, smc_controller, closed_loop

    Notes
    -----
    ``|S|^(1/2) sgn S`` is not Lipschitz at ``S = 0`` and ``z' = -k2 sgn S``
    switches there: once sliding, an adaptive ODE solver's error estimate
    collapses its step at every sign change (to ~1e-7 s), so a continuous run
    does not finish; ``max_step`` cannot help (it bounds the largest step,
    not the smallest). :func:`simulate`, :func:`simulate_batch` and
    :func:`monte_carlo` therefore refuse this controller in a continuous loop
    (``ValueError``, before integrating). Run it as it runs on a computer,
    sampled: ``simulate_sampled(plant, sta, T, period=0.001,
    discretization='implicit')`` (Brogliato, Polyakov & Efimov's implicit
    step: no numerical chattering; ``'explicit'`` samples and holds the law
    as it is), ``simulate_batch(..., controller=sta, period=...)`` or
    :func:`sampled_controller`.

    Examples
    --------
    >>> from auv_control import closed_loop, simulate, sta_controller, steering_plant
    >>> sta = sta_controller()
    >>> sta.state_labels, sta.params
    (['z'], {'a1': 1.0, 'k1': 0.8319..., 'k2': 0.2634...})
    >>> sta_controller(k2=0.2, disturbance_rate=2.0)
    Traceback (most recent call last):
    ...
    ValueError: k2 = 0.2 must exceed L = disturbance_rate / (I_z - N_rdot) = 0.2395 rad/s^3 ...
    """
    model = check_parameters("model", model)
    a1 = check_real("a1", a1, positive=True)
    for flag, value in (("wrap", wrap), ("feedforward", feedforward)):
        if not isinstance(value, bool):
            raise TypeError(f"{flag} must be True or False, got {value!r}")
    check_name("name", name)
    if disturbance_rate is None and (k1 is None or k2 is None):
        disturbance_rate = DEFAULT_DISTURBANCE_RATE
    if disturbance_rate is not None:
        k1_default, k2_default, bound = sta_gains(disturbance_rate, model)
        k1 = k1_default if k1 is None else k1
        k2 = k2_default if k2 is None else k2
    k1 = check_real("k1", k1, positive=True)
    k2 = check_real("k2", k2, positive=True)
    if disturbance_rate is not None and not k2 > bound:
        raise ValueError(
            f"k2 = {k2!r} must exceed L = disturbance_rate / (I_z - N_rdot) = {bound:.4g} "
            f"rad/s^3 (disturbance_rate = {disturbance_rate!r} N·m/s): with k2 <= L the "
            "disturbance can hold the sliding variable away from zero; raise k2 (Levant: 1.1 L)"
        )
    if disturbance_rate is not None and not k1 > (k1_min := _k1_bound(k2, bound)):
        raise ValueError(
            f"k1 = {k1!r} must exceed 2 sqrt(k2 - sqrt(k2^2 - L^2)) = {k1_min:.4g} "
            f"rad^(1/2)/s^(3/2) for k2 = {k2!r} and L = {bound:.4g} rad/s^3 (Moreno & "
            "Osorio's quadratic-Lyapunov condition); raise k1"
        )

    nominal = model.as_dict()
    inertia = yaw_inertia(nominal)
    reference = ["psi_d", "r_d", "rdot_d"] if feedforward else ["psi_d"]

    def signals(u):
        """``(psi_d, r_d, rdot_d, v, r, psi)``: the inputs, the rates 0 without feedforward."""
        if feedforward:
            return u
        psi_d, v, r, psi = u
        return psi_d, 0.0, 0.0, v, r, psi

    def law(x, u, params):
        psi_d, r_d, rdot_d, v, r, psi = signals(u)
        acceleration, s, e1 = super_twisting_acceleration(
            psi_d, r_d, rdot_d, r, psi, x[0], params["a1"], params["k1"], wrap
        )
        return inertia * acceleration - yaw_moment(v, r, nominal), s, e1

    def output(t, x, u, params):
        return list(law(x, u, params))

    def update(t, x, u, params):
        return [-params["k2"] * np.sign(law(x, u, params)[1])]

    def implicit(block, period):
        # Its own closed form, not built from block's functions: an output replaced
        # with dataclasses.replace is not seen (the Block's implicit docstring says so)
        def step_law(x, u, params):
            psi_d, r_d, rdot_d, v, r, psi = signals(u)
            # S and e1 as the explicit law has them; the |S|^(1/2) and z terms become nu
            _, s, e1 = super_twisting_acceleration(
                psi_d, r_d, rdot_d, r, psi, 0.0, params["a1"], 0.0, wrap)
            z_next, nu = implicit_twisting(s, x[0], params["k1"], params["k2"], period)
            acceleration = rdot_d - params["a1"] * (r - r_d) + nu
            return inertia * acceleration - yaw_moment(v, r, nominal), s, e1, z_next

        return Block(
            name, inputs=reference + ["v", "r", "psi"], outputs=["tau", "s", "e1"],
            states=["z"], update=lambda t, x, u, p: [step_law(x, u, p)[3]],
            output=lambda t, x, u, p: list(step_law(x, u, p)[:3]),
            params={"a1": a1, "k1": k1, "k2": k2},
        )

    return Block(
        name,
        inputs=reference + ["v", "r", "psi"],
        outputs=["tau", "s", "e1"],
        states=["z"],
        update=update,
        output=output,
        params={"a1": a1, "k1": k1, "k2": k2},
        implicit=implicit,
        discontinuous=_switching,
    ).nlsys()
