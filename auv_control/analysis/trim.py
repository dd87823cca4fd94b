r"""The 6-DOF REMUS linearised at its trim, and the trim start of a whole loop.

The straight, level trim itself (:func:`remus6dof_trim`, its closed forms and
the thrust beyond which no trim exists) lives beside the vehicle, in
:mod:`auv_control.vehicles.remus6dof_trim`; :func:`remus6dof_linearize`
linearises the plant there.

A whole loop (the plant with its autopilots, actuators, guidance) has a trim
too: :func:`trim_start` finds the state of every block at which nothing
changes but the positions that drift with the speed, for constant loop
inputs. That is where a run starts without a transient of its own: the
integrators already hold what the trim needs (the depth PID's ``z_int`` =
``(k_theta theta* - delta_s*) / ki_z``, the speed PI's ``u_int`` the thrust
beyond the feedforward), and the heading law's steady offset is already in
``psi``.
"""

import dataclasses
import warnings

import control as ct
import numpy as np

from .._validation import check_name, check_names, check_real
from ..blocks.protocol import ModelRangeError, OperatingPointError
from ..simulation.response import _check_params
from ..vehicles.remus6dof import STATES, remus6dof_plant
from ..vehicles.remus6dof_trim import RESIDUAL_TOLERANCE, _params, remus6dof_trim
from .operating import _check_system

__all__ = ["remus6dof_linearize", "trim_start", "TrimStart"]

# x, y and psi are held; z is held through its output (python-control counts
# every output as a constraint unless output indices are given, and refuses an
# empty list), so that constraints and unknowns are both eleven.
def remus6dof_linearize(system, thrust=None, psi=0.0, z=0.0, params=None, name=None):
    """Linearise the 6-DOF REMUS at its straight, level trim, keeping names.

    Parameters
    ----------
    system : control.NonlinearIOSystem
        :func:`remus6dof_plant`.
    thrust : float, optional
        Propeller thrust [N]; default the plant's ``X_prop``.
    psi : float, optional
        Heading [rad] of the trim; default 0.
    z : float, optional
        Depth [m] of the trim; default 0.
    params : dict, optional
        Coefficient values, by name.
    name : str, optional
        Name of the linear system; default ``'<system name>$linearized'``.

    Returns
    -------
    control.StateSpace
        12 states, inputs ``delta_r, delta_s, thrust, d``, outputs the
        states, all by name (``lin['r', 'delta_r']``).

    Raises
    ------
    TypeError, ValueError, OperatingPointError
        As :func:`remus6dof_trim`; TypeError also if `name` is not a str.

    Examples
    --------
    >>> from auv_control import remus6dof_linearize, remus6dof_plant
    >>> lin = remus6dof_linearize(remus6dof_plant())
    >>> lin.state_labels[:3], lin.input_labels[0]
    (['u', 'v', 'w'], 'delta_r')
    """
    if name is not None:
        check_name("name", name)
    op = remus6dof_trim(system, thrust, psi, z, params)
    return ct.linearize(
        system, op.states, op.inputs, params=_params(system, params), copy_names=True, name=name,
    )


@dataclasses.dataclass(frozen=True, eq=False)
class TrimStart:
    """The state at which a loop runs steadily, found by :func:`trim_start`.

    Its ``states``, ``inputs`` and ``result`` are those of the
    ``control.OperatingPoint`` that :func:`remus6dof_trim` returns.

    Parameters
    ----------
    states : ndarray, shape (n_states,)
        The loop's state, in the order of ``system.state_labels`` [SI units
        of each state].
    by_name : dict of float
        The same, by full state label (``'remus6dof_u'``, ``'depth_z_int'``).
    inputs : ndarray, shape (n_inputs,)
        The constant loop inputs, in the order of ``system.input_labels``.
    moving : tuple of str
        Full labels of the states left free to drift (held at their initial
        values in `states`).
    residual : float
        ``max |x'|`` over the other states' derivatives at `states` [units
        of each state per second], at most 1e-8.
    result : scipy.optimize.OptimizeResult
        The root finder's result.

    Examples
    --------
    >>> from auv_control import TrimStart
    >>> sorted(TrimStart.__dataclass_fields__)
    ['by_name', 'inputs', 'moving', 'residual', 'result', 'states']
    """

    states: np.ndarray
    by_name: dict
    inputs: np.ndarray
    moving: tuple
    residual: float
    result: object


