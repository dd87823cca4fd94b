r"""Chattering predicted by describing functions, and a fixed-step loop with a pure delay.

A boundary-layer sliding mode law is linear in everything but the switching
function: with the surface :math:`S = a_1 e_1 + \dot e_1 + a_2 z`,

.. math::

    \tau = \underbrace{-\hat f(v, r) + \hat M\,[\ddot\psi_d - a_1 \dot e_1 - a_2 e_1]}_{
        \text{linear part}}
        \;+\; \underbrace{(-\hat M \beta)\,\mathrm{sat}(S/\varepsilon)}_{\text{switching}},

so the loop is a feedback of the static ``sat`` against a linear system
``H`` from ``sat``'s output ``y`` back to its input ``x = S/eps``: the plant
(with a delay or a zero-order hold), the linear part of the law fed back
around it, and ``S``. With ``x = -H y`` and a describing function ``N(a)``,
a limit cycle of amplitude ``a`` and frequency ``w`` solves
:math:`H(j\omega) = -1/N(a)`. For the saturation ``N(a) = 1`` while
``a <= 1``, so ``-1/N`` covers ``(-inf, -1]`` of the real axis: a limit cycle
is predicted where ``H`` crosses the real axis left of -1, which is where the
linearised loop (``sat`` of slope one) has lost its stability. Below the
delay margin of that loop there is none.

:func:`predict_chattering` builds ``H`` from the controller's own equations, so nothing is
written twice: its linear part is the controller evaluated with ``beta = 0``,
its switching gain the difference the full ``beta`` makes at ``S = eps``
(checked to be ``sat``-shaped at other ``S``); both, with the plant, are
linearised at rest with python-control,
and hands it to ``control.describing_function_response`` with
``control.saturation_nonlinearity``. A pure delay enters as its exact
frequency response ``exp(-j w tau_d)``, through an interpolating
``control.frd`` (no Padé approximation). A sampled law (zero-order hold of
period ``T``) is discretised with ``control.sample_system`` and its
frequency response on the unit circle, ``H(exp(j w T))``, becomes an ``frd``
as well: python-control 0.10.2's ``describing_function_response`` reads the
contour of a discrete-time system wrongly (it takes ``imag`` of the contour,
``sin(w T)``, as the frequency, and its ``refine`` step evaluates ``H`` at
``z = j w``), and an ``frd`` evaluated with ``refine=False`` avoids both.

:func:`simulate_delayed` checks a prediction: a fixed-step fourth-order
Runge-Kutta loop of plant and controller blocks whose plant input is read,
through a history buffer, ``delay`` seconds late (and, with ``hold``, sampled
and held). The buffer gives the exact
delay (up to the linear interpolation between steps) where a Padé
approximation in series would test the prediction against the same
approximation it was built on, and a fixed step also copes with the
super-twisting's non-Lipschitz ``|S|^(1/2)`` that makes adaptive solvers crawl.
"""

import dataclasses
import numbers

import control as ct
import numpy as np
import scipy.optimize

from .._validation import check_choice, check_real
from ..blocks.protocol import block_of
from ..simulation.response import DIVERGENCE_LIMIT, SimulationError
from ..vehicles.dynamics import STATES

__all__ = ["simulate_delayed", "FixedStepResponse", "predict_chattering", "Chattering"]


