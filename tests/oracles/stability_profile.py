"""Test oracle: an independent s-domain profile of SPEC §2.2 (eq. 4), for cross-checks only.

It was the stability analysis' own planner; the product now uses ``trajgen.profile`` alone,
and this re-implementation (built by accumulating the arcs from rest, where trajgen solves
the switching points in closed form from both ends) is kept here so that
``tests/trajgen/test_profile_oracle.py`` can cross-check the two. The profile is
``u = da/ds`` in ``[+u_m | 0 | -u_m | 0 | -u_m | 0 | +u_m]`` on arcs of lengths
``[r, h, r, c, r, h, r]`` (ramp ``r``, acceleration plateau ``h``, cruise ``c``), with the four
cases

- ``"A"``: both ``a_m`` and ``w_m = v_m**2`` reached (``h > 0``, ``c > 0``; eq. 4's table);
- ``"B"``: ``w_m`` reached, ``a_m`` not (``h = 0``);
- ``"C"``: ``a_m`` reached, ``w_m`` not (``c = 0``);
- ``"D"``: neither (``h = c = 0``).
"""

from __future__ import annotations

import math
from bisect import bisect_right
from dataclasses import dataclass

import numpy as np


class InvalidParameterError(ValueError):
    """A limit or the length is not positive and finite."""


def check_positive(name: str, value: float, unit: str = "") -> float:
    """``value`` as a float, or raise unless it is finite and > 0."""
    number = float(value)
    if not (number > 0.0 and math.isfinite(number)):
        raise InvalidParameterError(f"{name} {value!r} {unit} should be finite and > 0")
    return number

__all__ = ["Profile", "evaluate", "evaluate_scalar", "plan_profile", "speed_slope"]

_U_SIGNS = (1.0, 0.0, -1.0, 0.0, -1.0, 0.0, 1.0)


@dataclass(frozen=True)
class Profile:
    """A planned s-domain profile: case, arcs and the state at the start of each arc.

    Attributes
    ----------
    status : str
        ``"planned"``.
    case : str
        ``"A"``, ``"B"``, ``"C"`` or ``"D"`` (module docstring).
    length_m : float
        Path length ``s_f - s_0`` [m]; ``s`` is measured from ``s_0 = 0``.
    v_max, a_max, u_max : float
        Limits [m/s, m/s², 1/s²].
    arc_lengths : tuple of float
        ``(r, h, r, c, r, h, r)`` [m].
    arc_starts : tuple of float
        ``s`` at the start of each arc [m], shape (7,).
    arc_u : tuple of float
        ``u = da/ds`` on each arc [1/s²].
    arc_a0, arc_w0 : tuple of float
        ``a`` [m/s²] and ``w`` [m²/s²] at the start of each arc.
    """

    status: str
    case: str
    length_m: float
    v_max: float
    a_max: float
    u_max: float
    arc_lengths: tuple[float, ...]
    arc_starts: tuple[float, ...]
    arc_u: tuple[float, ...]
    arc_a0: tuple[float, ...]
    arc_w0: tuple[float, ...]

    @property
    def peak_acceleration(self) -> float:
        """Largest ``|a|`` on the profile [m/s²]."""
        return self.arc_lengths[0] * self.u_max

    @property
    def peak_speed(self) -> float:
        """Largest ``v = sqrt(w)`` on the profile [m/s]."""
        return math.sqrt(max(self.arc_w0[3], 0.0))


def plan_profile(length_m: float, v_max: float, a_max: float, u_max: float) -> Profile:
    """Plan the symmetric bang-off-bang profile of eq. 4 and its short-path cases.

    Parameters
    ----------
    length_m : float
        Path length [m], > 0.
    v_max : float
        Speed limit v_m [m/s], > 0.
    a_max : float
        Acceleration limit a_m [m/s²], > 0.
    u_max : float
        Limit on ``u = da/ds`` [1/s²], > 0.

    Returns
    -------
    Profile

    Raises
    ------
    InvalidParameterError
        If a limit or the length is not positive and finite.

    Examples
    --------
    >>> p = plan_profile(1.0, 0.5, 1.0, 20.0)
    >>> p.case, round(p.arc_lengths[0], 3), round(p.peak_speed, 3)
    ('A', 0.05, 0.5)
    """
    length = check_positive("length", length_m, "m")
    v_m = check_positive("v_max", v_max, "m/s")
    a_m = check_positive("a_max", a_max, "m/s^2")
    u_m = check_positive("u_max", u_max, "1/s^2")
    w_m = v_m * v_m
    if w_m / (2.0 * a_m) >= a_m / u_m:
        # a_m can be held: acceleration phase [r, h, r] with r = a_m/u_m, w gained 2 a_m (r + h).
        ramp = a_m / u_m
        hold = w_m / (2.0 * a_m) - ramp
        accel_length = 2.0 * ramp + hold
        if length >= 2.0 * accel_length:
            case, cruise = "A", length - 2.0 * accel_length
        elif length >= 4.0 * ramp:
            case, hold, cruise = "C", length / 2.0 - 2.0 * ramp, 0.0
        else:
            case, ramp, hold, cruise = "D", length / 4.0, 0.0, 0.0
    else:
        # w_m is reached before a_m: peak a_p = sqrt(u_m w_m / 2) from w_m = 2 a_p r.
        ramp = math.sqrt(u_m * w_m / 2.0) / u_m
        if length >= 4.0 * ramp:
            case, hold, cruise = "B", 0.0, length - 4.0 * ramp
        else:
            case, ramp, hold, cruise = "D", length / 4.0, 0.0, 0.0
    lengths = (ramp, hold, ramp, cruise, ramp, hold, ramp)
    starts, a0s, w0s, us = [], [], [], []
    s = a = w = 0.0
    for arc_len, sign in zip(lengths, _U_SIGNS, strict=True):
        u = sign * u_m
        starts.append(s)
        a0s.append(a)
        w0s.append(w)
        us.append(u)
        w += 2.0 * a * arc_len + u * arc_len**2
        a += u * arc_len
        s += arc_len
    if abs(a) > 1e-9 * max(a_m, 1.0) or abs(w) > 1e-9 * max(w_m, 1.0):
        raise InvalidParameterError(  # cannot happen for positive inputs; guards the algebra
            f"profile does not end at rest (a={a!r}, w={w!r}) for length {length!r} m"
        )
    return Profile(
        status="planned",
        case=case,
        length_m=length,
        v_max=v_m,
        a_max=a_m,
        u_max=u_m,
        arc_lengths=lengths,
        arc_starts=tuple(starts),
        arc_u=tuple(us),
        arc_a0=tuple(a0s),
        arc_w0=tuple(w0s),
    )


