r"""Chatter of the sampled heading loop: its amplitude, a bound on the period, and a map.

Inside the boundary layer, with exact cancellation and an ideal actuator,
the sampled SMC gives for the sliding variable, to first order in ``T``,

.. math::

    S_{k+1} = S_k - g\, S_{k-n}, \qquad g = \beta T / \varepsilon ,

with ``n`` samples of computation delay; it decays for every initial
condition iff all roots of ``z^{n+1} - z^n + g`` lie inside the unit circle,
i.e. ``g < 2 \sin(\pi / (2 (2 n + 1)))``: ``g < 2`` without delay
(``S_{k+1} = (1 - g) S_k``), ``g < 1`` with one sample. :func:`chatter_bound`
gives that period; the guide page derives it. It ignores the plant's yaw
damping between samples (the cancellation of ``f`` happens only at the
samples), so the true boundary, which :func:`chatter_map` measures, lies at a
longer period.

With an actuator (the REMUS fin behind the finned SMC), :func:`sampled_loop`
and :func:`chatter_map` take ``actuator=``: the actuator is held and
linearised with the plant, and ``chatter_bound(..., time_constant=tau)``
keeps a first-order lag in the recurrence (exact for that model; the guide
page shows where the plant between samples still moves the limit).

The implicit discretisation (``discretization='implicit'``, Acary & Brogliato
2010) takes the switching value at the predicted ``S_{k+1}``: the same
recurrence with ``g = beta T / (eps + T beta) < 1``, which decays for every
``T`` with no delay or one sample of it. :func:`chatter_map` runs and
linearises either, and spreads its numbers over a box of the plant's
coefficients (``box=``).
"""

import dataclasses
import itertools
import numbers
import re
from collections.abc import Sequence

import control as ct
import numpy as np
from scipy.integrate import trapezoid
from scipy.optimize import brentq

from .._validation import check_box, check_names, check_real
from ..blocks.loop import closed_loop, loop_structure
from ..controllers.sliding_mode import smc_controller
from ..simulation.hybrid import _sample_times
from ..simulation.response import SimulationError
from ..simulation.sampled import _check_delay, check_discretization, sampled_controller
from ..simulation.sampled_batch import simulate_sampled_batch
from ..vehicles.dynamics import yaw_inertia
from ..vehicles.parameters import SteeringParameters
from ..vehicles.plant import steering_plant
from .sampled import LoopRadii, check_continuous

__all__ = ["chatter_amplitude", "chatter_bound", "chatter_map", "ChatterMap"]


def chatter_amplitude(response, window=2.0, signal="tau"):
    """Peak-to-peak held command over the last `window` seconds: the chatter.

    Defined on the commands at the sample instants (what the computer sends),
    ``max - min`` of ``signal`` over the samples with ``t_k >= t_end - window``.
    A loop that settles has an amplitude that tends to 0 as the run gets
    longer; a limit cycle keeps its amplitude: once the transient is over it
    no longer depends on the run's length, only on the window covering at
    least one period of the cycle.

    Parameters
    ----------
    response : control.TimeResponseData or SampledBatchResult
        From :func:`simulate_sampled` (its ``samples``) or
        :func:`simulate_sampled_batch`.
    window : float, optional
        Length of the final window [s], > 0 (default 2).
    signal : str, optional
        The controller output (default ``'tau'``, the yaw moment [N·m]).

    Returns
    -------
    float or ndarray
        The amplitude in the unit of `signal` (N·m for ``'tau'``); an array of
        shape ``(N,)`` for a batch.

    Raises
    ------
    TypeError
        If `response` is neither kind.
    ValueError
        If `window` is not > 0 or `signal` is not a controller output.

    Examples
    --------
    >>> from auv_control import chatter_amplitude, simulate_sampled, smc_controller
    >>> from auv_control import steering_plant
    >>> resp = simulate_sampled(steering_plant(), smc_controller(), 8.0, period=0.1,
    ...                         x0={"psi": 1.0})
    >>> bool(chatter_amplitude(resp) > 100.0)  # 10 Hz: a limit cycle of the moment
    True
    """
    window = check_real("window", window, positive=True)
    if isinstance(response, ct.TimeResponseData) and hasattr(response, "samples"):
        times, labels = response.samples.time, response.samples.output_labels
        values = np.atleast_2d(response.samples.outputs)[None]
    elif hasattr(response, "commands") and hasattr(response, "command_labels"):
        times, labels, values = response.sample_time, list(response.command_labels), \
            response.commands
    else:
        raise TypeError(
            "response must come from simulate_sampled or simulate_sampled_batch, got "
            f"{type(response).__name__}"
        )
    if signal not in labels:
        raise ValueError(f"signal {signal!r} is not a controller output ({', '.join(labels)})")
    tail = values[:, labels.index(signal), times >= times[-1] - window]
    amplitude = np.ptp(tail, axis=-1)
    return amplitude if values.shape[0] > 1 or not isinstance(
        response, ct.TimeResponseData) else float(amplitude[0])


