"""Eq. 5 as it really runs: sampled at period T, zero-order hold, a delay of d samples.

A measurement taken at step k sets the command held over ``[(k+d)T, (k+d+1)T)``. Per axis the
plant is the double integrator discretised exactly under the hold,
``x[k+1] = Phi x[k] + Gamma u[k]`` with ``Phi = [[1, T], [0, 1]]``, ``Gamma = [T**2/2, T]``,
and ``u[k] = -(k_p x[k-d] + k_v v[k-d])`` for the error state. Everything depends on the gains
only through the dimensionless ``alpha = k_p T**2`` and ``beta = k_v T``; the closed-loop
characteristic polynomial is

    p(z) = z**d (z - 1)**2 + alpha (z + 1) / 2 + beta (z - 1).

The stable region is computed two independent ways that the tests compare: the eigenvalues of
the closed-loop matrix (:func:`closed_loop_matrix`) and a symbolic Schur-Cohn/Jury test on
``p(z)`` (:func:`jury_conditions`).
"""

from __future__ import annotations

import functools
import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import control
import numpy as np
import scipy.optimize
import sympy as sp

from trajgen.serialise import json_number
from verification.stability._json import json_poles
from verification.stability.errors import check_delay
from verification.stability.inputs import Gains, Sampling
from verification.stability.status import Stability

__all__ = [
    "SampledAnalysis",
    "analyse_sampled",
    "characteristic_polynomial",
    "closed_loop_matrix",
    "discrete_poles",
    "gain_interval",
    "is_stable_eigen",
    "is_stable_jury",
    "is_stable_schur_cohn",
    "jury_conditions",
    "loop_transfer",
    "stability_boundary",
]

_ALPHA, _BETA, _Z = sp.symbols("alpha beta z", real=True)


def _checked(k_p: float, k_v: float, period_s: float, delay: int) -> tuple[Gains, Sampling]:
    """The edge: plain numbers to validated values (each public function calls it once)."""
    return Gains(k_p, k_v), Sampling(period_s, delay)


def _alpha_beta(gains: Gains, sampling: Sampling) -> tuple[float, float]:
    """The dimensionless gains ``alpha = k_p T**2`` and ``beta = k_v T``."""
    return gains.k_p * sampling.period_s**2, gains.k_v * sampling.period_s


def closed_loop_matrix(k_p: float, k_v: float, period_s: float, delay: int) -> np.ndarray:
    """The sampled closed loop ``z[k+1] = A_cl z[k]`` of eq. 5 with hold and delay.

    The state is ``[x, v, c[k-1], ..., c[k-d]]``: position and velocity errors, then the
    commands already computed and not yet applied (``c[j] = -(k_p x[j] + k_v v[j])``).

    Parameters
    ----------
    k_p : float
        Position gain [1/s²], >= 0.
    k_v : float
        Velocity gain [1/s], >= 0.
    period_s : float
        Sampling period T [s], > 0.
    delay : int
        Computation delay d [samples], >= 0.

    Returns
    -------
    np.ndarray, shape (2 + d, 2 + d)

    Raises
    ------
    InvalidParameterError
        On a negative gain, a non-positive period or a non-integer delay.

    Examples
    --------
    >>> closed_loop_matrix(0.0, 0.0, 0.1, 1).shape
    (3, 3)
    """
    return _matrix(*_checked(k_p, k_v, period_s, delay))


def _matrix(gains: Gains, sampling: Sampling) -> np.ndarray:
    k_p, k_v, period_s, delay = gains.k_p, gains.k_v, sampling.period_s, sampling.delay
    phi = np.array([[1.0, period_s], [0.0, 1.0]])
    gamma = np.array([0.5 * period_s**2, period_s])
    gain = np.array([k_p, k_v])
    n = 2 + delay
    a_cl = np.zeros((n, n))
    a_cl[:2, :2] = phi
    if delay == 0:
        a_cl[:2, :2] -= np.outer(gamma, gain)
        return a_cl
    a_cl[:2, n - 1] = gamma  # u[k] = c[k-d], the oldest command in the buffer
    a_cl[2, :2] = -gain  # c[k] enters the buffer
    for i in range(3, n):
        a_cl[i, i - 1] = 1.0  # the buffer shifts by one sample
    return a_cl