@dataclasses.dataclass(frozen=True)
class FixedStepResponse:
    """Result of :func:`simulate_delayed`.

    Parameters
    ----------
    time : ndarray, shape (n,)
        Times [s], every `dt` from 0.
    states : dict of str to ndarray
        States by name (the plant's ``v, r, psi``, then the controller's as
        ``'<controller>_<state>'``), each of shape ``(n,)`` (or ``(n, N)`` for
        a batch).
    outputs : dict of str to ndarray
        The controller's outputs (``tau`` as commanded, ``s``, ...) and the
        plant input ``tau_applied`` after the delay, same shapes.
    failed : bool or ndarray of bool, optional
        Which runs diverged (with ``on_divergence='nan'``); default False.

    See Also
    --------
    simulate_sampled : the sampled loop (``delay_time=`` seconds), a
        ``control.TimeResponseData``; for a static controller under a hold it
        is the same loop as ``simulate_delayed(..., hold=period, delay=...)``.

    Examples
    --------
    >>> import numpy as np
    >>> from auv_control import FixedStepResponse
    >>> FixedStepResponse(np.zeros(1), {}, {}).time.shape
    (1,)
    """

    time: np.ndarray
    states: dict
    outputs: dict
    failed: object = False

    def to_response(self):
        """The run as a python-control ``TimeResponseData``.

        Returns
        -------
        control.TimeResponseData
            ``outputs`` the entries of `outputs` and ``states`` those of
            `states`, in their order and with their names; no inputs. A batch
            of ``N`` runs is ``N`` traces (``trace_labels`` ``'run 0'``, ...,
            the time axis last, as python-control keeps it), so ``plot()``
            draws every run and ``to_pandas()`` gives one row per run and time.

        Examples
        --------
        >>> from auv_control import simulate_delayed, smc_controller, steering_plant
        >>> resp = simulate_delayed(steering_plant(), smc_controller(), 0.1, delay=0.02,
        ...                         x0={"psi": 1.0}).to_response()
        >>> resp.output_labels, resp.state_labels, resp.outputs.shape
        (['tau', 's', 'e1', 'tau_applied'], ['v', 'r', 'psi'], (4, 101))
        """
        signals = [*self.states.values(), *self.outputs.values()]
        runs = np.shape(signals[0])[1] if signals and np.ndim(signals[0]) == 2 else None

        def stack(values):
            # (n,) or (n, N) per signal, to python-control's (signals, [N,] n)
            shape = (len(values), self.time.size) if runs is None else (
                len(values), runs, self.time.size)
            return np.array([np.transpose(v) for v in values], dtype=float).reshape(shape)

        return ct.TimeResponseData(
            self.time, stack(list(self.outputs.values())), stack(list(self.states.values())),
            None, output_labels=list(self.outputs), state_labels=list(self.states),
            multi_trace=runs is not None, issiso=False, sysname="simulate_delayed",
            trace_labels=None if runs is None else [f"run {i}" for i in range(runs)],
        )

    def plot(self, *args, **kwargs):
        """Plot the run with python-control (``to_response().plot(...)``).

        Parameters
        ----------
        *args, **kwargs
            Passed to ``control.TimeResponseData.plot`` (``plot_states=True``,
            ``ax=...``, ...).

        Returns
        -------
        control.ControlPlot

        Examples
        --------
        >>> from auv_control import simulate_delayed, smc_controller, steering_plant
        >>> resp = simulate_delayed(steering_plant(), smc_controller(), 0.1, delay=0.02,
        ...                         x0={"psi": 1.0})
        >>> resp.plot().axes.shape  # one axis per output
        (4, 1)
        """
        return self.to_response().plot(*args, **kwargs)

    def to_pandas(self):
        """The run as a pandas ``DataFrame`` (``to_response().to_pandas()``; needs pandas).

        Returns
        -------
        pandas.DataFrame
            Columns ``time`` (and ``trace`` for a batch), then the outputs
            and the states by name.

        Raises
        ------
        ImportError
            If pandas is not installed (python-control's message).

        Examples
        --------
        >>> from auv_control import simulate_delayed, smc_controller, steering_plant
        >>> resp = simulate_delayed(steering_plant(), smc_controller(), 0.1, delay=0.02)
        >>> list(resp.to_pandas().columns)  # needs pandas  # doctest: +SKIP
        ['time', 'tau', 's', 'e1', 'tau_applied', 'v', 'r', 'psi']
        """
        return self.to_response().to_pandas()


def _signal(name, value):
    if callable(value):
        return value
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        constant = float(check_real(name, value))
        return lambda t: constant
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        array = None
    if array is None or array.ndim != 1 or not np.all(np.isfinite(array)):
        raise TypeError(
            f"input {name!r} must be a number, a 1-D array over the batch or a callable of t, "
            f"got {value!r}"
        )
    return lambda t: array


