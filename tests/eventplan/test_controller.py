"""The reference controller's pure parts: paths, the laws, the common reference."""

from __future__ import annotations

import doctest
import math

import numpy as np
import pytest

from eventplan.controller import sync
from eventplan.controller.law import (
    ArmState,
    Reference,
    event_reference,
    task_acceleration,
    time_reference,
)
from eventplan.controller.paths import plan_arm_path
from eventplan.controller.sync import (
    PROGRESS_GAIN,
    SYNC_LEAD_M,
    advance,
    estimate_progress,
    start_group,
)
from eventplan.task.model import Bias, Gains, Limits
from trajgen.control import default_bias_shape
from trajgen.paths import rotation_about

LIMITS = Limits(v_max=0.4, a_max=1.0, u_max=16.0)
GAINS = Gains(k_p=225.0, k_v=30.0, k_p_rot=400.0, k_v_rot=40.0)
BIAS = Bias(k0=0.2, k1=1.0, k2=200.0)


I3 = np.eye(3)


def _pose(position, rotation=I3):
    T = np.eye(4)
    T[:3, :3] = rotation
    T[:3, 3] = position
    return T


def _state(position, rotation=I3, velocity=(0, 0, 0), omega=(0, 0, 0)):
    return ArmState(np.zeros(6), np.zeros(6), np.asarray(position, float), rotation,
                    np.asarray(velocity, float), np.asarray(omega, float))


def test_the_action_reference_is_measured_from_the_tool():
    R1 = rotation_about(np.array([0.0, 0.0, 1.0]), np.array([0.6]))[0]
    path = plan_arm_path("arm1", _pose([0, 0, 0]), _pose([0.3, 0.4, 0], R1), LIMITS)
    assert path.s_f == pytest.approx(0.5)
    assert path.measure(np.array([0.15, 0.2, 0.0]), np.eye(3)) == pytest.approx(0.25)
    # off the path: the projection; behind the start: negative (pushed back)
    assert path.measure(np.array([0.15, 0.2, 0.3]), np.eye(3)) == pytest.approx(0.25)
    assert path.measure(np.array([-0.03, -0.04, 0.0]), np.eye(3)) == pytest.approx(-0.05)
    x, r = path.pose_at(0.25)
    np.testing.assert_allclose(x, [0.15, 0.2, 0.0])
    np.testing.assert_allclose(r, rotation_about(np.array([0.0, 0, 1]), np.array([0.3]))[0])
    np.testing.assert_allclose(path.pose_at(9.0)[0], [0.3, 0.4, 0.0])  # clipped to the goal
    np.testing.assert_array_equal(path.transform_at(0.25), _pose(x, r))
    np.testing.assert_allclose(path.transform_at(path.s_f), _pose([0.3, 0.4, 0], R1),
                               atol=1e-15)
    # pushed back behind the start: the reference stays at P0 (not extended backwards)
    x, r = path.pose_at(-0.05)
    np.testing.assert_allclose(x, [0.0, 0.0, 0.0])
    np.testing.assert_allclose(r, np.eye(3))
    assert path.rate(np.array([0.3, 0.4, 0.0]), np.zeros(3)) == pytest.approx(0.5)
    # the point alone is pose_at's point, bit for bit, inside and clipped at both ends
    for s in (-0.05, 0.0, 0.25, 0.1234567, path.s_f, 9.0):
        np.testing.assert_array_equal(path.point_at(s), path.pose_at(s)[0])


def test_a_path_direction_is_its_segment_and_a_turn_alone_has_none():
    """What the follow rule projects an error across (docs/experiment.md): the segment's
    unit direction; a step that only turns has none (its whole error is across)."""
    path = plan_arm_path("arm1", _pose([0, 0, 0]), _pose([0.3, 0.4, 0]), LIMITS)
    np.testing.assert_allclose(path.direction, [0.6, 0.8, 0.0], atol=1e-15)
    turn = plan_arm_path("arm1", _pose([0.1, 0, 0]),
                         _pose([0.1, 0, 0], rotation_about(np.array([1.0, 0, 0]),
                                                           np.array([0.5]))[0]), LIMITS)
    np.testing.assert_array_equal(turn.direction, np.zeros(3))


