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
"""

import dataclasses
import functools
import numbers

import control as ct
import numpy as np
from scipy.optimize import brentq

from .._validation import check_real
from ..blocks.loop import closed_loop, loop_structure
from ..controllers.sliding_mode import smc_controller
from ..simulation.sampled import _check_delay
from ..simulation.sampled_batch import simulate_sampled_batch
from ..vehicles.dynamics import yaw_inertia
from ..vehicles.parameters import SteeringParameters
from ..vehicles.plant import steering_plant
from .sampled import check_continuous, sampled_loop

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


def _lagged_bound(gain, time_constant, delay):
    """First period where the lagged map's spectral radius reaches 1 [s]."""
    def excess(T):
        return np.max(np.abs(np.linalg.eigvals(
            _lagged_map(T, gain, time_constant, delay)))) - 1.0

    grid = np.linspace(0.0, 10.0 / gain + 10.0 * time_constant, 2001)[1:]
    above = np.nonzero([excess(T) > 0 for T in grid])[0]
    if not above.size:
        return np.inf
    if above[0] == 0:
        return float(grid[0])
    return brentq(excess, grid[above[0] - 1], grid[above[0]], xtol=1e-9)


def chatter_bound(beta, eps, delay=0, *, time_constant=0.0):
    r"""The sufficient chatter-free sampling period of the boundary-layer SMC [s].

    The largest ``T`` for which ``S_{k+1} = S_k - (beta T / eps) S_{k-n}``
    (``n = delay``) decays: ``T* = 2 sin(pi / (2 (2 n + 1))) eps / beta``;
    ``2 eps / beta`` without delay, ``eps / beta`` with one sample.

    With an actuator lag ``time_constant = tau > 0`` between the held
    command ``u_k = S_{k-n}`` and what reaches the plant (``m``,
    ``tau m' = u_k - m``), the map over one period is, exactly for this
    model,

    .. math::

        m_{k+1} &= a\, m_k + (1 - a)\, u_k, \qquad a = e^{-T/\tau}, \\
        S_{k+1} &= S_k - \frac{\beta}{\varepsilon}
                   \left[T u_k + \tau (1 - a)(m_k - u_k)\right],

    and the bound is the first period where its spectral radius reaches 1
    (found on a grid, then by ``brentq``); ``tau -> 0`` gives the closed form.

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

    Returns
    -------
    float or ndarray
        The period [s] (`beta` and `eps` broadcast).

    Raises
    ------
    TypeError, ValueError
        If `delay` is not a whole number >= 0, `beta`, `eps` not > 0, or
        `time_constant` not >= 0.

    Examples
    --------
    >>> from auv_control import chatter_bound
    >>> round(chatter_bound(20.0, 0.5), 6), round(chatter_bound(20.0, 0.5, delay=1), 6)
    (0.05, 0.025)

    A lag of 0.1 s (the REMUS fin's) with ``beta / eps = 5`` 1/s: longer
    without delay, shorter with one sample, than the ideal 0.4 s and 0.2 s:

    >>> [round(chatter_bound(5.0, 1.0, n, time_constant=0.1), 3) for n in (0, 1)]
    [0.599, 0.173]
    """
    delay = _check_delay(delay)
    time_constant = check_real("time_constant", time_constant, nonnegative=True)
    beta, eps = (np.asarray(v, dtype=float) for v in (beta, eps))
    if not (np.all(beta > 0) and np.all(eps > 0)):
        raise ValueError(f"beta and eps must be > 0, got beta={beta!r}, eps={eps!r}")
    if time_constant == 0:
        bound = 2.0 * np.sin(np.pi / (2 * (2 * delay + 1))) * eps / beta
    else:
        gains = np.broadcast_to(beta / eps, np.broadcast(beta, eps).shape)
        bound = np.vectorize(lambda g: _lagged_bound(g, time_constant, delay))(gains)
    return float(bound) if np.ndim(bound) == 0 else bound


