r"""Depth autopilots for the 6-DOF REMUS: a sliding-mode law and MSS's successive loops.

**The sliding-mode depth law** (Healey & Lienard 1993, section IV, the
diving subsystem) is designed on the pitch-heave rows of the 6-DOF
linearisation at the straight, level trim (:func:`remus6dof_linearize`), in
deviations from the trim: :math:`\Delta x = (w - w^*, q, \theta - \theta^*,
e_z)`, :math:`e_z = z - z_d`, and with integral action a fifth state
:math:`\zeta = \int e_z\,dt` (:math:`\dot\zeta = e_z`, so the augmented
:math:`A` gains a row :math:`e_z^T` and :math:`b` a zero):

.. math::

    \Delta\dot x = A\,\Delta x + b\,(\delta_s - \delta_s^*).

The heave velocity ``w`` is kept: the pitch-heave instability of Prestero's
vehicle (:math:`+0.37 \pm 0.40j` on these four rows) is the Munk moment
:math:`M_{uw} u w`; without ``w`` the three rows ``(q, theta, z)`` are
stable (:math:`-0.25 \pm 0.81j`) and the design model would miss it.

*The surface.* A gain :math:`k` places the poles of :math:`A - b k^T` at
:math:`\{0, p_1, \dots\}` (:func:`control.place`); :math:`s` is the left
eigenvector of its zero pole, :math:`s^T (A - b k^T) = 0`, scaled to
:math:`s_z = 1` (so :math:`\sigma` is in metres, and on the trim's straight
course :math:`\sigma = e_z`). The sliding variable is
:math:`\sigma = s^T \Delta x`. On :math:`\sigma = 0` the motion is that of
the placed poles :math:`p_i` (the zero pole's mode is :math:`\sigma` itself).

*The law.* With :math:`\delta_s = \delta_s^* - k^T \Delta x -
\eta\,\mathrm{sat}(\sigma/\phi)/(s^T b)`,

.. math::

    \dot\sigma = s^T(A - b k^T)\Delta x - \eta\,\mathrm{sat}(\sigma/\phi)
               = -\eta\,\mathrm{sat}(\sigma/\phi)

on the nominal linear model: :math:`|\sigma|` falls at the rate
:math:`\eta` [m/s] outside the layer :math:`|\sigma| \le \phi` [m], and
as :math:`e^{-(\eta/\phi) t}` inside it. The sign: :math:`\sigma` grows
with the stern plane as :math:`s^T b` does, so dividing by :math:`s^T b`
(not its magnitude) makes the switching term oppose :math:`\sigma`
whichever sign :math:`s^T b` has. :math:`\delta_s^*` is the trim's stern
plane of the controller's nominal model (-9.3° for Prestero's vehicle at
the nominal thrust: the 7 N of positive buoyancy is held by it).

*The bounded depth error.* The surface reads
:math:`\bar e_z = \mathrm{clip}(e_z, \pm e_{max})` instead of :math:`e_z`
(Healey & Lienard saturate it): a large depth change then asks the dive of
a depth error :math:`e_{max}`, a bounded pitch (on the linear model the
steady dive pitch :math:`\Delta\theta = G\,e_{max}`, ``dive_pitch`` of
:func:`design_depth_gains`), not a saturated fin. The integral runs on
:math:`e_z w(e_z)` with :math:`w = \mathrm{clip}(2 - |e_z|/e_{max}, 0, 1)`:
at full rate within :math:`e_{max}`, not at all beyond
:math:`2 e_{max}` (no wind-up during a long dive), continuous for the solver.

*The fin budget* (:func:`design_depth_gains`). The stern plane splits into
the trim, the equivalent part and the switching part,

.. math::

    |\delta_s^*| + \sup_{\mathcal E} |k^T \Delta x| + \eta/|s^T b| \le \delta_{max}

on the tight side (the side :math:`\delta_s^*` is on: 69 % of ±13.6° is
used by the trim), with :math:`\sup_{\mathcal E}|k^T\Delta x| = \sum_j
|k_j| X_j` over the envelope box :math:`|\Delta x_j| \le X_j`. Then the law
is never clipped inside the envelope.

*The reaching condition over a box.* On a plant of the box (each heave and
pitch coefficient within :math:`\pm\rho` of the nominal), nonlinear in the
pitch-heave states, :math:`\dot\sigma = \Delta(x) - \kappa\,\eta\,
\mathrm{sat}(\sigma/\phi)` with :math:`\kappa = s^T g/s^T b` (:math:`g` the
true plant's stern-plane column) and :math:`\Delta(x) = s^T f(x,
\delta_s^* - k^T\Delta x)` (:math:`f` the true pitch-heave rows, with the
integral's :math:`\dot\zeta`): zero on the nominal linear model, and at the
trim the true plant's trim mismatch. :math:`\sigma\dot\sigma \le
-\eta_0|\sigma|` outside the layer holds wherever :math:`\kappa\eta \ge
|\Delta| + \eta_0`, so

.. math::

    \eta \ge \eta_{min} = \max_{box,\ \mathcal E} \frac{|\Delta(x)| + \eta_0}{\kappa},

with :math:`\Delta` computed exactly on the 6-DOF equations at each corner
of the box of the mass-matrix and stern-plane coefficients and each point
of an envelope grid, and the hull coefficients (linear in the forces) bounded
in closed form, :math:`\rho\sum_i|\partial\Delta/\partial h_i\,h_i|`.

**The successive-loop PID** (Fossen 2021, section 16.3; MSS
``SIMremus100.m``): an outer PI on the depth gives the desired pitch, an
inner PID with heave-velocity feedback the stern plane,

.. math::

    \theta_d = K_{pz}\big(e_z + \tfrac{1}{T_z}\textstyle\int e_z\,dt\big), \qquad
    \delta_s = K_{p\theta}\,\mathrm{ssa}(\theta - \theta_d) + K_{d\theta} q
             + K_{i\theta}\textstyle\int \mathrm{ssa}(\theta - \theta_d)\,dt + K_w w,

which is MSS's law with the opposite sign of :math:`\delta_s`: in MSS's
``remus100.m`` that these gains were tuned on (commit 0bb6015, 2024-06-16),
``tau(5) = x_s Z_s`` with ``x_s < 0`` and ``Z_s = -c delta_s``, so a
positive stern plane pitches the nose *up*; in Prestero's model (and
ours, ``M_uuds < 0``) it pitches the nose down.

References
----------
.. [1] Healey, A. J., and Lienard, D. (1993). Multivariable sliding mode
   control for autonomous diving and steering of unmanned underwater
   vehicles. *IEEE Journal of Oceanic Engineering* 18(3), 327-339.
.. [2] Fossen, T. I. (2021). *Handbook of Marine Craft Hydrodynamics and
   Motion Control*, 2nd ed., Wiley, section 16.3 (successive loop closure).
.. [3] Fossen, T. I., MSS (Marine Systems Simulator),
   github.com/cybergalactic/MSS, ``VESSELS/SIMremus100.m`` (commit 0bb6015).
.. [4] Prestero, T. (2001). *Verification of a six-degree of freedom
   simulation model for the REMUS autonomous underwater vehicle*, MIT/WHOI.
"""

