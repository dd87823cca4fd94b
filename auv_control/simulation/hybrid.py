"""The hybrid loop: a continuous plant integrated between the samples of a discrete controller.

The engine of :func:`simulate_sampled` and of the batched sampled loop
(``sampled_batch.py``): the plant side (plant and actuator, composed as blocks
or interconnected as python-control systems) and the controller side (ours,
sampled by :func:`sampled_controller`, or a user's discrete system) as array
functions, joined by the signal rule of :func:`closed_loop`.
"""

import dataclasses
import types

import control as ct
import numpy as np
from scipy.integrate import solve_ivp

from .._validation import check_names, check_real
from ..blocks.compose import compose
from ..blocks.loop import loop_structure
from ..blocks.protocol import ModelRangeError, block_of
from .response import (
    DEFAULT_SOLVER,
    DIVERGENCE_LIMIT,
    SimulationError,
    _check_params,
    _initial_state,
    _input_signal,
    _time_vector,
    beyond_limit,
    given_inputs,
)
from .sampled import _check_delay, _check_period, sampled_controller

__all__ = ["simulate_sampled"]


@dataclasses.dataclass(frozen=True, eq=False)
class _Side:
    """One side of the hybrid loop: names and ``(t, x, u, params)`` functions on arrays.

    ``x`` is a 2-D array (states x runs), ``u`` a list of entries of shape
    (runs,); the plant's ``update`` is the derivative, the controller's the
    next state. `names` are the state names in the response.
    """

    name: str
    inputs: tuple
    outputs: tuple
    states: tuple
    update: object
    output: object
    params: dict
    names: tuple
    shorts: tuple


def _columns(function, n_out):
    """Run a python-control function of one run on each column (run) of a batch."""

    def run(t, x, u, p):
        x = np.asarray(x, dtype=float)
        u = np.asarray(np.broadcast_arrays(*u), dtype=float) if len(u) else np.zeros((0, 1))
        n = x.shape[1] if x.ndim == 2 else u.shape[1] if u.ndim == 2 else 1
        x = x.reshape(-1, n) if x.size else np.zeros((0, n))
        u = u.reshape(-1, n) if u.size else np.zeros((0, n))
        out = np.empty((n_out, n))
        for j in range(n):
            out[:, j] = np.asarray(function(t, x[:, j], u[:, j], p), dtype=float).reshape(-1)
        return list(out)

    return run


def _plant_side(plant, actuator):
    systems = [plant] if actuator is None else [plant, actuator]
    arguments = ("plant",) if actuator is None else ("plant", "actuator")
    for argument, system in zip(arguments, systems, strict=True):
        if not isinstance(system, ct.InputOutputSystem) and not hasattr(system, "update"):
            raise TypeError(
                f"{argument} must be a python-control IO system or a Block, "
                f"got {type(system).__name__}"
            )
        if isinstance(system, ct.InputOutputSystem) and not ct.isctime(system, strict=True):
            raise ValueError(f"{argument} {system.name!r} must be continuous-time (dt = 0)")
    try:
        blocks = [block_of(s) for s in systems]
    except TypeError:
        blocks = None
    if blocks is not None:
        loop = compose(blocks, name="plant_side")
        shorts = tuple(s for b in blocks for s in b.states)
        return _Side(loop.name, loop.inputs, loop.outputs, loop.states, loop.update,
                     loop.outputs_of, dict(loop.params), loop.states, shorts)
    systems = [s if isinstance(s, ct.InputOutputSystem) else s.nlsys() for s in systems]
    if actuator is None:
        system = systems[0]
    else:
        pl, act = systems
        inputs = list(act.input_labels) + [
            u for u in pl.input_labels if u not in act.output_labels
        ]
        outputs = list(pl.output_labels) + list(act.output_labels)
        system = ct.interconnect(systems, inplist=inputs, inputs=inputs, outlist=outputs,
                                 outputs=outputs, name="plant_side")
    subsystems = getattr(system, "syslist", [system])
    names = tuple(f"{sub.name}_{s}" for sub in subsystems for s in sub.state_labels)
    shorts = tuple(s for sub in subsystems for s in sub.state_labels)
    p = dict(system.params)

    def update(t, x, u, params):
        return _columns(lambda t, x, u, q: system.dynamics(t, x, u, q), system.nstates)(
            t, x, u, {k: v for k, v in params.items() if k in p})

    def output(t, x, u, params):
        return _columns(lambda t, x, u, q: system.output(t, x, u, q), system.noutputs)(
            t, x, u, {k: v for k, v in params.items() if k in p})

    return _Side(system.name, tuple(system.input_labels), tuple(system.output_labels),
                 tuple(system.state_labels), update, output, p, names, shorts)


