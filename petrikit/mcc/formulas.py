"""MCC examination formulas: parsing, vectorised evaluation and linear DNF.

The Model Checking Contest ships its UpperBounds, ReachabilityCardinality and
ReachabilityFireability formulas as XML (``<property-set>`` of ``<property>``, namespace
``http://mcc.lip6.fr/``). They parse into an immutable AST of frozen dataclasses, shared with
the user query language of :mod:`petrikit.query`:

* integer expressions: :class:`TokenCount`, :class:`IntConstant`, :class:`Sum`,
  :class:`Scaled`;
* state formulas: :class:`Comparison`, :class:`Fireable`, :class:`And`, :class:`Or`,
  :class:`Not`, :class:`BoolConstant`;
* path formulas: :class:`ExistsFinally` (EF), :class:`AllGlobally` (AG) and
  :class:`PlaceBound` (the UpperBounds examination).

A state formula is evaluated on a whole matrix of markings at once (:func:`evaluate`), and
rewritten into a disjunction of conjunctions of linear constraints over the marking
(:func:`to_linear_dnf`) for the state-equation refutation. See docs/pnml_and_queries.md.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from xml.etree.ElementTree import Element, ParseError

import numpy as np
from defusedxml import DefusedXmlException
from defusedxml.ElementTree import fromstring

from petrikit.errors import QueryError
from petrikit.net import PetriNet

MCC_NAMESPACE = "http://mcc.lip6.fr/"
EXAMINATION_FILES = {
    "UpperBounds": "UpperBounds.xml",
    "ReachabilityCardinality": "ReachabilityCardinality.xml",
    "ReachabilityFireability": "ReachabilityFireability.xml",
}
COMPARISONS = ("<=", "<", ">=", ">", "=", "!=")
_NEGATED = {"<=": ">", "<": ">=", ">=": "<", ">": "<=", "=": "!=", "!=": "="}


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


@dataclass(frozen=True)
class Property:
    """One ``<property>`` of an MCC examination file.

    Parameters
    ----------
    id : str
        The property id, as the oracle and the answer lines name it.
    formula : ExistsFinally, AllGlobally or PlaceBound
    description : str
    """

    id: str
    formula: PathFormula
    description: str = ""

    @property
    def kind(self) -> str:
        """``'EF'``, ``'AG'`` or ``'UB'`` (place bound)."""
        if isinstance(self.formula, ExistsFinally):
            return "EF"
        if isinstance(self.formula, AllGlobally):
            return "AG"
        return "UB"

    @property
    def state_formula(self) -> StateFormula | None:
        """The φ of EF φ / AG φ; None for a place bound."""
        return None if isinstance(self.formula, PlaceBound) else self.formula.formula

    @property
    def bound_places(self) -> tuple[str, ...] | None:
        """The places of a place bound; None for EF/AG."""
        return self.formula.places if isinstance(self.formula, PlaceBound) else None


# -- parsing the MCC XML ----------------------------------------------------------------
def read_properties(path: str | Path) -> tuple[Property, ...]:
    """Read an MCC examination file (UpperBounds.xml, Reachability*.xml).

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    tuple of Property
        In file order.

    Raises
    ------
    QueryError
        If the file cannot be read, is not well-formed or declares entities, or holds a
        construct outside the MCC reachability and bound grammar.
    """
    source = str(path)
    try:
        data = Path(path).read_bytes()
    except OSError as err:
        raise QueryError(f"{source}: cannot read the file: {err.strerror or err}") from None
    return parse_properties(data, source)


def read_examination(model_dir: str | Path, examination: str) -> tuple[Property, ...]:
    """Read the formulas of one formula examination from an MCC model folder.

    Parameters
    ----------
    model_dir : str or Path
        The folder holding ``model.pnml`` and the examination files.
    examination : str
        ``'UpperBounds'``, ``'ReachabilityCardinality'`` or ``'ReachabilityFireability'``.

    Raises
    ------
    QueryError
        If the examination has no formula file, or as :func:`read_properties`.
    """
    try:
        name = EXAMINATION_FILES[examination]
    except KeyError:
        raise QueryError(
            f"examination '{examination}' has no formula file; expected one of "
            f"{', '.join(EXAMINATION_FILES)}"
        ) from None
    return read_properties(Path(model_dir) / name)


def parse_properties(data: bytes | str, source: str = "<input>") -> tuple[Property, ...]:
    """Parse the text of an MCC examination file into properties.

    Examples
    --------
    >>> props = parse_properties('''<property-set xmlns="http://mcc.lip6.fr/"><property>
    ...   <id>x-00</id><description>d</description><formula><exists-path><finally>
    ...   <integer-le><integer-constant>2</integer-constant>
    ...   <tokens-count><place>p</place></tokens-count></integer-le>
    ...   </finally></exists-path></formula></property></property-set>''')
    >>> props[0].kind, props[0].state_formula
    ('EF', Comparison(left=IntConstant(value=2), op='<=', right=TokenCount(places=('p',))))
    """
    try:
        root = fromstring(data)
    except ParseError as err:
        line, column = getattr(err, "position", (None, None))
        raise QueryError(f"{source}:{line}: malformed XML: {err}") from None
    except DefusedXmlException as err:
        raise QueryError(
            f"{source}: XML entity declarations and external entities are refused ({err})"
        ) from None
    if _local(root) != "property-set":
        raise QueryError(f"{source}: root element is <{_local(root)}>, expected <property-set>")
    properties = []
    for element in root:
        if _local(element) != "property":
            raise QueryError(f"{source}: unexpected <{_local(element)}> in <property-set>")
        properties.append(_property(element, source))
    return tuple(properties)


def _local(element: Element) -> str:
    return element.tag.rpartition("}")[2]


def _text(element: Element) -> str:
    return (element.text or "").strip()


def _property(element: Element, source: str) -> Property:
    fields = {_local(child): child for child in element}
    prop_id = _text(fields["id"]) if "id" in fields else ""
    if not prop_id:
        raise QueryError(f"{source}: a <property> has no <id>")
    where = f"{source}: property '{prop_id}'"
    if "formula" not in fields or len(fields["formula"]) != 1:
        raise QueryError(f"{where}: <formula> must hold exactly one element")
    description = _text(fields["description"]) if "description" in fields else ""
    return Property(prop_id, _path_formula(fields["formula"][0], where), description)


def _children(element: Element, where: str, count: int | None = None) -> list[Element]:
    children = list(element)
    if count is not None and len(children) != count:
        raise QueryError(f"{where}: <{_local(element)}> takes {count} operand(s), "
                         f"found {len(children)}")
    return children


def _path_formula(element: Element, where: str) -> PathFormula:
    tag = _local(element)
    if tag == "place-bound":
        places = _names(element, "place", where)
        return PlaceBound(places)
    wanted = {"exists-path": ("finally", ExistsFinally), "all-paths": ("globally", AllGlobally)}
    if tag in wanted:
        inner_tag, node = wanted[tag]
        (inner,) = _children(element, where, 1)
        if _local(inner) != inner_tag:
            raise QueryError(f"{where}: <{tag}><{_local(inner)}> is not a reachability "
                             f"formula; only EF (exists-path/finally) and AG "
                             "(all-paths/globally) are supported")
        (body,) = _children(inner, where, 1)
        return node(_state_formula(body, where))
    raise QueryError(f"{where}: unsupported formula <{tag}>; expected <exists-path>, "
                     "<all-paths> or <place-bound>")


def _names(element: Element, child_tag: str, where: str) -> tuple[str, ...]:
    names = []
    for child in element:
        if _local(child) != child_tag or not _text(child):
            raise QueryError(f"{where}: <{_local(element)}> holds <{_local(child)}>, "
                             f"expected non-empty <{child_tag}> elements")
        names.append(_text(child))
    if not names:
        raise QueryError(f"{where}: <{_local(element)}> names no {child_tag}")
    return tuple(names)


def _state_formula(element: Element, where: str) -> StateFormula:
    tag = _local(element)
    if tag in ("conjunction", "disjunction"):
        operands = tuple(_state_formula(c, where) for c in _children(element, where))
        if not operands:
            raise QueryError(f"{where}: <{tag}> has no operands")
        return And(operands) if tag == "conjunction" else Or(operands)
    if tag == "negation":
        (operand,) = _children(element, where, 1)
        return Not(_state_formula(operand, where))
    if tag in ("true", "false"):
        return BoolConstant(tag == "true")
    if tag == "is-fireable":
        return Fireable(_names(element, "transition", where))
    if tag == "integer-le":
        left, right = _children(element, where, 2)
        return Comparison(_int_expr(left, where), "<=", _int_expr(right, where))
    raise QueryError(f"{where}: unsupported state formula <{tag}>")


def _int_expr(element: Element, where: str) -> IntExpr:
    tag = _local(element)
    if tag == "tokens-count":
        return TokenCount(_names(element, "place", where))
    if tag == "integer-constant":
        text = _text(element)
        try:
            return IntConstant(int(text))
        except ValueError:
            raise QueryError(f"{where}: integer-constant '{text}' is not an integer") from None
    raise QueryError(f"{where}: unsupported integer expression <{tag}>")


# -- names ------------------------------------------------------------------------------
def _place_indices(net: PetriNet, places: Sequence[str]) -> np.ndarray:
    try:
        return np.array([net._place_index[p] for p in places], dtype=np.intp)
    except KeyError as err:
        raise QueryError(f"unknown place '{err.args[0]}' in net '{net.name}'") from None


def _transition_indices(net: PetriNet, transitions: Sequence[str]) -> list[int]:
    try:
        return [net._transition_index[t] for t in transitions]
    except KeyError as err:
        raise QueryError(f"unknown transition '{err.args[0]}' in net '{net.name}'") from None


def check_names(formula: PathFormula | StateFormula | IntExpr, net: PetriNet) -> None:
    """Raise QueryError if the formula names a place or transition the net lacks."""
    if isinstance(formula, (ExistsFinally, AllGlobally)):
        _compile(formula.formula, net)
    elif isinstance(formula, PlaceBound):
        _place_indices(net, formula.places)
    elif isinstance(formula, (TokenCount, IntConstant, Sum, Scaled)):
        _linear(formula, net)
    else:
        _compile(formula, net)


# -- vectorised evaluation --------------------------------------------------------------
Evaluator = Callable[[np.ndarray], np.ndarray]


def _as_matrix(markings: np.ndarray, net: PetriNet) -> np.ndarray:
    m = np.asarray(markings)
    if m.ndim == 1:
        m = m.reshape(1, -1)
    if m.ndim != 2 or m.shape[1] != net.n_places:
        raise ValueError(f"markings have shape {np.shape(markings)}, expected "
                         f"(n_states, {net.n_places})")
    if m.dtype.kind not in "iu":
        raise ValueError(f"markings have dtype {m.dtype}, expected an integer dtype")
    if m.dtype == np.uint64:  # uint64 against int64 would promote to float64
        m = m.astype(np.int64)
    return m


def compile_int_expr(expr: IntExpr, net: PetriNet) -> Evaluator:
    """Resolve names once; return ``f(markings) -> int64 array, shape (n_states,)``.

    Raises
    ------
    QueryError
        If the expression names a place the net lacks.
    """
    coefficients, constant = _linear(expr, net)
    support = np.flatnonzero(coefficients)
    weights = coefficients[support]

    def run(markings: np.ndarray) -> np.ndarray:
        m = _as_matrix(markings, net)
        if support.size == 0:
            return np.full(m.shape[0], constant, dtype=np.int64)
        return m[:, support].astype(np.int64) @ weights + constant

    return run


def compile_state_formula(formula: StateFormula, net: PetriNet) -> Evaluator:
    """Resolve names once; return ``f(markings) -> bool array, shape (n_states,)``.

    Raises
    ------
    QueryError
        If the formula names a place or transition the net lacks.
    """
    inner = _compile(formula, net)

    def run(markings: np.ndarray, cache: dict | None = None) -> np.ndarray:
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
        for t in _transition_indices(net, formula.transitions):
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
        coefficients, constant = _linear(Sum((formula.left, Scaled(-1, formula.right))), net)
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
            return _apply(lhs, op, -constant)

        return compare
    raise QueryError(f"not a state formula: {formula!r}")


def _apply(lhs: np.ndarray, op: str, rhs: int) -> np.ndarray:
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


def evaluate_int(expr: IntExpr, net: PetriNet, markings: np.ndarray) -> np.ndarray:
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


def _linear(expr: IntExpr, net: PetriNet) -> tuple[np.ndarray, int]:
    """Coefficients over places (int64, shape (n_places,)) and constant of an expression."""
    coefficients = np.zeros(net.n_places, dtype=np.int64)
    constant = 0
    stack: list[tuple[int, IntExpr]] = [(1, expr)]
    while stack:
        factor, node = stack.pop()
        if isinstance(node, TokenCount):
            np.add.at(coefficients, _place_indices(net, node.places), factor)
        elif isinstance(node, IntConstant):
            constant += factor * node.value
        elif isinstance(node, Sum):
            stack.extend((factor, op) for op in node.operands)
        elif isinstance(node, Scaled):
            stack.append((factor * node.coefficient, node.operand))
        else:
            raise QueryError(f"not an integer expression: {node!r}")
    return coefficients, constant


# -- linear DNF -------------------------------------------------------------------------
@dataclass(frozen=True)
class LinearConstraint:
    """``coefficients · M  comparison  constant``, with comparison ``<=``, ``>=`` or ``=``.

    Parameters
    ----------
    coefficients : tuple of int, length n_places
        One integer coefficient per place, in the net's place order.
    comparison : str
        ``'<='``, ``'>='`` or ``'='``.
    constant : int
        Right-hand side, tokens.
    """

    coefficients: tuple[int, ...]
    comparison: str
    constant: int

    @property
    def vector(self) -> np.ndarray:
        """The coefficients as an int64 array, shape (n_places,)."""
        return np.array(self.coefficients, dtype=np.int64)

    def holds(self, markings: np.ndarray) -> np.ndarray:
        """Truth in each row of an (n_states, n_places) marking matrix."""
        lhs = np.asarray(markings).astype(np.int64) @ self.vector
        return _apply(lhs, self.comparison, self.constant)


LinearDNF = tuple[tuple[LinearConstraint, ...], ...]


class _TooLarge(Exception):
    pass


def to_linear_dnf(formula: StateFormula, net: PetriNet,
                  max_disjuncts: int = 256) -> LinearDNF | None:
    """Rewrite a state formula as a disjunction of conjunctions of linear constraints.

    Negations are pushed to the atoms (``not (a <= b)`` is ``a >= b + 1`` over the integers,
    ``!=`` splits into ``<`` or ``>``); ``fireable(t)`` is the conjunction of
    ``M(p) >= w`` over t's input arcs, and its negation the disjunction of ``M(p) <= w - 1``.
    Constant atoms are folded, so ``()`` is false and ``((),)`` is true.

    Parameters
    ----------
    formula : StateFormula
    net : PetriNet
    max_disjuncts : int
        Cap on the number of disjuncts at every step of the rewrite.

    Returns
    -------
    tuple of tuple of LinearConstraint, or None
        The disjuncts (each a conjunction), or None when the DNF would exceed
        ``max_disjuncts``.

    Raises
    ------
    QueryError
        If the formula names a place or transition the net lacks.

    Examples
    --------
    >>> from petrikit.net import NetBuilder
    >>> net = NetBuilder().place("p").place("q").transition("t", inputs={"p": 2}).build()
    >>> dnf = to_linear_dnf(Not(Fireable(("t",))), net)
    >>> [(c.coefficients, c.comparison, c.constant) for (c,) in dnf]
    [((1, 0), '<=', 1)]
    """
    try:
        return _dnf(formula, net, False, max_disjuncts)
    except _TooLarge:
        return None


def _normalise(disjuncts: list[tuple[LinearConstraint, ...]]) -> LinearDNF:
    seen: dict[tuple[LinearConstraint, ...], None] = {}
    for conj in disjuncts:
        seen.setdefault(tuple(dict.fromkeys(conj)), None)
    return tuple(seen)


def _atom(coefficients: np.ndarray, comparison: str, constant: int) -> LinearDNF:
    """One constraint as a DNF, folded when it has no variable; ``<``/``>``/``!=`` removed."""
    if comparison == "<":
        comparison, constant = "<=", constant - 1
    elif comparison == ">":
        comparison, constant = ">=", constant + 1
    elif comparison == "!=":
        return _atom(coefficients, "<", constant) + _atom(coefficients, ">", constant)
    if not coefficients.any():
        return ((),) if bool(_apply(np.zeros(1, dtype=np.int64), comparison, constant)[0]) \
            else ()
    return ((LinearConstraint(tuple(int(c) for c in coefficients), comparison, constant),),)


def _dnf(formula: StateFormula, net: PetriNet, negate: bool, cap: int) -> LinearDNF:
    if isinstance(formula, BoolConstant):
        return ((),) if formula.value != negate else ()
    if isinstance(formula, Not):
        return _dnf(formula.operand, net, not negate, cap)
    if isinstance(formula, Comparison):
        coefficients, constant = _linear(Sum((formula.left, Scaled(-1, formula.right))), net)
        op = _NEGATED[formula.op] if negate else formula.op
        return _atom(coefficients, op, -constant)
    if isinstance(formula, Fireable):
        # fireable(t1, ..., tk) = OR_t AND_{p in pre(t)} M(p) >= w(p, t)
        enabled = []
        for t in _transition_indices(net, formula.transitions):
            conj = []
            for p in np.flatnonzero(net.pre[:, t]):
                unit = np.zeros(net.n_places, dtype=np.int64)
                unit[p] = 1
                conj.append((unit, int(net.pre[p, t])))
            enabled.append(conj)
        if not negate:
            return _or([_and([_atom(u, ">=", w) for u, w in conj], cap) for conj in enabled],
                       cap)
        return _and([_or([_atom(u, "<=", w - 1) for u, w in conj], cap) for conj in enabled],
                    cap)
    if isinstance(formula, (And, Or)):
        parts = [_dnf(op, net, negate, cap) for op in formula.operands]
        conjunctive = isinstance(formula, And) != negate
        return _and(parts, cap) if conjunctive else _or(parts, cap)
    raise QueryError(f"not a state formula: {formula!r}")


def _or(parts: list[LinearDNF], cap: int) -> LinearDNF:
    result = _normalise([conj for part in parts for conj in part])
    if len(result) > cap:
        raise _TooLarge
    return result


def _and(parts: list[LinearDNF], cap: int) -> LinearDNF:
    result: LinearDNF = ((),)
    for part in sorted(parts, key=len):
        if len(result) * len(part) > 16 * cap:  # bound the work before deduplication
            raise _TooLarge
        result = _normalise([a + b for a, b in itertools.product(result, part)])
        if len(result) > cap:
            raise _TooLarge
        if not result:
            return ()
    return result


def evaluate_dnf(dnf: LinearDNF, markings: np.ndarray) -> np.ndarray:
    """Truth of a linear DNF in each row of an (n_states, n_places) marking matrix."""
    m = np.asarray(markings)
    m = m.reshape(1, -1) if m.ndim == 1 else m
    out = np.zeros(m.shape[0], dtype=bool)
    for conj in dnf:
        part = np.ones(m.shape[0], dtype=bool)
        for constraint in conj:
            part &= constraint.holds(m)
        out |= part
    return out