def test_a_reached_goal_plans_nothing_and_a_turn_alone_uses_the_angle():
    assert plan_arm_path("arm1", _pose([0.1, 0, 0]), _pose([0.1, 0, 0]), LIMITS) is None
    R1 = rotation_about(np.array([1.0, 0.0, 0.0]), np.array([0.5]))[0]
    turn = plan_arm_path("arm1", _pose([0.1, 0, 0]), _pose([0.1, 0, 0], R1), LIMITS)
    assert turn.segment is None and turn.s_f == pytest.approx(0.5)
    np.testing.assert_array_equal(turn.point_at(0.3), [0.1, 0.0, 0.0])
    assert turn.measure(np.array([0.1, 0, 0]),
                        rotation_about(np.array([1.0, 0, 0]), np.array([0.2]))[0]) \
        == pytest.approx(0.2)


def test_the_event_reference_starts_by_the_bias_and_stops_at_the_goal():
    path = plan_arm_path("arm1", _pose([0, 0, 0]), _pose([0.5, 0, 0]), LIMITS)
    start = event_reference(path, 0.0, BIAS)
    assert start.v == 0.0
    assert start.a == pytest.approx(BIAS.k0 * default_bias_shape(0.5, BIAS.k1, BIAS.k2))
    goal = event_reference(path, 0.5, BIAS)
    assert goal.v == pytest.approx(0.0, abs=1e-12) and goal.a == pytest.approx(0.0, abs=1e-12)
    # past the goal the bias pushes back
    assert event_reference(path, 0.51, BIAS).a < 0


def test_on_the_reference_the_law_is_the_feed_forward():
    path = plan_arm_path("arm1", _pose([0, 0, 0]), _pose([0.5, 0, 0]), LIMITS)
    ref = Reference(s=0.2, v=0.3, a=0.7)
    u = task_acceleration(path, ref, _state([0.2, 0, 0], velocity=(0.3, 0, 0)), GAINS)
    np.testing.assert_allclose(u, [0.7, 0, 0, 0, 0, 0], atol=1e-12)
    # a cross-path error is pulled back with k_p, a speed error with k_v
    u = task_acceleration(path, ref, _state([0.2, 0.01, 0], velocity=(0.2, 0, 0)), GAINS)
    np.testing.assert_allclose(u[:3], [0.7 + 30 * 0.1, -2.25, 0], atol=1e-12)


def test_the_time_reference_runs_on_and_ends_at_rest():
    from eventplan.experiment.runner import _time_profile
    profile = _time_profile(0.5, LIMITS)
    assert math.isfinite(profile.duration_s)
    mid = time_reference(profile.duration_s / 2, profile)
    assert mid.s == pytest.approx(0.25, rel=1e-6) and mid.v > 0.3
    end = time_reference(profile.duration_s + 1.0, profile)
    assert (end.s, end.v, end.a) == (0.5, 0.0, 0.0)


def _group(l1=0.5, l2=0.25):
    p1 = plan_arm_path("arm1", _pose([0, 0, 0]), _pose([l1, 0, 0]), LIMITS)
    p2 = plan_arm_path("arm2", _pose([0, 1, 0]), _pose([0, 1, l2]), LIMITS)
    return start_group("t3", [p1, p2], LIMITS)


def _tracked(group, cycles):
    """The group after ``cycles`` cycles with both arms exactly on their references."""
    for _ in range(cycles):
        s = np.array([group.c, 0.5 * group.c])
        group = advance(group, s, np.array([group.c_dot, 0.5 * group.c_dot]), GAINS, BIAS, 1e-3)
    return group


def test_the_common_reference_moves_both_arms_in_proportion():
    group = _group()
    assert group.action.ratios == (1.0, 0.5)
    for _ in range(2000):  # the arms follow it exactly
        s = np.array([group.c, 0.5 * group.c])
        group = advance(group, s, np.array([group.c_dot, 0.5 * group.c_dot]), GAINS, BIAS, 1e-3)
    assert 0.0 < group.c <= 0.5
    # one cycle behind c, the arms are within the lead of it: every reference is k_i c,
    # or the pacer's own s when the cap holds
    for k, (ratio, own) in enumerate(zip((1.0, 0.5), s, strict=True)):
        expected = own if group.capped and k == group.pacer else ratio * group.c
        assert group.reference(k).s == pytest.approx(expected, abs=1e-12)
        assert abs(group.reference(k).s - ratio * group.c) <= ratio * SYNC_LEAD_M + 1e-12


