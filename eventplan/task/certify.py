"""Every event's gains certified by :mod:`verification.stability` when a task is loaded.

For each path motion of the task's nominal cycle (the events fired one at a time in the
supervisor's deterministic order, from the initial marking until it comes back, each arm
starting where its previous motion ended), the analysis checks, with the motion's own
length, limits, gains and bias:

- the sampled loop (period ``PERIOD_S``, one sample of delay) and the continuous law stable;
- ``k_v > sqrt(u_m)`` (the tracking-error condition of eq. 6–7) and the goal condition
  ``k_v sqrt(u_m) + k0 k1 k2 > u_m``;
- the blocked-arm force ``|Λ n| (a_m + k_v v_m + k0)`` (task-space inertia along the path,
  payload included while the arm holds the workpiece, the larger at the two ends) at most
  the force the torque limits allow along the path at both ends:
  ``min_j (τ_max,j − |g_j(q)|) / |J_j(q)ᵀ n|``.

A failing inequality raises :class:`TaskError` naming the event, the arm, the inequality and
its numbers, unless the caller allows unsafe gains (``--allow-unsafe``).

For a motion that holds the workpiece the certificate also gives the range of payload mass
errors of the controller's model with which the motion starts from rest
(:func:`verification.stability.payload_start_range`): at the start only the bias drives the
arm (``k0 f(L)``; for a synchronised step the capped pacer's ``k_i k0 f(l_max)``, the
least it gets). It is a figure, not a condition: the task's own model is exact.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from eventplan.task.errors import TaskError
from eventplan.task.model import Motion, TaskModel
from eventplan.task.reach import arm_model, solve_pose
from petrikit.supervisor import complete, initial_state, start, startable
from trajgen.control import default_bias_shape
from trajgen.serialise import json_number
from verification.robot import Payload, Puma560
from verification.stability import PayloadStartRange, Stability, analyse, payload_start_range

__all__ = ["PERIOD_S", "Certificate", "NominalMotion", "certify", "nominal_motions",
           "payload_start_interval"]

#: The control period and delay the certificates assume (the plant runs at 1 kHz).
PERIOD_S = 1e-3
DELAY_SAMPLES = 1


@dataclass(frozen=True)
class NominalMotion:
    """One path motion of the nominal cycle.

    Attributes
    ----------
    transition : str
        Its event.
    arm : str
        The arm.
    start_pose, goal_pose : str
        Where it starts (the arm's previous target) and the pose it goes to.
    holding : bool
        Whether the arm holds the workpiece during it.
    firing, step : int
        Which firing of the nominal cycle it belongs to (0 the first) and which step of its
        event's row: the motions of one synchronised step share both.
    """

    transition: str
    arm: str
    start_pose: str
    goal_pose: str
    holding: bool
    firing: int = 0
    step: int = 0


@dataclass(frozen=True)
class Certificate:
    """The analysis' figures for one nominal motion.

    Attributes
    ----------
    motion : NominalMotion
        The motion certified.
    length_m : float, m
        Its path length.
    stable : bool
        The continuous and sampled loops and the event-based law are stable.
    kv_min : float
        sqrt(u_m) [1/s], to be exceeded by k_v.
    goal_condition : float
        ``k_v sqrt(u_m) + k0 k1 k2 - u_m`` [1/s²], > 0 required.
    mass_kg : float, kg
        Task-space inertia along the path (the larger end).
    stall_force_n : float, N
        The blocked-arm force bound.
    force_allowed_n : float, N
        What the torque limits allow along the path (the smaller end).
    payload_start : PayloadStartRange or None
        For a motion that holds the workpiece, the payload mass errors it starts with; None
        otherwise.
    """

    motion: NominalMotion
    length_m: float
    stable: bool
    kv_min: float
    goal_condition: float
    mass_kg: float
    stall_force_n: float
    force_allowed_n: float
    payload_start: PayloadStartRange | None = None

    def violations(self, k_v: float) -> list[str]:
        """The inequalities this motion breaks, each with its numbers.

        Parameters
        ----------
        k_v : float
            The event's velocity gain [1/s].

        Returns
        -------
        list of str
            Empty when certified.
        """
        out = []
        if not self.stable:
            out.append("the loop is not stable (eventplan stability gives the verdicts)")
        if not k_v > self.kv_min:
            out.append(f"k_v = {k_v:g} 1/s should exceed sqrt(u_m) = {self.kv_min:.4g} 1/s")
        if not self.goal_condition > 0:
            out.append(f"goal condition k_v sqrt(u_m) + k0 k1 k2 - u_m = "
                       f"{self.goal_condition:.4g} 1/s^2 should be > 0")
        if not self.stall_force_n <= self.force_allowed_n:
            out.append(f"blocked-arm force {self.mass_kg:.1f} kg x (a_m + k_v v_m + k0) = "
                       f"{self.stall_force_n:.1f} N exceeds the {self.force_allowed_n:.1f} N "
                       "the torque limits allow along the path")
        return out

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready figures.

        Returns
        -------
        dict
            The motion and every figure.
        """
        m = self.motion
        return {"transition": m.transition, "arm": m.arm, "from": m.start_pose,
                "to": m.goal_pose, "holding": m.holding,
                "length_m": json_number(self.length_m), "stable": self.stable,
                "kv_min": json_number(self.kv_min),
                "goal_condition": json_number(self.goal_condition),
                "mass_kg": json_number(self.mass_kg),
                "stall_force_n": json_number(self.stall_force_n),
                "force_allowed_n": json_number(self.force_allowed_n),
                "payload_start": (None if self.payload_start is None
                                  else self.payload_start.to_dict())}


def nominal_motions(task: TaskModel) -> tuple[NominalMotion, ...]:
    """The path motions of one nominal cycle, in order.

    Parameters
    ----------
    task : TaskModel
        The task.

    Returns
    -------
    tuple of NominalMotion
        Every path motion fired until the marking comes back (at most 10 000 firings).
    """
    net = task.net
    state = initial_state(net)
    last = dict(task.idle)
    holding = dict.fromkeys(task.idle, False)
    motions = []
    for firing in range(10_000):
        options = startable(net, state)
        if not options:
            break
        t = options[0]
        row = task.events[net.transition_ids[t]]
        for index, step in enumerate(row.steps):
            if step.motion in (Motion.CARTESIAN, Motion.JOINT):
                for arm, target in zip(step.arms, step.targets, strict=True):
                    if target != last[arm]:
                        motions.append(NominalMotion(row.transition, arm, last[arm], target,
                                                     holding[arm], firing, index))
                    last[arm] = target
            elif step.motion is Motion.GRIPPER_CLOSE:
                holding.update(dict.fromkeys(step.arms, True))
            elif step.motion is Motion.GRIPPER_OPEN:
                holding.update(dict.fromkeys(step.arms, False))
        state = complete(net, start(net, state, t), t)
        if np.array_equal(state.marking, net.initial_marking) and motions:
            break
    return tuple(motions)


def _payload(task: TaskModel) -> Payload:
    wp = task.workpiece
    arm = task.arms[0]
    com = np.array([0.0, 0.0, arm.tool_length_m])
    return Payload(wp.mass_kg, com, np.eye(3) * wp.mass_kg * wp.size_m ** 2 / 6.0)


def _along(model: Puma560, q: np.ndarray, n: np.ndarray) -> tuple[float, float]:
    """(|Λ n| [kg], the force the torque limits allow along n [N]) at q."""
    lam = model.inertia_x(q)[:3, :3]
    mass = float(np.linalg.norm(lam @ n))
    lever = np.abs(model.jacob0(q)[:3].T @ n)
    room = model.tau_max - np.abs(model.gravload(q))
    allowed = float(np.min(np.where(lever > 1e-12, room / np.maximum(lever, 1e-12), np.inf)))
    return mass, allowed


def _ends(task: TaskModel, motion: NominalMotion) -> tuple[np.ndarray, np.ndarray]:
    """The motion's start and goal tool points [m] (the vision poses at the workpiece's
    start)."""
    at = task.workpiece.start_m
    return (task.poses[motion.start_pose].transform(at)[:3, 3],
            task.poses[motion.goal_pose].transform(at)[:3, 3])


def certify(task: TaskModel) -> tuple[Certificate, ...]:
    """Certify the gains of every nominal motion.

    Parameters
    ----------
    task : TaskModel
        The task.

    Returns
    -------
    tuple of Certificate
        One per nominal motion (whether it passes or not: see :meth:`Certificate.violations`).
    """
    models = {arm.name: arm_model(arm) for arm in task.arms}
    payload = _payload(task)
    motions = nominal_motions(task)
    points = [_ends(task, m) for m in motions]
    lengths = [float(np.linalg.norm(p1 - p0)) for p0, p1 in points]
    out = []
    for k, motion in enumerate(motions):
        row = task.events[motion.transition]
        start_pose, goal_pose = task.poses[motion.start_pose], task.poses[motion.goal_pose]
        model = models[motion.arm].with_payload(payload if motion.holding else None)
        (p0, p1), length = points[k], lengths[k]
        if length < 1e-4:
            continue
        n = (p1 - p0) / length
        q_ends = [solve_pose(task, pose, model=model).q_rad for pose in (start_pose, goal_pose)]
        ends = [_along(model, q, n) for q in q_ends]
        g, lim, b = row.gains, row.limits, row.bias
        start = None
        if motion.holding:
            # a synchronised step's pacer gets its ratio of the bias on the common scale
            l_max = (max(lengths[j] for j, m in enumerate(motions)
                         if (m.firing, m.step) == (motion.firing, motion.step))
                     if row.synchronised else length)
            drive = length / l_max * b.k0 * float(default_bias_shape(l_max, b.k1, b.k2))
            start = payload_start_range(models[motion.arm], payload, q_ends[0], n, drive)
        mass = max(m for m, _ in ends)
        allowed = min(f for _, f in ends)
        report = analyse(g.k_p, g.k_v, PERIOD_S, DELAY_SAMPLES, length, lim.v_max, lim.a_max,
                         lim.u_max, b.k0, b.k1, b.k2, mass, allowed)
        out.append(Certificate(
            motion=motion, length_m=length, stable=report.status is Stability.STABLE,
            kv_min=math.sqrt(lim.u_max),
            goal_condition=g.k_v * math.sqrt(lim.u_max) + b.k0 * b.k1 * b.k2 - lim.u_max,
            mass_kg=mass, stall_force_n=mass * (lim.a_max + g.k_v * lim.v_max + b.k0),
            force_allowed_n=allowed, payload_start=start))
    return tuple(out)


def payload_start_interval(certificates: tuple[Certificate, ...]
                           ) -> tuple[float, float] | None:
    """The payload mass errors with which every motion that holds the workpiece starts.

    Parameters
    ----------
    certificates : tuple of Certificate
        From :func:`certify`.

    Returns
    -------
    (float, float) or None
        The open interval ``(low, high)`` common to every holding motion's
        ``payload_start``; None when no motion holds the workpiece.
    """
    ranges = [c.payload_start for c in certificates if c.payload_start is not None]
    if not ranges:
        return None
    return max(r.low for r in ranges), min(r.high for r in ranges)


def check_certificates(task: TaskModel, certificates: tuple[Certificate, ...]) -> None:
    """Raise on the first motion whose gains are not certified.

    Parameters
    ----------
    task : TaskModel
        The task.
    certificates : tuple of Certificate
        From :func:`certify`.

    Raises
    ------
    TaskError
        Naming the event, the arm, the motion and every inequality it breaks.
    """
    for cert in certificates:
        problems = cert.violations(task.events[cert.motion.transition].gains.k_v)
        if problems:
            m = cert.motion
            raise TaskError(f"{task.source}: events.{m.transition}: gains not certified for "
                            f"{m.arm} {m.start_pose} -> {m.goal_pose}: " + "; ".join(problems)
                            + " (--allow-unsafe runs it anyway)")
