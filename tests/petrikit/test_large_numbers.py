"""Weights and markings from 1 up to 10**30: overflow never becomes a verdict (issue 13 §1).

What each analysis does past the machine integers (docs/petrikit.md, "Large numbers"):
the net refuses weights and initial tokens above ``MAX_TOKENS`` (2**62); the explorer stops
with ``token_limit`` before a count passes int64; coverability, the semiflows and the
pumping-witness check compute in Python integers; the floating-point solvers (structural LP,
LP bounds, state equation) answer ``unknown`` past ``LP_MAX_MAGNITUDE``; ``net.fire`` raises
``TokenOverflowError``.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from petrikit.analysis.coverability import check_pumping_witness, coverability
from petrikit.analysis.invariants import invariant_analysis
from petrikit.analysis.reachability import ExplorationLimits, ExplorationStatus, explore
from petrikit.analysis.state_equation import (
    FeasibilityStatus,
    LinearBoundStatus,
    max_linear,
    state_equation_feasible,
)
from petrikit.analysis.structural import LPBoundsStatus, lp_place_bounds, structural_boundedness
from petrikit.errors import NetDefinitionError, PNMLError, TokenOverflowError
from petrikit.limits import LP_MAX_MAGNITUDE, MAX_TOKENS
from petrikit.net import NetBuilder, PetriNet
from petrikit.pnml import read_pnml
from petrikit.verdict import Verdict
from petrikit.verify import format_report, verify_net

INT64_MAX = 2**63 - 1
MAGNITUDES = [1, 2, 7, 10**6, 10**6 + 1, 2**31, 2**53 + 1, 2**59, 2**61, 2**62,
              2**62 + 1, 2**63, 10**19, 10**30]
FAST = ExplorationLimits(max_states=10_000, max_seconds=20)


def weighted_loop(w: int) -> PetriNet:
    """The issue's net: p holds 10, t moves 1 token of p into w of q and u back.

    11 reachable markings (10 - k, k w), P-invariant w p + q = 10 w, so bounded.
    """
    return (NetBuilder(f"loop{w}").place("p", tokens=10).place("q")
            .transition("t", inputs={"p": 1}, outputs={"q": w})
            .transition("u", inputs={"q": w}, outputs={"p": 1}).build())


def pump(w: int) -> PetriNet:
    """Unbounded: s needs one token of p, gives it back and adds w to q."""
    return (NetBuilder(f"pump{w}").place("p", tokens=1).place("q")
            .transition("s", inputs={"p": 1}, outputs={"p": 1, "q": w}).build())


def big_marking(m: int) -> PetriNet:
    """p starts with m tokens and t moves them one by one into q (m + 1 markings)."""
    return (NetBuilder(f"drain{m}").place("p", tokens=m).place("q")
            .transition("t", inputs={"p": 1}, outputs={"q": 1}).build())


def replay(net: PetriNet, word: tuple[str, ...], m: list[int]) -> list[int]:
    """Fire a word in Python integers, independently of petrikit's own replay."""
    for tid in word:
        t = net.transition_index(tid)
        assert all(int(a) <= b for a, b in zip(net.pre[:, t], m, strict=True)), tid
        m = [b + int(d) for b, d in zip(net.incidence[:, t], m, strict=True)]
    return m


def check_unbounded_claims(net: PetriNet, report_dict: dict) -> None:
    """Every place reported unbounded comes with a pumping sequence that replays."""
    if report_dict["bounded"] is False:
        assert report_dict["unbounded_places"]
    for place in report_dict["unbounded_places"]:
        w = report_dict["pumping"][place]
        m1 = replay(net, tuple(w["prefix"]), [int(v) for v in net.initial_marking])
        m2 = replay(net, tuple(w["pump"]), m1)
        i = net.place_index(place)
        assert w["pump"] and all(b >= a for a, b in zip(m1, m2, strict=True)) and m2[i] > m1[i]
        assert m1 == w["m1"] and m2 == w["m2"]


@pytest.mark.parametrize("w", MAGNITUDES)
def test_the_net_refuses_values_past_max_tokens_and_keeps_the_others(w: int) -> None:
    if w > MAX_TOKENS:
        with pytest.raises(NetDefinitionError, match=r"at most 4611686018427387904"):
            weighted_loop(w)
        with pytest.raises(NetDefinitionError, match=r"at most"):
            big_marking(w)
        with pytest.raises(NetDefinitionError, match=r"at most"):
            PetriNet(("p",), ("t",), np.array([[w]], dtype=object),
                     np.zeros((1, 1), dtype=int), np.zeros(1, dtype=int))
    else:
        assert int(weighted_loop(w).post[1, 0]) == w
        assert int(big_marking(w).initial_marking[0]) == w


