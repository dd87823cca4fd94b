r"""The sampled heading loop: its discrete linearisation, margins, and chatter.

A computer that samples every ``T`` seconds and holds its command (ZOH) sees
the plant as the exact ZOH discretisation of its linearisation,

.. math::

    x_{k+1} = e^{A T} x_k + \int_0^T e^{A s}\,ds\; B\, u_k ,

and the controller as :func:`sampled_controller` runs it (its linearisation
is that of the discrete map: forward Euler on its states, a shift register
for the delay; with ``discretization='implicit'`` the implicit map of the
sliding-mode laws). :func:`sampled_loop` joins the two (names kept) and gives
the poles and margins of the discrete loop.

:mod:`.chatter` measures and bounds the chatter of the sampled loop.
"""

import dataclasses

import control as ct
import numpy as np
from scipy.linalg import expm
from scipy.optimize import brentq

from ..blocks.loop import closed_loop, loop_structure
from ..simulation.response import _check_params
from ..simulation.sampled import (
    _check_delay,
    _check_period,
    check_discretization,
    sampled_controller,
)
from .loops import _break_point, _open_loop
from .operating import operating_point

__all__ = ["sampled_loop", "SampledLoop"]


@dataclasses.dataclass(frozen=True, eq=False)
class SampledLoop:
    """The linearised sampled heading loop, as :func:`sampled_loop` builds it.

    Parameters
    ----------
    closed_loop : control.StateSpace
        Discrete closed loop (``dt = period``), inputs ``psi_d`` and ``d`` (the
        disturbance held over each period), outputs the plant's then the
        controller's, states ``'<plant>_<state>'`` (an actuator's as
        ``'<plant>_<actuator>_<state>'``) then ``'<controller>_<state>'``.
    loop_transfer : control.StateSpace
        Discrete SISO loop broken at the plant input, ``tau_in`` to
        ``tau_out``, under unity negative feedback (``L = -C P``).
    plant : control.StateSpace
        The exact ZOH discretisation of the linearised plant.
    controller : control.StateSpace
        The linearised sampled controller.
    poles : ndarray
        Closed-loop poles (in the z-plane).
    spectral_radius : float
        ``max |z|`` over the poles; < 1: stable.
    stable : bool
        Whether ``spectral_radius < 1``.
    gain_margin : float
        Smallest factor > 1 by which the loop gain may grow before
        instability, from the phase crossovers on the unit circle up to the
        Nyquist frequency (inf if none).
    phase_margin : float
        Phase margin [deg] at the gain crossover with the smallest margin.
    gain_crossover : float
        Its frequency [rad/s] (NaN if ``|L|`` never crosses 1 below Nyquist).
    delay_margin : float
        Extra pure delay [s] that destabilises the loop: minimum over the
        gain crossovers of ``phase margin / frequency``.
    period : float
        Sampling period [s].
    delay : int
        Computation delay [samples].

    Examples
    --------
    >>> from auv_control import sampled_loop, smc_controller, steering_plant
    >>> loop = sampled_loop(steering_plant(), smc_controller(), 0.05)
    >>> loop.closed_loop.dt, loop.stable
    (0.05, True)
    """

    closed_loop: ct.StateSpace
    loop_transfer: ct.StateSpace
    plant: ct.StateSpace
    controller: ct.StateSpace
    poles: np.ndarray
    spectral_radius: float
    stable: bool
    gain_margin: float
    phase_margin: float
    gain_crossover: float
    delay_margin: float
    period: float
    delay: int


def _frequency(L, w):
    """``L(exp(j w T))`` of a discrete SISO state space, for an array of ``w`` [rad/s]."""
    z = np.exp(1j * np.atleast_1d(np.asarray(w, dtype=float)) * L.dt)
    A, B, C, D = (np.asarray(M, dtype=float) for M in (L.A, L.B, L.C, L.D))
    if not A.size:
        return np.full(z.shape, complex(D[0, 0]))
    X = np.linalg.solve(z[:, None, None] * np.eye(A.shape[0]) - A,
                        np.broadcast_to(B, (z.size,) + B.shape))
    return (C @ X)[:, 0, 0] + D[0, 0]


