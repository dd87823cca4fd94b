"""Figures: closed-loop responses, loop analysis plots and Monte Carlo plots."""

from .._namespace import public_names

# One line per module; the public namespace is the union of their ``__all__``.
_MODULES = (
    "style",
    "responses",
    "analysis",
    "montecarlo",
    "sampled",
    "remus6dof",
    "compare",
    "mission",
)

__all__ = public_names(__name__, _MODULES, globals())
