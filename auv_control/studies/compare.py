r"""Every heading controller on the same scenarios, continuous and sampled: a fair comparison.

The controllers and how each is tuned (:func:`compare_controllers`), on the
paper preset with ``psi(0) = 1`` rad and ``psi_d = 0``:

- ``smc``, ``ismc``: the paper's gains (``a1 = 1``, ``beta = 20``,
  ``eps = 0.5``; ISMC ``a2 = 0.25``).
- ``sta``: the super-twisting on the same surface (``a1 = 1``) with the same
  first move, ``M k1 |S(0)|^(1/2) = M beta`` at ``S(0) = a1 e1(0) = 1``, so
  ``k1 = 20``, and Levant's ``k2 = 1.1 L`` for the paper's disturbance bound
  ``|d'| <= 2`` N·m/s (``L = 2 / M``; with ``k1^2 >= 4 k2`` Moreno & Osorio's
  condition asks only ``k2 > L``). The bound covers the disturbance, not the
  state-dependent error of a wrong model (the ±20 % corners) nor the
  actuator limit: there the super-twisting holds by its large ``k1``, not by
  a certificate.
- ``pid``: the same first moment as the SMC (``kp e1(0) = M beta = 167``
  N·m, ``M = I_z - N_rdot``) and the SMC's dominant pole: on the yaw
  equation ``M r' = n_r r + tau`` (``n_r = Y_rdot u0 + N_r``, sway neglected)
  the characteristic polynomial ``M s^3 + (kd - n_r) s^2 + kp s + ki`` is
  placed at ``M (s + a1)^2 (s + p)``, which fixes ``p`` from ``kp``.
- ``lqr``: ``Q = diag(0, 0, 1, a1^2 / 4)`` on ``(v, r, e1, z)`` and ``R``
  scaled until the heading gain is the same 167 N·m/rad, so that all four
  ask for the same moment at the start.

The scenarios (:func:`compare_scenarios`): nominal; four corners of the
±20 % box (all coefficients low, all high, the SMC's worst corner by
:func:`worst_box_corner` and its mirror); a constant disturbance of 5 N·m;
the paper's ``2 cos t``; measurement noise on ``psi`` and ``r``; an actuator
limit of 50 N·m. The finned plant is not part of it.

The cases (:func:`compare`): every controller on every scenario

- **continuous**, through the public :func:`simulate_batch` (adaptive RK45,
  ``rtol = 1e-7`` and ``atol = 1e-9`` per run, all scenarios in one batch).
  A controller that switches discontinuously (its block's
  ``discontinuous``: the super-twisting's ``z' = -k2 sgn S``) cannot be
  integrated so (the adaptive step collapses at every sign change, and a
  fixed step tabulates its own artefact: a fixed-step RK4 of 2 ms held the
  super-twisting at a steady moment and heading error with no disturbance
  at all, shrinking with the step); it runs as it runs, sampled, and its continuous case is the
  sampled law at a fast period (``fast_period``, 1 ms by default), implicit
  where it has an implicit form (explicit otherwise), and labelled so;
- **sampled**, through the public :func:`simulate_sampled_batch`: the
  controller computed at the samples ``t_k = k T`` (no computation delay),
  its moment held in between (zero-order hold), the plant integrated
  between the samples; at each period of ``periods`` (20, 50 and 100 ms by
  default) and each discretisation of ``discretizations``: ``'explicit'``
  (forward Euler on the controller's states, the switching value at the
  measured sliding variable) and ``'implicit'`` (the switching value at the
  predicted one: the boundary-layer SMC and ISMC as the law with ``eps + T
  beta``, the super-twisting in Brogliato, Polyakov & Efimov's closed form;
  :func:`sampled_controller`). The PID and the LQR are continuous, linear
  laws: they have no implicit form (the explicit one is their
  discretisation), so they have no implicit cases; nor has any controller
  without an implicit form.

The measurement noise (standard deviation 1e-3 rad on ``psi`` and 1e-3 rad/s
on ``r``) is one realisation per seed: independent draws every 10 ms, linear
in between. It enters the controller's measurements only (the steady error
is the true heading's): a continuous controller sees it continuously, a
sampled one reads it at its samples, an independent draw at each sample for
periods that are whole multiples of 10 ms.

All the steady metrics are taken over the same final window ``W``, by
default ``4 pi`` s (two periods of the paper's ``2 cos t``, so a periodic
steady state gives the same numbers whatever the run's length; with the
default 30 s run it starts at 17.4 s, after every loop has settled, the
ISMC's slow integral included): the steady-state error (max ``|e1|``), the
RMS moment and the energy (:math:`\int_W \tau^2 dt`), and the chattering,
all on the output grid of 5 ms.

The chattering metric (:func:`chattering_rms`) is the **RMS of the moment's
high-frequency part** over the window: the moment minus its centred moving
mean over ``h = 0.1`` s,

.. math::

    \sqrt{\frac{1}{W}\int_{t_e - W}^{t_e}
    \Big(\tau(t) - \frac{1}{h}\int_{t-h/2}^{t+h/2}\tau\,dt'\Big)^2 dt}
    \quad [\mathrm{N\cdot m}], \qquad t_e = t_f - h/2.

A smooth moment (the ``2 cos t`` rejection) scores
``(1 - sin(h/2)/(h/2)) A / sqrt(2)``, about ``4e-4 A``, whatever the
integration step; a moment switching faster than ``1/h`` scores about its
switching amplitude. Unlike a total variation it does not grow as the step
shrinks on a Hölder-continuous moment (the super-twisting's). A held moment
is a staircase: a smooth one held every ``T`` scores about ``|tau'| T /
sqrt(12)`` on its own (what the actuator is asked for), far below the
numerical chattering of an explicit sliding mode.
"""

