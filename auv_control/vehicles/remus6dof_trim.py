r"""Straight, level trim of the 6-DOF REMUS.

The trim at a given thrust is an equilibrium of everything but the position
along the path: every derivative is zero except ``x'`` and ``y'`` (the
vehicle runs along its heading), so the depth ``z`` and heading ``psi`` are
held. Free: ``u, v, w, p, q, r, phi, theta`` and the fins ``delta_r``,
``delta_s``; ten unknowns for the ten conditions ``nu' = 0``, ``z' = 0``,
``phi' = theta' = psi' = 0``.

Closed forms (derived in :doc:`/guide/remus6dof`): with the surge equation
alone, ``X_uu u|u| + thrust = 0`` gives ``u = sqrt(-thrust / X_uu)``; the
propeller's roll torque is held by the roll restoring moment,
``sin(phi) cos(theta) = K / (z_g W - z_b B)``; the 7 N of net buoyancy by a
stern-plane angle and a small pitch.

A roll equilibrium exists only up to a thrust: at trim ``p = q = r = 0``, so
the roll equation is the restoring moment against the propeller's torque,
``-(z_g W - z_b B) cos(theta) sin(phi) + (y_g W - y_b B) cos(theta) cos(phi)
+ (K_prop / X_prop) thrust = 0``. The restoring terms are at most ``R cos
theta <= R``, ``R = hypot(z_g W - z_b B, y_g W - y_b B)``, so a trim needs
``thrust <= R X_prop / |K_prop|``: 41.7 N for Prestero's vehicle (``z_g W
= 5.86`` N·m), about 11 times the nominal thrust.

The loop's trim (:func:`trim_start`) and the linearisation at the trim
(:func:`remus6dof_linearize`) are in :mod:`auv_control.analysis.trim`; the
trim itself lives here, beside the equations, so that a controller can be
designed at it (the depth autopilot holds the trim's stern plane).
"""

import control as ct
import numpy as np

from .._validation import check_names, check_real
from ..blocks.protocol import ModelRangeError, OperatingPointError
from .remus6dof import INPUTS, STATES

__all__ = ["remus6dof_trim"]

#: Largest state-derivative residual [SI units per second] accepted at an
#: operating point.
RESIDUAL_TOLERANCE = 1e-8

_FIXED_STATES = [STATES.index(s) for s in ("x", "y", "psi")]
_Z = STATES.index("z")
_FREE_DERIVS = [STATES.index(s) for s in ("x", "y")]


def _check_plant(system):
    if not isinstance(system, ct.NonlinearIOSystem) or list(system.state_labels) != list(
        STATES
    ) or list(system.input_labels) != list(INPUTS):
        raise TypeError(
            "system must be a 6-DOF REMUS plant (remus6dof_plant()) with states "
            f"{', '.join(STATES)} and inputs {', '.join(INPUTS)}; got "
            f"{getattr(system, 'name', type(system).__name__)!r}"
        )


def _params(system, params):
    if params is None:
        return {}
    if not isinstance(params, dict):
        raise TypeError(f"params must be a dict of coefficient values, got {params!r}")
    check_names("params", params, tuple(system.params))
    return dict(params)


