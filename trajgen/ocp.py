"""The CasADi check of eq. 4: solve the regularised s-domain problem numerically and compare.

Direct multiple shooting in s on a uniform grid of N intervals, u piecewise constant: on each
interval the dynamics dw/ds = 2a, da/ds = u integrate exactly,

    a_{k+1} = a_k + u_k h,   w_{k+1} = w_k + 2 a_k h + u_k h^2,

with |u_k| <= u_max, |a_k| <= a_max, 0 <= w_k <= w_max at the nodes, and the time
∫ ds / sqrt(w + eps) by Simpson's rule on each interval. Ipopt solves it in scaled units
(s / L, w / w_max, a / a_max, u / u_max), from a neutral start (not from the closed form).
The pure problem has an infinite cost, so the check needs a regularisation, one of:

- :class:`~trajgen.regularisation.StartSpeed` (w0): boundary w = w0 at both ends, cost
  ∫ ds / sqrt(w); its optimum is the closed form planned with the same ``StartSpeed``.
- :class:`CostEpsilon` (eps): boundary w = 0, cost ∫ ds / sqrt(w + eps); the switching
  structure of Pontryagin's principle does not depend on eps (``trajgen.derivation``), so its
  optimum is the pure closed form.

The numerical switching points are read from the control: each maximal run of u at +-u_max
or 0 is one arc, and a switch that falls inside a grid interval is placed where the integral
of u over the interval says it is. A failed solve raises :class:`~trajgen.errors.OcpError`;
there is no silent partial answer.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from trajgen.errors import LimitError, OcpError
from trajgen.profile import Profile, check_limits, evaluate, plan_profile
from trajgen.regularisation import StartSpeed
from trajgen.serialise import json_number, json_numbers
from trajgen.validation import check_positive

DEFAULT_MAX_SECONDS = 600.0
"""Default wall-time limit of one solve [s]: the same default as ``petrikit.limits`` (trajgen
imports no other package, so the number is repeated here, once)."""
CHECK_EPS_FRACTION = 1e-3
"""The cost regularisation of a check against the closed form, as a fraction of w_max
(:class:`CostEpsilon` with ``eps = CHECK_EPS_FRACTION * v_max**2``): the switching points of
∫ ds / sqrt(w + eps) do not depend on eps, so the check is of the pure profile."""
CHECK_INTERVALS = 200
"""Grid intervals of a check against the closed form."""


@dataclass(frozen=True)
class CostEpsilon:
    """Regularise the cost instead of the boundary: ∫ ds / sqrt(w + eps), w(s0) = w(s_f) = 0.

    Parameters
    ----------
    eps : float
        [m^2/s^2], > 0.
    """

    eps: float

    kind = "epsilon"

    def __post_init__(self) -> None:
        object.__setattr__(self, "eps", check_positive("cost regularisation eps", self.eps,
                                                       "m^2/s^2"))


@dataclass(frozen=True)
class OcpResult:
    """A solved OCP and its comparison with the closed form.

    A failure raises :class:`~trajgen.errors.OcpError` instead, so there is no status.

    Attributes
    ----------
    regularisation : StartSpeed | CostEpsilon
    n_intervals : int
    s, w, a : np.ndarray, shape (N + 1,)
        Grid [m] and the numerical state [m^2/s^2], [m/s^2].
    u : np.ndarray, shape (N,)
        Numerical control per interval [1/s^2].
    cost : float
        The numerical objective [s].
    switch_points : tuple of float
        Numerical switching points, relative to s0 [m].
    closed_form : Profile
        The closed form it is compared with.
    closed_form_switch_points : tuple of float
        The closed form's distinct switching points (zero-length arcs merged) [m].
    max_switch_deviation : float
        Hausdorff distance between the two sets of switching points [m].
    max_w_deviation : float
        max_k |w_k - w(s_k)| / w_max.
    max_a_deviation : float
        max_k |a_k - a(s_k)| / a_max.
    iterations : int
        Ipopt iterations.
    solve_time_s : float
        Wall time of the solve [s].
    """

    regularisation: StartSpeed | CostEpsilon
    n_intervals: int
    s: np.ndarray
    w: np.ndarray
    a: np.ndarray
    u: np.ndarray
    cost: float
    switch_points: tuple[float, ...]
    closed_form: Profile
    closed_form_switch_points: tuple[float, ...]
    max_switch_deviation: float
    max_w_deviation: float
    max_a_deviation: float
    iterations: int
    solve_time_s: float

    def to_dict(self) -> dict[str, Any]:
        """The comparison as JSON-ready data (``eventplan profile --check-casadi --json``).

        The grids and the closed form are left out; the wall time too, so that the data
        depend only on the problem.

        Returns
        -------
        dict
            ``regularisation`` (``"w0 = 0.01"`` or ``"epsilon = 0.004"``), ``n_intervals``,
            ``grid_step`` [m], ``iterations``, ``cost`` [s], ``switch_points`` and
            ``closed_form_switch_points`` [m], ``max_switch_deviation`` [m],
            ``max_w_deviation`` and ``max_a_deviation`` (fractions of w_max and a_max).
        """
        reg = self.regularisation
        value = reg.w0 if isinstance(reg, StartSpeed) else reg.eps
        return {
            "regularisation": f"{reg.kind} = {value:g}",
            "n_intervals": self.n_intervals,
            "grid_step": json_number(self.closed_form.length_m / self.n_intervals),
            "iterations": self.iterations,
            "cost": json_number(self.cost),
            "switch_points": json_numbers(self.switch_points),
            "closed_form_switch_points": json_numbers(self.closed_form_switch_points),
            "max_switch_deviation": json_number(self.max_switch_deviation),
            "max_w_deviation": json_number(self.max_w_deviation),
            "max_a_deviation": json_number(self.max_a_deviation),
        }


def distinct_switch_points(profile: Profile) -> tuple[float, ...]:
    """The switching points of a closed form where u really changes, relative to s0.

    Zero-length arcs are dropped and neighbours at the same level merged (arcs 3-5 of cases
    C and D are one run of -u_max).

    Parameters
    ----------
    profile : Profile

    Returns
    -------
    tuple of float
        The switching points, relative to s0 [m].

    Examples
    --------
    >>> distinct_switch_points(plan_profile(2.0, 2.0, 1.0, 1.0))  # case D
    (0.5, 1.5)
    """
    points = []
    level = profile.arc_levels[0]
    for k in range(1, 7):
        if profile.arc_lengths[k] <= 1e-12 * profile.length_m:
            continue
        if profile.arc_levels[k] != level:
            points.append(profile.arc_starts[k] - profile.s0)
            level = profile.arc_levels[k]
    return tuple(points)


def extract_switch_points(u: np.ndarray, h: float, tol: float = 0.02) -> tuple[float, ...]:
    """Switching points of a piecewise-constant control on a uniform grid (scaled u in [-1, 1]).

    Intervals within ``tol`` of -1, 0 or +1 belong to a run; the intervals between two runs
    hold the switch, placed so that the integral of u over them is kept.

    Parameters
    ----------
    u : np.ndarray, shape (N,)
        u / u_max per interval.
    h : float
        Interval length [m].
    tol : float
        How close to -1, 0 or +1 an interval's u must be to belong to a run.

    Returns
    -------
    tuple of float
        The switching points [m], from the start of the grid.

    Examples
    --------
    >>> extract_switch_points(np.array([1, 1, 0.5, 0, 0, -1, -1.0]), 1.0)
    (2.5, 5.0)
    """
    levels = np.array([-1.0, 0.0, 1.0])
    nearest = levels[np.argmin(np.abs(u[:, None] - levels[None, :]), axis=1)]
    on_level = np.abs(u - nearest) <= tol
    runs = []  # (level, first interval, last interval + 1)
    k = 0
    n = len(u)
    while k < n:
        if not on_level[k]:
            k += 1
            continue
        start = k
        while k + 1 < n and on_level[k + 1] and nearest[k + 1] == nearest[start]:
            k += 1
        runs.append((nearest[start], start, k + 1))
        k += 1
    merged: list[tuple[float, int, int]] = []
    for run in runs:
        if merged and merged[-1][0] == run[0]:
            merged[-1] = (run[0], merged[-1][1], run[2])
        else:
            merged.append(run)
    points = []
    for (before, _, end), (after, start, _) in zip(merged, merged[1:], strict=False):
        # Between intervals end and start the control moves from `before` to `after`:
        # before * (x - s_end) + after * (s_start - x) = ∫ u over the gap.
        gap = float(np.sum(u[end:start])) * h
        s_end, s_start = end * h, start * h
        points.append(float((gap - after * s_start + before * s_end) / (before - after)))
    return tuple(points)


def _hausdorff(x: tuple[float, ...], y: tuple[float, ...]) -> float:
    if not x and not y:
        return 0.0
    if not x or not y:
        return math.inf
    a, b = np.array(x), np.array(y)
    d = np.abs(a[:, None] - b[None, :])
    return float(max(d.min(axis=1).max(), d.min(axis=0).max()))


def solve_ocp(length_m: float, v_max: float, a_max: float, u_max: float, *,
              regularisation: StartSpeed | CostEpsilon, n_intervals: int = 200,
              tolerance: float = 1e-10, max_iterations: int = 3000,
              max_seconds: float = DEFAULT_MAX_SECONDS) -> OcpResult:
    """Solve the regularised s-domain minimum-time problem with CasADi/ipopt and compare.

    Parameters
    ----------
    length_m, v_max, a_max, u_max : float
        As for :func:`trajgen.profile.plan_profile`.
    regularisation : StartSpeed | CostEpsilon
        Which regularised problem to solve (module docstring).
    n_intervals : int
        Grid intervals N >= 8.
    tolerance : float
        Ipopt's ``tol``.
    max_iterations : int
        Ipopt's ``max_iter``; reaching it is a failure.
    max_seconds : float
        Wall-time limit of the solve [s] (ipopt's ``max_wall_time``), > 0; reaching it is a
        failure (an :class:`~trajgen.errors.OcpError` saying so), never a partial answer.

    Returns
    -------
    OcpResult

    Raises
    ------
    LimitError
        Invalid limits, regularisation or grid.
    OcpError
        Ipopt did not converge (its return status is in the message).
    """
    import casadi as ca

    length, v_max, a_max, u_max = check_limits(length_m, v_max, a_max, u_max)
    if not isinstance(n_intervals, int) or n_intervals < 8:
        raise LimitError(f"grid intervals n_intervals = {n_intervals!r} should be an integer "
                         "of at least 8")
    max_seconds = check_positive("time limit max_seconds", max_seconds, "s")
    w_max = v_max * v_max
    if isinstance(regularisation, StartSpeed):
        closed_form = plan_profile(length, v_max, a_max, u_max, regularisation=regularisation)
        w_end, eps = regularisation.w0 / w_max, 0.0
    elif isinstance(regularisation, CostEpsilon):
        closed_form = plan_profile(length, v_max, a_max, u_max)
        w_end, eps = 0.0, regularisation.eps / w_max
    else:
        raise LimitError(f"regularisation = {regularisation!r} should be a StartSpeed or a "
                         "CostEpsilon")

    n = n_intervals
    dx = 1.0 / n                              # scaled grid step
    c_w = 2.0 * a_max * length / w_max        # d w^/d s^ = c_w a^
    c_a = u_max * length / a_max              # d a^/d s^ = c_a u^
    opti = ca.Opti()
    W = opti.variable(n + 1)
    A = opti.variable(n + 1)
    U = opti.variable(n)
    opti.subject_to(A[1:] == A[:-1] + c_a * U * dx)
    opti.subject_to(W[1:] == W[:-1] + c_w * A[:-1] * dx + 0.5 * c_w * c_a * U * dx * dx)
    opti.subject_to(opti.bounded(-1.0, U, 1.0))
    opti.subject_to(opti.bounded(-1.0, A, 1.0))
    opti.subject_to(opti.bounded(w_end, W, 1.0))   # w >= w0 holds at the optimum anyway
    opti.subject_to([W[0] == w_end, W[n] == w_end, A[0] == 0.0, A[n] == 0.0])
    mid = W[:-1] + 0.5 * c_w * A[:-1] * dx + 0.125 * c_w * c_a * U * dx * dx

    def rate(x):
        # fmax keeps 1/sqrt defined at iterates that stray below the bound.
        return 1.0 / ca.sqrt(ca.fmax(x + eps, 1e-14))

    cost = ca.sum1(rate(W[:-1]) + 4.0 * rate(mid) + rate(W[1:])) * dx / 6.0
    opti.minimize(cost)
    # A neutral start: a smooth bump of w and the a, u that belong to it.
    x = np.linspace(0.0, 1.0, n + 1)
    peak = min(1.0, w_end + 0.5 * (1.0 - w_end))
    w_guess = w_end + 0.5 * (peak - w_end) * np.sin(np.pi * x) ** 2
    opti.set_initial(W, w_guess)
    opti.set_initial(A, np.clip(np.gradient(w_guess, x) / c_w, -0.9, 0.9))
    opti.set_initial(U, np.zeros(n))
    opti.solver("ipopt", {"print_time": False},
                {"print_level": 0, "sb": "yes", "tol": tolerance, "max_iter": max_iterations,
                 "acceptable_iter": 0, "max_wall_time": max_seconds})
    started = time.perf_counter()
    try:
        solution = opti.solve()
    except RuntimeError as err:
        status = opti.stats().get("return_status", "")
        raise OcpError(f"CasADi/ipopt did not solve the s-domain problem "
                       f"(L = {length!r}, v_max = {v_max!r}, a_max = {a_max!r}, "
                       f"u_max = {u_max!r}, N = {n})", status) from err
    elapsed = time.perf_counter() - started
    stats = solution.stats()
    if not stats.get("success", False):
        raise OcpError("CasADi/ipopt stopped without success", stats.get("return_status", ""))

    s = x * length
    w = np.asarray(solution.value(W)).ravel() * w_max
    a = np.asarray(solution.value(A)).ravel() * a_max
    u_scaled = np.asarray(solution.value(U)).ravel()
    switches = extract_switch_points(u_scaled, dx * length)
    reference = distinct_switch_points(closed_form)
    exact = evaluate(closed_form, s)
    return OcpResult(
        regularisation=regularisation, n_intervals=n, s=s, w=w, a=a,
        u=u_scaled * u_max, cost=float(solution.value(cost)) * length / v_max,
        switch_points=switches, closed_form=closed_form, closed_form_switch_points=reference,
        max_switch_deviation=_hausdorff(switches, reference),
        max_w_deviation=float(np.max(np.abs(w - exact.w))) / w_max,
        max_a_deviation=float(np.max(np.abs(a - exact.a))) / a_max,
        iterations=int(stats.get("iter_count", -1)), solve_time_s=elapsed,
    )


@dataclass(frozen=True)
class ConvergenceTable:
    """Rows of a convergence study; ``columns`` names the entries of each row."""

    columns: tuple[str, ...]
    rows: tuple[tuple[float, ...], ...]

    def column(self, name: str) -> np.ndarray:
        """One column as an array.

        Parameters
        ----------
        name : str
            One of ``columns``.

        Returns
        -------
        np.ndarray
        """
        return np.array([row[self.columns.index(name)] for row in self.rows])

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data.

        Returns
        -------
        dict
            ``columns`` and ``rows`` (lists; inf as ``"inf"``, NaN as ``null``).
        """
        return {"columns": list(self.columns), "rows": [json_numbers(row) for row in self.rows]}

    def to_text(self) -> str:
        """A plain fixed-width table.

        Returns
        -------
        str
        """
        head = "  ".join(f"{c:>14}" for c in self.columns)
        body = ["  ".join(f"{x:>14.6g}" for x in row) for row in self.rows]
        return "\n".join([head, *body])


def regularisation_convergence(length_m: float, v_max: float, a_max: float, u_max: float, *,
                               fractions: tuple[float, ...] = (1e-1, 1e-2, 1e-3, 1e-4),
                               kind: str = "w0", n_intervals: int = 400) -> ConvergenceTable:
    """Deviation from the pure closed form as the regularisation vanishes.

    Parameters
    ----------
    length_m, v_max, a_max, u_max : float
        As for :func:`trajgen.profile.plan_profile`.
    fractions : tuple of float
        Sizes of the regularisation, as fractions of w_max.
    kind : str
        ``"w0"`` (w0 = fraction * w_max) or ``"epsilon"`` (eps = fraction * w_max).
    n_intervals : int
        Grid intervals of every solve.

    Returns
    -------
    ConvergenceTable
        Columns: the fraction, the Hausdorff distance of the switching points to the *pure*
        closed form's [m], the largest w deviation from the pure closed form / w_max, and
        the OCP's switch deviation from its own regularised closed form [m].
    """
    length = length_m
    w_max = v_max * v_max
    pure = plan_profile(length, v_max, a_max, u_max)
    pure_switches = distinct_switch_points(pure)
    rows = []
    for fraction in fractions:
        reg = StartSpeed(fraction * w_max) if kind == "w0" else CostEpsilon(fraction * w_max)
        result = solve_ocp(length, v_max, a_max, u_max, regularisation=reg,
                           n_intervals=n_intervals)
        w_dev = float(np.max(np.abs(result.w - evaluate(pure, result.s).w))) / w_max
        rows.append((fraction, _hausdorff(result.switch_points, pure_switches), w_dev,
                     result.max_switch_deviation))
    return ConvergenceTable(("fraction", "switch_dev_pure", "w_dev_pure", "switch_dev_own"),
                            tuple(rows))


def grid_convergence(length_m: float, v_max: float, a_max: float, u_max: float, *,
                     regularisation: StartSpeed | CostEpsilon,
                     grids: tuple[int, ...] = (25, 50, 100, 200, 400)) -> ConvergenceTable:
    """Deviation from the closed form of the same regularised problem as the grid is refined.

    Parameters
    ----------
    length_m, v_max, a_max, u_max : float
        As for :func:`trajgen.profile.plan_profile`.
    regularisation : StartSpeed | CostEpsilon
        The regularised problem.
    grids : tuple of int
        The grid sizes N.

    Returns
    -------
    ConvergenceTable
        Columns: N, grid step [m], switch deviation [m], w deviation / w_max, and the
        relative cost error against the closed-form duration (``nan`` for a
        ``CostEpsilon``, whose closed-form cost is not computed).
    """
    length = length_m
    rows = []
    for n in grids:
        result = solve_ocp(length, v_max, a_max, u_max, regularisation=regularisation,
                           n_intervals=n)
        duration = result.closed_form.duration_s
        cost_error = (abs(result.cost - duration) / duration if isinstance(
            regularisation, StartSpeed) else math.nan)
        rows.append((n, length / n, result.max_switch_deviation, result.max_w_deviation,
                     cost_error))
    return ConvergenceTable(("N", "h", "switch_dev", "w_dev", "cost_rel_error"), tuple(rows))
