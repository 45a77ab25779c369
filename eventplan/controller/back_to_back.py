"""Back-to-back: the generated C, the generated Python and the reference controller (issue 10 §2).

The reference is the pipeline of :mod:`eventplan.controller.law` (``arm_state ->
event_reference | reference | hold -> task_acceleration -> arm_torque``) on the
:mod:`verification.robot` model; the generated controllers are
:class:`eventplan.controller.generated.GeneratedController` over the C and the Python
printed from one description. For one input (an arm, a step, q, qd):

- the C and the Python agree bit for bit: every output (torques, task acceleration,
  twist, tool point, s, reference, flags) is the same double;
- each agrees with the reference to ``1e-12`` relative, in the max norm with a floor:
  ``|x_gen - x_ref|_inf <= 1e-12 max(|x_ref|_inf, 1)`` for the torques [N m] and for the
  task-space acceleration ``u`` [m/s², rad/s²] (u is compared too because saturation would
  hide a difference in the torque).

A step planned from a located vision target (the carry task's t1 and t2) is given a target
too (:func:`target_cases`): inside the task's region, on its faces and corners, one ulp
outside, far outside, NaN and ±inf in one coordinate. The generated step's
``FLAG_TARGET_RANGE`` must be set exactly where the reference's rule
(:meth:`codegen.controller_model.TargetRegion.contains`) refuses the target, and the outputs
(the brake, or the step as without a target) agree as above.

The inputs are the carry task's real steps (:func:`carry_steps`: each arm's Cartesian
steps, planned with :func:`~eventplan.controller.paths.plan_arm_path` from pose to pose with
the event's limits, gains and bias, and the runner's bound on the velocity reference for an
unsynchronised step) and configurations near them: the analytic inverse kinematics of poses
along the path (:func:`path_configurations`), plus a perturbation, or of poses up to
:data:`OFF_PATH_M` beside it, where the event-based law's bound on its velocity reference
``V_d + (k_p / k_v)(X_d - X)`` (:func:`eventplan.controller.law.bounded_velocity_reference`)
is active. Each step is compared with its bound and without it (the same path with
``speed_limit_m_s`` None), so that the printed bound and eq. 6 as printed are both covered;
``bound_active`` counts the inputs where the reference bounds the velocity reference.

The common reference of a synchronised step is compared too (:func:`advance_cases`,
:func:`compare_advance`): ``<prefix>_advance`` and ``<prefix>_group_reference`` of the C and
the Python against :func:`eventplan.controller.sync.advance` (on trajgen's action set and
common profile) and :meth:`GroupReference.reference`, two cycles per case (the second from
the reference's state after the first, capped or not). The same tolerance: the printed
statements are the reference's IEEE operations in its order, compiled with
``-ffp-contract=off``, so the two agree exactly where numpy evaluates the same expression
the same way; ``1e-12`` leaves room for a reassociation of a few roundings (a few ulps of
quantities of order ``l_max``, ``v_max``, ``a_max``: ~1e-15 relative) and is still nine
orders below any visible difference in a reference (a micrometre on a metre-long step).
A different cap decision or pacer is a failure whatever the numbers.

So is the follow rule (:func:`follow_cases`, :func:`compare_follow`): ``<prefix>_follow`` of
the C and the Python must give :func:`eventplan.controller.sync.follow`'s leader and the
bits of its offset (the rule compares squared norms summed in the same order: no tolerance),
and the progress estimate (:func:`estimate_cases`, :func:`compare_estimate`):
``<prefix>_estimate`` must give :func:`eventplan.controller.sync.estimate_progress`'s bits.
"""

from __future__ import annotations

import dataclasses
import struct
from dataclasses import dataclass
from enum import StrEnum
from typing import Any

import numpy as np

from codegen.controller_model import ArmConstants, TargetRegion
from codegen.controller_program import FLAG_TARGET_RANGE
from eventplan.controller.generated import GeneratedController, GroupState, sync_group_data
from eventplan.controller.law import (
    LocatedTarget,
    Reference,
    arm_state,
    arm_torque,
    bounded_velocity_reference,
    event_reference,
    hold_acceleration,
    speed_bound,
    task_acceleration,
    time_reference,
)
from eventplan.controller.paths import ArmPath, plan_arm_path
from eventplan.controller.sync import (
    FOLLOW_ENGAGE_M,
    FOLLOW_RELEASE_M,
    PROGRESS_GAIN,
    SYNC_LEAD_M,
    GroupReference,
    ProgressEstimate,
    advance,
    estimate_progress,
    follow,
    start_group,
)
from eventplan.task.model import Bias, Gains, Motion, TaskModel
from trajgen.profile import Profile
from trajgen.serialise import json_number
from verification.robot import IKStatus, Puma560, ikine_a

__all__ = ["OFF_PATH_M", "RELATIVE_TOLERANCE", "AdvanceCase", "AdvanceComparison",
           "BackToBackResult", "CarryStep", "Comparison", "Status", "advance_cases",
           "back_to_back", "bound_is_active", "carry_steps", "compare", "compare_advance",
           "compare_estimate", "compare_follow", "estimate_cases", "follow_cases",
           "path_configurations", "reference_step", "target_cases"]

