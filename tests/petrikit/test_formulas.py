"""MCC formulas: every examination file parses; evaluation against hand-made nets and the
oracle (on the models small enough for a test-local breadth-first search); DNF equivalence."""

from __future__ import annotations

import json
from collections import deque
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from petrikit.errors import FormulaTooLargeError, QueryError
from petrikit.formula import (
    AllGlobally,
    And,
    BoolConstant,
    Comparison,
    ExistsFinally,
    Fireable,
    IntConstant,
    Not,
    Or,
    PlaceBound,
    Scaled,
    Sum,
    TokenCount,
    check_names,
    compile_state_formula,
    evaluate,
    evaluate_int,
)
from petrikit.linear_dnf import LinearConstraint, evaluate_dnf, to_linear_dnf
from petrikit.mcc.formulas import parse_properties, read_examination, read_properties
from petrikit.net import NetBuilder, PetriNet
from petrikit.pnml import read_pnml
from tests.petrikit.strategies import marking_matrices, nets, state_formulas

MCC = Path(__file__).resolve().parents[2].parent / "shared" / "mcc"
if not MCC.is_dir():  # never skip: the oracle suite is the point
    pytest.fail(f"{MCC} is missing: tests need ../shared beside the repository", pytrace=False)
MODELS = sorted(p.name for p in MCC.iterdir() if (p / "model.pnml").is_file())
EXAMINATIONS = {
    "UpperBounds": "upper_bounds",
    "ReachabilityCardinality": "reachability_cardinality",
    "ReachabilityFireability": "reachability_fireability",
}
# Models whose reachability graph a plain test-local BFS covers in well under a second each.
SMALL_STATE_LIMIT = 25_000


def oracle(model: str) -> dict:
    return json.loads((MCC / model / "oracle.json").read_text())


def reachable_markings(net: PetriNet) -> np.ndarray:
    """All reachable markings by a plain BFS (test oracle independent of the explorer)."""
    pre, change = net.pre, net.incidence
    start = net.initial_marking.copy()
    seen = {start.tobytes()}
    found = [start]
    queue = deque([start])
    while queue:
        m = queue.popleft()
        for t in np.flatnonzero(np.all(pre <= m[:, None], axis=0)):
            nxt = m + change[:, t]
            key = nxt.tobytes()
            if key not in seen:
                seen.add(key)
                found.append(nxt)
                queue.append(nxt)
    return np.array(found, dtype=np.uint32)


# -- parsing ---------------------------------------------------------------------------
@pytest.mark.parametrize("model", MODELS)
def test_every_examination_file_parses_with_the_oracle_ids(model):
    net = read_pnml(MCC / model / "model.pnml")
    answers = oracle(model)
    for examination, key in EXAMINATIONS.items():
        properties = read_examination(MCC / model, examination)
        assert [p.id for p in properties] == list(answers[key])
        for prop in properties:
            check_names(prop.formula, net)
            if examination == "UpperBounds":
                assert prop.kind == "UB" and prop.bound_places and prop.state_formula is None
            else:
                assert prop.kind in ("EF", "AG") and prop.bound_places is None


def _xml(formula: str) -> str:
    return (
        '<?xml version="1.0"?>\n<property-set xmlns="http://mcc.lip6.fr/"><property>'
        f"<id>m-00</id><description>d</description><formula>{formula}</formula>"
        "</property></property-set>"
    )


def test_parse_every_construct_into_the_ast():
    text = _xml(
        "<all-paths><globally><disjunction><negation><true/></negation><false/>"
        "<conjunction><is-fireable><transition>t</transition><transition>u</transition>"
        "</is-fireable><integer-le><tokens-count><place>p</place><place>q</place>"
        "</tokens-count><integer-constant>3</integer-constant></integer-le></conjunction>"
        "</disjunction></globally></all-paths>"
    )
    (prop,) = parse_properties(text)
    assert prop.id == "m-00" and prop.description == "d" and prop.kind == "AG"
    assert prop.formula == AllGlobally(Or((
        Not(BoolConstant(True)),
        BoolConstant(False),
        And((Fireable(("t", "u")),
             Comparison(TokenCount(("p", "q")), "<=", IntConstant(3)))),
    )))
    (bound,) = parse_properties(_xml("<place-bound><place>a</place><place>b</place>"
                                     "</place-bound>"))
    assert bound.formula == PlaceBound(("a", "b")) and bound.bound_places == ("a", "b")


