"""The task model (issue 9 §1): one declarative description read from a TOML file.

``load_task("carry")`` reads the shipped carry task; ``load_task(path)`` a user's file.
"""

from eventplan.task.errors import TaskError
from eventplan.task.loader import BUILTIN_TASKS, load_task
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

__all__ = ["BUILTIN_TASKS", "Arm", "Bias", "EventRow", "Gains", "Limits", "Motion",
           "MotionStep", "Pose", "TaskError", "TaskModel", "Workpiece", "load_task"]
