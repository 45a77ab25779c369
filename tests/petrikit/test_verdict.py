"""The one three-valued verdict, its JSON form, and the errors that replace bare builtins."""

from __future__ import annotations

import json
import math

import pytest

import petrikit
from petrikit import GraphError, UnknownModelError, Verdict
from petrikit.analysis.graph_export import to_dot, to_networkx
from petrikit.analysis.liveness import components, liveness
from petrikit.analysis.reachability import ExplorationLimits, explore
from petrikit.models import carry_feedback, carry_model, carry_no_feedback
from petrikit.verify import verify_net


@pytest.mark.parametrize("verdict", list(Verdict))
def test_a_verdict_refuses_a_truth_value(verdict):
    with pytest.raises(TypeError, match="compare with Verdict.TRUE"):
        bool(verdict)
    with pytest.raises(TypeError):
        if verdict:  # the misuse issue 13 found: FALSE taken as true
            pass


def test_verdict_json_and_negation():
    assert [v.to_json() for v in Verdict] == [True, False, None]
    assert [Verdict.from_optional(b) for b in (True, False, None)] == list(Verdict)
    assert [v.negated() for v in Verdict] == [Verdict.FALSE, Verdict.TRUE, Verdict.UNKNOWN]
    assert petrikit.Verdict is Verdict


def test_liveness_of_a_net_that_is_not_live_cannot_be_taken_as_true():
    from petrikit.models import carry_printed

    result = liveness(explore(carry_printed()))
    assert result.is_live is Verdict.FALSE
    with pytest.raises(TypeError):
        assert result.is_live


def test_unbounded_bound_is_inf_and_unknown_is_null():
    report = verify_net(carry_no_feedback())
    assert report.bounds["P1"] == math.inf and report.bounded is Verdict.FALSE
    data = json.loads(json.dumps(report.to_dict(), allow_nan=False))
    assert data["bounds"]["P1"] == "inf" and data["bounded"] is False
    assert data["safe"] is False and data["unbounded_places"] == ["P1"]
    assert data["pumping"]["P1"]["pump"] == ["t0"]
    # A partial exploration of a bounded net: what is not known is null, never "inf".
    partial = verify_net(carry_feedback(), limits=ExplorationLimits(max_states=3),
                         engine="explicit").to_dict()  # auto: the symbolic set, all 26
    assert partial["states"] is None and partial["reversible"] is None
    assert partial["deadlock"] is None and partial["techniques"]["deadlock"] == ""
    # liveness needs no state space here: Commoner's theorem decides it (a free-choice net)
    assert partial["live"] is True and partial["techniques"]["live"] == "commoner"
    assert "inf" not in partial["bounds"].values()


def test_package_errors_subclass_the_builtin_they_refine():
    with pytest.raises(UnknownModelError, match="unknown model 'nope'") as caught:
        carry_model("nope")
    assert isinstance(caught.value, KeyError) and isinstance(caught.value, petrikit.PetriKitError)
    assert str(caught.value).startswith("unknown model 'nope'")  # not KeyError's repr
    no_edges = explore(carry_feedback(), ExplorationLimits(store_edges=False))
    for analysis in (to_dot, to_networkx, components):
        with pytest.raises(GraphError):
            analysis(no_edges)
    with pytest.raises(GraphError, match="more than max_states=2"):
        to_dot(explore(carry_feedback()), max_states=2)
    with pytest.raises(GraphError, match="did not store edges"):
        no_edges.successors(0)


def test_every_result_serialises_to_strict_json():
    from petrikit.analysis.bounds import state_space_bounds
    from petrikit.analysis.coverability import coverability
    from petrikit.analysis.deadlock import deadlocks
    from petrikit.analysis.directed import directed_witness
    from petrikit.analysis.invariants import invariant_analysis, p_semiflows
    from petrikit.analysis.queries import check_query, decide_reachable
    from petrikit.analysis.state_equation import max_linear, state_equation_feasible
    from petrikit.analysis.structural import (
        classify,
        is_conservative_lp,
        lp_place_bounds,
        structural_boundedness,
    )
    from petrikit.query import parse_predicate

    for net in (carry_feedback(), carry_no_feedback()):
        graph = explore(net, ExplorationLimits(max_states=200))
        target = parse_predicate("P1 >= 1", net)
        results = [
            state_space_bounds(graph), coverability(net), deadlocks(graph),
            directed_witness(net, target), invariant_analysis(net), p_semiflows(net),
            check_query(net, "EF P1 >= 1", graph), decide_reachable(net, target, graph),
            max_linear(net, net.marking({"P1": 1})),
            state_equation_feasible(net, [(net.marking({"P1": 1}), ">=", 1)]),
            classify(net), classify(net).ordinary, is_conservative_lp(net),
            lp_place_bounds(net), structural_boundedness(net), liveness(graph),
            verify_net(net),
        ]
        for result in results:
            data = result.to_dict()
            assert json.loads(json.dumps(data, allow_nan=False)) == data, type(result)
