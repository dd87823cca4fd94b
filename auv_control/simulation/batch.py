r"""Batched simulation: N closed loops of blocks integrated in one vectorised solve.

Each of the ``N`` runs is the closed loop of :func:`closed_loop` (a plant,
optional actuator and a controller, all :class:`Block`\ s, joined by the same
signal rule), with its own parameters (plant coefficients, gains), initial
state and inputs (reference, disturbance, any loop input, constant or varying
in time: :mod:`.batch_inputs`). The loop is composed with :func:`compose`;
the state of the batch is one flat vector, state by state
(``v_1..v_N, r_1..r_N, psi_1..psi_N[, z_1..z_N]`` for the paper's plant and
the ISMC), integrated by a single ``scipy.integrate.solve_ivp`` whose
right-hand side is :func:`batch_derivatives`: the blocks' own array equations
on arrays of shape ``(N,)``. The controller's nominal model is closed over,
never mixed with the plant's parameters; its gains are its block's parameters.

This module checks the arguments and builds the loop; ``_batch_engines.py``
solves it (chunks, the numpy and compiled engines, the sampled loop) and
``_batch_result.py`` holds the result.
"""

import dataclasses
import numbers
from collections.abc import Mapping, Sequence

import numpy as np

from .._validation import check_choice, check_count, check_names, check_real
from ..blocks.loop import loop_block, loop_structure
from ..blocks.loop_rule import as_parts
from ..blocks.protocol import block_of
from ..blocks.trace import TraceError
from ..controllers.sliding_mode import CONTROLLERS
from ..vehicles.parameters import SteeringParameters, check_parameters
from ..vehicles.plant import steering_plant
from ._batch_engines import solve_chunks
from ._batch_result import BatchResult
from ._discontinuous import refuse_batch
from .batch_inputs import (
    BatchInputs,
    batch_size,
    given_inputs,
    initial_array,
    initial_states,
    per_run,
    steering_coefficients,
)
from .kernel import compile_loop, compiled_available
from .response import DEFAULT_SOLVER, DIVERGENCE_LIMIT, _time_vector

__all__ = ["simulate_batch", "BatchResult"]

TOLERANCES = ("per-run", "pooled")
ENGINES = ("auto", "compiled", "numpy")
#: The smallest batch that ``engine='auto'`` compiles: below it the numpy engine
#: costs less than a loop's first compilation (seconds; cached afterwards).
AUTO_COMPILED_RUNS = 1000
METHODS = ("RK45", "DOP853", "RK23")

#: Runs x output times of one solve by default: its solver and output arrays
#: take some 150 bytes each at their peak for the paper's loop (about 300 MB).
CHUNK_POINTS = 2_000_000

#: Most runs in one solve by default: beyond some 2,000 runs the per-run
#: tolerance's extra steps outweigh the per-call overhead they share.
MAX_CHUNK = 2_000

#: The gains of the named controllers, the signs their values must have
#: (checked run by run, as ``smc_controller`` checks one: ``eps = 0`` is the
#: relay sgn S, which only a sampled batch runs).
GAIN_SIGNS = {"a1": {"positive": True}, "a2": {"nonnegative": True},
              "beta": {"positive": True}, "eps": {"nonnegative": True}}


def _blocks(value, argument):
    """Blocks from one block (or system built from one), a sequence of them, or None."""
    parts = as_parts(value, argument)
    return [block_of(system, f"{argument}[{i}]" if len(parts) > 1 else argument)
            for i, system in enumerate(parts)]


def batch_parts(plant=None, controller="smc", actuator=None, *, model=None):
    """The blocks ``[plant, actuators, controllers]`` of :func:`batch_loop` (guidance first)."""
    model = check_parameters("model", model)
    if isinstance(controller, str):
        check_choice("controller", controller, CONTROLLERS)
        controller = CONTROLLERS[controller](model)
    return [
        block_of(steering_plant(model) if plant is None else plant, "plant"),
        _blocks(actuator, "actuator"),
        _blocks(controller, "controller"),
    ]


