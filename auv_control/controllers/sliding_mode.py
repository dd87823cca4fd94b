"""SMC and ISMC heading controllers as python-control IO systems."""

import dataclasses

import numpy as np

from .._validation import check_choice, check_name, check_real
from ..blocks.protocol import Block
from ..vehicles.actuators import FIN_LIMIT, check_max_angle, clip
from ..vehicles.parameters import SteeringParameters, check_parameters
from ..vehicles.remus import remus_yaw_acceleration
from ..vehicles.remus6dof_parameters import Remus6DOFParameters
from ..vehicles.remus_parameters import FIELDS as REMUS_FIELDS
from ..vehicles.remus_parameters import RemusParameters
from .laws import (
    BOUNDARY_LAYERS,
    fin_sliding_mode_law,
    heading_error,
    implicit_boundary_layer,
    sliding_mode_law,
)

__all__ = ["smc_controller", "ismc_controller", "ismc_initial_integral"]

#: Names of the gains, which are the controllers' python-control parameters.
GAINS = ("a1", "a2", "beta", "eps")

SMC_LAWS = ("corrected", "sign-fixed", "printed")
ISMC_LAWS = ("corrected", "reused", "sign-fixed", "printed")


def check_gains(gains):
    """Validate a mapping of gains (any subset of :data:`GAINS`); return floats."""
    checked = {}
    for key, value in gains.items():
        open_ = key in ("a2", "eps")  # a2 = 0: no integral; eps = 0: the relay sgn S
        checked[key] = check_real(key, value, nonnegative=open_, positive=not open_)
    return checked


def steering_parameters(model):
    """The steering-plane coefficients of a 6-DOF model, as a RemusParameters (private helper).

    The 6-DOF fields of the steering plane have the same names and values, but
    for the yaw inertia: ``I_z = I_zz``. Anything else is returned as it is.
    """
    if not isinstance(model, Remus6DOFParameters):
        return model
    values = {name: getattr(model, "I_zz" if name == "I_z" else name) for name in REMUS_FIELDS}
    return RemusParameters(**values)


def _controller(model, gains, law, laws, boundary, wrap, feedforward, name, integral,
                u0=None, max_angle=None, anti_windup=None, output_name=None):
    if isinstance(model, Remus6DOFParameters):
        # Its fins' limit is its own (Prestero's 13.6°), not rudder_actuator's default.
        max_angle = model.delta_max if max_angle is None and integral else max_angle
        model = steering_parameters(model)
    finned = isinstance(model, RemusParameters)
    if finned:
        u0 = check_real("u0", 1.5 if u0 is None else u0, positive=True)
        if law != "corrected":
            raise ValueError(
                f"law must be 'corrected' for a finned model (RemusParameters), got {law!r}; "
                "the printed variants are the paper's errata, for its yaw-moment plant"
            )
        if integral:
            anti_windup = True if anti_windup is None else anti_windup
            if not isinstance(anti_windup, bool):
                raise TypeError(f"anti_windup must be True or False, got {anti_windup!r}")
            max_angle = FIN_LIMIT if max_angle is None else max_angle
            max_angle = check_max_angle(max_angle)
        nominal = model.as_dict() | {"u0": u0}
    else:
        for key, value in (("u0", u0), ("max_angle", max_angle), ("anti_windup", anti_windup),
                           ("output", output_name)):
            if value is not None:
                raise ValueError(
                    f"{key} applies to a finned model (RemusParameters) only; a "
                    "SteeringParameters model carries its own u0 and drives a yaw moment"
                )
        if model is not None and not isinstance(model, SteeringParameters):
            raise TypeError(
                f"model must be a SteeringParameters or a RemusParameters (or a "
                f"Remus6DOFParameters), got "
                f"{type(model).__name__}"
            )
        model = check_parameters("model", model)
        nominal = model.as_dict()
    gains = check_gains(gains)
    check_choice("law", law, laws)
    check_choice("boundary", boundary, tuple(BOUNDARY_LAYERS))
    for flag, value in (("wrap", wrap), ("feedforward", feedforward)):
        if not isinstance(value, bool):
            raise TypeError(f"{flag} must be True or False, got {value!r}")
    check_name("name", name)
    if finned:
        output_name = check_name("output", "delta_c" if output_name is None else output_name)
        if output_name in ("s", "e1"):
            raise ValueError(f"output must not be 's' or 'e1' (the other outputs), got "
                             f"{output_name!r}")

    # The nominal model is closed over, never a python-control parameter: a
    # perturbed plant passed as ``params`` must not perturb the controller.
    reference = ["psi_d", "r_d", "rdot_d"] if feedforward else ["psi_d"]
    if finned:
        # The nominal rudder terms (b, c) are constants of the controller: once.
        rudder = remus_yaw_acceleration(0.0, 0.0, nominal)[1:]
        law_of = fin_sliding_mode_law
        options = {"boundary": boundary, "wrap": wrap, "rudder": rudder}
    else:
        law_of, options = sliding_mode_law, {"boundary": boundary, "law": law, "wrap": wrap}

    def output(t, x, u, params):
        if feedforward:
            psi_d, r_d, rdot_d, v, r, psi = u
        else:
            (psi_d, v, r, psi), r_d, rdot_d = u, 0.0, 0.0
        z = x[0] if integral else 0.0
        a2 = params["a2"] if integral else 0.0
        return law_of(
            psi_d, r_d, rdot_d, v, r, psi, z, nominal,
            params["a1"], a2, params["beta"], params["eps"], **options,
        )

    def update(t, x, u, params):
        # z' = e1: the heading error, as the law computes it, without the law
        return [heading_error(u[-1], u[0], wrap)]

    def update_conditional(t, x, u, params):
        # z' = e1 w: conditional integration, made continuous (see ANTI_WINDUP_BAND).
        delta_c, _, e1 = output(t, x, u, params)
        return [e1 * integration_weight(delta_c, max_angle)]

    if integral and finned and anti_windup:
        update = update_conditional
    block = Block(
        name,
        inputs=reference + ["v", "r", "psi"],
        outputs=[output_name if finned else "tau", "s", "e1"],
        update=update if integral else None,
        output=output,
        states=["z"] if integral else (),
        params=gains,
        discontinuous=relay_reason,
    )
    if law == "corrected" and boundary == "sat":  # S' = -beta sat(S/eps): solved implicitly
        block = dataclasses.replace(block, implicit=implicit_boundary_layer())
    return block.nlsys()


