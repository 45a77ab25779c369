"""Blocked arm: the force functions against simulations of the laws with the arm held."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from trajgen.profile import plan_profile
from verification.stability import InvalidParameterError
from verification.stability.simulate import simulate_along_path
from verification.stability.stall import (
    effective_mass,
    stall_force_event_based,
    stall_force_time_based,
    trapezoidal_time_plan,
)

PROFILE = plan_profile(0.5, 0.5, 1.0, 16.0)
MASS = 12.0


@given(st.floats(0.05, 0.95), st.floats(4.5, 30.0), st.floats(0.0, 1.0))
def test_event_based_force_is_constant_and_bounded_while_held(where, k_v, k0):
    """Simulate eq. 6-7, hold the arm when it reaches s_b, compare the command with the bound."""
    free = simulate_along_path(PROFILE, k_v, k0, 1.0, 50.0, 0.001, 1, 0.0, 0.0, 6.0)
    s_b_index = int(np.argmax(free.position_m >= where * PROFILE.length_m))
    t_b = free.time_s[s_b_index]
    held = simulate_along_path(
        PROFILE, k_v, k0, 1.0, 50.0, 0.001, 1, 0.0, 0.0, t_b + 2.0, blocked=(t_b, t_b + 5.0)
    )
    s_b = held.position_m[-1]
    late = held.command[(held.time_s > t_b + 0.5) & np.isfinite(held.command)]
    assert np.ptp(late) < 1e-9  # the force does not grow however long the arm is held
    stall = stall_force_event_based(PROFILE, s_b, k_v, k0, 1.0, 50.0, MASS)
    assert MASS * late[-1] == pytest.approx(float(stall.force_n), rel=1e-9, abs=1e-9)
    assert float(stall.force_n) <= stall.force_sup_n + 1e-9 <= stall.force_bound_n + 1e-9
    assert stall.force_bound_n == pytest.approx(MASS * (1.0 + k_v * 0.5 + k0))


def test_event_based_sup_is_close_to_the_bound_when_speed_dominates():
    stall = stall_force_event_based(PROFILE, 0.25, 20.0, 0.2, 1.0, 50.0, MASS)
    # On the cruise arc a = 0 and v_d = v_m: F = k_v v_m + b; just before it a > 0 adds a bit.
    cruise = MASS * (20.0 * 0.5 + 0.2 * (1 - math.exp(-50.0 * 0.25)))
    assert float(stall.force_n) == pytest.approx(cruise, rel=1e-9)
    assert cruise <= stall.force_sup_n <= stall.force_bound_n
    assert stall.force_sup_n < cruise + MASS * PROFILE.a_max


def _time_based_held_command(plan, k_p, k_v, t_b, t_end, period=0.001):
    """Eq. 5 with the arm held at X_d(t_b): u(t) = A_d + k_v (V_d - 0) + k_p (X_d - X_b)."""
    t = np.arange(t_b, t_end, period)
    s_d, v_d, a_d = plan.evaluate(t)
    s_b = plan.evaluate(t_b)[0]
    return t, a_d + k_v * v_d + k_p * (s_d - s_b)


@given(st.floats(10.0, 400.0), st.floats(2.0, 40.0), st.floats(0.1, 0.9))
def test_time_based_force_grows_with_the_time_held(k_p, k_v, frac):
    plan = trapezoidal_time_plan(0.5, 0.5, 1.0)
    t_b = frac * plan.duration_s
    t, u = _time_based_held_command(plan, k_p, k_v, t_b, plan.duration_s + 1.0)
    result = stall_force_time_based(plan, t_b, t, k_p, k_v, MASS)
    assert np.allclose(result.force_n, MASS * np.abs(u), rtol=1e-9, atol=1e-9)
    t_acc = plan.v_peak / plan.a_max
    growing = (t > t_acc) & (t < plan.duration_s - t_acc)  # the plan cruises
    if growing.sum() > 10:
        rate = np.gradient(result.force_n[growing], t[growing])[2:-2]
        assert np.allclose(rate, result.growth_rate_n_per_s, rtol=1e-3)
    assert result.force_n[-1] == pytest.approx(result.plateau_n)
    # Always above the event-based force once held long enough (the plateau is k_p times the
    # distance left, which eq. 6-7 never sees).
    assert result.plateau_n == pytest.approx(MASS * k_p * (0.5 - plan.evaluate(t_b)[0]))


def test_time_based_force_is_clipped_at_the_torque_limit():
    plan = trapezoidal_time_plan(0.5, 0.5, 1.0)
    t = np.linspace(0.3, 2.0, 500)
    result = stall_force_time_based(plan, 0.3, t, 400.0, 20.0, MASS, force_limit_n=800.0)
    assert result.status == "limited" and np.max(result.force_n) == pytest.approx(800.0)
    hit = t[np.argmax(result.force_n >= 800.0)] - 0.3
    assert result.time_to_limit_s == pytest.approx(hit, abs=2 * (t[1] - t[0]))


def test_effective_mass_of_a_matrix_and_errors():
    lam = np.array([[4.0, 1.0, 0.0], [1.0, 3.0, 0.0], [0.0, 0.0, 2.0]])
    n = np.array([1.0, 1.0, 0.0])
    assert effective_mass(lam, n) == pytest.approx(np.linalg.norm(lam @ n) / math.sqrt(2))
    with pytest.raises(InvalidParameterError, match="symmetric positive-definite"):
        effective_mass(np.eye(2), n)
    with pytest.raises(InvalidParameterError, match="direction is required"):
        effective_mass(lam)
    message = "task_inertia = -1.0 [kg] should be a finite number larger"
    with pytest.raises(InvalidParameterError, match=re.escape(message)):
        effective_mass(-1.0)
