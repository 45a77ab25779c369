"""EF / AG reachability queries over linear predicates, with a witness or counterexample.

The state equation M = M0 + C x (x >= 0 integer) refutes a query before any search: if no
solution satisfies the target predicate, no reachable marking does. Otherwise the
reachability graph decides, and a TRUE EF (or FALSE AG) comes with a shortest firing
sequence to a marking that shows it.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Any

import numpy as np

from petrikit.analysis.directed import directed_witness, is_propositionally_unsatisfiable
from petrikit.analysis.reachability import ReachabilityGraph
from petrikit.analysis.simulation import WalkSample
from petrikit.analysis.state_equation import state_equation_feasible
from petrikit.errors import FormulaTooLargeError
from petrikit.formula import AllGlobally, Not, StateFormula, evaluate
from petrikit.limits import DEFAULT_MAX_SECONDS, DIRECTED_WALK_SHARE
from petrikit.linear_dnf import to_linear_dnf
from petrikit.net import PetriNet
from petrikit.query import format_predicate, parse_query
from petrikit.verdict import Verdict


class Technique(enum.StrEnum):
    """How a reachability question was decided."""

    EXPLICIT = "explicit"
    RANDOM_WALK = "random_walk"
    BOOLEAN_SKELETON = "boolean_skeleton"
    STATE_EQUATION = "state_equation"
    DIRECTED_WALK = "directed_walk"
    NONE = "none"


@dataclass(frozen=True)
class QueryResult:
    """The verdict of one query.

    Attributes
    ----------
    query : str
        The query as parsed, re-printed.
    verdict : Verdict
        TRUE / FALSE, or UNKNOWN when a partial graph and the state equation do not settle it.
    technique : Technique
        ``BOOLEAN_SKELETON`` (the predicate is false whatever its atoms are),
        ``STATE_EQUATION``, ``EXPLICIT`` or ``DIRECTED_WALK`` (a witness found by
        :func:`petrikit.analysis.directed.directed_witness` beyond a partial graph), or
        ``NONE`` for UNKNOWN.
    trace : tuple of str
        Witness (EF TRUE) or counterexample (AG FALSE) firing sequence; empty otherwise.
    marking : np.ndarray or None, shape (n_places,), tokens
        The marking at the end of ``trace``.
    """

    query: str
    verdict: Verdict
    technique: Technique
    trace: tuple[str, ...]
    marking: np.ndarray | None

    def to_dict(self) -> dict[str, Any]:
        """The result as JSON-ready data.

        Returns
        -------
        dict
            ``query``, ``verdict`` (true, false or null), ``technique``, ``trace`` and
            ``marking`` (tokens per place in net order, or null).
        """
        return {"query": self.query, "verdict": self.verdict.to_json(),
                "technique": self.technique.value, "trace": list(self.trace),
                "marking": None if self.marking is None else [int(v) for v in self.marking]}


# The formula module writes equality as "=", the solver interface as "==".
_SOLVER_COMPARISON = {"=": "=="}


def state_equation_refutes(net: PetriNet, predicate: StateFormula) -> bool:
    """Whether no solution of the state equation satisfies ``predicate`` (a proof).

    Parameters
    ----------
    net : PetriNet
    predicate : StateFormula

    Returns
    -------
    bool
        True when the state equation proves that no reachable marking satisfies
        ``predicate``; False when it proves nothing (which is not a verdict).
    """
    try:
        dnf = to_linear_dnf(predicate, net)
    except FormulaTooLargeError:
        return False  # too large to refute this way, which proves nothing
    for conjunction in dnf:
        constraints = [(c.vector, _SOLVER_COMPARISON.get(c.comparison, c.comparison),
                        c.constant) for c in conjunction]
        if state_equation_feasible(net, constraints).status != "infeasible":
            return False
    return True


@dataclass(frozen=True)
class ReachabilityVerdict:
    """Whether some reachable marking satisfies a target predicate, and how it was decided.

    Attributes
    ----------
    reachable : Verdict
        UNKNOWN when nothing below settles it.
    technique : Technique
        ``NONE`` exactly when ``reachable`` is UNKNOWN.
    trace : tuple of str
        A firing sequence to a satisfying marking (when reachable and asked for).
    marking : np.ndarray or None, shape (n_places,), tokens
    """

    reachable: Verdict
    technique: Technique
    trace: tuple[str, ...] = ()
    marking: np.ndarray | None = None

    def to_dict(self) -> dict[str, Any]:
        """The verdict as JSON-ready data.

        Returns
        -------
        dict
            ``reachable`` (true, false or null), ``technique``, ``trace``, ``marking``
            (tokens per place in net order, or null).
        """
        return {"reachable": self.reachable.to_json(), "technique": self.technique.value,
                "trace": list(self.trace),
                "marking": None if self.marking is None else [int(v) for v in self.marking]}


def decide_reachable(
    net: PetriNet,
    target: StateFormula,
    graph: ReachabilityGraph | None,
    walks: WalkSample | None = None,
    refute_first: bool = False,
    with_trace: bool = True,
    cache: dict | None = None,
    directed_seconds: float = DEFAULT_MAX_SECONDS * DIRECTED_WALK_SHARE,
) -> ReachabilityVerdict:
    """EF ``target``, decided by every means petrikit has, cheapest sound step first.

    The graph decides when a marking in it satisfies the target, or when it is complete;
    random walks give witnesses; the boolean skeleton and the state equation refute; a
    distance-guided walk searches for a witness last. ``refute_first`` runs the two
    refutations before looking at the graph (``verify`` reports them as such); ``cache`` is
    the evaluation cache for ``graph.markings`` (see :func:`petrikit.formula.evaluate`).

    Parameters
    ----------
    net : PetriNet
    target : StateFormula
        The predicate some reachable marking should satisfy.
    graph : ReachabilityGraph or None
        The explored state space, complete or partial, if any.
    walks : WalkSample, optional
        Random walks, whose markings are reachable.
    refute_first : bool
        Try the two refutations before the graph.
    with_trace : bool
        Build the firing sequence to an explicit witness.
    cache : dict, optional
        Evaluation cache for ``graph.markings``.
    directed_seconds : float
        Budget of the distance-guided search [s]; by default the
        :data:`petrikit.limits.DIRECTED_WALK_SHARE` of the default run (20 s).

    Returns
    -------
    ReachabilityVerdict
    """
    def refuted() -> ReachabilityVerdict | None:
        if is_propositionally_unsatisfiable(target):
            return ReachabilityVerdict(Verdict.FALSE, Technique.BOOLEAN_SKELETON)
        if state_equation_refutes(net, target):
            return ReachabilityVerdict(Verdict.FALSE, Technique.STATE_EQUATION)
        return None

    if refute_first and (verdict := refuted()) is not None:
        return verdict
    if graph is not None:
        hits = np.flatnonzero(evaluate(target, net, graph.markings, cache))
        if hits.size:
            # BFS numbering: the lowest index is nearest M0.
            state = int(hits[0])
            if not with_trace:
                return ReachabilityVerdict(Verdict.TRUE, Technique.EXPLICIT)
            return ReachabilityVerdict(Verdict.TRUE, Technique.EXPLICIT, graph.trace(state),
                                       graph.marking(state))
        if graph.is_complete:
            return ReachabilityVerdict(Verdict.FALSE, Technique.EXPLICIT)
    if walks is not None:
        rows = np.flatnonzero(evaluate(target, net, walks.markings))
        if rows.size:
            row = int(rows[0])
            return ReachabilityVerdict(Verdict.TRUE, Technique.RANDOM_WALK, walks.trace(row),
                                       walks.markings[row].copy())
    if not refute_first and (verdict := refuted()) is not None:
        return verdict
    witness = directed_witness(net, target, max_seconds=directed_seconds)
    if witness.found:
        return ReachabilityVerdict(Verdict.TRUE, Technique.DIRECTED_WALK, witness.trace,
                                   witness.marking)
    return ReachabilityVerdict(Verdict.UNKNOWN, Technique.NONE)


def check_query(net: PetriNet, query: str, graph: ReachabilityGraph | None,
                directed_seconds: float = DEFAULT_MAX_SECONDS * DIRECTED_WALK_SHARE,
                ) -> QueryResult:
    """Decide ``EF pred`` or ``AG pred`` (see :func:`petrikit.query.parse_query`).

    Parameters
    ----------
    net : PetriNet
    query : str
        E.g. ``"EF P6 >= 1 and P2 = 0"``.
    graph : ReachabilityGraph or None
        The explored state space, if any; partial graphs give witnesses only.
    directed_seconds : float
        Budget of the distance-guided witness search [s] (see :func:`decide_reachable`).

    Returns
    -------
    QueryResult

    Raises
    ------
    QueryError
        If the query does not parse or names a node the net lacks.

    Examples
    --------
    >>> from petrikit.analysis.reachability import explore
    >>> from petrikit.models import carry_feedback
    >>> net = carry_feedback()
    >>> check_query(net, "AG P0 + P1 = 1", explore(net)).verdict.value
    'true'
    >>> result = check_query(net, "EF P4 >= 1 and P8 >= 1", explore(net))
    >>> result.verdict.value, result.trace
    ('true', ('t1', 't2', 't3', 't4', 't6', 't0', 't1'))
    """
    parsed = parse_query(query, net)
    universal = isinstance(parsed, AllGlobally)
    shown = ("AG " if universal else "EF ") + format_predicate(parsed.formula)
    target = Not(parsed.formula) if universal else parsed.formula
    decided = decide_reachable(net, target, graph, refute_first=True,
                               directed_seconds=directed_seconds)
    verdict = decided.reachable.negated() if universal else decided.reachable
    return QueryResult(shown, verdict, decided.technique, decided.trace, decided.marking)