def _roots(fun, w, values):
    """Roots of a real function of frequency from its sign changes on the grid `w`."""
    change = np.nonzero(np.sign(values[:-1]) * np.sign(values[1:]) < 0)[0]
    return [brentq(fun, w[i], w[i + 1], xtol=1e-12 * w[i + 1]) for i in change]


def _margins(L, stable):
    """Margins of a discrete SISO loop from its frequency response on the unit circle.

    ``control.stability_margins`` is not used: on these loops (a pole at
    ``z = 1``, poles near 1 at short periods) python-control 0.10.2 reports
    a phase crossover at 0 rad/s and, at T = 1 ms, a gain crossover at
    0.25 rad/s where ``|L|`` is about 500.
    """
    nyquist = np.pi / L.dt
    w = np.logspace(-3, np.log10(nyquist), 3000)
    w[-1] = nyquist * (1 - 1e-12)
    H = _frequency(L, w)
    crossovers = _roots(lambda x: abs(_frequency(L, x)[0]) - 1.0, w, np.abs(H) - 1.0)
    pms = [float(np.degrees(np.angle(-_frequency(L, x)[0]))) for x in crossovers]
    if pms:
        k = int(np.argmin(np.abs(pms)))
        pm, wgc = pms[k], crossovers[k]
        delays = [np.deg2rad(np.remainder(p, 360.0)) / x
                  for p, x in zip(pms, crossovers, strict=True)]
        delay = float(min(delays)) if stable else 0.0
    else:
        pm, wgc, delay = np.inf, np.nan, np.inf if stable else 0.0
    phase = _roots(lambda x: _frequency(L, x)[0].imag, w, H.imag) + [w[-1]]
    gains = [1.0 / abs(h) for h in (_frequency(L, x)[0] for x in phase) if h.real < 0]
    gains = [g for g in gains if g > 1.0]
    return (min(gains) if gains else np.inf), pm, wgc, delay


def _plant_side(plant, actuator, structure):
    """The continuous part the hold drives: the plant, or the actuator and the plant
    joined by signal name (inputs the command then the plant's other inputs; outputs
    the plant's then the actuator's)."""
    if actuator is None:
        return plant
    command = actuator.input_labels[0]
    free = [u for u in plant.input_labels if u != structure.command]
    return ct.interconnect(
        [plant, actuator],
        connections=[[f"{plant.name}.{structure.command}", f"{actuator.name}.{u}"]
                     for u in actuator.output_labels],
        inplist=[f"{actuator.name}.{command}"] + [f"{plant.name}.{u}" for u in free],
        inputs=[command] + free,
        outlist=[f"{plant.name}.{y}" for y in plant.output_labels]
        + [f"{actuator.name}.{y}" for y in actuator.output_labels],
        outputs=list(plant.output_labels) + list(actuator.output_labels),
        name=plant.name,
    )


def check_continuous(period, **systems):
    """Raise ValueError naming a system that is already discrete, with the remedy.

    The sampled analyses discretise the loop themselves (the plant by ZOH, the
    controller as :func:`sampled_controller` runs it); a python-control system
    with ``dt != 0`` would otherwise meet python-control's bare "incompatible
    timebases" inside ``interconnect``.
    """
    for argument, system in systems.items():
        if isinstance(system, ct.InputOutputSystem) and not ct.isctime(system, strict=True):
            raise ValueError(
                f"{argument} {system.name!r} is discrete (dt = {system.dt!r}); this analysis "
                f"samples a continuous {argument} itself at period = {period!r} s (ZOH plant, "
                "sampled controller): give the continuous system (a Block or its nlsys). A "
                "discrete controller of your own runs in simulate_sampled, and its loop "
                "linearises with control.linearize"
            )


