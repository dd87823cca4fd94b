"""Analysis of the loops: operating points and trims, margins, sampled loops, chattering.

Operating points and linearisation (``operating``); loop transfers and
sensitivities (``loops``); margins, Nyquist counting and the loop-at-a-time
margins of a loop with several commands (``stability``); the boundary-layer
study (``boundary_layer``); the straight, level trim of the 6-DOF REMUS and
the trim start of a whole loop (``trim``); the sampled loop, its discrete
linearisation and margins (``sampled``), and its chatter: amplitude, a bound
on the period, a map over periods and boundary layers (``chatter``);
chattering predicted by describing functions (``describing``), checked on a
fixed-step loop with a pure delay (``delayed``).
"""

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