def discrete_poles(k_p: float, k_v: float, period_s: float, delay: int) -> np.ndarray:
    """Closed-loop poles: the eigenvalues of :func:`closed_loop_matrix`.

    Parameters
    ----------
    k_p, k_v : float
        Gains [1/s², 1/s], >= 0.
    period_s : float
        Sampling period [s], > 0.
    delay : int
        Computation delay [samples], >= 0.

    Returns
    -------
    np.ndarray, shape (2 + d,), complex, dimensionless (z-plane)

    Examples
    --------
    >>> bool(np.max(np.abs(discrete_poles(100.0, 20.0, 0.001, 1))) < 1)
    True
    """
    return _discrete_poles(*_checked(k_p, k_v, period_s, delay))


def _discrete_poles(gains: Gains, sampling: Sampling) -> np.ndarray:
    return np.linalg.eigvals(_matrix(gains, sampling)).astype(complex)


def characteristic_polynomial(k_p: float, k_v: float, period_s: float, delay: int) -> np.ndarray:
    """Coefficients of ``p(z) = z**d (z-1)**2 + alpha (z+1)/2 + beta (z-1)``, highest first.

    Parameters
    ----------
    k_p, k_v : float
        Gains [1/s², 1/s], >= 0.
    period_s : float
        Sampling period [s], > 0.
    delay : int
        Computation delay [samples], >= 0.

    Returns
    -------
    np.ndarray, shape (3 + d,)

    Examples
    --------
    >>> characteristic_polynomial(2.0, 1.0, 1.0, 0).tolist()
    [1.0, 0.0, 1.0]
    """
    gains, sampling = _checked(k_p, k_v, period_s, delay)
    alpha, beta = _alpha_beta(gains, sampling)
    coeffs = np.zeros(sampling.delay + 3)
    coeffs[:3] = [1.0, -2.0, 1.0]
    coeffs[-2] += 0.5 * alpha + beta
    coeffs[-1] += 0.5 * alpha - beta
    return coeffs


def is_stable_eigen(k_p: float, k_v: float, period_s: float, delay: int) -> bool:
    """True when every closed-loop eigenvalue lies strictly inside the unit circle.

    Parameters
    ----------
    k_p, k_v : float
        Gains [1/s², 1/s], >= 0.
    period_s : float
        Sampling period [s], > 0.
    delay : int
        Computation delay [samples], >= 0.

    Returns
    -------
    bool

    Examples
    --------
    >>> is_stable_eigen(100.0, 20.0, 0.001, 1), is_stable_eigen(100.0, 20.0, 0.2, 1)
    (True, False)
    """
    return _stable_eigen(*_checked(k_p, k_v, period_s, delay))


def _stable_eigen(gains: Gains, sampling: Sampling) -> bool:
    return bool(np.max(np.abs(_discrete_poles(gains, sampling))) < 1.0)


@functools.lru_cache(maxsize=16)
def _jury_symbolic(delay: int) -> tuple[sp.Expr, ...]:
    # Schur-Cohn recursion: p of degree m (coefficients c_0..c_m) is Schur stable iff
    # |c_0| < |c_m| and p1(z) = (c_m p(z) - c_0 z**m p(1/z)) / z is. Each step's polynomial
    # is divided by the gcd of its coefficients; that scales the next condition by a square
    # and leaves the roots alone, and keeps the degrees in (alpha, beta) low.
    expr = _Z**delay * (_Z - 1) ** 2 + _ALPHA * (_Z + 1) / 2 + _BETA * (_Z - 1)
    poly = sp.Poly(sp.expand(expr), _Z)
    conditions: list[sp.Expr] = []
    while poly.degree() > 0:
        coeffs = poly.all_coeffs()  # c_m .. c_0
        c_m, c_0 = coeffs[0], coeffs[-1]
        conditions.append(sp.factor(c_m**2 - c_0**2))
        reflected = sp.Poly(list(reversed(coeffs)), _Z)
        reduced = sp.expand(c_m * poly.as_expr() - c_0 * reflected.as_expr())
        reduced_poly = sp.Poly(sp.cancel(reduced / _Z), _Z)
        common = sp.gcd_list(reduced_poly.all_coeffs())
        if common not in (0, sp.S.Zero):
            reduced_poly = sp.Poly(sp.expand(sp.cancel(reduced_poly.as_expr() / common)), _Z)
        poly = reduced_poly
    return tuple(conditions)