#: Agreement required between a generated controller and the reference (relative, max norm).
RELATIVE_TOLERANCE = 1e-12

#: How far beside its path an input's tool point may be [m]: an arm pushed off its path and
#: let go (block-free's 147 mm), where the velocity reference's bound is active.
OFF_PATH_M = 0.2


@dataclass(frozen=True, eq=False)
class CarryStep:
    """One arm's Cartesian step of a task, as the runner plans it.

    Attributes
    ----------
    transition : str
        The event.
    arm : int
        The arm's index.
    path : ArmPath
        The planned path (with the runner's ``speed_limit_m_s`` for an unsynchronised step).
    gains : Gains
    bias : Bias
    target_m : np.ndarray, shape (3,), m, or None
        The located workpiece the path was planned from, when its goal is a vision pose.
    """

    transition: str
    arm: int
    path: ArmPath
    gains: Gains
    bias: Bias
    target_m: np.ndarray | None = None


def carry_steps(task: TaskModel) -> tuple[CarryStep, ...]:
    """Every Cartesian step of a task, each arm starting from its idle pose.

    Parameters
    ----------
    task : TaskModel
        The task (the workpiece at its start position stands for the vision's location).

    Returns
    -------
    tuple of CarryStep
        In event order.
    """
    names = [arm.name for arm in task.arms]
    location = np.asarray(task.workpiece.start_m, dtype=float)
    at = {arm.name: task.poses[task.idle[arm.name]] for arm in task.arms}
    steps = []
    for transition, row in task.events.items():
        for step in row.steps:
            if step.motion is not Motion.CARTESIAN:
                continue
            for arm, target in zip(step.arms, step.targets, strict=True):
                start, goal = at[arm], task.poses[target]
                # the runner's bound: a synchronised step keeps eq. 6 as printed
                bound = None if row.synchronised else speed_bound(row.limits, row.gains,
                                                                  row.bias)
                path = plan_arm_path(
                    arm, start.transform(location if start.from_vision else None),
                    goal.transform(location if goal.from_vision else None), row.limits,
                    bound)
                at[arm] = goal
                if path is not None:
                    steps.append(CarryStep(transition, names.index(arm), path, row.gains,
                                           row.bias, location if goal.from_vision else None))
    return tuple(steps)


def path_configurations(model: Puma560, path: ArmPath, ik_config: str, n: int = 11,
                        overshoot: float = 0.05, offsets_m: np.ndarray | None = None
                        ) -> np.ndarray:
    """Joint angles of poses along a path (analytic inverse kinematics).

    Parameters
    ----------
    model : Puma560
        The controller's model of the arm (tool included).
    path : ArmPath
        The path.
    ik_config : str
        The arm's configuration flags.
    n : int
        Number of poses, evenly in s over ``[-overshoot L, (1 + overshoot) L]``: the tool
        point on the segment's line (past its ends too), the orientation held at the ends.
    overshoot : float
        Fraction of L before the start and past the goal.
    offsets_m : np.ndarray, shape (n, 3), m, optional
        Added to each pose's tool point (an arm beside its path); default none.

    Returns
    -------
    np.ndarray, shape (m, 6), rad
        The solutions found (m <= n).
    """
    out = []
    shifts = np.zeros((n, 3)) if offsets_m is None else np.asarray(offsets_m, dtype=float)
    for s, shift in zip(np.linspace(-overshoot * path.s_f, (1.0 + overshoot) * path.s_f, n),
                        shifts, strict=True):
        position, rotation = path.pose_at(float(s))
        if path.segment is not None:
            # on the segment's line past both ends too (pose_at holds the ends): an arm pushed
            # behind its start or past its goal, where the reference clips and the arm does not
            position = path.p0_m + float(s) * path.segment.direction_cosines
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = rotation, position + shift
        solution = ikine_a(model, T, ik_config)
        if solution.status is IKStatus.OK:
            out.append(solution.q)
    return np.array(out).reshape(-1, 6)