def _lagged_map(T, gain, time_constant, delay):
    """The one-step map of ``(S_k, m_k, S_{k-1}, ..., S_{k-n})`` inside the layer with
    a first-order actuator lag (``m``: the delivered share of the command)."""
    a = np.exp(-T / time_constant)
    A = np.zeros((delay + 2, delay + 2))
    held = 0 if delay == 0 else delay + 1  # where u_k = S_{k-n} sits
    lag = gain * time_constant * (1.0 - a)  # the part the lag still spends on m_k
    A[0, 0] += 1.0
    A[0, held] += -gain * T + lag
    A[0, 1] += -lag
    A[1, 1] += a
    A[1, held] += 1.0 - a
    if delay:
        A[2, 0] = 1.0
        A[np.arange(3, delay + 2), np.arange(2, delay + 1)] = 1.0
    return A


def _lagged_bound(beta, eps, time_constant, delay, implicit):
    """First period where the lagged map's spectral radius reaches 1 [s] (inf: none on
    the grid, which reaches 10 times the ideal explicit bound and the lag further)."""
    def gain(T):  # the switching term's slope inside the layer [1/s]
        return beta / (eps + T * beta) if implicit else beta / eps

    def excess(T):
        return np.max(np.abs(np.linalg.eigvals(
            _lagged_map(T, gain(T), time_constant, delay)))) - 1.0

    grid = np.linspace(0.0, 10.0 * eps / beta + 10.0 * time_constant, 2001)[1:]
    above = np.nonzero([excess(T) > 0 for T in grid])[0]
    if not above.size:
        return np.inf
    if above[0] == 0:
        return float(grid[0])
    return brentq(excess, grid[above[0] - 1], grid[above[0]], xtol=1e-9)


