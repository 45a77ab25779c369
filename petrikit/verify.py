"""One verification run over a net: every analysis, gathered in one report.

Order matters for speed and for honesty: the structural LP proves boundedness cheaply; when
it cannot, Karp–Miller coverability decides it (and finds the pumping sequences of an
unbounded net, whose reachability graph is infinite); only a bounded net is explored
explicitly, within the caller's limits.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from petrikit.analysis.bounds import state_space_bounds
from petrikit.analysis.coverability import CoverabilityResult, coverability
from petrikit.analysis.deadlock import DeadlockResult, deadlocks
from petrikit.analysis.invariants import InvariantResult, invariant_analysis
from petrikit.analysis.liveness import LivenessResult, liveness
from petrikit.analysis.queries import QueryResult, check_query
from petrikit.analysis.reachability import (
    ExplorationLimits,
    Progress,
    ReachabilityGraph,
    explore,
)
from petrikit.analysis.structural import (
    NetClassification,
    StructuralBoundednessResult,
    classify,
    structural_boundedness,
)
from petrikit.net import PetriNet
from petrikit.verdict import Verdict

# Share of the time budget for coverability when the structural LP does not prove
# boundedness [s].
COVERABILITY_SECONDS = 30.0


@dataclass(frozen=True)
class VerificationReport:
    """Everything ``petrikit verify`` reports about one net.

    ``bounded`` is None when neither the LP nor coverability settled it within limits;
    ``graph`` is None when the net is unbounded (its reachability graph is infinite).
    """

    net: PetriNet
    structural: StructuralBoundednessResult
    coverability: CoverabilityResult | None
    bounded: bool | None
    graph: ReachabilityGraph | None
    deadlock: DeadlockResult | None
    liveness: LivenessResult | None
    invariants: InvariantResult
    classification: NetClassification
    queries: tuple[QueryResult, ...]

    @property
    def bounds(self) -> dict[str, int | None]:
        """Per-place bound: exact from the graph, None for unbounded places."""
        net = self.net
        if self.graph is not None and self.graph.is_complete:
            maxima = state_space_bounds(self.graph).place_bounds
            return {p: int(maxima[i]) for i, p in enumerate(net.place_ids)}
        cover = self.coverability
        if cover is not None and (cover.status == "complete" or cover.is_bounded is False):
            # A partial tree still proves its omega places unbounded; other entries are
            # then lower bounds, so they are reported only from a complete tree.
            if cover.status == "complete":
                return dict(cover.bounds)
            return dict.fromkeys(net.place_ids)
        return dict.fromkeys(net.place_ids)

    def to_dict(self) -> dict[str, Any]:
        """The report as JSON-ready data (the same data the Python objects hold)."""
        net, graph = self.net, self.graph
        bounds = self.bounds
        known = [b for b in bounds.values() if b is not None]
        complete = graph is not None and graph.is_complete
        live = self.liveness
        cover = self.coverability
        return {
            "net": {"name": net.name, "places": net.n_places, "transitions": net.n_transitions,
                    "arcs": net.n_arcs},
            "exploration": graph.status.value if graph is not None else "not_explored",
            "bounded": self.bounded,
            "structurally_bounded": self.structural.is_structurally_bounded,
            "bounds": bounds,
            "unbounded_places": list(cover.unbounded_places) if cover else [],
            "pumping": {
                place: {"prefix": list(w.prefix), "pump": list(w.pump)}
                for place, w in (cover.witnesses.items() if cover else ())
            },
            "safe": _is_safe(self.bounded, complete, known),
            "k_bound": max(known, default=0) if self.bounded and complete else None,
            "states": graph.n_states if complete else None,
            "edges": graph.n_edges if complete else None,
            "deadlock": _verdict(self.deadlock.has_deadlock) if self.deadlock else None,
            "deadlock_trace": list(self.deadlock.trace) if self.deadlock else [],
            "deadlock_marking": (net.format_marking(self.deadlock.marking)
                                 if self.deadlock and self.deadlock.marking is not None
                                 else None),
            "quasi_live": _verdict(live.is_quasi_live) if live else None,
            "live": _verdict(live.is_live) if live else None,
            "quasi_live_transitions": {t: _verdict(v) for t, v in live.quasi_live.items()}
            if live else {},
            "live_transitions": {t: _verdict(v) for t, v in live.live.items()} if live else {},
            "reversible": _verdict(live.is_reversible) if live else None,
            "home_markings": len(live.home_states) if live else None,
            "invariants": {
                "status": self.invariants.status,
                "p_semiflows": [_vector(net.place_ids, v)
                                for v in self.invariants.p_semiflows.vectors],
                "p_invariant_values": list(self.invariants.invariant_values),
                "t_semiflows": [_vector(net.transition_ids, v)
                                for v in self.invariants.t_semiflows.vectors],
                "conservative": self.invariants.is_conservative,
                "consistent": self.invariants.is_consistent,
            },
            "classification": {
                name: getattr(self.classification, name).holds
                for name in ("ordinary", "pure", "state_machine", "marked_graph",
                             "free_choice", "extended_free_choice")
            },
            "queries": [
                {"query": q.query, "verdict": _verdict(q.verdict), "technique": q.technique,
                 "trace": list(q.trace),
                 "marking": net.format_marking(q.marking) if q.marking is not None else None}
                for q in self.queries
            ],
        }


def _is_safe(bounded: bool | None, complete: bool, known: list[int]) -> bool | None:
    if bounded is False or (known and max(known) > 1):
        return False
    return max(known, default=0) <= 1 if bounded and complete else None


def _verdict(verdict: Verdict) -> bool | None:
    return None if verdict is Verdict.UNKNOWN else verdict is Verdict.TRUE


def _vector(ids: Sequence[str], vector: Sequence[int]) -> dict[str, int]:
    return {ids[i]: int(c) for i, c in enumerate(vector) if c}


def verify_net(
    net: PetriNet,
    queries: Sequence[str] = (),
    limits: ExplorationLimits | None = None,
    progress: Callable[[Progress], None] | None = None,
) -> VerificationReport:
    """Run every analysis on ``net``; see the module docstring for the order.

    Raises
    ------
    QueryError
        If a query does not parse or names an unknown place or transition (checked first,
        so a typo costs no exploration).

    Examples
    --------
    >>> from petrikit.models import carry_no_feedback
    >>> report = verify_net(carry_no_feedback()).to_dict()
    >>> report["bounded"], report["unbounded_places"], report["pumping"]["P1"]["pump"]
    (False, ['P1'], ['t0'])
    """
    from petrikit.query import parse_query

    for query in queries:
        parse_query(query, net)
    limits = limits or ExplorationLimits(max_seconds=300.0)
    structural = structural_boundedness(net)
    cover: CoverabilityResult | None = None
    if structural.is_structurally_bounded:
        bounded: bool | None = True
    else:
        # Karp-Miller runs in Python: give it a share of the budget, and let the compiled
        # explorer settle a bounded net that it could not finish.
        cover = coverability(net, max_seconds=min(COVERABILITY_SECONDS, limits.max_seconds))
        bounded = cover.is_bounded
    graph = explore(net, limits, progress) if bounded is not False else None
    if bounded is None and graph is not None and graph.is_complete:
        bounded = True  # a finite reachability graph
    if graph is not None:
        report_deadlock, report_liveness = deadlocks(graph), liveness(graph)
    else:
        report_deadlock, report_liveness = _unbounded_verdicts(net, cover)
    return VerificationReport(
        net=net,
        structural=structural,
        coverability=cover,
        bounded=bounded,
        graph=graph,
        deadlock=report_deadlock,
        liveness=report_liveness,
        invariants=invariant_analysis(net, max_seconds=min(60.0, limits.max_seconds)),
        classification=classify(net),
        queries=tuple(check_query(net, q, graph) for q in queries),
    )


def _unbounded_verdicts(
    net: PetriNet, cover: CoverabilityResult | None
) -> tuple[DeadlockResult | None, LivenessResult | None]:
    """What can still be decided when the reachability graph is infinite.

    A transition with no input place is always enabled, so no marking is dead. Enabling is
    monotone, so a transition is quasi-live iff some marking of the coverability set
    (omega read as "as many as needed") enables it.
    """
    source_free = bool(np.any(~net.pre.any(axis=0)))
    deadlock = (
        DeadlockResult("structural", Verdict.FALSE, 0, None, ()) if source_free else None
    )
    if cover is None or cover.status != "complete":
        return deadlock, None
    quasi = {}
    for t, tid in enumerate(net.transition_ids):
        needs = net.pre[:, t]
        quasi[tid] = Verdict.of(any(
            all(tokens is None or tokens >= needs[p] for p, tokens in enumerate(m))
            for m in cover.coverability_set
        ))
    unknown = dict.fromkeys(net.transition_ids, Verdict.UNKNOWN)
    live = LivenessResult(
        status="coverability",
        quasi_live=quasi,
        live=unknown,
        is_quasi_live=Verdict.of(all(v is Verdict.TRUE for v in quasi.values())),
        is_live=Verdict.UNKNOWN,
        is_reversible=Verdict.UNKNOWN,
        home_states=(),
        n_bottom_components=None,
    )
    return deadlock, live


def _word(value: bool | None, yes: str = "yes", no: str = "no") -> str:
    return "unknown" if value is None else (yes if value else no)


def format_report(report: VerificationReport) -> str:
    """A human-readable summary of a report."""
    d = report.to_dict()
    net = d["net"]
    lines = [f"net {net['name']}: {net['places']} places, {net['transitions']} transitions, "
             f"{net['arcs']} arcs"]
    if d["bounded"] is False:
        lines.append(f"  bounded:      no (unbounded: {', '.join(d['unbounded_places'])})")
        for place, w in d["pumping"].items():
            lines.append(f"    {place} grows by repeating [{' '.join(w['pump'])}] after "
                         f"[{' '.join(w['prefix'])}]")
    else:
        lines.append(f"  bounded:      {_word(d['bounded'])}"
                     + (f" ({d['k_bound']}-bounded)" if d["k_bound"] is not None else ""))
    if d["states"] is not None:
        lines.append(f"  state space:  {d['states']} states, {d['edges']} edges")
    elif d["exploration"] not in ("complete", "not_explored"):
        lines.append(f"  state space:  partial ({d['exploration']})")
    lines.append(f"  1-safe:       {_word(d['safe'])}")
    deadlock = _word(d["deadlock"])
    if d["deadlock"]:
        deadlock += f" after [{' '.join(d['deadlock_trace'])}] -> {d['deadlock_marking']}"
    lines.append(f"  deadlock:     {deadlock}")
    lines.append(f"  quasi-live:   {_word(d['quasi_live'])}")
    not_live = [t for t, v in d["live_transitions"].items() if v is False]
    live = _word(d["live"])
    if not_live:
        live += f" (not live: {', '.join(not_live)})"
    lines.append(f"  live:         {live}")
    lines.append(f"  reversible:   {_word(d['reversible'])}")
    inv = d["invariants"]
    for vector, value in zip(inv["p_semiflows"], inv["p_invariant_values"], strict=True):
        terms = " + ".join(f"{c}*{p}" if c != 1 else p for p, c in vector.items())
        lines.append(f"  P-invariant:  {terms} = {value}")
    lines.append(f"  conservative: {_word(inv['conservative'])}; "
                 f"consistent: {_word(inv['consistent'])}")
    classes = [name.replace("_", " ") for name, holds in d["classification"].items() if holds]
    lines.append(f"  net class:    {', '.join(classes) if classes else 'none of the listed'}")
    for q in d["queries"]:
        verdict = {True: "TRUE", False: "FALSE", None: "UNKNOWN"}[q["verdict"]]
        trace = f" via [{' '.join(q['trace'])}] -> {q['marking']}" if q["trace"] or q[
            "marking"] else ""
        lines.append(f"  query {q['query']}: {verdict} ({q['technique']}){trace}")
    return "\n".join(lines)
