r"""Monte Carlo robustness study over a box of plant coefficients.

The plant's coefficients are drawn in the box
:math:`[(1 - b)\,p_i, (1 + b)\,p_i]` around the nominal model (each
coefficient scaled by its own factor), the controller keeps the nominal model,
and the runs are simulated in chunks by :func:`simulate_batch`. Each run is
reduced to its metrics (:func:`metrics_from_arrays`) on the output grid of
:meth:`Scenario.times`, so that a run here and the same run through
:func:`run_scenario` give the same metrics; only those, and a coarse heading
envelope, are kept, so memory is bounded by the chunk size. Chunks can go to
any ``concurrent.futures.Executor``, pickled with ``cloudpickle``, the loop's
blocks with them. A run whose integration fails is marked diverged (``nan``
metrics) and the others go on.
"""

import concurrent.futures
import numbers
from collections.abc import Sequence

import numpy as np
from scipy.stats import qmc

from .._validation import check_choice, check_count, check_names, check_real
from ..blocks.protocol import block_of
from ..controllers.sliding_mode import CONTROLLERS
from ..simulation._discontinuous import refuse_batch
from ..simulation.batch import ENGINES, batch_kernel, batch_loop, batch_parts, simulate_batch
from ..simulation.batch_inputs import steering_coefficients
from ..simulation.response import SimulationError
from ..vehicles.parameters import SteeringParameters, check_parameters
from ._montecarlo_setup import _setup
from ._montecarlo_tasks import MonteCarloResult, chunk_bounds, collect, merge_envelope, nearest
from .metrics import METRIC_KEYS, metrics_from_arrays
from .scenario import UNCERTAIN

__all__ = ["monte_carlo", "MonteCarloResult"]


SAMPLERS = ("uniform", "corners", "lhs")

#: Percentiles [%] of the heading envelope (with the min and max).
PERCENTILES = (5.0, 25.0, 50.0, 75.0, 95.0)

#: Most runs of a chunk by default: the cheapest per run of the numpy engine's
#: batched solve (smaller chunks pay its per-call overhead more often, larger ones
#: the per-run tolerance's extra steps); the compiled engine hardly cares.
CHUNK_SIZE = 2000

#: Default convergence threshold [rad] on the final and steady-state |e1|.
THRESHOLD = 0.01

#: Default length [s] of the final window of the steady-state error.
TAIL = 5.0

def _check_seed(seed):
    if seed is None:
        return int(np.random.SeedSequence().entropy)
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral):
        raise TypeError(f"seed must be a non-negative int or None, got {seed!r}")
    if seed < 0:
        raise ValueError(f"seed must be >= 0, got {seed!r}")
    return int(seed)


def _sample_factors(n, k, box, sampler, seed):
    """Draw `n` factor vectors in ``[1 - box, 1 + box]^k`` (private helper)."""
    rng = np.random.default_rng(seed)
    if sampler == "uniform":
        unit = rng.random((n, k))
    elif sampler == "lhs":
        unit = qmc.LatinHypercube(d=k, rng=rng).random(n)
    else:
        total = 2**k
        picks = np.arange(total) if n == total else rng.choice(total, size=n, replace=False)
        unit = ((picks[:, None] >> np.arange(k)) & 1).astype(float)
    return 1.0 + box * (2.0 * unit - 1.0)


def _simulate_runs(kwargs, coefficients, gains, model, runs):
    """Simulate `runs` (indices into `coefficients`), halving around failures.

    `gains` are the controller's parameters of every run. Returns the pairs
    ``(indices, BatchResult)`` of the runs that integrated and the indices of
    those that failed on their own (diverged).
    """
    part = {f: v[runs] for f, v in coefficients.items()} | gains
    try:
        return [(runs, simulate_batch(params=part, model=model, **kwargs))], []
    except SimulationError:
        if runs.size == 1:
            return [], [int(runs[0])]
    half = runs.size // 2
    done_a, failed_a = _simulate_runs(kwargs, coefficients, gains, model, runs[:half])
    done_b, failed_b = _simulate_runs(kwargs, coefficients, gains, model, runs[half:])
    return done_a + done_b, failed_a + failed_b


