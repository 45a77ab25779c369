"""trajgen.profile: the four cases, continuity, bounds, timing, and the closed form's oracles."""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.integrate import quad, solve_ivp

from tests.trajgen.profile_strategies import limits, regularisations
from trajgen.errors import LimitError
from trajgen.jerk import plan_jerk_limited
from trajgen.profile import (
    Case,
    ProfileStatus,
    arc_parameters,
    evaluate,
    kinematics_at_time,
    plan_profile,
    s_at_time,
    state_at,
    time_at,
)
from trajgen.regularisation import StartSpeed, Truncation, VelocityBias

REL = 1e-12

# One example per case with u_max = a_max = 1 (alpha = 1): A/C need rho = w_max/2 >= 1.
EXAMPLES = {
    Case.A: (10.0, 2.0, 1.0, 1.0),   # w_max = 4: r = 1, h = 1, c = 4
    Case.B: (10.0, 1.0, 1.0, 1.0),   # rho = 1/2: r = sqrt(1/2), c = 10 - 4 r
    Case.C: (5.0, 2.0, 1.0, 1.0),    # 4 <= 5 < 6: r = 1, h = 1/2
    Case.D: (2.0, 2.0, 1.0, 1.0),    # r = 1/2
}


def grid(profile, n=401):
    """A grid over [s0, s_f] that contains every arc boundary."""
    return np.unique(np.concatenate([np.linspace(profile.s0, profile.s_f, n),
                                     profile.arc_starts, [profile.s_f]]))


@pytest.mark.parametrize(("case", "expected"), [
    (Case.A, (1.0, 1.0, 4.0)),
    (Case.B, (math.sqrt(0.5), 0.0, 10.0 - 4.0 * math.sqrt(0.5))),
    (Case.C, (1.0, 0.5, 0.0)),
    (Case.D, (0.5, 0.0, 0.0)),
])
def test_each_case_has_the_textbook_arcs(case, expected):
    p = plan_profile(*EXAMPLES[case])
    assert p.case is case
    r, h, c = expected
    assert p.arc_lengths == pytest.approx((r, h, r, c, r, h, r), rel=REL, abs=1e-15)
    assert p.arc_levels == (1.0, 0.0, -1.0, 0.0, -1.0, 0.0, 1.0)
    assert p.status is ProfileStatus.DIVERGENT and p.duration_s == math.inf


def test_case_a_is_the_papers_table():
    """SPEC eq. 4: s1 = a/u, s2 = w/(2a), s3 = w/(2a) + a/u, s4..s6 mirrored from s_f."""
    length, v, a, u = 12.0, 3.0, 2.0, 5.0
    p = plan_profile(length, v, a, u, s0=1.5)
    w = v * v
    expected = [a / u, w / (2 * a), w / (2 * a) + a / u, length - w / (2 * a) - a / u,
                length - w / (2 * a), length - a / u]
    assert p.case is Case.A
    assert p.switch_points == pytest.approx(expected, rel=REL)
    assert p.a_peak == a and p.w_peak == w


def test_profile_is_immutable_data():
    p = plan_profile(*EXAMPLES[Case.A])
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.case = Case.B
    assert p == plan_profile(*EXAMPLES[Case.A])
    assert len(p.arc_starts) == len(p.arc_levels) == len(p.arc_w) == len(p.arc_a) == 7
    assert len(p.arc_t) == 8


@given(limits(), st.data())
def test_bounds_boundary_conditions_and_continuity(lim, data):
    length, v_max, a_max, u_max = lim
    reg = data.draw(regularisations(length, v_max * v_max))
    p = plan_profile(length, v_max, a_max, u_max, regularisation=reg)
    w0 = p.w0
    s = grid(p)
    x = evaluate(p, s)
    w_max = v_max * v_max
    assert np.all(x.w >= 0.0) and np.all(x.w <= w_max * (1 + REL))
    assert np.all(np.abs(x.a) <= a_max * (1 + REL))
    assert np.all(np.abs(x.u) <= u_max)
    assert sum(p.arc_lengths) == pytest.approx(length, rel=1e-12)
    assert all(h >= 0.0 for h in p.arc_lengths)
    # Boundary conditions x(s0) = x(s_f) = [w0, 0].
    assert (x.w[0], x.a[0]) == (w0, 0.0)
    tol_w = 1e-12 * w_max
    assert x.w[-1] == pytest.approx(w0, abs=tol_w) and x.a[-1] == 0.0
    # Continuity: each arc ends in the state the next one starts from.
    for k in range(6):
        u, sigma = p.arc_levels[k], p.arc_lengths[k]
        w_end = p.arc_w[k] + 2 * p.arc_a[k] * sigma + u * sigma * sigma
        a_end = p.arc_a[k] + u * sigma
        assert w_end == pytest.approx(p.arc_w[k + 1], abs=tol_w)
        assert a_end == pytest.approx(p.arc_a[k + 1], abs=1e-12 * a_max)
    k = 6
    sigma = p.arc_lengths[k]
    assert p.arc_w[k] + 2 * p.arc_a[k] * sigma + p.arc_levels[k] * sigma**2 == pytest.approx(
        w0, abs=tol_w)
    # The peaks are the largest values on the grid.
    assert x.w.max() == pytest.approx(p.w_peak, rel=1e-12)
    assert np.abs(x.a).max() == pytest.approx(p.a_peak, rel=1e-12)