def _state_index(labels, name, argument):
    """Index of the state `name`: a full label, or the unique one ending ``'_' + name``."""
    if not isinstance(name, str):
        raise TypeError(f"{argument} must name states by str, got {name!r}")
    if name in labels:
        return labels.index(name)
    found = [i for i, label in enumerate(labels) if label.endswith("_" + name)]
    if len(found) == 1:
        return found[0]
    if found:
        raise ValueError(
            f"{argument} names {name!r}, which is ambiguous: it ends the states "
            f"{', '.join(labels[i] for i in found)}; give the full name"
        )
    raise ValueError(
        f"{argument} names {name!r}, which is no state (a full label or the part after a "
        f"block's prefix); the states are {', '.join(labels)}"
    )


def _remus6dof_prefixes(labels):
    """Prefixes of the 6-DOF plants among `labels`: ``'remus6dof_'``, ``''`` for a plant alone."""
    found = []
    for i, label in enumerate(labels):
        prefix = label[: -len(STATES[0])]
        if (label.endswith(STATES[0]) and (not prefix or prefix.endswith("_"))
                and labels[i:i + len(STATES)] == [prefix + s for s in STATES]):
            found.append(prefix)
    return found


def _loop_inputs(system, inputs):
    labels = list(system.input_labels)
    if inputs is None:
        inputs = {}
    if not isinstance(inputs, dict):
        raise TypeError(f"inputs must be a dict of numbers by input name, got {inputs!r}")
    check_names("inputs", inputs, labels)
    values = {name: 0.0 for name in labels}
    values.update({name: check_real(f"inputs[{name!r}]", v) for name, v in inputs.items()})
    return values


def _guess(system, labels, given, x0, run):
    """The root finder's start: x0 as given, else the 6-DOF trim for the plant states."""
    if x0 is not None and not isinstance(x0, dict):
        try:
            guess = np.asarray(x0, dtype=float)
        except (TypeError, ValueError):
            raise TypeError(
                f"x0 must be a sequence of numbers or a dict of them by state name, got {x0!r}"
            ) from None
        if guess.shape != (len(labels),) or not np.all(np.isfinite(guess)):
            raise ValueError(
                f"x0 must hold {len(labels)} finite numbers, one per state of "
                f"{system.name!r} ({', '.join(labels)}); got {x0!r}"
            )
        return guess.copy()
    guess = np.zeros(len(labels))
    plants = _remus6dof_prefixes(labels)
    if plants:
        plant = remus6dof_plant()
        values = {**system.params, **run}
        coefficients = {k: values[k] for k in plant.params if k in values}
        try:
            op = remus6dof_trim(plant, psi=given.get("psi_d", 0.0), z=given.get("z_d", 0.0),
                                params=coefficients)
        except OperatingPointError as err:
            raise OperatingPointError(
                f"no trim start of {system.name!r} found at {_described(given)}: the 6-DOF "
                f"plant's own trim, the search's start, fails ({err}); give x0"
            ) from err
        for prefix in plants:
            for k, state in enumerate(STATES):
                guess[labels.index(prefix + state)] = op.states[k]
    for key, value in (x0 or {}).items():
        guess[_state_index(labels, key, "x0")] = check_real(f"x0[{key!r}]", value)
    return guess


def _described(given):
    return ", ".join(f"{name} = {value!r}" for name, value in given.items()) or "no inputs"


