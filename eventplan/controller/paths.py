"""One arm's motion in one event step: the segment, the turn, the profile and the action reference.

The action reference s of a Cartesian step is the travelled length along the straight
segment P0 -> P1 [m]; the orientation follows it, turning through ``angle * s / L`` about the
fixed axis of R1 R0^T (SPEC §2.3: orientation is controlled the same way, with the angle
turned through as its reference, here slaved to the same s so that both end together). A
step that only turns uses the angle itself as s [rad].

s is *measured from the robot*: the projection of the tool point on the segment (or of the
rotation on the axis). When the arm is pushed back, s decreases, and the references X_d(s),
V_d(s) move back with it: the arm is never pulled towards a point ahead of it, it is only
driven along the path by the velocity field ``v_d(s)`` and the bias of eq. 7
(docs/experiment.md). Outside [0, L] the profile is read at the nearer end (speed and
acceleration zero) while the bias, a function of ``s_f - s``, keeps pushing towards the goal.
Pushed behind its start (s < 0) an arm's reference stays at P0, so it is pulled back towards
P0 by ``k_p`` times the distance: the segment is deliberately not extended backwards, because
that line may run into the table (tried: with the held workpiece pushed 20 mm behind the
start of the rising handover move, arm 1 pressed it onto the table and the task stalled).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from eventplan.task.model import Limits
from trajgen.paths import CartesianSegment, OrientationChange, rotation_about, rotation_vector
from trajgen.profile import Profile, plan_profile

__all__ = ["ArmPath", "MIN_LENGTH_M", "MIN_TURN_RAD", "plan_arm_path"]

#: Shorter translations (and smaller turns) are held, not planned: the pose is already reached.
MIN_LENGTH_M = 1e-4
MIN_TURN_RAD = 1e-4


@dataclass(frozen=True, eq=False)
class ArmPath:
    """One arm's planned path for one step.

    Attributes
    ----------
    arm : str
        The arm.
    p0_m, p1_m : np.ndarray, shape (3,), m
        Start and goal of the tool point.
    r0, r1 : np.ndarray, shape (3, 3)
        Start and goal tool orientations (world).
    segment : CartesianSegment or None
        The straight segment, None when the tool point does not move.
    turn : OrientationChange or None
        The rotation, None when the orientation does not change.
    profile : Profile
        The s-domain profile of the action reference, planned for ``length``.
    s_f : float
        L, the action reference's length (s at the goal): [m] for a segment, [rad] for a
        turn alone.
    speed_limit_m_s : float or None, m/s
        The bound on the norm of the event-based law's velocity reference
        ``V_d + (k_p / k_v)(X_d - X)`` (:func:`eventplan.controller.law.speed_bound`); None:
        eq. 6 as printed, unbounded (and always for a turn alone, whose s is an angle).
    """

    arm: str
    p0_m: np.ndarray
    p1_m: np.ndarray
    r0: np.ndarray
    r1: np.ndarray
    segment: CartesianSegment | None
    turn: OrientationChange | None
    profile: Profile
    s_f: float
    speed_limit_m_s: float | None = None

    @property
    def angle_per_length(self) -> float:
        """dθ/ds: the turn's angle per unit of s [rad/m] (1 for a turn alone, 0 without)."""
        if self.turn is None:
            return 0.0
        return self.turn.angle_rad / self.s_f

    def measure(self, position_m: np.ndarray, rotation: np.ndarray) -> float:
        """The action reference s measured from the tool pose (projection on the path).

        Parameters
        ----------
        position_m : np.ndarray, shape (3,), m
            Tool point.
        rotation : np.ndarray, shape (3, 3)
            Tool orientation.

        Returns
        -------
        float
            s [m] (or [rad] for a turn alone); not clipped to [0, L].
        """
        if self.segment is not None:
            return float((position_m - self.p0_m) @ self.segment.direction_cosines)
        assert self.turn is not None
        turned = rotation_vector(rotation @ self.r0.T)
        return float(turned @ self.turn.axis)

    def rate(self, velocity_m_s: np.ndarray, omega_rad_s: np.ndarray) -> float:
        """ds/dt from the tool's velocity (the projection of the twist on the path).

        Parameters
        ----------
        velocity_m_s : np.ndarray, shape (3,), m/s
            Tool point velocity.
        omega_rad_s : np.ndarray, shape (3,), rad/s
            Tool angular velocity.

        Returns
        -------
        float
            ds/dt [m/s] (or [rad/s]).
        """
        if self.segment is not None:
            return float(velocity_m_s @ self.segment.direction_cosines)
        assert self.turn is not None
        return float(omega_rad_s @ self.turn.axis)

    def pose_at(self, s: float) -> tuple[np.ndarray, np.ndarray]:
        """The desired tool point and orientation at action reference s (clipped to [0, L]).

        Parameters
        ----------
        s : float
            Action reference [m] (or [rad]).

        Returns
        -------
        position_m : np.ndarray, shape (3,), m
        rotation : np.ndarray, shape (3, 3)
        """
        position = self.point_at(s)
        if self.turn is None:
            return position, self.r0
        s = min(max(s, 0.0), self.s_f)
        return position, rotation_about(self.turn.axis, np.array([s * self.angle_per_length]))[0] \
            @ self.r0

    def point_at(self, s: float) -> np.ndarray:
        """:meth:`pose_at`'s tool point alone (without the turn's rotation, which costs more).

        Parameters
        ----------
        s : float
            Action reference [m] (or [rad]), clipped to [0, L].

        Returns
        -------
        np.ndarray, shape (3,), m
        """
        if self.segment is None:
            return self.p0_m
        return self.p0_m + min(max(s, 0.0), self.s_f) * self.segment.direction_cosines

    @property
    def direction(self) -> np.ndarray:
        """The segment's unit direction, or zeros for a step that only turns [world].

        Returns
        -------
        np.ndarray, shape (3,)
            What :func:`eventplan.controller.sync.follow` projects an error across.
        """
        if self.segment is None:
            return np.zeros(3)
        return self.segment.direction_cosines

    def transform_at(self, s: float) -> np.ndarray:
        """:meth:`pose_at` as a homogeneous transform, world from tool.

        Parameters
        ----------
        s : float
            Action reference [m] (or [rad]).

        Returns
        -------
        np.ndarray, shape (4, 4), m
        """
        position, rotation = self.pose_at(s)
        T = np.eye(4)
        T[:3, :3] = rotation
        T[:3, 3] = position
        return T

    def directions(self) -> tuple[np.ndarray, np.ndarray]:
        """Unit linear and angular directions of motion per unit of s.

        Returns
        -------
        linear : np.ndarray, shape (3,)
            ``dX/ds`` (the direction cosines; zero for a turn alone).
        angular : np.ndarray, shape (3,)
            ``dθ/ds`` times the turn's axis [rad/m].
        """
        linear = np.zeros(3) if self.segment is None else self.segment.direction_cosines
        angular = np.zeros(3) if self.turn is None else self.turn.axis * self.angle_per_length
        return linear, angular


