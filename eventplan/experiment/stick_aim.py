"""Where the stick goes to block a moving link: in the link's planned way, before it gets there.

A block is an obstacle the arm runs into, not a shove (issue 9 §4, SPEC §4). The stick's hand
needs ``settle_s`` to bring the stick in; a link that moves on meanwhile must meet a stick
that is already still. Extrapolating the link's measured velocity puts the stick where an
accelerating link already is when the stick arrives, so the stick's side sweeps into it
sideways and pushes the arm off its path: measured before this module, with blocks 1 s into
the synchronised t3, pushes of up to 23 mm behind the start and 27 mm sideways, steady forces
of 215–305 N against 97–149 N stall bounds and the tools 1.5–23 mm off their nominal gap
(docs/experiment.md).

Here the arm's own plan says where the link will be. The controller's reference dynamics,
run forward from the measured state without an obstacle, give the action reference s that
the arm reaches ``settle_s + MARGIN_S`` from now (:func:`coast_event_s` for eq. 6–7,
:func:`coast_group_c` for the common reference of a synchronised step; eq. 5 reads its time
profile); the step's path gives the tool pose at that s, the inverse kinematics the joint
angles, the forward kinematics the link. The stick comes in across the link's motion there
and stops a little ahead of it. The link is still on its way when the stick stops, and runs
into the stick's side.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from eventplan.controller.paths import ArmPath
from eventplan.controller.sync import GroupReference, advance
from eventplan.task.model import Bias, Gains
from verification.robot import IKStatus, Puma560, ikine_a
from verification.robot.urdf import COLLISION_RADII
from verification.sim.config import StickConfig
from verification.sim.world import link_axis_point
from verification.stability.simulate import simulate_along_path

__all__ = ["CLEARANCE_M", "MARGIN_S", "MAX_CLEARING_MOVES", "MIN_TRAVEL_M", "OVERREACH_M",
           "STEEP", "WAY_IN_SAMPLES", "WAY_SAMPLES", "StickAim", "aim_across_motion",
           "aim_at_planned_link", "coast_event_s", "coast_group_c"]

#: The stick is still this long before the link's nominal arrival [s]: the arm may run
#: ahead of its nominal timing (the bias of eq. 7, a tracking error).
MARGIN_S = 0.1
#: Left between the stick's side and the link's surface at the aimed instant [m].
CLEARANCE_M = 0.005
#: A link that the plan moves less than this by the aimed instant is treated as still [m].
MIN_TRAVEL_M = 0.005
#: The stick reaches this far past the link's axis, so that it covers the link's section [m].
OVERREACH_M = 0.03
#: At most this many moves of the stick along the link's motion to clear the arm.
MAX_CLEARING_MOVES = 8
#: Poses of the path's rest at which the aimed stick is checked to be in the arm's way.
WAY_SAMPLES = 24
#: Instants of the stick's way in at which it is checked to miss the arm.
WAY_IN_SAMPLES = 17
#: A stick direction with a vertical component above this comes from above.
STEEP = 0.5
#: The s step with which the link's direction of motion is differenced [m or rad].
DIRECTION_STEP = 0.01


@dataclass(frozen=True)
class StickAim:
    """Where the stick's tip stops and from which side it comes.

    Attributes
    ----------
    target_m : np.ndarray, shape (3,), m
        The point that the stick's axis passes through, on the link's way.
    direction : np.ndarray, shape (3,)
        The unit direction the stick moves in (across the link's motion, from outside the
        arm's reach inwards).
    depth_m : float, m
        How far past ``target_m`` the tip goes.
    """

    target_m: np.ndarray
    direction: np.ndarray
    depth_m: float


def aim_across_motion(point_m: np.ndarray, motion: np.ndarray, base_m: np.ndarray,
                      link_radius_m: float, stick_radius_m: float,
                      link_axis: np.ndarray | None = None) -> StickAim:
    """The stick stopped just ahead of a link's axis point, across the link's motion.

    The stick lies across the link's way like a bar: perpendicular to the motion and, when
    the link's axis is given, to the link too, so that nothing of the arm beyond the link
    (the wrist, the gripper, a held workpiece) sits on the stick's way in. It comes from
    above when that direction is steep enough, else from outside the arm's reach inwards.

    Parameters
    ----------
    point_m : np.ndarray, shape (3,), m
        The link's axis point at the moment it should meet the stick.
    motion : np.ndarray, shape (3,)
        The link point's direction of motion there (any length > 0).
    base_m : np.ndarray, shape (3,), m
        The arm's base.
    link_radius_m, stick_radius_m : float, m
        The collision radii.
    link_axis : np.ndarray, shape (3,), optional
        The link's axis there (any length); without it, or when it is along the motion, the
        stick lies horizontal.

    Returns
    -------
    StickAim
    """
    n = np.asarray(motion, dtype=float) / float(np.linalg.norm(motion))
    across = np.zeros(3)
    if link_axis is not None:
        across = np.cross(n, np.asarray(link_axis, dtype=float))
        across /= max(float(np.linalg.norm(link_axis)), 1e-12)
    if np.linalg.norm(across) < 0.3:
        across = np.cross(n, [0.0, 0.0, 1.0])
    if np.linalg.norm(across) < 0.3:
        across = np.cross(n, [1.0, 0.0, 0.0])
    direction = across / float(np.linalg.norm(across))
    if abs(direction[2]) > STEEP:
        if direction[2] > 0:
            direction = -direction
    elif direction @ (np.asarray(base_m, dtype=float) - point_m) < 0:
        direction = -direction
    target = point_m + n * (link_radius_m + stick_radius_m + CLEARANCE_M)
    return StickAim(target_m=target, direction=direction, depth_m=link_radius_m + OVERREACH_M)


def _frames_at(model: Puma560, ik_config: str, path: ArmPath, s: float) -> np.ndarray | None:
    """The arm's frames with the tool on the path at s (None out of the IK's reach)."""
    solution = ikine_a(model, path.transform_at(s), ik_config)
    if solution.status is not IKStatus.OK:
        return None
    return model.fkine_all(solution.q)


def _link_axis(frames: np.ndarray, link: int) -> np.ndarray:
    """The link's axis direction (the wrist's: the forearm's), any length."""
    along = link if link in (2, 3) else 3
    return link_axis_point(frames, along, 1.0) - link_axis_point(frames, along, 0.0)


