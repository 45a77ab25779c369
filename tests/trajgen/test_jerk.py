"""trajgen.jerk: |u| <= j_max/sqrt(w) is Ruckig's jerk-limited time-optimal motion."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.integrate import quad

from tests.trajgen.profile_strategies import log_uniform
from tests.trajgen.ruckig_oracle import ruckig_trajectory
from trajgen import derivation
from trajgen.errors import LimitError
from trajgen.jerk import (
    jerk_evaluate,
    jerk_kinematics_at_time,
    jerk_s_at_time,
    jerk_state_at,
    jerk_time_at,
    plan_jerk_limited,
)
from trajgen.profile import Case

jerk_limits = st.tuples(log_uniform(-2, 2), log_uniform(-1, 1), log_uniform(-1, 1),
                        log_uniform(-1, 2))


@given(jerk_limits)
def test_duration_equals_ruckig(lim):
    p = plan_jerk_limited(*lim)
    assert p.duration_s == pytest.approx(ruckig_trajectory(*lim).duration, rel=1e-6)


@given(jerk_limits)
def test_motion_equals_ruckig_at_every_time(lim):
    p = plan_jerk_limited(*lim)
    trajectory = ruckig_trajectory(*lim)
    t = np.linspace(0.0, p.duration_s, 41)
    s, v, a = jerk_kinematics_at_time(p, t)
    expected = np.array([[x[0] for x in trajectory.at_time(ti)] for ti in t])
    assert np.allclose(s, expected[:, 0], atol=1e-6 * lim[0], rtol=0)
    assert np.allclose(v, expected[:, 1], atol=1e-6 * lim[1], rtol=0)
    assert np.allclose(a, expected[:, 2], atol=1e-6 * lim[2], rtol=0)


@given(jerk_limits)
def test_the_s_domain_bound_holds_and_time_inverts(lim):
    length, v_max, a_max, j_max = lim
    p = plan_jerk_limited(*lim)
    s = np.linspace(0.0, length, 401)[1:-1]
    x = jerk_evaluate(p, s)
    assert np.all(np.abs(x.u) * x.v <= j_max * (1 + 1e-9))          # |u| <= j / sqrt(w)
    assert np.all(np.abs(x.a) <= a_max * (1 + 1e-12))
    assert np.all(x.w <= v_max * v_max * (1 + 1e-12))
    t = jerk_time_at(p, s)
    assert np.all(np.diff(t) > 0.0)
    assert np.allclose(jerk_s_at_time(p, t), s, atol=1e-10 * length, rtol=0)


@pytest.mark.parametrize(("limits", "case"), [
    ((10.0, 2.0, 1.0, 1.0), Case.A), ((10.0, 0.5, 1.0, 1.0), Case.B),
    ((3.0, 2.0, 1.0, 1.0), Case.C), ((0.5, 2.0, 1.0, 1.0), Case.D),
])
def test_each_case_and_its_finite_s_domain_time(limits, case):
    p = plan_jerk_limited(*limits)
    assert p.case is case and p.status == "ok"
    # t = ∫ ds / v(s) converges although v(s0) = 0: v ~ s^(2/3) near rest.
    points = [x for x in p.arc_starts[1:] if 0.0 < x < p.length_m]
    total = quad(lambda s: 1.0 / jerk_state_at(p, s)[1], 0.0, p.length_m, points=points,
                 limit=400)[0]
    assert total == pytest.approx(p.duration_s, rel=1e-6)


def test_start_matches_the_symbolic_derivation():
    j = 2.5
    p = plan_jerk_limited(10.0, 2.0, 1.0, j)
    time = derivation.jerk_bound_start()["time"]
    for s in (1e-4, 1e-2, p.arc_starts[1] * 0.9):
        expected = float(time.subs({derivation.sigma: s, derivation.j_max: j}))
        assert float(jerk_time_at(p, s)) == pytest.approx(expected, rel=1e-12)


def test_comparable_limits_agree_with_the_u_bound_at_full_speed():
    """With j_max = u_max v_max, |u| <= j_max/v is exactly u_max where v = v_max."""
    from trajgen.profile import evaluate, plan_profile

    length, v_max, a_max, u_max = 10.0, 2.0, 1.0, 1.5
    u_profile = plan_profile(length, v_max, a_max, u_max)
    j_profile = plan_jerk_limited(length, v_max, a_max, u_max * v_max)
    s = 0.5 * length
    assert evaluate(u_profile, s).v == j_profile.v_peak == v_max
    assert math.isinf(u_profile.duration_s) and math.isfinite(j_profile.duration_s)


def test_invalid_jerk_limit_is_named():
    with pytest.raises(LimitError, match=r"maximum jerk j_max = -1.0 \[m/s\^3\] should be a "
                                         r"finite number larger than zero"):
        plan_jerk_limited(1.0, 1.0, 1.0, -1.0)


def test_record():
    rec = plan_jerk_limited(10.0, 2.0, 1.0, 1.0).to_dict()
    assert rec["bound"] == "jerk" and rec["duration_s"] == 8.0 and rec["case"] == "A"
    assert rec["arc_times"] == [1.0, 1.0, 1.0, 2.0, 1.0, 1.0, 1.0]
