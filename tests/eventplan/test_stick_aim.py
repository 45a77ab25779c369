"""Where the stick is put to block a moving link (eventplan.experiment.stick_aim)."""

from __future__ import annotations

import numpy as np
import pytest

from eventplan.controller.law import event_reference
from eventplan.controller.paths import plan_arm_path
from eventplan.controller.sync import advance, start_group
from eventplan.experiment.stick_aim import (
    CLEARANCE_M,
    StickAim,
    _arm_segments,
    _cleared,
    _directions,
    _frames_at,
    _least_gap,
    _segment_gap,
    _tip,
    _way_in_is_clear,
    aim_across_motion,
    aim_at_planned_link,
    coast_event_s,
    coast_group_c,
)
from eventplan.task import load_task
from eventplan.task.reach import arm_model
from verification.robot.urdf import COLLISION_RADII
from verification.sim.config import StickConfig
from verification.sim.world import link_axis_point


def test_the_stick_lies_across_the_motion_and_the_link_ahead_of_the_point():
    point, base = np.array([0.4, 0.3, 0.7]), np.zeros(3)
    motion, axis = np.array([0.0, 1.0, 0.0]), np.array([1.0, 0.0, -1.0])
    aim = aim_across_motion(point, 2.0 * motion, base, 0.05, 0.015, link_axis=axis)
    assert abs(aim.direction @ motion) < 1e-12 and abs(aim.direction @ axis) < 1e-12
    assert np.linalg.norm(aim.direction) == pytest.approx(1.0)
    assert aim.direction[2] < 0  # steep: from above, not up from the table
    assert np.allclose(aim.target_m, point + motion * (0.05 + 0.015 + CLEARANCE_M))
    assert aim.depth_m > 0.05  # past the link's axis: it covers the link's section
    flat = aim_across_motion(point, motion, base, 0.05, 0.015)  # no axis: horizontal
    assert flat.direction[2] == 0.0 and flat.direction @ (base - point) > 0  # inwards


def test_coasting_eq_6_7_is_the_law_s_path_equation():
    limits_path = plan_arm_path("arm1", np.eye(4), _pose([0.3, 0.0, 0.0]),
                                load_task("carry").events["t1"].limits)
    assert limits_path is not None
    gains, bias = load_task("carry").events["t1"].gains, load_task("carry").events["t1"].bias
    s, rate, dt = 0.05, 0.2, 1e-3
    ref = event_reference(limits_path, s, bias)  # the controller's own reference
    u = ref.a + gains.k_v * (ref.v - rate)
    assert coast_event_s(limits_path, s, rate, gains, bias, dt, dt) == \
        pytest.approx(s + rate * dt + 0.5 * u * dt**2, rel=1e-12)
    ahead = [coast_event_s(limits_path, 0.0, 0.0, gains, bias, h, dt) for h in (0.2, 0.5, 1.0)]
    assert 0.0 < ahead[0] < ahead[1] < ahead[2] < limits_path.s_f  # the bias starts it
    assert coast_event_s(limits_path, 0.0, 0.0, gains, bias, 30.0, dt) == \
        pytest.approx(limits_path.s_f, abs=1e-6)  # the terminal rule: never past s_f


def test_coasting_the_common_reference_keeps_every_arm_on_it():
    row = load_task("carry").events["t3"]
    p1 = plan_arm_path("arm1", np.eye(4), _pose([0.2, 0.0, 0.0]), row.limits)
    p2 = plan_arm_path("arm2", _pose([0, 1, 0]), _pose([0, 1, 0.1]), row.limits)
    group = start_group("t3", [p1, p2], row.limits)
    c = coast_group_c(group, row.gains, row.bias, 0.5, 1e-3)
    g = group
    for _ in range(500):
        g = advance(g, np.array(g.action.ratios) * g.c, np.array(g.action.ratios) * g.c_dot,
                    row.gains, row.bias, 1e-3)
        assert not g.capped
    assert c == g.c and 0.0 < c < group.action.l_max


def _pose(position, rotation=None):
    T = np.eye(4)
    if rotation is not None:
        T[:3, :3] = rotation
    T[:3, 3] = position
    return T


@pytest.mark.parametrize("link_name, link, fraction, offset", [
    ("forearm", 3, 0.5, (-0.3, 0.0, -0.3)), ("wrist", 5, 0.0, (-0.3, 0.0, -0.3)),
    ("upper_arm", 2, 0.5, (-0.3, -0.3, -0.3)), ("upper_arm", 2, 0.5, (-0.3, 0.0, -0.3))])
