"""The located vision target as an input of the generated controller (issue 10 §1).

A step planned from a located workpiece (the carry task's t1 and t2 of arm 1) takes that
target as an input; the generated step (C and Python) checks it against the task's declared
region with the rule of :meth:`codegen.controller_model.TargetRegion.contains` and, on a NaN,
an infinity or a point outside, stops with ``FLAG_TARGET_RANGE`` and the brake. The reference
pipeline applies the same rule (``eventplan.controller.law.LocatedTarget``): the flags, the
torques and u must agree, in every mode, on targets inside, on the faces, one ulp outside, far
outside, NaN and ±inf.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from codegen.controller_c import print_controller_c
from codegen.controller_model import SAFE_STOP_K_V, TargetRegion, target_region
from codegen.controller_program import (
    FLAG_SATURATED,
    FLAG_TARGET_RANGE,
    SAFE_STOP_MASK,
)
from codegen.controller_py import print_controller_python
from codegen.errors import CodegenError
from eventplan.controller.back_to_back import (
    RELATIVE_TOLERANCE,
    Status,
    back_to_back,
    carry_steps,
    compare,
    path_configurations,
)
from eventplan.controller.generated import GeneratedController, GeneratedPipeline, describe
from eventplan.controller.law import LocatedTarget, Reference, arm_state
from eventplan.experiment.runner import _time_profile
from eventplan.generated.files import arm_models
from eventplan.generated.gate import _target_check_removed
from eventplan.task import load_task

pytestmark = pytest.mark.cc

_KINDS = ("inside", "face", "corner", "above", "below", "far", "nan", "inf", "-inf")


class _Fixture(tuple):
    """A fixture tuple with a short repr (hypothesis prints its arguments)."""

    def __repr__(self) -> str:
        return "<carry task with its region: task, models, vision steps, configurations>"


@pytest.fixture(scope="module")
def carry():
    """The carry task, its arms' models, its vision-planned steps and poses near them."""
    task = load_task("carry")
    models, names = arm_models(task)
    steps = [s for s in carry_steps(task) if s.target_m is not None]
    assert {s.transition for s in steps} == {"t1", "t2"}  # above_pick, grasp: from vision
    configs = [path_configurations(models[s.arm], s.path, task.arms[s.arm].ik_config)
               for s in steps]
    assert all(len(c) >= 5 for c in configs)
    return _Fixture((task, models, names, steps, configs))


@pytest.fixture(scope="module")
def controllers(carry, tmp_path_factory):
    """The generated C and Python, printed with the carry task's region."""
    task, models, names, _, _ = carry
    folder = tmp_path_factory.mktemp("vision")
    region = task.workpiece.region
    return _Fixture((GeneratedController(models, names, "c", folder, target_region=region),
                     GeneratedController(models, names, "python", folder,
                                         target_region=region)))


def _target(region: TargetRegion, data: st.DataObject) -> np.ndarray:
    lo, hi = region.min_m, region.max_m
    point = np.array([data.draw(st.floats(float(a), float(b)), label=f"x{i}")
                      for i, (a, b) in enumerate(zip(lo, hi, strict=True))])
    kind = data.draw(st.sampled_from(_KINDS), label="kind")
    axis = data.draw(st.integers(0, 2), label="axis")
    upper = data.draw(st.booleans(), label="upper face")
    if kind == "face":
        point[axis] = hi[axis] if upper else lo[axis]
    elif kind == "corner":
        point = np.where(np.arange(3) == axis, hi, lo)
    elif kind == "above":
        point[axis] = np.nextafter(hi[axis], np.inf)
    elif kind == "below":
        point[axis] = np.nextafter(lo[axis], -np.inf)
    elif kind == "far":
        point[axis] = data.draw(st.floats(1e-3, 1e6), label="past") + hi[axis]
    elif kind in ("nan", "inf", "-inf"):
        point[axis] = float(kind)
    return point


# --------------------------------------------------------------------------- the rule

