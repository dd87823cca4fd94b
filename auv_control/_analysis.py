r"""Linear analysis of the heading loop: operating points, loop transfer, margins.

From the nonlinear closed loop to margins, Bode and Nyquist in three lines::

    L = loop_transfer(steering_plant(), smc_controller())
    print(margins(L))
    bode_margins_plot(L); nyquist_plot(L)

Inside the boundary layer (``|S| < eps``) the sliding-mode law is linear, with
the slope ``beta / eps`` on ``S``; at rest ``S = 0``, so the linearisation at
an operating point is the boundary-layer loop. With the controller's model equal
to the plant, the closed-loop poles are ``-a1``, ``-beta/eps`` and the sway pole
``Y_v / (m - Y_vdot)`` (ISMC: the roots of ``s^2 + a1 s + a2`` instead of
``-a1``), and the loop broken at the plant input is

.. math::

    L(s) = \frac{(I_z - N_{\dot r})\,(s + a_1)(s + \beta/\varepsilon)
                 \,\big((m - Y_{\dot v}) s - Y_v\big)}{s\,P(s)} - 1,
    \quad
    P(s) = \big((I_z - N_{\dot r}) s - n_r\big)\big((m - Y_{\dot v}) s - Y_v\big) - N_v b,

with :math:`n_r = Y_{\dot r} u_0 + N_r` and :math:`b = (X_{\dot u} - m) u_0 + Y_r`.
Broken at the heading measurement instead, the loop is
:math:`L_\psi(s) = a_1 (\beta/\varepsilon) / \big(s\,(s + a_1 + \beta/\varepsilon)\big)`.
"""

import dataclasses
import itertools
import numbers

import control as ct
import matplotlib.pyplot as plt
import numpy as np

from ._closed_loop import closed_loop
from ._controllers import smc_controller
from ._parameters import SteeringParameters
from ._plant import steering_plant
from ._simulation import _check_params, _initial_state, _short_names
from ._validation import check_choice, check_real

__all__ = [
    "OperatingPointError",
    "operating_point",
    "linearize",
    "loop_transfer",
    "sensitivity",
    "complementary_sensitivity",
    "disturbance_response",
    "Margins",
    "margins",
    "bode_margins_plot",
    "nyquist_plot",
    "sensitivity_plot",
    "boundary_layer_study",
    "boundary_layer_plot",
]

#: Where the loop may be broken: the plant input (yaw moment) or the heading
#: measurement.
BREAK_POINTS = ("tau", "psi")

#: Phase crossovers with a larger gain margin (|L| below 1e-9) are rounding
#: artefacts of the asymptotic -180 deg of a relative degree >= 2, not margins.
GAIN_MARGIN_CUTOFF = 1e9

#: Largest state-derivative residual [SI units per second] accepted at an
#: operating point.
RESIDUAL_TOLERANCE = 1e-8


class OperatingPointError(ValueError):
    """Raised when no operating point (equilibrium) is found.

    ``control.find_operating_point`` does not raise when its root finder fails:
    it returns ``states=None`` or a point that is not an equilibrium. This
    error is raised instead, with the root finder's message.

    Parameters
    ----------
    message : str
        What failed, and what usually causes it.

    Examples
    --------
    >>> from auv_control import OperatingPointError
    >>> issubclass(OperatingPointError, ValueError)
    True
    """


# --------------------------------------------------------------------------
# Operating points and linearisation
# --------------------------------------------------------------------------


def _check_system(system):
    if not isinstance(system, ct.NonlinearIOSystem):
        raise TypeError(
            "system must be a python-control nonlinear IO system (steering_plant(), "
            f"closed_loop(...)), got {type(system).__name__}"
        )
    if not ct.isctime(system, strict=True):
        raise ValueError(f"system {system.name!r} must be continuous-time (dt = 0)")


def _psi_index(system):
    index = _short_names(system).get("psi")
    if index is None:  # a nested interconnection: 'outer_auv_psi'
        ends = [i for i, label in enumerate(system.state_labels)
                if label == "psi" or label.endswith("_psi")]
        index = ends[0] if len(ends) == 1 else None
    if index is None:
        raise ValueError(
            f"system {system.name!r} has no (single) state named 'psi' (it has "
            f"{', '.join(system.state_labels) or 'none'})"
        )
    return index


