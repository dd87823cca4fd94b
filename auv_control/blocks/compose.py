"""Composition of blocks by signal name, and the batched right-hand side of a block.

:func:`compose` joins blocks like ``control.interconnect`` into one
:class:`Block`; :func:`batch_derivatives` turns a block into the right-hand
side of ``N`` runs for ``scipy.integrate.solve_ivp``.

The composite's functions are generated as straight-line code, once per
composition; they pickle as the arguments of :func:`compose`, which builds
them again on loading.
"""

from collections.abc import Sequence

import numpy as np

from .._validation import check_name
from .protocol import Block, _labels, block_of

__all__ = ["compose", "batch_derivatives"]


def _qualified(spec, blocks, kind, argument):
    """Resolve ``'block.signal'`` or ``'signal'`` to [(block index, signal index)]."""
    if not isinstance(spec, str):
        raise TypeError(f"{argument} entries must be str like 'block.signal', got {spec!r}")
    names = [b.name for b in blocks]
    if "." in spec:
        block_name, signal = spec.split(".", 1)
        if block_name not in names:
            raise ValueError(f"{argument}: no block named {block_name!r} (blocks {names})")
        i = names.index(block_name)
        labels = getattr(blocks[i], kind)
        if signal not in labels:
            raise ValueError(
                f"{argument}: block {block_name!r} has no {kind[:-1]} {signal!r} (it has {labels})"
            )
        return [(i, labels.index(signal))]
    found = [
        (i, getattr(b, kind).index(spec)) for i, b in enumerate(blocks) if spec in getattr(b, kind)
    ]
    if not found:
        raise ValueError(f"{argument}: no block has the {kind[:-1]} {spec!r}")
    return found


def _parameters(blocks):
    merged, owner = {}, {}
    for block in blocks:
        for key, value in block.params.items():
            if key in owner:
                raise ValueError(
                    f"blocks {owner[key]!r} and {block.name!r} both have the parameter {key!r}; "
                    "one shared python-control parameter would change both. Rename one."
                )
            owner[key] = block.name
            merged[key] = value
    return merged


