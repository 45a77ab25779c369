"""The jerk-limited bound |u| <= j_max / sqrt(w): the s-domain image of a constant jerk limit.

Since jerk = da/dt = (da/ds)(ds/dt) = u v (``trajgen.derivation.jerk_identity``), a
constant bound |jerk| <= j_max is |u| <= j_max / sqrt(w) in the s-domain. Unlike the
constant bound of eq. 4, it grows without limit at rest, which is what lets the motion
leave s0: near rest w ~ (s - s0)^(4/3) and the time (6 (s - s0) / j_max)^(1/3) is finite
(``trajgen.derivation.jerk_bound_start``). Its minimum-time profile is therefore the
time-domain jerk-limited time-optimal rest-to-rest motion (the one Ruckig computes), with
the same seven arcs as eq. 4, now of constant jerk [+j | 0 | -j | 0 | -j | 0 | +j] and
durations [T1, T2, T1, T4, T1, T2, T1]:

- A (a_max and v_max reached): j v_max >= a_max^2 and L >= v_max (a_max/j + v_max/a_max);
- B (v_max reached, a_max not): j v_max < a_max^2 and L >= 2 v_max sqrt(v_max/j);
- C (a_max reached, v_max not): j v_max >= a_max^2 and 2 a_max^3/j^2 <= L < v_max (a_max/j
  + v_max/a_max);
- D (neither): T1 = (L / (2 j))^(1/3).

With j_max = u_max v_max the two bounds agree at full speed, which is how the benchmark
compares the planners.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from trajgen.errors import LimitError
from trajgen.profile import Case, ProfileStatus, Samples, _overflow_message, check_limits
from trajgen.serialise import json_number, json_numbers
from trajgen.validation import check_finite

_INF = math.inf


@dataclass(frozen=True)
class JerkProfile:
    """A jerk-limited rest-to-rest profile, shaped like :class:`trajgen.profile.Profile`.

    Attributes
    ----------
    status : ProfileStatus
        Always ``ok``: the duration is finite without regularisation.
    case : Case
    s0, length_m : float
        [m]
    v_max, a_max, j_max : float
        [m/s], [m/s^2], [m/s^3].
    arc_lengths : tuple of 7 float
        Path length of each arc [m].
    arc_starts : tuple of 7 float
        Absolute s at the start of each arc [m].
    arc_levels : tuple of 7 float
        Jerk on each arc [m/s^3] (u = jerk / v in the s-domain).
    arc_v, arc_a : tuple of 7 float
        Speed [m/s] and acceleration [m/s^2] at the start of each arc.
    arc_t : tuple of 8 float
        Time at each arc boundary [s].
    arc_times : tuple of 7 float
        Duration of each arc [s]: (T1, T2, T1, T4, T1, T2, T1).
    a_peak, w_peak, duration_s : float
        [m/s^2], [m^2/s^2], [s].
    """

    status: ProfileStatus
    case: Case
    s0: float
    length_m: float
    v_max: float
    a_max: float
    j_max: float
    arc_lengths: tuple[float, ...]
    arc_starts: tuple[float, ...]
    arc_levels: tuple[float, ...]
    arc_v: tuple[float, ...]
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
        return tuple(x - self.s0 for x in self.arc_starts[1:])

    @property
    def v_peak(self) -> float:
        """Largest speed [m/s]."""
        return math.sqrt(self.w_peak)

    bound: ClassVar[str] = "jerk"
    """Which bound shapes the profile: ``"jerk"`` (|u| <= j_max / sqrt(w))."""

    # The common interface of every profile (trajgen.profile.PathProfile).

    def evaluate(self, s: np.ndarray | float) -> Samples:
        """w, v, a, u at every s: :func:`jerk_evaluate`.

        Parameters
        ----------
        s : np.ndarray or float, [m]

        Returns
        -------
        Samples
        """
        return jerk_evaluate(self, s)

    def state_at(self, s: float) -> tuple[float, float, float, float]:
        """(w, v, a, u) at one s: :func:`jerk_state_at`.

        Parameters
        ----------
        s : float, [m]

        Returns
        -------
        tuple of 4 float
        """
        return jerk_state_at(self, s)

    def time_at(self, s: np.ndarray | float) -> np.ndarray:
        """t(s) [s]: :func:`jerk_time_at`.

        Parameters
        ----------
        s : np.ndarray or float, [m]

        Returns
        -------
        np.ndarray
        """
        return jerk_time_at(self, s)

    def s_at_time(self, t: np.ndarray | float) -> np.ndarray:
        """s(t) [m]: :func:`jerk_s_at_time`.

        Parameters
        ----------
        t : np.ndarray or float, [s]

        Returns
        -------
        np.ndarray
        """
        return jerk_s_at_time(self, t)

    def kinematics_at_time(self, t: np.ndarray | float
                           ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(s, v, a) at times t: :func:`jerk_kinematics_at_time`.

        Parameters
        ----------
        t : np.ndarray or float, [s]

        Returns
        -------
        tuple of 3 np.ndarray
        """
        return jerk_kinematics_at_time(self, t)

    def to_dict(self) -> dict[str, Any]:
        """The profile as JSON-ready data (``eventplan profile --j-max ... --json``).

        Returns
        -------
        dict
            The keys of ``trajgen.profile.Profile.to_dict``; ``limits`` has ``j_max``.

        Examples
        --------
        >>> plan_jerk_limited(10.0, 2.0, 1.0, 1.0).to_dict()["duration_s"]
        8.0
        """
        return {
            "bound": self.bound,
            "status": str(self.status),
            "case": str(self.case),
            "s0": json_number(self.s0),
            "length_m": json_number(self.length_m),
            "limits": {"v_max": json_number(self.v_max), "a_max": json_number(self.a_max),
                       "j_max": json_number(self.j_max)},
            "regularisation": None,
            "switch_points": json_numbers(self.switch_points),
            "arc_lengths": json_numbers(self.arc_lengths),
            "arc_levels": json_numbers(self.arc_levels),
            "arc_start_w": json_numbers(v * v for v in self.arc_v),
            "arc_start_a": json_numbers(self.arc_a),
            "arc_start_t": json_numbers(self.arc_t[:-1]),
            "arc_times": json_numbers(self.arc_times),
            "duration_s": json_number(self.duration_s),
            "a_peak": json_number(self.a_peak),
            "w_peak": json_number(self.w_peak),
            "v_peak": json_number(self.v_peak),
        }