import dataclasses
import numbers
from collections.abc import Sequence

import numpy as np
import scipy.integrate
import scipy.optimize

from .._validation import check_choice, check_count, check_real
from ..blocks.protocol import block_of
from ..controllers.lqr import lqr_controller, lqr_design
from ..controllers.pid import pid_controller
from ..controllers.sliding_mode import ismc_controller, smc_controller
from ..controllers.super_twisting import sta_controller
from ..simulation.batch import simulate_batch
from ..simulation.response import SimulationError
from ..simulation.sampled_batch import simulate_sampled_batch
from ..vehicles.actuators import clip
from ..vehicles.dynamics import yaw_inertia
from ..vehicles.parameters import SteeringParameters, check_parameters
from ..vehicles.plant import steering_plant
from .metrics import metrics_from_arrays
from .worst_case import worst_box_corner

__all__ = [
    "compare_controllers",
    "compare_scenarios",
    "compare",
    "CompareResult",
    "chattering_rms",
    "compare_markdown",
]

#: Metrics of the comparison, with their units, in table order.
COMPARE_METRICS = {
    "settling_time": "s",
    "overshoot": "1",
    "steady_state_error_max": "rad",
    "peak_moment": "N·m",
    "rms_moment": "N·m",
    "chattering": "N·m",
    "control_energy": "N²·m²·s",
}

#: Default final window [s] of the steady metrics: two periods of 2 cos t.
DEFAULT_WINDOW = 4 * np.pi

#: Length [s] of the moving mean that the chattering metric removes.
SMOOTHING = 0.1

#: No actuator limit [N·m] (a clip at a bound never reached).
NO_LIMIT = 1e12

#: Sampling periods [s] of the sampled cases by default (50, 20 and 10 Hz).
DEFAULT_PERIODS = (0.02, 0.05, 0.1)

#: The discretisations of the sampled cases, those of ``sampled_controller``.
DISCRETIZATIONS = ("explicit", "implicit")

#: Period [s] of the sampled law that stands in for a discontinuous controller's
#: continuous case (the super-twisting's): the remedy ``simulate`` names.
FAST_PERIOD = 1e-3

#: Spacing [s] of the output grid: the responses stored and the metrics.
OUTPUT_STEP = 5e-3

#: Spacing [s] of the measurement noise's independent draws (linear in between).
NOISE_STEP = 0.01