def compose(
    blocks, connections=None, *, inplist=None, inputs=None, outlist=None, outputs=None,
    name="loop",
):
    """Join blocks into one block by signal name, like ``control.interconnect``.

    Parameters
    ----------
    blocks : sequence of Block or systems built from blocks
        The blocks; their names must differ.
    connections : list of [str, str], optional
        ``[destination, source]`` pairs, ``'block.input'`` and
        ``'block.output'``. Default: every input is connected to the output
        of the same name of another block (python-control's default), except
        the inputs in `inplist`.
    inplist : list of str or of lists of str, optional
        External inputs: each a ``'block.input'`` or a signal name (all block
        inputs of that name), or a list of ``'block.input'`` that one
        external input feeds (as ``interconnect`` takes it). Default: the
        inputs that no connection drives.
    inputs : list of str, optional
        Names of the external inputs; default the signal names of `inplist`.
    outlist : list of str, optional
        Outputs of the composite: ``'block.output'`` or a unique output name.
        Default: every block's outputs.
    outputs : list of str, optional
        Their names; default the signal names of `outlist`.
    name : str, optional
        Name of the composite (default ``'loop'``).

    Returns
    -------
    Block
        States ``'<block>_<state>'`` in the order of `blocks` (as
        ``interconnect`` names them); parameters the union of the blocks'
        parameters. Its :meth:`Block.nlsys` is one fused python-control
        system; :func:`batch_derivatives` integrates a batch of it. When a
        block has a ``check``, the composite's ``check`` calls each such
        block's on its own slice of the state and its own inputs (its
        ``update`` stays pure equations). It pickles when its blocks do.

    Raises
    ------
    TypeError
        If an entry has the wrong type.
    ValueError
        If a name is unknown or repeated, an input is driven twice or by
        nothing, two blocks share a parameter name, or the blocks form an
        algebraic loop (outputs that depend on each other without a state).

    See Also
    --------
    Block, batch_derivatives, closed_loop

    Examples
    --------
    A proportional heading controller on the paper's plant, joined by name:

    >>> import numpy as np
    >>> from auv_control import Block, block_of, compose, steering_plant
    >>> p_ctrl = Block("p", inputs=["psi_d", "psi"], outputs=["tau"],
    ...                output=lambda t, x, u, p: [-p["kp"] * (u[1] - u[0])],
    ...                params={"kp": 10.0})
    >>> loop = compose([block_of(steering_plant()), p_ctrl], inplist=["psi_d", "d"])
    >>> loop.inputs, loop.states
    (('psi_d', 'd'), ('auv_v', 'auv_r', 'auv_psi'))
    """
    if isinstance(blocks, (str, Block)) or not isinstance(blocks, Sequence):
        raise TypeError(f"blocks must be a sequence of Block, got {blocks!r}")
    blocks = [block_of(b, f"blocks[{i}]") for i, b in enumerate(blocks)]
    recipe = _Recipe(blocks, connections, dict(inplist=inplist, inputs=inputs, outlist=outlist,
                                               outputs=outputs, name=name))
    names = _labels("block names", [b.name for b in blocks])
    check_name("name", name)
    params = _parameters(blocks)

    # source[i][j]: where input j of block i comes from: ("u", k) or ("y", i2, j2).
    source = [[None] * len(b.inputs) for b in blocks]
    external = []
    if inplist is not None:
        if isinstance(inplist, str) or not isinstance(inplist, Sequence):
            raise TypeError(f"inplist must be a list of str, got {inplist!r}")
        for k, entry in enumerate(inplist):
            # One external input may feed several block inputs (a list), as in interconnect.
            specs = [entry] if isinstance(entry, str) or not isinstance(entry, Sequence) else entry
            if not specs:
                raise ValueError(f"inplist[{k}] is an empty list; give 'block.input' names")
            for spec in specs:
                for i, j in _qualified(spec, blocks, "inputs", "inplist"):
                    if source[i][j] is not None:
                        signal = f"{names[i]}.{blocks[i].inputs[j]}"
                        raise ValueError(f"inplist: input {signal} given twice")
                    source[i][j] = ("u", k)
            external.append(specs[0].split(".")[-1])
    if connections is None:
        producers = {}
        for i, b in enumerate(blocks):
            for j, out in enumerate(b.outputs):
                producers.setdefault(out, []).append((i, j))
        for i, b in enumerate(blocks):
            for j, signal in enumerate(b.inputs):
                if source[i][j] is not None:
                    continue
                found = [(i2, j2) for i2, j2 in producers.get(signal, []) if i2 != i]
                if len(found) > 1:
                    raise ValueError(
                        f"input {names[i]}.{signal} could come from several outputs "
                        f"({', '.join(names[i2] + '.' + signal for i2, _ in found)}); "
                        "give connections"
                    )
                if found:
                    source[i][j] = ("y",) + found[0]
    else:
        if isinstance(connections, str) or not isinstance(connections, Sequence):
            raise TypeError(
                f"connections must be a list of [destination, source], got {connections!r}"
            )
        for pair in connections:
            if isinstance(pair, str) or not isinstance(pair, Sequence) or len(pair) != 2:
                raise TypeError(f"connections entries must be [destination, source], got {pair!r}")
            if not (isinstance(pair[0], str) and "." in pair[0]):
                raise ValueError(f"connections: destination {pair[0]!r} must be 'block.input'")
            ((i, j),) = _qualified(pair[0], blocks, "inputs", "connections")
            src = _qualified(pair[1], blocks, "outputs", "connections")
            if len(src) != 1:
                raise ValueError(f"connections: output {pair[1]!r} is ambiguous; qualify it")
            if source[i][j] is not None:
                raise ValueError(f"connections: input {pair[0]} is driven twice")
            source[i][j] = ("y",) + src[0]
    if inplist is None:
        for i, b in enumerate(blocks):
            for j, signal in enumerate(b.inputs):
                if source[i][j] is None:
                    if signal not in external:
                        external.append(signal)
                    source[i][j] = ("u", external.index(signal))
    unconnected = [f"{names[i]}.{b.inputs[j]}" for i, b in enumerate(blocks)
                   for j in range(len(b.inputs)) if source[i][j] is None]
    if unconnected:
        raise ValueError(
            f"input(s) {', '.join(unconnected)} are driven by nothing; connect them or "
            "list them in inplist"
        )
    if inputs is None:
        inputs = external
    inputs = _labels("inputs", inputs)
    if len(inputs) != len(external):
        raise ValueError(f"inputs has {len(inputs)} names for {len(external)} external inputs")

    order = _evaluation_order(blocks, source)
    if outlist is None:
        picked = [(i, j) for i, b in enumerate(blocks) for j in range(len(b.outputs))]
        out_names = [blocks[i].outputs[j] for i, j in picked]
    else:
        picked = []
        for spec in outlist:
            found = _qualified(spec, blocks, "outputs", "outlist")
            if len(found) != 1:
                raise ValueError(f"outlist: output {spec!r} is ambiguous; qualify it")
            picked.append(found[0])
        out_names = [spec.split(".")[-1] for spec in outlist]
    outputs = _labels("outputs", out_names if outputs is None else outputs)
    if len(outputs) != len(picked):
        raise ValueError(f"outputs has {len(outputs)} names for {len(picked)} outputs")

    # State slices of each block in the composite state.
    offsets, n = [], 0
    for b in blocks:
        offsets.append((n, n + len(b.states)))
        n += len(b.states)
    with_states = [i for i, b in enumerate(blocks) if b.states]

    functions = _routing(blocks, source, order, offsets, with_states, picked, name)
    update, output, check = (
        None if functions[kind] is None else _Generated(functions[kind], recipe, kind)
        for kind in ("update", "output", "check")
    )
    depends = _input_dependence(blocks, source, order)
    return Block(
        name,
        inputs=inputs,
        outputs=outputs,
        update=update,
        output=output,
        states=[f"{b.name}_{s}" for b in blocks for s in b.states],
        params=params,
        feedthrough=any(depends[i] for i, _ in picked),
        check=check,
        discontinuous=_Switching(blocks) if any(b.discontinuous for b in blocks) else None,
    )