def arc_durations(length_m: float, v_max: float, a_max: float, j_max: float
                  ) -> tuple[Case, float, float, float]:
    """The case and (T1, T2, T4) of the time-optimal rest-to-rest jerk-limited motion.

    Parameters
    ----------
    length_m : float
        L [m], > 0.
    v_max, a_max, j_max : float
        Limits [m/s], [m/s^2], [m/s^3], > 0.

    Returns
    -------
    case : Case
    t1, t2, t4 : float
        Durations of the jerk ramps, the acceleration plateau and the cruise [s].

    Examples
    --------
    >>> arc_durations(10.0, 2.0, 1.0, 1.0)
    (<Case.A: 'A'>, 1.0, 1.0, 2.0)
    """
    length = length_m
    if j_max * v_max >= a_max * a_max:
        t1 = a_max / j_max
        l_a = v_max * (t1 + v_max / a_max)
        if length >= l_a:
            return Case.A, t1, v_max / a_max - t1, (length - l_a) / v_max
        if length >= 2.0 * a_max * t1 * t1:
            # v_p^2 / a + v_p t1 - L = 0, the root written without cancellation.
            v_p = 2.0 * length / (t1 + math.sqrt(t1 * t1 + 4.0 * length / a_max))
            return Case.C, t1, max(v_p / a_max - t1, 0.0), 0.0
    else:
        t1 = math.sqrt(v_max / j_max)
        l_b = 2.0 * v_max * t1
        if length >= l_b:
            return Case.B, t1, 0.0, (length - l_b) / v_max
    return Case.D, (0.5 * length / j_max) ** (1.0 / 3.0), 0.0, 0.0