def _controller_side(controller, period, delay):
    """The discrete controller: ours (sampled here) or a user's discrete system."""
    if isinstance(controller, ct.InputOutputSystem) and ct.isdtime(controller, strict=True):
        law = getattr(controller, "sampled", None)
        if controller.dt is not True and not np.isclose(controller.dt, period, rtol=1e-12,
                                                           atol=0.0):
            raise ValueError(
                f"controller {controller.name!r} is discrete with dt = {controller.dt!r} s, "
                f"but period = {period!r} s; build it with dt = period, or pass the "
                "continuous controller and let simulate_sampled sample it"
            )
        if delay and law is None:
            raise ValueError(
                f"delay = {delay} with the discrete controller {controller.name!r}: a "
                "delay is added only when sampling a continuous controller; build the "
                "delay into your discrete system, or pass delay=0"
            )
        if delay:
            raise ValueError(
                f"delay = {delay} given, but controller {controller.name!r} is already "
                "sampled (sampled_controller(..., delay=...)); give the delay once"
            )
    else:
        if isinstance(controller, ct.InputOutputSystem) and not ct.isctime(
            controller, strict=True
        ):
            raise ValueError(
                f"controller {controller.name!r} has an unspecified timebase "
                f"(dt = {controller.dt!r}); give it dt = 0 or dt = period"
            )
        try:
            controller = sampled_controller(controller, period, delay=delay)
        except TypeError:
            raise TypeError(
                "controller must be a continuous controller written as a Block "
                "(smc_controller(), ismc_controller(), a Block or its nlsys()), or a "
                f"discrete python-control system with dt = period; got "
                f"{type(controller).__name__}"
                + (f" {controller.name!r}" if isinstance(controller, ct.InputOutputSystem)
                   else "")
            ) from None
        law = controller.sampled
    name = controller.name
    if law is not None:
        update, output, states = law.step, law.output, law.states
        params = dict(law.block.params)
    else:
        def update(t, x, u, p, _c=controller):
            return _columns(lambda t, x, u, q: _c.dynamics(t, x, u, q), _c.nstates)(
                t, x, u, {k: v for k, v in p.items() if k in _c.params})

        def output(t, x, u, p, _c=controller):
            return _columns(lambda t, x, u, q: _c.output(t, x, u, q), _c.noutputs)(
                t, x, u, {k: v for k, v in p.items() if k in _c.params})

        states, params = tuple(controller.state_labels), dict(controller.params)
    return controller, _Side(
        name, tuple(controller.input_labels), tuple(controller.output_labels), states,
        update, output, params, tuple(f"{name}_{s}" for s in states), states,
    )


def _wiring(side, ctrl, plant, controller, actuator):
    """Which controller output drives which input of the plant side, and where each
    controller input comes from: the signal rule of :func:`closed_loop`, which
    ``loop_structure`` checks and resolves."""
    structure = loop_structure(plant, controller, actuator)
    source = structure.command_source.split(".", 1)[1]
    if actuator is None:
        target = structure.command
    else:
        target = (actuator.input_labels if isinstance(actuator, ct.InputOutputSystem)
                  else list(actuator.inputs))[0]
    drives = {side.inputs.index(target): ctrl.outputs.index(source)}
    measured = {j: side.outputs.index(u) for j, u in enumerate(ctrl.inputs) if u in side.outputs}
    external = [u for j, u in enumerate(ctrl.inputs) if j not in measured]
    external += [u for i, u in enumerate(side.inputs) if i not in drives and u not in external]
    return drives, measured, external


