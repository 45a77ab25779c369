"""Stateful firing: random runs of a net stay inside what the analyses computed."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from hypothesis import settings
from hypothesis import strategies as st
from hypothesis.stateful import RuleBasedStateMachine, initialize, invariant, precondition, rule

from petrikit.analysis.invariants import p_semiflows
from petrikit.analysis.reachability import explore
from petrikit.models import carry_feedback
from petrikit.pnml import read_pnml

MCC = Path(__file__).resolve().parents[2].parent / "shared" / "mcc"
NETS = {
    "carry-feedback": carry_feedback,
    "CircularTrains-PT-012": lambda: read_pnml(MCC / "CircularTrains-PT-012" / "model.pnml"),
    "PhilosophersDyn-PT-03": lambda: read_pnml(MCC / "PhilosophersDyn-PT-03" / "model.pnml"),
}
_CACHE: dict[str, tuple] = {}


def _analysed(name):
    if name not in _CACHE:
        net = NETS[name]()
        _CACHE[name] = (net, explore(net), np.array(p_semiflows(net).vectors).reshape(-1,
                                                                                   net.n_places))
    return _CACHE[name]


class FiringMachine(RuleBasedStateMachine):
    """Fire enabled transitions at random and check every marking met."""

    @initialize(name=st.sampled_from(sorted(NETS)))
    def load(self, name):
        self.net, self.graph, self.flows = _analysed(name)
        self.marking = self.net.initial_marking.copy()

    @precondition(lambda self: self.net.enabled(self.marking).any())
    @rule(data=st.data())
    def fire(self, data):
        enabled = np.flatnonzero(self.net.enabled(self.marking))
        t = data.draw(st.sampled_from(enabled.tolist()))
        self.marking = self.net.fire(self.marking, int(t))

    @rule()
    def restart(self):
        # Always available, so a run that reaches a deadlock can go on.
        self.marking = self.net.initial_marking.copy()

    @invariant()
    def marking_is_non_negative(self):
        assert (self.marking >= 0).all()

    @invariant()
    def place_invariants_are_conserved(self):
        assert np.array_equal(self.flows @ self.marking, self.flows @ self.net.initial_marking)

    @invariant()
    def marking_is_in_the_reachability_graph(self):
        assert self.graph.index_of(self.marking) is not None


FiringMachine.TestCase.settings = settings(max_examples=40, stateful_step_count=40)
TestFiring = FiringMachine.TestCase