import dataclasses
import itertools

import control as ct
import numpy as np

from .._validation import check_box, check_name, check_real
from ..blocks.protocol import Block
from ..vehicles.actuators import check_max_angle, clip
from ..vehicles.remus6dof import STATES, _equations, check_remus6dof, remus6dof_plant
from ..vehicles.remus6dof_trim import remus6dof_trim
from .laws import implicit_boundary_layer

__all__ = [
    "depth_smc_controller",
    "design_depth_gains",
    "DepthGains",
    "depth_pid_controller",
]

#: The pitch-heave states of the design, in the order of ``Delta x``.
DEPTH_STATES = ("w", "q", "theta", "z")
#: Default poles of the sliding surface [1/s]: three (w, q, theta on sigma = 0),
#: and the integral's.
SURFACE_POLES = (-0.2, -0.3, -0.4)
INTEGRAL_POLE = -0.1
#: Default bound of the depth error in the surface [m].
DEPTH_ERROR = 2.0
#: The coefficients whose box corners are enumerated: the pitch-heave part of
#: the mass matrix and the stern plane (nonlinear in the accelerations).
BOX_FIELDS = ("Z_wdot", "Z_qdot", "M_wdot", "M_qdot", "Z_uuds", "M_uuds")
#: The pitch-heave hull coefficients, linear in the forces: bounded in closed form.
HULL_FIELDS = ("Z_ww", "Z_qq", "Z_uw", "Z_uq", "M_ww", "M_qq", "M_uw", "M_uq")
#: The depth-holding envelope's pitch rate and pitch [rad/s, rad]: 0.5°/s and 1°.
Q_MAX = float(np.radians(0.5))
THETA_MAX = float(np.radians(1.0))
#: Points per axis of the envelope grid.
GRID = 7
#: What the budget and the reaching condition leave out, stated with them.
ASSUMPTIONS = (
    "Proved on the 6-DOF equations restricted to the pitch-heave states (w, q, theta, z and "
    "the integral) over the envelope box, with u, v, p, r, phi held at the trim (roll, yaw, "
    "the speed loss and the heading loop's couplings are outside), the stern plane applied "
    "at once (the fin's lag and rate limit are outside: the layer width phi = 2 T eta is "
    "chosen for a lag T, not proved), in continuous time (sampling is outside), for the "
    "coefficient box given (B, W, m and the other coefficients nominal), and for states "
    "inside the envelope only (the reaching condition does not prove that the loop stays "
    "in it)."
)


def _trim_thrust(plant, u0):
    """The thrust [N] whose straight, level trim runs at `u0` (and the trim)."""
    p = plant.params
    thrust = p["X_prop"]
    op = remus6dof_trim(plant, thrust)
    if u0 is None:
        return thrust, op
    for _ in range(50):  # u ~ sqrt(thrust): a fixed point that converges in a few steps
        u = op.states[0]
        if abs(u - u0) < 1e-12:
            break
        thrust = thrust - p["X_uu"] * (u0 * u0 - u * u)
        op = remus6dof_trim(plant, thrust)
    return thrust, op


