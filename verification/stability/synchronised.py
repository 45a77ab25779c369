"""Several robots on a common action reference (SPEC §2.4, eq. 8), with ``min`` in step 3.

The reference is ``trajgen.sync.common_reference`` (``printed_max_reference`` for the
source's ``max``), and each robot's law is ``trajgen.control.along_path_acceleration``.

Robot ``i`` needs length ``l_i`` for its action; ``k_i = l_i / l_max``;
``s_c = min_i s_i / k_i`` (progress measured from each start); robot ``i`` is driven along its
path by eq. 6-7 evaluated at its reference ``r_i = k_i s_c`` instead of its own progress:

    s_i'' = a_i(r_i) + k_v (v_i(r_i) - s_i') + k_p (r_i - s_i) + b_i(r_i).

Two facts follow from the definition and hold for every trajectory (the tests check them on
simulations): ``r_i = k_i min_j (s_j / k_j) <= k_i (s_i / k_i) = s_i``, so no robot's
reference runs ahead of its own progress; and a minimum of non-decreasing functions is
non-decreasing, so while every robot moves forward every reference is monotone. With ``max``
(SPEC's printed text) ``r_i >= s_i`` instead: the references of the free robots keep running
when one is blocked.

Each robot's profile is planned with its limits scaled by ``k_i`` (``v_m k_i``, ``a_m k_i``,
``u_m``), which is exactly the leader's profile mapped through ``s_i = k_i s_c``, so the robots
arrive together.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from trajgen.control import along_path_acceleration, path_force
from trajgen.profile import Profile, plan_profile
from trajgen.serialise import json_number
from trajgen.sync import action_set, common_reference, printed_max_reference
from verification.stability._json import json_array
from verification.stability.errors import InvalidParameterError, check_nonnegative, check_positive
from verification.stability.status import SyncStatus

__all__ = ["SyncRun", "simulate_synchronised"]


@dataclass(frozen=True)
class SyncRun:
    """A simulated synchronised action with one robot blocked for a while.

    Attributes
    ----------
    status : SyncStatus
        ``resumed`` when every robot reached its goal after the block, else ``unfinished``.
    time_s : np.ndarray, shape (n_steps,), s
    progress : np.ndarray, shape (n_steps, n), m
    speed_m_s : np.ndarray, shape (n_steps, n), m/s
    reference : np.ndarray, shape (n_steps, n), m
    halted : bool
        At the end of the block every robot was at rest (``|s_i'| < halt_speed_m_s``) short of its
        goal: the group stopped because one robot was held, not because it had finished.
    halt_time_s : float
        Time after the block started until every robot was at rest [s]; ``inf`` if never.
    max_backward_speed_m_s : float
        Largest ``-s_i'`` over the run [m/s]: 0 means no robot ever moved backwards.
    speed_reversals : int
        Number of sign changes of any ``s_i'`` beyond ``halt_speed_m_s``: oscillation.
    max_reference_lead : float
        Largest ``r_i - s_i`` [m]: <= 0 with ``min`` (the reference never leads).
    min_reference_step : float
        Smallest ``r_i[k+1] - r_i[k]`` [m]: >= 0 means monotone.
    goal_error : np.ndarray, shape (n,), m
        ``|s_i - l_i|`` at the end.
    max_slack : float
        Largest ``s_i - r_i`` [m]: how far a free robot runs past its frozen reference.
    slack_bound : float
        ``max_i sup_s F_i(s) / k_p`` [m], ``F = a + k_v v_d + b``: at rest past its reference a
        free robot satisfies ``k_p (s_i - r_i) = F_i(r_i)``, so the slack tends to at most this.
    """

    status: SyncStatus
    time_s: np.ndarray
    progress: np.ndarray
    speed_m_s: np.ndarray
    reference: np.ndarray
    halted: bool
    halt_time_s: float
    max_backward_speed_m_s: float
    speed_reversals: int
    max_reference_lead: float
    min_reference_step: float
    goal_error: np.ndarray
    max_slack: float
    slack_bound: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data (the arrays as nested lists).

        Returns
        -------
        dict
            Every field, floats by ``trajgen.serialise.json_number``.
        """
        num = json_number
        return {
            "status": str(self.status),
            "time_s": json_array(self.time_s),
            "progress": json_array(self.progress),
            "speed_m_s": json_array(self.speed_m_s),
            "reference": json_array(self.reference),
            "halted": self.halted,
            "halt_time_s": num(self.halt_time_s),
            "max_backward_speed_m_s": num(self.max_backward_speed_m_s),
            "speed_reversals": self.speed_reversals,
            "max_reference_lead": num(self.max_reference_lead),
            "min_reference_step": num(self.min_reference_step),
            "goal_error": json_array(self.goal_error),
            "max_slack": num(self.max_slack),
            "slack_bound": num(self.slack_bound),
        }


def simulate_synchronised(
    lengths: Sequence[float],
    v_max: float,
    a_max: float,
    u_max: float,
    k_p: float,
    k_v: float,
    k0: float,
    k1: float,
    k2: float,
    period_s: float,
    duration_s: float,
    blocked_robot: int | None = None,
    blocked: tuple[float, float] = (0.0, 0.0),
    mode: str = "min",
    halt_speed_m_s: float = 1e-3,
    goal_tolerance: float = 1e-3,
) -> SyncRun:
    """Simulate n robots (double integrators, sampled with hold) on the common reference.

    Parameters
    ----------
    lengths : sequence of float
        Each robot's action length ``l_i`` [m], > 0.
    v_max, a_max, u_max : float
        Limits of the longest action [m/s, m/s², 1/s²]; robot i's are scaled by ``k_i``.
    k_p, k_v : float
        Gains [1/s², 1/s].
    k0, k1, k2 : float
        Bias gains [m/s², -, 1/m].
    period_s : float
        Control period [s].
    duration_s : float
        Simulated time [s].
    blocked_robot : int, optional
        Index of the robot held still over ``blocked``.
    blocked : tuple of float
        ``(t_start, t_end)`` [s].
    mode : {"min", "max"}
        Step 3 of eq. 8.
    halt_speed_m_s : float
        Speed below which a robot counts as stopped [m/s].
    goal_tolerance : float
        Distance to the goal that counts as arrived [m].

    Returns
    -------
    SyncRun

    Examples
    --------
    >>> run = simulate_synchronised([0.6, 0.3], 0.5, 1.0, 16.0, 100.0, 20.0, 0.2, 5.0, 20.0,
    ...                             0.002, 6.0, blocked_robot=0, blocked=(1.0, 2.5))
    >>> str(run.status), run.halted, run.speed_reversals
    ('resumed', True, 0)
    """
    lengths_arr = np.asarray(lengths, dtype=float)
    for i, length in enumerate(lengths_arr):
        check_positive(f"lengths[{i}]", length, "m")
    k_p = check_nonnegative("k_p", k_p, "1/s^2")
    k_v = check_nonnegative("k_v", k_v, "1/s")
    period_s = check_positive("period", period_s, "s")
    n = lengths_arr.size
    if blocked_robot is not None and not 0 <= blocked_robot < n:
        raise InvalidParameterError(f"blocked_robot {blocked_robot!r} should be in [0, {n})")
    if mode not in ("min", "max"):
        raise InvalidParameterError(f"mode {mode!r} should be 'min' or 'max'")
    halt_speed = halt_speed_m_s
    scale = lengths_arr / lengths_arr.max()
    profiles: list[Profile] = [
        plan_profile(length, v_max * k, a_max * k, u_max)
        for length, k in zip(lengths_arr, scale, strict=True)
    ]
    n_steps = int(round(duration_s / period_s))
    s = np.zeros(n)
    v = np.zeros(n)
    progress = np.empty((n_steps + 1, n))
    speed = np.empty((n_steps + 1, n))
    reference = np.empty((n_steps + 1, n))
    action = action_set(lengths_arr.tolist(), name="synchronised")
    ratios = np.asarray(action.ratios)
    reference_of = common_reference if mode == "min" else printed_max_reference
    for k in range(n_steps + 1):
        r = ratios * reference_of(action, s)
        progress[k], speed[k], reference[k] = s, v, r
        if k == n_steps:
            break
        u = np.empty(n)
        for i, prof in enumerate(profiles):
            u[i] = along_path_acceleration(prof, float(s[i]), float(v[i]), k_v, k0, k1, k2,
                                           reference=float(r[i]), k_p=k_p)
        s, v = s + period_s * v + 0.5 * period_s**2 * u, v + period_s * u
        t_next = (k + 1) * period_s
        if blocked_robot is not None and blocked[0] <= t_next <= blocked[1]:
            s[blocked_robot] = progress[k, blocked_robot]
            v[blocked_robot] = 0.0
    time = np.arange(n_steps + 1) * period_s
    in_block = (time >= blocked[0]) & (time <= blocked[1])
    halted, halt_time = False, float("inf")
    if blocked_robot is not None and in_block.any():
        short = np.all(np.abs(progress - lengths_arr) > goal_tolerance, axis=1)
        at_rest = np.all(np.abs(speed) < halt_speed, axis=1) & in_block & short
        halted = bool(at_rest[np.flatnonzero(in_block)[-1]])
        hits = np.flatnonzero(at_rest)
        if hits.size:
            halt_time = float(time[hits[0]] - blocked[0])
    signs = np.where(speed > halt_speed, 1, np.where(speed < -halt_speed, -1, 0))
    reversals = 0
    for i in range(n):
        nz = signs[:, i][signs[:, i] != 0]
        reversals += int(np.count_nonzero(np.diff(nz)))
    goal_error = np.abs(progress[-1] - lengths_arr)
    return SyncRun(
        status=SyncStatus.RESUMED if np.all(goal_error < goal_tolerance)
        else SyncStatus.UNFINISHED,
        time_s=time,
        progress=progress,
        speed_m_s=speed,
        reference=reference,
        halted=halted,
        halt_time_s=halt_time,
        max_backward_speed_m_s=float(max(0.0, -np.min(speed))),
        speed_reversals=reversals,
        max_reference_lead=float(np.max(reference - progress)),
        min_reference_step=float(np.min(np.diff(reference, axis=0))),
        goal_error=goal_error,
        max_slack=float(np.max(progress - reference)),
        slack_bound=max(
            float(np.max(path_force(p, np.linspace(p.s0, p.s_f, 4001), k_v, k0, k1, k2)))
            for p in profiles
        )
        / k_p
        if k_p > 0
        else math.inf,
    )
