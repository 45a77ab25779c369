"""One verification run over a net: every analysis, gathered in one report.

Order matters for speed and for honesty: the P-semiflows (exact, by Farkas) or else the
structural LP prove boundedness cheaply; when they cannot, Karp–Miller coverability decides
it (and finds the pumping sequences of an unbounded net, whose reachability graph is
infinite); only a bounded net is explored explicitly, within the caller's limits. Liveness
of an (extended) free-choice net is decided first by Commoner's theorem and well-formedness
of a free-choice net by the rank theorem, both without a state space; the report names the
technique that decided each verdict (``techniques`` in :meth:`VerificationReport.to_dict`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

from petrikit.analysis.bounds import json_bound, state_space_bounds
from petrikit.analysis.deadlock import DeadlockResult
from petrikit.analysis.invariants import InvariantResult, invariant_analysis
from petrikit.analysis.liveness import LivenessResult
from petrikit.analysis.properties import (
    Decision,
    Evidence,
    decide_deadlock,
    decide_liveness,
    decide_one_safe,
)
from petrikit.analysis.reachability import (
    DecisionBasis,
    ExplorationLimits,
    ExplorationStatus,
    Progress,
    ReachabilityGraph,
    explore,
)
from petrikit.analysis.siphons import CommonerResult, WellFormednessResult, rank_theorem
from petrikit.analysis.structural import (
    SEMIFLOW_CERTIFICATE,
    NetClassification,
    StructuralBoundednessResult,
    classify,
    structural_boundedness,
)
from petrikit.limits import (
    COVERABILITY_SHARE,
    DIRECTED_WALK_SHARE,
    INVARIANTS_SHARE,
    UNBOUNDED_PREFIX_SHARE,
    share_of,
)
from petrikit.net import PetriNet
from petrikit.verdict import Verdict

if TYPE_CHECKING:
    from petrikit.analysis.coverability import CoverabilityResult

    # Queries pull in sympy and the state equation: imported only when a query is given.
    from petrikit.analysis.queries import QueryResult
    from petrikit.symbolic.decisions import SymbolicSummary


@dataclass(frozen=True)
class VerificationReport:
    """Everything ``petrikit verify`` reports about one net.

    ``bounded`` is UNKNOWN when neither the LP nor coverability settled it within limits;
    ``graph`` is the exploration (for an unbounded net, a prefix of its infinite graph).
    ``deadlock``, ``liveness`` and ``safe`` come from :mod:`petrikit.analysis.properties`,
    the procedures ``petrikit mcc`` uses too.
    """

    net: PetriNet
    structural: StructuralBoundednessResult
    coverability: CoverabilityResult | None
    bounded: Verdict
    graph: ReachabilityGraph
    deadlock: DeadlockResult
    liveness: LivenessResult
    safe: Decision
    invariants: InvariantResult
    classification: NetClassification
    queries: tuple[QueryResult, ...]
    commoner: CommonerResult
    well_formedness: WellFormednessResult
    bounded_technique: str
    engine: str = "explicit"
    """The state-space engine that decided the verdicts: ``explicit`` or ``symbolic``."""
    symbolic: SymbolicSummary | None = None
    """The complete symbolic set's figures, when the symbolic engine made one."""

    @property
    def techniques(self) -> dict[str, str]:
        """The technique that decided each verdict, ``""`` where it is unknown.

        ``"structural-lp"``, ``"p-semiflows"`` (structural boundedness certified by the sum of
        the P-semiflows, no LP), ``"coverability"``, ``"state-space"`` (the explored graph,
        complete or, for a witness, partial), ``"partial-exploration"`` (the explored part and
        random walks), ``"random-walk"``, ``"structural"``, ``"state-equation"``,
        ``"commoner"`` (:func:`~petrikit.analysis.siphons.commoner_liveness`), ``"deadlock"``
        and ``"dead-transition"`` (liveness FALSE from one), ``"rank-theorem"``
        (:func:`~petrikit.analysis.siphons.rank_theorem`).

        Returns
        -------
        dict of str to str
            Keys ``bounded``, ``safe``, ``deadlock``, ``quasi_live``, ``live``,
            ``reversible``, ``well_formed``.
        """
        by_basis = {DecisionBasis.STRUCTURAL: "structural",
                    DecisionBasis.COVERABILITY: "coverability",
                    DecisionBasis.RANDOM_WALK: "random-walk"}
        live = self.liveness
        quasi = ("" if not live.is_quasi_live.is_known
                 else "commoner" if live.status is DecisionBasis.STRUCTURAL
                 else "state-space" if live.status is DecisionBasis.COMPLETE
                 else by_basis.get(live.status, "partial-exploration"))
        deadlock = self.deadlock
        safe = {"EXPLICIT": "state-space", "COVERABILITY": "coverability",
                "RANDOM_WALK": "random-walk", "STATE_EQUATION": "state-equation",
                "DECISION_DIAGRAMS": "decision-diagrams"}
        found = {
            "bounded": self.bounded_technique if self.bounded.is_known else "",
            "safe": safe[self.safe.techniques[0]] if self.safe.techniques else "",
            "deadlock": (by_basis.get(deadlock.status, "state-space")
                         if deadlock.has_deadlock.is_known else ""),
            "quasi_live": quasi,
            "live": live.technique if live.is_live.is_known else "",
            "reversible": "state-space" if live.is_reversible.is_known else "",
            "well_formed": (self.well_formedness.technique
                            if self.well_formedness.is_well_formed.is_known else ""),
        }
        if self.engine == "symbolic":  # the state space was the symbolic set
            found = {k: "decision-diagrams" if v == "state-space" else v
                     for k, v in found.items()}
        return found

    @property
    def complete_graph(self) -> ReachabilityGraph | None:
        """The reachability graph when it is complete, else None."""
        graph = self.graph
        return graph if graph.is_complete else None

    @property
    def bounds(self) -> dict[str, int | float | None]:
        """Per-place bound [tokens]: exact, ``math.inf`` where unbounded, None where unknown.

        Exact from a complete graph or a complete coverability tree. A partial tree still
        proves its omega places unbounded; its other entries are only lower bounds, so they
        are None.
        """
        net = self.net
        graph = self.complete_graph
        if graph is not None:
            maxima = state_space_bounds(graph).place_bounds
            return {p: int(maxima[i]) for i, p in enumerate(net.place_ids)}
        if self.symbolic is not None:
            return dict(self.symbolic.place_bounds)
        cover = self.coverability
        if cover is not None and cover.is_complete:
            return dict(cover.bounds)
        bounds: dict[str, int | float | None] = dict.fromkeys(net.place_ids)
        if cover is not None:
            bounds.update(dict.fromkeys(cover.unbounded_places, math.inf))
        return bounds

    @property
    def is_safe(self) -> Verdict:
        """Whether every place holds at most one token in every reachable marking."""
        return self.safe.verdict

    def to_dict(self) -> dict[str, Any]:
        """The report as JSON-ready data; ``petrikit verify --json`` prints exactly this.

        Verdicts are true, false or null (unknown); a bound is an integer, ``"inf"`` for an
        unbounded place, or null where unknown (docs/petrikit.md, "JSON").

        Returns
        -------
        dict
        """
        net, graph, complete = self.net, self.graph, self.complete_graph
        bounds = self.bounds
        finite = [int(b) for b in bounds.values() if b is not None and b != math.inf]
        space = self.symbolic
        states = complete.n_states if complete is not None else space and space.states
        edges = complete.n_edges if complete is not None else space and space.edges
        live = self.liveness
        cover = self.coverability
        deadlock = self.deadlock
        live_data = live.to_dict()
        return {
            "net": {"name": net.name, "places": net.n_places, "transitions": net.n_transitions,
                    "arcs": net.n_arcs},
            "engine": self.engine,
            "exploration": graph.status.value,
            "bounded": self.bounded.to_json(),
            "structurally_bounded": self.structural.is_structurally_bounded.to_json(),
            "bounds": {p: json_bound(b) for p, b in bounds.items()},
            "unbounded_places": list(cover.unbounded_places) if cover else [],
            "pumping": {place: w.to_dict()
                        for place, w in (cover.witnesses.items() if cover else ())},
            "safe": self.is_safe.to_json(),
            "safe_techniques": list(self.safe.techniques),
            "k_bound": (max(finite, default=0) if self.bounded is Verdict.TRUE
                        and (complete is not None or space is not None) else None),
            "states": states,
            "edges": edges,
            "states_explored": graph.n_states,
            "edges_explored": graph.n_edges,
            "deadlock": deadlock.has_deadlock.to_json(),
            "deadlock_basis": deadlock.status.value,
            "deadlock_trace": list(deadlock.trace),
            "deadlock_marking": (net.format_marking(deadlock.marking)
                                 if deadlock.marking is not None else None),
            "quasi_live": live_data["quasi_live"],
            "live": live_data["live"],
            "quasi_live_transitions": live_data["quasi_live_transitions"],
            "live_transitions": live_data["live_transitions"],
            "reversible": live_data["reversible"],
            "home_markings": live_data["home_markings"],
            "well_formed": self.well_formedness.is_well_formed.to_json(),
            "techniques": self.techniques,
            # Without its wall time: the same net gives the same report.
            "commoner": {k: v for k, v in self.commoner.to_dict().items() if k != "seconds"},
            "rank_theorem": self.well_formedness.to_dict(),
            "invariants": self.invariants.to_dict(),
            "classification": self.classification.to_dict(),
            "queries": [
                {**q.to_dict(),
                 "marking": net.format_marking(q.marking) if q.marking is not None else None}
                for q in self.queries
            ],
        }


