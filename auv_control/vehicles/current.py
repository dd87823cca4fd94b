r"""Ocean currents: a constant or slowly varying NED current, and the kinematics it enters.

**Convention.** The current flows **toward** the direction ``beta_c``
[rad], measured from north, clockwise seen from above (north = 0, east =
+pi/2), with speed ``V_c`` [m/s] >= 0 and a vertical component ``w_c``
[m/s] along the NED z axis, positive **downward**. Its velocity in NED is

.. math::

    v_c^n = (V_c \cos\beta_c,\; V_c \sin\beta_c,\; w_c).

This is the convention of Fossen's MSS ``remus100.m``, whose "direction of
the current" ``betaVc`` enters as the body components ``u_c = V_c cos(beta_c
- psi)``, ``v_c = V_c sin(beta_c - psi)``: those are the NED vector above
turned into body axes at heading ``psi``, so ``beta_c`` is where the water
goes, not where it comes from. (MSS's ``w_c`` is a body-axis heave component
and its horizontal current is turned by the heading only; here ``w_c`` is
earth-fixed, down. The two agree for small roll and pitch.)

**Relative velocity.** The plants (:func:`remus_steering_plant`,
:func:`remus6dof_plant`) take a current through the relative velocity
``nu_r = nu - nu_c`` (Fossen, Handbook of Marine Craft Hydrodynamics and
Motion Control, 2021, ch. 10): their velocity states are the velocities
**relative to the water**, their equations of motion are the still-water
ones written in ``nu_r``, and the current enters only the position
kinematics, ``eta' = J(eta) nu_r + v_c^n``. For the steering plane
(:func:`plane_kinematics`)

.. math::

    \dot x = u \cos\psi - v \sin\psi + V_c \cos\beta_c, \qquad
    \dot y = u \sin\psi + v \cos\psi + V_c \sin\beta_c.

For a **constant, irrotational** current this is exact. The current's body
components ``nu_c = R^T v_c^n`` then change only because the body turns,
``nu_c' = -omega x nu_c``, and that is just what the rigid body's Coriolis
terms take back: ``m (nu_1' + omega x nu_1) = m (nu_r1' + omega x nu_r1)``
(and the same through ``r_g`` in the moments), so the rigid body's equations
keep their form in ``nu_r`` (``M_RB nu_r' + C_RB(nu_r) nu_r``, for a Coriolis
matrix written independent of the linear velocity), while the added mass,
damping and lift act on the relative velocity by definition and the
hydrostatics depend on the attitude alone.

For a **slowly varying** current (the Gauss–Markov speed of
:func:`ocean_current` with ``sigma > 0``) the same equations are used, and
they neglect the force of the water's own acceleration ``a_c = R^T
dv_c^n/dt``: the rigid body needs ``m a_c`` to keep up with the water, and
the pressure gradient that accelerates the water pushes the displaced volume
with the Froude–Krylov force ``rho nabla a_c`` (the added-mass force acts on
``nu_r'`` and stays as it is). The relative equations lack the difference,
``(rho nabla - m) a_c`` in the linear rows and ``r_b x rho nabla a_c - r_g x
m a_c`` in the moments. It vanishes for a neutrally buoyant vehicle with
``r_g = r_b``; for Prestero's REMUS 100 (``B - W = 7 N``) ``rho nabla - m``
is about 0.7 kg, against ``m - X_udot`` = 31 kg in the relative surge. A
current that varies in space (shear, vorticity) is not modelled.

**Gauss–Markov speed.** With ``sigma > 0`` the speed is the first-order
Gauss–Markov process of DESIGN §10 about its mean ``V``,

.. math::

    \dot V_c = -(V_c - V)/T + w, \qquad \mu = 1/T,

``w`` white noise of intensity ``2 sigma^2 / T``, so that ``sigma`` [m/s] is the
process's *stationary* standard deviation and ``T`` [s] its correlation time.
:meth:`OceanCurrent.speed_series` samples it exactly (no Euler step) on any
increasing times; a plant with such a current takes the speed as an input
``V_c``. The direction and the vertical component stay constant.
"""

import dataclasses
import numbers

import numpy as np

from .._validation import check_real, check_times

__all__ = ["ocean_current", "OceanCurrent", "plane_kinematics", "current_ned"]


