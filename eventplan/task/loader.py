"""Reading a task file (TOML) into a validated :class:`~eventplan.task.model.TaskModel`.

The file's layout is documented in docs/task.md; the shipped default is
``eventplan/tasks/carry.toml``. Every rule is checked here, once, and a broken rule raises
:class:`TaskError` naming the file, the key (``events.t3.steps[0].to.arm2``), the value and
the rule. Unknown keys are refused (a misspelt key is never silently ignored).
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from codegen.controller_model import TargetRegion
from eventplan.task import certify, reach
from eventplan.task.errors import TaskError
from eventplan.task.model import (
    Arm,
    Bias,
    EventRow,
    Gains,
    Limits,
    Motion,
    MotionStep,
    Pose,
    TaskModel,
    Workpiece,
)
from petrikit.errors import PetriKitError
from petrikit.models import CARRY_MODELS
from petrikit.net import PetriNet
from petrikit.pnml import read_pnml

__all__ = ["BUILTIN_TASKS", "check_region_reach", "load_task"]

TASKS_DIR = Path(__file__).resolve().parent.parent / "tasks"
BUILTIN_TASKS: dict[str, Path] = {"carry": TASKS_DIR / "carry.toml"}

# Motions that move arms along a path, and so need a target pose per arm.
_PATH_MOTIONS = frozenset({Motion.CARTESIAN, Motion.JOINT})


class _Table:
    """A TOML table being read: every key taken is checked, the rest refused at the end."""

    def __init__(self, data: Any, where: str, source: str) -> None:
        if not isinstance(data, Mapping):
            raise TaskError(f"{source}: {where or 'the file'} should be a table, got "
                            f"{_show(data)}")
        self.data, self.where, self.source = data, where, source
        self.taken: set[str] = set()

    def key(self, name: str) -> str:
        return f"{self.where}.{name}" if self.where else name

    def fail(self, name: str, rule: str) -> TaskError:
        return TaskError(f"{self.source}: {self.key(name)}: {rule}")

    def raw(self, name: str, default: Any = ...) -> Any:
        self.taken.add(name)
        if name not in self.data:
            if default is ...:
                raise self.fail(name, "missing (required)")
            return default
        return self.data[name]

    def table(self, name: str, default: Any = ...) -> _Table:
        return _Table(self.raw(name, default), self.key(name), self.source)

    def text(self, name: str, default: Any = ...) -> str:
        value = self.raw(name, default)
        if not isinstance(value, str) or not value:
            raise self.fail(name, f"should be a non-empty string, got {_show(value)}")
        return value

    def flag(self, name: str, default: Any = ...) -> bool:
        value = self.raw(name, default)
        if not isinstance(value, bool):
            raise self.fail(name, f"should be true or false, got {_show(value)}")
        return value

    def number(self, name: str, default: Any = ..., *, positive: bool = False,
               nonnegative: bool = False) -> float:
        value = self.raw(name, default)
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.fail(name, f"should be a number, got {_show(value)}")
        value = float(value)
        if not math.isfinite(value):
            raise self.fail(name, f"should be finite, got {value}")
        if positive and not value > 0:
            raise self.fail(name, f"should be > 0, got {value:g}")
        if nonnegative and value < 0:
            raise self.fail(name, f"should be >= 0, got {value:g}")
        return value

    def vector(self, name: str, size: int, default: Any = ...) -> np.ndarray:
        value = self.raw(name, default)
        if (not isinstance(value, list) or len(value) != size
                or any(isinstance(x, bool) or not isinstance(x, int | float) for x in value)):
            raise self.fail(name, f"should be a list of {size} numbers, got {_show(value)}")
        array = np.array(value, dtype=float)
        if not np.all(np.isfinite(array)):
            raise self.fail(name, f"should be finite, got {value}")
        array.setflags(write=False)
        return array

    def done(self) -> None:
        unknown = sorted(set(self.data) - self.taken)
        if unknown:
            raise self.fail(unknown[0], "unknown key (misspelt?); known here: "
                            + ", ".join(sorted(self.taken)))


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def load_task(task: str | Path = "carry", *, check_reach: bool = True,
              certify_gains: bool = True, allow_unsafe: bool = False) -> TaskModel:
    """Read and validate a task.

    Parameters
    ----------
    task : str or Path
        A built-in task's name (``"carry"``, see ``BUILTIN_TASKS``) or a path to a TOML file.
    check_reach : bool
        Also solve every pose by inverse kinematics and require 5° from every joint limit
        (:func:`eventplan.task.reach.check_reach`), a vision pose at every point of the
        region's grid too (:func:`check_region_reach`); default True.
    certify_gains : bool
        Also certify every event's gains by the stability analysis
        (:func:`eventplan.task.certify.certify`, about 0.7 s); default True.
    allow_unsafe : bool
        Certify, but do not refuse gains that fail (``--allow-unsafe``).

    Returns
    -------
    TaskModel
        The validated task.

    Raises
    ------
    TaskError
        The file is missing, is not TOML, or breaks a rule (a pose out of reach, gains the
        analysis does not certify); the message names the file, the key and the rule.

    Examples
    --------
    >>> task = load_task("carry")
    >>> sorted(task.events) == sorted(task.net.transition_ids)
    True
    """
    path = BUILTIN_TASKS.get(str(task), Path(task))
    source = f"builtin:{task}" if str(task) in BUILTIN_TASKS else str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as err:
        raise TaskError(f"{path}: cannot read the task file ({err.strerror or err})") from None
    except UnicodeDecodeError:
        raise TaskError(f"{path}: not a UTF-8 text file") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise TaskError(f"{path}: not valid TOML: {err}") from None
    model = _task(_Table(data, "", str(path)), path, source)
    if check_reach:
        reach.check_reach(model)
        check_region_reach(model)
    if certify_gains and not allow_unsafe:
        certify.check_certificates(model, certify.certify(model))
    return model


def _task(root: _Table, path: Path, source: str) -> TaskModel:
    head = root.table("task")
    name = head.text("name")
    net = _net(head, path)
    head.text("description", "")
    head.done()

    arms_raw = root.raw("arms")
    if not isinstance(arms_raw, list) or not arms_raw:
        raise root.fail("arms", "should be a non-empty array of tables ([[arms]])")
    arms = tuple(_arm(_Table(a, f"arms[{i}]", root.source)) for i, a in enumerate(arms_raw))
    names = [a.name for a in arms]
    if len(set(names)) != len(names):
        raise root.fail("arms", f"arm names should be unique, got {names}")

    workpiece_table = root.table("workpiece")
    workpiece = _workpiece(workpiece_table)
    poses_table = root.table("poses")
    poses = {key: _pose(poses_table.table(key), key, names) for key in list(poses_table.data)}
    poses_table.done()
    from_vision = [name for name, pose in poses.items() if pose.from_vision]
    if from_vision and workpiece.region is None:
        raise workpiece_table.fail("region_m", "missing (required: poses "
                                   + ", ".join(from_vision) + " are filled from vision)")

    idle_table = root.table("idle")
    idle = {}
    for arm in names:
        pose = idle_table.text(arm)
        _check_pose_of(idle_table, arm, pose, arm, poses)
        if poses[pose].from_vision:
            raise idle_table.fail(arm, f"the idle pose {pose!r} cannot be filled from vision")
        idle[arm] = pose
    idle_table.done()

    defaults = root.table("defaults")
    default_limits = _limits(defaults.table("limits"))
    default_gains = _gains(defaults.table("gains"))
    default_bias = _bias(defaults.table("bias"))
    defaults.done()

    events_table = root.table("events")
    events = {}
    for transition in list(events_table.data):
        if transition not in net.transition_ids:
            raise events_table.fail(transition, "not a transition of the net; its transitions: "
                                    + ", ".join(net.transition_ids))
        events[transition] = _event(events_table.table(transition), transition, names, poses,
                                    default_limits, default_gains, default_bias)
    events_table.done()
    missing = [t for t in net.transition_ids if t not in events]
    if missing:
        raise root.fail("events", "no row for transition " + ", ".join(missing)
                        + " of the net (every transition needs one)")
    root.done()
    return TaskModel(name=name, source=source, arms=arms, workpiece=workpiece, poses=poses,
                     net=net, events=events, idle=idle)


def _net(head: _Table, path: Path) -> PetriNet:
    net_name = head.text("net")
    if net_name in CARRY_MODELS:
        return CARRY_MODELS[net_name]()
    net_path = Path(net_name)
    if not net_path.is_absolute():
        net_path = path.parent / net_path
    if net_path.suffix.lower() != ".pnml":
        raise head.fail("net", f"{net_name!r} is neither a built-in net ("
                        + ", ".join(CARRY_MODELS) + ") nor a .pnml file")
    try:
        return read_pnml(net_path)
    except PetriKitError as err:
        raise head.fail("net", str(err)) from None
    except OSError as err:
        raise head.fail("net", f"cannot read {net_path}: {err.strerror or err}") from None


def _arm(table: _Table) -> Arm:
    config = table.text("ik_config", "run")
    if len(config) != 3 or config[0] not in "lr" or config[1] not in "ud" \
            or config[2] not in "nf":
        raise table.fail("ik_config", f"{config!r} should be three letters: l|r, u|d, n|f "
                         "(left/right, elbow up/down, wrist not flipped/flipped)")
    arm = Arm(name=table.text("name"), base_m=table.vector("base_m", 3),
              base_yaw_rad=table.number("base_yaw_rad", 0.0), ik_config=config,
              tool_length_m=table.number("tool_length_m", nonnegative=True))
    table.done()
    return arm


def _workpiece(table: _Table) -> Workpiece:
    start = table.vector("start_m", 3)
    region = _region(table.table("region_m")) if "region_m" in table.data else None
    table.taken.add("region_m")
    if region is not None and not region.contains(start):
        raise table.fail("region_m", f"the box {region.min_m.tolist()} .. "
                         f"{region.max_m.tolist()} m should hold start_m = {start.tolist()}")
    workpiece = Workpiece(size_m=table.number("size_m", positive=True),
                          mass_kg=table.number("mass_kg", positive=True),
                          start_m=start, region=region)
    table.done()
    return workpiece


def _region(table: _Table) -> TargetRegion:
    """The box where the camera may locate a workpiece (world frame): min < max per axis."""
    lo, hi = table.vector("min", 3), table.vector("max", 3)
    table.done()
    for axis, a, b in zip("xyz", lo, hi, strict=True):
        if not a < b:
            raise table.fail("max", f"{hi.tolist()}: the {axis} range [{a:g}, {b:g}] m "
                             "should have min < max")
    return TargetRegion(min_m=lo, max_m=hi)


def check_region_reach(task: TaskModel) -> int:
    """Every vision pose solved at every point of the region's 3 x 3 x 3 grid (its corners,
    the edges' midpoints, the faces' centres and its centre) with the 5° margin.

    The rule is checked on these 27 points, not on the whole box: reach and margins are
    smooth in the located point, and the box is small beside the arm, but a fold of the
    inverse kinematics strictly between two grid points would not be seen.

    Parameters
    ----------
    task : TaskModel

    Returns
    -------
    int
        The number of (pose, point) pairs solved.

    Raises
    ------
    TaskError
        A vision pose out of reach, or within 5° of a joint limit, at a point of the region;
        the message names ``workpiece.region_m``, the point and the pose.
    """
    region = task.workpiece.region
    vision = [pose for pose in task.poses.values() if pose.from_vision]
    if region is None or not vision:
        return 0
    models = {arm.name: reach.arm_model(arm) for arm in task.arms}
    solved = 0
    for point in region.grid(3):
        for pose in vision:
            try:
                reach.solve_pose(task, pose, workpiece_m=point, model=models[pose.arm])
            except TaskError as err:
                raise TaskError(f"{task.source}: workpiece.region_m: with the workpiece "
                                f"located at {np.round(point, 4).tolist()} m, {err}") from None
            solved += 1
    return solved


def _pose(table: _Table, name: str, arms: list[str]) -> Pose:
    arm = table.text("arm")
    if arm not in arms:
        raise table.fail("arm", f"{arm!r} is not an arm of the task ({', '.join(arms)})")
    from_vision = table.flag("from_vision", False)
    pose = Pose(name=name, arm=arm, position_m=table.vector("position_m", 3),
                rpy_rad=table.vector("rpy_rad", 3), from_vision=from_vision)
    table.done()
    return pose


def _check_pose_of(table: _Table, key: str, pose: str, arm: str, poses: dict[str, Pose]) -> None:
    if pose not in poses:
        raise table.fail(key, f"no pose named {pose!r} under [poses]")
    if poses[pose].arm != arm:
        raise table.fail(key, f"pose {pose!r} belongs to {poses[pose].arm}, not {arm}")


def _limits(table: _Table, base: Limits | None = None) -> Limits:
    def get(name: str) -> float:
        default = getattr(base, name) if base is not None else ...
        return table.number(name, default, positive=True)

    limits = Limits(v_max=get("v_max"), a_max=get("a_max"), u_max=get("u_max"))
    table.done()
    return limits


def _gains(table: _Table, base: Gains | None = None) -> Gains:
    def get(name: str) -> float:
        default = getattr(base, name) if base is not None else ...
        return table.number(name, default, positive=True)

    gains = Gains(k_p=get("k_p"), k_v=get("k_v"), k_p_rot=get("k_p_rot"), k_v_rot=get("k_v_rot"))
    table.done()
    return gains


def _bias(table: _Table, base: Bias | None = None) -> Bias:
    def get(name: str) -> float:
        default = getattr(base, name) if base is not None else ...
        return table.number(name, default, nonnegative=True)

    bias = Bias(k0=get("k0"), k1=get("k1"), k2=get("k2"))
    table.done()
    return bias


def _event(table: _Table, transition: str, arms: list[str], poses: dict[str, Pose],
           limits: Limits, gains: Gains, bias: Bias) -> EventRow:
    event_arms = table.raw("arms")
    if not isinstance(event_arms, list) or any(a not in arms for a in event_arms) \
            or len(set(event_arms)) != len(event_arms):
        raise table.fail("arms", "should be a list of distinct arms of the task ("
                         f"{', '.join(arms)}), got {_show(event_arms)}")
    steps_raw = table.raw("steps")
    if not isinstance(steps_raw, list) or not steps_raw:
        raise table.fail("steps", "should be a non-empty array of steps")
    steps = tuple(_step(_Table(s, table.key(f"steps[{i}]"), table.source), event_arms, poses)
                  for i, s in enumerate(steps_raw))
    used = {arm for step in steps for arm in step.arms}
    if used != set(event_arms):
        raise table.fail("arms", f"{sorted(event_arms)} should be exactly the arms its steps use, "
                         f"{sorted(used)}")
    synchronised = table.flag("synchronised")
    moving = [step for step in steps if step.motion in _PATH_MOTIONS]
    if synchronised and len(event_arms) < 2:
        raise table.fail("synchronised", "true needs two or more arms")
    if not synchronised and any(len(step.arms) > 1 for step in moving):
        raise table.fail("synchronised", "false, but a step moves several arms along paths "
                         "(they would not stop together, SPEC §2.4)")
    row = EventRow(
        transition=transition, arms=tuple(event_arms), steps=steps,
        limits=_limits(table.table("limits", {}), limits),
        gains=_gains(table.table("gains", {}), gains),
        bias=_bias(table.table("bias", {}), bias),
        synchronised=synchronised)
    table.done()
    return row


def _step(table: _Table, event_arms: list[str], poses: dict[str, Pose]) -> MotionStep:
    kind = table.text("motion")
    try:
        motion = Motion(kind)
    except ValueError:
        raise table.fail("motion", f"{kind!r} is not one of "
                         + ", ".join(m.value for m in Motion)) from None
    if motion is Motion.VISION:
        step = MotionStep(motion, ())
    elif motion in _PATH_MOTIONS:
        to = table.table("to")
        moved, targets = [], []
        for arm in list(to.data):
            if arm not in event_arms:
                raise to.fail(arm, f"not an arm of this event ({', '.join(event_arms)})")
            pose = to.text(arm)
            _check_pose_of(to, arm, pose, arm, poses)
            moved.append(arm)
            targets.append(pose)
        if not targets:
            raise table.fail("to", "names no arm: give {arm = \"pose\"} for each arm it moves")
        to.done()
        step = MotionStep(motion, tuple(moved), tuple(targets))
    else:
        arm_names = table.raw("arms")
        if not isinstance(arm_names, list) or not arm_names \
                or any(a not in event_arms for a in arm_names):
            raise table.fail("arms", f"should list arms of this event ({', '.join(event_arms)}), "
                             f"got {_show(arm_names)}")
        step = MotionStep(motion, tuple(arm_names))
    table.done()
    return step
