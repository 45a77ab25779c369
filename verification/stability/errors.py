"""The exception tree of :mod:`verification.stability`: one root, leaves subclassing builtins."""

from __future__ import annotations

import functools

import trajgen.validation as _validation
from verification.errors import VerificationError


class StabilityError(VerificationError):
    """Root of every error :mod:`verification.stability` raises on purpose."""


class InvalidParameterError(StabilityError, ValueError):
    """A gain, period, delay or limit breaks its rule (negative, non-finite, non-integer).

    The message names the quantity, the value and the rule broken.
    """


class GainSelectionError(StabilityError, ValueError):
    """No gains meet the margins asked for with the given limits, period and delay."""


# The scalar validators live in trajgen.validation (one home for every package); these are
# they, raising this package's InvalidParameterError.
check_nonnegative = functools.partial(_validation.check_nonnegative, error=InvalidParameterError)
"""``check_nonnegative(name, value, unit="")``: ``value`` as a float if finite and >= 0."""

check_positive = functools.partial(_validation.check_positive, error=InvalidParameterError)
"""``check_positive(name, value, unit="")``: ``value`` as a float if finite and > 0."""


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
