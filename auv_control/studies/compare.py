r"""Every heading controller on the same scenarios: a fair comparison.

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
limit of 50 N·m. The sampled-data and finned-plant cases are not part of it
yet.

Every controller runs all scenarios in one batch of :func:`simulate_delayed`
(fixed-step RK4, 2 ms: the super-twisting's ``|S|^(1/2)`` makes adaptive
solvers crawl, and one integrator for all keeps the comparison even).

All the steady metrics are taken over the same final window ``W``, by
default ``4 pi`` s (two periods of the paper's ``2 cos t``, so a periodic
steady state gives the same numbers whatever the run's length; with the
default 30 s run it starts at 17.4 s, after every loop has settled, the
ISMC's slow integral included: the metrics of 30 s and 40 s runs agree to
0.3 %): the
steady-state error (max ``|e1|``), the RMS moment and the energy
(:math:`\int_W \tau^2 dt`), and the chattering.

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
shrinks on a Hölder-continuous moment (the super-twisting's).
"""

import dataclasses

import numpy as np
import scipy.integrate
import scipy.optimize

from .._validation import check_count, check_real
from ..analysis.delayed import simulate_delayed
from ..blocks.compose import compose
from ..blocks.protocol import Block, block_of
from ..controllers.lqr import lqr_controller, lqr_design
from ..controllers.pid import pid_controller
from ..controllers.sliding_mode import ismc_controller, smc_controller
from ..controllers.super_twisting import sta_controller
from ..vehicles.dynamics import STATES, yaw_inertia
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


def _controller_side(controller):
    """Sensor (noise added), controller and limiter composed into one controller block."""
    c = block_of(controller, "controller")
    sensor = Block(
        "sensor", inputs=["v", "r", "psi", "n_r", "n_psi"], outputs=["v_m", "r_m", "psi_m"],
        output=lambda t, x, u, p: [u[0], u[1] + u[3], u[2] + u[4]],
    )
    limiter = Block(
        "limiter", inputs=["tau_c"], outputs=["tau"],
        output=lambda t, x, u, p: [np.clip(u[0], -p["max_moment"], p["max_moment"])],
        params={"max_moment": NO_LIMIT},
    )
    references = [u for u in c.inputs if u not in STATES]
    measured = [u for u in c.inputs if u in STATES]
    others = [y for y in c.outputs if y != "tau"]
    return compose(
        [sensor, c, limiter],
        connections=[[f"{c.name}.{y}", f"sensor.{y}_m"] for y in measured]
        + [["limiter.tau_c", f"{c.name}.tau"]],
        inplist=[f"{c.name}.{u}" for u in references]
        + [f"sensor.{u}" for u in ("v", "r", "psi", "n_r", "n_psi")],
        inputs=references + ["v", "r", "psi", "n_r", "n_psi"],
        outlist=["limiter.tau"] + [f"{c.name}.{y}" for y in others],
        outputs=["tau"] + others,
        name="side",
    )


@dataclasses.dataclass(frozen=True)
class CompareResult:
    """Result of :func:`compare`.

    Parameters
    ----------
    scenarios : list of str
        Scenario names, in run order.
    metrics : dict of str to dict of str to ndarray
        ``metrics[controller][metric]``: one value per scenario (see
        :data:`COMPARE_METRICS` for names and units; NaN for a run that
        diverged), and ``metrics[controller]['diverged']``, one bool per
        scenario.
    time : ndarray
        Sample times [s] of the stored responses.
    psi : dict of str to ndarray
        Heading [rad] by controller, shape ``(n_t, n_scenarios)``.
    tau : dict of str to ndarray
        Moment applied to the plant [N·m], same shape.
    settings : dict
        ``T``, ``dt``, ``window``, ``seed`` of the run.

    Examples
    --------
    >>> from auv_control import CompareResult
    >>> CompareResult([], {}, None, {}, {}, {}).scenarios
    []
    """

    scenarios: list
    metrics: dict
    time: np.ndarray
    psi: dict
    tau: dict
    settings: dict


