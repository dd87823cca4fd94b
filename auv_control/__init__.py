"""
auv_control: sliding-mode heading control of an AUV, on python-control
======================================================================

The steering plane of an autonomous underwater vehicle (sway velocity ``v``,
yaw rate ``r``, heading ``psi``, yaw moment ``tau``) after Mudassir & Memon
(2020), as python-control IO systems, with the paper's errata corrected.

Parameters
----------
.. autosummary::

   SteeringParameters

Equations of motion
-------------------
.. autosummary::

   steering_derivatives
   sway_force
   yaw_moment
   sway_inertia
   yaw_inertia

Control laws
------------
.. autosummary::

   sliding_mode_law
   heading_error

IO systems
----------
.. autosummary::

   steering_plant
   smc_controller
   ismc_controller
   closed_loop

Simulation
----------
.. autosummary::

   simulate
   SimulationError
"""

from . import (
    _closed_loop,
    _controllers,
    _dynamics,
    _laws,
    _parameters,
    _plant,
    _simulation,
)
from ._closed_loop import *  # noqa: F403
from ._controllers import *  # noqa: F403
from ._dynamics import *  # noqa: F403
from ._laws import *  # noqa: F403
from ._parameters import *  # noqa: F403
from ._plant import *  # noqa: F403
from ._simulation import *  # noqa: F403

__version__ = "0.1.0"

__all__ = [
    name
    for module in (
        _parameters,
        _dynamics,
        _laws,
        _plant,
        _controllers,
        _closed_loop,
        _simulation,
    )
    for name in module.__all__
]
