"""Ruckig (test-only dependency) as the oracle for jerk-limited rest-to-rest motion."""

from __future__ import annotations

from ruckig import InputParameter, Result, Ruckig, Trajectory


def ruckig_trajectory(length: float, v_max: float, a_max: float, j_max: float) -> Trajectory:
    """Ruckig's time-optimal motion from rest at 0 to rest at ``length``."""
    otg, inp, trajectory = Ruckig(1), InputParameter(1), Trajectory(1)
    inp.current_position, inp.current_velocity, inp.current_acceleration = [0.0], [0.0], [0.0]
    inp.target_position, inp.target_velocity, inp.target_acceleration = [length], [0.0], [0.0]
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [v_max], [a_max], [j_max]
    assert otg.calculate(inp, trajectory) == Result.Working
    return trajectory
