"""Can every arm take every pose of the task? Analytic IK on the PUMA 560 model, checked on load.

Each pose is solved in its arm's configuration family (``Arm.ik_config``) and must be reached
with every joint at least ``JOINT_MARGIN_RAD`` (5°) inside its limits, so that the paths
between poses keep a margin too. A vision pose is checked at the task's default workpiece
location (``Workpiece.start_m``); the located workpiece is checked again online.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from eventplan.task.errors import TaskError
from eventplan.task.model import Arm, Pose, TaskModel
from verification.robot import IKStatus, Puma560, ikine_a, puma560

__all__ = ["JOINT_MARGIN_RAD", "PoseReach", "arm_model", "check_reach", "solve_pose"]

JOINT_MARGIN_RAD = math.radians(5.0)


@dataclass(frozen=True)
class PoseReach:
    """The joint angles of one pose and their distance to the joint limits.

    Attributes
    ----------
    pose : str
        The pose's name.
    arm : str
        The arm that takes it.
    q_rad : np.ndarray, shape (6,), rad
        The joint angles.
    margin_rad : np.ndarray, shape (6,), rad
        Per joint, the distance to the nearer joint limit.
    """

    pose: str
    arm: str
    q_rad: np.ndarray
    margin_rad: np.ndarray

    @property
    def tightest_joint(self) -> int:
        """The joint (1-based) nearest to a limit."""
        return int(np.argmin(self.margin_rad)) + 1


def arm_model(arm: Arm) -> Puma560:
    """The controller's PUMA 560 model of one arm of the task (base and tool from the file).

    Parameters
    ----------
    arm : Arm
        The arm.

    Returns
    -------
    Puma560
        The model, rigid links plus motor inertia, no payload.
    """
    return puma560(base=arm.base, tool=arm.tool)


def solve_pose(task: TaskModel, pose: Pose, workpiece_m: np.ndarray | None = None,
               model: Puma560 | None = None) -> PoseReach:
    """Joint angles for one pose, in its arm's configuration, with the 5° margin required.

    Parameters
    ----------
    task : TaskModel
        The task.
    pose : Pose
        One of its poses.
    workpiece_m : np.ndarray, shape (3,), m, optional
        The located workpiece for a vision pose (default the task's ``start_m``).
    model : Puma560, optional
        The arm's model (default :func:`arm_model`).

    Returns
    -------
    PoseReach
        The solution.

    Raises
    ------
    TaskError
        The pose is out of reach in that configuration, or a joint ends within 5° of a
        limit; the message names the pose, the arm and the joint.
    """
    arm = task.arm(pose.arm)
    model = arm_model(arm) if model is None else model
    location = task.workpiece.start_m if workpiece_m is None else workpiece_m
    target = pose.transform(location if pose.from_vision else None)
    where = f"{task.source}: poses.{pose.name}"
    solution = ikine_a(model, target, arm.ik_config)
    if solution.status is not IKStatus.OK:
        raise TaskError(f"{where}: {pose.arm} cannot reach {np.round(target[:3, 3], 4).tolist()} "
                        f"m in configuration {arm.ik_config!r} ({solution.status})")
    margin = np.minimum(solution.q - model.qlim[:, 0], model.qlim[:, 1] - solution.q)
    reach = PoseReach(pose=pose.name, arm=pose.arm, q_rad=solution.q, margin_rad=margin)
    if margin.min() < JOINT_MARGIN_RAD:
        j = reach.tightest_joint
        gap = math.degrees(margin[j - 1])
        state = (f"is {gap:.1f}° from its limit" if gap >= 0
                 else f"is {-gap:.1f}° outside its limits")
        raise TaskError(f"{where}: joint {j} of {pose.arm} at "
                        f"{math.degrees(solution.q[j - 1]):.1f}° {state}; the rule is at least "
                        f"{math.degrees(JOINT_MARGIN_RAD):.0f}° inside")
    return reach


def check_reach(task: TaskModel) -> dict[str, PoseReach]:
    """Solve every pose of the task; the first that breaks a rule raises.

    Parameters
    ----------
    task : TaskModel
        The task.

    Returns
    -------
    dict of str to PoseReach
        By pose name, in the file's order.

    Raises
    ------
    TaskError
        A pose out of reach or within 5° of a joint limit.
    """
    models = {arm.name: arm_model(arm) for arm in task.arms}
    return {name: solve_pose(task, pose, model=models[pose.arm])
            for name, pose in task.poses.items()}
