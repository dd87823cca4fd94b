"""What the vehicles' coefficient sets share (private).

:class:`SteeringParameters`, :class:`RemusParameters` and
:class:`Remus6DOFParameters` are frozen dataclasses of floats built on
:class:`Coefficients`, which checks that every field is a finite real number
and gives their names, their dict form, validated copies (new values or
scaled ones) and construction from a mapping. What a class checks besides, it
states in the base's two hooks:

``_POSITIVE``
    ``{field: unit}`` of the fields that must be > 0, checked first, in order.
``_check()``
    The class's other rules, run once those hold.

:func:`check_inertias` (the steering plane's two inertias) and
:func:`check_preset` (the options of a ``prestero()``) are checks that two
of the classes make alike.
"""

import dataclasses

from .._validation import check_names, check_real


@dataclasses.dataclass(frozen=True)
class Coefficients:
    """Base of the coefficient sets: a frozen dataclass whose fields are all floats.

    A subclass is a ``@dataclasses.dataclass(frozen=True)`` whose fields are
    its coefficients; it sets the hooks ``_POSITIVE`` and ``_check`` (module
    notes) and keeps its presets and its other methods.

    Raises
    ------
    TypeError
        If a field is not a real number.
    ValueError
        If a field is not finite, a field of ``_POSITIVE`` is not > 0, or the
        subclass's ``_check()`` rejects the values; the message names the field.

    Examples
    --------
    >>> from auv_control import SteeringParameters
    >>> from auv_control.vehicles._parameter_base import Coefficients
    >>> issubclass(SteeringParameters, Coefficients)
    True
    >>> SteeringParameters.paper().replace(m=-1.0)
    Traceback (most recent call last):
    ...
    ValueError: m must be > 0 kg, got -1.0
    """

    #: ``{field: unit}`` of the fields that must be > 0, checked in this order (hook).
    _POSITIVE = {}

    def __post_init__(self):
        for field in dataclasses.fields(self):
            object.__setattr__(self, field.name, check_real(field.name, getattr(self, field.name)))
        for name, unit in self._POSITIVE.items():
            value = getattr(self, name)
            if not value > 0:
                raise ValueError(f"{name} must be > 0 {unit}, got {value!r}")
        self._check()

    def _check(self):
        """The subclass's own rules, once every field is a float and ``_POSITIVE`` holds (hook).

        Raises ValueError naming the field; the base has none.
        """

    @classmethod
    def fields(cls):
        """Names of the coefficients, in the order of the constructor.

        Returns
        -------
        tuple of str
            The field names.

        Examples
        --------
        >>> from auv_control import RemusParameters, SteeringParameters
        >>> SteeringParameters.fields()[:3]
        ('m', 'I_z', 'X_udot')
        >>> RemusParameters.fields()[:4]
        ('m', 'I_z', 'x_g', 'X_udot')
        """
        return tuple(field.name for field in dataclasses.fields(cls))

    def as_dict(self):
        """Return the coefficients as a new ``dict`` of floats, by field name.

        Returns
        -------
        dict
            ``{field: value}`` in the order of :meth:`fields`, the form
            python-control takes as system parameters.

        Examples
        --------
        >>> from auv_control import Remus6DOFParameters, SteeringParameters
        >>> SteeringParameters.paper().as_dict()["u0"]
        10.0
        >>> Remus6DOFParameters.prestero().as_dict()["X_prop"]
        3.86
        """
        return dataclasses.asdict(self)

    def replace(self, **values):
        """Return a copy with some coefficients set to new values.

        Parameters
        ----------
        **values : float
            New values by field name, in the unit of the field.

        Returns
        -------
        SteeringParameters, RemusParameters or Remus6DOFParameters
            The validated copy, of this object's class; this object is unchanged.

        Raises
        ------
        ValueError
            If a name is not a field (the message suggests the closest), or a
            new value is invalid.

        Examples
        --------
        >>> from auv_control import RemusParameters, SteeringParameters
        >>> SteeringParameters.paper().replace(N_r=-10.0).N_r
        -10.0
        >>> RemusParameters.prestero().replace(Y_vv=-131.0).Y_vv
        -131.0
        """
        check_names("replace()", values, self.fields())
        return dataclasses.replace(self, **values)

    @classmethod
    def from_mapping(cls, values):
        """Build from a mapping that holds (at least) every field.

        Parameters
        ----------
        values : Mapping
            Values by field name, in the unit of each field; other keys (a
            controller's gains, say) are ignored, so a python-control
            parameter dict can be passed.

        Returns
        -------
        SteeringParameters, RemusParameters or Remus6DOFParameters
            An object of the class this is called on.

        Raises
        ------
        ValueError
            If a field is missing or invalid.

        Examples
        --------
        >>> from auv_control import SteeringParameters
        >>> d = SteeringParameters.paper().as_dict() | {"beta": 20.0}
        >>> SteeringParameters.from_mapping(d) == SteeringParameters.paper()
        True
        """
        missing = [name for name in cls.fields() if name not in values]
        if missing:
            raise ValueError(f"values lacks the coefficient(s) {', '.join(missing)}")
        return cls(**{name: values[name] for name in cls.fields()})

    def _scaled(self, factor, factors, fixed=()):
        """A validated copy with the fields multiplied by factors: the body of ``perturbed()``.

        `factor` (> 0, or None) scales every field but those in `fixed`;
        `factors` maps field names to their own factors (> 0), which replace it.
        """
        fields = self.fields()
        check_names("perturbed()", factors, fields)
        scale = dict.fromkeys(fields, 1.0)
        if factor is not None:
            common = [name for name in fields if name not in fixed]
            scale.update(dict.fromkeys(common, check_real("factor", factor, positive=True)))
        for name, value in factors.items():
            scale[name] = check_real(f"factor for {name}", value, positive=True)
        return dataclasses.replace(
            self, **{name: getattr(self, name) * scale[name] for name in fields}
        )


def check_inertias(params, sway, yaw):
    """Raise ValueError if the steering plane's sway or yaw inertia is not positive.

    `sway` is ``m - Y_vdot`` and `yaw` is ``I_z - N_rdot`` of `params`, which
    has the fields ``m``, ``I_z``, ``Y_vdot`` and ``N_rdot``; the message names
    the added mass that makes the inertia non-positive.
    """
    if sway <= 0:
        raise ValueError(
            f"Y_vdot = {params.Y_vdot!r} makes the sway inertia m - Y_vdot = {sway!r} "
            f"non-positive; need Y_vdot < m = {params.m!r}"
        )
    if yaw <= 0:
        raise ValueError(
            f"N_rdot = {params.N_rdot!r} makes the yaw inertia I_z - N_rdot = {yaw!r} "
            f"non-positive; need N_rdot < I_z = {params.I_z!r}"
        )


def check_preset(munk, cross_flow):
    """Raise if the options of a REMUS ``prestero()`` preset are not accepted.

    `munk` must be a bool (else TypeError); `cross_flow` must be ``'table'``
    or ``'symmetric'`` (else ValueError).
    """
    if not isinstance(munk, bool):
        raise TypeError(f"munk must be True or False, got {munk!r}")
    if cross_flow not in ("table", "symmetric"):
        raise ValueError(f"cross_flow must be 'table' or 'symmetric', got {cross_flow!r}")
