r"""A PID heading controller, the marine toolboxes' baseline.

.. math::

    \tau_u = -\left(k_p e_1 + k_i z + k_d (r - r_d)\right), \quad
    \tau = \mathrm{sat}_{\tau_{max}}(\tau_u), \quad
    \dot z = e_1 + \frac{\tau_u - \tau}{k_i T_t}

with the derivative taken on the measured yaw rate (no derivative kick when
``psi_d`` steps) and back-calculation anti-windup: while the output is held
at the actuator limit ``max_output``, the integral is pulled back with the
tracking time ``T_t``, so it does not wind up. The default is the integral
time ``T_i = kp / ki``, a simple choice; Åström & Hägglund's rule of thumb is
``T_t = sqrt(T_i T_d)`` with ``T_d = kd / kp`` (Advanced PID Control, ISA
2006), which `tracking_time` can set. Without a limit ``tau = tau_u`` and ``z`` is the plain
integral of ``e1``.

On a finned vehicle (a ``model`` given: :class:`RemusParameters` or
:class:`Remus6DOFParameters`) the same law gives a desired yaw acceleration
:math:`\dot r_c = \tau_u` [rad/s²] (gains in 1/s², 1/s³ and 1/s), turned into a
rudder command through the nominal rudder effectiveness :math:`\hat b` of
:func:`remus_yaw_acceleration` at the speed ``u0``,

.. math::

    \delta_c = \mathrm{sat}_{\delta_{max}}(\dot r_c / \hat b),

with no other model term (the PID does not cancel the hydrodynamics, as the
finned SMC does). The default finned gains place the three poles of the
plane without its hydrodynamics, :math:`\ddot\psi = \dot r_c`, with the
integral, at ``-omega`` = -1 rad/s (the straight course's unstable yaw mode
is about +1 rad/s; with ``omega`` = 0.5 the loop is unstable): the characteristic polynomial
:math:`s^3 + k_d s^2 + k_p s + k_i = (s + \omega)^3` gives ``kd = 3 omega``,
``kp = 3 omega²``, ``ki = omega³``; the hydrodynamics the law leaves in
(the unstable yaw mode of the straight course among them) move these poles,
which :func:`control.linearize` of the loop shows.
"""

import numpy as np

from .._validation import check_name, check_real
from ..blocks.protocol import Block
from .laws import heading_error

__all__ = ["pid_controller"]

#: The pole [rad/s] of the default finned gains, ``(s + FIN_POLE)^3`` (module notes).
FIN_POLE = 1.0


