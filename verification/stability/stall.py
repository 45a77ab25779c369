"""Blocked robot: the contact force under eq. 6-7 (bounded) and under eq. 5 (growing).

With the arm held still the obstacle absorbs the whole commanded force. After feedback
linearisation the commanded task-space force is ``F = Lambda u`` (``Lambda`` the task-space
inertia, gravity and Coriolis terms cancelled by the feed-forward), so the contact force is
``Lambda u`` with the ``u`` of the law evaluated at rest.

- eq. 6-7, arm held at ``s_b``: ``s`` stops, so ``u = a(s_b) + k_v v_d(s_b) + b(s_b)`` along the
  path, constant for as long as the arm is held, and ``<= a_m + k_v v_m + k0``.
- eq. 5, arm held from ``t_b``: the plan runs on, ``u(t) = a_d(t) + k_v v_d(t) +
  k_p (s_d(t) - s_d(t_b))``; the force grows at ``k_p v_d(t)`` (``k_p v_m`` while cruising)
  until the plan ends or the torque limits clip it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from trajgen.control import BiasShape, default_bias_shape, path_force, time_based_law
from trajgen.profile import Profile
from trajgen.serialise import json_number
from verification.stability._json import json_array
from verification.stability.errors import InvalidParameterError, check_nonnegative, check_positive
from verification.stability.status import StallStatus

__all__ = [
    "EventBasedStall",
    "TimePlan",
    "TimeBasedStall",
    "effective_mass",
    "stall_force_event_based",
    "stall_force_time_based",
    "trapezoidal_time_plan",
]


def effective_mass(task_inertia: float | np.ndarray, direction: np.ndarray | None = None) -> float:
    """``|Lambda n|`` [kg]: the force per unit acceleration commanded along ``n``.

    Parameters
    ----------
    task_inertia : float or np.ndarray, shape (3, 3), kg
        Task-space (translational) inertia ``Lambda``; a scalar means ``Lambda = m I``.
    direction : np.ndarray, shape (3,), optional
        Path direction ``n`` (normalised here); required for a matrix.

    Returns
    -------
    float, kg

    Raises
    ------
    InvalidParameterError
        On a negative mass, a non-symmetric or non-positive-definite matrix, or a zero direction.

    Examples
    --------
    >>> effective_mass(np.diag([2.0, 3.0, 4.0]), np.array([0.0, 1.0, 0.0]))
    3.0
    """
    if np.ndim(task_inertia) == 0:
        return check_nonnegative("task_inertia", float(task_inertia), "kg")
    lam = np.asarray(task_inertia, dtype=float)
    if lam.shape != (3, 3) or not np.allclose(lam, lam.T) or np.min(np.linalg.eigvalsh(lam)) <= 0:
        raise InvalidParameterError(
            f"task_inertia of shape {lam.shape} should be a symmetric positive-definite 3x3 matrix"
        )
    if direction is None:
        raise InvalidParameterError("direction is required with a task_inertia matrix")
    n = np.asarray(direction, dtype=float)
    norm = float(np.linalg.norm(n))
    if not norm > 0:
        raise InvalidParameterError(f"direction {direction!r} should be a non-zero vector")
    return float(np.linalg.norm(lam @ (n / norm)))


@dataclass(frozen=True)
class EventBasedStall:
    """Contact force of a blocked arm under eq. 6-7.

    Attributes
    ----------
    force_n : np.ndarray, shape like ``s_block``, N
        Contact force with the arm held at each ``s_block`` (constant in time).
    force_bound_n : float
        ``|Lambda n| (a_m + k_v v_m + k0)`` [N], the bound the issue states.
    force_sup_n : float
        ``|Lambda n| max_s F(s)`` [N], the exact supremum over the blocking point.
    """

    force_n: np.ndarray
    force_bound_n: float
    force_sup_n: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data.

        Returns
        -------
        dict
            ``force_n`` (a list), ``force_bound_n``, ``force_sup_n`` [N].
        """
        return {"force_n": json_array(self.force_n), "force_bound_n": json_number(
            self.force_bound_n), "force_sup_n": json_number(self.force_sup_n)}