def reference_step(model: Puma560, step: CarryStep, q_rad: np.ndarray, qd_rad_s: np.ndarray,
                   mode: str = "event", ref: Reference | None = None,
                   hold_pose: np.ndarray | None = None, time_profile: Profile | None = None,
                   t_s: float = 0.0, target: LocatedTarget | None = None,
                   follow_m: np.ndarray | None = None) -> tuple[np.ndarray, bool, np.ndarray]:
    """The reference pipeline of :mod:`eventplan.controller.law` for one input.

    Parameters
    ----------
    model : Puma560
        The controller's model (payload included when one is held).
    step : CarryStep
        The step.
    q_rad, qd_rad_s : np.ndarray, shape (6,)
        Measured joint angles [rad] and rates [rad/s].
    mode : {"event", "reference", "hold", "time"}
        The source of the reference.
    ref : Reference, optional
        The given reference (mode "reference").
    hold_pose : np.ndarray, shape (4, 4), optional
        The pose held (mode "hold").
    time_profile : Profile, optional
        The path's length planned in time (mode "time").
    t_s : float
        Time since the step started [s] (mode "time").
    target : LocatedTarget, optional
        The located target the step was planned from (refused: the safe stop's brake).
    follow_m : np.ndarray, shape (3,), optional
        Mode "reference": a follower's offset of the desired point [m, world].

    Returns
    -------
    tau_n_m : np.ndarray, shape (6,), N m
    saturated : bool
    u : np.ndarray, shape (6,)
        The task-space acceleration [m/s², rad/s²].
    """
    state = arm_state(model, q_rad, qd_rad_s)
    if mode == "hold":
        assert hold_pose is not None
        u = hold_acceleration(hold_pose, state, step.gains, target)
    else:
        if mode == "event":
            s = step.path.measure(state.position_m, state.rotation)
            ref = event_reference(step.path, s, step.bias)
        elif mode == "time":
            assert time_profile is not None
            ref = time_reference(t_s, time_profile)
        assert ref is not None
        # the bound on the velocity reference is the event mode's: the runner gives a path
        # with a limit only to an unsynchronised event-based step, whose reference is
        # event_reference's; a given reference (a synchronised step's, or eq. 5's) keeps the
        # law as printed (the same formula), as the generated MODE_REFERENCE does
        u = task_acceleration(step.path, ref, state, step.gains, event_based=mode == "event",
                              target=target, follow_m=follow_m if mode == "reference" else None)
    tau, saturated = arm_torque(model, state, u)
    return tau, saturated, u


@dataclass(frozen=True)
class Comparison:
    """One input through the C, the Python and the reference.

    Attributes
    ----------
    bit_exact : bool
        Every output of the C equals the Python's.
    tau_error, u_error : float
        The larger of the two generated controllers' relative errors against the reference
        (max norm, floor 1) on the torques and on the task acceleration.
    flags : int
        The step's flags (the same in C and Python when ``bit_exact``).
    target_flag_agrees : bool
        ``FLAG_TARGET_RANGE`` set in both generated steps exactly when the reference's rule
        refuses the target (True without a target when neither sets it).
    """

    bit_exact: bool
    tau_error: float
    u_error: float
    flags: int
    target_flag_agrees: bool = True


def _relative(x: np.ndarray, ref: np.ndarray) -> float:
    return float(np.max(np.abs(x - ref)) / max(float(np.max(np.abs(ref))), 1.0))


def compare(c: GeneratedController, py: GeneratedController, model: Puma560, step: CarryStep,
            q_rad: np.ndarray, qd_rad_s: np.ndarray, mode: str = "event",
            ref: Reference | None = None, hold_pose: np.ndarray | None = None,
            time_profile: Profile | None = None, t_s: float = 0.0,
            target: LocatedTarget | None = None, follow_m: np.ndarray | None = None
            ) -> Comparison:
    """Run one input through both generated controllers and the reference.

    Parameters
    ----------
    c, py : GeneratedController
        The generated C and the generated Python, for the same arms.
    model : Puma560
        The reference's model of ``step.arm`` (payload as set in both controllers).
    step : CarryStep
        The step.
    q_rad, qd_rad_s : np.ndarray, shape (6,)
        Measured joint angles [rad] and rates [rad/s].
    mode : {"event", "reference", "hold", "time"}
        The source of the reference.
    ref : Reference, optional
        Mode "reference".
    hold_pose : np.ndarray, shape (4, 4), optional
        Mode "hold".
    time_profile : Profile, optional
        Mode "time": the path's length planned in time.
    t_s : float
        Mode "time": time since the step started [s].
    target : LocatedTarget, optional
        The located target the step was planned from: its position goes to the generated
        steps (whose region is the one printed into them), the whole to the reference.
    follow_m : np.ndarray, shape (3,), optional
        Mode "reference": a follower's offset of the desired point [m, world].

    Returns
    -------
    Comparison
    """
    outputs = []
    target_m = None if target is None else np.asarray(target.position_m, dtype=float)
    for ctl in (c, py):
        if mode == "event":
            ctl.event_torque(step.arm, step.path, step.gains, step.bias, q_rad, qd_rad_s,
                             target_m)
        elif mode == "reference":
            assert ref is not None
            ctl.reference_torque(step.arm, step.path, ref, step.gains, q_rad, qd_rad_s,
                                 target_m, follow_m)
        elif mode == "time":
            assert time_profile is not None
            ctl.time_torque(step.arm, step.path, time_profile, t_s, step.gains, q_rad, qd_rad_s,
                            target_m)
        else:
            assert hold_pose is not None
            ctl.hold_torque(step.arm, hold_pose, step.gains, q_rad, qd_rad_s, target_m)
        outputs.append(ctl.output())
    tau_ref, _, u_ref = reference_step(model, step, q_rad, qd_rad_s, mode, ref, hold_pose,
                                       time_profile, t_s, target, follow_m)
    errors = [(_relative(np.array(o["tau"]), tau_ref), _relative(np.array(o["u"]), u_ref))
              for o in outputs]
    refused = target is not None and not target.accepted
    return Comparison(bit_exact=_same(outputs[0], outputs[1]),
                      tau_error=max(e[0] for e in errors), u_error=max(e[1] for e in errors),
                      flags=int(outputs[0]["flags"]),
                      target_flag_agrees=all(bool(o["flags"] & FLAG_TARGET_RANGE) == refused
                                             for o in outputs))


