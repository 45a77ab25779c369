"""The PyBullet world of a task, built from the task model (no pose written twice).

The plant (``verification.sim``) knows nothing of tasks; this module reads the task model
and lays the world out for it: the arms' bases, their idle joint angles (the idle poses
solved by IK), the tool, a table under the pick and release poses, the camera over the
place where workpieces appear.
"""

from __future__ import annotations

import numpy as np

from eventplan.task.errors import TaskError
from eventplan.task.model import TaskModel
from eventplan.task.reach import solve_pose
from verification.sim.config import CameraConfig, WorldConfig

__all__ = ["CAMERA_HEIGHT_M", "as_point", "world_config"]

#: The camera looks down from this height above the workpiece's start [m].
CAMERA_HEIGHT_M = 1.15
#: The table reaches this far beyond the pick and release points [m].
TABLE_MARGIN_M = 0.2


def world_config(task: TaskModel, *, seed: int = 0, joint_noise_rad: float = 0.0,
                 camera_noise_m: float = 0.002) -> WorldConfig:
    """The world of a two-arm task.

    Parameters
    ----------
    task : TaskModel
        The task (two arms, one tool length).
    seed : int
        Seed of the world's noise streams.
    joint_noise_rad : float
        Standard deviation of the joint-angle measurement noise [rad].
    camera_noise_m : float
        Standard deviation of the vision estimate per axis [m].

    Returns
    -------
    WorldConfig
        The plant's configuration.

    Raises
    ------
    TaskError
        The task does not have two arms with one tool length (what the plant models).
    """
    if len(task.arms) != 2:
        raise TaskError(f"{task.source}: the PyBullet world has two arms; the task has "
                        f"{len(task.arms)}")
    tools = {arm.tool_length_m for arm in task.arms}
    if len(tools) != 1:
        raise TaskError(f"{task.source}: the PyBullet world gives both arms one tool; the task "
                        f"has tool_length_m {sorted(tools)}")
    idle = tuple(solve_pose(task, task.poses[task.idle[arm.name]]).q_rad for arm in task.arms)
    wp = task.workpiece
    start = np.asarray(wp.start_m, dtype=float)
    vision_free = [p.position_m for p in task.poses.values() if not p.from_vision
                   and p.position_m[2] < start[2] + 0.2]
    xs = [start[0], *(p[0] for p in vision_free)]
    top = start[2] - 0.5 * wp.size_m
    table_centre = (float(0.5 * (min(xs) + max(xs))), float(start[1]), float(0.5 * top))
    table_size = (float(max(xs) - min(xs) + 2 * TABLE_MARGIN_M), 2 * TABLE_MARGIN_M, float(top))
    synchronised = [task.poses[pose].position_m for row in task.events.values()
                    if row.synchronised for step in row.steps for pose in step.targets]
    handover = np.mean(synchronised, axis=0) if synchronised else start
    place = min(vision_free, key=lambda p: float(p[2])) if vision_free else start
    camera = CameraConfig(eye=(float(start[0]), float(start[1]), float(start[2]) + CAMERA_HEIGHT_M),
                          target=(float(start[0]), float(start[1]), float(start[2])),
                          noise_m=camera_noise_m)
    return WorldConfig(
        bases=(task.arms[0].base, task.arms[1].base), idle_poses=(idle[0], idle[1]),
        tool_length_m=float(tools.pop()), table_centre=table_centre, table_size=table_size,
        workpiece_size_m=wp.size_m, workpiece_mass_kg=wp.mass_kg,
        workpiece_start_m=as_point(start), place_position_m=as_point(place),
        handover_position_m=as_point(handover),
        joint_noise_rad=joint_noise_rad, seed=seed, camera=camera)


def as_point(x: np.ndarray) -> tuple[float, float, float]:
    """Three floats, as the plant's configuration takes a point or a direction.

    Parameters
    ----------
    x : np.ndarray, shape (3,)
        A point [m] or a direction.

    Returns
    -------
    tuple of 3 float
        The same values.
    """
    return float(x[0]), float(x[1]), float(x[2])
