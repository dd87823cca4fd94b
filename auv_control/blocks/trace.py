r"""A block's equations traced to straight-line scalar code, for a compiled kernel.

A :class:`Block`'s functions are written once, with numpy operations on
``x[i]``, ``u[j]`` and ``params[name]``. :func:`trace_block` calls them once
on symbols instead of numbers; every operation a symbol takes part in
(arithmetic, comparisons, numpy ufuncs such as ``np.tanh`` or ``np.minimum``,
and ``np.clip``, ``np.where``, ``np.stack``) is recorded in an expression
graph, with common subexpressions merged. The graph is written out as the
source of a plain Python function on floats, ``f(t, x, u, p, out)``, that a
compiler such as numba turns into machine code; the equations themselves are
not written again anywhere.

Only ``update`` and ``output`` are traced: a block's ``check`` (its range
checks, which may branch on values) is not, and the compiled engine calls it
on the numbers after a run.

What cannot be traced is refused with :class:`TraceError`, naming the reason:
Python control flow on a value (``if x[0] > 0:``, ``float(x[0])``,
``math.sin``), numpy functions outside the recorded set, reductions. A
batched simulator then falls back to the block's numpy equations, which
serve every block.
"""

import numbers

import numpy as np

__all__ = ["TraceError", "trace_block", "TracedBlock"]


class TraceError(TypeError):
    """A block's equations cannot be traced to scalar code.

    Raised by :func:`trace_block` (and by a symbol used where a number is
    needed); the message names the block and the operation.

    Examples
    --------
    >>> from auv_control import Block, TraceError, trace_block
    >>> relay = Block("relay", ["e"], ["u"],
    ...               output=lambda t, x, u, p: [1.0 if u[0] > 0 else -1.0])
    >>> try:
    ...     trace_block(relay)
    ... except TraceError as err:
    ...     print(str(err)[:60])
    block 'relay' cannot be compiled: Python control flow on a s
    """


#: numpy ufuncs with one argument, emitted as ``np.<name>(a)``.
_UNARY = {
    "negative", "positive", "absolute", "fabs", "sin", "cos", "tan", "arcsin", "arccos",
    "arctan", "sinh", "cosh", "tanh", "arcsinh", "arccosh", "arctanh", "exp", "exp2", "expm1",
    "log", "log2", "log10", "log1p", "sqrt", "cbrt", "square", "floor", "ceil", "trunc",
    "rint", "sign", "reciprocal", "logical_not", "isfinite", "isnan", "isinf", "deg2rad",
    "rad2deg", "degrees", "radians",
}
#: numpy ufuncs with two arguments, emitted as ``np.<name>(a, b)``.
_BINARY = {
    "minimum", "maximum", "fmin", "fmax", "arctan2", "hypot", "copysign", "fmod",
    "remainder", "logical_and", "logical_or", "logical_xor", "heaviside",
}
#: numpy ufuncs that are Python operators.
_OPERATORS = {
    "add": "+", "subtract": "-", "multiply": "*", "divide": "/", "true_divide": "/",
    "less": "<", "less_equal": "<=", "greater": ">", "greater_equal": ">=", "equal": "==",
    "not_equal": "!=", "bitwise_and": "&", "bitwise_or": "|",
}


class _Graph:
    """Nodes ``(op, args)`` in creation order; identical nodes are merged."""

    def __init__(self, block_name):
        self.block_name = block_name
        self.nodes = []
        self.index = {}

    def node(self, op, *args):
        key = (op, args)
        found = self.index.get(key)
        if found is None:
            found = self.index[key] = len(self.nodes)
            self.nodes.append(key)
        return _Symbol(self, found)

    def const(self, value):
        value = bool(value) if isinstance(value, (bool, np.bool_)) else float(value)
        return self.node("const", value, repr(value))  # repr: 1.0 and True, 0.0 and -0.0 differ

    def lift(self, value, what):
        """A symbol for `value`: a symbol of this graph, or a real number."""
        if isinstance(value, np.ndarray) and value.ndim == 0:
            value = value[()]  # a 0-d array: of a number, or of a symbol (object dtype)
        if isinstance(value, _Symbol):
            return value
        if isinstance(value, (numbers.Real, np.bool_)):
            return self.const(value)
        self.fail(f"{what} of a {type(value).__name__} ({value!r:.60})")

    def fail(self, reason):
        raise TraceError(f"block {self.block_name!r} cannot be compiled: {reason}")