def _same(a: dict[str, Any], b: dict[str, Any]) -> bool:
    """Every output of two generated steps the same double (NaN equal to NaN, -0.0 not 0.0)."""
    return a.keys() == b.keys() and all(
        np.array(a[k], dtype=float).tobytes() == np.array(b[k], dtype=float).tobytes()
        for k in a)


def target_cases(region: TargetRegion | None, rng: np.random.Generator,
                 centre_m: np.ndarray) -> np.ndarray:
    """Located targets for a vision-planned step: inside, on the boundary, just and far
    outside the region, NaN and ±inf.

    Parameters
    ----------
    region : TargetRegion or None
        The task's region (None: targets around ``centre_m``, all refused by the rule).
    rng : np.random.Generator
    centre_m : np.ndarray, shape (3,), m
        Where the task's workpiece starts (the centre of the draws without a region).

    Returns
    -------
    np.ndarray, shape (11, 3), m
        Uniform inside, a corner, a point on a face, the upper and lower corner one ulp
        outside on one axis, 1 m outside, NaN, +inf and -inf in one coordinate, and the
        start.
    """
    lo = centre_m - 0.05 if region is None else np.asarray(region.min_m, dtype=float)
    hi = centre_m + 0.05 if region is None else np.asarray(region.max_m, dtype=float)
    axis = int(rng.integers(3))
    inside = rng.uniform(lo, hi)
    corner = np.where(rng.integers(2, size=3) == 1, hi, lo)
    face = inside.copy()
    face[axis] = hi[axis] if rng.integers(2) else lo[axis]
    above, below = hi.copy(), lo.copy()
    above[axis] = np.nextafter(hi[axis], np.inf)
    below[axis] = np.nextafter(lo[axis], -np.inf)
    far = inside.copy()
    far[axis] = hi[axis] + 1.0
    bad = []
    for value in (np.nan, np.inf, -np.inf):
        point = inside.copy()
        point[axis] = value
        bad.append(point)
    return np.array([inside, rng.uniform(lo, hi), corner, face, above, below, far, *bad,
                     np.asarray(centre_m, dtype=float)])


class Status(StrEnum):
    """``pass``: every input bit-exact between C and Python and within the tolerance."""

    PASS = "pass"
    FAIL = "fail"