def _augment(A, b, integral):
    if not integral:
        return A, b
    n = A.shape[0]
    Aa = np.zeros((n + 1, n + 1))
    Aa[:n, :n] = A
    Aa[n, DEPTH_STATES.index("z")] = 1.0
    return Aa, np.append(b, 0.0)


def _check_poles(poles, count, name):
    values = np.atleast_1d(np.asarray(poles))
    if values.ndim != 1 or values.size != count or not np.issubdtype(values.dtype, np.number):
        raise ValueError(f"{name} must be {count} real numbers < 0, got {poles!r}")
    if np.iscomplexobj(values) or not np.all(np.isfinite(values)) or np.any(values >= 0):
        raise ValueError(f"{name} must be {count} real numbers < 0, got {poles!r}")
    if len(set(values.tolist())) != values.size:
        raise ValueError(f"{name} must be distinct (control.place), got {poles!r}")
    return tuple(float(p) for p in values)


def _design(model, u0, poles, integral_pole):
    """The linear design: trim, A, b, k, s (s_z = 1) of the pitch-heave subsystem."""
    model = check_remus6dof("model", model)
    if u0 is not None:
        u0 = check_real("u0", u0, positive=True)
    integral = integral_pole is not None
    poles = _check_poles(poles, 3, "poles")
    if integral:
        integral_pole = check_real("integral_pole", integral_pole)
        poles = _check_poles((*poles, integral_pole), 4, "poles and integral_pole")
    plant = remus6dof_plant(model)
    thrust, op = _trim_thrust(plant, u0)
    lin = ct.linearize(plant, op.states, op.inputs)
    rows = [STATES.index(s) for s in DEPTH_STATES]
    A = lin.A[np.ix_(rows, rows)]
    b = lin.B[rows, 1]
    A, b = _augment(A, b, integral)
    k = np.asarray(ct.place(A, b[:, None], [0.0, *poles])).ravel()
    values, vectors = np.linalg.eig((A - np.outer(b, k)).T)
    s = np.real(vectors[:, np.argmin(np.abs(values))])
    s = s / s[DEPTH_STATES.index("z")]
    return {
        "model": model, "plant": plant, "trim": op, "thrust": thrust, "A": A, "b": b,
        "k": k, "s": s, "poles": poles, "integral": integral,
        "w_star": float(op.states[STATES.index("w")]),
        "theta_star": float(op.states[STATES.index("theta")]),
        "delta_star": float(op.inputs[1]),
    }


def _gain_names(integral):
    k = ["k_w", "k_q", "k_theta", "k_z"] + (["k_int"] if integral else [])
    s = ["s_w", "s_q", "s_theta", "s_z"] + (["s_int"] if integral else [])
    return k, s


def _dive_pitch(design, depth_error):
    """Steady pitch deviation [rad] of the linear loop with ``e_z`` held at `depth_error`."""
    A, b, k, s = design["A"][:3, :3], design["b"][:3], design["k"][:3], design["s"][:3]
    M = np.zeros((4, 4))
    M[:3, :3] = A - np.outer(b, k)
    M[:3, 3] = b
    M[3, :3] = s
    rhs = np.zeros(4)
    rhs[3] = -design["s"][3] * depth_error  # s_z e_max (the integral held at zero)
    # rows w, q, theta: the equivalent control's k_z e term acts on them too
    rhs[:3] = b * design["k"][3] * depth_error
    return float(np.linalg.solve(M, rhs)[2])


def depth_sliding_law(z_d, w, q, theta, z, zeta, params, trim, b_s, limit):
    """The sliding-mode stern plane (module notes), arrays or numbers (private helper).

    `trim` is ``(w*, theta*, delta_s*)``, `b_s` the design model's ``(b_w, b_q)``.
    Returns ``(delta_s_c, sigma, e_z)``.
    """
    w_star, theta_star, delta_star = trim
    e_z = z - z_d
    e_max = params["e_z_max"]
    e = clip(e_z, -e_max, e_max)
    dw, dtheta = w - w_star, theta - theta_star
    sigma = params["s_w"] * dw + params["s_q"] * q + params["s_theta"] * dtheta + (
        params["s_z"] * e)
    equivalent = params["k_w"] * dw + params["k_q"] * q + params["k_theta"] * dtheta + (
        params["k_z"] * e)
    if "s_int" in params:  # structure, fixed when the block is built: not a value branch
        sigma = sigma + params["s_int"] * zeta
        equivalent = equivalent + params["k_int"] * zeta
    s_b = params["s_w"] * b_s[0] + params["s_q"] * b_s[1]
    switching = params["eta_z"] * clip(sigma / params["phi_z"], -1.0, 1.0) / s_b
    delta = clip(delta_star - equivalent - switching, -limit, limit)
    return delta, sigma, e_z