def chatter_bound(beta, eps, delay=0, *, time_constant=0.0, discretization="explicit"):
    r"""The sufficient chatter-free sampling period of the boundary-layer SMC [s].

    The largest ``T`` for which ``S_{k+1} = S_k - g S_{k-n}`` (``n =
    delay``) decays, i.e. ``g < g_n = 2 sin(pi / (2 (2 n + 1)))``.
    Explicit, ``g = beta T / eps``: ``T* = g_n eps / beta``, ``2 eps /
    beta`` without delay, ``eps / beta`` with one sample. Implicit
    (the switching value at the predicted ``S_{k+1}``), ``g = beta T /
    (eps + T beta) < 1``: no limit (inf) for ``n = 0`` (``g_0 = 2``) and
    ``n = 1`` (``g_1 = 1``); ``T* = g_n eps / ((1 - g_n) beta)`` for ``n >= 2``.

    With an actuator lag ``time_constant = tau > 0`` between the held
    command ``u_k = S_{k-n}`` and what reaches the plant (``m``,
    ``tau m' = u_k - m``), the map over one period is, exactly for this
    model,

    .. math::

        m_{k+1} &= a\, m_k + (1 - a)\, u_k, \qquad a = e^{-T/\tau}, \\
        S_{k+1} &= S_k - k \left[T u_k + \tau (1 - a)(m_k - u_k)\right],

    with ``k = beta / eps`` (explicit) or ``beta / (eps + T beta)``
    (implicit), and the bound is the first period where its spectral radius
    reaches 1 (found on a grid to ``10 eps / beta + 10 tau``, then by
    ``brentq``; inf if it stays below 1 there); ``tau -> 0`` gives the
    closed form.

    Parameters
    ----------
    beta : float or ndarray
        Switching gain [rad/s²], > 0.
    eps : float or ndarray
        Boundary-layer width [rad/s], > 0.
    delay : int, optional
        Computation delay [samples], >= 0 (default 0).
    time_constant : float, optional
        Actuator lag [s], >= 0 (default 0: an ideal actuator).
    discretization : {'explicit', 'implicit'}, optional
        Of the switching term, as for :func:`sampled_controller` (default
        ``'explicit'``).

    Returns
    -------
    float or ndarray
        The period [s] (`beta` and `eps` broadcast); inf where every period
        is chatter-free by this argument.

    Raises
    ------
    TypeError, ValueError
        If `delay` is not a whole number >= 0, `beta`, `eps` not > 0,
        `time_constant` not >= 0, or `discretization` not one of its names.

    Examples
    --------
    >>> from auv_control import chatter_bound
    >>> round(chatter_bound(20.0, 0.5), 6), round(chatter_bound(20.0, 0.5, delay=1), 6)
    (0.05, 0.025)

    A lag of 0.1 s (the REMUS fin's) with ``beta / eps = 5`` 1/s: longer
    without delay, shorter with one sample, than the ideal 0.4 s and 0.2 s:

    >>> [round(chatter_bound(5.0, 1.0, n, time_constant=0.1), 3) for n in (0, 1)]
    [0.599, 0.173]

    Implicit: no limit without delay nor with one sample; with two,
    ``g_2 = 2 sin(pi / 10) = 0.618``, ``T* = 0.618 * 0.5 / (0.382 * 20)``:

    >>> [round(chatter_bound(20.0, 0.5, n, discretization="implicit"), 4) for n in (0, 1, 2)]
    [inf, inf, 0.0405]
    """
    delay = _check_delay(delay)
    time_constant = check_real("time_constant", time_constant, nonnegative=True)
    implicit = check_discretization(discretization) == "implicit"
    beta, eps = (np.asarray(v, dtype=float) for v in (beta, eps))
    if not (np.all(beta > 0) and np.all(eps > 0)):
        raise ValueError(f"beta and eps must be > 0, got beta={beta!r}, eps={eps!r}")
    limit = 2.0 * np.sin(np.pi / (2 * (2 * delay + 1)))  # g_n
    if time_constant > 0:
        beta, eps = np.broadcast_arrays(beta, eps)
        bound = np.vectorize(lambda b, e: _lagged_bound(b, e, time_constant, delay,
                                                        implicit))(beta, eps)
    elif not implicit:
        bound = limit * eps / beta
    elif delay <= 1:  # g < 1 <= g_n: every period (g_1 = 1 exactly, not in floats)
        bound = np.full(np.broadcast(beta, eps).shape, np.inf)
    else:
        bound = limit * eps / ((1.0 - limit) * beta)
    return float(bound) if np.ndim(bound) == 0 else bound


#: The coefficients a box scales by default, those of them the plant has: the yaw
#: inertia (what a moment achieves), the yaw damping and the sway-to-yaw coupling
#: (what acts between the samples) and the fin's moment (REMUS).
CHATTER_COEFFICIENTS = ("I_z", "N_rdot", "N_v", "N_r", "N_uv", "N_rr", "N_uudr")