@dataclass(frozen=True)
class BackToBackResult:
    """The ``back_to_back`` check's verdict and figures.

    Attributes
    ----------
    status : Status
    examples : int
        Inputs compared.
    mismatches : int
        Inputs where the C and the Python differ in any bit.
    max_tau_error, max_u_error : float
        Largest relative error against the reference (max norm, floor 1).
    tolerance : float
        :data:`RELATIVE_TOLERANCE`.
    advance_examples : int
        Common-reference cases compared (two cycles each).
    target_examples : int
        Inputs of vision-planned steps given a located target (:func:`target_cases`).
    targets_refused : int
        Of those, the ones the reference's rule refuses (the safe stop).
    target_flag_mismatches : int
        Inputs where a generated step's ``FLAG_TARGET_RANGE`` and the rule disagree.
    bound_examples : int
        Inputs of a step with a bound on its velocity reference (``speed_limit_m_s``).
    bound_active : int
        Of those, the ones where the reference bounds it (the tool beside its path).
    off_path_examples : int
        Inputs whose tool point was placed up to :data:`OFF_PATH_M` beside the path.
    advance_mismatches : int
        Cycles where the C and the Python advance differ in any bit.
    advance_capped : int
        Cycles where the reference's cap held (the pacer's branch).
    max_advance_error : float
        Largest relative error of the generated state and the arms' references against
        eventplan's advance (inf: another cap decision, pacer, or a flag).
    follow_examples : int
        Cycles of the follow rule compared (:func:`follow_cases`).
    follow_mismatches : int
        Of those, the ones where the C's or the Python's leader or offset is not the
        reference's, bit for bit.
    follow_leaders : int
        Of those, the ones with a leader (the offset given to the followers).
    estimate_examples : int
        Cycles of the progress estimate compared (:func:`estimate_cases`).
    estimate_mismatches : int
        Of those, the ones where the C's or the Python's estimate is not the reference's,
        bit for bit, or is flagged.
    """

    status: Status
    examples: int
    mismatches: int
    max_tau_error: float
    max_u_error: float
    tolerance: float
    advance_examples: int = 0
    advance_mismatches: int = 0
    advance_capped: int = 0
    max_advance_error: float = 0.0
    target_examples: int = 0
    targets_refused: int = 0
    target_flag_mismatches: int = 0
    bound_examples: int = 0
    bound_active: int = 0
    off_path_examples: int = 0
    follow_examples: int = 0
    follow_mismatches: int = 0
    follow_leaders: int = 0
    estimate_examples: int = 0
    estimate_mismatches: int = 0

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data.

        Returns
        -------
        dict
            The fields by name.
        """
        return {"status": str(self.status), "examples": self.examples,
                "mismatches": self.mismatches,
                "max_tau_error": json_number(self.max_tau_error),
                "max_u_error": json_number(self.max_u_error),
                "tolerance": json_number(self.tolerance),
                "targets": {"examples": self.target_examples, "refused": self.targets_refused,
                            "flag_mismatches": self.target_flag_mismatches},
                "speed_bound": {"examples": self.bound_examples, "active": self.bound_active,
                                "off_path": self.off_path_examples},
                "advance": {"examples": self.advance_examples,
                            "mismatches": self.advance_mismatches,
                            "capped": self.advance_capped,
                            "max_error": json_number(self.max_advance_error)},
                "follow": {"examples": self.follow_examples,
                           "mismatches": self.follow_mismatches,
                           "leaders": self.follow_leaders},
                "estimate": {"examples": self.estimate_examples,
                             "mismatches": self.estimate_mismatches}}


@dataclass(frozen=True)
class AdvanceCase:
    """One cycle's inputs of a synchronised step's common reference.

    Attributes
    ----------
    group : GroupReference
        The state after the last cycle.
    progress : np.ndarray, shape (n,), m
        Each arm's measured s_i.
    rates : np.ndarray, shape (n,), m/s
        Each arm's measured ds_i/dt.
    gains : Gains
    bias : Bias
        The event's.
    next_progress, next_rates : np.ndarray, shape (n,)
        The second cycle's measurements [m, m/s].
    """

    group: GroupReference
    progress: np.ndarray
    rates: np.ndarray
    gains: Gains
    bias: Bias
    next_progress: np.ndarray
    next_rates: np.ndarray


_SCENARIOS = ("free", "blocked", "pushed back", "ahead", "at the lead", "anywhere")


def _measured(rng: np.random.Generator, group: GroupReference, v_max: float
              ) -> tuple[np.ndarray, np.ndarray]:
    """Measured progress around c: every arm ahead, or one blocked, pushed back, far ahead,
    at the edge of the lead, or all anywhere on (and a little past) the scale."""
    ratios = np.asarray(group.action.ratios, dtype=float)
    n, c, l_max = len(ratios), group.c, group.action.l_max
    scaled = c + rng.uniform(0.002, 0.1, n)
    rates = rng.uniform(-1.5 * v_max, 1.5 * v_max, n)
    slow = int(rng.integers(n))
    scenario = _SCENARIOS[int(rng.integers(len(_SCENARIOS)))]
    if scenario == "blocked":
        scaled[slow] = c - rng.uniform(0.0, 0.02)
        rates[slow] = (0.0, 1e-6, -1e-6)[int(rng.integers(3))]
    elif scenario == "pushed back":
        scaled[slow] = c - rng.uniform(0.005, 0.1)
        rates[slow] = -abs(rates[slow])
    elif scenario == "ahead":
        scaled[slow] = c + rng.uniform(0.1, 0.5)
    elif scenario == "at the lead":
        scaled[slow] = c - SYNC_LEAD_M + rng.uniform(-1e-5, 1e-5)
    elif scenario == "anywhere":
        scaled = rng.uniform(-0.05, l_max + 0.05, n)
    return scaled * ratios, rates


def advance_cases(task: TaskModel, examples: int = 200, seed: int = 0
                  ) -> tuple[AdvanceCase, ...]:
    """Seeded common-reference cases on the task's own steps.

    Each event's Cartesian step gives a group (:func:`~eventplan.controller.sync.start_group`
    over its arms' planned paths: two arms for a synchronised step, one otherwise), with
    the event's limits, gains and bias; the state is anywhere on the common scale (c from
    1 cm before the start to 1 cm past l_max, c' within 1.2 v_max), and the measured
    progress one of: all free and ahead, one arm blocked, pushed back, far ahead, at the
    edge of the lead, or all anywhere.

    Parameters
    ----------
    task : TaskModel
    examples : int
        Cases (spread over the groups in turn).
    seed : int

    Returns
    -------
    tuple of AdvanceCase
    """
    by_event: dict[str, list[CarryStep]] = {}
    for step in carry_steps(task):
        by_event.setdefault(step.transition, []).append(step)
    groups = []
    for transition, steps in by_event.items():
        limits = task.events[transition].limits
        # the arms of one event move in one step when it is synchronised; a group per arm
        # otherwise (n = 1 is the advance of a lone arm)
        one_step = len({s.arm for s in steps}) == len(steps) > 1
        sets = ([steps] if task.events[transition].synchronised and one_step
                else [[s] for s in steps])
        for members in sets:
            start = start_group(transition, [s.path for s in members], limits)
            groups.append((start, limits.v_max, members[0].gains, members[0].bias))
    rng = np.random.default_rng(seed)
    cases = []
    for k in range(examples if groups else 0):
        start, v_max, gains, bias_gains = groups[k % len(groups)]
        l_max = start.action.l_max
        group = GroupReference(action=start.action, profile=start.profile,
                               c=float(rng.uniform(-0.01, l_max + 0.01)),
                               c_dot=float(rng.uniform(-1.2 * v_max, 1.2 * v_max)),
                               c_ddot=0.0, capped=False)
        progress, rates = _measured(rng, group, v_max)
        next_progress, next_rates = _measured(rng, group, v_max)
        cases.append(AdvanceCase(group, progress, rates, gains, bias_gains, next_progress,
                                 next_rates))
    return tuple(cases)


@dataclass(frozen=True)
class AdvanceComparison:
    """Two cycles of one case through the C, the Python and eventplan's advance.

    Attributes
    ----------
    mismatches : int
        Cycles where the C and the Python differ in any bit (state or references).
    error : float
        Largest relative error against the reference (inf: another cap decision or pacer,
        or a flag).
    capped : int
        Cycles where the reference's cap held.
    """

    mismatches: int
    error: float
    capped: int


def _state_of(group: GroupReference) -> GroupState:
    ref = group.pacer_reference
    return GroupState(c=group.c, c_dot=group.c_dot, c_ddot=group.c_ddot, capped=group.capped,
                      pacer=-1 if group.pacer is None else group.pacer,
                      pacer_reference=(0.0, 0.0, 0.0) if ref is None else (ref.s, ref.v, ref.a))


def _bits(state: GroupState, refs: list[float]) -> bytes:
    """Every field of a generated cycle's result, as IEEE bits (so -0.0 differs from 0.0)."""
    values = [state.c, state.c_dot, state.c_ddot, float(state.capped), float(state.pacer),
              float(state.flags), *state.pacer_reference, *refs]
    return np.array(values, dtype=float).tobytes()


