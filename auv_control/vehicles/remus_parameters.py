r"""Steering-plane coefficients of the REMUS 100 (Prestero 2001, thesis Table B.1).

Prestero's *combined* coefficients: each already holds its added-mass
(Coriolis) part, so they go into Prestero's own equations
(:func:`remus_derivatives`), never into the paper's structure (5):

- ``Y_ur = X_udot + Y_urf`` (the added-mass term and the fin's lift);
- ``N_uv = (Y_vdot - X_udot) + N_uvl + N_uvf``: the Munk moment
  :math:`(Y_{\dot v} - X_{\dot u})\,u v` (-34.57 kg), the body's lift
  moment and the fin's, summed;
- ``N_ur = Y_rdot + N_urf``.
"""

import dataclasses

from ._parameter_base import Coefficients, check_inertias, check_preset

__all__ = ["RemusParameters"]

#: Unit and source of each field, in the order of the constructor.
FIELDS = {
    "m": ("kg", "vehicle mass, weight 299 N / 9.81 m/s² (Prestero 2001)"),
    "I_z": ("kg·m²", "yaw moment of inertia I_zz (Prestero 2001)"),
    "x_g": ("m", "centre of gravity ahead of the body origin (Prestero 2001)"),
    "X_udot": ("kg", "surge added mass (Table B.1)"),
    "Y_vdot": ("kg", "sway added mass (Table B.1)"),
    "Y_rdot": ("kg·m/rad", "sway added mass from yaw acceleration (Table B.1)"),
    "N_vdot": ("kg·m", "yaw added inertia from sway acceleration (Table B.1)"),
    "N_rdot": ("kg·m²/rad", "yaw added moment of inertia (Table B.1)"),
    "Y_uv": ("kg/m", "body lift and fin lift in sway (Table B.1)"),
    "Y_ur": ("kg/rad", "X_udot + fin lift: the added-mass term is inside (Table B.1)"),
    "N_uv": ("kg", "Munk moment Y_vdot - X_udot + body and fin lift moments (Table B.1)"),
    "N_ur": ("kg·m/rad", "Y_rdot + fin lift moment (Table B.1)"),
    "Y_vv": ("kg/m", "sway cross-flow drag Y_v|v| (Table B.1 as printed; see Notes)"),
    "Y_rr": ("kg·m/rad²", "sway force from yaw cross-flow drag Y_r|r| (Table B.1)"),
    "N_vv": ("kg", "yaw moment from sway cross-flow drag N_v|v| (Table B.1)"),
    "N_rr": ("kg·m²/rad²", "yaw cross-flow drag N_r|r| (Table B.1)"),
    "Y_uudr": ("kg/(m·rad)", "rudder sway force Y_uu delta_r (Table B.1)"),
    "N_uudr": ("kg/rad", "rudder yaw moment N_uu delta_r: +delta turns to port (Table B.1)"),
}

#: Prestero's values, combined, SI, per radian.
PRESTERO = {
    "m": 30.48, "I_z": 3.45, "x_g": 0.0,
    "X_udot": -0.93, "Y_vdot": -35.5, "Y_rdot": 1.93, "N_vdot": 1.93, "N_rdot": -4.88,
    "Y_uv": -28.6, "Y_ur": 5.22, "N_uv": -24.0, "N_ur": -2.00,
    "Y_vv": -1310.0, "Y_rr": 0.632, "N_vv": -3.18, "N_rr": -94.0,
    "Y_uudr": 9.64, "N_uudr": -6.15,
}

#: Prestero's formula value of the sway cross-flow drag, ``Y_v|v| = Z_w|w|`` [kg/m].
SYMMETRIC_Y_VV = -131.0


def mass_matrix(p):
    """The steering plane's mass matrix ``(M11, M12, M21, M22)`` (private helper).

    ``M = [[m - Y_vdot, m x_g - Y_rdot], [m x_g - N_vdot, I_z - N_rdot]]``;
    `p` is a mapping by field name (values may be arrays).
    """
    mx = p["m"] * p["x_g"]
    return p["m"] - p["Y_vdot"], mx - p["Y_rdot"], mx - p["N_vdot"], p["I_z"] - p["N_rdot"]


