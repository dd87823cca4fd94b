r"""The block protocol: a plant, actuator or controller written once, as array equations.

A :class:`Block` is a frozen description: the names of its inputs, outputs
and states, its parameters with their defaults, and two functions with
python-control's signature ``f(t, x, u, params)``:

- ``update`` returns the state derivative, one entry per state;
- ``output`` returns the outputs, one entry per output (``None``: the outputs
  are the states, python-control's full-state output);
- ``check`` (optional) raises :class:`ModelRangeError` (or ``ValueError``
  for a bad input) when a state or an input leaves the model's range, and
  returns None otherwise; it is not traced (:func:`trace_block` reads only
  ``update`` and ``output``), so the equations stay straight-line code. It is
  called before ``update`` by :meth:`Block.nlsys`'s systems and by
  :func:`batch_derivatives`, and by the compiled engine at the output times
  after a run.

``x`` and ``u`` are indexed by position along their first axis: a 1-D array
for one run (as python-control passes them), or, for a batch of ``N`` runs, a
2-D array or a list whose entries are arrays of shape ``(N,)``. Every
parameter value may be a number or an array of shape ``(N,)``. Written with
numpy operations on ``x[i]``, ``u[j]`` and ``params[name]``, the same
function serves both, so from one definition come

- :meth:`Block.nlsys`: the python-control ``NonlinearIOSystem`` (names and
  parameters kept, so ``control.linearize`` and ``interconnect`` work as
  usual);
- :func:`batch_derivatives` (in :mod:`.compose`): the right-hand side of ``N`` runs integrated
  as one flat state vector, for the batched simulator and the Monte Carlo.

:func:`compose` joins blocks by signal name, like ``control.interconnect``,
into a block again, so a whole loop is a block: its ``nlsys`` is a fused
python-control system, its batched right-hand side the batch engine's.
"""

import dataclasses
import types
from collections.abc import Callable, Mapping, Sequence

import control as ct

from .._validation import check_name

__all__ = ["Block", "block_of", "ModelRangeError", "OperatingPointError"]


def _labels(argument, value):
    if isinstance(value, str):
        value = (value,)
    if not isinstance(value, Sequence) or not all(isinstance(v, str) and v for v in value):
        raise TypeError(f"{argument} must be a sequence of non-empty str, got {value!r}")
    value = tuple(value)
    duplicates = sorted({v for v in value if value.count(v) > 1})
    if duplicates:
        raise ValueError(f"{argument} repeats the name(s) {', '.join(map(repr, duplicates))}")
    return value


#: The functions a Block holds, and how each is called.
_SIGNATURES = {"update": "f(t, x, u, params)", "output": "f(t, x, u, params)",
               "check": "f(t, x, u, params)", "implicit": "implicit(block, period)",
               "discontinuous": "discontinuous(params)"}