def evaluate(profile: Profile, s: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
    """``w(s)`` and ``a(s)`` of the profile; both are 0 outside ``[0, length]``.

    Parameters
    ----------
    profile : Profile
    s : float or np.ndarray, m
        Path length from ``s_0``.

    Returns
    -------
    w : np.ndarray, m²/s²
    a : np.ndarray, m/s²

    Examples
    --------
    >>> p = plan_profile(1.0, 0.5, 1.0, 20.0)
    >>> [round(float(x), 6) for x in evaluate(p, 0.5)]
    [0.25, 0.0]
    """
    s_arr = np.asarray(s, dtype=float)
    # Outside the path the reference is at rest: a [reconstructed] choice (docs/stability.md).
    inside = (s_arr > 0.0) & (s_arr < profile.length_m)
    idx = np.clip(np.searchsorted(profile.arc_starts, s_arr, side="right") - 1, 0, 6)
    ds = s_arr - np.asarray(profile.arc_starts)[idx]
    u = np.asarray(profile.arc_u)[idx]
    a0 = np.asarray(profile.arc_a0)[idx]
    w0 = np.asarray(profile.arc_w0)[idx]
    a = np.where(inside, a0 + u * ds, 0.0)
    w = np.where(inside, np.maximum(w0 + 2.0 * a0 * ds + u * ds**2, 0.0), 0.0)
    return w, a


def evaluate_scalar(profile: Profile, s: float) -> tuple[float, float]:
    """``(w(s), a(s))`` for one ``s`` [m]: the per-control-step path, in plain floats.

    Examples
    --------
    >>> evaluate_scalar(plan_profile(1.0, 0.5, 1.0, 20.0), 0.5)
    (0.25, 0.0)
    """
    if not 0.0 < s < profile.length_m:
        return 0.0, 0.0
    k = min(max(bisect_right(profile.arc_starts, s) - 1, 0), 6)
    ds = s - profile.arc_starts[k]
    a0, u = profile.arc_a0[k], profile.arc_u[k]
    w = profile.arc_w0[k] + 2.0 * a0 * ds + u * ds * ds
    return (w if w > 0.0 else 0.0), a0 + u * ds


def speed_slope(profile: Profile, s: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
    """``v_d(s) = sqrt(w(s))`` and its slope ``v_d'(s) = a(s) / v_d(s)``.

    At the two ends, where ``v_d = 0``, the slope is the one-sided limit ``+sqrt(u_m)`` at
    ``s_0`` and ``-sqrt(u_m)`` at ``s_f`` (``w = u_m (s - s_0)**2`` there).

    Parameters
    ----------
    profile : Profile
    s : float or np.ndarray, m

    Returns
    -------
    v_d : np.ndarray, m/s
    dv_d_ds : np.ndarray, 1/s

    Examples
    --------
    >>> p = plan_profile(1.0, 0.5, 1.0, 20.0)
    >>> round(float(speed_slope(p, 0.99)[1]), 4), round(-(20.0 ** 0.5), 4)
    (-4.4721, -4.4721)
    """
    w, a = evaluate(profile, s)
    v = np.sqrt(w)
    s_arr = np.asarray(s, dtype=float)
    root = math.sqrt(profile.u_max)
    with np.errstate(divide="ignore", invalid="ignore"):
        slope = np.where(v > 0.0, a / np.where(v > 0.0, v, 1.0), 0.0)
    slope = np.where((v == 0.0) & (s_arr == 0.0), root, slope)
    slope = np.where((v == 0.0) & (s_arr == profile.length_m), -root, slope)
    return v, slope
