"""The layout and settings of the two-arm world (SPEC §3 carry task), as frozen data.

Placement [design choice, docs/plant.md]: arm 1 stands at the world origin facing +x,
arm 2 at (1.4, 0, 0) facing -x; a table between them on the -y side carries the pick
area (arm 1's side) and the place area (arm 2's side); the handover point lies above the
middle, where both arms reach it. The idle poses hold the tools about 0.6 m apart, pointing
down.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from verification.sim.errors import SimConfigError


def _pose(x: float, y: float, z: float, yaw: float = 0.0) -> np.ndarray:
    T = np.eye(4)
    c, s = np.cos(yaw), np.sin(yaw)
    T[:3, :3] = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
    T[:3, 3] = [x, y, z]
    return T


@dataclass(frozen=True)
class CameraConfig:
    """The overhead camera of the vision system (PyBullet's software renderer).

    Attributes
    ----------
    eye, target : tuple of float, m
        Camera position and the point it looks at (world).
    up : tuple of float
        Image "up" direction (world).
    width_px, height_px : int
    fov_deg : float, deg
        Vertical field of view.
    near_m, far_m : float, m
        Clipping planes.
    noise_m : float, m
        Standard deviation of the Gaussian noise added to each coordinate of the estimate
        (the stated noise of the sensor; the image discretisation adds at most half a pixel).
    """

    eye: tuple[float, float, float] = (0.7, -0.45, 1.45)
    target: tuple[float, float, float] = (0.7, -0.45, 0.3)
    up: tuple[float, float, float] = (0.0, 1.0, 0.0)
    width_px: int = 320
    height_px: int = 240
    fov_deg: float = 40.0
    near_m: float = 0.1
    far_m: float = 3.0
    noise_m: float = 0.002


@dataclass(frozen=True)
class StickConfig:
    """The "wooden stick" obstacle: a capsule held by a hand of limited force.

    Attributes
    ----------
    radius_m, length_m : float, m
    mass_kg : float, kg
    max_force_n : float, N
        The strongest push the hand holding it exerts (the stick yields beyond that).
    speed_m_s : float, m/s
        Speed at which the hand moves in and out.
    parked : tuple of float, m
        Where the stick waits when not in use (out of every arm's reach).
    friction : float
        Coulomb friction coefficient of the stick surface; PyBullet combines it with the
        link's (0.5) as their product. Friction forces are part of the logged contact force
        (docs/plant.md).
    """

    radius_m: float = 0.015
    length_m: float = 0.6
    mass_kg: float = 0.3
    max_force_n: float = 200.0
    speed_m_s: float = 0.5
    parked: tuple[float, float, float] = (0.7, 2.5, 0.3)
    friction: float = 0.0


@dataclass(frozen=True)
class WorldConfig:
    """Everything that defines a world; the same config and seed give the same log.

    Attributes
    ----------
    dt_s : float, s
        Control and physics period (1 kHz).
    solver_iterations : int
        PyBullet's constraint-solver iterations per step.
    bases : tuple of np.ndarray, each (4, 4)
        World poses of the two arms' frame {0} (on the floor; the pedestal is in d1).
    tool_length_m : float, m
        Tool frame offset along z6 from the wrist centre (flange plus gripper).
    idle_poses : tuple of np.ndarray, each (6,), rad
    inertia_policy : str
        ``"physical"`` (triangle-inequality corrections, docs/plant.md) or ``"published"``.
    table_centre, table_size : tuple of float, m
    workpiece_size_m : float, m
        Edge of the cubic workpiece.
    workpiece_mass_kg : float, kg
    workpiece_start_m : tuple of float, m
        Centre of the workpiece at the start (in the pick area, resting on the table).
    place_position_m : tuple of float, m
        Centre of the workpiece in the place area (arm 2's side).
    handover_position_m : tuple of float, m
        Where the workpiece changes hands.
    grasp_tolerance_m : float, m
        A gripper closes on the workpiece only if the tool point is this close to its centre.
    joint_noise_rad : float, rad
        Standard deviation of the measurement noise on q (0: exact encoders).
    seed : int
        Seed of every random stream (measurement and vision noise).
    gravity : tuple of float, m/s^2
    camera, stick : CameraConfig, StickConfig
    rotor_inertia : str
        ``"reflected"``: the arms move as if their motors' reflected inertia ``Jm G^2`` were
        there (added through the torques, docs/plant.md); ``"none"``: rigid links only.
    contact_filter_steps : int
        Width of the sliding median applied to contact forces (removes the one-step
        impulses of first contact); odd, >= 1.
    """

    dt_s: float = 1e-3
    solver_iterations: int = 50
    bases: tuple[np.ndarray, np.ndarray] = field(
        default_factory=lambda: (_pose(0.0, 0.0, 0.0), _pose(1.4, 0.0, 0.0, np.pi)))
    tool_length_m: float = 0.15
    idle_poses: tuple[np.ndarray, np.ndarray] = field(default_factory=lambda: (
        np.array([0.0, 1.28, -3.52, 0.0, -0.90, 0.0]),
        np.array([0.0, 1.28, -3.52, 0.0, -0.90, 0.0])))
    inertia_policy: str = "physical"
    table_centre: tuple[float, float, float] = (0.7, -0.45, 0.15)
    table_size: tuple[float, float, float] = (0.8, 0.4, 0.3)
    workpiece_size_m: float = 0.05
    workpiece_mass_kg: float = 0.5
    workpiece_start_m: tuple[float, float, float] = (0.55, -0.45, 0.325)
    place_position_m: tuple[float, float, float] = (0.85, -0.45, 0.325)
    handover_position_m: tuple[float, float, float] = (0.7, 0.0, 0.75)
    grasp_tolerance_m: float = 0.01
    joint_noise_rad: float = 0.0
    seed: int = 0
    gravity: tuple[float, float, float] = (0.0, 0.0, -9.81)
    camera: CameraConfig = field(default_factory=CameraConfig)
    stick: StickConfig = field(default_factory=StickConfig)
    contact_filter_steps: int = 5
    rotor_inertia: str = "reflected"

    def __post_init__(self) -> None:
        if not 1e-5 <= self.dt_s <= 1e-2:
            raise SimConfigError(f"dt_s = {self.dt_s} s should be between 1e-5 and 1e-2")
        if not isinstance(self.seed, int | np.integer) or self.seed < 0:
            raise SimConfigError(f"seed = {self.seed} should be an integer >= 0")
        if self.solver_iterations < 1:
            raise SimConfigError(f"solver_iterations = {self.solver_iterations} should be >= 1")
        if self.tool_length_m < 0:
            raise SimConfigError(f"tool_length_m = {self.tool_length_m} m should be >= 0")
        if self.contact_filter_steps < 1 or self.contact_filter_steps % 2 == 0:
            raise SimConfigError(f"contact_filter_steps = {self.contact_filter_steps} should "
                                 "be odd and >= 1")
        if self.workpiece_mass_kg <= 0 or self.workpiece_size_m <= 0:
            raise SimConfigError(f"workpiece mass {self.workpiece_mass_kg} kg and size "
                                 f"{self.workpiece_size_m} m should be > 0")
        if self.joint_noise_rad < 0 or self.camera.noise_m < 0:
            raise SimConfigError("noise levels should be >= 0, got joint_noise_rad = "
                                 f"{self.joint_noise_rad}, camera.noise_m = {self.camera.noise_m}")
        if self.rotor_inertia not in ("reflected", "none"):
            raise SimConfigError(f"rotor_inertia {self.rotor_inertia!r} should be "
                                 "'reflected' or 'none'")
        if self.inertia_policy not in ("physical", "published"):
            raise SimConfigError(f"inertia_policy {self.inertia_policy!r} should be "
                                 "'physical' or 'published'")
        for i, (base, idle) in enumerate(zip(self.bases, self.idle_poses, strict=True)):
            if np.asarray(base).shape != (4, 4) or np.asarray(idle).shape != (6,):
                raise SimConfigError(f"arm {i + 1}: base should be (4, 4) and idle pose (6,)")

    @property
    def tool(self) -> np.ndarray:
        """Tool transform in frame {6}: ``Tz(tool_length_m)``."""
        T = np.eye(4)
        T[2, 3] = self.tool_length_m
        return T