def _generated_cycle(ctl: GeneratedController, group: GroupReference, case: AdvanceCase,
                     progress: np.ndarray, rates: np.ndarray, dt_s: float
                     ) -> tuple[GroupState, list[float], int]:
    g = ctl.group_struct(sync_group_data(group, case.gains, case.bias, dt_s))
    out = ctl.advance(g, _state_of(group), progress, rates)
    refs: list[float] = []
    flags = out.flags
    for i in range(len(group.action.ratios)):
        ref, f = ctl.group_reference(g, out, i)
        refs += list(ref)
        flags |= f
    return out, refs, flags


def _cycle_error(out: GroupState, refs: list[float], flags: int,
                 expected: GroupReference) -> float:
    if flags or out.capped != expected.capped or (
            expected.capped and out.pacer != expected.pacer):
        return float("inf")
    got = [out.c, out.c_dot, out.c_ddot, *refs]
    want = [expected.c, expected.c_dot, expected.c_ddot]
    for i in range(len(expected.action.ratios)):
        r = expected.reference(i)
        want += [r.s, r.v, r.a]
    if expected.capped:
        pacer = expected.pacer_reference
        assert pacer is not None
        got += list(out.pacer_reference)
        want += [pacer.s, pacer.v, pacer.a]
    return _relative(np.array(got), np.array(want))


def compare_advance(c: GeneratedController, py: GeneratedController, case: AdvanceCase,
                    dt_s: float = 1e-3) -> AdvanceComparison:
    """Two cycles of the common reference through both generated controllers and
    :func:`eventplan.controller.sync.advance`; the second starts from the reference's state
    after the first (capped or not) in all three.

    Parameters
    ----------
    c, py : GeneratedController
        The generated C and Python.
    case : AdvanceCase
    dt_s : float
        The control period [s].

    Returns
    -------
    AdvanceComparison
    """
    mismatches, error, capped = 0, 0.0, 0
    group = case.group
    for progress, rates in ((case.progress, case.rates),
                            (case.next_progress, case.next_rates)):
        expected = advance(group, progress, rates, case.gains, case.bias, dt_s)
        results = [_generated_cycle(ctl, group, case, progress, rates, dt_s) for ctl in (c, py)]
        (c_out, c_refs, c_flags), (p_out, p_refs, p_flags) = results
        same = c_flags == p_flags and _bits(c_out, c_refs) == _bits(p_out, p_refs)
        mismatches += not same
        error = max(error, *(_cycle_error(o, r, f, expected) for o, r, f in results))
        capped += int(expected.capped)
        group = expected
    return AdvanceComparison(mismatches, error, capped)


def follow_cases(rng: np.random.Generator, examples: int
                 ) -> list[tuple[int | None, np.ndarray, np.ndarray]]:
    """Inputs of the follow rule: the last leader, each arm's error and path direction.

    One or two arms; each error at the thresholds' scale (0.1 mm), past them (1 mm) or far
    past (10 mm) in a random direction; in half of the two-arm cases the second arm on the
    first's shifted point give or take 0.1 mm (a follower following); each direction a
    random unit vector, or zero (a step that only turns) one time in four; the last leader
    none or any arm.

    Parameters
    ----------
    rng : np.random.Generator
    examples : int

    Returns
    -------
    list of (int or None, np.ndarray of shape (n, 3), np.ndarray of shape (n, 3))
        The errors [m] and the directions.
    """
    out = []
    for _ in range(examples):
        n = int(rng.integers(1, 3))
        errors = rng.normal(size=(n, 3)) * rng.choice([1e-4, 1e-3, 1e-2], size=(n, 1))
        if n == 2 and rng.random() < 0.5:
            errors[1] = errors[0] + rng.normal(0.0, 1e-4, 3)
        directions = rng.normal(size=(n, 3))
        directions /= np.linalg.norm(directions, axis=1, keepdims=True)
        directions[rng.random(n) < 0.25] = 0.0
        previous = None if rng.random() < 0.5 else int(rng.integers(n))
        out.append((previous, errors, directions))
    return out