def depth_smc_controller(
    model=None, u0=None, *, poles=SURFACE_POLES, integral_pole=INTEGRAL_POLE, eta=2.0,
    phi=0.4, depth_error=DEPTH_ERROR, max_angle=None, name="depth",
):
    r"""Build the sliding-mode stern-plane depth autopilot (Healey & Lienard 1993).

    The law of the module notes: ``sigma = s^T Delta x`` on the pitch-heave
    deviations from the trim ``(w - w*, q, theta - theta*, clip(z - z_d,
    ±depth_error)[, zeta])`` and ``delta_s = delta_s* - k^T Delta x - eta
    sat(sigma / phi) / (s^T b)``, clipped to ``±max_angle``. ``k`` places
    the poles of the linearised pitch-heave loop at ``{0, poles,
    integral_pole}``; ``s`` is the zero pole's left eigenvector, ``s_z = 1``.

    Parameters
    ----------
    model : Remus6DOFParameters, optional
        The controller's nominal vehicle (default
        :meth:`Remus6DOFParameters.prestero`): its trim and linearisation
        are computed once, when the block is built, and closed over (never
        python-control parameters).
    u0 : float, optional
        The trim's surge speed [m/s], > 0: the design trims `model` at the
        thrust that runs at `u0`. Default: the trim at the nominal thrust
        ``X_prop`` (1.477 m/s for Prestero's vehicle).
    poles : sequence of 3 float, optional
        The sliding surface's poles [1/s], distinct and < 0 (default -0.2,
        -0.3, -0.4): the motion on ``sigma = 0``.
    integral_pole : float or None, optional
        The pole [1/s] the integral of the depth error adds, < 0 and distinct
        from `poles` (default -0.1); None builds the law without integral
        action (four states; a steady depth error remains when the model is
        wrong).
    eta : float, optional
        Switching gain [m/s], > 0 (default 2: 1.4° of stern plane with the
        default poles, ``eta / |s^T b|``): ``|sigma|`` falls at this rate
        outside the layer on the nominal linear model. :func:`design_depth_gains` gives the least
        that a coefficient box needs.
    phi : float, optional
        Boundary-layer width [m], > 0 (default 0.4: ``eta/phi`` = 5/s, the
        layer's pole, ``phi = 2 T eta`` for a 0.1 s fin lag).
    depth_error : float, optional
        Bound on the depth error in the surface [m], > 0 (default 2 m: a dive
        of 12.0° of pitch beyond the trim's on the nominal linear model,
        ``dive_pitch`` of :func:`design_depth_gains`; 12.7° in the 6-DOF run).
    max_angle : float, optional
        Limit of the command [rad] (default `model`'s ``delta_max``, 13.6°).
    name : str, optional
        System name (default ``'depth'``).

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``z_d`` [m] and the measured ``w`` [m/s], ``q`` [rad/s],
        ``theta`` [rad], ``z`` [m]; outputs ``delta_s_c`` (the stern-plane
        command [rad], for ``rudder_actuator(name="stern",
        input="delta_s_c", output="delta_s")``), ``sigma`` [m] and ``e_z =
        z - z_d`` [m]. With integral action one state ``zeta`` [m·s]. Its
        python-control parameters: ``k_w`` [rad·s/m], ``k_q`` [rad·s],
        ``k_theta`` [rad/rad], ``k_z`` [rad/m] (and ``k_int`` [rad/(m·s)],
        zero), ``s_w`` [s], ``s_q`` [m·s], ``s_theta`` [m/rad], ``s_z`` (1)
        (and ``s_int`` [1/s]), ``eta_z``, ``phi_z`` and ``e_z_max``.

    Raises
    ------
    TypeError
        If `model` is not a Remus6DOFParameters, a number not a real number
        or `name` not a str.
    ValueError
        If a number is out of range, the poles are not distinct and negative,
        or no trim exists at `u0` (:class:`OperatingPointError`).

    See Also
    --------
    design_depth_gains, depth_pid_controller, trim_start

    Examples
    --------
    At the trim on the desired depth the law gives the trim's stern plane:

    >>> import numpy as np
    >>> from auv_control import depth_smc_controller
    >>> depth = depth_smc_controller()
    >>> depth.input_labels, depth.output_labels
    (['z_d', 'w', 'q', 'theta', 'z'], ['delta_s_c', 'sigma', 'e_z'])
    >>> w, theta = -0.06890, np.radians(-2.6818)
    >>> delta, sigma, e_z = depth.output(0, [0.0], [15.0, w, 0.0, theta, 15.0])
    >>> round(float(np.degrees(delta)), 2)
    -9.33
    """
    design = _design(model, u0, poles, integral_pole)
    nominal = design["model"]
    limit = nominal.delta_max if max_angle is None else max_angle
    limit = check_max_angle(limit)
    gains = _gains(design, eta, phi, depth_error)
    trim = (design["w_star"], design["theta_star"], design["delta_star"])
    b_s = (float(design["b"][0]), float(design["b"][1]))
    integral = design["integral"]

    def output(t, x, u, params):
        z_d, w, q, theta, z = u
        zeta = x[0] if integral else 0.0
        return list(depth_sliding_law(z_d, w, q, theta, z, zeta, params, trim, b_s, limit))

    def update(t, x, u, params):
        e_z = u[4] - u[0]
        e_max = params["e_z_max"]
        return [e_z * clip(2.0 - np.abs(e_z) / e_max, 0.0, 1.0)]

    block = Block(
        check_name("name", name),
        inputs=("z_d", "w", "q", "theta", "z"),
        outputs=("delta_s_c", "sigma", "e_z"),
        states=("zeta",) if integral else (),
        update=update if integral else None,
        output=output,
        params=gains,
    )
    # sigma' = -eta sat(sigma / phi) on the nominal linear model: implicit as phi + T eta
    implicit = implicit_boundary_layer(width="phi_z", gain="eta_z")
    return dataclasses.replace(block, implicit=implicit).nlsys()


