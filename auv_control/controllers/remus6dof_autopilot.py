r"""Autopilots for the 6-DOF REMUS study: heading (sliding mode), depth (PID), speed (PI).

The heading law is the package's sliding-mode law (:func:`sliding_mode_law`,
corrected form) turned from a yaw moment into a rudder angle: with a unit
yaw inertia and no model terms the law returns the *desired yaw
acceleration*

.. math::

    \dot r_d = \ddot\psi_d - a_1 \dot e_1 - \beta\,\mathrm{sat}(S/\varepsilon),
    \qquad S = a_1 e_1 + \dot e_1,

and the rudder that produces it on the steering plane's *linear* model at
trim (:func:`remus6dof_steering_matrices`, ``r' = A_rv v + A_rr r + B_r
delta_r``) is

.. math::

    \delta_r = \mathrm{clip}\big((\dot r_d - A_{rv} v - A_{rr} r) / B_r,\ \pm\delta_{max}\big).

Inside the boundary layer and off the fin limit, on the linear steering
plane, the heading error obeys ``e'' + (a1 + beta/eps) e' + a1 (beta/eps) e =
0``: poles ``-a1`` and ``-beta/eps``. This block is a stand-in, kept apart
from the paper's controllers, until the finned SMC of the REMUS steering
work replaces it.

The depth loop holds the depth with the stern planes: a PID on the depth
error ``e_z = z - z_d`` (positive when too deep) with pitch and pitch-rate
feedback in place of the derivative (``z' ~ -u theta`` at small angles):

.. math::

    \delta_s = \mathrm{clip}\big(-k_{p,z} e_z - k_{i,z} \textstyle\int e_z\,dt
        + k_\theta \theta + k_q q,\ \pm\delta_{max}\big).

Prestero's sign: a positive stern-plane angle pitches the nose down
(``M_uuds < 0``), so a vehicle too deep gets a negative angle.

The speed loop holds the surge speed with the propeller: a PI on the speed
error ``e_u = u - u_d`` over the thrust that holds ``u_d`` against the
model's axial drag (Prestero's surge equation in a steady straight run,
``(m - X_udot) u' = X_uu u|u| + thrust``):

.. math::

    \mathrm{thrust} = \mathrm{clip}\big(-X_{uu} u_d |u_d| - k_{p,u} e_u
        - k_{i,u} \textstyle\int e_u\,dt,\ 0,\ T_{max}\big).

Linearised about the run at ``u_d`` off the limits, that surge equation and
the PI give the characteristic polynomial

.. math::

    (m - X_{\dot u}) s^2 + (k_{p,u} + 2 |X_{uu}| |u_d|) s + k_{i,u} = 0.

The propeller only pushes (the lower limit is 0); the integral has no
anti-windup, as the depth PID's.
"""

import numpy as np

from .._validation import check_name, check_real
from ..blocks.protocol import Block
from ..vehicles.actuators import THRUST_FACTOR
from ..vehicles.remus6dof import check_remus6dof, remus6dof_steering_matrices, trim_speed
from .laws import implicit_boundary_layer, sliding_mode_law
from .sliding_mode import relay_reason

__all__ = [
    "remus6dof_heading_controller",
    "remus6dof_depth_controller",
    "remus6dof_speed_controller",
]

#: A "model" that makes :func:`sliding_mode_law` return the desired yaw
#: acceleration: unit yaw inertia, no hydrodynamic terms.
_UNIT_MODEL = {
    "I_z": 1.0, "N_rdot": 0.0, "Y_vdot": 0.0, "X_udot": 0.0, "Y_rdot": 0.0, "u0": 0.0,
    "N_v": 0.0, "N_r": 0.0,
}


