"""Simulation of a plant or closed loop, with checked inputs and loud failures."""

import difflib
import numbers

import control as ct
import numpy as np

from .._validation import check_names, check_real, check_times
from ..blocks.protocol import ModelRangeError
from ..controllers.sliding_mode import GAINS, check_gains
from ..vehicles.parameters import SteeringParameters
from ._discontinuous import refuse_discontinuous
from .fused import fused_block, fused_response

__all__ = ["simulate", "SimulationError"]

#: Solver settings that suit a boundary-layer law: an explicit Runge-Kutta
#: pair with tolerances well below the boundary layer's scale.
DEFAULT_SOLVER = {"method": "RK45", "rtol": 1e-7, "atol": 1e-9}

#: The options of ``scipy.integrate.solve_ivp`` a caller may pass through (its
#: methods' own: the step bounds, and the implicit methods' Jacobian options).
SOLVER_OPTIONS = ("method", "rtol", "atol", "max_step", "first_step", "min_step",
                  "vectorized", "jac", "jac_sparsity", "lband", "uband")


def check_solver_options(options, caller, own=()):
    """Raise TypeError for a keyword that is no solver option, naming it (private helper).

    ``solve_ivp`` only *warns* about an option it does not know and runs on,
    so a misspelt keyword (``discretisation=``) would run as if it had not
    been given. `own` are the caller's other keywords, for the suggestion.
    """
    unknown = [key for key in options if key not in SOLVER_OPTIONS]
    if unknown:
        known = tuple(own) + SOLVER_OPTIONS
        hints = [f"{key!r} (did you mean {close[0]!r}?)" if (
            close := difflib.get_close_matches(key, known, n=1, cutoff=0.75)) else repr(key)
                 for key in unknown]
        raise TypeError(
            f"{caller} got unknown keyword(s) {', '.join(hints)}; the solver options it "
            f"passes to scipy.integrate.solve_ivp are {', '.join(SOLVER_OPTIONS)}"
        )
    return options

#: Output spacing [s] when `T` is given as a final time.
DEFAULT_DT = 0.01

#: A state or output whose magnitude passes this bound (in its SI unit: rad,
#: rad/s, m/s, N·m) has diverged. No heading loop of this package reaches it
#: while under control (the paper's SMC asks for at most 10^3 N·m), and a
#: loop that has lost control passes it long before floating point overflows:
#: an unstable plant (``N_r = +500``) grows as ``exp(60 t)`` and reaches it in
#: 0.2 s; a disturbance beyond the switching authority makes ``tau`` cancel a
#: runaway ``v r`` term and reach it within a few seconds. The integration
#: itself may then still "succeed" (finite numbers of no meaning), which is
#: why this bound, not only NaN, marks a failure.
DIVERGENCE_LIMIT = 1e6


def beyond_limit(values, limit=DIVERGENCE_LIMIT):
    """Boolean mask of the entries of `values` that are NaN, infinite or beyond `limit`.

    The one divergence test of :func:`simulate` and the Monte Carlo study
    (private helper; `values` any array, the mask has its shape).
    """
    with np.errstate(invalid="ignore"):
        return ~(np.abs(np.asarray(values, dtype=float)) <= limit)


class SimulationError(RuntimeError):
    """Raised when an integration fails or produces non-finite values.

    Parameters
    ----------
    message : str
        What went wrong.
    time : float
        Time [s] at which the integration broke (the last good point).
    state : dict
        State at that time, by state name.
    hint : str, optional
        What usually causes this and what to try.

    Attributes
    ----------
    time : float
        Time [s] at which the integration broke.
    state : dict
        The state there, by name.
    hint : str
        A suggestion, or an empty string.

    Examples
    --------
    >>> from auv_control import SimulationError
    >>> err = SimulationError("diverged", 1.5, {"psi": 1e9})
    >>> err.time, str(err)
    (1.5, 'diverged at t = 1.5 s')
    """

    def __init__(self, message, time, state, hint=""):
        self.time = float(time)
        self.state = dict(state)
        self.hint = hint
        text = f"{message} at t = {self.time:.6g} s"
        if hint:
            text += f"; {hint}"
        super().__init__(text)


def _time_vector(T):
    if isinstance(T, numbers.Real) and not isinstance(T, bool):
        if not (np.isfinite(T) and T > 0):
            raise ValueError(f"T must be a positive final time or an array of times, got {T!r}")
        return np.linspace(0.0, float(T), int(round(T / DEFAULT_DT)) + 1)
    return check_times("T", T)


