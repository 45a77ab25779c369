"""The analysis' inputs as frozen, validated values: validated once, where the user gives them.

The public functions of :mod:`verification.stability` accept plain numbers and turn them into
these values at the edge (:func:`verification.stability.report.analyse` does it once for the
whole report); the computations inside trust them and check nothing again.
"""

from __future__ import annotations

from dataclasses import dataclass

from verification.stability.errors import (
    InvalidParameterError,
    check_delay,
    check_nonnegative,
    check_positive,
)

__all__ = ["DELAY_MAX", "GAIN_MAX", "MASS_MAX_KG", "PERIOD_MAX_S", "BiasGains", "Gains",
           "Sampling", "check_mass"]

GAIN_MAX = 1e12
"""Largest k_p [1/s²], k_v [1/s] and bias gain (k0 [m/s²], k1, k2 [1/m]) analysed: far
beyond any robot's, and small enough that the margins' formulas (k_v**4, k_p**2, k_p T**2,
k0 k1 k2) stay finite in floating point."""

PERIOD_MAX_S = 1e3
"""Largest control period analysed [s] (with :data:`GAIN_MAX`, ``k_p T**2`` stays finite)."""

DELAY_MAX = 100
"""Largest computation delay analysed [samples]: the sampled loop has ``d + 2`` states, and
the eigenvalues and the Schur-Cohn test of a larger one take minutes (d = 1000: 32 s for one
report on the development VM; d = 10 000 did not finish in 120 s, at 1.7 GB); 100 samples is
0.1 s at 1 kHz, far beyond a controller's computation delay."""

MASS_MAX_KG = 1e12
"""Largest task-space inertia of the stall forces [kg]: with :data:`GAIN_MAX`, the forces
(mass times accelerations up to ``k_v v_max + k0``) stay finite in floating point."""


def _at_most(name: str, value: float, bound: float, unit: str) -> float:
    if value > bound:
        raise InvalidParameterError(f"{name} = {value!r} [{unit}] should be at most {bound:g} "
                                    "(the range the analysis computes in floating point)")
    return value


def check_mass(value: float) -> float:
    """The task-space inertia of the stall forces, finite, >= 0 and at most :data:`MASS_MAX_KG`.

    Parameters
    ----------
    value : float
        Inertia along the path [kg].

    Returns
    -------
    float

    Raises
    ------
    InvalidParameterError
        A negative, non-finite or too large mass.

    Examples
    --------
    >>> check_mass(12.5)
    12.5
    """
    return _at_most("mass", check_nonnegative("mass", value, "kg"), MASS_MAX_KG, "kg")


@dataclass(frozen=True)
class Gains:
    """The PD gains of eq. 5 and eq. 6, each finite and >= 0.

    Parameters
    ----------
    k_p : float
        Position gain [1/s²], at most :data:`GAIN_MAX`.
    k_v : float
        Velocity gain [1/s], at most :data:`GAIN_MAX`.

    Raises
    ------
    InvalidParameterError
        A gain is negative, not finite, or above :data:`GAIN_MAX`.

    Examples
    --------
    >>> Gains(25, 10.0)
    Gains(k_p=25.0, k_v=10.0)
    """

    k_p: float
    k_v: float

    def __post_init__(self) -> None:
        k_p = _at_most("k_p", check_nonnegative("k_p", self.k_p, "1/s^2"), GAIN_MAX, "1/s^2")
        k_v = _at_most("k_v", check_nonnegative("k_v", self.k_v, "1/s"), GAIN_MAX, "1/s")
        object.__setattr__(self, "k_p", k_p)
        object.__setattr__(self, "k_v", k_v)


@dataclass(frozen=True)
class BiasGains:
    """The bias gains of eq. 7, each finite and >= 0.

    Parameters
    ----------
    k0 : float
        Bias size [m/s²], at most :data:`GAIN_MAX`.
    k1 : float
        Shape gain [-], at most :data:`GAIN_MAX`.
    k2 : float
        Length weight [1/m], at most :data:`GAIN_MAX`.

    Raises
    ------
    InvalidParameterError
        A gain is negative, not finite, or above :data:`GAIN_MAX`.

    Examples
    --------
    >>> BiasGains(0.1, 1.0, 10.0).k2
    10.0
    """

    k0: float
    k1: float
    k2: float

    def __post_init__(self) -> None:
        for name, unit in (("k0", "m/s^2"), ("k1", ""), ("k2", "1/m")):
            value = _at_most(name, check_nonnegative(name, getattr(self, name), unit), GAIN_MAX,
                             unit or "-")
            object.__setattr__(self, name, value)


@dataclass(frozen=True)
class Sampling:
    """How the law runs: the control period and the computation delay.

    Parameters
    ----------
    period_s : float
        Control period T [s], > 0 and at most :data:`PERIOD_MAX_S`.
    delay : int
        Computation delay d [samples], an integer >= 0 and at most :data:`DELAY_MAX`.

    Raises
    ------
    InvalidParameterError
        A non-positive period, or a delay that is not a non-negative integer or is above
        :data:`DELAY_MAX`.

    Examples
    --------
    >>> Sampling(0.001, 1)
    Sampling(period_s=0.001, delay=1)
    """

    period_s: float
    delay: int

    def __post_init__(self) -> None:
        period = _at_most("period", check_positive("period", self.period_s, "s"), PERIOD_MAX_S, "s")
        object.__setattr__(self, "period_s", period)
        delay = check_delay(self.delay)
        if delay > DELAY_MAX:
            raise InvalidParameterError(
                f"delay {delay} samples should be at most {DELAY_MAX} (the sampled loop has "
                "d + 2 states; a larger one is not analysed)")
        object.__setattr__(self, "delay", delay)
