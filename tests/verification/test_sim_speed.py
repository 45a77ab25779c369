"""What the plant skips for speed gives the same numbers: the median filter's zero path, the
stick built by the first push, the cheaper singularity test (docs/plant.md, speed)."""

from __future__ import annotations

import numpy as np
import pytest

from verification.robot.control import JACOBIAN_CONDITION_LIMIT, _is_singular
from verification.sim.contacts import MedianFilter
from verification.sim.world import StickPush, TwoArmWorld


def _naive_median(history: list[np.ndarray], width: int, shape: tuple[int, ...]) -> np.ndarray:
    window = [np.zeros(shape)] * max(width - len(history), 0) + history[-width:]
    return np.median(np.array(window), axis=0)


@pytest.mark.parametrize("width", [1, 3, 5])
def test_median_filter_is_the_median_of_its_window(width):
    """Bursts of contact between long zero stretches, through all three entry points."""
    rng = np.random.default_rng(width)
    shape = (7, 3)
    f = MedianFilter(width, shape)
    history: list[np.ndarray] = []
    for k in range(400):
        burst = (k // 17) % 3 == 1
        x = rng.normal(0.0, 50.0, shape) if burst and rng.random() < 0.8 else np.zeros(shape)
        history.append(x)
        expected = _naive_median(history, width, shape)
        mode = k % 3
        if mode == 0 or np.any(x):
            got = f(x)
        elif mode == 1:
            got = f(x, is_zero=True)
        else:
            median = f.push_zero()
            got = np.zeros(shape) if median is None else median
            assert (median is None) == (not np.any(history[-width:]))
        np.testing.assert_array_equal(got, expected)


@pytest.mark.sim
def test_stick_is_built_by_the_first_push():
    """No stick body until a push is scheduled; the log reads its parked tip meanwhile."""
    with TwoArmWorld(log_steps=10) as world:
        assert world.stick is None
        world.step([np.zeros(6), np.zeros(6)])
        s = world.config.stick
        tip = np.asarray(s.parked) + [0.0, 0.0, 0.5 * s.length_m + s.radius_m]
        np.testing.assert_allclose(world.log.arrays()["stick_tip"][0], tip)
        world.push_stick(StickPush((0.5, 0.0, 0.5), (1.0, 0.0, 0.0), t_start_s=1.0,
                                   hold_s=0.1))
        assert isinstance(world.stick, int)
        world.step([np.zeros(6), np.zeros(6)])
        np.testing.assert_allclose(world.log.arrays()["stick_tip"][1], tip, atol=1e-3)


def test_singularity_test_answers_as_the_condition_number():
    rng = np.random.default_rng(3)
    cases = [np.eye(6), np.zeros((6, 6)), np.diag([1.0] * 5 + [0.0])]
    for exponent in (-14, -12.01, -11.99, -10):
        U, _ = np.linalg.qr(rng.normal(size=(6, 6)))
        V, _ = np.linalg.qr(rng.normal(size=(6, 6)))
        cases.append(U @ np.diag([1.0, 0.9, 0.5, 0.3, 0.2, 10.0**exponent]) @ V.T)
    cases += [rng.normal(size=(6, 6)) for _ in range(20)]
    answers = [_is_singular(J) for J in cases]
    assert answers == [bool(np.linalg.cond(J) > JACOBIAN_CONDITION_LIMIT) for J in cases]
    assert answers[:3] == [False, True, True] and answers[3:7] == [True, True, False, False]


@pytest.mark.sim
def test_a_step_reads_each_arms_joints_once_and_every_step_anew(monkeypatch):
    """The world reads an arm's joints from PyBullet once per step (the controller's read,
    the rotor torques and the contact sample share it), read-only, and a step reads again:
    the state after a step is PyBullet's, not the cached one."""
    with TwoArmWorld() as world:
        reads = [0, 0]
        arm_type = type(world.arms[0])
        original = arm_type.state

        def counted(arm):
            reads[world.arms.index(arm)] += 1
            return original(arm)

        monkeypatch.setattr(arm_type, "state", counted)
        tau = [np.array([0.0, 30.0, 10.0, 0.0, 0.0, 0.0]), np.zeros(6)]
        for _ in range(5):
            q, qd = world.state(0, noisy=False)
            world.state(1, noisy=False)
            assert not q.flags.writeable and not qd.flags.writeable
            world.step(tau)
            after, after_rate = world.state(0, noisy=False)
            true_q, true_qd = original(world.arms[0])
            np.testing.assert_array_equal(after, true_q)
            np.testing.assert_array_equal(after_rate, true_qd)
            assert not np.array_equal(after_rate, qd)
        # one read per arm and step it was asked at: arm 1 at steps 0..5, arm 2 at 0..4
        assert reads == [6, 5]