def _numbers(name, value, what):
    """`value` as a float array; a string (or an array of them) is a TypeError."""
    shown = repr(value) if isinstance(value, (str, bytes)) else f"a {type(value).__name__}"
    try:
        array = np.asarray(value)
    except ValueError:  # a ragged sequence
        raise ValueError(
            f"input {name!r}: {what} must be numbers, got a ragged sequence"
        ) from None
    if array.dtype.kind in "SU":
        raise TypeError(
            f"input {name!r}: {what} must be numbers, got {shown} of strings"
            if array.ndim else f"input {name!r} must be a number, got {shown} (a string)"
        )
    try:
        return array.astype(float)
    except (TypeError, ValueError):
        raise TypeError(f"input {name!r}: {what} must be numbers, got {shown}") from None


def _input_signal(name, value, times):
    if callable(value):
        try:
            samples = _numbers(name, [value(t) for t in times], "the callable's values")
        except (TypeError, ValueError):
            raise TypeError(
                f"input {name!r}: the callable must return a number for each time t"
            ) from None
        if samples.shape != times.shape:
            raise ValueError(
                f"input {name!r}: the callable must return one number per time, "
                f"got shape {samples.shape[1:]}"
            )
    else:
        array = _numbers(name, value, "its values")
        try:
            samples = np.broadcast_to(array, times.shape)
        except ValueError:
            raise ValueError(
                f"input {name!r} must be a number, an array of {times.size} values "
                f"(one per time in T) or a callable of t; got shape {array.shape}"
            ) from None
    if not np.all(np.isfinite(samples)):
        raise ValueError(f"input {name!r} has non-finite values")
    return samples


def _short_names(system):
    """Map each state's name inside its subsystem ('psi' for 'auv_psi') to its index."""
    subsystems = getattr(system, "syslist", [system])
    names = [label for sub in subsystems for label in sub.state_labels]
    return {name: i for i, name in enumerate(names) if names.count(name) == 1}


def _initial_state(system, x0):
    n = system.nstates
    labels = list(system.state_labels)
    state = np.zeros(n)
    if x0 is None:
        return state
    if isinstance(x0, dict):
        # Full names ('auv_psi') or unambiguous short ones ('psi').
        lookup = _short_names(system) | {label: i for i, label in enumerate(labels)}
        check_names("x0", x0, lookup)
        for key, value in x0.items():
            state[lookup[key]] = check_real(f"x0[{key!r}]", value)
    else:
        try:
            values = np.asarray(x0, dtype=float).ravel()
        except (TypeError, ValueError):
            raise TypeError(
                f"x0 must be a sequence of numbers or a dict of them by state name, got {x0!r}"
            ) from None
        if values.size > n:
            raise ValueError(
                f"x0 has {values.size} values but {system.name!r} has {n} states "
                f"({', '.join(labels)})"
            )
        state[: values.size] = values  # controller states default to zero
    if not np.all(np.isfinite(state)):
        raise ValueError(f"x0 must be finite, got {state.tolist()}")
    return state


def _check_params(system, params):
    if params is None:
        return {}
    if not isinstance(params, dict):
        raise TypeError(f"params must be a dict of parameter values, got {type(params).__name__}")
    check_names("params", params, system.params)
    for key, value in params.items():
        if not isinstance(value, (str, bytes)) and np.ndim(value) > 0:
            raise TypeError(
                f"params[{key!r}] is an array of shape {np.shape(value)}, but simulate runs "
                "one system with one value per parameter; to simulate many runs at once, "
                "use simulate_batch(T, params={...}) with arrays of shape (N,)"
            )
    merged = {**system.params, **params}
    if all(name in merged for name in SteeringParameters.fields()):
        SteeringParameters.from_mapping(merged)  # raises ValueError naming the field
    check_gains({k: v for k, v in params.items() if k in GAINS})
    return dict(params)


def given_inputs(psi_d, d, inputs):
    """The inputs by name: `inputs` (a dict) with `psi_d` and `d` added when given."""
    given = {} if inputs is None else inputs
    if not isinstance(given, dict):
        raise TypeError(f"inputs must be a dict of signals by name, got {type(given).__name__}")
    given = dict(given)
    for key, value in (("psi_d", psi_d), ("d", d)):
        if value is not None:
            if key in given:
                raise ValueError(f"{key} is given twice: as an argument and in inputs")
            given[key] = value
    return given