def _check_seed(seed):
    """A seed for :func:`numpy.random.default_rng`: an int >= 0, or None (drawn now)."""
    if seed is None:
        return int(np.random.SeedSequence().entropy)
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral):
        raise TypeError(f"seed must be an int >= 0 or None, got {seed!r}")
    if seed < 0:
        raise ValueError(f"seed must be an int >= 0 or None, got {seed!r}")
    return int(seed)


@dataclasses.dataclass(frozen=True)
class OceanCurrent:
    """A constant, or Gauss–Markov varying, irrotational ocean current in NED.

    Build it with :func:`ocean_current`, which documents the arguments; the
    constructor checks them the same way.

    Parameters
    ----------
    speed : float
        Mean horizontal speed ``V_c`` [m/s], >= 0.
    direction : float
        ``beta_c`` [rad]: the direction the current flows **toward**, from
        north, clockwise (east = +pi/2).
    vertical : float, optional
        ``w_c`` [m/s], NED z component, positive downward; default 0.
    time_constant : float or None, optional
        Correlation time ``T`` [s] of the varying speed, > 0; required when
        ``sigma > 0``.
    sigma : float, optional
        Stationary standard deviation of the speed [m/s], >= 0; 0 (default)
        for a constant current.
    seed : int or None, optional
        Seed of the speed's random series, an int >= 0. None draws one from
        the operating system once, at construction, and keeps it here, so
        one object always gives the same series.

    Attributes
    ----------
    speed, direction, vertical, time_constant, sigma, seed
        As given (``seed`` the one used).

    Raises
    ------
    TypeError, ValueError
        As :func:`ocean_current`.

    Examples
    --------
    >>> import numpy as np
    >>> from auv_control import OceanCurrent
    >>> c = OceanCurrent(0.5, np.pi / 2)  # 0.5 m/s toward east
    >>> [round(v, 12) + 0.0 for v in c.velocity_ned]
    [0.0, 0.5, 0.0]
    """

    speed: float
    direction: float
    vertical: float = 0.0
    time_constant: float | None = None
    sigma: float = 0.0
    seed: int | None = None

    def __post_init__(self):
        set_ = lambda key, value: object.__setattr__(self, key, value)  # noqa: E731
        set_("speed", check_real("speed", self.speed, nonnegative=True))
        set_("direction", check_real("direction", self.direction))
        set_("vertical", check_real("vertical", self.vertical))
        set_("sigma", check_real("sigma", self.sigma, nonnegative=True))
        if self.time_constant is not None:
            set_("time_constant", check_real("time_constant", self.time_constant,
                                             positive=True))
        elif self.sigma > 0:
            raise ValueError(
                f"time_constant must be given (a correlation time > 0 s) when sigma > 0; "
                f"got time_constant=None with sigma={self.sigma!r}"
            )
        set_("seed", _check_seed(self.seed))

    @property
    def varying(self):
        """bool: whether the speed varies (``sigma > 0``); then a plant takes it as input ``V_c``.

        Examples
        --------
        >>> from auv_control import ocean_current
        >>> ocean_current(0.5, 0.0).varying, ocean_current(0.5, 0.0, time_constant=60,
        ...                                               sigma=0.05).varying
        (False, True)
        """
        return self.sigma > 0

    @property
    def velocity_ned(self):
        """tuple of float: the mean current's ``(north, east, down)`` velocity [m/s].

        ``(V_c cos beta_c, V_c sin beta_c, w_c)``.

        Examples
        --------
        >>> import numpy as np
        >>> from auv_control import ocean_current
        >>> c = ocean_current(0.5, np.radians(150.0), vertical=0.1)  # toward SSE, sinking
        >>> [round(v, 4) for v in c.velocity_ned]
        [-0.433, 0.25, 0.1]
        """
        return tuple(float(v) for v in current_ned(self.speed, self.direction, self.vertical))

    def params(self):
        """The current as plant parameters, by the names the plants read.

        Returns
        -------
        dict
            ``{'V_c': speed, 'beta_c': direction, 'w_c': vertical}`` [m/s,
            rad, m/s]; for a varying current ``V_c`` is the mean speed (its
            plant takes the speed as an input instead).

        Examples
        --------
        >>> from auv_control import ocean_current
        >>> ocean_current(0.5, 1.0, vertical=0.1).params()
        {'V_c': 0.5, 'beta_c': 1.0, 'w_c': 0.1}
        """
        return {"V_c": self.speed, "beta_c": self.direction, "w_c": self.vertical}

    def speed_series(self, times):
        r"""The current's speed at `times` [m/s]: constant, or the seeded Gauss–Markov series.

        For ``sigma > 0`` the exact discretisation of the process: with
        ``h_k = t_{k+1} - t_k`` and ``a_k = exp(-h_k / T)``,

        .. math::

            V_{k+1} = V + a_k (V_k - V) + \sigma \sqrt{1 - a_k^2}\; n_k,
            \qquad V_0 = V + \sigma n_0,

        ``n_k`` independent standard normal draws from
        ``numpy.random.default_rng(seed)``. It starts in the stationary
        distribution, so every sample has mean ``V`` (`speed`) and standard
        deviation ``sigma``, and samples ``h`` apart correlate by
        ``exp(-h / T)``. The returned values are clipped at 0 (a speed); the
        process itself runs unclipped, so the clipping biases nothing after
        it, but the mean and std above are the unclipped ones, which the
        clipped series keeps while ``speed`` is several ``sigma`` above 0
        (a sample is clipped with probability ``Phi(-speed / sigma)``).

        Parameters
        ----------
        times : array_like, shape (n,)
            Strictly increasing times [s], at least 2, not necessarily
            evenly spaced (as :func:`simulate` takes `T`).

        Returns
        -------
        ndarray, shape (n,)
            The speed [m/s] at each time; the same for the same `times` and
            seed. For a constant current, `speed` everywhere.

        Raises
        ------
        TypeError
            If `times` is not an array of numbers.
        ValueError
            If `times` is not 1-D with at least 2 finite, strictly
            increasing times.

        Examples
        --------
        >>> import numpy as np
        >>> from auv_control import ocean_current
        >>> gusty = ocean_current(0.5, 0.0, time_constant=60.0, sigma=0.05, seed=3)
        >>> t = np.arange(0.0, 600.0, 0.5)
        >>> V = gusty.speed_series(t)
        >>> V.shape, bool(np.all(V >= 0)), bool(np.array_equal(V, gusty.speed_series(t)))
        ((1200,), True, True)
        >>> ocean_current(0.5, 0.0).speed_series([0.0, 1.0])
        array([0.5, 0.5])
        """
        times = check_times("times", times)
        if not self.varying:
            return np.full(times.size, self.speed)
        noise = np.random.default_rng(self.seed).standard_normal(times.size)
        a = np.exp(-np.diff(times) / self.time_constant)
        spread = self.sigma * np.sqrt(-np.expm1(-2.0 * np.diff(times) / self.time_constant))
        deviation = np.empty(times.size)
        deviation[0] = self.sigma * noise[0]
        for k in range(times.size - 1):
            deviation[k + 1] = a[k] * deviation[k] + spread[k] * noise[k + 1]
        return np.maximum(self.speed + deviation, 0.0)


