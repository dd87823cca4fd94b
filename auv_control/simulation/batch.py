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
never mixed with the plant's parameters.
"""

import dataclasses
import numbers
from collections.abc import Mapping, Sequence

import control as ct
import numpy as np
from scipy.integrate import solve_ivp

from .._validation import check_choice, check_count, check_names, check_real
from ..blocks.compose import batch_derivatives
from ..blocks.loop import loop_block, loop_structure
from ..blocks.loop_rule import as_parts
from ..blocks.protocol import ModelRangeError, block_of
from ..blocks.trace import TraceError
from ..controllers.laws import BOUNDARY_LAYERS
from ..controllers.sliding_mode import CONTROLLERS, ISMC_LAWS, SMC_LAWS
from ..vehicles.parameters import SteeringParameters, check_parameters
from ..vehicles.plant import steering_plant
from .batch_inputs import (
    BatchInputs,
    batch_size,
    given_inputs,
    initial_array,
    initial_states,
    per_run,
    rows_of,
    steering_coefficients,
)
from .kernel import DIVERGED, FINISHED, TOO_SMALL_STEP, compile_loop, compiled_available
from .response import DEFAULT_SOLVER, DIVERGENCE_LIMIT, SimulationError, _time_vector, beyond_limit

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


@dataclasses.dataclass(frozen=True, eq=False)
class BatchResult:
    """Time responses of a batch of closed loops, from :func:`simulate_batch`.

    Every output of the loop is also an attribute: ``res.psi``, ``res.tau``
    (each of shape ``(N, n_t)``).

    Parameters
    ----------
    time : ndarray, shape (n_t,)
        Output times [s].
    states : ndarray, shape (N, nx, n_t)
        States of each run, named by `state_labels` (for the paper's plant
        ``v`` [m/s], ``r`` [rad/s], ``psi`` [rad], and for the ISMC ``z``
        [rad·s], the integral of ``e1``); only the kept ones when
        :func:`simulate_batch` was given `keep` (possibly none: shape
        ``(N, 0, n_t)``).
    outputs : Mapping of str to ndarray, shape (N, n_t)
        The loop's outputs by name, as :func:`closed_loop` names them: for the
        paper's plant and the SMC ``psi`` [rad], ``r`` [rad/s], ``v`` [m/s],
        ``tau`` [N·m], ``s`` [rad/s], ``e1`` [rad].
    state_labels : tuple of str
        Names of the states along axis 1 of `states`: the blocks' own names
        (``'v'``, ``'r'``, ``'psi'``, ``'z'``), prefixed with the block's
        name (``'auv_v'``) only where two blocks share one.
    controller : str
        ``'smc'``, ``'ismc'``, or the name of the controller block.
    nfev : int
        Right-hand-side evaluations: with the numpy engine, summed over the
        solves of the chunks (each covers the runs of its chunk); with the
        compiled engine, the most any one run needed.
    engine : {'numpy', 'compiled'}, optional
        The engine that integrated the batch (default ``'numpy'``).
    dropped : tuple of str, optional
        The loop's outputs that `simulate_batch` did not keep (its `keep`
        argument); reading one raises AttributeError saying so. Default ().

    Attributes
    ----------
    n_runs : int
        Number of runs ``N``.
    output_labels : tuple of str
        Names of the outputs.

    Examples
    --------
    >>> from auv_control import simulate_batch
    >>> res = simulate_batch([0.0, 1.0], x0=[[0, 0, 1.0], [0, 0, -1.0]])
    >>> res.n_runs, res.states.shape, res.psi.shape
    (2, (2, 3, 2), (2, 2))
    >>> res.output_labels
    ('psi', 'r', 'v', 'tau', 's', 'e1')

    Keeping only some outputs:

    >>> res = simulate_batch([0.0, 1.0], x0=[[0, 0, 1.0], [0, 0, -1.0]], keep=("psi", "tau"))
    >>> res.output_labels, res.states.shape, res.dropped
    (('psi', 'tau'), (2, 0, 2), ('r', 'v', 's', 'e1'))
    """

    time: np.ndarray
    states: np.ndarray
    outputs: Mapping
    state_labels: tuple
    controller: str
    nfev: int
    engine: str = "numpy"
    dropped: tuple = ()

    def __getattr__(self, name):
        outputs = self.__dict__.get("outputs")
        if outputs is not None and name in outputs:
            return outputs[name]
        if name in self.__dict__.get("dropped", ()):
            raise AttributeError(
                f"the output {name!r} was not kept: simulate_batch kept "
                f"{', '.join(map(repr, outputs)) or 'no output'} (its keep argument)"
            )
        raise AttributeError(f"BatchResult has no attribute or output {name!r}")

    @property
    def n_runs(self):
        """Number of runs ``N`` in the batch."""
        return self.states.shape[0]

    @property
    def output_labels(self):
        """Names of the outputs, in the loop's order."""
        return tuple(self.outputs)

    def to_response(self, runs=None):
        """The batch as a python-control ``TimeResponseData``, one trace per run.

        Parameters
        ----------
        runs : int or sequence of int, optional
            Which runs (default all).

        Returns
        -------
        control.TimeResponseData
            Outputs and states of shape ``(n, n_runs, n_t)`` with their names;
            ``.plot()`` draws them and ``.to_pandas()`` makes a table (with
            pandas installed), as for any python-control response.

        Raises
        ------
        TypeError
            If `runs` is not an int or a sequence of int.
        IndexError
            If a run index is out of range.

        Examples
        --------
        >>> from auv_control import simulate_batch
        >>> res = simulate_batch([0.0, 0.5, 1.0], x0=[[0, 0, 1.0], [0, 0, -1.0]])
        >>> resp = res.to_response()
        >>> resp.outputs.shape, resp.output_labels[:3], resp.ntraces
        ((6, 2, 3), ['psi', 'r', 'v'], 2)
        """
        if runs is None:
            index = np.arange(self.n_runs)
        else:
            index = np.atleast_1d(np.asarray(runs))
            if index.dtype.kind not in "iu" or index.ndim != 1:
                raise TypeError(f"runs must be an int or a sequence of int, got {runs!r}")
            if np.any((index < -self.n_runs) | (index >= self.n_runs)):
                raise IndexError(f"runs {runs!r} out of range for {self.n_runs} runs")
        outputs = np.stack([self.outputs[k][index] for k in self.outputs])
        return ct.TimeResponseData(
            self.time, outputs, self.states[index].transpose(1, 0, 2),
            output_labels=list(self.outputs), state_labels=list(self.state_labels),
            trace_labels=[f"run {i}" for i in index], multi_trace=True, issiso=False,
            title=f"Batch of {len(index)} run(s), {self.controller}",
        )


