"""The continuous controller of one arm: eq. 5 or eq. 6–7 in task space over computed torque.

The action reference of a step (s, its rate and its acceleration, :class:`Reference`) comes
from one of three places:

- event-based (eq. 6–7, :func:`event_reference`): the arm's own measured s; the desired
  speed ``v_d(s)`` and acceleration ``a(s)`` are the profile's at that s, plus the bias
  ``k0 f(s_f - s)`` of eq. 7 along the path;
- time-based (eq. 5, :func:`time_reference`): the profile planned in time, read at the
  time since the event started (the baseline that a block defeats);
- synchronised (SPEC §2.4, :mod:`eventplan.controller.sync`): the common action reference.

:func:`task_acceleration` turns a reference into the commanded task-space acceleration with
the laws of :mod:`trajgen.control` (the same functions the stability analysis uses), for the
position and for the orientation (the rotation error as the position error of the angular
part), and :func:`arm_torque` into joint torques by the task-space computed torque of
:mod:`verification.robot.control`, saturated at the motors' limits.

A step planned from a located vision target carries it (:class:`LocatedTarget`): when the
target is not finite or outside its declared region
(:meth:`codegen.controller_model.TargetRegion.contains`, the rule the generated step prints),
both calls return the safe stop's brake (:func:`safe_stop_acceleration`) instead of moving.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from codegen.controller_model import SAFE_STOP_K_V, TargetRegion
from eventplan.controller.paths import ArmPath
from eventplan.task.model import Bias, Gains, Limits
from trajgen.control import bias, event_based_law, time_based_law
from trajgen.paths import rotation_vector
from trajgen.profile import Profile
from verification.robot import Puma560
from verification.robot.control import task_space_computed_torque
from verification.robot.kinematics import tool_state

__all__ = ["ArmState", "LocatedTarget", "Reference", "arm_state", "arm_torque",
           "bounded_velocity_reference", "event_reference", "safe_stop_acceleration",
           "speed_bound", "task_acceleration", "time_reference"]


@dataclass(frozen=True)
class ArmState:
    """The measured state of one arm and of its tool.

    Attributes
    ----------
    q_rad : np.ndarray, shape (6,), rad
        Joint angles.
    qd_rad_s : np.ndarray, shape (6,), rad/s
        Joint rates.
    position_m : np.ndarray, shape (3,), m
        Tool point (world).
    rotation : np.ndarray, shape (3, 3)
        Tool orientation (world).
    velocity_m_s : np.ndarray, shape (3,), m/s
        Tool point velocity.
    omega_rad_s : np.ndarray, shape (3,), rad/s
        Tool angular velocity.
    jacobian : np.ndarray, shape (6, 6), optional
        The geometric Jacobian at ``q_rad`` (world frame), kept for the computed torque.
    """

    q_rad: np.ndarray
    qd_rad_s: np.ndarray
    position_m: np.ndarray
    rotation: np.ndarray
    velocity_m_s: np.ndarray
    omega_rad_s: np.ndarray
    jacobian: np.ndarray | None = None

    @property
    def pose(self) -> np.ndarray:
        """The tool pose, world from tool: shape (4, 4)."""
        T = np.eye(4)
        T[:3, :3] = self.rotation
        T[:3, 3] = self.position_m
        return T


def arm_state(model: Puma560, q_rad: np.ndarray, qd_rad_s: np.ndarray) -> ArmState:
    """The tool's pose and twist from the joint measurements (forward kinematics, Jacobian).

    Parameters
    ----------
    model : Puma560
        The controller's model of the arm.
    q_rad : np.ndarray, shape (6,), rad
        Measured joint angles.
    qd_rad_s : np.ndarray, shape (6,), rad/s
        Measured joint rates.

    Returns
    -------
    ArmState
        The measured state.
    """
    T, J, twist = tool_state(model, q_rad, qd_rad_s)
    return ArmState(q_rad=np.asarray(q_rad, dtype=float), qd_rad_s=np.asarray(qd_rad_s, float),
                    position_m=T[:3, 3].copy(), rotation=T[:3, :3].copy(),
                    velocity_m_s=twist[:3], omega_rad_s=twist[3:], jacobian=J)


@dataclass(frozen=True)
class Reference:
    """The desired state of an arm's action reference at one instant.

    Attributes
    ----------
    s : float
        Desired action reference [m] (or [rad] for a turn alone).
    v : float
        Its desired rate [m/s].
    a : float
        Its desired acceleration, bias included [m/s²].
    """

    s: float
    v: float
    a: float


@dataclass(frozen=True, eq=False)
class LocatedTarget:
    """The located workpiece a vision-planned step was planned from, and where it may be.

    Attributes
    ----------
    position_m : np.ndarray, shape (3,), m
        What the camera reported (world frame; may be NaN or anywhere).
    region : TargetRegion or None
        The task's declared region (None: none declared, no target accepted).
    """

    position_m: np.ndarray
    region: TargetRegion | None

    @property
    def accepted(self) -> bool:
        """Whether the controller may move to it (``region.contains``)."""
        return self.region is not None and self.region.contains(self.position_m)


def safe_stop_acceleration(state: ArmState) -> np.ndarray:
    """The safe stop's brake, ``u = -k [V; w]``: zero commanded motion along the path.

    Parameters
    ----------
    state : ArmState
        The measured state.

    Returns
    -------
    np.ndarray, shape (6,)
        ``[m/s², rad/s²]``, with k = :data:`codegen.controller_model.SAFE_STOP_K_V`.
    """
    return -SAFE_STOP_K_V * np.concatenate([state.velocity_m_s, state.omega_rad_s])


def _profile_state(profile: Profile, s: float) -> tuple[float, float]:
    """(v_d, a) of the profile at s, read at the nearer end outside [0, L]."""
    samples = profile.evaluate(np.array([min(max(s, profile.s0), profile.s_f)]))
    return float(samples.v[0]), float(samples.a[0])


def event_reference(path: ArmPath, s: float, bias_gains: Bias) -> Reference:
    """Eq. 6–7: the reference at the arm's own measured s, with the bias of eq. 7.

    Parameters
    ----------
    path : ArmPath
        The step's path.
    s : float
        The measured action reference (:meth:`ArmPath.measure`) [m].
    bias_gains : Bias
        k0, k1, k2 of eq. 7.

    Returns
    -------
    Reference
        At ``s`` itself: the along-path position error is zero by construction, and the arm
        is driven by the velocity field ``v_d(s)`` and the bias.
    """
    v_d, a_d = _profile_state(path.profile, s)
    b = float(bias(path.profile, s, bias_gains.k0, bias_gains.k1, bias_gains.k2))
    return Reference(s=s, v=v_d, a=a_d + b)


def time_reference(t_s: float, time_profile: Profile) -> Reference:
    """Eq. 5: the reference planned in time, read ``t_s`` after the step started.

    Parameters
    ----------
    t_s : float
        Time since the step started [s].
    time_profile : Profile
        The step's limits planned with a finite duration (a regularisation), for the path's
        length.

    Returns
    -------
    Reference
        The time-indexed reference; past the duration, the goal at rest.
    """
    if t_s >= time_profile.duration_s:
        return Reference(s=time_profile.length_m, v=0.0, a=0.0)
    s, v, a = time_profile.kinematics_at_time(np.array([max(t_s, 0.0)]))
    return Reference(s=float(s[0]) - time_profile.s0, v=float(v[0]), a=float(a[0]))


def task_acceleration(path: ArmPath, ref: Reference, state: ArmState, gains: Gains,
                      *, event_based: bool = True, target: LocatedTarget | None = None,
                      follow_m: np.ndarray | None = None) -> np.ndarray:
    """The commanded task-space acceleration ``[u_lin; u_ang]`` for a reference.

    Position: ``u = A_d + k_v (V_d - V) + k_p (X_d - X)`` with ``X_d = X_d(ref.s)``,
    ``V_d = ref.v dX/ds``, ``A_d = ref.a dX/ds`` (eq. 6, or eq. 5 when ``event_based`` is
    False: the same formula with the references planned in time). Event-based on a path
    with ``speed_limit_m_s``, the velocity reference ``V_d + (k_p / k_v)(X_d - X)`` is held
    within that norm (:func:`bounded_velocity_reference`; inactive while the arm tracks its
    path). Orientation: the same law on the rotation error ``rotvec(R_d R^T)`` with the
    orientation gains.

    Parameters
    ----------
    path : ArmPath
        The step's path.
    ref : Reference
        The action reference's desired state.
    state : ArmState
        The measured state.
    gains : Gains
        k_p, k_v and the orientation gains.
    event_based : bool
        Eq. 6 (True) or eq. 5 (False); the formula is the same, the source of ``ref`` differs.
    target : LocatedTarget, optional
        The located target the path was planned from; not accepted: the safe stop.
    follow_m : np.ndarray, shape (3,), optional
        Added to the desired point ``X_d`` [m, world]: a follower's offset in a synchronised
        step (:func:`eventplan.controller.sync.follow`).

    Returns
    -------
    np.ndarray, shape (6,)
        ``[m/s², rad/s²]``.
    """
    if target is not None and not target.accepted:
        return safe_stop_acceleration(state)
    law = event_based_law if event_based else time_based_law
    linear, angular = path.directions()
    x_d, r_d = path.pose_at(ref.s)
    if follow_m is not None:
        x_d = x_d + follow_m
    bounded = None
    if event_based and path.speed_limit_m_s is not None:
        bounded = bounded_velocity_reference(ref.v * linear, x_d, state.position_m, gains,
                                             path.speed_limit_m_s)
    if bounded is None:
        u_lin = law(ref.a * linear, ref.v * linear, x_d, state.velocity_m_s, state.position_m,
                    gains.k_p, gains.k_v)
    else:  # the same law with the position term folded into the bounded velocity reference
        u_lin = law(ref.a * linear, bounded, state.position_m, state.velocity_m_s,
                    state.position_m, gains.k_p, gains.k_v)
    error = rotation_vector(r_d @ state.rotation.T)
    u_ang = law(ref.a * angular, ref.v * angular, error, state.omega_rad_s, np.zeros(3),
                gains.k_p_rot, gains.k_v_rot)
    return np.concatenate([u_lin, u_ang])


def speed_bound(limits: Limits, gains: Gains, bias_gains: Bias) -> float:
    """The bound on the event-based law's velocity reference: ``v_m + k0 / k_v``.

    Eq. 6 reads ``u = A_d + k_v (V_r - V)`` with the velocity reference
    ``V_r = V_d(s) + (k_p / k_v)(X_d(s) - X)``. Along the path ``|V_d| <= v_m`` and the bias
    of eq. 7 adds at most ``k0 / k_v`` to the steady speed, so an arm on its path is never
    asked for more than this bound. Off the path (pushed sideways, then let go) the position
    term alone grows without limit: 147 mm from the path with k_p 36, k_v 12 it asks 0.44
    m/s sideways, and the tool springs back at 0.5 m/s (v_m 0.4; docs/experiment.md). The
    certified stall force ``|Λ n| (a_m + k_v v_m + k0)`` is this bound times k_v plus a_m.

    Parameters
    ----------
    limits : Limits
        The event's limits (v_max [m/s]).
    gains : Gains
        k_v [1/s].
    bias_gains : Bias
        k0 [m/s²].

    Returns
    -------
    float, m/s
        ``v_max + k0 / k_v``.
    """
    return limits.v_max + bias_gains.k0 / gains.k_v


def bounded_velocity_reference(v_d: np.ndarray, x_d: np.ndarray, x: np.ndarray, gains: Gains,
                               limit_m_s: float) -> np.ndarray | None:
    """Eq. 6's velocity reference ``V_d + (k_p / k_v)(X_d - X)`` scaled to a norm bound.

    Parameters
    ----------
    v_d : np.ndarray, shape (3,), m/s
        The desired velocity ``V_d(s)``.
    x_d, x : np.ndarray, shape (3,), m
        Desired and measured tool points.
    gains : Gains
        k_p [1/s²], k_v [1/s].
    limit_m_s : float, m/s
        The bound (:func:`speed_bound`).

    Returns
    -------
    np.ndarray, shape (3,), m/s, or None
        None while the reference is within the bound: eq. 6 then applies exactly as
        printed (a tracking arm, whose error is a fraction of a millimetre, never reaches
        it); otherwise the reference scaled to the bound, its direction kept, so the arm
        returns to its path and goes on along it no faster than the bound.

    Examples
    --------
    >>> g = Gains(k_p=36.0, k_v=12.0, k_p_rot=400.0, k_v_rot=40.0)
    >>> bounded_velocity_reference(np.array([0.4, 0, 0]), np.zeros(3), np.array([0, 1e-4, 0]),
    ...                            g, 0.4167) is None
    True
    >>> bounded_velocity_reference(np.array([0.4, 0, 0]), np.zeros(3), np.array([0, 0.1, 0]),
    ...                            g, 0.25).round(3).tolist()
    [0.2, -0.15, 0.0]
    """
    reference = v_d + (gains.k_p / gains.k_v) * (x_d - x)
    # the sum of squares in index order, as the generated step prints it (np.linalg.norm's
    # dot product may associate differently: the two would then differ in the last bit)
    norm = math.sqrt(float(reference[0] * reference[0] + reference[1] * reference[1]
                           + reference[2] * reference[2]))
    if norm <= limit_m_s:
        return None
    return reference * (limit_m_s / norm)


def hold_acceleration(pose: np.ndarray, state: ArmState, gains: Gains,
                      target: LocatedTarget | None = None) -> np.ndarray:
    """Hold a tool pose at rest: eq. 5 with a constant reference.

    Parameters
    ----------
    pose : np.ndarray, shape (4, 4)
        The pose held (world).
    state : ArmState
        The measured state.
    gains : Gains
        The gains of the hold.
    target : LocatedTarget, optional
        The located target of the step the hold stands in for; not accepted: the safe stop.

    Returns
    -------
    np.ndarray, shape (6,)
        ``[m/s², rad/s²]``.
    """
    if target is not None and not target.accepted:
        return safe_stop_acceleration(state)
    zero = np.zeros(3)
    u_lin = time_based_law(zero, zero, pose[:3, 3], state.velocity_m_s, state.position_m,
                           gains.k_p, gains.k_v)
    error = rotation_vector(pose[:3, :3] @ state.rotation.T)
    u_ang = time_based_law(zero, zero, error, state.omega_rad_s, zero, gains.k_p_rot,
                           gains.k_v_rot)
    return np.concatenate([u_lin, u_ang])


def arm_torque(model: Puma560, state: ArmState, u: np.ndarray) -> tuple[np.ndarray, bool]:
    """Joint torques for a task-space acceleration, saturated at the motors' limits.

    Parameters
    ----------
    model : Puma560
        The controller's model (payload included while the arm holds the workpiece).
    state : ArmState
        The measured state.
    u : np.ndarray, shape (6,)
        Commanded task-space acceleration ``[m/s², rad/s²]``.

    Returns
    -------
    tau_n_m : np.ndarray, shape (6,), N·m
        The torques sent.
    saturated : bool
        Whether any joint hit its limit (and was clipped).
    """
    tau = task_space_computed_torque(model, state.q_rad, state.qd_rad_s, u, state.jacobian)
    clipped = np.clip(tau, -model.tau_max, model.tau_max)
    return clipped, bool(np.any(np.abs(tau) > model.tau_max * (1.0 + 1e-12)))


def speed(state: ArmState) -> float:
    """The tool point's speed [m/s].

    Parameters
    ----------
    state : ArmState
        The measured state.

    Returns
    -------
    float
        ``|V|`` [m/s].
    """
    return math.hypot(*state.velocity_m_s)