def compare_follow(c: GeneratedController, py: GeneratedController, previous: int | None,
                   errors: np.ndarray, directions: np.ndarray) -> tuple[bool, bool]:
    """One cycle of the follow rule through the C, the Python and the reference.

    Parameters
    ----------
    c, py : GeneratedController
    previous : int or None
        The last cycle's leader.
    errors : np.ndarray, shape (n, 3)
        Each arm's ``X - X_d`` [m].
    directions : np.ndarray, shape (n, 3)
        Each arm's path direction (unit or zero).

    Returns
    -------
    agree : bool
        Both generated give the reference's leader and the bits of its offset.
    led : bool
        The reference has a leader.
    """
    expected = follow(previous, errors, directions)
    want = (-1 if expected.leader is None else expected.leader,
            struct.pack("<3d", *expected.offset_m), 0)
    agree = True
    for ctl in (c, py):
        leader, offset, flags = ctl.follow(-1 if previous is None else previous, errors,
                                           directions, FOLLOW_ENGAGE_M, FOLLOW_RELEASE_M)
        agree &= (leader, struct.pack("<3d", *offset), flags) == want
    return agree, expected.leader is not None


def estimate_cases(rng: np.random.Generator, examples: int
                   ) -> list[tuple[ProgressEstimate | None, np.ndarray, np.ndarray]]:
    """Inputs of the progress estimate: the last estimate and each arm's s_i and rate.

    One or two arms; a step's first cycle (no last estimate) in a fifth of the cases; the
    s_i anywhere on a metre and a little past it, the rates within 0.8 m/s (twice the task's
    v_max), the measured s near the last estimate moved at its rate (0.1 mm of noise) or,
    in a third of the cases, anywhere (an arm pushed back, or a jump).

    Parameters
    ----------
    rng : np.random.Generator
    examples : int

    Returns
    -------
    list of (ProgressEstimate or None, np.ndarray of shape (n,), np.ndarray of shape (n,))
        [m], [m/s].
    """
    out = []
    for _ in range(examples):
        n = int(rng.integers(1, 3))
        rates = rng.uniform(-0.8, 0.8, n)
        previous = None if rng.random() < 0.2 else ProgressEstimate(
            s=rng.uniform(-0.05, 1.05, n), rate=rng.uniform(-0.8, 0.8, n))
        if previous is None or rng.random() < 1.0 / 3.0:
            measured = rng.uniform(-0.05, 1.05, n)
        else:
            measured = previous.s + rates * 1e-3 + rng.normal(0.0, 1e-4, n)
        out.append((previous, measured, rates))
    return out


def compare_estimate(c: GeneratedController, py: GeneratedController,
                     previous: ProgressEstimate | None, measured: np.ndarray,
                     rates: np.ndarray, dt_s: float) -> bool:
    """One cycle of the progress estimate through the C, the Python and the reference.

    Parameters
    ----------
    c, py : GeneratedController
    previous : ProgressEstimate or None
        The last cycle's estimate (None: the step's first cycle).
    measured : np.ndarray, shape (n,)
        Each arm's measured s_i [m].
    rates : np.ndarray, shape (n,)
        Each arm's measured ds_i/dt [m/s].
    dt_s : float
        The control period [s].

    Returns
    -------
    bool
        Both generated give the reference's bits, unflagged.
    """
    expected = estimate_progress(previous, measured, rates, dt_s)
    agree = True
    for ctl in (c, py):
        s, rate, flags = ctl.estimate(None if previous is None else (previous.s, previous.rate),
                                      measured, rates, PROGRESS_GAIN, dt_s)
        agree &= (flags == 0 and s.tobytes() == expected.s.tobytes()
                  and rate.tobytes() == expected.rate.tobytes())
    return agree


def bound_is_active(model: Puma560, step: CarryStep, q_rad: np.ndarray,
                    qd_rad_s: np.ndarray) -> bool:
    """Whether the reference bounds the event-based law's velocity reference for one input.

    Parameters
    ----------
    model : Puma560
        The controller's model of ``step.arm``.
    step : CarryStep
        The step (no bound without ``path.speed_limit_m_s``).
    q_rad, qd_rad_s : np.ndarray, shape (6,)
        Measured joint angles [rad] and rates [rad/s].

    Returns
    -------
    bool
        :func:`~eventplan.controller.law.bounded_velocity_reference` scales it (event mode).
    """
    limit = step.path.speed_limit_m_s
    if limit is None:
        return False
    state = arm_state(model, q_rad, qd_rad_s)
    ref = event_reference(step.path, step.path.measure(state.position_m, state.rotation),
                          step.bias)
    linear, _ = step.path.directions()
    x_d, _ = step.path.pose_at(ref.s)
    return bounded_velocity_reference(ref.v * linear, x_d, state.position_m, step.gains,
                                      limit) is not None


