"""The two-arm PyBullet world: layout, torque control, grasp/handover, stick, vision, log."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pybullet as p
import pytest

from verification.robot import ikine_all
from verification.robot.control import joint_pd_torque
from verification.robot.kinematics import point_jacobian
from verification.robot.urdf import COLLISION_RADII
from verification.sim.config import StickConfig, WorldConfig
from verification.sim.errors import SimConfigError
from verification.sim.logger import FIELDS, load_log
from verification.sim.scenarios import HoldStatus, controller_model, run_hold
from verification.sim.world import (
    STICK_SETTLE_S,
    StickPhase,
    StickPush,
    TwoArmWorld,
    stick_travel_m,
)

pytestmark = pytest.mark.sim

DOWN = np.diag([1.0, -1.0, -1.0])
ZERO = np.zeros(6)


def _pose(R: np.ndarray, pos) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = pos
    return T


def _ik(model, T) -> np.ndarray:
    sols = [s for s in ikine_all(model, T).values() if s.success and s.within_limits]
    assert sols, f"no IK solution within limits for {T[:3, 3]}"
    # the solution closest to the idle pose family (elbow up, right shoulder)
    return min(sols, key=lambda s: np.abs(s.q - np.array([0, 1.28, -3.52, 0, -0.9, 0])).sum()).q


def _min_jerk(q0, q1, t, t0, duration):
    s = np.clip((t - t0) / duration, 0.0, 1.0)
    shape = 10 * s**3 - 15 * s**4 + 6 * s**5
    dshape = (30 * s**2 - 60 * s**3 + 30 * s**4) / duration if 0 < s < 1 else 0.0
    ddshape = (60 * s - 180 * s**2 + 120 * s**3) / duration**2 if 0 < s < 1 else 0.0
    return q0 + shape * (q1 - q0), dshape * (q1 - q0), ddshape * (q1 - q0)


def _models(config: WorldConfig) -> list:
    """The controller's models of both arms (built by the caller, not by the world)."""
    return [controller_model(config, i) for i in range(2)]


@pytest.fixture()
def world():
    w = TwoArmWorld(log_steps=5000)
    yield w
    w.close()


@pytest.fixture()
def models(world):
    return _models(world.config)


def test_layout_reachable_and_collision_free(world, models):
    c = world.client
    gap = min(pt[8] for pt in p.getClosestPoints(world.arms[0].body, world.arms[1].body, 2.0,
                                                 physicsClientId=c))
    assert gap > 0.3
    for arm in world.arms:
        for other in (world.table, world.workpiece):
            pts = p.getClosestPoints(arm.body, other, 2.0, physicsClientId=c)
            assert min(pt[8] for pt in pts) > 0.05
    cfg = world.config
    _ik(models[0], _pose(DOWN, cfg.workpiece_start_m))
    _ik(models[1], _pose(DOWN, cfg.place_position_m))
    # handover: arm 1 reaches it pointing +x, arm 2 pointing -x (grippers face each other)
    towards_x = np.array([[0, 0, 1.0], [0, 1.0, 0], [-1.0, 0, 0]])
    _ik(models[0], _pose(towards_x, cfg.handover_position_m))
    _ik(models[1], _pose(-towards_x * [1, -1, 1], cfg.handover_position_m))


def test_torques_saturate_and_config_is_validated(world):
    world.step([np.full(6, 1e4), -np.full(6, 1e4)])
    data = world.log.arrays()
    np.testing.assert_array_equal(data["tau_applied"][0, 0], world.arms[0].model.tau_max)
    np.testing.assert_array_equal(data["tau_applied"][0, 1], -world.arms[1].model.tau_max)
    np.testing.assert_array_equal(data["tau_cmd"][0, 0], np.full(6, 1e4))
    with pytest.raises(SimConfigError, match="torque command"):
        world.step([np.full(5, 1.0), ZERO])
    steps = world.step_count
    for bad in (np.nan, np.inf):
        with pytest.raises(SimConfigError, match=r"torque command .* should be 6 finite N m"):
            world.step([ZERO, np.array([0.0, bad, 0.0, 0.0, 0.0, 0.0])])
    assert world.step_count == steps  # refused before the physics stepped
    with pytest.raises(SimConfigError, match=r"dt_s = 0.5 s should be between"):
        WorldConfig(dt_s=0.5)
    with pytest.raises(SimConfigError, match="contact_filter_steps = 4 should be odd"):
        WorldConfig(contact_filter_steps=4)


