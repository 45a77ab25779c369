"""Cross-check of the numpy PUMA 560 against the Robotics Toolbox for Python (test-only peer)."""

from __future__ import annotations

import numpy as np
import pytest
import roboticstoolbox

from verification.robot import puma560

ROBOT = puma560()
TOOLBOX = roboticstoolbox.models.DH.Puma560()
TOOLBOX_NOFRICTION = TOOLBOX.nofriction(coulomb=True, viscous=True)
RNG = np.random.default_rng(20260)
STATES = [RNG.uniform(-np.pi, np.pi, 6) for _ in range(25)]


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1.0))


@pytest.mark.parametrize("q", STATES[:10])
def test_fkine_and_jacob0(q):
    np.testing.assert_allclose(ROBOT.fkine(q), TOOLBOX.fkine(q).A, atol=1e-12)
    np.testing.assert_allclose(ROBOT.jacob0(q), TOOLBOX.jacob0(q), atol=1e-12)


@pytest.mark.parametrize("q", STATES)
def test_inertia_rne_gravload_coriolis(q):
    qd = RNG.uniform(-2, 2, 6)
    qdd = RNG.uniform(-5, 5, 6)
    assert _rel(ROBOT.inertia(q), TOOLBOX.inertia(q)) < 1e-12
    assert _rel(ROBOT.rne(q, qd, qdd), TOOLBOX_NOFRICTION.rne(q, qd, qdd)) < 1e-12
    assert _rel(ROBOT.gravload(q), TOOLBOX.gravload(q)) < 1e-12
    assert _rel(ROBOT.coriolis(q, qd) @ qd, TOOLBOX.coriolis(q, qd) @ qd) < 1e-12
    # with friction asked for, the toolbox's default (friction-included) rne
    full = ROBOT.with_options(friction="full")
    assert _rel(full.rne(q, qd, qdd), TOOLBOX.rne(q, qd, qdd)) < 1e-12


def test_rne_external_wrench_convention():
    q, qd, qdd = STATES[0], np.zeros(6), np.zeros(6)
    w = np.array([3.0, -2.0, 5.0, 0.4, -0.1, 0.2])
    np.testing.assert_allclose(ROBOT.rne(q, qd, qdd, fext=w),
                               TOOLBOX_NOFRICTION.rne(q, qd, qdd, fext=w), atol=1e-12)


@pytest.mark.parametrize("config", ["lun", "luf", "ldn", "run", "rdf", "ruf"])
def test_ikine_a_agrees(config):
    for q in STATES[:8]:
        T = TOOLBOX.fkine(q).A
        ours = ROBOT.ikine_a(T, config)
        theirs = TOOLBOX.ikine_a(T, config)
        assert ours.success == theirs.success
        if ours.success:
            np.testing.assert_allclose(np.angle(np.exp(1j * (ours.q - theirs.q))), 0,
                                       atol=1e-7)