def operating_point(system, psi_d=0.0, d=0.0, x0=None, params=None):
    """Find the equilibrium of a plant or heading loop at a desired heading.

    For a closed loop (a system with the input ``psi_d``) every input is
    fixed (``psi_d``, ``d``, any other input 0) and the states are solved
    for: ``v = r = 0``, ``psi = psi_d`` plus, for the SMC with a disturbance,
    the steady offset ``eps d / (a1 beta (I_z - N_rdot))``; the ISMC's
    integral ``z`` takes up the disturbance instead. For a plant alone (an
    input ``tau``, no ``psi_d``) the heading is pinned at `psi_d`, ``d`` is
    fixed and the trimming moment ``tau`` (``-d`` for a straight run) is
    solved for.

    Parameters
    ----------
    system : control.NonlinearIOSystem
        :func:`steering_plant`, :func:`closed_loop` or an interconnection of
        them, continuous-time.
    psi_d : float, optional
        Desired heading [rad]; default 0.
    d : float, optional
        Constant disturbance yaw moment [N·m]; default 0.
    x0 : array_like or dict, optional
        Initial guess of the state, in the forms :func:`simulate` accepts
        (a sequence of leading states, or a dict by full or short name).
        Default: zeros, with the heading at `psi_d`.
    params : dict, optional
        Parameter values by name (plant coefficients, gains), checked as
        :func:`simulate` checks them.

    Returns
    -------
    control.OperatingPoint
        ``states`` (by the system's state order), ``inputs``, ``outputs``
        (arrays) and ``result``, the ``scipy.optimize.root`` result.

    Raises
    ------
    TypeError
        If `system` is not a continuous-time nonlinear IO system, or an
        argument has the wrong type.
    ValueError
        If `psi_d` or `d` is not finite, the system lacks the signals named
        above, `x0` or `params` is invalid.
    OperatingPointError
        If the root finder does not converge to an equilibrium (for example
        a disturbance larger than the switching term can hold,
        ``|d| > beta (I_z - N_rdot)``).

    Examples
    --------
    >>> from auv_control import closed_loop, operating_point, smc_controller, steering_plant
    >>> loop = closed_loop(steering_plant(), smc_controller())
    >>> op = operating_point(loop, psi_d=0.5, d=2.0)
    >>> op.states.round(6)  # v, r, psi = psi_d + eps d / (a1 beta (I_z - N_rdot))
    array([0.      , 0.      , 0.505988])
    >>> op.inputs
    array([0.5, 2. ])
    """
    _check_system(system)
    psi_d = check_real("psi_d", psi_d)
    d = check_real("d", d)
    run_params = _check_params(system, params)
    labels = list(system.input_labels)
    psi = _psi_index(system)

    inputs = np.zeros(system.ninputs)
    if "d" in labels:
        inputs[labels.index("d")] = d
    elif d != 0.0:
        raise ValueError(f"d = {d!r} given, but system {system.name!r} has no input 'd'")
    if "psi_d" in labels:
        inputs[labels.index("psi_d")] = psi_d
        fixed_inputs, outputs, fixed_outputs = None, None, None  # inputs fixed, states free
    elif "tau" in labels and "psi" in system.output_labels:
        # A plant: the heading output pinned at psi_d, the moment tau trims d.
        free = labels.index("tau")
        inputs[free] = -d
        fixed_inputs = [i for i in range(system.ninputs) if i != free]
        fixed_outputs = [list(system.output_labels).index("psi")]
        outputs = np.zeros(system.noutputs)
        outputs[fixed_outputs] = psi_d
    else:
        raise ValueError(
            f"system {system.name!r} has neither the input 'psi_d' (a closed loop) nor "
            f"the input 'tau' and output 'psi' (a plant); its inputs are "
            f"{', '.join(labels) or 'none'}"
        )

    guess = _initial_state(system, x0)
    if x0 is None or outputs is not None:
        guess[psi] = psi_d
    messages = []
    for method in (None, "lm"):  # hybr can stall at an exact root; then Levenberg-Marquardt
        op = ct.find_operating_point(
            system, guess, inputs, outputs, params=run_params, iu=fixed_inputs, iy=fixed_outputs,
            root_method=method, return_outputs=True, return_result=True,
        )
        residual = np.inf
        if op.result.success and op.states is not None:
            residual = float(np.max(np.abs(
                system.dynamics(0.0, op.states, op.inputs, params=run_params)
            ), initial=0.0))
        if residual <= RESIDUAL_TOLERANCE:
            break
        messages.append(" ".join(str(op.result.message).split()).rstrip("."))
    else:
        raise OperatingPointError(
            f"no operating point of {system.name!r} found at psi_d = {psi_d!r} rad, "
            f"d = {d!r} N·m ({'; '.join(messages)}); a disturbance the controller "
            "cannot hold, or a poor initial guess x0, causes this"
        )
    return op


def linearize(system, psi_d=0.0, d=0.0, params=None, name=None):
    """Linearise a plant or heading loop at its operating point, keeping names.

    Parameters
    ----------
    system : control.NonlinearIOSystem
        As for :func:`operating_point`.
    psi_d : float, optional
        Desired heading [rad] of the operating point; default 0.
    d : float, optional
        Constant disturbance yaw moment [N·m]; default 0.
    params : dict, optional
        Parameter values by name, checked as :func:`simulate` checks them.
    name : str, optional
        Name of the linear system; default python-control's
        ``'<system name>$linearized'``.

    Returns
    -------
    control.StateSpace
        The linearisation, with the signal and state names of `system`, so
        that ``lin['psi', 'd']`` is the disturbance-to-heading channel.

    Raises
    ------
    TypeError, ValueError, OperatingPointError
        As :func:`operating_point`; TypeError also if `name` is not a str.

    Examples
    --------
    >>> import numpy as np
    >>> from auv_control import closed_loop, linearize, smc_controller, steering_plant
    >>> lin = linearize(closed_loop(steering_plant(), smc_controller()))
    >>> np.sort(lin.poles().real).round(4)  # -beta/eps, sway pole, -a1
    array([-40.    ,  -1.7237,  -1.    ])
    >>> lin['psi', 'd'].input_labels
    ['d']
    """
    if name is not None and (not isinstance(name, str) or not name):
        raise TypeError(f"name must be a non-empty str or None, got {name!r}")
    op = operating_point(system, psi_d, d, params=params)
    return ct.linearize(
        system, op.states, op.inputs, params=_check_params(system, params),
        copy_names=True, name=name,
    )


def _open_loop(plant, controller, at):
    """The plant and controller joined with the loop open at `at`."""
    pname, cname = plant.name, controller.name
    measured = ("v", "r", "psi")
    connections = [[f"{cname}.{y}", f"{pname}.{y}"] for y in measured if y != at]
    if at == "tau":
        inlist, inputs = [f"{pname}.tau"], ["tau_in"]
        outlist, outputs = [f"{cname}.tau"], ["tau_out"]
        ignore = [y for y in controller.output_labels if y != "tau"]
    else:
        connections.append([f"{pname}.tau", f"{cname}.tau"])
        inlist, inputs = [f"{cname}.psi"], ["psi_in"]
        outlist, outputs = [f"{pname}.psi"], ["psi_out"]
        ignore = [y for y in controller.output_labels if y != "tau"]
    others = [u for u in plant.input_labels if u != "tau"]
    external = [u for u in controller.input_labels if u not in measured]
    inlist += [f"{pname}.{u}" for u in others] + [f"{cname}.{u}" for u in external]
    inputs += others + external
    return ct.interconnect(
        [plant, controller], connections=connections,
        inplist=inlist, inputs=inputs, outlist=outlist, outputs=outputs,
        ignore_outputs=ignore, name=f"open_at_{at}",
    )


