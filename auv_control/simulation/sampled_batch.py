"""Batched sampled loops: ``N`` hybrid loops over blocks, one solve per sample interval."""

import dataclasses

import control as ct
import numpy as np

from .._validation import check_names, check_real
from ..blocks.protocol import block_of
from .hybrid import _controller_side, _hybrid, _plant_side, _solver, _wiring
from .response import DIVERGENCE_LIMIT, SimulationError, _time_vector, beyond_limit
from .sampled import _check_delay, _check_period

__all__ = ["simulate_sampled_batch", "SampledBatchResult"]


@dataclasses.dataclass(frozen=True, eq=False)
class SampledBatchResult:
    """Time responses of a batch of sampled loops, from :func:`simulate_sampled_batch`.

    Parameters
    ----------
    time : ndarray, shape (n_t,)
        Output times [s].
    states : ndarray, shape (N, nx, n_t)
        The plant's (and actuator's) states of each run, on `time`.
    state_labels : tuple of str
        Their names, ``'<block>_<state>'``.
    outputs : ndarray, shape (N, ny, n_t)
        The plant's outputs, then the controller's held outputs, on `time`.
    output_labels : tuple of str
        Their names (a controller output named like a plant output gets
        ``'_c'``, as in :func:`simulate_sampled`).
    sample_time : ndarray, shape (n_k,)
        The sample instants [s].
    commands : ndarray, shape (N, n_c, n_k)
        The controller's outputs at the samples (held until the next one).
    command_labels : tuple of str
        The controller's output names.
    period : float
        Sampling period [s].
    delay : int
        Computation delay [samples].

    Attributes
    ----------
    n_runs : int
        Number of runs ``N``.

    Examples
    --------
    >>> from auv_control import simulate_sampled_batch, smc_controller, steering_plant
    >>> res = simulate_sampled_batch(steering_plant(), smc_controller(), 1.0, period=0.05,
    ...                              x0=[[0, 0, 1.0], [0, 0, -1.0]])
    >>> res.n_runs, res.states.shape, res.commands.shape
    (2, (2, 3, 101), (2, 3, 21))
    >>> res.output("psi").shape
    (2, 101)
    """

    time: np.ndarray
    states: np.ndarray
    state_labels: tuple
    outputs: np.ndarray
    output_labels: tuple
    sample_time: np.ndarray
    commands: np.ndarray
    command_labels: tuple
    period: float
    delay: int

    @property
    def n_runs(self):
        """Number of runs ``N`` in the batch."""
        return self.states.shape[0]

    def output(self, name):
        """One output of every run, shape ``(N, n_t)``.

        Parameters
        ----------
        name : str
            An output label.

        Returns
        -------
        ndarray

        Raises
        ------
        ValueError
            If `name` is not an output.

        Examples
        --------
        >>> from auv_control import simulate_sampled_batch, smc_controller, steering_plant
        >>> res = simulate_sampled_batch(steering_plant(), smc_controller(), 0.1, period=0.05)
        >>> res.output("tau").shape
        (1, 11)
        """
        check_names("output name", [name], self.output_labels)
        return self.outputs[:, self.output_labels.index(name)]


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
    plant, controller, T, *, period, delay=0, psi_d=0.0, d=0.0, x0=None, params=None,
    actuator=None, limit=DIVERGENCE_LIMIT, **solver_options,
):
    r"""Simulate ``N`` sampled loops at once: the batched hybrid loop, over blocks.

    The plant (with the actuator, if any) is composed with :func:`compose`
    and its ``N`` runs integrated between the samples as one flat state (one
    ``solve_ivp`` per interval, its right-hand side the blocks' array
    equations, as :func:`batch_derivatives`); the controller's block is
    evaluated on arrays of shape ``(N,)`` at the samples, discretised as
    :func:`sampled_controller` does. Run ``i`` equals
    :func:`simulate_sampled` with the ``i``-th values of the per-run arguments.

    Parameters
    ----------
    plant : control.NonlinearIOSystem or Block
        The continuous plant, written as a block (:func:`steering_plant`).
    controller : control.NonlinearIOSystem or Block
        A continuous controller written as a block (:func:`smc_controller`,
        :func:`ismc_controller`, a user's :class:`Block`), or a
        :func:`sampled_controller` of one with ``dt == period``.
    T : array_like or float
        Output times [s], as :func:`simulate_sampled`.
    period : float
        Sampling period [s], > 0.
    delay : int, optional
        Computation delay in whole samples, >= 0 (default 0).
    psi_d : float, array_like or callable, optional
        Desired heading [rad]: a number, an array of shape ``(N,)``, or a
        callable ``psi_d(t)`` returning either. Default 0.
    d : float, array_like or callable, optional
        Disturbance yaw moment [N·m], as `psi_d`. Default 0.
    x0 : array_like, shape (k,) or (N, k), optional
        Initial states, leading ones (plant, actuator, controller), the rest 0.
    params : dict, optional
        Parameter values by name, each a number or an array of shape ``(N,)``
        (plant coefficients, gains).
    actuator : control.NonlinearIOSystem or Block, optional
        A continuous actuator block between controller and plant.
    limit : float, optional
        Divergence bound, > 0 (default 1e6), as :func:`simulate_sampled`.
    **solver_options
        Passed to ``solve_ivp``; ``rtol`` and ``atol`` are meant per run
        (divided by ``sqrt(N)`` for the batch, as :func:`simulate_batch`'s
        ``'per-run'`` tolerance).

    Returns
    -------
    SampledBatchResult

    Raises
    ------
    TypeError
        If the plant, actuator or controller is not a block, or an argument
        has the wrong type.
    ValueError
        If `period`, `delay`, `x0` or `params` is invalid, or per-run
        arguments disagree on ``N``.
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
    delay = _check_delay(delay)
    limit = check_real("limit", limit, positive=True)
    times = _time_vector(T)
    for argument, system in (("plant", plant), ("actuator", actuator)):
        if system is not None:
            block_of(system, argument)  # the batch needs array equations
    ours = getattr(controller, "sampled", None) is not None
    if isinstance(controller, ct.InputOutputSystem) and not ours:
        if ct.isdtime(controller, strict=True):
            raise TypeError(
                f"controller {controller.name!r} is a discrete python-control system without "
                "array equations; the batch needs a Block (simulate_sampled runs it)"
            )
        block_of(controller, "controller")
    side = _plant_side(plant, actuator)
    controller, ctrl = _controller_side(controller, period, delay)
    wiring = _wiring(side, ctrl, plant, controller, actuator)

    run_values = {}
    accepted = {**side.params, **ctrl.params}
    if params is not None:
        if not isinstance(params, dict):
            raise TypeError(f"params must be a dict of parameter values, got {params!r}")
        check_names("params", params, accepted)
        run_values = {k: _runs(f"params[{k!r}]", v) for k, v in params.items()}
    given = {"psi_d": _runs("psi_d", psi_d), "d": _runs("d", d)}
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
    external = wiring[2]
    signals = {}
    for name in external:
        value = given.get(name, 0.0)
        signals[name] = value if callable(value) else (lambda t, v=value: v)
    unknown = [k for k in ("psi_d", "d") if k not in external and np.any(
        np.asarray(given[k] if not callable(given[k]) else 1.0) != 0)]
    if unknown:
        raise ValueError(f"{unknown[0]} given, but the sampled loop has no input {unknown[0]!r}")
    run_params = {**accepted, **run_values}
    result, _, _ = _batch_run(side, ctrl, wiring, times, period, delay, signals, state0.T,
                              run_params, _solver(solver_options), limit, n_runs)
    return result


def _batch_run(side, ctrl, wiring, times, period, delay, signals, state0, run_params, options,
               limit, n_runs, per_run=True, first=None):
    """The batched hybrid loop from checked arguments (`state0` of shape (nx, N)):
    the result, the controller's states on `times` and the RHS evaluations."""
    nxp = len(side.states)
    states, held, cstates, _, samples, nfev = _hybrid(
        side, ctrl, wiring, times, period, signals, state0[:nxp], state0[nxp:], run_params,
        options, n_runs, limit, per_run, first,
    )
    drives = wiring[0]
    index = np.clip(np.searchsorted(samples, times * (1 + 1e-12) + 1e-12, side="right") - 1,
                    0, samples.size - 1)
    commands = held[:, :, index]  # (ny, N, n_t)
    plant_u = []
    for i, name in enumerate(side.inputs):
        if i in drives:
            plant_u.append(commands[drives[i]].reshape(-1))
        else:
            value = np.array([np.broadcast_to(signals[name](t), (n_runs,)) for t in times]).T
            plant_u.append(value.reshape(-1))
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
    labels = tuple(side.outputs) + tuple(f"{o}_c" if o in side.outputs else o
                                         for o in ctrl.outputs)
    result = SampledBatchResult(
        time=times, states=states.transpose(1, 0, 2), state_labels=side.names,
        outputs=np.concatenate([y, commands]).transpose(1, 0, 2), output_labels=labels,
        sample_time=samples, commands=held.transpose(1, 0, 2),
        command_labels=tuple(ctrl.outputs), period=period, delay=delay,
    )
    return result, cstates[:, :, index].transpose(1, 0, 2), nfev


