"""Two cheap ways past a state space too large to enumerate, for EF targets.

* :func:`is_propositionally_unsatisfiable` asks sympy whether the formula's boolean skeleton
  (each atom a free variable) has a model. If not, no marking satisfies the formula: a proof.
* :func:`directed_witness` fires sequences that greedily reduce a distance to the target
  (tokens missing for ``fireable``, the violation of a comparison, sums over ``and``, minima
  over ``or``). What it finds is a real firing sequence: a proof of reachability; what it
  misses proves nothing.
"""

from __future__ import annotations

import enum
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from petrikit.formula import (
    And,
    BoolConstant,
    Comparison,
    Fireable,
    Not,
    Or,
    StateFormula,
    evaluate,
    evaluate_int,
)
from petrikit.limits import DEFAULT_MAX_SECONDS, DIRECTED_WALK_SHARE
from petrikit.net import PetriNet

if TYPE_CHECKING:
    import sympy


def _skeleton(formula: StateFormula, atoms: dict) -> sympy.Basic:
    import sympy

    if isinstance(formula, BoolConstant):
        return sympy.true if formula.value else sympy.false
    if isinstance(formula, Not):
        return sympy.Not(_skeleton(formula.operand, atoms))
    if isinstance(formula, And):
        return sympy.And(*(_skeleton(op, atoms) for op in formula.operands))
    if isinstance(formula, Or):
        return sympy.Or(*(_skeleton(op, atoms) for op in formula.operands))
    if formula not in atoms:
        atoms[formula] = sympy.Symbol(f"a{len(atoms)}")
    return atoms[formula]


def is_propositionally_unsatisfiable(formula: StateFormula) -> bool:
    """Whether the formula is false whatever truth its atoms take (so in every marking).

    Parameters
    ----------
    formula : StateFormula

    Returns
    -------
    bool
        True when the boolean skeleton (atoms as free variables) is unsatisfiable.

    Examples
    --------
    >>> x = Fireable(("t",))
    >>> is_propositionally_unsatisfiable(And((x, Not(x))))
    True
    >>> is_propositionally_unsatisfiable(Or((x, Not(x))))
    False
    """
    # sympy on first use: its import (about 0.5 s) is most of a small model's `petrikit mcc`.
    from sympy.logic.inference import satisfiable

    return satisfiable(_skeleton(formula, {})) is False


def _distance(formula: StateFormula, net: PetriNet, markings: np.ndarray,
              negate: bool = False) -> np.ndarray:
    """How far each marking is from satisfying the formula (0 where it holds)."""
    if isinstance(formula, Not):
        return _distance(formula.operand, net, markings, not negate)
    if isinstance(formula, (And, Or)):
        parts = [_distance(op, net, markings, negate) for op in formula.operands]
        if not parts:
            empty_true = isinstance(formula, And) != negate
            return np.zeros(len(markings)) if empty_true else np.full(len(markings), np.inf)
        conjunctive = isinstance(formula, And) != negate
        return np.sum(parts, axis=0) if conjunctive else np.min(parts, axis=0)
    if isinstance(formula, Fireable) and not negate:
        best = np.full(len(markings), np.inf)
        for tid in formula.transitions:
            t = net.transition_index(tid)
            inputs = np.flatnonzero(net.pre[:, t])
            missing = np.maximum(net.pre[inputs, t] - markings[:, inputs], 0).sum(axis=1)
            best = np.minimum(best, missing)
        return best
    if isinstance(formula, Comparison):
        left = evaluate_int(formula.left, net, markings).astype(float)
        right = evaluate_int(formula.right, net, markings).astype(float)
        op = formula.op if not negate else {"<=": ">", "<": ">=", ">=": "<", ">": "<=",
                                            "=": "!=", "!=": "="}[formula.op]
        gap = {"<=": left - right, "<": left - right + 1, ">=": right - left,
               ">": right - left + 1, "=": np.abs(left - right),
               "!=": (left == right).astype(float)}[op]
        return np.maximum(gap, 0.0)
    holds = evaluate(Not(formula) if negate else formula, net, markings)
    return (~holds).astype(float)


