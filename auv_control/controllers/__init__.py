"""Controllers: the control laws as array functions and the controller blocks on them.

The paper's sliding-mode law and its SMC / ISMC (``laws``, ``sliding_mode``), the
gain design for a finned vehicle (``gains``), the super-twisting, PID and LQR
baselines, the reference model, and the heading, depth and speed autopilots of
the 6-DOF REMUS (``remus6dof_autopilot``), the sliding-mode and
successive-loop depth autopilots (``depth``) and waypoint guidance (``guidance``).
"""

from .._namespace import public_names

# One line per module; the public namespace is the union of their ``__all__``.
_MODULES = (
    "laws",
    "sliding_mode",
    "gains",
    "super_twisting",
    "pid",
    "lqr",
    "reference",
    "remus6dof_autopilot",
    "depth",
    "guidance",
)

__all__ = public_names(__name__, _MODULES, globals())
