"""The two sides of the hybrid loop, matched by the loop rule: the plant side (plant and
actuators, integrated between the samples) and the controller side (the controllers as
one map of one sample, delayed as one).

Private to :mod:`.hybrid` and :mod:`.sampled_batch`.
"""

import dataclasses
from collections.abc import Sequence

import control as ct
import numpy as np

from .._validation import check_real
from ..blocks.compose import compose
from ..blocks.loop_rule import as_parts, loop_structure
from ..blocks.protocol import Block, block_of
from .sampled import _check_delay, _columns, _SampledLaw, discrete_map

__all__ = []


@dataclasses.dataclass(frozen=True, eq=False)
class _Side:
    """One side of the hybrid loop: names and ``(t, x, u, params)`` functions on arrays.

    ``x`` is a 2-D array (states x runs), ``u`` a list of entries of shape
    (runs,); the plant side's ``update`` is the derivative, the controller
    side's the next state. `names` are the state names in the response
    (``'<system>_<state>'``), `shorts` each system's own; `arrays` whether the
    functions take a batch's arrays (blocks) or run one run at a time; `block`
    the side as one :class:`Block` of those functions for the compiled engine
    to trace (its ``update`` the derivative, or the next state; the plant
    side's range check its ``check``, not called by its ``update``), or None
    (python-control systems, which do not trace).
    """

    name: str
    inputs: tuple
    outputs: tuple
    states: tuple
    update: object
    output: object
    params: dict
    names: tuple
    shorts: tuple
    arrays: bool = True
    block: object = None


@dataclasses.dataclass(frozen=True, eq=False)
class _Wiring:
    """Where every input of the two sides comes from, and what the loop outputs.

    `drives` maps a plant-side input to the controller-side output held on
    it, `measured` a controller-side input to the plant-side output sampled
    into it; `side_free` and `ctrl_free` map the other inputs to the loop
    input that feeds them. `inputs` and `labels` are the loop's input and
    output names (those of :func:`closed_loop`); `outputs` says for each loop
    output whether it is a plant-side output (True, index) or a held
    controller-side one (False, index); `sample_inputs` lists, one per signal
    name, the controller-side inputs recorded at the samples.
    """

    drives: dict
    measured: dict
    side_free: dict
    ctrl_free: dict
    inputs: tuple
    outputs: tuple
    labels: tuple
    sample_inputs: tuple


def _arguments(value, parts, argument):
    """The argument's name of each part: `argument`, or ``argument[i]`` for a sequence."""
    if isinstance(value, Sequence) and not isinstance(value, str):
        return [f"{argument}[{i}]" for i in range(len(parts))]
    return [argument] * len(parts)


def _inputs(system):
    return list(system.inputs) if isinstance(system, Block) else list(system.input_labels)


def _within(connections, names):
    """The connections whose destination and source are both systems of `names`."""
    return [[d, s] for d, s in connections
            if d.split(".", 1)[0] in names and s.split(".", 1)[0] in names]


def _free(systems, names, internal):
    """``'system.input'`` of every input of `systems` that no connection in `internal` drives."""
    driven = {d for d, _ in internal}
    return [f"{n}.{u}" for n, s in zip(names, systems, strict=True) for u in _inputs(s)
            if f"{n}.{u}" not in driven]