def relay_reason(params):
    """Why the law switches discontinuously: a boundary layer of zero (the Block's check)."""
    if np.any(np.asarray(params["eps"]) == 0):
        return "eps = 0, the ideal relay sgn S"
    return None


#: Width of the ramp of the ISMC's conditional integration, as a fraction of
#: the fin limit: the integral runs at full rate while ``|delta_c| <= limit``,
#: stops once ``|delta_c| >= (1 + band) limit``, and fades linearly between,
#: so that the right-hand side stays continuous for the solver.
ANTI_WINDUP_BAND = 0.1


def integration_weight(delta_c, max_angle):
    """Weight ``w`` in ``z' = e1 w`` of the anti-windup: 1 unsaturated, 0 saturated."""
    excess = (abs(delta_c) - max_angle) / (ANTI_WINDUP_BAND * max_angle)
    return clip(1.0 - excess, 0.0, 1.0)


_COMMON_DOC = """
    model : SteeringParameters or RemusParameters, optional
        The controller's nominal model, fixed when it is built (default
        :meth:`SteeringParameters.paper`). It is not a python-control
        parameter, so perturbing the plant through ``params`` leaves it alone.
        A :class:`Remus6DOFParameters` gives its steering-plane coefficients
        (the same names, ``I_z = I_zz``) and its fin limit ``delta_max``
        (13.6°) as the ISMC's default `max_angle`.
        A :class:`RemusParameters` makes a finned controller: its output is
        the rudder command ``delta_c`` [rad] of :func:`fin_sliding_mode_law`
        (the REMUS model inverted through its mass matrix), for
        :func:`remus_steering_plant` behind a :func:`rudder_actuator`. Design
        its gains with :func:`design_sliding_gains`: the paper's
        ``beta = 20`` asks far more than a REMUS fin gives, and it refuses it.
    a1 : float, optional
        Slope of the sliding surface [1/s], > 0 (default 1.0; the paper only
        says ``a1 > 0``).{a2}
    beta : float, optional
        Switching gain [rad/s²], > 0 (default 20, Table II).
    eps : float, optional
        Boundary-layer width [rad/s], >= 0 (default 0.5, Table II). 0 is
        the ideal relay ``sgn S`` (either boundary's limit): run it sampled
        (:func:`sampled_controller`, implicitly for no chatter), since a
        continuous simulation of a relay refuses it.
    law : {laws}, optional
        Which control law: ``'corrected'`` (default) is the law the Lyapunov
        argument (16) needs; ``'printed'`` is the paper's {eq} as printed;
        ``'sign-fixed'`` mends only its sign{reused}. See the errata page.
    boundary : {{'sat', 'tanh'}}, optional
        Boundary-layer function; ``'sat'`` (the paper's) by default.
    wrap : bool, optional
        Wrap the heading error to ``(-pi, pi]`` so the vehicle turns the
        short way. Default False: ``e1 = psi - psi_d``, as in the paper.
    feedforward : bool, optional
        If True, add the inputs ``r_d`` [rad/s] and ``rdot_d`` [rad/s²] for
        a time-varying reference; default False (constant reference: both 0).
    name : str, optional
        System name (default ``{name!r}``).
    u0 : float, optional
        The finned controller's nominal surge speed [m/s], > 0 (default 1.5);
        only with a :class:`RemusParameters` model. It is frozen into the
        controller's model (``a_hat``, ``b_hat``): the plant's ``u0`` is a
        python-control parameter, and ``simulate(..., params={{'u0': 2.5}})``
        changes the plant alone (the fin then works ``k = (2.5/1.5)² = 2.78``
        times as hard as the model thinks, with no warning). Build the
        controller at the plant's speed; a gain-scheduled controller would
        follow a changing speed (not provided).
    output : str, optional
        Name of the finned controller's command (default ``'delta_c'``, the
        input of :func:`rudder_actuator`'s default). On the 6-DOF plant,
        whose fins are ``delta_r`` and ``delta_s``, ``'delta_c'`` drives no
        actuator: give the rudder actuator's input (``'delta_r_c'``) or
        ``'delta_r'``, so that the loop rule connects it. Only with a finned
        model.{fin}

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``psi_d`` [rad] (then ``r_d``, ``rdot_d`` with `feedforward`)
        and the measured ``v`` [m/s], ``r`` [rad/s], ``psi`` [rad]; outputs
        ``tau`` (yaw moment [N·m]; ``delta_c``, the rudder command [rad], for
        a finned model), ``s`` (sliding variable [rad/s]) and ``e1`` (heading
        error [rad]).{state} The gains are its python-control parameters,
        under the names {gains}.

    Raises
    ------
    TypeError
        If `model` is neither a SteeringParameters nor a RemusParameters, a
        gain is not a real number, a flag is not a bool, or `name` is not a str.
    ValueError
        If a gain is not finite or out of range, `law` or `boundary` is
        not one of the accepted names, a finned model is given another law
        than ``'corrected'``, or a finned option (`u0`...) is given with a
        SteeringParameters model.
"""


