"""The continuous controller's description: one arm's constants and one step's data (issue 10 §1).

The generated step computes, per arm and per cycle, what the reference pipeline of
``eventplan.controller.law`` computes (SPEC §2.3): forward kinematics, the geometric Jacobian
and the tool's twist; the action reference s measured on the path; the reference (eq. 6–7
with the bias, a reference given by the caller, or a hold); the task-space acceleration of
eq. 5–6 for position and orientation; the task-space computed torque (``Jdot qd``, a solve of
``J qdd = u - Jdot qd``, recursive Newton–Euler) and the saturation at the motors' limits.

The description has three parts, each an immutable value of float64 arrays:

- :class:`ArmConstants`: what never changes for an arm (the DH table, the links' inertial
  data, the reflected motor inertia, ``tau_max``, base and tool, gravity) and the declared
  input ranges of the safe stop (joint limits, rate limits). The printers make ``const``
  tables of these.
- :class:`LinkSixData`: link 6's mass, centre of mass and inertia *with the held workpiece
  lumped in*, as :meth:`verification.robot.Puma560.with_payload` computes them; run-time
  data, so that a grasp changes the dynamics without new code.
- :class:`GroupData`: one synchronised step's common reference (SPEC §2.4): the arms' ratios
  ``k_i = l_i / l_max``, the common profile planned for l_max, k_v, the bias, the lead the
  common reference may take on the slowest arm and the control period; run-time data.
- :class:`StepData`: one event step's path (start point, unit direction, length, start
  rotation, turn axis and angle per unit of s), its s-domain profile's arc tables
  (:class:`ProfileTable`, the plain data of :class:`trajgen.profile.Profile`), the gains and
  the bias of eq. 7; run-time data too, since paths are planned from measured poses.

:class:`TargetRegion` is the declared range of one more input, the located vision target (a
box in the world frame; :meth:`TargetRegion.contains` is the safe stop's rule, printed into the
step and called by the reference controller).

:class:`ControllerModel` holds the arms' constants and the region; its
:meth:`~ControllerModel.digest` (SHA-256) is printed in every generated file's header.
Nothing here imports the application: the builders take :mod:`verification.robot` models,
:mod:`trajgen` profiles and plain floats (``eventplan.controller.generated`` adapts the
application's paths and gains).
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, fields
from typing import TYPE_CHECKING, Any

import numpy as np

from codegen.errors import CodegenError
from trajgen.profile import N_ARCS, Profile, ProfileStatus, _half_of
from trajgen.regularisation import VelocityBias
from trajgen.sync import ActionSet

if TYPE_CHECKING:
    from verification.robot.model import Puma560

__all__ = [
    "CONTROLLER_GENERATOR_VERSION",
    "DEFAULT_QD_MAX_RAD_S",
    "GroupData",
    "N_ARCS",
    "N_JOINTS",
    "PIVOT_MIN",
    "SAFE_STOP_K_V",
    "ArmConstants",
    "ControllerModel",
    "LinkSixData",
    "ProfileTable",
    "StepData",
    "TargetRegion",
    "TimeTable",
    "arm_constants",
    "controller_model",
    "group_data",
    "link_six_data",
    "profile_table",
    "step_data",
    "target_region",
    "time_table",
]

#: Printed in every generated controller file's header, with the model's hash.
CONTROLLER_GENERATOR_VERSION = "eventplan-codegen controller 0.1"
N_JOINTS = 6
#: The declared bound on a measured joint rate [rad/s]: not a motor datum (the parameter file
#: has none) but the range outside which a measurement is treated as faulty (safe stop).
DEFAULT_QD_MAX_RAD_S = 2.0 * math.pi
#: A pivot of the Jacobian's LU factorisation below this [m or 1] is a singular configuration
#: (safe stop); the reference refuses a condition number above 1e12 instead.
PIVOT_MIN = 1e-9
#: Damping of the safe stop's brake, u = -k V [1/s]: a constant of the generated code (so
#: that a step datum that is not finite cannot disable the brake), and the reference's.
SAFE_STOP_K_V = 20.0


def _frozen(x: Any, shape: tuple[int, ...], name: str) -> np.ndarray:
    arr = np.array(x, dtype=np.float64)
    if arr.shape != shape:
        raise CodegenError(f"{name} has shape {arr.shape}, should be {shape}")
    if not np.all(np.isfinite(arr)):
        raise CodegenError(f"{name} = {arr.tolist()} should be finite")
    arr.setflags(write=False)
    return arr


def _canonical(value: Any) -> Any:
    """JSON-ready data for the digest: arrays as nested lists of exact float reprs."""
    if isinstance(value, np.ndarray):
        return [_canonical(v) for v in value] if value.ndim else repr(float(value))
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, tuple | list):
        return [_canonical(v) for v in value]
    return value


@dataclass(frozen=True, eq=False)
class ArmConstants:
    """One arm's constant data, as the generated ``const`` tables hold it.

    Attributes
    ----------
    name : str
        The arm.
    a, d, alpha, offset : np.ndarray, shape (6,)
        Standard DH table: a [m], d [m], alpha [rad], joint offset [rad].
    mass_kg : np.ndarray, shape (6,), kg
        Link masses without payload (link 6's run-time value is :class:`LinkSixData`).
    com_m : np.ndarray, shape (6, 3), m
        Centres of mass in DH frames {i}.
    inertia_kg_m2 : np.ndarray, shape (6, 3, 3), kg m²
        Inertias about the centres of mass, axes parallel to frame {i}.
    jm_g2 : np.ndarray, shape (6,), kg m²
        Reflected motor inertia ``Jm G²`` (zeros when the model has none).
    tau_max_n_m : np.ndarray, shape (6,), N m
        Motor torque limits (the saturation).
    base, tool : np.ndarray, shape (4, 4)
        World pose of frame {0}; tool frame in frame {6} (translations in m).
    gravity_base_m_s2 : np.ndarray, shape (3,), m/s²
        Gravity in frame {0}.
    q_min_rad, q_max_rad : np.ndarray, shape (6,), rad
        Declared range of the measured joint angles (the joint limits).
    qd_max_rad_s : np.ndarray, shape (6,), rad/s
        Declared bound on the measured joint rates' magnitude.
    """

    name: str
    a: np.ndarray
    d: np.ndarray
    alpha: np.ndarray
    offset: np.ndarray
    mass_kg: np.ndarray
    com_m: np.ndarray
    inertia_kg_m2: np.ndarray
    jm_g2: np.ndarray
    tau_max_n_m: np.ndarray
    base: np.ndarray
    tool: np.ndarray
    gravity_base_m_s2: np.ndarray
    q_min_rad: np.ndarray
    q_max_rad: np.ndarray
    qd_max_rad_s: np.ndarray

    def to_dict(self) -> dict[str, Any]:
        """The constants as JSON-ready data (exact float reprs; what the digest hashes).

        Returns
        -------
        dict
            One key per attribute.
        """
        return {f.name: _canonical(getattr(self, f.name)) for f in fields(self)}


@dataclass(frozen=True, eq=False)
class LinkSixData:
    """Link 6 with the held workpiece lumped in: run-time data of the generated step.

    Attributes
    ----------
    mass_kg : float, kg
    com_m : np.ndarray, shape (3,), m
        Centre of mass in DH frame {6}.
    inertia_kg_m2 : np.ndarray, shape (3, 3), kg m²
        About the centre of mass, axes parallel to frame {6}.
    """

    mass_kg: float
    com_m: np.ndarray
    inertia_kg_m2: np.ndarray


@dataclass(frozen=True, eq=False)
class ProfileTable:
    """The s-domain profile's plain arc tables (:class:`trajgen.profile.Profile`), as printed.

    Attributes
    ----------
    s0_m, length_m : float
        Start of the path and its length L [m] (or [rad] for a turn alone).
    starts_m, lengths_m : np.ndarray, shape (7,)
        Each arc's start s and length [m].
    w_m2_s2, a_m_s2, u_1_s2 : np.ndarray, shape (7,)
        w = v² [m²/s²] and a [m/s²] at each arc's start, and u = da/ds on the arc [1/s²].
    """

    s0_m: float
    length_m: float
    starts_m: np.ndarray
    lengths_m: np.ndarray
    w_m2_s2: np.ndarray
    a_m_s2: np.ndarray
    u_1_s2: np.ndarray


@dataclass(frozen=True)
class TimeTable:
    """A regularised profile's clock, for s(t) in closed form (trajgen.profile.s_at_time).

    The first half of the path, timed to its midpoint, as ``trajgen.profile`` keeps it (the
    second half mirrors it): the arc lengths r, h, the half length, w at the arc ends, the
    peak acceleration, u_max, the times from s0, s1, s2, s3 to the midpoint, the time at the
    midpoint and the duration.

    Attributes
    ----------
    r, h, half : float
        Ramp and hold arc lengths, L/2 [m].
    w0, w1, w2, w_peak : float
        w at s0, s1, s2 and at the cruise [m²/s²].
    a_p : float
        Peak acceleration [m/s²].
    u_max : float
        [1/s²].
    hs : tuple of 4 float
        Time from s0, s1, s2, s3 to the midpoint [s].
    t_mid, duration_s : float
        Time at the midpoint and the profile's duration [s].
    """

    r: float
    h: float
    half: float
    w0: float
    w1: float
    w2: float
    w_peak: float
    a_p: float
    u_max: float
    hs: tuple[float, float, float, float]
    t_mid: float
    duration_s: float


@dataclass(frozen=True, eq=False)
class StepData:
    """One event step's path, profile, gains and bias: run-time data of the generated step.

    Attributes
    ----------
    has_segment : bool
        Whether the tool point moves along a segment (s in m); else a turn alone (s in rad).
    p0_m : np.ndarray, shape (3,), m
        Start of the tool point.
    direction : np.ndarray, shape (3,)
        Unit direction of the segment (the direction cosines of eq. 7; zeros without one).
    s_f : float
        Length of the action reference, s at the goal [m] (or [rad]).
    r0 : np.ndarray, shape (3, 3)
        Start orientation (world).
    has_turn : bool
        Whether the orientation turns.
    axis : np.ndarray, shape (3,)
        Unit turn axis of R1 R0^T (world; zeros without a turn).
    turn_rad_per_m : float
        dθ/ds [rad/m] (1 for a turn alone, 0 without a turn).
    profile : ProfileTable
        The profile of s.
    k_p, k_v, k_p_rot, k_v_rot : float
        Gains of eq. 5–6: [1/s²], [1/s], [1/s²], [1/s].
    k0, k1, k2 : float
        The bias of eq. 7: [m/s²], [-], [1/m].
    time_profile : ProfileTable or None
        The same path planned with a finite duration, for the time-based reference of eq. 5.
    time_table : TimeTable or None
        Its clock.
    speed_limit_m_s : float, m/s
        The bound on the norm of eq. 6's velocity reference ``V_d + (k_p / k_v)(X_d - X)``
        in the event mode (``eventplan.controller.law.speed_bound``); 0: none, eq. 6 as
        printed.
    """

    has_segment: bool
    p0_m: np.ndarray
    direction: np.ndarray
    s_f: float
    r0: np.ndarray
    has_turn: bool
    axis: np.ndarray
    turn_rad_per_m: float
    profile: ProfileTable
    k_p: float
    k_v: float
    k_p_rot: float
    k_v_rot: float
    k0: float
    k1: float
    k2: float
    time_profile: ProfileTable | None = None
    time_table: TimeTable | None = None
    speed_limit_m_s: float = 0.0


@dataclass(frozen=True, eq=False)
class GroupData:
    """One synchronised step's common reference (SPEC §2.4): run-time data of the advance.

    Attributes
    ----------
    ratios : tuple of float
        ``k_i = l_i / l_max`` per arm, in the action set's order (in [-1, 1], none zero).
    profile : ProfileTable
        The common profile, planned for l_max with the event's limits.
    v_max : float
        The common profile's speed limit [m/s] (bounds the common rate while capped).
    k_v : float
        Velocity gain of the field ``c'' = a + k_v (v_d - c') + b`` [1/s].
    k0, k1, k2 : float
        The bias of eq. 7 on the common scale: [m/s²], [-], [1/m].
    lead_m : float
        How far the common reference may lead ``min_i s_i / k_i`` [m].
    dt_s : float
        The control period [s].
    """

    ratios: tuple[float, ...]
    profile: ProfileTable
    v_max: float
    k_v: float
    k0: float
    k1: float
    k2: float
    lead_m: float
    dt_s: float


@dataclass(frozen=True, eq=False)
class TargetRegion:
    """Where the camera may locate a workpiece: a box in the world frame (the declared range
    of the vision target, an input of the generated step).

    :meth:`contains` is the safe stop's rule on a located target, the one home of it: the
    reference controller calls it, and the generated step prints the same comparisons over
    the same bounds (``codegen.controller_program``), so that a target on a face of the box
    is inside in both and a NaN or an infinity is outside in both.

    Attributes
    ----------
    min_m, max_m : np.ndarray, shape (3,), m
        The box's lower and upper corners (world frame), ``min_m < max_m`` per axis.
    """

    min_m: np.ndarray
    max_m: np.ndarray

    def contains(self, target_m: Any) -> bool:
        """Whether a located target is one the controller may move to.

        Parameters
        ----------
        target_m : array_like, shape (3,), m
            The located point (world frame).

        Returns
        -------
        bool
            True when every coordinate is finite and within ``[min_m, max_m]`` (faces
            included); False for a NaN, an infinity, a point outside or a wrong shape.

        Examples
        --------
        >>> box = target_region([0.0, 0.0, 0.0], [1.0, 1.0, 1.0])
        >>> box.contains([1.0, 0.5, 0.0]), box.contains([1.5, 0.5, 0.0])
        (True, False)
        >>> box.contains([float("nan"), 0.5, 0.5])
        False
        """
        point = np.asarray(target_m, dtype=float)
        if point.shape != (3,):
            return False
        return all(math.isfinite(float(x)) and float(lo) <= float(x) <= float(hi)
                   for x, lo, hi in zip(point, self.min_m, self.max_m, strict=True))

    def grid(self, n: int = 3) -> np.ndarray:
        """Points of the box on an n x n x n grid (its corners, and for n = 3 the edges'
        midpoints, the faces' centres and its centre).

        Parameters
        ----------
        n : int
            Points per axis, >= 2.

        Returns
        -------
        np.ndarray, shape (n**3, 3), m

        Examples
        --------
        >>> target_region([0.0, 0.0, 0.0], [1.0, 2.0, 3.0]).grid(2)[-1].tolist()
        [1.0, 2.0, 3.0]
        """
        axes = [np.linspace(lo, hi, max(n, 2)) for lo, hi in zip(self.min_m, self.max_m,
                                                                  strict=True)]
        return np.array(np.meshgrid(*axes, indexing="ij")).reshape(3, -1).T

    def to_dict(self) -> dict[str, Any]:
        """The box as JSON-ready data (exact float reprs; what the digest hashes).

        Returns
        -------
        dict
            ``min_m`` and ``max_m``.
        """
        return {"min_m": _canonical(self.min_m), "max_m": _canonical(self.max_m)}


def target_region(min_m: Any, max_m: Any) -> TargetRegion:
    """The declared region of the vision target.

    Parameters
    ----------
    min_m, max_m : array_like, shape (3,), m
        Lower and upper corners of the box (world frame).

    Returns
    -------
    TargetRegion

    Raises
    ------
    CodegenError
        A corner that is not three finite numbers, or ``min_m >= max_m`` on an axis.

    Examples
    --------
    >>> target_region([0.3, 0.4, 0.25], [0.5, 0.5, 0.35]).max_m.tolist()
    [0.5, 0.5, 0.35]
    """
    lo, hi = _frozen(min_m, (3,), "min_m"), _frozen(max_m, (3,), "max_m")
    for axis, a, b in zip("xyz", lo, hi, strict=True):
        if not a < b:
            raise CodegenError(f"the region's {axis} range [{a:g}, {b:g}] m should have "
                               "min < max")
    return TargetRegion(min_m=lo, max_m=hi)


@dataclass(frozen=True, eq=False)
class ControllerModel:
    """The continuous controller of a set of arms, as printed.

    Attributes
    ----------
    name : str
        The model's name (a C identifier prefix is derived from it).
    arms : tuple of ArmConstants
        The arms, in index order (the generated step takes an arm index).
    pivot_min : float
        :data:`PIVOT_MIN`.
    target_region : TargetRegion or None
        Where a located vision target may be; None when the task declares none (then no
        target is inside: a step given one stops).
    """

    name: str
    arms: tuple[ArmConstants, ...]
    pivot_min: float = PIVOT_MIN
    target_region: TargetRegion | None = None

    @property
    def n_arms(self) -> int:
        """Number of arms."""
        return len(self.arms)

    def digest(self) -> str:
        """SHA-256 of the model's constants (printed in the generated files' header).

        Returns
        -------
        str
            64 hexadecimal digits.
        """
        canonical = json.dumps({"name": self.name, "pivot_min": repr(self.pivot_min),
                                "version": CONTROLLER_GENERATOR_VERSION,
                                "arms": [arm.to_dict() for arm in self.arms],
                                "target_region": None if self.target_region is None
                                else self.target_region.to_dict()}, sort_keys=True)
        return hashlib.sha256(canonical.encode()).hexdigest()


def arm_constants(model: Puma560, name: str,
                  qd_max_rad_s: float | np.ndarray = DEFAULT_QD_MAX_RAD_S) -> ArmConstants:
    """One arm's constants from a :mod:`verification.robot` model.

    Parameters
    ----------
    model : Puma560
        The controller's model of the arm, *without* payload (link 6's lumped data is
        run-time, :func:`link_six_data`). Friction must be ``"none"``: the generated
        computed torque has no friction term.
    name : str
        The arm's name.
    qd_max_rad_s : float or np.ndarray, shape (6,), rad/s
        Declared bound on the measured joint rates.

    Returns
    -------
    ArmConstants

    Raises
    ------
    CodegenError
        The model has a payload or friction, or a value is not finite.

    Examples
    --------
    >>> from verification.robot import puma560
    >>> arm = arm_constants(puma560(), "arm1")
    >>> arm.tau_max_n_m.tolist()[:2]
    [97.6, 186.4]
    """
    if model.payload is not None:
        raise CodegenError(f"arm {name!r}: the constants take the model without payload; the "
                           "held workpiece is run-time data (link_six_data)")
    if model.friction != "none":
        raise CodegenError(f"arm {name!r}: friction {model.friction!r} is not printed; the "
                           "generated computed torque needs friction 'none'")
    qd_max = np.broadcast_to(np.asarray(qd_max_rad_s, dtype=float), (N_JOINTS,))
    if not np.all(qd_max > 0.0):
        raise CodegenError(f"arm {name!r}: qd_max_rad_s {qd_max.tolist()} should be > 0")
    n = (N_JOINTS,)
    return ArmConstants(
        name=name, a=_frozen(model.a, n, "a"), d=_frozen(model.d, n, "d"),
        alpha=_frozen(model.alpha, n, "alpha"), offset=_frozen(model.offset, n, "offset"),
        mass_kg=_frozen(model.mass_kg, n, "mass_kg"), com_m=_frozen(model.com, (6, 3), "com"),
        inertia_kg_m2=_frozen(model.inertia_com, (6, 3, 3), "inertia_com"),
        jm_g2=_frozen(model.jm_g2, n, "jm_g2"), tau_max_n_m=_frozen(model.tau_max, n, "tau_max"),
        base=_frozen(model.base, (4, 4), "base"), tool=_frozen(model.tool, (4, 4), "tool"),
        gravity_base_m_s2=_frozen(model.gravity_base, (3,), "gravity_base"),
        q_min_rad=_frozen(model.qlim[:, 0], n, "qlim[:, 0]"),
        q_max_rad=_frozen(model.qlim[:, 1], n, "qlim[:, 1]"),
        qd_max_rad_s=_frozen(qd_max, n, "qd_max_rad_s"))


def link_six_data(model: Puma560) -> LinkSixData:
    """Link 6's run-time data from a model (payload lumped in by ``with_payload``).

    Parameters
    ----------
    model : Puma560
        The arm's model, with the held payload or without one.

    Returns
    -------
    LinkSixData

    Examples
    --------
    >>> from verification.robot import Payload, puma560
    >>> bare = link_six_data(puma560())
    >>> held = link_six_data(puma560(payload=Payload(1.0, np.zeros(3), np.zeros((3, 3)))))
    >>> round(held.mass_kg - bare.mass_kg, 12)
    1.0
    """
    return LinkSixData(mass_kg=float(model.mass_kg[5]),
                       com_m=_frozen(model.com[5], (3,), "com[5]"),
                       inertia_kg_m2=_frozen(model.inertia_com[5], (3, 3), "inertia_com[5]"))


def profile_table(profile: Profile) -> ProfileTable:
    """The arc tables of a :class:`trajgen.profile.Profile`.

    Parameters
    ----------
    profile : Profile
        A planned s-domain profile.

    Returns
    -------
    ProfileTable

    Examples
    --------
    >>> from trajgen.profile import plan_profile
    >>> profile_table(plan_profile(1.0, 0.5, 1.0, 20.0)).u_1_s2.tolist()
    [20.0, 0.0, -20.0, 0.0, -20.0, 0.0, 20.0]
    """
    k = (N_ARCS,)
    return ProfileTable(
        s0_m=float(profile.s0), length_m=float(profile.length_m),
        starts_m=_frozen(profile.arc_starts, k, "arc_starts"),
        lengths_m=_frozen(profile.arc_lengths, k, "arc_lengths"),
        w_m2_s2=_frozen(profile.arc_w, k, "arc_w"), a_m_s2=_frozen(profile.arc_a, k, "arc_a"),
        u_1_s2=_frozen(profile.arc_levels, k, "arc_levels"))


def time_table(profile: Profile) -> TimeTable:
    """The clock of a regularised profile (the first half that ``s_at_time`` inverts).

    Parameters
    ----------
    profile : Profile
        Planned with a start-speed or truncation regularisation (finite duration).

    Returns
    -------
    TimeTable

    Raises
    ------
    CodegenError
        The profile diverges (no regularisation) or has a velocity bias (s(t) is then
        found by Newton steps, which the generated code does not print).

    Examples
    --------
    >>> from trajgen.profile import plan_profile
    >>> from trajgen.regularisation import StartSpeed
    >>> clock = time_table(plan_profile(1.0, 0.4, 1.0, 16.0, regularisation=StartSpeed(1e-4)))
    >>> clock.half, round(clock.t_mid * 2 - clock.duration_s, 12)
    (0.5, 0.0)
    """
    if profile.status is ProfileStatus.DIVERGENT or not math.isfinite(profile.duration_s):
        raise CodegenError("a time-based reference needs a profile with a finite duration")
    if isinstance(profile.regularisation, VelocityBias):
        raise CodegenError("a velocity-bias regularisation has no closed-form s(t) to print")
    # trajgen's own view of the clock: its first half, as s_at_time inverts it
    half = _half_of(profile)
    values = (half.r, half.h, half.half, half.w0, half.w1, half.w2, half.w_peak, half.a_p,
              half.u_max, *half.hs, half.t_mid, profile.duration_s)
    if not all(math.isfinite(float(v)) for v in values):
        raise CodegenError(f"the profile's clock {values} should be finite")
    return TimeTable(r=float(half.r), h=float(half.h), half=float(half.half),
                     w0=float(half.w0), w1=float(half.w1), w2=float(half.w2),
                     w_peak=float(half.w_peak), a_p=float(half.a_p), u_max=float(half.u_max),
                     hs=(float(half.hs[0]), float(half.hs[1]), float(half.hs[2]),
                         float(half.hs[3])),
                     t_mid=float(half.t_mid), duration_s=float(profile.duration_s))


def step_data(*, p0_m: np.ndarray, r0: np.ndarray, s_f: float, profile: Profile,
              direction: np.ndarray | None, axis: np.ndarray | None,
              turn_rad_per_m: float, gains: tuple[float, float, float, float],
              bias: tuple[float, float, float], time_profile: Profile | None = None,
              speed_limit_m_s: float = 0.0) -> StepData:
    """One step's data from plain values and a trajgen profile.

    Parameters
    ----------
    p0_m : np.ndarray, shape (3,), m
        Start of the tool point.
    r0 : np.ndarray, shape (3, 3)
        Start orientation.
    s_f : float
        Length of the action reference [m] (or [rad] for a turn alone).
    profile : Profile
        The s-domain profile planned for ``s_f``.
    direction : np.ndarray, shape (3,), or None
        Unit direction of the segment; None for a turn alone.
    axis : np.ndarray, shape (3,), or None
        Unit turn axis; None when the orientation does not change.
    turn_rad_per_m : float
        dθ/ds [rad/m].
    gains : tuple of 4 float
        (k_p [1/s²], k_v [1/s], k_p_rot [1/s²], k_v_rot [1/s]).
    bias : tuple of 3 float
        (k0 [m/s²], k1 [-], k2 [1/m]) of eq. 7.
    time_profile : Profile, optional
        The path planned with a finite duration, for the time-based reference (eq. 5).
    speed_limit_m_s : float, m/s
        The bound on eq. 6's velocity reference in the event mode; 0 (default): none.

    Returns
    -------
    StepData

    Raises
    ------
    CodegenError
        Neither a segment nor a turn, a value that is not finite, a speed limit that is
        negative, or a profile planned for another length.
    """
    if direction is None and axis is None:
        raise CodegenError("a step needs a segment, a turn or both")
    if not math.isclose(profile.length_m, s_f, rel_tol=1e-9, abs_tol=0.0):
        raise CodegenError(f"profile length {profile.length_m!r} should equal s_f {s_f!r}")
    values = (s_f, turn_rad_per_m, *gains, *bias)
    if not all(math.isfinite(v) for v in values):
        raise CodegenError(f"step values {values} should be finite")
    if not (math.isfinite(speed_limit_m_s) and speed_limit_m_s >= 0.0):
        raise CodegenError(f"step speed_limit_m_s {speed_limit_m_s!r} should be finite and "
                           f">= 0 (0: no bound)")
    if time_profile is not None and not math.isclose(time_profile.length_m, s_f, rel_tol=1e-9,
                                                     abs_tol=0.0):
        raise CodegenError(f"time profile length {time_profile.length_m!r} should equal s_f "
                           f"{s_f!r}")
    zero = np.zeros(3)
    return StepData(
        has_segment=direction is not None, p0_m=_frozen(p0_m, (3,), "p0_m"),
        direction=_frozen(zero if direction is None else direction, (3,), "direction"),
        s_f=float(s_f), r0=_frozen(r0, (3, 3), "r0"), has_turn=axis is not None,
        axis=_frozen(zero if axis is None else axis, (3,), "axis"),
        turn_rad_per_m=float(turn_rad_per_m), profile=profile_table(profile),
        k_p=float(gains[0]), k_v=float(gains[1]), k_p_rot=float(gains[2]),
        k_v_rot=float(gains[3]), k0=float(bias[0]), k1=float(bias[1]), k2=float(bias[2]),
        time_profile=None if time_profile is None else profile_table(time_profile),
        time_table=None if time_profile is None else time_table(time_profile),
        speed_limit_m_s=float(speed_limit_m_s))


def controller_model(name: str, arms: tuple[ArmConstants, ...],
                     target_region: TargetRegion | None = None) -> ControllerModel:
    """The controller description of a set of arms.

    Parameters
    ----------
    name : str
        The model's name.
    arms : tuple of ArmConstants
        One per arm, in index order.
    target_region : TargetRegion, optional
        Where a located vision target may be (default none: every target stops the step).

    Returns
    -------
    ControllerModel

    Raises
    ------
    CodegenError
        No arm, or two arms with one name.
    """
    if not arms:
        raise CodegenError(f"controller {name!r} has no arm")
    names = [arm.name for arm in arms]
    if len(set(names)) != len(names):
        raise CodegenError(f"controller {name!r}: arm names {names} should be distinct")
    return ControllerModel(name=name, arms=tuple(arms), target_region=target_region)


def group_data(action: ActionSet, profile: Profile, *, k_v: float,
               bias: tuple[float, float, float], lead_m: float, dt_s: float) -> GroupData:
    """A synchronised step's common reference from trajgen's action set and profile.

    Parameters
    ----------
    action : ActionSet
        The arms and their path lengths (its ``ratios`` are printed as given).
    profile : Profile
        The common profile, planned for ``action.l_max``.
    k_v : float
        Velocity gain of the field [1/s].
    bias : tuple of 3 float
        (k0 [m/s²], k1 [-], k2 [1/m]) of eq. 7.
    lead_m : float
        Lead of the common reference on the slowest arm [m], >= 0.
    dt_s : float
        Control period [s], > 0.

    Returns
    -------
    GroupData

    Raises
    ------
    CodegenError
        A value that is not finite, a ratio outside [-1, 1] or zero, a profile planned for
        another length, a negative lead, a period or a speed limit that is not positive.

    Examples
    --------
    >>> from trajgen.profile import plan_profile
    >>> from trajgen.sync import action_set
    >>> group = group_data(action_set([0.4, -0.8]), plan_profile(0.8, 0.5, 1.0, 20.0), k_v=12.0,
    ...                    bias=(0.2, 5.0, 10.0), lead_m=1e-4, dt_s=1e-3)
    >>> group.ratios, group.v_max
    ((0.5, -1.0), 0.5)
    """
    ratios = tuple(float(k) for k in action.ratios)
    values = (*ratios, float(profile.v_max), k_v, *bias, lead_m, dt_s)
    if not all(math.isfinite(v) for v in values):
        raise CodegenError(f"group values {values} should be finite")
    for i, k in enumerate(ratios):
        if k == 0.0 or abs(k) > 1.0:
            raise CodegenError(f"ratio k_{i} = {k!r} should be in [-1, 1] and not zero")
    if not math.isclose(profile.length_m, action.l_max, rel_tol=1e-9, abs_tol=0.0):
        raise CodegenError(f"common profile length {profile.length_m!r} should equal l_max "
                           f"{action.l_max!r}")
    if lead_m < 0.0:
        raise CodegenError(f"lead_m = {lead_m!r} should be >= 0")
    if dt_s <= 0.0 or profile.v_max <= 0.0:
        raise CodegenError(f"dt_s = {dt_s!r} and v_max = {profile.v_max!r} should be > 0")
    return GroupData(ratios=ratios, profile=profile_table(profile), v_max=float(profile.v_max),
                     k_v=float(k_v), k0=float(bias[0]), k1=float(bias[1]), k2=float(bias[2]),
                     lead_m=float(lead_m), dt_s=float(dt_s))
