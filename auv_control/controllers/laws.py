r"""The sliding-mode control laws, as pure functions (SMC eq. 9-14, ISMC eq. 21-22).

The corrected law, the one the Lyapunov step (16) needs, is

.. math::

    \tau = -\hat f(v, r) + (\hat I_z - \hat N_{\dot r})
        \left[\ddot\psi_d - a_1 \dot e_1 - a_2 e_1 - \beta\,\mathrm{sat}(S/\varepsilon)\right]

with :math:`S = a_1 e_1 + \dot e_1 + a_2 \int e_1\,dt` (``a2 = 0`` for the SMC)
and hats marking the controller's nominal model. The law is two steps: the
yaw acceleration the surface asks for (:func:`desired_yaw_acceleration`, the
bracket), then the model's inversion to the actuator's input: a yaw moment
through the paper's inertia (:func:`sliding_mode_law`), or a rudder angle
through the REMUS mass matrix (:func:`fin_sliding_mode_law`). The IO systems
and the batched simulator call these; nothing else writes the law again.
"""

import dataclasses
import math

import numpy as np

from .._validation import check_choice
from ..vehicles.actuators import clip
from ..vehicles.dynamics import yaw_inertia, yaw_moment
from ..vehicles.remus import remus_yaw_acceleration

__all__ = ["sliding_mode_law", "heading_error", "desired_yaw_acceleration", "fin_sliding_mode_law"]


def _sat(x):
    return clip(x, -1.0, 1.0)


#: Denominator floor of :func:`_switching`: ``S = 0`` with ``eps = 0`` gives 0.
_TINY = 1e-300


def _switching(s, eps, boundary_layer):
    """The switching value ``boundary(S / eps)``; for ``eps = 0`` the relay sgn S, its limit.

    ``sat(S / eps) = S / max(|S|, eps)``: the same number for ``eps > 0``
    (``S / eps`` inside the layer, exactly ±1 outside), and ``sgn S`` for
    ``eps = 0``, with no division by zero, on floats, arrays and traced values.
    ``tanh(S / eps)`` with eps floored at a tiny width: ``sgn S`` for ``eps = 0``.
    """
    if isinstance(s, float) and isinstance(eps, float):
        if eps > 0.0:
            return clip(s / eps, -1.0, 1.0) if boundary_layer is _sat else boundary_layer(s / eps)
        return float(np.sign(s))
    if boundary_layer is not _sat:
        with np.errstate(over="ignore"):  # |S| / 1e-300 may pass the largest float: tanh = ±1
            return boundary_layer(s / np.maximum(eps, _TINY))
    return s / np.maximum(np.maximum(np.abs(s), eps), _TINY)


#: Boundary-layer functions: the paper's saturation, or a smooth tanh.
BOUNDARY_LAYERS = {"sat": _sat, "tanh": np.tanh}

#: Variants of the law. ``(scale_f, sign, cancel_integral)``: whether the yaw
#: inertia multiplies ``f`` as printed, the sign of the switching term, and
#: whether the equivalent control cancels the integral's derivative ``a2 e1``.
LAWS = {
    "corrected": (False, -1.0, True),
    "reused": (False, -1.0, False),
    "sign-fixed": (True, -1.0, False),
    "printed": (True, +1.0, False),
}


def heading_error(psi, psi_d, wrap=False):
    """Heading error ``e1 = psi - psi_d`` of eq. (7) [rad].

    Parameters
    ----------
    psi : float or ndarray
        Heading [rad].
    psi_d : float or ndarray
        Desired heading [rad].
    wrap : bool, optional
        If True, wrap the error to ``(-pi, pi]`` so the vehicle turns the short
        way; default False (the error is the plain difference, as in the paper).

    Returns
    -------
    float or ndarray
        The error [rad].

    Examples
    --------
    >>> from auv_control import heading_error
    >>> heading_error(1.0, 0.25)
    0.75
    >>> round(float(heading_error(3.5, -3.0, wrap=True)), 6)
    0.216815
    """
    e1 = psi - psi_d
    if wrap:
        turns = (e1 - np.pi) / (2.0 * np.pi)
        # math.ceil of a finite float is numpy's number (exactly), at a fraction of its cost
        finite = isinstance(turns, float) and math.isfinite(turns)
        e1 = e1 - 2.0 * np.pi * (math.ceil(turns) if finite else np.ceil(turns))
    return e1