def simulate_delayed(
    plant, controller, T, *, delay=0.0, dt=1e-3, hold=None, x0=None, inputs=None,
    params=None, on_divergence="raise",
):
    """Simulate a plant and controller with a pure delay at the plant input, fixed step.

    Classical fourth-order Runge-Kutta with step `dt`; the plant's ``tau`` is
    the controller's ``tau`` of ``delay`` seconds earlier (0 before t = 0),
    linearly interpolated in the history of the commands at the steps, and,
    with `hold`, sampled and held.

    Parameters
    ----------
    plant : Block or control.NonlinearIOSystem
        A plant block with inputs ``tau`` and ``d`` and outputs ``v, r, psi``
        (such as :func:`steering_plant`).
    controller : Block or control.NonlinearIOSystem
        A controller block with output ``tau`` and inputs among ``v, r, psi``
        and external signals (``psi_d``, ...), such as :func:`smc_controller`,
        :func:`sta_controller` or a :func:`compose` of controller-side blocks.
    T : float
        Final time [s], > 0.
    delay : float, optional
        Pure delay [s] between the controller's ``tau`` and the plant's, >= 0
        and, when positive, >= `dt`; default 0.
    dt : float, optional
        Integration step [s], > 0; default 1 ms.
    hold : float, optional
        Period [s] of a zero-order hold on the command (a whole number of
        steps): the plant gets the ``tau`` computed at the last multiple of
        `hold` (``delay`` earlier). Only the command is sampled: a
        controller's own state still integrates continuously, so this is the
        sampled law exactly for a static controller such as the SMC. Default
        None (no hold).
    x0 : dict, optional
        Initial states by name (``'psi'``, ``'z'``: plant or controller
        states); default zeros.
    inputs : dict, optional
        External inputs by name (``'psi_d'``, ``'d'``, ...): numbers, arrays
        over a batch, or callables of ``t``; default 0.
    params : dict, optional
        Parameter values by name for plant and controller (numbers or arrays
        of shape ``(N,)`` for a batch of ``N`` runs).
    on_divergence : {'raise', 'nan'}, optional
        What to do when a run's state leaves ``|x| <= 1e6`` or turns
        non-finite: raise a :class:`SimulationError` (default), or mark the
        run failed and fill it with NaN from there on, so a batch goes on.

    Returns
    -------
    FixedStepResponse

    Raises
    ------
    TypeError
        If a block, an input or `x0` has the wrong type.
    ValueError
        If `T`, `dt` or `delay` is out of range, a name is unknown, or the
        batch lengths of `params` and `inputs` differ.
    SimulationError
        If a run diverges and `on_divergence` is ``'raise'``.

    Examples
    --------
    >>> from auv_control import simulate_delayed, smc_controller, steering_plant
    >>> resp = simulate_delayed(steering_plant(), smc_controller(), 5.0, delay=0.02,
    ...                         x0={"psi": 1.0})
    >>> abs(float(resp.states["psi"][-1])) < 0.01
    True
    """
    plant, controller = block_of(plant, "plant"), block_of(controller, "controller")
    missing = [s for s in ("tau", "d") if s not in plant.inputs]
    if missing or list(plant.outputs) != list(STATES) or "tau" not in controller.outputs:
        raise ValueError(
            "plant must have inputs 'tau', 'd' and outputs 'v', 'r', 'psi', and controller "
            f"an output 'tau'; got plant {plant.inputs} -> {plant.outputs}, controller "
            f"-> {controller.outputs}"
        )
    T = check_real("T", T, positive=True)
    dt = check_real("dt", dt, positive=True)
    check_choice("on_divergence", on_divergence, ("raise", "nan"))
    delay = check_real("delay", delay, nonnegative=True)
    if 0 < delay < dt:
        raise ValueError(f"delay = {delay!r} s must be 0 or >= dt = {dt!r} s; lower dt")
    if hold is not None:
        hold = check_real("hold", hold, positive=True)
        per_hold = round(hold / dt)
        if per_hold < 1 or abs(hold / dt - per_hold) > 1e-6 or abs(
                delay / dt - round(delay / dt)) > 1e-6:
            raise ValueError(f"hold = {hold!r} s and delay = {delay!r} s must be whole numbers "
                             f"of steps dt = {dt!r} s")
    given = {} if inputs is None else dict(inputs)
    external = [u for u in controller.inputs if u not in STATES] + [
        u for u in plant.inputs if u != "tau"
    ]
    unknown = [k for k in given if k not in external]
    if unknown:
        raise ValueError(f"inputs has unknown name(s) {unknown}; accepted: {external}")
    signals = {u: _signal(u, given.get(u, 0.0)) for u in external}
    params = {} if params is None else dict(params)
    unknown = [k for k in params if k not in plant.params and k not in controller.params]
    if unknown:
        raise ValueError(f"params has unknown name(s) {unknown}")
    p_plant = {**plant.params, **{k: v for k, v in params.items() if k in plant.params}}
    p_ctrl = {**controller.params, **{k: v for k, v in params.items() if k in controller.params}}

    names = list(plant.states) + [f"{controller.name}_{s}" for s in controller.states]
    short = {s: i for i, s in enumerate(plant.states)} | {
        s: len(plant.states) + i for i, s in enumerate(controller.states)
    }
    sizes = {f"params[{k!r}]": np.size(v) for k, v in params.items()} | {
        f"inputs[{k!r}]": np.size(f(0.0)) for k, f in signals.items()}
    if len(set(sizes.values()) - {1}) > 1:
        raise ValueError(f"params and inputs must be scalars or share one batch length, got "
                         f"lengths {sizes}")
    n_runs = max(sizes.values(), default=1)
    if x0 is not None and not isinstance(x0, dict):
        raise TypeError(f"x0 must be a dict of state name to initial value, got {x0!r}")
    x = np.zeros((len(names), n_runs))
    for key, value in ({} if x0 is None else x0).items():
        index = short.get(key, names.index(key) if key in names else None)
        if index is None:
            raise ValueError(f"x0 has unknown state {key!r}; accepted: {names + list(short)}")
        x[index] = value
    n_plant = len(plant.states)
    c_in = [(True, STATES.index(u)) if u in STATES else (False, u) for u in controller.inputs]
    tau_index = controller.outputs.index("tau")

    def control_outputs(t, xs):
        u = [xs[i] if measured else signals[i](t) for measured, i in c_in]
        return controller.outputs_of(t, xs[n_plant:], u, p_ctrl), u

    steps = int(round(T / dt))
    time = np.arange(steps + 1) * dt
    history = np.zeros((steps + 1, n_runs))
    lag = delay / dt

    def applied(t_index, step, ys):
        if delay == 0 and hold is None:
            return ys[tau_index]
        if hold is not None:
            # Constant over the step [step, step + 1): the sample taken at the
            # last multiple of the period, `delay` before the step's start.
            position = step - lag
            if position < -1e-9:
                return np.zeros(n_runs)
            return history[int(np.floor(position / per_hold + 1e-9)) * per_hold]
        position = t_index - lag
        if position < 0:
            return np.zeros(n_runs)
        k = int(np.floor(position + 1e-9))
        w = position - k
        return history[k] if w < 1e-9 else (1 - w) * history[k] + w * history[k + 1]

    def rhs(t, t_index, xs, step, first=False):
        ys, u = control_outputs(t, xs)
        if first:
            history[step] = ys[tau_index]
        tau = applied(t_index, step, ys)
        dx = list(plant.update(t, xs[:n_plant], [tau if s == "tau" else signals[s](t)
                                                  for s in plant.inputs], p_plant))
        if controller.states:
            dx += list(controller.update(t, xs[n_plant:], u, p_ctrl))
        out = np.empty((len(dx), n_runs))
        for i, value in enumerate(dx):
            out[i] = value
        return out, ys, tau

    record_x = np.empty((steps + 1, *x.shape))
    record_y = np.empty((steps + 1, len(controller.outputs), n_runs))
    record_tau = np.empty((steps + 1, n_runs))
    failed = np.zeros(n_runs, dtype=bool)
    with np.errstate(all="ignore" if on_divergence == "nan" else "warn"):
        for k in range(steps + 1):
            t = time[k]
            k1, ys, tau = rhs(t, k, x, k, first=True)
            record_x[k] = x
            for i, value in enumerate(ys):
                record_y[k, i] = value
            record_tau[k] = tau
            if k == steps:
                break
            k2 = rhs(t + dt / 2, k + 0.5, x + dt / 2 * k1, k)[0]
            k3 = rhs(t + dt / 2, k + 0.5, x + dt / 2 * k2, k)[0]
            k4 = rhs(t + dt, k + 1, x + dt * k3, k)[0]
            x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            bad = ~np.all(np.isfinite(x) & (np.abs(x) <= DIVERGENCE_LIMIT), axis=0) & ~failed
            if np.any(bad):
                if on_divergence == "raise":
                    run = int(np.argmax(bad))
                    raise SimulationError(
                        f"the delayed loop (run {run}) left |state| <= {DIVERGENCE_LIMIT:g}",
                        t, {name: record_x[k, i, run].tolist() for i, name in enumerate(names)},
                        hint="the loop diverged; check the delay, dt and the gains",
                    )
                failed |= bad
            x[:, failed] = np.nan

    squeeze = (lambda a: a[:, 0]) if n_runs == 1 else (lambda a: a)
    states = {name: squeeze(record_x[:, i]) for i, name in enumerate(names)}
    outputs = {name: squeeze(record_y[:, i]) for i, name in enumerate(controller.outputs)}
    outputs["tau_applied"] = squeeze(record_tau)
    return FixedStepResponse(time, states, outputs, failed if n_runs > 1 else bool(failed[0]))