class SearchStatus(enum.StrEnum):
    """How a directed witness search ended."""

    FOUND = "found"
    WALKS_EXHAUSTED = "walks_exhausted"
    TIME_LIMIT = "time_limit"


@dataclass(frozen=True)
class Witness:
    """The outcome of :func:`directed_witness`.

    Attributes
    ----------
    status : SearchStatus
        ``FOUND``, or why not: every walk ended without reaching the target
        (``WALKS_EXHAUSTED``) or the budget ran out (``TIME_LIMIT``). Not finding a witness
        proves nothing.
    marking : np.ndarray or None, shape (n_places,), tokens
        A reachable marking satisfying the target (when found).
    trace : tuple of str
        The firing sequence from M0 that reaches it (empty when not found).
    """

    status: SearchStatus
    marking: np.ndarray | None
    trace: tuple[str, ...]

    @property
    def found(self) -> bool:
        """Whether a witness was found."""
        return self.status is SearchStatus.FOUND

    def to_dict(self) -> dict[str, Any]:
        """The outcome as JSON-ready data.

        Returns
        -------
        dict
            ``status``, ``marking`` (tokens per place, or null), ``trace``.
        """
        return {"status": self.status.value,
                "marking": None if self.marking is None else [int(v) for v in self.marking],
                "trace": list(self.trace)}


def directed_witness(
    net: PetriNet,
    target: StateFormula,
    n_walks: int = 40,
    max_depth: int = 400,
    greediness: float = 0.9,
    seed: int = 0,
    max_seconds: float = DEFAULT_MAX_SECONDS * DIRECTED_WALK_SHARE,
) -> Witness:
    """Search for a reachable marking satisfying ``target`` by distance-guided walks.

    Each step takes, with probability ``greediness``, a successor of least distance to the
    target (ties at random), else a random successor. Seeded: the same call gives the same
    answer.

    Parameters
    ----------
    net : PetriNet
    target : StateFormula
    n_walks, max_depth : int
        Number of walks and firings per walk.
    greediness : float
        Probability, in [0, 1], of a greedy step.
    seed : int
        Seed of the random generator.
    max_seconds : float
        Wall-clock budget [s]; by default the
        :data:`petrikit.limits.DIRECTED_WALK_SHARE` of the default run (20 s).

    Returns
    -------
    Witness
        A firing sequence to a satisfying marking, or the reason there is none.

    Examples
    --------
    >>> from petrikit.models import carry_feedback
    >>> from petrikit.query import parse_predicate
    >>> net = carry_feedback()
    >>> w = directed_witness(net, parse_predicate("P4 >= 1 and P8 >= 1", net))
    >>> net.format_marking(w.marking), net.format_marking(net.fire_sequence(w.trace))
    ('{P4: 1, P8: 1, P0: 1}', '{P4: 1, P8: 1, P0: 1}')
    """
    rng = np.random.default_rng(seed)
    started = time.perf_counter()
    pre, change = net.pre, net.incidence
    headroom = np.iinfo(np.int64).max - np.maximum(change, 0)
    for _ in range(n_walks):
        marking = net.initial_marking.copy()
        trace: list[int] = []
        for _ in range(max_depth + 1):
            if _distance(target, net, marking[None, :])[0] == 0:
                return Witness(SearchStatus.FOUND, marking,
                               tuple(net.transition_ids[t] for t in trace))
            # Enabled, and firing cannot wrap int64 around (such a firing is not taken).
            enabled = np.flatnonzero(np.all(pre <= marking[:, None], axis=0)
                                     & np.all(marking[:, None] <= headroom, axis=0))
            if enabled.size == 0 or time.perf_counter() - started > max_seconds:
                break
            successors = marking[None, :] + change[:, enabled].T
            if rng.random() < greediness:
                distance = _distance(target, net, successors)
                candidates = np.flatnonzero(distance == distance.min())
                choice = int(rng.choice(candidates))
            else:
                choice = int(rng.integers(enabled.size))
            trace.append(int(enabled[choice]))
            marking = successors[choice]
        if time.perf_counter() - started > max_seconds:
            return Witness(SearchStatus.TIME_LIMIT, None, ())
    return Witness(SearchStatus.WALKS_EXHAUSTED, None, ())
