"""The signal rule of a loop of many blocks: who drives what, matched by name.

:func:`loop_structure` decides every connection of a loop of one plant, any
number of actuators and any number of controllers (guidance first, then the
autopilots), for :func:`closed_loop` (through ``control.interconnect``) and for
the batch engine (through :func:`compose`); :mod:`.loop` states the rule for
users.
"""

import dataclasses
from collections.abc import Sequence

import control as ct

from .protocol import Block

__all__ = []


def _names(system):
    """(name, inputs, outputs, params) of an IO system or a Block."""
    if isinstance(system, Block):
        return system.name, list(system.inputs), list(system.outputs), dict(system.params)
    return system.name, system.input_labels, system.output_labels, dict(system.params)


def _listing(labels):
    return ", ".join(map(repr, labels)) or "none"


def _feedthrough(system, role):
    """Whether the outputs of `system` may depend on its inputs directly.

    A block says so; a python-control state-space system has it when ``D`` is
    not zero; any other system is taken to have it, except a plant (whose
    outputs are, in every plant of this package and of python-control's
    examples, functions of its state).
    """
    block = system if isinstance(system, Block) else getattr(system, "block", None)
    if isinstance(block, Block):
        return block.feedthrough
    if isinstance(system, ct.StateSpace):
        return bool(abs(system.D).max(initial=0.0) > 0)
    return role != "plant"


def as_parts(value, argument, *, required=False):
    """A list of systems from one system, a sequence of them, or None (unless `required`)."""
    if value is None and not required:
        return []
    if isinstance(value, (Block, ct.InputOutputSystem)):
        return [value]
    if isinstance(value, str) or not isinstance(value, Sequence):
        raise TypeError(
            f"{argument} must be a python-control IO system, a Block, or a sequence of them; "
            f"got {type(value).__name__}"
        )
    for i, system in enumerate(value):
        if not isinstance(system, (Block, ct.InputOutputSystem)):
            raise TypeError(
                f"{argument}[{i}] must be a python-control IO system or a Block, "
                f"got {type(system).__name__}"
            )
    if required and not value:
        raise ValueError(f"{argument} is empty; give at least one system")
    return list(value)


@dataclasses.dataclass(frozen=True)
class LoopStructure:
    """The connections of a loop, as ``interconnect`` and :func:`compose` take them.

    ``commands`` lists, for every plant input that the loop drives, the triple
    ``(plant input, 'system.output' of the controller that drives it,
    'actuator.input' it drives, or None)``, in the order of the plant's
    inputs; ``command`` and ``command_source`` are the first of them (the
    single-command loops of the paper have one).
    """

    systems: list
    connections: list
    inplist: list
    inputs: list
    outlist: list
    outputs: list
    commands: tuple
    plant: str
    actuators: tuple
    controllers: tuple

    @property
    def command(self):
        """The first plant input the loop drives (``'tau'`` for the paper's loop)."""
        return self.commands[0][0]

    @property
    def command_source(self):
        """``'controller.output'`` that drives :attr:`command`."""
        return self.commands[0][1]

    def output_of(self, source):
        """The loop output's name of ``'system.output'`` `source`."""
        return self.outputs[self.outlist.index(source)]