def loop_transfer(plant, controller, psi_d=0.0, at="tau", params=None, *, d=0.0):
    """Loop transfer function L(s) of the heading loop, broken at one signal.

    The plant and controller are interconnected with the chosen connection
    opened, linearised at the closed loop's operating point and negated, so
    that the loop is ``L`` under unity *negative* feedback and the usual
    margins apply: ``L = -(controller ∘ plant)`` at the plant input.

    Parameters
    ----------
    plant : control.NonlinearIOSystem
        A plant as :func:`steering_plant` returns.
    controller : control.NonlinearIOSystem
        A controller as :func:`smc_controller` or :func:`ismc_controller`
        returns (any law, with or without feedforward inputs).
    psi_d : float, optional
        Desired heading [rad] of the operating point; default 0.
    at : {'tau', 'psi'}, optional
        Where to break the loop: ``'tau'`` (default), the plant input (yaw
        moment [N·m]); ``'psi'``, the heading measurement [rad], with the
        controller's ``v`` and ``r`` feedback kept closed.
    params : dict, optional
        Parameter values by name (plant coefficients, gains).
    d : float, optional
        Constant disturbance yaw moment [N·m] of the operating point; default 0.

    Returns
    -------
    control.StateSpace
        SISO ``L`` named ``'L_tau'`` (or ``'L_psi'``), from ``tau_in`` (the
        moment injected at the plant input) to ``tau_out``, minus the
        controller's moment (or from ``psi_in``, the heading the controller
        sees, to ``psi_out``, minus the plant's heading); its states are the
        loop's (``auv_v, auv_r, auv_psi``, then the controller's).

    Raises
    ------
    TypeError
        If `plant` or `controller` is not an IO system, or an argument has the
        wrong type.
    ValueError
        If `at` is not ``'tau'`` or ``'psi'``, a signal is missing, `params`
        is invalid.
    OperatingPointError
        If the closed loop has no operating point there.

    Examples
    --------
    >>> from auv_control import loop_transfer, margins, smc_controller, steering_plant
    >>> L = loop_transfer(steering_plant(), smc_controller(a1=1.0, beta=20.0, eps=0.5))
    >>> L.input_labels, L.output_labels, L.nstates
    (['tau_in'], ['tau_out'], 3)
    >>> L_psi = loop_transfer(steering_plant(), smc_controller(), at="psi")
    >>> round(complex(L_psi(1j)).real, 6)  # a1 k / (s (s + a1 + k)) = 40 / (j (j + 41))
    -0.023781
    """
    check_choice("at", at, BREAK_POINTS)
    loop = closed_loop(plant, controller)  # checks both systems and their signals
    op = operating_point(loop, psi_d, d, params=params)
    opened = _open_loop(plant, controller, at)

    given = dict(zip(loop.input_labels, op.inputs, strict=True))
    given[f"{at}_in"] = op.outputs[list(loop.output_labels).index(at)]
    inputs = [given[u] for u in opened.input_labels]
    lin = ct.linearize(opened, op.states, inputs, params=_check_params(loop, params),
                       copy_names=True)
    channel = lin[f"{at}_out", f"{at}_in"]
    return ct.ss(
        channel.A, channel.B, -channel.C, -channel.D,
        inputs=[f"{at}_in"], outputs=[f"{at}_out"], states=lin.state_labels,
        name=f"L_{at}",
    )


def _check_siso(name, system):
    if not isinstance(system, (ct.StateSpace, ct.TransferFunction)):
        raise TypeError(
            f"{name} must be a control.StateSpace (or TransferFunction), "
            f"got {type(system).__name__}; linearise first (loop_transfer, linearize)"
        )
    if not system.issiso():
        raise ValueError(
            f"{name} must be SISO, got {system.noutputs} output(s) x {system.ninputs} input(s)"
        )
    if not ct.isctime(system, strict=True):
        raise ValueError(f"{name} must be continuous-time (dt = 0)")
    if isinstance(system, ct.TransferFunction):
        return ct.ss(system)
    return system


def sensitivity(L):
    """Sensitivity ``S = 1 / (1 + L)`` of a loop transfer function.

    Parameters
    ----------
    L : control.StateSpace
        SISO continuous-time loop transfer function, as :func:`loop_transfer`
        returns (a TransferFunction is converted).

    Returns
    -------
    control.StateSpace
        ``S``, named ``'S'``, from ``control.feedback``; its poles are the
        closed-loop poles.

    Raises
    ------
    TypeError
        If `L` is not a StateSpace or TransferFunction.
    ValueError
        If `L` is not SISO or not continuous-time.

    Examples
    --------
    >>> import control as ct
    >>> from auv_control import sensitivity
    >>> S = sensitivity(ct.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]]))  # L = 1/(s+1)
    >>> float(S(0).real)
    0.5
    """
    L = _check_siso("L", L)
    return ct.feedback(ct.ss([], [], [], [[1.0]]), L, name="S")


def complementary_sensitivity(L):
    """Complementary sensitivity ``T = L / (1 + L)`` of a loop transfer function.

    Parameters
    ----------
    L : control.StateSpace
        SISO continuous-time loop transfer function, as :func:`loop_transfer`
        returns (a TransferFunction is converted).

    Returns
    -------
    control.StateSpace
        ``T``, named ``'T'``, from ``control.feedback``; ``S + T = 1``.

    Raises
    ------
    TypeError
        If `L` is not a StateSpace or TransferFunction.
    ValueError
        If `L` is not SISO or not continuous-time.

    Examples
    --------
    >>> import control as ct
    >>> from auv_control import complementary_sensitivity
    >>> T = complementary_sensitivity(ct.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]]))
    >>> float(T(0).real)
    0.5
    """
    L = _check_siso("L", L)
    return ct.feedback(L, ct.ss([], [], [], [[1.0]]), name="T")