@dataclasses.dataclass(frozen=True)
class Chattering:
    """A limit cycle of the sliding variable predicted by :func:`predict_chattering`.

    Parameters
    ----------
    amplitude : float or None
        Half the peak-to-peak swing of the sliding variable ``S`` [rad/s] of
        the predicted limit cycle; None when none is predicted.
    frequency : float or None
        Its angular frequency [rad/s]; None when none is predicted.
    candidates : tuple of (float, float)
        Every intersection ``(amplitude of S [rad/s], frequency [rad/s])``
        of ``H(jw)`` with ``-1/N(a)``; `amplitude` is the largest.
    response : control.FrequencyResponseData
        ``H(jw)`` as given to ``control.describing_function_response``, from
        the saturation's output to minus its input ``S / eps``.

    Examples
    --------
    >>> from auv_control import Chattering
    >>> Chattering(None, None, (), None).amplitude is None
    True
    """

    amplitude: float | None
    frequency: float | None
    candidates: tuple
    response: object


def _switching_split(controller, inputs):
    """The controller's switching gain G [N·m] (tau = linear part + G sat(S/eps)), checked."""
    p = dict(controller.params)
    if "beta" not in p or "eps" not in p:
        raise ValueError(
            f"controller {controller.name!r} has no boundary layer (parameters 'beta', 'eps'); "
            "predict_chattering takes a boundary-layer sliding-mode controller "
            "(smc_controller, ismc_controller)"
        )
    psi_index = inputs.index("psi")
    x = np.zeros(controller.nstates)

    def switching(x_over_eps):
        # psi alone sets S = a1 psi at rest: choose psi for S / eps = x_over_eps.
        u = np.zeros(len(inputs))
        u[psi_index] = x_over_eps * p["eps"] / p["a1"]
        full = controller.output(0.0, x, u, params=p)[0]
        linear = controller.output(0.0, x, u, params={**p, "beta": 0.0})[0]
        return float(full - linear)

    gain = switching(1.0)
    shape = [switching(v) / gain if gain else 0.0 for v in (0.5, 2.0, -3.0)]
    if not gain or not np.allclose(shape, [0.5, 1.0, -1.0], rtol=1e-9, atol=1e-12):
        raise ValueError(
            f"controller {controller.name!r}: its switching term is not beta-proportional "
            "sat(S/eps) (measured shape "
            f"{[round(v, 4) for v in shape]} at S/eps = 0.5, 2, -3; sat gives 0.5, 1, -1); "
            "predict_chattering needs boundary='sat'"
        )
    return gain