#: The measurements the noise enters, with the scenario's noise input of each.
NOISY = {"r": "n_r", "psi": "n_psi"}
def chattering_rms(time, tau, window=DEFAULT_WINDOW, smoothing=SMOOTHING):
    """RMS of the moment minus its moving mean over the final window.

    Parameters
    ----------
    time : array_like, shape (n_t,)
        Sample times [s], strictly increasing.
    tau : array_like, shape (n_t,) or (N, n_t)
        Moment [N·m], one row per run.
    window : float, optional
        Length of the final window [s], ``0 < window <= time[-1] - time[0] -
        smoothing / 2``; default ``4 pi`` s.
    smoothing : float, optional
        Length ``h`` [s] of the centred moving mean, > 0; default 0.1 s.

    Returns
    -------
    float or ndarray
        ``sqrt(mean((tau - mean_h(tau))^2))`` over the samples with
        ``t_e - window <= t <= t_e``, ``t_e = time[-1] - smoothing / 2`` (so
        that every moving mean lies inside the data) [N·m]; trapezoidal
        means.

    Raises
    ------
    ValueError
        If `time` is not 1-D and strictly increasing, `tau` does not match
        it, or `window` is out of range.

    Examples
    --------
    A smooth ``2 cos t`` scores ``(1 - sin(0.05) / 0.05) 2 / sqrt(2)``; a
    50 Hz switching of ``±1`` scores about 1:

    >>> import numpy as np
    >>> from auv_control import chattering_rms
    >>> t = np.linspace(0, 20, 20001)
    >>> round(float(chattering_rms(t, 2 * np.cos(t))), 5)
    0.00059
    >>> round(float(chattering_rms(t, np.sign(np.sin(2 * np.pi * 50 * t + 0.1)))), 2)
    1.0
    """
    time = np.asarray(time, dtype=float)
    tau = np.asarray(tau, dtype=float)
    window = check_real("window", window, positive=True)
    smoothing = check_real("smoothing", smoothing, positive=True)
    if time.ndim != 1 or time.size < 2 or not np.all(np.diff(time) > 0):
        raise ValueError(f"time must be 1-D and strictly increasing, got shape {time.shape}")
    if tau.ndim not in (1, 2) or tau.shape[-1] != time.size:
        raise ValueError(f"tau must have shape (n_t,) or (N, n_t) with n_t = {time.size}, "
                         f"got {tau.shape}")
    if window > (time[-1] - time[0] - smoothing / 2) * (1 + 1e-12):
        raise ValueError(f"window = {window!r} s is longer than the run less smoothing / 2 "
                         f"({time[-1] - time[0] - smoothing / 2!r} s)")
    integral = scipy.integrate.cumulative_trapezoid(tau, time, axis=-1, initial=0.0)
    end = time[-1] - smoothing / 2
    keep = (time >= end - window - 1e-12) & (time <= end + 1e-12)
    t = time[keep]
    lo, hi = t - smoothing / 2, t + smoothing / 2

    def at(x):
        return np.stack([np.interp(x, time, row) for row in np.atleast_2d(integral)])

    mean = (at(hi) - at(lo)) / (hi - lo)
    fast = np.atleast_2d(tau)[:, keep] - mean
    rms = np.sqrt(scipy.integrate.trapezoid(fast**2, t, axis=-1) / (t[-1] - t[0]))
    return rms if tau.ndim == 2 else rms[0]


def _window_moments(time, tau, window):
    """RMS moment [N·m] and energy [N²·m²·s] over the final window."""
    keep = time >= time[-1] - window - 1e-12
    energy = scipy.integrate.trapezoid(tau[:, keep] ** 2, time[keep], axis=-1)
    return np.sqrt(energy / (time[keep][-1] - time[keep][0])), energy


def _pid_gains(model, a1, moment):
    M = yaw_inertia(model)
    n_r = model["Y_rdot"] * model["u0"] + model["N_r"]
    kp = moment
    # M (s + a1)^2 (s + p) = M s^3 + M (2 a1 + p) s^2 + M (a1^2 + 2 a1 p) s + M a1^2 p
    p = (kp / M - a1**2) / (2 * a1)
    kd = M * (2 * a1 + p) + n_r
    ki = M * a1**2 * p
    return kp, ki, kd


def _lqr_weight(plant, Q, gain):
    def mismatch(log_r):
        return np.log(lqr_design(plant, Q, 10.0**log_r)[0][2] / gain)

    return 10.0 ** scipy.optimize.brentq(mismatch, -10.0, 4.0, xtol=1e-10)


def compare_controllers(model=None):
    """The controllers of the comparison, tuned as the module's notes say.

    Parameters
    ----------
    model : SteeringParameters, optional
        The nominal model every controller is designed on; default
        :meth:`SteeringParameters.paper`.

    Returns
    -------
    dict of str to control.NonlinearIOSystem
        ``'smc'``, ``'ismc'``, ``'sta'``, ``'pid'``, ``'lqr'``; each system's
        ``params`` hold its gains.

    Raises
    ------
    TypeError
        If `model` is not a SteeringParameters.

    Examples
    --------
    >>> from auv_control import compare_controllers
    >>> c = compare_controllers()
    >>> list(c)
    ['smc', 'ismc', 'sta', 'pid', 'lqr']
    >>> round(c["pid"].params["kp"], 6), round(c["lqr"].params["lqr_kpsi"], 6)
    (167.0, 167.0)
    """
    model = check_parameters("model", model)
    nominal = model.as_dict()
    a1, beta = 1.0, 20.0
    moment = yaw_inertia(nominal) * beta
    kp, ki, kd = _pid_gains(nominal, a1, moment)
    plant = steering_plant(model)
    Q = np.diag([0.0, 0.0, 1.0, a1**2 / 4])
    R = _lqr_weight(plant, Q, moment)
    return {
        "smc": smc_controller(model, a1=a1, beta=beta, eps=0.5),
        "ismc": ismc_controller(model, a1=a1, a2=a1**2 / 4, beta=beta, eps=0.5),
        "sta": sta_controller(model, a1=a1, k1=beta / np.sqrt(a1), disturbance_rate=2.0),
        "pid": pid_controller(kp, ki, kd),
        "lqr": lqr_controller(plant, Q, R),
    }


