"""The event-based law's bound on its velocity reference, printed into the generated step.

``eventplan.controller.law.bounded_velocity_reference`` holds ``V_d + (k_p / k_v)(X_d - X)``
within ``speed_limit_m_s`` (the runner's ``speed_bound`` for an unsynchronised step); the
generated step (C and Python) prints the same operations from the step datum
``speed_limit`` (0: none). Beside its path the two must agree (C = Python bit for bit, the
reference within 1e-12) where eq. 6 as printed would differ by far more; the other modes
ignore the limit, and a limit that is not finite or negative is a bad input.
"""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pytest

from codegen.controller_c import print_controller_c
from codegen.controller_model import step_data
from codegen.controller_program import FLAG_BAD_INPUT
from codegen.errors import CodegenError
from eventplan.controller.back_to_back import (
    RELATIVE_TOLERANCE,
    Status,
    back_to_back,
    bound_is_active,
    carry_steps,
    compare,
    path_configurations,
    reference_step,
)
from eventplan.controller.generated import GeneratedController, arm_step_data, describe
from eventplan.controller.law import Reference, speed_bound
from eventplan.experiment.runner import _time_profile
from eventplan.generated.files import arm_models
from eventplan.generated.gate import _speed_bound_removed, controller_check_inputs
from eventplan.task import load_task
from verification.codecheck.eva import print_controller_harness

pytestmark = pytest.mark.cc


class _Fixture(tuple):
    """A fixture tuple with a short repr."""

    def __repr__(self) -> str:
        return "<carry task: task, models, names, steps>"


@pytest.fixture(scope="module")
def carry():
    task = load_task("carry")
    models, names = arm_models(task)
    return _Fixture((task, models, names, carry_steps(task)))


@pytest.fixture(scope="module")
def controllers(carry, tmp_path_factory):
    """The generated C and Python, and the C with the bound removed (the gate's mutant)."""
    task, models, names, _ = carry
    folder = tmp_path_factory.mktemp("bound")
    region = task.workpiece.region
    sources = print_controller_c(describe(models, names, target_region=region))
    (mutant,) = _speed_bound_removed(sources)
    assert mutant.name.startswith("bound_removed@ep_carry.c:")
    assert mutant.original == "p->speed_limit > 0.0 &&" and mutant.source != sources.source
    unbounded_c = dataclasses.replace(sources, source=mutant.source)
    return _Fixture((
        GeneratedController(models, names, "c", folder / "c", target_region=region),
        GeneratedController(models, names, "python", folder / "py", target_region=region),
        GeneratedController(models, names, "c", folder / "m", code=unbounded_c,
                            target_region=region)))


def _beside(carry, transition: str, offset_m: float) -> tuple:
    """The step of ``transition`` and configurations with the tool offset_m beside its path
    (perpendicular to the segment), at rest."""
    task, models, _, steps = carry
    step = next(s for s in steps if s.transition == transition)
    direction = step.path.segment.direction_cosines
    side = np.cross(direction, [0.0, 0.0, 1.0])
    side = side / np.linalg.norm(side) * offset_m
    configs = path_configurations(models[step.arm], step.path, task.arms[step.arm].ik_config,
                                  n=5, offsets_m=np.tile(side, (5, 1)))
    assert len(configs) >= 3
    return step, configs


def test_the_task_steps_carry_the_runners_bound(carry):
    task, _, _, steps = carry
    for s in steps:
        row = task.events[s.transition]
        expected = None if row.synchronised else speed_bound(row.limits, row.gains, row.bias)
        assert s.path.speed_limit_m_s == expected, s.transition
        assert arm_step_data(s.path, s.gains, s.bias).speed_limit_m_s == (expected or 0.0)
    assert {s.path.speed_limit_m_s is None for s in steps} == {True, False}


def test_beside_the_path_the_generated_step_applies_the_bound(carry, controllers):
    """15 cm beside t1's path the bound is active: the generated C and Python repeat the
    reference; the C without the bound (eq. 6 as printed) is off by more than 1e-3."""
    _, models, _, _ = carry
    c, py, unbounded_c = controllers
    step, configs = _beside(carry, "t1", 0.15)
    model = models[step.arm]
    for q in configs:
        qd = np.zeros(6)
        assert bound_is_active(model, step, q, qd)
        result = compare(c, py, model, step, q, qd)
        assert result.bit_exact and result.flags == 0
        assert result.u_error <= RELATIVE_TOLERANCE and result.tau_error <= RELATIVE_TOLERANCE
        unbounded_c.event_torque(step.arm, step.path, step.gains, step.bias, q, qd)
        _, _, u_ref = reference_step(model, step, q, qd)
        assert np.max(np.abs(np.array(unbounded_c.output()["u"]) - u_ref)) > 1e-3
        # the same path without a limit: eq. 6 as printed, in both
        free = dataclasses.replace(step, path=dataclasses.replace(step.path,
                                                                  speed_limit_m_s=None))
        assert not bound_is_active(model, free, q, qd)
        result = compare(c, py, model, free, q, qd)
        assert result.bit_exact and result.u_error <= RELATIVE_TOLERANCE