class _Switching:
    """A composite's ``discontinuous``: the first of its blocks that switches, and why."""

    __slots__ = ("blocks",)

    def __init__(self, blocks):
        self.blocks = tuple(blocks)

    def __call__(self, params):
        for block in self.blocks:
            if block.discontinuous is not None:
                own = {key: params.get(key, value) for key, value in block.params.items()}
                reason = block.discontinuous(own)
                if reason:
                    return f"in its part {block.name!r}: {reason}"
        return None

    def __reduce__(self):
        return (_Switching, (self.blocks,))


class _Recipe:
    """The arguments of one :func:`compose` call, to build the composite again (pickling)."""

    def __init__(self, blocks, connections, options):
        self.arguments = (blocks, connections, options)
        self.built = None

    def __reduce__(self):
        return (_Recipe, self.arguments)

    def function(self, kind):
        """The composite's generated `kind` function, composing once per recipe."""
        if self.built is None:
            blocks, connections, options = self.arguments
            self.built = compose(blocks, connections, **options)
        return getattr(self.built, kind)


class _Generated:
    """A function generated by :func:`compose`: called as it is, pickled as its recipe."""

    __slots__ = ("function", "recipe", "kind")

    def __init__(self, function, recipe, kind):
        self.function = function
        self.recipe = recipe
        self.kind = kind

    def __call__(self, t, x, u, p):
        return self.function(t, x, u, p)

    def __repr__(self):
        return f"<{self.kind} of compose {self.recipe.arguments[2]['name']!r}>"

    def __reduce__(self):
        return (_Recipe.function, (self.recipe, self.kind))


def _routing(blocks, source, order, offsets, with_states, picked, name):
    """The composite's ``update``, ``output`` and ``check``: the plan as straight-line code.

    Generated once per composition (no loop over the plan, no look-ups per
    call): each block's output in evaluation order, a block without
    feedthrough given zeros for its inputs (as python-control's first pass),
    then the derivatives of the blocks with states, in the order of `blocks`.
    The check (only if a block has one) computes just the outputs that the
    checked blocks' inputs need, then calls each check on its block's state
    slice and inputs. Returns ``{'update': ..., 'output': ..., 'check': ...}``,
    None where there is nothing to generate.
    """
    namespace = {}
    lines, ready = {}, set()

    def inputs_of(i):
        return "[" + ", ".join(f"u[{s[1]}]" if s[0] == "u" else f"y{s[1]}[{s[2]}]"
                               for s in source[i]) + "]"

    cut = {i: f"x[{offsets[i][0]}:{offsets[i][1]}]" for i in range(len(blocks))}
    for i in order:
        block = blocks[i]
        if block.output is None:  # full-state output: the block's states
            lines[i] = [f"y{i} = {cut[i]}"]
            continue
        namespace[f"out{i}"] = block.output
        if block.feedthrough:
            lines[i] = [f"u{i} = {inputs_of(i)}"]
            ready.add(i)
            argument = f"u{i}"
        else:
            lines[i] = []
            namespace[f"zeros{i}"] = [0.0] * len(block.inputs)
            argument = f"zeros{i}"
        lines[i].append(f"y{i} = out{i}(t, {cut[i]}, {argument}, p)")
    every = [line for i in order for line in lines[i]]
    body = []
    for i in with_states:
        namespace[f"upd{i}"] = blocks[i].update
        argument = f"u{i}" if i in ready else inputs_of(i)
        body.append(f"d{i} = upd{i}(t, {cut[i]}, {argument}, p)")
    if len(with_states) == 1:  # one stateful block: its derivative as it is
        body.append(f"return d{with_states[0]}")
    else:
        body.append("return [" + ", ".join(f"*d{i}" for i in with_states) + "]")
    result = "return [" + ", ".join(f"y{i}[{j}]" for i, j in picked) + "]"
    indent = "\n    "
    source_code = (
        f"def update(t, x, u, p):{indent}{indent.join(every + body)}\n\n"
        f"def output(t, x, u, p):{indent}{indent.join(every + [result])}\n"
    )
    checked = [i for i in with_states if blocks[i].check is not None]
    if checked:
        needed, stack = set(), [s[1] for i in checked for s in source[i] if s[0] == "y"]
        while stack:  # the outputs the checked inputs read, through feedthrough
            k = stack.pop()
            if k not in needed:
                needed.add(k)
                stack.extend(s[1] for s in source[k] if s[0] == "y" and blocks[k].feedthrough)
        calls = []
        for i in checked:
            namespace[f"chk{i}"] = blocks[i].check
            argument = f"u{i}" if i in ready and i in needed else inputs_of(i)
            calls.append(f"chk{i}(t, {cut[i]}, {argument}, p)")
        check_lines = [line for i in order if i in needed for line in lines[i]] + calls
        source_code += f"\ndef check(t, x, u, p):{indent}{indent.join(check_lines)}\n"
    exec(compile(source_code, f"<compose {name}>", "exec"), namespace)  # noqa: S102
    return {
        "update": namespace["update"] if with_states else None,
        "output": namespace["output"],
        "check": namespace.get("check"),
    }


