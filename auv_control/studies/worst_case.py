"""The worst corner of a box of plant perturbations: the slowest linearised loop."""

import itertools

import numpy as np

from .._validation import check_choice, check_names, check_real
from ..controllers.sliding_mode import CONTROLLERS, ISMC_LAWS, SMC_LAWS, check_gains
from ..simulation.batch import batch_loop
from ..vehicles.dynamics import sway_inertia, yaw_inertia
from ..vehicles.parameters import SteeringParameters, check_parameters

__all__ = ["worst_box_corner"]


#: Coefficients searched for the worst box corner: every coefficient of the
#: model but the speed ``u0`` (Table II's, plus ``I_z`` and ``N_r``).
UNCERTAIN = tuple(name for name in SteeringParameters.fields() if name != "u0")


def worst_box_corner(
    controller="smc", spread=0.2, coefficients=UNCERTAIN, *, model=None,
    a1=1.0, a2=0.25, beta=20.0, eps=0.5, law="corrected",
):
    r"""Search the corners of a box of plant perturbations for the slowest loop.

    Every coefficient in `coefficients` is set to ``1 - spread`` or
    ``1 + spread`` times its value in `model` (``2**k`` corners for ``k``
    coefficients) while the controller keeps `model`. For each corner the
    closed loop is linearised at rest, inside the boundary layer (where the
    law is smooth), by central differences of :func:`sliding_mode_law` and
    :func:`steering_derivatives` evaluated on all corners at once; the
    criterion is the spectral abscissa, the largest real part of the
    closed-loop poles, i.e. the slowest asymptotic decay rate [1/s]. The
    corner with the largest abscissa is returned; ties go to the first in
    ``itertools.product((1 - spread, 1 + spread), repeat=k)`` order.

    Parameters
    ----------
    controller : {'smc', 'ismc'}, optional
        Which loop (default ``'smc'``).
    spread : float, optional
        Half-width of the box, as a fraction, ``0 < spread < 1``
        (default 0.2: +-20 %).
    coefficients : sequence of str, optional
        Names of the uncertain coefficients; default every coefficient but
        ``u0`` (10 names, 1024 corners).
    model : SteeringParameters, optional
        The controller's model and the centre of the box; default
        :meth:`SteeringParameters.paper`.
    a1, a2, beta, eps : float, optional
        Gains [1/s, 1/s², rad/s², rad/s]; defaults 1, 0.25, 20, 0.5.
    law : str, optional
        Variant of the law; default ``'corrected'``.

    Returns
    -------
    factors : dict
        The worst corner's factors by coefficient name.
    slowest_pole : float
        Its spectral abscissa [1/s] (negative: the loop is stable).

    Raises
    ------
    TypeError
        If an argument has the wrong type.
    ValueError
        If `spread` is not in ``(0, 1)``, a coefficient name is unknown or
        repeated, or `controller`, `law` or a gain is invalid, or a corner
        is not a valid plant.

    Examples
    --------
    With the paper's gains the SMC's slowest pole moves from ``-a1 = -1``
    to about ``-0.896`` 1/s at the worst corner:

    >>> from auv_control import worst_box_corner
    >>> factors, pole = worst_box_corner("smc")
    >>> round(pole, 3), factors["I_z"], factors["N_r"]
    (-0.896, 0.8, 1.2)
    """
    check_choice("controller", controller, CONTROLLERS)
    check_choice("law", law, SMC_LAWS if controller == "smc" else ISMC_LAWS)
    spread = check_real("spread", spread, positive=True)
    if spread >= 1.0:
        raise ValueError(f"spread must be < 1 (a fraction of each coefficient), got {spread!r}")
    if isinstance(coefficients, str) or not all(isinstance(c, str) for c in coefficients):
        raise TypeError(f"coefficients must be a sequence of names, got {coefficients!r}")
    coefficients = tuple(coefficients)
    check_names("coefficients", coefficients, SteeringParameters.fields())
    if not coefficients or len(set(coefficients)) != len(coefficients):
        raise ValueError(f"coefficients must be distinct names, at least one; got {coefficients}")
    model = check_parameters("model", model)
    gains = check_gains({"a1": a1, "a2": a2, "beta": beta, "eps": eps})

    corners = np.array(
        list(itertools.product((1.0 - spread, 1.0 + spread), repeat=len(coefficients)))
    )
    n = len(corners)
    nominal = model.as_dict()
    plant = {name: np.full(n, value) for name, value in nominal.items()}
    for j, name in enumerate(coefficients):
        plant[name] = nominal[name] * corners[:, j]
    for i in (0, n - 1):  # the extreme corners: all low, all high
        SteeringParameters.from_mapping({k: float(v[i]) for k, v in plant.items()})
    if np.any(sway_inertia(plant) <= 0) or np.any(yaw_inertia(plant) <= 0):
        raise ValueError(f"spread {spread!r} makes a corner's sway or yaw inertia non-positive")

    loop, _, _ = batch_loop(controller=CONTROLLERS[controller](model, law=law), model=model)
    values = {**loop.params, **plant, **gains}
    rest = [0.0] * len(loop.inputs)  # psi_d = 0, d = 0

    def rhs(x):  # the loop at rest, one column per corner
        return np.stack(np.broadcast_arrays(*loop.update(0.0, x, rest, values)))

    nx = len(loop.states)
    step = 1e-6  # inside the layer (|s| << eps): the law is linear there
    jacobian = np.empty((n, nx, nx))
    for i in range(nx):
        dx = np.zeros((nx, n))
        dx[i] = step
        jacobian[:, :, i] = ((rhs(dx) - rhs(-dx)) / (2 * step)).T
    abscissa = np.linalg.eigvals(jacobian).real.max(axis=1)
    worst = int(np.argmax(abscissa))
    factors = {name: float(corners[worst, j]) for j, name in enumerate(coefficients)}
    return factors, float(abscissa[worst])