def test_a_blocked_arm_holds_the_common_reference_and_its_partner():
    group = _tracked(_group(), 1500)
    blocked_at = 0.5 * group.c - 1e-5  # arm 2 is the slowest (the pacer)
    free_at = group.c
    for _ in range(3000):  # arm 2 stands still; arm 1 still at its last reference
        group = advance(group, np.array([free_at, blocked_at]), np.array([0.0, 0.0]), GAINS,
                        BIAS, 1e-3)
        assert group.c <= blocked_at / 0.5 + SYNC_LEAD_M + 1e-12
    assert group.capped and group.c_ddot == 0.0 and group.c_dot == 0.0
    assert group.pacer == 1
    assert group.reference(0).s == pytest.approx(blocked_at / 0.5 + SYNC_LEAD_M, abs=1e-9)
    assert group.reference(0).v == 0.0 and group.reference(0).a == 0.0
    # the blocked pacer itself is driven by eq. 6-7 at its own s (presses, does not coast)
    pacer = group.reference(1)
    assert pacer.s == blocked_at and pacer.v > 0.0


def test_the_progress_estimate_follows_a_motion_its_rates_describe_without_lag():
    """Speeding up, cruising and stopping (each a constant acceleration between cycles):
    the trapezoid of the rates is exact, so the estimate is the measured s."""
    dt, a = 1e-3, 2.0
    accel = [a] * 300 + [0.0] * 300 + [-a] * 300 + [0.0] * 100
    s, v, est = 0.05, 0.0, None
    for acc in accel:
        est = estimate_progress(est, np.array([s, 0.5 * s]), np.array([v, 0.5 * v]), dt)
        assert est.s == pytest.approx([s, 0.5 * s], abs=1e-12)
        s, v = s + v * dt + 0.5 * acc * dt * dt, v + acc * dt
    assert v == pytest.approx(0.0, abs=1e-12)


def test_the_progress_estimate_takes_up_what_the_rates_miss():
    """A 1 mm step that no rate describes: (1 - g)^n of it left after n cycles."""
    est = estimate_progress(None, np.array([0.0]), np.array([0.0]), 1e-3)
    for n in range(1, 301):
        est = estimate_progress(est, np.array([1e-3]), np.array([0.0]), 1e-3)
        assert 1e-3 - est.s[0] == pytest.approx(1e-3 * (1 - PROGRESS_GAIN) ** n, rel=1e-9)
    assert 1e-3 - est.s[0] < 3e-6


def test_angle_noise_on_a_blocked_pacer_lets_the_cap_go_only_through_the_raw_progress():
    """Arm 2 blocked, both measured s with 0.1 mm of noise (1e-4 rad of joint noise): given
    the raw s the cap lets go in most cycles, each feeding the field's acceleration forward
    to arm 1; given the estimate, in under 1 % of them (docs/experiment.md)."""
    free, fed = {}, {}
    for name in ("raw", "estimate"):
        group = _tracked(_group(), 1500)
        still = np.array([group.c, 0.5 * group.c - 1e-5])
        rng = np.random.default_rng(1)
        est, free[name], fed[name] = None, 0, 0.0
        for _ in range(3000):
            measured = still + rng.normal(0.0, 1e-4, 2)
            est = estimate_progress(est, measured, np.zeros(2), 1e-3)
            group = advance(group, measured if name == "raw" else est.s, np.zeros(2), GAINS,
                            BIAS, 1e-3)
            free[name] += not group.capped
            fed[name] += group.reference(0).a * 1e-3  # arm 1's fed-forward speed [m/s]
        assert abs(group.c - still[1] / 0.5) < 5e-4
    assert free["raw"] > 1500 and fed["raw"] > 10.0
    assert free["estimate"] < 30 and fed["estimate"] < 1.0


def test_the_examples_of_the_synchronised_step_run():
    result = doctest.testmod(sync)
    assert result.attempted >= 10 and result.failed == 0