@dataclasses.dataclass(frozen=True)
class RemusParameters(Coefficients):
    r"""Prestero's combined steering-plane coefficients of the REMUS 100.

    An immutable, validated set of the eighteen numbers of the steering
    plane (surge speed fixed, no heave, roll or pitch). All values SI, angles
    in radians; the surge speed ``u0`` is not a field: it is a parameter of
    :func:`remus_steering_plant` and of the controllers.

    Parameters
    ----------
    m : float
        Vehicle mass [kg], > 0.
    I_z : float
        Yaw moment of inertia [kg·m²], > 0.
    x_g : float
        Longitudinal position of the centre of gravity [m].
    X_udot : float
        Surge added mass [kg]; it enters the steering plane only through
        ``Y_ur`` and ``N_uv``, where it is already included (and through the
        Munk option of :meth:`prestero`).
    Y_vdot : float
        Sway added mass [kg].
    Y_rdot : float
        Sway added mass from yaw acceleration [kg·m/rad].
    N_vdot : float
        Yaw added inertia from sway acceleration [kg·m].
    N_rdot : float
        Yaw added moment of inertia [kg·m²/rad].
    Y_uv : float
        Sway force per ``u v`` (body and fin lift) [kg/m].
    Y_ur : float
        Sway force per ``u r`` [kg/rad], combined: ``X_udot`` + fin lift.
    N_uv : float
        Yaw moment per ``u v`` [kg], combined: Munk moment
        ``Y_vdot - X_udot`` + body and fin lift moments.
    N_ur : float
        Yaw moment per ``u r`` [kg·m/rad], combined: ``Y_rdot`` + fin.
    Y_vv : float
        Sway cross-flow drag per ``v|v|`` [kg/m] (see Notes).
    Y_rr : float
        Sway force per ``r|r|`` [kg·m/rad²].
    N_vv : float
        Yaw moment per ``v|v|`` [kg].
    N_rr : float
        Yaw cross-flow drag per ``r|r|`` [kg·m²/rad²].
    Y_uudr : float
        Rudder sway force per ``u² delta`` [kg/(m·rad)].
    N_uudr : float
        Rudder yaw moment per ``u² delta`` [kg/rad]; negative: a positive
        rudder angle gives a negative (port) yaw moment, Prestero's sign.

    Raises
    ------
    TypeError
        If a value is not a real number.
    ValueError
        If a value is not finite, ``m`` or ``I_z`` is not positive, or the
        mass matrix ``[[m - Y_vdot, m x_g - Y_rdot], [m x_g - N_vdot, I_z -
        N_rdot]]`` does not have positive diagonal and determinant.

    See Also
    --------
    remus_steering_plant, remus_derivatives, SteeringParameters

    Notes
    -----
    Values from Prestero (2001), *Verification of a six-degree of freedom
    simulation model for the REMUS autonomous underwater vehicle*, MIT/WHOI
    thesis (the vehicle's parameters and Table B.1). The preset takes Table
    B.1 as printed, ``Y_vv = -1310`` kg/m: four public transcriptions of the
    table agree on it, and Prestero's 6-DOF model reproduces his Chapter 8
    turn with it, not with -131 (see :class:`Remus6DOFParameters`, which
    takes the same value). It is ten times Prestero's own formula for the
    hull's cross-flow drag, ``Y_v|v| = Z_w|w| = -131`` (axial symmetry; a
    cross-flow estimate ``-rho c_dc L d / 2``, 1030 kg/m³, c_dc = 1.1,
    L = 1.33 m, d = 0.191 m, gives -144 kg/m): a field-adjusted value.
    ``prestero(cross_flow="symmetric")`` takes -131.

    Examples
    --------
    >>> from auv_control import RemusParameters
    >>> p = RemusParameters.prestero()
    >>> p.N_uudr, p.Y_vv
    (-6.15, -1310.0)
    >>> RemusParameters.prestero(cross_flow="symmetric").Y_vv
    -131.0
    >>> round(p.N_uv - RemusParameters.prestero(munk=False).N_uv, 2)  # the Munk moment
    -34.57
    """

    m: float
    I_z: float
    x_g: float
    X_udot: float
    Y_vdot: float
    Y_rdot: float
    N_vdot: float
    N_rdot: float
    Y_uv: float
    Y_ur: float
    N_uv: float
    N_ur: float
    Y_vv: float
    Y_rr: float
    N_vv: float
    N_rr: float
    Y_uudr: float
    N_uudr: float

    _POSITIVE = {name: FIELDS[name][0] for name in ("m", "I_z")}

    def _check(self):
        m11, m12, m21, m22 = mass_matrix(self.__dict__)
        check_inertias(self, m11, m22)
        det = m11 * m22 - m12 * m21
        if det <= 0:
            raise ValueError(
                f"the mass matrix [[{m11!r}, {m12!r}], [{m21!r}, {m22!r}]] has determinant "
                f"{det!r} <= 0; the coupling terms x_g, Y_rdot, N_vdot are too large"
            )

    @classmethod
    def units(cls):
        """Unit and source of each coefficient.

        Returns
        -------
        dict
            ``{field: (unit, source)}``, in the order of :meth:`fields`.

        Examples
        --------
        >>> from auv_control import RemusParameters
        >>> RemusParameters.units()["N_uudr"][0]
        'kg/rad'
        """
        return dict(FIELDS)

    @classmethod
    def prestero(cls, munk=True, cross_flow="table"):
        """Prestero's (2001) combined coefficients of the REMUS 100.

        Parameters
        ----------
        munk : bool, optional
            Keep the Munk moment ``(Y_vdot - X_udot) u v`` inside ``N_uv``
            (default True, Prestero's model: the straight course is then
            unstable). False removes it, ``N_uv = -24.0 - (Y_vdot - X_udot) =
            10.57`` kg, which makes the straight course stable. This removes
            that one term of ``N_uv`` and nothing else. Public versions of
            Fossen's MSS ``remus100.m`` and Python Vehicle Simulator differ
            here: some comment the removal of the Munk moment out, some
            also zero the added-mass Coriolis entries ``CA[0,5]`` and
            ``CA[1,5]``; this option is none of them exactly.
        cross_flow : {'table', 'symmetric'}, optional
            ``'table'`` (default): Table B.1 as printed, ``Y_vv = -1310``
            kg/m. ``'symmetric'``: ``Y_vv = Z_ww = -131`` kg/m, Prestero's
            formula value for the axisymmetric hull (class Notes). The same
            option, with the same name, as :meth:`Remus6DOFParameters.prestero`.

        Returns
        -------
        RemusParameters
            ``m = 30.48``, ``I_z = 3.45``, ``x_g = 0``, ``X_udot = -0.93``,
            ``Y_vdot = -35.5``, ``Y_rdot = N_vdot = 1.93``, ``N_rdot = -4.88``,
            ``Y_uv = -28.6``, ``Y_ur = 5.22``, ``N_uv = -24.0``, ``N_ur =
            -2.00``, ``Y_vv = -1310`` (-131 with ``cross_flow="symmetric"``),
            ``Y_rr = 0.632``, ``N_vv = -3.18``,
            ``N_rr = -94.0``, ``Y_uudr = 9.64``, ``N_uudr = -6.15`` (SI, per rad).

        Raises
        ------
        TypeError
            If `munk` is not a bool.
        ValueError
            If `cross_flow` is not ``'table'`` or ``'symmetric'``.

        Examples
        --------
        >>> from auv_control import RemusParameters
        >>> RemusParameters.prestero().N_uv, round(RemusParameters.prestero(munk=False).N_uv, 2)
        (-24.0, 10.57)
        """
        check_preset(munk, cross_flow)
        values = dict(PRESTERO)
        if cross_flow == "symmetric":
            values["Y_vv"] = SYMMETRIC_Y_VV
        if not munk:
            values["N_uv"] -= values["Y_vdot"] - values["X_udot"]
        return cls(**values)

    def perturbed(self, factor=None, /, **factors):
        """Return a copy with coefficients multiplied by factors.

        Parameters
        ----------
        factor : float, optional
            One factor (dimensionless, > 0) for every coefficient. Default:
            no common factor.
        **factors : float
            Per-field factors (> 0); they replace `factor` for the fields
            they name.

        Returns
        -------
        RemusParameters
            The validated copy; this object is unchanged.

        Raises
        ------
        TypeError
            If a factor is not a real number.
        ValueError
            If a factor is not finite and positive, a name is not a field, or
            the scaled coefficients are invalid.

        Examples
        --------
        >>> from auv_control import RemusParameters
        >>> p = RemusParameters.prestero()
        >>> p.perturbed(N_uudr=0.5).N_uudr
        -3.075
        """
        return self._scaled(factor, factors)


def check_remus(name, value):
    """Return `value` if it is a RemusParameters, Prestero's preset if None; else raise."""
    if value is None:
        return RemusParameters.prestero()
    if not isinstance(value, RemusParameters):
        hint = (
            " (SteeringParameters is the paper's model (5), whose input is a yaw moment)"
            if type(value).__name__ == "SteeringParameters" else ""
        )
        raise TypeError(
            f"{name} must be a RemusParameters, got {type(value).__name__}{hint}; "
            "use RemusParameters.prestero()"
        )
    return value