def compare(controllers=None, *, T=30.0, dt=2e-3, window=DEFAULT_WINDOW, seed=0, model=None,
            progress=None):
    """Run every controller on every scenario and measure them alike.

    Parameters
    ----------
    controllers : dict of str to control.NonlinearIOSystem, optional
        Controllers by name; default :func:`compare_controllers`.
    T : float, optional
        Duration [s] of each run, > `window`; default 30 s.
    dt : float, optional
        Fixed integration step [s]; default 2 ms.
    window : float, optional
        Final window [s] of the steady-state error, RMS moment, energy and
        chattering; default ``4 pi`` s (two periods of ``2 cos t``).
    seed : int, optional
        Seed of the measurement noise (default 0), so the numbers repeat.
    model : SteeringParameters, optional
        The nominal model of the scenarios; default the paper preset.
    progress : callable, optional
        Called as ``progress(done, total)`` after each controller.

    Returns
    -------
    CompareResult

    Raises
    ------
    TypeError, ValueError
        If an argument is out of range or of the wrong type.

    Examples
    --------
    >>> from auv_control import compare, compare_controllers
    >>> c = compare_controllers()
    >>> result = compare({"smc": c["smc"]}, T=6.0, dt=4e-3, window=2.0)
    >>> result.scenarios[8], float(result.metrics["smc"]["peak_moment"][8])
    ('|tau| <= 50 N·m', 50.0)
    """
    T = check_real("T", T, positive=True)
    dt = check_real("dt", dt, positive=True)
    window = check_real("window", window, positive=True)
    if not window < T:
        raise ValueError(f"window = {window!r} s must be shorter than T = {T!r} s")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise TypeError(f"seed must be an int >= 0, got {seed!r}")
    controllers = compare_controllers(model) if controllers is None else dict(controllers)
    check_count("number of controllers", len(controllers))
    scenarios = compare_scenarios(model)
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
    sigma = np.array([s["noise"] for s in scenarios])
    rate = 100.0  # noise samples per second, held between samples
    rng = np.random.default_rng(seed)
    samples = rng.standard_normal((2, int(T * rate) + 2, n)) * sigma

    def noise(k):
        return lambda t: samples[k, int(t * rate)]

    inputs = {"d": lambda t: d0 + d1 * np.cos(t), "n_psi": noise(0), "n_r": noise(1)}
    metrics, psi, tau = {}, {}, {}
    for i, (name, controller) in enumerate(controllers.items()):
        side = _controller_side(controller)
        given = {k: v for k, v in inputs.items() if k in side.inputs or k == "d"}
        resp = simulate_delayed(plant, side, T, dt=dt, x0={"psi": 1.0}, inputs=given,
                                params=params, on_divergence="nan")
        good = ~resp.failed
        e1 = resp.states["psi"].T[good]
        moment = resp.outputs["tau"].T[good]
        base = metrics_from_arrays(resp.time, e1, np.zeros_like(e1), moment, 1.0, tail=window)
        base["rms_moment"], base["control_energy"] = _window_moments(resp.time, moment, window)
        base["chattering"] = chattering_rms(resp.time, moment, window)
        metrics[name] = {}
        for key in COMPARE_METRICS:
            values = np.full(n, np.nan)  # a run that diverged has no metrics
            values[good] = base[key]
            metrics[name][key] = values
        metrics[name]["diverged"] = resp.failed
        psi[name], tau[name] = resp.states["psi"], resp.outputs["tau"]
        if progress is not None:
            progress(i + 1, len(controllers))
    return CompareResult([s["name"] for s in scenarios], metrics, resp.time, psi, tau,
                         {"T": T, "dt": dt, "window": window, "seed": seed})


def _cell(value, diverged):
    if diverged:
        return "diverged"
    if not np.isfinite(value):
        return "never"
    return f"{value:.3g}"


def compare_markdown(result):
    """The comparison as a Markdown report: one table per metric, scenarios by controllers.

    Parameters
    ----------
    result : CompareResult
        As :func:`compare` returns.

    Returns
    -------
    str
        Markdown text (``compare.md`` of ``auv-control compare``).

    Examples
    --------
    >>> import numpy as np
    >>> from auv_control import CompareResult, compare_markdown
    >>> m = {"smc": {k: np.array([1.0]) for k in ("settling_time", "overshoot",
    ...      "steady_state_error_max", "peak_moment", "rms_moment", "chattering",
    ...      "control_energy")} | {"diverged": np.array([False])}}
    >>> r = CompareResult(["nominal"], m, None, {}, {}, {"T": 20.0, "dt": 0.002,
    ...                   "window": 5.0, "seed": 0})
    >>> print(compare_markdown(r).splitlines()[0])
    # Heading controllers compared
    """
    names = list(result.metrics)
    s = result.settings
    lines = [
        "# Heading controllers compared",
        "",
        f"Paper preset, psi(0) = 1 rad, psi_d = 0, {s['T']:g} s runs, fixed-step RK4 of "
        f"{s['dt'] * 1e3:g} ms, noise seed {s['seed']}. Steady-state error, RMS moment, "
        f"energy and chattering (RMS of tau minus its {SMOOTHING:g} s moving mean) over the "
        f"last {s['window']:.4g} s; settling "
        "to 2 % of the initial error ('never': still outside the band at the end).",
        "",
    ]
    for key, unit in COMPARE_METRICS.items():
        lines += [f"## {key.replace('_', ' ')} [{unit}]", "",
                  "| scenario | " + " | ".join(names) + " |",
                  "|---|" + "---|" * len(names)]
        for j, scenario in enumerate(result.scenarios):
            cells = [_cell(float(result.metrics[c][key][j]), result.metrics[c]["diverged"][j])
                     for c in names]
            lines.append(f"| {scenario} | " + " | ".join(cells) + " |")
        lines.append("")
    return "\n".join(lines)
