"""The hybrid loop: a continuous plant side integrated between the samples of a discrete
controller side.

The engine of :func:`simulate_sampled` and of the batched sampled loop
(``sampled_batch.py``). The parts are matched by :func:`loop_structure`, the
rule of :func:`closed_loop`; the plant and its actuators become the plant
side (composed as blocks, or interconnected as python-control systems), and
the controllers the controller side: each one as its map of one sample (that
of :func:`sampled_controller`: forward Euler on a continuous controller, its
own difference equation for a discrete one), composed by the connections
between them (a guidance block's ``psi_d`` feeds the heading autopilot inside
the sample), then delayed as one. Both sides are array functions
``(t, x, u, params)``.
"""

import types

import control as ct
import numpy as np
from scipy.integrate import solve_ivp

from .._validation import check_choice, check_names, check_real
from ..blocks.protocol import ModelRangeError
from ..blocks.trace import TraceError
from ._hybrid_kernel import compile_sampled, engine_reasons, hybrid_compiled
from ._hybrid_sides import Signal, _delays, _sides, signal_over
from .response import (
    DEFAULT_SOLVER,
    DIVERGENCE_LIMIT,
    SimulationError,
    _check_params,
    _initial_state,
    _input_signal,
    _time_vector,
    beyond_limit,
    check_solver_options,
    given_inputs,
)
from .sampled import _check_period

__all__ = ["simulate_sampled"]

ENGINES = ("auto", "compiled", "numpy")

#: The least work (runs x samples) that ``engine='auto'`` compiles: below it the numpy
#: engine costs less than a loop's first compilation (seconds; cached on disk afterwards),
#: as ``simulate_batch``'s AUTO_COMPILED_RUNS. The 6-DOF loop under three autopilots at
#: 20 Hz takes some 0.1 s a sample in numpy; the paper's some 0.3 ms.
AUTO_COMPILED_SAMPLES = 4000


def _signal(name, value, times):
    """An external input as a function of time: a number, one value per time, a callable."""
    samples = _input_signal(name, value, times)  # the checks of simulate
    if callable(value):
        return Signal(lambda t: float(value(t)))
    if np.ptp(samples) == 0:
        return Signal(float(samples[0]))
    return Signal(None, times, samples)


def _sample_times(t0, t_end, period):
    count = int(np.floor((t_end - t0) / period * (1 + 1e-12) + 1e-9)) + 1
    return t0 + period * np.arange(count)


def _divergence_event(limit):
    """A terminal ``solve_ivp`` event: a state passes the divergence bound of simulate."""

    def event(t, y):
        return limit - np.max(np.abs(y))

    event.terminal = True
    return event


def select_engine(engine, side, ctrl, options, callables, work):
    """The compiled sampled loop for `engine`, or None for the numpy engine.

    `options` are the solver options given, `callables` the loop inputs that
    feed the plant side as callables (evaluated between the samples: they do
    not compile), `work` the runs times the samples. ``'auto'`` compiles when
    `work` is at least AUTO_COMPILED_SAMPLES and nothing stands in the way;
    an explicit ``'compiled'`` raises ValueError naming what does.
    """
    check_choice("engine", engine, ENGINES)
    if engine == "numpy" or (engine == "auto" and work < AUTO_COMPILED_SAMPLES):
        return None
    reasons = engine_reasons(options)
    reasons += [f"a callable {name!r}, which feeds the plant side (evaluated between the "
                "samples; give its values on T)" for name in callables]
    if not reasons:
        try:
            return compile_sampled(side, ctrl)
        except (TraceError, ImportError) as err:
            reasons.append(str(err))
    if engine == "compiled":
        raise ValueError(f"engine='compiled' cannot run this sampled loop: "
                         f"{'; '.join(reasons)}; use engine='numpy' or 'auto'")
    return None