def compare_scenarios(model=None):
    """The scenarios of the comparison, as per-run settings.

    Parameters
    ----------
    model : SteeringParameters, optional
        The nominal plant; default :meth:`SteeringParameters.paper`.

    Returns
    -------
    list of dict
        One per scenario: ``name``, ``plant`` (a SteeringParameters),
        ``d`` (constant disturbance [N·m]), ``d_amplitude`` (of
        ``cos t`` [N·m]), ``noise`` (standard deviation of the noise on
        ``psi`` [rad] and on ``r`` [rad/s]) and ``max_moment`` (actuator
        limit [N·m]; ``None`` for none).

    Raises
    ------
    TypeError
        If `model` is not a SteeringParameters.

    Examples
    --------
    >>> from auv_control import compare_scenarios
    >>> [s["name"] for s in compare_scenarios()][:3]
    ['nominal', 'box -20 %', 'box +20 %']
    """
    model = check_parameters("model", model)
    factors, _ = worst_box_corner("smc", model=model)
    mirror = {name: 2.0 - f for name, f in factors.items()}
    base = {"d": 0.0, "d_amplitude": 0.0, "noise": 0.0, "max_moment": None}
    return [
        {**base, "name": "nominal", "plant": model},
        {**base, "name": "box -20 %", "plant": model.perturbed(0.8)},
        {**base, "name": "box +20 %", "plant": model.perturbed(1.2)},
        {**base, "name": "worst corner", "plant": model.perturbed(**factors)},
        {**base, "name": "mirror corner", "plant": model.perturbed(**mirror)},
        {**base, "name": "d = 5 N·m", "plant": model, "d": 5.0},
        {**base, "name": "d = 2 cos t", "plant": model, "d_amplitude": 2.0},
        {**base, "name": "noise", "plant": model, "noise": 1e-3},
        {**base, "name": "|tau| <= 50 N·m", "plant": model, "max_moment": 50.0},
    ]


def _measured(controller, argument):
    """The controller as the comparison runs it: noisy measurements in, its moment clipped.

    The controller's own equations fed ``r + n_r`` and ``psi + n_psi`` (inputs
    ``n_r``, ``n_psi`` added), its ``tau`` clipped to ``±max_moment`` (a
    parameter, default no limit); its implicit map, if it has one, wrapped
    alike, and its ``discontinuous`` kept. (:func:`compose` would join a
    sensor and a limiter by name, but the composite would have no implicit
    map.)
    """
    block = block_of(controller, argument)
    if "tau" not in block.outputs:
        raise ValueError(f"{argument} {block.name!r} has no output 'tau' (it has "
                         f"{', '.join(block.outputs)}); the comparison drives the yaw moment")
    if "max_moment" in block.params or set(NOISY.values()) & set(block.inputs):
        raise ValueError(f"{argument} {block.name!r} has a parameter 'max_moment' or an input "
                         "'n_r' or 'n_psi', which the comparison adds; rename them")
    n = len(block.inputs)
    noisy = {block.inputs.index(y): n + k for k, y in enumerate(NOISY) if y in block.inputs}
    inputs = tuple(block.inputs) + tuple(NOISY.values())
    k_tau = block.outputs.index("tau")

    def feed(u):
        return [u[i] + u[noisy[i]] if i in noisy else u[i] for i in range(n)]

    def wrap(law):
        def output(t, x, u, p):
            y = list(law.outputs_of(t, x, feed(u), p))
            y[k_tau] = clip(y[k_tau], -p["max_moment"], p["max_moment"])
            return y

        def update(t, x, u, p):
            return law.update(t, x, feed(u), p)

        def check(t, x, u, p):
            return law.check(t, x, feed(u), p)

        return dataclasses.replace(
            law, inputs=inputs, output=output, update=update if law.update else None,
            check=check if law.check else None, feedthrough=True,
            params={**law.params, "max_moment": NO_LIMIT},
        )

    implicit = None
    if block.implicit is not None:  # the law's own map (the STA's is its closed form), wrapped
        def implicit(_, period):
            return wrap(block.implicit(block, period))

    return dataclasses.replace(wrap(block), implicit=implicit)