def batch_loop(plant=None, controller="smc", actuator=None, *, model=None):
    """The closed loop of the batch engine, as a composed :class:`Block`.

    `plant`, `controller` and `actuator` are Blocks or systems built from
    them (`controller` and `actuator` also sequences of them, as
    :func:`closed_loop` takes them); ``None`` for the plant is
    :func:`steering_plant` on `model`, a name for the controller is the SMC
    or ISMC on `model` with its default law (its gains are the block's
    parameters). Returns ``(loop, controller_name, command)``: the loop's
    states keep the blocks' own names (``v, r, psi, z``) where these are
    unique; `command` is the loop output that drives the plant's first
    driven input (``'tau'`` for the paper's loop), the controller's name
    that of the last controller.
    """
    name = controller if isinstance(controller, str) else None
    plant, actuators, controllers = batch_parts(plant, controller, actuator, model=model)
    structure = loop_structure(plant, controllers, actuators)
    blocks = structure.systems
    # States by the blocks' own names where they are unique ('v', 'r', 'psi', 'z').
    short = [state for block in blocks for state in block.states]
    loop = loop_block(blocks, structure, "batch")
    if len(set(short)) == len(short):
        loop = dataclasses.replace(loop, states=short)
    _, source, actuated = structure.commands[0]
    if actuated is not None:  # the actuator's output: what reaches the plant
        source = f"{actuated.split('.', 1)[0]}.{structure.command}"
    return loop, name or controllers[-1].name, structure.output_of(source)