def sampled_loop(plant, controller, period, *, delay=0, psi_d=0.0, params=None,
                 actuator=None, discretization="explicit"):
    r"""Linearise the sampled heading loop at rest: ZOH plant, sampled controller, margins.

    The continuous loop's operating point at `psi_d` (:func:`operating_point`)
    fixes where to linearise; the plant (behind `actuator`, if given: the
    actuator's lag is then inside the held part) is linearised there and
    discretised exactly under ZOH (``control.sample_system(..., method='zoh')``),
    the controller of :func:`sampled_controller` is linearised as the discrete
    map it is (with `discretization`), and the two are joined by name.

    Parameters
    ----------
    plant : control.NonlinearIOSystem
        A plant as :func:`steering_plant` returns.
    controller : control.NonlinearIOSystem
        A continuous controller as :func:`smc_controller` returns.
    period : float
        Sampling period [s], > 0.
    delay : int, optional
        Computation delay [samples], >= 0 (default 0).
    psi_d : float, optional
        Desired heading [rad] of the operating point (default 0).
    params : dict, optional
        Parameter values by name (plant coefficients, gains).
    actuator : control.NonlinearIOSystem, optional
        An actuator between controller and plant, as for :func:`closed_loop`
        (such as :func:`rudder_actuator` for :func:`remus_steering_plant`);
        default None (the controller drives the plant directly).
    discretization : {'explicit', 'implicit'}, optional
        How the controller is discretised, as for :func:`sampled_controller`:
        ``'explicit'`` (default; forward Euler, the switching value at the
        measured sliding variable) or ``'implicit'`` (at the one predicted
        for the next sample: for the boundary-layer SMC and ISMC the law with
        ``eps + T beta`` in place of ``eps``).

    Returns
    -------
    SampledLoop
        The discrete closed loop and loop transfer, the discrete plant and
        controller, poles, spectral radius, gain and phase margins, gain
        crossover [rad/s] and delay margin [s].

    Raises
    ------
    TypeError
        If an argument has the wrong type.
    ValueError
        If `period`, `delay` or `discretization` is invalid (or
        ``'implicit'`` for a controller without an implicit map), a system is
        discrete already (the message says what to give instead), or a
        signal is missing (an actuator whose input is not the controller's
        output, or whose output is not a plant input, included).
    OperatingPointError
        If the continuous loop has no operating point there.

    Examples
    --------
    The SMC of the paper at 20 Hz: stable, with the damping of the
    plant; with one sample of delay, unstable (it chatters):

    >>> from auv_control import sampled_loop, smc_controller, steering_plant
    >>> ok = sampled_loop(steering_plant(), smc_controller(), 0.05)
    >>> late = sampled_loop(steering_plant(), smc_controller(), 0.05, delay=1)
    >>> round(ok.spectral_radius, 4), round(late.spectral_radius, 4)
    (0.9511, 1.1489)
    >>> ok.closed_loop.state_labels
    ['auv_v', 'auv_r', 'auv_psi']

    The finned SMC on the REMUS 100 at 1.5 m/s, the fin's lag held with the
    plant (its state follows the plant's):

    >>> import numpy as np
    >>> from auv_control import RemusParameters, design_sliding_gains
    >>> from auv_control import remus_steering_plant, rudder_actuator
    >>> model = RemusParameters.prestero()
    >>> g = design_sliding_gains(model, 1.5, np.radians(15), box=0.1)
    >>> fin_smc = smc_controller(model, a1=0.3, beta=g.beta, eps=g.eps, u0=1.5)
    >>> remus = sampled_loop(remus_steering_plant(model, 1.5), fin_smc, 0.05,
    ...                      actuator=rudder_actuator())
    >>> remus.closed_loop.state_labels, remus.stable
    (['remus_v', 'remus_r', 'remus_psi', 'remus_rudder_delta'], True)

    Implicit, the paper's SMC at 0.1 s, twice the explicit bound ``2 eps /
    beta``: the explicit loop is unstable at rest (it chatters), the
    implicit one is not:

    >>> explicit = sampled_loop(steering_plant(), smc_controller(), 0.1)
    >>> implicit = sampled_loop(steering_plant(), smc_controller(), 0.1,
    ...                         discretization="implicit")
    >>> round(explicit.spectral_radius, 3), round(implicit.spectral_radius, 3)
    (1.767, 0.901)
    """
    period = _check_period(period)
    delay = _check_delay(delay)
    check_discretization(discretization)
    check_continuous(period, plant=plant, controller=controller, actuator=actuator)
    rest = _at_rest(plant, controller, actuator, psi_d, params)
    dplant = ct.sample_system(rest.plant, period, method="zoh", name=plant.name)
    dctrl = _controller_map(controller, rest, period, delay, discretization)

    # Joined and broken by the signal rule of closed_loop and loop_transfer.
    structure = loop_structure(dplant, dctrl)
    closed = ct.interconnect(
        structure.systems, connections=structure.connections, inplist=structure.inplist,
        inputs=structure.inputs, outlist=structure.outlist, outputs=structure.outputs,
        name=f"{controller.name}_sampled_loop",
    )
    dest, source, label = _break_point(structure, None)
    channel = _open_loop(structure, dest, source, label)[f"{label}_out", f"{label}_in"]
    L = ct.ss(channel.A, channel.B, -channel.C, -channel.D, dt=period,
              inputs=[f"{label}_in"], outputs=[f"{label}_out"], states=channel.state_labels,
              name=f"L_{label}")
    poles = np.linalg.eigvals(closed.A) if closed.nstates else np.array([])
    radius = float(np.max(np.abs(poles), initial=0.0))
    gm, pm, wgc, delay_margin = _margins(L, radius < 1.0)
    return SampledLoop(
        closed_loop=closed, loop_transfer=L, plant=dplant, controller=dctrl, poles=poles,
        spectral_radius=radius, stable=radius < 1.0, gain_margin=float(gm),
        phase_margin=float(pm), gain_crossover=float(wgc), delay_margin=float(delay_margin),
        period=period, delay=delay,
    )


