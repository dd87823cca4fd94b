r"""Coefficients of the 6-DOF REMUS 100 (Prestero 2001), with unit and source of each.

Prestero, T. (2001), *Verification of a six-degree of freedom simulation model
for the REMUS autonomous underwater vehicle*, MIT/WHOI thesis: mass
properties (Table 2.1 and section 4.1), the *combined* non-linear
manoeuvring coefficients (thesis Table B.1, split into forces and moments in
Tables 4.2 and 4.3 of the transcriptions), propeller thrust and torque at the
nominal 1500 rpm. Combined coefficients hold their added-mass (Coriolis)
parts, e.g. ``Y_ur = X_udot + Y_urf`` and ``N_uv = (Y_vdot - X_udot) + N_uvl
+ N_uvf`` (the Munk moment is inside), so they enter Prestero's own equations
(:func:`remus6dof_forces`) and nowhere else.

Public transcriptions of the tables disagree in places. Checked against
four that agree with one another: Ariza Ramirez's ``REMUS.m``
(github.com/ArizaWilmerUTAS/Path-Following, a line-by-line transcription of
Prestero's listing), Sgarioto's ``remus100_withM``, a MATLAB listing of
Tables C.2-C.10, and ``remus_rig.py`` with its spec (each number cited to
its table; its roll-period check uses ``I_xx - K_pdot = 0.247``). The preset
takes Table B.1 as they print it. A fifth, a student script labelled
"Table 4.3", gives Prestero's chapter-4 estimates before his field
adjustment (and is wrong elsewhere: ``X_wq``, ``X_prop``, ``Z_wdot``); its
values are not used, except as the documented ``cross_flow="symmetric"``
option of :meth:`Remus6DOFParameters.prestero`:

============  ============  ===============  ==================================
coefficient   Table B.1     "symmetric"      note
============  ============  ===============  ==================================
``Y_vv``      -1310         -131 (= Z_ww)    B.1's adjusted value (10x Z_ww)
``M_qq``      -188          -94.0 (= N_rr)   B.1's adjusted value
``K_pp``      -0.130        -0.130           the -1.30e-3 reading is rejected
``K_pdot``    -7.04e-2      -7.04e-2         the -1.41e-2 reading is rejected
``X_wq``      -35.5         -35.5            ``= -X_vr``
``B``         306 N         306 N            Prestero; 308 in Table A.1
``X_prop``    3.86 N        3.86 N           ``~ -X_uu 1.54²`` (Table C.9)
============  ============  ===============  ==================================

Two printed values are kept as printed: ``Y_uv = Z_uw = -28.6`` kg/m is the
body lift alone (eq. 4.48 with the fin term ``Y_uvf = -9.64`` gives -38.2;
the moment coefficients do include the fin terms), and the units Prestero
prints for ``X_qq``, ``X_rr``, ``Y_pq`` (kg·m/rad) and ``Z_rp`` (kg/rad) are
misprints: a force from a product of two angular rates needs kg·m/rad²,
the unit given here. The fin limit is Prestero's ±13.6° (Table 2.2), not the
±15° of Python Vehicle Simulator or the ±20° of MSS: the model is his vehicle.
"""

import dataclasses
import math

import numpy as np

from ._parameter_base import Coefficients, check_preset

__all__ = ["Remus6DOFParameters", "remus6dof_mass_matrix"]

_T = "Prestero (2001) Table B.1"

