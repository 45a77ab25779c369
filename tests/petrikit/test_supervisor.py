"""The run-time supervisor: overlapping events, and yet every marking is a graph marking."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from petrikit.analysis.reachability import explore
from petrikit.errors import FiringError
from petrikit.models import carry_feedback
from petrikit.net import NetBuilder
from petrikit.supervisor import complete, initial_state, start, startable

NET = carry_feedback()
GRAPH = explore(NET)


@given(st.lists(st.integers(0, 10**6), min_size=1, max_size=400))
def test_overlapping_events_visit_only_graph_markings_along_graph_paths(choices):
    state = initial_state(NET)
    state_index = GRAPH.index_of(state.marking)
    for choice in choices:
        options = [("start", t) for t in startable(NET, state)] + \
                  [("complete", t) for t in state.running]
        assert options, "the carry net with the feedback place never blocks"
        action, t = options[choice % len(options)]
        if action == "start":
            state = start(NET, state, t)
        else:
            state = complete(NET, state, t)
            # the firing is an edge of the reachability graph
            successors = {NET.transition_index(label): target
                              for label, target in GRAPH.successors(state_index)}
            assert successors[t] == GRAPH.index_of(state.marking)
            state_index = successors[t]
        assert GRAPH.index_of(state.marking) is not None
        assert np.all(state.reserved >= 0) and np.all(state.free >= 0)
        assert state.marking[NET.place_index("P0")] + state.marking[NET.place_index("P1")] == 1
    np.testing.assert_array_equal(NET.fire_sequence(state.fired), state.marking)


def test_arms_work_in_parallel():
    """After t1 fires, arm 1 can fetch the next workpiece while arm 2 delivers (SPEC §3)."""
    state = initial_state(NET)
    for t in ("t1", "t2", "t3", "t4"):
        state = complete(NET, start(NET, state, t), t)
    ids = [NET.transition_ids[t] for t in startable(NET, state)]
    assert {"t0", "t5", "t6"} <= set(ids)
    for t in ("t5", "t6", "t0"):
        state = start(NET, state, t)
    assert sorted(NET.transition_ids[t] for t in state.running) == ["t0", "t5", "t6"]


def _conflict_net():
    return (NetBuilder("conflict").place("p", tokens=1).place("a").place("b")
            .transition("ta", {"p": 1}, {"a": 1}).transition("tb", {"p": 1}, {"b": 1}).build())


def test_a_started_event_holds_its_tokens():
    net = _conflict_net()
    state = initial_state(net)
    assert startable(net, state) == (0, 1)
    state = start(net, state, "ta")
    assert startable(net, state) == ()
    np.testing.assert_array_equal(state.marking, [1, 0, 0])  # nothing fired yet
    with pytest.raises(FiringError, match="'tb' cannot start: not enabled by the tokens"):
        start(net, state, "tb")
    state = complete(net, state, "ta")
    np.testing.assert_array_equal(state.marking, [0, 1, 0])
    assert state.fired == (0,) and state.running == ()


def test_only_a_running_event_completes():
    with pytest.raises(FiringError, match="'t1' cannot complete: it is not running"):
        complete(NET, initial_state(NET), "t1")