@dataclasses.dataclass(frozen=True)
class _Rest:
    """The loop at its operating point: the continuous held part linearised there
    (``plant``, names kept), and the controller's states, inputs, outputs and the
    parameters there."""

    plant: ct.StateSpace
    states: np.ndarray
    inputs: list
    outputs: list
    params: dict


def _at_rest(plant, controller, actuator, psi_d, params):
    """Linearise the held part (plant, or actuator and plant) at the loop's operating point."""
    loop = closed_loop(plant, controller, actuator=actuator)
    structure = loop_structure(plant, controller, actuator)
    op = operating_point(loop, psi_d, 0.0, params=params)
    run_params = _check_params(loop, params)
    given = dict(zip(loop.input_labels, op.inputs, strict=True))
    outputs = dict(zip(loop.output_labels, op.outputs, strict=True))
    side = _plant_side(plant, actuator, structure)
    held_input = side.input_labels[0] if actuator is not None else structure.command
    source = structure.command_source.split(".", 1)[1]
    xp, xc = op.states[:side.nstates], op.states[side.nstates:]
    up = [outputs[source] if u == held_input else given.get(u, 0.0) for u in side.input_labels]
    lin = ct.linearize(side, xp, up, params=run_params, copy_names=True, name=plant.name)
    if actuator is not None:  # the plant's states keep their names, as without an actuator
        lin.set_states(list(plant.state_labels)
                       + [f"{actuator.name}_{x}" for x in actuator.state_labels])
    uc = [outputs[u] if u in outputs else given.get(u, 0.0) for u in controller.input_labels]
    return _Rest(lin, np.asarray(xc, dtype=float), uc,
                 [outputs[y] for y in controller.output_labels], run_params)


def _controller_map(controller, rest, period, delay, discretization):
    """The sampled controller linearised at `rest` as the discrete map it runs."""
    sampled = sampled_controller(controller, period, delay=delay,
                                 discretization=discretization)
    return ct.linearize(sampled, np.concatenate([rest.states, rest.outputs * delay]),
                        rest.inputs, params=rest.params, copy_names=True,
                        name=controller.name)


def _zoh(A, B, period):
    """The exact ZOH discretisation ``(e^{AT}, int_0^T e^{As} ds B)``, as
    ``control.sample_system(..., method='zoh')`` computes it."""
    n, m = B.shape
    block = np.zeros((n + m, n + m))
    block[:n, :n], block[:n, n:] = A, B
    E = expm(block * period)
    return E[:n, :n], E[:n, n:]