def _gains(design, eta, phi, depth_error):
    eta = check_real("eta", eta, positive=True)
    phi = check_real("phi", phi, positive=True)
    depth_error = check_real("depth_error", depth_error, positive=True)
    k_names, s_names = _gain_names(design["integral"])
    gains = dict(zip(k_names, map(float, design["k"]), strict=True))
    gains |= dict(zip(s_names, map(float, design["s"]), strict=True))
    return gains | {"eta_z": eta, "phi_z": phi, "e_z_max": depth_error}


@dataclasses.dataclass(frozen=True)
class DepthGains:
    """A sliding-mode depth design and its fin budget (:func:`design_depth_gains`).

    Parameters
    ----------
    k : tuple of float
        The equivalent control's gains on ``(w, q, theta, z[, zeta])``
        [rad·s/m, rad·s, rad/rad, rad/m, rad/(m·s)].
    s : tuple of float
        The surface ``sigma = s^T Delta x``, ``s_z = 1`` [s, m·s, m/rad, 1, 1/s].
    poles : tuple of float
        The placed poles [1/s] (the surface's, then the integral's).
    eta : float
        Switching gain [m/s]: the `eta` given, or ``eta_min``.
    phi : float
        Boundary-layer width [m], ``2 time_constant eta``.
    eta_min : float
        Least ``eta`` of the reaching condition over the box and the envelope
        [m/s] (module notes).
    delta_trim : float
        The trim's stern plane ``delta_s*`` [rad] (negative: nose up).
    equivalent : float
        ``sup |k^T Delta x|`` over the envelope [rad].
    switching : float
        ``eta / |s^T b|`` [rad].
    margin : float
        ``max_angle - |delta_trim| - equivalent - switching`` [rad]: what is
        left on the tight side (the trim's); > 0, else the helper raises.
    margin_loose : float
        The same on the other side, ``max_angle + |delta_trim| - ...`` [rad].
    gain_ratio : tuple of float
        Smallest and largest ``kappa = s^T g / s^T b`` over the box.
    dive_pitch : float
        Pitch beyond the trim's [rad] of the steady dive with the depth error
        at its bound, on the nominal linear model (positive: nose up, for a
        vehicle too deep).
    envelope : dict
        The envelope box ``w_max`` [m/s], ``q_max`` [rad/s], ``theta_max``
        [rad], ``depth_error`` [m], ``zeta_max`` [m·s] and the `box`.
    assumptions : str
        What the budget and ``eta_min`` leave out (DESIGN §13).

    Examples
    --------
    >>> from auv_control import design_depth_gains
    >>> g = design_depth_gains(box=0.0)
    >>> g.margin > 0, g.eta >= g.eta_min
    (True, True)
    """

    k: tuple
    s: tuple
    poles: tuple
    eta: float
    phi: float
    eta_min: float
    delta_trim: float
    equivalent: float
    switching: float
    margin: float
    margin_loose: float
    gain_ratio: tuple
    dive_pitch: float
    envelope: dict
    assumptions: str = ASSUMPTIONS

    def controller_kwargs(self):
        """The keywords of :func:`depth_smc_controller` for this design.

        Returns
        -------
        dict
            ``poles``, ``integral_pole``, ``eta``, ``phi``, ``depth_error``.

        Examples
        --------
        >>> from auv_control import design_depth_gains
        >>> sorted(design_depth_gains(box=0.0).controller_kwargs())
        ['depth_error', 'eta', 'integral_pole', 'phi', 'poles']
        """
        integral = len(self.poles) == 4
        return {
            "poles": self.poles[:3], "integral_pole": self.poles[3] if integral else None,
            "eta": self.eta, "phi": self.phi, "depth_error": self.envelope["depth_error"],
        }


def _pitch_heave_rates(design, points, params):
    """``(w', q', theta', z')`` of the 6-DOF equations at the pitch-heave `points`.

    `points` holds ``(dw, q, dtheta, delta_s)`` arrays; the other states at the trim.
    """
    x_trim = design["trim"].states
    dw, q, dtheta, delta = points
    one = np.ones_like(dw)
    x = [x_trim[i] * one for i in range(len(STATES))]
    x[STATES.index("w")] = x_trim[STATES.index("w")] + dw
    x[STATES.index("q")] = q
    x[STATES.index("theta")] = x_trim[STATES.index("theta")] + dtheta
    inputs = (design["trim"].inputs[0] * one, delta, design["thrust"] * one, 0.0 * one)
    rates = _equations(0.0, x, inputs, params)
    return np.array([rates[STATES.index(s)] for s in DEPTH_STATES])


