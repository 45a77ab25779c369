"""Structural boundedness by LP, state-equation LP bounds and net classification."""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given

from petrikit.analysis.coverability import coverability
from petrikit.analysis.structural import (
    SEMIFLOW_CERTIFICATE,
    classify,
    is_conservative_lp,
    is_consistent_lp,
    lp_place_bounds,
    structural_boundedness,
)
from petrikit.models import carry_feedback, carry_no_feedback, carry_printed
from petrikit.net import NetBuilder
from petrikit.verdict import Verdict
from tests.petrikit.strategies import brute_force_reachable, matrix_nets

SHARED = Path(__file__).resolve().parents[2].parent / "shared"


# -- helpers written for these tests ----------------------------------------------------


def shared_model(name: str) -> Path:
    path = SHARED / "mcc" / name / "model.pnml"
    if not path.exists():
        pytest.fail(f"{path} is missing: the MCC models must be in ../shared/mcc", pytrace=False)
    return path


# -- structural boundedness -------------------------------------------------------------
def test_carry_nets_structural_boundedness():
    fb = structural_boundedness(carry_feedback())
    assert fb.status == "structurally_bounded" and fb.is_structurally_bounded is Verdict.TRUE
    net = carry_feedback()
    y = np.array([fb.certificate[p] for p in net.place_ids])
    assert (y >= 1).all() and (y @ net.incidence <= 0).all()
    assert all(fb.bounds[p] >= 1 for p in net.place_ids)
    for make in (carry_printed, carry_no_feedback):
        r = structural_boundedness(make())
        # In the printed net P1 only loses tokens, so it is structurally bounded; the net
        # with the unguarded source t0 is not.
        expected = make is carry_printed
        assert r.is_structurally_bounded is Verdict.of(expected), make.__name__


def test_structural_boundedness_is_not_behavioural():
    # Bounded for M0 = 0 (nothing ever fires) but unbounded once p holds a token.
    net = (NetBuilder("latent").place("p").transition("t", {"p": 1}, {"p": 2}).build())
    assert structural_boundedness(net).status == "not_structurally_bounded"
    assert coverability(net).is_bounded is Verdict.TRUE


def test_conservative_and_consistent_by_lp():
    assert is_conservative_lp(carry_feedback()).holds is Verdict.TRUE
    r = is_consistent_lp(carry_feedback())
    assert r.status == "found" and set(r.vector.values()) == {1}
    assert is_conservative_lp(carry_no_feedback()).holds is Verdict.FALSE
    assert is_consistent_lp(carry_printed()).status == "none"


# -- state-equation LP bounds -----------------------------------------------------------
def test_lp_bounds_of_carry_nets():
    net = carry_feedback()
    b = lp_place_bounds(net)
    assert b.status == "complete" and b.bounds == dict.fromkeys(net.place_ids, 1)
    b = lp_place_bounds(carry_no_feedback())
    assert b.bounds["P1"] is None and b.bounds["P9"] == 1
    one = lp_place_bounds(net, places=["P0"])
    assert one.bounds == {"P0": 1}


def test_lp_bound_can_exceed_the_true_bound():
    # u: 2a -> b with one token in a never fires; the LP allows x_u = 1/2, b = 1/2, whose
    # floor is the true bound 0.
    net = (NetBuilder("half").place("a", 1).place("b")
           .transition("u", {"a": 2}, {"b": 1}).transition("v", {"b": 1}, {"a": 2}).build())
    assert lp_place_bounds(net).bounds == {"a": 1, "b": 0}
    # Self-loop guard: t needs g (never marked) and moves a -> c. The LP ignores the guard.
    net = (NetBuilder("guard").place("a", 3).place("c").place("g")
           .transition("t", {"a": 1, "g": 1}, {"c": 1, "g": 1}).build())
    assert lp_place_bounds(net).bounds["c"] == 3
    assert coverability(net).bounds["c"] == 0


def test_time_limit_on_lp_bounds():
    r = lp_place_bounds(carry_feedback(), max_seconds=1e-9)
    assert r.status == "partial_max_seconds" and len(r.bounds) < 10