def check_current(name, current):
    """Return `current` if an :class:`OceanCurrent` or None, else raise TypeError (private)."""
    if current is not None and not isinstance(current, OceanCurrent):
        raise TypeError(
            f"{name} must be an OceanCurrent (from ocean_current()) or None for still water, "
            f"got {type(current).__name__}"
        )
    return current


def ocean_current(speed, direction, vertical=0.0, *, time_constant=None, sigma=0.0, seed=None):
    """Make an irrotational ocean current in NED: constant, or with a Gauss–Markov speed.

    Parameters
    ----------
    speed : float
        Horizontal speed ``V_c`` [m/s], >= 0 (the mean, for a varying current).
    direction : float
        ``beta_c`` [rad]: the direction the current flows **toward**, measured
        from north, clockwise seen from above (north 0, east +pi/2); MSS's
        ``beta_c``.
    vertical : float, optional
        ``w_c`` [m/s], the NED z component, positive **downward**; default 0.
    time_constant : float, optional
        Correlation time ``T`` [s] of the speed, > 0 (DESIGN §10's
        ``mu = 1 / T``); required when ``sigma > 0``, unused otherwise.
    sigma : float, optional
        The speed's stationary standard deviation [m/s], >= 0. Default 0: a
        constant current. With ``sigma > 0`` the speed is the first-order
        Gauss–Markov process ``V_c' = -(V_c - speed) / T + w`` (module notes).
    seed : int, optional
        Seed of the speed's series, an int >= 0; None (default) draws one
        once, kept in the result's ``seed``.

    Returns
    -------
    OceanCurrent
        Frozen; ``velocity_ned``, ``params()`` and ``speed_series(times)``.

    Raises
    ------
    TypeError
        If `speed`, `direction`, `vertical`, `time_constant` or `sigma` is
        not a real number (``bool`` refused), or `seed` not an int or None.
    ValueError
        If a number is not finite, `speed` or `sigma` is negative,
        `time_constant` is not > 0 or missing while ``sigma > 0``, or `seed`
        is negative.

    See Also
    --------
    remus_steering_plant, remus6dof_plant : the plants that take it.

    Examples
    --------
    MSS's REMUS mission current, 0.5 m/s toward 150° and 0.1 m/s down:

    >>> import numpy as np
    >>> from auv_control import ocean_current
    >>> c = ocean_current(0.5, np.radians(150.0), vertical=0.1)
    >>> c.varying, [round(v, 3) for v in c.velocity_ned]
    (False, [-0.433, 0.25, 0.1])

    A speed that wanders by 0.05 m/s about its mean over about a minute:

    >>> gusty = ocean_current(0.5, np.radians(150.0), time_constant=60.0, sigma=0.05, seed=1)
    >>> gusty.varying, gusty.seed
    (True, 1)
    """
    return OceanCurrent(speed, direction, vertical, time_constant, sigma, seed)