def _off_path_offsets(rng: np.random.Generator, n: int) -> np.ndarray:
    """n offsets [m], each in a uniform direction with a norm uniform in [0, OFF_PATH_M]."""
    directions = rng.normal(size=(n, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    return directions * rng.uniform(0.0, OFF_PATH_M, (n, 1))


def _within_range(arm: ArmConstants, configs: np.ndarray, margin_rad: float) -> np.ndarray:
    """The configurations [rad] inside the arm's declared joint range by ``margin_rad``: a
    pose beside the path may need a joint past it, the generated step's safe stop, which
    the reference does not model (its own tests cover it)."""
    inside = np.all((configs >= arm.q_min_rad + margin_rad)
                    & (configs <= arm.q_max_rad - margin_rad), axis=1)
    return configs[inside]


def back_to_back(task: TaskModel, models: list[Puma560], c: GeneratedController,
                 py: GeneratedController, examples: int = 200, seed: int = 0,
                 noise_rad: float = 0.01, qd_max_rad_s: float = 0.5,
                 advance_examples: int | None = None, dt_s: float = 1e-3) -> BackToBackResult:
    """The ``back_to_back`` check over seeded inputs near the task's steps.

    Parameters
    ----------
    task : TaskModel
        The task.
    models : list of Puma560
        The reference's models of the arms (without payload, as set in the controllers).
    c, py : GeneratedController
        The generated C and Python.
    examples : int
        Inputs to compare.
    seed : int
        Seed of the inputs.
    noise_rad : float
        Standard deviation of the perturbation of q [rad].
    qd_max_rad_s : float
        Joint rates uniform in ``[-qd_max, qd_max]`` [rad/s].
    advance_examples : int, optional
        Common-reference cases (:func:`advance_cases`; default ``examples``).
    dt_s : float
        The control period of the common reference [s].

    Returns
    -------
    BackToBackResult
    """
    rng = np.random.default_rng(seed)
    steps = carry_steps(task)
    # each step also without its bound: eq. 6 as printed on the same inputs
    unbounded = [dataclasses.replace(s, path=dataclasses.replace(s.path, speed_limit_m_s=None))
                 for s in steps]
    configs = [path_configurations(models[s.arm], s.path, task.arms[s.arm].ik_config)
               for s in steps]
    off_configs = [_within_range(c.model.arms[s.arm], path_configurations(
        models[s.arm], s.path, task.arms[s.arm].ik_config, offsets_m=_off_path_offsets(rng, 11)),
        5.0 * noise_rad) for s in steps]
    mismatches, tau_error, u_error = 0, 0.0, 0.0
    targets, refused, flag_mismatches = 0, 0, 0
    bound_examples, bound_active, off_path = 0, 0, 0
    region = task.workpiece.region
    for n in range(examples):
        k, turn = n % len(steps), n // len(steps)
        # in turn per step: on its path and beside it, then the same without the bound
        beside = turn % 2 == 1 and len(off_configs[k]) > 0
        pool = off_configs[k] if beside else configs[k]
        if not len(pool):
            continue
        q = pool[rng.integers(len(pool))] + rng.normal(0.0, noise_rad, 6)
        qd = rng.uniform(-qd_max_rad_s, qd_max_rad_s, 6)
        step, target = (unbounded[k] if turn % 4 >= 2 else steps[k]), None
        off_path += beside
        if step.path.speed_limit_m_s is not None:
            bound_examples += 1
            bound_active += bound_is_active(models[step.arm], step, q, qd)
        if step.target_m is not None:
            # a vision-planned step carries its located target, drawn over the cases in turn
            drawn = target_cases(region, rng, step.target_m)
            target = LocatedTarget(drawn[(n // len(steps)) % len(drawn)], region)
            targets += 1
            refused += not target.accepted
        result = compare(c, py, models[step.arm], step, q, qd, target=target)
        mismatches += not result.bit_exact
        flag_mismatches += not result.target_flag_agrees
        tau_error = max(tau_error, result.tau_error)
        u_error = max(u_error, result.u_error)
    cases = advance_cases(task, examples if advance_examples is None else advance_examples,
                          seed)
    sync_mismatches, sync_error, capped = 0, 0.0, 0
    for case in cases:
        got = compare_advance(c, py, case, dt_s)
        sync_mismatches += got.mismatches
        sync_error = max(sync_error, got.error)
        capped += got.capped
    follows = follow_cases(rng, len(cases))
    follow_mismatches, leaders = 0, 0
    for previous, errors, directions in follows:
        agree, led = compare_follow(c, py, previous, errors, directions)
        follow_mismatches += not agree
        leaders += led
    estimates = estimate_cases(rng, len(cases))
    estimate_mismatches = sum(not compare_estimate(c, py, *e, dt_s) for e in estimates)
    ok = (mismatches == 0 and max(tau_error, u_error) <= RELATIVE_TOLERANCE
          and flag_mismatches == 0
          and sync_mismatches == 0 and sync_error <= RELATIVE_TOLERANCE
          and follow_mismatches == 0 and estimate_mismatches == 0)
    return BackToBackResult(Status.PASS if ok else Status.FAIL, examples, mismatches, tau_error,
                            u_error, RELATIVE_TOLERANCE, len(cases), sync_mismatches, capped,
                            sync_error, targets, refused, flag_mismatches, bound_examples,
                            bound_active, off_path, len(follows), follow_mismatches, leaders,
                            len(estimates), estimate_mismatches)