def verify_net(
    net: PetriNet,
    queries: Sequence[str] = (),
    limits: ExplorationLimits | None = None,
    progress: Callable[[Progress], None] | None = None,
    engine: str = "auto",
) -> VerificationReport:
    """Run every analysis on ``net``; see the module docstring for the order.

    Parameters
    ----------
    net : PetriNet
    queries : sequence of str
        Reachability queries (:func:`petrikit.query.parse_query`).
    limits : ExplorationLimits, optional
        The run's limits (default: the defaults of :mod:`petrikit.limits`). The explicit
        exploration takes them as they are; coverability, the semiflows and each query's
        distance-guided walk get the shares of ``limits.max_seconds`` that
        :mod:`petrikit.limits` lists.
    progress : callable, optional
        Called with a :class:`~petrikit.analysis.reachability.Progress` during the
        exploration.
    engine : str
        ``auto`` (default), ``explicit`` or ``symbolic``
        (:func:`petrikit.symbolic.engine.choose_engine`). With the symbolic set, deadlock,
        1-safety and liveness come from it (:mod:`petrikit.symbolic.decisions`) and only a
        prefix of the graph is explored, for ``--dot`` and the queries.

    Returns
    -------
    VerificationReport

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
    if queries:
        from petrikit.query import parse_query  # its parser only when there is a query

        for query in queries:
            parse_query(query, net)
    limits = limits or ExplorationLimits()
    invariants = invariant_analysis(
        net, max_seconds=share_of(limits.max_seconds, INVARIANTS_SHARE))
    # The semiflows, exact and needed for the report anyway, certify most bounded nets
    # without the LP (and without importing scipy.optimize).
    structural = structural_boundedness(net, invariants.p_semiflows.vectors)
    cover: CoverabilityResult | None = None
    bounded_technique = ("p-semiflows" if structural.message == SEMIFLOW_CERTIFICATE
                         else "structural-lp")
    if structural.is_structurally_bounded is Verdict.TRUE:
        bounded = Verdict.TRUE
    else:
        bounded_technique = "coverability"
        # Karp-Miller runs in Python: give it a share of the budget, and let the compiled
        # explorer settle a bounded net that it could not finish.
        from petrikit.analysis.coverability import coverability  # Karp-Miller: only here

        cover = coverability(net, max_seconds=share_of(limits.max_seconds, COVERABILITY_SHARE))
        bounded = cover.is_bounded
    space = None
    if engine != "explicit" and bounded is not Verdict.FALSE:
        from petrikit.symbolic.engine import choose_engine  # CUDD only when asked

        choice = choose_engine(net, engine, limits)
        space = choice.space if choice.engine == "symbolic" else None
    if bounded is Verdict.FALSE or space is not None:
        # The graph is infinite, or the symbolic set answers: explore a prefix of it (a
        # share of the state limit), for the nearest deadlock, the transitions it fires
        # and --dot.
        prefix_states = max(1, int(limits.max_states * UNBOUNDED_PREFIX_SHARE))
        graph = explore(net, replace(limits, max_states=prefix_states), progress)
    else:
        graph = explore(net, limits, progress)
    if bounded is Verdict.UNKNOWN and graph.is_complete:
        bounded, bounded_technique = Verdict.TRUE, "state-space"  # a finite graph
    if cover is None and graph.status is ExplorationStatus.TOKEN_LIMIT:
        # Markings past int64: the coverability tree, in Python integers, still gives the
        # exact bounds (and, on a bounded net, is the reachability set itself).
        from petrikit.analysis.coverability import coverability

        cover = coverability(net, max_seconds=share_of(limits.max_seconds, COVERABILITY_SHARE))
        if bounded is Verdict.UNKNOWN:
            bounded = cover.is_bounded
    evidence = Evidence(net, graph, limits, cover)
    commoner = evidence.commoner  # before the graph's verdicts: it needs no state space
    report_deadlock = decide_deadlock(evidence)
    report_liveness = decide_liveness(evidence, report_deadlock)
    safe = decide_one_safe(evidence)
    summary = None
    if space is not None:
        from petrikit.symbolic import decisions

        report_deadlock = decisions.deadlock_result(space)
        report_liveness = decisions.liveness_result(space, deadlock=report_deadlock)
        safe = decisions.one_safe_decision(space)
        summary = decisions.summary(space) if space.is_complete else None
    directed_seconds = share_of(limits.max_seconds, DIRECTED_WALK_SHARE)
    return VerificationReport(
        net=net,
        structural=structural,
        coverability=cover,
        bounded=bounded,
        graph=graph,
        deadlock=report_deadlock,
        liveness=report_liveness,
        safe=safe,
        invariants=invariants,
        classification=classify(net),
        queries=_check_queries(net, queries, graph, directed_seconds),
        commoner=commoner,
        well_formedness=rank_theorem(net, invariants),
        bounded_technique=bounded_technique,
        engine="symbolic" if space is not None else "explicit",
        symbolic=summary,
    )


def _word(value: bool | None, yes: str = "yes", no: str = "no") -> str:
    """A JSON verdict (true, false, null) in words."""
    return "unknown" if value is None else (yes if value else no)


def format_report(report: VerificationReport) -> str:
    """A human-readable summary of a report, read off its :meth:`~VerificationReport.to_dict`.

    Parameters
    ----------
    report : VerificationReport

    Returns
    -------
    str
        Several lines, without a final newline.
    """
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
    elif d["exploration"] != "complete":
        lines.append(f"  state space:  partial ({d['exploration']}): {d['states_explored']} "
                     f"states, {d['edges_explored']} edges explored")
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
    if d["techniques"]["live"]:
        live += f" [{d['techniques']['live']}]"
    if d["commoner"]["siphon"]:
        live += f"; siphon {{{', '.join(d['commoner']['siphon'])}}} holds no marked trap"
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
    if d["well_formed"] is not None:
        lines.append(f"  well-formed:  {_word(d['well_formed'])} [rank-theorem]")
    for q in d["queries"]:
        verdict = {True: "TRUE", False: "FALSE", None: "UNKNOWN"}[q["verdict"]]
        trace = f" via [{' '.join(q['trace'])}] -> {q['marking']}" if q["trace"] or q[
            "marking"] else ""
        lines.append(f"  query {q['query']}: {verdict} ({q['technique']}){trace}")
    return "\n".join(lines)


def _check_queries(net: PetriNet, queries: Sequence[str], graph: ReachabilityGraph,
                   directed_seconds: float) -> tuple[QueryResult, ...]:
    if not queries:
        return ()
    from petrikit.analysis.queries import check_query

    return tuple(check_query(net, q, graph, directed_seconds) for q in queries)