@given(limits())
def test_case_matches_its_conditions(lim):
    length, v_max, a_max, u_max = lim
    p = plan_profile(length, v_max, a_max, u_max)
    w_max = v_max * v_max
    reaches_a = p.a_peak >= a_max * (1 - 1e-12)
    reaches_w = p.w_peak >= w_max * (1 - 1e-12)
    expected = {(True, True): Case.A, (False, True): Case.B, (True, False): Case.C,
                (False, False): Case.D}[(reaches_a, reaches_w)]
    if p.case is not expected:  # only at a threshold, within rounding
        rho = u_max * w_max / (2 * a_max * a_max)
        at_threshold = (abs(rho - 1) < 1e-9 or
                        abs(length / (w_max / a_max + 2 * a_max / u_max) - 1) < 1e-9 or
                        abs(length / (4 * a_max / u_max) - 1) < 1e-9 or
                        abs(length / (2 * math.sqrt(2 * w_max / u_max)) - 1) < 1e-9)
        assert at_threshold, (p.case, expected)


@given(limits(), st.data())
def test_scalar_and_vectorised_evaluation_agree(lim, data):
    p = plan_profile(*lim, regularisation=data.draw(regularisations(lim[0], lim[1] ** 2)))
    s = np.concatenate([grid(p, 50), [p.s0 - 1.0, p.s_f + 1.0]])
    x = evaluate(p, s)
    for i, si in enumerate(s):
        w, v, a, u = state_at(p, float(si))
        assert w == pytest.approx(x.w[i], rel=1e-14, abs=1e-300)
        assert v == pytest.approx(x.v[i], rel=1e-14, abs=1e-300)
        assert a == pytest.approx(x.a[i], rel=1e-14, abs=1e-300)
        assert u == x.u[i]


def test_outside_the_path_the_end_state_is_held():
    p = plan_profile(*EXAMPLES[Case.A], regularisation=StartSpeed(0.25))
    x = evaluate(p, [-1.0, 0.0, 10.0, 11.0])
    assert x.w.tolist() == [0.25] * 4
    assert x.a.tolist() == [0.0] * 4 and x.u.tolist() == [0.0] * 4
    assert state_at(p, -1.0) == state_at(p, 11.0) == (0.25, 0.5, 0.0, 0.0)


@given(limits(), st.data())
def test_closed_form_equals_integration_of_the_state_equation(lim, data):
    """dx/ds = A x + B u (eq. 3), integrated across all arcs from x(s0) = [w0, 0]."""
    length, v_max, a_max, u_max = lim
    reg = data.draw(regularisations(length, v_max * v_max))
    p = plan_profile(length, v_max, a_max, u_max, regularisation=reg)
    state = np.array([p.w0, 0.0])
    for k in range(7):
        sigma = p.arc_lengths[k]
        if sigma == 0.0:
            continue
        u = p.arc_levels[k]
        s_eval = np.linspace(0.0, sigma, 7)
        sol = solve_ivp(lambda _s, x, u=u: [2.0 * x[1], u], (0.0, sigma), state,
                        t_eval=s_eval, rtol=1e-12, atol=1e-14 * max(v_max**2, a_max))
        x = evaluate(p, p.arc_starts[k] + s_eval)
        assert np.allclose(sol.y[0], x.w, rtol=1e-8, atol=1e-9 * v_max**2)
        assert np.allclose(sol.y[1], x.a, rtol=1e-8, atol=1e-9 * a_max)
        state = sol.y[:, -1]


