"""The boolean-skeleton refutation and the distance-guided witness search."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from petrikit.analysis.directed import directed_witness, is_propositionally_unsatisfiable
from petrikit.analysis.queries import check_query
from petrikit.analysis.reachability import ExplorationLimits, explore
from petrikit.formula import And, Fireable, Not, Or, evaluate
from petrikit.models import carry_feedback, carry_no_feedback
from petrikit.query import parse_predicate
from tests.petrikit.strategies import matrix_nets


def test_contradictions_are_refuted_and_tautologies_are_not():
    x, y = Fireable(("t1",)), Fireable(("t2",))
    # The shape of Philosophers-PT-000020-ReachabilityFireability-05.
    assert is_propositionally_unsatisfiable(And((Not(Or((Not(x), Not(x)))), Not(x))))
    assert not is_propositionally_unsatisfiable(And((x, Not(y))))
    assert not is_propositionally_unsatisfiable(Or((x, Not(x))))


def test_directed_witness_is_a_real_firing_sequence():
    net = carry_feedback()
    target = parse_predicate("P9 >= 1 and P5 >= 1", net)
    witness = directed_witness(net, target)
    assert witness.found
    reached = net.fire_sequence(witness.trace)
    assert np.array_equal(reached, witness.marking)
    assert evaluate(target, net, reached[None, :]).all()


def test_directed_witness_reaches_far_in_an_unbounded_net():
    net = carry_no_feedback()
    witness = directed_witness(net, parse_predicate("P1 >= 50 and P9 >= 1", net))
    assert witness.found and witness.trace.count("t0") >= 49


def test_unreachable_target_gives_none():
    net = carry_feedback()
    missed = directed_witness(net, parse_predicate("P0 + P1 >= 2", net), n_walks=3)
    assert missed.status == "walks_exhausted" and missed.marking is None and not missed.found
    timed = directed_witness(net, parse_predicate("P0 + P1 >= 2", net), max_seconds=1e-9)
    assert timed.status == "time_limit" and not timed.found


def test_query_beyond_a_partial_graph_uses_the_directed_search():
    net = carry_no_feedback()
    graph = explore(net, ExplorationLimits(max_states=50))
    result = check_query(net, "EF P1 >= 30 and P6 >= 1", graph)
    assert result.verdict.value == "true" and result.technique == "directed_walk"
    assert np.array_equal(net.fire_sequence(result.trace), result.marking)
    refuted = check_query(net, "EF fireable(t1) and not fireable(t1)", graph)
    assert refuted.verdict.value == "false" and refuted.technique == "boolean_skeleton"


@settings(max_examples=60)
@given(matrix_nets(), st.integers(0, 3), st.integers(1, 4))
def test_every_witness_found_is_sound(net, place, tokens):
    place_id = net.place_ids[place % net.n_places]
    target = parse_predicate(f"{place_id} >= {tokens}", net)
    witness = directed_witness(net, target, n_walks=5, max_depth=50)
    if witness.found:
        reached = net.fire_sequence(witness.trace)
        assert np.array_equal(reached, witness.marking)
        assert evaluate(target, net, reached[None, :]).all()