def plan_jerk_limited(length_m: float, v_max: float, a_max: float, j_max: float, *,
                      s0: float = 0.0) -> JerkProfile:
    """Plan the minimum-time profile under |u| <= j_max / sqrt(w), |a| <= a_max, w <= v_max^2.

    Parameters
    ----------
    length_m : float
        L [m], > 0.
    v_max, a_max, j_max : float
        Limits [m/s], [m/s^2], [m/s^3], > 0.
    s0 : float
        Start of the path [m].

    Returns
    -------
    JerkProfile

    Raises
    ------
    LimitError
        A limit or the length is not a positive finite number.

    Examples
    --------
    >>> p = plan_jerk_limited(10.0, 2.0, 1.0, 1.0)
    >>> p.case, p.duration_s, p.switch_points[:3]
    (<Case.A: 'A'>, 8.0, (0.16666666666666666, 1.1666666666666665, 3.0))
    """
    length, v_max, a_max, j_max = check_limits(length_m, v_max, a_max, j_max,
                                               "maximum jerk j_max", "m/s^3")
    s0 = check_finite("path start s0", s0, "m")
    case, t1, t2, t4 = arc_durations(length, v_max, a_max, j_max)
    j = j_max
    a_p = j * t1
    # First half from rest; the second half mirrors it (exact end state).
    s1, v1 = j * t1 ** 3 / 6.0, 0.5 * j * t1 * t1
    s2, v2 = s1 + v1 * t2 + 0.5 * a_p * t2 * t2, v1 + a_p * t2
    v_p = v2 + a_p * t1 - 0.5 * j * t1 * t1
    s3 = s2 + v2 * t1 + 0.5 * a_p * t1 * t1 - j * t1 ** 3 / 6.0
    if case is Case.A or case is Case.B:
        v_p = v_max
    s_f = s0 + length
    duration = 4.0 * t1 + 2.0 * t2 + t4
    if not (v_p * v_p < _INF and abs(s_f - s0 - length) <= 1e-9 * length and duration < _INF):
        raise LimitError(_overflow_message(length, v_max, a_max, j_max, "j_max", s0))
    starts = (s0, s0 + s1, s0 + s2, s0 + s3, max(s_f - s3, s0 + s3), s_f - s2, s_f - s1)
    times = (t1, t2, t1, t4, t1, t2, t1)
    b = (0.0, t1, t1 + t2, 2.0 * t1 + t2)
    arc_t = (*b, duration - b[3], duration - b[2], duration - b[1], duration)
    return JerkProfile(
        status=ProfileStatus.OK, case=case, s0=s0, length_m=length, v_max=v_max, a_max=a_max,
        j_max=j_max,
        arc_lengths=tuple(starts[k + 1] - starts[k] for k in range(6)) + (s_f - starts[6],),
        arc_starts=starts, arc_levels=(j, 0.0, -j, 0.0, -j, 0.0, j),
        arc_v=(0.0, v1, v2, v_p, v_p, v2, v1), arc_a=(0.0, a_p, a_p, 0.0, 0.0, -a_p, -a_p),
        arc_t=arc_t, arc_times=times, a_peak=a_p, w_peak=v_p * v_p, duration_s=duration,
    )


# ----------------------------------------------------------------------------- evaluation
#
# As in trajgen.profile: the first half is solved, the second mirrors it.