#: Every field: (Prestero's value, unit, meaning and source). One table, from
#: which the class docstring and the checks are made.
FIELDS = {
    # -- mass properties (origin at the centre of buoyancy) -------------------
    "m": (30.48, "kg", "vehicle mass, W/g with W = 299 N (Prestero Table 2.1)"),
    "g": (9.81, "m/s²", "gravity; W = m g = 299 N (Prestero)"),
    "B": (306.0, "N", "buoyancy (Prestero: 306 N; 7 N positively buoyant)"),
    "I_xx": (0.177, "kg·m²", "roll moment of inertia about the origin (Prestero Table 2.1)"),
    "I_yy": (3.45, "kg·m²", "pitch moment of inertia about the origin (Prestero Table 2.1)"),
    "I_zz": (3.45, "kg·m²", "yaw moment of inertia about the origin (Prestero Table 2.1)"),
    "x_g": (0.0, "m", "centre of gravity from the origin, forward (Prestero Table 2.1)"),
    "y_g": (0.0, "m", "centre of gravity from the origin, starboard (Prestero Table 2.1)"),
    "z_g": (0.0196, "m", "centre of gravity below the origin (Prestero Table 2.1)"),
    "x_b": (0.0, "m", "centre of buoyancy from the origin (the origin is the CB)"),
    "y_b": (0.0, "m", "centre of buoyancy from the origin (the origin is the CB)"),
    "z_b": (0.0, "m", "centre of buoyancy from the origin (the origin is the CB)"),
    # -- added mass -----------------------------------------------------------
    "X_udot": (-0.93, "kg", f"surge added mass ({_T})"),
    "Y_vdot": (-35.5, "kg", f"sway added mass ({_T})"),
    "Y_rdot": (1.93, "kg·m/rad", f"sway added mass from yaw acceleration ({_T})"),
    "Z_wdot": (-35.5, "kg", f"heave added mass ({_T})"),
    "Z_qdot": (-1.93, "kg·m/rad", f"heave added mass from pitch acceleration ({_T})"),
    "K_pdot": (-7.04e-2, "kg·m²/rad", f"roll added inertia ({_T})"),
    "M_wdot": (-1.93, "kg·m", f"pitch added inertia from heave acceleration ({_T})"),
    "M_qdot": (-4.88, "kg·m²/rad", f"pitch added inertia ({_T})"),
    "N_vdot": (1.93, "kg·m", f"yaw added inertia from sway acceleration ({_T})"),
    "N_rdot": (-4.88, "kg·m²/rad", f"yaw added inertia ({_T})"),
    # -- surge ------------------------------------------------------------------
    "X_uu": (-1.62, "kg/m", f"axial drag X_u|u| ({_T})"),
    "X_wq": (-35.5, "kg/rad", f"added-mass cross term ({_T})"),
    "X_qq": (-1.93, "kg·m/rad²", f"added-mass cross term ({_T}; printed kg·m/rad)"),
    "X_vr": (35.5, "kg/rad", f"added-mass cross term ({_T})"),
    "X_rr": (-1.93, "kg·m/rad²", f"added-mass cross term ({_T}; printed kg·m/rad)"),
    # -- sway -------------------------------------------------------------------
    "Y_vv": (-1310.0, "kg/m", f"sway cross-flow drag Y_v|v| ({_T}, field-adjusted)"),
    "Y_rr": (0.632, "kg·m/rad²", f"sway force from yaw cross-flow drag Y_r|r| ({_T})"),
    "Y_uv": (-28.6, "kg/m", f"body lift, fin term not included ({_T} as printed)"),
    "Y_ur": (5.22, "kg/rad", f"added-mass cross term and fin lift ({_T})"),
    "Y_wp": (35.5, "kg/rad", f"added-mass cross term ({_T})"),
    "Y_pq": (1.93, "kg·m/rad²", f"added-mass cross term ({_T}; printed kg·m/rad)"),
    "Y_uudr": (9.64, "kg/(m·rad)", f"rudder lift force ({_T})"),
    # -- heave ------------------------------------------------------------------
    "Z_ww": (-131.0, "kg/m", f"heave cross-flow drag Z_w|w| ({_T})"),
    "Z_qq": (-0.632, "kg·m/rad²", f"heave force from pitch cross-flow drag Z_q|q| ({_T})"),
    "Z_uw": (-28.6, "kg/m", f"body lift, fin term not included ({_T} as printed)"),
    "Z_uq": (-5.22, "kg/rad", f"added-mass cross term and fin lift ({_T})"),
    "Z_vp": (-35.5, "kg/rad", f"added-mass cross term ({_T})"),
    "Z_rp": (1.93, "kg·m/rad²", f"added-mass cross term ({_T}; printed kg/rad)"),
    "Z_uuds": (-9.64, "kg/(m·rad)", f"stern-plane lift force ({_T})"),
    # -- roll -------------------------------------------------------------------
    "K_pp": (-1.30e-1, "kg·m²/rad²", f"rolling resistance K_p|p| ({_T})"),
    # -- pitch ------------------------------------------------------------------
    "M_ww": (3.18, "kg", f"pitch moment from heave cross-flow drag M_w|w| ({_T})"),
    "M_qq": (-188.0, "kg·m²/rad²", f"pitch cross-flow drag M_q|q| ({_T}, field-adjusted)"),
    "M_uw": (24.0, "kg", f"body and fin lift and Munk moment ({_T})"),
    "M_uq": (-2.00, "kg·m/rad", f"added-mass cross term and fin lift ({_T})"),
    "M_vp": (-1.93, "kg·m/rad", f"added-mass cross term ({_T})"),
    "M_rp": (4.86, "kg·m²/rad²", f"added-mass cross term ({_T})"),
    "M_uuds": (-6.15, "kg/rad", f"stern-plane lift moment ({_T})"),
    # -- yaw --------------------------------------------------------------------
    "N_vv": (-3.18, "kg", f"yaw moment from sway cross-flow drag N_v|v| ({_T})"),
    "N_rr": (-94.0, "kg·m²/rad²", f"yaw cross-flow drag N_r|r| ({_T})"),
    "N_uv": (-24.0, "kg", f"body and fin lift and Munk moment ({_T})"),
    "N_ur": (-2.00, "kg·m/rad", f"added-mass cross term and fin lift ({_T})"),
    "N_wp": (-1.93, "kg·m/rad", f"added-mass cross term ({_T})"),
    "N_pq": (-4.86, "kg·m²/rad²", f"added-mass cross term ({_T})"),
    "N_uudr": (-6.15, "kg/rad", f"rudder lift moment; +delta_r turns to port ({_T})"),
    # -- propeller and fins -----------------------------------------------------
    "X_prop": (3.86, "N", "propeller thrust at the nominal 1500 rpm (Prestero)"),
    "K_prop": (-0.543, "N·m", "propeller roll torque at that thrust (Prestero)"),
    "delta_max": (math.radians(13.6), "rad", "fin angle limit, 13.6° (Prestero Table 2.2)"),
}