def _plant_side(structure, n_actuators):
    """The plant and its actuators joined by the rule.

    Returns ``'system.input'`` of each of the side's inputs, ``'system.output'``
    of each of its outputs, and the side.
    """
    systems = structure.systems[: 1 + n_actuators]
    names = [structure.plant, *structure.actuators]
    internal = _within(structure.connections, names)
    free = _free(systems, names, internal)
    outlist = [o for o in structure.outlist if o.split(".", 1)[0] in names]
    outputs = [structure.output_of(o) for o in outlist]
    labels = [f"u[{k}]" for k in range(len(free))]  # positions: the names live in `free`
    try:
        blocks = [block_of(s) for s in systems]
    except TypeError:
        blocks = None
    if blocks is not None:
        loop = compose(blocks, connections=internal, inplist=free, inputs=labels,
                       outlist=outlist, outputs=outputs, name="plant_side")
        update, check = loop.update, loop.check
        if check is not None:  # the blocks' range checks, before the equations

            def update(t, x, u, p, _update=loop.update):
                check(t, x, u, p)
                return _update(t, x, u, p)

        shorts = tuple(s for b in blocks for s in b.states)
        return free, outlist, _Side(loop.name, loop.inputs, loop.outputs, loop.states, update,
                           loop.outputs_of, dict(loop.params), loop.states, shorts, True, loop)
    systems = [s.nlsys() if isinstance(s, Block) else s for s in systems]
    system = ct.interconnect(systems, connections=internal or False, inplist=free,
                             inputs=labels, outlist=outlist, outputs=outputs,
                             name="plant_side")
    shorts = tuple(s for sub in system.syslist for s in sub.state_labels)
    p = dict(system.params)

    def update(t, x, u, params):
        return _columns(lambda t, x, u, q: system.dynamics(t, x, u, q), system.nstates)(
            t, x, u, {k: v for k, v in params.items() if k in p})

    def output(t, x, u, params):
        return _columns(lambda t, x, u, q: system.output(t, x, u, q), system.noutputs)(
            t, x, u, {k: v for k, v in params.items() if k in p})

    states = tuple(system.state_labels)
    return free, outlist, _Side(system.name, tuple(system.input_labels),
                                tuple(system.output_labels), states, update, output, p, states,
                                shorts)


def _controller_side(structure, controllers, arguments, period, delay, discretization=None):
    """The controllers as one discrete system, run at the samples.

    Returns ``'system.input'`` of each of the side's inputs, ``'system.output'``
    of each of its outputs, and the side.
    """
    schemes = _schemes(discretization, len(controllers))
    maps, sampled, arrays = zip(*(discrete_map(c, period, a, d) for c, a, d
                                  in zip(controllers, arguments, schemes, strict=True)),
                                strict=True)
    for controller, argument, already in zip(controllers, arguments, sampled, strict=True):
        if delay and already:
            raise ValueError(
                f"a delay of {delay} whole sample(s) given, but {argument} "
                f"{controller.name!r} is already discrete (a sampled_controller, or a system "
                "with dt = period); build the delay into that system "
                "(sampled_controller(..., delay=...)), or give less than one period"
            )
    names = list(structure.controllers)
    maps = [dataclasses.replace(m, name=n) for m, n in zip(maps, names, strict=True)]
    internal = _within(structure.connections, names)
    free = _free(maps, names, internal)
    own = [y for m in maps for y in m.outputs]
    outlist = [f"{m.name}.{y}" for m in maps for y in m.outputs]
    outputs = [y if own.count(y) == 1 else f"{m.name}_{y}" for m in maps for y in m.outputs]
    name = names[0] if len(maps) == 1 else "_".join(names)
    side = compose(maps, connections=internal, inplist=free,
                   inputs=[f"u[{k}]" for k in range(len(free))], outlist=outlist,
                   outputs=outputs, name=name)
    law = _SampledLaw(side, delay, all(arrays))
    buffer = [(m.name, y) for m in maps for y in m.outputs]
    lagged = range(1, delay + 1)
    full = tuple(side.states) + tuple(f"{n}_{y}_d{j}" for j in lagged for n, y in buffer)
    shorts = tuple(s for m in maps for s in m.states) + tuple(
        f"{y}_d{j}" for j in lagged for _, y in buffer)
    block = None
    if law.arrays:
        block = Block(name, inputs=side.inputs, outputs=side.outputs,
                      update=law.step if full else None, output=law.output, states=full,
                      params=dict(side.params))
    return free, outlist, _Side(name, side.inputs, side.outputs, full, law.step, law.output,
                                dict(side.params), full, shorts, law.arrays, block)


class Signal:
    """A loop input as a function of time, also evaluated on many times at once.

    ``signal(t)`` is its value at ``t`` (a number, or an array of runs);
    ``signal.over(times)`` its values at every entry of `times`, shape
    ``(n_t,)`` plus the value's own shape, without a Python call per time
    where the input is a constant or a table (a user's callable is called per time).
    """

    __slots__ = ("value", "times", "table")

    def __init__(self, value, times=None, table=None):
        self.value, self.times, self.table = value, times, table

    def __call__(self, t):
        if self.table is not None:
            return float(np.interp(t, self.times, self.table))
        if callable(self.value):
            return self.value(t)
        return self.value

    def over(self, times):
        times = np.asarray(times, dtype=float)
        if self.table is not None:
            return np.interp(times, self.times, self.table)
        if callable(self.value):
            return np.array([self.value(t) for t in times], dtype=float)
        value = np.asarray(self.value, dtype=float)
        return np.broadcast_to(value, times.shape + value.shape)