def jury_conditions(delay: int) -> tuple[sp.Expr, ...]:
    """Symbolic Schur-Cohn (Jury) conditions for the sampled eq. 5 loop with ``d`` delays.

    ``p(z)`` is Schur stable (all roots in the open unit disc) iff every returned expression
    in ``alpha = k_p T**2`` and ``beta = k_v T`` is strictly positive. Computed once per delay
    and cached; d = 4 takes about 2 s.

    Parameters
    ----------
    delay : int
        Computation delay d [samples], >= 0.

    Returns
    -------
    tuple of sympy.Expr
        ``d + 2`` polynomials in the symbols ``alpha`` and ``beta``.

    Raises
    ------
    InvalidParameterError
        If ``delay`` is not a non-negative integer.

    Examples
    --------
    >>> [str(c) for c in jury_conditions(0)]
    ['-(alpha - 2*beta)*(alpha - 2*beta + 4)/4', '-alpha*(beta - 2)/2']
    """
    return _jury_symbolic(check_delay(delay))


@functools.lru_cache(maxsize=16)
def _jury_numeric(delay: int) -> tuple[Callable[[float, float], float], ...]:
    return tuple(sp.lambdify((_ALPHA, _BETA), c, "math") for c in _jury_symbolic(delay))


def is_stable_jury(k_p: float, k_v: float, period_s: float, delay: int) -> bool:
    """True when the symbolic Schur-Cohn conditions of :func:`jury_conditions` all hold.

    Parameters
    ----------
    k_p, k_v : float
        Gains [1/s², 1/s], >= 0.
    period_s : float
        Sampling period [s], > 0.
    delay : int
        Computation delay [samples], >= 0.

    Returns
    -------
    bool

    Examples
    --------
    >>> is_stable_jury(100.0, 20.0, 0.001, 1), is_stable_jury(100.0, 20.0, 0.2, 1)
    (True, False)
    """
    return _stable_jury(*_checked(k_p, k_v, period_s, delay))


def _stable_jury(gains: Gains, sampling: Sampling) -> bool:
    alpha, beta = _alpha_beta(gains, sampling)
    return all(f(alpha, beta) > 0.0 for f in _jury_numeric(sampling.delay))


JURY_SYMBOLIC_MAX_DELAY = 3
"""Largest delay for which :func:`analyse_sampled` evaluates the symbolic Schur-Cohn
conditions (built in sympy in under a second); beyond, the same recursion runs on the numeric
coefficients (:func:`is_stable_schur_cohn`), so that any delay answers at once."""


def is_stable_schur_cohn(k_p: float, k_v: float, period_s: float, delay: int) -> bool:
    """The Schur-Cohn recursion of :func:`jury_conditions`, on the numeric coefficients.

    ``p`` of degree m (``c_m .. c_0``) is Schur stable iff ``|c_0| < |c_m|`` and
    ``(c_m p(z) - c_0 z**m p(1/z)) / z`` is. O(d**2) operations, so fast for any delay; an
    independent check of the eigenvalue verdict, like the symbolic conditions.

    Parameters
    ----------
    k_p, k_v : float
        Gains [1/s², 1/s], >= 0.
    period_s : float
        Sampling period [s], > 0.
    delay : int
        Computation delay [samples], >= 0.

    Returns
    -------
    bool

    Examples
    --------
    >>> is_stable_schur_cohn(100.0, 20.0, 0.001, 1), is_stable_schur_cohn(100.0, 20.0, 0.2, 1)
    (True, False)
    >>> is_stable_schur_cohn(25.0, 10.0, 0.001, 50)
    True
    """
    return _stable_schur_cohn(*_checked(k_p, k_v, period_s, delay))


