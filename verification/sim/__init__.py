"""The PyBullet world of the two-arm carry task (SPEC §3, §4); see ``docs/plant.md``."""

from verification.sim.arm import PyBulletArm, load_arm
from verification.sim.errors import SimConfigError, SimError, SimStateError

__all__ = ["PyBulletArm", "SimConfigError", "SimError", "SimStateError", "load_arm"]