class _Symbol:
    """A traced value: numpy and Python operators on it record graph nodes."""

    __slots__ = ("graph", "id")
    __array_priority__ = 1000
    ndim = 0
    shape = ()

    def __init__(self, graph, id_):
        self.graph = graph
        self.id = id_

    # Arithmetic and comparisons, as numpy's scalar semantics.
    def _binary(self, op, other, reflected=False):
        other = self.graph.lift(other, f"operator {op}")
        a, b = (other, self) if reflected else (self, other)
        return self.graph.node(op, a.id, b.id)

    def __add__(self, o): return self._binary("+", o)  # noqa: E704
    def __radd__(self, o): return self._binary("+", o, True)  # noqa: E704
    def __sub__(self, o): return self._binary("-", o)  # noqa: E704
    def __rsub__(self, o): return self._binary("-", o, True)  # noqa: E704
    def __mul__(self, o): return self._binary("*", o)  # noqa: E704
    def __rmul__(self, o): return self._binary("*", o, True)  # noqa: E704
    def __truediv__(self, o): return self._binary("/", o)  # noqa: E704
    def __rtruediv__(self, o): return self._binary("/", o, True)  # noqa: E704
    def __pow__(self, o): return self._binary("**", o)  # noqa: E704
    def __rpow__(self, o): return self._binary("**", o, True)  # noqa: E704
    def __lt__(self, o): return self._binary("<", o)  # noqa: E704
    def __le__(self, o): return self._binary("<=", o)  # noqa: E704
    def __gt__(self, o): return self._binary(">", o)  # noqa: E704
    def __ge__(self, o): return self._binary(">=", o)  # noqa: E704
    def __eq__(self, o): return self._binary("==", o)  # noqa: E704
    def __ne__(self, o): return self._binary("!=", o)  # noqa: E704
    def __and__(self, o): return self._binary("&", o)  # noqa: E704
    def __rand__(self, o): return self._binary("&", o, True)  # noqa: E704
    def __or__(self, o): return self._binary("|", o)  # noqa: E704
    def __ror__(self, o): return self._binary("|", o, True)  # noqa: E704
    def __neg__(self): return self.graph.node("negative", self.id)  # noqa: E704
    def __pos__(self): return self  # noqa: E704
    def __abs__(self): return self.graph.node("absolute", self.id)  # noqa: E704
    def __invert__(self): return self.graph.node("logical_not", self.id)  # noqa: E704

    __hash__ = None

    def _control_flow(self, *args):
        self.graph.fail(
            "Python control flow on a signal (bool() of a traced value); "
            "write it with np.where or np.sign"
        )

    __bool__ = _control_flow

    def _scalar(self, *args):
        self.graph.fail(
            "a traced value converted to a Python number (float(), int(), math.*); "
            "use numpy functions"
        )

    __float__ = __int__ = __index__ = __complex__ = _scalar

    def __array_ufunc__(self, ufunc, method, *inputs, **kwargs):
        name = ufunc.__name__
        if method != "__call__" or kwargs:
            self.graph.fail(f"np.{name}.{method} with {sorted(kwargs)}")
        if name == "power" and len(inputs) == 2:
            return self.graph.lift(inputs[0], "np.power") ** inputs[1]
        args = [self.graph.lift(a, f"np.{name}") for a in inputs]
        if name in _OPERATORS:
            return self.graph.node(_OPERATORS[name], args[0].id, args[1].id)
        if (name in _UNARY and len(args) == 1) or (name in _BINARY and len(args) == 2):
            return self.graph.node(name, *(a.id for a in args))
        self.graph.fail(f"the numpy ufunc np.{name} is not among the traced ones")

    def __array_function__(self, func, types, args, kwargs):
        handler = _FUNCTIONS.get(func.__name__)
        if handler is None:
            self.graph.fail(f"np.{func.__name__} is not among the traced numpy functions")
        return handler(self.graph, *args, **kwargs)


