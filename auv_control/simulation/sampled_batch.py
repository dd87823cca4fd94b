"""Batched sampled loops: ``N`` hybrid loops over blocks, one solve per sample interval.

The result is a :class:`SampledBatchResult`, the :class:`BatchResult` of
:func:`simulate_batch` with the samples (``_batch_result.py``).
"""

import control as ct
import numpy as np

from .._validation import check_names, check_real
from ..blocks.loop_rule import as_parts
from ..blocks.protocol import block_of
from ._batch_result import BatchResult, SampledBatchResult
from ._hybrid_kernel import hybrid_compiled
from ._hybrid_sides import Signal, _arguments, _delays, _sides, signal_over
from .hybrid import _held, _hybrid, _in_force, _sample_times, _solver, select_engine
from .response import (
    DIVERGENCE_LIMIT,
    SimulationError,
    _time_vector,
    beyond_limit,
    given_inputs,
)
from .sampled import _check_delay, _check_period, _SampledLaw

__all__ = ["simulate_sampled_batch", "SampledBatchResult"]


def _runs(name, value):
    """A per-run value: a number, or a 1-D array (one per run)."""
    if callable(value):
        return value
    array = np.asarray(value, dtype=float)
    if array.ndim > 1:
        raise ValueError(f"{name} must be a number or a 1-D array (one per run), "
                         f"got shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite")
    return array if array.ndim else float(array)


