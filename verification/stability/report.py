"""All the verdicts for one gain set, as one value; the CLI's ``--json`` prints ``to_dict()``."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from trajgen.errors import LimitError
from trajgen.profile import Profile, plan_profile
from trajgen.serialise import json_number
from verification.stability.continuous import ContinuousAnalysis, _analyse_continuous
from verification.stability.errors import (
    GainSelectionError,
    InvalidParameterError,
    check_positive,
)
from verification.stability.inputs import BiasGains, Gains, Sampling, check_mass
from verification.stability.path_tracking import EventBasedAnalysis, _analyse_event_based
from verification.stability.sampled import SampledAnalysis, _analyse_sampled, analyse_sampled
from verification.stability.stall import (
    EventBasedStall,
    TimeBasedStall,
    _stall_event_based,
    _stall_time_based,
    _trapezoid,
)
from verification.stability.status import Stability

__all__ = [
    "DEFAULTS",
    "SYNC_DEFAULTS",
    "GainChoice",
    "StabilityReport",
    "analyse",
    "recommend_gains",
]

# The PUMA carry task's defaults (docs/stability.md §7). Period, delay, limits and bias are
# this analysis' assumptions; mass_kg is the largest eigenvalue of the PUMA's translational
# task-space inertia at qn (25.8 kg, verification.robot), rounded up; k_p and k_v are what
# recommend_gains picks (kv_condition and goal_damping both give k_v = 10), and keep the
# blocked-arm force (159 N) under what the torque limits allow at qn (164 N, weakest axis).
DEFAULTS: dict[str, float] = {
    "period_s": 0.001,
    "delay": 1,
    "length_m": 0.5,
    "v_max": 0.5,
    "a_max": 1.0,
    "u_max": 16.0,
    "k_p": 25.0,
    "k_v": 10.0,
    "k0": 0.1,
    "k1": 1.0,
    "k2": 10.0,
    "mass_kg": 26.0,
    "force_limit_n": math.inf,
}

# Synchronised events (SPEC §2.4): a free robot of a blocked group overruns its frozen
# reference by up to (a_m + k_v v_m + k0) / k_p, and slack x stall force ~ 4 m v_m**2, so
# these events run slower; recommend_gains(max_slack_m=0.02) then gives k_v = 32.46 and
# k_p = (k_v/2)**2 = 263.5, with a stall force of 137 N (docs/stability.md §7).
SYNC_DEFAULTS: dict[str, float] = {
    **DEFAULTS,
    "v_max": 0.15,
    "a_max": 0.3,
    "k_p": 263.5,
    "k_v": 32.46,
}


@dataclass(frozen=True)
class StabilityReport:
    """Every verdict of the analysis for one set of gains, limits and timing.

    Attributes
    ----------
    status : Stability
        ``stable`` when the continuous, sampled and event-based verdicts all are.
    inputs : dict
        The parameters analysed (SI units).
    continuous : ContinuousAnalysis
    discrete : SampledAnalysis
    profile : trajgen.profile.Profile
        The s-domain profile (trajgen's planner, no regularisation).
    event_based : EventBasedAnalysis
    stall_event_based : EventBasedStall
    stall_time_based : TimeBasedStall
        Held from the middle of the time plan's cruise until 1 s later.
    """

    status: Stability
    inputs: dict[str, float | int]
    continuous: ContinuousAnalysis
    discrete: SampledAnalysis
    profile: Profile
    event_based: EventBasedAnalysis
    stall_event_based: EventBasedStall
    stall_time_based: TimeBasedStall

    def to_dict(self) -> dict[str, Any]:
        """The report as JSON-ready data (what ``eventplan stability --json`` prints).

        Returns
        -------
        dict
            Complex poles as ``[re, im]``; infinity as ``"inf"``, undefined (NaN) as ``null``
            (``trajgen.serialise.json_number``).
        """
        num = json_number
        return {
            "status": str(self.status),
            "inputs": {k: v if isinstance(v, int) else num(v) for k, v in self.inputs.items()},
            "continuous": self.continuous.to_dict(),
            "discrete": self.discrete.to_dict(),
            "event_based": {"profile_case": str(self.profile.case),
                            **self.event_based.to_dict()},
            "stall": {
                "force_bound_event_based": num(self.stall_event_based.force_bound_n),
                "force_sup_event_based": num(self.stall_event_based.force_sup_n),
                "force_growth_time_based": num(self.stall_time_based.growth_rate_n_per_s),
                "force_plateau_time_based": num(self.stall_time_based.plateau_n),
                "time_to_force_limit": num(self.stall_time_based.time_to_limit_s),
            },
        }


def analyse(
    k_p: float,
    k_v: float,
    period_s: float = DEFAULTS["period_s"],
    delay: int = int(DEFAULTS["delay"]),
    length_m: float = DEFAULTS["length_m"],
    v_max: float = DEFAULTS["v_max"],
    a_max: float = DEFAULTS["a_max"],
    u_max: float = DEFAULTS["u_max"],
    k0: float = DEFAULTS["k0"],
    k1: float = DEFAULTS["k1"],
    k2: float = DEFAULTS["k2"],
    mass_kg: float = DEFAULTS["mass_kg"],
    force_limit_n: float = DEFAULTS["force_limit_n"],
) -> StabilityReport:
    """Run every analysis of the package for one gain set.

    Parameters
    ----------
    k_p, k_v : float
        Gains [1/s², 1/s], >= 0.
    period_s : float
        Control period [s], > 0.
    delay : int
        Computation delay [samples], >= 0.
    length_m, v_max, a_max, u_max : float
        Path length and profile limits [m, m/s, m/s², 1/s²].
    k0, k1, k2 : float
        Bias gains of eq. 7 [m/s², -, 1/m].
    mass_kg : float
        Task-space inertia along the path [kg] for the stall forces.
    force_limit_n : float
        Force at which the torque limits clip a blocked arm [N].

    Returns
    -------
    StabilityReport

    Raises
    ------
    InvalidParameterError
        On a negative gain or period, a non-integer delay or one above
        :data:`~verification.stability.inputs.DELAY_MAX`, a mass outside
        [0, :data:`~verification.stability.inputs.MASS_MAX_KG`] or a non-positive limit.

    Examples
    --------
    >>> str(analyse(DEFAULTS["k_p"], DEFAULTS["k_v"]).status)
    'stable'
    """
    # The edge: every input validated once, into frozen values; what follows trusts them.
    mass = check_mass(mass_kg)
    limit = check_positive("force_limit", force_limit_n, "N") if force_limit_n != math.inf \
        else math.inf
    gains = Gains(k_p, k_v)
    sampling = Sampling(period_s, delay)
    try:
        profile = plan_profile(length_m, v_max, a_max, u_max)
    except LimitError as error:  # this package's error, with trajgen's message
        raise InvalidParameterError(str(error)) from None
    bias = BiasGains(k0, k1, k2)

    continuous = _analyse_continuous(gains)
    discrete = _analyse_sampled(gains, sampling)
    event = _analyse_event_based(profile, gains.k_v, bias)
    stall_e = _stall_event_based(profile, 0.5 * profile.length_m, gains.k_v, bias.k0, bias.k1,
                                 bias.k2, mass)
    plan = _trapezoid(profile.length_m, profile.v_max, profile.a_max)
    t_block = 0.5 * plan.duration_s
    stall_t = _stall_time_based(plan, t_block, [t_block, t_block + 1.0], gains.k_p, gains.k_v,
                                mass, limit)
    ok = continuous.is_stable and discrete.is_stable and event.is_stable
    inputs = {
        "k_p": gains.k_p, "k_v": gains.k_v, "period_s": sampling.period_s,
        "delay": sampling.delay, "length_m": profile.length_m, "v_max": profile.v_max,
        "a_max": profile.a_max, "u_max": profile.u_max, "k0": bias.k0, "k1": bias.k1,
        "k2": bias.k2, "mass_kg": mass, "force_limit_n": float(limit),
    }  # fmt: skip
    return StabilityReport(
        status=Stability.STABLE if ok else Stability.UNSTABLE,
        inputs=inputs,
        continuous=continuous,
        discrete=discrete,
        profile=profile,
        event_based=event,
        stall_event_based=stall_e,
        stall_time_based=stall_t,
    )


@dataclass(frozen=True)
class GainChoice:
    """Gains picked by :func:`recommend_gains`, with the criterion that set them.

    Attributes
    ----------
    k_p, k_v : float
        Gains [1/s², 1/s].
    binding : str
        Which lower bound on k_v set it: ``"kv_condition"``, ``"goal_damping"`` or ``"slack"``.
    kv_bounds : dict
        Each lower bound on k_v [1/s].
    discrete : SampledAnalysis
        The sampled loop with these gains.
    """

    k_p: float
    k_v: float
    binding: str
    kv_bounds: dict[str, float]
    discrete: SampledAnalysis

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data.

        Returns
        -------
        dict
            ``k_p``, ``k_v``, ``binding``, ``kv_bounds`` and ``discrete``
            (:meth:`SampledAnalysis.to_dict`).
        """
        return {"k_p": json_number(self.k_p), "k_v": json_number(self.k_v),
                "binding": self.binding,
                "kv_bounds": {k: json_number(v) for k, v in self.kv_bounds.items()},
                "discrete": self.discrete.to_dict()}


def recommend_gains(
    profile: Profile,
    k0: float,
    k1: float,
    k2: float,
    period_s: float,
    delay: int,
    kv_factor: float = 2.5,
    damping: float = 1.0,
    max_slack_m: float | None = None,
    mass_kg: float | None = None,
    max_stall_force_n: float | None = None,
    min_phase_margin_deg: float = 60.0,
    min_gain_margin: float = 6.0,
) -> GainChoice:
    """Gains chosen by the analysis: the smallest k_v that meets every lower bound.

    Lower bounds on k_v, each from one result of docs/stability.md; the largest wins, because
    the stall force ``a_m + k_v v_m + k0`` grows with k_v:

    - ``kv_condition``: ``k_v >= kv_factor sqrt(u_m)`` (the tracking-error condition);
    - ``goal_damping``: the approach-side goal linearisation critically damped or more,
      ``k_v**2 >= 4 (k_v sqrt(u_m) - u_m + k0 k1 k2)``, i.e.
      ``k_v >= 2 sqrt(u_m) + 2 sqrt(k0 k1 k2)``;
    - ``slack`` (only with ``max_slack_m``): a free robot of a blocked synchronised group
      overruns its frozen reference by at most ``(a_m + k_v v_m + k0) / k_p <= max_slack_m``.

    One upper bound (only with ``max_stall_force_n`` and ``mass_kg``): the blocked-arm force
    ``mass (a_m + k_v v_m + k0) <= max_stall_force_n``. Then ``k_p = (k_v / (2 damping))**2``
    (damping 1: stop and restart without oscillation), and the sampled loop must keep the
    phase and gain margins asked for.

    Parameters
    ----------
    profile : Profile
        The limits (and length) of the motion.
    k0, k1, k2 : float
        Bias gains [m/s², -, 1/m].
    period_s : float
        Control period [s].
    delay : int
        Computation delay [samples].
    kv_factor, damping : float
        Margin on the k_v condition [-] and closed-loop damping [-].
    max_slack_m : float, optional
        Largest overrun of a free robot in a blocked synchronised group [m].
    mass_kg, max_stall_force_n : float, optional
        Task-space inertia along the path [kg] and the force a blocked arm may exert [N].
    min_phase_margin_deg, min_gain_margin : float
        What the sampled loop must keep [deg, -].

    Returns
    -------
    GainChoice

    Raises
    ------
    GainSelectionError
        When the lower bounds exceed the stall-force bound, or the gains leave less margin
        than asked for (period or delay too long).

    Examples
    --------
    >>> from trajgen.profile import plan_profile
    >>> choice = recommend_gains(plan_profile(0.5, 0.5, 1.0, 16.0), 0.1, 1.0, 10.0, 0.001, 1)
    >>> choice.binding, choice.k_v, choice.k_p
    ('kv_condition', 10.0, 25.0)
    >>> recommend_gains(plan_profile(0.5, 0.5, 1.0, 16.0), 0.1, 1.0, 10.0, 0.001, 1,
    ...                 max_slack_m=0.02).binding
    'slack'
    """
    u_m = profile.u_max
    check_positive("kv_factor", kv_factor)
    zeta = check_positive("damping", damping)
    bias = BiasGains(k0, k1, k2)
    k_bias = bias.k0 * bias.k1 * bias.k2
    lead = 4.0 * zeta**2
    a_plus = profile.a_max + bias.k0
    bounds = {
        "kv_condition": kv_factor * math.sqrt(u_m),
        "goal_damping": 2.0 * math.sqrt(u_m) + 2.0 * math.sqrt(k_bias),
    }
    if max_slack_m is not None:
        slack = check_positive("max_slack", max_slack_m, "m")
        # slack k_v**2 - lead v_m k_v - lead (a_m + k0) >= 0
        disc = (lead * profile.v_max) ** 2 + 4.0 * slack * lead * a_plus
        bounds["slack"] = (lead * profile.v_max + math.sqrt(disc)) / (2.0 * slack)
    binding = max(bounds, key=bounds.__getitem__)
    k_v = bounds[binding]
    if max_stall_force_n is not None:
        force_cap = check_positive("max_stall_force", max_stall_force_n, "N")
        mass = check_positive("mass", 1.0 if mass_kg is None else mass_kg, "kg")
        kv_cap = (force_cap / mass - a_plus) / profile.v_max
        if k_v > kv_cap:
            raise GainSelectionError(
                f"k_v {k_v:g} 1/s needed by {binding} gives a stall force "
                f"{mass * (a_plus + k_v * profile.v_max):g} N; should be <= {force_cap:g} N "
                f"(k_v <= {kv_cap:g} 1/s)"
            )
    k_p = (k_v / (2.0 * zeta)) ** 2
    result = analyse_sampled(k_p, k_v, period_s, delay)
    if not (
        result.is_stable
        and result.phase_margin_deg >= min_phase_margin_deg
        and result.gain_margin >= min_gain_margin
    ):
        raise GainSelectionError(
            f"gains k_p={k_p:g} 1/s^2, k_v={k_v:g} 1/s (set by {binding}) leave "
            f"phase margin {result.phase_margin_deg:.1f} deg and gain margin "
            f"{result.gain_margin:.2f} at period {period_s:g} s, delay {delay}; should be >= "
            f"{min_phase_margin_deg:g} deg and >= {min_gain_margin:g}"
        )
    return GainChoice(k_p=k_p, k_v=k_v, binding=binding, kv_bounds=bounds, discrete=result)