def _range(nominal, corners):
    """``(min, max)`` over the nominal run and the box's corners (NaN ignored)."""
    every = np.concatenate([nominal[None], corners])
    return np.stack([np.fmin.reduce(every, axis=0), np.fmax.reduce(every, axis=0)])


def _onset(periods, chattering):
    """Shortest period of the grid (axis -2 of `chattering`) at which a run chatters [s]."""
    first = np.where(chattering, periods[:, None], np.inf).min(axis=-2)
    return np.where(np.isfinite(first), first, np.nan)


@dataclasses.dataclass(frozen=True, eq=False)
class ChatterMap:
    """Chatter over sampling periods, boundary layers and delays, from :func:`chatter_map`.

    The arrays without ``box_`` are the nominal plant's; those with it hold
    the same numbers for each corner of the box (the first axis, in
    ``itertools.product((1 - box, 1 + box), repeat=k)`` order of
    `coefficients`; length 0 without a box). The properties ``*_range``
    give the ``(min, max)`` over the nominal run and the corners.

    Parameters
    ----------
    periods : ndarray, shape (n_T,)
        Sampling periods [s].
    eps_values : ndarray, shape (n_eps,)
        Boundary-layer widths [rad/s].
    delays : tuple of int
        Computation delays [samples].
    amplitude : ndarray, shape (n_delay, n_T, n_eps)
        :func:`chatter_amplitude` of `signal` in each simulated run (N·m for
        ``'tau'``, rad for the rudder command ``'delta_c'``); inf for a run
        that diverged.
    chattering : ndarray of bool, same shape
        ``amplitude > threshold`` (a diverged run chatters).
    bias : ndarray, same shape
        Mean heading error ``psi - psi_d`` over the final window [rad]
        (time average of the heading; the reference is 0): the offset a limit
        cycle keeps, beside its swing `amplitude`; NaN for a run that
        diverged.
    diverged : ndarray of bool, same shape
        Runs that passed the divergence bound of :func:`simulate_sampled`.
    spectral_radius : ndarray, same shape
        Of the linearised sampled loop (:func:`sampled_loop` with the same
        `discretization`); > 1: the linear loop is unstable at rest, and the
        nonlinear one settles into a limit cycle (or diverges).
    bound : ndarray, shape (n_delay, n_eps)
        :func:`chatter_bound` of the `discretization` [s] (inf: none).
    linear_boundary : ndarray, shape (n_delay, n_eps)
        The period [s] at which the linearised sampled loop's spectral radius
        reaches 1 (found by ``brentq`` between the grid's periods; NaN where
        it does not cross 1 from below within `periods`).
    threshold : float
        Amplitude (unit of `signal`) above which a run counts as chattering.
    signal : str
        The controller output measured: the command (``'tau'``, ``'delta_c'``).
    beta : float
        Switching gain [rad/s²].
    psi0 : float
        Initial heading error of each run [rad].
    duration, window : float
        Length of each run and of the final window [s].
    discretization : str
        ``'explicit'`` or ``'implicit'``, as for :func:`sampled_controller`.
    box : float
        Relative half-width of the box of plant coefficients (0: none).
    coefficients : tuple of str
        The plant's coefficients the box scales (empty without a box).
    corner_factors : ndarray, shape (n_corners, n_coefficients)
        The factor of each coefficient at each corner.
    box_amplitude, box_bias, box_spectral_radius : ndarray, shape (n_corners, n_delay, n_T, n_eps)
        `amplitude`, `bias` and `spectral_radius` at each corner.
    box_linear_boundary : ndarray, shape (n_corners, n_delay, n_eps)
        `linear_boundary` at each corner [s].

    Examples
    --------
    >>> from auv_control import chatter_map
    >>> cmap = chatter_map([0.02, 0.1], [0.5], duration=6.0)
    >>> cmap.chattering[0, :, 0].tolist()
    [False, True]
    >>> implicit = chatter_map([0.02, 0.1], [0.5], duration=6.0, discretization="implicit")
    >>> implicit.chattering[0, :, 0].tolist()
    [False, False]
    """

    periods: np.ndarray
    eps_values: np.ndarray
    delays: tuple
    amplitude: np.ndarray
    chattering: np.ndarray
    spectral_radius: np.ndarray
    bound: np.ndarray
    linear_boundary: np.ndarray
    threshold: float
    signal: str
    beta: float
    psi0: float
    duration: float
    window: float
    discretization: str
    bias: np.ndarray
    diverged: np.ndarray
    box: float
    coefficients: tuple
    corner_factors: np.ndarray
    box_amplitude: np.ndarray
    box_bias: np.ndarray
    box_spectral_radius: np.ndarray
    box_linear_boundary: np.ndarray

    @property
    def amplitude_range(self):
        """``(min, max)`` of `amplitude` over the nominal plant and the box's corners,
        shape (2, n_delay, n_T, n_eps)."""
        return _range(self.amplitude, self.box_amplitude)

    @property
    def bias_range(self):
        """``(min, max)`` of `bias` [rad] over the nominal plant and the box's corners
        (diverged runs left out; NaN if all diverged), shape (2, n_delay, n_T, n_eps)."""
        return _range(self.bias, self.box_bias)

    @property
    def spectral_radius_range(self):
        """``(min, max)`` of `spectral_radius` over the nominal plant and the box's
        corners, shape (2, n_delay, n_T, n_eps)."""
        return _range(self.spectral_radius, self.box_spectral_radius)

    @property
    def linear_boundary_range(self):
        """``(min, max)`` of `linear_boundary` [s] over the nominal plant and the box's
        corners (NaN entries left out), shape (2, n_delay, n_eps)."""
        return _range(self.linear_boundary, self.box_linear_boundary)

    @property
    def onset(self):
        """Shortest period of the grid at which the nominal run chatters [s], shape
        (n_delay, n_eps); NaN where none does."""
        return _onset(self.periods, self.chattering)

    @property
    def onset_range(self):
        """Shortest period of the grid at which some run of the box chatters, and at
        which every run does [s], shape (2, n_delay, n_eps); NaN where none is.

        The spread of the measured limit over the box (both equal `onset`
        without a box)."""
        every = np.concatenate([self.chattering[None], self.box_amplitude > self.threshold])
        return np.stack([_onset(self.periods, every.any(axis=0)),
                         _onset(self.periods, every.all(axis=0))])


