r"""Sampled-data control: a controller as a vehicle computer runs it, on a continuous plant.

An autopilot samples the measurements every ``period`` seconds, computes its
command and holds it (zero-order hold, ZOH) until the next sample, often one
or more samples late (computation delay). python-control cannot simulate that
loop: ``interconnect`` refuses a continuous plant with a discrete controller
("Systems have incompatible timebases") and ``sample_system`` needs an LTI
system. This module gives

- :func:`sampled_controller`: any controller written as a :class:`Block` (the
  SMC, the ISMC, a user's block), or a continuous python-control system, as a
  discrete-time python-control system (``dt = period``), with ``delay`` whole
  samples of computation delay;
- :func:`simulate_sampled`: the hybrid loop of a plant, its actuators and its
  controllers (one or several, guidance first, joined by the rule of
  :func:`closed_loop`), the plant side integrated accurately between the
  samples with the held commands;
- :func:`simulate_sampled_batch`: ``N`` such loops at once, over blocks.

The discretisation of a controller with states (the ISMC's integral ``z``)
is explicit (forward) Euler,

.. math::

    x_{k+1} = x_k + T\, f(t_k, x_k, u_k),

with ``f`` the block's own update function and ``u_k`` the sampled inputs.
For an integrator of a sampled signal, ``z' = e_1``, it is exact: the
computer only knows ``e_1`` at the samples, and the integral of the held
(ZOH) ``e_1`` over one period is exactly ``T e_{1,k}``. It is causal (it uses
only the data of sample ``k``), reuses the block's equations unchanged, and is
what an embedded integrator does. For a controller state with its own dynamics
(a filter, ``f = A x + B u``) it is first-order accurate and stable only while
``T |lambda| < 2`` for its eigenvalues ``lambda``; sample such a controller
faster than its own dynamics, or write it as a discrete system yourself (a
``ct.nlsys(..., dt=T)`` with ``T`` the period runs in :func:`simulate_sampled`
too, by its own difference equation; another ``dt`` is refused).
"""

import dataclasses
import numbers

import control as ct
import numpy as np

from .._validation import check_choice, check_name, check_real
from ..blocks.loop_rule import _feedthrough
from ..blocks.protocol import Block, block_of

__all__ = ["sampled_controller"]


def _check_period(period):
    return check_real("period", period, positive=True)


def _check_delay(delay):
    if isinstance(delay, bool) or not isinstance(delay, numbers.Integral):
        raise TypeError(
            f"delay must be a whole number of samples (an int >= 0), got {delay!r} "
            f"of type {type(delay).__name__}"
        )
    if delay < 0:
        raise ValueError(f"delay must be a whole number of samples >= 0, got {delay!r}")
    return int(delay)


def _columns(function, n_out):
    """Run a python-control function of one run on each column (run) of a batch.

    ``x`` is a 2-D array (states x runs) and ``u`` a list of arrays of shape
    (runs,), and then it returns `n_out` arrays of shape (runs,); or ``x`` and
    ``u`` are one run's (1-D, numbers), and then it returns `n_out` numbers.
    """

    def run(t, x, u, p):
        x = np.asarray(x, dtype=float)
        u = np.asarray(np.broadcast_arrays(*u), dtype=float) if len(u) else np.zeros(0)
        n = x.shape[1] if x.ndim == 2 else u.shape[1] if u.ndim == 2 else 1
        one = x.ndim < 2 and u.ndim < 2
        x = x.reshape(-1, n) if x.size else np.zeros((0, n))
        u = u.reshape(-1, n) if u.size else np.zeros((0, n))
        out = np.empty((n_out, n))
        for j in range(n):
            out[:, j] = np.asarray(function(t, x[:, j], u[:, j], p), dtype=float).reshape(-1)
        return out[:, 0].tolist() if one else list(out)

    return run


def _euler(block, period):
    """A continuous block as the map of one sample: ``x_{k+1} = x_k + T f(t_k, x_k, u_k)``.

    A block returned by this function (and by :func:`_system_map`) is a
    *discrete map*: its ``update`` gives the next state, not a derivative.
    """
    if not block.states:
        return block
    n, update, check = len(block.states), block.update, block.check

    def step(t, x, u, p):
        if check is not None:
            check(t, x, u, p)
        dx = update(t, x, u, p)
        return [x[i] + period * dx[i] for i in range(n)]  # forward Euler

    return dataclasses.replace(block, update=step, check=None)


