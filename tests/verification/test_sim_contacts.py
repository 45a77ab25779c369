"""Contact forces with friction: PyBullet's point convention and the arm's side of it
(verification.sim.contacts, docs/plant.md)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pybullet as p
import pytest

from verification.robot import puma560
from verification.sim.contacts import contact_on_arm

MASS_KG = 2.0
GRAVITY_M_S2 = 9.81


def _box_on_slope(box_first: bool) -> tuple[int, int, int]:
    """A box held on a 20° slope by friction alone; (client, box, slope)."""
    c = p.connect(p.DIRECT)
    p.setGravity(0, 0, -GRAVITY_M_S2, physicsClientId=c)
    tilt = p.getQuaternionFromEuler([0.35, 0, 0])
    normal = np.array(p.getMatrixFromQuaternion(tilt)).reshape(3, 3)[:, 2]

    def box() -> int:
        shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.1] * 3, physicsClientId=c)
        return p.createMultiBody(MASS_KG, shape, basePosition=list(0.1001 * normal),
                                 baseOrientation=tilt, physicsClientId=c)

    def slope() -> int:
        shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=[1, 1, 0.05], physicsClientId=c)
        return p.createMultiBody(0, shape, basePosition=list(-0.05 * normal),
                                 baseOrientation=tilt, physicsClientId=c)

    if box_first:
        b = box()
        s = slope()
    else:
        s = slope()
        b = box()
    for body in (b, s):
        p.changeDynamics(body, -1, lateralFriction=1.0, physicsClientId=c)
    for _ in range(500):
        p.stepSimulation(physicsClientId=c)
    return c, b, s


def _force_on_a(points) -> np.ndarray:
    return sum(pt[9] * np.asarray(pt[7]) + pt[10] * np.asarray(pt[11])
               + pt[12] * np.asarray(pt[13]) for pt in points)


@pytest.mark.parametrize("box_first", [True, False])
def test_unfiltered_points_give_the_whole_force_on_body_a(box_first):
    """The premise of contact_on_arm: in the unfiltered query, normal and friction both act
    on body A, whichever body was made first. Filtered by the other body, the friction
    keeps its sign while the normal flips, so the sum no longer balances."""
    c, box, slope = _box_on_slope(box_first)
    try:
        speed = np.linalg.norm(p.getBaseVelocity(box, physicsClientId=c)[0])
        assert speed < 1e-3  # friction holds it
        every = p.getContactPoints(physicsClientId=c)
        on_box = (1.0 if every[0][1] == box else -1.0) * _force_on_a(every)
        np.testing.assert_allclose(on_box, [0, 0, MASS_KG * GRAVITY_M_S2], atol=1e-6)
        solver_b = every[0][2]
        swapped = p.getContactPoints(bodyA=solver_b, physicsClientId=c)
        on_solver_b = _force_on_a(swapped)
        expected = (1.0 if solver_b == box else -1.0) * np.array([0, 0, MASS_KG * GRAVITY_M_S2])
        assert np.linalg.norm(on_solver_b - expected) > 1.0
    finally:
        p.disconnect(c)


def test_arm_as_body_b_gets_the_same_force_and_torque():
    """One contact written with the arm as body A and as body B (the other body's force,
    positions swapped): the same force on the arm's link and the same joint torques."""
    arm = SimpleNamespace(body=3, model=puma560(), client=-1)
    q = np.array([0.1, -0.6, 0.4, 0.2, -0.3, 0.5])
    on_arm = np.array([0.0, 0.0, 1.0])
    d1, d2 = np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])
    pos_arm, pos_other = (0.3, 0.1, 0.6), (0.3, 0.1, 0.597)
    normal_n, f1_n, f2_n = 40.0, 12.0, -7.0
    as_a = (0, 3, 9, 2, -1, pos_arm, pos_other, tuple(on_arm), -0.003, normal_n,
            f1_n, tuple(d1), f2_n, tuple(d2))
    as_b = (0, 9, 3, -1, 2, pos_other, pos_arm, tuple(-on_arm), -0.003, normal_n,
            f1_n, tuple(-d1), f2_n, tuple(-d2))
    a = contact_on_arm(arm, q, points=(as_a,))
    b = contact_on_arm(arm, q, points=(as_b,))
    expected = normal_n * on_arm + f1_n * d1 + f2_n * d2
    np.testing.assert_allclose(a.force_n[3], expected)
    np.testing.assert_allclose(b.force_n, a.force_n)
    np.testing.assert_allclose(b.torque_n_m, a.torque_n_m, atol=1e-12)
    assert np.linalg.norm(a.torque_n_m) > 1.0
    assert contact_on_arm(arm, q, other=5, points=(as_a, as_b)).n_points == 0
    self_contact = (0, 3, 3, 2, 4, pos_arm, pos_other, tuple(on_arm), 0.0, 1.0,
                    0.0, tuple(d1), 0.0, tuple(d2))
    assert contact_on_arm(arm, q, points=(self_contact,)).n_points == 0