def coast_event_s(path: ArmPath, s: float, rate: float, gains: Gains, bias_gains: Bias,
                  horizon_s: float, dt_s: float) -> float:
    """Where eq. 6–7 takes an unobstructed arm in ``horizon_s``: s'' = a + b + k_v (v_d - s').

    The along-path position error is zero by construction (the reference is read at the
    measured s), so the path coordinate obeys this one-dimensional equation while the arm
    tracks its task-space command: :func:`verification.stability.simulate.simulate_along_path`
    without delay.

    Parameters
    ----------
    path : ArmPath
        The step's path.
    s, rate : float
        The measured action reference [m] and its rate [m/s].
    gains : Gains
        The event's gains (k_v).
    bias_gains : Bias
        The event's bias (eq. 7).
    horizon_s, dt_s : float, s
        How far ahead (> 0), and the control period.

    Returns
    -------
    float
        s after ``horizon_s`` [m], at most ``path.s_f``.
    """
    run = simulate_along_path(path.profile, gains.k_v, bias_gains.k0, bias_gains.k1,
                              bias_gains.k2, dt_s, 0, s, rate, horizon_s)
    return min(float(run.position_m[-1]), path.s_f)


def coast_group_c(group: GroupReference, gains: Gains, bias_gains: Bias, horizon_s: float,
                  dt_s: float) -> float:
    """Where the common reference goes in ``horizon_s`` when every arm keeps up with it.

    Parameters
    ----------
    group : GroupReference
        The common reference now.
    gains : Gains
        The event's gains (k_v).
    bias_gains : Bias
        The event's bias (eq. 7 on the common scale).
    horizon_s, dt_s : float, s
        How far ahead, and the control period.

    Returns
    -------
    float
        c after ``horizon_s`` [m].
    """
    ratios = np.asarray(group.action.ratios, dtype=float)
    for _ in range(max(0, round(horizon_s / dt_s))):
        group = advance(group, ratios * group.c, ratios * group.c_dot, gains, bias_gains, dt_s)
    return group.c


