"""Bandwidth and margins of the SMC loop over a grid of boundary layers and gains."""

import itertools
import numbers

import control as ct
import numpy as np

from .._validation import check_choice, check_real
from ..blocks.loop import closed_loop
from ..controllers.sliding_mode import smc_controller
from ..vehicles.parameters import SteeringParameters
from ..vehicles.plant import steering_plant
from .loops import loop_transfer
from .operating import linearize
from .stability import margins

__all__ = ["boundary_layer_study"]


def _positive_values(name, values):
    if isinstance(values, numbers.Real) and not isinstance(values, bool):
        values = [values]
    if isinstance(values, (str, bytes)) or not np.iterable(values):
        raise TypeError(f"{name} must be a sequence of positive numbers, got {values!r}")
    values = list(values)
    if not values:
        raise ValueError(f"{name} must hold at least one value, got an empty sequence")
    return [check_real(f"{name}[{i}]", v, positive=True) for i, v in enumerate(values)]


def _heading_bandwidth(T):
    """-3 dB frequency [rad/s] of a SISO response relative to its DC gain."""
    dc = abs(complex(T(0)))
    target = dc / np.sqrt(2.0)
    w = np.logspace(-4, 4, 801)
    mag = np.abs(ct.frequency_response(T, w).complex).ravel()
    below = np.nonzero(mag < target)[0]
    if dc == 0 or below.size == 0:
        return np.nan
    i = int(below[0])
    if i == 0:
        return float(w[0])
    lo, hi = w[i - 1], w[i]
    for _ in range(60):  # bisection on a log scale
        mid = np.sqrt(lo * hi)
        if abs(complex(T(1j * mid))) < target:
            hi = mid
        else:
            lo = mid
    return float(np.sqrt(lo * hi))


#: Columns of :func:`boundary_layer_study`'s rows, with units.
STUDY_COLUMNS = {
    "eps": "rad/s", "beta": "rad/s^2", "a1": "1/s", "layer_gain": "1/s",
    "heading_bandwidth": "rad/s", "gain_crossover": "rad/s", "phase_margin": "deg",
    "gain_margin": "1", "delay_margin": "s", "peak_sensitivity": "1",
    "closed_loop_stable": "",
}


def boundary_layer_study(
    eps_values=(0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0), beta_values=(20.0,), a1_values=(1.0,),
    params=None, at="tau",
):
    """Bandwidth, crossover and margins of the SMC loop over a grid of eps, beta, a1.

    Inside the boundary layer the SMC is linear with the gain ``beta / eps``
    on the sliding variable; with the controller's model equal to the plant
    the loop depends on ``beta`` and ``eps`` only through that ratio. Each
    grid point builds :func:`steering_plant` and :func:`smc_controller`,
    breaks the loop (:func:`loop_transfer`) and computes :func:`margins`,
    and finds the -3 dB bandwidth of the closed-loop heading response
    ``psi / psi_d`` (closed form ``a1 k / ((s + a1)(s + k))``, ``k = beta/eps``).

    Parameters
    ----------
    eps_values : sequence of float, optional
        Boundary-layer widths [rad/s], > 0.
    beta_values : sequence of float, optional
        Switching gains [rad/s²], > 0; default ``(20,)`` (Table II).
    a1_values : sequence of float, optional
        Sliding-surface slopes [1/s], > 0; default ``(1,)``.
    params : SteeringParameters, optional
        Plant and controller model; default :meth:`SteeringParameters.paper`.
    at : {'tau', 'psi'}, optional
        Where the loop is broken; default ``'tau'``.

    Returns
    -------
    list of dict
        One row per grid point (``a1`` slowest, then ``beta``, then ``eps``)
        with the keys ``eps``, ``beta``, ``a1``, ``layer_gain`` (``beta/eps``
        [1/s]), ``heading_bandwidth`` [rad/s], ``gain_crossover`` [rad/s],
        ``phase_margin`` [deg], ``gain_margin`` (ratio), ``delay_margin``
        [s], ``peak_sensitivity`` and ``closed_loop_stable``.

    Raises
    ------
    TypeError
        If a value is not a real number or `params` not a SteeringParameters.
    ValueError
        If a sequence is empty or a value is not positive, or `at` is invalid.

    Examples
    --------
    >>> from auv_control import boundary_layer_study
    >>> rows = boundary_layer_study(eps_values=[0.5, 1.0], beta_values=[20.0])
    >>> [row["layer_gain"] for row in rows]
    [40.0, 20.0]
    >>> round(rows[0]["heading_bandwidth"], 4)  # (w² + 1)(w² + 1600) = 2 * 1600
    0.9994
    """
    eps_values = _positive_values("eps_values", eps_values)
    beta_values = _positive_values("beta_values", beta_values)
    a1_values = _positive_values("a1_values", a1_values)
    check_choice("at", at, ("tau", "psi"))  # the moment or the heading measurement
    if params is None:
        params = SteeringParameters.paper()
    plant = steering_plant(params)  # raises TypeError for a wrong params
    rows = []
    for a1, beta, eps in itertools.product(a1_values, beta_values, eps_values):
        controller = smc_controller(params, a1=a1, beta=beta, eps=eps)
        m = margins(loop_transfer(plant, controller, at=at))
        heading = linearize(closed_loop(plant, controller))["psi", "psi_d"]
        rows.append({
            "eps": eps, "beta": beta, "a1": a1, "layer_gain": beta / eps,
            "heading_bandwidth": _heading_bandwidth(heading),
            "gain_crossover": m.gain_crossover, "phase_margin": m.phase_margin,
            "gain_margin": m.gain_margin, "delay_margin": m.delay_margin,
            "peak_sensitivity": m.peak_sensitivity,
            "closed_loop_stable": m.closed_loop_stable,
        })
    return rows