def signal_over(signal, times):
    """The values of a loop input at `times`: its :meth:`Signal.over`, or a call per time."""
    over = getattr(signal, "over", None)
    if over is not None:
        return over(times)
    return np.array([signal(t) for t in np.asarray(times, dtype=float)], dtype=float)


def _schemes(discretization, count):
    """One discretisation (or None) per controller: one for all, or a sequence of `count`."""
    if discretization is None or isinstance(discretization, str):
        return [discretization] * count
    if not isinstance(discretization, (list, tuple)):
        raise TypeError(
            f"discretization must be 'explicit', 'implicit', None, or a list of them, one per "
            f"controller, got {discretization!r} of type {type(discretization).__name__}"
        )
    if len(discretization) != count:
        raise ValueError(
            f"discretization must be 'explicit', 'implicit', None, or a list of them, one per "
            f"controller ({count}), got {discretization!r}"
        )
    return list(discretization)


def _sides(plant, controller, actuator, period, delay, discretization=None):
    """Check and match the parts; return the plant side, the controller side and the wiring."""
    if not isinstance(plant, (ct.InputOutputSystem, Block)):
        raise TypeError(
            f"plant must be a python-control IO system or a Block, got {type(plant).__name__}"
        )
    controllers = as_parts(controller, "controller", required=True)
    actuators = as_parts(actuator, "actuator")
    for argument, system in [("plant", plant)] + list(
            zip(_arguments(actuator, actuators, "actuator"), actuators, strict=True)):
        if isinstance(system, ct.InputOutputSystem) and not ct.isctime(system, strict=True):
            raise ValueError(f"{argument} {system.name!r} must be continuous-time (dt = 0)")
    structure = loop_structure(plant, controllers, actuators)
    side_specs, side_outlist, side = _plant_side(structure, len(actuators))
    ctrl_specs, ctrl_outlist, ctrl = _controller_side(
        structure, controllers, _arguments(controller, controllers, "controller"), period,
        delay, discretization)

    source = dict(structure.connections)
    fed = {}  # 'system.input' -> the loop input that feeds it
    for name, entry in zip(structure.inputs, structure.inplist, strict=True):
        for spec in [entry] if isinstance(entry, str) else entry:
            fed[spec] = name
    side_out = {o: i for i, o in enumerate(side_outlist)}
    ctrl_out = {o: j for j, o in enumerate(ctrl_outlist)}
    first = {}
    for j, spec in enumerate(ctrl_specs):
        first.setdefault(spec.split(".", 1)[1], j)
    wiring = _Wiring(
        drives={i: ctrl_out[source[s]] for i, s in enumerate(side_specs) if s in source},
        measured={j: side_out[source[s]] for j, s in enumerate(ctrl_specs) if s in source},
        side_free={i: fed[s] for i, s in enumerate(side_specs) if s not in source},
        ctrl_free={j: fed[s] for j, s in enumerate(ctrl_specs) if s not in source},
        inputs=tuple(structure.inputs),
        outputs=tuple((True, side_out[o]) if o in side_out else (False, ctrl_out[o])
                      for o in structure.outlist),
        labels=tuple(structure.outputs),
        sample_inputs=tuple(first.items()),
    )
    return side, ctrl, wiring


def _delays(delay, delay_time, period):
    """``(whole samples, fraction of a sample [s])`` of the computation delay.

    `delay` counts whole samples; `delay_time` [s], if given, is split into
    whole samples (the controller side's shift register) and the remainder,
    by which the hold lags the samples (a remainder within 1e-9 of a period
    of 0 or of a whole period is rounded to it).
    """
    delay = _check_delay(delay)
    if delay_time is None:
        return delay, 0.0
    delay_time = check_real("delay_time", delay_time, nonnegative=True)
    if delay:
        raise ValueError(
            f"delay = {delay} samples and delay_time = {delay_time!r} s both given; give "
            "one of them"
        )
    whole = int(np.floor(delay_time / period))
    rest = delay_time - whole * period
    if rest > period * (1 - 1e-9):
        whole, rest = whole + 1, 0.0
    return whole, (0.0 if rest < 1e-9 * period else rest)