def _state_at(system, resp, index):
    if resp.states.size == 0:
        return {}
    values = np.atleast_2d(resp.states)[:, index].tolist()
    return dict(zip(system.state_labels, values, strict=True))


#: simulate's own keywords (for the suggestion of a misspelt one).
_SIMULATE_KEYWORDS = ("psi_d", "d", "x0", "params", "inputs", "limit", "fused")


def simulate(
    system, T, psi_d=None, d=None, x0=None, params=None, inputs=None, *,
    limit=DIVERGENCE_LIMIT, fused=True, **solver_options
):
    """Simulate a steering plant or heading loop over the times `T`.

    A checked front end to ``control.input_output_response``: inputs by name,
    initial state padded for controller states, unknown parameters refused,
    solver settings that suit a boundary-layer law, and an exception (never a
    silent NaN) when the integration fails.

    Parameters
    ----------
    system : control.InputOutputSystem
        A continuous-time system: :func:`steering_plant`, :func:`closed_loop`
        or any interconnection of them.
    T : array_like or float
        Output times [s], strictly increasing; a number is the final time,
        sampled every 0.01 s from 0.
    psi_d : float, array_like or callable, optional
        Desired heading [rad]: a number, one value per time in `T`, or a
        callable of ``t``. Default 0. An error if the system has no ``psi_d``.
    d : float, array_like or callable, optional
        Disturbance yaw moment d1(t) [N·m], as `psi_d`. Default 0.
    x0 : array_like or dict, optional
        Initial state. A sequence gives the leading states (the plant's
        ``v, r, psi`` come first) and zeros for the rest, so ``[0, 0, 1]``
        works for SMC and ISMC loops alike; a dict gives states by name, in
        full (``'auv_psi'``) or, when unambiguous, short (``'psi'``). Default 0.
    params : dict, optional
        Parameter values for this run, by name (a plant coefficient such as
        ``'N_r'`` or a gain such as ``'beta'``). A name no subsystem has is an
        error, not silently ignored.
    inputs : dict, optional
        Any other input by name (for example ``{'tau': ...}`` for a plant
        alone), with the same forms as `psi_d`.
    limit : float, optional
        Divergence bound, > 0: a state or output whose magnitude passes it
        (in its SI unit) makes the run a :class:`SimulationError`, even if
        the solver "succeeded" with finite numbers. Default
        ``DIVERGENCE_LIMIT`` = 1e6, far beyond any value of a heading loop
        under control (see :doc:`/failure_modes`).
    fused : bool, optional
        If True (default) and `system` is a loop whose parts are all blocks of
        this package (as :func:`closed_loop` builds them), integrate its fused
        right-hand side instead of python-control's interconnection: the same
        equations, inputs and solver, each block evaluated once per call
        instead of several times, and the outputs computed once on the whole
        grid after the solve instead of point by point
        (``benchmarks/bench_batch.py`` measures it); equal to the
        ``input_output_response`` path (the tests hold them to 1e-9). False
        always uses ``control.input_output_response``.
    **solver_options
        Passed to ``scipy.integrate.solve_ivp`` (``method``, ``rtol``,
        ``atol``, ``max_step``, ...). Defaults: ``method='RK45'``,
        ``rtol=1e-7``, ``atol=1e-9``, and, when an input varies in time,
        ``max_step`` equal to the smallest spacing of `T` so that no change of
        the input is stepped over. Inputs are sampled at `T` and interpolated
        linearly in between (python-control's convention): sample `T` finely
        enough for the fastest input.

    Returns
    -------
    control.TimeResponseData
        ``time`` [s], ``outputs``, ``states`` and ``inputs``, indexable by
        signal name (``resp.outputs['psi']``), and ``params``: every
        parameter value the run used (the system's, updated by `params`), so
        that the response documents itself; ``rhs_calls``: how many times the
        fused right-hand side was evaluated, or None when the run went through
        ``control.input_output_response`` (``fused=False``, or a loop with a
        part that is not a block).

    Raises
    ------
    TypeError
        If `system` is not a python-control IO system or an argument has the
        wrong type: a string where a number belongs, or an array in `params`
        (one run has one value per parameter; :func:`simulate_batch`
        simulates many), or a keyword is neither its own nor a solver option
        (``solve_ivp`` would only warn and run on; the message suggests the
        near match).
    ValueError
        If `T` is not increasing, an input is given that the system lacks or
        has the wrong shape, `x0` is too long or not finite, `params` has an
        unknown name or an invalid value, or `limit` is not positive; or if a
        block of `system` switches discontinuously under the run's parameters
        (its ``Block.discontinuous`` gives a reason: the super-twisting's
        ``sgn S``, a sliding-mode law with ``eps = 0``), before any
        integration: an adaptive solver's step collapses at every sign change,
        so the run would not finish. The message names the block and the
        remedy, the controller run sampled:
        ``simulate_sampled(plant, controller, T, period=0.001,
        discretization='implicit')``.
    SimulationError
        If the integration fails, or a state or output becomes non-finite or
        passes `limit` (the loop diverged); it carries the time and state of
        the last point before that.

    Examples
    --------
    >>> from auv_control import closed_loop, simulate, smc_controller, steering_plant
    >>> loop = closed_loop(steering_plant(), smc_controller())
    >>> resp = simulate(loop, 10.0, psi_d=0.0, x0=[0, 0, 1.0])
    >>> abs(float(resp.outputs["psi"][-1])) < 1e-3
    True
    """
    if not isinstance(system, ct.InputOutputSystem):
        raise TypeError(f"system must be a python-control IO system, got {type(system).__name__}")
    if not ct.isctime(system, strict=True):
        raise ValueError(f"system {system.name!r} must be continuous-time (dt = 0)")
    times = _time_vector(T)
    limit = check_real("limit", limit, positive=True)
    if not isinstance(fused, bool):
        raise TypeError(f"fused must be True or False, got {fused!r}")

    given = given_inputs(psi_d, d, inputs)
    check_names(f"inputs of {system.name!r}", given, system.input_labels)
    signals = np.zeros((system.ninputs, times.size))
    for i, label in enumerate(system.input_labels):
        if label in given:
            signals[i] = _input_signal(label, given[label], times)

    state0 = _initial_state(system, x0)
    run_params = _check_params(system, params)
    # A switching block (sgn S) would grind the adaptive solver: refused before integrating.
    refuse_discontinuous([system], {**system.params, **run_params}, "simulate",
                         f"system {system.name!r}")

    options = dict(DEFAULT_SOLVER)
    if np.any(np.ptp(signals, axis=1) > 0):
        options["max_step"] = float(np.min(np.diff(times)))
    options.update(check_solver_options(solver_options, "simulate", _SIMULATE_KEYWORDS))

    block = fused_block(system) if fused else None

    def integrate(evaluation_times):
        if block is not None:  # every part is ours: the same loop, one fused right-hand side
            return fused_response(system, block, times, signals, state0, run_params, options,
                                  evaluation_times)
        resp = ct.input_output_response(
            system, times, signals, state0, params=run_params, solve_ivp_kwargs=options,
            ignore_errors=True, evaluation_times=evaluation_times,
        )
        resp.rhs_calls = None
        return resp

    try:
        resp = integrate("T")
    except ModelRangeError as err:  # the plant's equations left their range
        raise SimulationError(
            f"{err.reason}: the run left the model's range",
            times[0] if err.time is None else err.time, err.state,
        ) from err
    if not resp.success:
        # Locate the failure: the solver's own steps end where it broke.
        steps = integrate(None)
        last = steps.time.size - 1
        raise SimulationError(
            f"integration of {system.name!r} failed ({resp.message})",
            steps.time[-1] if last >= 0 else times[0],
            _state_at(system, steps, last) if last >= 0 else {},
            hint="a hard switching law or a perturbation that makes the plant "
            "unstable can cause this; check params and gains",
        )
    signals = np.vstack([np.atleast_2d(resp.states), np.atleast_2d(resp.outputs)])
    labels = list(system.state_labels) + list(system.output_labels)
    bad = beyond_limit(signals, limit)
    if np.any(bad):
        first = int(np.argmax(bad.any(axis=0)))
        which = int(np.argmax(bad[:, first]))
        good = max(first - 1, 0)
        raise SimulationError(
            f"simulation of {system.name!r} diverged ({labels[which]} = "
            f"{signals[which, first]:.3g} at t = {resp.time[first]:.6g} s, beyond the "
            f"limit {limit:g}); the last point within it is",
            resp.time[good],
            _state_at(system, resp, good),
            hint="a plant made unstable by params, or a disturbance beyond the switching "
            "authority beta (I_z - N_rdot), lets the loop run away; check params, gains and "
            "d (pass a larger limit if such values are meaningful for your system)",
        )
    resp.params = {**system.params, **run_params}
    return resp