def loop_structure(plant, controllers, actuators=None):
    """Match a plant, its actuators and its controllers by signal name.

    Parameters
    ----------
    plant : control.InputOutputSystem or Block
        The plant.
    controllers : system, Block or sequence of them
        The controllers, guidance first.
    actuators : system, Block or sequence of them, optional
        Each with one input (its command) and one output (a plant input).

    Returns
    -------
    LoopStructure

    Raises
    ------
    TypeError
        If a part is not a system or a Block.
    ValueError
        If two parts share a name or a parameter, an actuator is not one input
        to one plant input, a signal is driven twice, a ``*_c`` command drives
        nothing, no controller drives the plant, or the controllers form an
        algebraic loop; every message names the signal.
    """
    controllers = as_parts(controllers, "controllers", required=True)
    actuators = as_parts(actuators, "actuators")
    parts = ([("plant", plant)] + [("actuator", a) for a in actuators]
             + [("controller", c) for c in controllers])
    roles, owner = {}, {}
    for role, system in parts:
        name, _, _, params = _names(system)
        if name in roles:
            raise ValueError(
                f"{roles[name]} and {role} share the name {name!r}; give one another name"
            )
        roles[name] = role
        for key in params:
            if key in owner:
                raise ValueError(
                    f"{owner[key]} and {role} both have the parameter {key!r}; python-control "
                    "shares one parameter dict across a loop, so a value given for one would "
                    "change both. Rename one."
                )
            owner[key] = role
    pname, p_in, p_out, _ = _names(plant)
    sources = {}  # 'system.input' -> ['system.output', ...]

    def drive(destination, source):
        sources.setdefault(destination, []).append(source)

    # Actuators: one command in, one plant input out.
    actuated = {}  # plant input -> (actuator name, its input)
    for actuator in actuators:
        aname, a_in, a_out, _ = _names(actuator)
        if len(a_in) != 1 or len(a_out) != 1 or a_out[0] not in p_in:
            raise ValueError(
                f"actuator {aname!r} must have one input (the command) and one output that "
                f"is an input of plant {pname!r} ({_listing(p_in)}); it has inputs "
                f"{_listing(a_in)} and outputs {_listing(a_out)}"
            )
        if a_out[0] in actuated:
            raise ValueError(
                f"plant input {pname}.{a_out[0]} is driven twice, by actuators "
                f"{actuated[a_out[0]][0]!r} and {aname!r}"
            )
        actuated[a_out[0]] = (aname, a_in[0])
        drive(f"{pname}.{a_out[0]}", f"{aname}.{a_out[0]}")

    # Controller outputs: plant inputs, actuators' commands, other controllers' inputs.
    names = [_names(c) for c in controllers]
    idle = []
    for cname, _, c_out, _ in names:
        driven_any = False
        for y in c_out:
            targets = []
            for u in p_in:
                if u in actuated:
                    aname, a_in = actuated[u]
                    if y in (a_in, u, f"{u}_c"):
                        targets.append(f"{aname}.{a_in}")
                elif y in (u, f"{u}_c"):
                    targets.append(f"{pname}.{u}")
            # The name of an actuated plant input is the actuator's output: a controller
            # output of that name commands the actuator, and a controller that reads the
            # name measures what the actuator delivers, not the command.
            if y not in actuated:
                targets += [f"{other}.{y}" for other, o_in, _, _ in names
                            if other != cname and y in o_in]
            for target in targets:
                drive(target, f"{cname}.{y}")
            driven_any = driven_any or bool(targets)
            if not targets and y.endswith("_c"):
                raise ValueError(
                    f"command {cname}.{y} drives nothing: no plant input {y[:-2]!r} of plant "
                    f"{pname!r} ({_listing(p_in)}) and no actuator takes it"
                )
        if not driven_any:
            idle.append((cname, c_out))
    # Controller inputs not fed by another controller: measurements, or loop inputs.
    a_outputs = {u: aname for u, (aname, _) in actuated.items()}
    for cname, c_in, _, _ in names:
        for u in c_in:  # (also when a controller drives it: then it is driven twice)
            if u in p_out:
                drive(f"{cname}.{u}", f"{pname}.{u}")
            elif u in a_outputs and f"{cname}.{u}" not in sources:
                drive(f"{cname}.{u}", f"{a_outputs[u]}.{u}")
    for destination, found in sources.items():
        if len(found) > 1:
            raise ValueError(
                f"signal {destination} is driven twice, by {' and '.join(found)}; rename "
                "one of them"
            )
    commands = []
    for u in p_in:
        source = sources.get(f"{pname}.{u}")
        if source is None:
            continue
        if u in actuated:
            aname, a_in = actuated[u]
            upstream = sources.get(f"{aname}.{a_in}")
            if upstream is not None:
                commands.append((u, upstream[0], f"{aname}.{a_in}"))
        else:
            commands.append((u, source[0], None))
    if not commands:
        wanted = [f"'{u}' (or '{u}_c')" for u in p_in if u not in actuated] + [
            f"'{u}' (or '{u}_c', '{a_in}', for actuator {aname!r})"
            for u, (aname, a_in) in actuated.items()]
        who = (f"controller {names[0][0]!r} lacks" if len(names) == 1
               else f"none of the controllers {_listing([n[0] for n in names])} has")
        raise ValueError(
            f"no controller drives plant {pname!r}: {who} the output(s) "
            f"{' or '.join(wanted)} (outputs "
            f"{_listing([y for n in names for y in n[2]])})"
        )
    if idle:
        cname, c_out = idle[0]
        raise ValueError(
            f"controller {cname!r} drives nothing: none of its outputs ({_listing(c_out)}) is "
            f"an input of plant {pname!r} ({_listing(p_in)}), an actuator's command or "
            "another controller's input"
        )
    _check_algebraic(parts, sources)

    # Loop inputs: what nothing drives. The first controller input (the reference,
    # psi_d for the paper's loop) first, then the plant's, the actuators', the rest.
    free = {"controller": [], "plant": [], "actuator": []}
    for role, system in parts:
        name, inputs, _, _ = _names(system)
        free[role] += [(name, u) for u in inputs if f"{name}.{u}" not in sources]
    ordered = free["controller"][:1] + free["plant"] + free["actuator"] + free["controller"][1:]
    inputs, inplist = [], []
    for name, u in ordered:
        if u in inputs:  # one loop input feeds every part that reads it
            k = inputs.index(u)
            inplist[k] = ([inplist[k]] if isinstance(inplist[k], str) else inplist[k]) + [
                f"{name}.{u}"]
        else:
            inputs.append(u)
            inplist.append(f"{name}.{u}")

    # Loop outputs: the plant's (last first: psi, r, v), the actuators', the controllers'.
    outlist = [f"{pname}.{y}" for y in p_out[::-1]]
    outputs = list(p_out[::-1])
    for actuator in actuators:
        aname, _, a_out, _ = _names(actuator)
        outlist.append(f"{aname}.{a_out[0]}")
        outputs.append(a_out[0] if a_out[0] not in outputs else f"{aname}_{a_out[0]}")
    physical = set(outputs)
    for cname, _, c_out, _ in names:
        for y in c_out:
            outlist.append(f"{cname}.{y}")
            if y not in outputs:
                outputs.append(y)
            elif y in physical and f"{y}_c" not in outputs:  # the command beside the fin
                outputs.append(f"{y}_c")
            else:
                outputs.append(f"{cname}_{y}")
    connections = [[destination, found[0]] for destination, found in sources.items()]
    return LoopStructure(
        [s for _, s in parts], connections, inplist, inputs, outlist, outputs, tuple(commands),
        pname, tuple(_names(a)[0] for a in actuators), tuple(n[0] for n in names),
    )


def _check_algebraic(parts, sources):
    """Raise ValueError naming the cycle if outputs depend on each other without a state."""
    direct = {}
    for role, system in parts:
        name = _names(system)[0]
        direct[name] = _feedthrough(system, role)
    feeds = {}
    for destination, found in sources.items():
        target = destination.split(".", 1)[0]
        if direct[target]:
            feeds.setdefault(target, set()).add(found[0].split(".", 1)[0])
    state = {}

    def visit(name, path):
        if state.get(name) == 2:
            return
        if state.get(name) == 1:
            cycle = path[path.index(name):] + [name]
            raise ValueError(
                f"algebraic loop: {' -> '.join(cycle[::-1])} (outputs depend on each other "
                "directly, with no state between them)"
            )
        state[name] = 1
        for upstream in sorted(feeds.get(name, ())):
            visit(upstream, path + [name])
        state[name] = 2

    for name in direct:
        visit(name, [])