@dataclasses.dataclass(frozen=True, eq=False)
class Block:
    """A plant, actuator or controller, written once as array equations.

    Parameters
    ----------
    name : str
        Name of the block (python-control's system name).
    inputs : sequence of str
        Names of the inputs, in the order of ``u``.
    outputs : sequence of str
        Names of the outputs, in the order the output function returns them.
    update : callable, optional
        ``update(t, x, u, params)`` returning the time derivative of the
        states, one entry per state (each a number or an array of shape
        ``(N,)``). Required when the block has states.
    output : callable, optional
        ``output(t, x, u, params)`` returning the outputs, one entry per
        output. ``None`` (default) makes the outputs the states
        (python-control's full-state output): then `outputs` must equal
        `states`.
    states : sequence of str, optional
        Names of the states, in the order of ``x``; default none (a static
        block).
    params : Mapping, optional
        The parameters the functions read, with their default values
        (numbers); they become the python-control parameters of
        :meth:`nlsys`. Never put a controller's nominal model here: close
        over it, so that perturbing a plant does not perturb the controller.
    feedthrough : bool, optional
        Whether the outputs depend on the inputs directly (default True for
        a block with an `output` function; a full-state output has none).
        :func:`compose` orders the evaluation of a loop by it, and calls the
        output function of a block without feedthrough with zeros as inputs.
    check : callable, optional
        ``check(t, x, u, params)`` that raises :class:`ModelRangeError` (or
        ``ValueError`` for a bad input) when a state or an input leaves the
        model's range, and returns None otherwise; ``x`` and ``u`` as for
        `update`, one run or a batch. It is not traced, so `update` and
        `output` stay pure equations. :meth:`nlsys`'s update and
        :func:`batch_derivatives` call it before `update`; the compiled
        engine calls it at the output times after a run. Only for a block
        with states; default none.
    implicit : callable, optional
        ``implicit(block, period)`` returning the block's *implicit* map of
        one sample (a :class:`Block` with the same inputs, outputs and states,
        whose ``update`` gives the next state and whose ``output`` gives the
        outputs at a sample, reading the same parameters), for
        ``sampled_controller(..., discretization='implicit')``; `block` is
        the block it is attached to (after any ``dataclasses.replace``). The
        sliding-mode controllers of this package have one (their switching
        value chosen from the predicted sliding variable; the boundary-layer
        ones built from the block's own ``output``, so a wrapped output
        stays wrapped); default none (only the explicit discretisation). A
        map of its own equations (the super-twisting's) does not see an
        output you replace: set ``implicit=None`` then, or give yours.
    discontinuous : callable, optional
        ``discontinuous(params)`` returning why the block's output switches
        discontinuously under these parameter values (a str, such as "sgn S
        of the super-twisting"), or None when it is continuous; ``params``
        maps each parameter to a number or an array of runs. :func:`simulate`,
        :func:`simulate_batch` and :func:`monte_carlo` refuse such a block in
        a continuous loop (an adaptive solver's step collapses at every sign
        change) and name the sampled remedy. Default none (continuous).

    Raises
    ------
    TypeError
        If a name is not a str, a function is not callable, or `params` is
        not a mapping of real numbers.
    ValueError
        If a name repeats, a block with states has no `update`, a
        full-state output's `outputs` differ from `states`, or a block
        without states has a `check`.

    See Also
    --------
    compose, batch_derivatives, block_of

    Notes
    -----
    ``x`` and ``u`` are read by position (``v, r, psi = x``), never by
    shape, and the functions must be pure: python-control calls output
    functions several times per step, the first time with zeros on the
    inputs that are connected inside a loop.

    A block whose functions are module-level functions pickles with the
    standard :mod:`pickle` (it is rebuilt through the constructor, so it is
    validated again and its `params` stay read-only); so does a loop from
    :func:`compose` whose blocks pickle.

    Examples
    --------
    A first-order lag ``T y' = u - y`` as a block, then as a
    python-control system and as a batch of three runs:

    >>> import numpy as np
    >>> from auv_control import Block
    >>> lag = Block("lag", inputs=["u"], outputs=["y"], states=["y"],
    ...             update=lambda t, x, u, p: [(u[0] - x[0]) / p["T"]],
    ...             params={"T": 0.5})
    >>> sys = lag.nlsys()
    >>> sys.input_labels, sys.state_labels, sys.params
    (['u'], ['y'], {'T': 0.5})
    >>> lag.update(0.0, np.zeros((1, 3)), [np.ones(3)], {"T": np.array([1.0, 0.5, 0.25])})
    [array([1., 2., 4.])]

    A range check beside the equations, which the python-control system
    calls before the update:

    >>> from auv_control import ModelRangeError
    >>> def nonnegative(t, x, u, p):
    ...     if np.any(np.asarray(x[0]) < 0):
    ...         raise ModelRangeError("y is negative", t, {"y": x[0]})
    >>> checked = Block("lag", ["u"], ["y"], states=["y"], update=lag.update,
    ...                 params={"T": 0.5}, check=nonnegative)
    >>> checked.nlsys().dynamics(1.0, [-1.0], [0.0])
    Traceback (most recent call last):
    ...
    auv_control.blocks.protocol.ModelRangeError: y is negative (at t = 1 s)
    """

    name: str
    inputs: tuple
    outputs: tuple
    update: Callable | None = None
    output: Callable | None = None
    states: tuple = ()
    params: Mapping = dataclasses.field(default_factory=dict)
    feedthrough: bool | None = None
    check: Callable | None = None
    implicit: Callable | None = None
    discontinuous: Callable | None = None

    def __post_init__(self):
        check_name("name", self.name)
        set_ = lambda key, value: object.__setattr__(self, key, value)  # noqa: E731
        for key in ("inputs", "outputs", "states"):
            set_(key, _labels(key, getattr(self, key)))
        for key, signature in _SIGNATURES.items():
            value = getattr(self, key)
            if value is not None and not callable(value):
                raise TypeError(f"{key} must be a callable {signature}, got {value!r}")
        if self.states and self.update is None:
            raise ValueError(f"block {self.name!r} has states {self.states} but no update")
        if not self.states and self.update is not None:
            raise ValueError(f"block {self.name!r} has an update function but no states")
        if not self.states and self.check is not None:
            raise ValueError(
                f"block {self.name!r} has a check but no states; a check runs with the "
                "update, so only a block with states takes one"
            )
        if self.output is None:
            if self.outputs != self.states:
                raise ValueError(
                    f"block {self.name!r} has no output function, so its outputs are its "
                    f"states {self.states}; got outputs {self.outputs}"
                )
            if self.feedthrough:
                raise ValueError(f"block {self.name!r}: a full-state output has no feedthrough")
        if not isinstance(self.params, Mapping):
            raise TypeError(f"params must be a mapping of name to number, got {self.params!r}")
        params = {}
        for key, value in self.params.items():
            if not isinstance(key, str):
                raise TypeError(f"params keys must be str, got {key!r}")
            params[key] = value
        set_("params", types.MappingProxyType(params))
        if self.feedthrough is None:
            set_("feedthrough", self.output is not None)
        elif not isinstance(self.feedthrough, bool):
            raise TypeError(f"feedthrough must be True or False, got {self.feedthrough!r}")

    def __reduce__(self):
        # Rebuilt through the constructor: validated again, params a read-only proxy.
        fields = (self.name, self.inputs, self.outputs, self.update, self.output, self.states,
                  dict(self.params), self.feedthrough, self.check, self.implicit,
                  self.discontinuous)
        return (Block, fields)

    def nlsys(self, name=None, params=None):
        """The block as a python-control ``NonlinearIOSystem``.

        Parameters
        ----------
        name : str, optional
            System name; default the block's name.
        params : Mapping, optional
            Parameter values overriding the block's defaults (names the block
            does not have are refused).

        Returns
        -------
        control.NonlinearIOSystem
            With the block's input, output and state names and parameters;
            its update calls the block's `check` first (when it has one). Its
            attribute ``block`` is this block (with `params` applied), so the
            batch engine and :func:`compose` can take the system back.

        Raises
        ------
        ValueError
            If `params` names a parameter the block does not have.

        Examples
        --------
        >>> from auv_control import Block
        >>> gain = Block("k", inputs=["e"], outputs=["u"],
        ...              output=lambda t, x, u, p: [-p["k"] * u[0]], params={"k": 2.0})
        >>> float(gain.nlsys().output(0, [], [0.5])[0])
        -1.0
        """
        block = self if params is None else self.with_params(params)
        update = block.update if block.check is None else _Checked(block.check, block.update)
        system = ct.nlsys(
            update,
            block.output,
            inputs=list(block.inputs),
            outputs=list(block.outputs),
            states=list(block.states) or None,
            params=dict(block.params),
            name=check_name("name", block.name if name is None else name),
        )
        system.block = block if name is None else dataclasses.replace(block, name=name)
        return system

    def with_params(self, params):
        """A copy with some parameter defaults replaced.

        Parameters
        ----------
        params : Mapping
            New values by parameter name; each name must be one of the block's.

        Returns
        -------
        Block
            The same block with the new defaults.

        Raises
        ------
        TypeError
            If `params` is not a mapping.
        ValueError
            If it names a parameter the block does not have.

        Examples
        --------
        >>> from auv_control import Block
        >>> b = Block("k", ["e"], ["u"], output=lambda t, x, u, p: [p["k"] * u[0]],
        ...           params={"k": 1.0})
        >>> dict(b.with_params({"k": 3.0}).params)
        {'k': 3.0}
        """
        if not isinstance(params, Mapping):
            raise TypeError(f"params must be a mapping of name to number, got {params!r}")
        unknown = [k for k in params if k not in self.params]
        if unknown:
            raise ValueError(
                f"block {self.name!r} has no parameter(s) {', '.join(map(repr, unknown))} "
                f"(it has {', '.join(map(repr, self.params)) or 'none'})"
            )
        return dataclasses.replace(self, params={**self.params, **params})

    def outputs_of(self, t, x, u, params):
        """The outputs at ``(t, x, u)``: the output function, or the states.

        Parameters
        ----------
        t : float
            Time [s].
        x, u : sequence
            States and inputs, indexed by position (see :class:`Block`).
        params : Mapping
            Parameter values by name.

        Returns
        -------
        sequence
            One entry per output.

        Examples
        --------
        >>> from auv_control import Block
        >>> b = Block("i", ["u"], ["z"], update=lambda t, x, u, p: [u[0]], states=["z"])
        >>> b.outputs_of(0.0, [2.0], [1.0], {})
        [2.0]
        """
        if self.output is None:
            return list(x)
        return self.output(t, x, u, params)