def chatter_threshold(beta):
    """Default chatter threshold [N·m]: 1 % of the switching authority ``beta (I_z - N_rdot)``
    on the paper's inertia (private helper of :func:`chatter_map` and the command line)."""
    return 0.01 * beta * yaw_inertia(SteeringParameters.paper().as_dict())


def _values(name, values):
    if isinstance(values, numbers.Real) and not isinstance(values, bool):
        values = [values]
    if isinstance(values, (str, bytes)) or not np.iterable(values) or not len(values):
        raise TypeError(f"{name} must be a non-empty sequence of positive numbers, got {values!r}")
    return np.array([check_real(f"{name}[{i}]", v, positive=True) for i, v in enumerate(values)])


def _coefficients(plant, box, coefficients):
    """The coefficients the box scales (checked) and the corners' factors."""
    if box == 0:
        if coefficients is not None:
            raise ValueError("coefficients name what a box scales; give box > 0 with them")
        return (), np.empty((0, 0))
    if coefficients is None:
        coefficients = tuple(c for c in CHATTER_COEFFICIENTS if c in plant.params)
        if not coefficients:
            raise ValueError(
                f"plant {plant.name!r} has none of the default box coefficients "
                f"({', '.join(CHATTER_COEFFICIENTS)}); name its coefficients to scale with "
                "coefficients=(...)"
            )
    if isinstance(coefficients, str) or not isinstance(coefficients, Sequence) or not all(
            isinstance(c, str) for c in coefficients):
        raise TypeError(f"coefficients must be a sequence of names, got {coefficients!r}")
    coefficients = tuple(coefficients)
    if not coefficients or len(set(coefficients)) != len(coefficients):
        raise ValueError(f"coefficients must be distinct names, at least one; got {coefficients}")
    check_names("coefficients", coefficients, tuple(plant.params))
    factors = np.array(list(itertools.product((1.0 - box, 1.0 + box),
                                              repeat=len(coefficients))))
    return coefficients, factors


