"""Operating points of a closed loop and its linearisation there."""

import control as ct
import numpy as np

from .._validation import check_real
from ..blocks.protocol import OperatingPointError
from ..simulation.response import _check_params, _initial_state, _short_names
from ..vehicles.remus6dof_trim import RESIDUAL_TOLERANCE

__all__ = ["operating_point", "linearize"]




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
        Name of the linear system (the title of its Bode plot); default
        ``'<system name>_linearized'`` (python-control's own default,
        ``'<system name>$linearized'``, reads badly in plot titles). Indexing
        a channel (``lin['psi', 'd']``) appends python-control's
        ``'$indexed'``; :func:`disturbance_response` gives that channel
        with a readable name.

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
    >>> lin.name
    'auv_loop_linearized'
    """
    if name is not None and (not isinstance(name, str) or not name):
        raise TypeError(f"name must be a non-empty str or None, got {name!r}")
    op = operating_point(system, psi_d, d, params=params)
    return ct.linearize(
        system, op.states, op.inputs, params=_check_params(system, params),
        copy_names=True, name=f"{system.name}_linearized" if name is None else name,
    )