@dataclasses.dataclass(frozen=True)
class CompareResult:
    """Result of :func:`compare`.

    Parameters
    ----------
    scenarios : list of str
        Scenario names, in run order.
    metrics : dict of str to dict of str to ndarray
        ``metrics[case][metric]``: one value per scenario (see
        :data:`COMPARE_METRICS` for names and units; NaN for a run that
        diverged), and ``metrics[case]['diverged']``, one bool per scenario.
        A case is labelled by its controller's name for the continuous case
        (``'smc'``), and ``'<controller> <discretization> <period> ms'`` for
        a sampled one (``'smc implicit 20 ms'``), also where it stands in for
        the continuous case (``'sta implicit 1 ms'``).
    time : ndarray
        Sample times [s] of the stored responses (the output grid).
    psi : dict of str to ndarray
        Heading [rad] by case, shape ``(n_t, n_scenarios)``.
    tau : dict of str to ndarray
        Moment applied to the plant [N·m] (held between the samples in a
        sampled case), same shape.
    settings : dict
        ``T``, ``window``, ``seed``, ``periods``, ``discretizations``,
        ``fast_period``, ``output_step`` of the run, and ``omitted``: the
        controllers without an implicit form, whose implicit cases were left
        out.
    cases : dict of str to dict, optional
        By case label, in run order: ``controller`` (its name),
        ``discretization`` (None, ``'explicit'`` or ``'implicit'``),
        ``period`` [s] (None for a continuous run) and ``group``
        (``'continuous'``, also for a sampled stand-in, or ``'sampled'``).
        Default empty: every label is a continuous case of that name.

    Examples
    --------
    >>> from auv_control import CompareResult
    >>> CompareResult([], {}, None, {}, {}, {}).cases
    {}
    """

    scenarios: list
    metrics: dict
    time: np.ndarray
    psi: dict
    tau: dict
    settings: dict
    cases: dict = dataclasses.field(default_factory=dict)


def _label(name, discretization, period):
    return name if period is None else f"{name} {discretization} {period * 1e3:g} ms"


def _periods(periods, T):
    if isinstance(periods, (str, numbers.Number)) or not np.iterable(periods):
        raise TypeError(f"periods must be a sequence of sampling periods [s] (() for the "
                        f"continuous cases only), got {periods!r}")
    checked = []
    for i, period in enumerate(periods):
        period = check_real(f"periods[{i}]", period, positive=True)
        if not period < T:
            raise ValueError(f"periods[{i}] = {period!r} s must be shorter than T = {T!r} s")
        if period in checked:
            raise ValueError(f"periods repeats {period!r} s")
        checked.append(period)
    return tuple(checked)


def _discretizations(discretizations):
    if isinstance(discretizations, str) or not isinstance(discretizations, Sequence):
        choices = ", ".join(map(repr, DISCRETIZATIONS))
        raise TypeError(f"discretizations must be a sequence of {choices} (a str is not: "
                        f"give ({discretizations!r},)), got {discretizations!r}")
    checked = tuple(check_choice(f"discretizations[{i}]", d, DISCRETIZATIONS)
                    for i, d in enumerate(discretizations))
    if len(set(checked)) != len(checked):
        raise ValueError(f"discretizations repeats a name: {discretizations!r}")
    return checked


def _scenarios(scenarios, names):
    """The indices of the chosen scenarios among `names` (None: all)."""
    if scenarios is None:
        return np.arange(len(names))
    if isinstance(scenarios, str) or not isinstance(scenarios, Sequence):
        raise TypeError(f"scenarios must be a sequence of scenario names (a str is not: give "
                        f"[{scenarios!r}]), got {scenarios!r}")
    for i, name in enumerate(scenarios):
        check_choice(f"scenarios[{i}]", name, names)
    if len(set(scenarios)) != len(scenarios) or not scenarios:
        raise ValueError(f"scenarios must name at least one scenario, each once; got "
                         f"{list(scenarios)!r}")
    return np.array([names.index(name) for name in scenarios])


def _noise(times, sigma, rng):
    """The noise on ``r`` and ``psi``: callables ``n(t)`` of shape (N,), linear between draws."""
    count = int(np.ceil(times[-1] / NOISE_STEP)) + 2
    draws = rng.standard_normal((len(NOISY), count, sigma.size)) * sigma

    def signal(k):
        def noise(t):
            i = min(int(t / NOISE_STEP), count - 2)
            f = t / NOISE_STEP - i
            return (1.0 - f) * draws[k, i] + f * draws[k, i + 1]

        return noise

    return {name: signal(k) for k, name in enumerate(NOISY.values())}