def _grasp_and_lift(use_payload: bool) -> tuple[float, np.ndarray, np.ndarray, object]:
    """Arm 1 grasps the workpiece, lifts it 12 cm and holds it; max joint error after 0.2 s."""
    with TwoArmWorld() as world:
        cfg = world.config
        models = _models(cfg)
        q_grasp = _ik(models[0], _pose(DOWN, cfg.workpiece_start_m))
        lift = np.asarray(cfg.workpiece_start_m) + [0.0, 0.0, 0.12]
        q_lift = _ik(models[0], _pose(DOWN, lift))
        world.arms[0].reset(q_grasp)
        event = world.grasp(0)
        model = models[0].with_payload(world.held_payload(0) if use_payload else None)
        errors = []
        for k in range(1500):
            t = k * cfg.dt_s
            q_ref, qd_ref, qdd_ref = _min_jerk(q_grasp, q_lift, t, 0.0, 0.7)
            q, qd = world.state(0)
            if t > 0.2:
                errors.append(np.abs(q - q_ref).max())
            tau1 = joint_pd_torque(model, q, qd, q_ref, qd_ref, qdd_ref, 900.0, 60.0)
            q2, qd2 = world.state(1)
            tau2 = joint_pd_torque(models[1], q2, qd2, cfg.idle_poses[1], ZERO, ZERO,
                                   900.0, 60.0)
            world.step([tau1, tau2])
        return max(errors), world.workpiece_pose()[:3, 3], lift, event


def test_computed_torque_hold_with_workpiece_grasped():
    error, position, lift, event = _grasp_and_lift(use_payload=True)
    assert event.status == "grasped" and event.distance_m < 1e-6
    assert event.payload.mass_kg == WorldConfig().workpiece_mass_kg
    assert error < 1e-3
    np.testing.assert_allclose(position, lift, atol=2e-3)  # the workpiece came along
    # the same move with the payload left out of the controller's model tracks worse
    error_without, _, _, _ = _grasp_and_lift(use_payload=False)
    assert error_without > 3 * error


def test_held_payload_follows_grasp_and_release(world, models):
    cfg = world.config
    world.arms[0].reset(_ik(models[0], _pose(DOWN, cfg.workpiece_start_m)))
    assert world.held_payload(0) is None
    world.grasp(0)
    held = world.held_payload(0)
    assert held.mass_kg == cfg.workpiece_mass_kg
    assert models[0].with_payload(held).mass_kg[5] == pytest.approx(0.09 + cfg.workpiece_mass_kg)
    world.release(0)
    assert world.held_payload(0) is None


@pytest.mark.parametrize(("friction", "waist_rad", "tolerance"), [
    (0.0, 0.0, 1e-6),
    # the waist turns the forearm along the stick's tip, so friction carries part of the
    # load; the normal force alone leaves about half of the contact torque unaccounted for
    # (measured 0.48), and the last 0.5 s still creeps at 5e-4 rad/s (residual 2e-5)
    (1.0, 0.05, 1e-4),
])
def test_stick_stops_moving_arm_and_force_balances_torque(friction, waist_rad, tolerance):
    cfg = WorldConfig(stick=StickConfig(max_force_n=2000.0, friction=friction))
    with TwoArmWorld(cfg, log_steps=2500) as world:
        models = _models(cfg)
        model = models[0]
        q0 = np.asarray(cfg.idle_poses[0])
        axis_point = world.link_point(0, 3, 0.6)
        # the elbow (joint 3) moves this forearm point in the arm's plane, across the
        # forearm: a stick pointing against that motion blocks it head-on
        v = point_jacobian(model, q0, axis_point, 3)[:3, 2]
        d = -v / np.linalg.norm(v)
        target = axis_point - (COLLISION_RADII["forearm"] + 0.05) * d
        world.push_stick(StickPush(tuple(target), tuple(d), 0.0, 10.0, depth_m=0.0))
        q1 = q0 + [waist_rad, 0, 0.4, 0, 0, 0]
        for k in range(2500):
            t = k * cfg.dt_s
            q_ref, qd_ref, qdd_ref = _min_jerk(q0, q1, t, 0.4, 1.2)
            q, qd = world.state(0)
            tau1 = joint_pd_torque(model, q, qd, q_ref, qd_ref, qdd_ref, 400.0, 40.0)
            q2, qd2 = world.state(1)
            tau2 = joint_pd_torque(models[1], q2, qd2, cfg.idle_poses[1], ZERO, ZERO,
                                   400.0, 40.0)
            world.step([tau1, tau2])
        data = world.log.arrays()
    moved = data["q"][-1, 0, 2] - q0[2]
    # blocked: the elbow stopped well short of the reference's +0.4 rad
    assert 0.05 < moved < 0.3
    if waist_rad:  # friction held the waist short of its reference
        assert 0.0 < data["q"][-1, 0, 0] - q0[0] < 0.8 * waist_rad
    assert data["stick_force"][-1, 0] > 50.0
    assert np.abs(data["stick_tip"][-1] - target).max() < 0.01  # the stick held its ground
    # quasi-static balance M qdd + C qd + g = tau + J^T F over the last 0.5 s
    dt = cfg.dt_s
    for k in range(2000, 2490, 35):
        q, qd = data["q"][k, 0], data["qd"][k, 0]
        qdd = (data["qd"][k + 1, 0] - data["qd"][k - 1, 0]) / (2 * dt)
        needed = model.rne(q, qd, qdd) - data["tau_applied"][k + 1, 0]
        contact = data["contact_torque_filtered"][k, 0]
        assert np.linalg.norm(contact) > 10.0
        assert np.linalg.norm(contact - needed) < tolerance * np.linalg.norm(contact), k