def _first_half_time(profile: JerkProfile, sigma: np.ndarray) -> np.ndarray:
    """t at sigma = s - s0, 0 <= sigma <= L/2."""
    t1, t2 = profile.arc_times[0], profile.arc_times[1]
    j, a_p = profile.j_max, profile.a_peak
    b1, b2, b3 = (x - profile.s0 for x in profile.arc_starts[1:4])
    v1, v_p = profile.arc_v[1], profile.arc_v[3]
    out = np.empty_like(sigma)
    on1 = sigma < b1
    on2 = ~on1 & (sigma < b2)
    on3 = ~(on1 | on2) & (sigma < b3)
    on4 = ~(on1 | on2 | on3)
    out[on1] = np.cbrt(6.0 * sigma[on1] / j)
    x = sigma[on2] - b1
    out[on2] = t1 + 2.0 * x / (v1 + np.sqrt(v1 * v1 + 2.0 * a_p * x))
    # Arc 3 backwards from its end (v_p, a = 0): distance left d = v_p tau - j tau^3 / 6.
    d = b3 - sigma[on3]
    tau = _small_root(d, v_p, j)
    out[on3] = 2.0 * t1 + t2 - tau
    out[on4] = 2.0 * t1 + t2 + (sigma[on4] - b3) / v_p
    return out


def _small_root(d: np.ndarray, v_p: float, j: float) -> np.ndarray:
    """Smallest root tau >= 0 of j tau^3 / 6 - v_p tau + d = 0 (trigonometric form + Newton)."""
    p = -6.0 * v_p / j
    q = 6.0 * d / j
    m = 2.0 * math.sqrt(-p / 3.0)
    arg = np.clip(1.5 * q / p * math.sqrt(-3.0 / p), -1.0, 1.0)
    tau = m * np.cos(np.arccos(arg) / 3.0 - 2.0 * math.pi / 3.0)
    for _ in range(2):
        f = tau * (tau * tau + p) + q
        fp = 3.0 * tau * tau + p
        tau = np.where(fp < 0.0, tau - f / np.where(fp < 0.0, fp, -1.0), tau)
    return np.maximum(tau, 0.0)