def _gain_value(controller, name, value):
    if value is not None and not isinstance(controller, str):
        raise ValueError(
            f"{name} is an option of the named controllers 'smc' and 'ismc'; a controller "
            "block brings its own: give its parameters in params"
        )


def _blocks(value, argument):
    """Blocks from one block (or system built from one), a sequence of them, or None."""
    return [block_of(system, f"{argument}[{i}]" if len(parts) > 1 else argument)
            for parts in [as_parts(value, argument)] for i, system in enumerate(parts)]


def batch_parts(plant=None, controller="smc", actuator=None, *, model=None,
                law="corrected", boundary="sat", wrap=False):
    """The blocks ``[plant, actuators, controllers]`` of :func:`batch_loop` (guidance first)."""
    model = check_parameters("model", model)
    if isinstance(controller, str):
        check_choice("controller", controller, CONTROLLERS)
        check_choice("law", law, ISMC_LAWS if controller == "ismc" else SMC_LAWS)
        check_choice("boundary", boundary, tuple(BOUNDARY_LAYERS))
        if not isinstance(wrap, bool):
            raise TypeError(f"wrap must be True or False, got {wrap!r}")
        controller = CONTROLLERS[controller](model, law=law, boundary=boundary, wrap=wrap)
    return [
        block_of(steering_plant(model) if plant is None else plant, "plant"),
        _blocks(actuator, "actuator"),
        _blocks(controller, "controller"),
    ]


