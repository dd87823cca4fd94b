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

import control as ct
import numpy as np

from .._validation import check_choice
from ..blocks.loop import closed_loop
from ..blocks.protocol import Block
from ..simulation.response import _check_params
from .operating import _check_system, linearize
from .operating import operating_point as operating_point_of

__all__ = ["loop_transfer", "sensitivity", "complementary_sensitivity", "disturbance_response"]


def _open_loop(structure, destinations, source, label):
    """The loop of `structure` with the connections into `destinations` opened."""
    connections = [c for c in structure.connections if c[0] not in destinations]
    used = {c[1] for c in connections} | {source}
    systems = [s.nlsys() if isinstance(s, Block) else s for s in structure.systems]
    ignore = []
    for system in systems:
        ignore += [f"{system.name}.{y}" for y in system.output_labels
                   if f"{system.name}.{y}" not in used]
    return ct.interconnect(
        systems, connections=connections,
        inplist=[destinations] + structure.inplist, inputs=[f"{label}_in"] + structure.inputs,
        outlist=[source], outputs=[f"{label}_out"],
        ignore_outputs=ignore, name=f"open_at_{label}",
    )


def break_points(structure):
    """Where a loop may be broken: its commands, then its measurements.

    Returns ``{signal: (destinations, source)}``: for a plant input that a
    controller drives, the connection into the plant (or into its actuator's
    command); for a plant output that controllers read, the connections into
    every controller that reads it.
    """
    points = {}
    for u, source, actuated in structure.commands:
        points[u] = ([actuated or f"{structure.plant}.{u}"], source)
    for destination, source in structure.connections:
        system, signal = source.split(".", 1)
        if system == structure.plant and destination.split(".", 1)[0] in structure.controllers:
            points.setdefault(signal, ([], source))[0].append(destination)
    return points


def _break_point(structure, at):
    """(destinations, source, label) of the connections broken at `at`."""
    points = break_points(structure)
    at = structure.command if at is None else at
    check_choice("at", at, tuple(points))
    destinations, source = points[at]
    return destinations, source, at


