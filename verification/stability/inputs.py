"""The analysis' inputs as frozen, validated values: validated once, where the user gives them.

The public functions of :mod:`verification.stability` accept plain numbers and turn them into
these values at the edge (:func:`verification.stability.report.analyse` does it once for the
whole report); the computations inside trust them and check nothing again.
"""

from __future__ import annotations

from dataclasses import dataclass

from verification.stability.errors import check_delay, check_nonnegative, check_positive

__all__ = ["BiasGains", "Gains", "Sampling"]


@dataclass(frozen=True)
class Gains:
    """The PD gains of eq. 5 and eq. 6, each finite and >= 0.

    Parameters
    ----------
    k_p : float
        Position gain [1/s²].
    k_v : float
        Velocity gain [1/s].

    Raises
    ------
    InvalidParameterError
        A gain is negative or not finite.

    Examples
    --------
    >>> Gains(25, 10.0)
    Gains(k_p=25.0, k_v=10.0)
    """

    k_p: float
    k_v: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "k_p", check_nonnegative("k_p", self.k_p, "1/s^2"))
        object.__setattr__(self, "k_v", check_nonnegative("k_v", self.k_v, "1/s"))


@dataclass(frozen=True)
class BiasGains:
    """The bias gains of eq. 7, each finite and >= 0.

    Parameters
    ----------
    k0 : float
        Bias size [m/s²].
    k1 : float
        Shape gain [-].
    k2 : float
        Length weight [1/m].

    Raises
    ------
    InvalidParameterError
        A gain is negative or not finite.

    Examples
    --------
    >>> BiasGains(0.1, 1.0, 10.0).k2
    10.0
    """

    k0: float
    k1: float
    k2: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "k0", check_nonnegative("k0", self.k0, "m/s^2"))
        object.__setattr__(self, "k1", check_nonnegative("k1", self.k1))
        object.__setattr__(self, "k2", check_nonnegative("k2", self.k2, "1/m"))


@dataclass(frozen=True)
class Sampling:
    """How the law runs: the control period and the computation delay.

    Parameters
    ----------
    period_s : float
        Control period T [s], finite and > 0.
    delay : int
        Computation delay d [samples], an integer >= 0.

    Raises
    ------
    InvalidParameterError
        A non-positive period or a delay that is not a non-negative integer.

    Examples
    --------
    >>> Sampling(0.001, 1)
    Sampling(period_s=0.001, delay=1)
    """

    period_s: float
    delay: int

    def __post_init__(self) -> None:
        object.__setattr__(self, "period_s", check_positive("period", self.period_s, "s"))
        object.__setattr__(self, "delay", check_delay(self.delay))
