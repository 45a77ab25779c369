"""The minimum-time s-domain profile of SPEC eq. 4, for every case, in closed form.

State x = [w, a] with w = v^2 and a = dv/dt, indexed by the path length s; control
u = da/ds with |u| <= u_max, |a| <= a_max, 0 <= w <= w_max = v_max^2 (eqs. 2-3).
The minimum-time profile (``trajgen.derivation`` derives it) is always the seven arcs

    u = [+u_max | 0 | -u_max | 0 | -u_max | 0 | +u_max],  lengths [r, h, r, c, r, h, r]

and only r, h, c depend on the case (alpha = a_max/u_max, W = w_max - w0 the rise of w,
rho = u_max W / (2 a_max^2), L = s_f - s0):

- A, a_max and w_max reached (the paper's table): rho >= 1 and L >= W/a_max + 2 alpha;
  r = alpha, h = W/(2 a_max) - alpha, c = L - W/a_max - 2 alpha.
- B, w_max reached, a_max not: rho < 1 and L >= 4 sqrt(W/(2 u_max));
  r = sqrt(W/(2 u_max)), h = 0, c = L - 4 r.
- C, a_max reached, w_max not: rho >= 1 and 4 alpha <= L < W/a_max + 2 alpha;
  r = alpha, h = (L - 4 alpha)/2, c = 0.
- D, neither: the remaining short paths; r = L/4, h = c = 0.

A :class:`Profile` is plain data, shaped for a code generator to print: the case, the
arc starts (switching points), the arc levels and the start state (w, a, t) of each
arc. Evaluation is free functions of that data: :func:`state_at` for one s (the
controller's path, one call per control step), :func:`evaluate` for numpy arrays,
:func:`time_at` for t(s) and :func:`s_at_time` for its inverse s(t), both closed form
except s(t) under a velocity bias. Outside [s0, s_f] the profile holds its end state
(w = w0, a = 0, u = 0).
"""

from __future__ import annotations

import math
from bisect import bisect_right
from dataclasses import dataclass
from enum import StrEnum
from typing import Any, ClassVar, NamedTuple, Protocol

import numpy as np

from trajgen.errors import LimitError
from trajgen.regularisation import Regularisation, StartSpeed, Truncation, VelocityBias
from trajgen.serialise import json_number, json_numbers
from trajgen.validation import check_finite, check_positive

N_ARCS = 7
ARC_SIGNS = (1, 0, -1, 0, -1, 0, 1)
"""The sign of u on each arc, the same in every case (eq. 4)."""

_INF = math.inf


class Case(StrEnum):
    """Which limits the profile reaches (see the module table)."""

    A = "A"
    B = "B"
    C = "C"
    D = "D"


class ProfileStatus(StrEnum):
    """``ok``: finite duration. ``divergent``: no regularisation, so w(s0) = 0 and the
    pure s-domain motion never leaves s0 (the duration and t(s > s0) are infinite);
    the profile over s is still valid and is what the controller of eq. 6 uses."""

    OK = "ok"
    DIVERGENT = "divergent"