def _hybrid(side, ctrl, wiring, times, period, signals, xp0, xc0, params, options, n_runs,
            limit, per_run=True, first=None, offset=0.0):
    """The hybrid loop of `n_runs` runs: returns plant states on `times`, held
    controller outputs, states and inputs at the samples, the sample times and
    the number of right-hand-side evaluations. The outputs computed at a
    sample reach the plant side `offset` seconds later (0 <= offset < period;
    zero commands before the first). `first` is the index of the first run in
    a chunked batch (errors name runs by their index there)."""
    named = n_runs > 1 or first is not None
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
    free = [(i, signals[name]) for i, name in wiring.side_free.items()]

    def rhs(t, yv):
        u = list(plant_inputs)
        for i, f in free:
            u[i] = f(t)
        dx = side.update(t, yv.reshape(nxp, n_runs), u, params)
        out = np.empty((nxp, n_runs))
        for k, v in enumerate(dx):  # an assignment broadcasts (np.broadcast_to cost 20 %)
            out[k] = v
        return out.reshape(-1)

    def advance(t_a, t_b, last):
        """Integrate the plant side from `t_a` to `t_b` (the output times in between)."""
        nonlocal xp, done, nfev
        stop = times.size if last else int(np.searchsorted(times, t_b, side="left"))
        if t_b - t_a <= 1e-12 * max(1.0, abs(t_b)):  # the last sample is the final time
            states[:, :, done:stop] = xp[:, :, None]
            done = stop
            return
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
            # solve_ivp's y is an empty list (not an array) when no output time was reached
            end = sol.y[:, -1].reshape(nxp, n_runs) if np.size(sol.y) else xp
            run = int(np.argmax(np.nan_to_num(np.abs(end), nan=np.inf).max(axis=0)))
            raise SimulationError(
                f"integration of the sampled loop failed between {t_a:.6g} and {t_b:.6g} s "
                f"({sol.message})" + (f" in run {(first or 0) + run}" if named else ""),
                t_a, dict(zip(side.names, xp[:, run].tolist(), strict=True)),
                hint="the loop diverged: a period too long for the gains, or a "
                "perturbation that makes the plant unstable; check period, params and gains",
            )
        nfev += int(sol.nfev)
        x_eval = sol.y.reshape(nxp, n_runs, -1)
        states[:, :, done:stop] = x_eval[:, :, : stop - done]
        done = stop
        xp = x_eval[:, :, -1]

    for k, tk in enumerate(samples):
        for i, f in free:
            plant_inputs[i] = f(tk)
        y = side.output(tk, xp, plant_inputs, params)
        u = [None] * len(ctrl.inputs)
        for j, i in wiring.measured.items():
            u[j] = np.broadcast_to(np.asarray(y[i], dtype=float), (n_runs,))
        for j, name in wiring.ctrl_free.items():
            u[j] = np.broadcast_to(np.asarray(signals[name](tk), dtype=float), (n_runs,))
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
        last = k == samples.size - 1
        arrival = min(tk + offset, bounds[k])
        if offset:  # the previous commands until this sample's arrive
            advance(tk, arrival, last and arrival == bounds[k])
        for i, j in wiring.drives.items():
            plant_inputs[i] = cmd[j]
        if arrival < bounds[k] or not offset:
            advance(arrival, bounds[k], last)
    return states, held, ctrl_states, ctrl_inputs, samples, nfev


def _in_force(samples, times, offset=0.0):
    """Index of the sample whose value is in force at each time (-1: none yet).

    A value taken at ``t_k`` holds from ``t_k + offset`` (right-continuous).
    """
    return np.searchsorted(samples + offset, times * (1 + 1e-12) + 1e-12, side="right") - 1


def _held(values, index):
    """`values` (last axis: samples) at the samples `index`, zero where it is -1."""
    out = values[..., np.maximum(index, 0)]
    out[..., index < 0] = 0.0
    return out


def _signals(given, external, times):
    check_names("inputs of the sampled loop", given, external)
    return {name: _signal(name, given.get(name, 0.0), times) for name in external}


#: The sampled simulators' own keywords (for the suggestion of a misspelt one).
_SAMPLED_KEYWORDS = ("period", "delay", "delay_time", "psi_d", "d", "x0", "params",
                     "actuator", "inputs", "limit", "engine", "discretization")


def _solver(solver_options, caller="simulate_sampled"):
    for key in ("t_eval", "dense_output", "events"):
        if key in solver_options:
            raise TypeError(f"solver option {key!r} is set by {caller} itself")
    check_solver_options(solver_options, caller, _SAMPLED_KEYWORDS)
    return {**DEFAULT_SOLVER, **solver_options}