def _runs(case, block, plant, times, params, d0, d1, noise, runs):
    """psi [rad] and tau [N·m], shape (len(runs), n_t), of the runs `runs` of one case.

    `noise` is None for runs without noise: a continuous loop then has constant
    inputs, and the adaptive solver its long steps.
    """
    p = {key: value[runs] for key, value in params.items()}
    if noise is None:
        inputs = dict.fromkeys(NOISY.values(), 0.0)
    else:
        inputs = {key: (lambda t, f=f: f(t)[runs]) for key, f in noise.items()}
    a, b = d0[runs], d1[runs]
    if case["period"] is None:
        res = simulate_batch(times, p, controller=block, plant=plant, x0=[0.0, 0.0, 1.0],
                             d=a, d_amplitude=b, inputs=inputs, engine="numpy")
    else:
        res = simulate_sampled_batch(
            plant, block, times, period=case["period"], discretization=case["discretization"],
            x0=[0.0, 0.0, 1.0], d=lambda t: a + b * np.cos(t), params=p, inputs=inputs,
            engine="numpy",
        )
    return res.outputs["psi"], res.outputs["tau"]


def _solve(case, block, plant, times, params, d0, d1, noise, noisy):
    """All scenarios of one case: psi and tau (N, n_t) and which runs diverged.

    One batch, or, for a continuous case, two: the runs without noise apart
    from the `noisy` ones (whose input varies in time and holds the adaptive
    solver's steps to the output grid's). A batch in which a run diverges is
    run again one run at a time, to find every run that does.
    """
    n = d0.size
    psi, tau = np.full((n, times.size), np.nan), np.full((n, times.size), np.nan)
    failed = np.zeros(n, dtype=bool)
    everything = np.arange(n)
    if case["period"] is None:
        groups = [(everything[~noisy], None), (everything[noisy], noise)]
    else:
        groups = [(everything, noise)]
    for runs, signals in groups:
        if not runs.size:
            continue
        try:
            psi[runs], tau[runs] = _runs(case, block, plant, times, params, d0, d1, signals,
                                         runs)
            continue
        except SimulationError:
            pass  # the batch names one run that diverged: find every one
        for j in runs:
            try:
                one = _runs(case, block, plant, times, params, d0, d1, signals, np.array([j]))
            except SimulationError:
                failed[j] = True
                continue
            psi[j], tau[j] = one[0][0], one[1][0]
    return psi, tau, failed