def _system_map(system, period):
    """A python-control system as the map of one sample, run by run.

    Discrete (`period` None): its own difference equation; continuous:
    forward Euler on its ``dynamics``. Its outputs are its ``output``.
    """
    own = dict(system.params)
    n = system.nstates

    def mine(p):  # None without parameters: a StateSpace warns at any params
        return {k: v for k, v in p.items() if k in own} or None

    dynamics = _columns(lambda t, x, u, q: system.dynamics(t, x, u, q), n)
    output = _columns(lambda t, x, u, q: system.output(t, x, u, q), system.noutputs)

    def step(t, x, u, p):
        nxt = dynamics(t, x, u, mine(p))
        if period is None:
            return nxt
        return [x[i] + period * nxt[i] for i in range(n)]  # forward Euler

    return Block(
        system.name, inputs=system.input_labels, outputs=system.output_labels,
        update=step if n else None, output=lambda t, x, u, p: output(t, x, u, mine(p)),
        states=system.state_labels, params=own,
        feedthrough=_feedthrough(system, "controller"),
    )


def _check_dt(system, period, argument):
    if system.dt is not True and not np.isclose(system.dt, period, rtol=1e-12, atol=0.0):
        raise ValueError(
            f"{argument} {system.name!r} is discrete with dt = {system.dt!r} s, but period = "
            f"{period!r} s; build it with dt = period, or pass the continuous controller and "
            "let it be sampled"
        )


#: The discretisations of a controller run at the samples.
DISCRETIZATIONS = ("explicit", "implicit")


def _implicit(controller, period, argument):
    """The implicit map of one sample of a block that has one (its ``implicit``)."""
    if isinstance(controller, Block) or isinstance(getattr(controller, "block", None), Block):
        block = block_of(controller, argument)
        if block.implicit is not None:
            step = block.implicit(block, period)
            names = ("inputs", "outputs", "states")
            if any(getattr(step, k) != getattr(block, k) for k in names):
                raise ValueError(
                    f"{argument} {block.name!r}: its implicit map has the inputs, outputs and "
                    f"states {tuple(getattr(step, k) for k in names)}, the block "
                    f"{tuple(getattr(block, k) for k in names)}: the block was changed after "
                    "its implicit map was made; give it implicit=None (explicit only) or an "
                    "implicit map of its own"
                )
            return dataclasses.replace(step, name=block.name, params=dict(block.params))
        what = f"{argument} {block.name!r} has no implicit discretisation"
    else:
        what = (f"{argument} {getattr(controller, 'name', controller)!r} is not a Block, so it "
                "has no implicit discretisation")
    raise ValueError(
        f"{what}; discretization='implicit' needs a block with one (its Block.implicit): "
        "smc_controller and ismc_controller (law='corrected', boundary='sat', the finned ones "
        "too), sta_controller and depth_smc_controller; use discretization='explicit'"
    )


def check_discretization(discretization):
    """Return `discretization` if it is one of :data:`DISCRETIZATIONS` (None: explicit)."""
    if discretization is None:
        return "explicit"
    return check_choice("discretization", discretization, DISCRETIZATIONS)


def discrete_map(controller, period, argument="controller", discretization=None):
    """The controller as the map of one sample (private helper).

    Returns ``(map, sampled, arrays)``: `map` a :class:`Block` whose
    ``update`` gives the next state from the state and the inputs at a sample
    and whose ``output`` gives the outputs there; `sampled` whether the
    controller was already discrete (a :func:`sampled_controller`, or a user's
    discrete system run by python-control's path); `arrays` whether the map
    takes a batch's arrays (a block's equations) or runs one run at a time.

    A block (or a system built from one) and a plain continuous
    python-control system are sampled by forward Euler (`discretization`
    ``'explicit'``, or None) or by the block's own implicit map
    (``'implicit'``); a discrete python-control system must have ``dt ==
    period`` (or ``dt = True``), and a :func:`sampled_controller` keeps the
    discretisation it was built with (another one given is an error).
    """
    if discretization is not None:
        check_discretization(discretization)
    law = getattr(controller, "sampled", None)
    if isinstance(controller, ct.InputOutputSystem) and isinstance(law, _SampledLaw):
        _check_dt(controller, period, argument)
        if discretization not in (None, law.discretization):
            raise ValueError(
                f"{argument} {controller.name!r} is a sampled_controller built with "
                f"discretization={law.discretization!r}, but discretization="
                f"{discretization!r} is given; give the continuous controller, or build it "
                "with the discretisation you want"
            )
        return law.as_block(), True, law.arrays
    if discretization == "implicit":
        if isinstance(controller, ct.InputOutputSystem) and not ct.isctime(controller,
                                                                           strict=True):
            _check_dt(controller, period, argument)
            raise ValueError(
                f"{argument} {controller.name!r} is discrete already (its own difference "
                "equation); discretization='implicit' applies to a continuous controller"
            )
        return _implicit(controller, period, argument), False, True
    if isinstance(controller, Block) or isinstance(getattr(controller, "block", None), Block):
        return _euler(block_of(controller, argument), period), False, True
    if not isinstance(controller, ct.InputOutputSystem):
        raise TypeError(
            f"{argument} must be a Block or a python-control IO system (continuous, or "
            f"discrete with dt = period), got {type(controller).__name__}"
        )
    if ct.isdtime(controller, strict=True):
        _check_dt(controller, period, argument)
        return _system_map(controller, None), True, False
    if not ct.isctime(controller, strict=True):
        raise ValueError(
            f"{argument} {controller.name!r} has an unspecified timebase "
            f"(dt = {controller.dt!r}); give it dt = 0 or dt = period"
        )
    return _system_map(controller, period), False, False


