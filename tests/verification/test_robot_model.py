"""The numpy PUMA 560 model: parameters, kinematics, dynamics, IK (SPEC §2.3 plant)."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from verification.robot import (
    PACKAGED_PARAMS,
    ParameterError,
    Payload,
    ShapeError,
    check_inertia,
    configuration_flags,
    correct_inertia,
    ikine_all,
    load_params,
    physical_inertias,
    puma560,
    singularity_measures,
)
from verification.robot.ik import CONFIGS, pose_error
from verification.robot.kinematics import (
    fkine_jacob0,
    point_jacobian,
    tool_state,
    tool_wrench,
)

SHARED_PARAMS = Path(__file__).resolve().parents[2].parent / "shared" / "puma560" / "params.json"

ROBOT = puma560()
angles = arrays(np.float64, 6, elements=st.floats(-np.pi, np.pi, allow_nan=False))
rates = arrays(np.float64, 6, elements=st.floats(-3.0, 3.0, allow_nan=False))


def _rotation_log(R: np.ndarray) -> np.ndarray:
    """Rotation vector (rad) of a rotation matrix close to identity."""
    w = 0.5 * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    s = np.linalg.norm(w)
    return w if s < 1e-12 else w * np.arcsin(min(s, 1.0)) / s


# ---------------------------------------------------------------- parameters
def test_packaged_params_identical_to_shared():
    if not SHARED_PARAMS.exists():
        pytest.fail(f"{SHARED_PARAMS} is missing: tests need ../shared beside the repository",
                    pytrace=False)
    assert PACKAGED_PARAMS.read_bytes() == SHARED_PARAMS.read_bytes()


def test_params_values_follow_the_file():
    p = load_params()
    assert p.d[0] == pytest.approx(0.67183)
    assert p.a[1] == 0.4318 and p.d[2] == 0.15005 and p.a[2] == 0.0203 and p.d[3] == 0.4318
    assert p.mass_kg.tolist() == [0.0, 17.4, 4.8, 0.82, 0.34, 0.09]
    assert ROBOT.jm_g2[0] == pytest.approx(0.0002 * 62.6111**2)
    assert p.tau_max.tolist() == [97.6, 186.4, 89.4, 24.2, 20.1, 21.3]
    assert set(p.simulation_notes) == {1, 3}


def test_params_errors_name_quantity_and_value(tmp_path):
    data = json.loads(PACKAGED_PARAMS.read_text())
    data["links"][1]["mass"]["value"] = -2.0
    bad = tmp_path / "p.json"
    bad.write_text(json.dumps(data))
    with pytest.raises(ParameterError, match=r"mass of link 2 = -2.0 kg should be >= 0"):
        load_params(bad)
    data["links"] = data["links"][:5]
    bad.write_text(json.dumps(data))
    with pytest.raises(ParameterError, match="should list 6 joints, got 5"):
        load_params(bad)
    bad.write_text("{not json")
    with pytest.raises(ParameterError, match="not valid JSON"):
        load_params(bad)
    with pytest.raises(ParameterError, match="cannot read"):
        load_params(tmp_path / "missing.json")


def test_shape_errors():
    with pytest.raises(ShapeError, match=r"q has shape \(5,\), should be \(6,\)"):
        ROBOT.fkine(np.zeros(5))
    with pytest.raises(ParameterError, match="friction 'sticky'"):
        puma560(friction="sticky")


# ---------------------------------------------------------------- kinematics
@given(angles)
def test_pose_and_jacobian_in_one_pass_are_fkine_and_jacob0(q):
    tool = replace(ROBOT, tool=ROBOT.fkine(np.array([0.3, -0.2, 0.1, 0.4, 0.5, -0.6])))
    for model in (ROBOT, tool):
        T, J = fkine_jacob0(model, q)
        np.testing.assert_array_equal(T, model.fkine(q))
        np.testing.assert_array_equal(J, model.jacob0(q))  # jacob0 is now this J
        # so J is also checked through another path: the point Jacobian of link 6 at the tool
        np.testing.assert_allclose(J, point_jacobian(model, q, T[:3, 3], 6), atol=1e-12)


@given(angles, angles)
def test_tool_state_is_the_pose_the_jacobian_and_the_tools_velocity(q, qd):
    tool = replace(ROBOT, tool=ROBOT.fkine(np.array([0.3, -0.2, 0.1, 0.4, 0.5, -0.6])))
    for model in (ROBOT, tool):
        T, J, twist = tool_state(model, q, qd)
        T1, J1 = fkine_jacob0(model, q)
        np.testing.assert_array_equal(T, T1)
        np.testing.assert_array_equal(J, J1)
        np.testing.assert_array_equal(twist, J1 @ qd)  # the loop's numbers, to the bit
        # and the velocity of the tool point by central differences of fkine along qd
        h = 1e-6
        dp = (model.fkine(q + h * qd)[:3, 3] - model.fkine(q - h * qd)[:3, 3]) / (2 * h)
        np.testing.assert_allclose(twist[:3], dp, atol=1e-6 * (1 + np.abs(qd).sum()))


@given(angles)
def test_tool_wrench_gives_back_the_wrench_behind_the_joint_torques(q):
    J = ROBOT.jacob0(q)
    wrench = np.array([30.0, -12.0, 55.0, 1.5, -0.7, 2.0])
    if np.linalg.cond(J) < 1e6:
        np.testing.assert_allclose(tool_wrench(J, J.T @ wrench), wrench, rtol=1e-6, atol=1e-6)
    assert np.isnan(tool_wrench(np.zeros((6, 6)), np.ones(6))).all()


@given(angles)
def test_jacobian_matches_finite_differences(q):
    J = ROBOT.jacob0(q)
    T0 = ROBOT.fkine(q)
    h = 1e-6
    for j in range(6):
        dq = np.zeros(6)
        dq[j] = h
        Tp, Tm = ROBOT.fkine(q + dq), ROBOT.fkine(q - dq)
        dp = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)
        dw = (_rotation_log(Tp[:3, :3] @ T0[:3, :3].T)
              - _rotation_log(Tm[:3, :3] @ T0[:3, :3].T)) / (2 * h)
        np.testing.assert_allclose(J[:3, j], dp, atol=1e-7)
        np.testing.assert_allclose(J[3:, j], dw, atol=1e-7)


@given(angles, rates)
def test_jdot_qd_matches_finite_differences(q, qd):
    robot = ROBOT.with_tool(np.array([[1, 0, 0, 0.01], [0, 1, 0, 0.02], [0, 0, 1, 0.15],
                                      [0, 0, 0, 1.0]]))
    h = 1e-6
    jdot = (robot.jacob0(q + h * qd) - robot.jacob0(q - h * qd)) / (2 * h)
    np.testing.assert_allclose(robot.jacob_dot_qd(q, qd), jdot @ qd, atol=1e-6)


def test_tool_and_base_transforms_compose():
    base = np.eye(4)
    base[:3, :3] = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]
    base[:3, 3] = [1.0, 2.0, 0.5]
    tool = np.eye(4)
    tool[2, 3] = 0.2
    robot = ROBOT.with_base(base).with_tool(tool)
    q = ROBOT.qn
    np.testing.assert_allclose(robot.fkine(q), base @ ROBOT.fkine(q) @ tool, atol=1e-14)
    # gravity is fixed in the world: a rotated base about z changes nothing
    np.testing.assert_allclose(robot.gravload(q), ROBOT.gravload(q), atol=1e-12)


# ---------------------------------------------------------------- dynamics
@given(angles)
def test_mass_matrix_symmetric_positive_definite(q):
    M = ROBOT.inertia(q)
    np.testing.assert_array_equal(M, M.T)
    assert np.min(np.linalg.eigvalsh(M)) > 1e-3
    # motor inertia sits on the diagonal only
    M_rigid = ROBOT.with_options(motor_inertia=False).inertia(q)
    np.testing.assert_allclose(M - M_rigid, np.diag(ROBOT.jm_g2), atol=1e-12)


@given(angles, rates, rates)
def test_rne_equals_mass_coriolis_gravity(q, qd, qdd):
    tau = ROBOT.rne(q, qd, qdd)
    model = ROBOT.inertia(q) @ qdd + ROBOT.coriolis(q, qd) @ qd + ROBOT.gravload(q)
    np.testing.assert_allclose(tau, model, atol=1e-9)


@given(angles, rates)
def test_coriolis_is_christoffel_form(q, qd):
    h = 1e-6
    mdot = (ROBOT.inertia(q + h * qd) - ROBOT.inertia(q - h * qd)) / (2 * h)
    N = mdot - 2 * ROBOT.coriolis(q, qd)
    np.testing.assert_allclose(N, -N.T, atol=1e-6)


@given(angles, rates)
def test_forward_dynamics_inverts_rne(q, qd):
    tau = np.linspace(-5, 5, 6)
    qdd = ROBOT.accel(q, qd, tau)
    np.testing.assert_allclose(ROBOT.rne(q, qd, qdd), tau, atol=1e-9)


def test_friction_options_are_opposed_to_motion():
    q, qd = ROBOT.qn, np.array([0.5, -0.5, 1.0, -1.0, 0.2, -0.2])
    zero = np.zeros(6)
    full = ROBOT.with_options(friction="full")
    visc = ROBOT.with_options(friction="viscous")
    base = ROBOT.rne(q, qd, zero)
    f_full = full.rne(q, qd, zero) - base
    f_visc = visc.rne(q, qd, zero) - base
    G = np.abs(ROBOT.params.gear_ratio)
    np.testing.assert_allclose(f_visc, ROBOT.params.viscous_friction * G**2 * qd, rtol=1e-12)
    tc = np.where(qd > 0, ROBOT.params.coulomb_friction[:, 0], ROBOT.params.coulomb_friction[:, 1])
    np.testing.assert_allclose(f_full - f_visc, G * tc, rtol=1e-12)
    assert np.all(np.sign(f_full) == np.sign(qd))


def test_payload_gravity_torque_equals_jacobian_transpose_weight():
    q = np.array([0.3, 0.6, -2.4, 0.4, -0.7, 0.2])
    com = np.array([0.01, -0.02, 0.12])
    payload = Payload(1.5, com, np.diag([1e-3, 2e-3, 3e-3]))
    loaded = ROBOT.with_payload(payload)
    T6 = ROBOT.fkine(q)
    p_world = T6[:3, :3] @ com + T6[:3, 3]
    from verification.robot.kinematics import point_jacobian

    Jp = point_jacobian(ROBOT, q, p_world, 6)
    expected = Jp[:3].T @ (-payload.mass_kg * ROBOT.gravity)
    np.testing.assert_allclose(loaded.gravload(q) - ROBOT.gravload(q), expected, atol=1e-12)
    assert loaded.with_payload(None).mass_kg[5] == pytest.approx(0.09)


@given(angles)
def test_task_space_inertia(q):
    J = ROBOT.jacob0(q)
    if np.linalg.cond(J) > 1e6:
        return
    Jinv = np.linalg.inv(J)
    expected = Jinv.T @ ROBOT.inertia(q) @ Jinv
    np.testing.assert_allclose(ROBOT.inertia_x(q), expected, rtol=1e-6,
                               atol=1e-8 * np.abs(expected).max())


# ---------------------------------------------------------------- inertia tensors
def test_invalid_published_tensors_detected_and_corrected():
    p = load_params()
    statuses = [check_inertia(I).status for I in p.inertia]
    assert statuses == ["triangle_violated", "ok", "triangle_violated", "ok", "ok", "ok"]
    fixed = physical_inertias(p)
    assert all(check_inertia(I).is_valid for I in fixed)
    # link 1 keeps its axial moment; link 3 moves only its smallest moment, to equality
    assert fixed[0][1, 1] == 0.35
    np.testing.assert_allclose(np.diag(fixed[2]), [0.066, 0.086, 0.020], atol=1e-15)
    np.testing.assert_array_equal(fixed[1], p.inertia[1])


@given(angles, rates, rates)
def test_link1_correction_changes_no_joint_torque(q, qd, qdd):
    physical = ROBOT.with_options(inertia_policy="physical")
    # undo the link-3 correction so only link 1 differs
    from dataclasses import replace

    inertias = np.array(physical.inertia_com)
    inertias[2] = ROBOT.inertia_com[2]
    only_link1 = replace(physical, inertia_com=inertias)
    np.testing.assert_allclose(only_link1.rne(q, qd, qdd), ROBOT.rne(q, qd, qdd), atol=1e-12)


def test_correct_inertia_rejects_indefinite():
    with pytest.raises(ParameterError, match="negative principal moment"):
        correct_inertia(np.diag([-1.0, 1.0, 1.0]))


# ---------------------------------------------------------------- inverse kinematics
@given(angles)
def test_ik_all_configurations_reach_the_pose(q):
    T = ROBOT.fkine(q)
    sols = ikine_all(ROBOT, T)
    assert set(sols) == set(CONFIGS)
    for sol in sols.values():
        if sol.status == "unreachable":
            continue
        dp, dr = pose_error(ROBOT.fkine(sol.q), T)
        assert dp < 1e-9 and dr < 1e-7, sol
    flags = configuration_flags(ROBOT, q)
    sol = sols[flags]
    if singularity_measures(ROBOT, q).wrist > 1e-6:
        np.testing.assert_allclose(np.angle(np.exp(1j * (sol.q - q))), 0, atol=1e-7)


def test_ik_unreachable_and_bad_config():
    T = np.eye(4)
    T[:3, 3] = [3.0, 0.0, 0.7]
    sol = ROBOT.ikine_a(T, "run")
    assert sol.status == "unreachable" and np.all(np.isnan(sol.q)) and not sol.success
    with pytest.raises(ParameterError, match="exactly one of 'l' and 'r'"):
        ROBOT.ikine_a(ROBOT.fkine(ROBOT.qn), "un")


# ---------------------------------------------------------------- singularities
def test_wrist_and_elbow_singularities_are_rank_deficient():
    from scipy.optimize import brentq

    q = np.array([0.2, 0.5, -1.0, 0.3, 0.0, 0.1])
    m = singularity_measures(ROBOT, q)
    assert m.status == "wrist" and m.wrist < 1e-12
    assert np.linalg.svd(ROBOT.jacob0(q), compute_uv=False)[-1] < 1e-12

    def elbow_signed(q3: float) -> float:
        qq = np.array([0.2, 0.5, q3, 0.3, 0.8, 0.1])
        frames = ROBOT.fkine_all(qq)
        z2 = frames[2][:3, 2]
        up = frames[2][:3, 3] - frames[1][:3, 3]
        fore = frames[4][:3, 3] - frames[2][:3, 3]
        return float(np.cross(up, fore) @ z2)

    q3 = brentq(elbow_signed, -2.5, -0.8)
    qs = np.array([0.2, 0.5, q3, 0.3, 0.8, 0.1])
    ms = singularity_measures(ROBOT, qs)
    assert ms.elbow < 1e-9
    assert np.linalg.svd(ROBOT.jacob0(qs), compute_uv=False)[-1] < 1e-9
    assert singularity_measures(ROBOT, ROBOT.qn).status == "ok"


@given(angles, rates)
def test_rigid_link_torque_reproduces_rotor_inertia(q, qd):
    from verification.robot.dynamics import rigid_link_torque

    rigid = ROBOT.with_options(motor_inertia=False)
    tau = np.array([30.0, -40.0, 12.0, 3.0, -2.0, 1.5])
    tau_ext = np.array([-5.0, 8.0, 1.0, 0.2, 0.1, -0.3])
    links = rigid_link_torque(rigid, q, qd, tau, ROBOT.jm_g2, tau_ext)
    np.testing.assert_allclose(rigid.accel(q, qd, links + tau_ext),
                               ROBOT.accel(q, qd, tau + tau_ext), rtol=1e-9, atol=1e-9)


@given(angles, rates, arrays(np.float64, 6, elements=st.floats(-1e3, 1e3)))
def test_rotor_compensation_is_the_saturation_then_rigid_link_torque(q, qd, tau_cmd):
    from verification.robot.dynamics import RotorCompensation, rigid_link_torque

    rigid = ROBOT.with_options(motor_inertia=False)
    tau_ext = np.array([-5.0, 8.0, 1.0, 0.2, 0.1, -0.3])
    applied, links = RotorCompensation(rigid, ROBOT.jm_g2, rigid.tau_max)(q, qd, tau_cmd,
                                                                           tau_ext)
    np.testing.assert_array_equal(applied, np.clip(tau_cmd, -rigid.tau_max, rigid.tau_max))
    np.testing.assert_array_equal(links, rigid_link_torque(rigid, q, qd, applied, ROBOT.jm_g2,
                                                           tau_ext))
    # without rotors the links get the saturated torque as it is
    applied, links = RotorCompensation(rigid, np.zeros(6), rigid.tau_max)(q, qd, tau_cmd,
                                                                          tau_ext)
    np.testing.assert_array_equal(links, applied)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_rotor_compensation_refuses_a_command_that_is_not_finite(bad):
    from verification.robot.dynamics import RotorCompensation

    rigid = ROBOT.with_options(motor_inertia=False)
    compensate = RotorCompensation(rigid, ROBOT.jm_g2, rigid.tau_max)
    tau = np.array([1.0, 2.0, bad, 0.0, 0.0, 0.0])
    with pytest.raises(ParameterError, match=r"torque command .* should be 6 finite N m"):
        compensate(ROBOT.qn, np.zeros(6), tau, np.zeros(6))
    with pytest.raises(ParameterError, match="rotor_inertia"):
        RotorCompensation(rigid, -ROBOT.jm_g2, rigid.tau_max)
    with pytest.raises(ParameterError, match="tau_max_n_m"):
        RotorCompensation(rigid, ROBOT.jm_g2, np.zeros(6))


# ---------------------------------------------------------------- computed torque
@given(angles, rates, rates)
def test_computed_torque_is_mass_matrix_times_u_plus_bias(q, qd, u):
    from verification.robot.control import computed_torque

    expected = ROBOT.inertia(q) @ u + ROBOT.coriolis(q, qd) @ qd + ROBOT.gravload(q)
    np.testing.assert_allclose(computed_torque(ROBOT, q, qd, u), expected, rtol=1e-9,
                               atol=1e-9 * max(1.0, np.abs(expected).max()))
    # the arm it drives is the double integrator qdd = u (feedback linearisation)
    np.testing.assert_allclose(ROBOT.accel(q, qd, computed_torque(ROBOT, q, qd, u)), u,
                               atol=1e-7)


@given(angles, rates, rates)
def test_task_space_computed_torque_gives_the_commanded_tool_acceleration(q, qd, u):
    from verification.robot.control import task_space_computed_torque

    J = ROBOT.jacob0(q)
    if np.linalg.cond(J) > 1e6:
        return
    tau = task_space_computed_torque(ROBOT, q, qd, u)
    qdd = ROBOT.accel(q, qd, tau)
    np.testing.assert_allclose(J @ qdd + ROBOT.jacob_dot_qd(q, qd), u, rtol=1e-6, atol=1e-6)


def test_task_space_computed_torque_refuses_a_singular_configuration():
    from verification.robot.control import task_space_computed_torque
    from verification.robot.errors import SingularConfigurationError

    q = np.array([0.2, 0.5, -1.0, 0.3, 0.0, 0.1])  # wrist singularity (q5 = 0)
    with pytest.raises(SingularConfigurationError, match="Jacobian is singular"):
        task_space_computed_torque(ROBOT, q, np.zeros(6), np.zeros(6))


def test_joint_pd_torque_is_eq5_in_joint_coordinates():
    from verification.robot.control import computed_torque, joint_pd_torque

    q, qd = ROBOT.qn, np.full(6, 0.1)
    q_ref, qd_ref, qdd_ref = q + 0.01, np.zeros(6), np.full(6, 0.5)
    u = qdd_ref + 60.0 * (qd_ref - qd) + 900.0 * (q_ref - q)
    np.testing.assert_allclose(joint_pd_torque(ROBOT, q, qd, q_ref, qd_ref, qdd_ref, 900.0, 60.0),
                               computed_torque(ROBOT, q, qd, u), atol=1e-12)


def test_results_serialise_to_json_without_nan():
    T = np.eye(4)
    T[:3, 3] = [3.0, 0.0, 0.7]
    data = ROBOT.ikine_a(T, "run").to_dict()
    assert data["status"] == "unreachable" and data["residual"] == "inf"
    assert data["q_rad"] == [None] * 6
    json.dumps(data, allow_nan=False)
    wrist = singularity_measures(ROBOT, np.array([0.2, 0.5, -1.0, 0.3, 0.0, 0.1])).to_dict()
    assert wrist["status"] == "wrist"
    json.dumps(wrist, allow_nan=False)
    assert check_inertia(np.diag([0.066, 0.086, 0.0125])).to_dict()["status"] == \
        "triangle_violated"
    assert Payload(0.5, np.zeros(3), np.eye(3) * 1e-4).to_dict()["mass_kg"] == 0.5