def simulate_batch(
    T, params=None, *, controller="smc", plant=None, actuator=None, model=None, x0=None,
    psi_d=None, d=None, d_amplitude=0.0, d_frequency=1.0, inputs=None,
    method="RK45", rtol=DEFAULT_SOLVER["rtol"], atol=DEFAULT_SOLVER["atol"],
    tolerance="per-run", max_step=None, limit=DIVERGENCE_LIMIT, period=None, delay=0,
    engine="auto", keep=None, chunk=None,
):
    r"""Simulate N closed heading loops, vectorised: one ODE solve per chunk of runs.

    Run ``i`` is the loop ``closed_loop(plant, controller, actuator=actuator)``
    with parameters ``P_i`` (plant coefficients, the controller's gains: any
    parameter of the loop's blocks), reference
    ``psi_d[i]``, disturbance ``d_i(t) = d[i] + d_amplitude[i] cos(d_frequency[i] t)``
    and any loop input given in `inputs` (constant or varying in time); every
    loop input not given is 0. Every per-run argument is a number (the same
    for all runs) or an array of shape ``(N,)``; ``N`` is their common length
    (1 if all are numbers). By default the loop is the paper's:
    :func:`steering_plant` and the SMC or ISMC built on the nominal `model`
    (with its default law; another law, boundary layer or heading wrap is a
    controller block: ``controller=smc_controller(model, law="printed")``).

    Parameters
    ----------
    T : array_like or float
        Output times [s], strictly increasing; a number is the final time,
        sampled every 0.01 s from 0.
    params : SteeringParameters, list of SteeringParameters or dict, optional
        For the default plant, the plants' coefficients: one set for all runs,
        one per run, or a dict by field name of numbers or arrays of shape
        ``(N,)`` (fields it lacks keep the value of `model`). Default:
        `model`. As a dict it may also hold any other parameter of the loop's
        blocks, each a number or an array of shape ``(N,)``: the gains of the
        named controllers (``'a1'`` [1/s], > 0, default 1; ``'beta'``
        [rad/s²], > 0, default 20; ``'eps'`` [rad/s], >= 0, default 0.5, 0
        the relay ``sgn S`` (only with `period`, see Raises); for
        the ISMC ``'a2'`` [1/s²], >= 0, default 0.25), or those of a
        controller block of your own. With a `plant` block: a dict of the
        loop's parameters.
    controller : {'smc', 'ismc'} or Block, optional
        The SMC (9)-(14) or the ISMC (21)-(22) with the corrected law
        (default ``'smc'``), or any controller block (a :class:`Block`, or a
        system built from one, such as :func:`smc_controller` with another
        `law`, `boundary` or `wrap`) that :func:`closed_loop` accepts.
    plant : Block, optional
        The plant (a :class:`Block` or a system built from one, such as
        :func:`steering_plant` returns); default the paper's plant on `model`.
    actuator : Block, optional
        An actuator between controller and plant, as for :func:`closed_loop`.
    model : SteeringParameters, optional
        The named controllers' nominal model, and the default plant's
        coefficients (default :meth:`SteeringParameters.paper`); the
        controller keeps it whatever `params`.
    x0 : array_like, shape (k,) or (N, k), optional
        Initial states of the loop (``v [m/s], r [rad/s], psi [rad][, z
        [rad·s]]`` for the paper's loop); the first ``k`` states, the others
        0 (so ``[0, 0, 1]`` suits both controllers). Default all 0.
    psi_d : float or array_like, optional
        Desired heading [rad], constant in time (default 0); one that varies
        in time goes in `inputs`.
    d : float, array_like or callable, optional
        Constant disturbance [N·m], or a callable ``d(t)`` returning a number
        or an array of shape ``(N,)`` [N·m], evaluated wherever the solver
        asks (numpy engine only; in `inputs` it is sampled at `T` instead and
        runs on both engines). Default 0.
    d_amplitude : float or array_like, optional
        Amplitude [N·m] of a cosine disturbance added to `d` (or to
        ``inputs['d']``), exact in time (default 0; the paper's Fig. 6 uses 2).
    d_frequency : float or array_like, optional
        Its angular frequency [rad/s], >= 0 (default 1, the paper's eq. (20)
        ``d1 = 2 cos t``, as :class:`Scenario`); 0 makes the cosine a
        constant ``d_amplitude``.
    inputs : Mapping of str to signal, optional
        Any of the loop's inputs by name (``psi_d``, ``d``, ``r_d``, a
        feedforward of your controller block, ...), each a number (all runs),
        an array of shape ``(N,)`` (one constant per run), an array over time
        of shape ``(n_t,)`` (all runs) or ``(N, n_t)`` (one row per run),
        sampled at the times `T`, or a callable ``f(t)`` returning a number
        or an array of shape ``(N,)``, sampled at `T` (see Notes). An array of
        ``n_t`` values is over time; when ``N = n_t`` too, give ``(N, n_t)``.
        `psi_d` and `d` may be given here or as their arguments, not both.
    method : {'RK45', 'DOP853', 'RK23'}, optional
        Explicit ``solve_ivp`` method (default ``'RK45'``, as :func:`simulate`).
    rtol, atol : float, optional
        Relative and absolute tolerances, > 0, meant per run: defaults 1e-7
        and 1e-9 [state units], those of :func:`simulate`. See Notes.
    tolerance : {'per-run', 'pooled'}, optional
        How `rtol` and `atol` apply to the batch (see Notes); default
        ``'per-run'``.
    max_step : float, optional
        Largest step [s], > 0. Default, as :func:`simulate`: when an input of
        `inputs` varies in time, the smallest spacing of `T`, so that no
        change of it is stepped over; else no limit. Set it below the width of
        any pulse in a callable `d`.
    limit : float, optional
        Divergence bound, > 0, as for :func:`simulate`: a run whose state or
        output passes it in magnitude (in its SI unit) has diverged, and the
        batch raises :class:`SimulationError` naming it (default 1e6).
    period : float, optional
        Sampling period [s], > 0: run the controller sampled, its command held
        between the samples (:func:`simulate_sampled_batch`); default None,
        the continuous loop.
    delay : int, optional
        Computation delay [samples], >= 0, with `period` (default 0).
    engine : {'auto', 'compiled', 'numpy'}, optional
        ``'compiled'``: the loop's equations traced (:func:`trace_block`)
        and compiled with numba, every run integrated with its own RK45
        steps (:func:`compile_loop`); needs numba (``pip install
        'auv_control[fast]'``), ``method='RK45'``, ``tolerance='per-run'``,
        a `d` that is not a callable and no `period`. ``'numpy'``: one
        vectorised ``solve_ivp`` of all runs, for every loop and option.
        ``'auto'`` (default): compiled for 1,000 runs or more when all of
        that holds and the loop traces, else numpy (a smaller batch costs
        less with numpy than a loop's first compilation). The result's
        ``engine`` says which ran.

    keep : sequence of str, optional
        What to keep, by name: outputs of the loop and states (default None:
        every output and every state, ``N (nx + n_out) n_t`` floats). A name
        that is an output is kept as that output (the paper's plant outputs
        its states ``v``, ``r``, ``psi``); a state that is no output (the
        ISMC's ``z``) as a row of ``states``. The rest is dropped chunk by
        chunk, so ``keep=("psi",)`` needs ``8 N n_t`` bytes for the result.
    chunk : int, optional
        Most runs in one solve, >= 1; the runs are split into chunks as even
        as can be, simulated one after another. Default: as many as keep
        ``chunk * n_t`` within 2e6 (about 300 MB of working arrays for the
        paper's loop), at most 2,000. See Notes.

    Returns
    -------
    BatchResult
        ``time`` (n_t,), ``states`` (N, nx, n_t) and the loop's outputs
        (N, n_t), as the IO closed loop gives them: ``psi``, ``r``, ``v``,
        ``tau``, ``s``, ``e1`` for the paper's loop. With `keep`, only the
        kept outputs, and ``states`` (N, k, n_t) holds the k kept states
        that are no outputs (k = 0 if none), named by ``state_labels``.

    Raises
    ------
    TypeError
        If an argument has the wrong type (a gain that is not a number or an
        array, `params` of another type, `d` returning something else, an
        entry of `inputs` that is no number, array or callable of numbers, a
        callable `psi_d`, a controller or plant that is not a block).
    ValueError
        If a value is out of range or not finite (the message names the
        argument, and the run for arrays: ``params['a1'][1]``), per-run
        arguments disagree on ``N``, a choice or a name in `params`, `keep`
        or `inputs` is unknown (the message lists the accepted ones: ``'a2'``
        is no parameter of the SMC), an input is given twice, or a nonzero
        `psi_d`, `d` or `d_amplitude` is given for a loop without that input.
        Also, before any integration, if a block of the loop switches
        discontinuously under the batch's parameters (its
        ``Block.discontinuous`` gives a reason: the super-twisting's
        ``sgn S``, ``eps = 0`` in any run) and no `period` is given: an
        adaptive solver's step collapses at every sign change, so the batch
        would not finish. The message names the block and the remedy, the
        controller sampled: ``period=0.001``, or
        ``simulate_sampled_batch(..., discretization='implicit')`` for no
        numerical chattering. With `period` only a plant or actuator block is
        refused so (the controllers run sampled).
    SimulationError
        If the integration fails, or a run's state or output becomes
        non-finite or passes `limit` (the loop diverged); it carries the time
        and the state of the offending run, whose index the message names.

    See Also
    --------
    simulate : the same loop, one run, through python-control.
    monte_carlo : a robustness study built on this function.
    BatchResult.to_response : the result as a python-control response.

    Notes
    -----
    ``solve_ivp`` accepts a step when the RMS over *all* ``nx N`` components
    of ``err_j / (atol + rtol |y_j|)`` is at most 1, and all runs share one
    step. With ``tolerance='pooled'`` `rtol` and `atol` go to ``solve_ivp``
    as given: one run's error may then be up to :math:`\sqrt{N}` times what
    it would be in a solve of its own, when the other runs are quiet. With
    ``'per-run'`` (default) both are divided by :math:`\sqrt{N}`, which
    guarantees that at every step each run on its own meets the criterion
    ``RMS_j <= 1`` of a single-run solve with `rtol` and `atol`; it costs
    about :math:`N^{1/10}` times more steps with RK45 (2x at N = 1000). The
    common step is the smallest any run needs, so batching runs of very
    different speed wastes steps.

    The runs are integrated in chunks of at most `chunk` runs, one solve per
    chunk, and ``'per-run'`` divides by the square root of the chunk's size,
    not of ``N``: the guarantee above is one solve's, and holds for each
    chunk as it stands; dividing by :math:`\sqrt{N}` would tighten a chunk's
    tolerance, and its cost, with the size of the whole batch and buy no
    run a better bound. So a chunked batch equals the unchunked one to the
    solver's tolerance, not bitwise (the tests check 1e-6 against the
    tolerances 1e-7 and 1e-9); a batch of at most `chunk` runs is one solve,
    as before chunks. With the same `chunk`, what is kept is exactly the
    same as in a batch that keeps everything. Memory is that of the kept
    arrays plus one chunk's working arrays, whatever ``N``.

    The compiled engine steps each run on its own, as one
    ``solve_ivp(method='RK45')`` of that run would (the same algorithm and,
    up to rounding, the same steps; the tests check the evaluation counts and
    the states), so its results agree with the numpy engine's to the
    solver's tolerance, not bitwise. Its first
    use of a loop compiles it (a few seconds); the machine code is cached on
    disk (see :mod:`auv_control.simulation.kernel`) for later calls and
    processes. Each run being stepped on its own, its results do not depend
    on the chunks at all.

    For one run, the result agrees with :func:`simulate` on the IO closed
    loop to the solvers' tolerance (the tests check 1e-6 with tight
    tolerances), inputs that vary in time included: as :func:`simulate` and
    python-control's ``input_output_response``, both engines sample every
    input of `inputs` at the output times `T`, callables included, and
    interpolate it linearly in between. A callable's detail between two
    times of `T` (a pulse, the peak of a fast sine) is therefore lost: give
    a finer `T` where the input changes fast.

    Examples
    --------
    Three vehicles, from 1 rad, with the yaw damping ``N_r`` 20 % low,
    nominal and 20 % high; the SMC keeps the nominal model:

    >>> import numpy as np
    >>> from auv_control import SteeringParameters, simulate_batch
    >>> p = SteeringParameters.paper()
    >>> res = simulate_batch(np.linspace(0, 10, 101), {"N_r": p.N_r * np.array([0.8, 1, 1.2])},
    ...                      x0=[0, 0, 1.0])
    >>> res.psi.shape
    (3, 101)
    >>> bool(np.all(np.abs(res.psi[:, -1]) < 1e-3))
    True

    A controller block of your own, here a PD law with two gains per run:

    >>> from auv_control import Block
    >>> pd = Block("pd", inputs=["psi_d", "r", "psi"], outputs=["tau"],
    ...            output=lambda t, x, u, p: [-p["kp"] * (u[2] - u[0]) - p["kd"] * u[1]],
    ...            params={"kp": 60.0, "kd": 30.0})
    >>> res = simulate_batch(20.0, {"kp": np.array([30.0, 60.0])}, controller=pd,
    ...                      x0=[0, 0, 1.0])
    >>> res.output_labels, bool(np.all(np.abs(res.psi[:, -1]) < 1e-2))
    (('psi', 'r', 'v', 'tau'), True)

    A heading ramp of 0.1 rad/s for two slopes ``a1``, the reference given as
    a callable sampled at ``T``; with ``r_d = 0`` (its rate not fed forward)
    the error settles to ``-0.1 (1/a1 + eps/beta)`` rad:

    >>> res = simulate_batch(np.linspace(0, 20, 201), {"a1": np.array([1.0, 2.0])},
    ...                      inputs={"psi_d": lambda t: 0.1 * t})
    >>> res.e1[:, -1].round(4)
    array([-0.1025, -0.0525])

    A batch that keeps only the heading, in three chunks of 400 runs:

    >>> n = 1200
    >>> res = simulate_batch(np.linspace(0, 10, 11), {"N_r": p.N_r * np.linspace(0.8, 1.2, n)},
    ...                      x0=[0, 0, 1.0], keep=("psi",), chunk=500)
    >>> res.psi.shape, res.output_labels
    ((1200, 11), ('psi',))
    """
    times = _time_vector(T)
    named = isinstance(controller, str)
    check_choice("tolerance", tolerance, TOLERANCES)
    check_choice("engine", engine, ENGINES)
    check_choice("method", method, METHODS)
    rtol = check_real("rtol", rtol, positive=True)
    atol = check_real("atol", atol, positive=True)
    if max_step is not None and not (isinstance(max_step, numbers.Real)
                                     and not isinstance(max_step, bool)):
        raise TypeError(f"max_step must be None or a number of seconds, got {max_step!r}")
    if max_step is not None and not max_step > 0:
        raise ValueError(f"max_step must be > 0 s, got {max_step!r}")
    limit = check_real("limit", limit, positive=True)
    model = check_parameters("model", model)
    loop, name, _ = batch_loop(plant, controller, actuator, model=model)
    plant_block, actuators, controllers = batch_parts(plant, controller, actuator, model=model)

    if isinstance(params, Mapping):
        check_names("params", params, tuple(loop.params))
        fields = SteeringParameters.fields() if plant is None else ()
        extra = {k: v for k, v in params.items() if k not in fields}
        base = {k: v for k, v in params.items() if k in fields}
    elif params is not None and plant is not None:
        raise TypeError(
            "params must be a dict of the loop's parameters (numbers or arrays, one per run) "
            f"when a plant block is given; got {type(params).__name__}"
        )
    else:
        extra, base = {}, params
    values = {} if plant is not None else steering_coefficients("params", base, model)
    signs = GAIN_SIGNS if named else {}
    values |= {k: per_run(f"params[{k!r}]", v, **signs.get(k, {})) for k, v in extra.items()}
    # A switching block (sgn S) would grind the adaptive solver: refused before integrating.
    refuse_batch([plant_block, *actuators], controllers, {**loop.params, **values},
                 "simulate_batch", period)

    signals, sized = given_inputs(loop.inputs, times, inputs, psi_d, d)
    sized = {f"params[{k!r}]": v for k, v in values.items()} | sized
    for label, value in (("d_amplitude", d_amplitude), ("d_frequency", d_frequency)):
        sized[label] = per_run(label, value)
    x0 = initial_array(x0, sized)
    n_runs = batch_size(sized)
    labels = loop.states
    state0 = initial_states(x0, n_runs, labels)
    signals = BatchInputs.of(loop.inputs, times, signals, n_runs, d_amplitude, d_frequency)
    if max_step is None:  # as simulate: no change of a tabled input stepped over
        max_step = float(np.min(np.diff(times))) if signals.varies else np.inf
    kept_outputs, kept_states = _kept(keep, loop)
    chunk = _chunk_size(chunk, n_runs, times.size)
    if period is None and delay != 0:
        raise ValueError(f"delay = {delay!r} samples needs a sampling period; give period")
    solver = {"method": method, "rtol": rtol, "atol": atol, "max_step": max_step}
    sampled = kernel = None
    if period is not None:  # sampled-data control: simulation/sampled.py
        if engine == "compiled":
            raise ValueError("engine='compiled' cannot run a sampled controller (period); "
                             "use engine='numpy' or 'auto'")
        sampled = ((plant_block, actuators or None, controllers), name, period, delay)
    else:
        kernel = batch_kernel(engine, loop, method, tolerance, callable(d), n_runs)

    states, outputs, nfev = solve_chunks(
        loop, times, state0, values, signals, solver, tolerance == "per-run", limit, chunk,
        (kept_outputs, kept_states), sampled, kernel)
    state_labels = labels if kept_states is None else kept_states
    dropped = tuple(k for k in loop.outputs if k not in outputs)
    return BatchResult(time=times, states=states, outputs=outputs,
                       state_labels=tuple(state_labels), controller=name, nfev=nfev,
                       engine="compiled" if kernel else "numpy", dropped=dropped)