def compare(controllers=None, *, scenarios=None, T=30.0, periods=DEFAULT_PERIODS,
            discretizations=DISCRETIZATIONS, fast_period=FAST_PERIOD, window=DEFAULT_WINDOW,
            seed=0, model=None, progress=None):
    """Run every controller on every scenario, continuous and sampled, and measure them alike.

    Parameters
    ----------
    controllers : dict of str to control.NonlinearIOSystem or Block, optional
        Controllers by name, each a block (or a system built from one) with
        the output ``tau``; default :func:`compare_controllers`.
    scenarios : sequence of str, optional
        Names of the scenarios to run, among those of
        :func:`compare_scenarios` (in the order given); default all nine.
        The noise is the same realisation whichever are chosen.
    T : float, optional
        Duration [s] of each run, > `window`; default 30 s.
    periods : sequence of float, optional
        Sampling periods [s] of the sampled cases, each > 0 and < `T`;
        default ``(0.02, 0.05, 0.1)``. ``()``: the continuous cases only.
    discretizations : sequence of {'explicit', 'implicit'}, optional
        The discretisations of the sampled cases (see the module's notes);
        default both. A controller without an implicit form (the PID, the
        LQR) has no implicit cases; ``settings['omitted']`` names it.
    fast_period : float, optional
        Sampling period [s], > 0, of the sampled law that stands in for the
        continuous case of a controller that switches discontinuously (its
        block's ``discontinuous``: the super-twisting), implicit where it has
        an implicit form, else explicit; default 1 ms.
    window : float, optional
        Final window [s] of the steady-state error, RMS moment, energy and
        chattering; default ``4 pi`` s (two periods of ``2 cos t``).
    seed : int, optional
        Seed of the measurement noise (default 0), so the numbers repeat.
    model : SteeringParameters, optional
        The nominal model of the scenarios; default the paper preset.
    progress : callable, optional
        Called as ``progress(done, total)`` after each case.

    Returns
    -------
    CompareResult
        Its ``cases`` in run order: the continuous case of every controller,
        then, for each period and each discretisation, every controller that
        has that discretisation.

    Raises
    ------
    TypeError
        If an argument has the wrong type (`scenarios`, `periods` or
        `discretizations` not a sequence, `seed` not an int, a controller
        not a block).
    ValueError
        If a value is out of range (`T`, `window`, a period, `fast_period`),
        a scenario or a discretisation is unknown or repeated, a period
        repeats, or a controller has no output ``tau``.

    Examples
    --------
    The SMC continuous and sampled at 50 ms, both discretisations:

    >>> from auv_control import compare, compare_controllers
    >>> c = compare_controllers()
    >>> result = compare({"smc": c["smc"]}, T=6.0, periods=(0.05,), window=2.0)
    >>> list(result.cases)
    ['smc', 'smc explicit 50 ms', 'smc implicit 50 ms']
    >>> result.scenarios[8], float(result.metrics["smc"]["peak_moment"][8])
    ('|tau| <= 50 N·m', 50.0)
    """
    T = check_real("T", T, positive=True)
    window = check_real("window", window, positive=True)
    if not window < T:
        raise ValueError(f"window = {window!r} s must be shorter than T = {T!r} s")
    periods = _periods(periods, T)
    discretizations = _discretizations(discretizations)
    fast_period = check_real("fast_period", fast_period, positive=True)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise TypeError(f"seed must be an int >= 0, got {seed!r}")
    controllers = compare_controllers(model) if controllers is None else dict(controllers)
    check_count("number of controllers", len(controllers))
    blocks = {name: _measured(c, f"controllers[{name!r}]") for name, c in controllers.items()}

    cases, omitted = {}, []
    for name, block in blocks.items():
        reason = None if block.discontinuous is None else block.discontinuous(dict(block.params))
        if reason is None:
            cases[name] = {"controller": name, "discretization": None, "period": None,
                           "group": "continuous"}
        else:  # not integrable by an adaptive solver: sampled fast
            kind = "implicit" if block.implicit is not None else "explicit"
            cases[_label(name, kind, fast_period)] = {
                "controller": name, "discretization": kind, "period": fast_period,
                "group": "continuous"}
    for period in periods:
        for kind in discretizations:
            for name, block in blocks.items():
                if kind == "implicit" and block.implicit is None:
                    if name not in omitted:
                        omitted.append(name)
                    continue
                label = _label(name, kind, period)
                if label in cases:
                    raise ValueError(
                        f"periods: the case {label!r} comes twice (period = {period!r} s "
                        f"prints as another period, or equals fast_period = {fast_period!r} "
                        f"s, the fast sampled case of a switching controller); give "
                        "distinct periods, apart from fast_period"
                    )
                cases[label] = {"controller": name, "discretization": kind, "period": period,
                                "group": "sampled"}

    every = compare_scenarios(model)
    chosen = _scenarios(scenarios, [s["name"] for s in every])
    scenarios = [every[j] for j in chosen]
    n = len(scenarios)
    plant = steering_plant(check_parameters("model", model))
    params = {
        key: np.array([s["plant"].as_dict()[key] for s in scenarios])
        for key in SteeringParameters.fields()
    }
    params["max_moment"] = np.array(
        [NO_LIMIT if s["max_moment"] is None else s["max_moment"] for s in scenarios]
    )
    d0 = np.array([s["d"] for s in scenarios])
    d1 = np.array([s["d_amplitude"] for s in scenarios])
    times = np.linspace(0.0, T, int(np.ceil(T / OUTPUT_STEP - 1e-9)) + 1)
    sigma = np.array([s["noise"] for s in every])
    draws = _noise(times, sigma, np.random.default_rng(seed))  # all nine: the same noise
    noise = {key: (lambda t, f=f: f(t)[chosen]) for key, f in draws.items()}
    noisy = sigma[chosen] > 0

    metrics, psi, tau = {}, {}, {}
    for i, (label, case) in enumerate(cases.items()):
        heading, moment, failed = _solve(case, blocks[case["controller"]], plant, times,
                                         params, d0, d1, noise, noisy)
        good = ~failed
        e1, held = heading[good], moment[good]
        base = metrics_from_arrays(times, e1, np.zeros_like(e1), held, 1.0, tail=window)
        base["rms_moment"], base["control_energy"] = _window_moments(times, held, window)
        base["chattering"] = chattering_rms(times, held, window)
        metrics[label] = {}
        for key in COMPARE_METRICS:
            values = np.full(n, np.nan)  # a run that diverged has no metrics
            values[good] = base[key]
            metrics[label][key] = values
        metrics[label]["diverged"] = failed
        psi[label], tau[label] = heading.T, moment.T
        if progress is not None:
            progress(i + 1, len(cases))
    settings = {"T": T, "window": window, "seed": seed, "periods": periods,
                "discretizations": discretizations if periods else (),
                "fast_period": fast_period, "output_step": OUTPUT_STEP, "omitted": omitted}
    return CompareResult([s["name"] for s in scenarios], metrics, times, psi, tau, settings,
                         cases)


