"""The query language: grammar, shared AST, evaluation on the carry nets, exact errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from petrikit.errors import QueryError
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
    Scaled,
    Sum,
    TokenCount,
    evaluate,
)
from petrikit.linear_dnf import evaluate_dnf, to_linear_dnf
from petrikit.mcc.formulas import read_properties
from petrikit.models import carry_feedback
from petrikit.net import NetBuilder
from petrikit.pnml import read_pnml
from petrikit.query import format_predicate, format_query, parse_predicate, parse_query
from tests.petrikit.strategies import marking_matrices, nets, state_formulas

MCC = Path(__file__).resolve().parents[2].parent / "shared" / "mcc"
if not MCC.is_dir():
    pytest.fail(f"{MCC} is missing: tests need ../shared beside the repository", pytrace=False)


def tc(*places: str) -> TokenCount:
    return TokenCount(places)


@pytest.mark.parametrize(("text", "expected"), [
    ("EF P1 <= 1", ExistsFinally(Comparison(tc("P1"), "<=", IntConstant(1)))),
    ("AG P6 >= 1 and P2 = 0", AllGlobally(And((
        Comparison(tc("P6"), ">=", IntConstant(1)), Comparison(tc("P2"), "=", IntConstant(0)))))),
    ("EF P1 + 2*P3 < 4", ExistsFinally(Comparison(
        Sum((tc("P1"), Scaled(2, tc("P3")))), "<", IntConstant(4)))),
    ("AG P1 != P2", AllGlobally(Comparison(tc("P1"), "!=", tc("P2")))),
    ("EF fireable(t3)", ExistsFinally(Fireable(("t3",)))),
    ("EF fireable(t3, t4) || !(P1 == 2) && true", ExistsFinally(Or((
        Fireable(("t3", "t4")),
        And((Not(Comparison(tc("P1"), "=", IntConstant(2))), BoolConstant(True))))))),
    ("AG NOT (P1 > 0 OR P2 >= 3) AND False", AllGlobally(And((
        Not(Or((Comparison(tc("P1"), ">", IntConstant(0)),
                Comparison(tc("P2"), ">=", IntConstant(3))))),
        BoolConstant(False))))),
    ("EF (P1 + P2) * 3 - P4 >= -2", ExistsFinally(Comparison(
        Sum((Scaled(3, Sum((tc("P1"), tc("P2")))), Scaled(-1, tc("P4")))), ">=",
        IntConstant(-2)))),
    ('EF "and" + "x-y" = 2*3', ExistsFinally(Comparison(
        Sum((tc("and"), tc("x-y"))), "=", IntConstant(6)))),
    ("EF not not P1 <= P2*2", ExistsFinally(Not(Not(Comparison(
        tc("P1"), "<=", Scaled(2, tc("P2"))))))),
])
def test_grammar_builds_the_shared_ast(text, expected):
    assert parse_query(text) == expected


def test_and_binds_tighter_than_or_and_parentheses_regroup():
    a, b, c = (Comparison(tc(p), "<=", IntConstant(0)) for p in ("a", "b", "c"))
    assert parse_predicate("a <= 0 or b <= 0 and c <= 0") == Or((a, And((b, c))))
    assert parse_predicate("(a <= 0 or b <= 0) and c <= 0") == And((Or((a, b)), c))


@pytest.mark.parametrize(("text", "message"), [
    ("EF P1 <= ", "query 'EF P1 <= ': column 10: expected a number, a place id or '(' but "
                  "found end of input"),
    ("XX P1 <= 1", "query 'XX P1 <= 1': column 1: expected 'EF' or 'AG' but found 'XX'"),
    ("EF P1 < 2 < 3", "query 'EF P1 < 2 < 3': column 11: expected 'and', 'or' or end of "
                      "input but found '<'"),
    ("EF P1 * P2 <= 1", "query 'EF P1 * P2 <= 1': column 9: a product of two place "
                        "expressions is not linear (the term starting at column 4)"),
    ("EF (P1 <= 1", "query 'EF (P1 <= 1': column 12: expected ')' but found end of input"),
    ("EF P1 @ 1", "query 'EF P1 @ 1': column 7: unexpected character '@'"),
    ("EF P1", "query 'EF P1': column 6: expected a comparison (<=, <, >=, >, =, !=) but "
              "found end of input"),
    ("AG fireable()", "query 'AG fireable()': column 13: expected a transition id but found "
                      "')'"),
    ("EF P1 <= 1 and", "query 'EF P1 <= 1 and': column 15: expected a number, a place id or "
                       "'(' but found end of input"),
    ('EF "" <= 1', "query 'EF \"\" <= 1': column 4: empty quoted name"),
])
def test_syntax_errors_name_the_column_and_the_token(text, message):
    with pytest.raises(QueryError) as info:
        parse_query(text)
    assert str(info.value) == message


def test_unknown_places_and_transitions_are_named():
    net = carry_feedback()
    with pytest.raises(QueryError) as info:
        parse_query("EF P1 + Pz <= 1", net)
    assert str(info.value) == (
        "query 'EF P1 + Pz <= 1': column 9: unknown place 'Pz' in net 'carry-feedback'")
    with pytest.raises(QueryError) as info:
        parse_query("AG fireable(t1, tq)", net)
    assert str(info.value) == (
        "query 'AG fireable(t1, tq)': column 17: unknown transition 'tq' in net "
        "'carry-feedback'")


def test_queries_evaluate_like_hand_written_truth_tables():
    net = (NetBuilder("q").place("P1").place("P2").place("P3")
           .transition("t", inputs={"P1": 2}, outputs={"P3": 1}).build())
    markings = np.array([[0, 0, 0], [2, 0, 1], [1, 3, 0], [4, 1, 2]], dtype=np.uint16)
    cases = {
        "P1 <= 1": [True, False, True, False],
        "P1 + 2*P3 < 4": [True, False, True, False],
        "P2 >= 1 and P3 = 0": [False, False, True, False],
        "fireable(t) or P2 != 3": [True, True, False, True],
        "not (P1 >= 2) and -P2 + 3 > P3": [True, False, False, False],
    }
    for text, truth in cases.items():
        formula = parse_predicate(text, net)
        assert evaluate(formula, net, markings).tolist() == truth, text
        assert evaluate_dnf(to_linear_dnf(formula, net), markings).tolist() == truth, text


def test_format_round_trips_the_mcc_formulas_of_a_model():
    model = MCC / "CircularTrains-PT-012"
    net = read_pnml(model / "model.pnml")
    rng = np.random.default_rng(7)
    markings = rng.integers(0, 3, size=(200, net.n_places), dtype=np.uint8)
    for examination in ("ReachabilityCardinality", "ReachabilityFireability"):
        for prop in read_properties(model / f"{examination}.xml"):
            text = format_query(prop.formula)
            again = parse_query(text, net)
            assert type(again) is type(prop.formula)
            assert (evaluate(again.formula, net, markings)
                    == evaluate(prop.state_formula, net, markings)).all(), text


@given(st.data())
def test_format_then_parse_is_equivalent_on_random_formulas(data):
    net = data.draw(nets(max_places=4, max_transitions=3))
    formula = data.draw(state_formulas(net.place_ids, net.transition_ids, max_counted=2,
                                       constants=(-3, 5), max_fireable=2, min_junction=2,
                                       max_leaves=8))
    markings = data.draw(marking_matrices(net))
    again = parse_predicate(format_predicate(formula), net)
    assert (evaluate(again, net, markings) == evaluate(formula, net, markings)).all()
