"""Vehicles: their coefficients, equations of motion, plant blocks and actuators.

The paper's steering plane (``parameters``, ``dynamics``, ``plant``), the REMUS 100
steering plane and Prestero's 6-DOF REMUS (``remus*``), and the fin, moment and
propeller actuators (``actuators``), and ocean currents (``current``).
"""

from .._namespace import public_names

# One line per module; the public namespace is the union of their ``__all__``.
_MODULES = (
    "parameters",
    "dynamics",
    "plant",
    "remus_parameters",
    "remus",
    "actuators",
    "remus6dof_parameters",
    "remus6dof",
    "remus6dof_trim",
    "current",
)

__all__ = public_names(__name__, _MODULES, globals())
