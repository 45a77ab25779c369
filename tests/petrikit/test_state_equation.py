"""The state equation M = M0 + C x as a MILP: refutation of marking sets and upper bounds."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from petrikit.analysis.coverability import coverability
from petrikit.analysis.state_equation import (
    COMPARISONS,
    MarkingConstraint,
    max_linear,
    state_equation_feasible,
)
from petrikit.errors import NetDefinitionError
from petrikit.models import carry_feedback, carry_no_feedback, carry_printed
from petrikit.net import NetBuilder, PetriNet
from tests.petrikit.strategies import brute_force_reachable, matrix_nets

SHARED = Path(__file__).resolve().parents[2].parent / "shared"


# -- helpers written for these tests ----------------------------------------------------


def satisfies(marking, constraint: MarkingConstraint) -> bool:
    value = int(np.dot(constraint.coefficients, marking))
    k = constraint.constant
    return {"<=": value <= k, ">=": value >= k, "==": value == k, "<": value < k,
            ">": value > k, "!=": value != k}[constraint.comparison]


def weights(net: PetriNet, **places: int) -> np.ndarray:
    a = np.zeros(net.n_places, dtype=np.int64)
    for p, w in places.items():
        a[net.place_index(p)] = w
    return a


# -- the carry-task nets ----------------------------------------------------------------
def test_carry_feedback_p0_p1_invariant_refutes():
    net = carry_feedback()
    a = weights(net, P0=1, P1=1)
    assert state_equation_feasible(net, [(a, ">=", 2)]).status == "infeasible"
    assert state_equation_feasible(net, [(a, "!=", 1)]).status == "infeasible"
    assert state_equation_feasible(net, [(a, "!=", 1)]).subproblems == 2
    r = state_equation_feasible(net, [(a, "==", 1), (weights(net, P6=1), ">", 0)])
    assert r.status == "feasible"
    assert (r.firing_counts >= 0).all()
    assert np.array_equal(r.marking, net.initial_marking + net.incidence @ r.firing_counts)
    assert r.marking[net.place_index("P6")] >= 1


def test_carry_printed_queries():
    net = carry_printed()
    # Both arms at the handover with arm 2 not idle is possible; two workpieces are not.
    r = state_equation_feasible(net, [(weights(net, P6=1), ">=", 1), (weights(net, P2=1),
                                                                      "==", 0)])
    assert r.status == "feasible"
    assert state_equation_feasible(net, [(weights(net, P4=1, P5=1), ">", 1)]).status == \
        "infeasible"
    assert max_linear(net, weights(net, P1=1)).bound == 1


def test_carry_no_feedback_is_unbounded_for_the_state_equation():
    net = carry_no_feedback()
    r = max_linear(net, weights(net, P1=1))
    assert r.status == "unbounded" and r.bound is None
    assert max_linear(net, weights(net, P9=1)).bound == 1
    # A negative weight bounds -P1 by 0.
    assert max_linear(net, weights(net, P1=-1)).bound == 0


# -- hand-made nets with known answers --------------------------------------------------
def test_feasible_is_not_reachable():
    # t needs a token in g (never marked) and adds one to c: the state equation ignores the
    # self-loop guard, so c >= 1 is feasible although unreachable.
    net = (NetBuilder("guard").place("g").place("c")
           .transition("t", {"g": 1}, {"g": 1, "c": 1}).build())
    r = state_equation_feasible(net, [(weights(net, c=1), ">=", 1)])
    assert r.status == "feasible" and r.firing_counts.tolist() == [1]
    assert brute_force_reachable(net)[0] == {(0, 0)}


def test_integer_bound_is_tighter_than_lp():
    # u: 2a -> 2b with a = 3: the LP allows x = 1.5 (b = 3), the integers only b = 2.
    net = (NetBuilder("half").place("a", 3).place("b")
           .transition("u", {"a": 2}, {"b": 2}).build())
    a = weights(net, b=1)
    assert max_linear(net, a, integer=False).bound == 3
    r = max_linear(net, a, integer=True)
    assert r.status == "bounded" and r.bound == 2 and r.is_optimal
    assert max(m[1] for m in brute_force_reachable(net)[0]) == 2
    # Integer solutions of the state equation: b can be 0 or 2, never 1 or 3.
    assert state_equation_feasible(net, [(a, "==", 1)]).status == "infeasible"
    assert state_equation_feasible(net, [(a, "<", 3), (a, ">", 1)]).status == "feasible"


def test_constraints_without_transitions_or_dependence():
    net = NetBuilder("still").place("p", 2).build()
    a = np.array([1])
    assert state_equation_feasible(net, [(a, "==", 2)]).status == "feasible"
    assert state_equation_feasible(net, [(a, "<", 2)]).status == "infeasible"
    assert max_linear(net, a).bound == 2
    assert state_equation_feasible(net, []).status == "feasible"


def test_bad_constraints_are_refused():
    net = carry_feedback()
    with pytest.raises(NetDefinitionError, match="3 coefficients; the net has 10 places"):
        state_equation_feasible(net, [(np.array([1, 0, 0]), "<=", 1)])
    with pytest.raises(NetDefinitionError, match="comparison '=<' is not one of"):
        state_equation_feasible(net, [(weights(net, P0=1), "=<", 1)])
    with pytest.raises(NetDefinitionError, match="must be integers"):
        MarkingConstraint(np.full(10, 0.5), "<=", 1)
    with pytest.raises(NetDefinitionError, match="constant 1.5 must be an integer"):
        MarkingConstraint(np.zeros(10, dtype=int), "<=", 1.5)
    with pytest.raises(NetDefinitionError, match="7 '!=' constraints need 128 subproblems"):
        state_equation_feasible(net, [(weights(net, P0=1), "!=", k) for k in range(7)])
    with pytest.raises(NetDefinitionError, match="time_limit is 0"):
        state_equation_feasible(net, [], time_limit=0)
    with pytest.raises(NetDefinitionError, match="coefficients have shape"):
        max_linear(net, [1, 2])


# -- properties on random nets ----------------------------------------------------------
@given(matrix_nets(), st.data())
def test_state_equation_is_a_sound_over_approximation(net, data):
    coef = np.array(data.draw(st.lists(st.integers(-1, 2), min_size=net.n_places,
                                       max_size=net.n_places)))
    constraint = MarkingConstraint(coef, data.draw(st.sampled_from(COMPARISONS)),
                                   data.draw(st.integers(0, 4)))
    reach, _ = brute_force_reachable(net)
    r = state_equation_feasible(net, [constraint])
    hit = any(satisfies(m, constraint) for m in reach)
    if r.status == "infeasible":
        assert not hit, "an infeasible state equation must not have a reachable solution"
    if hit:
        assert r.status == "feasible"
    if r.status == "feasible":
        assert satisfies(r.marking, constraint) and (r.marking >= 0).all()
    bound = max_linear(net, coef)
    lp_bound = max_linear(net, coef, integer=False)
    true_max = max(int(coef @ np.array(m)) for m in reach)
    assert bound.status in ("bounded", "unbounded")
    if bound.status == "bounded":
        assert true_max <= bound.bound <= lp_bound.bound
    else:
        assert lp_bound.status == "unbounded"
    cov = coverability(net, max_nodes=5_000)
    if any(coef[net.place_index(p)] > 0 for p in cov.unbounded_places) and (coef >= 0).all():
        assert bound.status == "unbounded"


# -- MCC nets: UpperBounds soundness against the contest oracle --------------------------
def mcc_models() -> list[str]:
    root = SHARED / "mcc"
    return sorted(d.name for d in root.iterdir() if (d / "UpperBounds.xml").exists()) \
        if root.exists() else ["<../shared/mcc missing>"]


@pytest.mark.slow
@pytest.mark.parametrize("model", mcc_models())
def test_upper_bounds_are_sound_on_mcc_nets(model):
    import defusedxml.ElementTree as ElementTree

    from petrikit.pnml import read_pnml

    folder = SHARED / "mcc" / model
    if not (folder / "model.pnml").exists():
        pytest.fail(f"{folder} is missing: the MCC models must be in ../shared/mcc",
                    pytrace=False)
    oracle = json.loads((folder / "oracle.json").read_text())
    net = read_pnml(folder / "model.pnml")
    ns = "{http://mcc.lip6.fr/}"
    checked = 0
    for prop in ElementTree.parse(folder / "UpperBounds.xml").getroot().iter(ns + "property"):
        formula_id = prop.find(ns + "id").text
        if formula_id not in oracle["upper_bounds"]:
            continue
        a = np.zeros(net.n_places, dtype=np.int64)
        for place in prop.iter(ns + "place"):
            a[net.place_index(place.text)] += 1
        r = max_linear(net, a, time_limit=20)
        # Every bounded answer must be at least the true bound (and is exact in most cases).
        assert r.status in ("bounded", "unbounded"), (formula_id, r.message)
        if r.status == "bounded":
            assert r.bound >= oracle["upper_bounds"][formula_id], formula_id
        checked += 1
    assert checked > 0
    total = max_linear(net, np.ones(net.n_places, dtype=np.int64), time_limit=20)
    if total.status == "bounded":
        assert total.bound >= oracle["state_space"]["max_token_per_marking"]


@pytest.mark.slow
def test_solver_time_limit_gives_unknown():
    from petrikit.pnml import read_pnml

    path = SHARED / "mcc" / "Railroad-PT-010" / "model.pnml"
    if not path.exists():
        pytest.fail(f"{path} is missing: the MCC models must be in ../shared/mcc", pytrace=False)
    net = read_pnml(path)
    a = np.zeros(net.n_places, dtype=np.int64)
    a[:5] = 1
    assert state_equation_feasible(net, [(a, "==", 3)], time_limit=1e-6).status == "unknown"
    assert max_linear(net, np.ones(net.n_places, dtype=np.int64),
                      time_limit=1e-6).status == "unknown"
    assert state_equation_feasible(net, [(a, "==", 3)]).status == "feasible"