def _loop_response(plant, controller, delay, period):
    """A function giving H(jw), from the saturation's output y to S / eps, at frequencies w."""
    p = dict(controller.params)
    inputs = list(controller.input_labels)
    missing = [s for s in ("psi",) if s not in inputs] + [
        s for s in ("tau", "s") if s not in controller.output_labels
    ]
    if missing:
        raise ValueError(f"controller {controller.name!r} lacks the signal(s) {missing}")
    gain = _switching_split(controller, inputs)
    plant_lin = ct.linearize(plant, np.zeros(plant.nstates), np.zeros(plant.ninputs),
                             copy_names=True)[list(STATES), "tau"]
    linear = ct.linearize(controller, np.zeros(controller.nstates), np.zeros(len(inputs)),
                          params={**p, "beta": 0.0}, copy_names=True)
    measured = [u for u in STATES if u in inputs]
    linear = linear[["tau", "s"], measured]
    rows = [STATES.index(u) for u in measured]
    if period is not None:
        plant_lin = ct.sample_system(plant_lin, period, method="zoh")
        linear = ct.sample_system(linear, period, method="zoh")

    def evaluate(omega):
        points = 1j * omega if period is None else np.exp(1j * omega * period)
        P = np.asarray(plant_lin(points)).reshape(3, omega.size)[rows]
        C = np.asarray(linear(points)).reshape(2, len(measured), omega.size)
        D = np.exp(-1j * omega * delay)
        loop = np.einsum("mw,mw->w", C[0], P) * D  # tau_lin per plant input
        w = gain / (1.0 - loop)  # plant input (before the delay) per unit y
        return np.einsum("mw,mw->w", C[1], P) * D * w / p["eps"]

    return evaluate