def test_the_rule_takes_the_faces_and_refuses_nan_inf_and_outside():
    box = target_region([0.0, -1.0, 0.5], [1.0, 1.0, 0.75])
    assert box.contains([0.0, -1.0, 0.5]) and box.contains([1.0, 1.0, 0.75])
    assert box.contains(np.array([0.5, 0.0, 0.6]))
    assert not box.contains([np.nextafter(1.0, 2.0), 0.0, 0.6])
    assert not box.contains([0.5, 0.0, np.nextafter(0.5, 0.0)])
    for bad in (math.nan, math.inf, -math.inf):
        assert not box.contains([0.5, bad, 0.6])
    assert not box.contains([0.5, 0.0]) and not box.contains([[0.5, 0.0, 0.6]])
    assert box.grid(3).shape == (27, 3)
    assert {tuple(p) for p in box.grid(2)} == {(x, y, z) for x in (0.0, 1.0)
                                              for y in (-1.0, 1.0) for z in (0.5, 0.75)}
    # no region declared: nothing is accepted
    assert not LocatedTarget(np.array([0.5, 0.0, 0.6]), None).accepted


@pytest.mark.parametrize(("lo", "hi", "message"), [
    ([0.0, 0.0, 0.0], [1.0, 0.0, 1.0], r"region's y range \[0, 0\] m should have min < max"),
    ([0.0, 0.0], [1.0, 1.0, 1.0], r"min_m has shape \(2,\), should be \(3,\)"),
    ([0.0, 0.0, math.nan], [1.0, 1.0, 1.0], "min_m = .* should be finite"),
])
def test_a_region_is_a_box_of_finite_corners(lo, hi, message):
    with pytest.raises(CodegenError, match=message):
        target_region(lo, hi)


# --------------------------------------------------------------------------- the text

def test_the_region_is_printed_as_const_tables_and_hashed(carry):
    task, models, names, _, _ = carry
    region = task.workpiece.region
    model = describe(models, names, target_region=region)
    c = print_controller_c(model)
    assert "static const double T_TARGET_MIN[3] = {0.32, 0.37, 0.25};" in c.source
    assert "static const double T_TARGET_MAX[3] = {0.48, 0.53, 0.35};" in c.source
    assert ("isfinite(inp->target[i]) && T_TARGET_MIN[i] <= inp->target[i] && "
            "inp->target[i] <= T_TARGET_MAX[i]") in c.source
    assert f"#define EP_CARRY_FLAG_TARGET_RANGE {FLAG_TARGET_RANGE}" in c.header
    assert f"#define EP_CARRY_SAFE_STOP_MASK {SAFE_STOP_MASK}" in c.header
    py = print_controller_python(model)
    assert "T_TARGET_MIN = (0.32, 0.37, 0.25,)" in py
    assert f"FLAG_TARGET_RANGE = {FLAG_TARGET_RANGE}" in py
    # a safe stop, and a bit of its own
    assert FLAG_TARGET_RANGE & SAFE_STOP_MASK and not FLAG_SATURATED & SAFE_STOP_MASK
    assert FLAG_TARGET_RANGE & (SAFE_STOP_MASK & ~FLAG_TARGET_RANGE) == 0
    # the region is part of what the digest hashes
    bare = describe(models, names)
    moved = describe(models, names, target_region=target_region(
        region.min_m, region.max_m + np.array([0.0, 0.0, 0.01])))
    assert len({model.digest(), bare.digest(), moved.digest()}) == 3
    # without a region: an empty box, so that no target is inside
    assert "static const double T_TARGET_MIN[3] = {1.0, 1.0, 1.0};" in \
        print_controller_c(bare).source


# --------------------------------------------------------------------------- back to back

@given(data=st.data(), mode=st.sampled_from(["event", "reference", "hold", "time"]))
def test_c_python_and_reference_agree_on_any_located_target(carry, controllers, data, mode):
    task, models, _, steps, configs = carry
    c, py = controllers
    region = task.workpiece.region
    k = data.draw(st.integers(0, len(steps) - 1), label="step")
    step = steps[k]
    q = configs[k][data.draw(st.integers(0, len(configs[k]) - 1), label="pose")]
    q = q + np.array(data.draw(st.lists(st.floats(-0.02, 0.02), min_size=6, max_size=6),
                               label="dq"))
    qd = np.array(data.draw(st.lists(st.floats(-0.5, 0.5), min_size=6, max_size=6), label="qd"))
    target = LocatedTarget(_target(region, data), region)
    ref = Reference(data.draw(st.floats(0.0, step.path.s_f), label="s"),
                    data.draw(st.floats(-0.4, 0.4), label="v"),
                    data.draw(st.floats(-1.0, 1.0), label="a"))
    position, rotation = step.path.pose_at(step.path.s_f)
    hold = np.eye(4)
    hold[:3, :3], hold[:3, 3] = rotation, position
    profile = _time_profile(step.path.s_f, task.events[step.transition].limits)
    t_s = data.draw(st.floats(0.0, 1.2 * profile.duration_s), label="t_s")
    result = compare(c, py, models[step.arm], step, q, qd, mode, ref, hold, profile, t_s,
                     target)
    assert result.bit_exact, "the generated C and Python differ"
    assert result.target_flag_agrees, (target.position_m, result)
    assert result.tau_error <= RELATIVE_TOLERANCE and result.u_error <= RELATIVE_TOLERANCE, \
        result
    out = c.output()
    assert np.all(np.isfinite(out["tau"]))
    if target.accepted:
        assert result.flags & SAFE_STOP_MASK == 0, result
    else:
        assert result.flags & SAFE_STOP_MASK == FLAG_TARGET_RANGE, result
        # the brake: zero commanded motion along the path, the same u as the reference's
        np.testing.assert_array_equal(out["u"], -SAFE_STOP_K_V * np.array(out["twist"]))