def _signal(name, value, times):
    """An external input as a function of time: a number, one value per time, a callable."""
    samples = _input_signal(name, value, times)  # the checks of simulate
    if callable(value):
        return lambda t: float(value(t))
    if np.ptp(samples) == 0:
        constant = float(samples[0])
        return lambda t: constant
    return lambda t: float(np.interp(t, times, samples))


def _sample_times(t0, t_end, period):
    count = int(np.floor((t_end - t0) / period * (1 + 1e-12) + 1e-9)) + 1
    return t0 + period * np.arange(count)


def _divergence_event(limit):
    """A terminal ``solve_ivp`` event: a state passes the divergence bound of simulate."""

    def event(t, y):
        return limit - np.max(np.abs(y))

    event.terminal = True
    return event


def _hybrid(side, ctrl, wiring, times, period, signals, xp0, xc0, params, options, n_runs,
            limit, per_run=True, first=None):
    """The hybrid loop of `n_runs` runs: returns plant states on `times`, held
    controller outputs, states and inputs at the samples, the sample times and
    the number of right-hand-side evaluations. `first` is the index of the
    first run in a chunked batch (errors name runs by their index there)."""
    named = n_runs > 1 or first is not None
    drives, measured, external = wiring
    samples = _sample_times(times[0], times[-1], period)
    nxp, nxc, n_t = len(side.states), len(ctrl.states), times.size
    ny = len(ctrl.outputs)
    xp = np.array(xp0, dtype=float).reshape(nxp, n_runs)
    xc = np.array(xc0, dtype=float).reshape(nxc, n_runs)
    states = np.empty((nxp, n_runs, n_t))
    held = np.empty((ny, n_runs, samples.size))
    ctrl_states = np.empty((nxc, n_runs, samples.size))
    ctrl_inputs = np.empty((len(ctrl.inputs), n_runs, samples.size))
    plant_inputs = [np.zeros(n_runs) for _ in side.inputs]
    # Tolerances meant per run: divided by sqrt(N), as simulate_batch's 'per-run'.
    scale = np.sqrt(n_runs) if per_run else 1.0
    opts = dict(options)
    opts["rtol"], opts["atol"] = opts["rtol"] / scale, opts["atol"] / scale
    bounds = np.append(samples[1:], times[-1])
    done, nfev = 0, 0  # output times assigned so far, RHS evaluations
    diverged = _divergence_event(limit)
    for k, tk in enumerate(samples):
        y = side.output(tk, xp, plant_inputs, params)
        u = [None] * len(ctrl.inputs)
        for j, name in enumerate(ctrl.inputs):
            value = y[measured[j]] if j in measured else signals[name](tk)
            u[j] = np.broadcast_to(np.asarray(value, dtype=float), (n_runs,))
        cmd = [np.broadcast_to(np.asarray(v, dtype=float), (n_runs,)).copy()
               for v in ctrl.output(tk, xc, u, params)]
        if np.any(beyond_limit(cmd, limit)):
            run = int(np.argmax(beyond_limit(cmd, limit).any(axis=0)))
            raise SimulationError(
                f"the sampled controller's output passed the divergence bound {limit:g} "
                f"at the sample {tk:.6g} s" + (f" in run {(first or 0) + run}" if named else ""),
                tk, dict(zip(side.names, xp[:, run].tolist(), strict=True)),
                hint="the loop diverged; check period, params and gains",
            )
        held[:, :, k] = cmd
        ctrl_states[:, :, k] = xc
        ctrl_inputs[:, :, k] = u
        if nxc:
            xc = np.array([np.broadcast_to(np.asarray(v, dtype=float), (n_runs,))
                           for v in ctrl.update(tk, xc, u, params)]).reshape(nxc, n_runs)
        for i, j in drives.items():
            plant_inputs[i] = cmd[j]
        free = [(i, signals[name]) for i, name in enumerate(side.inputs) if i not in drives]

        def rhs(t, yv, free=free):
            u = list(plant_inputs)
            for i, f in free:
                u[i] = f(t)
            dx = side.update(t, yv.reshape(nxp, n_runs), u, params)
            return np.array([np.broadcast_to(v, (n_runs,)) for v in dx]).reshape(-1)

        last = k == samples.size - 1
        t_a, t_b = tk, bounds[k]
        stop = times.size if last else int(np.searchsorted(times, t_b, side="left"))
        if t_b - t_a <= 1e-12 * max(1.0, abs(t_b)):  # the last sample is the final time
            states[:, :, done:] = xp[:, :, None]
            break
        ev = times[done:stop]
        t_eval = ev if ev.size and ev[-1] >= t_b else np.append(ev, t_b)
        try:
            with np.errstate(over="ignore", invalid="ignore"):
                sol = solve_ivp(rhs, (t_a, t_b), xp.reshape(-1), t_eval=t_eval,
                                events=diverged, **opts)
        except ModelRangeError as err:  # a block's equations left their range
            raise SimulationError(
                f"the sampled loop: {err.reason}: a run left the model's range",
                t_a if err.time is None else err.time, err.state,
            ) from err
        if sol.status != 0 or sol.t.size != t_eval.size or not np.all(np.isfinite(sol.y)):
            end = sol.y[:, -1].reshape(nxp, n_runs) if sol.y.size else xp
            run = int(np.argmax(np.nan_to_num(np.abs(end), nan=np.inf).max(axis=0)))
            raise SimulationError(
                f"integration of the sampled loop failed between the samples at "
                f"{t_a:.6g} and {t_b:.6g} s ({sol.message})"
                + (f" in run {(first or 0) + run}" if named else ""),
                t_a, dict(zip(side.names, xp[:, run].tolist(), strict=True)),
                hint="the loop diverged: a period too long for the gains, or a "
                "perturbation that makes the plant unstable; check period, params and gains",
            )
        nfev += int(sol.nfev)
        x_eval = sol.y.reshape(nxp, n_runs, -1)
        states[:, :, done:stop] = x_eval[:, :, : stop - done]
        done = stop
        xp = x_eval[:, :, -1]
    return states, held, ctrl_states, ctrl_inputs, samples, nfev


