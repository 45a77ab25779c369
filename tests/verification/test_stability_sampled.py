"""Sampled eq. 5: eigenvalues vs the symbolic Schur-Cohn test, margins, and simulation."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from verification.stability import InvalidParameterError, StabilityError
from verification.stability.sampled import (
    analyse_sampled,
    characteristic_polynomial,
    closed_loop_matrix,
    discrete_poles,
    gain_interval,
    is_stable_eigen,
    is_stable_jury,
    jury_conditions,
    stability_boundary,
)
from verification.stability.simulate import simulate_pd_error

periods = st.floats(1e-4, 0.05)
delays = st.integers(0, 3)
# Gains drawn in the dimensionless alpha = k_p T^2, beta = k_v T, wide enough to cover both
# sides of the sampled boundary (it sits at alpha, beta of order 0.1-2).
alphas = st.floats(1e-4, 4.0)
betas = st.floats(1e-3, 3.0)


def _gains(alpha: float, beta: float, period: float) -> tuple[float, float]:
    return alpha / period**2, beta / period


def _simulated_verdict(k_p, k_v, period, delay, inertia_ratio=1.0) -> str:
    """Run the sampled loop long enough to tell decay from growth by the spectral radius."""
    radius = float(
        np.max(np.abs(discrete_poles(k_p / inertia_ratio, k_v / inertia_ratio, period, delay)))
    )
    assume(abs(math.log(radius)) > 2e-4)
    n_steps = int(min(math.ceil(25.0 / abs(math.log(radius))), 150_000))
    traj = simulate_pd_error(k_p, k_v, period, delay, 1.0, 0.0, n_steps, inertia_ratio)
    size = max(abs(traj.position_m[-1]), abs(traj.velocity_m_s[-1]) * period)
    if traj.status == "diverged" or size > 1e3:
        return "diverged"
    if size < 1e-4:
        return "converged"
    return "undecided"


@given(alphas, betas, periods, delays)
def test_eigenvalues_and_schur_cohn_agree(alpha, beta, period, delay):
    k_p, k_v = _gains(alpha, beta, period)
    radius = float(np.max(np.abs(discrete_poles(k_p, k_v, period, delay))))
    assume(abs(radius - 1.0) > 1e-7)
    assert is_stable_eigen(k_p, k_v, period, delay) == is_stable_jury(k_p, k_v, period, delay)


@given(alphas, betas, periods, delays)
def test_closed_loop_matrix_has_the_characteristic_polynomial(alpha, beta, period, delay):
    k_p, k_v = _gains(alpha, beta, period)
    from_matrix = np.poly(closed_loop_matrix(k_p, k_v, period, delay))
    assert np.allclose(from_matrix, characteristic_polynomial(k_p, k_v, period, delay), atol=1e-9)


def test_both_routes_cover_both_verdicts():
    # The agreement test above must see stable and unstable cases, or it proves nothing.
    seen = {
        is_stable_jury(a / 1e-4, b / 1e-2, 1e-2, d)
        for a in (1e-3, 3.0)
        for b in (0.05, 2.5)
        for d in (0, 2)
    }
    assert seen == {True, False}


@given(st.floats(0.2, 3.0), periods, delays, st.sampled_from([0.7, 1.3]))
def test_gain_boundary_both_sides_by_simulation(damping, period, delay, side):
    """Scale a small, stable gain pair to either side of its upper gain boundary; simulate."""
    x = 1e-2  # omega_n T of the base pair: well inside the region for every delay drawn
    k_p, k_v = _gains(x * x, 2.0 * damping * x, period)
    assert is_stable_eigen(k_p, k_v, period, delay)
    _, k_hi = gain_interval(k_p, k_v, period, delay)
    assert math.isfinite(k_hi)
    factor = k_hi * side
    verdict = _simulated_verdict(factor * k_p, factor * k_v, period, delay)
    assume(verdict != "undecided")
    assert verdict == ("converged" if side < 1 else "diverged")
    assert is_stable_eigen(factor * k_p, factor * k_v, period, delay) == (side < 1)


@given(alphas, betas, periods, delays)
def test_region_verdict_matches_simulation(alpha, beta, period, delay):
    k_p, k_v = _gains(alpha, beta, period)
    verdict = _simulated_verdict(k_p, k_v, period, delay)
    assume(verdict != "undecided")
    assert verdict == ("converged" if is_stable_jury(k_p, k_v, period, delay) else "diverged")


@given(st.floats(0.2, 3.0), st.floats(1e-3, 0.1), periods, delays)
def test_gain_margin_is_python_control_value_and_inertia_tolerance(damping, x, period, delay):
    k_p, k_v = _gains(x * x, 2.0 * damping * x, period)
    result = analyse_sampled(k_p, k_v, period, delay)
    assume(result.is_stable)
    k_lo, k_hi = gain_interval(k_p, k_v, period, delay)
    assert result.gain_margin == pytest.approx(k_hi, rel=1e-6)
    assert k_lo == 0.0 and result.inertia_ratio_max == math.inf
    assert result.inertia_ratio_min == pytest.approx(1.0 / k_hi, rel=1e-6)
    # A real inertia below 1/GM of the model's drives the loop unstable; just above, stable.
    lighter = _simulated_verdict(k_p, k_v, period, delay, 0.8 * result.inertia_ratio_min)
    heavier = _simulated_verdict(k_p, k_v, period, delay, 1.25 * result.inertia_ratio_min)
    assume("undecided" not in (lighter, heavier))
    assert (lighter, heavier) == ("diverged", "converged")


def test_phase_margin_matches_the_crossover_by_hand():
    k_p, k_v, period, delay = 100.0, 20.0, 0.001, 1
    result = analyse_sampled(k_p, k_v, period, delay)
    w = result.crossover_rad_s
    z = complex(math.cos(w * period), math.sin(w * period))
    alpha, beta = k_p * period**2, k_v * period
    loop = z ** (-delay) * (alpha * (z + 1) / 2 + beta * (z - 1)) / (z - 1) ** 2
    assert abs(loop) == pytest.approx(1.0, rel=1e-4)
    assert 180.0 + math.degrees(np.angle(loop)) == pytest.approx(result.phase_margin_deg, abs=1e-2)
    # The delay costs phase: 1 sample at 20 rad/s is about 1.2 degrees, plus the hold's half.
    assert result.phase_margin_deg < analyse_sampled(k_p, k_v, period, 0).phase_margin_deg


@pytest.mark.parametrize("delay", [0, 1, 2])
def test_d_decomposition_boundary_points_have_a_unit_root(delay):
    period = 0.01
    for k_p, k_v in stability_boundary(period, delay, 25):
        if k_p <= 0 or k_v <= 0:
            continue
        # k_p, k_v can come out negative at some theta; the positive ones are on the boundary
        roots = np.roots(
            np.r_[np.polymul([1.0, -2.0, 1.0], np.r_[1.0, np.zeros(delay)])]
            + np.r_[
                np.zeros(delay + 1),
                0.5 * k_p * period**2 + k_v * period,
                0.5 * k_p * period**2 - k_v * period,
            ]
        )
        assert np.min(np.abs(np.abs(roots) - 1.0)) < 1e-8


def test_jury_conditions_for_no_delay_are_the_textbook_triangle():
    # d = 0: p(z) = z^2 + (alpha/2 + beta - 2) z + (1 + alpha/2 - beta); Jury's second-order
    # conditions p(1) = alpha > 0, p(-1) = 4 - 2 beta > 0, |p(0)| < 1.
    conditions = jury_conditions(0)
    assert len(conditions) == 2
    for alpha, beta in [(0.1, 0.5), (1.0, 1.9), (0.5, 0.1), (3.0, 1.0), (0.1, 2.1)]:
        textbook = alpha > 0 and 4 - 2 * beta > 0 and abs(1 + alpha / 2 - beta) < 1
        assert is_stable_jury(alpha, beta, 1.0, 0) == textbook


@pytest.mark.parametrize(
    ("args", "text"),
    [
        ((-1.0, 1.0, 0.01, 1), "k_p = -1.0 [1/s^2]"
         " should be a finite number larger than or equal to zero"),
        ((1.0, -2.0, 0.01, 1), "k_v = -2.0 [1/s]"
         " should be a finite number larger than or equal to zero"),
        ((1.0, 1.0, -0.01, 1), "period = -0.01 [s]"
         " should be a finite number larger than zero"),
        ((1.0, 1.0, 0.0, 1), "period = 0.0 [s]"
         " should be a finite number larger than zero"),
        ((1.0, 1.0, 0.01, 1.5), "delay 1.5 samples should be a non-negative integer"),
        ((1.0, 1.0, 0.01, -1), "delay -1 samples should be larger than or equal to zero"),
        ((float("nan"), 1.0, 0.01, 1), "k_p = nan [1/s^2] should be a finite number"),
    ],
)
def test_bad_input_gets_a_clear_error(args, text):
    with pytest.raises(InvalidParameterError, match=re.escape(text)) as info:
        analyse_sampled(*args)
    assert isinstance(info.value, ValueError) and isinstance(info.value, StabilityError)


@given(
    st.floats(1e-3, 1e4),
    st.floats(1e-3, 1e3),
    st.sampled_from([1e-3, 1e-2, 0.05]),
    st.integers(0, 40),
)
def test_numeric_schur_cohn_agrees_with_the_eigenvalues(k_p, k_v, period, delay):
    from verification.stability.sampled import is_stable_schur_cohn

    radius = float(np.max(np.abs(discrete_poles(k_p, k_v, period, delay))))
    if abs(radius - 1.0) < 1e-6:
        return  # on the boundary, rounding decides
    assert is_stable_schur_cohn(k_p, k_v, period, delay) == (radius < 1.0)
    if delay <= 3:
        assert is_stable_schur_cohn(k_p, k_v, period, delay) == is_stable_jury(
            k_p, k_v, period, delay
        )