def _arm_segments(frames: np.ndarray) -> list[tuple[np.ndarray, np.ndarray, float]]:
    """The upper arm, the forearm and the wrist as (start, end, radius) capsules [m]."""
    wrist = link_axis_point(frames, 3, 1.0)
    return [(link_axis_point(frames, 2, 0.0), link_axis_point(frames, 2, 1.0),
             COLLISION_RADII["upper_arm"]),
            (link_axis_point(frames, 3, 0.0), wrist, COLLISION_RADII["forearm"]),
            (wrist, wrist, COLLISION_RADII["wrist"])]


def _segment_gap(a0: np.ndarray, a1: np.ndarray, b0: np.ndarray, b1: np.ndarray) -> float:
    """The least distance between segments a0-a1 and b0-b1 (sampled at 21 points of a)."""
    points = a0 + np.linspace(0.0, 1.0, 21)[:, None] * (a1 - a0)
    span = b1 - b0
    t = np.clip((points - b0) @ span / max(float(span @ span), 1e-12), 0.0, 1.0)
    return float(np.min(np.linalg.norm(points - (b0 + t[:, None] * span), axis=1)))


def _least_gap(tip: np.ndarray, direction: np.ndarray, frames: np.ndarray,
               stick: StickConfig) -> float:
    """The least distance between the arm's surface at ``frames`` and the stick's, the
    stick's tip at ``tip`` and its body behind it, against ``direction`` [m]."""
    back = tip - stick.length_m * direction
    return min(_segment_gap(a, b, back, tip) - radius - stick.radius_m
               for a, b, radius in _arm_segments(frames))


def _tip(aim: StickAim) -> np.ndarray:
    """Where the aimed stick's tip stops [m]."""
    return aim.target_m + aim.depth_m * aim.direction


def _cleared(aim: StickAim, motion: np.ndarray, frames: np.ndarray,
             stick: StickConfig) -> StickAim:
    """The aim moved along the link's motion until the arm at ``frames`` clears the stick."""
    n = motion / float(np.linalg.norm(motion))
    for _ in range(MAX_CLEARING_MOVES):
        deficit = CLEARANCE_M - _least_gap(_tip(aim), aim.direction, frames, stick)
        if deficit <= 0.0:
            break
        aim = StickAim(target_m=aim.target_m + n * (deficit + 1e-3), direction=aim.direction,
                       depth_m=aim.depth_m)
    return aim


def _way_in_is_clear(aim: StickAim, approach_m: float, way: list[np.ndarray | None],
                     stick: StickConfig) -> bool:
    """Whether the stick, coming in from ``approach_m`` before its target, misses the arm.

    ``way`` holds the arm's frames at evenly spaced instants of the stick's way in, from
    its start (the stick appears there) to its stop: the stick's tip is at the same fraction
    of its travel at each (its hand moves at constant speed).
    """
    travel = approach_m + aim.depth_m
    for k, frames in enumerate(way):
        tip = aim.target_m + (k / (len(way) - 1) * travel - approach_m) * aim.direction
        if frames is not None and _least_gap(tip, aim.direction, frames, stick) < 0.0:
            return False
    return True


def _directions(first: np.ndarray, motion: np.ndarray) -> list[np.ndarray]:
    """The stick's directions to try, across the link's motion: ``first``, from above,
    and ``first`` reversed unless that comes from below (through the table)."""
    n = motion / float(np.linalg.norm(motion))
    down = np.array([0.0, 0.0, -1.0])
    above = down - (down @ n) * n
    tries = [first]
    if np.linalg.norm(above) > 0.3:
        tries.append(above / float(np.linalg.norm(above)))
    if -first[2] <= STEEP:
        tries.append(-first)
    return tries