def _quad_time(p, lo, hi):
    bias = p.regularisation.bias if isinstance(p.regularisation, VelocityBias) else 0.0

    def rate(s):
        return 1.0 / (state_at(p, s)[1] + bias)

    points = [x for x in p.arc_starts if lo < x < hi]
    return quad(rate, lo, hi, points=points or None, limit=400, epsabs=0.0, epsrel=1e-12)[0]


@pytest.mark.parametrize("case", list(Case))
@pytest.mark.parametrize("reg", [StartSpeed(0.01), Truncation(0.01), VelocityBias(0.05)],
                         ids=["w0", "delta", "bias"])
def test_duration_and_t_of_s_equal_quadrature(case, reg):
    p = plan_profile(*EXAMPLES[case], regularisation=reg)
    lo = p.s0 + (reg.delta if isinstance(reg, Truncation) else 0.0)
    hi = p.s_f - (reg.delta if isinstance(reg, Truncation) else 0.0)
    assert p.status is ProfileStatus.OK
    assert p.duration_s == pytest.approx(_quad_time(p, lo, hi), rel=1e-11)
    assert sum(p.arc_times) == pytest.approx(p.duration_s, rel=1e-13)
    for s in np.linspace(lo, hi, 9)[1:-1]:
        assert float(time_at(p, s)) == pytest.approx(_quad_time(p, lo, s), rel=1e-11)
    assert float(time_at(p, hi)) == pytest.approx(p.duration_s, rel=1e-13)


@given(limits(), st.data())
def test_time_is_increasing_and_inverts(lim, data):
    length, v_max, a_max, u_max = lim
    reg = data.draw(regularisations(length, v_max * v_max, allow_none=False))
    p = plan_profile(length, v_max, a_max, u_max, regularisation=reg)
    lo = p.s0 + (reg.delta if isinstance(reg, Truncation) else 0.0)
    hi = p.s_f - (reg.delta if isinstance(reg, Truncation) else 0.0)
    s = np.linspace(lo, hi, 301)
    t = time_at(p, s)
    # Near a truncated end t(s) is ill-conditioned: a rounding of s by eps |s| moves t by
    # eps |s| / v, which the tolerance allows for.
    bias = reg.bias if isinstance(reg, VelocityBias) else 0.0
    slack = 8 * np.finfo(float).eps * (abs(p.s0) + length) / (state_at(p, lo)[1] + bias)
    assert t[0] == pytest.approx(0.0, abs=1e-12 * p.duration_s + slack)
    assert t[-1] == pytest.approx(p.duration_s, rel=1e-12, abs=slack)
    assert np.all(np.diff(t) > -1e-13 * p.duration_s)
    assert np.all(t[1:] > t[0])
    assert np.allclose(s_at_time(p, t), s, rtol=0, atol=1e-9 * length)


def test_per_arc_times_add_up_and_mirror():
    p = plan_profile(*EXAMPLES[Case.A], regularisation=StartSpeed(0.01))
    t = p.arc_times
    assert t[0] == t[6] and t[1] == t[5] and t[2] == t[4]
    assert np.diff(p.arc_t) == pytest.approx(t, rel=1e-13)


def test_divergence_without_regularisation():
    """With w(s0) = 0 the robot never leaves s0: t(s) = inf for s > s0 and s(t) = s0."""
    p = plan_profile(*EXAMPLES[Case.A])
    assert p.status is ProfileStatus.DIVERGENT
    assert time_at(p, [0.0, 1e-9, 5.0]).tolist() == [0.0, math.inf, math.inf]
    assert s_at_time(p, [0.0, 1e6]).tolist() == [0.0, 0.0]
    assert p.arc_times[0] == p.arc_times[6] == math.inf
    assert all(math.isfinite(x) for x in p.arc_times[1:6])
    assert p.to_dict()["duration_s"] == "inf"   # docs/conventions.md: inf is "inf"


def test_truncation_duration_grows_like_log_one_over_delta():
    """Arc 1 from rest: t = ln(r/delta)/sqrt(u_max), so the duration gains 2 ln(10)/sqrt(u) per
    decade of delta."""
    u_max = 4.0
    durations = [plan_profile(10.0, 2.0, 1.0, u_max, regularisation=Truncation(d)).duration_s
                 for d in (1e-3, 1e-4, 1e-5, 1e-6)]
    steps = np.diff(durations)
    assert steps == pytest.approx([2 * math.log(10) / math.sqrt(u_max)] * 3, rel=1e-12)


@pytest.mark.parametrize("reg", [StartSpeed(1e-3), Truncation(1e-3), VelocityBias(1e-3)],
                         ids=["w0", "delta", "bias"])