def disturbance_response(system, psi_d=0.0, d=0.0, params=None):
    """Linear response from the disturbance moment ``d`` to the heading ``psi``.

    Parameters
    ----------
    system : control.NonlinearIOSystem
        A closed loop (:func:`closed_loop`) or a plant, with the input ``d``
        and the output ``psi``.
    psi_d : float, optional
        Desired heading [rad] of the operating point; default 0.
    d : float, optional
        Constant disturbance [N·m] of the operating point; default 0.
    params : dict, optional
        Parameter values by name.

    Returns
    -------
    control.StateSpace
        SISO ``psi / d`` [rad/(N·m)], named ``'<system>_psi_d'``. For the
        SMC inside the layer its DC gain is ``eps / (a1 beta (I_z - N_rdot))``;
        for the ISMC it is 0.

    Raises
    ------
    TypeError, ValueError, OperatingPointError
        As :func:`linearize`; ValueError also if `system` lacks ``d`` or ``psi``.

    Examples
    --------
    >>> from auv_control import closed_loop, disturbance_response, smc_controller, steering_plant
    >>> G = disturbance_response(closed_loop(steering_plant(), smc_controller()))
    >>> round(float(G(0).real), 7)  # 0.5 / (1 * 20 * 8.35)
    0.002994
    """
    _check_system(system)
    for kind, label, labels in (("input", "d", system.input_labels),
                                ("output", "psi", system.output_labels)):
        if label not in labels:
            raise ValueError(
                f"system {system.name!r} has no {kind} {label!r} (it has {', '.join(labels)})"
            )
    lin = linearize(system, psi_d, d, params=params)
    channel = lin["psi", "d"]
    return ct.ss(channel.A, channel.B, channel.C, channel.D, inputs=["d"], outputs=["psi"],
                 states=lin.state_labels, name=f"{system.name}_psi_d")


# --------------------------------------------------------------------------
# Margins
# --------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class Margins:
    """Stability margins of a loop transfer function, as :func:`margins` finds them.

    Parameters
    ----------
    gain_margin : float
        Factor (a ratio, not dB) by which the loop gain may change before the
        closed loop loses stability at a phase crossover; python-control's
        choice, the crossover nearest 1 on a log scale. Below 1 it is a gain
        *reduction* margin (typical of an open-loop unstable ``L``). ``inf``
        when the phase never crosses -180°.
    phase_margin : float
        Phase margin [deg] at the gain crossover python-control reports.
        ``inf`` when ``|L|`` never crosses 1.
    gain_crossover : float
        Frequency [rad/s] where ``|L| = 1`` (of `phase_margin`); NaN if none.
    phase_crossover : float
        Frequency [rad/s] where the phase crosses -180° (of `gain_margin`);
        NaN if none.
    delay_margin : float
        Smallest pure delay [s] that destabilises the loop: the minimum over
        all gain crossovers of ``(phase margin mod 360°) / crossover``;
        ``inf`` with no crossover, 0 if the closed loop is already unstable.
    peak_sensitivity : float
        ``Ms = max |S(jw)|``, ``S = 1 / (1 + L)`` (dimensionless); ``1 / Ms``
        is the smallest distance of the Nyquist curve to -1. NaN when the
        closed loop is unstable (then ``max |S(jw)|`` measures nothing).
    peak_frequency : float
        Frequency [rad/s] of `peak_sensitivity` (``inf`` if the supremum is
        approached as ``w -> inf``; NaN when the closed loop is unstable).
    closed_loop_stable : bool
        Whether every pole of ``feedback(L, 1)`` has a negative real part.
    open_loop_unstable_poles : int
        Number ``P`` of poles of ``L`` in the open right half plane.
    encirclements : int
        Net clockwise encirclements ``N`` of -1 by the Nyquist curve, as
        ``control.nyquist_response`` counts them; the closed loop has
        ``Z = N + P`` unstable poles.

    Examples
    --------
    >>> from auv_control import Margins
    >>> [f.name for f in __import__("dataclasses").fields(Margins)][:3]
    ['gain_margin', 'phase_margin', 'gain_crossover']
    """

    gain_margin: float
    phase_margin: float
    gain_crossover: float
    phase_crossover: float
    delay_margin: float
    peak_sensitivity: float
    peak_frequency: float
    closed_loop_stable: bool
    open_loop_unstable_poles: int
    encirclements: int

    #: Units of the fields, for tables.
    UNITS = {
        "gain_margin": "1", "phase_margin": "deg", "gain_crossover": "rad/s",
        "phase_crossover": "rad/s", "delay_margin": "s", "peak_sensitivity": "1",
        "peak_frequency": "rad/s", "closed_loop_stable": "", "open_loop_unstable_poles": "",
        "encirclements": "",
    }

    def as_dict(self):
        """Return the fields as a dict by name.

        Returns
        -------
        dict
            ``{'gain_margin': ..., 'phase_margin': ..., ...}``.

        Examples
        --------
        >>> import control as ct
        >>> from auv_control import margins
        >>> margins(ct.ss(ct.tf([1], [1, 3, 2, 0]))).as_dict()["open_loop_unstable_poles"]
        0
        """
        return dataclasses.asdict(self)


def _unstable(poles, strict):
    scale = max(1.0, float(np.max(np.abs(poles), initial=0.0)))
    tol = 1e-9 * scale
    return poles.real > tol if strict else poles.real >= -tol