def _signals(given, external, times):
    check_names("inputs of the sampled loop", given, external)
    return {name: _signal(name, given.get(name, 0.0), times) for name in external}


def _solver(solver_options):
    options = dict(DEFAULT_SOLVER)
    options.update(solver_options)
    for key in ("t_eval", "dense_output", "events"):
        if key in options:
            raise TypeError(f"solver option {key!r} is set by simulate_sampled itself")
    return options


def simulate_sampled(
    plant, controller, T, *, period, delay=0, psi_d=None, d=None, x0=None, params=None,
    actuator=None, inputs=None, limit=DIVERGENCE_LIMIT, **solver_options,
):
    r"""Simulate a continuous plant under a sampled controller: the hybrid loop.

    At each sample ``t_k = t_0 + k T`` the plant's outputs are measured, the
    controller computes its outputs from them (and from the reference at
    ``t_k``) and advances its state; the outputs that drive the plant are held
    until ``t_{k+1}``, over which the plant (with the actuator, if any) is
    integrated by ``scipy.integrate.solve_ivp`` with the held command and the
    disturbance evaluated continuously. Signals are matched by name, as
    ``interconnect`` does: a controller output drives the plant (or
    actuator) input of the same name, or an actuator's command ``<name>_c``;
    a controller input is the plant output of the same name, or an external
    input (``psi_d``, ...).

    Parameters
    ----------
    plant : control.NonlinearIOSystem or Block
        The continuous plant, such as :func:`steering_plant` (any
        python-control IO system with ``dt = 0``).
    controller : control.NonlinearIOSystem or Block
        A continuous controller of ours or a user's block (sampled here with
        `period` and `delay`, see :func:`sampled_controller`), or a discrete
        python-control system with ``dt == period`` (a
        :func:`sampled_controller`, or a user's ``ct.nlsys(..., dt=period)``).
    T : array_like or float
        Output times [s], strictly increasing; a number is the final time,
        sampled every 0.01 s from 0. The first sample is at ``T[0]``.
    period : float
        Sampling period [s], > 0.
    delay : int, optional
        Computation delay in whole samples, >= 0 (default 0); only for a
        continuous controller.
    psi_d : float, array_like or callable, optional
        Desired heading [rad] (a number, one value per time in `T`, or a
        callable of ``t``), read by the controller at the samples. Default 0.
    d : float, array_like or callable, optional
        Disturbance yaw moment [N·m], as `psi_d`; it acts on the plant
        continuously. Default 0.
    x0 : array_like or dict, optional
        Initial state: a sequence of the leading states (plant first, then
        actuator, then controller; the rest 0), or a dict by full name
        (``'auv_psi'``, ``'smc_z'``) or unambiguous short name (``'psi'``).
    params : dict, optional
        Parameter values by name (plant coefficients, gains), checked as
        :func:`simulate` checks them.
    actuator : control.NonlinearIOSystem or Block, optional
        A continuous actuator spliced between controller and plant: its
        outputs drive the plant's inputs of the same name.
    inputs : dict, optional
        Any other external input by name, as `psi_d`.
    limit : float, optional
        Divergence bound, > 0 (default 1e6, that of :func:`simulate`): the
        integration stops when a state passes it, and so does a command.
    **solver_options
        Passed to ``solve_ivp`` on each interval; defaults ``method='RK45'``,
        ``rtol=1e-7``, ``atol=1e-9`` (those of :func:`simulate`).

    Returns
    -------
    control.TimeResponseData
        On the times `T`: ``outputs`` the plant's (and actuator's) outputs,
        then the controller's held outputs (an output named like a plant
        output gets the suffix ``'_c'``: with an actuator of output ``tau``
        the commanded moment is ``'tau_c'``); ``states`` the plant's, the
        actuator's, then the controller's (held between samples), named
        ``'<system>_<state>'``; ``inputs`` the external inputs; ``params``
        every parameter value of the run. Attribute ``samples``: a
        ``TimeResponseData`` of the controller at the sample instants (its
        inputs, held outputs and states there); ``period`` and ``delay``.

    Raises
    ------
    TypeError
        If `plant` or `controller` is of the wrong kind (a continuous
        controller not written as a block), or an argument has the wrong type.
    ValueError
        If `period` is not > 0, `delay` is not a whole number >= 0, a discrete
        controller's ``dt`` differs from `period`, no controller output drives
        the plant, an input is unknown, or `x0` / `params` are invalid.
    SimulationError
        If the integration fails or the state becomes non-finite.

    See Also
    --------
    sampled_controller, simulate, simulate_sampled_batch

    Examples
    --------
    The paper's SMC run by a 20 Hz computer, from 1 rad off:

    >>> from auv_control import simulate_sampled, smc_controller, steering_plant
    >>> resp = simulate_sampled(steering_plant(), smc_controller(), 10.0, period=0.05,
    ...                         x0={"psi": 1.0})
    >>> resp.output_labels
    ['v', 'r', 'psi', 'tau', 's', 'e1']
    >>> abs(float(resp.outputs["psi"][-1])) < 1e-3, resp.samples.time[:3]
    (True, array([0.  , 0.05, 0.1 ]))

    A discrete controller written by a user, a proportional-derivative law:

    >>> import control as ct
    >>> pd = ct.nlsys(None, lambda t, x, u, p: [-30.0 * u[1] - 60.0 * (u[2] - u[0])],
    ...               inputs=["psi_d", "r", "psi"], outputs=["tau"], dt=0.05, name="pd")
    >>> resp = simulate_sampled(steering_plant(), pd, 10.0, period=0.05, x0=[0, 0, 1.0])
    >>> abs(float(resp.outputs["psi"][-1])) < 0.05
    True
    """
    period = _check_period(period)
    delay = _check_delay(delay)
    limit = check_real("limit", limit, positive=True)
    times = _time_vector(T)
    side = _plant_side(plant, actuator)
    controller, ctrl = _controller_side(controller, period, delay)
    wiring = _wiring(side, ctrl, plant, controller, actuator)
    signals = _signals(given_inputs(psi_d, d, inputs), wiring[2], times)

    names = side.names + ctrl.names
    shorts = side.shorts + ctrl.shorts
    view = types.SimpleNamespace(
        name=f"{ctrl.name}_sampled_loop", nstates=len(names), state_labels=list(names),
        syslist=[types.SimpleNamespace(state_labels=[s]) for s in shorts],
        params={**side.params, **ctrl.params},
    )
    state0 = _initial_state(view, x0)
    run_params = {**view.params, **_check_params(view, params)}
    options = _solver(solver_options)

    nxp = len(side.states)
    states, held, cstates, cinputs, samples, _ = _hybrid(
        side, ctrl, wiring, times, period, signals, state0[:nxp], state0[nxp:], run_params,
        options, 1, limit,
    )
    states, held, cstates, cinputs = states[:, 0], held[:, 0], cstates[:, 0], cinputs[:, 0]
    return _response(side, ctrl, wiring, times, signals, states, held, cstates, cinputs,
                     samples, run_params, period, delay)