def simulate_sampled_batch(
    plant, controller, T, *, period, delay=0, delay_time=None, psi_d=None, d=None, x0=None,
    params=None, actuator=None, inputs=None, limit=DIVERGENCE_LIMIT, engine="auto",
    discretization=None, **solver_options,
):
    r"""Simulate ``N`` sampled loops at once: the batched hybrid loop, over blocks.

    The plant and its actuators are composed with :func:`compose` and their
    ``N`` runs integrated between the samples as one flat state (one
    ``solve_ivp`` per interval, its right-hand side the blocks' array
    equations, as :func:`batch_derivatives`); the controllers' blocks are
    evaluated on arrays of shape ``(N,)`` at the samples, discretised and
    joined as :func:`simulate_sampled` does (the rule of :func:`closed_loop`).
    Run ``i`` equals :func:`simulate_sampled` with the ``i``-th values of the
    per-run arguments.

    Parameters
    ----------
    plant : control.NonlinearIOSystem or Block
        The continuous plant, written as a block (:func:`steering_plant`,
        :func:`remus6dof_plant`).
    controller : control.NonlinearIOSystem, Block, or sequence of them
        Controllers written as blocks (:func:`smc_controller`,
        :func:`ismc_controller`, a user's :class:`Block`), or
        :func:`sampled_controller` of one with ``dt == period``; several:
        guidance first, as for :func:`simulate_sampled`.
    T : array_like or float
        Output times [s], as :func:`simulate_sampled`.
    period : float
        Sampling period [s], > 0.
    delay : int, optional
        Computation delay in whole samples, >= 0 (default 0).
    delay_time : float, optional
        Computation delay in seconds, >= 0, instead of `delay`, as
        :func:`simulate_sampled`. Default None.
    psi_d : float, array_like or callable, optional
        Desired heading [rad]: a number, an array of shape ``(N,)``, or a
        callable ``psi_d(t)`` returning either. Default 0.
    d : float, array_like or callable, optional
        Disturbance yaw moment [N·m], as `psi_d`. Default 0.
    x0 : array_like, shape (k,) or (N, k), optional
        Initial states, leading ones (plant, actuators, controllers), the
        rest 0.
    params : dict, optional
        Parameter values by name, each a number or an array of shape ``(N,)``
        (plant coefficients, gains).
    actuator : control.NonlinearIOSystem, Block, or sequence of them, optional
        Continuous actuator blocks between the controllers and the plant.
    inputs : dict, optional
        Any other loop input by name (``'z_d'``, ...), as `psi_d`.
    limit : float, optional
        Divergence bound, > 0 (default 1e6), as :func:`simulate_sampled`.
    discretization : {'explicit', 'implicit'} or list, optional
        How the continuous controllers are discretised, as for
        :func:`sampled_controller`: ``'explicit'`` (forward Euler, the
        switching value at the measured sliding variable) or ``'implicit'``
        (the switching value at the predicted one: no numerical chattering);
        one for every controller, or a list with one entry (or None) per
        controller, in their order. Default None: explicit for a continuous
        controller, and a :func:`sampled_controller` keeps its own (another
        one given is an error).
    engine : {'auto', 'numpy', 'compiled'}, optional
        ``'numpy'``: the ``N`` runs as one flat state, one ``solve_ivp`` per
        sample interval. ``'compiled'``: every run on its own in machine code
        (the sample loop and an RK45 that takes ``solve_ivp``'s steps), as
        :func:`simulate_sampled`'s ``engine='compiled'``, with its
        conditions (numba, traceable blocks, ``rtol``/``atol``/``max_step``
        only, no callable input feeding the plant side); run ``i`` then
        agrees with :func:`simulate_sampled` of run ``i`` to rounding.
        ``'auto'`` (default): compiled when those hold and ``N`` times the
        samples is at least 4,000, else numpy. The result's ``engine`` says
        which ran; an explicit ``'compiled'`` that cannot run raises
        ValueError naming why.
    **solver_options
        Passed to ``solve_ivp``; ``rtol`` and ``atol`` are meant per run
        (divided by ``sqrt(N)`` for the numpy engine's flat state, as
        :func:`simulate_batch`'s ``'per-run'`` tolerance; the compiled engine
        integrates each run with them as given).

    Returns
    -------
    SampledBatchResult
        A :class:`BatchResult` (``time``, ``states`` of the plant side, the
        loop's ``outputs`` by name, ``res.psi``, ``to_response()``,
        ``plot()``, ``engine``) with the samples: ``sample_time``,
        ``commands``, ``command_labels``, ``period``, ``delay``,
        ``delay_time``. ``nfev``: summed over the solves (numpy), or the
        most any one run needed (compiled).

    Raises
    ------
    TypeError
        If the plant, an actuator or a controller is not a block (a
        python-control system without array equations: :func:`simulate_sampled`
        runs it), an argument has the wrong type, or a keyword is neither its
        own nor a solver option (the message suggests the near match).
    ValueError
        If `period`, `delay`, `delay_time`, `x0`, `params` or `inputs` is invalid, the
        parts do not join (the messages of :func:`closed_loop`), per-run
        arguments disagree on ``N``, `engine` is not one of its choices, or
        ``engine='compiled'`` cannot run the loop (the message names why).
    SimulationError
        If a run diverges; it names the run.

    See Also
    --------
    simulate_sampled : one run, any python-control systems.

    Examples
    --------
    Three boundary layers at 20 Hz: the thinnest chatters.

    >>> import numpy as np
    >>> from auv_control import simulate_sampled_batch, smc_controller, steering_plant
    >>> res = simulate_sampled_batch(steering_plant(), smc_controller(), 6.0, period=0.05,
    ...                              x0=[0, 0, 1.0], params={"eps": np.array([0.25, 0.5, 1.0])})
    >>> tau = res.commands[:, 0, res.sample_time >= 4.0]
    >>> (np.ptp(tau, axis=1) > 1.0).tolist()
    [True, False, False]
    """
    period = _check_period(period)
    delay, offset = _delays(delay, delay_time, period)
    limit = check_real("limit", limit, positive=True)
    times = _time_vector(T)
    block_of(plant, "plant")  # the batch needs array equations
    actuators = as_parts(actuator, "actuator")
    for argument, system in zip(_arguments(actuator, actuators, "actuator"), actuators,
                                strict=True):
        block_of(system, argument)
    controllers = as_parts(controller, "controller", required=True)
    for argument, system in zip(_arguments(controller, controllers, "controller"),
                                controllers, strict=True):
        law = getattr(system, "sampled", None)
        if isinstance(system, ct.InputOutputSystem) and (
                isinstance(law, _SampledLaw) and not law.arrays
                or not isinstance(law, _SampledLaw) and ct.isdtime(system, strict=True)):
            raise TypeError(
                f"{argument} {system.name!r} is a discrete python-control system without "
                "array equations; the batch needs a Block (simulate_sampled runs it)"
            )
        if not isinstance(law, _SampledLaw):
            block_of(system, argument)
    side, ctrl, wiring = _sides(plant, controller, actuator, period, delay, discretization)
    controller_name = controllers[-1].name

    run_values = {}
    accepted = {**side.params, **ctrl.params}
    if params is not None:
        if not isinstance(params, dict):
            raise TypeError(f"params must be a dict of parameter values, got {params!r}")
        check_names("params", params, accepted)
        run_values = {k: _runs(f"params[{k!r}]", v) for k, v in params.items()}
    given = given_inputs(psi_d, d, inputs)
    check_names("inputs of the sampled loop", given, wiring.inputs)
    given = {k: _runs(k, v) for k, v in given.items()}
    sizes = {k: v.size for k, v in {**run_values, **given}.items()
             if isinstance(v, np.ndarray)}
    if x0 is not None:
        x0 = np.asarray(x0, dtype=float)
        if x0.ndim == 2:
            sizes["x0"] = x0.shape[0]
    if len(set(sizes.values())) > 1:
        raise ValueError(f"per-run arguments disagree on the number of runs: {sizes}")
    n_runs = next(iter(sizes.values()), 1)
    names = side.names + ctrl.names
    nx = len(names)
    state0 = np.zeros((n_runs, nx))
    if x0 is not None:
        rows = np.broadcast_to(x0, (n_runs, x0.shape[-1])) if x0.ndim <= 2 else x0
        if x0.ndim > 2 or rows.shape[1] > nx or not np.all(np.isfinite(rows)):
            raise ValueError(
                f"x0 must be finite, of shape (k,) or ({n_runs}, k) with k <= {nx} "
                f"({', '.join(names)}), got shape {x0.shape}"
            )
        state0[:, : rows.shape[1]] = rows
    signals = {}
    for name in wiring.inputs:
        value = given.get(name, 0.0)
        signals[name] = Signal(value)
    run_params = {**accepted, **run_values}
    options = _solver(solver_options, "simulate_sampled_batch")
    plant_fed = set(wiring.side_free.values())
    samples = _sample_times(times[0], times[-1], period)
    kernel = select_engine(engine, side, ctrl, solver_options,
                           [k for k in plant_fed if callable(given.get(k))],
                           n_runs * samples.size)
    columns = None if kernel is None else {k: given.get(k, 0.0) for k in plant_fed}
    result, _ = _batch_run(side, ctrl, wiring, controller_name, times, period, delay, signals,
                           state0.T, run_params, options, limit, n_runs, offset=offset,
                           kernel=kernel, columns=columns)
    return result