def test_time_before_and_after_the_timed_part(reg):
    p = plan_profile(*EXAMPLES[Case.B], regularisation=reg)
    if isinstance(reg, Truncation):
        assert p.arc_t[0] == -math.inf and p.arc_t[-1] == math.inf
        assert float(time_at(p, p.s0 + 0.5 * reg.delta)) < 0.0
        assert float(s_at_time(p, -1e9)) == pytest.approx(p.s0, abs=1e-12)
    else:
        assert p.arc_t[0] == 0.0 and p.arc_t[-1] == pytest.approx(p.duration_s, rel=1e-15)
        assert float(s_at_time(p, -1.0)) == p.s0 and float(s_at_time(p, 1e9)) == p.s_f


def test_kinematics_in_time_are_consistent_derivatives():
    for reg in (StartSpeed(0.01), VelocityBias(0.05), Truncation(0.01)):
        p = plan_profile(*EXAMPLES[Case.A], regularisation=reg)
        t = np.linspace(0.0, p.duration_s, 20001)
        s, v, a = kinematics_at_time(p, t)
        dt = t[1] - t[0]
        assert np.allclose(np.gradient(s, dt)[1:-1], v[1:-1], atol=1e-5)
        assert np.allclose(np.gradient(v, dt)[5:-5], a[5:-5], atol=2e-3)


def test_start_speed_equal_to_v_max_is_a_pure_cruise():
    p = plan_profile(3.0, 2.0, 1.0, 1.0, regularisation=StartSpeed(4.0))
    assert p.case is Case.B and p.arc_lengths[3] == 3.0
    assert p.duration_s == pytest.approx(1.5, rel=1e-15)


# ------------------------------------------------------------------ continuity at thresholds

THRESHOLDS = {
    # name: (limits as functions of a parameter x, threshold value of x, the two cases)
    "A|C at L = w/a + 2 alpha": (lambda x: (x, 2.0, 1.0, 1.0), 6.0, (Case.C, Case.A)),
    "C|D at L = 4 alpha": (lambda x: (x, 2.0, 1.0, 1.0), 4.0, (Case.D, Case.C)),
    "B|D at L = 2 sqrt(2 w/u)": (lambda x: (x, 1.0, 1.0, 1.0), 2 * math.sqrt(2), (Case.D, Case.B)),
    "B|A at rho = 1": (lambda x: (20.0, math.sqrt(x), 1.0, 1.0), 2.0, (Case.B, Case.A)),
}


@pytest.mark.parametrize("name", list(THRESHOLDS))
def test_cases_meet_continuously_at_thresholds(name):
    make, x0, (below, above) = THRESHOLDS[name]
    reg = Truncation(1e-4)  # times the same profile; w0 would move the thresholds
    lo = plan_profile(*make(x0 * (1 - 1e-9)), regularisation=reg)
    at = plan_profile(*make(x0), regularisation=reg)
    hi = plan_profile(*make(x0 * (1 + 1e-9)), regularisation=reg)
    assert (lo.case, hi.case) == (below, above)
    assert at.case in (below, above)
    for p in (lo, hi):
        assert p.arc_lengths == pytest.approx(at.arc_lengths, rel=1e-7, abs=1e-8)
        assert p.arc_times == pytest.approx(at.arc_times, rel=1e-7, abs=1e-8)
        assert p.duration_s == pytest.approx(at.duration_s, rel=1e-8)
        assert (p.a_peak, p.w_peak) == pytest.approx((at.a_peak, at.w_peak), rel=1e-8)


@given(limits())
def test_arc_parameters_are_continuous_in_length(lim):
    length, v_max, a_max, u_max = lim
    w = v_max * v_max
    for threshold in (4 * a_max / u_max, w / a_max + 2 * a_max / u_max,
                      2 * math.sqrt(2 * w / u_max)):
        a = arc_parameters(threshold * (1 - 1e-10), w, a_max, u_max)[1:]
        b = arc_parameters(threshold * (1 + 1e-10), w, a_max, u_max)[1:]
        assert a == pytest.approx(b, rel=1e-6, abs=1e-9 * threshold)


# ------------------------------------------------------------------ errors