def batch_loop(plant=None, controller="smc", actuator=None, *, model=None,
               law="corrected", boundary="sat", wrap=False):
    """The closed loop of the batch engine, as a composed :class:`Block`.

    `plant`, `controller` and `actuator` are Blocks or systems built from
    them (`controller` and `actuator` also sequences of them, as
    :func:`closed_loop` takes them); ``None`` for the plant is
    :func:`steering_plant` on `model`, a name for the controller is the SMC
    or ISMC on `model` with the given law. Returns ``(loop,
    controller_name, command)``: the loop's states keep the blocks' own
    names (``v, r, psi, z``) where these are unique; `command` is the loop
    output that drives the plant's first driven input (``'tau'`` for the
    paper's loop), the controller's name that of the last controller.
    """
    name = controller if isinstance(controller, str) else None
    plant, actuators, controllers = batch_parts(plant, controller, actuator, model=model,
                                                law=law, boundary=boundary, wrap=wrap)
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
    a1=None, a2=None, beta=None, eps=None,
    law=None, boundary=None, wrap=None,
    method="RK45", rtol=DEFAULT_SOLVER["rtol"], atol=DEFAULT_SOLVER["atol"],
    tolerance="per-run", max_step=None, limit=DIVERGENCE_LIMIT, period=None, delay=0,
    engine="auto", keep=None, chunk=None,
):
    r"""Simulate N closed heading loops, vectorised: one ODE solve per chunk of runs.

    Run ``i`` is the loop ``closed_loop(plant, controller, actuator=actuator)``
    with parameters ``P_i`` (plant coefficients and gains), reference
    ``psi_d[i]``, disturbance ``d_i(t) = d[i] + d_amplitude[i] cos(d_frequency[i] t)``
    and any loop input given in `inputs` (constant or varying in time); every
    loop input not given is 0. Every per-run argument is a number (the same
    for all runs) or an array of shape ``(N,)``; ``N`` is their common length
    (1 if all are numbers). By default the loop is the paper's:
    :func:`steering_plant` and the SMC or ISMC built on the nominal `model`.

    Parameters
    ----------
    T : array_like or float
        Output times [s], strictly increasing; a number is the final time,
        sampled every 0.01 s from 0.
    params : SteeringParameters, list of SteeringParameters or dict, optional
        For the default plant, the plants' coefficients: one set for all runs,
        one per run, or a dict by field name of numbers or arrays of shape
        ``(N,)`` (fields it lacks keep the value of `model`). Default:
        `model`. With a `plant` or `controller` block of your own: a dict of
        any of the loop's parameters (numbers or arrays of shape ``(N,)``).
    controller : {'smc', 'ismc'} or Block, optional
        The SMC (9)-(14) or the ISMC (21)-(22) (default ``'smc'``), or any
        controller block (a :class:`Block`, or a system built from one) that
        :func:`closed_loop` accepts.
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
    a1 : float or array_like, optional
        Sliding-surface slope [1/s], > 0 (default 1), for a named controller.
    a2 : float or array_like, optional
        ISMC integral gain [1/s²], >= 0 (default 0.25 for the ISMC, as
        :func:`ismc_controller`); not accepted for the SMC.
    beta : float or array_like, optional
        Switching gain [rad/s²], > 0 (default 20), for a named controller.
    eps : float or array_like, optional
        Boundary-layer width [rad/s], > 0 (default 0.5), for a named controller.
    law : str, optional
        Variant of the law of a named controller, as for
        :func:`smc_controller` / :func:`ismc_controller` (default
        ``'corrected'``).
    boundary : {'sat', 'tanh'}, optional
        Boundary-layer function of a named controller (default ``'sat'``).
    wrap : bool, optional
        Wrap the heading error of a named controller to ``(-pi, pi]``
        (default False).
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
        argument, and the run for arrays), per-run arguments disagree on
        ``N``, a choice or a name in `keep` or `inputs` is unknown (the
        message lists the loop's inputs), `a2` is given for the SMC, a named
        controller's option is given with a controller block, an input is
        given twice, or a nonzero `psi_d`, `d` or `d_amplitude` is given for
        a loop without that input.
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

    >>> res = simulate_batch(np.linspace(0, 20, 201), a1=np.array([1.0, 2.0]),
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
    for key, value in (("a1", a1), ("a2", a2), ("beta", beta), ("eps", eps), ("law", law),
                       ("boundary", boundary), ("wrap", wrap)):
        _gain_value(controller, key, value)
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
    ismc = controller == "ismc"
    if a2 is not None and not ismc:
        raise ValueError(
            "a2 is the ISMC's integral gain; the SMC has none (use controller='ismc')"
        )
    options = {"law": law or "corrected", "boundary": boundary or "sat",
               "wrap": False if wrap is None else wrap}
    loop, name, _ = batch_loop(plant, controller, actuator, model=model, **options)

    gains = ("a1", "a2", "beta", "eps") if named else ()
    if isinstance(params, Mapping):
        check_names("params", params, tuple(loop.params))
        given = [k for k in params if k in gains]
        if given:
            raise ValueError(
                f"params has the gain(s) {', '.join(map(repr, given))} of the named controller; "
                "give them as the arguments of the same name"
            )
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
    values |= {k: per_run(f"params[{k!r}]", v) for k, v in extra.items()}
    if named:
        values |= {
            "a1": per_run("a1", 1.0 if a1 is None else a1, positive=True),
            "beta": per_run("beta", 20.0 if beta is None else beta, positive=True),
            "eps": per_run("eps", 0.5 if eps is None else eps, positive=True),
        }
        if ismc:
            values["a2"] = per_run("a2", 0.25 if a2 is None else a2, nonnegative=True)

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
        plant_block, actuators, controllers = batch_parts(plant, controller, actuator,
                                                          model=model, **options)
        sampled = ((plant_block, actuators or None, controllers), name, period, delay)
    else:
        kernel = batch_kernel(engine, loop, method, tolerance, callable(d), n_runs)

    # Chunks of at most `chunk` runs, as even as can be; each is one solve.
    bounds = np.linspace(0, n_runs, -(-n_runs // chunk) + 1).round().astype(int)
    chunked = bounds.size > 2
    result = {"outputs": None, "states": None, "nfev": 0}
    for first, stop in zip(bounds[:-1], bounds[1:], strict=True):
        runs = slice(int(first), int(stop))
        states, outputs, nfev = _solve_chunk(
            loop, times, state0[:, runs], {k: rows_of(v, runs) for k, v in values.items()},
            signals.rows(runs), solver, tolerance == "per-run", limit,
            int(first) if chunked else None, sampled, kernel)
        _assemble(result, runs, n_runs, states, outputs, kept_outputs, kept_states, labels,
                  whole=not chunked)
        # numpy: the solves' evaluations add up; compiled: the most any run needed.
        result["nfev"] = max(result["nfev"], nfev) if kernel else result["nfev"] + nfev
    state_labels = labels if kept_states is None else kept_states
    dropped = tuple(k for k in loop.outputs if k not in result["outputs"])
    return BatchResult(time=times, states=result["states"], outputs=result["outputs"],
                       state_labels=tuple(state_labels), controller=name,
                       nfev=int(result["nfev"]), engine="compiled" if kernel else "numpy",
                       dropped=dropped)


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


def _solve_chunk(loop, times, state0, values, signals, solver, per_run_tolerance, limit, first,
                 sampled, kernel):
    """States (n, nx, n_t), outputs and RHS evaluations of the runs of one solve.

    `values` are the runs' parameters, `signals` their :class:`BatchInputs`;
    `first` is the index in the batch of the chunk's first run (None for a
    batch in one solve), so that errors name the run by its index in the batch.
    """
    n_runs = state0.shape[1]
    inputs = signals.function()
    if sampled is not None:
        from .sampled_batch import sampled_batch

        parts, name, period, delay = sampled
        res = sampled_batch(*parts, loop, name, times, period, delay, inputs, values, state0,
                            solver, per_run_tolerance, limit, first=first)
        return res.states, dict(res.outputs), res.nfev
    offset = first or 0
    if kernel is not None:
        states, outputs, nfev = _run_compiled(
            kernel, loop, times, state0, values, signals, n_runs, solver["rtol"],
            solver["atol"], solver["max_step"], limit, offset)
    else:
        states, outputs, nfev = _run_numpy(
            loop, times, state0, values, signals, inputs, n_runs, solver["method"],
            solver["rtol"], solver["atol"], solver["max_step"], per_run_tolerance, offset)
        bad = beyond_limit(states, limit).any(axis=1)  # the kernel checks its own
        for value in outputs.values():
            bad |= beyond_limit(value, limit)
        if np.any(bad):
            run, k = np.unravel_index(int(np.argmax(bad.ravel())), bad.shape)
            _diverged(run, times, max(k - 1, 0), loop.states, states, limit, offset)
    return states, outputs, nfev


def _diverged(run, times, good, labels, states, limit, offset=0):
    """Raise the error of run `run` of a chunk whose first run is `offset` in the batch."""
    raise SimulationError(
        f"batched simulation: run {offset + run} diverged (a state or output is non-finite or "
        f"beyond {limit:g})",
        times[good], dict(zip(labels, states[run, :, good].tolist(), strict=True)),
        hint="the loop diverged; check params and gains",
    )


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


def _run_compiled(kernel, loop, times, state0, values, signals, n_runs, rtol, atol, max_step,
                  limit, offset=0):
    """States (N, nx, n_t), outputs by name (N, n_t) and nfev from the compiled kernel.

    After the runs, the loop's range check (its ``check``, if any) is called at
    each output time before the first run stopped (the numpy engine calls it in
    the right-hand side), so that a range error comes before a failure.
    """
    column = lambda v: np.broadcast_to(np.asarray(v, dtype=float), (n_runs,))  # noqa: E731
    p = {**loop.params, **values}
    params = np.stack([column(p[k]) for k in kernel.traced.params], axis=1)
    constants, table = signals.kernel_arrays()
    states, ys, nfev, status, stop = kernel.run(
        times, state0.T, params, constants, table=table, rtol=rtol, atol=atol,
        max_step=max_step, limit=limit)
    check = getattr(loop, "check", None)
    if check is not None:
        ended = stop[status != FINISHED]
        reached = int(np.searchsorted(times, ended.min(), side="left")) if ended.size else None
        u = [np.broadcast_to(value, (n_runs, times.size)) for value in signals.grid()]
        for j in range(times.size)[:reached]:
            try:
                check(times[j], states[:, :, j].T, [value[:, j] for value in u], p)
            except ModelRangeError as err:
                raise _left_range(err, times[j]) from err
    failed = np.flatnonzero(status == TOO_SMALL_STEP)
    if failed.size:
        run = int(failed[0])
        good = max(int(np.searchsorted(times, stop[run], side="right")) - 1, 0)
        raise SimulationError(
            f"batched integration failed (required step size is less than spacing between "
            f"numbers); run {offset + run} is the first that failed",
            float(stop[run]), dict(zip(loop.states, states[run, :, good].tolist(), strict=True)),
            hint="a perturbation or gains that make a loop diverge can cause this; "
            "check params and gains",
        )
    diverged = np.flatnonzero(status == DIVERGED)
    if diverged.size:  # the kernel checked every state and output at the output times
        run = int(diverged[0])
        first_bad = int(np.searchsorted(times, stop[run], side="left"))
        _diverged(run, times, max(first_bad - 1, 0), loop.states, states, limit, offset)
    outputs = {name: ys[:, j] for j, name in enumerate(loop.outputs)}
    return states, outputs, int(nfev.max(initial=0))


def _run_numpy(loop, times, state0, values, signals, inputs, n_runs, method, rtol, atol,
               max_step, per_run_tolerance, offset=0):
    """States (N, nx, n_t), outputs by name (N, n_t) and nfev from one solve_ivp."""
    labels = loop.states
    rhs = batch_derivatives(loop, n_runs, inputs, values)
    scale = np.sqrt(n_runs) if per_run_tolerance else 1.0
    try:
        with np.errstate(over="ignore", invalid="ignore"):
            sol = solve_ivp(
                rhs, (times[0], times[-1]), state0.ravel(), method=method, t_eval=times,
                rtol=rtol / scale, atol=atol / scale, max_step=max_step,
            )
    except ModelRangeError as err:  # a block's equations left their range
        raise _left_range(err, times[0]) from err
    nx = len(labels)
    if sol.status != 0 or sol.y.shape[1] != times.size:
        last = sol.y[:, -1].reshape(nx, n_runs) if sol.y.size else state0
        run = int(np.argmax(np.nan_to_num(np.abs(last), nan=np.inf).max(axis=0)))
        raise SimulationError(
            f"batched integration failed ({sol.message}); run {offset + run} has the largest "
            "state",
            sol.t[-1] if sol.t.size else times[0],
            dict(zip(labels, last[:, run].tolist(), strict=True)),
            hint="a perturbation or gains that make a loop diverge can cause this; "
            "check params and gains",
        )
    states = sol.y.reshape(nx, n_runs, times.size).transpose(1, 0, 2)
    with np.errstate(over="ignore", invalid="ignore"):
        outputs = _outputs(loop, times, states, values, signals.grid())
    return states, outputs, int(sol.nfev)


def _left_range(err, time):
    """The SimulationError of a ModelRangeError `err`, at `time` if it has none."""
    return SimulationError(f"batched simulation: {err.reason}: a run left the model's range",
                           time if err.time is None else err.time, err.state)


def _row_of(value, states):
    """The index of the state whose row of `states` `value` is (a view), or None."""
    for j in range(states.shape[1]):
        row = states[:, j]
        if (value.__array_interface__["data"][0] == row.__array_interface__["data"][0]
                and value.strides == row.strides and value.shape == row.shape):
            return j
    return None


def _assemble(result, runs, n_runs, states, outputs, kept_outputs, kept_states, labels, whole):
    """Put what is kept of one chunk's `states` and `outputs` into `result`."""
    if whole:  # one solve: its arrays are the result (kept ones copied, the rest freed)
        if kept_outputs is None:
            result["states"], result["outputs"] = states, outputs
        else:
            result["states"] = states[:, [labels.index(k) for k in kept_states]]
            result["outputs"] = {k: np.array(outputs[k]) for k in kept_outputs}
        return
    rows = list(range(len(labels))) if kept_states is None else [
        labels.index(k) for k in kept_states]
    names = tuple(outputs) if kept_outputs is None else kept_outputs
    if result["outputs"] is None:  # the first chunk: allocate the whole batch
        n_t = states.shape[2]
        result["states"] = np.empty((n_runs, len(rows), n_t))
        result["outputs"] = {}
        for k in names:
            j = _row_of(outputs[k], states) if kept_outputs is None else None
            # As in one solve, an output that is a state's row is a view of `states`.
            result["outputs"][k] = (result["states"][:, j] if j is not None
                                    else np.empty((n_runs, n_t), dtype=outputs[k].dtype))
    result["states"][runs] = states[:, rows]
    for k in names:
        target = result["outputs"][k]
        if kept_outputs is not None or _row_of(target, result["states"]) is None:
            target[runs] = outputs[k]


def _outputs(loop, times, states, values, u):
    """The loop's outputs on the whole grid at once, shape (N, n_t) each; `u` its inputs there."""
    n_runs, nx, n_t = states.shape
    shape = (n_runs, n_t)
    column = lambda v: v[:, None] if np.ndim(v) == 1 else v  # noqa: E731
    p = {**loop.params, **{k: column(v) for k, v in values.items()}}
    x = states.transpose(1, 0, 2)
    y = loop.output(times, x, u, p)
    # A full-shaped output is kept as it is (a state's row is a view of `states`,
    # as before the protocol); numbers and per-run columns are broadcast.
    return {name: value if isinstance(value, np.ndarray) and value.shape == shape
            else np.broadcast_to(value, shape).copy()
            for name, value in zip(loop.outputs, y, strict=True)}
