"""Eq. 6-7 along the path: profile, k_v condition, goal condition, Lyapunov region, cross-path.

Every verdict is checked by simulating the sampled double integrator (1 ms, zero-order hold,
one sample of delay) under the law itself.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import trajgen.profile as trajgen_profile
from trajgen.control import default_bias_shape, path_force
from trajgen.profile import plan_profile, speed_slope
from verification.stability.path_tracking import (
    analyse_event_based,
    goal_linearisation,
    kv_min,
    lyapunov_certificate,
    max_negative_speed_slope,
)
from verification.stability.simulate import simulate_along_path

PERIOD, DELAY = 0.001, 1


def evaluate(profile, s):
    """(w, a) of trajgen's profile at s."""
    samples = trajgen_profile.evaluate(profile, s)
    return samples.w, samples.a

limits = st.tuples(
    st.floats(0.02, 3.0),  # length [m]
    st.floats(0.05, 2.0),  # v_max [m/s]
    st.floats(0.1, 5.0),  # a_max [m/s^2]
    st.floats(1.0, 100.0),  # u_max [1/s^2]
)


@pytest.mark.parametrize(
    ("args", "case"),
    [
        ((1.0, 0.5, 1.0, 20.0), "A"),
        ((1.0, 0.1, 1.0, 20.0), "B"),
        ((0.3, 0.5, 1.0, 20.0), "C"),
        ((0.05, 0.5, 1.0, 20.0), "D"),
        ((0.01, 0.1, 1.0, 20.0), "D"),
    ],
)
def test_every_profile_case_ends_at_rest_within_limits(args, case):
    profile = plan_profile(*args)
    assert profile.case == case
    s = np.linspace(0.0, profile.length_m, 100001)
    w, a = evaluate(profile, s)
    assert w[0] == 0.0 and w[-1] == 0.0
    assert np.max(w) <= profile.v_max**2 * (1 + 1e-12)
    assert np.max(np.abs(a)) <= profile.a_max * (1 + 1e-12)
    # dw/ds = 2a (eq. 2), numerically
    assert np.allclose(np.gradient(w, s)[1:-1], 2 * a[1:-1], atol=5e-3 * profile.a_max)


@given(limits)
def test_largest_negative_speed_slope_is_sqrt_u_max_on_the_final_arc(lims):
    profile = plan_profile(*lims)
    value, (lo, hi) = max_negative_speed_slope(profile)
    s = np.linspace(0.0, profile.length_m, 200001)[1:-1]
    _, slope = speed_slope(profile, s)
    assert float(np.max(-slope)) == pytest.approx(value, rel=1e-5)
    on_arc = (s > lo + 1e-9) & (s < hi)
    assert np.allclose(-slope[on_arc], value, rtol=1e-5)
    assert np.all(-slope[s < lo - 1e-6 * profile.length_m] < value * (1 + 1e-6))
    assert kv_min(profile) == value == math.sqrt(profile.u_max)


def _tracking_error(profile, traj):
    w, _ = evaluate(profile, traj.position_m)
    return np.sqrt(w) - traj.velocity_m_s


def test_error_equation_of_spec_holds_along_a_simulation():
    """e = v_d(s) - s' obeys e' = -(k_v + v_d'(s)) e - b(s): derived, and checked here."""
    profile = plan_profile(0.5, 0.5, 1.0, 16.0)
    k_v, k0, k1, k2 = 6.0, 0.3, 1.0, 20.0
    traj = simulate_along_path(profile, k_v, k0, k1, k2, 1e-4, 0, 0.0, 0.0, 3.0)
    e = _tracking_error(profile, traj)
    _, slope = speed_slope(profile, traj.position_m)
    b = k0 * default_bias_shape(profile.length_m - traj.position_m, k1, k2)
    predicted = -(k_v + slope) * e - b
    measured = np.gradient(e, traj.time_s)
    keep = (traj.position_m > 0.01) & (traj.position_m < 0.49)
    assert np.max(np.abs(measured[keep] - predicted[keep])) < 0.02 * np.max(np.abs(b))


