"""State and path formulas over a net's markings: the AST, its names, its evaluation.

One immutable AST of frozen dataclasses serves the user query language
(:mod:`petrikit.query`) and the Model Checking Contest formula files
(:mod:`petrikit.mcc.formulas`):

* integer expressions: :class:`TokenCount`, :class:`IntConstant`, :class:`Sum`,
  :class:`Scaled`;
* state formulas: :class:`Comparison`, :class:`Fireable`, :class:`And`, :class:`Or`,
  :class:`Not`, :class:`BoolConstant`;
* path formulas: :class:`ExistsFinally` (EF), :class:`AllGlobally` (AG) and
  :class:`PlaceBound` (the maximum of a token count over the reachable markings).

A state formula is evaluated on a whole matrix of markings at once (:func:`evaluate`);
:mod:`petrikit.linear_dnf` rewrites it into linear constraints for the state equation.
See docs/pnml_and_queries.md.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from petrikit.errors import NetDefinitionError, QueryError
from petrikit.net import PetriNet

COMPARISONS = ("<=", "<", ">=", ">", "=", "!=")
NEGATED_COMPARISON = {"<=": ">", "<": ">=", ">=": "<", ">": "<=", "=": "!=", "!=": "="}


# -- the AST ----------------------------------------------------------------------------
@dataclass(frozen=True)
class TokenCount:
    """Total tokens in the given places: sum of M(p) over ``places``."""

    places: tuple[str, ...]


@dataclass(frozen=True)
class IntConstant:
    """An integer literal."""

    value: int


@dataclass(frozen=True)
class Sum:
    """The sum of integer expressions."""

    operands: tuple[IntExpr, ...]


@dataclass(frozen=True)
class Scaled:
    """An integer coefficient times an integer expression (keeps expressions linear)."""

    coefficient: int
    operand: IntExpr


IntExpr = TokenCount | IntConstant | Sum | Scaled


@dataclass(frozen=True)
class Comparison:
    """``left op right`` with op one of ``<=, <, >=, >, =, !=``."""

    left: IntExpr
    op: str
    right: IntExpr

    def __post_init__(self) -> None:
        if self.op not in COMPARISONS:
            raise QueryError(f"comparison '{self.op}' is not one of {', '.join(COMPARISONS)}")


@dataclass(frozen=True)
class Fireable:
    """True where at least one of ``transitions`` is enabled (MCC ``is-fireable``)."""

    transitions: tuple[str, ...]


@dataclass(frozen=True)
class And:
    """Conjunction of state formulas (true when empty)."""

    operands: tuple[StateFormula, ...]


@dataclass(frozen=True)
class Or:
    """Disjunction of state formulas (false when empty)."""

    operands: tuple[StateFormula, ...]


@dataclass(frozen=True)
class Not:
    """Negation of a state formula."""

    operand: StateFormula


@dataclass(frozen=True)
class BoolConstant:
    """``true`` or ``false``."""

    value: bool


StateFormula = Comparison | Fireable | And | Or | Not | BoolConstant


@dataclass(frozen=True)
class ExistsFinally:
    """EF φ: some reachable marking satisfies φ."""

    formula: StateFormula


@dataclass(frozen=True)
class AllGlobally:
    """AG φ: every reachable marking satisfies φ."""

    formula: StateFormula


@dataclass(frozen=True)
class PlaceBound:
    """UpperBounds: the maximum over reachable markings of the tokens in ``places``."""

    places: tuple[str, ...]


PathFormula = ExistsFinally | AllGlobally | PlaceBound



# -- names ------------------------------------------------------------------------------
def place_indices(net: PetriNet, places: Sequence[str]) -> np.ndarray:
    """Row indices of places given by id.

    Parameters
    ----------
    net : PetriNet
    places : sequence of str
        Place ids.

    Returns
    -------
    np.ndarray, shape (len(places),), intp

    Raises
    ------
    QueryError
        If a place is not in the net.
    """
    try:
        return np.array([net._place_index[p] for p in places], dtype=np.intp)
    except KeyError as err:
        raise QueryError(f"unknown place '{err.args[0]}' in net '{net.name}'") from None


def transition_indices(net: PetriNet, transitions: Sequence[str]) -> list[int]:
    """Column indices of transitions given by id.

    Parameters
    ----------
    net : PetriNet
    transitions : sequence of str
        Transition ids.

    Returns
    -------
    list of int

    Raises
    ------
    QueryError
        If a transition is not in the net.
    """
    try:
        return [net._transition_index[t] for t in transitions]
    except KeyError as err:
        raise QueryError(f"unknown transition '{err.args[0]}' in net '{net.name}'") from None


def check_names(formula: PathFormula | StateFormula | IntExpr, net: PetriNet) -> None:
    """Check that every place and transition the formula names is in the net.

    Parameters
    ----------
    formula : PathFormula, StateFormula or IntExpr
    net : PetriNet

    Raises
    ------
    QueryError
        If the formula names a place or transition the net lacks.
    """
    if isinstance(formula, (ExistsFinally, AllGlobally)):
        _compile(formula.formula, net)
    elif isinstance(formula, PlaceBound):
        place_indices(net, formula.places)
    elif isinstance(formula, (TokenCount, IntConstant, Sum, Scaled)):
        linear_form(formula, net)
    else:
        _compile(formula, net)


# -- vectorised evaluation --------------------------------------------------------------
# f(markings) -> values, one per row.
IntEvaluator = Callable[[np.ndarray], np.ndarray]
# f(markings, cache) -> truth, one per row; the cache (or None) as for :func:`evaluate`.
StateEvaluator = Callable[[np.ndarray, "dict[Any, np.ndarray] | None"], np.ndarray]


def _as_matrix(markings: np.ndarray, net: PetriNet) -> np.ndarray:
    m = np.asarray(markings)
    if m.ndim == 1:
        m = m.reshape(1, -1)
    if m.ndim != 2 or m.shape[1] != net.n_places:
        raise NetDefinitionError(f"markings have shape {np.shape(markings)}, expected "
                                 f"(n_states, {net.n_places})")
    if m.dtype.kind not in "iu":
        raise NetDefinitionError(f"markings have dtype {m.dtype}, expected an integer dtype")
    if m.dtype == np.uint64:  # uint64 against int64 would promote to float64
        m = m.astype(np.int64)
    return m


def compile_int_expr(expr: IntExpr, net: PetriNet) -> IntEvaluator:
    """Resolve names once; return ``f(markings) -> int64 array, shape (n_states,)``.

    Parameters
    ----------
    expr : IntExpr
    net : PetriNet

    Returns
    -------
    callable
        ``f(markings)`` with ``markings`` as for :func:`evaluate`.

    Raises
    ------
    QueryError
        If the expression names a place the net lacks.
    """
    coefficients, constant = linear_form(expr, net)
    support = np.flatnonzero(coefficients)
    weights = coefficients[support]

    def run(markings: np.ndarray) -> np.ndarray:
        m = _as_matrix(markings, net)
        if support.size == 0:
            return np.full(m.shape[0], constant, dtype=np.int64)
        return m[:, support].astype(np.int64) @ weights + constant

    return run


def compile_state_formula(formula: StateFormula, net: PetriNet) -> StateEvaluator:
    """Resolve names once; return ``f(markings, cache=None) -> bool array, shape (n_states,)``.

    Parameters
    ----------
    formula : StateFormula
    net : PetriNet

    Returns
    -------
    callable
        ``f(markings, cache=None)`` with ``markings`` and ``cache`` as for :func:`evaluate`.

    Raises
    ------
    QueryError
        If the formula names a place or transition the net lacks.
    """
    inner = _compile(formula, net)

    def run(markings: np.ndarray, cache: dict[Any, np.ndarray] | None = None) -> np.ndarray:
        # Atoms M(p) >= w, the enabledness of each transition and the transposed matrix
        # are computed once per cache, even when many is-fireable atoms share them (MCC
        # formulas do). A caller evaluating several formulas on the same markings passes
        # one cache to all of them.
        return inner(_as_matrix(markings, net), {} if cache is None else cache)

    return run


_Compiled = Callable[[np.ndarray, dict], np.ndarray]


def _compile(formula: StateFormula, net: PetriNet) -> _Compiled:
    if isinstance(formula, BoolConstant):
        value = formula.value
        return lambda m, cache: np.full(m.shape[0], value, dtype=bool)
    if isinstance(formula, Not):
        inner = _compile(formula.operand, net)
        return lambda m, cache: ~inner(m, cache)
    if isinstance(formula, (And, Or)):
        parts = [_compile(op, net) for op in formula.operands]
        is_and = isinstance(formula, And)

        def combine(m: np.ndarray, cache: dict) -> np.ndarray:
            out = np.full(m.shape[0], is_and, dtype=bool)
            for part in parts:
                if is_and:
                    out &= part(m, cache)
                else:
                    out |= part(m, cache)
            return out

        return combine
    if isinstance(formula, Fireable):
        tests = []
        for t in transition_indices(net, formula.transitions):
            rows = np.flatnonzero(net.pre[:, t])
            tests.append((t, [(int(p), int(net.pre[p, t])) for p in rows]))

        def fireable(m: np.ndarray, cache: dict) -> np.ndarray:
            out = np.zeros(m.shape[0], dtype=bool)
            for t, arcs in tests:
                enabled = cache.get(t)
                if enabled is None:
                    enabled = np.ones(m.shape[0], dtype=bool)
                    if arcs and "columns" not in cache:
                        cache["columns"] = np.ascontiguousarray(m.T)
                    for arc in arcs:
                        atom = cache.get(arc)
                        if atom is None:
                            atom = cache[arc] = cache["columns"][arc[0]] >= arc[1]
                        enabled &= atom
                    cache[t] = enabled
                out |= enabled
            return out

        return fireable
    if isinstance(formula, Comparison):
        coefficients, constant = linear_form(Sum((formula.left, Scaled(-1, formula.right))), net)
        # Places grouped by coefficient: integer matmul has no BLAS, summing rows does.
        groups = [(int(w), np.flatnonzero(coefficients == w))
                  for w in np.unique(coefficients[coefficients != 0])]
        op = formula.op

        n_support = int(np.count_nonzero(coefficients))

        def compare(m: np.ndarray, cache: dict) -> np.ndarray:
            lhs = np.zeros(m.shape[0], dtype=np.int64)
            if n_support > 8 and "columns" not in cache:  # long sums: transpose once
                cache["columns"] = np.ascontiguousarray(m.T)
            columns = cache.get("columns")
            for weight, places in groups:
                part = (columns[places].sum(axis=0, dtype=np.int64) if columns is not None
                        else m[:, places].sum(axis=1, dtype=np.int64))
                lhs += part if weight == 1 else weight * part
            return apply_comparison(lhs, op, -constant)

        return compare
    raise QueryError(f"not a state formula: {formula!r}")


def apply_comparison(lhs: np.ndarray, op: str, rhs: int) -> np.ndarray:
    """Elementwise ``lhs op rhs``.

    Parameters
    ----------
    lhs : np.ndarray, int
    op : str
        One of :data:`COMPARISONS`.
    rhs : int

    Returns
    -------
    np.ndarray, bool, shape of ``lhs``
    """
    if op == "<=":
        return lhs <= rhs
    if op == "<":
        return lhs < rhs
    if op == ">=":
        return lhs >= rhs
    if op == ">":
        return lhs > rhs
    if op == "=":
        return lhs == rhs
    return lhs != rhs


def evaluate(formula: StateFormula, net: PetriNet, markings: np.ndarray,
             cache: dict | None = None) -> np.ndarray:
    """Truth of a state formula in each of many markings.

    Parameters
    ----------
    formula : StateFormula
    net : PetriNet
    markings : np.ndarray, shape (n_states, n_places), unsigned or signed int, tokens
        One marking per row (a single marking of shape (n_places,) is taken as one row).
    cache : dict, optional
        Intermediate results for these ``markings``; pass the same dict when evaluating
        several formulas on the same array (never on a different one).

    Returns
    -------
    np.ndarray, shape (n_states,), bool

    Raises
    ------
    QueryError
        If the formula names a place or transition the net lacks.

    Examples
    --------
    >>> from petrikit.net import NetBuilder
    >>> net = NetBuilder().place("p").place("q").transition("t", inputs={"p": 2}).build()
    >>> m = np.array([[0, 1], [2, 0], [3, 3]], dtype=np.uint8)
    >>> evaluate(Fireable(("t",)), net, m).tolist()
    [False, True, True]
    >>> evaluate(Comparison(TokenCount(("p", "q")), "<=", IntConstant(2)), net, m).tolist()
    [True, True, False]
    """
    return compile_state_formula(formula, net)(markings, cache)


def evaluate_int(expr: IntExpr | PlaceBound, net: PetriNet, markings: np.ndarray) -> np.ndarray:
    """Value of an integer expression (token count, place bound sum) in each marking.

    Parameters
    ----------
    expr : IntExpr or PlaceBound
        A :class:`PlaceBound` evaluates to the tokens in its places.
    net : PetriNet
    markings : np.ndarray, shape (n_states, n_places), int, tokens

    Returns
    -------
    np.ndarray, shape (n_states,), int64, tokens
    """
    if isinstance(expr, PlaceBound):
        expr = TokenCount(expr.places)
    return compile_int_expr(expr, net)(markings)


def linear_form(expr: IntExpr, net: PetriNet) -> tuple[np.ndarray, int]:
    """An integer expression as ``coefficients · M + constant``.

    Parameters
    ----------
    expr : IntExpr
    net : PetriNet

    Returns
    -------
    coefficients : np.ndarray, shape (n_places,), int64
        One coefficient per place, in the net's place order.
    constant : int
        The constant term, tokens.

    Raises
    ------
    QueryError
        If the expression names a place the net lacks, or is not an integer expression.
    """
    coefficients = np.zeros(net.n_places, dtype=np.int64)
    constant = 0
    stack: list[tuple[int, IntExpr]] = [(1, expr)]
    while stack:
        factor, node = stack.pop()
        if isinstance(node, TokenCount):
            np.add.at(coefficients, place_indices(net, node.places), factor)
        elif isinstance(node, IntConstant):
            constant += factor * node.value
        elif isinstance(node, Sum):
            stack.extend((factor, op) for op in node.operands)
        elif isinstance(node, Scaled):
            stack.append((factor * node.coefficient, node.operand))
        else:
            raise QueryError(f"not an integer expression: {node!r}")
    return coefficients, constant
