"""The PyBullet world of the two-arm carry task: arms, table, workpiece, stick, camera.

:class:`TwoArmWorld` is the plant every controller drives: call :meth:`TwoArmWorld.step`
once per 1 ms control period with both arms' torque commands. It saturates them at
``tau_max``, sends them (PyBullet keeps a torque for one step only), steps the physics,
moves the stick along its schedule, and logs the step. Grasp and release are events
(:meth:`grasp`, :meth:`release`); the vision system is :meth:`locate_workpiece`.

PyBullet simulates the rigid links; the motors' reflected inertia ``Jm G^2`` (which PyBullet
cannot represent) is added through the torques when ``config.rotor_inertia`` is
``"reflected"`` (the default; docs/plant.md). The arm with rotors obeys ``(M + D) qdd = tau -
h + tau_c`` (D = diag(Jm G^2), tau_c the contact torque), PyBullet integrates ``M qdd =
tau_links - h + tau_c``: with the predicted ``qdd* = (M + D)^-1 (tau - h + tau_c)``,
``tau_links = tau - D qdd*`` makes the two agree
(:class:`~verification.robot.dynamics.RotorCompensation`). tau_c is the previous step's (the
current one is known only after the step); at a blocked, quasi-static state the prediction
converges to qdd = 0 and the contact balance is exact. Friction is not simulated.

The world builds only the plant (the PyBullet bodies, from the URDF of the rigid links).
The controller's view of the arms is the caller's: build it with
:func:`verification.sim.scenarios.controller_model` (the model that matches this plant)
and give it the payload that :meth:`TwoArmWorld.held_payload` reports after a grasp.
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass
from enum import StrEnum
from typing import Any

import numpy as np

from trajgen.serialise import json_number
from verification.robot import Payload, puma560
from verification.robot.dynamics import RotorCompensation
from verification.robot.errors import ParameterError
from verification.sim._pybullet import pybullet as p
from verification.sim.arm import LINKS, PyBulletArm, load_arm, quaternion_from_matrix
from verification.sim.config import WorldConfig
from verification.sim.contacts import (
    N_LINK_SLOTS,
    NO_CONTACT,
    ContactSample,
    MedianFilter,
    contact_on_arm,
)
from verification.sim.errors import SimConfigError, SimStateError
from verification.sim.logger import StepLog
from verification.sim.vision import VisionEvent, VisionStatus, locate


class GraspStatus(StrEnum):
    """What a grasp or release did."""

    GRASPED = "grasped"
    RELEASED = "released"
    OUT_OF_TOLERANCE = "out_of_tolerance"
    NOT_HELD = "not_held"


@dataclass(frozen=True)
class GraspEvent:
    """Outcome of :meth:`TwoArmWorld.grasp` or :meth:`TwoArmWorld.release`.

    Attributes
    ----------
    status : GraspStatus
    arm : int
        0 or 1.
    t_s : float, s
        Simulated time of the event.
    distance_m : float or None, m
        Tool point to workpiece centre when the gripper closed (0 for a release, None
        when nothing was held).
    payload : Payload or None
        The workpiece as a link-6 payload (for the controller's model) when grasped.
    """

    status: GraspStatus
    arm: int
    t_s: float
    distance_m: float | None
    payload: Payload | None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data (docs/conventions.md).

        Returns
        -------
        dict
            The fields; the payload as ``{"mass_kg", "com_m", "inertia_kg_m2"}`` or None.
        """
        return {"status": str(self.status), "arm": self.arm, "t_s": json_number(self.t_s),
                "distance_m": json_number(self.distance_m),
                "payload": None if self.payload is None else self.payload.to_dict()}


@dataclass(frozen=True)
class StickPush:
    """A scenario's use of the stick: push into a point, hold, withdraw.

    The stick's tip approaches ``target_m`` along ``direction`` from ``approach_m`` away,
    moves ``depth_m`` beyond it (so it presses on whatever is there), stays for
    ``hold_s``, then withdraws and is parked. With ``stop_at_contact`` the hand stops
    the stick where it first touches anything on its way in (an obstacle put in the way,
    not a shove) and holds it there until the hold would have ended.

    Attributes
    ----------
    target_m : tuple of float, m
        World point (a point on an arm link at the scenario's start).
    direction : tuple of float
        Push direction (normalised here).
    t_start_s, hold_s : float, s
    depth_m, approach_m : float, m
    stop_at_contact : bool
    """

    target_m: tuple[float, float, float]
    direction: tuple[float, float, float]
    t_start_s: float
    hold_s: float
    depth_m: float = 0.03
    approach_m: float = 0.15
    stop_at_contact: bool = False

    def __post_init__(self) -> None:
        if np.linalg.norm(self.direction) < 1e-9:
            raise SimConfigError(f"stick direction {self.direction} should be non-zero")
        if self.t_start_s < 0 or self.hold_s < 0 or self.approach_m <= 0 or self.depth_m < 0:
            raise SimConfigError(
                f"stick push times (t_start_s = {self.t_start_s} s, hold_s = {self.hold_s} s) "
                f"and distances (depth_m = {self.depth_m} m, approach_m = {self.approach_m} m) "
                "should be >= 0 (approach_m > 0)")


#: After the stick's hand stops, its constraint takes this long to catch up with it (from
#: the 2 mm it lags at 0.5 m/s to 1 um in 35 ms, probed): the stick's yield is measured from
#: then on (:meth:`TwoArmWorld.stick_yield_m`) [s].
STICK_SETTLE_S = 0.05


class StickPhase(StrEnum):
    """What the stick's hand does in a step."""

    PARKED = "parked"
    MOVING_IN = "moving_in"
    SETTLING = "settling"  # stopped, the constraint still catching up (STICK_SETTLE_S)
    HOLDING = "holding"
    WITHDRAWING = "withdrawing"


def stick_travel_m(tau_s: float, reach_m: float, t_in_s: float, hold_s: float,
                   speed_m_s: float) -> tuple[StickPhase, float]:
    """The hand's phase and how far it has moved the stick in, ``tau_s`` into a push.

    The hand moves in at ``speed_m_s`` until ``reach_m`` (the push's whole travel, or where
    it stopped at a contact), holds until ``t_in_s + hold_s`` (the whole travel's time in
    plus the hold: a stop at a contact does not lengthen the push), then withdraws at the
    same speed.

    Parameters
    ----------
    tau_s : float, s
        Time since the push started.
    reach_m : float, m
        How far in the hand goes.
    t_in_s, hold_s : float, s
        The whole travel's time in, and the hold.
    speed_m_s : float, m/s

    Returns
    -------
    phase : StickPhase
        PARKED once the stick is back.
    x_m : float, m
        The travel from the approach point.
    """
    arrived_s = min(reach_m / speed_m_s, t_in_s)
    if tau_s <= arrived_s:
        return StickPhase.MOVING_IN, tau_s * speed_m_s
    if tau_s <= t_in_s + hold_s:
        settled = tau_s > arrived_s + STICK_SETTLE_S
        return (StickPhase.HOLDING if settled else StickPhase.SETTLING), reach_m
    out = reach_m - (tau_s - t_in_s - hold_s) * speed_m_s
    if out >= 0.0:
        return StickPhase.WITHDRAWING, out
    return StickPhase.PARKED, 0.0


#: PyBullet link indices of the wrist and the gripper (links 5 and 6, frame 6, tool): they
#: collide neither with a workpiece (the gripper holds it) nor with the other arm's.
GRIPPER_LINKS = (4, 5, 6, LINKS.tool_index)


def link_axis_point(frames: np.ndarray, link: int, fraction: float = 0.5) -> np.ndarray:
    """A world point on the axis of a link's main segment, from the arm's frames.

    Link 2: the upper arm (o1 to o2); link 3: the forearm (o3 to the wrist centre); others:
    the link's frame origin.

    Parameters
    ----------
    frames : np.ndarray, shape (7, 4, 4)
        The base and link frames (:meth:`verification.robot.Puma560.fkine_all`), m.
    link : int
        1..6.
    fraction : float
        From the proximal end (0) to the distal end (1).

    Returns
    -------
    np.ndarray, shape (3,), m
    """
    if link == 2:
        a, b = frames[1][:3, 3], frames[2][:3, 3]
    elif link == 3:
        a, b = frames[3][:3, 3], frames[4][:3, 3]
    elif 1 <= link <= 6:
        return frames[link][:3, 3].copy()
    else:
        raise SimConfigError(f"link {link} should be between 1 and 6")
    return a + fraction * (b - a)


def _rotation_z_to(direction: np.ndarray) -> np.ndarray:
    z = direction / np.linalg.norm(direction)
    helper = np.array([0.0, 0.0, 1.0]) if abs(z[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


class TwoArmWorld:
    """Two PUMA 560s, a table, a workpiece, a stick and a camera in one PyBullet client.

    Parameters
    ----------
    config : WorldConfig, optional
    gui : bool
        Open PyBullet's GUI (needs a display) instead of ``p.DIRECT``.
    log_steps : int
        Capacity of the step log (0: no logging).

    Attributes
    ----------
    t_s : float, s
        Simulated time (the end of the last step).
    step_count : int
    arms : list of PyBulletArm
    log : StepLog or None
    last_filtered_force_n : list of float, N
        Per arm, the magnitude of the net contact force after the sliding median
        (``config.contact_filter_steps``) in the last step; what a force metric should read,
        because the raw first-contact impulses reach kN.
    stick : int or None
        The stick's body id; None until the first :meth:`push_stick` (a parked stick is a
        separate island that changes nothing the arms do, but it costs PyBullet a third of
        its step, docs/plant.md).

    Notes
    -----
    A stateful simulator (the I/O edge of the toolkit); close it with :meth:`close` or use
    it as a context manager.
    """

    def __init__(self, config: WorldConfig | None = None, *, gui: bool = False,
                 log_steps: int = 0) -> None:
        self.config = config or WorldConfig()
        cfg = self.config
        self.client = p.connect(p.GUI if gui else p.DIRECT)
        if self.client < 0:
            raise SimStateError("PyBullet could not connect (GUI needs a display)")
        c = self.client
        p.resetSimulation(physicsClientId=c)
        p.setGravity(*cfg.gravity, physicsClientId=c)
        p.setTimeStep(cfg.dt_s, physicsClientId=c)
        p.setPhysicsEngineParameter(numSolverIterations=cfg.solver_iterations,
                                    numSubSteps=0, deterministicOverlappingPairs=1,
                                    physicsClientId=c)
        self.rng = np.random.default_rng(cfg.seed)
        self._urdf_dir = tempfile.TemporaryDirectory(prefix="eventplan_puma_")
        self.arms: list[PyBulletArm] = []
        for i in range(2):
            model = puma560(tool=cfg.tool, base=cfg.bases[i], motor_inertia=False,
                            inertia_policy=cfg.inertia_policy)  # PyBullet's rigid links
            arm = load_arm(c, model, inertia_policy=cfg.inertia_policy,
                           urdf_dir=self._urdf_dir.name, name=f"puma560_arm{i + 1}")
            arm.reset(cfg.idle_poses[i])
            self.arms.append(arm)
        # At a handover the two grippers meet at the workpiece; without fingers modelled their
        # wrists and tools would collide with each other where real fingers interleave.
        for link_a in GRIPPER_LINKS:
            for link_b in GRIPPER_LINKS:
                p.setCollisionFilterPair(self.arms[0].body, self.arms[1].body, link_a, link_b, 0,
                                         physicsClientId=c)
        self._base_models = [arm.model for arm in self.arms]
        self._jm_g2 = [m.with_options(motor_inertia=True).jm_g2 if cfg.rotor_inertia != "none"
                       else np.zeros(6) for m in self._base_models]
        self._contact_torque = [np.zeros(6), np.zeros(6)]
        self.table = self._box(cfg.table_size, cfg.table_centre, mass=0.0,
                               rgba=(0.55, 0.4, 0.25, 1.0))
        self.workpieces: list[int] = []
        self.workpiece = self.add_workpiece(cfg.workpiece_start_m)
        self.stick: int | None = None  # built by the first push_stick
        self._stick_active: StickPush | None = None
        self._stick_parked = True
        # the active push's phase this step and where the hand holds the tip
        self._stick_now: tuple[StickPush, StickPhase, np.ndarray] | None = None
        # the push whose hand stopped at a touch, at which travel [m], and the arm (0, 1)
        # it met there (None: another body)
        self._stick_stop: tuple[StickPush, float, int | None] | None = None
        # saturation and the rotor torques, every period, on the plant's own rigid links
        # (rebuilt with the payload while held; its model is the links' model)
        self._compensations = [RotorCompensation(m, jm, m.tau_max)
                               for m, jm in zip(self._base_models, self._jm_g2, strict=True)]
        self.t_s = 0.0
        self.step_count = 0
        self._grasps: dict[int, int] = {}
        self._held: dict[int, int] = {}  # arm -> the workpiece body it holds
        self._payloads: dict[int, Payload] = {}
        self._pushes: list[StickPush] = []
        self._filters = [MedianFilter(cfg.contact_filter_steps, (N_LINK_SLOTS, 3)),
                         MedianFilter(cfg.contact_filter_steps, (N_LINK_SLOTS, 3))]
        self._torque_filters = [MedianFilter(cfg.contact_filter_steps, (6,)),
                                MedianFilter(cfg.contact_filter_steps, (6,))]
        self.log = StepLog(log_steps) if log_steps else None
        self.last_contacts: list[ContactSample] = [NO_CONTACT, NO_CONTACT]
        # |net contact force| on each arm after the sliding median of the last step [N]
        self.last_filtered_force_n = [0.0, 0.0]
        # the last step's per-arm samples, for the step log
        self._raw_force = [NO_CONTACT.force_n, NO_CONTACT.force_n]
        self._filtered_force = [NO_CONTACT.force_n, NO_CONTACT.force_n]
        self._filtered_torque = [NO_CONTACT.torque_n_m, NO_CONTACT.torque_n_m]
        self._stick_force = [0.0, 0.0]
        # per arm (step_count, q, qd) of the last read: PyBullet moves joints only in
        # stepSimulation, so a step needs one read per arm, not one per caller
        self._true_states: list[tuple[int, np.ndarray, np.ndarray] | None] = [None, None]

    # ------------------------------------------------------------------ building
    def _box(self, size, centre, mass: float, rgba) -> int:
        half = [0.5 * float(s) for s in size]
        col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=self.client)
        vis = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=list(rgba),
                                  physicsClientId=self.client)
        return p.createMultiBody(baseMass=float(mass), baseCollisionShapeIndex=col,
                                 baseVisualShapeIndex=vis,
                                 basePosition=[float(v) for v in centre],
                                 physicsClientId=self.client)

    def add_workpiece(self, centre_m) -> int:
        """Put a new workpiece into the world (the next one of a task); it becomes current.

        The current workpiece (:attr:`workpiece`) is the one the camera looks for; the
        earlier ones stay where they are (held, or delivered).

        Parameters
        ----------
        centre_m : sequence of 3 float, m
            Where its centre appears.

        Returns
        -------
        int
            Its PyBullet body id.
        """
        cfg = self.config
        body = self._box((cfg.workpiece_size_m,) * 3, centre_m, mass=cfg.workpiece_mass_kg,
                         rgba=(0.1, 0.5, 0.9, 1.0))
        p.changeDynamics(body, -1, lateralFriction=0.8, physicsClientId=self.client)
        for arm in self.arms:  # the gripper's fingers are not modelled: no gripper contact
            for link in GRIPPER_LINKS:
                p.setCollisionFilterPair(arm.body, body, link, -1, 0,
                                         physicsClientId=self.client)
        self.workpieces.append(body)
        self.workpiece = body
        return body

    def retire_workpiece(self, body: int) -> None:
        """Take a delivered workpiece out of the scene (onto a shelf out of every reach).

        Parameters
        ----------
        body : int
            A workpiece that no arm holds.
        """
        if body not in self.workpieces:
            raise SimStateError(f"body {body} is not a workpiece of this world")
        if body in self._held.values():
            raise SimStateError(f"workpiece {body} is held: release it first")
        shelf = (5.0 + 0.1 * self.workpieces.index(body), 5.0, 0.5 * self.config.workpiece_size_m)
        p.resetBasePositionAndOrientation(body, shelf, [0, 0, 0, 1], physicsClientId=self.client)
        p.resetBaseVelocity(body, [0, 0, 0], [0, 0, 0], physicsClientId=self.client)

    def _make_stick(self) -> None:
        s = self.config.stick
        c = self.client
        col = p.createCollisionShape(p.GEOM_CAPSULE, radius=s.radius_m, height=s.length_m,
                                     physicsClientId=c)
        vis = p.createVisualShape(p.GEOM_CAPSULE, radius=s.radius_m, length=s.length_m,
                                  rgbaColor=[0.6, 0.45, 0.2, 1.0], physicsClientId=c)
        self.stick = p.createMultiBody(baseMass=s.mass_kg, baseCollisionShapeIndex=col,
                                       baseVisualShapeIndex=vis,
                                       basePosition=[float(v) for v in s.parked],
                                       physicsClientId=c)
        p.changeDynamics(self.stick, -1, lateralFriction=s.friction, linearDamping=0.0,
                         angularDamping=0.0, physicsClientId=c)
        self._stick_hand = p.createConstraint(self.stick, -1, -1, -1, p.JOINT_FIXED, [0, 0, 0],
                                              [0, 0, 0], [float(v) for v in s.parked],
                                              physicsClientId=c)
        p.changeConstraint(self._stick_hand, maxForce=s.max_force_n, physicsClientId=c)
        self._stick_pose = (np.asarray(s.parked, dtype=float), np.eye(3))

    # ------------------------------------------------------------------ queries
    @property
    def last_filtered_torque_n_m(self) -> tuple[np.ndarray, np.ndarray]:
        """Per arm, the joint torques of the contact forces (``sum J_c^T F``) after the
        sliding median of the last step [N m], shape (6,) each."""
        return (self._filtered_torque[0], self._filtered_torque[1])

    def state(self, arm: int, noisy: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """Measured joint angles (rad) and rates (rad/s) of an arm.

        With ``noisy`` and ``config.joint_noise_rad > 0`` the angles carry seeded Gaussian
        noise (what a controller sees); the log always holds the true values.

        Parameters
        ----------
        arm : int
            0 (arm 1) or 1 (arm 2).
        noisy : bool
            Add the measurement noise.

        Returns
        -------
        q : np.ndarray, shape (6,), rad
        qd : np.ndarray, shape (6,), rad/s
        """
        q, qd = self._true_state(arm)
        if noisy and self.config.joint_noise_rad > 0:
            q = q + self.rng.normal(0.0, self.config.joint_noise_rad, 6)
        return q, qd

    def tool_pose(self, arm: int) -> np.ndarray:
        """World pose of an arm's tool frame (from PyBullet).

        Parameters
        ----------
        arm : int
            0 (arm 1) or 1 (arm 2).

        Returns
        -------
        np.ndarray, shape (4, 4)
        """
        return self.arms[arm].link_pose(LINKS.tool_index)

    def workpiece_pose(self, body: int | None = None) -> np.ndarray:
        """True world pose of a workpiece.

        Parameters
        ----------
        body : int, optional
            Which workpiece (default the current one, :attr:`workpiece`).

        Returns
        -------
        np.ndarray, shape (4, 4)
        """
        body = self.workpiece if body is None else body
        pos, quat = p.getBasePositionAndOrientation(body, physicsClientId=self.client)
        T = np.eye(4)
        T[:3, :3] = np.array(p.getMatrixFromQuaternion(quat)).reshape(3, 3)
        T[:3, 3] = pos
        return T

    def holds(self, arm: int) -> bool:
        """Whether ``arm`` holds the workpiece.

        Parameters
        ----------
        arm : int
            0 (arm 1) or 1 (arm 2).

        Returns
        -------
        bool
        """
        return arm in self._grasps

    def held_workpiece(self, arm: int) -> int | None:
        """The workpiece body ``arm`` holds, or None.

        Parameters
        ----------
        arm : int
            0 (arm 1) or 1 (arm 2).

        Returns
        -------
        int or None
            A body id of :attr:`workpieces`.
        """
        self._check_arm(arm)
        return self._held.get(arm)

    def held_payload(self, arm: int) -> Payload | None:
        """The part of the workpiece that ``arm`` carries now, as a link-6 payload.

        The whole workpiece while one arm holds it, half of it each during a handover,
        None when the arm holds nothing. A controller gives it to its model
        (``model.with_payload(world.held_payload(arm))``).

        Parameters
        ----------
        arm : int
            0 (arm 1) or 1 (arm 2).

        Returns
        -------
        Payload or None
        """
        self._check_arm(arm)
        held = self._payloads.get(arm)
        if held is None:
            return None
        shared = sum(1 for body in self._held.values() if body == self._held[arm]) == 2
        return self._payload_share(held.com, 0.5 if shared else 1.0)

    # ------------------------------------------------------------------ events
    def grasp(self, arm: int) -> GraspEvent:
        """Close arm's gripper: a fixed constraint if the tool is within tolerance.

        The constraint freezes the relative pose at the moment of closing (no snap), and
        the event carries the workpiece as a link-6 :class:`Payload`; what each arm carries
        afterwards (half each during a handover) is :meth:`held_payload`.

        Parameters
        ----------
        arm : int
            0 (arm 1) or 1 (arm 2).

        Returns
        -------
        GraspEvent
            ``GRASPED`` or ``OUT_OF_TOLERANCE``.
        """
        self._check_arm(arm)
        if arm in self._grasps:
            raise SimStateError(f"arm {arm + 1} already holds the workpiece")
        T_tool = self.tool_pose(arm)
        # the workpiece nearest to the tool point: the current one, or the one the other
        # arm holds at a handover
        poses = {body: self.workpiece_pose(body) for body in self.workpieces}
        body = min(poses, key=lambda b: float(np.linalg.norm(T_tool[:3, 3] - poses[b][:3, 3])))
        T_wp = poses[body]
        dist = float(np.linalg.norm(T_tool[:3, 3] - T_wp[:3, 3]))
        if dist > self.config.grasp_tolerance_m:
            ev = GraspEvent(GraspStatus.OUT_OF_TOLERANCE, arm, self.t_s, dist, None)
            self._event("grasp_failed", arm=arm, distance_m=dist)
            return ev
        rel = np.linalg.inv(T_tool) @ T_wp
        cid = p.createConstraint(self.arms[arm].body, LINKS.tool_index, body, -1,
                                 p.JOINT_FIXED, [0, 0, 0], [float(v) for v in rel[:3, 3]],
                                 [0, 0, 0], quaternion_from_matrix(rel[:3, :3]),
                                 physicsClientId=self.client)
        p.changeConstraint(cid, maxForce=1e4, physicsClientId=self.client)
        self._grasps[arm] = cid
        self._held[arm] = body
        payload = self._payload_of(arm, rel)
        self._payloads[arm] = payload
        self._update_models()
        self._event("grasp", arm=arm, distance_m=dist)
        return GraspEvent(GraspStatus.GRASPED, arm, self.t_s, dist, payload)

    def release(self, arm: int) -> GraspEvent:
        """Open arm's gripper (remove its constraint).

        Parameters
        ----------
        arm : int
            0 (arm 1) or 1 (arm 2).

        Returns
        -------
        GraspEvent
            ``RELEASED`` or ``NOT_HELD``.
        """
        self._check_arm(arm)
        if arm not in self._grasps:
            return GraspEvent(GraspStatus.NOT_HELD, arm, self.t_s, None, None)
        p.removeConstraint(self._grasps.pop(arm), physicsClientId=self.client)
        self._held.pop(arm, None)
        self._payloads.pop(arm, None)
        self._update_models()
        self._event("release", arm=arm)
        return GraspEvent(GraspStatus.RELEASED, arm, self.t_s, 0.0, None)

    def _payload_of(self, arm: int, rel: np.ndarray) -> Payload:
        """The workpiece in DH frame {6} (tool offset, then the pose at grasp time)."""
        T6_wp = self.config.tool @ rel
        return self._payload_share(T6_wp[:3, 3].copy(), 1.0)

    def _payload_share(self, com: np.ndarray, share: float) -> Payload:
        s = self.config.workpiece_size_m
        m = share * self.config.workpiece_mass_kg
        # a solid cube's central inertia is isotropic, so its orientation does not matter
        return Payload(m, com, np.eye(3) * m * s * s / 6.0)

    def _update_models(self) -> None:
        """Each holding arm's rigid links carry the workpiece; during a handover, half each."""
        for i in range(2):
            base = self._base_models[i]
            self._compensations[i] = RotorCompensation(base.with_payload(self.held_payload(i)),
                                                       self._jm_g2[i], base.tau_max)

    def locate_workpiece(self) -> VisionEvent:
        """Run the vision system once (see :func:`verification.sim.vision.locate`).

        Returns
        -------
        VisionEvent
        """
        ev = locate(self.client, self.config.camera, self.workpiece, self.rng, self.t_s)
        self._event("workpiece_located" if ev.status == VisionStatus.LOCATED
                    else "workpiece_not_seen",
                    position_m=None if ev.position_m is None else ev.position_m.tolist())
        return ev

    def push_stick(self, push: StickPush) -> None:
        """Schedule a stick push (one at a time; a later push waits for the earlier one).

        The stick is built, parked, by the first push.

        Parameters
        ----------
        push : StickPush
        """
        if self.stick is None:
            self._make_stick()
        self._pushes.append(push)
        self._pushes.sort(key=lambda s: s.t_start_s)

    def link_point(self, arm: int, link: int, fraction: float = 0.5) -> np.ndarray:
        """:func:`link_axis_point` of one arm at its current pose.

        Parameters
        ----------
        arm : int
            0 (arm 1) or 1 (arm 2).
        link, fraction
            As for :func:`link_axis_point`.

        Returns
        -------
        np.ndarray, shape (3,), m
        """
        self._check_arm(arm)
        q, _ = self._true_state(arm)
        return link_axis_point(self._compensations[arm].model.fkine_all(q), link, fraction)

    # ------------------------------------------------------------------ stepping
    def step(self, tau_cmd: tuple[np.ndarray, np.ndarray] | list[np.ndarray]) -> None:
        """Advance one period with both arms' torque commands.

        Parameters
        ----------
        tau_cmd : pair of np.ndarray, each shape (6,), N m
            Motor torques of arm 1 and arm 2 (saturated here at ``tau_max``).
        """
        if len(tau_cmd) != 2:
            raise SimConfigError(f"step needs 2 torque vectors, got {len(tau_cmd)}")
        applied: list[np.ndarray] = []
        links: list[np.ndarray] = []
        for i, arm in enumerate(self.arms):
            tau = np.asarray(tau_cmd[i], dtype=float)
            if tau.shape != (6,):
                raise SimConfigError(f"torque command {tau.tolist()} should be 6 finite N m")
            q, qd = self._true_state(i)
            try:
                sat, link = self._compensations[i](q, qd, tau, self._contact_torque[i])
            except ParameterError:
                raise SimConfigError(f"torque command {tau.tolist()} should be 6 finite N m"
                                     ) from None
            arm.send_torques(link)
            links.append(link)
            applied.append(sat)
        self._move_stick()
        p.stepSimulation(physicsClientId=self.client)
        self.t_s = (self.step_count + 1) * self.config.dt_s
        self.step_count += 1
        self._after_step(tau_cmd, applied, links)

    def _true_state(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        """Arm i's true joint state at this step, read from PyBullet once per step.

        The arrays are read-only: every caller of the step gets the same pair. The arms are
        moved only through this world (its steps; ``arm.reset`` only before the first).

        Returns
        -------
        q : np.ndarray, shape (6,), rad
        qd : np.ndarray, shape (6,), rad/s
        """
        cached = self._true_states[i]
        if cached is None or cached[0] != self.step_count:
            q, qd = self.arms[i].state()
            q.flags.writeable = False
            qd.flags.writeable = False
            cached = (self.step_count, q, qd)
            self._true_states[i] = cached
        return cached[1], cached[2]

    def _after_step(self, tau_cmd, applied, links) -> None:
        log = self.log
        every: tuple = ()  # the unfiltered query, made once when an arm is touched
        for i, arm in enumerate(self.arms):
            points = p.getContactPoints(bodyA=arm.body, physicsClientId=self.client)
            if not points and log is None:
                # nothing touches the arm (the common case): no sample to build, and the
                # filtered force is zero once the window holds only zeros
                self._contact_torque[i] = NO_CONTACT.torque_n_m
                force = self._filters[i].push_zero()
                torque = self._torque_filters[i].push_zero()
                self._filtered_torque[i] = NO_CONTACT.torque_n_m if torque is None else torque
                self.last_filtered_force_n[i] = (
                    0.0 if force is None else float(np.linalg.norm(force.sum(axis=0))))
                self.last_contacts[i] = NO_CONTACT
                continue
            if points and not every:
                every = p.getContactPoints(physicsClientId=self.client)
            self._record_contacts(i, arm, every if points else ())
        if log is not None:
            self._log_step(tau_cmd, applied, links)

    def _record_contacts(self, i: int, arm: PyBulletArm, points: tuple) -> None:
        """Arm i's contact sample of this step, its filters and its contact torque
        (``points``: the unfiltered contact query of this step, empty when nothing touches
        the arm)."""
        state = self._true_state(i)
        if points:
            sample = contact_on_arm(arm, state[0], points=points)
            stick = (contact_on_arm(arm, state[0], other=self.stick, points=points)
                     if self.stick is not None else NO_CONTACT)
            self._stick_force[i] = float(np.linalg.norm(stick.force_n.sum(axis=0)))
        else:
            sample = NO_CONTACT
            self._stick_force[i] = 0.0
        none = sample.n_points == 0
        self._contact_torque[i] = sample.torque_n_m
        self._raw_force[i] = sample.force_n
        filtered = self._filters[i](sample.force_n, is_zero=none)
        self._filtered_force[i] = filtered
        self._filtered_torque[i] = self._torque_filters[i](sample.torque_n_m, is_zero=none)
        self.last_contacts[i] = sample
        self.last_filtered_force_n[i] = float(np.linalg.norm(filtered.sum(axis=0)))

    def _log_step(self, tau_cmd, applied, links) -> None:
        """One row of the step log (every arm's sample was recorded this step)."""
        assert self.log is not None
        states = [self._true_state(i) for i in range(len(self.arms))]
        # the massless tool link's centre-of-mass frame is the tool frame (exact, see arm.py)
        tool = [p.getLinkState(arm.body, LINKS.tool_index, computeLinkVelocity=1,
                               computeForwardKinematics=1, physicsClientId=self.client)
                for arm in self.arms]
        wp = self.workpiece_pose()[:3, 3]
        tip = self._stick_tip()
        self.log.record(
            t=self.t_s, q=np.array([st[0] for st in states]),
            qd=np.array([st[1] for st in states]),
            tau_cmd=np.array(tau_cmd, dtype=float), tau_applied=np.array(applied),
            tau_links=np.array(links),
            tool_pos=np.array([st[0] for st in tool]), tool_quat=np.array([st[1] for st in tool]),
            tool_vel=np.array([st[6] + st[7] for st in tool]),
            contact_force=np.array(self._raw_force),
            contact_force_filtered=np.array(self._filtered_force),
            contact_torque_filtered=np.array(self._filtered_torque),
            stick_force=np.array(self._stick_force),
            grasp=np.array([float(self.holds(0)), float(self.holds(1))]),
            workpiece_pos=wp, stick_tip=tip)

    def _stick_tip(self) -> np.ndarray:
        """Where the stick's tip is (the capsule's end on its z axis) [m, world]."""
        s = self.config.stick
        if self.stick is None:
            pos, axis = np.asarray(s.parked, dtype=float), np.array([0.0, 0.0, 1.0])
        else:
            pos, quat = p.getBasePositionAndOrientation(self.stick, physicsClientId=self.client)
            axis = np.array(p.getMatrixFromQuaternion(quat)).reshape(3, 3)[:, 2]
        return np.asarray(pos) + axis * (0.5 * s.length_m + s.radius_m)

    def stick_yield_m(self, push: StickPush) -> float | None:
        """How far the stick's tip is from where the hand holds it [m], while it holds it still.

        The hand is a constraint of limited force (``StickConfig.max_force_n``): an arm that
        pushes harder moves the stick, and is then not blocked but slowed. Held, the tip
        stays within about 0.2 mm of the hand's point (0.02-0.20 mm at 53-218 N, probed).

        Parameters
        ----------
        push : StickPush
            The push asked about.

        Returns
        -------
        float or None
            None unless ``push`` is in its hold phase this step, from STICK_SETTLE_S after
            the hand stopped (moving, the tip lags the hand by the constraint's error,
            2 mm at 0.5 m/s).
        """
        now = self._stick_now
        if now is None or now[0] is not push or now[1] is not StickPhase.HOLDING:
            return None
        return float(np.linalg.norm(self._stick_tip() - now[2]))

    def stick_moving_in(self, push: StickPush) -> bool:
        """Whether the hand is still moving the stick in for ``push`` (this step).

        A contact then is the stick swept into the arm, not the arm run into a stick at
        rest (the hand's push, up to ``StickConfig.max_force_n``, not the arm's).

        Parameters
        ----------
        push : StickPush

        Returns
        -------
        bool
        """
        now = self._stick_now
        return now is not None and now[0] is push and now[1] is StickPhase.MOVING_IN

    def stick_stop(self, push: StickPush) -> tuple[int | None, float] | None:
        """Where ``push``'s hand stopped the stick at a touch on its way in, if it did.

        Only a push with ``stop_at_contact`` stops; the touch is the stick's (its tip or its
        side) with whatever it met.

        Parameters
        ----------
        push : StickPush

        Returns
        -------
        tuple or None
            None when the hand went its whole way in; else the arm the stick met (0 arm 1,
            1 arm 2, None another body) and how far short of its whole travel it stopped
            [m].
        """
        stop = self._stick_stop
        if stop is None or stop[0] is not push:
            return None
        return stop[2], push.approach_m + push.depth_m - stop[1]

    def _move_stick(self) -> None:
        if not self._pushes and self._stick_active is None and self._stick_parked:
            return
        s = self.config.stick
        t = self.t_s
        while self._pushes and self._stick_active is None and t >= self._pushes[0].t_start_s:
            starting = self._pushes.pop(0)
            self._stick_active = starting
            d = np.asarray(starting.direction, float) / np.linalg.norm(starting.direction)
            start = np.asarray(starting.target_m, float) - starting.approach_m * d
            R = _rotation_z_to(d)
            centre = start - R[:, 2] * (0.5 * s.length_m + s.radius_m)
            p.resetBasePositionAndOrientation(self.stick, [float(v) for v in centre],
                                              quaternion_from_matrix(R),
                                              physicsClientId=self.client)
            p.resetBaseVelocity(self.stick, [0, 0, 0], [0, 0, 0], physicsClientId=self.client)
            self._event("stick_in", target_m=list(starting.target_m), direction=d.tolist())
        push = self._stick_active
        if push is None:
            self._stick_now = None
            self._hold_stick(np.asarray(s.parked, float), np.eye(3))
            self._stick_parked = True
            return
        self._stick_parked = False
        d = np.asarray(push.direction, float) / np.linalg.norm(push.direction)
        travel = push.approach_m + push.depth_m
        t_in = travel / s.speed_m_s
        start = np.asarray(push.target_m, float) - push.approach_m * d
        was = self._stick_now
        stop = self._stick_stop
        if (push.stop_at_contact and was is not None and was[0] is push
                and was[1] is StickPhase.MOVING_IN):
            pressed = self._stick_pressed_bodies()
            if pressed:
                # met something on its way in: the hand stops where the stick is
                arm = next((i for i, a in enumerate(self.arms) if a.body in pressed), None)
                stop = (push, max(float((self._stick_tip() - start) @ d), 0.0), arm)
                self._stick_stop = stop
        reach = stop[1] if stop is not None and stop[0] is push else travel
        phase, x = stick_travel_m(t - push.t_start_s, reach, t_in, push.hold_s, s.speed_m_s)
        if phase is StickPhase.PARKED:
            self._stick_active = self._stick_now = None
            p.resetBasePositionAndOrientation(self.stick, [float(v) for v in s.parked],
                                              [0, 0, 0, 1], physicsClientId=self.client)
            p.resetBaseVelocity(self.stick, [0, 0, 0], [0, 0, 0], physicsClientId=self.client)
            self._event("stick_out")
            self._hold_stick(np.asarray(s.parked, float), np.eye(3))
            return
        tip = start + x * d
        self._stick_now = (push, phase, tip)
        R = _rotation_z_to(d)
        self._hold_stick(tip - R[:, 2] * (0.5 * s.length_m + s.radius_m), R)

    def _stick_pressed_bodies(self) -> set[int]:
        """The bodies the stick pressed on in the last step (a normal force > 0)."""
        return {point[2] for point in
                p.getContactPoints(bodyA=self.stick, physicsClientId=self.client)
                if point[9] > 0.0}

    def _hold_stick(self, centre: np.ndarray, R: np.ndarray) -> None:
        last_centre, last_R = self._stick_pose
        if np.array_equal(centre, last_centre) and np.array_equal(R, last_R):
            return
        self._stick_pose = (centre, R)
        p.changeConstraint(self._stick_hand, jointChildPivot=[float(v) for v in centre],
                           jointChildFrameOrientation=quaternion_from_matrix(R),
                           maxForce=self.config.stick.max_force_n, physicsClientId=self.client)

    # ------------------------------------------------------------------ misc
    def _event(self, kind: str, **info) -> None:
        if self.log is not None:
            self.log.event(self.t_s, kind, **info)

    def _check_arm(self, arm: int) -> None:
        if arm not in (0, 1):
            raise SimConfigError(f"arm index {arm} should be 0 (arm 1) or 1 (arm 2)")

    def close(self) -> None:
        """Disconnect the PyBullet client."""
        if self.client is not None and p.isConnected(self.client):
            p.disconnect(self.client)
        self.client = None
        self._urdf_dir.cleanup()

    def __enter__(self) -> TwoArmWorld:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