def _output_times(duration, window, period):
    """Every sample instant (the same floats as the loop's) and the final window densely
    (16 points a period, for the time average of the heading)."""
    tail = np.linspace(duration - window, duration, int(np.ceil(16 * window / period)) + 1)
    return np.union1d(_sample_times(0.0, duration, period), tail)


def _runs(plant, controller, times, period, delay, x0, params, actuator, discretization,
          window, signal):
    """Amplitude, bias and divergence of a batch of runs. A batch in which a run diverges
    stops there, naming the run (``in run i``); it is marked and the others run again."""
    tail = times >= times[-1] - window

    def batch(index):
        res = simulate_sampled_batch(
            plant, controller, times, period=period, delay=delay, x0=x0,
            params={k: v[index] for k, v in params.items()}, actuator=actuator,
            discretization=discretization, engine="numpy")
        psi = res.outputs["psi"][:, tail]
        bias = trapezoid(psi, times[tail], axis=-1) / (times[tail][-1] - times[tail][0])
        return np.atleast_1d(chatter_amplitude(res, window, signal)), bias

    n = len(params["eps"])
    amplitude, bias = np.full(n, np.inf), np.full(n, np.nan)
    index = np.arange(n)
    while index.size:
        try:
            amplitude[index], bias[index] = batch(index)
            break
        except SimulationError as err:
            named = re.search(r" in run (\d+)", str(err)) if index.size > 1 else None
            if named is None:  # one run, or a message without the run: one at a time
                for i in index if index.size > 1 else ():
                    try:
                        amplitude[i], bias[i] = (v[0] for v in batch(np.array([i])))
                    except SimulationError:
                        pass
                break
            index = np.delete(index, int(named.group(1)))
    return amplitude, bias, ~np.isfinite(amplitude)


