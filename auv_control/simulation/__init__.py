"""Simulation of closed loops: one run with python-control, or a batch of runs."""

from .._namespace import public_names

# One line per module; the public namespace is the union of their ``__all__``.
_MODULES = (
    "response",
    "kernel",
    "batch",
    "sampled",
    "hybrid",
    "sampled_batch",
)

__all__ = public_names(__name__, _MODULES, globals())