def sliding_mode_law(
    psi_d, r_d, rdot_d, v, r, psi, z, model, a1, a2, beta, eps,
    *, boundary="sat", law="corrected", wrap=False,
):
    r"""Yaw moment, sliding variable and heading error of the (I)SMC.

    Parameters
    ----------
    psi_d, r_d, rdot_d : float or ndarray
        Desired heading [rad], its rate [rad/s] and acceleration [rad/s²].
    v, r, psi : float or ndarray
        Measured sway velocity [m/s], yaw rate [rad/s] and heading [rad].
    z : float or ndarray
        Integral of the heading error [rad·s] (the ISMC's state; 0 for SMC).
    model : Mapping
        The controller's nominal coefficients by field name.
    a1 : float or ndarray
        Sliding-surface slope [1/s], > 0.
    a2 : float or ndarray
        Integral gain of the ISMC surface (21) [1/s²], >= 0; 0 gives the SMC.
    beta : float or ndarray
        Switching gain [rad/s²], > 0.
    eps : float or ndarray
        Boundary-layer width [rad/s], >= 0 (0: the ideal relay ``sgn S``).
    boundary : {'sat', 'tanh'}, optional
        Boundary-layer function; ``'sat'`` (the paper's) by default.
    law : {'corrected', 'reused', 'sign-fixed', 'printed'}, optional
        ``'corrected'`` (default) is the law the Lyapunov argument needs;
        ``'reused'`` is it without the ``-a2 e1`` term (the paper reuses (14)
        for the ISMC); ``'printed'`` is (14)/(22) as printed, with ``f`` inside
        the bracket and ``+beta``; ``'sign-fixed'`` is the printed law with
        only the sign mended.
    wrap : bool, optional
        Wrap the heading error to ``(-pi, pi]``; default False.

    Returns
    -------
    tau : float or ndarray
        Control yaw moment [N·m].
    s : float or ndarray
        Sliding variable ``a1 e1 + e1' + a2 z`` [rad/s].
    e1 : float or ndarray
        Heading error [rad].

    Raises
    ------
    ValueError
        If `law` or `boundary` is not one of the accepted names. (The numbers
        are not checked here, on the simulation's hot path; the controller
        factories and :func:`simulate` check them.)

    Notes
    -----
    The corrected law gives, for the nominal plant and ``d = 0``,
    :math:`\dot S = -\beta\,\mathrm{sat}(S/\varepsilon)`.

    Examples
    --------
    At rest, 1 rad off, the SMC of the paper's gains saturates at
    ``-(I_z - N_rdot) beta``:

    >>> from auv_control import SteeringParameters, sliding_mode_law
    >>> model = SteeringParameters.paper().as_dict()
    >>> tau, s, e1 = sliding_mode_law(0, 0, 0, 0, 0, 1.0, 0, model, 1.0, 0.0, 20.0, 0.5)
    >>> round(float(tau), 9), s, e1
    (-167.0, 1.0, 1.0)
    """
    scale_f = _variant(law, boundary)[0]
    bracket, s, e1 = _acceleration(
        psi_d, r_d, rdot_d, r, psi, z, a1, a2, beta, eps, boundary, law, wrap
    )
    inertia = yaw_inertia(model)
    f = yaw_moment(v, r, model)
    tau = inertia * bracket - (inertia * f if scale_f else f)
    return tau, s, e1


def _variant(law, boundary):
    try:
        return LAWS[law] + (BOUNDARY_LAYERS[boundary],)
    except (KeyError, TypeError):
        check_choice("law", law, tuple(LAWS))
        check_choice("boundary", boundary, tuple(BOUNDARY_LAYERS))
        raise


def _acceleration(psi_d, r_d, rdot_d, r, psi, z, a1, a2, beta, eps, boundary, law, wrap):
    """The bracket of the law (the yaw acceleration asked for), ``s`` and ``e1``."""
    _, sign, cancel_integral, boundary_layer = _variant(law, boundary)
    e1 = heading_error(psi, psi_d, wrap)
    e1_dot = r - r_d
    s = a1 * e1 + e1_dot + a2 * z
    bracket = rdot_d - a1 * e1_dot + sign * beta * _switching(s, eps, boundary_layer)
    if cancel_integral:
        bracket = bracket - a2 * e1
    return bracket, s, e1


