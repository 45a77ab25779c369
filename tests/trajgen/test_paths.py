"""trajgen.paths: straight Cartesian, orientation and joint paths over a profile (eqs. 5-7)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from trajgen.errors import PathError
from trajgen.jerk import plan_jerk_limited
from trajgen.paths import (
    CartesianSegment,
    JointSegment,
    OrientationChange,
    desired_along_path,
    desired_at_time,
    rotation_about,
)
from trajgen.profile import evaluate, plan_profile
from trajgen.regularisation import StartSpeed, Truncation, VelocityBias

P0, P1 = np.array([0.4, -0.2, 0.3]), np.array([0.1, 0.5, 0.6])


DEFAULT_REG = StartSpeed(1e-3)


def profile_for(path, reg=DEFAULT_REG):
    return plan_profile(path.s_f, 0.5, 1.0, 20.0, regularisation=reg)


def test_cartesian_segment_and_direction_cosines():
    seg = CartesianSegment.between(P0, P1)
    assert seg.length_m == pytest.approx(np.linalg.norm(P1 - P0))
    cos = seg.direction_cosines
    assert np.linalg.norm(cos) == pytest.approx(1.0)
    assert cos == pytest.approx((P1 - P0) / seg.length_m)
    with pytest.raises(ValueError):
        seg.p0[0] = 1.0   # read-only


def test_cartesian_references_along_s():
    seg = CartesianSegment.between(P0, P1)
    profile = profile_for(seg)
    s = np.linspace(0.0, seg.length_m, 101)
    d = desired_along_path(seg, profile, s)
    assert d.x[0] == pytest.approx(P0) and d.x[-1] == pytest.approx(P1)
    x = evaluate(profile, s)
    assert np.linalg.norm(d.v, axis=1) == pytest.approx(x.v)
    assert d.a @ seg.direction_cosines == pytest.approx(x.a)
    # X_d moves along the segment: (X_d - P0) is parallel to P0P1.
    assert np.allclose(np.cross(d.x - P0, seg.direction_cosines), 0.0, atol=1e-15)


@pytest.mark.parametrize("reg", [StartSpeed(1e-3), Truncation(1e-4), VelocityBias(1e-2)],
                         ids=["w0", "delta", "bias"])
def test_time_based_references_are_derivatives_of_each_other(reg):
    seg = CartesianSegment.between(P0, P1)
    profile = profile_for(seg, reg)
    t = np.linspace(0.0, profile.duration_s, 40001)
    d = desired_at_time(seg, profile, t)
    dt = t[1] - t[0]
    assert np.allclose(np.gradient(d.x, dt, axis=0)[1:-1], d.v[1:-1], atol=1e-6)
    assert np.allclose(np.gradient(d.v, dt, axis=0)[2:-2], d.a[2:-2], atol=5e-3)


def test_jerk_limited_profile_on_a_path():
    seg = CartesianSegment.between(P0, P1)
    profile = plan_jerk_limited(seg.length_m, 0.5, 1.0, 5.0)
    d = desired_at_time(seg, profile, [0.0, profile.duration_s])
    assert d.x[0] == pytest.approx(P0) and d.x[1] == pytest.approx(P1)
    assert desired_along_path(seg, profile, [0.5 * seg.length_m]).v[0] == pytest.approx(
        profile.v_peak * seg.direction_cosines)


def test_orientation_change_by_the_angle_turned_through():
    r0 = Rotation.from_euler("xyz", [0.1, -0.4, 0.7]).as_matrix()
    r1 = Rotation.from_euler("xyz", [0.9, 0.2, -0.3]).as_matrix()
    turn = OrientationChange.between(r0, r1)
    assert turn.angle_rad == pytest.approx(Rotation.from_matrix(r1 @ r0.T).magnitude())
    profile = profile_for(turn)
    s = np.linspace(0.0, turn.angle_rad, 2001)
    d = desired_along_path(turn, profile, s)
    assert d.x[0] == pytest.approx(r0) and d.x[-1] == pytest.approx(r1)
    assert np.allclose(np.swapaxes(d.x, 1, 2) @ d.x, np.eye(3), atol=1e-12)
    # The angle from R0 grows with s: |log(R(s) R0^T)| = s.
    angles = Rotation.from_matrix(d.x @ r0.T).magnitude()
    assert angles == pytest.approx(s, abs=1e-9)
    # In time, dR/dt R^T = [omega]x with omega = v k.
    t = np.linspace(0.0, profile.duration_s, 20001)
    dt_ = desired_at_time(turn, profile, t)
    r_dot = np.gradient(dt_.x, t[1] - t[0], axis=0)
    skew = r_dot @ np.swapaxes(dt_.x, 1, 2)
    omega = np.stack([skew[:, 2, 1], skew[:, 0, 2], skew[:, 1, 0]], axis=1)
    assert np.allclose(omega[1:-1], dt_.v[1:-1], atol=1e-5)


def test_half_turn_orientation():
    r1 = rotation_about(np.array([0.0, 1.0, 0.0]), np.array([np.pi]))[0]
    turn = OrientationChange.between(np.eye(3), r1)
    assert turn.angle_rad == pytest.approx(np.pi)
    assert abs(turn.axis[1]) == pytest.approx(1.0)


def test_joint_segment():
    q0, q1 = np.zeros(6), np.array([0.3, -0.2, 0.5, 0.0, 0.1, -0.6])
    seg = JointSegment.between(q0, q1)
    profile = profile_for(seg)
    d = desired_along_path(seg, profile, [0.0, seg.length_rad / 2, seg.length_rad])
    assert d.x.shape == (3, 6)
    assert d.x[-1] == pytest.approx(q1) and d.x[1] == pytest.approx(q1 / 2)
    assert np.linalg.norm(d.v[1]) == pytest.approx(evaluate(profile, seg.length_rad / 2).v)


@pytest.mark.parametrize(("make", "message"), [
    (lambda: CartesianSegment.between(P0, P0), "Cartesian segment has zero length"),
    (lambda: CartesianSegment.between([0, 0], [1, 1]), "P0 should have 3 coordinates, not 2"),
    (lambda: CartesianSegment.between(P0, [np.nan, 0, 0]), "P1 = [nan, 0.0, 0.0] should be "
                                                           "finite"),
    (lambda: JointSegment.between([0, 0], [1, 1, 1]), "joint segment: start (2,) and end (3,)"),
    (lambda: OrientationChange.between(np.eye(3), 2 * np.eye(3)), "R1 should be a rotation"),
    (lambda: OrientationChange.between(np.eye(3), np.eye(3)), "orientation change has zero "
                                                              "angle"),
])
def test_path_errors(make, message):
    with pytest.raises(PathError) as err:
        make()
    assert str(err.value).startswith(message)


def test_profile_must_match_the_path():
    seg = CartesianSegment.between(P0, P1)
    with pytest.raises(PathError, match="profile length L = 1.0 should equal the path length"):
        desired_along_path(seg, plan_profile(1.0, 1, 1, 1), [0.0])
    with pytest.raises(PathError, match="needs a profile with a finite duration"):
        desired_at_time(seg, plan_profile(seg.length_m, 1, 1, 1), [0.0])