def current_ned(V_c, beta_c, w_c=0.0):
    """The current's NED velocity ``(V_c cos beta_c, V_c sin beta_c, w_c)`` [m/s].

    Array equations (numpy operations only), so the plants' right-hand sides
    use it for one run, a batch or a trace alike.

    Parameters
    ----------
    V_c : float or ndarray, shape (N,)
        Horizontal speed [m/s].
    beta_c : float or ndarray, shape (N,)
        Direction the current flows toward, from north, clockwise [rad].
    w_c : float or ndarray, shape (N,), optional
        Downward component [m/s]; default 0.

    Returns
    -------
    north, east, down : float or ndarray
        Components [m/s].

    Examples
    --------
    >>> import numpy as np
    >>> from auv_control import current_ned
    >>> [float(np.round(c, 12)) for c in current_ned(0.5, np.pi, 0.1)]  # toward south
    [-0.5, 0.0, 0.1]
    """
    return V_c * np.cos(beta_c), V_c * np.sin(beta_c), w_c


def plane_kinematics(psi, u, v, V_c=0.0, beta_c=0.0):
    r"""Horizontal NED velocity of a vehicle in the steering plane, in a current [m/s].

    .. math::

        \dot x = u \cos\psi - v \sin\psi + V_c \cos\beta_c, \qquad
        \dot y = u \sin\psi + v \cos\psi + V_c \sin\beta_c

    (DESIGN §10), with ``u, v`` the surge and sway velocities **relative to
    the water**. Array equations: every argument may be an array of shape
    ``(N,)``.

    Parameters
    ----------
    psi : float or ndarray
        Heading [rad], from north, clockwise.
    u : float or ndarray
        Surge velocity through the water [m/s].
    v : float or ndarray
        Sway velocity through the water [m/s].
    V_c : float or ndarray, optional
        Current speed [m/s]; default 0 (still water).
    beta_c : float or ndarray, optional
        Direction the current flows toward, from north, clockwise [rad];
        default 0.

    Returns
    -------
    x_dot, y_dot : float or ndarray
        North and east velocity over ground [m/s].

    Examples
    --------
    Heading east at 1.5 m/s in a 0.5 m/s current toward north: the ground
    track crabs north.

    >>> import numpy as np
    >>> from auv_control import plane_kinematics
    >>> [round(float(c), 12) for c in plane_kinematics(np.pi / 2, 1.5, 0.0, 0.5, 0.0)]
    [0.5, 1.5]
    """
    north, east, _ = current_ned(V_c, beta_c)
    cp, sp = np.cos(psi), np.sin(psi)
    return u * cp - v * sp + north, u * sp + v * cp + east
