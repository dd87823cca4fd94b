"""The Monte Carlo study's scenario: its defaults, and the batch arguments it makes.

Private to :mod:`.montecarlo`: what every run of a study does (initial state,
reference, disturbance, gains, horizon), from a dict, a :class:`Scenario` or
its name.
"""

import dataclasses
from collections.abc import Mapping

import numpy as np

from .._validation import check_choice, check_names, check_real
from ..controllers.sliding_mode import CONTROLLERS, check_gains
from .scenario import Scenario, get_scenario

__all__ = []

_SCENARIO_DEFAULTS = {
    f.name: f.default for f in dataclasses.fields(Scenario) if f.default is not dataclasses.MISSING
}

#: The study's default set-up: the paper's nominal case (psi(0) = 1 rad,
#: psi_d = 0, no disturbance, Table II gains), 20 s, on the output grid of a
#: :class:`Scenario` (``dt``: its spacing after the first 0.5 s) and with its
#: disturbance frequency (1 rad/s, eq. 20).
DEFAULT_SETUP = {
    "name": "nominal",
    "duration": 20.0,
    "dt": _SCENARIO_DEFAULTS["dt"],
    "x0": (0.0, 0.0, 1.0),
    "psi_d": 0.0,
    "d": 0.0,
    "d_amplitude": 0.0,
    "d_frequency": _SCENARIO_DEFAULTS["d_frequency"],
    "gains": {"a1": 1.0, "beta": 20.0, "eps": 0.5},
    "a2": 0.25,
    "law": "corrected",
    "controller": "smc",
    "model": None,
}


def _setup(scenario, controller, duration, tail):
    """The simulate_batch arguments of the study's scenario, its model, law, gains and times."""
    if scenario is None:
        setup = dict(DEFAULT_SETUP)
    elif isinstance(scenario, Mapping):
        check_names("scenario", scenario, DEFAULT_SETUP)
        setup = DEFAULT_SETUP | {"name": "custom"} | dict(scenario)
    else:
        setup = _scenario_setup(scenario)
    if not isinstance(setup["name"], str) or not setup["name"]:
        raise TypeError(f"scenario['name'] must be a non-empty str, got {setup['name']!r}")
    if duration is not None:
        setup["duration"] = duration
    setup["duration"] = check_real("duration", setup["duration"], positive=True)
    tail = check_real("tail", tail, positive=True)
    if setup["duration"] < 2 * tail:
        raise ValueError(
            f"duration must be at least twice tail (the steady-state window at the end): "
            f"duration = {setup['duration']!r} s, tail = {tail!r} s; lengthen duration or "
            "shorten tail"
        )
    reference = _reference(setup["psi_d"], Scenario(setup["name"], duration=setup["duration"],
                                                    dt=setup["dt"]).times())
    if not isinstance(setup["gains"], Mapping):
        raise TypeError(
            f"scenario['gains'] must be a dict of a1, beta, eps, got {setup['gains']!r}"
        )
    check_names("scenario['gains']", setup["gains"], DEFAULT_SETUP["gains"])
    gains = check_gains(DEFAULT_SETUP["gains"] | dict(setup["gains"]))
    controller = setup["controller"] if controller is None else controller
    check_choice("controller", controller, CONTROLLERS)
    if controller == "ismc":
        gains |= check_gains({"a2": setup["a2"]})
    # The output grid of the reproduction study: fine over the reaching phase.
    grid = Scenario(setup["name"], duration=setup["duration"], dt=setup["dt"])
    return {
        "name": setup["name"],
        "model": setup["model"],
        "tail": tail,
        "dt": grid.dt,
        "controller": controller,
        "law": setup["law"],
        "gains": gains,
        "kwargs": {
            "T": grid.times(),
            "x0": setup["x0"],
            **reference,
            "d": setup["d"],
            "d_amplitude": setup["d_amplitude"],
            "d_frequency": setup["d_frequency"],
        },
    }


def _scenario_setup(scenario):
    """Translate a :class:`Scenario` (or its name) of the reproduction study."""
    if isinstance(scenario, str):
        scenario = get_scenario(scenario)
    if not isinstance(scenario, Scenario):
        raise TypeError(
            f"scenario must be a scenario name, a Scenario or a dict, "
            f"got {type(scenario).__name__}"
        )
    return {
        "name": scenario.name,
        "duration": scenario.duration,
        "dt": scenario.dt,
        "x0": (0.0, 0.0, scenario.psi0),
        "psi_d": scenario.psi_d,
        "d": scenario.d_constant,
        "d_amplitude": scenario.d_amplitude,
        "d_frequency": scenario.d_frequency,
        "gains": {"a1": scenario.a1, "beta": scenario.beta, "eps": scenario.eps},
        "a2": scenario.a2,
        "law": scenario.law,
        "controller": scenario.controller,
        "model": scenario.model,
    }


def _reference(psi_d, times):
    """simulate_batch's arguments for the scenario's reference: a number, or over `times`."""
    if not callable(psi_d) and np.ndim(psi_d) == 0:
        return {"psi_d": check_real("psi_d", psi_d)}
    if callable(psi_d):
        try:
            values = np.array([float(psi_d(t)) for t in times])
        except (TypeError, ValueError) as exc:
            raise TypeError(
                f"scenario['psi_d'] as a callable must return one number [rad] for a time t [s]: "
                f"{exc}") from None
    else:
        try:
            values = np.asarray(psi_d, dtype=float)
        except (TypeError, ValueError):
            raise TypeError(
                f"scenario['psi_d'] must be a number, an array over the output times or a "
                f"callable of t, got {psi_d!r}") from None
        if values.shape != times.shape:
            raise ValueError(
                f"scenario['psi_d'] over time must have one value per output time, shape "
                f"{times.shape}; got shape {values.shape}")
    if not np.all(np.isfinite(values)):
        raise ValueError("scenario['psi_d'] must be finite at every output time")
    return {"psi_d": None, "inputs": {"psi_d": values}}
