"""trajgen's planner against an independent re-implementation (tests/oracles/stability_profile.py).

The oracle accumulates the seven arcs from rest; trajgen solves the switching points in
closed form from both ends. Case, w(s), a(s) and the speed slope v_d'(s) must agree.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from tests.oracles import stability_profile as oracle
from trajgen.profile import evaluate, plan_profile, speed_slope

limits = st.tuples(
    st.floats(0.02, 3.0),  # length [m]
    st.floats(0.05, 2.0),  # v_max [m/s]
    st.floats(0.1, 5.0),  # a_max [m/s^2]
    st.floats(1.0, 100.0),  # u_max [1/s^2]
)


@given(limits)
def test_profile_agrees_with_the_oracle(lims):
    ours = plan_profile(*lims)
    theirs = oracle.plan_profile(*lims)
    assert str(ours.case) == theirs.case
    assert ours.arc_lengths == pytest.approx(theirs.arc_lengths, rel=1e-9, abs=1e-12)
    s = np.linspace(0.0, ours.length_m, 5001)
    w, a = oracle.evaluate(theirs, s)
    samples = evaluate(ours, s)
    assert np.allclose(samples.w, w, atol=1e-9 * ours.v_max**2)
    assert np.allclose(samples.a, a, atol=1e-9 * ours.a_max)


@given(limits)
def test_speed_slope_agrees_with_the_oracle(lims):
    ours = plan_profile(*lims)
    theirs = oracle.plan_profile(*lims)
    s = np.concatenate([[0.0, ours.length_m], np.linspace(0.0, ours.length_m, 2001)])
    v, slope = speed_slope(ours, s)
    v_o, slope_o = oracle.speed_slope(theirs, s)
    assert np.allclose(v, v_o, atol=1e-9 * ours.v_max)
    # Away from rest the slope a / v is well conditioned; at the ends both give +-sqrt(u_m).
    inside = v_o > 1e-3 * ours.v_max
    assert np.allclose(slope[inside], slope_o[inside], rtol=1e-5, atol=1e-6)
    root = math.sqrt(ours.u_max)
    assert slope[0] == slope_o[0] == root and slope[1] == slope_o[1] == -root


def test_the_oracle_is_independent_of_trajgen():
    """The oracle must not import the product it checks."""
    source = oracle.__file__
    with open(source, encoding="utf-8") as handle:
        text = handle.read()
    assert "import trajgen" not in text and "from trajgen" not in text
    assert "verification" not in text.split('"""', 2)[2]
