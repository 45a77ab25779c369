"""The one home of the scalar validators: positive, non-negative and finite numbers.

Every package validates user values at its edge with these functions, passing the exception
class it raises (``trajgen.errors.LimitError``, ``verification.stability.errors.
InvalidParameterError``, ...); the message names the quantity, its value, its unit and the
rule broken, the same way everywhere::

    maximum acceleration a_max = -1.0 [m/s^2] should be a finite number larger than zero
"""

from __future__ import annotations

import math

from trajgen.errors import LimitError

__all__ = ["check_finite", "check_nonnegative", "check_positive"]

_INF = math.inf


def _number(name: str, value: object, unit: str, error: type[Exception]) -> float:
    if isinstance(value, bool):
        raise error(f"{name} = {value!r}{_unit(unit)} should be a finite number")
    try:
        return float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise error(f"{name} = {value!r}{_unit(unit)} should be a finite number") from None


def _unit(unit: str) -> str:
    return f" [{unit}]" if unit else ""


def check_finite(name: str, value: object, unit: str = "",
                 error: type[Exception] = LimitError) -> float:
    """Return ``value`` as a float, or raise ``error`` if it is not a finite number.

    Parameters
    ----------
    name : str
        The quantity, as the message names it (``"path start s0"``).
    value : object
        The value to check (a number, or anything ``float()`` accepts).
    unit : str, optional
        Its unit, for the message (``"m/s^2"``).
    error : type of Exception, optional
        What to raise; it is called with the message.

    Returns
    -------
    float
        ``value`` as a float.

    Raises
    ------
    error
        ``value`` is not a number, NaN or infinite.

    Examples
    --------
    >>> check_finite("path start s0", -2, "m")
    -2.0
    """
    number = _number(name, value, unit, error)
    if not math.isfinite(number):
        raise error(f"{name} = {number!r}{_unit(unit)} should be a finite number")
    return number


def check_positive(name: str, value: object, unit: str = "",
                   error: type[Exception] = LimitError) -> float:
    """Return ``value`` as a float, or raise ``error`` unless it is finite and > 0.

    Parameters
    ----------
    name : str
        The quantity, as the message names it.
    value : object
        The value to check.
    unit : str, optional
        Its unit, for the message.
    error : type of Exception, optional
        What to raise.

    Returns
    -------
    float
        ``value`` as a float.

    Raises
    ------
    error
        ``value`` is not a finite number larger than zero.

    Examples
    --------
    >>> check_positive("maximum velocity v_max", 2, "m/s")
    2.0
    >>> check_positive("maximum velocity v_max", 0.0, "m/s")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    trajgen.errors.LimitError: maximum velocity v_max = 0.0 [m/s] should be a finite number ...
    """
    if type(value) is float and 0.0 < value < _INF:  # the fast path of a planner
        return value
    number = _number(name, value, unit, error)
    if not (number > 0.0 and math.isfinite(number)):
        raise error(f"{name} = {number!r}{_unit(unit)} should be a finite number larger than zero")
    return number


def check_nonnegative(name: str, value: object, unit: str = "",
                      error: type[Exception] = LimitError) -> float:
    """Return ``value`` as a float, or raise ``error`` unless it is finite and >= 0.

    Parameters
    ----------
    name : str
        The quantity, as the message names it.
    value : object
        The value to check.
    unit : str, optional
        Its unit, for the message.
    error : type of Exception, optional
        What to raise.

    Returns
    -------
    float
        ``value`` as a float.

    Raises
    ------
    error
        ``value`` is not a finite number larger than or equal to zero.

    Examples
    --------
    >>> check_nonnegative("k_p", 0, "1/s^2")
    0.0
    """
    if type(value) is float and 0.0 <= value < _INF:
        return value
    number = _number(name, value, unit, error)
    if not (number >= 0.0 and math.isfinite(number)):
        raise error(f"{name} = {number!r}{_unit(unit)} should be a finite number larger than "
                    "or equal to zero")
    return number
