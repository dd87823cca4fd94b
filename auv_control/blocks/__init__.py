"""Building blocks shared by the vehicles and controllers."""

from .._namespace import public_names

# One line per module; the public namespace is the union of their ``__all__``.
_MODULES = ("protocol", "compose", "loop", "trace")

__all__ = public_names(__name__, _MODULES, globals())