@dataclasses.dataclass(frozen=True, eq=False)
class ChatterMap:
    """Chatter over sampling periods, boundary layers and delays, from :func:`chatter_map`.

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
        ``'tau'``, rad for the rudder command ``'delta_c'``).
    chattering : ndarray of bool, same shape
        ``amplitude > threshold``.
    spectral_radius : ndarray, same shape
        Of the linearised sampled loop (:func:`sampled_loop`); > 1: the
        linear loop is unstable at rest, and the nonlinear one settles into a
        limit cycle.
    bound : ndarray, shape (n_delay, n_eps)
        :func:`chatter_bound` [s].
    linear_boundary : ndarray, shape (n_delay, n_eps)
        The period [s] at which the linearised sampled loop's spectral radius
        reaches 1 (found by ``brentq`` between the grid's periods; NaN where
        it does not cross 1 within `periods`).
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

    Examples
    --------
    >>> from auv_control import chatter_map
    >>> cmap = chatter_map([0.02, 0.1], [0.5], duration=6.0)
    >>> cmap.chattering[0, :, 0].tolist()
    [False, True]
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


def chatter_map(
    periods, eps_values, *, delays=(0,), plant=None, controller=None, psi0=1.0,
    duration=10.0, window=2.0, threshold=None, actuator=None,
):
    r"""Simulate the sampled SMC over a grid of periods, boundary layers and delays.

    Each run starts ``psi0`` off the (zero) reference and lasts `duration`;
    its chatter is :func:`chatter_amplitude` of the controller's command
    (its output that drives the plant or `actuator`) over the last `window`. For each
    delay and period the boundary layers are one batch
    (:func:`simulate_sampled_batch`, ``eps`` per run); the linear sampled
    loop's spectral radius (:func:`sampled_loop`) and :func:`chatter_bound`
    come beside it.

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
        Final window of :func:`chatter_amplitude` [s] (default 2).
    threshold : float, optional
        Amplitude (unit of the command) above which a run chatters; default,
        for a moment command ``'tau'`` only, 1 % of the switching authority
        ``beta (I_z - N_rdot)`` of the controller's gains on the paper's
        inertia (1.67 N·m). Required for any other command.
    actuator : control.NonlinearIOSystem, optional
        An actuator between controller and plant, as for :func:`closed_loop`
        (:func:`rudder_actuator` for :func:`remus_steering_plant`); it is
        simulated and linearised with the plant.

    Returns
    -------
    ChatterMap

    Raises
    ------
    TypeError, ValueError
        If a grid is empty or holds a value out of range, `duration` is
        shorter than twice `window`, `threshold` is missing for a command
        other than ``'tau'``, a system is discrete already, or plant,
        actuator and controller do not join (:func:`closed_loop`).

    Examples
    --------
    >>> from auv_control import chatter_map
    >>> cmap = chatter_map([0.04, 0.06], [0.5], delays=(0, 1), duration=6.0)
    >>> cmap.chattering[:, :, 0].tolist()
    [[False, False], [True, True]]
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
    plant = steering_plant() if plant is None else plant
    controller = smc_controller() if controller is None else controller
    check_continuous(min(periods), plant=plant, controller=controller, actuator=actuator)
    closed_loop(plant, controller, actuator=actuator)  # its checks, with their messages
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
    loop = functools.partial(sampled_loop, plant, controller, actuator=actuator)

    shape = (len(delays), periods.size, eps_values.size)
    amplitude, radius = np.empty(shape), np.empty(shape)
    for i, n in enumerate(delays):
        for j, T in enumerate(periods):
            res = simulate_sampled_batch(
                plant, controller, np.linspace(0.0, duration, 2), period=T, delay=n,
                x0=_x0(plant, psi0), params={"eps": eps_values}, actuator=actuator,
            )
            amplitude[i, j] = chatter_amplitude(res, window, signal)
            for k, eps in enumerate(eps_values):
                radius[i, j, k] = loop(T, delay=n, params={"eps": float(eps)}).spectral_radius
    bound = np.array([chatter_bound(beta, eps_values, n) for n in delays])
    boundary = np.full((len(delays), eps_values.size), np.nan)
    for i, n in enumerate(delays):
        for k, eps in enumerate(eps_values):
            above = np.nonzero(radius[i, :, k] > 1.0)[0]
            if above.size and above[0] > 0:
                j = above[0]
                boundary[i, k] = brentq(
                    lambda T, n=n, eps=eps: loop(
                        T, delay=n, params={"eps": float(eps)}).spectral_radius - 1.0,
                    periods[j - 1], periods[j], xtol=1e-5,
                )
    return ChatterMap(
        periods=periods, eps_values=eps_values, delays=delays, amplitude=amplitude,
        chattering=amplitude > threshold, spectral_radius=radius, bound=bound,
        linear_boundary=boundary, threshold=threshold, signal=signal, beta=beta,
        psi0=float(psi0), duration=duration, window=window,
    )


def _x0(plant, psi0):
    x0 = np.zeros(plant.nstates)
    x0[list(plant.state_labels).index("psi")] = check_real("psi0", psi0)
    return x0
