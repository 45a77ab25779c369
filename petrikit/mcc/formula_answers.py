"""Answers to the MCC formula examinations: UpperBounds and the two reachability ones."""

from __future__ import annotations

import numpy as np

from petrikit.analysis.queries import Technique, decide_reachable
from petrikit.analysis.state_equation import max_linear
from petrikit.errors import QueryError
from petrikit.formula import (
    AllGlobally,
    Not,
    PathFormula,
    PlaceBound,
    check_names,
    evaluate_int,
)
from petrikit.mcc.context import EXPLICIT, Answer, ExaminationError, ModelContext
from petrikit.mcc.formulas import Property, read_properties
from petrikit.verdict import Verdict


def answer_formulas(context: ModelContext, examination: str) -> list[Answer]:
    """Answer every property of ``<model_dir>/<examination>.xml``.

    Parameters
    ----------
    context : ModelContext
        The net and its shared analyses; ``model_dir`` must be set.
    examination : str
        ``'UpperBounds'``, ``'ReachabilityCardinality'`` or ``'ReachabilityFireability'``.

    Returns
    -------
    list of Answer
        One per property, in file order.

    Raises
    ------
    ExaminationError
        If the model folder or the examination file is missing.
    QueryError
        If the file is not well-formed XML or not a ``<property-set>`` (a bad formula, or
        one naming a node the net lacks, answers CANNOT_COMPUTE with its ``reason``).
    """
    if context.model_dir is None:
        raise ExaminationError(f"{examination} needs the model folder with {examination}.xml")
    path = context.model_dir / f"{examination}.xml"
    if not path.is_file():
        raise ExaminationError(f"{path}: examination file not found")
    answer = _upper_bound if examination == "UpperBounds" else _reachability
    if context.uses_symbolic:
        from petrikit.mcc.symbolic_answers import answer_formula  # dd only when used

        answer = answer_formula
    answers = []
    for prop in read_properties(path, strict=False):
        # One bad formula answers CANNOT_COMPUTE for itself; the others are still answered.
        if prop.formula is None:
            answers.append(Answer(examination, prop.id, None, reason=prop.error))
            continue
        try:
            check_names(prop.formula, context.net)
            answers.append(answer(context, examination, prop, prop.formula))
        except QueryError as err:
            answers.append(Answer(examination, prop.id, None,
                                  reason=f"{path}: property '{prop.id}': {err}"))
    return answers


def _upper_bound(context: ModelContext, examination: str, prop: Property,
                 bound: PathFormula) -> Answer:
    if not isinstance(bound, PlaceBound):
        raise QueryError(f"property '{prop.id}': an {examination} formula is a <place-bound>")
    expr_max = max(int(evaluate_int(bound, context.net, s).max(initial=0))
                   for s in context.samples())
    if context.complete:
        return Answer(examination, prop.id, expr_max, EXPLICIT)
    upper = _state_equation_max(context, bound.places)
    if upper is not None and upper == expr_max:
        return Answer(examination, prop.id, expr_max, ("STATE_EQUATION", "RANDOM_WALK"))
    return Answer(examination, prop.id, None)


# How each route of decide_reachable is named in the contest's TECHNIQUES field.
_TECHNIQUES = {Technique.EXPLICIT: ("EXPLICIT",), Technique.RANDOM_WALK: ("RANDOM_WALK",),
               Technique.BOOLEAN_SKELETON: ("SAT_SMT",),
               Technique.STATE_EQUATION: ("STATE_EQUATION",),
               Technique.DIRECTED_WALK: ("DIRECTED_WALK",)}


def _reachability(context: ModelContext, examination: str, prop: Property,
                  formula: PathFormula) -> Answer:
    if isinstance(formula, PlaceBound):
        raise QueryError(f"property '{prop.id}': an {examination} formula is EF or AG")
    universal = isinstance(formula, AllGlobally)
    # AG phi is decided as not EF (not phi).
    target = Not(formula.formula) if universal else formula.formula
    decided = decide_reachable(
        context.net, target, context.graph,
        walks=None if context.complete else context.walks,
        with_trace=False, cache=context.formula_cache,
        directed_seconds=context.directed_seconds,
    )
    verdict = decided.reachable.negated() if universal else decided.reachable
    if verdict is Verdict.UNKNOWN:
        return Answer(examination, prop.id, None)
    return Answer(examination, prop.id, verdict is Verdict.TRUE, _TECHNIQUES[decided.technique])


def _state_equation_max(context: ModelContext, places: tuple[str, ...]) -> int | None:
    coefficients = np.zeros(context.net.n_places, dtype=np.int64)
    for place in places:
        coefficients[context.net.place_index(place)] += 1
    result = max_linear(context.net, coefficients, integer=True)
    return int(result.bound) if result.status == "bounded" and result.bound is not None else None
