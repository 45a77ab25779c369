"""The PUMA 560 model: kinematics, dynamics, inverse kinematics and a URDF writer.

The public entry is :func:`puma560`; see ``docs/plant.md``.
"""

from verification.robot.errors import (
    ParameterError,
    RobotError,
    ShapeError,
    SingularConfigurationError,
    UnreachablePoseError,
)
from verification.robot.ik import IKSolution, configuration_flags, ikine_a, ikine_all
from verification.robot.inertia import InertiaCheck, check_inertia, correct_inertia
from verification.robot.kinematics import SingularityMeasures, singularity_measures
from verification.robot.model import Payload, Puma560, physical_inertias, puma560
from verification.robot.params import PACKAGED_PARAMS, Puma560Params, load_params

__all__ = [
    "PACKAGED_PARAMS",
    "IKSolution",
    "InertiaCheck",
    "ParameterError",
    "Payload",
    "Puma560",
    "Puma560Params",
    "RobotError",
    "ShapeError",
    "SingularConfigurationError",
    "SingularityMeasures",
    "UnreachablePoseError",
    "check_inertia",
    "configuration_flags",
    "correct_inertia",
    "ikine_a",
    "ikine_all",
    "load_params",
    "physical_inertias",
    "puma560",
    "singularity_measures",
]