@pytest.mark.parametrize(("args", "kwargs", "message"), [
    ((0.0, 1, 1, 1), {}, "path length L = 0.0 [m] should be a finite number larger than zero"),
    ((1, -1, 1, 1), {}, "maximum velocity v_max = -1.0 [m/s] should be a finite number larger "
                        "than zero"),
    ((1, 1, math.nan, 1), {}, "maximum acceleration a_max = nan [m/s^2] should be a finite "
                              "number larger than zero"),
    ((1, 1, 1, math.inf), {}, "maximum u = da/ds u_max = inf [1/s^2] should be a finite number "
                              "larger than zero"),
    ((1, 1, 1, "x"), {}, "maximum u = da/ds u_max = 'x' [1/s^2] should be a finite number"),
    ((1, 1, 1, 1), {"regularisation": StartSpeed(2.0)},
     "start/stop squared speed w0 = 2.0 [m^2/s^2] should be at most w_max = v_max^2 = 1.0"),
    ((1, 1, 1, 1), {"regularisation": Truncation(0.5)},
     "truncation delta = 0.5 [m] should be smaller than L/2 = 0.5"),
    ((1, 1, 1, 1), {"s0": math.inf}, "path start s0 = inf [m] should be a finite number"),
    ((1, 1, 1, 1), {"regularisation": 0.1}, "regularisation = 0.1 should be a StartSpeed"),
])
def test_invalid_input_raises_naming_the_rule(args, kwargs, message):
    with pytest.raises(LimitError) as err:
        plan_profile(*args, **kwargs)
    assert str(err.value).startswith(message)


@pytest.mark.parametrize(("make", "message"), [
    (lambda: StartSpeed(0.0), "start/stop squared speed w0 = 0.0 [m^2/s^2] should be a finite "
                              "number larger than zero"),
    (lambda: Truncation(-1), "truncation delta = -1.0 [m] should be"),
    (lambda: VelocityBias(math.inf), "velocity bias b = inf [m/s] should be"),
])
def test_invalid_regularisation_raises(make, message):
    with pytest.raises(LimitError, match=re.escape(message)):
        make()


def test_limit_error_is_a_value_error():
    with pytest.raises(ValueError):
        plan_profile(-1, 1, 1, 1)


def test_record_is_json_ready():
    import json

    rec = plan_profile(*EXAMPLES[Case.C], regularisation=VelocityBias(0.1)).to_dict()
    text = json.dumps(rec, allow_nan=False)
    assert json.loads(text)["case"] == "C"
    assert rec["regularisation"] == {"kind": "bias", "bias": 0.1}
    assert len(rec["switch_points"]) == 6 and len(rec["arc_times"]) == 7


@pytest.mark.parametrize("delta", [0.5, 1.5, 2.5, 4.0], ids=["arc1", "arc2", "arc3", "cruise"])
def test_truncation_starting_on_every_arc(delta):
    p = plan_profile(*EXAMPLES[Case.A], regularisation=Truncation(delta))
    assert p.duration_s == pytest.approx(_quad_time(p, delta, p.s_f - delta), rel=1e-11)
    assert float(time_at(p, delta)) == pytest.approx(0.0, abs=1e-14)
    assert sum(p.arc_times) == pytest.approx(p.duration_s, rel=1e-13)


@pytest.mark.parametrize("scale", [1e-300, 1e-101, 1e101, 1e300])
@pytest.mark.parametrize("which", range(4))
def test_limits_outside_the_floating_point_range_are_refused(scale, which):
    args = [1.0, 1.0, 1.0, 1.0]
    args[which] = scale
    with pytest.raises(LimitError, match="should be between 1e-100 and 1e"):
        plan_profile(*args)


def test_every_profile_in_the_range_is_finite():
    """The extremes of the accepted range plan finite profiles with JSON-ready data."""
    import itertools
    import json

    for args in itertools.product([1e-100, 1.0, 1e100], repeat=4):
        for p in (plan_profile(*args), plan_profile(*args, regularisation=VelocityBias(1e-3))):
            json.dumps(p.to_dict(), allow_nan=False)
            x = p.evaluate([p.s0, p.s0 + p.length_m / 3, p.s_f])
            assert np.all(np.isfinite(x.w)) and np.all(np.isfinite(x.a)), args
            assert math.isfinite(p.v_peak), args


@pytest.mark.parametrize("plan", [plan_profile, plan_jerk_limited])
def test_a_start_that_swallows_the_length_is_refused(plan):
    """s0 + L == s0 in floating point: the arcs would all start at s0."""
    with pytest.raises(LimitError, match="s0 \\+ L loses L"):
        plan(1.0, 1.0, 1.0, 1.0, s0=1e300)
    assert plan(1.0, 1.0, 1.0, 1.0, s0=1e6).length_m == 1.0