def test_the_aimed_stick_is_clear_when_it_stops_and_in_the_way_after(link_name, link, fraction,
                                                                    offset):
    """The arm at s_settled clears the stick; further along its path it would run into it."""
    task = load_task("carry")
    arm = task.arms[0]
    model = arm_model(arm)
    start = task.poses["handover_1"].transform()
    start[:3, 3] += offset  # a move up (and across) to the handover
    path = plan_arm_path("arm1", start, task.poses["handover_1"].transform(),
                         task.events["t3"].limits)
    assert path is not None
    frames_now = _frames_at(model, arm.ik_config, path, 0.02)
    assert frames_now is not None
    stick = StickConfig()
    radius = COLLISION_RADII["upper_arm" if link_name == "upper_arm" else "forearm"]
    approach = 0.15
    aim = aim_at_planned_link(model, arm.ik_config, path, 0.02, 0.15, 0.17, link, fraction,
                              link_axis_point(frames_now, link, fraction), arm.base_m, radius,
                              stick, approach)
    if offset[1] == 0.0 and link_name == "upper_arm":
        # a move in the plane of the arm's shoulder hardly swings the upper arm: no stick
        # ahead of it is in the way, and the caller puts it against the link instead
        assert aim is None
        return
    assert isinstance(aim, StickAim)
    tip = aim.target_m + aim.depth_m * aim.direction

    def least_gap(s: float, tip: np.ndarray = tip) -> float:
        frames = _frames_at(model, arm.ik_config, path, s)
        assert frames is not None
        back = tip - stick.length_m * aim.direction
        return min(_segment_gap(a, b, back, tip) - r - stick.radius_m
                   for a, b, r in _arm_segments(frames))

    assert least_gap(0.15) >= CLEARANCE_M - 1e-9
    assert min(least_gap(s) for s in np.linspace(0.17, path.s_f, 30)) < 0.0
    # on its way in (appearing ``approach`` before its target, its hand at constant speed)
    # it misses the arm as the plan moves it from 0.02 to 0.15
    travel = approach + aim.depth_m
    for x in np.linspace(0.0, 1.0, 41):
        assert least_gap(0.02 + x * 0.13,
                         aim.target_m + (x * travel - approach) * aim.direction) >= -1e-3, x


def test_a_stick_that_would_touch_the_arm_is_moved_on_along_the_motion():
    task = load_task("carry")
    arm = task.arms[0]
    model = arm_model(arm)
    frames = _frames_at(model, arm.ik_config, plan_arm_path(
        "arm1", np.eye(4), task.poses["handover_1"].transform(), task.events["t3"].limits),
        1e9)
    assert frames is not None
    stick = StickConfig()
    point = link_axis_point(frames, 3, 0.5)
    axis = link_axis_point(frames, 3, 1.0) - link_axis_point(frames, 3, 0.0)
    motion = np.cross(axis, [0.0, 0.0, 1.0])
    touching = aim_across_motion(point, motion, arm.base_m, 0.0, 0.0, link_axis=axis)
    assert _least_gap(_tip(touching), touching.direction, frames, stick) < 0.0  # through it
    cleared = _cleared(touching, motion, frames, stick)
    assert _least_gap(_tip(cleared), cleared.direction, frames, stick) >= CLEARANCE_M
    moved = cleared.target_m - touching.target_m
    assert np.linalg.norm(np.cross(moved, motion)) < 1e-9 * np.linalg.norm(moved)
    assert moved @ motion > 0 and np.allclose(cleared.direction, touching.direction)


def test_a_stick_whose_way_in_crosses_the_arm_is_not_clear():
    """A stick that rests just past the forearm, clear of it, came in through it (its body
    trails 0.6 m behind its tip): not clear. The same stick resting before the forearm, or
    beside it, is; so is one against an arm out of the IK's reach (no frames to check)."""
    task = load_task("carry")
    arm = task.arms[0]
    frames = _frames_at(arm_model(arm), arm.ik_config, plan_arm_path(
        "arm1", np.eye(4), task.poses["handover_1"].transform(), task.events["t3"].limits),
        1e9)
    assert frames is not None
    stick, approach = StickConfig(), 0.15
    point = link_axis_point(frames, 3, 0.5)
    axis = link_axis_point(frames, 3, 1.0) - link_axis_point(frames, 3, 0.0)
    d = np.cross(axis, [0.0, 0.0, 1.0])
    d /= np.linalg.norm(d)
    way = [frames] * 17
    off = COLLISION_RADII["forearm"] + stick.radius_m + 0.02
    past = StickAim(point + (stick.length_m + off) * d, d, 0.0)
    assert _least_gap(_tip(past), d, frames, stick) > 0.0  # clear where it stops
    assert not _way_in_is_clear(past, approach, way, stick)  # not on its way there
    before = StickAim(point - off * d, d, 0.0)
    assert _least_gap(_tip(before), d, frames, stick) > 0.0
    assert _way_in_is_clear(before, approach, way, stick)
    beside = StickAim(past.target_m + 0.3 * np.array([0.0, 0.0, 1.0]), d, 0.0)
    assert _way_in_is_clear(beside, approach, way, stick)
    assert _way_in_is_clear(past, approach, [None] * 17, stick)


def test_the_stick_s_other_ways_in_never_come_from_below():
    motion = np.array([1.0, 0.0, 0.0])
    flat = np.array([0.0, -1.0, 0.0])
    tries = _directions(flat, motion)
    assert np.allclose(tries[0], flat)
    assert np.allclose(tries[1], [0.0, 0.0, -1.0])  # from above, across the motion
    assert np.allclose(tries[2], -flat)
    down = np.array([0.0, 0.0, -1.0])
    assert not any(t[2] > 0.5 for t in _directions(down, motion))
    assert all(abs(t @ motion) < 1e-12 for t in _directions(flat, motion))