def _final_arc_run(k_v, where, rel_error, period, delay):
    profile = plan_profile(0.5, 0.5, 1.0, 16.0)
    s0 = profile.arc_starts[6] + where * profile.arc_lengths[6]
    v0 = float(speed_slope(profile, s0)[0])
    e0 = -rel_error * v0  # a little too fast
    traj = simulate_along_path(profile, k_v, 0.0, 0.0, 0.0, period, delay, s0, v0 - e0, 1.5)
    e = _tracking_error(profile, traj)
    on_arc = (traj.position_m > profile.arc_starts[6]) & (traj.position_m < profile.length_m)
    last = int(np.flatnonzero(~on_arc)[0]) - 1 if not on_arc.all() else len(e) - 1
    return profile, traj, e, e0, last


@settings(max_examples=20)  # each example simulates 15 000 steps
@given(st.floats(0.4, 0.85) | st.floats(1.15, 2.5), st.floats(0.2, 0.8))
def test_kv_condition_rate_on_the_final_arc(kv_ratio, where):
    """On the final arc e' = (sqrt(u_m) - k_v) e exactly (fine sampling, no delay)."""
    k_v = kv_ratio * 4.0
    profile, traj, e, e0, last = _final_arc_run(k_v, where, 0.02, 1e-4, 0)
    assert kv_min(profile) == 4.0
    expected = np.exp((4.0 - k_v) * traj.time_s[: last + 1])
    assert np.allclose(e[: last + 1] / e0, expected, rtol=0.02, atol=2e-3)


@given(st.floats(0.4, 0.85) | st.floats(1.15, 2.5), st.floats(0.2, 0.8))
def test_kv_condition_both_sides_by_sampled_simulation(kv_ratio, where):
    """As it runs (1 ms, one sample of delay): e grows below kv_min and decays above."""
    k_v = kv_ratio * 4.0
    _, _, e, e0, last = _final_arc_run(k_v, where, 0.1, PERIOD, DELAY)
    if kv_ratio < 1:
        assert np.max(np.abs(e[: last + 1])) > 1.3 * abs(e0)
    else:
        assert np.max(np.abs(e)) <= abs(e0) * (1 + 1e-9)
        assert abs(e[-1]) < abs(e0) * math.exp(-(k_v - 4.0) * 1.0)


@given(st.floats(1.1, 3.0), st.floats(0.0, 0.45), st.floats(0.05, 0.3), st.sampled_from([-1, 1]))
def test_error_never_grows_over_the_profile_above_kv_min(kv_ratio, where, size, sign):
    profile = plan_profile(0.5, 0.5, 1.0, 16.0)
    k_v = kv_ratio * kv_min(profile)
    s0 = profile.length_m * (0.5 + where)  # the second half, where v_d' <= 0
    v0 = float(speed_slope(profile, s0)[0])
    e0 = sign * size * v0
    period = 1e-4
    traj = simulate_along_path(profile, k_v, 0.0, 0.0, 0.0, period, 0, s0, v0 - e0, 1.0)
    e = np.abs(_tracking_error(profile, traj))
    inside = traj.position_m < profile.length_m
    e = e[inside]
    # The hold makes a(s) lag by T/2: a forcing of order T u_m v_m / 2 that the decay at rate
    # k_v - sqrt(u_m) balances; above that floor |e| must decrease at every step.
    floor = period * profile.u_max * profile.v_max / (k_v - kv_min(profile))
    growing = np.diff(e) > 0.0
    assert np.all(e[:-1][growing] < floor)
    # and at least as fast as the slowest rate, k_v - sqrt(u_m), on the final arc
    t_last = traj.time_s[inside][-1]
    # (the decay of the initial error plus the forced floor: their sum, by superposition)
    assert e[-1] < abs(e0) * math.exp(-(k_v - 4.0) * t_last) * 1.01 + floor