def smc_controller(
    model=None, a1=1.0, beta=20.0, eps=0.5, *,
    law="corrected", boundary="sat", wrap=False, feedforward=False, name="smc", u0=None,
    output=None,
):
    return _controller(
        model,
        {"a1": a1, "beta": beta, "eps": eps},
        law, SMC_LAWS, boundary, wrap, feedforward, name, integral=False, u0=u0,
        output_name=output,
    )


smc_controller.__doc__ = (
    """Build the boundary-layer sliding mode heading controller, eq. (9)-(14).

    A static IO system: surface ``S = a1 e1 + e1'`` and the corrected law
    ``tau = -f + (I_z - N_rdot) [rdot_d - a1 e1' - beta sat(S / eps)]``
    (with the controller's nominal ``f`` and inertia).

    Parameters
    ----------"""
    + _COMMON_DOC.format(
        a2="", laws="{'corrected', 'sign-fixed', 'printed'}", eq="(14)", reused="",
        name="smc", state="", gains="``a1``, ``beta``, ``eps``", fin="",
    )
    + """
    See Also
    --------
    ismc_controller, closed_loop

    Examples
    --------
    >>> from auv_control import smc_controller
    >>> smc = smc_controller(a1=1.0, beta=20.0, eps=0.5)
    >>> smc.input_labels, smc.output_labels
    (['psi_d', 'v', 'r', 'psi'], ['tau', 's', 'e1'])
    >>> smc.params
    {'a1': 1.0, 'beta': 20.0, 'eps': 0.5}
    """
)


def ismc_controller(
    model=None, a1=1.0, a2=0.25, beta=20.0, eps=0.5, *,
    law="corrected", boundary="sat", wrap=False, feedforward=False, name="ismc", u0=None,
    max_angle=None, anti_windup=None, output=None,
):
    return _controller(
        model,
        {"a1": a1, "a2": a2, "beta": beta, "eps": eps},
        law, ISMC_LAWS, boundary, wrap, feedforward, name, integral=True, u0=u0,
        max_angle=max_angle, anti_windup=anti_windup, output_name=output,
    )