def _loop_signals(res, psi_d, command):
    """Heading error, sliding variable (zeros if the controller has none) and command."""
    e1 = res.outputs["e1"] if "e1" in res.outputs else res.psi - psi_d
    s = res.outputs["s"] if "s" in res.outputs else np.zeros_like(e1)
    return e1, s, res.outputs[command]


def _run_chunk(task):
    """Simulate one chunk and reduce it to metrics and envelope data (picklable)."""
    kwargs, coefficients, gains, model, grid, keep, tail, command = task
    size = len(next(iter(coefficients.values())))
    done, failed = _simulate_runs(kwargs, coefficients, gains, model, np.arange(size))
    metrics = {key: np.full(size, np.nan) for key in METRIC_KEYS}
    final, initial = np.full(size, np.nan), np.full(size, np.nan)
    psi = np.full((size, grid.size), np.nan)
    diverged = np.zeros(size, dtype=bool)
    diverged[failed] = True
    for runs, res in done:
        # A run past the divergence bound never gets here: simulate_batch
        # raises for it and _simulate_runs isolates it (counted, not averaged).
        reference = kwargs["psi_d"] if kwargs["psi_d"] is not None else kwargs["inputs"]["psi_d"]
        e1, s, u = _loop_signals(res, reference, command)
        values = metrics_from_arrays(res.time, e1, s, u, gains.get("eps", 1.0), tail=tail)
        if "s" not in res.outputs:  # no sliding variable, no reaching time
            values["reaching_time"] = np.full(runs.size, np.nan)
        for key in METRIC_KEYS:
            metrics[key][runs] = values[key]
        final[runs] = np.abs(e1[:, -1])
        initial[runs] = np.abs(e1[:, 0])
        psi[runs] = res.psi[:, grid]
    ok = psi[~diverged]
    count = ok.shape[0]
    mean = ok.mean(axis=0) if count else np.zeros(grid.size)
    return {
        "metrics": metrics,
        "final_error": final,
        "initial_error": initial,
        "diverged": diverged,
        "min": ok.min(axis=0) if count else np.full(grid.size, np.inf),
        "max": ok.max(axis=0) if count else np.full(grid.size, -np.inf),
        "mean": mean,
        "m2": ((ok - mean) ** 2).sum(axis=0),
        "count": count,
        "runs": size,
        "psi": psi if keep else None,
    }