#: Mirror pairs of an axially symmetric hull with a cruciform tail:
#: ``(a, b, sign)`` with ``a = sign * b`` (Prestero's coefficients obey them).
MIRROR = (
    ("Y_vdot", "Z_wdot", 1), ("Y_rdot", "Z_qdot", -1), ("N_vdot", "M_wdot", -1),
    ("N_rdot", "M_qdot", 1), ("I_yy", "I_zz", 1), ("X_vr", "X_wq", -1), ("X_rr", "X_qq", 1),
    ("Y_vv", "Z_ww", 1), ("Y_rr", "Z_qq", -1), ("Y_uv", "Z_uw", 1), ("Y_ur", "Z_uq", -1),
    ("Y_wp", "Z_vp", -1), ("Y_pq", "Z_rp", 1), ("Y_uudr", "Z_uuds", -1),
    ("N_vv", "M_ww", -1), ("N_rr", "M_qq", 1), ("N_uv", "M_uw", -1), ("N_ur", "M_uq", 1),
    ("N_wp", "M_vp", 1), ("N_pq", "M_rp", -1), ("N_uudr", "M_uuds", 1),
)


def _field_doc():
    lines = []
    for name, (value, unit, text) in FIELDS.items():
        lines.append(f"    {name} : float")
        lines.append(f"        {text[0].upper() + text[1:]} [{unit}]; Prestero: ``{value:.6g}``.")
    return "\n".join(lines)