def design_depth_gains(
    model=None, u0=None, *, poles=SURFACE_POLES, integral_pole=INTEGRAL_POLE, box=0.2,
    max_angle=None, depth_error=DEPTH_ERROR, eta=None, time_constant=0.1, eta_0=0.005,
    w_max=0.005, q_max=Q_MAX, theta_max=THETA_MAX, zeta_max=None,
):
    r"""Design a sliding-mode depth autopilot and check its fin budget and reaching condition.

    Computes the surface and the gains of :func:`depth_smc_controller`, the
    least switching gain ``eta_min`` the reaching condition needs over a
    box of the heave and pitch coefficients and an envelope of states, and
    what each part of the stern plane takes (module notes): the trim
    ``|delta_s*|``, the equivalent part's ``sup |k^T Delta x|`` over the
    envelope and the switching part ``eta / |s^T b|``, against ``max_angle``
    on the tight side (the trim's).

    Parameters
    ----------
    model : Remus6DOFParameters, optional
        The controller's nominal vehicle (default Prestero's).
    u0 : float, optional
        Trim speed [m/s], > 0 (default: the trim at the nominal thrust).
    poles : sequence of 3 float, optional
        The surface's poles [1/s] (default -0.2, -0.3, -0.4).
    integral_pole : float or None, optional
        The integral's pole [1/s] (default -0.1); None: no integral action.
    box : float, optional
        Relative uncertainty of each heave and pitch coefficient (the fields
        of :data:`BOX_FIELDS` and :data:`HULL_FIELDS`), in [0, 1)
        (default 0.2: ±20 %).
    max_angle : float, optional
        Stern-plane limit [rad] (default `model`'s ``delta_max``, 13.6°).
    depth_error : float, optional
        Bound on the depth error in the surface [m], > 0 (default 2).
    eta : float, optional
        A switching gain [m/s] to check instead of ``eta_min``: refused if
        below ``eta_min``.
    time_constant : float, optional
        The fin's lag [s], > 0 (default 0.1): ``phi = 2 time_constant eta``,
        the layer's ``eta/phi`` critically damped with it (damping 0.71).
    eta_0 : float, optional
        Reaching margin [m/s], > 0 (default 0.005).
    w_max, q_max, theta_max : float, optional
        The envelope: ``|w - w*|`` [m/s] (default 0.005), ``|q|`` [rad/s]
        (default 0.5°/s), ``|theta - theta*|`` [rad] (default 1°), each >= 0:
        a depth-holding envelope. A 5 m dive visits ``|w - w*| <= 0.02``,
        ``|q| <= 1.6°/s``, ``|theta - theta*| <= 12.7°``, where the box sum
        ``sum |k_j| X_j`` exceeds the fin: the dive is flown, not certified.
    zeta_max : float, optional
        ``|zeta|`` of the envelope [m·s] (default ``depth_error / |integral_pole|``):
        it enters ``sigma`` only, not the budget (``k_int = 0``).

    Returns
    -------
    DepthGains
        The gains, ``eta``, ``phi``, the budget (``delta_trim``,
        ``equivalent``, ``switching``, ``margin``) and the ``assumptions``
        under which ``eta_min`` and the budget hold.

    Raises
    ------
    TypeError
        If `model` is not a Remus6DOFParameters or a number not a real number.
    ValueError
        If a number is out of range; if the box lets the stern plane's effect
        on ``sigma`` change sign; if a given `eta` is below ``eta_min``; or if
        the budget leaves no margin on the tight side (the message gives
        every part in degrees).

    See Also
    --------
    depth_smc_controller, design_sliding_gains

    Notes
    -----
    ``eta_min`` and the budget are sufficient for the reaching condition and
    an unclipped law only under :data:`ASSUMPTIONS` (also in the result):
    the pitch-heave equations at the trim's roll, yaw and speed, the fin
    without lag, continuous time, the box given, states in the envelope.

    Examples
    --------
    The nominal model in the depth-holding envelope is certified, with
    0.24° of the fin left on the tight side; a ±20 % box is not (its trim
    mismatch alone asks an ``eta`` of 147 m/s, 103° of switching fin):

    >>> import numpy as np
    >>> from auv_control import design_depth_gains
    >>> g = design_depth_gains(box=0.0)
    >>> round(float(np.degrees(g.delta_trim)), 2), round(float(np.degrees(g.margin)), 2)
    (-9.33, 0.24)
    >>> design_depth_gains(box=0.2)
    Traceback (most recent call last):
        ...
    ValueError: the stern plane cannot hold the depth law within ±13.6°: ...
    """
    design = _design(model, u0, poles, integral_pole)
    nominal = design["model"]
    limit = check_max_angle(nominal.delta_max if max_angle is None else max_angle)
    box = check_box("box", box)
    depth_error = check_real("depth_error", depth_error, positive=True)
    time_constant = check_real("time_constant", time_constant, positive=True)
    eta_0 = check_real("eta_0", eta_0, positive=True)
    w_max = check_real("w_max", w_max, nonnegative=True)
    q_max = check_real("q_max", q_max, nonnegative=True)
    theta_max = check_real("theta_max", theta_max, nonnegative=True)
    integral = design["integral"]
    if zeta_max is None:
        zeta_max = depth_error / abs(design["poles"][3]) if integral else 0.0
    zeta_max = check_real("zeta_max", zeta_max, nonnegative=True)

    k, s, b = design["k"], design["s"], design["b"]
    s_b = float(s @ b)
    bounds = np.array([w_max, q_max, theta_max, depth_error] + ([zeta_max] if integral else []))
    equivalent = float(np.abs(k) @ bounds)

    # The reaching condition: Delta on a grid of the envelope at each corner of the box.
    axes = [np.linspace(-x, x, GRID) for x in (w_max, q_max, theta_max, depth_error)]
    dw, q, dth, e = (a.ravel() for a in np.meshgrid(*axes, indexing="ij"))
    delta_eq = design["delta_star"] - (k[0] * dw + k[1] * q + k[2] * dth + k[3] * e)
    signs = np.array(list(itertools.product((-1.0, 1.0), repeat=len(BOX_FIELDS))))
    n_grid, n_box = dw.size, len(signs)
    tile = [np.tile(a, n_box) for a in (dw, q, dth, delta_eq, e)]
    nominal_values = nominal.as_dict()
    corner = dict(nominal_values)
    for j, field in enumerate(BOX_FIELDS):
        corner[field] = nominal_values[field] * (1.0 + box * np.repeat(signs[:, j], n_grid))
    s4 = s[:4]
    e_rate = s[4] * tile[4] if integral else 0.0

    def sigma_rate(params, delta):
        return s4 @ _pitch_heave_rates(design, (*tile[:3], delta), params) + e_rate

    rate = sigma_rate(corner, tile[3])
    # The stern plane enters affinely: its column g from one more evaluation.
    g = s4 @ (_pitch_heave_rates(design, (*tile[:3], tile[3] + 1.0), corner)
              - _pitch_heave_rates(design, tuple(tile[:4]), corner))
    kappa = g / s_b
    if np.any(kappa <= 0):
        raise ValueError(
            f"box = {box:g} lets the stern plane's effect on sigma change sign; take a "
            "smaller box"
        )
    hull = 0.0
    for field in HULL_FIELDS:  # the forces are linear in each: doubling one adds its part
        doubled = corner | {field: 2.0 * nominal_values[field]}
        hull = hull + np.abs(sigma_rate(doubled, tile[3]) - rate)
    delta_sup = np.abs(rate) + box * hull
    eta_min = float(np.max((delta_sup + eta_0) / kappa))
    envelope_text = (
        f"box = {box:g}, |w - w*| <= {w_max:.3g} m/s, |q| <= {np.degrees(q_max):.3g}°/s, "
        f"|theta - theta*| <= {np.degrees(theta_max):.3g}°, |e_z| <= {depth_error:g} m"
    )
    if eta is None:
        eta = eta_min
    else:
        eta = check_real("eta", eta, positive=True)
        if eta < eta_min:
            raise ValueError(
                f"eta = {eta:g} m/s is below the {eta_min:.4g} m/s the reaching condition "
                f"needs ({envelope_text})"
            )
    switching = eta / abs(s_b)
    trim = design["delta_star"]
    margin = limit - abs(trim) - equivalent - switching
    margin_loose = limit + abs(trim) - equivalent - switching
    if margin <= 0:
        side = "nose up (negative)" if trim < 0 else "nose down (positive)"
        raise ValueError(
            f"the stern plane cannot hold the depth law within ±{np.degrees(limit):.3g}°: on "
            f"the tight side, {side}, the trim takes {np.degrees(abs(trim)):.2f}°, the "
            f"equivalent part up to {np.degrees(equivalent):.2f}° and the switching part "
            f"{np.degrees(switching):.2f}° (eta = {eta:.4g} m/s), "
            f"{np.degrees(-margin):.2f}° too many ({envelope_text}); shrink the envelope, "
            "slow the poles or take a smaller box"
        )
    return DepthGains(
        k=tuple(map(float, k)), s=tuple(map(float, s)), poles=design["poles"], eta=float(eta),
        phi=float(2.0 * time_constant * eta), eta_min=eta_min, delta_trim=trim,
        equivalent=equivalent, switching=float(switching), margin=float(margin),
        margin_loose=float(margin_loose),
        gain_ratio=(float(np.min(kappa)), float(np.max(kappa))),
        dive_pitch=_dive_pitch(design, depth_error),
        envelope={"w_max": w_max, "q_max": q_max, "theta_max": theta_max,
                  "depth_error": depth_error, "zeta_max": zeta_max, "box": box},
    )