def test_the_stick_yield_is_how_far_the_hand_lost_the_tip(world, models):
    """Pressed into free air the tip stays on the hand's point; pressed 50 mm into the table
    (which no 200 N hand moves) it stays on the table top, 50 mm off; None outside a hold."""
    cfg = world.config
    top = np.asarray(cfg.table_centre, dtype=float) + [0.0, -0.2, 0.5 * cfg.table_size[2]]
    down = (0.0, 0.0, -1.0)
    air = StickPush(tuple(top + [0.0, 0.0, 0.3]), down, 0.0, 0.4, depth_m=0.0)
    table = StickPush(tuple(top), down, 1.0, 0.4, depth_m=0.05)
    for push in (air, table):
        world.push_stick(push)
        assert world.stick_stop(push) is None
    seen: dict[str, list] = {"air": [], "table": [], "neither": []}
    for _ in range(2000):
        taus = [joint_pd_torque(models[i], *world.state(i), cfg.idle_poses[i], ZERO, ZERO,
                                400.0, 40.0) for i in range(2)]
        world.step(taus)
        in_air, on_table = world.stick_yield_m(air), world.stick_yield_m(table)
        assert in_air is None or on_table is None
        key = "air" if in_air is not None else "table" if on_table is not None else "neither"
        seen[key].append((world.t_s, in_air if key == "air" else on_table))
    for key, push, depth in (("air", air, 0.0), ("table", table, 0.05)):
        times, yields = np.array(seen[key]).T
        start = push.t_start_s + (push.approach_m + depth) / cfg.stick.speed_m_s
        # from STICK_SETTLE_S after the hand stops to the end of the hold, every step
        assert times[0] == pytest.approx(start + STICK_SETTLE_S, abs=2.5 * cfg.dt_s)
        assert times[-1] == pytest.approx(start + push.hold_s, abs=2.5 * cfg.dt_s)
        if depth == 0.0:
            assert yields.max() < 1e-4
        else:
            assert np.all(np.abs(yields - depth) < 3e-3)
    assert seen["neither"]


def test_a_stick_that_stops_at_contact_names_the_arm_it_met(world, models):
    """Sent 50 mm past the surface of arm 1's idle forearm, the hand stops at the touch and
    says so: arm 1 (index 0), short of its travel."""
    cfg = world.config
    point = world.link_point(0, 3, 0.5)
    radial = point - np.asarray(cfg.bases[0], dtype=float)[:3, 3]
    radial[2] = 0.0
    d = -radial / np.linalg.norm(radial)
    target = point - (COLLISION_RADII["forearm"] - 0.05) * d
    push = StickPush(tuple(target), tuple(d), 0.0, 0.3, depth_m=0.0, stop_at_contact=True)
    world.push_stick(push)
    for _ in range(500):
        world.step([joint_pd_torque(models[i], *world.state(i), cfg.idle_poses[i], ZERO, ZERO,
                                    400.0, 40.0) for i in range(2)])
    arm, short = world.stick_stop(push)
    assert arm == 0 and 0.03 < short < push.approach_m


