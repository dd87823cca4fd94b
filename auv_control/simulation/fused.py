"""One run of a loop of blocks through its fused right-hand side (``input_output_response``).

``control.input_output_response`` on an ``InterconnectedSystem`` evaluates each
subsystem's output function in a Python loop several times per right-hand-side
call, then the outputs one time point at a time. When every part of a loop is a
:class:`Block` (as :func:`closed_loop` builds it from this package's systems),
the loop carries the same loop composed as one block (``system.block``); this
module integrates that block's update directly with ``scipy.integrate.solve_ivp``
(same inputs, interpolated as python-control does, same solver options) and
evaluates the outputs on all time points at once. The result is the same
``TimeResponseData``; the tests hold both paths to 1e-9.
"""

from bisect import bisect_left

import control as ct
import numpy as np
from scipy.integrate import solve_ivp

from ..blocks.protocol import Block

__all__: list[str] = []


def fused_block(system):
    """The composed block of `system` if its names match, else None."""
    block = getattr(system, "block", None)
    if not isinstance(block, Block) or not isinstance(system, ct.InterconnectedSystem):
        return None
    same = (
        list(block.inputs) == system.input_labels
        and list(block.outputs) == system.output_labels
        and list(block.states) == system.state_labels
        and set(block.params) == set(system.params)
    )
    return block if same and block.update is not None else None


def input_function(times, signals):
    """``u(t)`` for the right-hand side: python-control's linear interpolation of `signals`.

    For one time ``t`` it returns the inputs as a tuple of floats (computed
    with the same operations as ``input_output_response``'s ``ufun``, on
    Python floats: the same numbers, at a fraction of numpy's cost on
    scalars); inputs that are constant in time are returned as they are.
    """
    if np.all(signals == signals[:, :1]):  # constant in time: no interpolation
        constant = tuple(signals[:, 0].tolist())
        return lambda t: constant
    grid, rows, last = times.tolist(), signals.tolist(), times.size - 1

    def interpolated(t):
        idx = min(max(bisect_left(grid, t), 1), last)  # np.searchsorted(T, t), clipped
        dt = (t - grid[idx - 1]) / (grid[idx] - grid[idx - 1])
        return tuple(row[idx - 1] * (1.0 - dt) + row[idx] * dt for row in rows)

    return interpolated


def input_samples(times, signals, t):
    """The inputs at the times `t` (an array), interpolated as :func:`input_function`."""
    if np.all(signals == signals[:, :1]):
        return np.repeat(signals[:, :1], t.size, axis=1)
    idx = np.clip(np.searchsorted(times, t, side="left"), 1, times.size - 1)
    dt = (t - times[idx - 1]) / (times[idx] - times[idx - 1])
    return signals[:, idx - 1] * (1.0 - dt) + signals[:, idx] * dt


def fused_rhs(block, ufun, params):
    """``f(t, x)`` for ``solve_ivp``: `block`'s update on the 1-D state, inputs from `ufun`.

    The update gets the state as ``solve_ivp`` hands it (a 1-D array, as the
    block protocol says for one run) and the inputs as a tuple of floats,
    after the block's range check (``block.check``), if it has one; a
    float array of the right shape goes back to the solver as it is, anything
    else (a list of numbers) is converted once.
    """
    update, shape = block.update, (len(block.states),)
    check = getattr(block, "check", None)  # the model's range checks, not traced

    def rhs(t, x):
        u = ufun(t)
        if check is not None:
            check(t, x, u, params)
        dx = update(t, x, u, params)
        if type(dx) is not np.ndarray or dx.dtype != np.float64:
            dx = np.array(dx, dtype=float)
        return dx if dx.shape == shape else dx.reshape(-1)

    return rhs


def fused_response(system, block, times, signals, x0, params, solve_ivp_kwargs,
                   evaluation_times="T"):
    """``input_output_response(system, ...)`` computed with `block`'s fused equations.

    Arguments as for ``control.input_output_response`` (errors ignored: the
    result's ``success`` and ``message`` say how the solve ended). The
    response carries ``rhs_calls``, the number of right-hand-side evaluations
    of the fused path (the solver's ``nfev``; python-control's responses have
    no such attribute).
    """
    p = {**system.params, **params}
    rhs = fused_rhs(block, input_function(times, signals), p)
    t_eval = times if isinstance(evaluation_times, str) else evaluation_times
    soln = solve_ivp(rhs, (times[0], times[-1]), np.asarray(x0, dtype=float), t_eval=t_eval,
                     vectorized=False, **solve_ivp_kwargs)
    u = input_samples(times, signals, soln.t)
    # The outputs once, on the whole grid: states (nx, n_t), inputs (nu, n_t).
    with np.errstate(over="ignore", invalid="ignore"):
        y = block.output(soln.t, soln.y, u, p)
    y = np.array([np.broadcast_to(value, soln.t.shape) for value in y], dtype=float)
    resp = ct.TimeResponseData(
        soln.t, y.reshape(len(block.outputs), -1), soln.y, u, params=params,
        issiso=system.issiso(), output_labels=system.output_labels,
        input_labels=system.input_labels, state_labels=system.state_labels,
        sysname=system.name, title="Input/output response for " + system.name,
        success=soln.success, message=None if soln.success else "solve_ivp failed: "
        + soln.message,
    )
    resp.rhs_calls = int(soln.nfev)
    return resp