def _saturation_cycles(H, omega, evaluate=None):
    """Intersections (a, w) of ``x = H(jw) sat(x)`` (positive feedback) by python-control.

    `H` holds the loop's complex response at `omega` (of a continuous or a
    sampled loop alike): it goes to ``describing_function_response`` as an
    interpolating ``frd``, with ``refine=False``, the workaround of
    python-control 0.10.2's discrete-time bug. With `evaluate` (a function
    giving the response at any frequency) each coarse intersection is then
    refined: the frequency where the phase crosses -180 degrees (of ``-H``)
    by ``scipy.optimize.brentq``, and the amplitude where ``N(a) = 1/|H|``.
    """
    # x = H y, y = sat(x); python-control's loop is x = -H' N(x): H' = -H.
    response = ct.frd(-np.asarray(H), omega, smooth=True, name="H")
    saturation = ct.saturation_nonlinearity(1.0)
    amplitudes = np.geomspace(1.0, 1e3, 60)
    result = ct.describing_function_response(
        response, saturation, amplitudes, omega=omega, refine=False,
    )
    found = [(float(a), float(w)) for a, w in (result.intersections or [])]
    if evaluate is None:
        return response, found
    refined = []
    for _, w in found:
        j = int(np.clip(np.searchsorted(omega, w), 1, omega.size - 1))
        w = scipy.optimize.brentq(lambda x: float(np.imag(evaluate(np.array([x]))[0])),
                                  omega[j - 1], omega[j], xtol=1e-12)
        inverse_gain = 1.0 / abs(complex(evaluate(np.array([w]))[0]))
        a = scipy.optimize.brentq(
            lambda x, g=inverse_gain: float(np.real(ct.describing_function(saturation, x))) - g,
            1.0 + 1e-12, 1e6, xtol=1e-12)
        refined.append((a, w))
    return response, refined