def _cell(value, diverged):
    if diverged:
        return "diverged"
    if not np.isfinite(value):
        return "never"
    return f"{value:.3g}"


def _cases(result):
    """The result's cases; every label a continuous case when it has none (older results)."""
    return result.cases or {name: {"controller": name, "discretization": None, "period": None,
                                   "group": "continuous"} for name in result.metrics}


def _run_as(case):
    if case["period"] is None:
        return "continuous"
    text = f"{case['discretization']}, {case['period'] * 1e3:g} ms"
    return text + " (for continuous)" if case["group"] == "continuous" else text


def compare_markdown(result):
    """The comparison as a Markdown report: one table per metric, cases by scenarios.

    Parameters
    ----------
    result : CompareResult
        As :func:`compare` returns.

    Returns
    -------
    str
        Markdown text (``compare.md`` of ``auv-control compare``): how the
        cases ran, then one table per metric of :data:`COMPARE_METRICS`, a
        row per case (its controller and how it ran: ``continuous``,
        ``explicit, 20 ms``, ``implicit, 1 ms (for continuous)``), a column
        per scenario.

    Examples
    --------
    >>> import numpy as np
    >>> from auv_control import CompareResult, compare_markdown
    >>> m = {"smc": {k: np.array([1.0]) for k in ("settling_time", "overshoot",
    ...      "steady_state_error_max", "peak_moment", "rms_moment", "chattering",
    ...      "control_energy")} | {"diverged": np.array([False])}}
    >>> r = CompareResult(["nominal"], m, None, {}, {}, {"T": 20.0, "window": 5.0, "seed": 0})
    >>> text = compare_markdown(r).splitlines()
    >>> text[0]
    '# Heading controllers compared'
    >>> [line for line in text if line.startswith("| smc")][0]
    '| smc | continuous | 1 |'
    """
    cases = _cases(result)
    s = result.settings
    stand_ins = {c["controller"]: c for c in cases.values()
                 if c["group"] == "continuous" and c["period"] is not None}
    lines = [
        "# Heading controllers compared",
        "",
        f"Paper preset, psi(0) = 1 rad, psi_d = 0, {s['T']:g} s runs, noise seed "
        f"{s['seed']}. Continuous cases: simulate_batch (adaptive RK45, rtol 1e-7 and "
        "atol 1e-9 per run). Sampled cases: simulate_sampled_batch, the moment computed at "
        "the samples (no delay) and held between them; 'explicit' takes the switching value "
        "at the measured sliding variable (forward Euler), 'implicit' at the predicted one.",
        "",
    ]
    for name, case in stand_ins.items():
        lines += [f"{name} switches discontinuously (sgn S): an adaptive solver cannot "
                  f"integrate it, so its continuous case is the law sampled at "
                  f"{case['period'] * 1e3:g} ms, {case['discretization']} "
                  "('for continuous').", ""]
    if s.get("omitted"):
        lines += [f"{', '.join(s['omitted'])}: no implicit form (continuous laws, whose "
                  "explicit discretisation is the one they have), so no implicit rows.", ""]
    grid = f" on a {s['output_step'] * 1e3:g} ms output grid" if "output_step" in s else ""
    lines += [
        f"Steady-state error, RMS moment, energy and chattering (RMS of tau minus its "
        f"{SMOOTHING:g} s moving mean) over the last {s['window']:.4g} s{grid}; settling to "
        "2 % of the initial error ('never': still outside the band at the end; 'diverged': "
        "the run passed the divergence bound).",
        "",
    ]
    for key, unit in COMPARE_METRICS.items():
        lines += [f"## {key.replace('_', ' ')} [{unit}]", "",
                  "| controller | run as | " + " | ".join(result.scenarios) + " |",
                  "|---|---|" + "---|" * len(result.scenarios)]
        for label, case in cases.items():
            m = result.metrics[label]
            cells = [_cell(float(m[key][j]), m["diverged"][j])
                     for j in range(len(result.scenarios))]
            lines.append(f"| {case['controller']} | {_run_as(case)} | " + " | ".join(cells)
                         + " |")
        lines.append("")
    return "\n".join(lines)