def _clip(graph, a, a_min=None, a_max=None, **kwargs):
    if kwargs:
        graph.fail(f"np.clip with {sorted(kwargs)}")
    out = graph.lift(a, "np.clip")
    if a_min is not None:
        out = graph.node("maximum", out.id, graph.lift(a_min, "np.clip").id)
    if a_max is not None:
        out = graph.node("minimum", out.id, graph.lift(a_max, "np.clip").id)
    return out


def _where(graph, condition, a, b):
    c, a, b = (graph.lift(v, "np.where") for v in (condition, a, b))
    return graph.node("where", c.id, a.id, b.id)


def _listed(graph, arrays, *args, **kwargs):
    if args or kwargs.get("axis", 0) != 0:
        graph.fail("np.stack along an axis other than 0")
    return [graph.lift(v, "np.stack") for v in arrays]


_FUNCTIONS = {
    "clip": _clip,
    "where": _where,
    "ndim": lambda graph, a: 0,
    "shape": lambda graph, a: (),
    "stack": _listed,
    "broadcast_arrays": lambda graph, *arrays, **kw: list(arrays),
    "broadcast_to": lambda graph, a, shape, **kw: graph.lift(a, "np.broadcast_to"),
    "zeros_like": lambda graph, a, *args, **kw: graph.const(0.0),
    "ones_like": lambda graph, a, *args, **kw: graph.const(1.0),
    "full_like": lambda graph, a, fill_value, *args, **kw: graph.lift(fill_value, "np.full_like"),
    "copy": lambda graph, a, *args, **kw: graph.lift(a, "np.copy"),
    "real": lambda graph, a: graph.lift(a, "np.real"),
}


def _entries(graph, values, count, what):
    """The returned entries of a block function, as symbols; `count` of them."""
    if isinstance(values, np.ndarray):
        values = list(values.reshape(-1)) if values.ndim else [values[()]]
    try:
        values = list(values)
    except TypeError:
        graph.fail(f"{what} returned {type(values).__name__}, not a sequence")
    if len(values) != count:
        graph.fail(f"{what} returned {len(values)} entries for {count}")
    return [graph.lift(v, what) for v in values]


def _expression(op, args, names):
    if op == "const":
        value = args[0]
        if isinstance(value, bool) or np.isfinite(value):
            return repr(value)
        return "np.nan" if np.isnan(value) else ("np.inf" if value > 0 else "-np.inf")
    if op in ("x", "u", "p"):
        return f"{op}[{args[0]}]"
    if op == "t":
        return "t"
    a = [names[k] for k in args]
    if op == "**":
        return f"({a[0]} ** {a[1]})"
    if op == "where":
        return f"({a[1]} if {a[0]} else {a[2]})"
    if op in _UNARY or op in _BINARY:
        return f"np.{op}({', '.join(a)})"
    return f"({a[0]} {op} {a[1]})"


