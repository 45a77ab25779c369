"""The task model: the shipped carry task loads, and every broken rule is named precisely."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from eventplan.task import BUILTIN_TASKS, Motion, TaskError, load_task
from eventplan.task.certify import certify, payload_start_interval
from eventplan.task.loader import check_region_reach
from eventplan.task.reach import JOINT_MARGIN_RAD, check_reach
from petrikit.models import carry_feedback
from petrikit.pnml import write_pnml_file

CARRY = BUILTIN_TASKS["carry"].read_text()


def test_the_shipped_carry_task():
    task = load_task("carry")
    assert task.name == "carry" and task.source == "builtin:carry"
    assert [a.name for a in task.arms] == ["arm1", "arm2"]
    assert set(task.events) == set(carry_feedback().transition_ids)
    assert [t for t, e in task.events.items() if e.synchronised] == ["t3", "t4"]
    assert task.events["t3"].steps[0].motion is Motion.CARTESIAN
    assert task.events["t3"].steps[0].targets == ("handover_1", "handover_2")
    # a row's own limits override the defaults key by key
    assert task.events["t2"].limits.v_max == 0.1 and task.events["t2"].limits.u_max == 16.0
    assert task.events["t1"].limits.v_max == 0.4
    np.testing.assert_allclose(task.arm("arm2").base[:3, 3], [1.6, 0, 0])
    np.testing.assert_allclose(task.arm("arm2").base[:3, 0], [-1, 0, 0], atol=1e-15)


def test_a_vision_pose_is_filled_from_the_located_workpiece():
    pose = load_task("carry").poses["above_pick"]
    T = pose.transform(np.array([0.4, 0.45, 0.3]))
    np.testing.assert_allclose(T[:3, 3], [0.4, 0.45, 0.4])
    np.testing.assert_allclose(T[:3, 2], [0, 0, -1], atol=1e-15)  # the tool points down
    with pytest.raises(TaskError, match="filled from vision"):
        pose.transform()


def _load(tmp_path, text, **checks):
    path = tmp_path / "task.toml"
    path.write_text(text)
    return load_task(path, **({"certify_gains": False} | checks))


def _replace(old: str, new: str) -> str:
    assert old in CARRY, old
    return CARRY.replace(old, new, 1)


@pytest.mark.parametrize(("text", "message"), [
    (_replace('name = "carry"', 'name = "carry"\ncolour = "red"'),
     "task.colour: unknown key (misspelt?)"),
    (CARRY[:CARRY.index("[events.t7]")],
     "events: no row for transition t7 of the net (every transition needs one)"),
    (_replace("[events.t7]", "[events.t9]"), "events.t9: not a transition of the net"),
    (_replace("limits = { v_max = 0.4,", "limits = { v_max = -0.4,"),
     "defaults.limits.v_max: should be > 0, got -0.4"),
    (_replace("limits = { v_max = 0.4,", "limits = { v_max = nan,"),
     "defaults.limits.v_max: should be finite, got nan"),
    (_replace("k_v = 12.0", 'k_v = "fast"'), "defaults.gains.k_v: should be a number, got 'fast'"),
    (_replace('to = { arm1 = "above_pick" }', 'to = { arm1 = "release" }'),
     "events.t1.steps[0].to.arm1: pose 'release' belongs to arm2, not arm1"),
    (_replace('to = { arm1 = "above_pick" }', 'to = { arm1 = "nowhere" }'),
     "events.t1.steps[0].to.arm1: no pose named 'nowhere' under [poses]"),
    (_replace('to = { arm1 = "above_pick" }', 'to = { arm2 = "release" }'),
     "events.t1.steps[0].to.arm2: not an arm of this event (arm1)"),
    (_replace('[events.t3]   # both arms move to the handover position (synchronised)\n'
              'arms = ["arm1", "arm2"]\nsynchronised = true',
              '[events.t3]\narms = ["arm1", "arm2"]\nsynchronised = false'),
     "events.t3.synchronised: false, but a step moves several arms along paths"),
    (_replace('{ motion = "vision" }', '{ motion = "teleport" }'),
     "events.t0.steps[0].motion: 'teleport' is not one of cartesian, joint"),
    (_replace('net = "carry-feedback"', 'net = "carry-fast"'),
     "task.net: 'carry-fast' is neither a built-in net"),
    (_replace('net = "carry-feedback"', 'net = "missing.pnml"'), "missing.pnml: cannot read"),
    (_replace('ik_config = "run"', 'ik_config = "up"'), "arms[0].ik_config: 'up' should be"),
    (_replace('arm1 = "idle_1"', 'arm1 = "above_pick"'),
     "idle.arm1: the idle pose 'above_pick' cannot be filled from vision"),
    (_replace('base_m = [1.6, 0.0, 0.0]', 'base_m = [1.6, 0.0]'),
     "arms[1].base_m: should be a list of 3 numbers, got [1.6, 0.0]"),
    (_replace('name = "arm2"', 'name = "arm1"'), "arms: arm names should be unique"),
    ("[task\nname = 1", "not valid TOML"),
])
def test_a_broken_rule_names_the_key_and_the_rule(tmp_path, text, message):
    with pytest.raises(TaskError) as caught:
        _load(tmp_path, text)
    text = str(caught.value)
    assert text.startswith(str(tmp_path / "task.toml") + ": ")
    assert message in text
    assert "\n" not in text and "Traceback" not in text


def test_a_missing_file(tmp_path):
    with pytest.raises(TaskError, match=re.escape(f"{tmp_path / 'no.toml'}: cannot read")):
        load_task(tmp_path / "no.toml")


def test_the_net_may_be_a_pnml_file_beside_the_task(tmp_path):
    write_pnml_file(carry_feedback(), tmp_path / "carry.pnml")
    task = _load(tmp_path, _replace('net = "carry-feedback"', 'net = "carry.pnml"'))
    assert task.net.transition_ids == carry_feedback().transition_ids


def test_every_pose_of_the_carry_task_is_reached_with_margin():
    reach = check_reach(load_task("carry", check_reach=False))
    assert set(reach) == {"idle_1", "above_pick", "grasp", "handover_1", "handover_2",
                          "release", "idle_2"}
    for pose in reach.values():
        assert pose.margin_rad.min() >= JOINT_MARGIN_RAD


@pytest.mark.parametrize(("position", "rpy", "message"), [
    ("[3.0, 0.0, 0.0]", "[3.141592653589793, 0.0, 0.0]",
     "poses.idle_1: arm1 cannot reach [3.0, 0.0, 0.0] m in configuration 'run' (unreachable)"),
    ("[0.35, -0.35, 1.0]", "[3.141592653589793, 0.0, 0.0]",
     "poses.idle_1: joint 5 of arm1 at -99.1° is 0.9° from its limit; the rule is at least 5°"),
    ("[0.72, 0.0, 0.75]", "[0.0, 1.5707963267948966, 0.0]",
     "poses.idle_1: joint 4 of arm1 at -156.6° is 46.6° outside its limits"),
])
def test_a_pose_out_of_reach_or_near_a_limit_is_refused(tmp_path, position, rpy, message):
    text = _replace('position_m = [0.35, -0.35, 0.85]\nrpy_rad = [3.141592653589793, 0.0, 0.0]',
                    f"position_m = {position}\nrpy_rad = {rpy}")
    with pytest.raises(TaskError, match=re.escape(message)):
        _load(tmp_path, text)
    _load(tmp_path, CARRY)  # the unchanged file loads


def test_the_carry_gains_are_certified_for_every_motion():
    task = load_task("carry")
    certificates = certify(task)
    assert {(c.motion.transition, c.motion.arm) for c in certificates} == {
        ("t1", "arm1"), ("t2", "arm1"), ("t3", "arm1"), ("t3", "arm2"), ("t5", "arm2"),
        ("t6", "arm1"), ("t7", "arm2")}
    for c in certificates:
        assert c.violations(task.events[c.motion.transition].gains.k_v) == []
        assert c.stall_force_n <= c.force_allowed_n and c.stable
    holding = {(c.motion.transition, c.motion.arm): c.motion.holding for c in certificates}
    assert holding[("t3", "arm1")] and holding[("t5", "arm2")] and not holding[("t1", "arm1")]
    # the payload mass errors each held motion starts with: t3 goes up (any heavier model
    # helps it), t5 down (a model 15.2 % heavy holds it at its start; the closed loop agrees,
    # tests/verification/test_stability_payload.py)
    starts = {(c.motion.transition, c.motion.arm): c.payload_start for c in certificates}
    assert {k for k, v in starts.items() if v is not None} == {("t3", "arm1"), ("t5", "arm2")}
    t3, t5 = starts[("t3", "arm1")], starts[("t5", "arm2")]
    assert t3.high == math.inf and t3.low == -1.0 and t3.slope_m_s2 > 0
    assert t5.low == -1.0 and 0.15 < t5.high < 0.155 and t5.slope_m_s2 < 0
    assert payload_start_interval(certificates) == (-1.0, t5.high)
    by_motion = {(d["transition"], d["arm"]): d for d in (c.to_dict() for c in certificates)}
    assert by_motion[("t1", "arm1")]["payload_start"] is None
    assert by_motion[("t3", "arm1")]["payload_start"]["high"] == "inf"


@pytest.mark.parametrize(("gains", "message"), [
    ("k_p = 900.0, k_v = 60.0",
     "events.t1: gains not certified for arm1 idle_1 -> above_pick: blocked-arm force 21.6 kg"),
    ("k_p = 4.0, k_v = 3.0", "k_v = 3 1/s should exceed sqrt(u_m) = 4 1/s"),
])
def test_gains_that_fail_the_analysis_are_refused_unless_allowed(tmp_path, gains, message):
    text = _replace("gains = { k_p = 36.0, k_v = 12.0,", "gains = { " + gains + ",")
    with pytest.raises(TaskError, match=re.escape(message)) as caught:
        _load(tmp_path, text, certify_gains=True)
    assert str(caught.value).endswith("(--allow-unsafe runs it anyway)")
    _load(tmp_path, text, certify_gains=True, allow_unsafe=True)


# --------------------------------------------------------------------------- the vision region

_REGION = "region_m = { min = [0.32, 0.37, 0.25], max = [0.48, 0.53, 0.35] }"


def test_the_carry_task_declares_where_the_camera_may_locate_a_workpiece():
    task = load_task("carry", certify_gains=False)
    region = task.workpiece.region
    assert region is not None
    np.testing.assert_array_equal(region.min_m, [0.32, 0.37, 0.25])
    np.testing.assert_array_equal(region.max_m, [0.48, 0.53, 0.35])
    assert region.contains(task.workpiece.start_m)
    # both vision poses at each of the 27 points of the box's grid, with the 5° margin
    assert check_region_reach(task) == 2 * 27


@pytest.mark.parametrize(("region", "message"), [
    ("", "workpiece.region_m: missing (required: poses above_pick, grasp are filled from "
         "vision)"),
    ("region_m = { min = [0.32, 0.37, 0.25], max = [0.48, 0.53, 0.25] }",
     "workpiece.region_m.max: [0.48, 0.53, 0.25]: the z range [0.25, 0.25] m should have "
     "min < max"),
    ("region_m = { min = [0.32, 0.37], max = [0.48, 0.53, 0.35] }",
     "workpiece.region_m.min: should be a list of 3 numbers, got [0.32, 0.37]"),
    ("region_m = { min = [0.32, 0.37, nan], max = [0.48, 0.53, 0.35] }",
     "workpiece.region_m.min: should be finite, got [0.32, 0.37, nan]"),
    ("region_m = { min = [0.32, 0.37, 0.25], max = [0.48, 0.53, 0.35], margin = 1 }",
     "workpiece.region_m.margin: unknown key (misspelt?)"),
    ("region_m = [0.32, 0.48]", "workpiece.region_m should be a table, got [0.32, 0.48]"),
    ("region_m = { min = [0.42, 0.37, 0.25], max = [0.48, 0.53, 0.35] }",
     "workpiece.region_m: the box [0.42, 0.37, 0.25] .. [0.48, 0.53, 0.35] m should hold "
     "start_m = [0.4, 0.45, 0.3]"),
])
def test_a_bad_region_names_the_key_and_the_rule(tmp_path, region, message):
    with pytest.raises(TaskError) as caught:
        _load(tmp_path, _replace(_REGION, region), check_reach=False)
    assert message in str(caught.value) and "\n" not in str(caught.value)


def test_a_region_out_of_reach_is_refused_at_the_point_that_is(tmp_path):
    # 0.4 m deep into the table's side: the grasp from above is still reached at start_m,
    # not at the box's low corners
    text = _replace(_REGION, "region_m = { min = [0.32, 0.37, -0.8], max = [0.48, 0.53, 0.35] }")
    with pytest.raises(TaskError) as caught:
        _load(tmp_path, text)
    message = str(caught.value)
    assert message.startswith(f"{tmp_path / 'task.toml'}: workpiece.region_m: with the "
                              "workpiece located at [0.32, 0.37, -0.8] m, ")
    assert "poses.above_pick" in message or "poses.grasp" in message
    _load(tmp_path, text, check_reach=False)  # the rule is the reach check's