class _Checked:
    """``update(t, x, u, params)`` that calls ``check`` with the same arguments first."""

    __slots__ = ("check", "update")

    def __init__(self, check, update):
        self.check = check
        self.update = update

    def __call__(self, t, x, u, params):
        self.check(t, x, u, params)
        return self.update(t, x, u, params)


def block_of(system, argument="system"):
    """The :class:`Block` behind a system: a block itself, or the ``block`` of ours.

    Parameters
    ----------
    system : Block or control.NonlinearIOSystem
        A block, or a python-control system built from one (by
        :meth:`Block.nlsys` or a factory of this package).
    argument : str, optional
        Name of the argument, for the error message.

    Returns
    -------
    Block

    Raises
    ------
    TypeError
        If `system` is neither; python-control systems written by hand carry
        no array equations that the batch engine could trust.

    Examples
    --------
    >>> from auv_control import block_of, steering_plant
    >>> block_of(steering_plant()).states
    ('v', 'r', 'psi')
    """
    if isinstance(system, Block):
        return system
    block = getattr(system, "block", None)
    if isinstance(block, Block) and isinstance(system, ct.InputOutputSystem):
        if (
            list(block.inputs) == system.input_labels
            and list(block.outputs) == system.output_labels
            and list(block.states) == system.state_labels
        ):
            return dataclasses.replace(block, name=system.name)
    raise TypeError(
        f"{argument} must be a Block or a system built from one (auv_control's factories, "
        f"Block.nlsys()); got {type(system).__name__}"
        + (f" {system.name!r}" if isinstance(system, ct.InputOutputSystem) else "")
        + ". Write it as an auv_control.Block to use it in the batch engine."
    )