def _stable_schur_cohn(gains: Gains, sampling: Sampling) -> bool:
    alpha, beta = _alpha_beta(gains, sampling)
    coeffs = np.zeros(sampling.delay + 3)    # c_m .. c_0 of p(z)
    coeffs[:3] = [1.0, -2.0, 1.0]
    coeffs[-2] += 0.5 * alpha + beta
    coeffs[-1] += 0.5 * alpha - beta
    while coeffs.size > 1:
        c_m, c_0 = coeffs[0], coeffs[-1]
        if not c_m * c_m - c_0 * c_0 > 0.0:
            return False
        coeffs = (c_m * coeffs - c_0 * coeffs[::-1])[:-1]
        coeffs /= np.max(np.abs(coeffs))   # the roots do not change; the scale stays 1
    return True


def loop_transfer(k_p: float, k_v: float, period_s: float, delay: int) -> control.TransferFunction:
    """The sampled loop broken at the plant input, as a python-control discrete system.

    ``L(z) = z**-d (alpha (z+1)/2 + beta (z-1)) / (z-1)**2``, sample time ``period_s``.

    Parameters
    ----------
    k_p, k_v : float
        Gains [1/s², 1/s], >= 0.
    period_s : float
        Sampling period [s], > 0.
    delay : int
        Computation delay [samples], >= 0.

    Returns
    -------
    control.TransferFunction

    Examples
    --------
    >>> loop_transfer(1.0, 1.0, 0.1, 1).dt
    0.1
    """
    return _loop_transfer(*_checked(k_p, k_v, period_s, delay))


def _loop_transfer(gains: Gains, sampling: Sampling) -> control.TransferFunction:
    alpha, beta = _alpha_beta(gains, sampling)
    delay, period_s = sampling.delay, sampling.period_s
    den = np.polymul([1.0, -2.0, 1.0], np.r_[1.0, np.zeros(delay)])
    return control.tf([0.5 * alpha + beta, 0.5 * alpha - beta], den, period_s)


def _unit_circle_gains(alpha: float, beta: float, delay: int, n_grid: int = 4001) -> list[float]:
    # Loop gain factors K > 0 for which p_K(z) = z**d (z-1)**2 + K n(z) has a root on |z| = 1:
    # K(theta) = -z**d (z-1)**2 / n(z) must be real and positive there.
    def k_of(theta: float) -> complex:
        z = complex(math.cos(theta), math.sin(theta))
        n = alpha * (z + 1) / 2 + beta * (z - 1)
        return -(z**delay) * (z - 1) ** 2 / n if n != 0 else complex(math.inf, 0.0)

    thetas = np.linspace(1e-9, math.pi, n_grid)
    imag = np.array([k_of(t).imag for t in thetas])
    gains: list[float] = []
    for i in range(len(thetas) - 1):
        if imag[i] == 0.0 or imag[i] * imag[i + 1] < 0.0:
            root = (
                thetas[i]
                if imag[i] == 0.0
                else scipy.optimize.brentq(lambda t: k_of(t).imag, thetas[i], thetas[i + 1])
            )
            k = k_of(root)
            if np.isfinite(k.real) and k.real > 0.0 and abs(k.imag) < 1e-6 * max(1, abs(k)):
                gains.append(float(k.real))
    k_pi = k_of(math.pi)  # z = -1: exactly real
    if np.isfinite(k_pi.real) and k_pi.real > 0.0:
        gains.append(float(k_pi.real))
    return sorted(gains)


def gain_interval(k_p: float, k_v: float, period_s: float, delay: int) -> tuple[float, float]:
    """The interval of loop-gain factors ``K`` around 1 for which the sampled loop is stable.

    Scaling both gains by ``K`` is what an inertia mismatch does: with the model inertia
    ``M_hat`` and the real one ``M = m M_hat``, computed torque gives ``x'' = u / m``, so
    ``K = 1/m``. The loop stays stable for ``m`` in ``(1/K_hi, 1/K_lo)``.

    Parameters
    ----------
    k_p, k_v : float
        Gains [1/s², 1/s], >= 0.
    period_s : float
        Sampling period [s], > 0.
    delay : int
        Computation delay [samples], >= 0.

    Returns
    -------
    tuple of float
        ``(K_lo, K_hi)``; ``K_lo`` is 0 when any reduction keeps the loop stable and
        ``K_hi`` is ``inf`` when any increase does. ``(nan, nan)`` when unstable at K = 1.

    Examples
    --------
    >>> lo, hi = gain_interval(100.0, 20.0, 0.001, 1)
    >>> lo, round(hi, 1)
    (0.0, 49.9)
    """
    return _gain_interval(*_checked(k_p, k_v, period_s, delay))