@given(st.floats(0.2, 0.8), st.sampled_from([0.6, 1.4]), st.floats(0.05, 0.5))
def test_goal_condition_both_sides_by_simulation(kv_ratio, side, sigma_frac):
    """k_v < kv_min, so only the bias can make the goal stable: k0 k1 k2 vs u_m - k_v sqrt(u_m)."""
    profile = plan_profile(0.5, 0.5, 1.0, 16.0)
    u_m = profile.u_max
    k_v = kv_ratio * math.sqrt(u_m)
    k1, k2 = 1.0, 40.0
    k0 = side * (u_m - k_v * math.sqrt(u_m)) / (k1 * k2)
    goal = goal_linearisation(u_m, k_v, k0, k1, k2)
    assert goal.is_stable == (side > 1)
    sigma0 = sigma_frac * profile.arc_lengths[6] * 0.2
    traj = simulate_along_path(
        profile, k_v, k0, k1, k2, PERIOD, DELAY, profile.length_m - sigma0, 0.0, 12.0
    )
    sigma_end = profile.length_m - traj.position_m[-1]
    if goal.is_stable:
        assert abs(sigma_end) < 0.05 * sigma0
    else:
        assert sigma_end > sigma0  # pushed back from the goal, to a rest point short of it


def test_goal_is_approached_from_past_it_too():
    profile = plan_profile(0.5, 0.5, 1.0, 16.0)
    traj = simulate_along_path(profile, 10.0, 0.2, 1.0, 50.0, PERIOD, DELAY, 0.52, 0.0, 8.0)
    assert abs(traj.position_m[-1] - 0.5) < 1e-4
    assert goal_linearisation(16.0, 10.0, 0.2, 1.0, 50.0).is_stable


@given(st.floats(0.5, 3.0), st.floats(0.02, 1.0), st.floats(-0.2, 0.7), st.floats(-0.3, 0.6))
def test_lyapunov_function_decreases_and_region_converges(kv_ratio, k0, s_init, v_init):
    profile = plan_profile(0.5, 0.5, 1.0, 16.0)
    k_v, k1, k2 = kv_ratio * kv_min(profile), 1.0, 30.0
    cert = lyapunov_certificate(profile, k_v, k0, k1, k2)
    traj = simulate_along_path(profile, k_v, k0, k1, k2, 1e-4, 0, s_init, v_init, 4.0)
    phi = np.interp(traj.position_m, cert.s_grid, cert.potential)
    energy = 0.5 * traj.velocity_m_s**2 + phi
    # dE/dt = -k_v s'^2 in continuous time; the sampled run may exceed it by O(T^2) per step.
    # Phi is known on the certificate's grid only (np.interp holds it constant beyond), so
    # only steps that start and end on the grid are checked.
    on_grid = (traj.position_m > cert.s_grid[0]) & (traj.position_m < cert.s_grid[-1])
    steps = on_grid[:-1] & on_grid[1:]
    assert np.max(np.diff(energy)[steps], initial=-np.inf) < 1e-6
    if cert.contains(s_init, v_init):
        final = simulate_along_path(profile, k_v, k0, k1, k2, PERIOD, DELAY, s_init, v_init, 25.0)
        assert abs(final.position_m[-1] - profile.length_m) < 2e-3
        assert abs(final.velocity_m_s[-1]) < 2e-3


