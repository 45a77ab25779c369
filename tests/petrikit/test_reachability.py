"""The explorer against a plain breadth-first search and the carry-task nets."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings

from petrikit import NetBuilder
from petrikit.analysis.bounds import state_space_bounds
from petrikit.analysis.deadlock import deadlocks
from petrikit.analysis.liveness import liveness
from petrikit.analysis.reachability import ExplorationLimits, ExplorationStatus, explore
from petrikit.errors import LimitError
from petrikit.models import carry_feedback, carry_no_feedback, carry_printed
from petrikit.verdict import Verdict
from tests.petrikit.strategies import bfs_distances, brute_force_graph, matrix_nets


@settings(max_examples=150)
@given(matrix_nets(max_places=5, max_transitions=5))
def test_explorer_matches_plain_bfs(net):
    seen, edges, finished = brute_force_graph(net, cap=5000)
    graph = explore(net, ExplorationLimits(max_states=5000))
    if not finished:
        assert graph.status is ExplorationStatus.STATE_LIMIT
        assert graph.n_states == 5000
        return
    assert graph.is_complete
    assert graph.n_states == len(seen)
    assert graph.n_edges == len(edges)
    found = {tuple(int(x) for x in graph.markings[i]) for i in range(graph.n_states)}
    assert found == set(seen)
    # Every marking is reached by its stored trace, and that trace is shortest: as long as
    # the BFS distance of the reference search.
    distance = bfs_distances(seen, edges)
    for i in range(graph.n_states):
        trace = graph.trace(i)
        final = net.fire_sequence(trace)
        assert np.array_equal(final, graph.marking(i))
        assert len(trace) == distance[tuple(int(x) for x in final)], i
    out_degree = np.diff(graph.edge_offsets)
    assert graph.n_dead == int(np.sum(out_degree == 0))


def test_carry_printed_deadlocks_after_one_cycle():
    graph = explore(carry_printed())
    result = deadlocks(graph)
    assert result.has_deadlock is Verdict.TRUE
    # Shortest: one carry cycle, each transition once (t5 and t6 are concurrent).
    assert len(result.trace) == 7 and sorted(result.trace) == [f"t{i}" for i in range(1, 8)]
    net = carry_printed()
    assert np.array_equal(net.fire_sequence(result.trace), result.marking)
    assert net.format_marking(result.marking) == "{P2: 1, P3: 1}"
    assert liveness(graph).is_live is Verdict.FALSE


def test_carry_feedback_is_safe_live_reversible():
    graph = explore(carry_feedback())
    assert graph.is_complete
    bounds = state_space_bounds(graph)
    assert bounds.is_k_safe(1)
    p0, p1 = graph.net.place_index("P0"), graph.net.place_index("P1")
    assert np.all(graph.markings[:, p0].astype(int) + graph.markings[:, p1] == 1)
    result = liveness(graph)
    assert result.is_live is Verdict.TRUE
    assert result.is_reversible is Verdict.TRUE
    assert len(result.home_states) == graph.n_states
    assert deadlocks(graph).has_deadlock is Verdict.FALSE


def test_arms_work_in_parallel_in_feedback_net():
    """Arm 1 can fetch the next workpiece while arm 2 still holds the last one."""
    graph = explore(carry_feedback())
    net = graph.net
    p4, p8 = net.place_index("P4"), net.place_index("P8")
    assert np.any((graph.markings[:, p4] == 1) & (graph.markings[:, p8] == 1))


def test_unbounded_net_ends_with_an_honest_partial_result():
    graph = explore(carry_no_feedback(), ExplorationLimits(max_states=2000))
    assert graph.status is ExplorationStatus.STATE_LIMIT
    assert graph.n_states == 2000
    assert graph.n_expanded < graph.n_states
    assert liveness(graph).is_live is Verdict.UNKNOWN
    assert deadlocks(graph).has_deadlock is Verdict.UNKNOWN


def test_time_and_memory_limits_stop_cleanly():
    net = carry_no_feedback()
    by_memory = explore(net, ExplorationLimits(max_bytes=2_000_000, max_states=10**9))
    assert by_memory.status is ExplorationStatus.MEMORY_LIMIT
    assert by_memory.bytes_used <= 2_000_000
    by_time = explore(net, ExplorationLimits(max_seconds=1e-9, max_states=10**9))
    assert by_time.status is ExplorationStatus.TIME_LIMIT


def test_tokens_beyond_uint8_widen_the_store():
    net = (NetBuilder("grow").place("p", tokens=250).place("q")
           .transition("t", {"p": 1}, {"q": 2}).build())
    graph = explore(net)
    assert graph.is_complete and graph.n_states == 251
    assert state_space_bounds(graph).max_tokens_in_place == 500


@pytest.mark.parametrize("store_edges", [True, False])
def test_edges_optional(store_edges):
    graph = explore(carry_feedback(), ExplorationLimits(store_edges=store_edges))
    assert graph.has_edges is store_edges
    assert graph.n_edges == 48


def test_networkx_export_has_every_state_and_edge():
    from petrikit.analysis.graph_export import to_networkx

    graph = explore(carry_feedback())
    g = to_networkx(graph)
    assert g.number_of_nodes() == graph.n_states and g.number_of_edges() == graph.n_edges
    for source, target, data in g.edges(data=True):
        fired = graph.net.fire(graph.marking(source), data["transition"])
        assert np.array_equal(fired, graph.marking(target))


@settings(max_examples=80)
@given(matrix_nets(max_places=5, max_transitions=5))
def test_coverability_and_reachability_agree_on_bounded_nets(net):
    from petrikit.analysis.coverability import coverability
    from petrikit.analysis.invariants import p_semiflows

    cover = coverability(net, max_nodes=3000)
    graph = explore(net, ExplorationLimits(max_states=3000))
    if cover.status != "complete" or not graph.is_complete:
        # Unbounded, or too large to compare: coverability must then not claim a bound the
        # explored part already exceeds.
        if cover.is_bounded is Verdict.TRUE:
            maxima = state_space_bounds(graph).place_bounds
            assert all(cover.bounds[p] >= maxima[i] for i, p in enumerate(net.place_ids))
        return
    assert cover.is_bounded is Verdict.TRUE
    maxima = state_space_bounds(graph).place_bounds
    assert {p: int(maxima[i]) for i, p in enumerate(net.place_ids)} == cover.bounds
    # Every place invariant is conserved on every reachable marking.
    flows = p_semiflows(net)
    for vector in flows.vectors:
        y = np.array(vector)
        assert np.all(graph.markings.astype(np.int64) @ y == y @ net.initial_marking)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [({"max_states": 0}, "max_states 0 must be between 1"),
     ({"max_states": 2**31}, "32-bit"),
     ({"max_bytes": 0}, "max_bytes 0 must be positive"),
     ({"max_seconds": -1.0}, "max_seconds -1.0 must be > 0"),
     ({"max_seconds": 0.0}, "max_seconds 0.0 must be > 0"),
     ({"max_seconds": float("nan")}, "max_seconds nan must be > 0")],
)
def test_limits_are_validated(kwargs, message):
    with pytest.raises(LimitError, match=message):
        ExplorationLimits(**kwargs)


@pytest.mark.parametrize("start", [250, 254, 255, 65_530])
def test_widening_mid_transition_keeps_the_state_space_exact(start):
    # t moves a token from "a" into both "b" and "c" (a + b and a + c are invariant);
    # "b" or "c" crosses the dtype limit after "a" was already updated in the same firing.
    net = (NetBuilder("widen").place("a", tokens=6).place("b", tokens=start)
           .place("c", tokens=start - 3)
           .transition("t", {"a": 1}, {"b": 1, "c": 1})
           .transition("u", {"b": 1, "c": 1}, {"a": 1}).build())
    seen, edges, finished = brute_force_graph(net, cap=100_000)
    graph = explore(net)
    assert finished and graph.is_complete
    assert graph.n_states == len(seen) and graph.n_edges == len(edges)
    found = {tuple(int(x) for x in graph.markings[i]) for i in range(graph.n_states)}
    assert found == set(seen)


def test_progress_is_reported_during_a_long_exploration():
    from petrikit.analysis.reachability import Progress

    seen: list[Progress] = []
    graph = explore(carry_no_feedback(), ExplorationLimits(max_states=300_000),
                    progress=seen.append, progress_every_s=0.0)
    assert seen, "no progress report"
    assert all(isinstance(p, Progress) for p in seen)
    assert [p.states for p in seen] == sorted(p.states for p in seen)
    assert seen[-1].states <= graph.n_states and seen[-1].bytes_used > 0
