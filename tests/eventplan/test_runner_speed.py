"""The runner's per-cycle shortcuts answer as the computations they stand for: the completion
rule's two clauses with their cheap tests first and shared, the startable set computed once
per supervisor state."""

from __future__ import annotations

import math

import numpy as np
import pytest

from eventplan.controller.law import ArmState
from eventplan.experiment import runner
from eventplan.experiment.runner import (
    COMPLETION_ANGLE_RAD,
    COMPLETION_SPEED_M_S,
    COMPLETION_TOL_M,
    DELIVERY_TOL_M,
    RunConfig,
    _Run,
)
from eventplan.task import load_task
from trajgen.paths import rotation_about, rotation_vector


def _turn(axis: np.ndarray, angle_rad: float) -> np.ndarray:
    return rotation_about(axis, np.array([angle_rad]))[0]


def _rule(position, rotation, state: ArmState, tol_m: float, speed_m_s: float) -> bool:
    """A clause of the completion rule as stated (all three tests, in any order)."""
    angle = float(np.linalg.norm(rotation_vector(rotation @ state.rotation.T)))
    return (float(np.linalg.norm(position - state.position_m)) <= tol_m
            and float(np.linalg.norm(state.velocity_m_s)) <= speed_m_s
            and angle <= COMPLETION_ANGLE_RAD)


@pytest.mark.parametrize("completion_m", [COMPLETION_TOL_M, 2 * DELIVERY_TOL_M])
def test_goal_tests_are_the_completion_rule_and_its_settle_clause(monkeypatch, completion_m):
    """The shared early exit holds whichever tolerance is the larger (the second case, the
    completion tolerance set past the delivery one, fails a shortcut on the settle clause's
    distance alone)."""
    monkeypatch.setattr(runner, "COMPLETION_TOL_M", completion_m)
    rng = np.random.default_rng(7)
    goal_p, goal_r = np.array([0.4, 0.45, 0.35]), _turn(np.array([0.0, 0.0, 1.0]), 0.3)
    answers = []
    for k in range(600):
        scale = [1e-4, 1e-3, 3e-3][k % 3]
        axis = rng.normal(size=3)
        R = _turn(axis / np.linalg.norm(axis), rng.uniform(0, 2 * COMPLETION_ANGLE_RAD))
        state = ArmState(np.zeros(6), np.zeros(6), goal_p + rng.normal(0, scale, 3), R @ goal_r,
                         rng.normal(0, scale * 3, 3), np.zeros(3))
        if k % 50 == 0:  # a NaN in each field in turn fails the rule
            state = ArmState(state.q_rad, state.qd_rad_s,
                             np.full(3, math.nan) if k % 150 == 0 else state.position_m,
                             state.rotation,
                             np.full(3, math.nan) if k % 150 == 50 else state.velocity_m_s,
                             state.omega_rad_s)
        got = _Run._goal_tests((goal_p, goal_r), state)
        assert got == (_rule(goal_p, goal_r, state, completion_m, COMPLETION_SPEED_M_S),
                       _rule(goal_p, goal_r, state, DELIVERY_TOL_M, COMPLETION_SPEED_M_S))
        answers.append(got)
    for clause in range(2):  # both answers of each clause were tried
        assert 0 < sum(a[clause] for a in answers) < len(answers)
    assert any(a[0] != a[1] for a in answers)  # and the clauses apart


@pytest.mark.sim
def test_startable_follows_the_supervisor_state():
    run = _Run(load_task("carry"), RunConfig(workpieces=1), None)
    try:
        for _ in range(3):
            assert run._startable_now() == run.supervisor.startable(run.net, run.sup)
            if not run._startable_now():
                break
            run.sup = run.supervisor.start(run.net, run.sup, run._startable_now()[0])
    finally:
        run.world.close()