@pytest.mark.parametrize("tau, reach, phase, x", [
    (0.1, 0.2, StickPhase.MOVING_IN, 0.05),
    (0.39, 0.2, StickPhase.MOVING_IN, 0.195),
    (0.42, 0.2, StickPhase.SETTLING, 0.2),
    (0.46, 0.2, StickPhase.HOLDING, 0.2),
    (1.4, 0.2, StickPhase.HOLDING, 0.2),
    (1.5, 0.2, StickPhase.WITHDRAWING, 0.15),
    (1.9, 0.2, StickPhase.PARKED, 0.0),
    # stopped at a touch 0.1 in: held from then on, until the whole push's hold ends
    (0.19, 0.1, StickPhase.MOVING_IN, 0.095),
    (0.22, 0.1, StickPhase.SETTLING, 0.1),
    (0.3, 0.1, StickPhase.HOLDING, 0.1),
    (1.4, 0.1, StickPhase.HOLDING, 0.1),
    (1.5, 0.1, StickPhase.WITHDRAWING, 0.05),
    (1.7, 0.1, StickPhase.PARKED, 0.0),
])
def test_the_stick_s_hand_moves_in_holds_and_withdraws(tau, reach, phase, x):
    """0.2 m in at 0.5 m/s (0.4 s), held to 0.4 + 1.0 s, then out at the same speed."""
    got_phase, got_x = stick_travel_m(tau, reach, 0.4, 1.0, 0.5)
    assert got_phase is phase and got_x == pytest.approx(x)


def test_a_stick_that_stops_at_contact_rests_where_it_met_the_table(world, models):
    """Sent 50 mm into the table with ``stop_at_contact``, the hand stops the stick on the
    table top: no longer moving in from the touch on, held there (its yield from then on
    under 1 mm) until the whole push's hold would end, then withdrawn and parked."""
    cfg = world.config
    top = np.asarray(cfg.table_centre, dtype=float) + [0.0, -0.2, 0.5 * cfg.table_size[2]]
    push = StickPush(tuple(top), (0.0, 0.0, -1.0), 0.0, 0.4, depth_m=0.05,
                     stop_at_contact=True)
    world.push_stick(push)
    t_in = (push.approach_m + push.depth_m) / cfg.stick.speed_m_s
    rows = []
    for _ in range(1400):
        taus = [joint_pd_torque(models[i], *world.state(i), cfg.idle_poses[i], ZERO, ZERO,
                                400.0, 40.0) for i in range(2)]
        world.step(taus)
        rows.append((world.t_s, world.stick_moving_in(push), world.stick_yield_m(push)))
    tip = world.log.arrays()["stick_tip"]
    tip_z = tip[:, 2]
    times = np.array([r[0] for r in rows])
    moving = np.array([r[1] for r in rows])
    held = np.array([r[2] is not None for r in rows])
    touch_s = push.approach_m / cfg.stick.speed_m_s  # the tip reaches the table top
    assert times[moving].max() == pytest.approx(touch_s, abs=0.01)
    assert tip_z.min() > top[2] - 2e-3  # not pressed 50 mm into the table
    assert times[held].min() == pytest.approx(touch_s + STICK_SETTLE_S, abs=0.01)
    assert times[held].max() == pytest.approx(t_in + push.hold_s, abs=2.5 * cfg.dt_s)
    assert max(r[2] for r in rows if r[2] is not None) < 1e-3
    arm, short = world.stick_stop(push)
    assert arm is None and short == pytest.approx(push.depth_m, abs=3e-3)  # the table
    back_s = t_in + push.hold_s + push.approach_m / cfg.stick.speed_m_s
    parked = times > back_s + 0.01
    assert parked.any()
    assert np.all(np.linalg.norm(tip[parked] - cfg.stick.parked, axis=1) < cfg.stick.length_m)