def _gain(A, B, C, D, w):
    """Largest singular value of C (jwI - A)^-1 B + D."""
    if np.isinf(w):
        return float(np.linalg.norm(D, 2)) if D.size else 0.0
    G = C @ np.linalg.solve(1j * w * np.eye(A.shape[0]) - A, B) + D
    return float(np.linalg.norm(G, 2))


def _linf_norm(A, B, C, D, rtol=1e-10):
    """Peak gain and its frequency by the Hamiltonian bisection of Bruinsma & Steinbuch.

    Valid for any A without imaginary-axis eigenvalues (then the peak is the
    L-infinity norm). Returns ``(peak, frequency)``.
    """
    n = A.shape[0]
    if n == 0:
        return _gain(A, B, C, D, np.inf), np.inf
    poles = np.linalg.eigvals(A)
    if np.any(np.abs(poles.real) <= 1e-12 * max(1.0, np.max(np.abs(poles)))):
        return np.inf, float(np.min(np.abs(poles.imag[np.abs(poles.real) <= 1e-12])))
    # Lower bound from the candidates of the algorithm plus a coarse sweep.
    candidates = [0.0, np.inf, *np.abs(poles)]
    candidates += list(np.logspace(-3, 3, 61) * max(1.0, float(np.max(np.abs(poles)))))
    peaks = [_gain(A, B, C, D, w) for w in candidates]
    k = int(np.argmax(peaks))
    peak, where = peaks[k], candidates[k]
    if peak == 0.0:
        return 0.0, where
    for _ in range(100):
        gamma = (1.0 + 2.0 * rtol) * peak
        R = D.T @ D - gamma**2 * np.eye(D.shape[1])
        Sm = D @ D.T - gamma**2 * np.eye(D.shape[0])
        Ri = np.linalg.inv(R)
        Ac = A - B @ Ri @ D.T @ C
        H = np.block([
            [Ac, -gamma * B @ Ri @ B.T],
            [gamma * C.T @ np.linalg.inv(Sm) @ C, -Ac.T],
        ])
        eig = np.linalg.eigvals(H)
        size = max(1.0, float(np.max(np.abs(eig))))
        imaginary = np.sort(eig.imag[(np.abs(eig.real) < 1e-7 * size) & (eig.imag > 0)])
        if imaginary.size == 0:
            break
        mids = np.concatenate([[imaginary[0] / 2], (imaginary[:-1] + imaginary[1:]) / 2,
                               [imaginary[-1]]]) if imaginary.size > 1 else imaginary
        gains = [_gain(A, B, C, D, w) for w in mids]
        k = int(np.argmax(gains))
        if gains[k] <= peak:
            break
        peak, where = gains[k], float(mids[k])
    return peak, where


def _nyquist_omega(L, poles, cl_poles):
    """Frequencies [rad/s] for the Nyquist count: from 0 (so that python-control
    indents around poles at the origin) to where ``L`` has rolled off, denser
    near lightly damped open- and closed-loop poles."""
    sizes = np.abs(np.concatenate([poles, L.zeros()]))
    sizes = sizes[sizes > 0]
    low = min(1.0, float(np.min(sizes, initial=1.0)))
    high = max(1.0, float(np.max(sizes, initial=1.0)),
               float(np.max(np.abs(L.C @ L.B), initial=0.0)) if L.nstates else 1.0)
    grid = [np.logspace(np.log10(low) - 4, np.log10(high) + 4, 1500)]
    for pole in np.concatenate([poles, cl_poles]):
        if pole.imag > 0:
            grid.append(pole.imag + abs(pole.real) * np.linspace(-5.0, 5.0, 101))
    omega = np.unique(np.concatenate(grid))
    return np.concatenate(([0.0], omega[omega > 0]))


