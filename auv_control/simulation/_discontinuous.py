"""The one refusal of a switching block in a continuously integrated loop (private).

:func:`simulate`, :func:`simulate_batch` and :func:`monte_carlo` integrate a
loop with an adaptive Runge-Kutta pair. A block whose output switches
discontinuously (the super-twisting's ``z' = -k2 sgn S``, the relay of a
sliding-mode law with ``eps = 0``) makes its error estimate collapse the step
at every sign change: once sliding, the steps shrink to ~1e-7 s and a run of
seconds does not end in minutes, silently. ``max_step`` bounds the largest
step, not the smallest, so it does not help. Such a block says so through its
``Block.discontinuous(params)``; this module finds the blocks of a loop (a
:func:`closed_loop` or a hand-built ``interconnect``, a :func:`compose`, or
the batch engine's parts) and refuses the run before any integration, naming
the block, the reason and the sampled remedy (DESIGN.md §9).
"""

import control as ct

from ..blocks.protocol import Block

__all__: list[str] = []

#: Why a continuous run of such a block is refused.
WHY = ("an adaptive solver's step collapses at every sign change of it (to ~1e-7 s once "
       "sliding), so the run would not finish; max_step does not help (it bounds the "
       "largest step, not the smallest)")

#: The sampled remedy, by the function that refuses.
REMEDIES = {
    "simulate": (
        "simulate the controller as it runs, sampled: simulate_sampled(plant, controller, "
        "T, period=0.001, discretization='implicit') (the switching value from the "
        "predicted sliding variable: no numerical chattering; 'explicit' samples and holds "
        "the law as it is)"
    ),
    "simulate_batch": (
        "simulate the controller as it runs, sampled: simulate_batch(..., period=0.001) "
        "(sampled and held, explicit), or, for no numerical chattering, "
        "simulate_sampled_batch(plant, controller, T, period=0.001, "
        "discretization='implicit')"
    ),
    "monte_carlo": (
        "simulate the controller as it runs, sampled: monte_carlo(..., period=0.001) (its "
        "command held between the samples)"
    ),
}

def _named_blocks(part, name=None):
    """``(system name, Block)`` of every block inside `part`, depth first."""
    if isinstance(part, ct.InterconnectedSystem):
        for sub in part.syslist:  # python-control's subsystems, each with its .block
            yield from _named_blocks(sub)
        return
    if isinstance(part, ct.InputOutputSystem):
        block = getattr(part, "block", None)
        if isinstance(block, Block):
            yield from _named_blocks(block, part.name)
        return
    if not isinstance(part, Block):
        return
    yield (part.name if name is None else name), part  # a compose() asks its own parts


def refuse_discontinuous(parts, params, caller, what):
    """Raise ValueError if a block of `parts` switches discontinuously under `params`.

    Parameters
    ----------
    parts : sequence of Block or control.InputOutputSystem
        The loop, or its parts; every block inside them is asked.
    params : Mapping
        The run's parameter values by name (numbers, or arrays of runs): each
        block gets its own parameters, updated with these where the names match.
    caller : str
        The refusing function, a key of :data:`REMEDIES`.
    what : str
        What it refuses, for the message (``"system 'auv_loop'"``).
    """
    for name, block in (pair for part in parts for pair in _named_blocks(part)):
        if block.discontinuous is None:
            continue
        own = {key: params.get(key, value) for key, value in block.params.items()}
        reason = block.discontinuous(own)
        if reason:
            raise ValueError(
                f"{caller} refuses {what}: its block {name!r} switches discontinuously "
                f"({reason}), and in a continuous simulation {WHY}; "
                f"{REMEDIES[caller]}"
            )


def refuse_batch(plant_side, controllers, params, caller, period, what="the loop"):
    """:func:`refuse_discontinuous` for the batch engine's parts.

    With a `period` the loop is the sampled one of :func:`simulate_sampled`:
    the controllers run at the samples, and the plant side is integrated
    between them under held commands, so nothing is refused there (as
    :func:`simulate_sampled` refuses nothing).
    """
    if period is None:
        refuse_discontinuous([*plant_side, *controllers], params, caller, what)