def _evaluation_order(blocks, source):
    """Order in which outputs can be computed: a block with feedthrough after its sources."""
    order, state = [], [0] * len(blocks)  # 0 new, 1 visiting, 2 done

    def visit(i, path):
        if state[i] == 2:
            return
        if state[i] == 1:
            cycle = " -> ".join(blocks[k].name for k in path + [i])
            raise ValueError(f"algebraic loop: {cycle} (outputs depend on each other directly)")
        state[i] = 1
        if blocks[i].feedthrough:
            for s in source[i]:
                if s[0] == "y":
                    visit(s[1], path + [i])
        state[i] = 2
        order.append(i)

    for i in range(len(blocks)):
        visit(i, [])
    return order


def _input_dependence(blocks, source, order):
    depends = [False] * len(blocks)
    for i in order:
        if blocks[i].feedthrough:
            depends[i] = any(s[0] == "u" or depends[s[1]] for s in source[i])
    return depends


def batch_derivatives(block, n_runs, inputs, params):
    """Right-hand side ``f(t, y)`` of ``N`` runs of a block, for ``scipy.integrate.solve_ivp``.

    The state of the batch is one flat vector, state by state:
    ``(x0_1..x0_N, x1_1..x1_N, ...)``.

    Parameters
    ----------
    block : Block
        Usually a loop from :func:`compose`.
    n_runs : int
        Number of runs ``N``.
    inputs : callable
        ``inputs(t)`` returning the block's inputs at time `t`, one entry per
        input (a number or an array of shape ``(N,)``).
    params : Mapping
        Parameter values by name (numbers or arrays of shape ``(N,)``); the
        block's defaults fill the rest.

    Returns
    -------
    callable
        ``f(t, y)`` with ``y`` of shape ``(nx N,)``, returning the same shape.
        It calls the block's ``check`` (when it has one) before its update,
        on the same ``(nx, N)`` states and inputs.

    Raises
    ------
    ValueError
        If `params` names a parameter the block does not have. (``f`` raises
        what the block's check raises, e.g. :class:`ModelRangeError`.)

    Examples
    --------
    >>> import numpy as np
    >>> from auv_control import Block, batch_derivatives
    >>> lag = Block("lag", ["u"], ["y"], states=["y"],
    ...             update=lambda t, x, u, p: [(u[0] - x[0]) / p["T"]], params={"T": 1.0})
    >>> f = batch_derivatives(lag, 2, lambda t: [1.0], {"T": np.array([1.0, 0.5])})
    >>> f(0.0, np.zeros(2))
    array([1., 2.])
    """
    unknown = [k for k in params if k not in block.params]
    if unknown:
        raise ValueError(
            f"{block.name!r} has no parameter(s) {', '.join(map(repr, unknown))} "
            f"(it has {', '.join(map(repr, block.params)) or 'none'})"
        )
    p = {**block.params, **params}
    nx = len(block.states)
    update, check = block.update, block.check

    shape = (nx, n_runs)

    def rhs(t, y):
        x = y.reshape(shape)
        u = inputs(t)
        if check is not None:
            check(t, x, u, p)
        dx = update(t, x, u, p)
        if isinstance(dx, np.ndarray) and dx.shape == shape:
            return dx.reshape(-1)
        out = np.empty(shape)
        for k in range(nx):
            out[k] = dx[k]
        return out.reshape(-1)

    return rhs