def test_grasp_handover_release(world, models):
    cfg = world.config
    centre = np.asarray(cfg.handover_position_m)
    towards_x = np.array([[0, 0, 1.0], [0, 1.0, 0], [-1.0, 0, 0]])
    q1 = _ik(models[0], _pose(towards_x, centre - [0.008, 0, 0]))
    q2 = _ik(models[1], _pose(-towards_x * [1, -1, 1], centre + [0.008, 0, 0]))
    assert world.grasp(1).status == "out_of_tolerance"
    p.resetBasePositionAndOrientation(world.workpiece, list(centre), [0, 0, 0, 1],
                                      physicsClientId=world.client)
    world.arms[0].reset(q1)
    world.arms[1].reset(q2)
    assert world.grasp(0).status == "grasped"
    ev2 = world.grasp(1)
    assert ev2.status == "grasped" and world.holds(0) and world.holds(1)
    assert json.loads(json.dumps(ev2.to_dict(), allow_nan=False))["payload"]["mass_kg"] == \
        cfg.workpiece_mass_kg
    # during the handover each arm carries half the workpiece
    assert world.held_payload(0).mass_kg == pytest.approx(0.5 * cfg.workpiece_mass_kg)
    assert world.held_payload(1).mass_kg == pytest.approx(0.5 * cfg.workpiece_mass_kg)
    refs = [q1, q2]

    def hold(n):
        for _ in range(n):
            taus = []
            for i in range(2):
                q, qd = world.state(i)
                model = models[i].with_payload(world.held_payload(i))
                taus.append(joint_pd_torque(model, q, qd, refs[i], ZERO, ZERO, 900.0, 60.0))
            world.step(taus)

    hold(100)
    assert world.release(0).status == "released"
    assert world.held_payload(1).mass_kg == pytest.approx(cfg.workpiece_mass_kg)
    not_held = world.release(0)
    assert not_held.status == "not_held"
    assert not_held.to_dict() == {"status": "not_held", "arm": 0, "t_s": not_held.t_s,
                                  "distance_m": None, "payload": None}
    hold(300)
    offset = world.workpiece_pose()[:3, 3] - world.tool_pose(1)[:3, 3]
    assert np.linalg.norm(offset) < 0.0085 + 1e-3
    assert not world.holds(0) and world.holds(1)
    world.release(1)
    z_before = world.workpiece_pose()[2, 3]
    hold(200)
    assert world.workpiece_pose()[2, 3] < z_before - 0.1  # let go: it falls
    kinds = [e["event"] for e in world.log.events]
    assert kinds == ["grasp_failed", "grasp", "grasp", "release", "release"]


@pytest.mark.parametrize("noise_m", [0.0, 0.002])
def test_vision_locates_workpiece_within_stated_noise(noise_m):
    cfg = WorldConfig(camera=replace(WorldConfig().camera, noise_m=noise_m), seed=3)
    with TwoArmWorld(cfg) as world:
        for position in (cfg.workpiece_start_m, cfg.place_position_m, (0.62, -0.38, 0.325)):
            p.resetBasePositionAndOrientation(world.workpiece, list(position), [0, 0, 0, 1],
                                              physicsClientId=world.client)
            ev = world.locate_workpiece()
            assert ev.status == "located" and ev.n_pixels > 50
            bound = 4 * noise_m + 0.5 * ev.pixel_footprint_m
            err = np.abs(ev.position_m - np.asarray(position))
            assert np.all(err <= bound + 1e-3), (err, bound)
        p.resetBasePositionAndOrientation(world.workpiece, [5.0, 5.0, 0.3], [0, 0, 0, 1],
                                          physicsClientId=world.client)
        unseen = world.locate_workpiece()
        assert unseen.status == "not_visible"
        assert unseen.to_dict()["position_m"] is None
        assert unseen.to_dict()["status"] == "not_visible"


def test_same_scenario_same_log(tmp_path):
    kwargs = {"stick_start_s": 0.02, "stick_hold_s": 0.2}
    a = run_hold(0.4, log_path=tmp_path / "a.npz", **kwargs)
    b = run_hold(0.4, log_path=tmp_path / "b.npz", **kwargs)
    la, ea = load_log(a.log_path)
    lb, eb = load_log(b.log_path)
    assert a.status == HoldStatus.OK and a.to_dict()["status"] == "ok"
    assert set(la) == set(FIELDS)
    for name in FIELDS:
        np.testing.assert_array_equal(la[name], lb[name], err_msg=name)
    assert ea == eb and ea[0]["event"] == "stick_in"
    assert la["stick_force"][:, 0].max() > 10.0  # the stick really touched arm 1