@dataclasses.dataclass(frozen=True)
class Remus6DOFParameters(Coefficients):
    m: float
    g: float
    B: float
    I_xx: float
    I_yy: float
    I_zz: float
    x_g: float
    y_g: float
    z_g: float
    x_b: float
    y_b: float
    z_b: float
    X_udot: float
    Y_vdot: float
    Y_rdot: float
    Z_wdot: float
    Z_qdot: float
    K_pdot: float
    M_wdot: float
    M_qdot: float
    N_vdot: float
    N_rdot: float
    X_uu: float
    X_wq: float
    X_qq: float
    X_vr: float
    X_rr: float
    Y_vv: float
    Y_rr: float
    Y_uv: float
    Y_ur: float
    Y_wp: float
    Y_pq: float
    Y_uudr: float
    Z_ww: float
    Z_qq: float
    Z_uw: float
    Z_uq: float
    Z_vp: float
    Z_rp: float
    Z_uuds: float
    K_pp: float
    M_ww: float
    M_qq: float
    M_uw: float
    M_uq: float
    M_vp: float
    M_rp: float
    M_uuds: float
    N_vv: float
    N_rr: float
    N_uv: float
    N_ur: float
    N_wp: float
    N_pq: float
    N_uudr: float
    X_prop: float
    K_prop: float
    delta_max: float

    _POSITIVE = {
        name: FIELDS[name][1]
        for name in ("m", "g", "B", "I_xx", "I_yy", "I_zz", "X_prop", "delta_max")
    }

    def _check(self):
        if self.delta_max >= math.pi / 2:
            raise ValueError(f"delta_max must be < pi/2 rad, got {self.delta_max!r}")
        if self.X_uu >= 0:
            raise ValueError(f"X_uu must be < 0 kg/m (axial drag), got {self.X_uu!r}")
        # The mass matrix must be positive definite, or the accelerations are
        # not defined (numpy would invert it silently or fail mid-run).
        mass = remus6dof_mass_matrix(self.__dict__)
        eig = np.linalg.eigvalsh(0.5 * (mass + mass.T))
        if not eig.min() > 0:
            raise ValueError(
                "the mass matrix M_RB + M_A is not positive definite (smallest eigenvalue "
                f"{eig.min():.4g}); check the mass, inertias and added-mass coefficients"
            )

    @classmethod
    def units(cls):
        """Unit of each coefficient, by name.

        Returns
        -------
        dict
            ``{'m': 'kg', ...}``.

        Examples
        --------
        >>> from auv_control import Remus6DOFParameters
        >>> Remus6DOFParameters.units()["N_uudr"]
        'kg/rad'
        """
        return {name: FIELDS[name][1] for name in cls.fields()}

    @classmethod
    def prestero(cls, munk=True, cross_flow="table"):
        """Prestero's (2001) REMUS 100, with the transcription choices of the module notes.

        Parameters
        ----------
        munk : bool, optional
            Keep the Munk moments inside ``N_uv`` and ``M_uw`` (default True,
            Prestero's model). False removes them, the yaw
            ``(Y_vdot - X_udot) u v`` and the pitch ``-(Z_wdot - X_udot) u w``
            (Fossen's MSS ``remus100.m`` drops the Munk moment as
            destabilising); the linear steering plane's course then is stable.
        cross_flow : {'table', 'symmetric'}, optional
            ``'table'`` (default): Table B.1 as printed, ``Y_vv = -1310``
            kg/m and ``M_qq = -188`` kg·m²/rad², Prestero's field-adjusted
            sway and pitch cross-flow drag. ``'symmetric'``: the values an
            axisymmetric hull with a cruciform tail would have,
            ``Y_vv = Z_ww = -131`` and ``M_qq = N_rr = -94``, so that every
            relation of :meth:`mirror_pairs` holds (the reading of the
            package's earlier preset, and of one public script).

        Returns
        -------
        Remus6DOFParameters
            The values of the class docstring (``B = 306`` N, fin limit
            13.6°), with the chosen cross-flow drag.

        Raises
        ------
        TypeError
            If `munk` is not a bool.
        ValueError
            If `cross_flow` is not ``'table'`` or ``'symmetric'``.

        Examples
        --------
        >>> from auv_control import Remus6DOFParameters
        >>> p = Remus6DOFParameters.prestero()
        >>> p.Y_vv, p.M_qq, round(p.m * p.g, 1)
        (-1310.0, -188.0, 299.0)
        >>> s = Remus6DOFParameters.prestero(cross_flow="symmetric")
        >>> (s.Y_vv, s.Z_ww), (s.M_qq, s.N_rr)
        ((-131.0, -131.0), (-94.0, -94.0))
        >>> q = Remus6DOFParameters.prestero(munk=False)
        >>> round(q.N_uv, 2), round(q.M_uw, 2)  # -24.0 - (-35.5 + 0.93), 24.0 - 34.57
        (10.57, -10.57)
        """
        check_preset(munk, cross_flow)
        values = {name: value for name, (value, _, _) in FIELDS.items()}
        if cross_flow == "symmetric":
            values["Y_vv"], values["M_qq"] = values["Z_ww"], values["N_rr"]
        if not munk:
            values["N_uv"] -= values["Y_vdot"] - values["X_udot"]
            values["M_uw"] += values["Z_wdot"] - values["X_udot"]
        return cls(**values)

    @staticmethod
    def mirror_pairs():
        """The symmetry relations of an axisymmetric hull with a cruciform tail.

        Returns
        -------
        tuple of (str, str, int)
            ``(a, b, sign)``: coefficient ``a`` equals ``sign`` times ``b``
            (sway/yaw mirror heave/pitch; e.g. ``Y_vv = Z_ww``, ``N_rr =
            M_qq``, ``N_uv = -M_uw``). Table B.1 breaks two of them, the
            cross-flow drags; ``prestero(cross_flow="symmetric")`` obeys all.

        Examples
        --------
        >>> from auv_control import Remus6DOFParameters
        >>> p = Remus6DOFParameters.prestero()
        >>> [(a, b) for a, b, s in p.mirror_pairs() if getattr(p, a) != s * getattr(p, b)]
        [('Y_vv', 'Z_ww'), ('N_rr', 'M_qq')]
        """
        return MIRROR