def remus6dof_trim(system, thrust=None, psi=0.0, z=0.0, params=None):
    """Find the straight, level trim of the 6-DOF REMUS at a given thrust.

    Parameters
    ----------
    system : control.NonlinearIOSystem
        :func:`remus6dof_plant` (or a copy with the same signals).
    thrust : float, optional
        Propeller thrust [N], > 0; default the plant's ``X_prop`` (3.86 N).
    psi : float, optional
        Heading [rad] held; default 0.
    z : float, optional
        Depth [m] held; default 0.
    params : dict, optional
        Coefficient values for this trim, by name.

    Returns
    -------
    control.OperatingPoint
        ``states`` (the 12 states, ``x = y = 0``), ``inputs`` (``delta_r,
        delta_s, thrust, d``) and ``result`` (``scipy.optimize.root``'s).

    Raises
    ------
    TypeError
        If `system` is not a 6-DOF REMUS plant or `params` not a dict.
    ValueError
        If `thrust`, `psi` or `z` is not finite (or the thrust not > 0), or
        `params` names a coefficient the plant lacks (the message suggests
        the closest and lists the accepted names).
    OperatingPointError
        If the thrust is beyond the roll bound of the module notes
        (``R X_prop / |K_prop|``, 41.7 N for Prestero's vehicle: no heel
        holds the propeller's torque), if the trim needs a fin beyond its
        limit, or if the root finder does not converge (``result.success``
        false or a residual above 1e-8).

    Examples
    --------
    >>> import numpy as np
    >>> from auv_control import remus6dof_plant, remus6dof_trim
    >>> plant = remus6dof_plant()
    >>> op = remus6dof_trim(plant)
    >>> states = dict(zip(plant.state_labels, op.states))
    >>> round(float(states["u"]), 3), round(float(np.degrees(states["phi"])), 2)  # m/s, deg
    (1.477, -5.32)
    """
    _check_plant(system)
    run = _params(system, params)
    values = {**system.params, **run}
    thrust = values["X_prop"] if thrust is None else check_real("thrust", thrust, positive=True)
    psi = check_real("psi", psi)
    z = check_real("z", z)
    weight, buoyancy = values["m"] * values["g"], values["B"]
    restoring = np.hypot(values["z_g"] * weight - values["z_b"] * buoyancy,
                         values["y_g"] * weight - values["y_b"] * buoyancy)
    torque = abs(values["K_prop"] / values["X_prop"]) * thrust
    if torque > restoring:
        bound = restoring * values["X_prop"] / abs(values["K_prop"])
        raise OperatingPointError(
            f"no straight, level trim of {system.name!r} at thrust = {thrust!r} N: the "
            f"propeller's roll torque {torque:.4g} N·m exceeds the largest restoring moment "
            f"hypot(z_g W - z_b B, y_g W - y_b B) = {restoring:.4g} N·m, so no heel holds it; "
            f"a trim needs thrust <= {bound:.4g} N"
        )
    x0 = np.zeros(len(STATES))
    x0[STATES.index("u")] = np.sqrt(-thrust / values["X_uu"])
    x0[STATES.index("z")] = z
    x0[STATES.index("psi")] = psi
    u0 = np.array([0.0, 0.0, thrust, 0.0])
    derivs = [i for i in range(len(STATES)) if i not in _FREE_DERIVS]
    # The root finder may try fin angles beyond the limit on its way: search
    # without the limit, then check the trim against it.
    search = {**run, "delta_max": np.inf}
    limit = values["delta_max"]
    messages = []
    for method in (None, "lm"):
        try:
            op = ct.find_operating_point(
                system, x0, u0, x0, params=search, iu=[2, 3], iy=[_Z], ix=_FIXED_STATES,
                idx=derivs, dx0=np.zeros(len(STATES)), root_method=method, return_result=True,
            )
        except ModelRangeError as err:
            messages.append(f"the search left the model's range: {err}")
            continue
        residual = np.inf
        if op.result.success and op.states is not None:
            dx = system.dynamics(0.0, op.states, op.inputs, params=search)
            residual = float(np.max(np.abs(dx[derivs])))
        if residual <= RESIDUAL_TOLERANCE:
            fins = np.abs(op.inputs[:2])
            if np.all(fins <= limit):
                return op
            raise OperatingPointError(
                f"the straight, level trim of {system.name!r} at thrust = {thrust!r} N needs "
                f"delta_r = {np.degrees(op.inputs[0]):.1f}°, delta_s = "
                f"{np.degrees(op.inputs[1]):.1f}°, beyond the fin limit "
                f"±{np.degrees(limit):.3g}°"
            )
        messages.append(" ".join(str(op.result.message).split()).rstrip("."))
    raise OperatingPointError(
        f"no straight, level trim of {system.name!r} found at thrust = {thrust!r} N "
        f"({'; '.join(messages)}); check that the net buoyancy W - B can be held by the "
        "stern planes and a small pitch"
    )