@dataclass(frozen=True)
class Profile:
    """One planned profile: the case, the seven arcs and their start states.

    Attributes
    ----------
    status : ProfileStatus
        ``ok`` or ``divergent`` (no regularisation: infinite duration).
    case : Case
        A, B, C or D.
    s0, length_m : float
        Start of the path and its length L = s_f - s0 [m] (or [rad] for an orientation).
    v_max, a_max, u_max : float
        The limits [m/s], [m/s^2], [1/s^2].
    regularisation : StartSpeed | Truncation | VelocityBias | None
        The explicit choice that makes the duration finite (``trajgen.regularisation``).
    arc_lengths : tuple of 7 float
        (r, h, r, c, r, h, r) [m]; zero-length arcs are kept so the tables have fixed size.
    arc_starts : tuple of 7 float
        Absolute s at the start of each arc: (s0, s1, ..., s6) [m].
    arc_levels : tuple of 7 float
        u on each arc [1/s^2].
    arc_w, arc_a : tuple of 7 float
        w [m^2/s^2] and a [m/s^2] at the start of each arc.
    arc_t : tuple of 8 float
        Time at each arc boundary s0, s1, ..., s6, s_f [s] on the profile's timeline:
        t = 0 at s0 (at s0 + delta for a truncation, so that s0 is at -inf and s_f at +inf).
    arc_times : tuple of 7 float
        Time spent on each arc inside the timed part of the path [s].
    a_peak, w_peak : float
        Largest |a| [m/s^2] and largest w [m^2/s^2].
    duration_s : float
        Total time [s]; ``inf`` when the status is ``divergent``.
    """

    status: ProfileStatus
    case: Case
    s0: float
    length_m: float
    v_max: float
    a_max: float
    u_max: float
    regularisation: Regularisation | None
    arc_lengths: tuple[float, ...]
    arc_starts: tuple[float, ...]
    arc_levels: tuple[float, ...]
    arc_w: tuple[float, ...]
    arc_a: tuple[float, ...]
    arc_t: tuple[float, ...]
    arc_times: tuple[float, ...]
    a_peak: float
    w_peak: float
    duration_s: float

    @property
    def s_f(self) -> float:
        """End of the path [m]."""
        return self.s0 + self.length_m

    @property
    def switch_points(self) -> tuple[float, ...]:
        """s1 ... s6 relative to s0 [m]."""
        s0 = self.s0
        return tuple(s - s0 for s in self.arc_starts[1:])

    @property
    def v_peak(self) -> float:
        """Largest speed [m/s]."""
        return math.sqrt(self.w_peak)

    @property
    def w0(self) -> float:
        """w at both ends [m^2/s^2]: w0 of a start-speed regularisation, else 0."""
        reg = self.regularisation
        return reg.w0 if isinstance(reg, StartSpeed) else 0.0

    bound: ClassVar[str] = "u"
    """Which bound shapes the profile: ``"u"`` (|u| <= u_max, eq. 4)."""

    # The common interface of every profile (:class:`PathProfile`): methods that delegate
    # to the module's free functions, which stay the fast path of a code generator.

    def evaluate(self, s: np.ndarray | float) -> Samples:
        """w, v, a, u at every s: :func:`evaluate`.

        Parameters
        ----------
        s : np.ndarray or float, [m]

        Returns
        -------
        Samples
        """
        return evaluate(self, s)

    def state_at(self, s: float) -> tuple[float, float, float, float]:
        """(w, v, a, u) at one s: :func:`state_at`.

        Parameters
        ----------
        s : float, [m]

        Returns
        -------
        tuple of 4 float
        """
        return state_at(self, s)

    def time_at(self, s: np.ndarray | float) -> np.ndarray:
        """t(s) [s]: :func:`time_at`.

        Parameters
        ----------
        s : np.ndarray or float, [m]

        Returns
        -------
        np.ndarray
        """
        return time_at(self, s)

    def s_at_time(self, t: np.ndarray | float) -> np.ndarray:
        """s(t) [m]: :func:`s_at_time`.

        Parameters
        ----------
        t : np.ndarray or float, [s]

        Returns
        -------
        np.ndarray
        """
        return s_at_time(self, t)

    def kinematics_at_time(self, t: np.ndarray | float
                           ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(s, ds/dt, d^2s/dt^2) at times t: :func:`kinematics_at_time`.

        Parameters
        ----------
        t : np.ndarray or float, [s]

        Returns
        -------
        tuple of 3 np.ndarray
        """
        return kinematics_at_time(self, t)

    def to_dict(self) -> dict[str, Any]:
        """The profile as JSON-ready data (what ``eventplan profile --json`` prints).

        Infinities (the duration of a divergent profile) are ``"inf"``
        (``trajgen.serialise.json_number``).

        Returns
        -------
        dict

        Examples
        --------
        >>> rec = plan_profile(10.0, 2.0, 1.0, 1.0).to_dict()
        >>> rec["case"], rec["duration_s"], rec["switch_points"][0]
        ('A', 'inf', 1.0)
        """
        reg = self.regularisation
        return {
            "bound": self.bound,
            "status": str(self.status),
            "case": str(self.case),
            "s0": json_number(self.s0),
            "length_m": json_number(self.length_m),
            "limits": {"v_max": json_number(self.v_max), "a_max": json_number(self.a_max),
                       "u_max": json_number(self.u_max)},
            "regularisation": None if reg is None else {
                "kind": reg.kind, **{k: json_number(v) for k, v in vars(reg).items()}},
            "switch_points": json_numbers(self.switch_points),
            "arc_lengths": json_numbers(self.arc_lengths),
            "arc_levels": json_numbers(self.arc_levels),
            "arc_start_w": json_numbers(self.arc_w),
            "arc_start_a": json_numbers(self.arc_a),
            "arc_start_t": json_numbers(self.arc_t[:-1]),
            "arc_times": json_numbers(self.arc_times),
            "duration_s": json_number(self.duration_s),
            "a_peak": json_number(self.a_peak),
            "w_peak": json_number(self.w_peak),
            "v_peak": json_number(self.v_peak),
        }


class PathProfile(Protocol):
    """What every planned profile offers (:class:`Profile`, ``trajgen.jerk.JerkProfile``).

    Paths (``trajgen.paths``), figures (``trajgen.plotting``) and the command line use
    only this interface, never the concrete class.
    """

    bound: ClassVar[str]

    @property
    def status(self) -> ProfileStatus:
        """``ok`` or ``divergent``."""

    @property
    def case(self) -> Case:
        """A, B, C or D."""

    @property
    def s0(self) -> float:
        """Start of the path [m]."""

    @property
    def length_m(self) -> float:
        """Path length L [m] ([rad] for an orientation)."""

    @property
    def v_max(self) -> float:
        """Speed limit [m/s]."""

    @property
    def arc_starts(self) -> tuple[float, ...]:
        """Absolute s at the start of each of the 7 arcs [m]."""

    @property
    def arc_levels(self) -> tuple[float, ...]:
        """The bounded quantity on each arc (u [1/s^2], or jerk [m/s^3])."""

    @property
    def duration_s(self) -> float:
        """Total time [s], ``inf`` when divergent."""

    @property
    def s_f(self) -> float:
        """End of the path [m]."""

    @property
    def v_peak(self) -> float:
        """Largest speed [m/s]."""

    def evaluate(self, s: np.ndarray | float) -> Samples:
        """w, v, a, u at every s; outside [s0, s_f] the end state.

        Parameters
        ----------
        s : np.ndarray or float, [m]

        Returns
        -------
        Samples
        """

    def state_at(self, s: float) -> tuple[float, float, float, float]:
        """(w, v, a, u) at one s, in plain floats (one call per control step).

        Parameters
        ----------
        s : float, [m]

        Returns
        -------
        tuple of 4 float
        """

    def time_at(self, s: np.ndarray | float) -> np.ndarray:
        """t(s) on the profile's clock.

        Parameters
        ----------
        s : np.ndarray or float, [m]

        Returns
        -------
        np.ndarray, [s]
        """

    def s_at_time(self, t: np.ndarray | float) -> np.ndarray:
        """s(t), the inverse of :meth:`time_at`.

        Parameters
        ----------
        t : np.ndarray or float, [s]

        Returns
        -------
        np.ndarray, [m]
        """

    def kinematics_at_time(self, t: np.ndarray | float
                           ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(s, ds/dt, d^2s/dt^2) at times t: the time-based view (eq. 5).

        Parameters
        ----------
        t : np.ndarray or float, [s]

        Returns
        -------
        tuple of 3 np.ndarray, [m], [m/s], [m/s^2]
        """

    def to_dict(self) -> dict[str, Any]:
        """The profile as JSON-ready data (``trajgen.serialise`` encoding).

        Returns
        -------
        dict
        """


class Samples(NamedTuple):
    """The profile at an array of s: arrays of the shape of s."""

    w: np.ndarray
    """w = v^2 [m^2/s^2]"""
    v: np.ndarray
    """speed along the path [m/s]"""
    a: np.ndarray
    """acceleration along the path [m/s^2]"""
    u: np.ndarray
    """u = da/ds [1/s^2]"""


# --------------------------------------------------------------------------- validation

def check_limits(length_m: float, v_max: float, a_max: float, bound: float,
                 bound_name: str = "maximum u = da/ds u_max", bound_unit: str = "1/s^2"
                 ) -> tuple[float, float, float, float]:
    """Validate a path length and three limits; return them as floats.

    Parameters
    ----------
    length_m : float
        Path length L [m], > 0.
    v_max, a_max : float
        Limits on speed [m/s] and acceleration [m/s^2], > 0.
    bound : float
        The third limit (u_max [1/s^2], or j_max [m/s^3] for a jerk-limited profile), > 0.
    bound_name, bound_unit : str
        How the message names the third limit and its unit.

    Returns
    -------
    tuple of 4 float
        (length_m, v_max, a_max, bound).

    Raises
    ------
    LimitError
        Naming the quantity, its value and the rule broken: each must be a finite number
        larger than zero, between :data:`MAGNITUDE_MIN` and :data:`MAGNITUDE_MAX`.

    Examples
    --------
    >>> check_limits(1, 2, 3, 4)
    (1.0, 2.0, 3.0, 4.0)
    """
    values = (
        check_positive("path length L", length_m, "m"),
        check_positive("maximum velocity v_max", v_max, "m/s"),
        check_positive("maximum acceleration a_max", a_max, "m/s^2"),
        check_positive(bound_name, bound, bound_unit),
    )
    lo, hi = MAGNITUDE_MIN, MAGNITUDE_MAX
    if not (lo <= min(values) and max(values) <= hi):
        _out_of_range(values, bound_name, bound_unit)
    return values


MAGNITUDE_MIN, MAGNITUDE_MAX = 1e-100, 1e100
"""The range of a length or a limit that the planner computes in floating point: squares,
products and ratios of the inputs stay normal numbers (far beyond any physical motion)."""


def _out_of_range(values: tuple[float, ...], bound_name: str, bound_unit: str) -> None:
    names = (("path length L", "m"), ("maximum velocity v_max", "m/s"),
             ("maximum acceleration a_max", "m/s^2"), (bound_name, bound_unit))
    for value, (name, unit) in zip(values, names, strict=True):
        if not MAGNITUDE_MIN <= value <= MAGNITUDE_MAX:
            raise LimitError(f"{name} = {value!r} [{unit}] should be between "
                             f"{MAGNITUDE_MIN:g} and {MAGNITUDE_MAX:g} (the range the planner "
                             "computes in floating point; use other units)")


# --------------------------------------------------------------------------- planning

def arc_parameters(length_m: float, w_rise: float, a_max: float, u_max: float
                   ) -> tuple[Case, float, float, float]:
    """The case and the arc lengths (r, h, c) for a rise ``w_rise`` of w (module table).

    Parameters
    ----------
    length_m : float
        L [m], > 0.
    w_rise : float
        W = w_max - w0 [m^2/s^2], >= 0.
    a_max, u_max : float
        Limits [m/s^2], [1/s^2], > 0.

    Returns
    -------
    case, r, h, c

    Examples
    --------
    >>> arc_parameters(10.0, 4.0, 1.0, 1.0)
    (<Case.A: 'A'>, 1.0, 1.0, 4.0)
    """
    length = length_m
    alpha = a_max / u_max
    if u_max * w_rise >= 2.0 * a_max * a_max:  # rho >= 1: a_max is reached on the way to w_max
        if length >= w_rise / a_max + 2.0 * alpha:
            h = max(w_rise / (2.0 * a_max) - alpha, 0.0)
            return Case.A, alpha, h, max(length - 4.0 * alpha - 2.0 * h, 0.0)
        if length >= 4.0 * alpha:
            return Case.C, alpha, 0.5 * (length - 4.0 * alpha), 0.0
        return Case.D, 0.25 * length, 0.0, 0.0
    r = math.sqrt(w_rise / (2.0 * u_max))
    if length >= 4.0 * r:
        return Case.B, r, 0.0, length - 4.0 * r
    return Case.D, 0.25 * length, 0.0, 0.0


def plan_profile(length_m: float, v_max: float, a_max: float, u_max: float, *,
                 s0: float = 0.0, regularisation: Regularisation | None = None) -> Profile:
    """Plan the minimum-time s-domain profile of eq. 4, in any case A-D.

    Parameters
    ----------
    length_m : float
        Path length L = s_f - s0 [m], > 0.
    v_max, a_max, u_max : float
        Limits on speed [m/s], acceleration [m/s^2] and u = da/ds [1/s^2], all > 0.
    s0 : float
        Path length at the start [m].
    regularisation : StartSpeed | Truncation | VelocityBias | None
        How the duration is made finite (``trajgen.regularisation``); ``None`` keeps the pure
        problem, whose duration is infinite (status ``divergent``).

    Returns
    -------
    Profile

    Raises
    ------
    LimitError
        A limit or the length is not a positive finite number, w0 > v_max^2, or delta >= L/2.

    Examples
    --------
    >>> p = plan_profile(10.0, 2.0, 1.0, 1.0, regularisation=StartSpeed(0.01))
    >>> p.case, p.status, [round(x, 3) for x in p.switch_points]
    (<Case.A: 'A'>, <ProfileStatus.OK: 'ok'>, [1.0, 1.995, 2.995, 7.005, 8.005, 9.0])
    >>> plan_profile(10.0, 2.0, 1.0, 1.0).duration_s
    inf
    """
    length, v_max, a_max, u_max = check_limits(length_m, v_max, a_max, u_max)
    s0 = check_finite("path start s0", s0, "m")
    w_max = v_max * v_max
    w0 = 0.0
    bias = 0.0
    delta = 0.0
    if regularisation is not None:
        if isinstance(regularisation, StartSpeed):
            w0 = regularisation.w0
            if w0 > w_max:
                raise LimitError(f"start/stop squared speed w0 = {w0!r} [m^2/s^2] should be at "
                                 f"most w_max = v_max^2 = {w_max!r}")
        elif isinstance(regularisation, Truncation):
            delta = regularisation.delta
            if delta >= 0.5 * length:
                raise LimitError(f"truncation delta = {delta!r} [m] should be smaller than L/2 = "
                                 f"{0.5 * length!r}")
        elif isinstance(regularisation, VelocityBias):
            bias = regularisation.bias
        else:
            raise LimitError(f"regularisation = {regularisation!r} should be a StartSpeed, "
                             "Truncation, VelocityBias or None")

    case, r, h, c = arc_parameters(length, w_max - w0, a_max, u_max)
    a_p = a_max if (case is Case.A or case is Case.C) else u_max * r
    w1 = w0 + a_p * r                     # end of arc 1: w0 + u r^2
    w2 = w1 + 2.0 * a_p * h               # end of arc 2
    w_peak = w_max if (case is Case.A or case is Case.B) else w2 + a_p * r
    s_f = s0 + length
    # w_peak >= every w, |a| <= a_max; and s0 + L must keep L (s0 not too large for it)
    if not (w_peak < _INF and abs(s_f - s0 - length) <= 1e-9 * length):
        raise LimitError(_overflow_message(length, v_max, a_max, u_max, "u_max", s0))
    s1 = s0 + r
    s2 = s1 + h
    s3 = s2 + r
    s6 = s_f - r
    s5 = s6 - h
    s4 = max(s5 - r, s3)
    q_p = math.sqrt(w_peak)

    # Time from each first-half boundary to the midpoint m = s0 + L/2 (the profile is
    # symmetric about m, so the second half mirrors it; see time_at).
    half_cruise = (0.5 * length - (2.0 * r + h)) if c > 0.0 else 0.0
    if bias == 0.0:
        h3 = half_cruise / q_p
        h2 = h3 + _back_time_arc3(a_p, w2, w_peak, u_max)
        h1 = h2 + (2.0 * h / (math.sqrt(w1) + math.sqrt(w2)) if h > 0.0 else 0.0)
        h0 = h1 + _back_time_arc1(0.0, r, w0, u_max)
    else:
        h3 = half_cruise / (q_p + bias)
        h2 = h3 + _bias_back_time_arc3(a_p, w2, w_peak, u_max, bias)
        h1 = h2 + _bias_back_time_arc2(0.0, h, w1, w2, a_p, bias)
        h0 = h1 + _bias_back_time_arc1(0.0, r, u_max, bias)
    if delta > 0.0:
        # Time from s0 + delta to the midpoint, on the arc that holds s0 + delta.
        if delta < r:
            t_mid = h1 + _back_time_arc1(delta, r, w0, u_max)
        elif delta < r + h:
            x = delta - r
            t_mid = h2 + 2.0 * (h - x) / (math.sqrt(w1 + 2.0 * a_p * x) + math.sqrt(w2))
        elif delta < 2.0 * r + h:
            x = delta - r - h
            t_mid = h3 + _back_time_arc3(a_p - u_max * x,
                                         max(w2 + x * (2.0 * a_p - u_max * x), 0.0),
                                         w_peak, u_max)
        else:
            t_mid = (0.5 * length - delta) / q_p
        t0 = -_INF
    else:
        t_mid = h0
        t0 = 0.0
    if t_mid < _INF:
        t1, t2, t3 = t_mid - h1, t_mid - h2, t_mid - h3
        duration = 2.0 * t_mid
        arc_t = (t0, t1, t2, t3, duration - t3, duration - t2, duration - t1, duration - t0)
        if delta > 0.0:  # only the part inside [s0 + delta, s_f - delta] is timed
            c1, c2, c3 = max(t1, 0.0), max(t2, 0.0), max(t3, 0.0)
            arc_times = (c1, c2 - c1, c3 - c2, duration - 2.0 * c3, c3 - c2, c2 - c1, c1)
        else:
            arc_times = (t1, t2 - t1, t3 - t2, duration - 2.0 * t3, t3 - t2, t2 - t1, t1)
        status = ProfileStatus.OK
    else:
        arc_t = (0.0, _INF, _INF, _INF, _INF, _INF, _INF, _INF)
        duration = _INF
        # Only arcs 1 and 7 take forever; the others would take their finite times.
        arc_times = (_INF, h1 - h2, h2 - h3, 2.0 * h3, h2 - h3, h1 - h2, _INF)
        status = ProfileStatus.DIVERGENT

    # Profile(...) would spend half of the 5 us planning budget in the frozen __init__.
    profile = _new_object(Profile)
    profile.__dict__.update(
        status=status, case=case, s0=s0, length_m=length, v_max=v_max, a_max=a_max,
        u_max=u_max, regularisation=regularisation,
        arc_lengths=(r, h, r, s4 - s3, r, h, r),
        arc_starts=(s0, s1, s2, s3, s4, s5, s6),
        arc_levels=(u_max, 0.0, -u_max, 0.0, -u_max, 0.0, u_max),
        arc_w=(w0, w1, w2, w_peak, w_peak, w2, w1),
        arc_a=(0.0, a_p, a_p, 0.0, 0.0, -a_p, -a_p),
        arc_t=arc_t, arc_times=arc_times, a_peak=a_p, w_peak=w_peak, duration_s=duration,
    )
    return profile


_new_object = object.__new__


def _overflow_message(length: float, v_max: float, a_max: float, bound: float,
                      bound_name: str, s0: float) -> str:
    return (f"path length L = {length!r} [m], v_max = {v_max!r} [m/s], a_max = {a_max!r} "
            f"[m/s^2], {bound_name} = {bound!r}, s0 = {s0!r} [m] cannot be planned in "
            "floating point: the peak w = v^2 overflows or s0 + L loses L (use other units "
            "or a smaller s0)")


# --------------------------------------------------------------------------- evaluation in s

def state_at(profile: Profile, s: float) -> tuple[float, float, float, float]:
    """(w, v, a, u) at one s: the scalar path a controller calls once per control step.

    Parameters
    ----------
    profile : Profile
    s : float
        Path length [m]; outside [s0, s_f] the end state is held.

    Returns
    -------
    w [m^2/s^2], v [m/s], a [m/s^2], u [1/s^2]

    Examples
    --------
    >>> p = plan_profile(10.0, 2.0, 1.0, 1.0)
    >>> state_at(p, 0.5)
    (0.25, 0.5, 0.5, 1.0)
    """
    starts = profile.arc_starts
    if s <= starts[0] or s >= starts[0] + profile.length_m:
        w = profile.arc_w[0]
        return w, math.sqrt(w), 0.0, 0.0
    k = bisect_right(starts, s) - 1
    sigma = s - starts[k]
    length_k = profile.arc_lengths[k]
    if sigma > length_k:
        sigma = length_k
    u = profile.arc_levels[k]
    a0 = profile.arc_a[k]
    w = profile.arc_w[k] + sigma * (2.0 * a0 + u * sigma)
    if w < 0.0:
        w = 0.0
    return w, math.sqrt(w), a0 + u * sigma, u


def _tables(profile: Profile) -> tuple[np.ndarray, ...]:
    return (np.array(profile.arc_starts), np.array(profile.arc_lengths),
            np.array(profile.arc_w), np.array(profile.arc_a), np.array(profile.arc_levels))


def evaluate(profile: Profile, s: np.ndarray | float) -> Samples:
    """w, v, a, u at every s of an array, in one vectorised call.

    Parameters
    ----------
    profile : Profile
    s : np.ndarray, any shape, [m]
        Outside [s0, s_f] the end state is held (a = u = 0).

    Returns
    -------
    Samples
        Arrays of the shape of s.

    Examples
    --------
    >>> p = plan_profile(10.0, 2.0, 1.0, 1.0)
    >>> evaluate(p, [0.5, 5.0]).v.tolist()
    [0.5, 2.0]
    """
    s = np.asarray(s, dtype=np.float64)
    shape = s.shape
    s = s.reshape(-1)
    starts, lengths, w_k, a_k, u_k = _tables(profile)
    k = np.searchsorted(starts, s, side="right")
    k -= 1
    np.clip(k, 0, N_ARCS - 1, out=k)
    sigma = s - starts[k]
    np.maximum(sigma, 0.0, out=sigma)
    np.minimum(sigma, lengths[k], out=sigma)
    u = u_k[k]
    a0 = a_k[k]
    a = u * sigma
    w = a + 2.0 * a0
    w *= sigma
    w += w_k[k]
    a += a0
    np.maximum(w, 0.0, out=w)
    outside = (s <= profile.s0) | (s >= profile.s0 + profile.length_m)
    if outside.any():
        u = np.where(outside, 0.0, u)
        a[outside] = 0.0
        w[outside] = profile.arc_w[0]
    return Samples(w=w.reshape(shape), v=np.sqrt(w).reshape(shape), a=a.reshape(shape),
                   u=u.reshape(shape))


# --------------------------------------------------------------------------- time along s
#
# Every time is computed on the first half [s0, m], m = s0 + L/2, as the time *to* m,
# anchored at the arc ends, where w > 0: that keeps the logarithmic divergence at s0
# exact (inf, not a large finite number from rounding). The second half mirrors it.

def _back_time_arc1(sigma, r, w0, u_max):
    """Time from sigma to r on arc 1 (u = +u_max from (w0, 0)); inf at sigma = 0 if w0 = 0."""
    om = math.sqrt(u_max)
    if isinstance(sigma, np.ndarray):
        q_s = np.sqrt(w0 + u_max * sigma * sigma)
        q_r = math.sqrt(w0 + u_max * r * r)
        d = r - sigma
        den = u_max * sigma + om * q_s
        with np.errstate(divide="ignore", invalid="ignore"):
            x = u_max * d * (1.0 + om * (r + sigma) / (q_r + q_s)) / den
            out = np.log1p(x) / om
        return np.where(d > 0.0, np.where(den > 0.0, out, _INF), 0.0)
    d = r - sigma
    if d <= 0.0:
        return 0.0
    q_s = math.sqrt(w0 + u_max * sigma * sigma)
    den = u_max * sigma + om * q_s
    if den <= 0.0:
        return _INF
    q_r = math.sqrt(w0 + u_max * r * r)
    return math.log1p(u_max * d * (1.0 + om * (r + sigma) / (q_r + q_s)) / den) / om


def _back_time_arc3(a, w, w_peak, u_max):
    """Time from the state (w, a) on arc 3 (u = -u_max) to its end (w_peak, 0)."""
    om = math.sqrt(u_max)
    if isinstance(a, np.ndarray):
        return np.arctan2(a, om * np.sqrt(w)) / om
    return math.atan2(a, om * math.sqrt(w)) / om


def _bias_back_time_arc1(sigma, r, u_max, bias):
    """Time from sigma to r on arc 1 from rest under ds/dt = sqrt(w) + b (sqrt(w) = om sigma)."""
    om = math.sqrt(u_max)
    if isinstance(sigma, np.ndarray):
        return np.log1p(u_max * (r - sigma) / (u_max * sigma + bias * om)) / om
    return math.log1p(u_max * (r - sigma) / (u_max * sigma + bias * om)) / om


def _bias_back_time_arc2(sigma, h, w1, w2, a_p, bias):
    """Time from sigma to h on arc 2 (u = 0, a = a_p) under ds/dt = sqrt(w) + b."""
    xp = np if isinstance(sigma, np.ndarray) else math
    d = h - sigma
    w_s = w1 + 2.0 * a_p * sigma
    q_s = xp.sqrt(w_s)
    q_e = math.sqrt(w2)
    base = 2.0 * d / (q_s + q_e)                       # time without bias
    x = (a_p * base) / (q_s + bias)                   # (q_e - q_s) / (q_s + b)
    return base * (1.0 - bias / (q_s + bias) * _log1p_ratio(x))


def _bias_back_time_arc3(a, w, w_peak, u_max, bias):
    """Time from (w, a) on arc 3 (u = -u_max) to its end (w_peak, 0) under ds/dt = sqrt(w) + b.

    With a = R sin(theta), om sqrt(w) = R cos(theta), R = om sqrt(w_peak):
    dt = cos(theta) d(theta) / (om (cos(theta) + c)), c = b / sqrt(w_peak).
    """
    xp = np if isinstance(a, np.ndarray) else math
    om = math.sqrt(u_max)
    theta = xp.atan2(a, om * xp.sqrt(w)) if xp is math else np.arctan2(a, om * np.sqrt(w))
    c = bias / math.sqrt(w_peak)
    k = (1.0 - c) / (1.0 + c)
    x = xp.tan(0.5 * theta)
    j = 2.0 / (1.0 + c) * x * _atanh_ratio(k * x * x)
    return (theta - c * j) / om


def _log1p_ratio(x):
    """log1p(x) / x, 1 at x = 0."""
    if isinstance(x, np.ndarray):
        small = np.abs(x) < 1e-8
        with np.errstate(divide="ignore", invalid="ignore"):
            out = np.log1p(x) / np.where(small, 1.0, x)
        return np.where(small, 1.0 - 0.5 * x, out)
    return 1.0 - 0.5 * x if abs(x) < 1e-8 else math.log1p(x) / x


def _atanh_ratio(y):
    """atanh(sqrt(y))/sqrt(y) for y > 0, atan(sqrt(-y))/sqrt(-y) for y < 0, 1 at 0 (y < 1)."""
    if isinstance(y, np.ndarray):
        small = np.abs(y) < 1e-6
        with np.errstate(divide="ignore", invalid="ignore"):
            root = np.sqrt(np.abs(np.where(small, 1.0, y)))
            out = np.where(y > 0.0, np.arctanh(root), np.arctan(root)) / root
        return np.where(small, 1.0 + y / 3.0 + y * y / 5.0, out)
    if abs(y) < 1e-6:
        return 1.0 + y / 3.0 + y * y / 5.0
    scalar_root = math.sqrt(abs(y))
    return (math.atanh(scalar_root) if y > 0.0 else math.atan(scalar_root)) / scalar_root


def _time_to_mid(sigma, r, h, half, w0, w1, w2, w_peak, a_p, u_max, hs, bias):
    """Time from sigma = s - s0 (array, 0 <= sigma <= L/2) to the midpoint, first half."""
    _, h1, h2, h3 = hs
    q_p = math.sqrt(w_peak)
    out = np.empty_like(sigma)
    on1 = sigma < r
    on2 = ~on1 & (sigma < r + h)
    on3 = ~(on1 | on2) & (sigma < 2.0 * r + h)
    on4 = ~(on1 | on2 | on3)
    x = sigma[on1]
    out[on1] = h1 + (_bias_back_time_arc1(x, r, u_max, bias) if bias
                     else _back_time_arc1(x, r, w0, u_max))
    x = sigma[on2] - r
    out[on2] = h2 + (_bias_back_time_arc2(x, h, w1, w2, a_p, bias) if bias
                     else 2.0 * (h - x) / (np.sqrt(w1 + 2.0 * a_p * x) + math.sqrt(w2)))
    x = sigma[on3] - (r + h)
    a = a_p - u_max * x
    w = np.maximum(w2 + x * (2.0 * a_p - u_max * x), 0.0)
    out[on3] = h3 + (_bias_back_time_arc3(a, w, w_peak, u_max, bias) if bias
                     else _back_time_arc3(a, w, w_peak, u_max))
    out[on4] = (half - sigma[on4]) / (q_p + bias)
    return out


class _Half(NamedTuple):
    """What the timing functions need: the first half of the profile and its clock."""

    r: float
    h: float
    half: float
    w0: float
    w1: float
    w2: float
    w_peak: float
    a_p: float
    u_max: float
    hs: tuple[float, float, float, float]   # time from s0, s1, s2, s3 to the midpoint
    bias: float
    t_mid: float                            # time at the midpoint on the profile's clock


def _half_of(profile: Profile) -> _Half:
    reg = profile.regularisation
    bias = reg.bias if isinstance(reg, VelocityBias) else 0.0
    r, h = profile.arc_lengths[0], profile.arc_lengths[1]
    half = 0.5 * profile.length_m
    w_peak = profile.w_peak
    t = profile.arc_t
    q_p = math.sqrt(w_peak)
    h3 = (half - 2.0 * r - h) / (q_p + bias) if profile.arc_lengths[3] > 0.0 else 0.0
    t_mid = t[3] + h3
    hs = (t_mid - t[0], t_mid - t[1], t_mid - t[2], h3)
    return _Half(r, h, half, profile.arc_w[0], profile.arc_w[1], profile.arc_w[2], w_peak,
                 profile.a_peak, profile.u_max, hs, bias, t_mid)


def time_at(profile: Profile, s: np.ndarray | float) -> np.ndarray:
    """t(s): the time at which the profile passes s, in closed form.

    Parameters
    ----------
    profile : Profile
    s : np.ndarray or float, [m]

    Returns
    -------
    np.ndarray, the shape of s, [s]
        On the profile's clock: 0 at s0 (at s0 + delta for a truncation, which puts s0 at
        -inf and s_f at +inf). ``inf`` for every s > s0 when the status is ``divergent``.

    Examples
    --------
    >>> p = plan_profile(10.0, 2.0, 1.0, 1.0, regularisation=StartSpeed(0.01))
    >>> float(time_at(p, p.s_f)) == p.duration_s
    True
    """
    s = np.asarray(s, dtype=np.float64)
    if profile.status is ProfileStatus.DIVERGENT:
        return np.where(s <= profile.s0, 0.0, _INF)
    half = _half_of(profile)
    sigma = np.clip(s - profile.s0, 0.0, profile.length_m)
    second = sigma > half.half
    mirrored = np.where(second, profile.length_m - sigma, sigma)
    to_mid = _time_to_mid(mirrored.ravel(), *half[:-1]).reshape(mirrored.shape)
    t = np.where(second, half.t_mid + to_mid, half.t_mid - to_mid)
    if isinstance(profile.regularisation, Truncation):
        return t
    t = np.where(s <= profile.s0, 0.0, t)
    return np.where(s >= profile.s_f, profile.duration_s, t)


def _sigma_from_time_to_mid(tau: np.ndarray, half: _Half) -> np.ndarray:
    """Invert the first half: sigma = s - s0 from the time tau >= 0 left to the midpoint."""
    r, h, hs, a_p, u_max = half.r, half.h, half.hs, half.a_p, half.u_max
    om = math.sqrt(u_max)
    q_p = math.sqrt(half.w_peak)
    out = np.empty_like(tau)
    on4 = tau <= hs[3]
    on3 = ~on4 & (tau <= hs[2])
    on2 = ~(on4 | on3) & (tau <= hs[1])
    on1 = ~(on4 | on3 | on2)
    out[on4] = half.half - q_p * tau[on4]
    x = om * (tau[on3] - hs[3])
    out[on3] = 2.0 * r + h - (q_p / om) * np.sin(np.minimum(x, 0.5 * np.pi))
    x = tau[on2] - hs[2]
    q2 = math.sqrt(half.w2)
    out[on2] = r + h - x * (q2 - 0.5 * a_p * x)
    # Arc 1 backwards from its end (q1, a_p): s - s0 = r + (A e^-x - B e^x)/2 - a_p/u_max,
    # with B = w0 / (om q1 + a_p) exact, so that w0 = 0 gives r e^-x without cancellation.
    x = om * (tau[on1] - hs[1])
    q1 = math.sqrt(half.w1)
    big_a = q1 / om + a_p / u_max
    big_b = half.w0 / (om * q1 + a_p) if (om * q1 + a_p) > 0.0 else 0.0
    with np.errstate(over="ignore", invalid="ignore"):
        sig1 = r + 0.5 * (big_a * np.exp(-x) - big_b * np.exp(x)) - a_p / u_max
    out[on1] = np.where(np.isfinite(sig1), sig1, 0.0)
    return np.clip(out, 0.0, half.half)


def _sigma_from_time_to_mid_bias(tau: np.ndarray, half: _Half) -> np.ndarray:
    """The same under a velocity bias, by safeguarded Newton steps on the closed-form t(s)."""
    args = half[:-1]
    knots = np.array([0.0, half.r, half.r + half.h, 2.0 * half.r + half.h, half.half])
    knot_t = np.array([*half.hs, 0.0])
    k = np.clip(np.searchsorted(-knot_t, -tau, side="left") - 1, 0, 3)
    lo, hi = knots[k], knots[k + 1]
    frac = np.where(knot_t[k] > knot_t[k + 1],
                    (knot_t[k] - tau) / np.where(knot_t[k] > knot_t[k + 1],
                                                 knot_t[k] - knot_t[k + 1], 1.0), 0.0)
    sigma = lo + np.clip(frac, 0.0, 1.0) * (hi - lo)
    tol = 4e-16 * half.half
    for _ in range(100):
        f = _time_to_mid(sigma, *args) - tau          # decreasing in sigma
        lo = np.where(f > 0.0, sigma, lo)
        hi = np.where(f <= 0.0, sigma, hi)
        q = np.sqrt(np.maximum(_first_half_w(sigma, half), 0.0))
        step = f * (q + half.bias)                    # f / (-dt/ds)
        new = sigma + step
        bad = (new <= lo) | (new >= hi) | ~np.isfinite(new)
        new = np.where(bad, 0.5 * (lo + hi), new)
        converged = np.all(np.abs(new - sigma) <= tol)
        sigma = new
        if converged:
            break
    return sigma


def _first_half_w(sigma: np.ndarray, half: _Half) -> np.ndarray:
    """w at sigma = s - s0 on the first half (arcs 1-3 and the half cruise)."""
    r, h, a_p, u = half.r, half.h, half.a_p, half.u_max
    x3 = sigma - (r + h)
    return np.where(
        sigma < r, half.w0 + u * sigma * sigma,
        np.where(sigma < r + h, half.w1 + 2.0 * a_p * (sigma - r),
                 np.where(sigma < 2.0 * r + h, half.w2 + x3 * (2.0 * a_p - u * x3),
                          half.w_peak)))


def s_at_time(profile: Profile, t: np.ndarray | float) -> np.ndarray:
    """s(t): the inverse of :func:`time_at`, in closed form (Newton steps under a bias).

    Parameters
    ----------
    profile : Profile
    t : np.ndarray or float, [s]
        On the profile's clock; before the start (after the end) the result is s0 (s_f).

    Returns
    -------
    np.ndarray, the shape of t, [m]
        ``s0`` everywhere when the status is ``divergent``: the pure motion never starts.

    Examples
    --------
    >>> p = plan_profile(10.0, 2.0, 1.0, 1.0, regularisation=StartSpeed(0.01))
    >>> round(float(s_at_time(p, p.duration_s / 2)), 12)
    5.0
    """
    t = np.asarray(t, dtype=np.float64)
    if profile.status is ProfileStatus.DIVERGENT:
        return np.full_like(t, profile.s0)
    half = _half_of(profile)
    second = t > half.t_mid
    tau = np.where(second, t - half.t_mid, half.t_mid - t).ravel()
    if half.bias:
        sigma = _sigma_from_time_to_mid_bias(tau, half)
    else:
        sigma = _sigma_from_time_to_mid(tau, half)
    sigma = sigma.reshape(t.shape)
    return profile.s0 + np.where(second, profile.length_m - sigma, sigma)


def kinematics_at_time(profile: Profile, t: np.ndarray | float
                       ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(s, ds/dt, d^2s/dt^2) at times t: the time-based view of the profile (eq. 5).

    Parameters
    ----------
    profile : Profile
    t : np.ndarray or float, [s]
        On the profile's clock.

    Returns
    -------
    s, ds/dt, d^2s/dt^2 : np.ndarray, the shape of t, [m], [m/s], [m/s^2]

    Without a bias, ds/dt = sqrt(w(s)) and d^2s/dt^2 = a(s). Under a velocity bias,
    ds/dt = sqrt(w) + b and d^2s/dt^2 = (a / sqrt(w)) (sqrt(w) + b), where a / sqrt(w) is
    +-sqrt(u_max) at rest.

    Examples
    --------
    >>> p = plan_profile(10.0, 2.0, 1.0, 1.0, regularisation=StartSpeed(0.01))
    >>> s, v, a = kinematics_at_time(p, p.duration_s / 2)
    >>> round(float(v), 12), round(float(a), 12)
    (2.0, 0.0)
    """
    s = s_at_time(profile, t)
    samples = evaluate(profile, s)
    reg = profile.regularisation
    if not isinstance(reg, VelocityBias):
        return s, samples.v, samples.a
    q = samples.v
    om = math.sqrt(profile.u_max)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(q > 0.0, samples.a / q, np.where(s - profile.s0 < 0.5 * profile.length_m,
                                                          om, -om))
    ratio = np.where((s <= profile.s0) | (s >= profile.s_f), 0.0, ratio)
    return s, q + reg.bias, ratio * (q + reg.bias)


# --------------------------------------------------------------------------- speed slope

def speed_slope(profile: Profile, s: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
    """v_d(s) = sqrt(w(s)) and its slope v_d'(s) = a(s) / v_d(s) [1/s].

    The stability analysis of eq. 6 needs it: the tracking error decays where
    k_v + v_d'(s) > 0, and max(-v_d') = sqrt(u_max) (on the final arc). Where v_d = 0 at the
    ends of an unregularised profile, the slope is the one-sided limit, +sqrt(u_max) at s0
    and -sqrt(u_max) at s_f (w = u_max (s - s0)^2 there); outside the path it is 0.

    Parameters
    ----------
    profile : Profile
    s : np.ndarray or float, [m]

    Returns
    -------
    v_d : np.ndarray, the shape of s, [m/s]
    dv_d_ds : np.ndarray, the shape of s, [1/s]

    Examples
    --------
    >>> p = plan_profile(1.0, 0.5, 1.0, 20.0)
    >>> round(float(speed_slope(p, 0.99)[1]), 4), round(-(20.0 ** 0.5), 4)
    (-4.4721, -4.4721)
    """
    samples = evaluate(profile, s)
    v, a = samples.v, samples.a
    s_arr = np.asarray(s, dtype=np.float64)
    root = math.sqrt(profile.u_max)
    with np.errstate(divide="ignore", invalid="ignore"):
        slope = np.where(v > 0.0, a / np.where(v > 0.0, v, 1.0), 0.0)
    slope = np.where((v == 0.0) & (s_arr == profile.s0), root, slope)
    slope = np.where((v == 0.0) & (s_arr == profile.s_f), -root, slope)
    return v, slope