def _response(side, ctrl, wiring, times, signals, states, held, cstates, cinputs, samples,
              run_params, period, delay):
    drives, _, external = wiring
    # The sample in force at each output time (right-continuous hold).
    index = np.clip(np.searchsorted(samples, times * (1 + 1e-12) + 1e-12, side="right") - 1,
                    0, samples.size - 1)
    commands = held[:, index]
    plant_u = [np.zeros(times.size) for _ in side.inputs]
    for i, j in drives.items():
        plant_u[i] = commands[j]
    for i, name in enumerate(side.inputs):
        if i not in drives:
            plant_u[i] = np.array([signals[name](t) for t in times])
    y = np.array([np.broadcast_to(np.asarray(v, dtype=float), times.shape) for v in
                  side.output(times, states, plant_u, run_params)]).reshape(-1, times.size)
    if not (np.all(np.isfinite(states)) and np.all(np.isfinite(y)) and
            np.all(np.isfinite(held))):
        bad = ~(np.isfinite(states).all(axis=0) & np.isfinite(y).all(axis=0))
        k = max(int(np.argmax(bad)) - 1, 0)
        raise SimulationError(
            "the sampled loop produced a non-finite value", times[k],
            dict(zip(side.names, states[:, k].tolist(), strict=True)),
            hint="the loop diverged; check period, params and gains",
        )
    out_labels = list(side.outputs) + [
        f"{o}_c" if o in side.outputs else o for o in ctrl.outputs
    ]
    if len(set(out_labels)) != len(out_labels):
        raise ValueError(f"the sampled loop's outputs repeat a name: {out_labels}")
    ext = np.array([[signals[name](t) for t in times] for name in external]).reshape(
        len(external), times.size)
    resp = ct.TimeResponseData(
        times, np.vstack([y, commands]), np.vstack([states, cstates[:, index]]), ext,
        output_labels=out_labels, state_labels=list(side.names + ctrl.names),
        input_labels=list(external), sysname=f"{ctrl.name}_sampled_loop",
        params=dict(run_params),
    )
    resp.samples = ct.TimeResponseData(
        samples, held, cstates, cinputs, output_labels=list(ctrl.outputs),
        state_labels=list(ctrl.states), input_labels=list(ctrl.inputs), sysname=ctrl.name,
        params=dict(run_params),
    )
    resp.params = dict(run_params)
    resp.period, resp.delay = period, delay
    return resp
