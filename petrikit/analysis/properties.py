"""One decision procedure per global property, shared by ``verify``, ``mcc`` and the API.

Each property is decided from the same :class:`Evidence`, in one fixed order of procedures;
the first that settles it wins:

=================  =============================================================
property           procedures, in order
=================  =============================================================
deadlock           a dead state of the explored graph (TRUE, a shortest trace);
                   the complete graph (FALSE); a transition without input place
                   (FALSE, structural); a complete coverability tree without
                   omega and without a dead label (FALSE); a dead marking met by
                   the random and deadlock-directed walks (TRUE, its trace)
1-safe             a place with 2 tokens in the graph, the coverability tree or
                   the walks (FALSE); the complete graph or complete
                   coverability tree (TRUE); LP place bounds all <= 1 (TRUE,
                   state equation)
quasi-liveness     the complete graph (exact); the complete coverability tree
                   (exact: enabling is monotone); every transition fired in the
                   graph or a walk (TRUE)
liveness,          for an (extended) free-choice net, Commoner's theorem on its
reversibility      minimal siphons (liveness, before any state space); the
                   complete graph with edges (exact); a reachable deadlock or
                   a transition that can never fire (liveness FALSE)
=================  =============================================================

``petrikit verify`` builds the evidence from its exploration (for an unbounded net, a
bounded prefix of it) and its coverability tree; ``petrikit mcc`` from its exploration.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import TYPE_CHECKING, Any

import numpy as np

from petrikit.analysis.deadlock import DeadlockResult, deadlocks
from petrikit.analysis.liveness import LivenessResult, liveness
from petrikit.analysis.reachability import DecisionBasis, ExplorationLimits, ReachabilityGraph
from petrikit.analysis.siphons import CommonerResult, commoner_liveness
from petrikit.analysis.structural import LPBoundsResult, LPBoundsStatus, lp_place_bounds
from petrikit.limits import LP_BOUNDS_SHARE, SIPHONS_SHARE, share_of
from petrikit.net import PetriNet
from petrikit.verdict import Verdict

if TYPE_CHECKING:  # both load only where a net needs them (a small net's verify never does)
    from petrikit.analysis.coverability import CoverabilityResult
    from petrikit.analysis.simulation import WalkSample

__all__ = ["Decision", "Evidence", "decide_deadlock", "decide_liveness", "decide_one_safe"]


@dataclass(frozen=True)
class Decision:
    """A verdict and the techniques that gave it (the MCC names: EXPLICIT, ...).

    Attributes
    ----------
    verdict : Verdict
    techniques : tuple of str
        Empty when UNKNOWN.
    """

    verdict: Verdict
    techniques: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """The decision as JSON-ready data.

        Returns
        -------
        dict
            ``verdict`` (true, false or null) and ``techniques``.
        """
        return {"verdict": self.verdict.to_json(), "techniques": list(self.techniques)}


@dataclass(eq=False)
class Evidence:
    """What is known about a net's reachable markings, shared by every decision.

    Attributes
    ----------
    net : PetriNet
    graph : ReachabilityGraph or None
        The exploration, complete or partial; None when none was made.
    limits : ExplorationLimits
        The run's limits; the LP bounds get their share of ``max_seconds``.
    coverability : CoverabilityResult or None
        The Karp-Miller tree, when one was built.
    walk_count, walk_depth : int
        The random walks (deterministic for a net), made only when a decision needs them.
    """

    net: PetriNet
    graph: ReachabilityGraph | None
    limits: ExplorationLimits = field(default_factory=ExplorationLimits)
    coverability: CoverabilityResult | None = None
    walk_count: int = 400
    walk_depth: int = 2000

    @property
    def complete(self) -> bool:
        """Whether the explored graph is complete."""
        return self.graph is not None and self.graph.is_complete

    @cached_property
    def walks(self) -> WalkSample:
        """Random and deadlock-directed walks from M0.

        Returns
        -------
        WalkSample
        """
        from petrikit.analysis.simulation import random_walks

        return random_walks(self.net, self.walk_count, self.walk_depth)

    @cached_property
    def lp_bounds(self) -> LPBoundsResult:
        """Per-place LP bounds of the state equation, within their share of the limits.

        Returns
        -------
        LPBoundsResult
        """
        return lp_place_bounds(self.net,
                               max_seconds=share_of(self.limits.max_seconds, LP_BOUNDS_SHARE))

    @cached_property
    def commoner(self) -> CommonerResult:
        """Commoner's theorem on the net, within its share of the limits (``NOT_APPLICABLE``
        unless the net is (extended) free choice).

        Returns
        -------
        CommonerResult
        """
        return commoner_liveness(
            self.net, max_seconds=share_of(self.limits.max_seconds, SIPHONS_SHARE))

    def basis(self) -> DecisionBasis:
        """The basis of an undecided result: the exploration's status, or coverability.

        Returns
        -------
        DecisionBasis
        """
        if self.graph is not None:
            return DecisionBasis.of(self.graph.status)
        return DecisionBasis.COVERABILITY


def decide_deadlock(evidence: Evidence) -> DeadlockResult:
    """Whether a dead marking is reachable (see the module docstring for the order).

    Parameters
    ----------
    evidence : Evidence

    Returns
    -------
    DeadlockResult
        With a firing sequence to the dead marking when TRUE.

    Examples
    --------
    >>> from petrikit.analysis.reachability import explore
    >>> from petrikit.models import carry_printed
    >>> net = carry_printed()
    >>> decide_deadlock(Evidence(net, explore(net))).has_deadlock.value
    'true'
    """
    net, graph = evidence.net, evidence.graph
    if graph is not None and (graph.first_dead >= 0 or graph.is_complete):
        return deadlocks(graph)
    if net.n_transitions and bool(np.any(~net.pre.any(axis=0))):
        return DeadlockResult(DecisionBasis.STRUCTURAL, Verdict.FALSE, 0, None, ())
    cover = evidence.coverability
    if cover is not None and cover.is_complete and cover.is_bounded is Verdict.TRUE:
        # No omega: the tree's labels are exactly the reachable markings (in Python
        # integers, so this holds past int64 too), and none of them is dead.
        pre = [[int(v) for v in column] for column in net.pre.T]
        if all(any(all(have is None or have >= need
                       for have, need in zip(label, column, strict=True))
                   for column in pre) for label in cover.coverability_set):
            return DeadlockResult(DecisionBasis.COVERABILITY, Verdict.FALSE, 0, None, ())
    dead = evidence.walks.dead_rows()
    if len(dead):
        traces = [evidence.walks.trace(int(row)) for row in dead]
        best = min(range(len(dead)), key=lambda i: len(traces[i]))
        return DeadlockResult(DecisionBasis.RANDOM_WALK, Verdict.TRUE, len(dead),
                              evidence.walks.markings[int(dead[best])].copy(), traces[best])
    return DeadlockResult(evidence.basis(), Verdict.UNKNOWN, 0, None, ())


def decide_one_safe(evidence: Evidence) -> Decision:
    """Whether every place holds at most one token in every reachable marking.

    Parameters
    ----------
    evidence : Evidence

    Returns
    -------
    Decision

    Examples
    --------
    >>> from petrikit.analysis.reachability import explore
    >>> from petrikit.models import carry_feedback
    >>> net = carry_feedback()
    >>> decide_one_safe(Evidence(net, explore(net)))
    Decision(verdict=<Verdict.TRUE: 'true'>, techniques=('EXPLICIT',))
    """
    graph, cover = evidence.graph, evidence.coverability
    if graph is not None and graph.n_states and int(graph.markings.max(initial=0)) > 1:
        return Decision(Verdict.FALSE, ("EXPLICIT",))
    if evidence.complete:
        return Decision(Verdict.TRUE, ("EXPLICIT",))
    if cover is not None and any(b > 1 for b in cover.bounds.values()):
        return Decision(Verdict.FALSE, ("COVERABILITY",))
    if cover is not None and cover.is_complete:
        return Decision(Verdict.TRUE, ("COVERABILITY",))
    if int(evidence.walks.markings.max(initial=0)) > 1:
        return Decision(Verdict.FALSE, ("RANDOM_WALK",))
    lp = evidence.lp_bounds
    if lp.status is LPBoundsStatus.COMPLETE and all(
            b is not None and b <= 1 for b in lp.bounds.values()):
        return Decision(Verdict.TRUE, ("STATE_EQUATION",))
    return Decision(Verdict.UNKNOWN)


def decide_liveness(evidence: Evidence, deadlock: DeadlockResult | None = None) -> LivenessResult:
    """Quasi-liveness, liveness and reversibility (see the module docstring for the order).

    Parameters
    ----------
    evidence : Evidence
    deadlock : DeadlockResult, optional
        :func:`decide_deadlock`'s result, if already known (computed when needed).

    Returns
    -------
    LivenessResult
        ``status`` is ``COMPLETE`` when read off the complete graph, ``COVERABILITY`` when
        the quasi-liveness verdicts come from the coverability tree, else the exploration's
        status.

    Examples
    --------
    >>> from petrikit.analysis.reachability import ExplorationLimits, explore
    >>> from petrikit.models import carry_feedback
    >>> net = carry_feedback()
    >>> graph = explore(net, ExplorationLimits(store_edges=False))
    >>> decide_liveness(Evidence(net, graph)).is_quasi_live.value
    'true'
    """
    net, graph, cover = evidence.net, evidence.graph, evidence.coverability
    ids = net.transition_ids
    structural = evidence.commoner
    if graph is not None and graph.is_complete and graph.has_edges:
        exact = liveness(graph)
        if structural.is_live is exact.is_live:
            # Both decided it; the structural check came first (and needed no graph).
            return replace(exact, technique=structural.technique)
        return exact
    if structural.is_live is Verdict.TRUE:
        # A live net: every transition is live, hence quasi-live; nothing to explore.
        every = dict.fromkeys(ids, Verdict.TRUE)
        return LivenessResult(
            status=DecisionBasis.STRUCTURAL, quasi_live=every, live=dict(every),
            is_quasi_live=Verdict.TRUE, is_live=Verdict.TRUE, is_reversible=Verdict.UNKNOWN,
            home_states=(), n_bottom_components=None, technique=structural.technique)
    basis = evidence.basis()
    if graph is not None and graph.is_complete:
        quasi = {t: Verdict.of(bool(graph.fired[i])) for i, t in enumerate(ids)}
        basis = DecisionBasis.COMPLETE
    elif cover is not None and cover.is_complete:
        quasi = {}
        for t, tid in enumerate(ids):
            needs = net.pre[:, t]
            quasi[tid] = Verdict.of(any(
                all(tokens is None or tokens >= needs[p] for p, tokens in enumerate(m))
                for m in cover.coverability_set))
        basis = DecisionBasis.COVERABILITY
    else:
        fired = evidence.walks.fired().copy()
        if graph is not None:
            fired |= graph.fired
        quasi = {t: Verdict.TRUE if fired[i] else Verdict.UNKNOWN for i, t in enumerate(ids)}
    values = list(quasi.values())
    is_quasi = (Verdict.TRUE if all(v is Verdict.TRUE for v in values)
                else Verdict.FALSE if Verdict.FALSE in values else Verdict.UNKNOWN)
    if deadlock is None:
        deadlock = decide_deadlock(evidence)
    # From a dead marking nothing fires again, and a transition that never fires is not
    # live: either makes the net not live.
    not_live = deadlock.has_deadlock is Verdict.TRUE or is_quasi is Verdict.FALSE
    live = {t: (Verdict.FALSE if deadlock.has_deadlock is Verdict.TRUE
                or quasi[t] is Verdict.FALSE else Verdict.UNKNOWN) for t in ids}
    technique = ("commoner" if structural.is_live is Verdict.FALSE
                 else "deadlock" if deadlock.has_deadlock is Verdict.TRUE
                 else "dead-transition" if is_quasi is Verdict.FALSE else "")
    return LivenessResult(
        status=basis,
        quasi_live=quasi,
        live=live,
        is_quasi_live=is_quasi,
        is_live=(Verdict.FALSE if not_live or structural.is_live is Verdict.FALSE
                 else Verdict.UNKNOWN),
        is_reversible=Verdict.UNKNOWN,
        home_states=(),
        n_bottom_components=None,
        technique=technique,
    )