def test_on_the_path_the_bound_is_inactive_and_changes_nothing(carry, controllers):
    _, models, _, _ = carry
    c, _, _ = controllers
    step, configs = _beside(carry, "t1", 0.0)
    free = dataclasses.replace(step, path=dataclasses.replace(step.path, speed_limit_m_s=None))
    for q in configs:
        qd = np.zeros(6)
        assert not bound_is_active(models[step.arm], step, q, qd)
        c.event_torque(step.arm, step.path, step.gains, step.bias, q, qd)
        bounded = c.output()
        c.event_torque(free.arm, free.path, free.gains, free.bias, q, qd)
        assert c.output() == bounded


def test_the_other_modes_ignore_the_limit(carry, controllers):
    """A given reference (MODE_REFERENCE) and eq. 5 (MODE_TIME) keep the printed law beside
    the path too, as the reference's task_acceleration does (event_based=False or a
    synchronised step's path without a limit)."""
    task, _, _, _ = carry
    c, _, _ = controllers
    step, configs = _beside(carry, "t1", 0.15)
    free = dataclasses.replace(step.path, speed_limit_m_s=None)
    timed = _time_profile(step.path.s_f, task.events[step.transition].limits)
    ref = Reference(s=0.2, v=0.3, a=0.1)
    for q in configs:
        qd = np.zeros(6)
        outputs = []
        for path in (step.path, free):
            c.reference_torque(step.arm, path, ref, step.gains, q, qd)
            outputs.append(c.output())
            c.time_torque(step.arm, path, timed, 1.0, step.gains, q, qd)
            outputs.append(c.output())
        assert outputs[:2] == outputs[2:]


@pytest.mark.parametrize("bad", [-0.1, math.nan, math.inf])
def test_a_bad_limit_is_refused(carry, controllers, bad):
    """step_data refuses it in one line; a step datum filled by hand with it is the bad
    input safe stop (FLAG_BAD_INPUT) in the C and the Python."""
    _, _, _, steps = carry
    step = steps[0]
    with pytest.raises(CodegenError, match=r"^step speed_limit_m_s .* should be finite and "
                                           r">= 0 \(0: no bound\)$"):
        arm_step_data(dataclasses.replace(step.path, speed_limit_m_s=bad), step.gains,
                      step.bias)
    with pytest.raises(CodegenError, match="speed_limit_m_s"):
        step_data(p0_m=step.path.p0_m, r0=step.path.r0, s_f=step.path.s_f,
                  profile=step.path.profile, direction=step.path.segment.direction_cosines,
                  axis=None, turn_rad_per_m=0.0, gains=(36.0, 12.0, 400.0, 40.0),
                  bias=(0.2, 1.0, 10.0), speed_limit_m_s=bad)
    step_b, configs = _beside(carry, "t1", 0.15)
    c, py, _ = controllers
    for ctl in (c, py):
        struct = ctl._step_struct(step_b.path, step_b.gains, step_b.bias)
        struct.speed_limit = bad
        try:
            ctl.event_torque(step_b.arm, step_b.path, step_b.gains, step_b.bias, configs[0],
                             np.zeros(6))
            assert ctl.last_flags[step_b.arm] & FLAG_BAD_INPUT
        finally:
            struct.speed_limit = float(step_b.path.speed_limit_m_s)


def test_back_to_back_covers_the_bound_and_kills_its_removal(carry, controllers):
    task, models, _, _ = carry
    c, py, unbounded_c = controllers
    good = back_to_back(task, models, c, py, examples=140, advance_examples=1)
    assert good.status is Status.PASS, good.to_dict()
    assert good.mismatches == 0 and max(good.max_u_error, good.max_tau_error) <= 1e-12
    # inputs beside the path, with and without the limit, and the bound active in a share
    assert good.off_path_examples >= 60 and 0 < good.bound_examples < 140
    assert good.bound_active >= 0.2 * good.bound_examples
    assert good.to_dict()["speed_bound"]["active"] == good.bound_active
    bad = back_to_back(task, models, unbounded_c, py, examples=140, advance_examples=1)
    assert bad.status is Status.FAIL and bad.mismatches > 0


def test_the_eva_harness_ranges_the_limit_over_the_tasks_bounds(carry):
    """0, or anywhere from the smallest to the largest speed_bound of the task's
    unsynchronised events with a Cartesian step (the Eva run itself:
    tests/codecheck/test_eva_controller.py)."""
    task, _, _, _ = carry
    model, steps, loads = controller_check_inputs(task)
    bounds = [speed_bound(row.limits, row.gains, row.bias) for t, row in task.events.items()
              if not row.synchronised and any(s.transition == t for s in carry[3])]
    text = print_controller_harness(print_controller_c(model), model, steps, loads)
    (low, high), = re.findall(r"sd\.speed_limit = Frama_C_double_interval\(([^,]+), ([^)]+)\)",
                              text)
    assert (float(low), float(high)) == (min(bounds), max(bounds))
    assert min(bounds) < max(bounds)
    assert "sd.speed_limit = 0.0;" in text
    assert text.count("(void)ep_carry_step(arm, &LOADS[l], &sd, &in, &out);") == 2