def pid_controller(
    kp=None, ki=None, kd=None, *, name="pid", max_output=None, tracking_time=None, wrap=False,
    feedforward=False, model=None, u0=None, output=None,
):
    """Build a PID heading controller with anti-windup and derivative on the yaw rate.

    Parameters
    ----------
    kp : float
        Proportional gain [N·m/rad], >= 0 (with a `model`: [1/s²], default
        ``3 FIN_POLE²`` = 3).
    ki : float
        Integral gain [N·m/(rad·s)], >= 0; 0 gives a PD controller without
        a state (with a `model`: [1/s³], default ``FIN_POLE³`` = 1).
    kd : float
        Derivative gain on ``r - r_d`` [N·m·s/rad], >= 0 (with a `model`:
        [1/s], default ``3 FIN_POLE`` = 3).
    name : str, optional
        System name (default ``'pid'``).
    max_output : float, optional
        Actuator limit [N·m], > 0: the output is clipped to
        ``[-max_output, max_output]`` and the integral is pulled back
        (back-calculation) while it is; default None (no limit). With a
        `model`, the fin limit [rad], in (0, pi/2); default the model's
        ``delta_max`` (a :class:`Remus6DOFParameters`) or 15°.
    tracking_time : float, optional
        Anti-windup tracking time ``T_t`` [s], > 0; default ``kp / ki``
        as built (or 1 s if ``kp = 0``). Only with `max_output` and ``ki > 0``.
    wrap : bool, optional
        Wrap the heading error to ``(-pi, pi]``; default False.
    feedforward : bool, optional
        If True, add the inputs ``r_d`` [rad/s] and ``rdot_d`` [rad/s²]
        (``rdot_d`` is accepted so the PID takes a reference model's three
        outputs; the PID ignores it); default False.
    model : RemusParameters or Remus6DOFParameters, optional
        A finned vehicle's nominal model: the output is then the rudder
        command ``delta_c`` [rad] (module notes); default None (the paper's
        yaw moment ``tau``).
    u0 : float, optional
        Surge speed [m/s] of the rudder effectiveness, > 0, with a `model`
        only; default 1.5.
    output : str, optional
        Name of the rudder command, with a `model` only (default
        ``'delta_c'``; ``'delta_r'`` drives :func:`remus6dof_steering_plane`
        directly, ``'delta_r_c'`` a rudder actuator of that output).

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``psi_d`` [rad] (then ``r_d``, ``rdot_d``), ``r`` [rad/s],
        ``psi`` [rad]; outputs ``tau`` [N·m] (with a `model`, ``delta_c``
        [rad]) and ``e1`` [rad]; state ``z``
        [rad·s] (the integral of ``e1``) if ``ki > 0``. Parameters ``kp``,
        ``ki``, ``kd``.

    Raises
    ------
    TypeError
        If an argument has the wrong type.
    ValueError
        If a gain is negative or not finite, `max_output` or
        `tracking_time` is not > 0, or `tracking_time` is given without
        `max_output` and ``ki > 0``.

    Examples
    --------
    >>> from auv_control import pid_controller
    >>> pid = pid_controller(167.0, 79.3, 21.3, max_output=200.0)
    >>> pid.input_labels, pid.output_labels, pid.state_labels
    (['psi_d', 'r', 'psi'], ['tau', 'e1'], ['z'])
    >>> float(pid.output(0, [0.0], [0.0, 0.0, 0.5])[0])  # -kp e1
    -83.5
    >>> float(pid.output(0, [0.0], [0.0, 0.0, 2.0])[0])  # clipped
    -200.0

    On the REMUS, the desired yaw acceleration ``-kp e1`` over the rudder's
    ``b`` (negative: Prestero's sign):

    >>> from auv_control import RemusParameters, remus_yaw_acceleration
    >>> model = RemusParameters.prestero()
    >>> fin = pid_controller(model=model, u0=1.5)
    >>> b = remus_yaw_acceleration(0.0, 0.0, model.as_dict() | {"u0": 1.5})[1]
    >>> bool(abs(fin.output(0, [0.0], [0.0, 0.0, 0.1])[0] - (-3.0 * 0.1) / b) < 1e-12)
    True

    Closed through the REMUS fin, linearised on the straight course: stable.

    >>> import control as ct, numpy as np
    >>> from auv_control import closed_loop, remus_steering_plant, rudder_actuator
    >>> loop = closed_loop(remus_steering_plant(model), fin, actuator=rudder_actuator())
    >>> poles = ct.linearize(loop, np.zeros(loop.nstates), [0, 0]).poles()
    >>> bool(poles.real.max() < 0)
    True
    """
    finned = model is not None
    if finned:
        from ..vehicles.actuators import FIN_LIMIT, check_max_angle
        from ..vehicles.remus import remus_yaw_acceleration
        from ..vehicles.remus6dof_parameters import Remus6DOFParameters
        from ..vehicles.remus_parameters import RemusParameters
        from .sliding_mode import steering_parameters

        if not isinstance(model, (RemusParameters, Remus6DOFParameters)):
            raise TypeError(f"model must be a RemusParameters or a Remus6DOFParameters (a "
                            f"finned vehicle), got {type(model).__name__}")
        default_limit = model.delta_max if isinstance(model, Remus6DOFParameters) else FIN_LIMIT
        nominal = steering_parameters(model).as_dict() | {
            "u0": check_real("u0", 1.5 if u0 is None else u0, positive=True)}
        effectiveness = float(remus_yaw_acceleration(0.0, 0.0, nominal)[1])
        max_output = check_max_angle(default_limit if max_output is None else max_output,
                                     "max_output")
        defaults = (3 * FIN_POLE**2, FIN_POLE**3, 3 * FIN_POLE)
        kp, ki, kd = (d if g is None else g for g, d in zip((kp, ki, kd), defaults, strict=True))
        command = check_name("output", "delta_c" if output is None else output)
        if command == "e1":
            raise ValueError("output must not be 'e1', the other output's name")
    else:
        for key, value in (("u0", u0), ("output", output)):
            if value is not None:
                raise ValueError(f"{key} = {value!r} applies with a model (a finned vehicle) "
                                 "only")
        missing = [k for k, v in (("kp", kp), ("ki", ki), ("kd", kd)) if v is None]
        if missing:
            raise TypeError(f"pid_controller needs {', '.join(missing)} (the gains of the "
                            "yaw-moment PID; only a finned model has default gains)")
        effectiveness = 1.0
    gains = {key: check_real(key, value, nonnegative=True)
             for key, value in (("kp", kp), ("ki", ki), ("kd", kd))}
    check_name("name", name)
    for flag, value in (("wrap", wrap), ("feedforward", feedforward)):
        if not isinstance(value, bool):
            raise TypeError(f"{flag} must be True or False, got {value!r}")
    limit = None if max_output is None else check_real("max_output", max_output, positive=True)
    integral = gains["ki"] > 0
    if tracking_time is not None:
        if limit is None or not integral:
            raise ValueError(
                f"tracking_time = {tracking_time!r} needs max_output and ki > 0 "
                "(it is the anti-windup's time constant)"
            )
        tracking_time = check_real("tracking_time", tracking_time, positive=True)
    elif integral:
        tracking_time = gains["kp"] / gains["ki"] if gains["kp"] > 0 else 1.0
    reference = ["psi_d", "r_d", "rdot_d"] if feedforward else ["psi_d"]

    def moments(x, u, params):
        if feedforward:
            psi_d, r_d, _, r, psi = u
        else:
            (psi_d, r, psi), r_d = u, 0.0
        e1 = heading_error(psi, psi_d, wrap)
        z = x[0] if integral else 0.0
        unlimited = -(params["kp"] * e1 + params["ki"] * z + params["kd"] * (r - r_d))
        unlimited = unlimited / effectiveness if finned else unlimited
        limited = unlimited if limit is None else np.clip(unlimited, -limit, limit)
        return unlimited, limited, e1

    def output(t, x, u, params):
        _, limited, e1 = moments(x, u, params)
        return [limited, e1]

    def update(t, x, u, params):
        unlimited, limited, e1 = moments(x, u, params)
        if limit is None:
            return [e1]
        # Back-calculation in the law's own units (a yaw acceleration on a finned vehicle).
        excess = (unlimited - limited) * effectiveness if finned else unlimited - limited
        return [e1 + excess / (params["ki"] * tracking_time)]

    return Block(
        name,
        inputs=reference + ["r", "psi"],
        outputs=[command if finned else "tau", "e1"],
        states=["z"] if integral else (),
        update=update if integral else None,
        output=output,
        params=gains,
    ).nlsys()
