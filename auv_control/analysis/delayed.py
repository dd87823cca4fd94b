r"""A fixed-step loop of plant and controller blocks with a pure delay at the plant input.

:func:`simulate_delayed` checks the predictions of :func:`predict_chattering`:
a fixed-step fourth-order Runge-Kutta loop of plant and controller blocks
whose plant input is read, through a history buffer, ``delay`` seconds late
(and, with ``hold``, sampled and held). The buffer gives the exact
delay (up to the linear interpolation between steps) where a Padé
approximation in series would test the prediction against the same
approximation it was built on, and a fixed step also copes with the
super-twisting's non-Lipschitz ``|S|^(1/2)`` that makes adaptive solvers crawl.
"""

import dataclasses
import numbers

import control as ct
import numpy as np

from .._validation import check_choice, check_real
from ..blocks.protocol import block_of
from ..simulation.response import DIVERGENCE_LIMIT, SimulationError
from ..vehicles.dynamics import STATES

__all__ = ["simulate_delayed", "FixedStepResponse"]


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