def _kept(keep, loop):
    """The outputs and the states to keep (None: all of them) of `keep`."""
    if keep is None:
        return None, None
    names = (keep,) if isinstance(keep, str) else keep
    if not isinstance(names, Sequence) or not all(isinstance(k, str) for k in names):
        raise TypeError(
            f"keep must be a sequence of names of the loop's outputs and states, got {keep!r}"
        )
    check_names("keep", names, tuple(loop.outputs) + tuple(loop.states))
    # An output is kept as an output (the paper's plant outputs its states v, r,
    # psi); a name that only a state has is kept as a row of `states`.
    outputs = tuple(k for k in loop.outputs if k in names)
    states = tuple(k for k in loop.states if k in names and k not in loop.outputs)
    return outputs, states


def _chunk_size(chunk, n_runs, n_t):
    """Runs per solve: `chunk`, or by default as many as CHUNK_POINTS allows."""
    if chunk is None:
        return max(1, min(n_runs, MAX_CHUNK, CHUNK_POINTS // n_t))
    return min(check_count("chunk", chunk), n_runs)


def batch_kernel(engine, loop, method, tolerance, callable_d, n_runs):
    """The compiled loop for `engine`, or None for the numpy engine."""
    if engine == "numpy" or (engine == "auto" and n_runs < AUTO_COMPILED_RUNS):
        return None

    reasons = []
    if method != "RK45":
        reasons.append(f"method={method!r} (it integrates with RK45)")
    if tolerance != "per-run":
        reasons.append(f"tolerance={tolerance!r} (each run has its own steps)")
    if callable_d:
        reasons.append("a callable d (it samples inputs at T: give it in inputs={'d': d})")
    if not compiled_available():
        reasons.append("numba, which is not installed (pip install 'auv_control[fast]')")
    if not reasons:
        try:
            return compile_loop(loop)
        except TraceError as err:
            reasons.append(str(err))
    if engine == "compiled":
        raise ValueError(f"engine='compiled' cannot run this batch: {'; '.join(reasons)}; "
                         "use engine='numpy' or 'auto'")
    return None