def remus6dof_heading_controller(
    model=None, u0=None, a1=0.2, beta=0.2, eps=0.2, *, name="heading",
):
    """Build the interim sliding-mode rudder autopilot of the 6-DOF study.

    Parameters
    ----------
    model : Remus6DOFParameters, optional
        The controller's nominal vehicle, closed over (never a python-control
        parameter); default :meth:`Remus6DOFParameters.prestero`.
    u0 : float, optional
        Surge speed [m/s] of the linear steering model, > 0; default
        ``sqrt(-X_prop / X_uu)`` of `model` (pass the trim's ``u``).
    a1 : float, optional
        Slope of the sliding surface [1/s], > 0; default 0.2 (a 5 s time
        constant: a 90° step then asks for at most ~7°/s of yaw rate and
        ~9° of rudder, inside the 13.6° limit).
    beta : float, optional
        Switching gain [rad/s²], > 0; default 0.2.
    eps : float, optional
        Boundary-layer width [rad/s], > 0; default 0.2 (so ``beta/eps = 1``/s).
    name : str, optional
        System name (default ``'heading'``).

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``psi_d`` [rad] and the measured ``v`` [m/s], ``r`` [rad/s],
        ``psi`` [rad]; outputs ``delta_r`` [rad] (clipped to the model's
        ``±delta_max``), ``s`` [rad/s] and ``e1`` [rad]; python-control
        parameters ``a1``, ``beta``, ``eps``.

    Raises
    ------
    TypeError
        If `model` is not a Remus6DOFParameters, a gain not a real number or
        `name` not a str.
    ValueError
        If a gain or `u0` is not finite and positive.

    Examples
    --------
    At rest, 10° short of the desired heading, inside the boundary layer:
    the law asks for ``(beta/eps) a1 e`` = 0.035 rad/s² of yaw acceleration,
    which takes -1.18° of rudder (a negative rudder turns to starboard,
    Prestero's sign):

    >>> import numpy as np
    >>> from auv_control import remus6dof_heading_controller
    >>> ctrl = remus6dof_heading_controller()
    >>> delta_r, s, e1 = ctrl.output(0, [], [np.radians(10), 0, 0, 0])
    >>> round(float(np.degrees(delta_r)), 2), round(float(s), 4)
    (-1.18, -0.0349)
    """
    model = check_remus6dof("model", model)
    nominal = model.as_dict()
    u0 = trim_speed(nominal) if u0 is None else check_real("u0", u0, positive=True)
    gains = {k: check_real(k, v, positive=True) for k, v in
             (("a1", a1), ("beta", beta), ("eps", eps))}
    A, B = remus6dof_steering_matrices(model, u0)
    a_rv, a_rr, b_r = float(A[1, 0]), float(A[1, 1]), float(B[1, 0])
    limit = nominal["delta_max"]

    def output(t, x, u, params):
        psi_d, v, r, psi = u
        rdot_d, s, e1 = sliding_mode_law(
            psi_d, 0.0, 0.0, v, r, psi, 0.0, _UNIT_MODEL,
            params["a1"], 0.0, params["beta"], params["eps"],
        )
        delta = np.clip((rdot_d - a_rv * v - a_rr * r) / b_r, -limit, limit)
        return [delta, s, e1]

    return Block(
        check_name("name", name),
        inputs=("psi_d", "v", "r", "psi"),
        outputs=("delta_r", "s", "e1"),
        output=output,
        params=gains,
        implicit=implicit_boundary_layer(),
        discontinuous=relay_reason,
    ).nlsys()


def remus6dof_depth_controller(
    model=None, kp_z=0.5, ki_z=0.05, k_theta=2.0, k_q=1.5, *, name="depth",
):
    """Build the constant-depth stern-plane PID of the 6-DOF study.

    Parameters
    ----------
    model : Remus6DOFParameters, optional
        Where the fin limit ``delta_max`` comes from; default
        :meth:`Remus6DOFParameters.prestero`.
    kp_z : float, optional
        Proportional gain on the depth error [rad/m], >= 0; default 0.5.
    ki_z : float, optional
        Integral gain [rad/(m·s)], >= 0; default 0.05.
    k_theta : float, optional
        Pitch feedback [rad/rad], >= 0; default 2.
    k_q : float, optional
        Pitch-rate feedback [rad/(rad/s)], >= 0; default 1.5.
    name : str, optional
        System name (default ``'depth'``).

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``z_d``, ``z`` [m], ``theta`` [rad], ``q`` [rad/s]; state
        ``z_int`` [m·s], the integral of ``e_z = z - z_d``; outputs
        ``delta_s`` [rad] (clipped to ``±delta_max``) and ``e_z`` [m];
        python-control parameters ``kp_z``, ``ki_z``, ``k_theta``, ``k_q``.

    Raises
    ------
    TypeError
        If `model` is not a Remus6DOFParameters, a gain not a real number or
        `name` not a str.
    ValueError
        If a gain is not finite or negative.

    Examples
    --------
    One metre too deep, level: the law asks for ``-kp_z`` = -0.5 rad (nose
    up), clipped to the fin limit, -13.6° = -0.237 rad.

    >>> from auv_control import remus6dof_depth_controller
    >>> depth = remus6dof_depth_controller()
    >>> [round(float(y), 3) for y in depth.output(0, [0.0], [0.0, 1.0, 0.0, 0.0])]
    [-0.237, 1.0]
    """
    model = check_remus6dof("model", model)
    limit = model.delta_max
    gains = {k: check_real(k, v, nonnegative=True) for k, v in
             (("kp_z", kp_z), ("ki_z", ki_z), ("k_theta", k_theta), ("k_q", k_q))}

    def output(t, x, u, params):
        z_d, z, theta, q = u
        e_z = z - z_d
        delta = (-params["kp_z"] * e_z - params["ki_z"] * x[0]
                 + params["k_theta"] * theta + params["k_q"] * q)
        return [np.clip(delta, -limit, limit), e_z]

    def update(t, x, u, params):
        return [u[1] - u[0]]

    return Block(
        check_name("name", name),
        inputs=("z_d", "z", "theta", "q"),
        outputs=("delta_s", "e_z"),
        states=("z_int",),
        update=update,
        output=output,
        params=gains,
    ).nlsys()