def test_without_a_target_nothing_changes_and_without_a_region_every_target_stops(carry,
                                                                                 tmp_path):
    task, models, names, steps, configs = carry
    step, q, qd = steps[0], configs[0][2], np.zeros(6)
    inside = np.asarray(task.workpiece.start_m, dtype=float)
    for target in ("c", "python"):
        bare = GeneratedController(models, names, target, tmp_path)
        bare.event_torque(step.arm, step.path, step.gains, step.bias, q, qd)
        assert bare.output()["flags"] & SAFE_STOP_MASK == 0
        bare.event_torque(step.arm, step.path, step.gains, step.bias, q, qd, inside)
        assert bare.output()["flags"] & SAFE_STOP_MASK == FLAG_TARGET_RANGE


def test_back_to_back_covers_the_targets_and_kills_the_check_removed(carry, controllers,
                                                                     tmp_path):
    task, models, names, _, _ = carry
    c, py = controllers
    good = back_to_back(task, models, c, py, examples=60, advance_examples=4)
    assert good.status is Status.PASS, good.to_dict()
    figures = good.to_dict()["targets"]
    assert figures["flag_mismatches"] == 0
    assert 0 < figures["refused"] < figures["examples"] == 18  # both verdicts drawn
    # the gate's named mutant: FLAG_TARGET_RANGE never set
    sources = print_controller_c(describe(models, names, target_region=task.workpiece.region))
    (mutant,) = _target_check_removed(sources)
    assert mutant.name.startswith("check_removed@ep_carry.c:")
    bad_c = GeneratedController(models, names, "c", tmp_path,
                                code=dataclasses.replace(sources, source=mutant.source),
                                target_region=task.workpiece.region)
    bad = back_to_back(task, models, bad_c, py, examples=60, advance_examples=4)
    assert bad.status is Status.FAIL and bad.target_flag_mismatches == bad.targets_refused > 0


def test_the_pipeline_passes_the_target_and_refuses_another_tasks_region(carry, tmp_path):
    task, models, names, steps, configs = carry
    region = task.workpiece.region
    step = steps[0]
    state = arm_state(models[step.arm], configs[0][2], np.zeros(6))
    located = LocatedTarget(np.array([0.4, math.nan, 0.3]), region)
    pipeline = GeneratedPipeline(models, names, "python", tmp_path, target_region=region)
    ref = pipeline.event_reference(step.path, 0.0, step.bias)
    command = pipeline.task_acceleration(step.path, ref, state, step.gains, target=located)
    assert command.kind == "event" and command.target_m is not None
    assert np.isnan(command.target_m[1])
    tau, _ = pipeline.arm_torque(models[step.arm], state, command)
    assert pipeline.last_flags[step.arm] & SAFE_STOP_MASK == FLAG_TARGET_RANGE
    assert np.all(np.isfinite(tau))
    hold = pipeline.hold_acceleration(state.pose, state, step.gains, located)
    assert hold.kind == "hold" and hold.target_m is not None
    assert pipeline.task_acceleration(step.path, ref, state, step.gains).target_m is None
    # code printed without the task's region cannot check the task's targets
    bare = GeneratedPipeline(models, names, "python", tmp_path)
    with pytest.raises(ValueError, match="not the one printed into the generated controller"):
        bare.task_acceleration(step.path, ref, state, step.gains, target=located)