class TracedBlock:
    """A block's equations as straight-line scalar code (see :func:`trace_block`).

    Parameters
    ----------
    name : str
        The block's name.
    params : tuple of str
        The parameter names, in the order of the vector ``p`` of the code.
    source : str
        Python source of two functions on floats, ``update(t, x, u, p, out)``
        (absent for a block without states) and ``output(t, x, u, p, out)``,
        which write the state derivative and the outputs into ``out``. It
        uses only ``np.<ufunc>`` calls on numbers, so numba compiles it as it
        is, and plain Python runs it too.
    n_states, n_inputs, n_outputs : int
        Sizes of ``x``, ``u`` and the outputs.

    Examples
    --------
    >>> from auv_control import Block, trace_block
    >>> lag = Block("lag", ["u"], ["y"], states=["y"],
    ...             update=lambda t, x, u, p: [(u[0] - x[0]) / p["T"]], params={"T": 0.5})
    >>> print(trace_block(lag).source)  # doctest: +NORMALIZE_WHITESPACE
    def update(t, x, u, p, out):
        n0 = x[0]
        n1 = u[0]
        n2 = p[0]
        n3 = (n1 - n0)
        n4 = (n3 / n2)
        out[0] = n4
    <BLANKLINE>
    def output(t, x, u, p, out):
        n0 = x[0]
        out[0] = n0
    """

    def __init__(self, name, params, source, n_states, n_inputs, n_outputs):
        self.name = name
        self.params = params
        self.source = source
        self.n_states = n_states
        self.n_inputs = n_inputs
        self.n_outputs = n_outputs

    def functions(self):
        """The two functions of :attr:`source`, run as plain Python (for checks).

        Returns
        -------
        dict
            ``{'update': f, 'output': g}`` (``update`` only for a block with
            states), each ``f(t, x, u, p, out)`` on 1-D arrays.

        Examples
        --------
        >>> import numpy as np
        >>> from auv_control import Block, trace_block
        >>> gain = Block("k", ["e"], ["u"], output=lambda t, x, u, p: [-p["k"] * u[0]],
        ...              params={"k": 2.0})
        >>> out = np.empty(1)
        >>> trace_block(gain).functions()["output"](0.0, np.empty(0), np.array([0.5]),
        ...                                         np.array([2.0]), out)
        >>> out
        array([-1.])
        """
        namespace = {"np": np}
        exec(compile(self.source, f"<traced {self.name}>", "exec"), namespace)  # noqa: S102
        return {k: namespace[k] for k in ("update", "output") if k in namespace}


def _function(name, graph, results):
    """Source of ``name(t, x, u, p, out)`` computing the nodes `results` need."""
    needed, stack = set(), [r.id for r in results]
    while stack:
        k = stack.pop()
        if k in needed:
            continue
        needed.add(k)
        op, args = graph.nodes[k]
        if op not in ("const", "x", "u", "p", "t"):
            stack.extend(args)
    names, lines = {}, []
    for k in sorted(needed):
        op, args = graph.nodes[k]
        if op == "const":
            names[k] = _expression(op, args, names)
            continue
        names[k] = f"n{len(lines)}"
        lines.append(f"    {names[k]} = {_expression(op, args, names)}")
    lines += [f"    out[{i}] = {names[r.id]}" for i, r in enumerate(results)]
    return f"def {name}(t, x, u, p, out):\n" + "\n".join(lines) + "\n"


def trace_block(block):
    """Trace a block's equations to straight-line scalar code.

    Parameters
    ----------
    block : Block
        Any block, usually a loop from :func:`compose`.

    Returns
    -------
    TracedBlock
        The source of ``update`` and ``output`` on floats, with the
        parameters as a vector in the order of ``block.params``; the block's
        ``check``, if any, is not traced.

    Raises
    ------
    TraceError
        If the equations do something that cannot be recorded (see the
        module's description), or raise on a traced value; the message names
        the block and the reason.

    Examples
    --------
    >>> from auv_control import block_of, closed_loop, smc_controller, steering_plant
    >>> loop = block_of(closed_loop(steering_plant(), smc_controller()))
    >>> traced = trace_block(loop)
    >>> traced.n_states, traced.n_inputs, traced.params[:3]
    (3, 2, ('m', 'I_z', 'X_udot'))
    """
    graph = _Graph(block.name)
    t = graph.node("t")
    x = [graph.node("x", i) for i in range(len(block.states))]
    u = [graph.node("u", j) for j in range(len(block.inputs))]
    names = tuple(block.params)
    p = {name: graph.node("p", k) for k, name in enumerate(names)}
    parts = []
    try:
        with np.errstate(all="ignore"):
            if block.states:
                dx = _entries(graph, block.update(t, x, u, p), len(block.states), "update")
                parts.append(_function("update", graph, dx))
            y = _entries(graph, block.outputs_of(t, x, u, p), len(block.outputs), "output")
            parts.append(_function("output", graph, y))
    except TraceError:
        raise
    except Exception as exc:  # the equations did something to a symbol it cannot do
        graph.fail(f"{type(exc).__name__} on a traced value: {exc}")
    return TracedBlock(block.name, names, "\n".join(parts), len(block.states),
                       len(block.inputs), len(block.outputs))