def sampled_batch(
    plant, actuator, controller, loop, name, times, period, delay, inputs, values, state0,
    solver, per_run, limit=DIVERGENCE_LIMIT, first=None,
):
    """The sampled-data loop of :func:`simulate_batch` (its `period` and `delay`).

    `plant`, `controller` and `actuator` are the resolved blocks, `loop` the
    continuous loop that :func:`simulate_batch` composed (for its names and
    input order), `inputs(t)` its inputs, `values` the per-run parameters,
    `state0` of shape (nx, N) its initial states, `first` the index of its
    first run in a chunked batch (for the errors). Returns a ``BatchResult``
    with the loop's outputs (the commands held) and states (the controller's
    held between samples).
    """
    from .batch import BatchResult  # batch.py imports this module where it needs it

    period = _check_period(period)
    delay = _check_delay(delay)
    side = _plant_side(plant, actuator)
    controller, ctrl = _controller_side(controller, period, delay)
    wiring = _wiring(side, ctrl, plant, controller, actuator)
    slots = {u: loop.inputs.index(u) for u in wiring[2]}
    signals = {u: (lambda t, k=k: inputs(t)[k]) for u, k in slots.items()}
    n_runs = state0.shape[1]
    buffer = np.zeros((len(ctrl.states) - (state0.shape[0] - len(side.states)), n_runs))
    result, cstates, nfev = _batch_run(
        side, ctrl, wiring, times, period, delay, signals, np.vstack([state0, buffer]),
        {**loop.params, **values}, _solver(solver), limit, n_runs, per_run, first,
    )
    n_block = state0.shape[0] - len(side.states)  # the controller's own states
    states = np.concatenate([result.states, cstates[:, :n_block]], axis=1)
    outputs = {u: result.outputs[:, result.output_labels.index(u)].copy() for u in loop.outputs}
    return BatchResult(time=times, states=states, outputs=outputs, state_labels=loop.states,
                       controller=name, nfev=nfev)
