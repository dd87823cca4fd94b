"""Linear analysis of the heading loop: operating points, loops, margins, studies."""

from .._namespace import public_names

# One line per module; the public namespace is the union of their ``__all__``.
_MODULES = (
    "operating",
    "loops",
    "stability",
    "boundary_layer",
    "delayed",
    "describing",
    "sampled",
    "chatter",
    "trim",
)

__all__ = public_names(__name__, _MODULES, globals())
