"""The payload mass errors an event-based motion starts with
(:func:`verification.stability.payload_start_range`), against the arm's dynamics and against
the closed loop in PyBullet."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from verification.robot import Payload, puma560
from verification.stability import InvalidParameterError, payload_start_range
from verification.stability.payload_error import _along_path

ROBOT = puma560()
LOAD = Payload(0.5, np.array([0.0, 0.0, 0.15]), np.eye(3) * 2e-4)
DOWN = np.array([0.0, 0.0, -1.0])


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


@settings(max_examples=40, deadline=None)
@given(direction=st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3).filter(
           lambda v: np.linalg.norm(v) > 0.1),
       dq=st.lists(st.floats(-0.3, 0.3), min_size=6, max_size=6),
       drive=st.floats(0.01, 2.0), error=st.floats(-1.0, 3.0))
def test_the_acceleration_along_the_path_is_linear_in_the_error(direction, dq, drive, error):
    """``a_n(e) = b + B e`` holds at any e (the mass enters the model linearly), a_n(0) is
    the drive (the model right), and the range's ends are where a_n crosses zero."""
    n, q = _unit(direction), ROBOT.qn + np.array(dq)
    r = payload_start_range(ROBOT, LOAD, q, n, drive)
    assert r.drive_m_s2 == pytest.approx(drive, rel=1e-9)
    a = _along_path(ROBOT, LOAD, LOAD.mass_kg * (1.0 + error), q, n, drive)
    assert a == pytest.approx(r.drive_m_s2 + r.slope_m_s2 * error, rel=1e-7, abs=1e-9)
    assert r.contains(error) == (a > 0.0 and error > -1.0) or abs(a) < 1e-9
    for end in (r.low, r.high):
        if math.isfinite(end) and end > -1.0:
            assert abs(r.drive_m_s2 + r.slope_m_s2 * end) < 1e-9


def test_a_heavier_model_holds_back_a_motion_down_and_not_one_up():
    """On a path down a heavier model pushes the tool up: only errors below the bound start;
    on the same path up every heavier model starts, and a lighter one only above a bound (here
    about -24 %)."""
    down = payload_start_range(ROBOT, LOAD, ROBOT.qn, DOWN, 0.2)
    up = payload_start_range(ROBOT, LOAD, ROBOT.qn, -DOWN, 0.2)
    assert down.slope_m_s2 < 0 < up.slope_m_s2
    assert down.low == -1.0 and 0.0 < down.high < math.inf
    assert up.high == math.inf and -1.0 < up.low < 0.0
    assert down.contains(0.0) and not down.contains(down.high + 1e-9)
    assert down.contains(down.high - 1e-9)
    # twice the drive overcomes a larger error (not exactly twice: the model's inertia
    # error acts on the drive too, here a little along it)
    assert payload_start_range(ROBOT, LOAD, ROBOT.qn, DOWN, 0.4).high > 2 * down.high
    assert down.to_dict()["high"] == pytest.approx(down.high)
    assert up.to_dict()["high"] == "inf"


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"drive_m_s2": 0.0}, "drive"), ({"drive_m_s2": math.nan}, "drive"),
    ({"direction": np.array([0.0, 0.0, 2.0])}, "unit"),
    ({"direction": np.array([math.nan, 0.0, 1.0])}, "unit"),
    ({"direction": np.zeros(2)}, "unit"),
    ({"payload": Payload(0.0, LOAD.com, LOAD.inertia)}, "payload mass"),
])
def test_bad_values_are_refused_by_name(kwargs, message):
    args = {"arm": ROBOT, "payload": LOAD, "q_rad": ROBOT.qn, "direction": DOWN,
            "drive_m_s2": 0.2} | kwargs
    with pytest.raises(InvalidParameterError, match=message):
        payload_start_range(**args)


@pytest.mark.sim
@pytest.mark.slow
@pytest.mark.parametrize("margin", [-0.01, 0.01])
def test_the_carry_task_starts_t5_exactly_inside_the_range(margin):
    """The closed loop in PyBullet (generated C, one workpiece, no noise): with the payload
    mass error 1 % of the payload under the certified bound arm 2 sets off in t5 and the run
    succeeds; 1 % over it, t5 never starts and the run ends at its time limit. Measured by
    sweep: 0.150 succeeds, 0.155 does not; the bound is 0.1521. The failed run's reason names
    the motion and the range."""
    from eventplan.experiment.runner import CodeKind, RunConfig, RunStatus, run_task
    from eventplan.task import load_task
    from eventplan.task.certify import certify

    task = load_task("carry")
    (t5,) = [c for c in certify(task) if c.motion.transition == "t5"]
    assert t5.payload_start is not None
    bound = t5.payload_start.high
    assert 0.14 < bound < 0.16
    result = run_task(task, RunConfig(workpieces=1, code=CodeKind("generated-c"),
                                      payload_mass_error=bound + margin, max_time_s=40.0))
    fired = [e["transition"] for e in result.events]
    if margin < 0:
        assert result.success and "t5" in fired
    else:
        assert result.status is RunStatus.TIME_LIMIT and "t5" not in fired and "t6" in fired
        # and the run says why
        assert (f"payload mass error {100 * (bound + margin):+.1f} % is outside the range t5 "
                f"arm2 starts from rest with, (-100.0 %, {100 * bound:+.1f} %)") in result.reason


@pytest.mark.sim
def test_the_note_names_only_a_running_held_motion_outside_its_range():
    from eventplan.experiment.runner import ControllerKind, RunConfig, _Event, _Run
    from eventplan.task import load_task

    task = load_task("carry")

    def note(error: float, controller=ControllerKind.EVENT, running=("t5",)) -> str:
        run = _Run(task, RunConfig(workpieces=1, payload_mass_error=error,
                                   controller=controller), None)
        try:
            run.running = {t: _Event(t, task.events[t]) for t in running}
            return run._payload_start_note()
        finally:
            run.world.close()

    assert "outside the range t5 arm2 starts from rest with, (-100.0 %, +15.2 %)" in note(0.2)
    assert note(0.1) == ""                                 # inside the range
    assert note(0.2, ControllerKind.TIME) == ""            # eq. 5's reference moves anyway
    assert note(0.2, running=("t3",)) == ""                # t3 starts with any error
    assert note(0.0) == ""
