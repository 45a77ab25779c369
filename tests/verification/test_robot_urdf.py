"""URDF writer and PyBullet cross-checks: FK, mass matrix and inverse dynamics (issue 4 §1)."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pybullet as p
import pytest

from verification.robot import check_inertia, puma560
from verification.robot.urdf import puma560_urdf, rpy_from_matrix
from verification.sim.arm import LINKS, load_arm

pytestmark = pytest.mark.sim

TOOL = np.eye(4)
TOOL[2, 3] = 0.12
RNG = np.random.default_rng(7)
STATES = [RNG.uniform(-np.pi, np.pi, (3, 6)) * [[1], [0.8], [3]] for _ in range(20)]


@pytest.fixture(scope="module")
def client():
    cid = p.connect(p.DIRECT)
    p.setGravity(0, 0, -9.81, physicsClientId=cid)
    yield cid
    p.disconnect(cid)


def _rel(a, b) -> float:
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1.0))


def test_urdf_structure_and_valid_tensors():
    text = puma560_urdf(puma560(tool=TOOL))
    root = ET.fromstring(text.split("?>", 1)[1])
    links = [link.get("name") for link in root.iter("link")]
    assert links == ["base_link", *LINKS.link_names, "frame6", "tool"]
    for link in root.iter("link"):
        inertia = link.find("inertial/inertia")
        I = np.array([[float(inertia.get(k)) for k in row] for row in
                      (("ixx", "ixy", "ixz"), ("ixy", "iyy", "iyz"), ("ixz", "iyz", "izz"))])
        assert check_inertia(I).is_valid, link.get("name")
        if link.get("name").startswith("link"):
            assert link.find("collision") is not None, link.get("name")


def test_rpy_round_trip():
    for _ in range(20):
        angles = RNG.uniform(-3, 3, 3) * [1, 0.5, 1]
        r, pch, y = angles
        Rx = np.array([[1, 0, 0], [0, np.cos(r), -np.sin(r)], [0, np.sin(r), np.cos(r)]])
        Ry = np.array([[np.cos(pch), 0, np.sin(pch)], [0, 1, 0], [-np.sin(pch), 0, np.cos(pch)]])
        Rz = np.array([[np.cos(y), -np.sin(y), 0], [np.sin(y), np.cos(y), 0], [0, 0, 1]])
        np.testing.assert_allclose(rpy_from_matrix(Rz @ Ry @ Rx), angles, atol=1e-12)


def test_urdf_loads_without_warnings(client, capfd, tmp_path):
    capfd.readouterr()
    arm = load_arm(client, puma560(tool=TOOL), urdf_dir=tmp_path)
    out, err = capfd.readouterr()
    text = (out + err).lower()
    assert "warning" not in text and "bad inertia" not in text, out + err
    assert p.getNumJoints(arm.body, physicsClientId=client) == 8
    info = [p.getDynamicsInfo(arm.body, i, physicsClientId=client) for i in range(6)]
    assert [i[0] for i in info] == list(arm.model.mass_kg)
    # PyBullet kept every tensor (it zeroes invalid ones)
    for i, row in enumerate(info):
        assert min(row[2][1], max(row[2])) > 0, i


@pytest.mark.parametrize("policy", ["published", "physical"])
def test_pybullet_agrees_with_numpy(client, tmp_path, policy):
    base = np.eye(4)
    base[:3, :3] = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]
    base[:3, 3] = [0.4, -0.3, 0.05]
    model = puma560(tool=TOOL, base=base, inertia_policy=policy)
    arm = load_arm(client, model, inertia_policy=policy, urdf_dir=tmp_path)
    rigid = model.with_options(motor_inertia=False)
    for q, qd, qdd in STATES:
        arm.reset(q, qd)
        np.testing.assert_allclose(arm.link_pose(LINKS.tool_index), model.fkine(q), atol=1e-12)
        np.testing.assert_allclose(arm.link_pose(LINKS.frame6_index)[:3, 3],
                                   model.fkine_all(q)[-1][:3, 3], atol=1e-12)
        assert _rel(arm.mass_matrix(q), rigid.inertia(q)) < 1e-10
        assert _rel(arm.inverse_dynamics(q, qd, qdd), rigid.rne(q, qd, qdd)) < 1e-10
        sq, sqd = arm.state()
        np.testing.assert_array_equal(sq, q)
        np.testing.assert_array_equal(sqd, qd)


def test_published_and_physical_differ_only_through_link3(client, tmp_path):
    published = puma560(inertia_policy="published").with_options(motor_inertia=False)
    physical = puma560(inertia_policy="physical").with_options(motor_inertia=False)
    q, qd, qdd = STATES[0]
    diff = physical.rne(q, qd, qdd) - published.rne(q, qd, qdd)
    assert 1e-6 < np.max(np.abs(diff)) < 0.1  # link 3's 0.0075 kg m^2 change is small
