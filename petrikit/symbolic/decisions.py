"""The symbolic set's verdicts in the structures the explicit engine returns.

``petrikit verify`` and ``petrikit mcc`` read deadlock, 1-safety and liveness from
:class:`~petrikit.analysis.deadlock.DeadlockResult`, :class:`~petrikit.analysis.properties.Decision`
and :class:`~petrikit.analysis.liveness.LivenessResult`; these functions fill the same
structures from a :class:`~petrikit.symbolic.image.SymbolicReachability`, so that a verdict
never depends on which command, or which engine, asked for it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from petrikit.analysis.deadlock import DeadlockResult
from petrikit.analysis.liveness import LivenessResult
from petrikit.analysis.properties import Decision
from petrikit.analysis.reachability import DecisionBasis
from petrikit.symbolic.answers import (
    count_edges,
    count_markings,
    count_states,
    dead_markings,
    has_deadlock,
    liveness,
    max_tokens_per_marking,
    place_maxima,
    quasi_live,
    witness,
)
from petrikit.symbolic.image import (
    LimitReached,
    SymbolicLimits,
    SymbolicReachability,
    SymbolicStatus,
)
from petrikit.verdict import Verdict

DECISION_DIAGRAMS = ("DECISION_DIAGRAMS",)
"""The contest's technique name for answers read off the symbolic set."""


def basis(space: SymbolicReachability) -> DecisionBasis:
    """The decision basis of verdicts read off ``space``.

    Parameters
    ----------
    space : SymbolicReachability

    Returns
    -------
    DecisionBasis
        ``COMPLETE``, ``TIME_LIMIT``, or ``MEMORY_LIMIT`` for the node and memory limits.
    """
    return {SymbolicStatus.COMPLETE: DecisionBasis.COMPLETE,
            SymbolicStatus.TIME_LIMIT: DecisionBasis.TIME_LIMIT}.get(
                space.status, DecisionBasis.MEMORY_LIMIT)


def deadlock_result(space: SymbolicReachability, limits: SymbolicLimits | None = None,
                    with_trace: bool = True) -> DeadlockResult:
    """Reachable deadlock, with a trace to a dead marking when there is one.

    Parameters
    ----------
    space : SymbolicReachability
        TRUE is decided on a partial set too; FALSE needs the complete one.
    limits : SymbolicLimits, optional
        For the witness search.
    with_trace : bool
        Search the witness (:func:`~petrikit.symbolic.answers.witness`); without it the
        marking and trace are left out (the MCC answer needs neither).

    Returns
    -------
    DeadlockResult
    """
    verdict = has_deadlock(space)
    if verdict is not Verdict.TRUE:
        return DeadlockResult(basis(space), verdict, 0, None, ())
    dead = dead_markings(space)
    n_dead = count_markings(space.sym, dead)
    if not with_trace:
        return DeadlockResult(basis(space), verdict, n_dead, None, ())
    try:
        found = witness(space, dead, limits)
    except LimitReached:
        found = None
    if found is None:  # a limit stopped the witness search: the verdict stands
        return DeadlockResult(basis(space), verdict, n_dead, None, ())
    return DeadlockResult(basis(space), verdict, n_dead, found.marking, found.trace)


def one_safe_decision(space: SymbolicReachability) -> Decision:
    """Whether no place ever holds more than one token.

    Parameters
    ----------
    space : SymbolicReachability

    Returns
    -------
    Decision
        FALSE already from a partial set that holds a marking with 2 tokens in a place.
    """
    sym = space.sym
    two = sym.bdd.false
    for enc in sym.encoding.places:
        two |= sym.at_least(enc.place, 2)
    if (space.reached & two) != sym.bdd.false:
        return Decision(Verdict.FALSE, DECISION_DIAGRAMS)
    if space.is_complete:
        return Decision(Verdict.TRUE, DECISION_DIAGRAMS)
    return Decision(Verdict.UNKNOWN)


def liveness_result(space: SymbolicReachability, limits: SymbolicLimits | None = None,
                    deadlock: DeadlockResult | None = None) -> LivenessResult:
    """Quasi-liveness and liveness from the symbolic set.

    Parameters
    ----------
    space : SymbolicReachability
    limits : SymbolicLimits, optional
        For the backward searches of liveness.
    deadlock : DeadlockResult, optional
        :func:`deadlock_result`, if already known.

    Returns
    -------
    LivenessResult
        ``technique`` is ``"decision-diagrams"`` when liveness was decided by the backward
        searches, ``"deadlock"`` or ``"dead-transition"`` when those settled it.
        Reversibility is known when the backward searches ran (TRUE: M0 is reachable from
        every reachable marking); home markings are not listed.
    """
    ids = space.sym.net.transition_ids
    quasi = quasi_live(space)
    values = list(quasi.values())
    is_quasi = (Verdict.TRUE if all(v is Verdict.TRUE for v in values)
                else Verdict.FALSE if Verdict.FALSE in values else Verdict.UNKNOWN)
    deadlock = deadlock or deadlock_result(space, limits, with_trace=False)
    live = dict.fromkeys(ids, Verdict.UNKNOWN)
    is_live, technique, reversible = Verdict.UNKNOWN, "", Verdict.UNKNOWN
    if deadlock.has_deadlock is Verdict.TRUE:
        live = dict.fromkeys(ids, Verdict.FALSE)
        is_live, technique = Verdict.FALSE, "deadlock"
    elif is_quasi is Verdict.FALSE:
        live.update({t: Verdict.FALSE for t, v in quasi.items() if v is Verdict.FALSE})
        is_live, technique = Verdict.FALSE, "dead-transition"
    elif space.is_complete:
        answer = liveness(space, limits)
        live, is_live, reversible = answer.live, answer.is_live, answer.is_reversible
        technique = "decision-diagrams" if is_live.is_known else ""
    return LivenessResult(
        status=basis(space), quasi_live=quasi, live=live, is_quasi_live=is_quasi,
        is_live=is_live, is_reversible=reversible, home_states=(),
        n_bottom_components=None, technique=technique)


def max_token_in_place(space: SymbolicReachability) -> int:
    """Largest token count of any place over the reachable markings (complete set).

    Parameters
    ----------
    space : SymbolicReachability
        The reachable set (complete).

    Returns
    -------
    int
        Tokens.
    """
    return int(np.max(place_maxima(space), initial=0))


@dataclass(frozen=True)
class SymbolicSummary:
    """The StateSpace figures of a complete symbolic set, for reports.

    Attributes
    ----------
    states : int
    edges : int
        (marking, enabled transition) pairs.
    place_bounds : dict of str to int
        Largest token count of each place [tokens].
    max_tokens_per_marking : int
    seconds : float
        Wall time of the fixpoint [s].
    """

    states: int
    edges: int
    place_bounds: dict[str, int]
    max_tokens_per_marking: int
    seconds: float


def summary(space: SymbolicReachability) -> SymbolicSummary:
    """The figures of a complete symbolic set.

    Parameters
    ----------
    space : SymbolicReachability
        Complete.

    Returns
    -------
    SymbolicSummary
    """
    maxima = place_maxima(space)
    return SymbolicSummary(
        states=count_states(space), edges=count_edges(space),
        place_bounds={p: int(maxima[i]) for i, p in enumerate(space.sym.net.place_ids)},
        max_tokens_per_marking=max_tokens_per_marking(space), seconds=space.seconds)