def margins(L):
    """Gain, phase and delay margins, peak sensitivity and Nyquist count of a loop.

    Gain and phase margins and their frequencies are those of
    ``control.stability_margins`` (which picks, among several crossovers, the
    gain margin nearest 1 on a log scale and the smallest phase margin),
    except that phase crossovers where ``|L| < 1e-9`` are ignored: a loop of
    relative degree two or more approaches -180° as ``w -> inf`` and the
    root finder then reports crossings at rounding level.
    They measure distance to instability only if the loop *is* stable, so
    the closed-loop stability is decided separately, from the poles of
    ``feedback(L, 1)``, and checked by the Nyquist criterion: with ``P``
    open-loop poles in the right half plane and ``N`` clockwise encirclements
    of -1 (``control.nyquist_response``, which indents the contour around
    poles on the imaginary axis such as the heading integrator at 0), the
    closed loop has ``Z = N + P`` unstable poles. An open-loop unstable
    ``L`` (``P > 0``) needs ``N = -P``, i.e. counter-clockwise encirclements.

    Parameters
    ----------
    L : control.StateSpace
        SISO continuous-time loop transfer function under unity negative
        feedback, as :func:`loop_transfer` returns (a TransferFunction is
        converted to state space).

    Returns
    -------
    Margins
        ``gain_margin`` (ratio), ``phase_margin`` [deg], ``gain_crossover``
        and ``phase_crossover`` [rad/s], ``delay_margin`` [s],
        ``peak_sensitivity`` (Ms) and ``peak_frequency`` [rad/s],
        ``closed_loop_stable``, ``open_loop_unstable_poles`` and
        ``encirclements``.

    Raises
    ------
    TypeError
        If `L` is not a StateSpace or TransferFunction.
    ValueError
        If `L` is not SISO or not continuous-time, or ``1 + L(inf) = 0``
        (the loop is not well posed).

    Notes
    -----
    Ms is computed by the Hamiltonian bisection of Bruinsma & Steinbuch
    (1990): ``gamma`` exceeds ``max |S(jw)|`` iff the Hamiltonian of ``S`` at
    ``gamma`` has no imaginary eigenvalue, refined to a relative 1e-10.

    Examples
    --------
    The textbook loop ``1 / (s (s + 1) (s + 2))``: phase crossover at
    ``sqrt(2)`` rad/s, where ``|L| = 1/6``:

    >>> import control as ct
    >>> from auv_control import margins
    >>> m = margins(ct.ss(ct.tf([1], [1, 3, 2, 0])))
    >>> round(m.gain_margin, 6), round(m.phase_crossover, 6), m.closed_loop_stable
    (6.0, 1.414214, True)
    """
    L = _check_siso("L", L)
    A, B, C, D = (np.asarray(M, dtype=float) for M in (L.A, L.B, L.C, L.D))
    if abs(1.0 + D[0, 0]) < 1e-12:
        raise ValueError(f"1 + L(inf) = 0 for L = {L.name!r}: the loop is not well posed")
    S = ct.feedback(ct.ss([], [], [], [[1.0]]), L)
    cl_poles = np.linalg.eigvals(S.A) if S.nstates else np.array([])
    stable = not np.any(_unstable(cl_poles, strict=False))
    ol_poles = np.linalg.eigvals(A) if A.size else np.array([])
    P = int(np.count_nonzero(_unstable(ol_poles, strict=True)))

    gms, pms, _, wpcs, wgcs, _ = ct.stability_margins(L, returnall=True)
    # A relative degree >= 2 makes the phase approach -180 deg at high frequency,
    # where the polynomial root finder reports crossings with |L| ~ 1e-15: drop them.
    keep = np.asarray(gms) < GAIN_MARGIN_CUTOFF
    gms, wpcs = np.asarray(gms)[keep], np.asarray(wpcs)[keep]
    # python-control's choice: the gain margin nearest 1 on a log scale, the
    # smallest phase margin.
    if gms.size:
        k = int(np.argmin(np.abs(np.log(gms))))
        gm, wpc = gms[k], wpcs[k]
    else:
        gm, wpc = np.inf, np.nan
    if len(pms):
        k = int(np.argmin(np.abs(pms)))
        pm, wgc = pms[k], wgcs[k]
    else:
        pm, wgc = np.inf, np.nan
    if not stable:
        delay = 0.0
    elif len(wgcs):
        delays = [np.deg2rad(np.remainder(p, 360.0)) / w for p, w in zip(pms, wgcs, strict=True)
                  if w > 0]
        delay = float(min(delays)) if delays else 0.0
    else:
        delay = np.inf
    if stable:
        peak, where = _linf_norm(*(np.asarray(M, dtype=float) for M in (S.A, S.B, S.C, S.D)))
    else:  # the L-infinity norm of an unstable S is no robustness measure
        peak, where = np.nan, np.nan
    count = int(ct.nyquist_response(L, _nyquist_omega(L, ol_poles, cl_poles)).count)
    return Margins(
        gain_margin=float(gm), phase_margin=float(pm), gain_crossover=float(wgc),
        phase_crossover=float(wpc), delay_margin=float(delay),
        peak_sensitivity=float(peak), peak_frequency=float(where),
        closed_loop_stable=bool(stable), open_loop_unstable_poles=P, encirclements=count,
    )


# --------------------------------------------------------------------------
# Plots (python-control's own, returned as control.ControlPlot)
# --------------------------------------------------------------------------


def _omega(omega):
    if omega is None:
        return None
    try:
        values = np.asarray(omega, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"omega must be an array of frequencies [rad/s], got {omega!r}") from None
    if values.ndim != 1 or values.size < 2 or not np.all(np.isfinite(values)) \
            or not np.all(values > 0):
        raise ValueError(
            "omega must be a 1-D array of at least 2 positive finite frequencies [rad/s], "
            f"got {omega!r}"
        )
    return np.sort(values)


def _new_figure(kwargs):
    """Start a new figure unless axes are given: python-control draws on the current one."""
    if kwargs.get("ax") is None:
        plt.figure(figsize=(7.0, 5.5))


def _margins_text(m):
    gm = ("gain margin ∞" if np.isinf(m.gain_margin)
          else f"gain margin {m.gain_margin:.3g} at {m.phase_crossover:.3g} rad/s")
    pm = ("phase margin ∞" if np.isinf(m.phase_margin)
          else f"phase margin {m.phase_margin:.1f}° at {m.gain_crossover:.3g} rad/s")
    dm = "" if np.isinf(m.delay_margin) else f", delay margin {m.delay_margin:.3g} s"
    return f"{gm}, {pm}{dm}"


def bode_margins_plot(L, omega=None, title=None, **kwargs):
    """Bode plot of a loop transfer function with its margins marked.

    Parameters
    ----------
    L : control.StateSpace
        SISO loop transfer function (:func:`loop_transfer`).
    omega : array_like, optional
        Frequencies [rad/s]; default python-control's range for `L`.
    title : str, optional
        Figure title; default python-control's.
    **kwargs
        Passed to ``control.bode_plot`` (``ax``, ``label``, line styles...).

    Returns
    -------
    control.ControlPlot
        python-control's plot object (``.figure``, ``.axes``, ``.lines``),
        from ``control.bode_plot(..., display_margins=True)``.

    Raises
    ------
    TypeError, ValueError
        If `L` is not a SISO continuous-time LTI system or `omega` is invalid.

    Examples
    --------
    >>> from auv_control import bode_margins_plot, loop_transfer, smc_controller, steering_plant
    >>> cp = bode_margins_plot(loop_transfer(steering_plant(), smc_controller()))
    >>> cp.axes.shape
    (2, 1)
    """
    L = _check_siso("L", L)
    response = ct.frequency_response(L, _omega(omega))
    _new_figure(kwargs)
    cp = ct.bode_plot(response, display_margins=True, title=title, **kwargs)
    # python-control titles the margins "Gm = inf (at nan rad/s)"; say it plainly,
    # with the margins as margins() counts them.
    cp.axes[0, 0].set_title(_margins_text(margins(L)), fontsize="medium")
    cp.axes[0, 0].set_ylabel("Magnitude |L| [-]")
    cp.axes[1, 0].set_ylabel("Phase of L [deg]")
    cp.axes[1, 0].set_xlabel("Frequency [rad/s]")
    return cp