def chatter_map(
    periods, eps_values, *, delays=(0,), plant=None, controller=None, psi0=1.0,
    duration=10.0, window=2.0, threshold=None, actuator=None, discretization="explicit",
    box=0.0, coefficients=None,
):
    r"""Simulate the sampled SMC over a grid of periods, boundary layers and delays.

    Each run starts ``psi0`` off the (zero) reference and lasts `duration`;
    its chatter is :func:`chatter_amplitude` of the controller's command
    (its output that drives the plant or `actuator`) over the last `window`,
    and its bias the time average of the heading over that window. For each
    delay and period the boundary layers (and the box's corners) are one
    batch (:func:`simulate_sampled_batch`, numpy engine, ``eps`` and the
    coefficients per run); a batch in which a run diverges is run again one
    run at a time, and the runs that diverge are marked. The linear sampled
    loop's spectral radius (that of :func:`sampled_loop`, computed without
    its margins) and :func:`chatter_bound` come beside it.

    With ``box > 0`` every run is repeated at the ``2**k`` corners of a box
    that scales each of `coefficients` of the plant by ``1 - box`` or ``1 +
    box`` (the controller keeps its nominal model), and the map records the
    numbers at each corner (``box_*``) and their spread (``*_range``,
    ``onset_range``). The runs cost ``2**k + 1`` times the nominal ones:
    keep ``k`` small.

    Parameters
    ----------
    periods : sequence of float
        Sampling periods [s], > 0.
    eps_values : sequence of float
        Boundary-layer widths [rad/s], > 0.
    delays : sequence of int, optional
        Computation delays [samples] (default ``(0,)``).
    plant : control.NonlinearIOSystem, optional
        Default :func:`steering_plant` (the paper preset).
    controller : control.NonlinearIOSystem, optional
        A controller with the gains ``beta`` and ``eps``; default
        :func:`smc_controller` (paper gains).
    psi0 : float, optional
        Initial heading error [rad] (default 1, the paper's).
    duration : float, optional
        Length of each run [s] (default 10), >= 2 `window`.
    window : float, optional
        Final window of :func:`chatter_amplitude` and of the bias [s]
        (default 2).
    threshold : float, optional
        Amplitude (unit of the command) above which a run chatters; default,
        for a moment command ``'tau'`` only, 1 % of the switching authority
        ``beta (I_z - N_rdot)`` of the controller's gains on the paper's
        inertia (1.67 N·m). Required for any other command.
    actuator : control.NonlinearIOSystem, optional
        An actuator between controller and plant, as for :func:`closed_loop`
        (:func:`rudder_actuator` for :func:`remus_steering_plant`); it is
        simulated and linearised with the plant.
    discretization : {'explicit', 'implicit'}, optional
        How the controller is sampled, in the runs and in the linear loop, as
        for :func:`sampled_controller` (default ``'explicit'``).
    box : float, optional
        Relative half-width of the box of plant coefficients, in [0, 1)
        (default 0: the nominal plant only).
    coefficients : sequence of str, optional
        The plant's coefficients the box scales; default those of
        ``('I_z', 'N_rdot', 'N_v', 'N_r', 'N_uv', 'N_rr', 'N_uudr')`` the
        plant has (the yaw inertia, what damps or couples yaw between the
        samples, the fin's moment: 4 on the paper's plant, 5 on the REMUS
        one). Only with ``box > 0``.

    Returns
    -------
    ChatterMap

    Raises
    ------
    TypeError, ValueError
        If a grid is empty or holds a value out of range, `duration` is
        shorter than twice `window`, `threshold` is missing for a command
        other than ``'tau'``, a system is discrete already, plant, actuator
        and controller do not join (:func:`closed_loop`), `discretization`
        is not one of its names (or ``'implicit'`` for a controller without
        an implicit map), `box` is not in [0, 1), or `coefficients` is given
        without a box, names no coefficient of the plant or one twice.

    Examples
    --------
    >>> from auv_control import chatter_map
    >>> cmap = chatter_map([0.04, 0.06], [0.5], delays=(0, 1), duration=6.0)
    >>> cmap.chattering[:, :, 0].tolist()
    [[False, False], [True, True]]

    At 0.1 s the explicit loop chatters at every corner of a ±20 % box of
    the yaw inertia, its heading biased by more than 0.05 rad; the implicit
    one chatters at none, its bias under 0.01 rad:

    >>> kw = dict(duration=6.0, box=0.2, coefficients=("I_z", "N_rdot"))
    >>> ex = chatter_map([0.1], [0.5], **kw)
    >>> im = chatter_map([0.1], [0.5], discretization="implicit", **kw)
    >>> ex.onset_range[:, 0, 0].tolist(), im.onset_range[:, 0, 0].tolist()
    ([0.1, 0.1], [nan, nan])
    >>> bool(ex.bias_range[1, 0, 0, 0] < -0.05), bool(abs(im.bias_range).max() < 0.01)
    (True, True)
    """
    periods = _values("periods", periods)
    eps_values = _values("eps_values", eps_values)
    if isinstance(delays, numbers.Integral):
        delays = (delays,)
    delays = tuple(_check_delay(n) for n in delays)
    duration = check_real("duration", duration, positive=True)
    window = check_real("window", window, positive=True)
    if duration < 2 * window:
        raise ValueError(f"duration = {duration} s must be at least twice window = {window} s")
    check_discretization(discretization)
    box = check_box("box", box)
    plant = steering_plant() if plant is None else plant
    controller = smc_controller() if controller is None else controller
    check_continuous(min(periods), plant=plant, controller=controller, actuator=actuator)
    closed_loop(plant, controller, actuator=actuator)  # its checks, with their messages
    # refuses discretization="implicit" for a controller without an implicit map, up front
    sampled_controller(controller, min(periods), discretization=discretization)
    coefficients, factors = _coefficients(plant, box, coefficients)
    signal = loop_structure(plant, controller, actuator).command_source.split(".", 1)[1]
    beta = float(controller.params["beta"])
    if threshold is None:
        if signal != "tau":
            raise ValueError(
                f"threshold is required for the command {signal!r} (in its unit); the "
                "default is for a yaw moment 'tau' only"
            )
        threshold = chatter_threshold(beta)
    threshold = check_real("threshold", threshold, positive=True)

    # Run r = c * n_eps + k: corner c (0 the nominal plant, then the box's), eps k.
    n_eps, n_sets = eps_values.size, 1 + len(factors)
    scales = np.vstack([np.ones((1, len(coefficients))), factors])
    params = {"eps": np.tile(eps_values, n_sets)}
    for j, name in enumerate(coefficients):
        params[name] = np.repeat(float(plant.params[name]) * scales[:, j], n_eps)
    sets = [{k: float(v[r]) for k, v in params.items()} for r in range(n_sets * n_eps)]
    radii = LoopRadii(plant, controller, param_sets=sets, actuator=actuator,
                      discretization=discretization)

    shape = (n_sets, len(delays), periods.size, n_eps)
    amplitude, bias, diverged, radius = (np.empty(shape), np.empty(shape),
                                         np.empty(shape, dtype=bool), np.empty(shape))
    x0 = _x0(plant, psi0)
    for i, n in enumerate(delays):
        for j, T in enumerate(periods):
            a, b, d = _runs(plant, controller, _output_times(duration, window, T), T, n, x0,
                            params, actuator, discretization, window, signal)
            amplitude[:, i, j], bias[:, i, j], diverged[:, i, j] = (
                v.reshape(n_sets, n_eps) for v in (a, b, d))
            for r in range(n_sets * n_eps):
                radius[r // n_eps, i, j, r % n_eps] = radii(r, T, n)
    bound = np.array([chatter_bound(beta, eps_values, n, discretization=discretization)
                      for n in delays])
    boundary = np.full((n_sets, len(delays), n_eps), np.nan)
    for c, (i, n), k in itertools.product(range(n_sets), enumerate(delays), range(n_eps)):
        above = np.nonzero(radius[c, i, :, k] > 1.0)[0]
        if above.size and above[0] > 0:
            j = above[0]
            boundary[c, i, k] = brentq(
                lambda T, r=c * n_eps + k, n=n: radii(r, T, n) - 1.0,
                periods[j - 1], periods[j], xtol=1e-5,
            )
    return ChatterMap(
        periods=periods, eps_values=eps_values, delays=delays, amplitude=amplitude[0],
        chattering=amplitude[0] > threshold, spectral_radius=radius[0], bound=bound,
        linear_boundary=boundary[0], threshold=threshold, signal=signal, beta=beta,
        psi0=float(psi0), duration=duration, window=window, discretization=discretization,
        bias=bias[0], diverged=diverged[0], box=box, coefficients=coefficients,
        corner_factors=factors.reshape(len(factors), len(coefficients)),
        box_amplitude=amplitude[1:], box_bias=bias[1:], box_spectral_radius=radius[1:],
        box_linear_boundary=boundary[1:],
    )


def _x0(plant, psi0):
    x0 = np.zeros(plant.nstates)
    x0[list(plant.state_labels).index("psi")] = check_real("psi0", psi0)
    return x0