@dataclasses.dataclass(frozen=True, eq=False)
class _SampledLaw:
    """A controller run at the samples: its map of one sample and a delay, on arrays.

    `map` is a discrete map (:func:`discrete_map`: its ``update`` gives the
    next state); `arrays` says whether its functions take a batch's arrays (a
    block's equations) or run one run at a time (a python-control system's).
    States: the map's states, then ``delay`` copies of its outputs, newest
    first (``'tau_d1'`` is the moment computed one sample ago).
    """

    map: Block
    delay: int
    arrays: bool = False
    discretization: str = "explicit"

    @property
    def states(self):
        buffer = [f"{y}_d{j}" for j in range(1, self.delay + 1) for y in self.map.outputs]
        return tuple(self.map.states) + tuple(buffer)

    def step(self, t, x, u, p):
        """The state at sample k+1 from the state and the inputs at sample k."""
        nc, ny = len(self.map.states), len(self.map.outputs)
        xc = x[:nc]
        nxt = list(self.map.update(t, xc, u, p)) if nc else []
        if self.delay:
            nxt += list(self.map.outputs_of(t, xc, u, p))
            nxt += list(x[nc : nc + (self.delay - 1) * ny])
        return nxt

    def output(self, t, x, u, p):
        """The command held from sample k: computed now, or `delay` samples ago."""
        nc, ny = len(self.map.states), len(self.map.outputs)
        if not self.delay:
            return self.map.outputs_of(t, x[:nc], u, p)
        start = nc + (self.delay - 1) * ny
        return list(x[start : start + ny])

    def as_block(self):
        """The law with its delay as one discrete map."""
        return Block(
            self.map.name, inputs=self.map.inputs, outputs=self.map.outputs,
            update=self.step if self.states else None, output=self.output,
            states=self.states, params=self.map.params,
            feedthrough=bool(self.map.feedthrough and not self.delay),
        )


