"""How a profile that starts and ends at rest is given a finite duration.

With w(s0) = 0, a(s0) = 0 and |u| <= u_max, every admissible motion has
w <= u_max (s - s0)^2 near s0, so t = ∫ ds / sqrt(w) diverges at both ends
(``trajgen.derivation.divergence_at_start``): in the pure s-domain the robot never
leaves s0. A regularisation is an explicit choice of what to do about that, passed
to :func:`trajgen.profile.plan_profile`; ``None`` keeps the pure problem (the
profile over s is still well defined, its duration is infinite and its status is
``divergent``). See ``docs/trajgen.md`` for the physics of each choice.

- :class:`StartSpeed` changes the problem: the motion starts and ends at the small
  speed v0 = sqrt(w0) instead of rest, w(s0) = w(s_f) = w0. The profile is the
  same bang-off-bang shape with w_max - w0 as the rise; duration, t(s) and s(t) are
  closed form. Physically: the robot is handed over already moving (a conveyor
  hand-off), or the bias of eq. 7 is modelled as a minimum speed.
- :class:`Truncation` keeps the profile and times only [s0 + delta, s_f - delta]:
  the clock starts when the robot has crept delta along the path. Physically: the
  first and last delta are covered by something else (the bias term, a
  position-hold controller), and are left out of the motion's time. The duration
  grows like (2 / sqrt(u_max)) ln(1 / delta).
- :class:`VelocityBias` keeps the profile and adds a constant speed to it,
  ds/dt = sqrt(w(s)) + b. Physically: the bias P_bias of eq. 7 seen as the speed
  it gives the robot, so that it leaves s0 and reaches s_f in finite time. t(s) is
  closed form, s(t) is its numerical inverse.
"""

from __future__ import annotations

from dataclasses import dataclass

from trajgen.validation import check_positive


@dataclass(frozen=True)
class StartSpeed:
    """Start and stop at w(s0) = w(s_f) = w0 instead of rest.

    Parameters
    ----------
    w0 : float
        Squared speed at both ends [m^2/s^2], 0 < w0 <= w_max.

    Examples
    --------
    >>> StartSpeed(1e-4).kind
    'w0'
    """

    w0: float

    kind = "w0"

    def __post_init__(self) -> None:
        object.__setattr__(self, "w0", check_positive("start/stop squared speed w0", self.w0,
                                                      "m^2/s^2"))


@dataclass(frozen=True)
class Truncation:
    """Time only the part [s0 + delta, s_f - delta] of the path.

    Parameters
    ----------
    delta : float
        Length left untimed at each end [m], 0 < delta < L / 2.

    Examples
    --------
    >>> Truncation(1e-3).delta
    0.001
    """

    delta: float

    kind = "delta"

    def __post_init__(self) -> None:
        object.__setattr__(self, "delta", check_positive("truncation delta", self.delta, "m"))


@dataclass(frozen=True)
class VelocityBias:
    """Move at ds/dt = sqrt(w(s)) + b along the unchanged profile.

    Parameters
    ----------
    bias : float
        Speed added everywhere [m/s], b > 0.

    Examples
    --------
    >>> VelocityBias(0.01).bias
    0.01
    """

    bias: float

    kind = "bias"

    def __post_init__(self) -> None:
        object.__setattr__(self, "bias", check_positive("velocity bias b", self.bias, "m/s"))


Regularisation = StartSpeed | Truncation | VelocityBias
"""One of the three regularisations; ``None`` where a function takes it means none."""