def monte_carlo(
    n, box=0.2, sampler="uniform", seed=None, controller=None, scenario=None, *,
    plant=None, actuator=None, coefficients=None, model=None, duration=None, tail=TAIL,
    threshold=THRESHOLD,
    executor=None, workers=None, chunk_size=None, keep_psi=None, grid=201,
    progress=None, period=None, delay=0, engine="auto",
):
    r"""Monte Carlo study of the heading loop over a box of plant coefficients.

    Draws `n` plants whose uncertain coefficients are each scaled by a
    factor in ``[1 - box, 1 + box]``, simulates the closed loop of each with
    the controller on the nominal `model` (:func:`simulate_batch`, in chunks),
    and reduces every run to its metrics (:func:`metrics_from_arrays`).

    Parameters
    ----------
    n : int or None
        Number of runs, >= 1. With ``sampler='corners'``, at most ``2**k``
        (k uncertain coefficients); ``None`` means all ``2**k`` corners.
    box : float, optional
        Relative half-width of the box, ``0 < box < 1`` (default 0.2: the
        paper's "20 %").
    sampler : {'uniform', 'corners', 'lhs'}, optional
        ``'uniform'`` (default): independent uniform factors in the box;
        ``'corners'``: factors exactly ``1 +- box``, all ``2**k`` corners or
        `n` distinct ones drawn at random; ``'lhs'``: a Latin hypercube
        (``scipy.stats.qmc.LatinHypercube``), one sample in each of the `n`
        equal strata of every coefficient's range.
    seed : int, optional
        Seed of the ``numpy.random.Generator`` that draws the samples, >= 0.
        Default: fresh entropy, recorded in ``settings['seed']`` so the study
        can be repeated.
    controller : {'smc', 'ismc'} or Block, optional
        Controller; default the scenario's (``'smc'`` for the default). A
        controller block of your own (a :class:`Block` or a system built from
        one) brings its own gains: the scenario's gains and law are then not
        used, and the reaching time is NaN unless it has an output ``s``.
    scenario : str, dict or Scenario, optional
        What every run does: initial state, reference, disturbance, gains
        and horizon. Default: the paper's nominal case, psi(0) = 1 rad,
        psi_d = 0, no disturbance, ``a1 = 1``, ``beta = 20``, ``eps = 0.5``
        (``a2 = 0.25`` for the ISMC), 20 s. A dict overrides some of these by
        key: ``'name'``, ``'duration'`` [s], ``'dt'`` [s] (output spacing
        after the first 0.5 s, as :class:`Scenario`; default 0.05),
        ``'x0'`` (v [m/s], r [rad/s], psi [rad]), ``'psi_d'`` [rad] (a
        number, or a reference over time: an array of one value per output
        time or a callable of ``t``, interpolated linearly between the output
        times as :func:`simulate_batch` does),
        ``'d'``, ``'d_amplitude'`` [N·m], ``'d_frequency'`` [rad/s] (default
        1, eq. 20: ``d_amplitude`` alone is a cosine of 1 rad/s),
        ``'gains'`` (dict of some of ``a1`` [1/s], ``beta`` [rad/s²],
        ``eps`` [rad/s]; the others keep their defaults), ``'a2'`` [1/s²],
        ``'law'``, ``'controller'``, ``'model'``. A :class:`Scenario` of the
        reproduction study, or its name (see :func:`scenarios`), sets all of
        them; its own ``perturbation`` is replaced by the box.
    plant : Block, optional
        The plant (a :class:`Block` or a system built from one); default the
        paper's plant on `model`. The box is then around its parameters'
        defaults.
    actuator : Block, optional
        An actuator between controller and plant, as for :func:`closed_loop`.
    coefficients : sequence of str, optional
        The uncertain coefficients (field names of
        :class:`SteeringParameters`, or parameter names of `plant`). Default:
        all but the speed ``u0``: ``m, I_z, X_udot, Y_vdot, Y_rdot, N_rdot,
        Y_v, Y_r, N_v, N_r`` for the paper's plant.
    model : SteeringParameters, optional
        The nominal model, the box's centre and the controller's model;
        default the scenario's (:meth:`SteeringParameters.paper` for the
        default).
    duration : float, optional
        Simulated time [s], at least ``2 * tail``; default the scenario's
        (20 s for the default).
    tail : float, optional
        Length [s] of the final window over which the steady-state error is
        measured, > 0 and at most ``duration / 2`` (default 5 s).
    threshold : float, optional
        Convergence threshold [rad], > 0 (default 0.01 rad = 0.57 deg).
    executor : concurrent.futures.Executor, optional
        Runs the chunks (``executor.submit``), e.g. a ``ThreadPoolExecutor``,
        a ``ProcessPoolExecutor`` or a ``dask.distributed`` client's
        ``get_executor()``. Default: in this process. A chunk sent to
        another process is pickled with ``cloudpickle``: the blocks (systems
        are turned into their blocks first) and a callable ``d`` travel by
        value, lambdas and closures included; a worker needs this package
        and cloudpickle installed.
    workers : int, optional
        Convenience: run on a ``ProcessPoolExecutor`` of this many processes,
        >= 1 (not together with `executor`), the chunks shipped as above.
    chunk_size : int, optional
        Runs per batched solve, >= 1 (the last chunk holds the rest).
        Default: ``n`` split into ``ceil(n / 2000)`` chunks as even as can
        be, at most 2,000 runs each (the cheapest size per run for the
        numpy engine); the layout depends on ``n`` alone, never on the
        executor or the number of workers. Memory per chunk, in the process
        that simulates it, is about ``chunk_size * n_t * 150`` bytes,
        ``n_t`` the output times (641 for 20 s). With the numpy engine the
        results depend on the layout within the solver's tolerance (the
        runs of a chunk share their steps), with the compiled engine not at
        all, and on the executor never.
    keep_psi : bool, optional
        Keep every run's heading on the coarse grid (``n * grid`` floats),
        which the envelope's percentiles need. Default: keep when
        ``n <= 20000``.
    grid : int, optional
        Points of the coarse heading grid, >= 2 (default 201).
    progress : callable, optional
        Called as ``progress(done, total)`` (runs) after each chunk.
    period : float, optional
        Sampling period [s] of the controller (its command held between the
        samples, :func:`simulate_sampled_batch`); default None, continuous.
    delay : int, optional
        Computation delay [samples], >= 0, with `period` (default 0).
    engine : {'auto', 'compiled', 'numpy'}, optional
        The batch engine of every chunk, as for :func:`simulate_batch`,
        chosen once for the whole study: ``'auto'`` (default) compiles when
        `n` is at least 1,000 and the loop can be compiled (numba installed,
        the loop traceable, no `period`), so that every chunk, whatever its
        size, runs the same engine. The loop is compiled in the calling
        process first, so that workers load it from the cache.

    Returns
    -------
    MonteCarloResult
        Per-run factors, coefficients, metrics, final error and convergence,
        the heading envelope, and ``summary``, a dict with ``'runs'``,
        ``'converged'`` (count), ``'fraction_converged'``, ``'threshold'``
        [rad], ``'diverged'`` (count of runs that diverged), and
        ``'worst_settling_time'`` and
        ``'worst_steady_state_error'``, each a dict with the ``'run'`` index,
        its ``'value'`` (s or rad), ``'factors'`` and ``'params'`` (by name).

    Raises
    ------
    TypeError
        If an argument has the wrong type (`n`, `seed`, `chunk_size`,
        `workers` not int, `executor` not an Executor, `model` not a
        SteeringParameters, `progress` not callable).
    ValueError
        If a value is out of range, `duration` is shorter than
        ``2 * tail``, a name (`sampler`, `controller`, a coefficient, a
        scenario, a gain) is unknown, or both `executor` and `workers` are
        given; or, before any run, if a block of the loop switches
        discontinuously under the study's parameters (its
        ``Block.discontinuous`` gives a reason: the super-twisting's
        ``sgn S``, ``eps = 0``) and no `period` is given: an adaptive
        solver's step collapses at every sign change, so the study would not
        finish. The message names the block and the remedy,
        ``period=0.001`` (the controller sampled).

    Notes
    -----
    A run has *converged* when its final ``|e1|`` and its steady-state error
    (max ``|e1|`` over the last `tail` seconds, a window that ends with the
    final sample, so the second bounds the first) are at most `threshold`
    and, if it starts off the reference (``e1(0) != 0``), it settled (a
    finite 2 % settling time). A run from ``e1(0) = 0`` (disturbance
    rejection from rest) has a settling band of width 0 and no settling time
    (``nan``), so only the error conditions apply to it. The worst settling time
    counts a run that never settled as infinitely slow.

    A run whose integration fails (:class:`SimulationError`: it diverged) is
    found by halving its chunk until it is alone; that includes a run that
    integrates but runs away (a state or output beyond the divergence bound
    of :func:`simulate_batch`, 1e6 in its SI unit: finite numbers of no
    meaning). It is marked in
    ``diverged``, has ``nan`` metrics and final error, has not converged,
    counts as infinitely bad in the worst cases, and is left out of the
    envelope; the other runs go on. Halving re-simulates the runs that
    shared a chunk with it, with the per-run tolerance of the smaller batch,
    so their metrics change within the solver's tolerance.

    Metrics are computed on the output grid of :meth:`Scenario.times` (every
    2 ms over the first 0.5 s, then every ``dt``), the grid of
    :func:`run_scenario`, so a run here and the same run there give the
    same metrics to the solver's tolerance.

    The samples are all drawn up front from `seed` (``n * k`` floats), so the
    chunks carry no random state: serial, thread, process and dask runs, on
    any number of workers, give identical results.

    Examples
    --------
    >>> from auv_control import monte_carlo
    >>> mc = monte_carlo(20, box=0.2, sampler="lhs", seed=3, duration=10.0)
    >>> mc.summary["fraction_converged"]
    1.0
    >>> sorted(mc.summary["worst_settling_time"])
    ['factors', 'params', 'run', 'value']
    """
    check_choice("sampler", sampler, SAMPLERS)
    named = controller is None or isinstance(controller, str)
    if controller is not None and named:
        check_choice("controller", controller, CONTROLLERS)
    # Blocks from here on: they, never python-control systems, go to the workers.
    if not named:
        controller = block_of(controller, "controller")
    plant = None if plant is None else block_of(plant, "plant")
    actuator = None if actuator is None else block_of(actuator, "actuator")
    box = check_real("box", box, positive=True)
    if not box < 1:
        raise ValueError(f"box must be < 1 (a factor 1 - box must stay positive), got {box!r}")
    if model is not None:  # None: the scenario's model
        model = check_parameters("model", model)
    fields = SteeringParameters.fields() if plant is None else tuple(plant.params)
    if coefficients is None:
        coefficients = UNCERTAIN if plant is None else tuple(
            f for f in fields if f != "u0")
    if isinstance(coefficients, str) or not isinstance(coefficients, Sequence):
        raise TypeError(
            f"coefficients must be a sequence of field names, got {coefficients!r}"
        )
    coefficients = tuple(coefficients)
    if not coefficients:
        raise ValueError("coefficients must name at least one coefficient")
    check_names("coefficients", coefficients, fields)
    if len(set(coefficients)) != len(coefficients):
        raise ValueError(f"coefficients has a name twice: {coefficients!r}")
    k = len(coefficients)
    if n is None and sampler == "corners":
        n = 2**k
    n = check_count("n", n)
    if sampler == "corners" and n > 2**k:
        raise ValueError(
            f"n = {n} exceeds the {2**k} corners of a box in {k} coefficients; "
            "use n <= 2**k or n=None for all corners"
        )
    seed = _check_seed(seed)
    threshold = check_real("threshold", threshold, positive=True)
    if chunk_size is not None:
        chunk_size = check_count("chunk_size", chunk_size)
    grid = check_count("grid", grid)
    if grid < 2:
        raise ValueError(f"grid must be >= 2 points, got {grid}")
    if keep_psi is None:
        keep_psi = n <= 20_000
    if not isinstance(keep_psi, bool):
        raise TypeError(f"keep_psi must be True, False or None, got {keep_psi!r}")
    if progress is not None and not callable(progress):
        raise TypeError(f"progress must be a callable progress(done, total), got {progress!r}")
    if executor is not None and workers is not None:
        raise ValueError("give executor or workers, not both")
    if executor is not None and not isinstance(executor, concurrent.futures.Executor):
        # dask's ClientExecutor subclasses Executor as well.
        raise TypeError(
            f"executor must be a concurrent.futures.Executor, got {type(executor).__name__}"
        )
    if workers is not None:
        workers = check_count("workers", workers)
    setup = _setup(scenario, controller if named else None, duration, tail)
    kwargs, tail = setup["kwargs"], setup["tail"]
    if period is not None:  # the sampled-data loop
        kwargs = {**kwargs, "period": period, "delay": delay}
    if model is None:
        model = SteeringParameters.paper() if setup["model"] is None else setup["model"]
    gains = setup["gains"] if named else {}  # a controller block brings its own
    if named:  # the scenario's controller: its law on the nominal model, gains in params
        controller = block_of(CONTROLLERS[setup["controller"]](model, law=setup["law"]))
    kwargs |= {"controller": controller, "plant": plant, "actuator": actuator}
    loop, _, command = batch_loop(plant, controller, actuator, model=model)
    # What the metrics need of each run; simulate_batch drops the rest as it goes.
    kwargs["keep"] = tuple(k for k in loop.outputs if k in ("psi", "e1", "s", command))

    factors = _sample_factors(n, k, box, sampler, seed)
    nominal = model.as_dict() if plant is None else dict(plant.params)
    params = {f: np.full(n, float(nominal[f])) for f in fields}
    for j, name in enumerate(coefficients):
        params[name] = nominal[name] * factors[:, j]
    if plant is None:
        steering_coefficients("the sampled coefficients", params, model)  # each run valid
    # A switching block (sgn S) would grind the adaptive solver: refused before any run
    # (and before the loop is compiled or a chunk reaches a worker).
    plant_block, actuators, controllers = batch_parts(plant, controller, actuator, model=model)
    refuse_batch([plant_block, *actuators], controllers, {**loop.params, **params, **gains},
                 "monte_carlo", period, "the study's loop")
    kwargs["engine"] = _study_engine(engine, loop, n, period, kwargs)

    times = kwargs["T"]
    index = nearest(times, np.linspace(times[0], times[-1], grid))
    bounds = chunk_bounds(n, chunk_size, CHUNK_SIZE)
    tasks = [
        (kwargs, {f: v[a:b] for f, v in params.items()}, gains, model, index, keep_psi, tail,
         command)
        for a, b in zip(bounds[:-1], bounds[1:], strict=True)
    ]
    chunks = collect(_run_chunk, tasks, n, progress, executor=executor, workers=workers)

    metrics = {key: np.concatenate([c["metrics"][key] for c in chunks]) for key in METRIC_KEYS}
    final = np.concatenate([c["final_error"] for c in chunks])
    initial = np.concatenate([c["initial_error"] for c in chunks])
    diverged = np.concatenate([c["diverged"] for c in chunks])
    settled = np.isfinite(metrics["settling_time"]) | (initial == 0)
    # The window of the steady-state error ends at the last sample, so its
    # max bounds the final error: one test covers both conditions.
    converged = ~diverged & settled & (metrics["steady_state_error_max"] <= threshold)
    envelope = merge_envelope(chunks, times[index])
    psi = np.concatenate([c["psi"] for c in chunks]) if keep_psi else None
    if keep_psi and not diverged.all():
        envelope["percentiles"] = dict(
            zip(PERCENTILES, np.percentile(psi[~diverged], PERCENTILES, axis=0), strict=True)
        )

    def worst(values):
        i = int(np.argmax(np.where(np.isnan(values), np.inf, values)))
        return {
            "run": i,
            "value": float(values[i]),
            "factors": {c: float(factors[i, j]) for j, c in enumerate(coefficients)},
            "params": {f: float(v[i]) for f, v in params.items()},
        }

    summary = {
        "runs": n,
        "converged": int(converged.sum()),
        "fraction_converged": float(converged.mean()),
        "threshold": threshold,
        "diverged": int(diverged.sum()),
        "worst_settling_time": worst(metrics["settling_time"]),
        "worst_steady_state_error": worst(metrics["steady_state_error_max"]),
    }
    # The reference as the study ran it: a number, or its values at the output times.
    reference = kwargs["psi_d"] if kwargs["psi_d"] is not None else (
        kwargs["inputs"]["psi_d"].tolist())
    settings = {
        "n": n, "box": box, "sampler": sampler, "seed": seed,
        "controller": setup["controller"] if named else controller.name,
        "scenario": setup["name"], "coefficients": list(coefficients),
        "duration": float(times[-1]), "dt": setup["dt"], "tail": tail, "threshold": threshold,
        "chunk_size": int(np.diff(bounds).max()), "psi_d": reference, "period": period,
        "delay": delay,
    }
    if np.ndim(reference) > 0:  # the times of its values, for the figures
        settings["reference_time"] = times.tolist()
    return MonteCarloResult(
        coefficients=coefficients, factors=factors, params=params, metrics=metrics,
        final_error=final, converged=converged, diverged=diverged, summary=summary,
        envelope=envelope, psi=psi, settings=settings,
    )


def _study_engine(engine, loop, n, period, kwargs):
    """The one engine of every chunk ('compiled' or 'numpy'), compiling the loop here."""
    check_choice("engine", engine, ENGINES)
    if period is not None:
        if engine == "compiled":
            raise ValueError("engine='compiled' cannot run a sampled controller (period); "
                             "use engine='numpy' or 'auto'")
        return "numpy"
    kernel = batch_kernel(engine, loop, "RK45", "per-run", callable(kwargs.get("d")), n)
    return "numpy" if kernel is None else "compiled"