@pytest.mark.parametrize("w", [2**62 + 1, 10**30])
def test_pnml_refuses_values_past_max_tokens(w: int, tmp_path) -> None:
    path = tmp_path / "big.pnml"
    path.write_text(
        '<pnml xmlns="http://www.pnml.org/version-2009/grammar/pnml"><net id="n" '
        'type="http://www.pnml.org/version-2009/grammar/ptnet"><page id="g">'
        f'<place id="p"><initialMarking><text>{w}</text></initialMarking></place>'
        '</page></net></pnml>')
    with pytest.raises(PNMLError, match="exceeds the limit"):
        read_pnml(path)


@pytest.mark.parametrize("w", [v for v in MAGNITUDES if v <= MAX_TOKENS])
def test_every_analysis_of_the_weighted_loop_is_exact_or_says_unknown(w: int) -> None:
    net = weighted_loop(w)
    graph = explore(net, FAST)
    # The explorer stores exact counts or stops before int64 overflows.
    if 10 * w <= INT64_MAX:
        assert graph.status is ExplorationStatus.COMPLETE and graph.n_states == 11
    else:
        assert graph.status is ExplorationStatus.TOKEN_LIMIT and graph.n_states < 11
    for p_tokens, q_tokens in graph.markings.tolist():
        assert w * p_tokens + q_tokens == 10 * w  # the invariant, in Python integers
    cover = coverability(net)
    assert cover.is_complete and cover.is_bounded is Verdict.TRUE
    assert cover.bounds == {"p": 10, "q": 10 * w}
    assert len(cover.coverability_set) == 11
    assert structural_boundedness(net).is_structurally_bounded is not Verdict.FALSE
    inv = invariant_analysis(net)
    assert inv.is_conservative is Verdict.TRUE
    # The state equation never claims a marking reachable that is not, nor the reverse.
    q_only = np.array([0, 1])
    over = state_equation_feasible(net, [(q_only, ">=", 10 * w + 1)])
    exact = state_equation_feasible(net, [(q_only, "==", w)])
    assert over.status is not FeasibilityStatus.FEASIBLE
    assert exact.status is not FeasibilityStatus.INFEASIBLE
    lp = lp_place_bounds(net)
    bound = max_linear(net, q_only)
    # The constant 10 w + 1 counts towards the solver's range as much as the weights.
    if 10 * w + 1 <= LP_MAX_MAGNITUDE:
        assert over.status is FeasibilityStatus.INFEASIBLE
    else:
        assert over.status is FeasibilityStatus.UNKNOWN and "LP_MAX_MAGNITUDE" in over.message
    if w <= LP_MAX_MAGNITUDE:
        assert exact.status is FeasibilityStatus.FEASIBLE
        assert lp.status is LPBoundsStatus.COMPLETE and lp.bounds["q"] == 10 * w
        assert bound.status is LinearBoundStatus.BOUNDED and bound.bound == 10 * w
    else:
        assert exact.status is FeasibilityStatus.UNKNOWN
        assert lp.status is LPBoundsStatus.OUT_OF_RANGE and not lp.bounds
        assert bound.status is LinearBoundStatus.UNKNOWN
    report = verify_net(net, limits=FAST)
    data = report.to_dict()
    assert data["bounded"] is True and data["unbounded_places"] == []
    assert data["bounds"] == {"p": 10, "q": 10 * w}
    assert data["safe"] is False
    assert data["deadlock"] is False  # from the graph, or the exact coverability tree
    json.dumps(data, allow_nan=False)
    assert "unbounded" not in format_report(report)


@pytest.mark.parametrize("w", [v for v in MAGNITUDES if v <= MAX_TOKENS])
def test_fire_raises_before_int64_overflows(w: int) -> None:
    net = weighted_loop(w)
    m = net.initial_marking
    for k in range(1, 11):
        if k * w > INT64_MAX:
            with pytest.raises(TokenOverflowError, match="int64"):
                net.fire(m, "t")
            return
        m = net.fire(m, "t")
        assert m.tolist() == [10 - k, k * w]


@pytest.mark.parametrize("w", [v for v in MAGNITUDES if v <= MAX_TOKENS])
def test_an_unbounded_verdict_comes_with_a_pumping_sequence_that_replays(w: int) -> None:
    net = pump(w)
    report = verify_net(net, limits=FAST)
    data = report.to_dict()
    assert data["bounded"] is False and data["unbounded_places"] == ["q"]
    check_unbounded_claims(net, data)
    assert check_pumping_witness(net, report.coverability.witnesses["q"])


