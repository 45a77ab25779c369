"""trajgen.derivation: the sympy derivation of eq. 4 agrees with the numeric planner."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from trajgen import derivation as d
from trajgen.profile import arc_parameters, plan_profile
from trajgen.regularisation import StartSpeed

SYMBOLS = (d.L, d.w_max, d.a_max, d.u_max, d.w0)


def samples(n=40, seed=3):
    """Random limits over three decades, w0 small against w_max."""
    rng = np.random.default_rng(seed)
    for _ in range(n):
        length, v, a, u = 10.0 ** rng.uniform([-2, -1, -1, -2], [2, 1, 1, 2])
        w0 = v * v * 10.0 ** rng.uniform(-6, -1)
        yield length, v, a, u, w0


def test_pontryagin_gives_bang_bang_in_lambda_a():
    assert d.costate_equations() == {d.lam_w: 1 / (2 * d.w ** sp.Rational(3, 2)),
                                     d.lam_a: -2 * d.lam_w}
    phi, u_opt = d.switching_function()
    assert phi == d.lam_a and u_opt == -d.u_max * sp.sign(d.lam_a)


def test_there_is_no_singular_arc():
    need, solutions = d.singular_arc_condition()
    assert solutions == []
    assert need.subs(d.w, 1) != 0


def test_switching_function_is_strictly_concave_off_the_constraints():
    curvature = d.switching_function_curvature()
    positive_w = sp.Symbol("w", positive=True)
    assert curvature.subs(d.w, positive_w).is_negative


def test_zero_u_arcs_are_boundary_arcs():
    arcs = d.boundary_arc_controls()
    assert arcs["a = a_max"] == {"order": 1, "u": 0}
    assert arcs["a = -a_max"] == {"order": 1, "u": 0}
    assert arcs["w = w_max"] == {"order": 2, "a": 0, "u": 0}


@pytest.mark.parametrize("case", d.CASES)
def test_terminal_conditions_hold_identically(case):
    assert d.terminal_residuals(case) == (0, 0)


def test_cases_meet_continuously_at_every_threshold():
    assert all(x == (0, 0, 0) for x in d.continuity().values())
    th = d.thresholds()
    assert sp.simplify(th["A|C"] - ((d.w_max - d.w0) / d.a_max + 2 * d.alpha)) == 0
    assert sp.simplify(th["C|D"] - 4 * d.alpha) == 0
    assert sp.simplify(th["B|D"] - 2 * sp.sqrt(2 * (d.w_max - d.w0) / d.u_max)) == 0
    assert sp.simplify(th["A|B"].subs(d.w0, 0) - 2 * d.a_max**2 / d.u_max) == 0  # rho = 1


def test_paper_case_matches_eq_4_table():
    x = d.case_arc_lengths("A")
    # s2 = r + h = w_max/(2 a_max) and s3 = s2 + a_max/u_max at w0 = 0 (SPEC eq. 4).
    assert sp.simplify((x[d.r] + x[d.h]).subs(d.w0, 0) - d.w_max / (2 * d.a_max)) == 0
    assert x[d.r] == d.a_max / d.u_max


def test_symbolic_arcs_and_validity_agree_with_the_planner():
    lengths = {k: sp.lambdify(SYMBOLS, [d.case_arc_lengths(k)[x] for x in (d.r, d.h, d.c)])
               for k in d.CASES}
    validity = {k: sp.lambdify(SYMBOLS, d.case_validity(k)) for k in d.CASES}
    for length, v, a, u, w0 in samples():
        case, r, h, c = arc_parameters(length, v * v - w0, a, u)
        args = (length, v * v, a, u, w0)
        assert lengths[case](*args) == pytest.approx([r, h, c], rel=1e-9, abs=1e-12 * length)
        assert min(validity[case](*args)) >= -1e-9 * max(1.0, length, v * v, a)
        for other in d.CASES:  # the other cases' conditions fail here (away from thresholds)
            if other != case:
                assert min(np.real(validity[other](*args))) < 1e-9 * max(length, v * v, a)


def test_symbolic_arc_times_agree_with_the_planner():
    times = {k: sp.lambdify(SYMBOLS, d.case_arc_times(k)) for k in d.CASES}
    for length, v, a, u, w0 in samples(25, seed=5):
        p = plan_profile(length, v, a, u, regularisation=StartSpeed(w0))
        expected = np.real_if_close(np.array(times[p.case](length, v * v, a, u, w0),
                                             dtype=complex))
        assert np.allclose(expected, p.arc_times, rtol=1e-9, atol=1e-12 * p.duration_s)


def test_arc_time_antiderivatives_differentiate_back():
    w_s, a_s = sp.symbols("w_s a_s", positive=True)
    for name, level in (("u>0", d.u_max), ("u=0", 0), ("u<0", -d.u_max)):
        F = d.arc_time_antiderivatives()[name]
        w_sigma = d.arc_solution(w_s, a_s, level)[0]
        values = {w_s: 0.7, a_s: 0.3, d.u_max: 1.9, d.sigma: 0.2}
        derivative = sp.diff(F, d.sigma).subs(values).evalf()
        assert float(derivative) == pytest.approx(float((1 / sp.sqrt(w_sigma)).subs(values)))
        assert F.subs(d.sigma, 0).subs(values) == 0


def test_time_from_rest_diverges():
    div = d.divergence_at_start()
    assert div["a_bound"] == d.u_max * sp.Symbol("sigma", positive=True)
    assert div["w_bound"] == d.u_max * sp.Symbol("sigma", positive=True) ** 2
    assert div["limit"] is sp.oo
    # And the closed-form arc-1 time from w0 diverges as w0 -> 0.
    t1 = d.case_arc_times("A")[0]
    assert sp.limit(t1, d.w0, 0, "+") is sp.oo


def test_jerk_is_u_times_v_and_a_jerk_bound_starts_in_finite_time():
    assert d.jerk_identity() == d.u * sp.Symbol("v", nonnegative=True)
    start = d.jerk_bound_start()
    assert start["p"] == sp.Rational(4, 3)
    sigma = d.sigma
    assert sp.simplify(start["time"] ** 3 - 6 * sigma / d.j_max) == 0
