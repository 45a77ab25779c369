"""The PUMA 560 model: kinematics, dynamics, computed torque, inverse kinematics, URDF.

The public entry is :func:`puma560`; the controller's law on it is
:mod:`verification.robot.control`; see ``docs/plant.md``.
"""

from verification.robot.control import (
    computed_torque,
    joint_pd_acceleration,
    joint_pd_torque,
    task_space_computed_torque,
)
from verification.robot.errors import (
    ParameterError,
    RobotError,
    ShapeError,
    SingularConfigurationError,
    UnreachablePoseError,
)
from verification.robot.ik import IKSolution, IKStatus, configuration_flags, ikine_a, ikine_all
from verification.robot.inertia import (
    InertiaCheck,
    InertiaStatus,
    check_inertia,
    correct_inertia,
)
from verification.robot.kinematics import (
    SingularityMeasures,
    SingularityStatus,
    singularity_measures,
)
from verification.robot.model import Payload, Puma560, physical_inertias, puma560
from verification.robot.params import PACKAGED_PARAMS, Puma560Params, load_params

__all__ = [
    "PACKAGED_PARAMS",
    "IKSolution",
    "IKStatus",
    "InertiaCheck",
    "InertiaStatus",
    "ParameterError",
    "Payload",
    "Puma560",
    "Puma560Params",
    "RobotError",
    "ShapeError",
    "SingularConfigurationError",
    "SingularityMeasures",
    "SingularityStatus",
    "UnreachablePoseError",
    "check_inertia",
    "computed_torque",
    "configuration_flags",
    "correct_inertia",
    "ikine_a",
    "ikine_all",
    "joint_pd_acceleration",
    "joint_pd_torque",
    "load_params",
    "physical_inertias",
    "puma560",
    "singularity_measures",
    "task_space_computed_torque",
]