@pytest.mark.parametrize("m", [v for v in MAGNITUDES if v <= MAX_TOKENS])
def test_a_huge_initial_marking_gives_exact_answers_or_unknown(m: int) -> None:
    net = big_marking(m)
    limits = ExplorationLimits(max_states=1_000, max_seconds=20)
    graph = explore(net, limits)
    assert graph.n_states == min(m + 1, 1_000)
    cover = coverability(net, max_nodes=2_000)
    assert cover.is_bounded is not Verdict.FALSE
    if cover.is_complete:
        assert cover.bounds == {"p": m, "q": m}
    data = verify_net(net, limits=limits).to_dict()
    assert data["bounded"] is True  # the structural LP, checked in integers
    assert data["bounds"]["q"] in (m, None)
    check_unbounded_claims(net, data)
    json.dumps(data, allow_nan=False)


@settings(max_examples=25, deadline=None)
@given(w=st.integers(1, 10**30), m=st.integers(0, 10**30))
def test_any_weight_and_marking_gives_a_sound_report_or_a_clean_refusal(w: int, m: int) -> None:
    try:
        net = (NetBuilder("n").place("p", tokens=m).place("q", tokens=1)
               .transition("t", inputs={"p": 1}, outputs={"q": w})
               .transition("u", inputs={"q": w}, outputs={"p": 1})
               .transition("s", inputs={"q": 1}, outputs={"q": 1, "p": w}).build())
    except NetDefinitionError as err:
        assert max(w, m) > MAX_TOKENS and "at most" in str(err)
        return
    data = verify_net(net, limits=ExplorationLimits(max_states=500, max_seconds=10)).to_dict()
    assert data["bounded"] is False  # s pumps p
    check_unbounded_claims(net, data)
    json.dumps(data, allow_nan=False)


@pytest.mark.parametrize("w", [1, 2**31, 2**61, 2**62])
def test_walks_never_record_a_wrapped_marking(w: int) -> None:
    from petrikit.analysis.directed import directed_witness
    from petrikit.analysis.simulation import random_walks
    from petrikit.formula import Comparison, IntConstant, TokenCount

    for net in (weighted_loop(w), pump(w)):
        sample = random_walks(net, 8, 40)
        assert int(sample.markings.min(initial=0)) >= 0
        for row in range(0, len(sample.markings), 7):
            expected = replay(net, sample.trace(row), [int(v) for v in net.initial_marking])
            assert sample.markings[row].tolist() == expected
        # A target only a wrapped count could reach: q below 0 is never "found".
        never = Comparison(TokenCount(("q",)), "<", IntConstant(0))
        assert not directed_witness(net, never, max_seconds=2.0).found


@pytest.mark.parametrize("w", [2**61, 2**62])
def test_mcc_answers_on_huge_weights_are_sound(w: int) -> None:
    from petrikit.mcc.examinations import answer_examinations

    limits = ExplorationLimits(max_states=1_000, max_seconds=20)
    loop = {a.key: a.value for a in answer_examinations(
        weighted_loop(w), ["ReachabilityDeadlock", "OneSafe", "Liveness", "QuasiLiveness"],
        None, limits)}
    assert loop["ReachabilityDeadlock"] is not True and loop["Liveness"] is not False
    assert loop["OneSafe"] is False and loop["QuasiLiveness"] is not False
    grow = {a.key: a.value for a in answer_examinations(
        pump(w), ["ReachabilityDeadlock", "OneSafe"], None, limits)}
    assert grow["ReachabilityDeadlock"] is not True and grow["OneSafe"] is False


@pytest.mark.parametrize("query", ["EF 99999999999999999999 * p >= 1",
                                   "EF 4611686018427387904 * 2 * p >= 1",
                                   "EF p >= 100000000000000000000000000000"])
def test_query_constants_past_max_tokens_are_refused(query: str) -> None:
    from petrikit.errors import QueryError
    from petrikit.query import parse_query

    with pytest.raises(QueryError, match=r"exceeds 4611686018427387904 \(2\*\*62\)"):
        parse_query(query, weighted_loop(1))


def test_a_query_at_max_tokens_is_decided() -> None:
    report = verify_net(weighted_loop(2**61), [f"EF q >= {MAX_TOKENS}"], FAST).to_dict()
    assert report["queries"][0]["verdict"] is True
