"""The task model: one declarative description of a multi-arm task (issue 9 §1), as frozen data.

Everything the controller, the supervisor, the experiments and code generation need to know
about a task is here, once: the arms and where they stand, the workpiece, the named tool
poses, the Petri net, and the event table (one row per transition: which arms it moves, the
motion, its limits, gains and bias, whether it is synchronised). Values are validated by
:mod:`eventplan.task.loader` when a task file is read; the types here trust what they hold.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from codegen.controller_model import TargetRegion
from eventplan.task.errors import TaskError
from petrikit.net import PetriNet

__all__ = ["Arm", "Bias", "EventRow", "Gains", "Limits", "Motion", "MotionStep", "Pose",
           "TaskModel", "Workpiece"]


class Motion(StrEnum):
    """What one step of an event does (the ``motion`` key of a step)."""

    CARTESIAN = "cartesian"
    """A straight tool segment, orientation by the angle turned through (SPEC §2.3)."""
    JOINT = "joint"
    """A straight segment in joint space to the joint angles of the target pose."""
    GRIPPER_CLOSE = "gripper-close"
    """Close the gripper on the workpiece (grasp)."""
    GRIPPER_OPEN = "gripper-open"
    """Open the gripper (release)."""
    VISION = "vision"
    """Wait until the camera locates a workpiece; its position fills the vision poses."""


@dataclass(frozen=True)
class Arm:
    """One arm of the task.

    Attributes
    ----------
    name : str
        The arm's name in the task file (``arm1``).
    base_m : np.ndarray, shape (3,), m
        Position of the arm's frame {0} in the world.
    base_yaw_rad : float, rad
        Rotation of frame {0} about the world's z axis.
    ik_config : str
        The inverse-kinematics configuration flags every pose of this arm is solved in
        (``"run"``: right, elbow up, wrist not flipped); one family, so that no path between
        two poses passes a configuration change.
    tool_length_m : float, m
        Offset of the tool point from the wrist flange along the last joint axis z6.
    """

    name: str
    base_m: np.ndarray
    base_yaw_rad: float
    ik_config: str
    tool_length_m: float

    @property
    def tool(self) -> np.ndarray:
        """The tool transform in frame {6}, ``Tz(tool_length_m)``: shape (4, 4)."""
        T = np.eye(4)
        T[2, 3] = self.tool_length_m
        return T

    @property
    def base(self) -> np.ndarray:
        """The base transform, world from {0}: ``np.ndarray``, shape (4, 4)."""
        c, s = np.cos(self.base_yaw_rad), np.sin(self.base_yaw_rad)
        T = np.eye(4)
        T[:3, :3] = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
        T[:3, 3] = self.base_m
        return T


@dataclass(frozen=True)
class Pose:
    """A named tool pose of one arm, in the world frame.

    Attributes
    ----------
    name : str
        The key under ``[poses]``.
    arm : str
        The arm whose tool takes this pose.
    position_m : np.ndarray, shape (3,), m
        Tool point in the world; for a vision pose, the offset from the located workpiece.
    rpy_rad : np.ndarray, shape (3,), rad
        Tool orientation as roll, pitch, yaw about the world's fixed x, y, z axes.
    from_vision : bool
        True when the position is filled online: the located workpiece plus ``position_m``
        (online event planning, SPEC §3).
    """

    name: str
    arm: str
    position_m: np.ndarray
    rpy_rad: np.ndarray
    from_vision: bool = False

    @property
    def rotation(self) -> np.ndarray:
        """Tool orientation in the world, ``Rz(yaw) Ry(pitch) Rx(roll)``: shape (3, 3)."""
        roll, pitch, yaw = self.rpy_rad
        cr, sr, cp, sp, cy, sy = (np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch),
                                  np.cos(yaw), np.sin(yaw))
        return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                         [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                         [-sp, cp * sr, cp * cr]])

    def transform(self, workpiece_m: np.ndarray | None = None) -> np.ndarray:
        """The pose as a world transform.

        Parameters
        ----------
        workpiece_m : np.ndarray, shape (3,), m, optional
            The located workpiece; required for a vision pose, ignored otherwise.

        Returns
        -------
        np.ndarray, shape (4, 4)
            World from tool.

        Raises
        ------
        TaskError
            A vision pose without ``workpiece_m``.
        """
        T = np.eye(4)
        T[:3, :3] = self.rotation
        if self.from_vision:
            if workpiece_m is None:
                raise TaskError(f"pose {self.name!r} is filled from vision: give workpiece_m")
            T[:3, 3] = np.asarray(workpiece_m, dtype=float) + self.position_m
        else:
            T[:3, 3] = self.position_m
        return T


@dataclass(frozen=True)
class Limits:
    """The path limits of one event (eq. 1–2).

    Attributes
    ----------
    v_max : float
        Speed limit [m/s].
    a_max : float
        Acceleration limit [m/s²].
    u_max : float
        Bound on ``u = da/ds`` [1/s²].
    """

    v_max: float
    a_max: float
    u_max: float


@dataclass(frozen=True)
class Gains:
    """The gains of the event-based law (eq. 6) for position and orientation.

    Attributes
    ----------
    k_p : float
        Position gain [1/s²].
    k_v : float
        Velocity gain [1/s].
    k_p_rot : float
        Orientation gain [1/s²].
    k_v_rot : float
        Angular-velocity gain [1/s].
    """

    k_p: float
    k_v: float
    k_p_rot: float
    k_v_rot: float


@dataclass(frozen=True)
class Bias:
    """The bias of eq. 7: ``k0 · f(s_f − s)`` along the path.

    Attributes
    ----------
    k0 : float
        Size of the bias [m/s²].
    k1 : float
        Shape of the fade near the goal [-].
    k2 : float
        Weight of the remaining path length [1/m].
    """

    k0: float
    k1: float
    k2: float


@dataclass(frozen=True)
class MotionStep:
    """One step of an event: a motion of some arms, or a gripper or vision action.

    Attributes
    ----------
    motion : Motion
        What the step does.
    arms : tuple of str
        The arms it moves or acts with (none for vision).
    targets : tuple of str
        For a path motion, the pose each of ``arms`` goes to (same order); empty otherwise.
    """

    motion: Motion
    arms: tuple[str, ...]
    targets: tuple[str, ...] = ()


@dataclass(frozen=True)
class EventRow:
    """One row of the event table: what firing a transition makes the arms do (SPEC §3).

    Attributes
    ----------
    transition : str
        The transition's id in the net.
    arms : tuple of str
        The arms the event occupies (none for the vision event).
    steps : tuple of MotionStep
        What the event does, in order.
    limits : Limits
        Path limits of its motions.
    gains : Gains
        Gains of eq. 6.
    bias : Bias
        Bias of eq. 7.
    synchronised : bool
        True when its arms move against one common action reference (SPEC §2.4).
    """

    transition: str
    arms: tuple[str, ...]
    steps: tuple[MotionStep, ...]
    limits: Limits
    gains: Gains
    bias: Bias
    synchronised: bool


@dataclass(frozen=True)
class Workpiece:
    """The carried part.

    Attributes
    ----------
    size_m : float, m
        Edge of the cube.
    mass_kg : float, kg
        Its mass (the payload of the arm that holds it).
    start_m : np.ndarray, shape (3,), m
        Where the first workpiece appears (centre).
    region : TargetRegion or None
        Where the camera may locate one (a box in the world frame, ``region_m`` in the
        file): a located target outside it, NaN or infinite, puts the arm that would move to
        it in a safe stop. None only in a task without vision poses.
    """

    size_m: float
    mass_kg: float
    start_m: np.ndarray
    region: TargetRegion | None = None


@dataclass(frozen=True)
class TaskModel:
    """A whole task: arms, workpiece, poses, net and event table.

    Attributes
    ----------
    name : str
        The task's name.
    source : str
        Where it was read from (a file path, or ``builtin:NAME``).
    arms : tuple of Arm
        In the task file's order.
    workpiece : Workpiece
        The carried part.
    poses : dict of str to Pose
        Named poses.
    net : PetriNet
        The task's net.
    events : dict of str to EventRow
        One row per transition of the net, keyed by transition id.
    idle : dict of str to str
        Each arm's idle pose (where it starts and rests).
    """

    name: str
    source: str
    arms: tuple[Arm, ...]
    workpiece: Workpiece
    poses: dict[str, Pose]
    net: PetriNet
    events: dict[str, EventRow]
    idle: dict[str, str]

    def arm(self, name: str) -> Arm:
        """The arm named ``name``.

        Parameters
        ----------
        name : str
            An arm of the task.

        Returns
        -------
        Arm
            That arm.
        """
        return next(a for a in self.arms if a.name == name)
