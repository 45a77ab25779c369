"""Linear DNF: a state formula as a disjunction of conjunctions of linear constraints.

The state-equation refutation (:func:`petrikit.analysis.queries.state_equation_refutes`)
needs a predicate as linear constraints over the marking; :func:`to_linear_dnf` rewrites
any state formula of :mod:`petrikit.formula` into that form, or raises
:class:`~petrikit.errors.FormulaTooLargeError` when it would exceed a cap.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from petrikit.errors import FormulaTooLargeError, QueryError
from petrikit.formula import (
    NEGATED_COMPARISON,
    And,
    BoolConstant,
    Comparison,
    Fireable,
    Not,
    Or,
    Scaled,
    StateFormula,
    Sum,
    apply_comparison,
    linear_form,
    transition_indices,
)
from petrikit.net import PetriNet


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
        """Truth of the constraint in each row of a marking matrix.

        Parameters
        ----------
        markings : np.ndarray, shape (n_states, n_places), int, tokens

        Returns
        -------
        np.ndarray, shape (n_states,), bool
        """
        lhs = np.asarray(markings).astype(np.int64) @ self.vector
        return apply_comparison(lhs, self.comparison, self.constant)


LinearDNF = tuple[tuple[LinearConstraint, ...], ...]


def to_linear_dnf(formula: StateFormula, net: PetriNet,
                  max_disjuncts: int = 256) -> LinearDNF:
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
    tuple of tuple of LinearConstraint
        The disjuncts (each a conjunction).

    Raises
    ------
    FormulaTooLargeError
        When the DNF would exceed ``max_disjuncts`` (its ``max_disjuncts`` attribute).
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
    return _dnf(formula, net, False, max_disjuncts)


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
        holds = bool(apply_comparison(np.zeros(1, dtype=np.int64), comparison, constant)[0])
        return ((),) if holds else ()
    return ((LinearConstraint(tuple(int(c) for c in coefficients), comparison, constant),),)


def _dnf(formula: StateFormula, net: PetriNet, negate: bool, cap: int) -> LinearDNF:
    if isinstance(formula, BoolConstant):
        return ((),) if formula.value != negate else ()
    if isinstance(formula, Not):
        return _dnf(formula.operand, net, not negate, cap)
    if isinstance(formula, Comparison):
        coefficients, constant = linear_form(Sum((formula.left, Scaled(-1, formula.right))), net)
        op = NEGATED_COMPARISON[formula.op] if negate else formula.op
        return _atom(coefficients, op, -constant)
    if isinstance(formula, Fireable):
        # fireable(t1, ..., tk) = OR_t AND_{p in pre(t)} M(p) >= w(p, t)
        enabled = []
        for t in transition_indices(net, formula.transitions):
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
        raise FormulaTooLargeError(cap)
    return result


def _and(parts: list[LinearDNF], cap: int) -> LinearDNF:
    result: LinearDNF = ((),)
    for part in sorted(parts, key=len):
        if len(result) * len(part) > 16 * cap:  # bound the work before deduplication
            raise FormulaTooLargeError(cap)
        result = _normalise([a + b for a, b in itertools.product(result, part)])
        if len(result) > cap:
            raise FormulaTooLargeError(cap)
        if not result:
            return ()
    return result


def evaluate_dnf(dnf: LinearDNF, markings: np.ndarray) -> np.ndarray:
    """Truth of a linear DNF in each row of a marking matrix.

    Parameters
    ----------
    dnf : tuple of tuple of LinearConstraint
        As :func:`to_linear_dnf` returns it.
    markings : np.ndarray, shape (n_states, n_places), int, tokens
        A single marking of shape (n_places,) is taken as one row.

    Returns
    -------
    np.ndarray, shape (n_states,), bool
    """
    m = np.asarray(markings)
    m = m.reshape(1, -1) if m.ndim == 1 else m
    out = np.zeros(m.shape[0], dtype=bool)
    for conj in dnf:
        part = np.ones(m.shape[0], dtype=bool)
        for constraint in conj:
            part &= constraint.holds(m)
        out |= part
    return out