def simulate_sampled(
    plant, controller, T, *, period, delay=0, delay_time=None, psi_d=None, d=None, x0=None,
    params=None, actuator=None, inputs=None, limit=DIVERGENCE_LIMIT, engine="auto",
    discretization=None, **solver_options,
):
    r"""Simulate a continuous plant under sampled controllers: the hybrid loop.

    At each sample ``t_k = t_0 + k T`` the plant's (and actuators') outputs
    are measured, the controllers compute their outputs from them (and from
    the references at ``t_k``) and advance their states; the outputs that
    drive the plant or its actuators are held until ``t_{k+1}``, over which
    the plant and its actuators are integrated by ``scipy.integrate.solve_ivp``
    with the held commands and the disturbances evaluated continuously.

    The parts are joined by the rule of :func:`closed_loop` (its module
    :mod:`auv_control.blocks.loop` states it): a controller output named like
    a plant input ``u``, or ``u_c``, drives it (through the actuator whose
    output ``u`` is); one named like another controller's input feeds it; a
    controller input named like a plant or actuator output is that
    measurement; what nothing drives is an input of the loop. Several
    controllers form one sampled computer: all of them run at every sample,
    in the order of their connections (a guidance block's ``psi_d`` reaches
    the heading autopilot within the same sample), and the whole computer's
    outputs share `delay`. The outputs, inputs and states are named and
    ordered as those of ``closed_loop(plant, controller, actuators=actuator)``.

    Parameters
    ----------
    plant : control.NonlinearIOSystem or Block
        The continuous plant, such as :func:`steering_plant` or
        :func:`remus6dof_plant` (any python-control IO system with ``dt = 0``).
    controller : control.NonlinearIOSystem, Block, or sequence of them
        One controller, or several, guidance first, then the autopilots
        (heading, depth, speed). Each is sampled as :func:`sampled_controller`
        samples it: a controller of ours or a user's :class:`Block` (forward
        Euler on its states), a plain continuous python-control system
        (``ct.nlsys``, ``ct.ss``: the same, through its own ``dynamics`` and
        ``output``, one run at a time), or, run as it is, a discrete
        python-control system with ``dt == period`` (a
        :func:`sampled_controller`, or a user's ``ct.nlsys(..., dt=period)``);
        another ``dt`` is refused.
    T : array_like or float
        Output times [s], strictly increasing; a number is the final time,
        sampled every 0.01 s from 0. The first sample is at ``T[0]``.
    period : float
        Sampling period [s], > 0.
    delay : int, optional
        Computation delay in whole samples, >= 0 (default 0): every
        controller output is the one computed `delay` samples earlier (zero
        before), through a shift register of the outputs (extra controller
        states). Only when no controller is discrete already.
    delay_time : float, optional
        Computation delay in seconds, >= 0, instead of `delay`: the outputs
        computed at ``t_k`` reach the plant side at ``t_k + delay_time``
        (zero commands before). Its whole periods are samples of `delay`
        (``delay_time = 2 * period`` is ``delay = 2``); the fraction of a
        period that is left lags the hold behind the samples, and works with
        every controller. Default None (`delay` alone).
    psi_d : float, array_like or callable, optional
        Desired heading [rad] (a number, one value per time in `T`, or a
        callable of ``t``), read by the controller at the samples. Default 0.
    d : float, array_like or callable, optional
        Disturbance yaw moment [N·m], as `psi_d`; it acts on the plant
        continuously. Default 0.
    x0 : array_like or dict, optional
        Initial state: a sequence of the leading states (plant first, then
        the actuators, then the controllers; the rest 0), or a dict by full
        name (``'auv_psi'``, ``'ismc_z'``) or unambiguous short name
        (``'psi'``).
    params : dict, optional
        Parameter values by name (plant coefficients, gains), checked as
        :func:`simulate` checks them.
    actuator : control.NonlinearIOSystem, Block, or sequence of them, optional
        Continuous actuators (each one command in, one plant input out, such
        as :func:`rudder_actuator`), on the plant side: integrated with it.
    inputs : dict, optional
        Any other loop input by name (``'z_d'``, ``'u_d'``, ...), as `psi_d`.
    limit : float, optional
        Divergence bound, > 0 (default 1e6, that of :func:`simulate`): the
        integration stops when a state passes it, and so does a command.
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
        ``'numpy'``: one ``scipy.integrate.solve_ivp`` per sample interval,
        the blocks' numpy equations; every system and solver option.
        ``'compiled'``: the plant side and the controller side traced
        (:func:`trace_block`) and the whole sample loop compiled with numba
        (cached on disk), the plant side integrated over each interval by
        an RK45 that takes ``solve_ivp``'s steps, so the results agree with
        ``'numpy'``'s to rounding (~1e-9 and below); needs numba, blocks
        (not python-control systems) whose equations trace, solver options
        among ``rtol``, ``atol``, ``max_step`` and ``method='RK45'``, and no
        callable loop input that feeds the plant side (a disturbance ``d``:
        give its values on `T`; references, read at the samples, may be
        callables); the plant's range check runs on the output times after
        the run. ``'auto'`` (default): compiled when all of that holds and
        the loop has at least 4,000 samples (below, numpy costs less than a
        first compilation, some seconds to a minute), else numpy. An
        explicit ``'compiled'`` that cannot run raises ValueError naming why.
    **solver_options
        Passed to ``solve_ivp`` on each interval; defaults ``method='RK45'``,
        ``rtol=1e-7``, ``atol=1e-9`` (those of :func:`simulate`). The
        compiled engine takes ``rtol``, ``atol`` and ``max_step`` [s] only
        (and ``method='RK45'``).

    Returns
    -------
    control.TimeResponseData
        On the times `T`, in the order and with the names of
        :func:`closed_loop`'s: ``outputs`` the plant's outputs last first
        (``psi, r, v``), each actuator's output, then every controller's
        outputs, held as they reach the plant side (a name already taken is
        ``<name>_c`` for a single controller, ``<controller>_<name>`` for
        several: with an actuator of output ``tau`` the commanded moment is
        ``'tau_c'``); ``inputs`` the
        loop's inputs (``psi_d`` first); ``states`` the plant's, the
        actuators', then the controllers' (held between samples), named
        ``'<system>_<state>'``, then, with a delay, the held outputs
        ``'<controller>_<output>_d<j>'``; ``params`` every parameter value
        of the run. Attribute ``samples``: a ``TimeResponseData`` of the
        controllers at the sample instants, their inputs (one per signal
        name), outputs and states there (with a delay, the held outputs
        ``'<output>_d<j>'``), by the controllers' own names, prefixed
        ``'<controller>_'`` where two controllers share one (the names of
        ``sampled_controller(controller).state_labels`` for one); ``period``,
        ``delay`` (whole samples) and ``delay_time`` [s] (``delay * period``
        plus the fraction).

    Raises
    ------
    TypeError
        If `plant`, `actuator` or `controller` (or an entry of a sequence) is
        of the wrong kind, an argument has the wrong type, or a keyword is
        neither its own nor a solver option (``discretisation=`` would
        otherwise reach ``solve_ivp``, which only warns; the message suggests
        the near match).
    ValueError
        If `period` is not > 0, `delay` is not a whole number >= 0 (or its
        whole samples are given with a controller that is discrete already),
        `delay_time` is negative or given with `delay`, a discrete
        controller's ``dt`` differs from `period` (the message names the
        argument, its ``dt`` and the period), the parts do not join by the
        rule of :func:`closed_loop` (its messages), an input is unknown,
        `x0` / `params` are invalid, `engine` is not one of its choices, or
        ``engine='compiled'`` cannot run the loop (the message names why).
    SimulationError
        If the integration fails or the state becomes non-finite.

    See Also
    --------
    sampled_controller, closed_loop, simulate, simulate_sampled_batch

    Examples
    --------
    The paper's SMC run by a 20 Hz computer, from 1 rad off:

    >>> from auv_control import closed_loop, simulate_sampled, smc_controller, steering_plant
    >>> resp = simulate_sampled(steering_plant(), smc_controller(), 10.0, period=0.05,
    ...                         x0={"psi": 1.0})
    >>> resp.output_labels
    ['psi', 'r', 'v', 'tau', 's', 'e1']
    >>> resp.output_labels == closed_loop(steering_plant(), smc_controller()).output_labels
    True
    >>> abs(float(resp.outputs["psi"][-1])) < 1e-3, resp.samples.time[:3]
    (True, array([0.  , 0.05, 0.1 ]))

    A discrete controller written by a user, a proportional-derivative law:

    >>> import control as ct
    >>> pd = ct.nlsys(None, lambda t, x, u, p: [-30.0 * u[1] - 60.0 * (u[2] - u[0])],
    ...               inputs=["psi_d", "r", "psi"], outputs=["tau"], dt=0.05, name="pd")
    >>> resp = simulate_sampled(steering_plant(), pd, 10.0, period=0.05, x0=[0, 0, 1.0])
    >>> abs(float(resp.outputs["psi"][-1])) < 0.05
    True

    A guidance block in front of the SMC, both run at the samples: it turns a
    course ``chi_d`` into the heading ``psi_d`` the SMC reads.

    >>> from auv_control import Block
    >>> guide = Block("guide", inputs=["chi_d"], outputs=["psi_d"],
    ...               output=lambda t, x, u, p: [u[0]])
    >>> resp = simulate_sampled(steering_plant(), [guide, smc_controller()], 1.0,
    ...                         period=0.05, inputs={"chi_d": 0.5})
    >>> resp.input_labels, resp.samples.output_labels
    (['chi_d', 'd'], ['psi_d', 'tau', 's', 'e1'])
    """
    period = _check_period(period)
    delay, offset = _delays(delay, delay_time, period)
    limit = check_real("limit", limit, positive=True)
    times = _time_vector(T)
    side, ctrl, wiring = _sides(plant, controller, actuator, period, delay, discretization)
    given = given_inputs(psi_d, d, inputs)
    signals = _signals(given, wiring.inputs, times)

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
    samples = _sample_times(times[0], times[-1], period)
    plant_fed = set(wiring.side_free.values())
    kernel = select_engine(engine, side, ctrl, solver_options,
                           [k for k in plant_fed if callable(given.get(k))], samples.size)
    if kernel is None:
        states, held, cstates, cinputs, samples, _ = _hybrid(
            side, ctrl, wiring, times, period, signals, state0[:nxp], state0[nxp:],
            run_params, options, 1, limit, offset=offset,
        )
    else:
        columns = {}
        for name in plant_fed:  # numbers, or values on T (a table on the output times)
            values = _input_signal(name, given.get(name, 0.0), times)
            columns[name] = float(values[0]) if np.ptp(values) == 0 else ("table", values)
        states, held, cstates, cinputs, samples, _ = hybrid_compiled(
            kernel, side, ctrl, wiring, times, samples, signals, columns, state0[:nxp],
            state0[nxp:], run_params, options, 1, limit, offset=offset,
        )
    states, held, cstates, cinputs = states[:, 0], held[:, 0], cstates[:, 0], cinputs[:, 0]
    return _response(side, ctrl, wiring, times, signals, states, held, cstates, cinputs,
                     samples, run_params, period, delay, offset)