def desired_yaw_acceleration(
    psi_d, r_d, rdot_d, r, psi, z, a1, a2, beta, eps, *, boundary="sat", wrap=False,
):
    r"""The yaw acceleration the corrected sliding-mode law asks for [rad/s²].

    ``rdot_d - a1 e1' - a2 e1 - beta sat(S / eps)``: whatever the vehicle,
    an input that produces exactly this yaw acceleration gives
    :math:`\dot S = -\beta\,\mathrm{sat}(S/\varepsilon)`. The laws invert a
    model to reach it: :func:`sliding_mode_law` with the paper's yaw
    inertia, :func:`fin_sliding_mode_law` with the REMUS mass matrix.

    Parameters
    ----------
    psi_d, r_d, rdot_d : float or ndarray
        Desired heading [rad], its rate [rad/s] and acceleration [rad/s²].
    r, psi : float or ndarray
        Measured yaw rate [rad/s] and heading [rad].
    z : float or ndarray
        Integral of the heading error [rad·s] (0 for the SMC).
    a1, a2, beta, eps : float or ndarray
        Surface slope [1/s], integral gain [1/s²] (0 for the SMC), switching
        gain [rad/s²] and boundary-layer width [rad/s] (``eps = 0``: the
        relay ``sgn S``).
    boundary : {'sat', 'tanh'}, optional
        Boundary-layer function (default ``'sat'``).
    wrap : bool, optional
        Wrap the heading error to ``(-pi, pi]`` (default False).

    Returns
    -------
    rdot_c : float or ndarray
        The yaw acceleration asked for [rad/s²].
    s : float or ndarray
        Sliding variable ``a1 e1 + e1' + a2 z`` [rad/s].
    e1 : float or ndarray
        Heading error [rad].

    Raises
    ------
    ValueError
        If `boundary` is not one of the accepted names.

    Examples
    --------
    >>> from auv_control import desired_yaw_acceleration
    >>> [float(x) for x in desired_yaw_acceleration(0, 0, 0, 0.0, 1.0, 0, 1.0, 0.0, 0.2, 0.05)]
    [-0.2, 1.0, 1.0]
    """
    return _acceleration(
        psi_d, r_d, rdot_d, r, psi, z, a1, a2, beta, eps, boundary, "corrected", wrap
    )


