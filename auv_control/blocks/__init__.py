"""Blocks: the protocol (a block written once as array equations), their composition by
signal name, the rule of a loop of many blocks, and the tracer to straight-line code."""

from .._namespace import public_names

# One line per module; the public namespace is the union of their ``__all__``.
_MODULES = ("protocol", "compose", "loop_rule", "loop", "trace")

__all__ = public_names(__name__, _MODULES, globals())