def sampled_controller(controller, period, *, delay=0, discretization="explicit", name=None):
    r"""A controller as a vehicle computer runs it: sampled, held, possibly late.

    The outputs are computed at the sample instants ``t_k = k T`` from the
    sampled inputs and held until the next one; the controller's states
    advance by forward Euler, ``x_{k+1} = x_k + T f(t_k, x_k, u_k)`` (exact for
    the ISMC's integral of the sampled error, see the module notes); with
    ``delay = n`` the output at sample ``k`` is the one computed at ``k - n``
    (a shift register of held outputs, extra states, zero at the start).

    ``discretization='implicit'`` runs the controller's implicit map instead
    (Acary & Brogliato 2010): a sliding-mode law takes its switching value at
    the sliding variable *predicted* for the next sample by its nominal model,
    not at the one measured now. For the boundary-layer SMC, ISMC (finned
    too) and depth SMC this is the same law with the layer's width read as
    ``eps + T beta``: on the nominal model ``S_{k+1} = S_k eps / (eps + T
    beta)`` inside the layer, whatever ``T`` (the explicit law's ``1 - T
    beta / eps`` turns negative past ``T = eps / beta`` and passes -1, a
    growing alternation, past ``T = 2 eps / beta``), and
    dead-beat for ``eps = 0``. For the super-twisting it is the closed-form
    solution of Brogliato, Polyakov & Efimov (2020). The theory page derives
    both.

    Parameters
    ----------
    controller : Block or control.NonlinearIOSystem
        A continuous controller: :func:`smc_controller`,
        :func:`ismc_controller`, a user's :class:`Block` (or its ``nlsys()``),
        or a plain continuous python-control system (``ct.nlsys``,
        ``ct.ss``), sampled through its own ``dynamics`` and ``output`` one
        run at a time; or a discrete python-control system with ``dt ==
        period``, whose own difference equation runs (with `delay` samples
        added).
    period : float
        Sampling period ``T`` [s], > 0.
    delay : int, optional
        Computation delay in whole samples, >= 0 (default 0: the command is
        applied at the sample it was computed from).
    discretization : {'explicit', 'implicit'}, optional
        ``'explicit'`` (default, also for None): forward Euler of the continuous law, the
        switching value from the sample's own sliding variable.
        ``'implicit'``: the block's implicit map (:attr:`Block.implicit`),
        for :func:`smc_controller` and :func:`ismc_controller` (``law =
        'corrected'``, ``boundary = 'sat'``), :func:`sta_controller` and
        :func:`depth_smc_controller`.
    name : str, optional
        System name; default the controller's name.

    Returns
    -------
    control.NonlinearIOSystem
        Discrete-time (``dt = period``), with the controller's inputs, outputs
        and parameters; states the controller's, then ``'<output>_d<j>'``
        (the output computed ``j`` samples ago) for ``j = 1..delay``. With a
        delay the outputs no longer depend on the inputs directly.

    Raises
    ------
    TypeError
        If `controller` is not a Block nor a python-control IO system,
        `delay` is not an int, or `name` is not a str.
    ValueError
        If `period` is not > 0, `delay` is negative, `discretization` is not
        one of the accepted names or is ``'implicit'`` for a controller
        without an implicit map (the message lists those that have one), or
        `controller` is discrete with a ``dt`` other than `period` (the
        message names both) or has an unspecified timebase.

    See Also
    --------
    simulate_sampled : the hybrid loop with a continuous plant.

    Examples
    --------
    >>> from auv_control import sampled_controller, ismc_controller
    >>> ctrl = sampled_controller(ismc_controller(), 0.02, delay=1)
    >>> ctrl.dt, ctrl.state_labels
    (0.02, ['z', 'tau_d1', 's_d1', 'e1_d1'])

    At rest, 1 rad off, the integral advances by ``T e1 = 0.02`` rad·s and the
    moment computed now, ``-(I_z - N_rdot)(a2 e1 + beta) = -169.0875`` N·m,
    comes out one sample later:

    >>> x1 = ctrl.dynamics(0.0, [0, 0, 0, 0], [0.0, 0.0, 0.0, 1.0])
    >>> [round(float(v), 6) for v in x1]
    [0.02, -169.0875, 1.0, 1.0]

    Implicit, the paper's SMC at 0.2 s (four times its explicit limit, ``2
    eps / beta = 0.05`` s): inside the layer the switching term is ``sat(S /
    (eps + T beta))``, here ``S / 4.5``:

    >>> from auv_control import smc_controller
    >>> smc = sampled_controller(smc_controller(), 0.2, discretization="implicit")
    >>> tau, s, e1 = smc.output(0.0, [], [0.0, 0.0, 0.0, 0.1])   # 0.1 rad off, at rest
    >>> round(float(tau), 4)   # -(I_z - N_rdot) beta S / (eps + T beta) = -167 * 0.1 / 4.5
    -3.7111

    A discrete law written with python-control runs as it is:

    >>> import control as ct
    >>> pd = ct.nlsys(None, lambda t, x, u, p: [-20.0 * u[0]], inputs=["psi"],
    ...               outputs=["tau"], dt=0.02, name="pd")
    >>> sampled_controller(pd, 0.02, delay=1).state_labels
    ['tau_d1']
    """
    period = _check_period(period)
    delay = _check_delay(delay)
    discretization = check_discretization(discretization)
    step, _, arrays = discrete_map(controller, period, discretization=discretization)
    name = step.name if name is None else check_name("name", name)
    law = _SampledLaw(step, delay, arrays, discretization)
    states = law.states
    system = ct.nlsys(
        law.step if states else None,
        law.output,
        inputs=list(step.inputs),
        outputs=list(step.outputs),
        states=list(states) or None,
        params=dict(step.params),
        dt=period,
        name=name,
    )
    system.sampled = law
    return system
