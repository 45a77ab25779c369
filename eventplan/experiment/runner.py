"""The carry task in closed loop: supervisor, event table, controller and the PyBullet plant.

Every control cycle (1 kHz):

1. measure both arms (joint angles and rates → tool pose and twist);
2. the supervisor (:mod:`petrikit.supervisor`, or the generated one with generated code)
   starts every startable transition whose arms are free, in the net's transition order
   (the documented deterministic choice);
3. every running event advances its current step (a path motion under eq. 6–7, eq. 5 for the
   time-based baseline, the common reference for a synchronised step; a gripper action; the
   vision system); a finished step starts the next, and when the last is done the
   transition fires;
4. free arms hold their last pose; the torques (task-space computed torque, saturated) go to
   the plant.

Online event planning: the vision event (t0 of the carry net) completes when the camera
locates a workpiece that no event has claimed yet; the located position fills every
``from_vision`` pose of the pick that follows (the next t1 takes it). A path step ends by the
completion rule: the tool within ``COMPLETION_TOL_M`` of the goal, slower than
``COMPLETION_SPEED_M_S``, turned to within ``COMPLETION_ANGLE_RAD``, for ``DWELL_S``; or, settled,
at rest within ``DELIVERY_TOL_M`` of the goal for ``SETTLE_S`` (the steady error that the law
leaves under a model error; the run's ``settled`` lists it): slower than
``COMPLETION_SPEED_M_S`` all along and moved on average slower than ``STOPPED_SPEED_M_S``.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from enum import StrEnum
from typing import Any

import numpy as np

from eventplan.controller import law as reference_law
from eventplan.controller import sync as reference_sync
from eventplan.controller.law import ArmState, LocatedTarget, Reference
from eventplan.controller.paths import ArmPath, plan_arm_path
from eventplan.controller.sync import Follow, GroupReference, ProgressEstimate, start_group
from eventplan.experiment.block_metrics import (
    AFTER_RELEASE_S,
    CONTACT_FORCE_N,
    BlockSeries,
    release_time,
    slowest_touching,
    speed_after_release,
    stop_time,
)
from eventplan.experiment.blocks import BLOCK_LINKS, Block
from eventplan.experiment.stick_aim import (
    MARGIN_S,
    OVERREACH_M,
    StickAim,
    aim_across_motion,
    aim_at_planned_link,
    coast_event_s,
    coast_group_c,
)
from eventplan.experiment.world_setup import as_point, world_config
from eventplan.task.certify import Certificate, certify
from eventplan.task.model import EventRow, Gains, Limits, Motion, MotionStep, TaskModel
from petrikit.supervisor import SupervisorState, complete, initial_state, start, startable
from trajgen.paths import rotation_vector
from trajgen.profile import Profile, plan_profile, s_at_time
from trajgen.regularisation import StartSpeed
from trajgen.serialise import json_number
from verification.robot import Payload, Puma560
from verification.robot.kinematics import tool_wrench
from verification.robot.urdf import COLLISION_RADII
from verification.sim.scenarios import controller_model
from verification.sim.world import StickPush, TwoArmWorld

__all__ = ["COMPLETION_TOL_M", "CodeKind", "ControllerKind", "RunConfig", "RunResult",
           "SettleWindow", "advance_settle", "run_task"]

COMPLETION_TOL_M = 1e-3
COMPLETION_SPEED_M_S = 5e-3
COMPLETION_ANGLE_RAD = math.radians(0.5)
DWELL_S = 0.05
GRIPPER_S = 0.2
VISION_PERIOD_S = 0.1
#: A workpiece delivered within this of its release pose counts (issue 9 §4).
DELIVERY_TOL_M = 5e-3
#: The stick comes in from this far away at its hand's speed. At a still link it stops at
#: the surface: pressed deeper, the force measured would be the stick hand's push (up to
#: StickConfig.max_force_n), not the arm's.
STICK_APPROACH_M = 0.15
STICK_DEPTH_M = 0.0
#: The time-based baseline starts at this fraction of v_max (eq. 5 needs a finite duration).
TIME_START_SPEED_FRACTION = 0.02
#: The run's time series is sampled every this many control cycles (100 Hz).
TRACE_EVERY = 10
TRACE_KEYS = ("t_s", "s1", "s2", "speed1", "speed2", "force1", "force2",
              "tool1_x", "tool1_y", "tool1_z", "tool2_x", "tool2_y", "tool2_z")
#: A tool slower than this has stopped (stop latency, a settled step) [m/s].
STOPPED_SPEED_M_S = 1e-3
#: A path step also ends when each of its arms has been at rest, turned to within
#: COMPLETION_ANGLE_RAD and within DELIVERY_TOL_M of its goal, for this long [s] (for eq. 5,
#: once its plan has run out). At rest: slower than COMPLETION_SPEED_M_S all along, and its
#: tool moved by at most STOPPED_SPEED_M_S times the window (a mean speed, not the last
#: cycle's: with joint-angle noise the controller's jitter keeps the tool's speed about
#: 1 mm/s at rest, so a speed bound of 1 mm/s held for 1 s failed in a campaign run). A
#: model error (a held payload's mass a few percent off) is a steady force that the law
#: balances at rest short of its goal: across the path and past its end k_p, short of the end
#: along it eq. 6-7's vanishing velocity field and bias (1.1-3.0 mm measured in campaigns, up
#: to 1.4 mm of it along the path), which no dwell removes: without this the task waited for
#: ever (docs/experiment.md).
SETTLE_S = 1.0
#: ``tool_gap_drift_held_m`` leaves out this much of a synchronised block after contact: the
#: impact, which moves the struck arm faster than a follower's k_p, k_v close on it (about
#: 0.15 s from 5 mm to 2 mm with the carry gains, docs/experiment.md) [s].
IMPACT_S = 0.25
#: A stick whose hand stopped at a touch of the arm this far short of its place met the arm
#: on its way in (``struck_moving_in``); nearer, it touched where it was put: against a still
#: link the stick's tip is sent to the surface of the link's axis point, which the capsule's
#: slope may bring a few mm nearer [m].
STRUCK_SHORT_M = 0.01
#: A block's stick held (``stick_held``) when in the second half of the hold its tip stayed
#: within this of the hand's point [m]: held, 0.02-0.20 mm at 53-218 N steady (an impact
#: shoves it 4-7 mm for 0.2 s); an arm that pushes harder than the hand's StickConfig.max_force_n
#: moves it on by millimetres and is slowed, not stopped (arm 2's upper arm in t3: up to 27 mm
#: at 200-240 N, the tool at 0.03-0.10 m/s; docs/experiment.md).
STICK_HELD_M = 1e-3
#: An arm in the safe stop of a refused vision target is held there this long before the
#: run ends with status ``safe_stop`` (so that the stop itself is in the run's record) [s].
SAFE_STOP_HOLD_S = 0.5


class ControllerKind(StrEnum):
    """Which continuous law drives the path motions."""

    EVENT = "event"
    """Eq. 6–7, indexed by the travelled path length (the method)."""
    TIME = "time"
    """Eq. 5, planned in time (the baseline)."""


class CodeKind(StrEnum):
    """Which code computes the continuous law (issue 10 §3)."""

    REFERENCE = "reference"
    """:mod:`eventplan.controller.law` (Python over numpy)."""
    GENERATED_C = "generated-c"
    """The controller printed to C99 (:mod:`codegen.controller_c`), through cffi."""
    GENERATED_PYTHON = "generated-python"
    """The controller printed to Python (:mod:`codegen.controller_py`)."""


class RunStatus(StrEnum):
    """How a run ended."""

    COMPLETED = "completed"
    TIME_LIMIT = "time_limit"
    GRASP_FAILED = "grasp_failed"
    DEADLOCK = "deadlock"
    SAFE_STOP = "safe_stop"
    """An arm stopped on a located target that is NaN, infinite or outside the region."""


@dataclass(frozen=True)
class RunConfig:
    """What to run.

    Attributes
    ----------
    controller : ControllerKind
        The law of the path motions.
    code : CodeKind
        Which code computes it: the reference, or the generated C or Python (the same law
        and common reference, and the generated supervisor deciding which events start and
        the marking each firing leaves; the sequencing stays the runner's).
    workpieces : int
        How many workpieces appear, one after another.
    seed : int
        Seed of the world's noise and of where the workpieces appear.
    blocks : tuple of Block
        Sticks put in the arms' way.
    max_time_s : float, s
        Simulated time after which the run stops (status ``time_limit``).
    jitter_m : float, m
        The second and later workpieces appear up to this far (x and y) from ``start_m``.
    payload_mass_error, payload_inertia_error : float
        Model mismatch: the controller believes a held payload's mass (its inertia) is
        ``1 + error`` times the true one (0: exact; -0.2: 20 % too light).
    joint_noise_rad : float, rad
        Standard deviation of the joint-angle measurement noise.
    camera_noise_m : float, m
        Standard deviation of the vision estimate per axis.
    """

    controller: ControllerKind = ControllerKind.EVENT
    code: CodeKind = CodeKind.REFERENCE
    workpieces: int = 3
    seed: int = 0
    blocks: tuple[Block, ...] = ()
    max_time_s: float = 300.0
    jitter_m: float = 0.03
    payload_mass_error: float = 0.0
    payload_inertia_error: float = 0.0
    joint_noise_rad: float = 0.0
    camera_noise_m: float = 0.002


@dataclass(frozen=True)
class SettleWindow:
    """The settle clause's window: where the arms' tools were when it began, and its length.

    Attributes
    ----------
    start_m : tuple of np.ndarray, each shape (3,), m
        Each arm's tool point at the window's first cycle (the step's arms in order).
    elapsed_s : float, s
        How long the arms have been near their goals, counted cycle by cycle.
    """

    start_m: tuple[np.ndarray, ...]
    elapsed_s: float


def advance_settle(window: SettleWindow | None, near: bool,
                   positions_m: Sequence[np.ndarray], dt_s: float
                   ) -> tuple[SettleWindow | None, bool]:
    """One cycle of the completion rule's settle clause.

    The step settles once its arms have been near their goals (``_Run._goal_tests``: within
    ``DELIVERY_TOL_M``, slower than ``COMPLETION_SPEED_M_S``, turned to within
    ``COMPLETION_ANGLE_RAD``) for ``SETTLE_S`` and no tool has moved more than
    ``STOPPED_SPEED_M_S`` times that long from where it was when the window began: at rest on
    average, whatever the last cycle's speed. A window whose arms drifted further starts again.

    Parameters
    ----------
    window : SettleWindow or None
        The window after the last cycle (None: none open).
    near : bool
        Every arm of the step near its goal this cycle.
    positions_m : sequence of np.ndarray, each shape (3,), m
        The arms' tool points this cycle (read only when ``near``).
    dt_s : float, s
        The control period.

    Returns
    -------
    window : SettleWindow or None
        The window after this cycle.
    settled : bool
        Whether the step has settled.

    Examples
    --------
    >>> window, settled = None, False
    >>> for k in range(1000):  # 0.1 mm of jitter at 1 kHz for 1 s, about the goal
    ...     point = np.array([0.0, 1e-4 * (-1) ** k, 0.0])
    ...     window, settled = advance_settle(window, True, [point], 1e-3)
    >>> settled, round(window.elapsed_s, 6)
    (True, 1.0)
    """
    if not near:
        return None, False
    if window is None:
        window = SettleWindow(tuple(np.array(p, dtype=float) for p in positions_m), 0.0)
    window = SettleWindow(window.start_m, window.elapsed_s + dt_s)
    if window.elapsed_s < SETTLE_S:
        return window, False
    moved = max((float(np.linalg.norm(np.asarray(p, dtype=float) - start))
                 for p, start in zip(positions_m, window.start_m, strict=True)), default=0.0)
    if not moved <= STOPPED_SPEED_M_S * window.elapsed_s:
        return None, False  # drifting, not at rest: a new window from the next cycle
    return window, True


@dataclass
class _Step:
    step: MotionStep
    t_start_s: float
    paths: dict[str, ArmPath] = field(default_factory=dict)
    time_profiles: dict[str, Profile] = field(default_factory=dict)
    group: GroupReference | None = None
    # the group's path directions, in ``group.action.robots`` order (constant for a step)
    directions: np.ndarray | None = None
    follow: Follow | None = None
    progress: ProgressEstimate | None = None
    group_time_profile: Profile | None = None
    dwell_s: float = 0.0
    hold: dict[str, np.ndarray] = field(default_factory=dict)
    targets: dict[str, LocatedTarget] = field(default_factory=dict)
    stopped_s: float = 0.0
    goals: dict[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)
    settle: SettleWindow | None = None
    # the targets the controller refused (outside the region), found when the step begins
    refused: tuple[tuple[str, LocatedTarget], ...] = ()


@dataclass
class _Event:
    transition: str
    row: EventRow
    index: int = 0
    step: _Step | None = None
    location: np.ndarray | None = None


@dataclass
class _BlockWatch:
    block: Block
    start_s: float | None = None  # absolute, once known
    push: StickPush | None = None
    contact_s: float | None = None
    stick_back_s: float = math.inf  # when the stick is parked again (scheduled)
    event: str | None = None
    synchronised: bool = False
    forces: list[float] = field(default_factory=list)
    # the same cycles' contact as a force at the tool against the path (NaN off a path)
    tool_forces: list[float] = field(default_factory=list)
    saturated_steps: int = 0
    block_steps: int = 0
    # per cycle from contact on: t, speed, ds/dt, force, in the event, stick out, partner speed
    samples: list[tuple[float, float, float, float, bool, bool, float]] = \
        field(default_factory=list)
    gap_drift_m: float = 0.0
    gap_drift_held_m: float = 0.0  # from IMPACT_S after contact on
    v_max: float | None = None
    resumed: bool = False
    # per cycle of the hold: how far the stick's tip is off the hand's point [m]
    stick_yields: list[float] = field(default_factory=list)
    # the stick met the arm while its hand still moved it in (the hand then stopped it)
    struck_moving_in: bool = False


@dataclass(frozen=True)
class RunResult:
    """What one run measured (issue 9 §4).

    Attributes
    ----------
    status : RunStatus
        How it ended.
    reason : str or None
        Why it failed, when it did.
    success : bool
        Every workpiece delivered within ``DELIVERY_TOL_M`` of the release pose.
    delivered : int
        Workpieces released by the last arm.
    delivery_errors_m : tuple of float, m
        Per workpiece, the distance of the releasing tool from the release pose when it let
        go (what the arms are responsible for).
    workpiece_errors_m : tuple of float, m
        Per workpiece, the distance of the workpiece's centre from the release pose then:
        the tool error plus where the gripper held it, which the vision estimate
        (σ = 2 mm per axis) decided at the pick.
    cycle_time_s : tuple of float, s
        Per workpiece, the time from the previous delivery (or the start) to its delivery.
    overlap_s : float, s
        Time during which both arms were in path motions of different events at once.
    events : tuple of dict
        Every firing: ``t_s``, ``transition``, ``arms``, ``marking`` (place → tokens).
    settled : tuple of dict
        Every path step that ended settled (at rest off the completion tolerance,
        ``SETTLE_S``): ``t_s``, ``transition``, ``step`` (its index in the event's row) and
        ``errors_m`` (arm → the tool's distance from its goal [m]).
    blocks : tuple of dict
        Per block, its metrics (see docs/experiment.md), ``stick_held`` among them: whether
        the stick's hand held it against the arm (``STICK_HELD_M``).
    intervals : tuple of dict
        Every event: ``transition``, ``arms``, ``start_s``, ``end_s`` (None if unfinished).
    trace : dict of str to np.ndarray
        Time series at 100 Hz: ``t_s``, per arm ``s1``/``s2`` (the measured s of the path
        it is on, NaN when none) [m], ``speed1``/``speed2`` [m/s], ``force1``/``force2``
        (filtered contact force) [N], ``tool1_x`` ... ``tool2_z`` (the tool points, world)
        [m].
    saturated_fraction : float
        Fraction of control cycles in which some joint torque was clipped.
    sim_time_s, wall_time_s : float, s
        Simulated and wall-clock time.
    controller : ControllerKind
        The law used.
    code : CodeKind
        The code that computed it.
    """

    status: RunStatus
    reason: str | None
    success: bool
    delivered: int
    delivery_errors_m: tuple[float, ...]
    workpiece_errors_m: tuple[float, ...]
    cycle_time_s: tuple[float, ...]
    overlap_s: float
    events: tuple[dict[str, Any], ...]
    blocks: tuple[dict[str, Any], ...]
    intervals: tuple[dict[str, Any], ...]
    trace: dict[str, np.ndarray]
    saturated_fraction: float
    sim_time_s: float
    wall_time_s: float
    controller: ControllerKind
    code: CodeKind = CodeKind.REFERENCE
    settled: tuple[dict[str, Any], ...] = ()

    @property
    def real_time_factor(self) -> float:
        """Simulated time per wall-clock time."""
        return self.sim_time_s / self.wall_time_s if self.wall_time_s > 0 else math.inf

    def to_dict(self) -> dict[str, Any]:
        """The result as JSON-ready data (docs/conventions.md).

        Returns
        -------
        dict
            One key per attribute except the time series (``trace``, in the npz log and
            the plots), plus ``real_time_factor``.
        """
        return {
            "status": str(self.status), "reason": self.reason, "success": self.success,
            "delivered": self.delivered,
            "controller": str(self.controller), "code": str(self.code),
            "delivery_errors_m": [json_number(x) for x in self.delivery_errors_m],
            "workpiece_errors_m": [json_number(x) for x in self.workpiece_errors_m],
            "cycle_time_s": [json_number(x) for x in self.cycle_time_s],
            "overlap_s": json_number(self.overlap_s), "events": list(self.events),
            "settled": [{**x, "errors_m": {a: json_number(e) for a, e in x["errors_m"].items()}}
                        for x in self.settled],
            "blocks": list(self.blocks),
            "intervals": [{**i, "start_s": json_number(i["start_s"]),
                           "end_s": json_number(i["end_s"]) if i["end_s"] is not None else None}
                          for i in self.intervals],
            "saturated_fraction": json_number(self.saturated_fraction),
            "sim_time_s": json_number(self.sim_time_s),
            "wall_time_s": json_number(self.wall_time_s),
            "real_time_factor": json_number(self.real_time_factor),
        }


class _ReferenceLaw:
    """The nine calls of the continuous law from the reference modules (the generated
    code's are :class:`eventplan.controller.generated.GeneratedPipeline`'s)."""

    arm_state = staticmethod(reference_law.arm_state)
    event_reference = staticmethod(reference_law.event_reference)
    time_reference = staticmethod(reference_law.time_reference)
    task_acceleration = staticmethod(reference_law.task_acceleration)
    hold_acceleration = staticmethod(reference_law.hold_acceleration)
    arm_torque = staticmethod(reference_law.arm_torque)
    advance = staticmethod(reference_sync.advance)
    follow = staticmethod(reference_sync.follow)
    estimate_progress = staticmethod(reference_sync.estimate_progress)


class _ReferenceSupervisor:
    """The supervisor's four calls from :mod:`petrikit.supervisor` (the generated code's are
    :class:`eventplan.controller.generated.GeneratedSupervisor`'s)."""

    initial_state = staticmethod(initial_state)
    startable = staticmethod(startable)
    start = staticmethod(start)
    complete = staticmethod(complete)


class _Run:
    """One closed-loop run (the stateful edge: it owns the PyBullet world)."""

    def __init__(self, task: TaskModel, config: RunConfig,
                 progress: Callable[[float, int], None] | None) -> None:
        self.task, self.config, self.progress = task, config, progress
        self.world_config = world_config(task, seed=config.seed,
                                         joint_noise_rad=config.joint_noise_rad,
                                         camera_noise_m=config.camera_noise_m)
        self.world = TwoArmWorld(self.world_config)
        self.dt = self.world_config.dt_s
        self.arm_names = [arm.name for arm in task.arms]
        self.arm_index = {name: i for i, name in enumerate(self.arm_names)}
        self.base_models = [controller_model(self.world_config, i) for i in range(2)]
        self.models: list[Puma560] = list(self.base_models)
        # the nine calls of the continuous law: the reference modules, or the generated code
        # behind the same signatures (eventplan.controller.generated.GeneratedPipeline)
        self.law: Any = _ReferenceLaw()
        # and the supervisor: petrikit's, or the generated one deciding the events
        self.supervisor: Any = _ReferenceSupervisor()
        if config.code is not CodeKind.REFERENCE:
            from eventplan.controller.generated import GeneratedPipeline, GeneratedSupervisor
            target = "c" if config.code is CodeKind.GENERATED_C else "python"
            self.law = GeneratedPipeline(self.base_models, self.arm_names, target,
                                         target_region=task.workpiece.region)
            self.supervisor = GeneratedSupervisor(task.net, target)
        self.net = task.net
        self.sup: SupervisorState = self.supervisor.initial_state(self.net)
        # startable is a pure function of the supervisor's state, which changes only when an
        # event starts or completes: computed once per state, not once per cycle
        self._startable_of: SupervisorState | None = None
        self._startable: tuple[int, ...] = ()
        self.busy: dict[str, str | None] = dict.fromkeys(self.arm_names)
        self.running: dict[str, _Event] = {}
        self.states: list[ArmState] = [self.law.arm_state(self.models[i], *self.world.state(i))
                                       for i in range(2)]
        self.hold_pose = {name: self.states[i].pose for i, name in enumerate(self.arm_names)}
        first_row = next(iter(task.events.values()))
        self.hold_gains: Gains = first_row.gains
        self.rng = np.random.default_rng(config.seed + 1)
        self.spawned = 1
        self.claimed: set[int] = set()
        self.pending_location: np.ndarray | None = None
        self.pick_location: np.ndarray | None = None
        self.failure: str | None = None
        self.last_delivery: str | None = None  # the event that delivers the last workpiece
        self.next_vision_s = 0.0
        self.events: list[dict[str, Any]] = []
        self.settled: list[dict[str, Any]] = []
        self.delivery_errors: list[float] = []
        self.workpiece_errors: list[float] = []
        self.delivery_times: list[float] = []
        self.overlap_s = 0.0
        self.saturated_steps = 0
        self.steps = 0
        self.status: RunStatus | None = None
        self.watches = [_BlockWatch(b) for b in config.blocks]
        self._certified: tuple[Certificate, ...] | None = None
        # the stability analysis' blocked-arm force bound of each (event, arm) motion
        self.force_bounds = {(c.motion.transition, c.motion.arm): c.stall_force_n
                             for c in self._certificates()} if config.blocks else {}
        self.prev_points: dict[int, np.ndarray] = {}
        self.event_starts: dict[str, list[float]] = {}
        self.intervals: list[dict[str, Any]] = []
        self.trace: dict[str, list[float]] = {key: [] for key in TRACE_KEYS}
        # The initial marking of the carry net already holds a located workpiece (SPEC §3:
        # P1 "the vision system has the position of a recognised workpiece"): the camera
        # looks once before the first cycle, and that location is the first pick's.
        self._vision()

    # ------------------------------------------------------------------ the loop
    def run(self) -> RunResult:
        wall = time.perf_counter()
        try:
            while self.status is None:
                self.cycle()
                if self.world.t_s >= self.config.max_time_s and self.status is None:
                    self.status = RunStatus.TIME_LIMIT
        finally:
            self.world.close()
        wall = time.perf_counter() - wall
        delivered = len(self.delivery_errors)
        cycle_times = tuple(b - a for a, b in zip([0.0, *self.delivery_times],
                                                  self.delivery_times, strict=False))
        success = (self.status is RunStatus.COMPLETED
                   and delivered == self.config.workpieces
                   and all(e <= DELIVERY_TOL_M for e in self.delivery_errors))
        if self.status is RunStatus.TIME_LIMIT:
            self.failure = (f"the simulated time limit {self.config.max_time_s:g} s was "
                            f"reached with {delivered} of {self.config.workpieces} delivered"
                            + self._payload_start_note())
        elif self.status is RunStatus.DEADLOCK:
            self.failure = "no event running and none can start (the net is dead)"
        return RunResult(
            status=self.status, reason=self.failure, success=success, delivered=delivered,
            delivery_errors_m=tuple(self.delivery_errors),
            workpiece_errors_m=tuple(self.workpiece_errors), cycle_time_s=cycle_times,
            overlap_s=self.overlap_s, events=tuple(self.events),
            blocks=tuple(self._block_record(w) for w in self.watches),
            intervals=tuple(self.intervals),
            trace={k: np.asarray(v) for k, v in self.trace.items()},
            saturated_fraction=self.saturated_steps / max(self.steps, 1),
            sim_time_s=self.world.t_s, wall_time_s=wall, controller=self.config.controller,
            code=self.config.code, settled=tuple(self.settled))

    def _certificates(self) -> tuple[Certificate, ...]:
        """The task's certificates, computed once per run (when a block or a failure asks)."""
        if self._certified is None:
            self._certified = certify(self.task)
        return self._certified

    def _payload_start_note(self) -> str:
        """Why a running held motion may never have started: the controller's payload mass
        error outside the range the motion starts with from rest (``Certificate
        .payload_start``); empty when none is, or under the time-based law."""
        error = self.config.payload_mass_error
        if error == 0.0 or self.config.controller is not ControllerKind.EVENT:
            return ""
        starts = {(c.motion.transition, c.motion.arm): c.payload_start
                  for c in self._certificates() if c.payload_start is not None}
        notes = [f"{t} {arm} starts from rest with, ({100 * r.low:+.1f} %, "
                 f"{100 * r.high:+.1f} %)"
                 for t in self.running for arm in self.running[t].row.arms
                 if (r := starts.get((t, arm))) is not None and not r.contains(error)]
        if not notes:
            return ""
        return (f"; the controller's payload mass error {100 * error:+.1f} % is outside the "
                "range " + "; and the range ".join(notes) + " (docs/stability.md 5.1)")

    def cycle(self) -> None:
        world = self.world
        self.states = [self.law.arm_state(self.models[i], *world.state(i)) for i in range(2)]
        self._schedule_blocks()
        self._start_events()
        u = dict.fromkeys(self.arm_names)
        moving: dict[str, str] = {}
        for transition in list(self.running):
            event = self.running[transition]
            self._advance(event, u, moving)
            if self.status is not None:
                return
        if not self.running and not self._startable_now():
            self.status = RunStatus.DEADLOCK
            return
        taus, saturated = [], False
        for i, name in enumerate(self.arm_names):
            accel = u[name]
            if accel is None:
                accel = self.law.hold_acceleration(self.hold_pose[name], self.states[i],
                                                   self.hold_gains)
            tau, clipped = self.law.arm_torque(self.models[i], self.states[i], accel)
            saturated |= clipped
            taus.append(tau)
        world.step(taus)
        self.steps += 1
        self.saturated_steps += saturated
        if len(moving) == 2 and len(set(moving.values())) == 2:
            self.overlap_s += self.dt
        self._watch_blocks(saturated)
        if self.steps % TRACE_EVERY == 0:
            self._sample(moving)
        if self.progress is not None and self.steps % 1000 == 0:
            self.progress(world.t_s, len(self.delivery_errors))

    # ------------------------------------------------------------------ supervisor
    def _startable_now(self) -> tuple[int, ...]:
        if self._startable_of is not self.sup:
            self._startable = tuple(self.supervisor.startable(self.net, self.sup))
            self._startable_of = self.sup
        return self._startable

    def _start_events(self) -> None:
        for t in self._startable_now():
            transition = self.net.transition_ids[t]
            row = self.task.events[transition]
            if any(self.busy[arm] is not None for arm in row.arms):
                continue
            self.sup = self.supervisor.start(self.net, self.sup, t)
            self.event_starts.setdefault(transition, []).append(self.world.t_s)
            self.intervals.append({"transition": transition, "arms": list(row.arms),
                                   "start_s": self.world.t_s, "end_s": None})
            for arm in row.arms:
                self.busy[arm] = transition
            event = _Event(transition, row)
            if any(self.task.poses[p].from_vision for s in row.steps for p in s.targets):
                event.location = self._take_location(row)
            self.running[transition] = event
            self._begin_step(event)

    def _take_location(self, row: EventRow) -> np.ndarray | None:
        """The located workpiece of this pick: the first event that needs one takes the
        newest location, and the pick's later events (the grasp) keep using it."""
        if self.pending_location is not None:
            self.pick_location, self.pending_location = self.pending_location, None
        return self.pick_location

    def _fire(self, event: _Event) -> None:
        self.sup = self.supervisor.complete(self.net, self.sup, event.transition)
        del self.running[event.transition]
        for interval in reversed(self.intervals):
            if interval["transition"] == event.transition and interval["end_s"] is None:
                interval["end_s"] = self.world.t_s
                break
        for arm in event.row.arms:
            self.busy[arm] = None
        marking = {pid: int(v) for pid, v in zip(self.net.place_ids, self.sup.marking,
                                                  strict=True) if v}
        self.events.append({"t_s": round(self.world.t_s, 6), "transition": event.transition,
                            "arms": list(event.row.arms), "marking": marking})
        for w in self.watches:
            if w.event == event.transition and w.contact_s is not None:
                w.resumed = True
        if event.transition == self._spawn_after():
            self._spawn_next()
        if (self.last_delivery is not None and self.last_delivery not in self.running
                and not any(self.busy.values())):
            # and no arm's event still runs: a blocked event (an arm going back, blocked
            # past the last delivery) resumes and completes before the run ends
            self.status = RunStatus.COMPLETED

    def _spawn_after(self) -> str:
        """The event after which the pick area is clear: the first synchronised one."""
        return next((t for t, r in self.task.events.items() if r.synchronised), "")

    def _spawn_next(self) -> None:
        if self.spawned >= self.config.workpieces:
            return
        jitter = self.rng.uniform(-self.config.jitter_m, self.config.jitter_m, 2)
        centre = np.array(self.task.workpiece.start_m, dtype=float)
        centre[:2] += jitter
        self.world.add_workpiece(tuple(centre))
        self.spawned += 1

    # ------------------------------------------------------------------ steps
    def _begin_step(self, event: _Event) -> None:
        step = event.row.steps[event.index]
        state = _Step(step=step, t_start_s=self.world.t_s)
        event.step = state
        index = self.arm_index
        if step.motion in (Motion.CARTESIAN, Motion.JOINT):
            for arm, target in zip(step.arms, step.targets, strict=True):
                pose = self.task.poses[target]
                if pose.from_vision:
                    assert event.location is not None
                    located = LocatedTarget(event.location, self.task.workpiece.region)
                    state.targets[arm] = located
                    if not located.accepted:
                        # nothing is planned from it: the controller, given it, stops the arm
                        state.hold[arm] = self.states[index[arm]].pose
                        continue
                goal = pose.transform(event.location if pose.from_vision else None)
                # a synchronised arm's reference rate is the common reference's, which carries
                # the bias already: its steps keep eq. 6 as printed (docs/experiment.md)
                row = event.row
                bound = None if row.synchronised else \
                    reference_law.speed_bound(row.limits, row.gains, row.bias)
                path = plan_arm_path(arm, self.states[index[arm]].pose, goal, row.limits, bound)
                if path is None:
                    state.hold[arm] = goal
                    continue
                state.paths[arm] = path
                state.goals[arm] = path.pose_at(path.s_f)
                if self.config.controller is ControllerKind.TIME:
                    state.time_profiles[arm] = _time_profile(path.s_f, event.row.limits)
            if event.row.synchronised and len(state.paths) > 1:
                state.group = start_group(event.transition, list(state.paths.values()),
                                          event.row.limits)
                state.directions = np.array([state.paths[a].direction
                                             for a in state.group.action.robots])
                state.directions.flags.writeable = False
                if self.config.controller is ControllerKind.TIME:
                    state.group_time_profile = _time_profile(state.group.action.l_max,
                                                             event.row.limits)
        state.refused = tuple((arm, t) for arm, t in state.targets.items() if not t.accepted)
        for arm in step.arms:
            self.hold_pose[arm] = self.states[index[arm]].pose

    def _advance(self, event: _Event, u: dict[str, np.ndarray | None],
                 moving: dict[str, str]) -> None:
        step = event.step
        assert step is not None
        index = self.arm_index
        done = False
        if step.step.motion is Motion.VISION:
            done = self._vision()
        elif step.step.motion in (Motion.GRIPPER_CLOSE, Motion.GRIPPER_OPEN):
            for arm in step.step.arms:
                u[arm] = self.law.hold_acceleration(self.hold_pose[arm],
                                                    self.states[index[arm]], event.row.gains)
            if self.world.t_s - step.t_start_s >= GRIPPER_S:
                done = self._gripper(event, step.step)
        else:
            done = self._path_step(event, step, u, moving, index)
        if self.status is not None:
            return
        if done:
            for arm, path in step.paths.items():
                self.hold_pose[arm] = path.transform_at(path.s_f)
            for arm, goal in step.hold.items():
                self.hold_pose[arm] = goal
            event.index += 1
            if event.index == len(event.row.steps):
                self._fire(event)
            else:
                self._begin_step(event)

    def _path_step(self, event: _Event, step: _Step, u: dict[str, np.ndarray | None],
                   moving: dict[str, str], index: dict[str, int]) -> bool:
        row = event.row
        t = self.world.t_s - step.t_start_s
        measured = {arm: path.measure(self.states[index[arm]].position_m,
                                      self.states[index[arm]].rotation)
                    for arm, path in step.paths.items()}
        refs: dict[str, Reference] = {}
        offsets: dict[str, np.ndarray | None] = {}
        if step.group is not None:
            arms = step.group.action.robots
            if self.config.controller is ControllerKind.EVENT:
                rates = np.array([step.paths[a].rate(self.states[index[a]].velocity_m_s,
                                                     self.states[index[a]].omega_rad_s)
                                  for a in arms])
                at_tool = np.array([measured[a] for a in arms])
                step.progress = self.law.estimate_progress(step.progress, at_tool, rates,
                                                           self.dt)
                # a follower's at its shifted point: the shift, which no rate describes, is
                # taken as it is (smoothed, it would lag the leader)
                progress = step.progress.s + self._shift_along(step, measured)
                step.group = self.law.advance(step.group, progress, rates, row.gains, row.bias,
                                              self.dt)
                refs = {a: step.group.reference(k) for k, a in enumerate(arms)}
                errors = np.array([self.states[index[a]].position_m
                                   - step.paths[a].point_at(refs[a].s) for a in arms])
                assert step.directions is not None
                step.follow = self.law.follow(
                    None if step.follow is None else step.follow.leader, errors,
                    step.directions)
                offsets = {a: step.follow.offset(k) for k, a in enumerate(arms)}
            else:
                assert step.group_time_profile is not None
                common = self.law.time_reference(t, step.group_time_profile)
                refs = {a: Reference(k * common.s, k * common.v, k * common.a)
                        for a, k in zip(arms, step.group.action.ratios, strict=True)}
        else:
            for arm, path in step.paths.items():
                if self.config.controller is ControllerKind.EVENT:
                    refs[arm] = self.law.event_reference(path, measured[arm], row.bias)
                else:
                    refs[arm] = self.law.time_reference(t, step.time_profiles[arm])
        for arm, path in step.paths.items():
            u[arm] = self.law.task_acceleration(
                path, refs[arm], self.states[index[arm]], row.gains,
                event_based=self.config.controller is ControllerKind.EVENT,
                target=step.targets.get(arm), follow_m=offsets.get(arm))
            moving[arm] = event.transition
        for arm, goal in step.hold.items():
            u[arm] = self.law.hold_acceleration(goal, self.states[index[arm]], row.gains,
                                                step.targets.get(arm))
        refused = step.refused
        if refused:
            step.stopped_s += self.dt
            if step.stopped_s >= SAFE_STOP_HOLD_S:
                self._safe_stop(event, *refused[0])
            return False
        planned_out = True
        if self.config.controller is ControllerKind.TIME:
            profiles = ([step.group_time_profile] if step.group_time_profile is not None
                        else list(step.time_profiles.values()))
            planned_out = all(t >= p.duration_s for p in profiles if p is not None)
        arrived = near = planned_out
        for arm in step.paths:
            if not (arrived or near):
                break
            at_goal = self._goal_tests(step.goals[arm], self.states[index[arm]])
            arrived, near = arrived and at_goal[0], near and at_goal[1]
        step.dwell_s = step.dwell_s + self.dt if arrived else 0.0
        if step.dwell_s >= DWELL_S:
            return True
        step.settle, settled = advance_settle(
            step.settle, near, [self.states[index[arm]].position_m for arm in step.paths]
            if near else (), self.dt)
        if not settled:
            return False
        self.settled.append({
            "t_s": round(self.world.t_s, 6), "transition": event.transition, "step": event.index,
            "errors_m": {arm: float(np.linalg.norm(step.goals[arm][0]
                                                   - self.states[index[arm]].position_m))
                         for arm in step.paths}})
        return True

    def _shift_along(self, step: _Step, measured: dict[str, float]) -> np.ndarray:
        """What each arm's s_i for the common reference moves by at its shifted point [m]
        (zero but for a follower).

        A follower's desired point is its path's plus the leader's error (the last cycle's
        follow rule); measured at its tool, the shift would move its progress and with it
        the common reference (the min), which moves the leader's error: a loop that stalled
        a move (docs/experiment.md, "The follow rule"). Measured at the tool less the shift,
        the follower's progress is where it is on its own path.
        """
        assert step.group is not None
        along = []
        for k, arm in enumerate(step.group.action.robots):
            shift = None if step.follow is None else step.follow.offset(k)
            if shift is None:
                along.append(0.0)
            else:
                state = self.states[self.arm_index[arm]]
                along.append(step.paths[arm].measure(state.position_m - shift, state.rotation)
                             - measured[arm])
        return np.array(along)

    def _safe_stop(self, event: _Event, arm: str, target: LocatedTarget) -> None:
        region = target.region
        where = (f"outside workpiece.region_m {region.min_m.tolist()} .. "
                 f"{region.max_m.tolist()} m" if region is not None
                 else "given, but the task declares no region")
        point = np.asarray(target.position_m, dtype=float)
        what = where if np.all(np.isfinite(point)) else "not finite"
        flags = getattr(self.law, "last_flags", None)
        by = ("the reference controller" if flags is None
              else f"the generated step, flags {flags[self.arm_index[arm]]}")
        self.status = RunStatus.SAFE_STOP
        self.failure = (f"{event.transition}: {arm} held in a safe stop for "
                        f"{SAFE_STOP_HOLD_S:g} s ({by}): the located workpiece "
                        f"{point.tolist()} m is {what}")

    @staticmethod
    def _goal_tests(goal: tuple[np.ndarray, np.ndarray], state: ArmState) -> tuple[bool, bool]:
        """This cycle's tests of the completion rule for one arm: whether it has arrived
        (within ``COMPLETION_TOL_M`` of the goal) and whether it is near enough to settle
        (within ``DELIVERY_TOL_M``), each slower than ``COMPLETION_SPEED_M_S`` and turned to
        within ``COMPLETION_ANGLE_RAD`` (the settle window's mean speed is the caller's)."""
        position, rotation = goal
        # one distance for both clauses, the speed and the rotation error only once one of
        # them passes it (the same answers, whichever tolerance is the larger; a NaN fails
        # every test)
        distance = float(np.linalg.norm(position - state.position_m))
        near = distance <= DELIVERY_TOL_M
        arrived = distance <= COMPLETION_TOL_M
        if not (near or arrived):
            return False, False
        if not float(np.linalg.norm(state.velocity_m_s)) <= COMPLETION_SPEED_M_S:
            return False, False
        angle = float(np.linalg.norm(rotation_vector(rotation @ state.rotation.T)))
        if not angle <= COMPLETION_ANGLE_RAD:
            return False, False
        return arrived, near

    def _vision(self) -> bool:
        if self.world.t_s < self.next_vision_s:
            return False
        self.next_vision_s = self.world.t_s + VISION_PERIOD_S
        body = self.world.workpiece
        if body in self.claimed or any(self.world.held_workpiece(i) == body for i in range(2)):
            return False
        seen = self.world.locate_workpiece()
        if seen.position_m is None:
            return False
        self.claimed.add(body)
        self.pending_location = np.asarray(seen.position_m, dtype=float)
        return True

    def _gripper(self, event: _Event, step: MotionStep) -> bool:
        index = self.arm_index
        for arm in step.arms:
            i = index[arm]
            if step.motion is Motion.GRIPPER_CLOSE:
                grasp = self.world.grasp(i)
                if str(grasp.status) != "grasped":
                    self.status = RunStatus.GRASP_FAILED
                    self.failure = (f"{event.transition}: {arm} could not grasp "
                                    f"(tool {grasp.distance_m} m from the workpiece)")
                    return False
            else:
                body = self.world.held_workpiece(i)
                others = [j for j in range(2) if j != i and self.world.held_workpiece(j) == body]
                if body is not None and not others:
                    # the last arm lets go: a delivery, measured against the goal it was sent to
                    goal = self.hold_pose[arm][:3, 3]
                    self.delivery_errors.append(float(np.linalg.norm(
                        self.world.tool_pose(i)[:3, 3] - goal)))
                    self.workpiece_errors.append(float(np.linalg.norm(
                        self.world.workpiece_pose(body)[:3, 3] - goal)))
                    self.delivery_times.append(self.world.t_s)
                    self.world.release(i)
                    self.world.retire_workpiece(body)
                    if len(self.delivery_errors) == self.config.workpieces:
                        self.last_delivery = event.transition
                else:
                    self.world.release(i)
        self.models = [self.base_models[i].with_payload(
            _believed_payload(self.world.held_payload(i), self.config)) for i in range(2)]
        return True

    def _sample(self, moving: dict[str, str]) -> None:
        trace = self.trace
        trace["t_s"].append(self.world.t_s)
        for i, name in enumerate(self.arm_names):
            s = math.nan
            event = self.running.get(moving.get(name, ""))
            if event is not None and event.step is not None and name in event.step.paths:
                path = event.step.paths[name]
                s = path.measure(self.states[i].position_m, self.states[i].rotation)
            trace[f"s{i + 1}"].append(s)
            trace[f"speed{i + 1}"].append(float(np.linalg.norm(self.states[i].velocity_m_s)))
            trace[f"force{i + 1}"].append(self.world.last_filtered_force_n[i])
            for axis, value in zip("xyz", self.states[i].position_m, strict=True):
                trace[f"tool{i + 1}_{axis}"].append(float(value))

    # ------------------------------------------------------------------ blocks
    def _schedule_blocks(self) -> None:
        lead = STICK_APPROACH_M / self.world_config.stick.speed_m_s
        for w in self.watches:
            b = w.block
            if w.start_s is None:
                if b.during is None:
                    w.start_s = b.start_s
                else:
                    transition, _, nth = b.during.partition("@")
                    starts = self.event_starts.get(transition, [])
                    occurrence = int(nth or 1)
                    if len(starts) < occurrence:
                        continue
                    w.start_s = starts[occurrence - 1] + max(b.start_s, lead)
            arm = b.arm - 1
            link, fraction = BLOCK_LINKS[b.link]
            point = self.world.link_point(arm, link, fraction)
            previous = self.prev_points.get(arm * 10 + link, point)
            self.prev_points[arm * 10 + link] = point
            if w.push is not None or self.world.t_s < w.start_s - lead:
                continue
            velocity = (point - previous) / self.dt
            link_radius = COLLISION_RADII["upper_arm" if b.link == "upper_arm" else "forearm"]
            stick_radius = self.world_config.stick.radius_m
            settle_s = (w.start_s - self.world.t_s
                        + (link_radius + OVERREACH_M) / self.world_config.stick.speed_m_s)
            aim = self._planned_aim(arm, link, fraction, point, settle_s, link_radius)
            if aim is None and float(np.linalg.norm(velocity)) > 0.01:
                # moving without a plan (braking after its event): extrapolated
                aim = aim_across_motion(point + velocity * settle_s, velocity,
                                        self.task.arms[arm].base_m, link_radius, stick_radius)
            if aim is not None:
                target, direction, depth = aim.target_m, aim.direction, aim.depth_m
            else:
                # A still link: the stick is put against it, towards the arm's base axis.
                radial = point - self.task.arms[arm].base_m
                radial[2] = 0.0
                direction = -radial / max(float(np.linalg.norm(radial)), 1e-9)
                target, depth = point - link_radius * direction, STICK_DEPTH_M
            w.push = StickPush(as_point(target), as_point(direction), t_start_s=self.world.t_s,
                               hold_s=b.duration_s + lead, depth_m=depth,
                               approach_m=STICK_APPROACH_M, stop_at_contact=True)
            travel_s = (STICK_APPROACH_M + depth) / self.world_config.stick.speed_m_s
            w.stick_back_s = w.push.t_start_s + w.push.hold_s + 2.0 * travel_s
            self.world.push_stick(w.push)

    def _planned_aim(self, arm: int, link: int, fraction: float, point: np.ndarray,
                     settle_s: float, link_radius: float) -> StickAim | None:
        """The stick's aim from the arm's current step (:mod:`.stick_aim`), or None."""
        name = self.arm_names[arm]
        transition = self.busy[name]
        event = self.running.get(transition) if transition is not None else None
        if event is None or event.step is None or name not in event.step.paths:
            return None
        step, path, row = event.step, event.step.paths[name], event.row
        state = self.states[arm]
        s_now = path.measure(state.position_m, state.rotation)
        t_step = self.world.t_s - step.t_start_s

        def coasted(horizon: float) -> float:
            if step.group is not None:
                k = step.group.action.ratios[step.group.action.robots.index(name)]
                if step.group_time_profile is not None:
                    return k * float(s_at_time(step.group_time_profile, t_step + horizon))
                return s_now + k * (coast_group_c(step.group, row.gains, row.bias, horizon,
                                                  self.dt) - step.group.c)
            if name in step.time_profiles:
                return float(s_at_time(step.time_profiles[name], t_step + horizon))
            return coast_event_s(path, s_now, path.rate(state.velocity_m_s, state.omega_rad_s),
                                 row.gains, row.bias, horizon, self.dt)

        return aim_at_planned_link(self.models[arm], self.task.arms[arm].ik_config, path,
                                   s_now, coasted(settle_s), coasted(settle_s + MARGIN_S), link,
                                   fraction, point, self.task.arms[arm].base_m, link_radius,
                                   self.world_config.stick, STICK_APPROACH_M)

    def _watch_blocks(self, saturated: bool) -> None:
        t = self.world.t_s
        for w in self.watches:
            b = w.block
            arm = b.arm - 1
            if w.push is None or w.start_s is None or t < w.start_s - 0.5:
                continue
            end = w.start_s + b.duration_s
            force = self.world.last_filtered_force_n[arm]
            moved = self.world.stick_yield_m(w.push)
            if moved is not None:
                w.stick_yields.append(moved)
            in_block = w.start_s - 0.3 <= t <= end + 0.3
            if in_block:
                w.block_steps += 1
                w.saturated_steps += saturated
                w.forces.append(force)
                w.tool_forces.append(self._tool_force(arm) if force > 0.0 else 0.0)
                if force > CONTACT_FORCE_N and (w.contact_s is None or (
                        w.event is None and t <= end
                        and self.busy[self.arm_names[arm]] is not None)):
                    # the first contact; or, first touched while the arm held its pose, an
                    # event of the arm now runs into the same stick before the block ends:
                    # the block is that event's, from here (else a synchronised one went
                    # unmeasured)
                    self._start_contact(w, w.push, arm, t)
            if w.contact_s is None:
                continue
            if t <= w.stick_back_s + AFTER_RELEASE_S:
                w.samples.append(self._block_sample(w, arm, force))
            if w.synchronised and in_block and w.event in self.running:
                step = self.running[w.event].step
                if step is not None and step.group is not None and len(step.paths) == 2:
                    drift = _gap_drift(step, self.states, self.arm_names)
                    w.gap_drift_m = max(w.gap_drift_m, drift)
                    if t >= w.contact_s + IMPACT_S:
                        w.gap_drift_held_m = max(w.gap_drift_held_m, drift)

    def _start_contact(self, w: _BlockWatch, push: StickPush, arm: int, t: float) -> None:
        """The block's contact starts at ``t``, in the event that ``arm`` runs (if any)."""
        w.contact_s = t
        # the hand stops at a touch, so the filtered force comes after it
        stop = self.world.stick_stop(push)
        w.struck_moving_in = self.world.stick_moving_in(push) or (
            stop is not None and stop[0] == arm and stop[1] > STRUCK_SHORT_M)
        transition = self.busy[self.arm_names[arm]]
        w.event = transition
        if transition is not None:
            row = self.task.events[transition]
            w.synchronised = row.synchronised
            w.v_max = row.limits.v_max

    def _tool_force(self, arm: int) -> float:
        """The contact's joint torques as a force at the tool, against the arm's path [N].

        The stall bound of the stability analysis is such a force, so this compares with it
        wherever the stick touches the arm (NaN while the arm is on no Cartesian path).
        """
        name = self.arm_names[arm]
        event = self.running.get(self.busy.get(name) or "")
        path = (event.step.paths.get(name) if event is not None and event.step is not None
                else None)
        state = self.states[arm]
        if path is None or state.jacobian is None:
            return math.nan
        direction = path.directions()[0]
        if not np.any(direction):
            return math.nan
        wrench = tool_wrench(state.jacobian, self.world.last_filtered_torque_n_m[arm])
        return -float(direction @ wrench[:3])

    def _block_sample(self, w: _BlockWatch, arm: int, force: float
                      ) -> tuple[float, float, float, float, bool, bool, float]:
        """The blocked arm's sample of this cycle for :mod:`block_metrics`."""
        state, name = self.states[arm], self.arm_names[arm]
        event = self.running.get(w.event or "")
        rate = math.nan
        if event is not None and event.step is not None and name in event.step.paths:
            rate = event.step.paths[name].rate(state.velocity_m_s, state.omega_rad_s)
        t = self.world.t_s
        return (t, float(np.linalg.norm(state.velocity_m_s)), rate, force, event is not None,
                t <= w.stick_back_s, float(np.linalg.norm(self.states[1 - arm].velocity_m_s)))

    def _block_record(self, w: _BlockWatch) -> dict[str, Any]:
        forces = np.array(w.forces) if w.forces else np.zeros(1)
        steady = _steady_part(forces)
        tool = _steady_part(np.array(w.tool_forces) if w.tool_forces else np.zeros(1))
        tool_steady = float(np.median(tool[np.isfinite(tool)])) if np.isfinite(tool).any() \
            else None
        contact = w.contact_s
        stopped = partner_stopped = release = speed_after = path_after = slowest = None
        if contact is not None and w.samples:
            t, speed, rate, force, in_event, out, partner = np.array(w.samples, dtype=float).T
            series = BlockSeries(t, speed, rate, force, in_event > 0, out > 0)
            release = release_time(series)
            until = release if release is not None else math.inf
            stopped = stop_time(t, speed, contact, until, STOPPED_SPEED_M_S)
            slowest = slowest_touching(t, speed, contact, until)
            if w.synchronised:
                partner_stopped = stop_time(t, partner, contact, until, STOPPED_SPEED_M_S)
            if release is not None:
                speed_after, path_after = speed_after_release(series, release)
        bound = self.force_bounds.get((w.event or "", self.arm_names[w.block.arm - 1]))
        return {
            **w.block.to_dict(), "at_s": json_number(w.start_s) if w.start_s is not None
            else None, "touched": contact is not None,
            "contact_s": json_number(contact) if contact is not None else None,
            "event": w.event,
            "synchronised": w.synchronised,
            "release_s": json_number(release) if release is not None else None,
            "stop_latency_s": json_number(stopped - contact)
            if contact is not None and stopped is not None else None,
            "partner_stop_latency_s": json_number(partner_stopped - contact)
            if contact is not None and partner_stopped is not None else None,
            "slowest_touching_m_s": json_number(slowest) if slowest is not None else None,
            "force_peak_n": json_number(float(forces.max())),
            "force_steady_n": json_number(float(np.median(steady))),
            "force_tool_steady_n": json_number(tool_steady) if tool_steady is not None
            else None,
            "force_bound_n": json_number(bound) if bound is not None else None,
            "saturated_fraction": json_number(w.saturated_steps / max(w.block_steps, 1)),
            "speed_after_release_max": json_number(speed_after)
            if speed_after is not None else None,
            "path_speed_after_release_max": json_number(path_after)
            if path_after is not None else None,
            "v_max": json_number(w.v_max) if w.v_max is not None else None,
            "tool_gap_drift_m": json_number(w.gap_drift_m) if w.synchronised else None,
            "tool_gap_drift_held_m": json_number(w.gap_drift_held_m) if w.synchronised
            else None,
            # no event to resume: untouched, or touched while the arm held its pose
            "resumed": w.resumed if w.event is not None else None,
            **_stick_yield(w.stick_yields),
            "struck_moving_in": w.struck_moving_in,
        }


def _steady_part(samples: np.ndarray) -> np.ndarray:
    """The second half of a block's samples (all of them when there are 10 or fewer)."""
    return samples[len(samples) // 2:] if len(samples) > 10 else samples


def _stick_yield(yields: list[float]) -> dict[str, Any]:
    """A block's ``stick_yield_peak_m``, ``stick_yield_steady_m`` (the median of the hold's
    second half, as the steady force) and ``stick_held`` (steady yield at most STICK_HELD_M);
    None, None and False when the hold never began (the run ended first)."""
    if not yields:
        return {"stick_yield_peak_m": None, "stick_yield_steady_m": None, "stick_held": False}
    steady = float(np.median(_steady_part(np.array(yields))))
    return {"stick_yield_peak_m": json_number(max(yields)),
            "stick_yield_steady_m": json_number(steady), "stick_held": steady <= STICK_HELD_M}


def _believed_payload(payload: Payload | None, config: RunConfig) -> Payload | None:
    """The controller's view of a held payload: the true one, mass and inertia scaled by
    the configured model mismatch."""
    if payload is None or (config.payload_mass_error == 0.0
                           and config.payload_inertia_error == 0.0):
        return payload
    return replace(payload, mass_kg=payload.mass_kg * (1.0 + config.payload_mass_error),
                   inertia=np.asarray(payload.inertia) * (1.0 + config.payload_inertia_error))


def _gap_drift(step: _Step, states: list[ArmState], names: list[str]) -> float:
    """|distance between the tools - its nominal value at the same common reference|."""
    assert step.group is not None
    arms = step.group.action.robots
    nominal = [step.paths[a].point_at(k * step.group.c)
               for a, k in zip(arms, step.group.action.ratios, strict=True)]
    actual = [states[names.index(a)].position_m for a in arms]
    return abs(float(np.linalg.norm(actual[0] - actual[1]))
               - float(np.linalg.norm(nominal[0] - nominal[1])))


def _time_profile(length: float, limits: Limits) -> Profile:
    w0 = (TIME_START_SPEED_FRACTION * limits.v_max) ** 2
    return plan_profile(length, limits.v_max, limits.a_max, limits.u_max,
                        regularisation=StartSpeed(w0))


def run_task(task: TaskModel, config: RunConfig | None = None, *,
             progress: Callable[[float, int], None] | None = None) -> RunResult:
    """Run a task in closed loop in the PyBullet world.

    Parameters
    ----------
    task : TaskModel
        The task (two arms).
    config : RunConfig, optional
        What to run (default: the event-based law, 3 workpieces, no block).
    progress : callable, optional
        Called every simulated second with (simulated time [s], workpieces delivered).

    Returns
    -------
    RunResult
        The measured metrics.
    """
    return _Run(task, config or RunConfig(), progress).run()