#: MSS's successive-loop gains (SIMremus100.m, commit 0bb6015, 2024-06-16).
MSS_GAINS = {"kp_z": 0.1, "T_z": 100.0, "kp_theta": 5.0, "kd_theta": 2.0, "ki_theta": 0.3,
             "k_w": 5.0}


def _ssa(angle):
    """Smallest signed angle, in ``[-pi, pi)``: traceable (``np.floor``)."""
    return angle - 2.0 * np.pi * np.floor((angle + np.pi) / (2.0 * np.pi))


def depth_pid_controller(
    model=None, kp_z=0.1, T_z=100.0, kp_theta=5.0, kd_theta=2.0, ki_theta=0.3, k_w=5.0, *,
    max_angle=None, name="depth",
):
    r"""Build MSS's successive-loop depth autopilot (PI on depth, PID on pitch), Prestero's sign.

    ``theta_d = kp_z (e_z + z_int / T_z)`` and ``delta_s = kp_theta
    ssa(theta - theta_d) + kd_theta q + ki_theta theta_int + k_w w``,
    clipped to ``±max_angle``, with ``z_int' = e_z = z - z_d`` and
    ``theta_int' = ssa(theta - theta_d)``: MSS's ``SIMremus100.m`` with
    the sign of ``delta_s`` turned (module notes: a positive stern plane
    pitches MSS's REMUS nose up, Prestero's nose down). Neither integral has
    anti-windup (MSS's has none).

    Parameters
    ----------
    model : Remus6DOFParameters, optional
        Where the default limit comes from (default Prestero's).
    kp_z : float, optional
        Depth gain [rad/m], >= 0 (default 0.1, MSS's ``Kp_z``).
    T_z : float, optional
        Integral time of the depth loop [s], > 0 (default 100, ``T_z``).
    kp_theta : float, optional
        Pitch gain [rad/rad], >= 0 (default 5, ``Kp_theta``).
    kd_theta : float, optional
        Pitch-rate gain [rad·s], >= 0 (default 2, ``Kd_theta``).
    ki_theta : float, optional
        Pitch integral gain [1/s], >= 0 (default 0.3, ``Ki_theta``).
    k_w : float, optional
        Heave-velocity gain [rad·s/m], >= 0 (default 5, ``K_w``).
    max_angle : float, optional
        Command limit [rad] (default `model`'s ``delta_max``, 13.6°).
    name : str, optional
        System name (default ``'depth'``).

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``z_d`` [m], ``w`` [m/s], ``q`` [rad/s], ``theta`` [rad],
        ``z`` [m]; states ``z_int`` [m·s] and ``theta_int`` [rad·s]; outputs
        ``delta_s_c`` [rad], ``theta_d`` [rad] and ``e_z`` [m]; parameters
        ``kp_z``, ``T_z``, ``kp_theta``, ``kd_theta``, ``ki_theta``, ``k_w``.

    Raises
    ------
    TypeError
        If `model` is not a Remus6DOFParameters, a gain not a real number or
        `name` not a str.
    ValueError
        If a gain is negative or not finite, or `T_z` not > 0.

    See Also
    --------
    depth_smc_controller, remus6dof_depth_controller

    References
    ----------
    Fossen (2021), section 16.3; MSS ``VESSELS/SIMremus100.m`` (commit 0bb6015).

    Examples
    --------
    One metre too deep, level, at rest: ``theta_d = kp_z`` = 0.1 rad nose up,
    and ``delta_s = -kp_theta 0.1`` = -0.5 rad (nose up), clipped to -13.6°:

    >>> import numpy as np
    >>> from auv_control import depth_pid_controller
    >>> pid = depth_pid_controller()
    >>> delta, theta_d, e_z = pid.output(0, [0.0, 0.0], [0.0, 0.0, 0.0, 0.0, 1.0])
    >>> round(float(np.degrees(delta)), 1), float(theta_d), float(e_z)
    (-13.6, 0.1, 1.0)
    """
    model = check_remus6dof("model", model)
    limit = check_max_angle(model.delta_max if max_angle is None else max_angle)
    values = {"kp_z": kp_z, "T_z": T_z, "kp_theta": kp_theta, "kd_theta": kd_theta,
              "ki_theta": ki_theta, "k_w": k_w}
    gains = {key: check_real(key, value, nonnegative=key != "T_z", positive=key == "T_z")
             for key, value in values.items()}

    def pitch_error(x, u, params):
        z_d, _, _, theta, z = u
        theta_d = params["kp_z"] * ((z - z_d) + x[0] / params["T_z"])
        return _ssa(theta - theta_d), theta_d

    def output(t, x, u, params):
        z_d, w, q, _, z = u
        error, theta_d = pitch_error(x, u, params)
        delta = (params["kp_theta"] * error + params["kd_theta"] * q
                 + params["ki_theta"] * x[1] + params["k_w"] * w)
        return [clip(delta, -limit, limit), theta_d, z - z_d]

    def update(t, x, u, params):
        return [u[4] - u[0], pitch_error(x, u, params)[0]]

    return Block(
        check_name("name", name),
        inputs=("z_d", "w", "q", "theta", "z"),
        outputs=("delta_s_c", "theta_d", "e_z"),
        states=("z_int", "theta_int"),
        update=update,
        output=output,
        params=gains,
    ).nlsys()