def stall_force_event_based(
    profile: Profile,
    s_block: np.ndarray | float,
    k_v: float,
    k0: float,
    k1: float,
    k2: float,
    task_inertia: float | np.ndarray,
    direction: np.ndarray | None = None,
    shape: BiasShape = default_bias_shape,
) -> EventBasedStall:
    """The contact force of an arm held at ``s_block`` under eq. 6-7, and its bounds.

    Parameters
    ----------
    profile : Profile
    s_block : float or np.ndarray, m
        Where the arm is held.
    k_v : float
        Velocity gain [1/s].
    k0, k1, k2 : float
        Bias gains [m/s², -, 1/m].
    task_inertia : float or np.ndarray, shape (3, 3), kg
    direction : np.ndarray, shape (3,), optional
        Path direction, with a matrix inertia.
    shape : callable, optional
        Bias shape.

    Returns
    -------
    EventBasedStall

    Examples
    --------
    >>> from trajgen.profile import plan_profile
    >>> r = stall_force_event_based(plan_profile(1.0, 0.5, 1.0, 16.0), 0.5, 8.0, 0.2, 5.0,
    ...                             10.0, 10.0)
    >>> round(float(r.force_n), 3), round(r.force_bound_n, 3)
    (42.0, 52.0)
    """
    mass = effective_mass(task_inertia, direction)
    k_v = check_nonnegative("k_v", k_v, "1/s")
    k0 = check_nonnegative("k0", k0, "m/s^2")
    return _stall_event_based(profile, s_block, k_v, k0, k1, k2, mass, shape)


def _stall_event_based(profile: Profile, s_block: np.ndarray | float, k_v: float, k0: float,
                       k1: float, k2: float, mass: float,
                       shape: BiasShape = default_bias_shape) -> EventBasedStall:
    """:func:`stall_force_event_based` for validated values and an effective mass [kg]."""
    force = mass * path_force(profile, s_block, k_v, k0, k1, k2, shape)
    grid = np.linspace(profile.s0, profile.s_f, 20001)
    sup = mass * float(np.max(path_force(profile, grid, k_v, k0, k1, k2, shape)))
    bound = mass * (profile.a_max + k_v * profile.v_max + k0)
    return EventBasedStall(force_n=force, force_bound_n=bound, force_sup_n=sup)


@dataclass(frozen=True)
class TimePlan:
    """A time-based plan along the path: trapezoidal speed, as a classic planner makes it.

    Attributes
    ----------
    length_m, v_peak, a_max : float
        Length [m], peak speed [m/s], acceleration [m/s²].
    duration_s : float
        Time to the goal [s].
    """

    length_m: float
    v_peak: float
    a_max: float
    duration_s: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data.

        Returns
        -------
        dict
            The four fields.
        """
        return {"length_m": json_number(self.length_m), "v_peak": json_number(self.v_peak),
                "a_max": json_number(self.a_max), "duration_s": json_number(self.duration_s)}

    def evaluate(self, t: np.ndarray | float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``s_d(t)`` [m], ``v_d(t)`` [m/s], ``a_d(t)`` [m/s²]; at rest at the goal after.

        Parameters
        ----------
        t : float or np.ndarray, s

        Returns
        -------
        s_d, v_d, a_d : np.ndarray, the shape of t
        """
        t_arr = np.clip(np.asarray(t, dtype=float), 0.0, self.duration_s)
        t_acc = self.v_peak / self.a_max
        t_dec = self.duration_s - t_acc
        s = np.where(
            t_arr < t_acc,
            0.5 * self.a_max * t_arr**2,
            np.where(
                t_arr < t_dec,
                0.5 * self.a_max * t_acc**2 + self.v_peak * (t_arr - t_acc),
                self.length_m - 0.5 * self.a_max * (self.duration_s - t_arr) ** 2,
            ),
        )
        v = np.where(
            t_arr < t_acc,
            self.a_max * t_arr,
            np.where(t_arr < t_dec, self.v_peak, self.a_max * (self.duration_s - t_arr)),
        )
        a = np.where(t_arr < t_acc, self.a_max, np.where(t_arr < t_dec, 0.0, -self.a_max))
        past = np.asarray(t, dtype=float) >= self.duration_s
        return s, np.where(past, 0.0, v), np.where(past, 0.0, a)


def trapezoidal_time_plan(length_m: float, v_max: float, a_max: float) -> TimePlan:
    """The classic time-based plan (trapezoidal speed) used as eq. 5's reference.

    Parameters
    ----------
    length_m : float
        Path length [m], > 0.
    v_max, a_max : float
        Limits [m/s, m/s²], > 0.

    Returns
    -------
    TimePlan

    Examples
    --------
    >>> trapezoidal_time_plan(1.0, 0.5, 1.0).duration_s
    2.5
    """
    length = check_positive("length", length_m, "m")
    v_m = check_positive("v_max", v_max, "m/s")
    a_m = check_positive("a_max", a_max, "m/s^2")
    return _trapezoid(length, v_m, a_m)


def _trapezoid(length: float, v_m: float, a_m: float) -> TimePlan:
    """:func:`trapezoidal_time_plan` for validated limits."""
    v_peak = min(v_m, math.sqrt(a_m * length))
    duration = length / v_peak + v_peak / a_m
    return TimePlan(length_m=length, v_peak=v_peak, a_max=a_m, duration_s=duration)


