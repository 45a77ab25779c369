"""In the loop (issue 10 §1): a camera that reports a located workpiece outside the task's
region, or NaN, puts arm 1 in a safe stop instead of moving it there, with the reference
controller and with both generated ones; the run ends with status ``safe_stop`` and says why.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from codegen.controller_program import FLAG_TARGET_RANGE
from eventplan.experiment.runner import (
    SAFE_STOP_HOLD_S,
    CodeKind,
    RunConfig,
    RunStatus,
    run_task,
)
from eventplan.task import load_task
from verification.sim.world import TwoArmWorld

pytestmark = [pytest.mark.sim, pytest.mark.slow]

#: 1 m above the region's top face (finite, reachable by nothing the task allows).
_OUTSIDE = np.array([0.40, 0.45, 1.35])


@pytest.mark.cc
@pytest.mark.parametrize(("code", "seen"), [
    (CodeKind.REFERENCE, "nan"), (CodeKind.REFERENCE, "outside"),
    (CodeKind.GENERATED_C, "nan"), (CodeKind.GENERATED_C, "outside"),
    (CodeKind.GENERATED_PYTHON, "nan"), (CodeKind.GENERATED_PYTHON, "outside"),
])
def test_a_bad_located_target_stops_arm_1_instead_of_moving_it(monkeypatch, code, seen):
    located = TwoArmWorld.locate_workpiece

    def faulty_camera(self):
        event = located(self)
        if event.position_m is None:
            return event
        position = _OUTSIDE.copy() if seen == "outside" else np.array(event.position_m)
        if seen == "nan":
            position[1] = math.nan
        return dataclasses.replace(event, position_m=position)

    monkeypatch.setattr(TwoArmWorld, "locate_workpiece", faulty_camera)
    task = load_task("carry")
    result = run_task(task, RunConfig(code=code, workpieces=1, max_time_s=5.0))
    assert result.status is RunStatus.SAFE_STOP, (result.status, result.reason)
    assert result.reason is not None and result.reason.startswith(
        f"t1: arm1 held in a safe stop for {SAFE_STOP_HOLD_S:g} s (")
    assert ("is not finite" if seen == "nan" else "is outside workpiece.region_m") \
        in result.reason
    if code is CodeKind.REFERENCE:
        assert "(the reference controller)" in result.reason
    else:  # the generated step itself raised the flag, and nothing else
        assert f"(the generated step, flags {FLAG_TARGET_RANGE})" in result.reason
    assert result.events == () and not result.success
    assert result.to_dict()["status"] == "safe_stop"
    # arm 1 stayed where it was: the brake, no motion towards the target
    tool1 = np.stack([result.trace[f"tool1_{axis}"] for axis in "xyz"], axis=1)
    assert len(tool1) >= 40
    assert float(np.max(np.linalg.norm(tool1 - tool1[0], axis=1))) < 1e-4
    assert result.sim_time_s <= SAFE_STOP_HOLD_S + 0.01
