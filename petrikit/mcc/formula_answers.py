"""Answers to the MCC formula examinations: UpperBounds and the two reachability ones."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from petrikit.analysis.directed import directed_witness, is_propositionally_unsatisfiable
from petrikit.analysis.queries import state_equation_refutes
from petrikit.errors import QueryError
from petrikit.mcc.formulas import (
    AllGlobally,
    Not,
    Property,
    check_names,
    evaluate,
    evaluate_int,
    read_properties,
)

if TYPE_CHECKING:
    from petrikit.mcc.examinations import Answer, ModelContext


def answer_formulas(context: ModelContext, examination: str) -> list[Answer]:
    """Answer every property of ``<model_dir>/<examination>.xml``."""
    from petrikit.mcc.examinations import ExaminationError

    if context.model_dir is None:
        raise ExaminationError(f"{examination} needs the model folder with {examination}.xml")
    path = context.model_dir / f"{examination}.xml"
    if not path.is_file():
        raise ExaminationError(f"{path}: examination file not found")
    properties = read_properties(path)
    for prop in properties:
        try:
            check_names(prop.formula, context.net)
        except QueryError as err:
            raise QueryError(f"{path}: property '{prop.id}': {err}") from None
    answer = _upper_bound if examination == "UpperBounds" else _reachability
    return [answer(context, examination, prop) for prop in properties]


def _upper_bound(context: ModelContext, examination: str, prop: Property) -> Answer:
    from petrikit.mcc.examinations import EXPLICIT, Answer

    expr_max = max(int(evaluate_int(prop.formula, context.net, s).max(initial=0))
                   for s in context.samples())
    if context.complete:
        return Answer(examination, prop.id, expr_max, EXPLICIT)
    upper = _state_equation_max(context, prop.bound_places)
    if upper is not None and upper == expr_max:
        return Answer(examination, prop.id, expr_max, ("STATE_EQUATION", "RANDOM_WALK"))
    return Answer(examination, prop.id, None)


def _reachability(context: ModelContext, examination: str, prop: Property) -> Answer:
    from petrikit.mcc.examinations import EXPLICIT, Answer

    universal = isinstance(prop.formula, AllGlobally)
    # AG phi is decided as not EF (not phi).
    target = Not(prop.state_formula) if universal else prop.state_formula
    found_in_graph = bool(evaluate(target, context.net, context.graph.markings,
                                   context.formula_cache).any())
    if found_in_graph or context.complete:
        return Answer(examination, prop.id, found_in_graph != universal, EXPLICIT)
    if evaluate(target, context.net, context.walks.markings).any():
        return Answer(examination, prop.id, not universal, ("RANDOM_WALK",))
    if is_propositionally_unsatisfiable(target):
        return Answer(examination, prop.id, universal, ("SAT_SMT",))
    if state_equation_refutes(context.net, target):
        return Answer(examination, prop.id, universal, ("STATE_EQUATION",))
    if directed_witness(context.net, target, max_seconds=context.directed_seconds) is not None:
        return Answer(examination, prop.id, not universal, ("DIRECTED_WALK",))
    return Answer(examination, prop.id, None)


def _state_equation_max(context: ModelContext, places: tuple[str, ...]) -> int | None:
    from petrikit.analysis.state_equation import max_linear

    coefficients = np.zeros(context.net.n_places, dtype=np.int64)
    for place in places:
        coefficients[context.net.place_index(place)] += 1
    result = max_linear(context.net, coefficients, integer=True)
    return int(result.bound) if result.status == "bounded" else None
