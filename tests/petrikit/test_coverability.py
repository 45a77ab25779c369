"""Karp-Miller coverability: boundedness, exact bounds and pumping witnesses."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given

from petrikit.analysis.coverability import (
    PumpingWitness,
    check_pumping_witness,
    coverability,
)
from petrikit.errors import LimitError
from petrikit.models import carry_feedback, carry_no_feedback, carry_printed
from petrikit.net import NetBuilder, PetriNet
from petrikit.verdict import Verdict
from tests.petrikit.strategies import brute_force_reachable, matrix_nets

# -- helpers written for these tests ----------------------------------------------------


def fire_ids(net: PetriNet, sequence, marking=None) -> np.ndarray:
    m = net.initial_marking.copy() if marking is None else np.array(marking)
    for t_id in sequence:
        t = net.transition_ids.index(t_id)
        assert np.all(net.pre[:, t] <= m), f"{t_id} not enabled in {m.tolist()}"
        m = m - net.pre[:, t] + net.post[:, t]
    return m


def assert_witness_pumps(net: PetriNet, w: PumpingWitness, rounds: int = 4) -> None:
    """Fire prefix then the pump several times; the place must grow every round."""
    p = net.place_ids.index(w.place)
    m1 = fire_ids(net, w.prefix)
    assert tuple(m1.tolist()) == w.m1
    m = m1
    for _ in range(rounds):
        nxt = fire_ids(net, w.pump, m)
        assert np.all(nxt >= m) and nxt[p] > m[p]
        m = nxt
    assert tuple(fire_ids(net, w.pump, m1).tolist()) == w.m2
    assert check_pumping_witness(net, w)


# -- the carry-task nets ----------------------------------------------------------------
def test_carry_printed_is_bounded_and_safe():
    net = carry_printed()
    r = coverability(net)
    reach, done = brute_force_reachable(net)
    assert done and r.status == "complete" and r.is_bounded is Verdict.TRUE
    assert r.unbounded_places == () and r.witnesses == {}
    assert r.bounds == {p: max(m[i] for m in reach) for i, p in enumerate(net.place_ids)}
    assert r.is_k_bounded(1) is Verdict.TRUE


def test_carry_no_feedback_p1_unbounded_with_pump_t0():
    net = carry_no_feedback()
    r = coverability(net)
    assert r.status == "complete" and r.is_bounded is Verdict.FALSE
    assert r.unbounded_places == ("P1",)
    assert r.bounds["P1"] == math.inf
    assert all(r.bounds[p] == 1 for p in net.place_ids if p != "P1")
    w = r.witnesses["P1"]
    assert w.pump == ("t0",)
    assert_witness_pumps(net, w)
    assert r.is_k_bounded(1) is Verdict.FALSE


def test_carry_feedback_is_one_safe():
    net = carry_feedback()
    r = coverability(net)
    reach, done = brute_force_reachable(net)
    assert done and r.is_bounded is Verdict.TRUE and r.is_k_bounded(1) is Verdict.TRUE
    assert set(r.coverability_set) == reach


# -- hand-made nets with known answers --------------------------------------------------
def test_place_unbounded_only_through_another_pump():
    # t0 fills q from nothing; t1 moves q -> p. p grows only after q has been pumped.
    net = (NetBuilder("chain").place("q").place("p")
           .transition("t0", outputs={"q": 1})
           .transition("t1", inputs={"q": 1}, outputs={"p": 1}).build())
    r = coverability(net)
    assert r.unbounded_places == ("q", "p") and r.missing_witnesses == ()
    for w in r.witnesses.values():
        assert_witness_pumps(net, w)


def test_weighted_pump_and_weighted_dead_net():
    grow = (NetBuilder("grow").place("p", tokens=2)
            .transition("t", inputs={"p": 2}, outputs={"p": 3}).build())
    r = coverability(grow)
    assert r.unbounded_places == ("p",)
    assert_witness_pumps(grow, r.witnesses["p"])
    stuck = (NetBuilder("stuck").place("p", tokens=1)
             .transition("t", inputs={"p": 2}, outputs={"p": 3}).build())
    r = coverability(stuck)
    assert r.is_bounded is Verdict.TRUE and r.bounds == {"p": 1} and r.n_nodes == 1


def test_draining_pump_needs_repeated_inner_pump():
    # q is pumped by t0 (+1 per round) but t1 takes 2 from q for each token of r, and t2
    # needs r to add to s: every witness for s must repeat t0 more often than t1.
    net = (NetBuilder("drain").place("q").place("r").place("s")
           .transition("t0", outputs={"q": 1})
           .transition("t1", inputs={"q": 2}, outputs={"r": 1})
           .transition("t2", inputs={"r": 1}, outputs={"s": 1}).build())
    r = coverability(net)
    assert set(r.unbounded_places) == {"q", "r", "s"} and r.missing_witnesses == ()
    for w in r.witnesses.values():
        assert_witness_pumps(net, w)


def test_bounded_places_of_an_unbounded_net_are_exact():
    # p circulates one token between a and b, and feeds c each time: c unbounded, a, b safe.
    net = (NetBuilder("feed").place("a", tokens=1).place("b").place("c")
           .transition("ab", inputs={"a": 1}, outputs={"b": 1, "c": 1})
           .transition("ba", inputs={"b": 1}, outputs={"a": 1}).build())
    r = coverability(net)
    assert r.unbounded_places == ("c",)
    assert r.bounds == {"a": 1, "b": 1, "c": math.inf}
    assert_witness_pumps(net, r.witnesses["c"])


def test_limits_give_partial_results():
    net = carry_feedback()
    r = coverability(net, max_nodes=3)
    assert r.status == "partial_max_nodes" and r.is_bounded is Verdict.UNKNOWN and r.n_nodes == 3
    assert r.is_k_bounded(1) is Verdict.UNKNOWN
    # A partial run that already met an omega still proves unboundedness.
    r = coverability(carry_no_feedback(), max_nodes=3)
    assert r.status == "partial_max_nodes" and r.is_bounded is Verdict.FALSE
    assert_witness_pumps(carry_no_feedback(), r.witnesses["P1"])
    with pytest.raises(LimitError, match="max_nodes is 0"):
        coverability(net, max_nodes=0)
    with pytest.raises(LimitError, match="max_seconds is -1"):
        coverability(net, max_seconds=-1)


def test_time_limit_reports_partial():
    # A net with a large bounded state space: 4 places sharing 12 tokens in every way.
    b = NetBuilder("ring").place("p0", tokens=12).place("p1").place("p2").place("p3")
    for i in range(4):
        b.transition(f"t{i}", inputs={f"p{i}": 1}, outputs={f"p{(i + 1) % 4}": 1})
    r = coverability(b.build(), max_seconds=1e-9)
    assert r.status == "partial_max_seconds" and r.is_bounded is Verdict.UNKNOWN


def test_bad_witness_is_rejected():
    net = carry_no_feedback()
    w = coverability(net).witnesses["P1"]
    fake = PumpingWitness("P1", w.prefix, ("t1",), w.m1, w.m2)
    assert check_pumping_witness(net, fake) is False


# -- properties on random nets ----------------------------------------------------------
@given(matrix_nets())
def test_coverability_agrees_with_brute_force(net):
    r = coverability(net, max_nodes=5_000)
    if r.status != "complete":
        return
    if r.is_bounded is Verdict.TRUE:
        reach, done = brute_force_reachable(net)
        assert done, "a net the tree calls bounded must have a finite state space"
        for i, p in enumerate(net.place_ids):
            assert r.bounds[p] == max(m[i] for m in reach)
        # On a bounded net the labels are exactly the reachable markings.
        assert set(r.coverability_set) == reach
    else:
        assert r.missing_witnesses == ()
        assert set(r.witnesses) == set(r.unbounded_places)
        for w in r.witnesses.values():
            assert_witness_pumps(net, w, rounds=2)
        reach, _ = brute_force_reachable(net, cap=2_000)
        for i, p in enumerate(net.place_ids):
            if r.bounds[p] != math.inf:
                assert max(m[i] for m in reach) <= r.bounds[p]
        # The coverability set covers every reachable marking found.
        labels = np.array([[2**40 if v is None else v for v in lab] for lab in
                           r.coverability_set])
        for m in reach:
            assert np.any(np.all(labels >= np.array(m), axis=1))


# -- MCC nets: coverability equals reachability on bounded nets -------------------------
def _small_mcc_models(max_states: int = 25_000) -> list[str]:
    import json
    from pathlib import Path

    root = Path(__file__).resolve().parents[2].parent / "shared" / "mcc"
    if not root.exists():
        return ["<../shared/mcc missing>"]
    out = []
    for d in sorted(p for p in root.iterdir() if (p / "oracle.json").exists()):
        if json.loads((d / "oracle.json").read_text())["state_space"]["states"] <= max_states:
            out.append(d.name)
    return out


@pytest.mark.slow
@pytest.mark.parametrize("model", _small_mcc_models())
def test_coverability_matches_mcc_state_space(model):
    import json
    from pathlib import Path

    from petrikit.pnml import read_pnml

    folder = Path(__file__).resolve().parents[2].parent / "shared" / "mcc" / model
    if not (folder / "model.pnml").exists():
        pytest.fail(f"{folder} is missing: the MCC models must be in ../shared/mcc",
                    pytrace=False)
    oracle = json.loads((folder / "oracle.json").read_text())["state_space"]
    r = coverability(read_pnml(folder / "model.pnml"), max_seconds=120)
    assert r.status == "complete" and r.is_bounded is Verdict.TRUE
    # On a bounded net the tree's labels are the reachable markings and its edges the
    # reachability graph's edges.
    assert len(r.coverability_set) == oracle["states"]
    assert r.n_edges == oracle["transitions"]
    assert max(r.bounds.values()) == oracle["max_token_in_place"]
    assert max(sum(m) for m in r.coverability_set) == oracle["max_token_per_marking"]


def test_witness_budget_lists_missing_witnesses():
    net = carry_no_feedback()
    r = coverability(net, witness_max_seconds=0)
    assert r.is_bounded is Verdict.FALSE and r.missing_witnesses == ("P1",) and r.witnesses == {}
    with pytest.raises(LimitError, match="witness_max_seconds is -1"):
        coverability(net, witness_max_seconds=-1)