# -- classification ---------------------------------------------------------------------
def test_classification_of_known_nets():
    sm = (NetBuilder("sm").place("a", 1).place("b")
          .transition("t", {"a": 1}, {"b": 1}).transition("u", {"b": 1}, {"a": 1}).build())
    c = classify(sm)
    assert c.state_machine.holds and c.marked_graph.holds and c.free_choice.holds
    assert c.extended_free_choice.holds and c.pure.holds and c.ordinary.holds
    fb = classify(carry_feedback())
    assert fb.marked_graph.holds and not fb.state_machine.holds
    assert fb.free_choice.holds and fb.pure.holds
    # Confusion: p feeds t and u; u also needs q: not free choice, not extended free choice.
    conf = (NetBuilder("conf").place("p", 1).place("q", 1).place("r")
            .transition("t", {"p": 1}, {"r": 1}).transition("u", {"p": 1, "q": 1}, {"r": 1})
            .build())
    c = classify(conf)
    assert not c.free_choice.holds and c.free_choice.offending_node == "p"
    assert not c.extended_free_choice.holds and c.extended_free_choice.offending_node == "u"
    assert not c.marked_graph.holds and c.marked_graph.offending_node == "p"
    # Extended free choice but not free choice: p, q both feed exactly t and u.
    efc = (NetBuilder("efc").place("p", 1).place("q", 1).place("r")
           .transition("t", {"p": 1, "q": 1}, {"r": 1})
           .transition("u", {"p": 1, "q": 1}, {"r": 1}).build())
    c = classify(efc)
    assert c.extended_free_choice.holds and not c.free_choice.holds
    loop = (NetBuilder("loop").place("p", 1).transition("t", {"p": 1}, {"p": 1}).build())
    assert classify(loop).pure.offending_node == "t"
    weighted = (NetBuilder("w").place("p", 2).transition("t", {"p": 2}).build())
    c = classify(weighted)
    assert not c.ordinary.holds and not c.state_machine.holds
    assert "not ordinary" in c.state_machine.reason
    assert c.to_dict()["ordinary"] is False


# -- properties on random nets ----------------------------------------------------------
@given(matrix_nets())
def test_lp_bounds_are_sound(net):
    reach, done = brute_force_reachable(net)
    lp = lp_place_bounds(net)
    assert lp.status == "complete"
    sb = structural_boundedness(net)
    for i, p in enumerate(net.place_ids):
        seen_max = max(m[i] for m in reach)
        if lp.bounds[p] is not None:
            assert seen_max <= lp.bounds[p]
        if sb.is_structurally_bounded is Verdict.TRUE:
            assert seen_max <= sb.bounds[p]
    if sb.is_structurally_bounded is Verdict.TRUE:
        assert done, "a structurally bounded net has a finite state space"
        assert all(v is not None for v in lp.bounds.values())
    cov = coverability(net, max_nodes=5_000)
    if cov.status == "complete":
        for p in cov.unbounded_places:
            assert lp.bounds[p] is None  # the LP bound is an upper bound of infinity
        for p, b in cov.bounds.items():
            if b is not None and lp.bounds[p] is not None:
                assert b <= lp.bounds[p]


# -- MCC nets (timing) ------------------------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("model", ["TokenRing-PT-010", "Peterson-PT-3"])
def test_structural_checks_on_mcc_nets(model):
    from petrikit.pnml import read_pnml

    path = shared_model(model)
    oracle = json.loads((path.parent / "oracle.json").read_text())
    net = read_pnml(path)
    start = time.perf_counter()
    sb = structural_boundedness(net)
    lp = lp_place_bounds(net)
    seconds = time.perf_counter() - start
    assert sb.is_structurally_bounded is Verdict.TRUE
    assert lp.status == "complete" and len(lp.bounds) == net.n_places
    true_max = oracle["state_space"]["max_token_in_place"]
    assert max(lp.bounds.values()) >= true_max
    assert max(sb.bounds.values()) >= true_max
    assert seconds < 30, f"LP pre-pass took {seconds:.1f} s on {model}"


# -- structural boundedness from known P-semiflows (no LP) -------------------------------


@given(matrix_nets(max_places=5, max_transitions=5))
def test_semiflow_certificate_agrees_with_the_lp(net):
    """The semiflows' sum, when it certifies, says what the LP says, and its bounds hold."""
    from petrikit.analysis.invariants import p_semiflows

    vectors = p_semiflows(net).vectors
    by_semiflows = structural_boundedness(net, vectors)
    by_lp = structural_boundedness(net)
    if by_semiflows.message == SEMIFLOW_CERTIFICATE:
        assert by_lp.is_structurally_bounded is Verdict.TRUE
        reachable, complete = brute_force_reachable(net)
        assert complete
        for i, place in enumerate(net.place_ids):
            assert max(m[i] for m in reachable) <= by_semiflows.bounds[place]
    else:
        assert by_semiflows == by_lp


def test_semiflow_certificate_is_checked_not_trusted():
    """A vector that is not a semiflow is ignored: the LP decides (here: not bounded)."""
    net = carry_no_feedback()
    result = structural_boundedness(net, [[1] * net.n_places])
    assert result.message != SEMIFLOW_CERTIFICATE
    assert result.is_structurally_bounded is Verdict.FALSE


def test_verify_of_a_conservative_net_imports_no_lp_solver():
    """`petrikit verify` on a small conservative net decides everything without scipy."""
    import subprocess
    import sys

    code = ("import sys\n"
            "from petrikit.models import carry_feedback\n"
            "from petrikit.verify import verify_net\n"
            "report = verify_net(carry_feedback())\n"
            "print(report.techniques['bounded'], report.well_formedness.is_well_formed.value,\n"
            "      'scipy' in sys.modules)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split()
    assert out == ["p-semiflows", "true", "False"]