@pytest.mark.parametrize(("formula", "message"), [
    ("<exists-path><globally><true/></globally></exists-path>",
     "<input>:2: property 'm-00': <exists-path><globally> is not a reachability formula; "
     "only EF (exists-path/finally) and AG (all-paths/globally) are supported"),
    ("<exists-path><finally><deadlock/></finally></exists-path>",
     "<input>:2: property 'm-00': unsupported state formula <deadlock>"),
    ("<all-paths><globally><integer-le><integer-sum/><integer-constant>1"
     "</integer-constant></integer-le></globally></all-paths>",
     "<input>:2: property 'm-00': unsupported integer expression <integer-sum>"),
    ("<all-paths><globally><integer-le><integer-constant>x</integer-constant>"
     "<integer-constant>1</integer-constant></integer-le></globally></all-paths>",
     "<input>:2: property 'm-00': integer-constant 'x' is not an integer"),
    ("<all-paths><globally><negation><true/><false/></negation></globally></all-paths>",
     "<input>:2: property 'm-00': <negation> takes 1 operand(s), found 2"),
    ("<all-paths><globally><is-fireable/></globally></all-paths>",
     "<input>:2: property 'm-00': <is-fireable> names no transition"),
    ("<finally><true/></finally>",
     "<input>:2: property 'm-00': unsupported formula <finally>; expected <exists-path>, "
     "<all-paths> or <place-bound>"),
])
def test_unsupported_constructs_give_a_clear_error(formula, message):
    with pytest.raises(QueryError) as info:
        parse_properties(_xml(formula))
    assert str(info.value) == message


def test_entity_attacks_and_malformed_formula_files_are_refused():
    bomb = ('<?xml version="1.0"?><!DOCTYPE p [<!ENTITY a "aaaa"><!ENTITY b "&a;&a;&a;">]>'
            "<property-set>&b;</property-set>")
    with pytest.raises(QueryError, match=r"x.xml:1: XML entity declarations and external "
                                         r"entities are refused"):
        parse_properties(bomb, "x.xml")
    xxe = ('<?xml version="1.0"?><!DOCTYPE p [<!ENTITY e SYSTEM "file:///etc/passwd">]>'
           "<property-set>&e;</property-set>")
    with pytest.raises(QueryError, match=r"refused"):
        parse_properties(xxe, "x.xml")
    with pytest.raises(QueryError, match=r"x.xml:1: malformed XML"):
        parse_properties("<property-set><property></property-set>", "x.xml")


def test_unknown_examination_and_missing_file(tmp_path):
    with pytest.raises(QueryError) as info:
        read_examination(tmp_path, "Liveness")
    assert str(info.value) == (
        "examination 'Liveness' has no formula file; expected one of UpperBounds, "
        "ReachabilityCardinality, ReachabilityFireability")
    with pytest.raises(QueryError, match=r"UpperBounds.xml: cannot read the file"):
        read_examination(tmp_path, "UpperBounds")


def test_unknown_names_are_query_errors():
    net = NetBuilder("n").place("p").transition("t", inputs={"p": 1}).build()
    with pytest.raises(QueryError, match=r"unknown place 'zz' in net 'n'"):
        evaluate(Comparison(TokenCount(("zz",)), "<=", IntConstant(1)), net, np.zeros((1, 1)))
    with pytest.raises(QueryError, match=r"unknown transition 'u' in net 'n'"):
        check_names(ExistsFinally(Fireable(("u",))), net)
    with pytest.raises(QueryError, match=r"unknown place 'q'"):
        check_names(PlaceBound(("p", "q")), net)


# -- evaluation on hand-made nets ------------------------------------------------------
@pytest.fixture
def small_net() -> PetriNet:
    # t needs 2 tokens in p; u needs 1 in p and 1 in q; v has no input place.
    return (NetBuilder("small").place("p").place("q").place("r")
            .transition("t", inputs={"p": 2}, outputs={"r": 1})
            .transition("u", inputs={"p": 1, "q": 1})
            .transition("v", outputs={"q": 1}).build())