def _batch_run(side, ctrl, wiring, controller_name, times, period, delay, signals, state0,
               run_params, options, limit, n_runs, per_run=True, first=None, offset=0.0,
               kernel=None, columns=None):
    """The batched hybrid loop from checked arguments (`state0` of shape (nx, N)):
    the result (of the controller `controller_name`) and the controller's states on `times`.

    With `kernel` (a compiled sampled loop), the compiled engine runs it, the
    plant side's free inputs given by `columns` (a number or an array (N,) each).
    """
    nxp = len(side.states)
    if kernel is None:
        states, held, cstates, _, samples, nfev = _hybrid(
            side, ctrl, wiring, times, period, signals, state0[:nxp], state0[nxp:],
            run_params, options, n_runs, limit, per_run, first, offset,
        )
    else:
        states, held, cstates, _, samples, nfev = hybrid_compiled(
            kernel, side, ctrl, wiring, times, _sample_times(times[0], times[-1], period),
            signals, columns, state0[:nxp], state0[nxp:], run_params, options, n_runs, limit,
            first, offset, record_inputs=False,
        )
    commands = _held(held, _in_force(samples, times, offset))  # (ny, N, n_t)
    plant_u = [None] * len(side.inputs)
    for i, j in wiring.drives.items():
        plant_u[i] = commands[j].reshape(-1)
    for i, name in wiring.side_free.items():
        value = np.asarray(signal_over(signals[name], times), dtype=float).reshape(times.size, -1)
        plant_u[i] = np.broadcast_to(value, (times.size, n_runs)).T.reshape(-1)
    # every (run, time) pair at once: run-major, as states.reshape(nxp, -1)
    per_point = {k: (np.repeat(v, times.size) if isinstance(v, np.ndarray) else v)
                 for k, v in run_params.items()}
    y = side.output(np.tile(times, n_runs), states.reshape(nxp, -1), plant_u, per_point)
    y = np.array([np.broadcast_to(np.asarray(v, dtype=float), (n_runs * times.size,))
                  for v in y]).reshape(len(side.outputs), n_runs, times.size)
    if np.any(beyond_limit(y, limit)):
        run = int(np.argmax(beyond_limit(y, limit).any(axis=(0, 2))))
        raise SimulationError(
            f"the sampled loop's output passed the divergence bound {limit:g}"
            + (f" in run {(first or 0) + run}" if n_runs > 1 or first is not None else ""),
            times[0],
            dict(zip(side.names, state0[:nxp, run].tolist(), strict=True)),
            hint="the loop diverged; check period, params and gains",
        )
    outputs = {label: y[i] if plant else commands[i]
               for label, (plant, i) in zip(wiring.labels, wiring.outputs, strict=True)}
    result = SampledBatchResult(
        time=times, states=states.transpose(1, 0, 2), outputs=outputs,
        state_labels=side.names, controller=controller_name, nfev=nfev, sample_time=samples,
        commands=held.transpose(1, 0, 2), command_labels=tuple(ctrl.outputs), period=period,
        delay=delay, delay_time=delay * period + offset,
        engine="numpy" if kernel is None else "compiled",
    )
    return result, cstates[:, :, _in_force(samples, times)].transpose(1, 0, 2)