#: The coefficients the mass matrix reads, in a fixed order.
MASS_FIELDS = (
    "m", "I_xx", "I_yy", "I_zz", "x_g", "y_g", "z_g", "X_udot", "Y_vdot", "Y_rdot", "Z_wdot",
    "Z_qdot", "K_pdot", "M_wdot", "M_qdot", "N_vdot", "N_rdot",
)


def remus6dof_mass_matrix(p):
    r"""Mass matrix ``M_RB + M_A`` of the 6-DOF REMUS: the coefficients of ``(u', ..., r')``.

    Rigid body about an origin that is not the centre of gravity (Fossen
    1994, eq. 2.93-2.94; Prestero 2001, section 3.2), diagonal inertia
    about the origin, plus Prestero's added masses:

    .. math::

        M = \begin{bmatrix} m I_3 & -m S(r_g) \\ m S(r_g) & I_o \end{bmatrix}
            - \begin{bmatrix}
            X_{\dot u} & 0 & 0 & 0 & 0 & 0 \\
            0 & Y_{\dot v} & 0 & 0 & 0 & Y_{\dot r} \\
            0 & 0 & Z_{\dot w} & 0 & Z_{\dot q} & 0 \\
            0 & 0 & 0 & K_{\dot p} & 0 & 0 \\
            0 & 0 & M_{\dot w} & 0 & M_{\dot q} & 0 \\
            0 & N_{\dot v} & 0 & 0 & 0 & N_{\dot r} \end{bmatrix}

    with :math:`S(r_g)` the cross-product matrix of :math:`r_g = (x_g, y_g, z_g)`.

    Parameters
    ----------
    p : Mapping
        Coefficients by name (:meth:`Remus6DOFParameters.as_dict`, or a
        python-control parameter dict); values may be arrays of shape ``(N,)``.

    Returns
    -------
    ndarray, shape (6, 6) or (N, 6, 6)
        The mass matrix [kg, kg·m, kg·m²], one per run for array values.

    Examples
    --------
    >>> from auv_control import Remus6DOFParameters, remus6dof_mass_matrix
    >>> M = remus6dof_mass_matrix(Remus6DOFParameters.prestero().as_dict())
    >>> # m - Y_vdot, m x_g - Y_rdot, -m z_g:
    >>> float(M[1, 1]), float(M[1, 5]), float(M[1, 3].round(4))
    (65.98, -1.93, -0.5974)
    """
    zero = 0.0 * p["m"]
    rows = tuple(tuple(zero if e is None else e for e in row) for row in mass_rows(p))
    entries = np.broadcast_arrays(*(np.asarray(e, dtype=float) for row in rows for e in row))
    stacked = np.stack(entries, axis=-1)  # (..., 36)
    return stacked.reshape(stacked.shape[:-1] + (6, 6))


