r"""Chattering of a boundary-layer sliding-mode loop, predicted by describing functions.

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

:func:`simulate_delayed` (:mod:`.delayed`) checks a prediction on the
nonlinear loop, with the exact delay.
"""

import dataclasses

import control as ct
import numpy as np
import scipy.optimize

from .._validation import check_real
from ..vehicles.dynamics import STATES

__all__ = ["predict_chattering", "Chattering"]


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
