"""MCC answer lines read off the symbolic reachable set (``--engine symbolic``, or ``auto``
beyond the explicit limits).

The verdicts come from :mod:`petrikit.symbolic.decisions`, the structures ``verify`` reads
too; every line says ``TECHNIQUES DECISION_DIAGRAMS``. A limit, or a net the engine cannot
encode, answers CANNOT_COMPUTE with the reason.
"""

from __future__ import annotations

import numpy as np

from petrikit.analysis.properties import Evidence
from petrikit.errors import QueryError
from petrikit.formula import AllGlobally, PathFormula, PlaceBound, TokenCount, linear_form
from petrikit.mcc.context import Answer, ModelContext
from petrikit.mcc.formulas import Property
from petrikit.symbolic.answers import (
    FormulaBuilder,
    count_edges,
    count_states,
    exists_reachable,
    max_linear,
    max_tokens_per_marking,
    quasi_live,
    stable_places,
)
from petrikit.symbolic.decisions import (
    DECISION_DIAGRAMS,
    deadlock_result,
    liveness_result,
    max_token_in_place,
    one_safe_decision,
)
from petrikit.symbolic.engine import symbolic_limits
from petrikit.symbolic.image import LimitReached, SymbolicReachability
from petrikit.verdict import Verdict

STATE_SPACE_KEYS = ("STATES", "TRANSITIONS", "MAX_TOKEN_IN_PLACE", "MAX_TOKEN_PER_MARKING")
_TOPOLOGICAL = ("TOPOLOGICAL",)


def _why(context: ModelContext) -> str:
    choice = context.engine_choice
    if choice.space is None:
        return choice.reason
    return choice.space.reason or "the symbolic set is partial"


def _space(context: ModelContext) -> SymbolicReachability | None:
    return context.engine_choice.space


def _verdict(context: ModelContext, name: str, verdict: Verdict,
             techniques: tuple[str, ...] = DECISION_DIAGRAMS) -> list[Answer]:
    if verdict is Verdict.UNKNOWN:
        return [Answer(name, name, None, reason=_why(context))]
    return [Answer(name, name, verdict is Verdict.TRUE, techniques)]


def answer_global(context: ModelContext, examination: str) -> list[Answer]:
    """The answer lines of one global examination from the symbolic set.

    Parameters
    ----------
    context : ModelContext
        Its ``engine_choice`` is symbolic.
    examination : str
        ``StateSpace``, ``ReachabilityDeadlock``, ``OneSafe``, ``QuasiLiveness``,
        ``Liveness`` or ``StableMarking``.

    Returns
    -------
    list of Answer
    """
    space = _space(context)
    if examination == "StateSpace":
        if space is None or not space.is_complete:
            return [Answer(examination, key, None, reason=_why(context))
                    for key in STATE_SPACE_KEYS]
        values = (count_states(space), count_edges(space), max_token_in_place(space),
                  max_tokens_per_marking(space))
        return [Answer(examination, key, int(v), DECISION_DIAGRAMS)
                for key, v in zip(STATE_SPACE_KEYS, values, strict=True)]
    if space is None:
        return [Answer(examination, examination, None, reason=_why(context))]
    limits = symbolic_limits(context.limits)
    if examination == "ReachabilityDeadlock":
        found = deadlock_result(space, limits, with_trace=False)  # the line needs no trace
        return _verdict(context, examination, found.has_deadlock)
    if examination == "OneSafe":
        return _verdict(context, examination, one_safe_decision(space).verdict)
    if examination == "QuasiLiveness":
        quasi = list(quasi_live(space).values())
        verdict = (Verdict.TRUE if all(v is Verdict.TRUE for v in quasi)
                   else Verdict.FALSE if Verdict.FALSE in quasi else Verdict.UNKNOWN)
        return _verdict(context, examination, verdict)
    if examination == "Liveness":
        result = liveness_result(space, limits)
        if result.is_live.is_known:
            return _verdict(context, examination, result.is_live)
        # The backward searches ran out: Commoner's theorem may still decide it.
        commoner = Evidence(context.net, None, context.limits).commoner
        if commoner.is_live.is_known:
            return _verdict(context, examination, commoner.is_live, _TOPOLOGICAL)
        return [Answer(examination, examination, None,
                       reason="liveness: the symbolic backward searches did not finish")]
    if examination == "StableMarking":
        if not space.is_complete:
            return [Answer(examination, examination, None, reason=_why(context))]
        return _verdict(context, examination, Verdict.of(bool(stable_places(space))))
    raise ValueError(f"not a global examination: {examination}")


def _builder(context: ModelContext, space: SymbolicReachability) -> FormulaBuilder:
    builder = context.symbolic_cache.get("formulas")
    if builder is None:
        builder = context.symbolic_cache["formulas"] = FormulaBuilder(space)
    return builder


def answer_formula(context: ModelContext, examination: str, prop: Property,
                   formula: PathFormula) -> Answer:
    """One formula's answer line from the symbolic set.

    Parameters
    ----------
    context : ModelContext
    examination : str
    prop : Property
    formula : PathFormula
        Its names checked against the net.

    Returns
    -------
    Answer

    Raises
    ------
    QueryError
        If the formula is of the wrong kind for the examination.
    """
    space = _space(context)
    if examination == "UpperBounds":
        if not isinstance(formula, PlaceBound):
            raise QueryError(f"property '{prop.id}': an {examination} formula is a "
                             "<place-bound>")
        if space is None or not space.is_complete:
            return Answer(examination, prop.id, None, reason=_why(context))
        coefficients, _ = linear_form(TokenCount(formula.places), context.net)
        best = max_linear(space.sym, space.reached, np.asarray(coefficients))
        return Answer(examination, prop.id, int(best or 0), DECISION_DIAGRAMS)
    if isinstance(formula, PlaceBound):
        raise QueryError(f"property '{prop.id}': an {examination} formula is EF or AG")
    if space is None:
        return Answer(examination, prop.id, None, reason=_why(context))
    universal = isinstance(formula, AllGlobally)
    try:
        target = _builder(context, space).build(formula.formula)
    except LimitReached as limit:
        return Answer(examination, prop.id, None, reason=limit.reason)
    # AG phi is not EF (not phi).
    reachable = exists_reachable(space, ~target if universal else target)
    verdict = reachable.negated() if universal else reachable
    if verdict is Verdict.UNKNOWN:
        return Answer(examination, prop.id, None, reason=_why(context))
    return Answer(examination, prop.id, verdict is Verdict.TRUE, DECISION_DIAGRAMS)