def _gain_interval(gains: Gains, sampling: Sampling) -> tuple[float, float]:
    alpha, beta = _alpha_beta(gains, sampling)
    if not _stable_eigen(gains, sampling):
        return (math.nan, math.nan)
    crossings = _unit_circle_gains(alpha, beta, sampling.delay)
    below = [k for k in crossings if k < 1.0]
    above = [k for k in crossings if k > 1.0]
    return (max(below) if below else 0.0, min(above) if above else math.inf)


def stability_boundary(period_s: float, delay: int, n_points: int = 400) -> np.ndarray:
    """The boundary of the stable (k_p, k_v) region by D-decomposition, for plots.

    On the boundary a root of ``p(z)`` lies on the unit circle. For ``z = exp(j theta)`` the
    real and imaginary parts of ``p(z) = 0`` are two linear equations in ``(alpha, beta)``;
    ``theta = pi`` gives the line ``p(-1) = 0`` and ``theta = 0`` the line ``k_p = 0``.

    Parameters
    ----------
    period_s : float
        Sampling period [s], > 0.
    delay : int
        Computation delay [samples], >= 0.
    n_points : int
        Number of points on the complex-root curve.

    Returns
    -------
    np.ndarray, shape (n_points, 2)
        ``(k_p [1/s²], k_v [1/s])`` on the complex-root boundary, theta from 0+ to pi-.

    Examples
    --------
    >>> stability_boundary(0.01, 1, 10).shape
    (10, 2)
    """
    sampling = Sampling(period_s, delay)
    period_s, delay = sampling.period_s, sampling.delay
    thetas = np.linspace(1e-4, math.pi - 1e-4, n_points)
    out = np.empty((n_points, 2))
    for i, theta in enumerate(thetas):
        z = complex(math.cos(theta), math.sin(theta))
        rhs = -(z**delay) * (z - 1) ** 2
        col_a, col_b = (z + 1) / 2, (z - 1)
        mat = np.array([[col_a.real, col_b.real], [col_a.imag, col_b.imag]])
        alpha, beta = np.linalg.solve(mat, [rhs.real, rhs.imag])
        out[i] = (alpha / period_s**2, beta / period_s)
    return out


