"""Argument checks shared by the public API (private).

Every public function checks its arguments up front with these helpers, so that
a rejection names the argument, the value given and what is accepted.
"""

import difflib
import numbers

import numpy as np

__all__: list[str] = []


def check_real(name, value, *, positive=False, nonnegative=False):
    """Return `value` as a float, or raise naming `name`.

    Parameters
    ----------
    name : str
        Argument name used in the message.
    value : object
        Value to check: a finite real number (``bool`` is refused).
    positive, nonnegative : bool
        Also require ``value > 0`` or ``value >= 0``.

    Raises
    ------
    TypeError
        If `value` is not a real number.
    ValueError
        If `value` is not finite or violates the sign requirement.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(
            f"{name} must be a real number, got {value!r} of type {type(value).__name__}"
        )
    value = float(value)
    if not np.isfinite(value):
        raise ValueError(f"{name} must be finite, got {value!r}")
    if positive and not value > 0:
        raise ValueError(f"{name} must be > 0, got {value!r}")
    if nonnegative and not value >= 0:
        raise ValueError(f"{name} must be >= 0, got {value!r}")
    return value


def check_choice(name, value, choices):
    """Return `value` if it is one of `choices`, else raise ValueError listing them."""
    if not isinstance(value, str) or value not in choices:
        raise ValueError(
            f"{name} must be one of {', '.join(repr(c) for c in choices)}, got {value!r}"
            + suggest(value, choices)
        )
    return value


def suggest(value, choices):
    """Return a ``" (did you mean 'x'?)"`` hint, or an empty string."""
    if not isinstance(value, str):
        return ""
    choices = [str(choice) for choice in choices]
    by_case = {choice.lower(): choice for choice in choices}
    if value.lower() in by_case:
        return f" (did you mean {by_case[value.lower()]!r}?)"
    close = difflib.get_close_matches(value.lower(), list(by_case), n=1)
    return f" (did you mean {by_case[close[0]]!r}?)" if close else ""


def check_names(name, given, accepted):
    """Raise ValueError if any of `given` is not in `accepted`, with a suggestion."""
    unknown = [key for key in given if key not in accepted]
    if unknown:
        key = unknown[0]
        raise ValueError(
            f"{name} has unknown name {key!r}{suggest(key, accepted)}; "
            f"accepted: {', '.join(sorted(accepted))}"
        )


def check_name(name, value):
    """Return `value` if it is a non-empty str (a system name), else raise."""
    if not isinstance(value, str) or not value:
        raise TypeError(f"{name} must be a non-empty str, got {value!r}")
    return value


def check_times(name, value):
    """Return `value` as a 1-D float array of at least 2 finite, strictly increasing times."""
    try:
        times = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be an array of times [s], got {value!r}") from None
    if times.ndim != 1 or times.size < 2:
        raise ValueError(
            f"{name} must be a 1-D array of at least 2 times, got shape {times.shape}"
        )
    if not np.all(np.isfinite(times)):
        raise ValueError(f"{name} must hold finite times; it has NaN or inf")
    if not np.all(np.diff(times) > 0):
        i = int(np.argmax(np.diff(times) <= 0))
        raise ValueError(
            f"{name} must be strictly increasing; {name}[{i}] = {float(times[i])!r} "
            f">= {name}[{i + 1}] = {float(times[i + 1])!r}"
        )
    return times


def check_box(name, value, upper=1.0):
    """Return `value` as a float in ``[0, upper)`` (a box's relative half-width), or raise."""
    value = check_real(name, value, nonnegative=True)
    if not value < upper:
        raise ValueError(f"{name} must be in [0, {upper:g}), got {value!r}")
    return value


def check_count(name, value):
    """Return `value` as an int >= 1, or raise naming `name` (``bool`` is refused)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name} must be an int, got {value!r}")
    if value < 1:
        raise ValueError(f"{name} must be >= 1, got {value!r}")
    return int(value)