def _response(side, ctrl, wiring, times, signals, states, held, cstates, cinputs, samples,
              run_params, period, delay, offset):
    # The sample in force at each output time (right-continuous hold, `offset` late).
    commands = _held(held, _in_force(samples, times, offset))
    plant_u = [None] * len(side.inputs)
    for i, j in wiring.drives.items():
        plant_u[i] = commands[j]
    for i, name in wiring.side_free.items():
        plant_u[i] = signal_over(signals[name], times)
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
    outputs = np.array([y[i] if plant else commands[i] for plant, i in wiring.outputs])
    ext = np.array([signal_over(signals[name], times) for name in wiring.inputs]).reshape(
        len(wiring.inputs), times.size)
    resp = ct.TimeResponseData(
        times, outputs, np.vstack([states, cstates[:, _in_force(samples, times)]]), ext,
        output_labels=list(wiring.labels), state_labels=list(side.names + ctrl.names),
        input_labels=list(wiring.inputs), sysname=f"{ctrl.name}_sampled_loop",
        params=dict(run_params),
    )
    # The computer's own names, prefixed '<controller>_' where two controllers share one.
    own = [s if ctrl.shorts.count(s) == 1 else full
           for s, full in zip(ctrl.shorts, ctrl.names, strict=True)]
    resp.samples = ct.TimeResponseData(
        samples, held, cstates, cinputs[[j for _, j in wiring.sample_inputs]],
        output_labels=list(ctrl.outputs), state_labels=own,
        input_labels=[name for name, _ in wiring.sample_inputs], sysname=ctrl.name,
        params=dict(run_params),
    )
    resp.params = dict(run_params)
    resp.period, resp.delay, resp.delay_time = period, delay, delay * period + offset
    return resp
