"""The symbolic engine: encoding, exact counts, sets equal to the explicit ones, witnesses,
limits."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings

from petrikit import NetBuilder
from petrikit.analysis.bounds import state_space_bounds
from petrikit.analysis.liveness import liveness as explicit_liveness
from petrikit.analysis.reachability import ExplorationLimits, explore
from petrikit.formula import Comparison, Fireable, IntConstant, TokenCount, evaluate
from petrikit.mcc.examinations import answer_examinations
from petrikit.models import carry_feedback, carry_printed
from petrikit.pnml import read_pnml
from petrikit.symbolic import answers
from petrikit.symbolic.answers import (
    FormulaBuilder,
    count_edges,
    count_states,
    markings_of,
    max_tokens_per_marking,
    place_maxima,
    witness,
)
from petrikit.symbolic.decisions import liveness_result
from petrikit.symbolic.encoding import SymbolicError, encode
from petrikit.symbolic.engine import choose_engine
from petrikit.symbolic.image import SymbolicLimits, SymbolicStatus, reachable_set
from petrikit.symbolic.order import place_order
from petrikit.verdict import Verdict
from tests.petrikit.strategies import nets


def _explicit_set(net):
    graph = explore(net, ExplorationLimits(max_states=20_000))
    assert graph.is_complete
    return graph, {tuple(int(v) for v in graph.markings[i]) for i in range(graph.n_states)}


def _rings(n_rings: int, size: int):
    """``n_rings`` disjoint rings of ``size`` places with one token each: size**n_rings
    states."""
    builder = NetBuilder("rings")
    for r in range(n_rings):
        for i in range(size):
            builder.place(f"r{r}p{i}", tokens=1 if i == 0 else 0)
        for i in range(size):
            builder.transition(f"r{r}t{i}", inputs={f"r{r}p{i}": 1},
                               outputs={f"r{r}p{(i + 1) % size}": 1})
    return builder.build()


def _chain(n: int, tokens: int):
    """A ring of n places passing ``tokens`` tokens around: C(n + tokens - 1, tokens) states."""
    builder = NetBuilder("ring")
    for i in range(n):
        builder.place(f"p{i}", tokens=tokens if i == 0 else 0)
    for i in range(n):
        builder.transition(f"t{i}", inputs={f"p{i}": 1}, outputs={f"p{(i + 1) % n}": 1})
    return builder.build()


@settings(max_examples=40, deadline=None)
@given(nets(max_places=5, max_transitions=5, max_weight=2, max_tokens=2))
def test_symbolic_set_equals_explicit_set_as_markings(net):
    try:
        space = reachable_set(net)
    except SymbolicError:
        assume(False)  # no structural bound: refused, covered below
        return
    graph = explore(net, ExplorationLimits(max_states=20_000))
    assume(graph.is_complete)
    assert space.is_complete
    explicit = {tuple(int(v) for v in graph.markings[i]) for i in range(graph.n_states)}
    symbolic = {tuple(int(v) for v in row) for row in markings_of(space.sym, space.reached)}
    assert symbolic == explicit
    assert count_states(space) == graph.n_states
    assert count_edges(space) == graph.n_edges
    bounds = state_space_bounds(graph)
    assert list(place_maxima(space)) == [int(v) for v in bounds.place_bounds]
    assert max_tokens_per_marking(space) == bounds.max_tokens_per_marking
    exact = explicit_liveness(graph)
    symbolic_live = liveness_result(space)
    assert symbolic_live.is_live is exact.is_live
    assert symbolic_live.is_quasi_live is exact.is_quasi_live
    for t, verdict in symbolic_live.live.items():
        assert verdict in (exact.live[t], Verdict.UNKNOWN), t


def test_liveness_of_a_quasi_live_deadlock_free_net_that_is_not_live():
    # a -> b once; each of a and b has a self-loop: no deadlock, every transition fires
    # somewhere, but after 'go' neither 'go' nor 'stay_a' fires again.
    net = (NetBuilder("one-way").place("a", tokens=1).place("b")
           .transition("go", inputs={"a": 1}, outputs={"b": 1})
           .transition("stay_a", inputs={"a": 1}, outputs={"a": 1})
           .transition("stay_b", inputs={"b": 1}, outputs={"b": 1}).build())
    result = liveness_result(reachable_set(net))
    assert result.is_quasi_live is Verdict.TRUE
    assert result.is_live is Verdict.FALSE
    assert result.is_reversible is Verdict.FALSE
    assert result.technique == "decision-diagrams"
    ring = liveness_result(reachable_set(_chain(4, 2)))
    assert ring.is_live is Verdict.TRUE and ring.is_reversible is Verdict.TRUE


def test_carry_nets_match_the_explicit_engine():
    for net in (carry_feedback(), carry_printed()):
        graph, explicit = _explicit_set(net)
        space = reachable_set(net)
        assert {tuple(int(v) for v in r) for r in markings_of(space.sym, space.reached)} \
            == explicit


def test_exact_count_in_python_integers_beyond_doubles(monkeypatch):
    # 40 rings of 3 places: 3**40 ~ 1.2e19 markings, past 2**53; 3**40 * 40 edges.
    space = reachable_set(_rings(40, 3))
    assert count_states(space) == 3**40
    assert count_edges(space) == 40 * 3**40
    # The double-precision shortcut is refused above 2**52, so the Python walk made it;
    # forcing the walk on a small count gives the same number as the shortcut.
    small = reachable_set(_chain(6, 3))
    float_count = count_states(small)
    monkeypatch.setattr(answers, "EXACT_FLOAT_COUNT", 0)
    assert count_states(small) == float_count == math.comb(8, 3)


def test_a_place_without_structural_bound_is_refused_with_its_name():
    net = (NetBuilder("grow").place("p", tokens=1).place("q")
           .transition("t", inputs={"p": 1}, outputs={"p": 1, "q": 1}).build())
    with pytest.raises(SymbolicError, match=r"place 'q' has no structural bound"):
        encode(net)
    # The MCC route answers CANNOT_COMPUTE with that reason instead of failing.
    lines = answer_examinations(net, ["StateSpace", "ReachabilityDeadlock"], engine="symbolic")
    assert all(a.value is None for a in lines)
    assert all("no structural bound" in a.reason for a in lines)


def test_variable_order_is_a_permutation_and_keeps_neighbours_close():
    net = _chain(12, 1)
    order = place_order(net)
    assert sorted(order) == list(range(12))
    position = {p: i for i, p in enumerate(order)}
    # A ring: FORCE keeps each transition's two places within a few positions.
    spans = [abs(position[i] - position[(i + 1) % 12]) for i in range(12)]
    assert sum(spans) <= 2 * 12


def test_witness_trace_fires_to_a_marking_that_satisfies_the_formula():
    net = _chain(5, 3)
    space = reachable_set(net)
    formula = Comparison(TokenCount(("p4",)), ">=", IntConstant(3))
    target = FormulaBuilder(space).build(formula)
    found = witness(space, target)
    assert found is not None
    final = net.fire_sequence(found.trace)  # replayed by the explicit net model
    assert np.array_equal(final, found.marking)
    assert bool(evaluate(formula, net, final.reshape(1, -1))[0])
    assert len(found.trace) >= 12  # at least three tokens, four steps each
    unreachable = FormulaBuilder(space).build(
        Comparison(TokenCount(("p4",)), ">=", IntConstant(4)))
    assert witness(space, unreachable) is None


def test_fireability_atoms_match_the_explicit_evaluation():
    net = carry_printed()
    graph, _ = _explicit_set(net)
    space = reachable_set(net)
    builder = FormulaBuilder(space)
    for t in net.transition_ids:
        expected = int(evaluate(Fireable((t,)), net, graph.markings).sum())
        assert answers.count_markings(space.sym, space.reached & builder.build(
            Fireable((t,)))) == expected


def test_tiny_node_limit_ends_in_cannot_compute_with_a_reason():
    net = _chain(8, 4)
    space = reachable_set(net, SymbolicLimits(max_nodes=1))
    assert space.status is SymbolicStatus.NODE_LIMIT
    assert "exceed the limit of 1" in space.reason
    with pytest.raises(answers.IncompleteSetError, match="stopped"):
        count_states(space)
    limits = ExplorationLimits(max_seconds=1e-6)
    lines = answer_examinations(net, ["StateSpace"], limits=limits, engine="symbolic")
    assert [a.line() for a in lines] == [f"STATE_SPACE {k} CANNOT_COMPUTE" for k in
                                         ("STATES", "TRANSITIONS", "MAX_TOKEN_IN_PLACE",
                                          "MAX_TOKEN_PER_MARKING")]
    assert all("time limit" in a.reason for a in lines), [a.reason for a in lines]


def test_tiny_memory_limit_ends_the_fixpoint_with_a_reason():
    space = reachable_set(_chain(8, 4), SymbolicLimits(max_bytes=1))
    assert space.status is SymbolicStatus.MEMORY_LIMIT
    assert "over the limit of 1" in space.reason
    assert not space.is_complete


def test_a_partial_set_still_proves_what_it_holds():
    net = _chain(8, 4)
    space = reachable_set(net, SymbolicLimits(max_nodes=1))
    # The initial marking is in every partial set: EF (p0 >= 4) is TRUE without the rest.
    target = FormulaBuilder(space).build(Comparison(TokenCount(("p0",)), ">=",
                                                    IntConstant(4)))
    assert answers.exists_reachable(space, target).value == "true"
    assert answers.exists_reachable(space, space.sym.bdd.false).value == "unknown"


def test_auto_engine_is_explicit_when_the_space_fits_and_symbolic_beyond():
    net = _chain(10, 5)  # C(14, 5) = 2002 states
    assert choose_engine(net, "auto", ExplorationLimits()).engine == "explicit"
    choice = choose_engine(net, "auto", ExplorationLimits(max_states=1000))
    assert choice.engine == "symbolic" and "2002 states" in choice.reason
    lines = answer_examinations(net, ["StateSpace"], limits=ExplorationLimits(max_states=1000),
                                engine="auto")
    assert lines[0].line() == "STATE_SPACE STATES 2002 TECHNIQUES DECISION_DIAGRAMS"


def test_cli_engine_option_of_mcc_and_verify(shared_dir):
    import json

    from click.testing import CliRunner

    from petrikit.cli import main as petrikit_main

    model = shared_dir / "mcc" / "Philosophers-PT-000005"
    runner = CliRunner()
    result = runner.invoke(petrikit_main, ["mcc", str(model), "-e", "StateSpace",
                                           "--engine", "symbolic"])
    assert result.exit_code == 0, result.output
    assert result.stdout.splitlines() == [
        "STATE_SPACE STATES 243 TECHNIQUES DECISION_DIAGRAMS",
        "STATE_SPACE TRANSITIONS 945 TECHNIQUES DECISION_DIAGRAMS",
        "STATE_SPACE MAX_TOKEN_IN_PLACE 1 TECHNIQUES DECISION_DIAGRAMS",
        "STATE_SPACE MAX_TOKEN_PER_MARKING 10 TECHNIQUES DECISION_DIAGRAMS"]
    reports = {}
    for engine in ("explicit", "symbolic"):
        done = runner.invoke(petrikit_main, ["verify", str(model / "model.pnml"), "--json",
                                             "--engine", engine])
        assert done.exit_code == 0, done.output
        reports[engine] = json.loads(done.stdout)
    assert reports["symbolic"]["engine"] == "symbolic"
    for key in ("states", "edges", "bounds", "k_bound", "safe", "deadlock", "quasi_live",
                "live"):
        assert reports["symbolic"][key] == reports["explicit"][key], key
    assert reports["symbolic"]["techniques"]["deadlock"] == "decision-diagrams"
    # The symbolic deadlock trace is replayed on the net: it ends in the reported marking.
    trace = reports["symbolic"]["deadlock_trace"]
    net = read_pnml(model / "model.pnml")
    assert net.format_marking(net.fire_sequence(trace)) == reports["symbolic"][
        "deadlock_marking"]
    bad = runner.invoke(petrikit_main, ["mcc", str(model), "-e", "StateSpace",
                                        "--engine", "bdd"])
    assert bad.exit_code == 2
    assert "'bdd' is not one of 'explicit', 'symbolic', 'auto'" in bad.output