def sampled_batch(
    plant, actuator, controller, loop, name, times, period, delay, inputs, values, state0,
    solver, per_run, limit=DIVERGENCE_LIMIT, first=None,
):
    """The sampled-data loop of :func:`simulate_batch` (its `period` and `delay`).

    `plant`, `controller` and `actuator` are the resolved blocks (`actuator`
    None, one block or several, as `controller`), `loop` the
    continuous loop that :func:`simulate_batch` composed (for its names and
    input order), `inputs(t)` its inputs, `values` the per-run parameters,
    `state0` of shape (nx, N) its initial states, `first` the index of its
    first run in a chunked batch (for the errors). Returns a ``BatchResult``
    with the loop's outputs (the commands held) and states (the controller's
    held between samples).
    """
    period = _check_period(period)
    delay = _check_delay(delay)
    side, ctrl, wiring = _sides(plant, controller, actuator, period, delay)
    slots = {u: loop.inputs.index(u) for u in wiring.inputs}
    signals = {u: (lambda t, k=k: inputs(t)[k]) for u, k in slots.items()}
    n_runs = state0.shape[1]
    buffer = np.zeros((len(ctrl.states) - (state0.shape[0] - len(side.states)), n_runs))
    result, cstates = _batch_run(
        side, ctrl, wiring, name, times, period, delay, signals, np.vstack([state0, buffer]),
        {**loop.params, **values}, _solver(solver), limit, n_runs, per_run, first,
    )
    n_block = state0.shape[0] - len(side.states)  # the controller's own states
    states = np.concatenate([result.states, cstates[:, :n_block]], axis=1)
    outputs = {u: result.outputs[u] for u in loop.outputs}
    return BatchResult(time=times, states=states, outputs=outputs, state_labels=loop.states,
                       controller=name, nfev=result.nfev)