MARKINGS = np.array([[0, 0, 0], [1, 0, 5], [2, 0, 1], [1, 1, 0], [3, 2, 7]], dtype=np.uint8)


def test_fireability_follows_the_input_arcs(small_net):
    assert evaluate(Fireable(("t",)), small_net, MARKINGS).tolist() == [
        False, False, True, False, True]
    assert evaluate(Fireable(("u",)), small_net, MARKINGS).tolist() == [
        False, False, False, True, True]
    assert evaluate(Fireable(("t", "u")), small_net, MARKINGS).tolist() == [
        False, False, True, True, True]
    assert evaluate(Fireable(("v",)), small_net, MARKINGS).all()


def test_token_counts_and_comparisons(small_net):
    pq = TokenCount(("p", "q"))
    assert evaluate_int(pq, small_net, MARKINGS).tolist() == [0, 1, 2, 2, 5]
    assert evaluate_int(PlaceBound(("r", "p")), small_net, MARKINGS).tolist() == [0, 6, 3, 1, 10]
    expr = Sum((TokenCount(("p",)), Scaled(2, TokenCount(("q",))), IntConstant(-1)))
    assert evaluate_int(expr, small_net, MARKINGS).tolist() == [-1, 0, 1, 2, 6]
    assert evaluate_int(IntConstant(4), small_net, MARKINGS).tolist() == [4] * 5
    r = TokenCount(("r",))
    expected = {
        # r = [0, 5, 1, 0, 7] against p + q = [0, 1, 2, 2, 5]
        "<=": [True, False, True, True, False], "<": [False, False, True, True, False],
        ">=": [True, True, False, False, True], ">": [False, True, False, False, True],
        "=": [True, False, False, False, False], "!=": [False, True, True, True, True],
    }
    for op, truth in expected.items():
        # r op (p + q - 2 + 2): compares r with p + q
        right = Sum((pq, IntConstant(-2), IntConstant(2)))
        assert evaluate(Comparison(r, op, right), small_net, MARKINGS).tolist() == truth, op


def test_boolean_connectives(small_net):
    a, b = Fireable(("t",)), Comparison(TokenCount(("r",)), "<=", IntConstant(1))
    fa, fb = evaluate(a, small_net, MARKINGS), evaluate(b, small_net, MARKINGS)
    assert (evaluate(And((a, b)), small_net, MARKINGS) == (fa & fb)).all()
    assert (evaluate(Or((a, b)), small_net, MARKINGS) == (fa | fb)).all()
    assert (evaluate(Not(a), small_net, MARKINGS) == ~fa).all()
    assert evaluate(And(()), small_net, MARKINGS).all()
    assert not evaluate(Or(()), small_net, MARKINGS).any()
    assert evaluate(BoolConstant(False), small_net, MARKINGS).tolist() == [False] * 5


def test_uint64_markings_and_a_single_marking(small_net):
    formula = Comparison(TokenCount(("p",)), ">=", IntConstant(2))
    big = MARKINGS.astype(np.uint64)
    assert evaluate(formula, small_net, big).tolist() == [False, False, True, False, True]
    assert evaluate(formula, small_net, np.array([2, 0, 0])).tolist() == [True]
    with pytest.raises(ValueError, match=r"expected \(n_states, 3\)"):
        evaluate(formula, small_net, np.zeros((2, 4), dtype=np.uint8))


# -- against the oracle ----------------------------------------------------------------
SMALL_MODELS = [m for m in MODELS if oracle(m)["state_space"]["states"] <= SMALL_STATE_LIMIT]


@pytest.mark.parametrize("model", SMALL_MODELS)
def test_formula_verdicts_match_the_oracle_on_the_full_state_space(model):
    net = read_pnml(MCC / model / "model.pnml")
    answers = oracle(model)
    states = reachable_markings(net)
    assert len(states) == answers["state_space"]["states"]
    for prop in read_properties(MCC / model / "UpperBounds.xml"):
        assert int(evaluate_int(prop.formula, net, states).max()) == (
            answers["upper_bounds"][prop.id]), prop.id
    for examination in ("ReachabilityCardinality", "ReachabilityFireability"):
        expected = answers[EXAMINATIONS[examination]]
        for prop in read_properties(MCC / model / f"{examination}.xml"):
            truth = evaluate(prop.state_formula, net, states)
            verdict = bool(truth.any()) if prop.kind == "EF" else bool(truth.all())
            assert verdict == expected[prop.id], prop.id
            target = prop.state_formula if prop.kind == "EF" else Not(prop.state_formula)
            try:
                dnf = to_linear_dnf(target, net)
            except FormulaTooLargeError:
                continue
            assert (evaluate_dnf(dnf, states) == evaluate(target, net, states)).all()