def nyquist_plot(L, omega=None, title=None, **kwargs):
    """Nyquist plot of a loop transfer function (python-control's).

    Parameters
    ----------
    L : control.StateSpace
        SISO loop transfer function (:func:`loop_transfer`).
    omega : array_like, optional
        Frequencies [rad/s]; default python-control's range for `L`.
    title : str, optional
        Figure title; default python-control's.
    **kwargs
        Passed to ``control.nyquist_plot`` (``unit_circle``, ``ms_circles``...).

    Returns
    -------
    control.ControlPlot
        python-control's plot object.

    Raises
    ------
    TypeError, ValueError
        If `L` is not a SISO continuous-time LTI system or `omega` is invalid.

    Examples
    --------
    >>> from auv_control import loop_transfer, nyquist_plot, smc_controller, steering_plant
    >>> cp = nyquist_plot(loop_transfer(steering_plant(), smc_controller()))
    >>> type(cp).__name__
    'ControlPlot'
    """
    L = _check_siso("L", L)
    response = ct.nyquist_response(L, _omega(omega))
    _new_figure(kwargs)
    cp = ct.nyquist_plot(response, title=title, **kwargs)
    cp.axes[0, 0].set_xlabel("Re L(jw) [-]")
    cp.axes[0, 0].set_ylabel("Im L(jw) [-]")
    return cp


def sensitivity_plot(S, T, omega=None, title=None, **kwargs):
    """Magnitude plot of the sensitivity S and complementary sensitivity T.

    Parameters
    ----------
    S, T : control.StateSpace
        SISO sensitivity and complementary sensitivity
        (:func:`sensitivity`, :func:`complementary_sensitivity`).
    omega : array_like, optional
        Frequencies [rad/s]; default python-control's range.
    title : str, optional
        Figure title; default ``'Sensitivity S and complementary sensitivity T'``.
    **kwargs
        Passed to ``control.bode_plot``.

    Returns
    -------
    control.ControlPlot
        python-control's plot object, from ``control.bode_plot`` with
        ``plot_phase=False``; lines labelled ``'S'`` and ``'T'``.

    Raises
    ------
    TypeError, ValueError
        If `S` or `T` is not a SISO continuous-time LTI system, or `omega`
        is invalid.

    Examples
    --------
    >>> from auv_control import (complementary_sensitivity, loop_transfer, sensitivity,
    ...                          sensitivity_plot, smc_controller, steering_plant)
    >>> L = loop_transfer(steering_plant(), smc_controller())
    >>> cp = sensitivity_plot(sensitivity(L), complementary_sensitivity(L))
    >>> cp.axes.shape
    (1, 1)
    """
    S, T = _check_siso("S", S), _check_siso("T", T)
    response = ct.frequency_response([S, T], _omega(omega))
    if title is None:
        title = "Sensitivity S and complementary sensitivity T"
    kwargs.setdefault("label", ["S", "T"])
    _new_figure(kwargs)
    cp = ct.bode_plot(response, plot_phase=False, title=title, **kwargs)
    ax = cp.axes[0, 0]
    ax.set_ylabel("Magnitude [-]")
    ax.set_xlabel("Frequency [rad/s]")
    ax.axhline(1.0, color="0.5", linestyle=":", linewidth=1)
    return cp


# --------------------------------------------------------------------------
# Boundary-layer study
# --------------------------------------------------------------------------


def _positive_values(name, values):
    if isinstance(values, numbers.Real) and not isinstance(values, bool):
        values = [values]
    if isinstance(values, (str, bytes)) or not np.iterable(values):
        raise TypeError(f"{name} must be a sequence of positive numbers, got {values!r}")
    values = list(values)
    if not values:
        raise ValueError(f"{name} must hold at least one value, got an empty sequence")
    return [check_real(f"{name}[{i}]", v, positive=True) for i, v in enumerate(values)]


def _heading_bandwidth(T):
    """-3 dB frequency [rad/s] of a SISO response relative to its DC gain."""
    dc = abs(complex(T(0)))
    target = dc / np.sqrt(2.0)
    w = np.logspace(-4, 4, 801)
    mag = np.abs(ct.frequency_response(T, w).complex).ravel()
    below = np.nonzero(mag < target)[0]
    if dc == 0 or below.size == 0:
        return np.nan
    i = int(below[0])
    if i == 0:
        return float(w[0])
    lo, hi = w[i - 1], w[i]
    for _ in range(60):  # bisection on a log scale
        mid = np.sqrt(lo * hi)
        if abs(complex(T(1j * mid))) < target:
            hi = mid
        else:
            lo = mid
    return float(np.sqrt(lo * hi))


#: Columns of :func:`boundary_layer_study`'s rows, with units.
STUDY_COLUMNS = {
    "eps": "rad/s", "beta": "rad/s^2", "a1": "1/s", "layer_gain": "1/s",
    "heading_bandwidth": "rad/s", "gain_crossover": "rad/s", "phase_margin": "deg",
    "gain_margin": "1", "delay_margin": "s", "peak_sensitivity": "1",
    "closed_loop_stable": "",
}


