"""Siphons, traps, Commoner's theorem and the rank theorem (issue 12, "Structure before search").

Checked against brute force (every subset of places), the explicit state space (liveness,
and live-and-bounded for the rank theorem), the carry nets, and the MCC 2021 oracle.
"""

from __future__ import annotations

import json
from itertools import combinations

import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from petrikit.analysis.liveness import liveness
from petrikit.analysis.properties import Evidence, decide_liveness
from petrikit.analysis.reachability import ExplorationLimits, explore
from petrikit.analysis.siphons import (
    CommonerStatus,
    SiphonStatus,
    WellFormednessStatus,
    commoner_liveness,
    is_extended_free_choice,
    is_free_choice,
    is_siphon,
    is_trap,
    maximal_trap,
    minimal_siphons,
    rank_theorem,
)
from petrikit.errors import LimitError
from petrikit.mcc.examinations import answer_examinations
from petrikit.models import carry_feedback, carry_no_feedback, carry_printed
from petrikit.net import NetBuilder, PetriNet
from petrikit.pnml import read_pnml
from petrikit.verdict import Verdict
from petrikit.verify import verify_net
from tests.conftest import shared_path
from tests.petrikit.strategies import free_choice_nets, nets

SMALL = ExplorationLimits(max_states=20_000, max_seconds=60)


def state_space_live(net: PetriNet, max_states: int = 20_000) -> Verdict:
    """Liveness read off the complete reachability graph (UNKNOWN when it is not complete)."""
    graph = explore(net, ExplorationLimits(max_states=max_states, max_seconds=60))
    return liveness(graph).is_live if graph.is_complete else Verdict.UNKNOWN


def choice_into_a_sink() -> PetriNet:
    """a -> t1 -> b -> t2 -> a cycles, but t3 may take b's token into c, which feeds nothing:
    {a, b} is a siphon whose traps are all empty, and the net deadlocks after t1 t3."""
    return (NetBuilder("choice-into-a-sink").place("a", tokens=1).place("b").place("c")
            .transition("t1", {"a": 1}, {"b": 1}).transition("t2", {"b": 1}, {"a": 1})
            .transition("t3", {"b": 1}, {"c": 1}).build())


def live_choice_cycle() -> PetriNet:
    """a chooses between t1 and t2, both to b; t3 returns b's token to a: live."""
    return (NetBuilder("live-choice").place("a", tokens=1).place("b")
            .transition("t1", {"a": 1}, {"b": 1}).transition("t2", {"a": 1}, {"b": 1})
            .transition("t3", {"b": 1}, {"a": 1}).build())


def not_free_choice() -> PetriNet:
    """q feeds t and u; t also needs p: neither free choice nor extended free choice."""
    return (NetBuilder("asymmetric").place("p", tokens=1).place("q", tokens=1).place("r")
            .transition("t", {"p": 1, "q": 1}, {"r": 1})
            .transition("u", {"q": 1}, {"q": 1})
            .transition("v", {"r": 1}, {"p": 1, "q": 1}).build())


def brute_force_minimal_siphons(net: PetriNet) -> set[tuple[str, ...]]:
    """Every inclusion-minimal non-empty siphon over the places with an arc, by subsets."""
    places = [p for i, p in enumerate(net.place_ids)
              if net.pre[i].any() or net.post[i].any()]
    siphons = [set(c) for k in range(1, len(places) + 1)
               for c in combinations(places, k) if is_siphon(net, c)]
    return {tuple(p for p in net.place_ids if p in s) for s in siphons
            if not any(other < s for other in siphons)}


# -- siphons and traps -----------------------------------------------------------------


def test_siphons_and_traps_of_the_printed_carry_net():
    net = carry_printed()
    result = minimal_siphons(net)
    assert result.status is SiphonStatus.COMPLETE
    assert set(result.siphons) == {("P1",), ("P2", "P6", "P8", "P9"),
                                   ("P3", "P4", "P5", "P6", "P7")}
    assert all(is_siphon(net, s) for s in result.siphons)
    assert is_trap(net, ("P2", "P6", "P8", "P9")) and not is_trap(net, ("P1",))
    assert maximal_trap(net, ("P1", "P2", "P6", "P8", "P9")) == ("P2", "P6", "P8", "P9")


@given(nets(max_places=6, max_transitions=5))
def test_minimal_siphons_equal_the_brute_force_enumeration(net):
    result = minimal_siphons(net)
    assert result.is_complete
    assert set(result.siphons) == brute_force_minimal_siphons(net)


@given(nets(max_places=6, max_transitions=5))
def test_the_maximal_trap_is_the_union_of_every_trap_inside(net):
    places = net.place_ids
    union: set[str] = set()
    for k in range(1, len(places) + 1):
        for subset in combinations(places, k):
            if is_trap(net, subset):
                union |= set(subset)
    assert set(maximal_trap(net, places)) == union
    assert is_trap(net, maximal_trap(net, places))


