"""The YAML file of hard profile cases: thresholds between cases, tiny and huge ratios."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from tests.trajgen.ruckig_oracle import ruckig_trajectory
from trajgen.jerk import jerk_evaluate, jerk_s_at_time, jerk_time_at, plan_jerk_limited
from trajgen.profile import evaluate, plan_profile, s_at_time, time_at
from trajgen.regularisation import StartSpeed, Truncation, VelocityBias

CASES = yaml.safe_load((Path(__file__).parent / "hard_profile_cases.yaml").read_text())
REGULARISATIONS = {"w0": StartSpeed, "delta": Truncation, "bias": VelocityBias}


def test_the_file_covers_every_case_and_both_bounds():
    assert {c["bound"] for c in CASES} == {"u", "jerk"}
    cases = {c["expect"].get("case") for c in CASES} | {
        x for c in CASES for x in c["expect"].get("case_in", [])}
    assert {"A", "B", "C", "D"} <= cases
    assert len({c["id"] for c in CASES}) == len(CASES)


@pytest.mark.parametrize("spec", CASES, ids=[c["id"] for c in CASES])
def test_hard_case(spec):
    expect = spec["expect"]
    rel = expect.get("rel", 1e-12)
    length, v_max, a_max = spec["length"], spec["v_max"], spec["a_max"]
    if spec["bound"] == "jerk":
        p = plan_jerk_limited(length, v_max, a_max, spec["j_max"])
        x = jerk_evaluate(p, np.linspace(0.0, length, 1001)[1:-1])
        assert p.duration_s == pytest.approx(ruckig_trajectory(length, v_max, a_max,
                                                             spec["j_max"]).duration,
                                           rel=1e-6)
        s = np.linspace(0.0, length, 201)
        assert np.allclose(jerk_s_at_time(p, jerk_time_at(p, s)), s, rtol=0,
                           atol=1e-9 * length)
    else:
        reg_spec = spec.get("regularisation")
        reg = REGULARISATIONS[reg_spec["kind"]](reg_spec["value"]) if reg_spec else None
        p = plan_profile(length, v_max, a_max, spec["u_max"], regularisation=reg)
        x = evaluate(p, np.unique(np.concatenate([np.linspace(0.0, length, 1001),
                                                  p.arc_starts])))
        assert np.all(np.abs(x.u) <= spec["u_max"])
        assert (x.w[0], x.a[0]) == (p.w0, 0.0)
        assert x.w[-1] == pytest.approx(p.w0, abs=1e-12 * v_max**2)
        if reg is not None:
            delta = reg.delta if isinstance(reg, Truncation) else 0.0
            s = np.linspace(delta, length - delta, 201)
            t = time_at(p, s)
            assert math.isfinite(p.duration_s) and np.all(np.diff(t) >= -1e-12 * p.duration_s)
            assert np.allclose(s_at_time(p, t), s, rtol=0, atol=1e-8 * length)
    assert np.all(np.abs(x.a) <= a_max * (1 + 1e-12))
    assert np.all(x.w <= v_max**2 * (1 + 1e-12))
    if "case" in expect:
        assert p.case == expect["case"]
    if "case_in" in expect:
        assert p.case in expect["case_in"]
    if "arc_lengths" in expect:
        assert p.arc_lengths == pytest.approx(expect["arc_lengths"], rel=rel,
                                              abs=rel * length)
    if "duration" in expect:
        assert p.duration_s == pytest.approx(expect["duration"], rel=rel)


def test_tiny_and_huge_bias_limits():
    """The two bias extremes behave as the file says: log growth, and L / b."""
    tiny = plan_profile(10.0, 2.0, 1.0, 1.0, regularisation=VelocityBias(1e-12))
    smaller = plan_profile(10.0, 2.0, 1.0, 1.0, regularisation=VelocityBias(1e-13))
    assert smaller.duration_s - tiny.duration_s == pytest.approx(2 * math.log(10), rel=1e-6)
    huge = plan_profile(10.0, 2.0, 1.0, 1.0, regularisation=VelocityBias(1e6))
    assert huge.duration_s == pytest.approx(10.0 / 1e6, rel=3e-6)