def test_certificate_statuses():
    profile = plan_profile(0.5, 0.5, 1.0, 16.0)
    assert lyapunov_certificate(profile, 10.0, 0.2, 1.0, 50.0).status == "global"
    # Without bias the start is a rest point (the robot never starts): nothing certified.
    assert lyapunov_certificate(profile, 10.0, 0.0, 1.0, 50.0).status == "none"
    # Below kv_min with a weak bias: a spurious rest point short of the goal; local region.
    local = lyapunov_certificate(profile, 2.0, 0.2, 1.0, 50.0)
    assert local.status == "local" and local.spurious_equilibria
    stuck = max(s for s in local.spurious_equilibria if s < profile.length_m)
    assert not local.contains(stuck, 0.0)
    s_f = np.array(local.spurious_equilibria)
    assert np.all(np.abs(path_force(profile, s_f, 2.0, 0.2, 1.0, 50.0)) < 0.05)
    # The spurious rest point where F turns from pushing forward to pushing back is stable:
    # a robot left near it settles there, short of the goal, although the goal is stable too.
    assert goal_linearisation(16.0, 2.0, 0.2, 1.0, 50.0).is_stable
    stable_rest = [
        s
        for s in local.spurious_equilibria
        if path_force(profile, s - 1e-3, 2.0, 0.2, 1.0, 50.0)
        > 0
        > path_force(profile, s + 1e-3, 2.0, 0.2, 1.0, 50.0)
    ]
    assert stable_rest
    start = stable_rest[0] + 2e-3
    traj = simulate_along_path(profile, 2.0, 0.2, 1.0, 50.0, PERIOD, DELAY, start, 0.0, 20.0)
    assert abs(traj.position_m[-1] - stable_rest[0]) < 1e-3
    assert abs(traj.velocity_m_s[-1]) < 1e-4


def test_event_based_verdict_combines_both_conditions():
    profile = plan_profile(0.5, 0.5, 1.0, 16.0)
    assert analyse_event_based(profile, 10.0, 0.2, 1.0, 50.0).is_stable
    below = analyse_event_based(profile, 3.0, 0.2, 1.0, 50.0)
    assert not below.kv_condition and below.goal.is_stable and not below.is_stable


def _simulate_3d(k_p, k_v, k0, k1, k2, p0, p1, x0, v0, profile, t_end):
    """Eq. 6-7 in 3D on a segment, s the projection on P0P1: an independent reading."""
    n = (p1 - p0) / np.linalg.norm(p1 - p0)

    def law(x, v):
        s = float(n @ (x - p0))
        w, a = evaluate(profile, s)
        bias = k0 * float(default_bias_shape(profile.length_m - s, k1, k2))
        return (
            float(a) * n + k_v * (math.sqrt(float(w)) * n - v) + k_p * (p0 + s * n - x) + bias * n
        )

    x, v = x0.astype(float), v0.astype(float)
    pending = [law(x, v)] * DELAY  # a controller already running, as in simulate_along_path
    xs, vs = [x], [v]
    for _ in range(int(round(t_end / PERIOD))):
        pending.append(law(x, v))
        u = pending.pop(0)
        x, v = x + PERIOD * v + 0.5 * PERIOD**2 * u, v + PERIOD * u
        xs.append(x)
        vs.append(v)
    return np.array(xs), np.array(vs), n


def test_full_law_splits_into_along_path_and_cross_path_dynamics():
    profile = plan_profile(0.4, 0.5, 1.0, 16.0)
    k_p, k_v, k0, k1, k2 = 25.0, 10.0, 0.2, 1.0, 50.0
    p0, p1 = np.array([0.3, -0.2, 0.5]), np.array([0.5, 0.1, 0.3])
    n = (p1 - p0) / np.linalg.norm(p1 - p0)
    offset = np.cross(n, [0.0, 0.0, 1.0])
    offset = 0.01 * offset / np.linalg.norm(offset)
    xs, vs, n = _simulate_3d(k_p, k_v, k0, k1, k2, p0, p1, p0 + offset, np.zeros(3), profile, 3.0)
    along = simulate_along_path(profile, k_v, k0, k1, k2, PERIOD, DELAY, 0.0, 0.0, 3.0)
    assert np.allclose((xs - p0) @ n, along.position_m, atol=1e-12)
    cross = (xs - p0) - np.outer((xs - p0) @ n, n)
    # Cross-path: e'' + k_v e' + k_p e = 0 (critically damped here): (1 + 5t) e^{-5t}.
    t = np.arange(len(xs)) * PERIOD
    expected = (1.0 + 5.0 * t) * np.exp(-5.0 * t)
    assert np.allclose(cross @ (offset / 0.01) / 0.01, expected, atol=0.01)