def aim_at_planned_link(model: Puma560, ik_config: str, path: ArmPath, s_now: float,
                        s_settled: float, s_meet: float, link: int, fraction: float,
                        link_now_m: np.ndarray, base_m: np.ndarray, link_radius_m: float,
                        stick: StickConfig, approach_m: float) -> StickAim | None:
    """Aim the stick at where the plan puts a link when the arm reaches ``s_meet``.

    The stick lies across the link's motion there (:func:`aim_across_motion`), then moves
    further along that motion until no part of the arm (upper arm, forearm, wrist) touches
    it where the plan has the arm when the stick comes to rest (``s_settled``): a link that
    turns as it moves may bring another point of itself to the stick first. On its way in
    (it appears ``approach_m`` before its target) the stick must miss the arm as the plan
    moves it from ``s_now`` to ``s_settled``: a bar across one link can lie through
    another at its start, or sweep into the link from its side. Where it would not, the
    stick comes from above instead, or from the other side.

    Parameters
    ----------
    model : Puma560
        The arm's model (its base and tool; only the kinematics are read).
    ik_config : str
        The arm's configuration (``ikine_a``'s flags).
    path : ArmPath
        The step the arm is in.
    s_now, s_settled, s_meet : float
        The arm's measured action reference, the one it reaches when the stick is at rest
        and the one a little later, when it should meet the stick (:func:`coast_event_s`,
        :func:`coast_group_c`) [m] (or [rad]).
    link, fraction : int, float
        The link (2 upper arm, 3 forearm, else the frame origin) and the point on its axis.
    link_now_m : np.ndarray, shape (3,), m
        The link's point now.
    base_m : np.ndarray, shape (3,), m
        The arm's base (:func:`aim_across_motion`).
    link_radius_m : float, m
        The link's collision radius.
    stick : StickConfig
        The stick (radius, length).
    approach_m : float, m
        How far before its target the stick appears.

    Returns
    -------
    StickAim or None
        None when the plan does not move the link by ``MIN_TRAVEL_M`` by then, when from
        no side the stick comes in clear of the arm and then lies in the rest of the path's
        way (the caller puts the stick against a still link instead), or when a pose on the
        path is out of the inverse kinematics' reach.
    """
    s_meet = min(max(s_meet, 0.0), path.s_f)
    at_meet = _frames_at(model, ik_config, path, s_meet)
    if at_meet is None:
        return None
    meet = link_axis_point(at_meet, link, fraction)
    if float(np.linalg.norm(meet - link_now_m)) < MIN_TRAVEL_M:
        return None
    s_settled = min(max(s_settled, 0.0), s_meet)
    before = _frames_at(model, ik_config, path, max(s_meet - DIRECTION_STEP, s_now))
    settled = _frames_at(model, ik_config, path, s_settled)
    if before is None or settled is None:
        return None
    motion = meet - link_axis_point(before, link, fraction)
    if float(np.linalg.norm(motion)) < 1e-6:
        return None
    first = aim_across_motion(meet, motion, base_m, link_radius_m, stick.radius_m,
                              link_axis=_link_axis(at_meet, link))
    way = [_frames_at(model, ik_config, path, float(s))
           for s in np.linspace(max(s_now, 0.0), s_settled, WAY_IN_SAMPLES)]
    rest = [at_meet] + [_frames_at(model, ik_config, path, float(s))
                        for s in np.linspace(s_meet, path.s_f, WAY_SAMPLES)[1:]]
    for direction in _directions(first.direction, motion):
        aim = _cleared(StickAim(first.target_m, direction, first.depth_m), motion, settled,
                       stick)
        if not _way_in_is_clear(aim, approach_m, way, stick):
            continue
        # in the way: the rest of the path runs the arm into it (else the link is as good
        # as still, and the caller puts the stick against it)
        if any(frames is not None and _least_gap(_tip(aim), aim.direction, frames, stick) < 0.0
               for frames in rest):
            return aim
    return None
