"""The settle clause of the completion rule: a path step also ends when its arms have come to
rest within the delivery tolerance of their goals for SETTLE_S (the steady error that the law
leaves under a model error), and only then."""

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


def _settled(state: ArmState) -> bool:
    """The settle clause's test, as the runner calls it."""
    assert PATH is not None
    return _Run._goal_tests(PATH.pose_at(PATH.s_f), state)[1]


def test_an_arm_at_rest_near_its_goal_has_settled():
    assert PATH is not None and np.allclose(PATH.pose_at(PATH.s_f)[0], GOAL)
    assert _settled(_state(GOAL + 0.002 * ACROSS))
    assert _settled(_state(GOAL + 0.9 * DELIVERY_TOL_M * ACROSS))
    # short of the end along the path and past it, as the campaigns' runs came to rest
    assert _settled(_state(GOAL - 0.00103 * TANGENT + 0.0019 * ACROSS))
    assert _settled(_state(GOAL + 0.0013 * TANGENT + 0.0027 * ACROSS))


@pytest.mark.parametrize("state, why", [
    (_state(GOAL + 0.002 * ACROSS, 2 * STOPPED_SPEED_M_S * ACROSS), "still moving"),
    (_state(GOAL + 1.1 * DELIVERY_TOL_M * ACROSS), "beyond the delivery tolerance"),
    (_state(GOAL - 1.1 * DELIVERY_TOL_M * TANGENT), "short along the path beyond it"),
    (_state(GOAL + 0.002 * ACROSS,
            rotation=rotation_about(ACROSS, np.array([2 * COMPLETION_ANGLE_RAD]))[0]),
     "turned off its goal"),
    (_state(np.full(3, math.nan)), "not finite"),
    (_state(GOAL, np.full(3, math.nan)), "speed not finite"),
])  # fmt: skip
def test_an_arm_moving_or_off_its_goal_has_not_settled(state, why):
    assert not _settled(state), why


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
    release pose, where it comes to rest 1.4 mm short along the path and 2.6 mm across it
    (the clause as first written asked eq. 5 for the end of the path along it, 1 mm, too).
    Its event-based twin (run 6) cannot start t5 at all (the disturbance is over k0)."""
    spec = draw_run(1, 7, CampaignRanges(max_time_s=90.0, block_duration_s=(0.5, 20.0)))
    assert str(spec.law) == "time"
    r = run_task(load_task("carry"), replace(spec.config, max_time_s=35.0))
    assert r.success, r.reason
    (settled,) = r.settled
    assert settled["transition"] == "t5"
    assert COMPLETION_TOL_M < settled["errors_m"]["arm2"] < DELIVERY_TOL_M


@pytest.mark.sim
@pytest.mark.slow
def test_an_event_based_arm_balanced_short_of_its_goal_settles():
    """Campaign seed 3, run 2 (event-based, payload 11.5 % heavy): arm 2 comes to rest in t5
    1.03 mm short of the end along the path and 1.9 mm across it, where the vanishing velocity
    field and bias of eq. 6-7 balance the disturbance (the clause as first written asked for
    the end of the path within 1 mm and waited for ever)."""
    spec = draw_run(3, 2, CampaignRanges(max_time_s=90.0, block_duration_s=(0.5, 20.0)))
    assert str(spec.law) == "event"
    assert spec.config.payload_mass_error == pytest.approx(0.1152, abs=1e-4)
    r = run_task(load_task("carry"), replace(spec.config, max_time_s=45.0))
    assert r.success, r.reason
    (settled,) = r.settled
    assert settled["transition"] == "t5"
    assert COMPLETION_TOL_M < settled["errors_m"]["arm2"] < DELIVERY_TOL_M
