"""Answers to the Model Checking Contest examinations, exact or honestly undecided.

The main route is the explicit state space. When a limit stops it, each examination falls
back to what can still be proved: witnesses from the explored part and from random walks
(they prove reachability), and the state equation or place invariants (they prove
unreachability and upper bounds). What neither settles is answered ``None`` and printed
as ``CANNOT_COMPUTE``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np

from petrikit.analysis.properties import decide_deadlock, decide_liveness, decide_one_safe
from petrikit.analysis.reachability import (
    DecisionBasis,
    ExplorationLimits,
    Progress,
    ReachabilityGraph,
)
from petrikit.mcc.context import (
    EXPLICIT,
    PARTIAL,
    Answer,
    ExaminationError,
    ModelContext,
)
from petrikit.mcc.formula_answers import answer_formulas
from petrikit.net import PetriNet
from petrikit.verdict import Verdict

EXAMINATIONS: tuple[str, ...] = (
    "StateSpace",
    "ReachabilityDeadlock",
    "OneSafe",
    "QuasiLiveness",
    "Liveness",
    "StableMarking",
    "UpperBounds",
    "ReachabilityCardinality",
    "ReachabilityFireability",
)
FORMULA_EXAMINATIONS = ("UpperBounds", "ReachabilityCardinality", "ReachabilityFireability")
NOT_COMPETING: tuple[str, ...] = (
    "LTLFireability", "LTLCardinality", "CTLFireability", "CTLCardinality",
)
"""Contest examinations petrikit does not take part in: answered ``DO_NOT_COMPETE``."""


def answer_examination(context: ModelContext, examination: str) -> list[Answer]:
    """All answer lines of one examination for the context's net.

    Parameters
    ----------
    context : ModelContext
    examination : str
        One of :data:`EXAMINATIONS`.

    Returns
    -------
    list of Answer

    Raises
    ------
    ExaminationError
        For an unknown examination or a missing formula file.
    """
    if examination in NOT_COMPETING:
        return [Answer(examination, examination, None, competes=False)]
    if examination not in EXAMINATIONS:
        raise ExaminationError(
            f"unknown examination '{examination}'; known: {', '.join(EXAMINATIONS)}"
        )
    if examination in FORMULA_EXAMINATIONS:
        return answer_formulas(context, examination)
    if context.uses_symbolic:
        from petrikit.mcc.symbolic_answers import answer_global  # CUDD only when used

        return answer_global(context, examination)
    return _GLOBAL[examination](context)


def _state_space(context: ModelContext) -> list[Answer]:
    keys = ("STATES", "TRANSITIONS", "MAX_TOKEN_IN_PLACE", "MAX_TOKEN_PER_MARKING")
    if not context.complete:
        return [Answer("StateSpace", key, None) for key in keys]
    graph, bounds = context.graph, context.bounds
    values = (graph.n_states, graph.n_edges, bounds.max_tokens_in_place,
              bounds.max_tokens_per_marking)
    return [Answer("StateSpace", key, int(v), EXPLICIT) for key, v in zip(keys, values,
                                                                         strict=True)]


def _techniques(basis: DecisionBasis) -> tuple[str, ...]:
    return {DecisionBasis.COMPLETE: EXPLICIT, DecisionBasis.RANDOM_WALK: ("RANDOM_WALK",),
            DecisionBasis.STRUCTURAL: ("STRUCTURAL",),
            DecisionBasis.COVERABILITY: ("COVERABILITY",)}.get(basis, ("EXPLICIT_PARTIAL",))


# The contest's name for siphon/trap arguments (Commoner's theorem).
_TOPOLOGICAL = ("TOPOLOGICAL",)


def _answer(name: str, verdict: Verdict, techniques: tuple[str, ...]) -> list[Answer]:
    if verdict is Verdict.UNKNOWN:
        return [Answer(name, name, None)]
    return [Answer(name, name, verdict is Verdict.TRUE, techniques)]


def _deadlock(context: ModelContext) -> list[Answer]:
    result = decide_deadlock(context.evidence)
    # A dead state of the explored part is as explicit as the complete graph.
    techniques = (_techniques(result.status) if result.status in (
        DecisionBasis.RANDOM_WALK, DecisionBasis.STRUCTURAL) else EXPLICIT)
    return _answer("ReachabilityDeadlock", result.has_deadlock, techniques)


def _one_safe(context: ModelContext) -> list[Answer]:
    decision = decide_one_safe(context.evidence)
    return _answer("OneSafe", decision.verdict, decision.techniques)


def _quasi_liveness(context: ModelContext) -> list[Answer]:
    result = decide_liveness(context.evidence)
    techniques = (EXPLICIT if result.status is DecisionBasis.COMPLETE
                  else _TOPOLOGICAL if result.status is DecisionBasis.STRUCTURAL else PARTIAL)
    return _answer("QuasiLiveness", result.is_quasi_live, techniques)


def _liveness(context: ModelContext) -> list[Answer]:
    deadlock = decide_deadlock(context.evidence)
    result = decide_liveness(context.evidence, deadlock)
    techniques: tuple[str, ...] = PARTIAL
    if result.technique == "commoner":
        techniques = _TOPOLOGICAL
    elif result.status is DecisionBasis.COMPLETE and context.graph.has_edges:
        techniques = EXPLICIT
    else:
        if deadlock.has_deadlock is Verdict.TRUE:
            techniques = _techniques(deadlock.status)
    return _answer("Liveness", result.is_live, techniques)


def _stable_marking(context: ModelContext) -> list[Answer]:
    name = "StableMarking"
    if context.complete:
        return [Answer(name, name, bool(len(context.bounds.stable_places)), EXPLICIT)]
    # A place that changes in the known reachable markings is not stable; if every place
    # changes, no place is.
    samples = context.samples()
    varies = np.zeros(context.net.n_places, dtype=bool)
    m0 = context.net.initial_marking
    for sample in samples:
        varies |= np.any(sample != m0, axis=0)
    if varies.all():
        return [Answer(name, name, False, PARTIAL)]
    # A place untouched by every transition's net effect keeps its initial marking.
    if np.any(np.all(context.net.incidence == 0, axis=1)):
        return [Answer(name, name, True, ("STRUCTURAL",))]
    return [Answer(name, name, None)]


_GLOBAL: dict[str, Callable[[ModelContext], list[Answer]]] = {
    "StateSpace": _state_space,
    "ReachabilityDeadlock": _deadlock,
    "OneSafe": _one_safe,
    "QuasiLiveness": _quasi_liveness,
    "Liveness": _liveness,
    "StableMarking": _stable_marking,
}


def answer_examinations(
    net: PetriNet,
    examinations: Sequence[str],
    model_dir: Path | None = None,
    limits: ExplorationLimits | None = None,
    progress: Callable[[Progress], None] | None = None,
    explored: Callable[[ReachabilityGraph], None] | None = None,
    engine: str = "auto",
) -> list[Answer]:
    """Answer several examinations of one net, sharing one exploration.

    Parameters
    ----------
    net : PetriNet
    examinations : sequence of str
        Each one of :data:`EXAMINATIONS`.
    model_dir : Path, optional
        The MCC model folder, needed by the formula examinations.
    limits : ExplorationLimits, optional
        The run's limits (default: :mod:`petrikit.limits`); the LP bounds and the directed
        walks get shares of ``max_seconds``.
    progress : callable, optional
        Called with a :class:`~petrikit.analysis.reachability.Progress` while exploring.
    explored : callable, optional
        Called once with the reachability graph when an examination explored one (complete
        or stopped by a limit), so that a caller can report how far it got.
    engine : str
        ``auto`` (default), ``explicit`` or ``symbolic``: explicit while the state space
        fits the limits, symbolic beyond (:func:`petrikit.symbolic.engine.choose_engine`).

    Returns
    -------
    list of Answer
        In the order of ``examinations``.

    Raises
    ------
    ExaminationError
        For an unknown examination or a missing formula file.
    """
    needs_edges = "Liveness" in examinations
    limits = limits or ExplorationLimits(store_edges=needs_edges)
    if limits.store_edges != needs_edges:
        limits = replace(limits, store_edges=needs_edges)
    context = ModelContext(net, model_dir, limits, progress, engine=engine)
    answers: list[Answer] = []
    for examination in examinations:
        answers.extend(answer_examination(context, examination))
    if explored is not None and "graph" in vars(context):  # the cached exploration ran
        explored(context.graph)
    return answers
