"""trajgen.sync: the common action reference stops and resumes the group (SPEC §2.4)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from trajgen.errors import SyncError
from trajgen.sync import (
    action_references,
    action_set,
    common_reference,
    normalised_progress,
    printed_max_reference,
    reference_sequence,
)

lengths_st = st.lists(st.floats(0.01, 10.0), min_size=2, max_size=5)


def closed_loop(action, steps, blocked, freeze_from, resume_from, reference=common_reference,
                lead=0.05):
    """Robots that each advance by their own step but never more than ``lead`` (on the common
    scale) ahead of the reference they are given; robot ``blocked`` does not move in cycles
    [freeze_from, resume_from). Returns the history of progress and of the reference."""
    k = np.asarray(action.ratios)
    n_cycles = steps.shape[0]
    progress = np.zeros(len(k))
    s_c = 0.0
    history, refs = [], []
    for cycle in range(n_cycles):
        target = (s_c + lead) * k                  # what each planner asks for at this s_c
        move = np.minimum(steps[cycle] * k, np.maximum(target - progress, 0.0))
        if freeze_from <= cycle < resume_from:
            move[blocked] = 0.0
        progress = np.minimum(progress + move, np.asarray(action.lengths))
        s_c = reference(action, progress)
        history.append(progress.copy())
        refs.append(s_c)
    return np.array(history), np.array(refs)


@given(lengths_st, st.data())
def test_reference_never_exceeds_any_normalised_progress(lengths, data):
    T = action_set(lengths)
    progress = np.array(data.draw(st.lists(st.floats(0.0, 1.0), min_size=len(lengths),
                                           max_size=len(lengths)))) * np.array(lengths)
    s_c = common_reference(T, progress)
    assert np.all(s_c <= normalised_progress(T, progress) + 1e-15)
    refs = action_references(T, progress)
    assert np.all(refs <= progress * (1 + 1e-12) + 1e-15)   # no one is asked to be ahead
    assert s_c == pytest.approx(normalised_progress(T, progress).min())


@given(lengths_st, st.data())
def test_group_freezes_with_a_blocked_robot_and_resumes_with_it(lengths, data):
    T = action_set(lengths)
    n = len(lengths)
    steps = np.array(data.draw(st.lists(
        st.lists(st.floats(0.005, 0.05), min_size=n, max_size=n), min_size=120, max_size=120)))
    # (steps >= 0.005 let the group settle, within 2 leads, in the 40 blocked cycles)
    blocked = data.draw(st.integers(0, n - 1))
    freeze_from = data.draw(st.integers(5, 40))
    history, s_c = closed_loop(T, steps, blocked, freeze_from, resume_from=80)
    frozen = normalised_progress(T, history[freeze_from - 1])[blocked]
    after = s_c[freeze_from:80]
    # Never passes the blocked robot, never goes back, and settles (the group halts).
    assert np.all(after <= frozen + 1e-12)
    assert np.all(np.diff(s_c) >= -1e-15)
    assert after[-1] == pytest.approx(after[-10], abs=1e-12)
    # Every robot's progress stops too, within the bounded lead of its planner.
    assert np.allclose(history[79], history[70])
    # Resumes once the blocked robot moves again (unless the task is already done).
    if frozen < T.l_max * (1 - 1e-9):
        assert s_c[-1] > after[-1]


def test_printed_max_violates_the_stop_property():
    """With max in step 3 (as the source prints it) a blocked robot does not stop the others."""
    T = action_set({"arm1": 1.0, "arm2": 1.0})
    steps = np.full((100, 2), 0.02)
    _, s_min = closed_loop(T, steps, blocked=0, freeze_from=10, resume_from=100)
    history, s_max = closed_loop(T, steps, blocked=0, freeze_from=10, resume_from=100,
                                 reference=printed_max_reference)
    blocked_at = history[9, 0]
    assert s_min.max() <= blocked_at + 1e-12             # min: the group waits for arm 1
    assert s_max[-1] > blocked_at + 0.5                   # max: arm 2 runs away from it
    assert history[-1, 1] == pytest.approx(1.0)           # ... all the way to its goal


@given(lengths_st, st.data())
def test_printed_max_exceeds_a_frozen_robot_whenever_another_moves_on(lengths, data):
    T = action_set(lengths)
    n = len(lengths)
    blocked = data.draw(st.integers(0, n - 1))
    progress = np.array(lengths) * 0.3
    other = (blocked + 1) % n
    progress[other] = lengths[other] * data.draw(st.floats(0.31, 1.0))
    assert printed_max_reference(T, progress) > normalised_progress(T, progress)[blocked]
    assert common_reference(T, progress) <= normalised_progress(T, progress)[blocked]


def test_ratios_and_vectorised_cycles():
    T = action_set({"arm1": 0.5, "arm2": -1.0})   # arm 2 walks its path backwards
    assert T.l_max == 1.0 and T.ratios == (0.5, -1.0)
    cycles = np.array([[0.0, 0.0], [0.1, -0.3], [0.5, -1.0]])
    assert common_reference(T, cycles).tolist() == [0.0, 0.2, 1.0]
    assert action_references(T, cycles)[1].tolist() == [0.1, -0.2]


def test_reference_sequence_keeps_event_order_and_names():
    seq = reference_sequence([{"arm1": 0.5, "arm2": 0.7}, {"arm1": 0.1, "arm2": 0.1}],
                             names=["t3", "t4"])
    assert seq.names == ("t3", "t4")
    t3 = seq.action_sets[seq.index("t3")]
    assert t3.robots == ("arm1", "arm2")
    assert common_reference(t3, [0.25, 0.7]) == pytest.approx(0.35)
    renamed = reference_sequence([t3], names=["handover"])
    assert renamed.action_sets[0].robots == ("arm1", "arm2")
    with pytest.raises(SyncError, match="no synchronised action set is named 't9'"):
        seq.index("t9")


@pytest.mark.parametrize(("call", "message"), [
    (lambda: action_set([]), "action set 'T' should have at least one robot"),
    (lambda: action_set({"a": 0.0}), "path length l_a = 0.0 of action set 'T' should be a "
                                     "finite number other than zero"),
    (lambda: action_set([float("nan")]), "path length l_0 = nan"),
    (lambda: common_reference(action_set([1.0, 2.0]), [1.0]),
     "progress of shape (1,) should end in the number of robots 2"),
    (lambda: reference_sequence([[1.0], [2.0]], names=["a", "a"]),
     "action set names should be unique: a, a"),
    (lambda: reference_sequence([[1.0]], names=["a", "b"]), "2 names for 1 action sets"),
])
def test_errors_name_the_rule(call, message):
    with pytest.raises(SyncError) as err:
        call()
    assert str(err.value).startswith(message)