@dataclass(frozen=True)
class SampledAnalysis:
    """Verdict and numbers for eq. 5 sampled with zero-order hold and delay.

    Attributes
    ----------
    status : Stability
        ``"stable"`` or ``"unstable"`` (eigenvalue route).
    poles : tuple of complex
        Closed-loop poles in the z-plane.
    spectral_radius : float
        Largest pole modulus [-].
    stable_jury : bool
        The Schur-Cohn verdict, an independent check of the eigenvalues (equal to
        ``status == "stable"`` off the boundary): the symbolic conditions of
        :func:`jury_conditions` up to :data:`JURY_SYMBOLIC_MAX_DELAY`, the same recursion
        on the numeric coefficients beyond.
    gain_margin : float
        Upper gain margin ``K_hi`` of :func:`gain_interval` [-] (python-control's value).
    gain_margin_lower : float
        ``K_lo`` [-]: the loop gain may drop to this factor before instability (0: any drop).
    inertia_ratio_max : float
        Largest ``M_real / M_model`` that keeps the loop stable, ``1 / K_lo`` [-].
    inertia_ratio_min : float
        Smallest ``M_real / M_model`` that keeps the loop stable, ``1 / K_hi`` [-].
    phase_margin_deg : float
        Phase margin of the sampled loop [deg].
    crossover_rad_s : float
        Gain crossover frequency [rad/s].
    delay_margin_s : float
        Extra pure delay the loop tolerates, ``PM / crossover`` [s].
    """

    status: Stability
    poles: tuple[complex, ...]
    spectral_radius: float
    stable_jury: bool
    gain_margin: float
    gain_margin_lower: float
    inertia_ratio_max: float
    inertia_ratio_min: float
    phase_margin_deg: float
    crossover_rad_s: float
    delay_margin_s: float

    @property
    def is_stable(self) -> bool:
        """True when every closed-loop pole lies strictly inside the unit circle."""
        return self.status is Stability.STABLE

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data (the ``discrete`` part of ``eventplan stability --json``).

        Returns
        -------
        dict
            ``poles`` as ``[re, im]``, ``stable``, ``stable_jury``, ``spectral_radius``,
            ``gain_margin``, ``gain_margin_lower``, ``inertia_ratio_max``,
            ``inertia_ratio_min``, ``phase_margin_deg``, ``crossover`` [rad/s],
            ``delay_margin`` [s]; inf as ``"inf"``, undefined as ``null``.
        """
        num = json_number
        return {
            "poles": json_poles(self.poles),
            "stable": self.is_stable,
            "stable_jury": self.stable_jury,
            "spectral_radius": num(self.spectral_radius),
            "gain_margin": num(self.gain_margin),
            "gain_margin_lower": num(self.gain_margin_lower),
            "inertia_ratio_max": num(self.inertia_ratio_max),
            "inertia_ratio_min": num(self.inertia_ratio_min),
            "phase_margin_deg": num(self.phase_margin_deg),
            "crossover": num(self.crossover_rad_s),
            "delay_margin": num(self.delay_margin_s),
        }


def analyse_sampled(k_p: float, k_v: float, period_s: float, delay: int) -> SampledAnalysis:
    """Poles, both stability verdicts, gain/phase margins and inertia tolerance of eq. 5.

    Parameters
    ----------
    k_p : float
        Position gain [1/s²], >= 0.
    k_v : float
        Velocity gain [1/s], >= 0.
    period_s : float
        Sampling period T [s], > 0.
    delay : int
        Computation delay d [samples], >= 0.

    Returns
    -------
    SampledAnalysis

    Raises
    ------
    InvalidParameterError
        On a negative gain, a non-positive period or a non-integer delay.

    Examples
    --------
    >>> result = analyse_sampled(100.0, 20.0, 0.001, 1)
    >>> str(result.status), result.stable_jury, round(result.gain_margin, 1)
    ('stable', True, 49.9)
    """
    return _analyse_sampled(*_checked(k_p, k_v, period_s, delay))


def _analyse_sampled(gains: Gains, sampling: Sampling) -> SampledAnalysis:
    """:func:`analyse_sampled` for validated gains and sampling."""
    alpha, beta = _alpha_beta(gains, sampling)
    poles = _discrete_poles(gains, sampling)
    radius = float(np.max(np.abs(poles)))
    stable = radius < 1.0
    k_lo, k_hi = _gain_interval(gains, sampling) if stable else (math.nan, math.nan)
    phase_margin = crossover = math.nan
    if stable and (alpha > 0.0 or beta > 0.0):
        margins = None
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                margins = control.stability_margins(_loop_transfer(gains, sampling))
            except ValueError:
                # python-control's frequency-response fit fails for dimensionless gains far
                # below 1e-10 (k_p T**2, k_v T): the phase margin is then unknown (null in
                # JSON) and the gain margin is the unit-circle crossings' own value.
                margins = None
        if margins is not None:
            gm, pm, _, _, wgc, _ = margins
            phase_margin, crossover = float(pm), float(wgc)
            if np.isfinite(gm) and gm > 1.0:
                k_hi = float(gm)  # python-control's value; tests check it against the crossings
    delay_margin = phase_margin * math.pi / 180.0 / crossover if crossover > 0 else math.nan
    return SampledAnalysis(
        status=Stability.STABLE if stable else Stability.UNSTABLE,
        poles=tuple(complex(p) for p in poles),
        spectral_radius=radius,
        stable_jury=(_stable_jury(gains, sampling) if sampling.delay <= JURY_SYMBOLIC_MAX_DELAY
                     else _stable_schur_cohn(gains, sampling)),
        gain_margin=k_hi,
        gain_margin_lower=k_lo,
        inertia_ratio_max=(math.inf if k_lo == 0.0 else 1.0 / k_lo) if stable else math.nan,
        inertia_ratio_min=(1.0 / k_hi if k_hi > 0 else math.nan) if stable else math.nan,
        phase_margin_deg=phase_margin,
        crossover_rad_s=crossover,
        delay_margin_s=delay_margin,
    )
