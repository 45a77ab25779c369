"""The event-based law after a sideways push is let go (issue 9, block-free: 0.497 m/s at
v_m 0.4): its velocity reference ``V_d + (k_p / k_v)(X_d - X)`` is bounded by
``v_m + k0 / k_v``, so the tool returns to its path and goes on along it no faster than that;
on the path the law is eq. 6 as printed."""

from __future__ import annotations

import numpy as np
import pytest

from eventplan.controller.law import (
    ArmState,
    bounded_velocity_reference,
    event_reference,
    speed_bound,
    task_acceleration,
)
from eventplan.controller.paths import plan_arm_path
from eventplan.task.model import Bias, Gains, Limits

# the carry task's t1 (eventplan/tasks/carry.toml)
LIMITS = Limits(v_max=0.4, a_max=1.0, u_max=16.0)
GAINS = Gains(k_p=36.0, k_v=12.0, k_p_rot=400.0, k_v_rot=40.0)
BIAS = Bias(k0=0.2, k1=1.0, k2=10.0)
BOUND = speed_bound(LIMITS, GAINS, BIAS)


def _pose(position):
    T = np.eye(4)
    T[:3, 3] = position
    return T


def _state(position, velocity=(0.0, 0.0, 0.0)):
    return ArmState(np.zeros(6), np.zeros(6), np.asarray(position, float), np.eye(3),
                    np.asarray(velocity, float), np.zeros(3))


def _path(bounded: bool):
    return plan_arm_path("arm1", _pose([0.0, 0.0, 0.0]), _pose([0.94, 0.0, 0.0]), LIMITS,
                         BOUND if bounded else None)


def _release(bounded: bool, offset_m: float = 0.147, s0: float = 0.158, t_end: float = 2.0):
    """A unit point mass under the law (computed torque makes the arm one), let go at rest
    ``offset_m`` beside its path at s0, as block-free's arm 1 was (docs/experiment.md)."""
    path, dt = _path(bounded), 2e-3
    x, v = np.array([s0, offset_m, 0.0]), np.zeros(3)
    speeds, rates = [], []
    for _ in range(int(t_end / dt)):
        state = _state(x, v)
        ref = event_reference(path, path.measure(x, np.eye(3)), BIAS)
        u = task_acceleration(path, ref, state, GAINS)[:3]
        v = v + u * dt
        x = x + v * dt
        speeds.append(float(np.linalg.norm(v)))
        rates.append(float(v[0]))
    return max(speeds), max(rates), abs(float(x[1]))


def test_the_bound_is_v_max_plus_what_the_bias_adds():
    assert speed_bound(LIMITS, GAINS, BIAS) == pytest.approx(0.4 + 0.2 / 12.0)


def test_a_tracking_arm_sees_eq_6_as_printed():
    # at cruise with the fraction of a millimetre a tracking arm is off its path
    assert bounded_velocity_reference(np.array([0.4, 0.0, 0.0]), np.zeros(3),
                                      np.array([0.0, 2e-4, 0.0]), GAINS, BOUND) is None
    path_b, path_u = _path(True), _path(False)
    state = _state([0.3, 2e-4, -1e-4], velocity=[0.41, 0.001, 0.0])
    ref = event_reference(path_u, 0.3, BIAS)
    assert np.array_equal(task_acceleration(path_b, ref, state, GAINS),
                          task_acceleration(path_u, ref, state, GAINS))


def test_far_off_the_path_the_reference_is_scaled_to_the_bound_in_its_direction():
    v_d, x = np.array([0.385, 0.0, 0.0]), np.array([0.0, 0.147, 0.0])
    raw = v_d + (GAINS.k_p / GAINS.k_v) * (np.zeros(3) - x)
    bounded = bounded_velocity_reference(v_d, np.zeros(3), x, GAINS, BOUND)
    assert np.linalg.norm(bounded) == pytest.approx(BOUND)
    assert np.allclose(bounded / np.linalg.norm(bounded), raw / np.linalg.norm(raw))


def test_the_time_based_baseline_is_not_bounded():
    path_b, path_u = _path(True), _path(False)
    state = _state([0.3, 0.147, 0.0])
    ref = event_reference(path_u, 0.3, BIAS)
    assert np.array_equal(task_acceleration(path_b, ref, state, GAINS, event_based=False),
                          task_acceleration(path_u, ref, state, GAINS, event_based=False))


@pytest.mark.slow
def test_let_go_beside_its_path_the_arm_returns_no_faster_than_the_bound():
    # eq. 6 as printed: 0.50 m/s (measured in PyBullet on block-free: 0.497 m/s)
    speed, rate, _ = _release(bounded=False)
    assert speed > 0.49
    speed, rate, offset = _release(bounded=True)
    # the bias of eq. 7 acts outside the bounded reference and adds its k0 / k_v, as it does
    # to an arm on its path (0.417 m/s at v_m 0.4)
    assert speed <= BOUND + BIAS.k0 / GAINS.k_v + 1e-3
    assert rate <= BOUND + BIAS.k0 / GAINS.k_v + 1e-3
    assert offset < 5e-3  # nearly back on its path within the 2 s


def test_the_bound_leaves_the_blocked_arms_push_within_the_certified_one():
    # blocked (V = 0) on its path: |u| <= a_m + k_v v_m + k0, the stall bound's factor
    path = _path(True)
    for offset in (0.0, 0.05, 0.147, 0.5):
        state = _state([0.4, offset, 0.0])
        ref = event_reference(path, 0.4, BIAS)
        u = task_acceleration(path, ref, state, GAINS)[:3]
        assert np.linalg.norm(u) <= LIMITS.a_max + GAINS.k_v * LIMITS.v_max + BIAS.k0 + 1e-9