def predict_chattering(plant, controller, *, delay=0.0, period=None, omega=None):
    r"""Predict the chattering of a boundary-layer sliding-mode loop by describing functions.

    The law is split into its linear part and the static ``sat(S/eps)`` (see
    the module's notes): ``H`` is the loop from the saturation's output back
    to its input, linearised at rest, with a pure `delay` at the plant input
    (its exact ``exp(-j w delay)``) and, with a `period`, the law sampled
    with a zero-order hold. ``control.describing_function_response`` with
    ``control.saturation_nonlinearity(1)`` then finds where ``H(jw) = -1/N(a)``.

    Parameters
    ----------
    plant : control.NonlinearIOSystem
        The plant (:func:`steering_plant`), inputs ``tau, d``.
    controller : control.NonlinearIOSystem
        A boundary-layer controller with ``boundary='sat'``
        (:func:`smc_controller`, :func:`ismc_controller`); its switching term
        is measured from its own outputs (``beta`` set to 0 gives the linear
        part), so every law variant is split from its own equations.
    delay : float, optional
        Pure delay [s] at the plant input, >= 0; with a `period`, an integer
        number of periods. Default 0.
    period : float, optional
        Sampling period [s] of the law (zero-order hold), > 0; default None
        (continuous).
    omega : array_like, optional
        Frequencies [rad/s] of ``H`` (increasing, positive; below the Nyquist
        frequency ``pi / period``); default 600 points from 0.1 to 1e4
        rad/s (or to 0.999 ``pi / period``).

    Returns
    -------
    Chattering
        ``amplitude`` of ``S`` [rad/s] (half peak-to-peak) and ``frequency``
        [rad/s] of the limit cycle, or None for both when ``H`` does not
        reach the real axis left of -1.

    Raises
    ------
    TypeError
        If an argument has the wrong type.
    ValueError
        If the controller has no ``sat`` boundary layer, a number is out of
        range, or `delay` is not a multiple of `period`.

    Notes
    -----
    python-control 0.10.2 mishandles discrete-time systems in
    ``describing_function_response`` (it reads ``sin(w T)`` as the frequency
    and refines at ``z = j w``), so ``H`` is always handed over as an
    interpolating ``control.frd`` with ``refine=False``, and each
    intersection found on the grid is refined here: the phase crossover by
    root finding on ``H`` itself, the amplitude from ``N(a) = 1/|H|``.

    Examples
    --------
    The paper's SMC loses its linear stability at its delay margin [ms]:

    >>> from auv_control import loop_transfer, margins, predict_chattering
    >>> from auv_control import smc_controller, steering_plant
    >>> round(1e3 * margins(loop_transfer(steering_plant(), smc_controller())).delay_margin, 1)
    58.9
    >>> predict_chattering(steering_plant(), smc_controller(), delay=0.05).amplitude is None
    True
    >>> c = predict_chattering(steering_plant(), smc_controller(), delay=0.08)
    >>> round(c.amplitude, 2), round(c.frequency, 1)
    (0.7, 23.4)
    """
    delay = check_real("delay", delay, nonnegative=True)
    if period is not None:
        period = check_real("period", period, positive=True)
        steps = delay / period
        if abs(steps - round(steps)) > 1e-9:
            raise ValueError(
                f"delay = {delay!r} s must be a whole number of periods (period = {period!r} s)"
            )
    top = 1e4 if period is None else 0.999 * np.pi / period
    if omega is None:
        omega = np.logspace(-1, np.log10(top), 600)
    else:
        omega = np.asarray(omega, dtype=float)
        if omega.ndim != 1 or omega.size < 2 or not np.all(np.diff(omega) > 0) or omega[0] <= 0:
            raise ValueError("omega must be a 1-D increasing array of positive frequencies")
        if omega[-1] > top:
            raise ValueError(f"omega must stay below {top:.6g} rad/s (the Nyquist frequency)")
    for argument, system in (("plant", plant), ("controller", controller)):
        if not isinstance(system, ct.NonlinearIOSystem):
            raise TypeError(
                f"{argument} must be a python-control nonlinear IO system, "
                f"got {type(system).__name__}"
            )
    eps = float(controller.params.get("eps", 1.0))
    evaluate = _loop_response(plant, controller, delay, period)
    response, intersections = _saturation_cycles(evaluate(omega), omega, evaluate)
    if period is not None:
        # At the Nyquist frequency H(exp(j pi)) is real: a sample-to-sample
        # alternation x_k = (-1)^k a is a cycle there when H(-1) > 1 (the grid
        # stops short of it). No describing function is needed: for a > 1,
        # sat(x_k) = (-1)^k exactly, so x = H(-1) sat(x) gives a = H(-1).
        nyquist = np.pi / period
        h = complex(evaluate(np.array([nyquist]))[0])
        if h.real > 1.0 and abs(h.imag) <= 1e-9 * abs(h):
            intersections.append((h.real, nyquist))
    found = tuple((a * eps, w) for a, w in intersections)
    if not found:
        return Chattering(None, None, (), response)
    amplitude, frequency = max(found)
    return Chattering(amplitude, frequency, found, response)