def test_limits_end_in_an_honest_partial_result():
    net = carry_printed()
    partial = minimal_siphons(net, max_count=1)
    assert partial.status is SiphonStatus.PARTIAL_MAX_COUNT and len(partial.siphons) == 1
    stopped = commoner_liveness(carry_feedback(), max_count=1)
    assert stopped.status is CommonerStatus.PARTIAL_MAX_COUNT
    assert stopped.is_live is Verdict.UNKNOWN and "max_count 1" in stopped.reason
    with pytest.raises(LimitError, match="max_count is 0; it should be at least 1"):
        minimal_siphons(net, max_count=0)
    with pytest.raises(LimitError, match="max_seconds is -1"):
        commoner_liveness(net, max_seconds=-1)


# -- Commoner's theorem ----------------------------------------------------------------


def test_a_choice_into_a_sink_is_not_live_and_the_siphon_is_named():
    net = choice_into_a_sink()
    result = commoner_liveness(net)
    assert result.status is CommonerStatus.DECIDED and result.net_class == "free_choice"
    assert result.is_live is Verdict.FALSE and result.siphon == ("a", "b")
    assert maximal_trap(net, result.siphon) == ()
    assert state_space_live(net) is Verdict.FALSE


def test_a_live_choice_cycle_is_live():
    net = live_choice_cycle()
    result = commoner_liveness(net)
    assert result.is_live is Verdict.TRUE and result.siphon == ()
    assert result.siphons_checked == 1  # {a, b}, itself a marked trap
    assert state_space_live(net) is Verdict.TRUE


def test_extended_free_choice_is_accepted():
    # Two places that both feed both transitions: extended free choice, not free choice.
    net = (NetBuilder("efc").place("a", 1).place("b", 1).place("c")
           .transition("t", {"a": 1, "b": 1}, {"c": 1})
           .transition("u", {"a": 1, "b": 1}, {"c": 1})
           .transition("v", {"c": 1}, {"a": 1, "b": 1}).build())
    assert not is_free_choice(net) and is_extended_free_choice(net)
    result = commoner_liveness(net)
    assert result.net_class == "extended_free_choice" and result.is_live is Verdict.TRUE
    assert state_space_live(net) is Verdict.TRUE


def test_a_net_that_is_not_free_choice_is_refused_and_verify_falls_back():
    net = not_free_choice()
    result = commoner_liveness(net)
    assert result.status is CommonerStatus.NOT_APPLICABLE
    assert result.is_live is Verdict.UNKNOWN and "free-choice" in result.reason
    data = verify_net(net, limits=SMALL).to_dict()
    assert data["commoner"]["status"] == "not_applicable"
    assert data["live"] is (state_space_live(net) is Verdict.TRUE)
    assert data["techniques"]["live"] == "state-space"
    assert data["rank_theorem"]["status"] == "not_applicable"


def test_the_carry_nets():
    feedback = commoner_liveness(carry_feedback())
    assert feedback.is_live is Verdict.TRUE
    assert state_space_live(carry_feedback()) is Verdict.TRUE
    printed = commoner_liveness(carry_printed())
    assert printed.is_live is Verdict.FALSE and printed.siphon == ("P1",)
    assert state_space_live(carry_printed()) is Verdict.FALSE
    # Unbounded: no state space decides it, Commoner does.
    assert commoner_liveness(carry_no_feedback()).is_live is Verdict.TRUE
    assert state_space_live(carry_no_feedback(), max_states=5_000) is Verdict.UNKNOWN


def test_verify_reports_the_technique_and_mcc_gives_the_same_verdict(tmp_path):
    for factory, live in ((carry_feedback, True), (carry_printed, False),
                          (carry_no_feedback, True)):
        net = factory()
        data = verify_net(net, limits=SMALL).to_dict()
        assert data["live"] is live and data["techniques"]["live"] == "commoner", net.name
        assert data["techniques"]["well_formed"] == "rank-theorem"
        (answer,) = answer_examinations(net, ["Liveness"], tmp_path, SMALL)
        assert answer.value is live and answer.techniques == ("TOPOLOGICAL",), net.name
    assert verify_net(carry_printed(), limits=SMALL).to_dict()["commoner"]["siphon"] == ["P1"]


@settings(max_examples=200)  # live nets are about one in eight of those drawn
@given(st.one_of(free_choice_nets(max_places=6, max_transitions=6, covered=True),
                 free_choice_nets(max_places=6, max_transitions=6)))
def test_commoner_equals_the_state_space_on_random_free_choice_nets(net):
    assert is_free_choice(net)
    explicit = state_space_live(net, max_states=5_000)
    assume(explicit.is_known)
    assert commoner_liveness(net).is_live is explicit
    assert decide_liveness(Evidence(net, None)).is_live is explicit


@settings(max_examples=200)
@given(free_choice_nets(max_places=6, max_transitions=6, extended=True, covered=True))
def test_commoner_equals_the_state_space_on_random_extended_free_choice_nets(net):
    assert is_extended_free_choice(net)
    explicit = state_space_live(net, max_states=5_000)
    assume(explicit.is_known)
    assert commoner_liveness(net).is_live is explicit