def mass_rows(p):
    """The rows of :func:`remus6dof_mass_matrix`, None for its structural zeros (private).

    Written once: the mass matrix is built from them, and the plant inverts them by
    elimination entry by entry, skipping the zeros.
    """
    m, ixx, iyy, izz, xg, yg, zg = (p[k] for k in MASS_FIELDS[:7])
    mx, my, mz = m * xg, m * yg, m * zg
    return (
        [m - p["X_udot"], None, None, None, mz, -my],
        [None, m - p["Y_vdot"], None, -mz, None, mx - p["Y_rdot"]],
        [None, None, m - p["Z_wdot"], my, -mx - p["Z_qdot"], None],
        [None, -mz, my, ixx - p["K_pdot"], None, None],
        [mz, None, -mx - p["M_wdot"], None, iyy - p["M_qdot"], None],
        [-my, mx - p["N_vdot"], None, None, None, izz - p["N_rdot"]],
    )


Remus6DOFParameters.__doc__ = (
    """Coefficients of the 6-DOF REMUS 100 of Prestero (2001), validated and immutable.

    SI units, angles in radians, body axes x forward, y starboard, z down,
    origin at the centre of buoyancy. Every field below names its unit and
    source; :meth:`prestero` gives Prestero's values with the transcription
    choices of the module notes (Table B.1 as printed: ``Y_vv = -1310``
    kg/m, ``M_qq = -188`` kg·m²/rad², ``K_pp = -0.130`` kg·m²/rad²,
    ``K_pdot = -7.04e-2`` kg·m²/rad).

    Parameters
    ----------
"""
    + _field_doc()
    + """

    Raises
    ------
    TypeError
        If a value is not a real number.
    ValueError
        If a value is not finite; ``m``, ``g``, ``B``, an inertia,
        ``X_prop`` or ``delta_max`` is not positive; ``delta_max >= pi/2``;
        ``X_uu >= 0``; or the mass matrix is not positive definite.

    See Also
    --------
    remus6dof_plant, remus6dof_forces

    Notes
    -----
    The propeller's roll torque scales with its thrust: both go as the
    square of the shaft speed, so the plant applies
    ``K = (K_prop / X_prop) * thrust`` (-0.141 m times the thrust); at the
    nominal thrust ``X_prop`` that is Prestero's ``K_prop``.

    Examples
    --------
    >>> from auv_control import Remus6DOFParameters
    >>> p = Remus6DOFParameters.prestero()
    >>> round((-p.X_prop / p.X_uu) ** 0.5, 4)  # speed where thrust = axial drag [m/s]
    1.5436
    >>> p.replace(m=-1.0)
    Traceback (most recent call last):
    ...
    ValueError: m must be > 0 kg, got -1.0
    """
)
