"""The non-time-based law (eq. 6, bias of eq. 7) along a straight path segment.

Reading of eq. 6 along the path (derived in docs/stability.md §3): with the unit direction
``n`` of the segment ``P0 P1``, the travelled length ``s = n . (X - P0)`` and
``X_d(s) = P0 + s n``, ``V_d(s) = v_d(s) n``, ``A_d(s) = a(s) n``, ``v_d = sqrt(w)``, the
along-path part of eq. 6-7 is

    s'' = a(s) + k_v (v_d(s) - s') + b(s),      b(s) = k0 f(s_f - s),

because ``n . (X_d(s) - X) = 0`` by the definition of ``s``. Since ``a = v_d v_d'``, the
tracking error ``e = v_d(s) - s'`` obeys ``e' = -(k_v + v_d'(s)) e - b(s)``: SPEC §2.3's
expression. The cross-path error ``x_perp = (I - n n^T)(X - P0)`` obeys
``x_perp'' + k_v x_perp' + k_p x_perp = 0``, the eq. 5 error dynamics.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from trajgen.control import BiasShape, default_bias_shape, path_force
from trajgen.profile import Profile
from trajgen.serialise import json_number, json_numbers
from verification.stability._json import json_poles
from verification.stability.errors import check_nonnegative
from verification.stability.inputs import BiasGains
from verification.stability.status import Region, Stability

__all__ = [
    "EventBasedAnalysis",
    "GoalAnalysis",
    "LyapunovCertificate",
    "analyse_event_based",
    "goal_linearisation",
    "kv_min",
    "lyapunov_certificate",
    "max_negative_speed_slope",
]


def max_negative_speed_slope(profile: Profile) -> tuple[float, tuple[float, float]]:
    """The largest ``-v_d'(s)`` over the profile, in closed form, and where it is attained.

    For every case A-D it is ``sqrt(u_m)``, attained on the whole final arc (docs §3.2): the
    quantity ``g = u_m w - a**2`` has ``dg/ds = 2 a (u_m - u) <= 0`` while ``a <= 0``, and
    ``g = 0`` on the final ``+u_m`` arc, so ``a**2 <= u_m w``, i.e. ``-v_d' <= sqrt(u_m)``, on
    the whole deceleration phase, with equality exactly on the final arc.
    (``trajgen.profile.speed_slope`` evaluates v_d' itself.)

    Parameters
    ----------
    profile : Profile

    Returns
    -------
    value : float
        ``max(-v_d')`` [1/s].
    where : tuple of float
        The interval of ``s`` on which it is attained [m].

    Examples
    --------
    >>> from trajgen.profile import plan_profile
    >>> value, where = max_negative_speed_slope(plan_profile(1.0, 0.5, 1.0, 16.0))
    >>> value, where
    (4.0, (0.9375, 1.0))
    """
    return math.sqrt(profile.u_max), (profile.arc_starts[6], profile.s_f)


def kv_min(profile: Profile) -> float:
    """The k_v condition: ``e`` decays over the whole profile iff ``k_v > kv_min`` [1/s].

    Parameters
    ----------
    profile : Profile

    Returns
    -------
    float
        ``max(-v_d') = sqrt(u_m)`` [1/s].

    Examples
    --------
    >>> from trajgen.profile import plan_profile
    >>> kv_min(plan_profile(1.0, 0.5, 1.0, 16.0))
    4.0
    """
    return max_negative_speed_slope(profile)[0]


@dataclass(frozen=True)
class GoalAnalysis:
    """The goal equilibrium ``(s, s') = (s_f, 0)`` with the bias, linearised on each side.

    With ``sigma = s_f - s``: approaching (``sigma > 0``, final arc) the law linearises to
    ``sigma'' + k_v sigma' + (k_v sqrt(u_m) - u_m + k0 k1 k2) sigma = 0``; past the goal
    (``sigma < 0``, reference at rest) to ``sigma'' + k_v sigma' + k0 k1 k2 sigma = 0``.

    Attributes
    ----------
    status : Stability
        ``stable``, ``unstable`` or ``marginal``.
    condition : float
        ``k_v sqrt(u_m) + k0 k1 k2 - u_m`` [1/s²]; the goal is asymptotically stable iff it is
        > 0 (with ``k_v > 0`` and ``k0 k1 k2 > 0``).
    stiffness_approach, stiffness_overshoot : float
        The two one-sided spring constants [1/s²].
    eigenvalues_approach, eigenvalues_overshoot : tuple of complex
        Eigenvalues of the two one-sided linearisations [1/s].
    """

    status: Stability
    condition: float
    stiffness_approach: float
    stiffness_overshoot: float
    eigenvalues_approach: tuple[complex, ...]
    eigenvalues_overshoot: tuple[complex, ...]

    @property
    def is_stable(self) -> bool:
        """True when the goal is asymptotically stable."""
        return self.status is Stability.STABLE

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data.

        Returns
        -------
        dict
            ``status``, ``condition``, the two stiffnesses and the eigenvalues as
            ``[re, im]`` pairs.
        """
        return {
            "status": str(self.status),
            "condition": json_number(self.condition),
            "stiffness_approach": json_number(self.stiffness_approach),
            "stiffness_overshoot": json_number(self.stiffness_overshoot),
            "eigenvalues_approach": json_poles(self.eigenvalues_approach),
            "eigenvalues_overshoot": json_poles(self.eigenvalues_overshoot),
        }


def goal_linearisation(
    u_max: float, k_v: float, k0: float, k1: float, k2: float, bias_slope: float | None = None
) -> GoalAnalysis:
    """Linearise the along-path law at the goal (both sides) and give the stability condition.

    Parameters
    ----------
    u_max : float
        Profile limit u_m [1/s²], > 0.
    k_v : float
        Velocity gain [1/s], >= 0.
    k0 : float
        Bias size [m/s²], >= 0.
    k1 : float
        Bias shape gain [-], >= 0.
    k2 : float
        Bias length weight [1/m], >= 0.
    bias_slope : float, optional
        ``f'(0)`` of a custom bias shape [1/m]; default ``k1 k2`` (the default shape).

    Returns
    -------
    GoalAnalysis

    Examples
    --------
    >>> g = goal_linearisation(16.0, 3.0, 1.0, 2.0, 3.0)
    >>> str(g.status), g.condition
    ('stable', 2.0)
    """
    u_m = check_nonnegative("u_max", u_max, "1/s^2")
    k_v = check_nonnegative("k_v", k_v, "1/s")
    bias = BiasGains(k0, k1, k2)
    slope = None if bias_slope is None else check_nonnegative("bias_slope", bias_slope, "1/m")
    return _goal(u_m, k_v, bias, slope)


def _goal(u_m: float, k_v: float, bias: BiasGains, bias_slope: float | None = None
          ) -> GoalAnalysis:
    """:func:`goal_linearisation` for validated values."""
    slope = bias.k1 * bias.k2 if bias_slope is None else bias_slope
    k_bias = bias.k0 * slope
    condition = k_v * math.sqrt(u_m) + k_bias - u_m
    stiff_plus, stiff_minus = condition, k_bias
    eig_plus = np.roots([1.0, k_v, stiff_plus]).astype(complex)
    eig_minus = np.roots([1.0, k_v, stiff_minus]).astype(complex)
    if k_v > 0.0 and stiff_plus > 0.0 and stiff_minus > 0.0:
        status = Stability.STABLE
    elif stiff_plus < 0.0:
        status = Stability.UNSTABLE  # a saddle on the approach side
    else:
        status = Stability.MARGINAL
    return GoalAnalysis(
        status=status,
        condition=condition,
        stiffness_approach=stiff_plus,
        stiffness_overshoot=stiff_minus,
        eigenvalues_approach=tuple(complex(e) for e in eig_plus),
        eigenvalues_overshoot=tuple(complex(e) for e in eig_minus),
    )


@dataclass(frozen=True)
class LyapunovCertificate:
    """``E(s, s') = s'**2 / 2 + Phi(s)`` with ``Phi(s) = -int_{s_f}^{s} F``, and its region.

    Along the law ``s'' = F(s) - k_v s'`` one has ``dE/dt = -k_v s'**2 <= 0``; by LaSalle every
    trajectory in the connected component of ``{E < level}`` that contains the goal converges
    to the goal, when the goal is the only zero of ``F`` there.

    Attributes
    ----------
    status : Region
        ``global`` (F vanishes only at the goal: the whole (s, s') plane is certified),
        ``local`` (certified below ``level``) or ``none`` (nothing certified: the goal is
        not an isolated zero of F, e.g. without bias).
    level : float
        The certified level of E [m²/s²]; ``inf`` when global, 0 when none.
    s_interval : tuple of float
        The ``s`` range of the certified component [m].
    spurious_equilibria : tuple of float
        Zeros of F other than the goal, on the grid [m]: rest points short of (or past) it.
    s_grid : np.ndarray, shape (n,), m
    potential : np.ndarray, shape (n,), m²/s²
        ``Phi`` on ``s_grid``.
    """

    status: Region
    level: float
    s_interval: tuple[float, float]
    spurious_equilibria: tuple[float, ...]
    s_grid: np.ndarray
    potential: np.ndarray

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data, without the grid and the potential on it.

        Returns
        -------
        dict
            ``status``, ``level`` (``"inf"`` when global), ``s_interval`` and
            ``spurious_equilibria`` [m].
        """
        return {
            "status": str(self.status),
            "level": json_number(self.level),
            "s_interval": json_numbers(self.s_interval),
            "spurious_equilibria": json_numbers(self.spurious_equilibria),
        }

    def contains(self, s: float, s_dot: float) -> bool:
        """True when ``(s, s')`` lies in the certified region.

        Parameters
        ----------
        s : float
            Path length [m].
        s_dot : float
            Speed along the path [m/s].

        Returns
        -------
        bool

        Examples
        --------
        >>> from trajgen.profile import plan_profile
        >>> cert = lyapunov_certificate(plan_profile(1.0, 0.5, 1.0, 16.0), 3.0, 0.2, 5.0, 10.0)
        >>> cert.contains(0.999, 0.0), cert.contains(0.5, 0.0)
        (True, False)
        """
        if self.status is Region.GLOBAL:
            return True
        if not self.s_interval[0] < s < self.s_interval[1]:
            return False
        phi = float(np.interp(s, self.s_grid, self.potential))
        return 0.5 * s_dot * s_dot + phi < self.level


def lyapunov_certificate(
    profile: Profile,
    k_v: float,
    k0: float,
    k1: float,
    k2: float,
    shape: BiasShape = default_bias_shape,
    n_grid: int = 20001,
) -> LyapunovCertificate:
    """The energy-like Lyapunov function of the along-path motion with bias, and its region.

    Parameters
    ----------
    profile : Profile
    k_v : float
        Velocity gain [1/s], >= 0.
    k0, k1, k2 : float
        Bias gains [m/s², -, 1/m], >= 0.
    shape : callable, optional
        Bias shape ``f(D, k1, k2)``.
    n_grid : int
        Grid points on ``[-L/2, 3L/2]``; beyond it ``F = b(s)`` keeps the sign it has at the
        grid's ends, so no zero of F is missed (for a shape that keeps its sign, like the
        default).

    Returns
    -------
    LyapunovCertificate

    Examples
    --------
    >>> from trajgen.profile import plan_profile
    >>> str(lyapunov_certificate(plan_profile(1.0, 0.5, 1.0, 16.0), 5.0, 0.2, 5.0, 10.0).status)
    'global'
    """
    k_v = check_nonnegative("k_v", k_v, "1/s")
    return _lyapunov(profile, k_v, BiasGains(k0, k1, k2), shape, n_grid)


def _lyapunov(profile: Profile, k_v: float, bias: BiasGains, shape: BiasShape = default_bias_shape,
              n_grid: int = 20001) -> LyapunovCertificate:
    """:func:`lyapunov_certificate` for validated values."""
    k0, k1, k2 = bias.k0, bias.k1, bias.k2
    length, goal = profile.length_m, profile.s_f
    s_grid = np.linspace(profile.s0 - 0.5 * length, profile.s0 + 1.5 * length, n_grid)
    goal_index = int(np.argmin(np.abs(s_grid - goal)))
    s_grid[goal_index] = goal
    force = path_force(profile, s_grid, k_v, k0, k1, k2, shape)
    steps = np.diff(s_grid)
    work = np.concatenate([[0.0], np.cumsum(0.5 * (force[1:] + force[:-1]) * steps)])
    potential = -(work - work[goal_index])
    tol = 1e-9 * max(profile.a_max, k_v * profile.v_max, k0, 1e-12)
    zero = np.abs(force) <= tol
    sign_change = np.zeros_like(zero)
    sign_change[:-1] = np.sign(force[:-1]) * np.sign(force[1:]) < 0
    candidates = np.flatnonzero(zero | sign_change)
    others = [int(i) for i in candidates if abs(i - goal_index) > 2]
    if not others:
        return LyapunovCertificate(
            status=Region.GLOBAL,
            level=math.inf,
            s_interval=(-math.inf, math.inf),
            spurious_equilibria=(),
            s_grid=s_grid,
            potential=potential,
        )
    # Between the goal and its nearest other zero of F on each side, F keeps its sign and Phi
    # is monotone, so the lower of the two potentials bounds the goal's component.
    nearest = [
        max((i for i in others if i < goal_index), default=None),
        min((i for i in others if i > goal_index), default=None),
    ]
    level = float(min(potential[i] for i in nearest if i is not None))
    spurious = tuple(float(s_grid[i]) for i in others)
    if level <= tol * length:
        return LyapunovCertificate(
            status=Region.NONE,
            level=0.0,
            s_interval=(goal, goal),
            spurious_equilibria=spurious,
            s_grid=s_grid,
            potential=potential,
        )
    above = potential >= level
    left = np.flatnonzero(above[:goal_index])
    right = np.flatnonzero(above[goal_index:])
    s_lo = float(s_grid[left[-1]]) if left.size else -math.inf
    s_hi = float(s_grid[goal_index + right[0]]) if right.size else math.inf
    return LyapunovCertificate(
        status=Region.LOCAL,
        level=level,
        s_interval=(s_lo, s_hi),
        spurious_equilibria=spurious,
        s_grid=s_grid,
        potential=potential,
    )


@dataclass(frozen=True)
class EventBasedAnalysis:
    """Verdicts for eq. 6-7 along the path.

    Attributes
    ----------
    status : Stability
        ``stable`` when the k_v condition and the goal condition both hold, else
        ``unstable``.
    kv_min : float
        ``max(-v_d') = sqrt(u_m)`` [1/s]; the tracking error decays iff ``k_v > kv_min``.
    kv_condition : bool
        ``k_v > kv_min``.
    goal : GoalAnalysis
    certificate : LyapunovCertificate
    cruise_speed_excess : float
        Steady ``s' - v_d`` on the cruise arc where the bias is ~k0: ``k0 / k_v`` [m/s].
    """

    status: Stability
    kv_min: float
    kv_condition: bool
    goal: GoalAnalysis
    certificate: LyapunovCertificate
    cruise_speed_excess: float

    @property
    def is_stable(self) -> bool:
        """True when both conditions hold."""
        return self.status is Stability.STABLE

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data (the ``event_based`` part of ``eventplan stability --json``).

        Returns
        -------
        dict
            ``kv_min``, ``kv_condition``, ``goal_condition``, ``goal_stable``, ``stable``,
            ``lyapunov_region``, ``lyapunov_level``, ``spurious_equilibria`` (the first 10)
            and ``cruise_speed_excess``.
        """
        num = json_number
        return {
            "kv_min": num(self.kv_min),
            "kv_condition": self.kv_condition,
            "goal_condition": num(self.goal.condition),
            "goal_stable": self.goal.is_stable,
            "stable": self.is_stable,
            "lyapunov_region": str(self.certificate.status),
            "lyapunov_level": num(self.certificate.level),
            "spurious_equilibria": json_numbers(self.certificate.spurious_equilibria[:10]),
            "cruise_speed_excess": num(self.cruise_speed_excess),
        }


def analyse_event_based(
    profile: Profile, k_v: float, k0: float, k1: float, k2: float
) -> EventBasedAnalysis:
    """The k_v condition, the goal condition and the Lyapunov region of eq. 6-7.

    Parameters
    ----------
    profile : Profile
    k_v : float
        Velocity gain [1/s], >= 0.
    k0, k1, k2 : float
        Bias gains [m/s², -, 1/m], >= 0.

    Returns
    -------
    EventBasedAnalysis

    Examples
    --------
    >>> from trajgen.profile import plan_profile
    >>> r = analyse_event_based(plan_profile(1.0, 0.5, 1.0, 16.0), 5.0, 0.2, 5.0, 10.0)
    >>> str(r.status), r.kv_min, r.goal.condition
    ('stable', 4.0, 14.0)
    """
    k_v = check_nonnegative("k_v", k_v, "1/s")
    return _analyse_event_based(profile, k_v, BiasGains(k0, k1, k2))


def _analyse_event_based(profile: Profile, k_v: float, bias: BiasGains) -> EventBasedAnalysis:
    """:func:`analyse_event_based` for validated values."""
    k0 = bias.k0
    bound = kv_min(profile)
    goal = _goal(profile.u_max, k_v, bias)
    certificate = _lyapunov(profile, k_v, bias)
    ok = bool(k_v > bound) and goal.is_stable
    return EventBasedAnalysis(
        status=Stability.STABLE if ok else Stability.UNSTABLE,
        kv_min=bound,
        kv_condition=bool(k_v > bound),
        goal=goal,
        certificate=certificate,
        cruise_speed_excess=k0 / k_v if k_v > 0 else math.inf,
    )