def trim_start(system, inputs=None, x0=None, moving=("x", "y"), params=None):
    """Find the state at which a loop runs steadily for constant inputs: its trim start.

    Every state's derivative is zero there except those of the `moving`
    states (the positions, which drift with the speed), held at their
    initial values. The plant states of a 6-DOF REMUS inside `system`
    (recognised by its twelve state names, ``'<prefix>u'`` ...
    ``'<prefix>psi'``) start the search at :func:`remus6dof_trim` (nominal
    thrust, heading ``psi_d`` and depth ``z_d`` of `inputs` when the loop
    has those inputs); other states start at 0, or everything at `x0`.

    ``control.find_operating_point`` solves for the states (all inputs
    fixed, the moving states fixed through ``ix``, the other derivatives
    zeroed through ``idx``), with Powell's hybrid method and then
    Levenberg-Marquardt. python-control counts every output as a
    constraint unless output indices are given, refuses an empty list of
    them, and evaluates none when no output values are given: its warning
    that constraints and unknowns differ is silenced here, where they are
    equal (``len(idx)`` of each).

    Parameters
    ----------
    system : control.NonlinearIOSystem
        A continuous-time system, e.g. ``compose([...]).nlsys()`` of
        :func:`remus6dof_plant` and its autopilots, or the plant alone.
    inputs : dict, optional
        Constant input values by name [units of each input]; inputs not
        named are 0.
    x0 : array_like or dict, optional
        Start of the search: all states (in the order of
        ``system.state_labels``), or some by full or short name over the
        default start above. The moving states keep their values from it.
    moving : tuple or list of str, optional
        States whose derivative is left free (full labels or short names:
        the part after the block's prefix, ``'x'`` for ``'remus6dof_x'``);
        default ``('x', 'y')``, the 6-DOF plant's horizontal position.
    params : dict, optional
        Parameter values by name (coefficients, gains) for the search,
        checked as :func:`simulate` checks them.

    Returns
    -------
    TrimStart
        ``states`` and ``by_name``, ``inputs``, ``moving``, the
        ``residual`` ``max |x'|`` over the fixed derivatives and the root
        finder's ``result``.

    Raises
    ------
    TypeError
        If `system` is not a nonlinear IO system, or `inputs`, `x0`,
        `moving` or `params` has the wrong type.
    ValueError
        If `system` is not continuous-time, an input, state or parameter
        name is unknown (or a short name ambiguous), a value not finite, or
        `moving` names every state.
    OperatingPointError
        If no trim start is found at the given inputs (the message names
        them): the root finder fails or stops at a residual above 1e-8, the
        search leaves the model's range, or the 6-DOF plant's own trim,
        the search's start, does not exist. Commands beyond an actuator's
        limit (a speed the thrust limit cannot hold) cause this, as do
        inputs that stop the vehicle (the fins need speed).

    See Also
    --------
    remus6dof_trim, operating_point, simulate

    Examples
    --------
    The study's loop (:func:`remus6dof_loop`) at the nominal thrust, 5 m
    deep: the depth integrator starts where the PID gives the trim's stern
    plane, and the heading sits at the law's small steady offset.

    >>> import numpy as np
    >>> from auv_control import remus6dof_loop, trim_start
    >>> loop = remus6dof_loop()
    >>> start = trim_start(loop, inputs={"z_d": 5.0, "thrust": 3.86})
    >>> start.residual < 1e-9, start.moving
    (True, ('remus6dof_x', 'remus6dof_y'))
    >>> round(start.by_name["remus6dof_z"], 6), round(start.by_name["depth_z_int"], 4)
    (5.0, 1.3829)
    >>> round(float(np.degrees(start.by_name["remus6dof_psi"])), 3)
    0.602
    """
    _check_system(system)
    run = _check_params(system, params)
    labels = list(system.state_labels)
    given = _loop_inputs(system, inputs)
    if not isinstance(moving, (list, tuple)):
        raise TypeError(f"moving must be a tuple of state names (str), got {moving!r}")
    free = sorted({_state_index(labels, name, "moving") for name in moving})
    derivs = [i for i in range(len(labels)) if i not in free]
    if not derivs:
        raise ValueError(
            f"moving names every state of {system.name!r}; at least one derivative must be zero"
        )
    guess = _guess(system, labels, given, x0, run)
    u0 = np.array([given[name] for name in system.input_labels])
    messages = []
    for method in (None, "lm"):
        try:
            with warnings.catch_warnings():
                warnings.filterwarnings(
                    "ignore", message="number of constraints", category=UserWarning)
                op = ct.find_operating_point(
                    system, guess, u0, params=run, iu=list(range(system.ninputs)),
                    ix=free or None, idx=derivs, root_method=method, return_result=True,
                )
        except ModelRangeError as err:
            messages.append(f"the search left the model's range: {err}")
            continue
        # With return_result the states come back even when the root finder fails
        # (without it they are None): success and the residual decide.
        residual = np.inf
        if op.result.success:
            dx = system.dynamics(0.0, op.states, op.inputs, params=run)
            residual = float(np.max(np.abs(dx[derivs])))
        if residual <= RESIDUAL_TOLERANCE:
            states = np.asarray(op.states, dtype=float)
            return TrimStart(
                states, dict(zip(labels, states.tolist(), strict=True)), u0,
                tuple(labels[i] for i in free), residual, op.result,
            )
        messages.append(" ".join(str(op.result.message).split()).rstrip("."))
    raise OperatingPointError(
        f"no trim start of {system.name!r} found at {_described(given)} "
        f"({'; '.join(dict.fromkeys(messages))}); a command beyond an actuator's limit (a "
        "speed the thrust cannot hold, a depth or heading the fins cannot), inputs that stop "
        "the vehicle, or a start x0 too far from the trim cause this"
    )