def _first_half_state(profile: JerkProfile, t: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(sigma, v, a, jerk) at t in [0, duration / 2] by the constant-jerk polynomials."""
    k = np.clip(np.searchsorted(np.array(profile.arc_t[:4]), t, side="right") - 1, 0, 3)
    tau = t - np.array(profile.arc_t)[k]
    s_k = np.array(profile.arc_starts)[k] - profile.s0
    v_k, a_k = np.array(profile.arc_v)[k], np.array(profile.arc_a)[k]
    j_k = np.array(profile.arc_levels)[k]
    sigma = s_k + tau * (v_k + tau * (0.5 * a_k + tau * j_k / 6.0))
    v = v_k + tau * (a_k + 0.5 * j_k * tau)
    a = a_k + j_k * tau
    return np.minimum(sigma, 0.5 * profile.length_m), v, a, j_k


def jerk_time_at(profile: JerkProfile, s: np.ndarray | float) -> np.ndarray:
    """t(s) [s] of a jerk-limited profile: 0 at s0, ``duration_s`` at s_f.

    Parameters
    ----------
    profile : JerkProfile
    s : np.ndarray or float, [m]

    Returns
    -------
    np.ndarray, the shape of s, [s]

    Examples
    --------
    >>> p = plan_jerk_limited(10.0, 2.0, 1.0, 1.0)
    >>> float(jerk_time_at(p, 5.0))
    4.0
    """
    s = np.asarray(s, dtype=np.float64)
    sigma = np.clip(s - profile.s0, 0.0, profile.length_m)
    second = sigma > 0.5 * profile.length_m
    mirrored = np.where(second, profile.length_m - sigma, sigma)
    t = _first_half_time(profile, mirrored.ravel()).reshape(s.shape)
    return np.where(second, profile.duration_s - t, t)


def jerk_s_at_time(profile: JerkProfile, t: np.ndarray | float) -> np.ndarray:
    """s(t) [m]: the constant-jerk polynomials, s0 before the start and s_f after the end.

    Parameters
    ----------
    profile : JerkProfile
    t : np.ndarray or float, [s]

    Returns
    -------
    np.ndarray, the shape of t, [m]

    Examples
    --------
    >>> p = plan_jerk_limited(10.0, 2.0, 1.0, 1.0)
    >>> float(jerk_s_at_time(p, 1.0))
    0.16666666666666666
    """
    return jerk_kinematics_at_time(profile, t)[0]


def jerk_kinematics_at_time(profile: JerkProfile, t: np.ndarray | float
                            ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(s, v, a) at times t: the time-based view (eq. 5) of a jerk-limited profile.

    Parameters
    ----------
    profile : JerkProfile
    t : np.ndarray or float, [s]

    Returns
    -------
    s, v, a : np.ndarray, the shape of t, [m], [m/s], [m/s^2]

    Examples
    --------
    >>> p = plan_jerk_limited(10.0, 2.0, 1.0, 1.0)
    >>> [float(x) for x in jerk_kinematics_at_time(p, 4.0)]
    [5.0, 2.0, 0.0]
    """
    t = np.asarray(t, dtype=np.float64)
    tc = np.clip(t, 0.0, profile.duration_s)
    second = tc > 0.5 * profile.duration_s
    mirrored = np.where(second, profile.duration_s - tc, tc).ravel()
    sigma, v, a, _ = _first_half_state(profile, mirrored)
    shape = t.shape
    sigma, v, a = sigma.reshape(shape), v.reshape(shape), a.reshape(shape)
    s = profile.s0 + np.where(second, profile.length_m - sigma, sigma)
    return s, v, np.where(second, -a, a)


def jerk_evaluate(profile: JerkProfile, s: np.ndarray | float) -> Samples:
    """w, v, a and u = jerk / v at an array of s; outside (s0, s_f) the rest state (u = 0).

    Parameters
    ----------
    profile : JerkProfile
    s : np.ndarray or float, [m]

    Returns
    -------
    Samples
        Arrays of the shape of s.

    Examples
    --------
    >>> p = plan_jerk_limited(10.0, 2.0, 1.0, 1.0)
    >>> x = jerk_evaluate(p, [0.5, 5.0])
    >>> x.v.round(6).tolist(), x.a.round(6).tolist()
    ([0.957427, 2.0], [1.0, 0.0])
    """
    s = np.asarray(s, dtype=np.float64)
    t = jerk_time_at(profile, s)
    _, v, a = jerk_kinematics_at_time(profile, t)
    v = np.maximum(v, 0.0)
    k = np.clip(np.searchsorted(np.array(profile.arc_starts), s, side="right") - 1, 0, 6)
    jerk = np.array(profile.arc_levels)[k]
    inside = (s > profile.s0) & (s < profile.s_f)
    with np.errstate(divide="ignore", invalid="ignore"):
        u = np.where(inside, jerk / v, 0.0)
    return Samples(w=v * v, v=v, a=np.where(inside, a, 0.0), u=u)


def jerk_state_at(profile: JerkProfile, s: float) -> tuple[float, float, float, float]:
    """(w, v, a, u) at one s, for a controller.

    Parameters
    ----------
    profile : JerkProfile
    s : float, [m]

    Returns
    -------
    w [m^2/s^2], v [m/s], a [m/s^2], u [1/s^2]

    Examples
    --------
    >>> p = plan_jerk_limited(10.0, 2.0, 1.0, 1.0)
    >>> jerk_state_at(p, 5.0)
    (4.0, 2.0, 0.0, 0.0)
    """
    if s <= profile.s0 or s >= profile.s_f:
        return 0.0, 0.0, 0.0, 0.0
    x = jerk_evaluate(profile, np.array([s]))
    return float(x.w[0]), float(x.v[0]), float(x.a[0]), float(x.u[0])