class LoopRadii:
    """Spectral radii of the linearised sampled loop at rest, over parameter sets (private).

    ``radii(i, period, delay)`` equals ``sampled_loop(plant, controller, period,
    delay=delay, params=param_sets[i], actuator=actuator,
    discretization=discretization).spectral_radius`` (``test_sampled.py``
    checks it), without the margins and the named interconnection: the held
    part is linearised once per parameter set, the sampled controller once
    per period, delay and set of its own parameters, and the two are joined by
    the selection matrices of the signal rule (:func:`loop_structure` on the
    first pair), so that a box's corners over a grid of periods cost little.
    Used by :func:`chatter_map`.
    """

    def __init__(self, plant, controller, *, param_sets=(None,), actuator=None,
                 discretization="explicit"):
        check_discretization(discretization)
        self.controller, self.discretization = controller, discretization
        self.rests = [_at_rest(plant, controller, actuator, 0.0, p) for p in param_sets]
        self._maps, self._selections = {}, None

    def _ctrl(self, rest, period, delay):
        own = tuple(float(np.asarray(rest.params.get(k, v))) for k, v in
                    self.controller.params.items())
        key = (period, delay, own, rest.states.tobytes(), tuple(rest.inputs))
        if key not in self._maps:
            self._maps[key] = _controller_map(self.controller, rest, period, delay,
                                              self.discretization)
        return self._maps[key]

    def _select(self, dplant, dctrl):
        """``(Sp, Sc)``: plant input ``i`` <- controller output ``j``, and back."""
        structure = loop_structure(dplant, dctrl)
        Sp = np.zeros((dplant.ninputs, dctrl.noutputs))
        Sc = np.zeros((dctrl.ninputs, dplant.noutputs))
        for dest, src in structure.connections:
            (d_sys, d_sig), (s_sys, s_sig) = dest.split(".", 1), src.split(".", 1)
            if d_sys == dplant.name and s_sys == dctrl.name:
                Sp[dplant.input_labels.index(d_sig), dctrl.output_labels.index(s_sig)] = 1.0
            elif d_sys == dctrl.name and s_sys == dplant.name:
                Sc[dctrl.input_labels.index(d_sig), dplant.output_labels.index(s_sig)] = 1.0
        return Sp, Sc

    def __call__(self, index, period, delay):
        rest = self.rests[index]
        dctrl = self._ctrl(rest, period, delay)
        if self._selections is None:
            named = ct.sample_system(rest.plant, period, method="zoh", name=rest.plant.name)
            self._selections = self._select(named, dctrl)
        Sp, Sc = self._selections
        Ap, Bp = _zoh(np.asarray(rest.plant.A), np.asarray(rest.plant.B), period)
        Cp, Dp = np.asarray(rest.plant.C), np.asarray(rest.plant.D)
        nx, nu, ny = dctrl.nstates, dctrl.ninputs, dctrl.noutputs  # (0, n) blocks kept 2-D
        Ac, Bc, Cc, Dc = (np.asarray(M, dtype=float).reshape(shape) for M, shape in (
            (dctrl.A, (nx, nx)), (dctrl.B, (nx, nu)), (dctrl.C, (ny, nx)), (dctrl.D, (ny, nu))))
        # y_p = Cp x_p + Dp Sp y_c, y_c = Cc x_c + Dc Sc y_p (the other inputs at 0)
        K = np.eye(Cp.shape[0]) - Dp @ Sp @ Dc @ Sc
        Yp, Yc = np.linalg.solve(K, Cp), np.linalg.solve(K, Dp @ Sp @ Cc)
        A = np.block([[Ap + Bp @ Sp @ Dc @ Sc @ Yp, Bp @ Sp @ (Cc + Dc @ Sc @ Yc)],
                      [Bc @ Sc @ Yp, Ac + Bc @ Sc @ Yc]])
        return float(np.max(np.abs(np.linalg.eigvals(A)), initial=0.0))
