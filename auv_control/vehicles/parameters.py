"""Steering-plane coefficients of the AUV (paper Table II and its gaps)."""

import dataclasses

from ._parameter_base import Coefficients, check_inertias
from .dynamics import sway_inertia, yaw_inertia

__all__ = ["SteeringParameters"]


@dataclasses.dataclass(frozen=True)
class SteeringParameters(Coefficients):
    r"""Coefficients of the decoupled steering model, eq. (5) of the paper.

    An immutable, validated set of the eleven numbers the steering-plane
    equations of motion need. All values are SI.

    Parameters
    ----------
    m : float
        Vehicle mass [kg]. Must be > 0.
    I_z : float
        Moment of inertia about the body z axis [kg·m²]. Must be > 0.
    X_udot : float
        Surge added mass [kg].
    Y_vdot : float
        Sway added mass [kg]. ``m - Y_vdot`` must be > 0.
    Y_rdot : float
        Sway force from yaw acceleration (added mass) [kg·m].
    N_rdot : float
        Yaw added moment of inertia [kg·m²]. ``I_z - N_rdot`` must be > 0.
    Y_v : float
        Sway force per sway velocity [kg/s] (the paper's "cross-flow drag").
    Y_r : float
        Sway force per yaw rate [kg·m/s].
    N_v : float
        Yaw moment per sway velocity [kg·m/s].
    N_r : float
        Yaw moment per yaw rate [kg·m²/s].
    u0 : float
        Constant surge speed [m/s].

    Raises
    ------
    TypeError
        If a value is not a real number.
    ValueError
        If a value is not finite, if ``m`` or ``I_z`` is not positive, or if
        ``m - Y_vdot`` or ``I_z - N_rdot`` is not positive; the message names
        the field.

    See Also
    --------
    steering_plant : the plant built from these coefficients.

    Notes
    -----
    :meth:`paper` returns Table II of the paper. Table II leaves out ``I_z``
    and ``N_r``; the preset takes them from the REMUS vehicle that the paper
    cites (Prestero, 2001): ``I_z = 3.45`` kg·m² and the yaw cross-flow drag
    ``N_r = N_r|r| = -94.0``. Table II's ``Y_v``, ``Y_r``, ``N_v`` are also
    Prestero's quadratic cross-flow coefficients used as linear ones; see the
    errata page of the documentation.

    Examples
    --------
    >>> from auv_control import SteeringParameters
    >>> p = SteeringParameters.paper()
    >>> p.m - p.Y_vdot
    76.0
    >>> p.perturbed(1.2).Y_v
    -157.2
    >>> p.perturbed(N_r=0.8).N_r
    -75.2
    """

    m: float
    I_z: float
    X_udot: float
    Y_vdot: float
    Y_rdot: float
    N_rdot: float
    Y_v: float
    Y_r: float
    N_v: float
    N_r: float
    u0: float

    _POSITIVE = {"m": "kg", "I_z": "kg·m²"}

    def _check(self):
        check_inertias(self, sway_inertia(self.__dict__), yaw_inertia(self.__dict__))

    @classmethod
    def paper(cls):
        """Table II of the paper, with documented values for what it leaves out.

        Returns
        -------
        SteeringParameters
            ``m = 40``, ``X_udot = -0.9``, ``Y_vdot = -36``, ``Y_rdot = 1.93``,
            ``N_rdot = -4.9``, ``Y_v = -131``, ``Y_r = -0.632``, ``N_v = -3.2``,
            ``u0 = 10`` m/s (Table II and Section IV), and from Prestero (2001),
            which the paper cites for its coefficients: ``I_z = 3.45`` kg·m² and
            ``N_r = -94.0`` kg·m²/s (Table II omits both).

        Examples
        --------
        >>> SteeringParameters.paper().N_r
        -94.0
        """
        return cls(
            m=40.0,
            I_z=3.45,  # not in Table II: REMUS I_zz (Prestero 2001)
            X_udot=-0.9,
            Y_vdot=-36.0,
            Y_rdot=1.93,
            N_rdot=-4.9,
            Y_v=-131.0,
            Y_r=-0.632,
            N_v=-3.2,
            N_r=-94.0,  # not in Table II: REMUS N_r|r| (Prestero 2001)
            u0=10.0,
        )

    def perturbed(self, factor=None, /, **factors):
        """Return a copy with coefficients multiplied by factors.

        Parameters
        ----------
        factor : float, optional
            One factor (dimensionless, > 0) applied to every coefficient but the
            speed ``u0``; ``1.2`` is the paper's "+20 %". Default: no common
            factor.
        **factors : float
            Per-field factors; they replace `factor` for the fields they name
            (``u0`` may be named here).

        Returns
        -------
        SteeringParameters
            The validated copy; this object is unchanged.

        Raises
        ------
        TypeError
            If a factor is not a real number.
        ValueError
            If a factor is not finite and positive, a name is not a field, or the scaled
            coefficients are invalid (for example ``m - Y_vdot <= 0``).

        Notes
        -----
        Scaling *every* coefficient by one factor ``c`` leaves the sway
        equation unchanged and divides the yaw equation's input gain by ``c``:
        it is a weaker perturbation than it looks. The box corners searched by
        the Monte Carlo study scale each coefficient independently.

        Examples
        --------
        >>> p = SteeringParameters.paper()
        >>> p.perturbed(0.8, m=1.0).m, p.perturbed(0.8).m
        (40.0, 32.0)
        """
        return self._scaled(factor, factors, fixed=("u0",))


def check_parameters(name, value):
    """Return `value` if it is a SteeringParameters, the paper preset if it is None; else raise."""
    if value is None:
        return SteeringParameters.paper()
    if not isinstance(value, SteeringParameters):
        raise TypeError(
            f"{name} must be a SteeringParameters, got {type(value).__name__}; "
            "use SteeringParameters.paper() or SteeringParameters(...)"
        )
    return value