def remus6dof_speed_controller(model=None, kp_u=14.0, ki_u=2.8, *, thrust_max=None, name="speed"):
    r"""Build the surge-speed PI of the 6-DOF study, with the trim thrust as feedforward.

    The law (module notes) commands
    ``clip(-X_uu u_d|u_d| - kp_u e_u - ki_u int(e_u), 0, thrust_max)`` with
    ``e_u = u - u_d``: the feedforward alone holds ``u_d`` where the thrust
    only meets the axial drag; at the 6-DOF trim the integral adds what the
    buoyancy's axial part asks beyond it (``(W - B) sin(theta*)`` = 0.33 N
    at Prestero's trim, pitched 2.7° nose down), so the speed error there is
    zero.

    The default gains come from the double pole at ``-omega = -0.3`` rad/s
    of the linearised loop at the nominal speed ``u0 = sqrt(-X_prop /
    X_uu)`` (1.544 m/s): ``ki_u = omega² (m - X_udot)`` = 2.83 and ``kp_u =
    2 omega (m - X_udot) - 2 |X_uu| u0`` = 13.84, rounded to 2.8 and 14.
    The poles, roots of ``(m - X_udot) s² + (kp_u + 2 |X_uu| u_d) s +
    ki_u``, are then -0.351 and -0.254 rad/s at ``u0`` and -0.315 and
    -0.283 rad/s at the 6-DOF trim's 1.477 m/s: about twice as fast as the
    open-loop surge pole ``2 X_uu u0 / (m - X_udot)`` = -0.159 rad/s (a
    6.3 s time constant), and slow enough that a 0.5 m/s speed error asks
    ``kp_u`` 0.5 = 7 N, inside the 7.7 N between the nominal thrust and the
    limit.

    Parameters
    ----------
    model : Remus6DOFParameters, optional
        The controller's nominal vehicle (``X_uu`` of the feedforward,
        ``X_prop`` of the default limit), closed over (never a python-control
        parameter); default :meth:`Remus6DOFParameters.prestero`.
    kp_u : float, optional
        Proportional gain [N/(m/s)], >= 0; default 14.
    ki_u : float, optional
        Integral gain [N/m], >= 0; default 2.8.
    thrust_max : float, optional
        Thrust limit [N], > 0; default ``3 X_prop`` of `model` (11.58 N for
        Prestero's vehicle, :data:`THRUST_LIMIT` of :func:`thrust_actuator`):
        it holds ``sqrt(3) u0`` = 2.67 m/s, just above the REMUS 100's 2.5
        m/s top speed, and its roll torque ``3 |K_prop|`` = 1.63 N·m is well
        inside the restoring ``z_g W`` = 5.86 N·m.
    name : str, optional
        System name (default ``'speed'``).

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``u_d`` and the measured ``u`` [m/s]; state ``u_int`` [m],
        the integral of ``e_u``; outputs ``thrust`` [N] (clipped to ``[0,
        thrust_max]``) and ``e_u`` [m/s]; python-control parameters ``kp_u``
        and ``ki_u``.

    Raises
    ------
    TypeError
        If `model` is not a Remus6DOFParameters, a gain or `thrust_max` not a
        real number, or `name` not a str.
    ValueError
        If a gain is not finite or negative, or `thrust_max` not finite and
        positive.

    See Also
    --------
    thrust_actuator, remus6dof_depth_controller, trim_start

    Examples
    --------
    On speed with no integral, the thrust is the feedforward, ``-X_uu u0²``
    = ``X_prop`` at ``u0 = sqrt(-X_prop / X_uu)``; 0.1 m/s slow adds
    ``kp_u`` 0.1 = 1.4 N:

    >>> import numpy as np
    >>> from auv_control import remus6dof_speed_controller
    >>> speed = remus6dof_speed_controller()
    >>> u0 = np.sqrt(3.86 / 1.62)
    >>> [round(float(y), 4) for y in speed.output(0, [0.0], [u0, u0])]
    [3.86, 0.0]
    >>> [round(float(y), 4) for y in speed.output(0, [0.0], [u0, u0 - 0.1])]
    [5.26, -0.1]
    """
    model = check_remus6dof("model", model)
    drag = model.X_uu
    limit = THRUST_FACTOR * model.X_prop if thrust_max is None else check_real(
        "thrust_max", thrust_max, positive=True)
    gains = {k: check_real(k, v, nonnegative=True) for k, v in (("kp_u", kp_u), ("ki_u", ki_u))}

    def output(t, x, u, params):
        u_d, speed = u
        e_u = speed - u_d
        thrust = -drag * u_d * np.abs(u_d) - params["kp_u"] * e_u - params["ki_u"] * x[0]
        return [np.clip(thrust, 0.0, limit), e_u]

    def update(t, x, u, params):
        return [u[1] - u[0]]

    return Block(
        check_name("name", name),
        inputs=("u_d", "u"),
        outputs=("thrust", "e_u"),
        states=("u_int",),
        update=update,
        output=output,
        params=gains,
    ).nlsys()
