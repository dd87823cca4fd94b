"""The studies: the paper's, the REMUS 100 steering and 6-DOF ones, the controller comparison.

The paper's study: its metrics and scenarios (``metrics``, ``scenario``), the
worst corner of the ±20 % box (``worst_case``), its figures (``figures``), the
reproduction and its report (``reproduce``) and the Monte Carlo study
(``montecarlo``). The REMUS 100 heading steps through a real rudder
(``remus``); whether that design holds on the 6-DOF vehicle (``remus6dof``,
its numbers in ``remus6dof_metrics``); every heading controller on the same
scenarios (``compare``). A mission: waypoint guidance and three autopilots on the
6-DOF (``mission``, its numbers in ``mission_metrics``). The files a study writes (``output``).
"""

from .._namespace import public_names

# One line per module; the public namespace is the union of their ``__all__``.
_MODULES = (
    "metrics",
    "worst_case",
    "scenario",
    "output",
    "figures",
    "reproduce",
    "montecarlo",
    "remus",
    "remus6dof",
    "remus6dof_metrics",
    "compare",
    "mission",
    "mission_metrics",
)

__all__ = public_names(__name__, _MODULES, globals())