def boundary_layer_study(
    eps_values=(0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0), beta_values=(20.0,), a1_values=(1.0,),
    params=None, at="tau",
):
    """Bandwidth, crossover and margins of the SMC loop over a grid of eps, beta, a1.

    Inside the boundary layer the SMC is linear with the gain ``beta / eps``
    on the sliding variable; with the controller's model equal to the plant
    the loop depends on ``beta`` and ``eps`` only through that ratio. Each
    grid point builds :func:`steering_plant` and :func:`smc_controller`,
    breaks the loop (:func:`loop_transfer`) and computes :func:`margins`,
    and finds the -3 dB bandwidth of the closed-loop heading response
    ``psi / psi_d`` (closed form ``a1 k / ((s + a1)(s + k))``, ``k = beta/eps``).

    Parameters
    ----------
    eps_values : sequence of float, optional
        Boundary-layer widths [rad/s], > 0.
    beta_values : sequence of float, optional
        Switching gains [rad/s²], > 0; default ``(20,)`` (Table II).
    a1_values : sequence of float, optional
        Sliding-surface slopes [1/s], > 0; default ``(1,)``.
    params : SteeringParameters, optional
        Plant and controller model; default :meth:`SteeringParameters.paper`.
    at : {'tau', 'psi'}, optional
        Where the loop is broken; default ``'tau'``.

    Returns
    -------
    list of dict
        One row per grid point (``a1`` slowest, then ``beta``, then ``eps``)
        with the keys ``eps``, ``beta``, ``a1``, ``layer_gain`` (``beta/eps``
        [1/s]), ``heading_bandwidth`` [rad/s], ``gain_crossover`` [rad/s],
        ``phase_margin`` [deg], ``gain_margin`` (ratio), ``delay_margin``
        [s], ``peak_sensitivity`` and ``closed_loop_stable``.

    Raises
    ------
    TypeError
        If a value is not a real number or `params` not a SteeringParameters.
    ValueError
        If a sequence is empty or a value is not positive, or `at` is invalid.

    Examples
    --------
    >>> from auv_control import boundary_layer_study
    >>> rows = boundary_layer_study(eps_values=[0.5, 1.0], beta_values=[20.0])
    >>> [row["layer_gain"] for row in rows]
    [40.0, 20.0]
    >>> round(rows[0]["heading_bandwidth"], 4)  # (w² + 1)(w² + 1600) = 2 * 1600
    0.9994
    """
    eps_values = _positive_values("eps_values", eps_values)
    beta_values = _positive_values("beta_values", beta_values)
    a1_values = _positive_values("a1_values", a1_values)
    check_choice("at", at, BREAK_POINTS)
    if params is None:
        params = SteeringParameters.paper()
    plant = steering_plant(params)  # raises TypeError for a wrong params
    rows = []
    for a1, beta, eps in itertools.product(a1_values, beta_values, eps_values):
        controller = smc_controller(params, a1=a1, beta=beta, eps=eps)
        m = margins(loop_transfer(plant, controller, at=at))
        heading = linearize(closed_loop(plant, controller))["psi", "psi_d"]
        rows.append({
            "eps": eps, "beta": beta, "a1": a1, "layer_gain": beta / eps,
            "heading_bandwidth": _heading_bandwidth(heading),
            "gain_crossover": m.gain_crossover, "phase_margin": m.phase_margin,
            "gain_margin": m.gain_margin, "delay_margin": m.delay_margin,
            "peak_sensitivity": m.peak_sensitivity,
            "closed_loop_stable": m.closed_loop_stable,
        })
    return rows


def boundary_layer_plot(rows):
    """Figure of a boundary-layer study: frequencies and margins against beta/eps.

    Parameters
    ----------
    rows : list of dict
        Rows as :func:`boundary_layer_study` returns them.

    Returns
    -------
    matplotlib.figure.Figure
        Three panels sharing the axis ``beta / eps`` [1/s] (log): the
        heading bandwidth and the gain crossover [rad/s]; the phase margin
        [deg]; the delay margin [s]. One line per ``a1``.

    Raises
    ------
    TypeError
        If `rows` is not a list of dicts.
    ValueError
        If `rows` is empty or a row lacks a column.

    Examples
    --------
    >>> from auv_control import boundary_layer_plot, boundary_layer_study
    >>> fig = boundary_layer_plot(boundary_layer_study(eps_values=[0.5, 1.0]))
    >>> len(fig.axes)
    3
    """
    if not isinstance(rows, (list, tuple)) or not all(isinstance(r, dict) for r in rows):
        raise TypeError(f"rows must be a list of dicts from boundary_layer_study, got {rows!r}")
    if not rows:
        raise ValueError("rows must hold at least one row, got an empty list")
    for i, row in enumerate(rows):
        missing = [c for c in STUDY_COLUMNS if c not in row]
        if missing:
            raise ValueError(f"rows[{i}] lacks the column(s) {', '.join(missing)}")
    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(7.0, 8.0), layout="constrained")
    for a1 in sorted({row["a1"] for row in rows}):
        group = sorted((r for r in rows if r["a1"] == a1), key=lambda r: r["layer_gain"])
        k = [r["layer_gain"] for r in group]
        line, = axes[0].plot(k, [r["gain_crossover"] for r in group], "o-",
                             label=f"gain crossover of L, a1 = {a1:g} 1/s")
        axes[0].plot(k, [r["heading_bandwidth"] for r in group], "s--", color=line.get_color(),
                     label=f"heading bandwidth, a1 = {a1:g} 1/s")
        axes[1].plot(k, [r["phase_margin"] for r in group], "o-", color=line.get_color(),
                     label=f"a1 = {a1:g} 1/s")
        axes[2].plot(k, [r["delay_margin"] for r in group], "o-", color=line.get_color(),
                     label=f"a1 = {a1:g} 1/s")
    axes[0].set_yscale("log")
    axes[0].set_ylabel("Frequency [rad/s]")
    axes[1].set_ylabel("Phase margin [deg]")
    axes[2].set_ylabel("Delay margin [s]")
    axes[2].set_yscale("log")
    axes[2].set_xscale("log")
    axes[2].set_xlabel(r"Boundary-layer gain $\beta/\varepsilon$ [1/s]")
    for ax in axes:
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize="small")
    axes[0].set_title("SMC inside the boundary layer: bandwidth and margins")
    return fig