def loop_transfer(plant, controller, psi_d=0.0, at=None, params=None, *, d=0.0,
                  actuator=None, operating_point=None):
    """Loop transfer function L(s) of a loop, broken at one signal, the others closed.

    The plant, its actuators and controllers are joined by the rule of
    :func:`closed_loop` with the chosen connection opened, linearised at the
    closed loop's operating point and negated, so that the loop is ``L``
    under unity *negative* feedback and the usual margins apply:
    ``L = -(controller ∘ plant)`` at the plant input. For a loop with several
    commands (rudder, stern plane, thrust) this is the loop-at-a-time
    transfer at one of them: the others stay closed (:func:`loop_margins`
    takes every command in turn).

    Parameters
    ----------
    plant : control.NonlinearIOSystem or Block
        A plant as :func:`closed_loop` takes it, such as :func:`steering_plant`.
    controller : system, Block or sequence of them
        The controllers, as :func:`closed_loop` takes them:
        :func:`smc_controller`, :func:`ismc_controller` (any law, with or
        without feedforward inputs), a python-control system of your own, or
        several (guidance first).
    psi_d : float, optional
        Desired heading [rad] of the operating point; default 0 (not used
        with `operating_point`).
    at : str, optional
        Where to break the loop: a plant input that a controller drives (the
        default is the first, ``'tau'``, the yaw moment [N·m], for
        :func:`steering_plant`; ``'delta_s'`` for the stern plane of
        :func:`remus6dof_plant`), or a plant output the controllers read, such
        as ``'psi'``, the heading measurement [rad]. A command behind an
        actuator is broken at the actuator's input.
    params : dict, optional
        Parameter values by name (plant coefficients, gains).
    d : float, optional
        Constant disturbance yaw moment [N·m] of the operating point; default
        0 (not used with `operating_point`).
    actuator : system, Block or sequence of them, optional
        The actuators between controllers and plant, as for :func:`closed_loop`.
    operating_point : object with ``states`` and ``inputs``, optional
        The closed loop's operating point (states and loop inputs, in the
        order of ``closed_loop(plant, controller, actuator=actuator)``), such
        as :func:`trim_start` returns for the 6-DOF loop; default the
        equilibrium :func:`operating_point` finds at `psi_d` and `d`.

    Returns
    -------
    control.StateSpace
        SISO ``L`` named ``'L_tau'`` (``'L_<at>'``), from ``tau_in`` (the
        moment injected at the plant input) to ``tau_out``, minus the
        controller's moment (or from ``psi_in``, the heading the controller
        sees, to ``psi_out``, minus the plant's heading); its states are the
        loop's (``auv_v, auv_r, auv_psi``, then the controller's), less any
        integrator that nothing reads (the 6-DOF's positions ``x``, ``y``:
        they leave ``L`` as it is and would only add poles at the origin).

    Raises
    ------
    TypeError
        If `plant` or `controller` is not an IO system or a Block, or an
        argument has the wrong type.
    ValueError
        If `at` is neither a command of the loop nor a measurement (the
        message lists both), a signal is missing, `params` is invalid, or
        `operating_point` does not fit the loop.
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
    loop = closed_loop(plant, controller, actuator=actuator)  # checks the systems, signals
    structure = loop.structure
    destinations, source, label = _break_point(structure, at)
    if operating_point is None:
        op = operating_point_of(loop, psi_d, d, params=params)
        states, inputs, outputs = op.states, op.inputs, op.outputs
    else:
        states, inputs = _given_point(loop, operating_point)
        outputs = loop.output(0.0, states, inputs, params=_check_params(loop, params))
    opened = _open_loop(structure, destinations, source, label)

    given = dict(zip(loop.input_labels, inputs, strict=True))
    given[f"{label}_in"] = outputs[list(loop.output_labels).index(structure.output_of(source))]
    values = [given[u] for u in opened.input_labels]
    lin = ct.linearize(opened, states, values, params=_check_params(loop, params),
                       copy_names=True)
    channel = lin[f"{label}_out", f"{label}_in"]
    keep = _felt_states(channel.A, channel.C)
    return ct.ss(
        channel.A[np.ix_(keep, keep)], channel.B[keep], -channel.C[:, keep], -channel.D,
        inputs=[f"{label}_in"], outputs=[f"{label}_out"],
        states=[lin.state_labels[i] for i in keep], name=f"L_{label}",
    )


def _felt_states(A, C):
    """Indices of the states to keep: all but the integrators that nothing reads.

    A pure integrator (its own derivative does not depend on it) whose value
    enters no other state's derivative and no output, such as the 6-DOF's
    north and east positions, is unobservable: removing it leaves the transfer
    function exactly as it is, and removes a pole at the origin that no
    feedback can move, which would otherwise read as a marginal closed loop.
    Other unobservable states (a stable mode the law cancels) are kept.
    """
    keep = list(range(A.shape[0]))
    while True:
        sub_a, sub_c = A[np.ix_(keep, keep)], C[:, keep]
        silent = [k for k in range(len(keep))
                  if not np.any(sub_a[:, k]) and not np.any(sub_c[:, k])]
        if not silent:
            return keep
        keep = [i for k, i in enumerate(keep) if k not in silent]


def _given_point(loop, point):
    """(states, inputs) of a given operating point, checked against `loop`."""
    try:
        states = np.asarray(point.states, dtype=float).reshape(-1)
        inputs = np.asarray(point.inputs, dtype=float).reshape(-1)
    except (AttributeError, TypeError, ValueError):
        raise TypeError(
            "operating_point must have arrays 'states' and 'inputs' (control.OperatingPoint, "
            f"trim_start's result), got {type(point).__name__}"
        ) from None
    if states.size != loop.nstates or inputs.size != loop.ninputs:
        raise ValueError(
            f"operating_point has {states.size} states and {inputs.size} inputs; the loop has "
            f"{loop.nstates} states ({', '.join(loop.state_labels)}) and {loop.ninputs} inputs "
            f"({', '.join(loop.input_labels)})"
        )
    return states, inputs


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
        SISO ``psi / d`` [rad/(N·m)], named ``'<system>_d_to_psi'`` (the
        title of its Bode plot: "Bode plot for auv_loop_d_to_psi"). For the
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
                 states=lin.state_labels, name=f"{system.name}_d_to_psi")