ismc_controller.__doc__ = (
    """Build the integral sliding mode heading controller, eq. (21)-(22).

    Surface ``S_R = a1 e1 + e1' + a2 z`` with the state ``z`` the integral
    of ``e1``, and the corrected law
    ``tau = -f + (I_z - N_rdot) [rdot_d - a1 e1' - a2 e1 - beta sat(S_R / eps)]``,
    whose ``-a2 e1`` cancels the integral's derivative so that
    ``S_R' = -beta sat(S_R / eps)`` on the nominal plant.

    Parameters
    ----------"""
    + _COMMON_DOC.format(
        a2="""
    a2 : float, optional
        Integral gain of the surface (21) [1/s²], >= 0 (default 0.25 =
        a1²/4, so that the error dynamics inside the layer,
        ``s² + a1 s + a2``, are critically damped).""",
        laws="{'corrected', 'reused', 'sign-fixed', 'printed'}", eq="(22)",
        reused="; ``'reused'`` is the corrected (14) with ``S_R`` and no "
        "``-a2 e1`` term, which is what the paper's text does",
        name="ismc", state=" One state, ``z`` [rad·s]: the integral of ``e1``.",
        gains="``a1``, ``a2``, ``beta``, ``eps``",
        fin="""
    max_angle : float, optional
        The fin limit [rad] the finned ISMC's anti-windup knows (default 15°,
        :func:`rudder_actuator`'s).
    anti_windup : bool, optional
        Conditional integration while the rudder command is beyond
        `max_angle` (default True for a finned model): ``z' = e1 w`` with
        ``w = 1`` while ``|delta_c| <= max_angle``, 0 beyond 1.1 ``max_angle``
        and linear between (continuous, for the solver). False integrates
        ``e1`` always, and the integral winds up during a saturated turn.""",
    )
    + """
    See Also
    --------
    smc_controller, closed_loop

    Notes
    -----
    With ``z(0) = 0`` the loop starts off the surface, ``S_R(0) = a1 e1(0) +
    e1'(0)``, and has the SMC's reaching phase. :func:`ismc_initial_integral`
    gives the ``z(0)`` that puts ``S_R(0) = 0``: no reaching phase, and the
    error then follows ``e1'' + a1 e1' + a2 e1 = 0`` from the start.

    Examples
    --------
    >>> from auv_control import ismc_controller
    >>> ismc = ismc_controller(a1=1.0, a2=0.25)
    >>> ismc.state_labels, ismc.output_labels
    (['z'], ['tau', 's', 'e1'])
    """
)


def ismc_initial_integral(psi0, psi_d=0.0, r0=0.0, r_d=0.0, a1=1.0, a2=0.25, wrap=False):
    """Initial ISMC integral ``z(0)`` that starts the loop on its surface, ``S_R(0) = 0``.

    Solves ``a1 e1(0) + e1'(0) + a2 z(0) = 0`` of eq. (21) for ``z(0)``, the
    known ISMC option that removes the reaching phase.

    Parameters
    ----------
    psi0 : float
        Initial heading [rad].
    psi_d : float, optional
        Desired heading at t = 0 [rad]; default 0.
    r0 : float, optional
        Initial yaw rate [rad/s]; default 0.
    r_d : float, optional
        Desired yaw rate at t = 0 [rad/s]; default 0.
    a1 : float, optional
        Surface slope [1/s], > 0, as given to :func:`ismc_controller`; default 1.
    a2 : float, optional
        Integral gain [1/s²], > 0 (with ``a2 = 0`` no ``z`` can do it); default 0.25.
    wrap : bool, optional
        Wrap the heading error as the controller does; default False.

    Returns
    -------
    float
        ``z(0) = -(a1 e1(0) + e1'(0)) / a2`` [rad·s]: pass it in `x0` of
        :func:`simulate` as the controller's state.

    Raises
    ------
    TypeError
        If an argument is not a real number, or `wrap` not a bool.
    ValueError
        If an argument is not finite, `a1` is not > 0 or `a2` is not > 0.

    Examples
    --------
    >>> from auv_control import closed_loop, ismc_controller, ismc_initial_integral
    >>> from auv_control import simulate, steering_plant
    >>> z0 = ismc_initial_integral(1.0, a1=1.0, a2=0.25)
    >>> z0
    -4.0
    >>> loop = closed_loop(steering_plant(), ismc_controller(a1=1.0, a2=0.25))
    >>> resp = simulate(loop, 1.0, x0={"psi": 1.0, "z": z0})
    >>> abs(float(resp.outputs["s"][0])) < 1e-12  # on the surface from the start
    True
    """
    values = {"psi0": psi0, "psi_d": psi_d, "r0": r0, "r_d": r_d}
    psi0, psi_d, r0, r_d = (check_real(name, value) for name, value in values.items())
    a1 = check_real("a1", a1, positive=True)
    a2 = check_real("a2", a2, positive=True)
    if not isinstance(wrap, bool):
        raise TypeError(f"wrap must be True or False, got {wrap!r}")
    e1 = heading_error(psi0, psi_d, wrap)
    return float(-(a1 * e1 + (r0 - r_d)) / a2)


#: The controllers by name, as the scenarios, the batch and the command line name them.
CONTROLLERS = {"smc": smc_controller, "ismc": ismc_controller}