class ModelRangeError(ValueError):
    """Raised by a block's equations or its check when a state leaves the model's range.

    For example :func:`remus6dof_derivatives` (and the 6-DOF plant's
    ``check``) for a non-finite state or a pitch near ±90° (the Euler
    angles' singularity). Raised from a right-hand side,
    inside a simulation: :func:`simulate`, :func:`simulate_batch` and
    :func:`simulate_remus6dof` turn it into a :class:`SimulationError`.

    Parameters
    ----------
    message : str
        What left the range.
    time : float or None
        Time [s] of the evaluation, when known.
    state : dict
        The state there, by name (the first run's, for a batch).

    Attributes
    ----------
    reason : str
        The message without the time.
    time : float or None
        As given.
    state : dict
        As given.

    Examples
    --------
    >>> from auv_control import ModelRangeError
    >>> err = ModelRangeError("theta = 86° is within 5° of ±90°", 2.0, {"theta": 1.5})
    >>> err.time, issubclass(ModelRangeError, ValueError)
    (2.0, True)
    """

    def __init__(self, message, time=None, state=None):
        self.reason = message
        self.time = time
        self.state = {} if state is None else dict(state)
        super().__init__(message if time is None else f"{message} (at t = {time:.6g} s)")

    def __reduce__(self):  # pickled with its time and state (from a worker process)
        return (ModelRangeError, (self.reason, self.time, self.state))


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