def test_seeded_measurement_noise():
    def measured(seed):
        with TwoArmWorld(WorldConfig(joint_noise_rad=1e-4, seed=seed)) as world:
            return world.state(0)[0]

    np.testing.assert_array_equal(measured(1), measured(1))
    assert not np.array_equal(measured(1), measured(2))


@pytest.mark.parametrize("rotor", ["reflected", "none"])
def test_plant_accelerates_as_its_model(rotor):
    """One step from rest: PyBullet's dq/dt equals the forward dynamics of controller_model."""
    with TwoArmWorld(WorldConfig(rotor_inertia=rotor)) as world:
        models = _models(world.config)
        q0 = np.asarray(world.config.idle_poses[0]) + [0.1, -0.2, 0.3, 0.4, 0.2, -0.3]
        world.arms[0].reset(q0)
        tau = models[0].gravload(q0) + [20.0, -30.0, 10.0, 2.0, -1.5, 1.0]
        expected = models[0].accel(q0, ZERO, tau)
        world.step([tau, models[1].gravload(world.config.idle_poses[1])])
        qdd = world.state(0, noisy=False)[1] / world.config.dt_s
        np.testing.assert_allclose(qdd, expected, rtol=1e-6, atol=1e-6)
        assert models[0].motor_inertia == (rotor == "reflected")
        rigid = models[0].with_options(motor_inertia=rotor != "reflected")
        assert np.abs(rigid.accel(q0, ZERO, tau) - expected).max() > 1.0


def test_logged_tool_pose_and_twist_match_the_model(world, models):
    q = np.asarray(world.config.idle_poses[0]) + [0.2, -0.1, 0.2, 0.3, -0.4, 0.5]
    qd = np.array([0.3, -0.2, 0.5, 1.0, -1.0, 0.7])
    world.arms[0].reset(q, qd)
    world.step([models[0].gravload(q),
                models[1].gravload(world.config.idle_poses[1])])
    data = world.log.arrays()
    q1, qd1 = data["q"][0, 0], data["qd"][0, 0]
    np.testing.assert_allclose(data["tool_vel"][0, 0], models[0].jacob0(q1) @ qd1,
                               atol=1e-12)
    T = models[0].fkine(q1)
    np.testing.assert_allclose(data["tool_pos"][0, 0], T[:3, 3], atol=1e-12)
    from verification.sim.arm import matrix_from_quaternion

    np.testing.assert_allclose(matrix_from_quaternion(data["tool_quat"][0, 0]), T[:3, :3],
                               atol=1e-12)


def test_workpieces_appear_one_after_another(world):
    """The next workpiece appears while the last is held; a grasp takes the nearest one."""
    first = world.workpiece
    T = world.tool_pose(0)
    p.resetBasePositionAndOrientation(first, list(T[:3, 3]), [0, 0, 0, 1],
                                      physicsClientId=world.client)
    assert world.grasp(0).status == "grasped"
    second = world.add_workpiece((0.55, -0.45, 0.325))
    assert world.workpiece == second and world.workpieces == [first, second]
    assert world.held_payload(0).mass_kg == pytest.approx(world.config.workpiece_mass_kg)
    # arm 2 at the held one (a handover): both hold the same body, half each
    p.resetBasePositionAndOrientation(second, [5.0, 5.0, 0.3], [0, 0, 0, 1],
                                      physicsClientId=world.client)
    T2 = world.tool_pose(1)
    p.resetBasePositionAndOrientation(first, list(T2[:3, 3]), [0, 0, 0, 1],
                                      physicsClientId=world.client)
    world.release(0)
    assert world.grasp(1).status == "grasped"
    assert world.held_workpiece(1) == first  # the nearest, not the current one
    T1 = world.tool_pose(0)
    p.resetBasePositionAndOrientation(second, list(T1[:3, 3]), [0, 0, 0, 1],
                                      physicsClientId=world.client)
    assert world.grasp(0).status == "grasped"
    assert world.held_workpiece(0) == second
    # different bodies: each arm carries a whole one
    assert world.held_payload(0).mass_kg == pytest.approx(world.config.workpiece_mass_kg)
    assert world.held_payload(1).mass_kg == pytest.approx(world.config.workpiece_mass_kg)