def plan_arm_path(arm: str, start: np.ndarray, goal: np.ndarray, limits: Limits,
                  speed_limit_m_s: float | None = None) -> ArmPath | None:
    """Plan one arm's step from its measured pose to a goal pose.

    Parameters
    ----------
    arm : str
        The arm's name.
    start, goal : np.ndarray, shape (4, 4)
        Tool poses (world): where the arm is when the event starts, and the target.
    limits : Limits
        The event's limits; a turn alone reads them in rad/s, rad/s², 1/s².
    speed_limit_m_s : float, optional, m/s
        :attr:`ArmPath.speed_limit_m_s` (dropped for a turn alone).

    Returns
    -------
    ArmPath or None
        None when the goal is already reached (shorter than ``MIN_LENGTH_M`` and turning less
        than ``MIN_TURN_RAD``).
    """
    p0, p1 = np.array(start[:3, 3]), np.array(goal[:3, 3])
    r0, r1 = _orthonormal(start[:3, :3]), _orthonormal(goal[:3, :3])
    distance = float(np.linalg.norm(p1 - p0))
    angle = float(np.linalg.norm(rotation_vector(r1 @ r0.T)))
    segment = CartesianSegment.between(p0, p1) if distance >= MIN_LENGTH_M else None
    turn = OrientationChange.between(r0, r1) if angle >= MIN_TURN_RAD else None
    if segment is None and turn is None:
        return None
    length = segment.length_m if segment is not None else angle
    if segment is None:
        p1 = p0
    profile = plan_profile(length, limits.v_max, limits.a_max, limits.u_max)
    return ArmPath(arm=arm, p0_m=p0, p1_m=p1, r0=r0, r1=r1 if turn is not None else r0,
                   segment=segment, turn=turn, profile=profile, s_f=length,
                   speed_limit_m_s=speed_limit_m_s if segment is not None else None)


def _orthonormal(r: np.ndarray) -> np.ndarray:
    """The nearest rotation matrix (the measured one drifts from SO(3) by rounding)."""
    u, _, vt = np.linalg.svd(np.asarray(r, dtype=float))
    out = u @ vt
    if np.linalg.det(out) < 0:
        u[:, -1] = -u[:, -1]
        out = u @ vt
    return out
