"""The settle clause of the completion rule: a path step also ends when its arm has come to rest
at the end of its path within the delivery tolerance (a steady error across the path that the
law leaves under a model error), and only then."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from eventplan.campaign.draw import CampaignRanges, draw_run
from eventplan.commands.run import format_run
from eventplan.controller.law import ArmState
from eventplan.controller.paths import plan_arm_path
from eventplan.experiment.runner import (
    COMPLETION_ANGLE_RAD,
    COMPLETION_TOL_M,
    DELIVERY_TOL_M,
    SETTLE_S,
    STOPPED_SPEED_M_S,
    _Run,
    run_task,
)
from eventplan.task import load_task
from trajgen.paths import rotation_about


def _pose(point) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = point
    return T


START, GOAL = np.array([0.72, 0.0, 0.75]), np.array([1.20, 0.45, 0.35])
PATH = plan_arm_path("arm2", _pose(START), _pose(GOAL), load_task("carry").events["t5"].limits,
                     None)
TANGENT = (GOAL - START) / np.linalg.norm(GOAL - START)
ACROSS = np.cross(TANGENT, [0.0, 0.0, 1.0]) / np.linalg.norm(np.cross(TANGENT, [0.0, 0.0, 1.0]))


def _state(position, velocity=(0.0, 0.0, 0.0), rotation=None) -> ArmState:
    return ArmState(np.zeros(6), np.zeros(6), np.asarray(position, float),
                    np.eye(3) if rotation is None else rotation, np.asarray(velocity, float),
                    np.zeros(3))


def _settled(state: ArmState, event_based: bool = True) -> bool:
    assert PATH is not None
    goal = PATH.pose_at(PATH.s_f)
    return _Run._settled(PATH, goal, state, PATH.measure(state.position_m, state.rotation),
                         event_based)


def test_an_arm_at_rest_beside_its_goal_has_settled():
    assert PATH is not None and np.allclose(PATH.pose_at(PATH.s_f)[0], GOAL)
    assert _settled(_state(GOAL + 0.002 * ACROSS))
    assert _settled(_state(GOAL + 0.9 * DELIVERY_TOL_M * ACROSS))
    # past the end of the path k_p alone pulls back, as across it: the end is reached
    assert _settled(_state(GOAL + 0.5 * COMPLETION_TOL_M * TANGENT + 0.002 * ACROSS))
    assert _settled(_state(GOAL + 0.0013 * TANGENT + 0.0027 * ACROSS))
    # short of it within the tolerance
    assert _settled(_state(GOAL - 0.8 * COMPLETION_TOL_M * TANGENT + 0.0015 * ACROSS))


@pytest.mark.parametrize("state, why", [
    (_state(GOAL + 0.002 * ACROSS, 2 * STOPPED_SPEED_M_S * ACROSS), "still moving"),
    (_state(GOAL - 2 * COMPLETION_TOL_M * TANGENT), "short of the goal along the path"),
    (_state(GOAL + 1.1 * DELIVERY_TOL_M * ACROSS), "beyond the delivery tolerance"),
    (_state(GOAL + 0.002 * ACROSS,
            rotation=rotation_about(ACROSS, np.array([2 * COMPLETION_ANGLE_RAD]))[0]),
     "turned off its goal"),
    (_state(np.full(3, math.nan)), "not finite"),
    (_state(GOAL, np.full(3, math.nan)), "speed not finite"),
])  # fmt: skip
def test_an_arm_not_at_rest_at_the_end_of_its_path_has_not_settled(state, why):
    assert not _settled(state), why
    if why != "short of the goal along the path":
        assert not _settled(state, event_based=False), why


def test_the_time_based_arm_short_along_its_run_out_plan_has_settled():
    """Eq. 5's reference is at the goal once its plan has run out (the runner's test): short of
    it along the path k_p alone holds the arm back, as across it (the +17 % payload run: 1.4 mm
    short along, 2.6 mm across). Eq. 6-7 would still drive it on there."""
    state = _state(GOAL - 0.0014 * TANGENT + 0.0026 * ACROSS)
    assert _settled(state, event_based=False)
    assert not _settled(state, event_based=True)


@pytest.mark.sim
@pytest.mark.slow
def test_a_payload_mass_error_no_longer_stalls_the_delivery():
    """Campaign seed 1, run 4 (the controller's payload 8.9 % heavy, arm 1's forearm blocked
    for 8.7 s): arm 2 came to rest in t5 1.7 mm from the release pose (0.8 mm short along the
    path, 1.5 mm across it) and the run waited there until the time limit, with nothing
    delivered. Now t5 ends settled after SETTLE_S at rest, and the workpiece is delivered."""
    spec = draw_run(1, 4, CampaignRanges(max_time_s=90.0, block_duration_s=(0.5, 20.0)))
    assert spec.config.payload_mass_error == pytest.approx(0.0894, abs=1e-4)
    r = run_task(load_task("carry"), replace(spec.config, max_time_s=45.0))
    assert r.success, r.reason
    (settled,) = r.settled
    assert settled["transition"] == "t5" and set(settled["errors_m"]) == {"arm2"}
    assert COMPLETION_TOL_M < settled["errors_m"]["arm2"] < DELIVERY_TOL_M
    t5 = next(e for e in r.events if e["transition"] == "t5")
    assert t5["t_s"] >= settled["t_s"] > SETTLE_S
    data = r.to_dict()
    assert data["settled"][0]["errors_m"]["arm2"] == pytest.approx(settled["errors_m"]["arm2"])
    line = (f"  t5 step 0 ended settled at {settled['t_s']:.4g} s, at rest off the completion "
            f"tolerance: arm2 {1000 * settled['errors_m']['arm2']:.2g} mm from its goal")
    assert line in format_run(data).splitlines()


@pytest.mark.sim
@pytest.mark.slow
def test_the_time_based_arm_short_along_its_path_settles_once_its_plan_has_run_out():
    """Campaign seed 1, run 7 (time-based, payload 16.6 % heavy): eq. 5 carries arm 2 to the
    release pose, where it comes to rest 1.4 mm short along the path and 2.6 mm across it.
    Its event-based twin (run 6) cannot start t5 at all (the disturbance is over k0)."""
    spec = draw_run(1, 7, CampaignRanges(max_time_s=90.0, block_duration_s=(0.5, 20.0)))
    assert str(spec.law) == "time"
    r = run_task(load_task("carry"), replace(spec.config, max_time_s=35.0))
    assert r.success, r.reason
    (settled,) = r.settled
    assert settled["transition"] == "t5"
    assert COMPLETION_TOL_M < settled["errors_m"]["arm2"] < DELIVERY_TOL_M