def test_most_mcc_formulas_have_a_bounded_dnf():
    """The DNF cap gives up only on the few formulas that blow up."""
    total = with_dnf = 0
    for model in MODELS:
        net = read_pnml(MCC / model / "model.pnml")
        for examination in ("ReachabilityCardinality", "ReachabilityFireability"):
            for prop in read_properties(MCC / model / f"{examination}.xml"):
                total += 1
                # what the state equation refutes: EF phi, or EF not phi for AG phi
                target = prop.state_formula if prop.kind == "EF" else Not(prop.state_formula)
                try:
                    to_linear_dnf(target, net, max_disjuncts=256)
                except FormulaTooLargeError:
                    continue
                with_dnf += 1
    assert total == 26 * 32
    assert with_dnf >= 0.85 * total


# -- DNF -------------------------------------------------------------------------------
def test_dnf_of_fireability_and_its_negation(small_net):
    dnf = to_linear_dnf(Fireable(("t", "u")), small_net)
    as_tuples = {tuple((c.coefficients, c.comparison, c.constant) for c in conj)
                 for conj in dnf}
    assert as_tuples == {
        (((1, 0, 0), ">=", 2),),
        (((1, 0, 0), ">=", 1), ((0, 1, 0), ">=", 1)),
    }
    negated = to_linear_dnf(Not(Fireable(("t", "u"))), small_net)
    assert (evaluate_dnf(negated, MARKINGS) == ~evaluate(Fireable(("t", "u")), small_net,
                                                         MARKINGS)).all()
    # v has no input place: always fireable, its negation is false.
    assert to_linear_dnf(Fireable(("v",)), small_net) == ((),)
    assert to_linear_dnf(Not(Fireable(("v",))), small_net) == ()


def test_dnf_folds_constants_and_splits_not_equal(small_net):
    assert to_linear_dnf(BoolConstant(True), small_net) == ((),)
    assert to_linear_dnf(Comparison(IntConstant(1), "<=", IntConstant(0)), small_net) == ()
    dnf = to_linear_dnf(Comparison(TokenCount(("p",)), "!=", IntConstant(2)), small_net)
    assert [(c.comparison, c.constant) for (c,) in dnf] == [("<=", 1), (">=", 3)]
    strict = to_linear_dnf(Not(Comparison(TokenCount(("p",)), "<", TokenCount(("q",)))),
                           small_net)
    assert strict == ((LinearConstraint((1, -1, 0), ">=", 0),),)


def test_dnf_gives_up_beyond_the_cap(small_net):
    atoms = [Or((Comparison(TokenCount(("p",)), "=", IntConstant(k)),
                 Comparison(TokenCount(("q",)), "=", IntConstant(k)))) for k in range(10)]
    with pytest.raises(FormulaTooLargeError, match="exceeds 64 disjuncts") as caught:
        to_linear_dnf(And(tuple(atoms)), small_net, max_disjuncts=64)
    assert caught.value.max_disjuncts == 64
    assert len(to_linear_dnf(And(tuple(atoms[:5])), small_net, max_disjuncts=64)) <= 64


@given(st.data())
def test_dnf_is_equivalent_on_random_markings(data):
    net = data.draw(nets(max_places=4, max_transitions=3))
    formula = data.draw(state_formulas(net.place_ids, net.transition_ids))
    markings = data.draw(marking_matrices(net, max_states=30))
    dnf = to_linear_dnf(formula, net, max_disjuncts=512)  # small formulas: under the cap
    expected = compile_state_formula(formula, net)(markings)
    assert (evaluate_dnf(dnf, markings) == expected).all()
    try:
        negated = to_linear_dnf(Not(formula), net, max_disjuncts=4096)
    except FormulaTooLargeError:
        return
    assert (evaluate_dnf(negated, markings) == ~expected).all()
