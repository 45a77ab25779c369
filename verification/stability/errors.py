"""The exception tree of :mod:`verification.stability`: one root, leaves subclassing builtins."""

from __future__ import annotations

from verification.errors import VerificationError


class StabilityError(VerificationError):
    """Root of every error :mod:`verification.stability` raises on purpose."""


class InvalidParameterError(StabilityError, ValueError):
    """A gain, period, delay or limit breaks its rule (negative, non-finite, non-integer).

    The message names the quantity, the value and the rule broken.
    """


class GainSelectionError(StabilityError, ValueError):
    """No gains meet the margins asked for with the given limits, period and delay."""


def check_nonnegative(name: str, value: float, unit: str = "") -> float:
    """Return ``value`` as a float, or raise if it is negative or not finite.

    Parameters
    ----------
    name : str
        The quantity's name, for the message.
    value : float
        The value to check.
    unit : str, optional
        Its unit, for the message.

    Returns
    -------
    float
        ``value``.

    Raises
    ------
    InvalidParameterError
        If ``value`` is not a finite real number >= 0.

    Examples
    --------
    >>> check_nonnegative("k_p", 4.0)
    4.0
    """
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise InvalidParameterError(f"{name} {value!r} should be a real number") from None
    suffix = f" {unit}" if unit else ""
    if not number == number or number in (float("inf"), float("-inf")):
        raise InvalidParameterError(f"{name} {value!r}{suffix} should be finite")
    if number < 0.0:
        raise InvalidParameterError(
            f"{name} {value!r}{suffix} should be larger than or equal to zero"
        )
    return number


def check_positive(name: str, value: float, unit: str = "") -> float:
    """Return ``value`` as a float, or raise if it is not finite and strictly positive.

    Parameters
    ----------
    name : str
        The quantity's name, for the message.
    value : float
        The value to check.
    unit : str, optional
        Its unit, for the message.

    Returns
    -------
    float
        ``value``.

    Raises
    ------
    InvalidParameterError
        If ``value`` is not a finite real number > 0.

    Examples
    --------
    >>> check_positive("period_s", 0.001)
    0.001
    """
    number = float(value) if isinstance(value, int | float) else value
    if isinstance(number, float) and number == number and number <= 0.0:
        suffix = f" {unit}" if unit else ""
        raise InvalidParameterError(f"{name} {value!r}{suffix} should be larger than zero")
    return check_nonnegative(name, value, unit)


def check_delay(value: int) -> int:
    """Return the computation delay as an int, or raise if it is not a non-negative integer.

    Parameters
    ----------
    value : int
        Delay in samples.

    Returns
    -------
    int
        ``value``.

    Raises
    ------
    InvalidParameterError
        If ``value`` is negative or not an integer (``1.5``, ``"2"``, ``True``).

    Examples
    --------
    >>> check_delay(2)
    2
    """
    is_integer = isinstance(value, int) and not isinstance(value, bool)
    if not is_integer:
        is_integer = hasattr(value, "__index__") and not isinstance(value, bool)
    if not is_integer:
        raise InvalidParameterError(
            f"delay {value!r} samples should be a non-negative integer number of samples"
        )
    delay = int(value)
    if delay < 0:
        raise InvalidParameterError(
            f"delay {value!r} samples should be larger than or equal to zero"
        )
    return delay