def fin_sliding_mode_law(
    psi_d, r_d, rdot_d, v, r, psi, z, model, a1, a2, beta, eps, *, boundary="sat", wrap=False,
    rudder=None,
):
    r"""Rudder command, sliding variable and heading error of the (I)SMC on the REMUS 100.

    The corrected law with the REMUS model inverted exactly: from
    :func:`remus_yaw_acceleration`, ``r' = a(v, r) + b delta`` (the 2x2
    mass matrix solved, so the rudder's own sway force acts on ``r'``
    through the coupling), and

    .. math::

        \delta_c = \frac{\dot r_c - \hat a(v, r)}{\hat b}, \qquad
        \dot r_c = \ddot\psi_d - a_1 \dot e_1 - a_2 e_1
            - \beta\,\mathrm{sat}(S/\varepsilon),

    with hats for the controller's nominal model; on it, with the fin
    unsaturated and no disturbance, :math:`\dot S = -\beta\,\mathrm{sat}(S/\varepsilon)`.

    Parameters
    ----------
    psi_d, r_d, rdot_d : float or ndarray
        Desired heading [rad], its rate [rad/s] and acceleration [rad/s²].
    v, r, psi : float or ndarray
        Measured sway velocity [m/s], yaw rate [rad/s] and heading [rad].
    z : float or ndarray
        Integral of the heading error [rad·s] (0 for the SMC).
    model : Mapping
        The nominal coefficients by field name (:class:`RemusParameters`)
        and the nominal speed ``'u0'`` [m/s].
    a1, a2, beta, eps : float or ndarray
        Surface slope [1/s], integral gain [1/s²] (0 for the SMC), switching
        gain [rad/s²] and boundary-layer width [rad/s] (``eps = 0``: the
        relay ``sgn S``).
    boundary : {'sat', 'tanh'}, optional
        Boundary-layer function (default ``'sat'``).
    wrap : bool, optional
        Wrap the heading error to ``(-pi, pi]`` (default False).
    rudder : tuple, optional
        The model's ``(b, c)`` of :func:`remus_yaw_acceleration`, computed
        once (default: computed on each call).

    Returns
    -------
    delta_c : float or ndarray
        Rudder command [rad] (not limited: the actuator saturates it).
    s : float or ndarray
        Sliding variable [rad/s].
    e1 : float or ndarray
        Heading error [rad].

    Raises
    ------
    ValueError
        If `boundary` is not one of the accepted names.

    Examples
    --------
    At rest, 0.1 rad to starboard of the reference, the switching term asks
    for ``-beta`` of yaw acceleration: ``beta / |b|`` of rudder, positive
    (Prestero's sign turns the vehicle to port):

    >>> from auv_control import RemusParameters, fin_sliding_mode_law
    >>> model = RemusParameters.prestero().as_dict() | {"u0": 1.5}
    >>> delta_c, s, e1 = fin_sliding_mode_law(0, 0, 0, 0, 0, 0.1, 0, model, 1.0, 0.0, 0.2, 0.05)
    >>> round(float(delta_c), 4)   # 0.2 / 1.5958
    0.1253
    """
    rdot_c, s, e1 = desired_yaw_acceleration(
        psi_d, r_d, rdot_d, r, psi, z, a1, a2, beta, eps, boundary=boundary, wrap=wrap
    )
    a, b, _ = remus_yaw_acceleration(v, r, model, rudder)
    return (rdot_c - a) / b, s, e1


class implicit_boundary_layer:  # noqa: N801 (a callable, named for what it gives)
    r"""``Block.implicit`` of a boundary-layer law: its implicit map of one sample (private).

    For a law whose sliding variable obeys :math:`\dot S = -\beta\,
    \mathrm{sat}(S/\varepsilon)` on its nominal model, the map of one sample
    of that model by forward Euler (the controller's own integral included)
    is :math:`S_{k+1} = S_k - T\beta\sigma_k`. The implicit (backward)
    choice takes the switching value at the *predicted* :math:`S_{k+1}`,
    :math:`\sigma_k = \mathrm{sat}(S_{k+1}/\varepsilon)` (Acary & Brogliato
    2010), whose solution is :math:`\sigma_k = \mathrm{sat}(S_k/(\varepsilon
    + T\beta))`: the same law with the width `width` read as ``width + T
    gain``. Inside the widened layer :math:`S_{k+1} = S_k\,\varepsilon /
    (\varepsilon + T\beta)`, for every period; with :math:`\varepsilon = 0`
    it is dead-beat (:math:`S_{k+1} = 0` once :math:`|S_k| \le T\beta`).

    Called as ``implicit(block, period)`` with the block it is attached to,
    so that a block edited by ``dataclasses.replace`` (a limiter wrapped
    around its output) keeps its edit: the map calls the block's own
    ``output`` and ``update`` with the widened width, advances the states by
    forward Euler (as the explicit map does) and reads `width` and `gain`
    from the parameters at each sample (so a batch's gains per run apply).
    """

    __slots__ = ("width", "gain")

    def __init__(self, width="eps", gain="beta"):
        self.width, self.gain = width, gain

    def __reduce__(self):
        return (implicit_boundary_layer, (self.width, self.gain))

    def __call__(self, block, period):
        output, update, n = block.output, block.update, len(block.states)
        width, gain = self.width, self.gain

        def widened(p):
            return {**p, width: p[width] + period * p[gain]}

        def out(t, x, u, p):
            return output(t, x, u, widened(p))

        def step(t, x, u, p):
            dx = update(t, x, u, widened(p))
            return [x[i] + period * dx[i] for i in range(n)]  # forward Euler

        return dataclasses.replace(block, update=step if n else None, output=out, check=None,
                                   implicit=None, discontinuous=None)
