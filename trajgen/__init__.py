"""trajgen: the non-time-based profile of SPEC §2.2 (eq. 4), its checks, paths and eq. 8.

The core is imported here; the heavy parts (``trajgen.derivation`` with sympy,
``trajgen.ocp`` with CasADi) are imported only by those who need them. See docs/trajgen.md.
"""

from trajgen.errors import LimitError, OcpError, PathError, SyncError, TrajgenError
from trajgen.profile import (
    Case,
    PathProfile,
    Profile,
    ProfileStatus,
    evaluate,
    kinematics_at_time,
    plan_profile,
    s_at_time,
    speed_slope,
    state_at,
    time_at,
)
from trajgen.regularisation import StartSpeed, Truncation, VelocityBias

__all__ = [
    "Case", "LimitError", "OcpError", "PathError", "PathProfile", "Profile", "ProfileStatus",
    "StartSpeed", "SyncError", "TrajgenError", "Truncation", "VelocityBias", "evaluate",
    "kinematics_at_time", "plan_profile", "s_at_time", "speed_slope", "state_at", "time_at",
]
