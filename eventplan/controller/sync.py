"""A synchronised step: the arms track one common action reference (SPEC §2.4).

The group is driven as one robot would be by eq. 6–7: a common reference ``c`` on the scale
[0, l_max] follows the velocity field of one profile planned for l_max,
``c'' = a(c) + k_v (v_d(c) - c') + k0 f(l_max - c)``, and arm i tracks ``X_d(k_i c)`` with
``V_d = k_i c' dX/ds`` and ``A_d = k_i c'' dX/ds`` (eq. 6 at the common reference, not at its
own s). The common reference may never lead the arms: it is capped at
``min_i s_i / k_i + lead`` — SPEC's s_c = min_i s_i / k_i, measured from the arms, plus a
small lead (``SYNC_LEAD_M``) that lets the group start. When one arm is blocked its s_i
stops, the cap holds c, and every arm's reference stops with it.

While the cap holds, the slowest arm (the pacer) leads and the others follow it: the pacer
is driven by eq. 6–7 at its own measured s (the velocity field ``v_d`` of the common
profile at its scaled position, the profile's acceleration and the bias), exactly as an
unsynchronised event-based arm is, so a blocked pacer presses with the bounded stall force
and a pacer knocked back is pulled forward again by ``k_v (v_d - v)``; the followers track
``X_d(k_j c)`` at the pacer's measured rate and feed no acceleration forward. Without the
field the pacer's reference would be its own state (position, rate) and nothing would damp
a knock: measured with the stick on arm 2's forearm during t3, the group coasted 27 mm
backwards and the tool gap deviated 3.5 mm; with it, see docs/experiment.md.

Why not each arm on its own s with s_c = min (the printed method taken literally): an arm
driven by the velocity field at its own s, held back only by ``k_p (X_d(k_i s_c) - X)``,
parks ``(a + k_v v_d + b) / k_p`` ahead of its reference when its partner is blocked —
about 54 mm with the carry gains, a squeeze on a workpiece that both hold (issue 9 §2).
Here the free arm's reference and its velocity and acceleration feed-forward all stop, so it
holds within the lead of its partner's scaled position (docs/experiment.md).

The cap waits for an arm that lags, not for one pushed off its reference point: across the
path, or ahead along it (a stick pressing the arm forward), and a partner on its own path
would change the distance between the tools by as much. The follow rule (:func:`follow`)
makes the arm pushed furthest across its path the leader and shifts every other arm's
desired point by the leader's whole error, so the tools keep their distance. A follower's
progress for the cap is measured at its tool less that shift (the runner's
``_shift_along``): measured at the tool, the shift would move the min, and with it the
leader's error, in a loop.

The progress the cap is given is an estimate (:func:`estimate_progress` of the s at each
tool, a follower's shift added after), not the raw projection: a blocked pacer's measured s
jitters with the joint angles' noise (about 0.1 mm at 1e-4 rad) by more than the common
reference moves in a cycle, so the raw min let the cap go and come back from cycle to
cycle, and every free cycle fed the field's acceleration forward to the followers (6.7 mm
of tool gap drift, docs/experiment.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from eventplan.controller.law import Reference
from eventplan.controller.paths import ArmPath
from eventplan.task.model import Bias, Gains, Limits
from trajgen.control import bias
from trajgen.profile import Profile, plan_profile
from trajgen.sync import ActionSet, action_set, normalised_progress

__all__ = ["FOLLOW_ENGAGE_M", "FOLLOW_RELEASE_M", "PROGRESS_GAIN", "SYNC_LEAD_M", "Follow",
           "GroupReference", "ProgressEstimate", "advance", "estimate_progress", "follow",
           "start_group"]

#: How far (on the common scale) the common reference may lead the slowest arm [m].
SYNC_LEAD_M = 1e-4

#: A tool this far from its reference point makes its arm the leader of the follow rule [m]
#: (a tracking arm's error is at most 4.1 µm in each axis in the nominal run; docs/experiment.md).
FOLLOW_ENGAGE_M = 5e-4

#: The leader is let go when its tool is back within this of its reference point [m].
FOLLOW_RELEASE_M = 2.5e-4


#: Weight of the measured s in the progress estimate, per control cycle (the rest is the last
#: estimate moved by the measured rate; a time constant of 1 / PROGRESS_GAIN cycles) [-].
PROGRESS_GAIN = 0.02


@dataclass(frozen=True)
class ProgressEstimate:
    """Each arm's progress for the cap of a synchronised step, between two cycles.

    Attributes
    ----------
    s : np.ndarray, shape (n_arms,)
        The estimated s_i, in ``action.robots`` order [m].
    rate : np.ndarray, shape (n_arms,)
        The measured ds_i/dt of the cycle that made it [m/s].
    """

    s: np.ndarray
    rate: np.ndarray


def estimate_progress(previous: ProgressEstimate | None, measured: np.ndarray,
                      rates: np.ndarray, dt_s: float) -> ProgressEstimate:
    """Each arm's s for the cap: the measured s, smoothed along the measured rate.

    A complementary filter: the last estimate is moved by the measured rate over the cycle
    (the trapezoid of the last and this cycle's rate, exact for a constant acceleration),
    and then drawn ``PROGRESS_GAIN`` of the way to the measured s. The rate comes from the
    joint velocities, the s from the joint angles: angle noise reaches the estimate reduced
    to ``sqrt(g / (2 - g))`` of itself (g the gain: 0.10 at 0.02), while a motion the rates
    describe, a stop included, is followed without lag; what they miss (a rate that is off)
    is taken up in about ``1 / g`` cycles. So it is given what the rates describe, the s at
    each tool: the runner adds a follower's shift after (the shift has no rate, and
    smoothed it would lag the leader: 2.67 mm of gap drift instead of 1.35 mm for arm 2's
    upper arm touched idle at 4.067 s, docs/experiment.md).

    Parameters
    ----------
    previous : ProgressEstimate or None
        The estimate of the last cycle; None at the step's first cycle (the measured s).
    measured : np.ndarray, shape (n_arms,)
        Each arm's measured s_i this cycle [m].
    rates : np.ndarray, shape (n_arms,)
        Each arm's measured ds_i/dt this cycle [m/s].
    dt_s : float
        The control period [s].

    Returns
    -------
    ProgressEstimate

    Examples
    --------
    >>> first = estimate_progress(None, np.array([0.1]), np.array([0.2]), 1e-3)
    >>> first.s.tolist()
    [0.1]
    >>> moved = estimate_progress(first, np.array([0.1002]), np.array([0.2]), 1e-3)
    >>> round(float(moved.s[0]), 12)
    0.1002
    """
    s = np.asarray(measured, dtype=float)
    rate = np.asarray(rates, dtype=float)
    if previous is None:
        return ProgressEstimate(s=s.copy(), rate=rate.copy())
    predicted = previous.s + 0.5 * (previous.rate + rate) * dt_s
    return ProgressEstimate(s=predicted + PROGRESS_GAIN * (s - predicted), rate=rate.copy())


@dataclass(frozen=True)
class GroupReference:
    """The common action reference of a synchronised step, between two control cycles.

    Attributes
    ----------
    action : ActionSet
        The arms and their path lengths (``k_i = l_i / l_max``).
    profile : Profile
        One profile for the common scale, planned for l_max with the event's limits.
    c : float
        The common reference [m], in [0, l_max].
    c_dot : float
        Its rate [m/s].
    c_ddot : float
        Its acceleration over the last cycle [m/s²].
    capped : bool
        Whether the arms held it back in the last cycle (a blocked or lagging arm).
    pacer : int or None
        While capped, the slowest arm's position in ``action.robots``.
    pacer_reference : Reference or None
        While capped, the pacer's own reference (eq. 6–7 at its measured s, in its path
        coordinate).
    """

    action: ActionSet
    profile: Profile
    c: float
    c_dot: float
    c_ddot: float
    capped: bool
    pacer: int | None = None
    pacer_reference: Reference | None = None

    def reference(self, arm_index: int) -> Reference:
        """Arm i's reference: ``k_i c``, ``k_i c'``, ``k_i c''``.

        Parameters
        ----------
        arm_index : int
            The arm's position in ``action.robots``.

        Returns
        -------
        Reference
            In the arm's own path coordinate (the pacer's own, while capped).
        """
        if self.capped and arm_index == self.pacer and self.pacer_reference is not None:
            return self.pacer_reference
        k = self.action.ratios[arm_index]
        return Reference(s=k * self.c, v=k * self.c_dot, a=k * self.c_ddot)


def start_group(name: str, paths: list[ArmPath], limits: Limits) -> GroupReference:
    """The common reference at the start of a synchronised step (at rest, c = 0).

    Parameters
    ----------
    name : str
        The event's transition.
    paths : list of ArmPath
        One per arm of the step, in the step's order.
    limits : Limits
        The event's limits, for the common profile.

    Returns
    -------
    GroupReference
        At rest at the start.
    """
    action = action_set({p.arm: p.s_f for p in paths}, name=name)
    profile = plan_profile(action.l_max, limits.v_max, limits.a_max, limits.u_max)
    return GroupReference(action=action, profile=profile, c=0.0, c_dot=0.0, c_ddot=0.0,
                          capped=False)


def advance(group: GroupReference, progress: np.ndarray, rates: np.ndarray, gains: Gains,
            bias_gains: Bias, dt_s: float) -> GroupReference:
    """One control cycle of the common reference.

    Parameters
    ----------
    group : GroupReference
        The reference after the last cycle.
    progress : np.ndarray, shape (n_arms,)
        Each arm's measured s_i, in ``action.robots`` order [m].
    rates : np.ndarray, shape (n_arms,)
        Each arm's measured ds_i/dt [m/s].
    gains : Gains
        The event's gains (k_v of the velocity field).
    bias_gains : Bias
        The event's bias (eq. 7 on the common scale).
    dt_s : float
        The control period [s].

    Returns
    -------
    GroupReference
        Advanced by one cycle and capped at ``min_i s_i / k_i + SYNC_LEAD_M``.
    """
    profile = group.profile
    v_d, a_d, b = _field(profile, group.c, bias_gains)
    c_ddot = a_d + gains.k_v * (v_d - group.c_dot) + b
    c_dot = group.c_dot + c_ddot * dt_s
    c_next = group.c + c_dot * dt_s
    scaled = normalised_progress(group.action, progress)
    pacer = int(np.argmin(scaled))
    lead = float(scaled[pacer]) + SYNC_LEAD_M
    capped = c_next > lead
    if capped:
        # Held back (or pushed back) by the slowest arm: c sits at its scaled position plus
        # the lead, moves at its measured rate (not a difference of positions, which a
        # blocked arm's contact chatter would turn into noise) and feeds no acceleration
        # forward: the free arms hold where the blocked one is.
        c_next = lead
        k = group.action.ratios[pacer]
        c_dot = float(np.clip(rates[pacer] / k, -profile.v_max, profile.v_max))
        c_ddot = 0.0
        own = float(scaled[pacer])
        v_own, a_own, b_own = _field(profile, own, bias_gains)
        return GroupReference(action=group.action, profile=profile, c=c_next, c_dot=c_dot,
                              c_ddot=c_ddot, capped=True, pacer=pacer,
                              pacer_reference=Reference(s=k * own, v=k * v_own,
                                                        a=k * (a_own + b_own)))
    return GroupReference(action=group.action, profile=profile, c=c_next, c_dot=c_dot,
                          c_ddot=c_ddot, capped=False)


@dataclass(frozen=True)
class Follow:
    """The follow rule's decision in one cycle of a synchronised step.

    Attributes
    ----------
    leader : int or None
        The leading arm's position in ``action.robots``; None while no arm is pushed off
        its reference.
    offset_m : np.ndarray, shape (3,)
        The leader's position error ``X - X_d`` [m, world]; zeros without a leader.
    """

    leader: int | None
    offset_m: np.ndarray

    def offset(self, arm_index: int) -> np.ndarray | None:
        """What arm i adds to its desired point: the leader's error for a follower.

        Parameters
        ----------
        arm_index : int
            The arm's position in ``action.robots``.

        Returns
        -------
        np.ndarray, shape (3,), m, or None
            None for the leader and while there is none.
        """
        if self.leader is None or arm_index == self.leader:
            return None
        return self.offset_m


def follow(previous: int | None, errors: np.ndarray, directions: np.ndarray) -> Follow:
    """The follow rule: the other arms keep their distance to an arm pushed off its path.

    The common reference stops every arm where a blocked one lags along the path; but a
    stick pushes the blocked arm off its reference point, across its path and, where it
    presses the arm forward, ahead along it (which the min does not see), and a free
    partner that stayed on its own reference point would change the distance between the
    tools (the workpiece both hold) by as much. So the arm pushed furthest *across* its
    path (``|e_⊥| > FOLLOW_ENGAGE_M``, ``e_⊥ = e - (e·t) t``) leads, and every other arm
    adds the leader's whole error ``e`` to its desired point. Across, because only a push
    moves an arm off its straight path: a tracking lag or lead along it (the reference
    stopping under a moving arm, a payload the model misjudges) is no push, and a free arm
    that led on it would drag the blocked one. The leader keeps the lead until a
    follower's own push, ``|(e_j - e_leader)_⊥|`` (from its shifted point, across its
    path), exceeds the error the leader holds its followers at, ``|e_leader|`` (the
    follower is the one pushed now), and is let go when ``|e_leader|`` is back under
    ``FOLLOW_RELEASE_M`` (the whole error: a leader let go while still ahead along its path
    would snap its followers back, docs/experiment.md). Norms are compared squared, summed
    in index order, and the projections computed component by component (as the generated
    ``follow`` prints them).

    Parameters
    ----------
    previous : int or None
        The leader of the last cycle.
    errors : np.ndarray, shape (n_arms, 3)
        Each arm's position error this cycle, ``X - X_d(s_ref)``, in ``action.robots`` order
        [m, world].
    directions : np.ndarray, shape (n_arms, 3)
        Each arm's path direction (``ArmPath.direction``: unit, or zeros for a step that
        only turns, whose whole error is across) [world].

    Returns
    -------
    Follow

    Examples
    --------
    >>> along_x = np.array([[1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    >>> e = np.array([[0.0, 0.0, 0.0], [1e-3, 2e-3, 0.0]])
    >>> f = follow(None, e, along_x)
    >>> f.leader, f.offset(0).tolist(), f.offset(1)
    (1, [0.001, 0.002, 0.0], None)
    >>> follow(None, np.array([[3e-3, 0.0, 0.0], [0.0, 0.0, 0.0]]), along_x).leader is None
    True
    >>> follow(1, np.array([[1e-3, 2e-3, 0.0], [1e-3, 2e-3, 0.0]]), along_x).leader
    1
    >>> follow(1, np.zeros((2, 3)), along_x).leader is None
    True
    """
    e = np.asarray(errors, dtype=float)
    t = np.asarray(directions, dtype=float)
    leader = previous
    # max() keeps the first of equal maxima, as the generated loops do
    if leader is None:
        pushed = [_squared(_across(e[i], t[i])) for i in range(len(e))]
        best = max(range(len(e)), key=pushed.__getitem__)
        if pushed[best] > FOLLOW_ENGAGE_M * FOLLOW_ENGAGE_M:
            leader = best
    else:
        held = _squared(e[leader])
        own = {i: _squared(_across(e[i] - e[leader], t[i])) for i in range(len(e))
               if i != leader}
        pushed_now = max(own, key=own.__getitem__) if own else None
        if pushed_now is not None and own[pushed_now] > held:
            leader = pushed_now
        elif held < FOLLOW_RELEASE_M * FOLLOW_RELEASE_M:
            leader = None
    return Follow(leader=leader, offset_m=np.zeros(3) if leader is None else e[leader].copy())


def _across(v: np.ndarray, t: np.ndarray) -> np.ndarray:
    """``v - (v·t) t``: v without its part along the unit direction t (t zero: v)."""
    along = v[0] * t[0] + v[1] * t[1] + v[2] * t[2]
    return np.array([v[0] - along * t[0], v[1] - along * t[1], v[2] - along * t[2]])


def _squared(v: np.ndarray) -> float:
    return float(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])


def _field(profile: Profile, c: float, bias_gains: Bias) -> tuple[float, float, float]:
    """(v_d, a, bias) of eq. 6–7 on the common scale at c (the profile read inside [0, l])."""
    inside = min(max(c, profile.s0), profile.s_f)
    samples = profile.evaluate(np.array([inside]))
    return (float(samples.v[0]), float(samples.a[0]),
            float(bias(profile, c, bias_gains.k0, bias_gains.k1, bias_gains.k2)))