@dataclass(frozen=True)
class TimeBasedStall:
    """Contact force of an arm held from ``t_block`` under eq. 5.

    Attributes
    ----------
    status : StallStatus
        ``limited`` when the force limit was reached, else ``growing`` (still rising at the
        last time asked) or ``plateau`` (the plan ended below the limit).
    time_s : np.ndarray, shape (n,), s
    force_n : np.ndarray, shape (n,), N
        Contact force, clipped at ``force_limit_n``.
    growth_rate_n_per_s : float
        ``|Lambda n| k_p v_peak`` [N/s], the growth while the plan cruises.
    plateau_n : float
        Force once the plan has ended, ``|Lambda n| k_p (L - s_b)`` [N], unclipped.
    time_to_limit_s : float
        Time held until the force limit [s]; ``inf`` if never.
    """

    status: StallStatus
    time_s: np.ndarray
    force_n: np.ndarray
    growth_rate_n_per_s: float
    plateau_n: float
    time_to_limit_s: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data.

        Returns
        -------
        dict
            ``status``, ``time_s`` and ``force_n`` (lists), ``growth_rate_n_per_s``,
            ``plateau_n``, ``time_to_limit_s`` (``"inf"`` if never).
        """
        return {
            "status": str(self.status),
            "time_s": json_array(self.time_s),
            "force_n": json_array(self.force_n),
            "growth_rate_n_per_s": json_number(self.growth_rate_n_per_s),
            "plateau_n": json_number(self.plateau_n),
            "time_to_limit_s": json_number(self.time_to_limit_s),
        }


def stall_force_time_based(
    plan: TimePlan,
    t_block: float,
    time_s: np.ndarray | list[float],
    k_p: float,
    k_v: float,
    task_inertia: float | np.ndarray,
    direction: np.ndarray | None = None,
    force_limit_n: float = math.inf,
) -> TimeBasedStall:
    """The growing contact force of an arm held from ``t_block`` under the time-based eq. 5.

    Parameters
    ----------
    plan : TimePlan
    t_block : float
        When the arm is stopped [s].
    time_s : np.ndarray or list of float, shape (n,), s
        Times at which to report the force (>= ``t_block``).
    k_p, k_v : float
        Gains [1/s², 1/s].
    task_inertia : float or np.ndarray, shape (3, 3), kg
    direction : np.ndarray, shape (3,), optional
    force_limit_n : float
        Where the torque limits clip the force [N].

    Returns
    -------
    TimeBasedStall

    Examples
    --------
    >>> plan = trapezoidal_time_plan(1.0, 0.5, 1.0)
    >>> r = stall_force_time_based(plan, 1.0, np.array([1.0, 2.0]), 100.0, 20.0, 10.0)
    >>> [round(float(f), 3) for f in r.force_n], r.growth_rate_n_per_s
    ([100.0, 590.0], 500.0)
    """
    mass = effective_mass(task_inertia, direction)
    k_p = check_nonnegative("k_p", k_p, "1/s^2")
    k_v = check_nonnegative("k_v", k_v, "1/s")
    limit = (
        check_positive("force_limit", force_limit_n, "N") if force_limit_n != math.inf else math.inf
    )
    return _stall_time_based(plan, t_block, time_s, k_p, k_v, mass, limit)


def _stall_time_based(plan: TimePlan, t_block: float, time_s: np.ndarray | list[float],
                      k_p: float, k_v: float, mass: float, limit: float) -> TimeBasedStall:
    """:func:`stall_force_time_based` for validated gains, a mass [kg] and a limit [N]."""
    t = np.asarray(time_s, dtype=float)
    if np.any(t < t_block):
        raise InvalidParameterError(f"time_s should be >= t_block {t_block!r} s")
    s_b = float(plan.evaluate(t_block)[0])
    s_d, v_d, a_d = plan.evaluate(t)
    # eq. 5 with the arm held at s_b (V = 0): the whole command goes into the obstacle
    held = np.full_like(s_d, s_b)
    raw = mass * np.abs(time_based_law(a_d, v_d, s_d, np.zeros_like(v_d), held, k_p, k_v))
    force = np.minimum(raw, limit)
    plateau = mass * k_p * (plan.length_m - s_b)
    fine = np.linspace(t_block, max(plan.duration_s, t_block) + 1e-9, 20001)
    s_f, v_f, a_f = plan.evaluate(fine)
    u_f = time_based_law(a_f, v_f, s_f, np.zeros_like(v_f), np.full_like(s_f, s_b), k_p, k_v)
    over = np.flatnonzero(mass * np.abs(u_f) >= limit)
    time_to_limit = float(fine[over[0]] - t_block) if over.size else math.inf
    if over.size and t[-1] - t_block >= time_to_limit:
        status = StallStatus.LIMITED
    elif t[-1] >= plan.duration_s:
        status = StallStatus.PLATEAU
    else:
        status = StallStatus.GROWING
    return TimeBasedStall(
        status=status,
        time_s=t,
        force_n=force,
        growth_rate_n_per_s=mass * k_p * plan.v_peak,
        plateau_n=plateau,
        time_to_limit_s=time_to_limit,
    )
