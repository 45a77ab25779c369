"""Continuous-time analysis of the time-based PD law (eq. 5) on a double integrator.

After feed-forward and feedback linearisation each task-space axis is ``x'' = u``. With eq. 5
the tracking error ``e = X_d - X`` obeys ``e'' + k_v e' + k_p e = 0``; the loop broken at the
plant input is ``L(s) = (k_v s + k_p) / s**2``.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Any

import control
import numpy as np
import scipy.optimize

from trajgen.serialise import json_number
from verification.stability._json import json_poles
from verification.stability.inputs import Gains
from verification.stability.status import Stability

__all__ = ["ContinuousAnalysis", "analyse_continuous", "closed_loop_poles", "loop_transfer"]


@dataclass(frozen=True)
class ContinuousAnalysis:
    """Verdict and numbers for eq. 5 in continuous time.

    Attributes
    ----------
    status : Stability
        ``"stable"`` (both poles in the open left half-plane), ``"marginal"`` (a pole on the
        imaginary axis, none in the right half-plane) or ``"unstable"``.
    poles : tuple of complex
        Roots of ``s**2 + k_v s + k_p`` [1/s].
    natural_frequency_rad_s : float
        ``sqrt(k_p)`` [rad/s].
    damping : float
        ``k_v / (2 sqrt(k_p))`` [-]; ``inf`` when ``k_p = 0``.
    rise_time_s, settling_time_s : float
        Step metrics of the reference-to-position response ``(k_v s + k_p)/(s**2 + k_v s + k_p)``
        [s] (10-90 % rise, 2 % settling), from its modal solution; ``nan`` unless stable.
    overshoot_percent : float
        Step overshoot [%]; ``nan`` unless stable.
    gain_margin : float
        Classical gain margin of ``L(s)`` [-]; ``inf`` (the phase never reaches -180 deg).
    phase_margin_deg : float
        Phase margin of ``L(s)`` [deg].
    crossover_rad_s : float
        Gain crossover frequency, where ``|L| = 1`` [rad/s].
    """

    status: Stability
    poles: tuple[complex, ...]
    natural_frequency_rad_s: float
    damping: float
    rise_time_s: float
    settling_time_s: float
    overshoot_percent: float
    gain_margin: float
    phase_margin_deg: float
    crossover_rad_s: float

    @property
    def is_stable(self) -> bool:
        """True when both closed-loop poles lie in the open left half-plane."""
        return self.status is Stability.STABLE

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data (the ``continuous`` part of ``eventplan stability --json``).

        Returns
        -------
        dict
            ``poles`` as ``[re, im]``, ``stable``, ``status``, ``damping``,
            ``natural_frequency`` [rad/s], ``rise_time``, ``settling_time`` [s],
            ``overshoot_percent``, ``gain_margin``, ``phase_margin_deg``; inf as ``"inf"``,
            undefined as ``null``.
        """
        num = json_number
        return {
            "poles": json_poles(self.poles),
            "stable": self.is_stable,
            "status": str(self.status),
            "damping": num(self.damping),
            "natural_frequency": num(self.natural_frequency_rad_s),
            "rise_time": num(self.rise_time_s),
            "settling_time": num(self.settling_time_s),
            "overshoot_percent": num(self.overshoot_percent),
            "gain_margin": num(self.gain_margin),
            "phase_margin_deg": num(self.phase_margin_deg),
        }


def closed_loop_poles(k_p: float, k_v: float) -> np.ndarray:
    """Poles of the eq. 5 error dynamics, roots of ``s**2 + k_v s + k_p``.

    Parameters
    ----------
    k_p : float
        Position gain [1/s²], >= 0.
    k_v : float
        Velocity gain [1/s], >= 0.

    Returns
    -------
    np.ndarray, shape (2,), complex, 1/s

    Raises
    ------
    InvalidParameterError
        If a gain is negative or not finite.

    Examples
    --------
    >>> sorted(float(p) for p in closed_loop_poles(4.0, 5.0).real)
    [-4.0, -1.0]
    """
    return _poles(Gains(k_p, k_v))


def _poles(gains: Gains) -> np.ndarray:
    poles = np.roots([1.0, gains.k_v, gains.k_p]).astype(complex)
    # Widely separated real poles: the small one loses its digits (it may even round to 0);
    # it is k_p / (the large one), by Vieta's product. Ordinary gains never take this branch.
    if poles.size == 2 and gains.k_p > 0.0 and not np.any(poles.imag):
        big = int(np.argmax(np.abs(poles)))
        if abs(poles[1 - big]) < 1e-6 * abs(poles[big]):
            poles[1 - big] = gains.k_p / poles[big]
    return poles


def loop_transfer(k_p: float, k_v: float) -> control.TransferFunction:
    """The loop ``L(s) = (k_v s + k_p) / s**2`` broken at the plant input (eq. 5).

    Parameters
    ----------
    k_p : float
        Position gain [1/s²].
    k_v : float
        Velocity gain [1/s].

    Returns
    -------
    control.TransferFunction

    Examples
    --------
    >>> loop_transfer(1.0, 2.0).num[0][0].tolist()
    [2.0, 1.0]
    """
    return _loop_transfer(Gains(k_p, k_v))


def _loop_transfer(gains: Gains) -> control.TransferFunction:
    return control.tf([gains.k_v, gains.k_p], [1.0, 0.0, 0.0])


