"""SPEC §2.4: the common action reference with min, simulated with one robot blocked."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from trajgen.errors import SyncError
from trajgen.profile import plan_profile
from trajgen.sync import action_references, action_set, printed_max_reference
from verification.stability import SYNC_DEFAULTS, InvalidParameterError
from verification.stability.report import recommend_gains
from verification.stability.synchronised import simulate_synchronised

# the documented gains and limits for synchronised events
GAINS = {k: SYNC_DEFAULTS[k] for k in ("k_p", "k_v", "k0", "k1", "k2")}
LIMITS = {k: SYNC_DEFAULTS[k] for k in ("v_max", "a_max", "u_max")}


@given(
    st.lists(st.floats(0.0, 2.0), min_size=2, max_size=4),
    st.lists(st.floats(0.05, 2.0), min_size=4, max_size=4),
)
def test_reference_is_bounded_by_own_progress(progress, lengths):
    lengths = np.array(lengths[: len(progress)])
    s = np.array(progress)
    # the simulation's reference is trajgen.sync's: min (r_i <= s_i) and the printed max
    action = action_set(lengths.tolist())
    r_min = action_references(action, s)
    r_max = np.asarray(action.ratios) * printed_max_reference(action, s)
    assert np.all(r_min <= s + 1e-12)
    assert np.all(r_max >= s - 1e-12)


@given(
    st.lists(st.floats(0.0, 1.0), min_size=3, max_size=3),
    st.lists(st.floats(0.0, 0.5), min_size=3, max_size=3),
)
def test_reference_is_monotone_when_progress_is(s_before, steps):
    lengths = np.array([0.6, 0.3, 0.45])
    before, after = np.array(s_before), np.array(s_before) + np.array(steps)
    action = action_set(lengths.tolist())
    assert np.all(action_references(action, after) >= action_references(action, before))


@settings(max_examples=8, deadline=None)  # each example is a 6 s, 3000-step two-robot run
@given(st.floats(0.5, 4.0), st.floats(0.6, 2.0), st.sampled_from([0, 1]))
def test_group_stops_and_restarts_without_oscillation(t_block, hold, who):
    run = simulate_synchronised(
        [0.6, 0.3],
        **LIMITS,
        **GAINS,
        period_s=0.002,
        duration_s=t_block + hold + 7.0,
        blocked_robot=who,
        blocked=(t_block, t_block + hold),
    )
    assert run.halted  # every robot at rest by the end of the block, not only the blocked one
    assert run.status == "resumed"  # and all reach their goals once it is released
    assert run.speed_reversals == 0 and run.max_backward_speed_m_s < 1e-9
    assert run.max_reference_lead <= 1e-12  # r_i <= s_i throughout
    assert run.min_reference_step >= -1e-12  # monotone references (to rounding)
    assert run.halt_time_s < 0.5
    assert run.max_slack <= run.slack_bound <= 0.0201  # the 2 cm the default gains allow


def test_max_lets_the_free_robot_run_on():
    kwargs = dict(
        **LIMITS, **GAINS, period_s=0.002, duration_s=9.0, blocked_robot=0, blocked=(1.5, 8.5)
    )
    with_min = simulate_synchronised([0.6, 0.3], mode="min", **kwargs)
    with_max = simulate_synchronised([0.6, 0.3], mode="max", **kwargs)
    during = (with_min.time_s > 2.5) & (with_min.time_s < 8.5)
    assert np.all(np.abs(with_min.speed_m_s[during, 1]) < 0.01)
    assert with_min.halted and not with_max.halted
    assert with_max.progress[-1, 1] == pytest.approx(0.3, abs=1e-3)  # robot 2 finished alone
    assert with_max.max_reference_lead > 0.05  # its reference ran ahead of robot 1


def test_underdamped_gains_oscillate():
    # The no-oscillation claim is about the gains chosen (damping 1); below it the free robot
    # rocks when it stops: the check can fail.
    run = simulate_synchronised(
        [0.6, 0.3],
        **LIMITS,
        k_p=400.0,
        k_v=10.0,
        k0=0.2,
        k1=1.0,
        k2=50.0,
        period_s=0.002,
        duration_s=9.0,
        blocked_robot=0,
        blocked=(3.0, 5.0),
    )
    assert run.speed_reversals > 0


def test_bad_lengths_and_modes_are_refused():
    with pytest.raises(SyncError, match="should be a finite number other than zero"):
        action_set([0.0, 1.0])
    kwargs = dict(**LIMITS, **GAINS, period_s=0.002, duration_s=0.01)
    with pytest.raises(InvalidParameterError, match="lengths"):
        simulate_synchronised([0.0, 0.3], **kwargs)
    with pytest.raises(InvalidParameterError, match="mode 'mean' should be 'min' or 'max'"):
        simulate_synchronised([0.6, 0.3], mode="mean", **kwargs)


def test_sync_defaults_are_what_recommend_gains_picks():
    profile = plan_profile(
        0.6, SYNC_DEFAULTS["v_max"], SYNC_DEFAULTS["a_max"], SYNC_DEFAULTS["u_max"]
    )
    choice = recommend_gains(
        profile,
        SYNC_DEFAULTS["k0"],
        SYNC_DEFAULTS["k1"],
        SYNC_DEFAULTS["k2"],
        0.001,
        1,
        max_slack_m=0.02,
        mass_kg=SYNC_DEFAULTS["mass_kg"],
        max_stall_force_n=163.7,
    )
    assert choice.binding == "slack"
    assert choice.k_v == pytest.approx(SYNC_DEFAULTS["k_v"], abs=0.01)
    assert choice.k_p == pytest.approx(SYNC_DEFAULTS["k_p"], abs=0.1)
