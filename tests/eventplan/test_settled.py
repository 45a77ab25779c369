"""The settle clause of the completion rule: a path step also ends when its arms have come to
rest within the delivery tolerance of their goals for SETTLE_S (the steady error that the law
leaves under a model error), and only then; at rest on average over the window, so that the
jitter joint-angle noise leaves at rest does not keep a step from ending."""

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
    COMPLETION_SPEED_M_S,
    COMPLETION_TOL_M,
    DELIVERY_TOL_M,
    SETTLE_S,
    STOPPED_SPEED_M_S,
    _Run,
    advance_settle,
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
    """The settle clause's test of one cycle (near the goal), as the runner calls it."""
    assert PATH is not None
    return _Run._goal_tests(PATH.pose_at(PATH.s_f), state)[1]


def _window(points: list[np.ndarray], dt_s: float = 1e-3) -> list[bool]:
    """advance_settle over one arm's tool points, all near the goal: settled per cycle."""
    window, out = None, []
    for point in points:
        window, settled = advance_settle(window, True, [point], dt_s)
        out.append(settled)
    return out


def test_a_window_settles_at_rest_on_average_whatever_the_jitter():
    rng = np.random.default_rng(3)
    n = round(SETTLE_S / 1e-3)  # cycles of the window: it settles at the last
    # the jitter of campaign seed 1 run 14 at rest: about 1 mm/s, 40 um about a point
    jitter = [GOAL + rng.normal(0.0, 4e-5, 3) for _ in range(n + 200)]
    settled = _window(jitter)
    assert not any(settled[: n - 1]) and settled[n - 1]
    # creeping at half the stopped speed still settles; at twice it never does
    creep = [GOAL + 0.5 * STOPPED_SPEED_M_S * 1e-3 * k * ACROSS for k in range(n)]
    assert _window(creep)[-1]
    drift = [GOAL + 2 * STOPPED_SPEED_M_S * 1e-3 * k * ACROSS for k in range(3 * n)]
    assert not any(_window(drift))
    # leaving the goal's neighbourhood closes the window: a second full window is needed
    window, _ = advance_settle(None, True, [GOAL], 1e-3)
    for _ in range(n - 10):
        window, settled = advance_settle(window, True, [GOAL], 1e-3)
    assert window is not None and not settled
    window, settled = advance_settle(window, False, (), 1e-3)
    assert window is None and not settled
    window, settled = advance_settle(window, True, [GOAL], 1e-3)
    assert window is not None and window.elapsed_s == pytest.approx(1e-3) and not settled
    # a point that is not finite never settles
    assert not any(_window([GOAL] * (n - 1) + [np.full(3, math.nan)] * 5))


def test_an_arm_at_rest_near_its_goal_has_settled():
    assert PATH is not None and np.allclose(PATH.pose_at(PATH.s_f)[0], GOAL)
    assert _settled(_state(GOAL + 0.002 * ACROSS))
    assert _settled(_state(GOAL + 0.9 * DELIVERY_TOL_M * ACROSS))
    # short of the end along the path and past it, as the campaigns' runs came to rest
    assert _settled(_state(GOAL - 0.00103 * TANGENT + 0.0019 * ACROSS))
    assert _settled(_state(GOAL + 0.0013 * TANGENT + 0.0027 * ACROSS))


@pytest.mark.parametrize("state, why", [
    (_state(GOAL + 0.002 * ACROSS, 2 * COMPLETION_SPEED_M_S * ACROSS), "still moving"),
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


@pytest.mark.sim
@pytest.mark.slow
def test_a_step_at_rest_under_joint_noise_settles():
    """Campaign seed 1, run 14 (event-based, joint noise 8.6e-5 rad, payload 19.6 % light,
    arm 2's forearm blocked for 10.8 s in t3): after the block both arms came to rest in t3,
    arm 1 1.2 mm from its goal, with the controller's noise-driven jitter at 0.6-1.9 mm/s;
    the clause as first written asked each cycle's speed under 1 mm/s for 1 s, and the run
    waited for ever (at the 90 s limit). Now t3 settles and the workpiece is delivered."""
    spec = draw_run(1, 14, CampaignRanges(max_time_s=90.0, block_duration_s=(0.5, 20.0)))
    assert str(spec.law) == "event" and spec.config.joint_noise_rad > 5e-5
    r = run_task(load_task("carry"), replace(spec.config, max_time_s=60.0))
    assert r.success, r.reason
    t3 = [s for s in r.settled if s["transition"] == "t3"]
    assert t3 and max(t3[0]["errors_m"].values()) > COMPLETION_TOL_M
    assert max(t3[0]["errors_m"].values()) < DELIVERY_TOL_M