def test_commoner_agrees_with_the_mcc_oracle_on_every_free_choice_model():
    decided = []
    for model in sorted(p for p in shared_path("mcc").iterdir() if p.is_dir()):
        oracle = json.loads((model / "oracle.json").read_text())
        if oracle.get("liveness") is None:
            continue
        net = read_pnml(model / "model.pnml")
        result = commoner_liveness(net, max_seconds=20)
        if result.status is CommonerStatus.NOT_APPLICABLE:
            assert not is_extended_free_choice(net), model.name
            continue
        assert result.is_live is Verdict.of(oracle["liveness"]), model.name
        decided.append(model.name)
    # The two free-choice models of ../shared/mcc/; a missing one would make this vacuous.
    assert decided == ["CircularTrains-PT-012", "Kanban-PT-00005"]


# -- the rank theorem -------------------------------------------------------------------


def test_the_rank_theorem_on_the_carry_nets():
    feedback = rank_theorem(carry_feedback())
    assert feedback.is_well_formed is Verdict.TRUE
    assert (feedback.rank, feedback.n_clusters) == (7, 8)
    printed = rank_theorem(carry_printed())
    assert printed.is_well_formed is Verdict.FALSE
    assert "not conservative" in printed.reason and "not consistent" in printed.reason
    disconnected = (NetBuilder("two").place("a", 1).place("b", 1)
                    .transition("t", {"a": 1}, {"a": 1}).transition("u", {"b": 1}, {"b": 1})
                    .build())
    assert rank_theorem(disconnected).status is WellFormednessStatus.NOT_APPLICABLE


def crossed_choices() -> PetriNet:
    """a chooses b or c, d chooses e or f; t5 joins b with f, t6 joins c with e. Conservative
    and consistent, but rank(C) = 4 with 4 clusters: after t1 t3 neither join is enabled,
    whatever the marking (Desel & Esparza's kind of example for the rank condition)."""
    return (NetBuilder("crossed").place("a", 1).place("b").place("c").place("d", 1)
            .place("e").place("f")
            .transition("t1", {"a": 1}, {"b": 1}).transition("t2", {"a": 1}, {"c": 1})
            .transition("t3", {"d": 1}, {"e": 1}).transition("t4", {"d": 1}, {"f": 1})
            .transition("t5", {"b": 1, "f": 1}, {"a": 1, "d": 1})
            .transition("t6", {"c": 1, "e": 1}, {"a": 1, "d": 1}).build())


def test_the_rank_condition_alone_refutes_well_formedness():
    net = crossed_choices()
    result = rank_theorem(net)
    assert result.conservative is Verdict.TRUE and result.consistent is Verdict.TRUE
    assert result.is_well_formed is Verdict.FALSE
    assert result.reason == "rank(C) = 4, but |clusters| - 1 = 3"
    assert state_space_live(net) is Verdict.FALSE
    assert commoner_liveness(net).is_live is Verdict.FALSE


def test_a_time_limit_stops_the_search_between_two_siphons():
    net = read_pnml(shared_path("mcc", "CircularTrains-PT-012", "model.pnml"))
    result = commoner_liveness(net, max_seconds=0.01)
    assert result.status is CommonerStatus.PARTIAL_MAX_SECONDS
    assert result.is_live is Verdict.UNKNOWN and result.seconds < 0.5
    assert minimal_siphons(net, max_seconds=0.01).status is SiphonStatus.PARTIAL_MAX_SECONDS


def _weakly_connected(net: PetriNet) -> bool:
    seen, stack = {0}, [0]
    arcs = (net.pre > 0) | (net.post > 0)
    while stack:
        x = stack.pop()
        nxt = ([net.n_places + int(t) for t in arcs[x].nonzero()[0]] if x < net.n_places
               else [int(p) for p in arcs[:, x - net.n_places].nonzero()[0]])
        for y in nxt:
            if y not in seen:
                seen.add(y)
                stack.append(y)
    return len(seen) == net.n_places + net.n_transitions


@settings(max_examples=200)  # about one in ten is well-formed
@given(free_choice_nets(max_places=5, max_transitions=5, marking=1, covered=True))
def test_the_rank_theorem_equals_live_and_bounded_with_one_token_everywhere(net):
    # A well-formed free-choice net is live and bounded when every place is marked (each
    # siphon holds a non-empty trap, Commoner; conservative, so bounded); a net that is not
    # well-formed is live and bounded under no marking at all.
    assume(_weakly_connected(net))
    graph = explore(net, ExplorationLimits(max_states=5_000, max_seconds=60))
    result = rank_theorem(net)
    assert result.status is WellFormednessStatus.DECIDED
    if result.is_well_formed is Verdict.TRUE:
        assert graph.is_complete and liveness(graph).is_live is Verdict.TRUE
    elif graph.is_complete:
        assert liveness(graph).is_live is Verdict.FALSE


def test_rank_theorem_from_the_invariants_equals_the_lp_one():
    """Read off invariant_analysis or solved by LP, the rank theorem's verdict is the same."""
    from petrikit.analysis.invariants import invariant_analysis
    from petrikit.models import carry_feedback, carry_no_feedback, carry_printed

    for net in (carry_feedback(), carry_printed(), carry_no_feedback()):
        assert rank_theorem(net, invariant_analysis(net)) == rank_theorem(net)