def _crossover(k_p: float, k_v: float) -> float:
    # |L(jw)| = 1  <=>  w**4 - k_v**2 w**2 - k_p**2 = 0, a quadratic in w**2.
    w2 = 0.5 * (k_v**2 + math.sqrt(k_v**4 + 4.0 * k_p**2))
    return math.sqrt(w2)


def _tracking_error(t: np.ndarray, k_v: float, poles: np.ndarray) -> np.ndarray:
    # Step error e = 1 - y, E(s) = s / (s**2 + k_v s + k_p): e(0) = 1, e'(0) = -k_v.
    p1, p2 = complex(poles[0]), complex(poles[1])
    if abs(p1 - p2) <= 1e-7 * max(abs(p1), abs(p2)):
        p = 0.5 * (p1 + p2)
        return np.real((1.0 + (-k_v - p) * t) * np.exp(p * t))
    c2 = (-k_v - p1) / (p2 - p1)
    return np.real((1.0 - c2) * np.exp(p1 * t) + c2 * np.exp(p2 * t))


def _step_metrics(k_p: float, k_v: float, poles: np.ndarray) -> tuple[float, float, float]:
    """10-90 % rise time [s], 2 % settling time [s] and overshoot [%] of the position step.

    Evaluated from the modal solution on a grid that resolves both the fastest and the
    slowest pole (so it holds for widely separated poles, where a uniform grid would not).
    """
    rates = np.abs(poles.real)
    fast, slow = float(np.max(np.abs(poles))), float(np.min(rates))
    if not (slow > 0.0 and math.isfinite(12.0 / slow) and math.isfinite(12.0 / fast)):
        # rates beyond floating point (gains near 1e-300): the metrics are not defined here
        return math.nan, math.nan, math.nan
    t_end = 12.0 / slow
    t = np.unique(np.concatenate([np.linspace(0.0, 12.0 / fast, 20001),
                                  np.linspace(0.0, t_end, 20001)]))  # fmt: skip
    y = 1.0 - _tracking_error(t, k_v, poles)

    def first_crossing(level: float) -> float:
        i = int(np.argmax(y >= level))
        return float(np.interp(level, y[i - 1 : i + 1], t[i - 1 : i + 1]))

    rise = first_crossing(0.9) - first_crossing(0.1)
    outside = np.flatnonzero(np.abs(y - 1.0) > 0.02)
    settling = 0.0
    if outside.size:
        i = int(outside[-1])
        f = lambda s: abs(1.0 - _tracking_error(np.array([s]), k_v, poles)[0] - 1.0) - 0.02  # noqa: E731
        settling = float(scipy.optimize.brentq(f, t[i], t[i + 1])) if i + 1 < t.size else t[i]
    overshoot = max(0.0, 100.0 * (float(np.max(y)) - 1.0))
    return rise, settling, overshoot


def analyse_continuous(k_p: float, k_v: float) -> ContinuousAnalysis:
    """Poles, damping, step metrics and margins of eq. 5 in continuous time.

    Parameters
    ----------
    k_p : float
        Position gain [1/s²], >= 0.
    k_v : float
        Velocity gain [1/s], >= 0.

    Returns
    -------
    ContinuousAnalysis

    Raises
    ------
    InvalidParameterError
        If a gain is negative or not finite.

    Examples
    --------
    >>> result = analyse_continuous(100.0, 20.0)
    >>> str(result.status), round(result.damping, 3), round(result.natural_frequency_rad_s, 3)
    ('stable', 1.0, 10.0)
    """
    return _analyse_continuous(Gains(k_p, k_v))


def _analyse_continuous(gains: Gains) -> ContinuousAnalysis:
    """:func:`analyse_continuous` for validated gains."""
    poles = _poles(gains)
    k_p, k_v = gains.k_p, gains.k_v
    max_real = float(np.max(poles.real))
    # Stable iff k_p > 0 and k_v > 0 (Routh on s**2 + k_v s + k_p); test the coefficients,
    # not the rounded roots, so the verdict on the boundary is exact.
    if k_p > 0.0 and k_v > 0.0:
        status = Stability.STABLE
    elif max_real > 1e-12 * max(1.0, k_v):
        status = Stability.UNSTABLE
    else:
        status = Stability.MARGINAL
    omega_n = math.sqrt(k_p)
    damping = k_v / (2.0 * omega_n) if omega_n > 0.0 else math.inf
    rise = settling = overshoot = math.nan
    if status is Stability.STABLE:
        rise, settling, overshoot = _step_metrics(k_p, k_v, poles)
    phase_margin = math.nan
    crossover = math.nan
    if k_p > 0.0 or k_v > 0.0:
        crossover = _crossover(k_p, k_v)
        # arg L(jw) = -180 deg + atan2(k_v w, k_p)
        # arg L(jw) = -180 deg + atan2(k_v w, k_p); python-control gives the reported value,
        # the closed form stands in where it returns no crossover (tests compare the two).
        phase_margin = math.degrees(math.atan2(k_v * crossover, k_p))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            _, pm_control, *_ = control.stability_margins(_loop_transfer(gains))
        if np.isfinite(pm_control):
            phase_margin = float(pm_control)
    return ContinuousAnalysis(
        status=status,
        poles=tuple(complex(p) for p in poles),
        natural_frequency_rad_s=omega_n,
        damping=damping,
        rise_time_s=float(rise),
        settling_time_s=float(settling),
        overshoot_percent=float(overshoot),
        gain_margin=math.inf,
        phase_margin_deg=phase_margin,
        crossover_rad_s=crossover,
    )
