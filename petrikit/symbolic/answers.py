"""Answers read off a symbolic reachable set: counts, maxima, verdicts, formulas, witnesses.

Counts and maxima walk the BDD once with Python integers (CUDD's own minterm count is a
double, exact only below 2**53). Every function takes a :class:`SymbolicReachability`;
those that need the whole set say so and raise on a partial one, so that a limit can never
turn into a wrong count.
"""

from __future__ import annotations

import weakref
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from petrikit.errors import PetriKitError
from petrikit.formula import (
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
from petrikit.symbolic.image import (
    Budget,
    LimitReached,
    SymbolicLimits,
    SymbolicReachability,
    SymbolicStatus,
    chaining_fixpoint,
)
from petrikit.symbolic.relation import BDD, SymbolicNet
from petrikit.verdict import Verdict

MAX_ATOM_CASES = 2_000_000
"""Most token-value cases one comparison atom may enumerate before it is refused."""


class IncompleteSetError(PetriKitError, ValueError):
    """An exact answer was asked of a reachable set that a limit left partial."""


def _need_complete(space: SymbolicReachability, what: str) -> None:
    if not space.is_complete:
        raise IncompleteSetError(f"{what} needs the complete reachable set; the fixpoint "
                                 f"stopped: {space.reason}")


# -- walking the BDD -----------------------------------------------------------------------
EXACT_FLOAT_COUNT = 2**52
"""Below this, CUDD's double-precision minterm count is exact and is used as it is.

Every node's count is at most the root's (a path to the node extends each of its
assignments), and CUDD sums counts scaled by powers of two, so every intermediate value is an
integer below 2**53 times a power of two: a double holds it exactly. Above it, the count is
made again in Python integers (docs/symbolic.md)."""


@dataclass(frozen=True)
class NodeTable:
    """A BDD over current bits as flat lists, children before parents.

    Entry 0 is the false terminal, entry 1 the true terminal; complement edges are resolved
    (a complemented node is an entry of its own).

    Attributes
    ----------
    level : list of int
        BDD level of each entry (``n_levels`` for the terminals).
    low, high : list of int
        Entry indices of the children (-1 for the terminals).
    root : int
    """

    level: list[int]
    low: list[int]
    high: list[int]
    root: int


def node_table(sym: SymbolicNet, states: BDD) -> NodeTable:
    """Flatten ``states`` into a :class:`NodeTable`.

    Parameters
    ----------
    sym : SymbolicNet
    states : BDD

    Returns
    -------
    NodeTable
    """
    bdd = sym.bdd
    n_levels = sym.n_levels
    index = {int(bdd.false): 0, int(bdd.true): 1}
    level, low, high = [n_levels, n_levels], [-1, -1], [-1, -1]
    stack = [states]
    while stack:
        u = stack[-1]
        key = int(u)
        if key in index:
            stack.pop()
            continue
        lvl, lo, hi = bdd.succ(u)
        if u.negated:  # succ gives the regular node's children
            lo, hi = ~lo, ~hi
        lo_key, hi_key = int(lo), int(hi)
        if lo_key not in index or hi_key not in index:
            if hi_key not in index:
                stack.append(hi)
            if lo_key not in index:
                stack.append(lo)
            continue
        stack.pop()
        index[key] = len(level)
        level.append(int(lvl))
        low.append(index[lo_key])
        high.append(index[hi_key])
    return NodeTable(level, low, high, index[int(states)])


def _levels_of_current(sym: SymbolicNet) -> tuple[list[int], list[int]]:
    """Per level: the place of its current bit (-1 for a next bit) and the bit's index."""
    place = [-1] * sym.n_levels
    bit_of = [0] * sym.n_levels
    for enc in sym.encoding.places:
        for bit in range(enc.bits):
            level = sym.bdd.level_of_var(enc.current(bit))
            place[level], bit_of[level] = enc.place, bit
    return place, bit_of


def count_markings(sym: SymbolicNet, states: BDD) -> int:
    """Exact number of markings in a set over current bits, as a Python int.

    Parameters
    ----------
    sym : SymbolicNet
    states : BDD
        Over current bits only.

    Returns
    -------
    int
    """
    n_bits = len(sym.current_names)
    approx = sym.bdd.count(states, nvars=n_bits)
    if approx < EXACT_FLOAT_COUNT:
        return int(approx)
    table = node_table(sym, states)
    place, _ = _levels_of_current(sym)
    # currents_from[l]: current bits at levels >= l (l = n_levels at the terminals).
    currents_from = [0] * (sym.n_levels + 1)
    for lvl in reversed(range(sym.n_levels)):
        currents_from[lvl] = currents_from[lvl + 1] + (place[lvl] >= 0)
    counts = [0, 1]
    for i in range(2, len(table.level)):
        below = currents_from[table.level[i] + 1]
        lo, hi = table.low[i], table.high[i]
        counts.append((counts[lo] << (below - currents_from[table.level[lo]]))
                      + (counts[hi] << (below - currents_from[table.level[hi]])))
    return counts[table.root] << (currents_from[0] - currents_from[table.level[table.root]])


def max_linear(sym: SymbolicNet, states: BDD, coefficients: np.ndarray,
               table: NodeTable | None = None) -> int | None:
    """The maximum of ``coefficients . M`` over a set of markings.

    Parameters
    ----------
    sym : SymbolicNet
    states : BDD
        Over current bits only.
    coefficients : np.ndarray, shape (n_places,), int
    table : NodeTable, optional
        ``node_table(sym, states)``, when already made.

    Returns
    -------
    int or None
        None for the empty set.
    """
    table = table or node_table(sym, states)
    place, bit_of = _levels_of_current(sym)
    weights = [int(coefficients[p]) << b if p >= 0 else 0
               for p, b in zip(place, bit_of, strict=True)]
    # positive[l]: the positive weights at levels >= l (free bits may be set).
    positive = [0] * (sym.n_levels + 1)
    for lvl in reversed(range(sym.n_levels)):
        positive[lvl] = positive[lvl + 1] + max(0, weights[lvl])
    best: list[int | None] = [None, 0]
    for i in range(2, len(table.level)):
        lvl = table.level[i]
        value: int | None = None
        for child, gain in ((table.low[i], 0), (table.high[i], weights[lvl])):
            sub = best[child]
            if sub is not None:
                sub += gain + positive[lvl + 1] - positive[table.level[child]]
                value = sub if value is None or sub > value else value
        best.append(value)
    top = best[table.root]
    return None if top is None else top + positive[0] - positive[table.level[table.root]]


def place_range(sym: SymbolicNet, states: BDD, p: int) -> tuple[int, int] | None:
    """Smallest and largest token count of place ``p`` over a set (None when empty).

    Bit by bit from the most significant: keep the cofactor with the bit set (for the
    maximum) or cleared (for the minimum) whenever it is not empty.

    Parameters
    ----------
    sym : SymbolicNet
    states : BDD
    p : int

    Returns
    -------
    tuple of int, or None
    """
    bdd = sym.bdd
    if states == bdd.false:
        return None
    enc = sym.place(p)
    out = []
    for prefer in (False, True):
        rest, value = states, 0
        for bit in reversed(range(enc.bits)):
            var = enc.current(bit)
            pick = bdd.let({var: prefer}, rest)
            if pick == bdd.false:
                pick = bdd.let({var: not prefer}, rest)
                value |= (not prefer) << bit
            else:
                value |= prefer << bit
            rest = pick
        out.append(value)
    return out[0], out[1]


# -- the StateSpace figures and the global properties ---------------------------------------
def count_states(space: SymbolicReachability) -> int:
    """Exact number of reachable markings.

    Parameters
    ----------
    space : SymbolicReachability
        Complete.

    Returns
    -------
    int

    Raises
    ------
    IncompleteSetError
        If the set is partial.
    """
    _need_complete(space, "the state count")
    return count_markings(space.sym, space.reached)


def count_edges(space: SymbolicReachability) -> int:
    """Exact number of (reachable marking, enabled transition) pairs.

    Parameters
    ----------
    space : SymbolicReachability
        Complete.

    Returns
    -------
    int
    """
    _need_complete(space, "the edge count")
    sym = space.sym
    return sum(count_markings(sym, space.reached & rel.enabled) for rel in sym.relations)


def place_maxima(space: SymbolicReachability) -> np.ndarray:
    """Largest token count of each place over the reachable markings.

    Parameters
    ----------
    space : SymbolicReachability
        The reachable set (complete).

    Returns
    -------
    np.ndarray, shape (n_places,), object (Python int), tokens
    """
    _need_complete(space, "the place bounds")
    return _place_extremes(space)[1]


def place_minima(space: SymbolicReachability) -> np.ndarray:
    """Smallest token count of each place over the reachable markings.

    Parameters
    ----------
    space : SymbolicReachability
        The reachable set (complete).

    Returns
    -------
    np.ndarray, shape (n_places,), object (Python int), tokens
    """
    _need_complete(space, "the place minima")
    return _place_extremes(space)[0]


# Per set, computed once: UpperBounds, StableMarking, the StateSpace lines and the place
# minima all read them, and each place costs two BDD walks.
_EXTREMES: weakref.WeakKeyDictionary[SymbolicReachability, tuple[np.ndarray, np.ndarray]] = (
    weakref.WeakKeyDictionary())


def _place_extremes(space: SymbolicReachability) -> tuple[np.ndarray, np.ndarray]:
    """Fewest and most tokens of each place over ``space.reached`` (copies of the cache)."""
    cached = _EXTREMES.get(space)
    if cached is None:
        n = space.sym.net.n_places
        low, high = np.zeros(n, dtype=object), np.zeros(n, dtype=object)
        for p in range(n):
            found = place_range(space.sym, space.reached, p)
            low[p], high[p] = found if found is not None else (0, 0)
        cached = _EXTREMES[space] = (low, high)
    return cached[0].copy(), cached[1].copy()


def max_tokens_per_marking(space: SymbolicReachability) -> int:
    """Largest total number of tokens in one reachable marking.

    Parameters
    ----------
    space : SymbolicReachability
        The reachable set (complete).

    Returns
    -------
    int
        Tokens.
    """
    _need_complete(space, "the largest marking")
    value = max_linear(space.sym, space.reached,
                       np.ones(space.sym.net.n_places, dtype=np.int64))
    return 0 if value is None else value


def dead_markings(space: SymbolicReachability) -> BDD:
    """The reachable markings that enable no transition.

    Parameters
    ----------
    space : SymbolicReachability
        The reachable set.

    Returns
    -------
    BDD
        Over the current-state variables.
    """
    # Removing each enabling set from the reached one keeps every step inside it: the
    # union of all enabling sets over the whole encoding can be far larger (TokenRing).
    dead = space.reached
    for rel in space.sym.relations:
        dead &= ~rel.enabled
    return dead


def has_deadlock(space: SymbolicReachability) -> Verdict:
    """Whether a dead marking is reachable (TRUE already from a partial set).

    Parameters
    ----------
    space : SymbolicReachability
        The reachable set, complete or partial.

    Returns
    -------
    Verdict
        UNKNOWN when the set is partial and holds no dead marking.
    """
    if dead_markings(space) != space.sym.bdd.false:
        return Verdict.TRUE
    return Verdict.FALSE if space.is_complete else Verdict.UNKNOWN


def quasi_live(space: SymbolicReachability) -> dict[str, Verdict]:
    """Per transition, whether some reachable marking enables it (TRUE from a partial set).

    Parameters
    ----------
    space : SymbolicReachability
        The reachable set, complete or partial.

    Returns
    -------
    dict of str to Verdict
        By transition id.
    """
    sym, out = space.sym, {}
    for rel in sym.relations:
        fires = (space.reached & rel.enabled) != sym.bdd.false
        verdict = Verdict.TRUE if fires else (Verdict.FALSE if space.is_complete
                                               else Verdict.UNKNOWN)
        out[sym.net.transition_ids[rel.transition]] = verdict
    return out


def stable_places(space: SymbolicReachability) -> tuple[int, ...]:
    """Places whose token count is the same in every reachable marking.

    Parameters
    ----------
    space : SymbolicReachability
        The reachable set (complete).

    Returns
    -------
    tuple of int
        Place rows.
    """
    _need_complete(space, "stable places")
    low, high = _place_extremes(space)
    return tuple(p for p in range(len(high)) if high[p] == low[p])


@dataclass(frozen=True)
class LivenessAnswer:
    """Per-transition liveness from the symbolic set, or why it is unknown.

    Attributes
    ----------
    live : dict of str to Verdict
    is_live : Verdict
    reason : str
        Why some verdict is UNKNOWN (a limit); empty otherwise.
    """

    live: dict[str, Verdict]
    is_live: Verdict
    reason: str = ""
    is_reversible: Verdict = Verdict.UNKNOWN


def liveness(space: SymbolicReachability, limits: SymbolicLimits | None = None) -> LivenessAnswer:
    """Liveness: t is live iff every reachable marking can reach one that enables t.

    A reachable deadlock or a dead transition answers FALSE at once. Then one backward
    chaining fixpoint from M0 inside the reachable set: when it covers the set, the net is
    reversible and every quasi-live transition is live (go back to M0, then fire it).
    Otherwise, for each transition, the backward fixpoint from the markings that enable it
    must cover the whole set (AG EF enabled(t)).

    Parameters
    ----------
    space : SymbolicReachability
        Complete.
    limits : SymbolicLimits, optional
        For all the backward searches together.

    Returns
    -------
    LivenessAnswer
    """
    _need_complete(space, "liveness")
    sym = space.sym
    ids = sym.net.transition_ids
    if has_deadlock(space) is Verdict.TRUE:
        return LivenessAnswer(dict.fromkeys(ids, Verdict.FALSE), Verdict.FALSE)
    live = dict.fromkeys(ids, Verdict.UNKNOWN)
    limits = limits or SymbolicLimits()
    budget = Budget.start(sym, limits, what="liveness")
    quasi = quasi_live(space)
    for t, verdict in quasi.items():
        if verdict is Verdict.FALSE:
            live[t] = Verdict.FALSE
    if any(v is Verdict.FALSE for v in live.values()):
        return LivenessAnswer(live, Verdict.FALSE)
    try:
        home, _ = chaining_fixpoint(sym, sym.marking(sym.net.initial_marking), budget,
                                    backward=True, within=space.reached)
        if home == space.reached:
            return LivenessAnswer(dict.fromkeys(ids, Verdict.TRUE), Verdict.TRUE,
                                  is_reversible=Verdict.TRUE)
        for rel in sym.relations:
            start = space.reached & rel.enabled
            back, _ = chaining_fixpoint(sym, start, budget, backward=True, within=space.reached)
            verdict = Verdict.of(back == space.reached)
            live[ids[rel.transition]] = verdict
            if verdict is Verdict.FALSE:
                return LivenessAnswer(live, Verdict.FALSE, is_reversible=Verdict.FALSE)
    except LimitReached as limit:
        return LivenessAnswer(live, Verdict.UNKNOWN, limit.reason)
    return LivenessAnswer(live, Verdict.TRUE, is_reversible=Verdict.FALSE)


# -- formulas ------------------------------------------------------------------------------
class FormulaBuilder:
    """State formulas as BDDs over current bits, for one reachable set.

    Comparison atoms enumerate token values only up to each place's reachable range, so
    they stay small; :data:`MAX_ATOM_CASES` bounds the work of one atom.

    Parameters
    ----------
    space : SymbolicReachability
        Complete or partial: the atoms are exact on the markings of ``space.reached``,
        which is all that EF and AG intersect them with.
    """

    def __init__(self, space: SymbolicReachability) -> None:
        self.space = space
        self.sym = space.sym
        self.low, self.high = _place_extremes(space)
        self._levels = {p: self.sym.bdd.level_of_var(self.sym.place(p).current(0))
                        for p in range(self.sym.net.n_places)}

    def build(self, formula: StateFormula) -> BDD:
        """The markings (of the encoding) where ``formula`` holds.

        Parameters
        ----------
        formula : StateFormula

        Returns
        -------
        BDD

        Raises
        ------
        QueryError
            If the formula names a node the net lacks.
        LimitReached
            If an atom needs more than :data:`MAX_ATOM_CASES` cases.
        """
        bdd = self.sym.bdd
        if isinstance(formula, BoolConstant):
            return bdd.true if formula.value else bdd.false
        if isinstance(formula, Not):
            return ~self.build(formula.operand)
        if isinstance(formula, And):
            out = bdd.true
            for op in formula.operands:
                out &= self.build(op)
            return out
        if isinstance(formula, Or):
            out = bdd.false
            for op in formula.operands:
                out |= self.build(op)
            return out
        if isinstance(formula, Fireable):
            # Inside the reached set: the union of many enabling sets over the whole
            # encoding can be far larger (the answers only meet it with the set).
            out = bdd.false
            for t in transition_indices(self.sym.net, formula.transitions):
                out |= self.sym.relations[t].enabled & self.space.reached
            return out
        if isinstance(formula, Comparison):
            return self._comparison(formula)
        raise TypeError(f"not a state formula: {formula!r}")

    def _comparison(self, formula: Comparison) -> BDD:
        coefficients, constant = linear_form(
            Sum((formula.left, Scaled(-1, formula.right))), self.sym.net)
        bdd, op = self.sym.bdd, formula.op
        support = sorted((int(p) for p in np.flatnonzero(coefficients)),
                         key=lambda p: self._levels[p])
        ranges = []
        for p in support:
            c, lo, hi = int(coefficients[p]), int(self.low[p]), int(self.high[p])
            ranges.append((c * lo, c * hi) if c > 0 else (c * hi, c * lo))
        rest_lo = [0] * (len(support) + 1)
        rest_hi = [0] * (len(support) + 1)
        for i in reversed(range(len(support))):
            rest_lo[i] = rest_lo[i + 1] + ranges[i][0]
            rest_hi[i] = rest_hi[i + 1] + ranges[i][1]
        cases = [0]
        memo: dict[tuple[int, int], BDD] = {}

        def holds(total: int) -> bool:
            return bool(apply_comparison(np.array([total], dtype=object), op, 0)[0])

        def after(i: int, partial: int) -> BDD:
            key = (i, partial)
            if key in memo:
                return memo[key]
            lo, hi = partial + rest_lo[i] + constant, partial + rest_hi[i] + constant
            if i == len(support) or lo == hi:
                result = bdd.true if holds(lo) else bdd.false
            elif op in ("<=", "<", ">=", ">") and holds(lo) == holds(hi):
                result = bdd.true if holds(lo) else bdd.false  # monotone: ends agree
            elif op in ("=", "!=") and not lo <= 0 <= hi:
                result = bdd.true if op == "!=" else bdd.false
            else:
                result = self._split(support[i], int(coefficients[support[i]]),
                                     lambda v: after(i + 1, partial + v), cases)
            memo[key] = result
            return result

        return after(0, 0)

    def _split(self, p: int, c: int, leaf, cases: list[int]) -> BDD:  # type: ignore[no-untyped-def]
        """Decide on place ``p``'s bits, most significant first, down to each value."""
        enc = self.sym.place(p)
        bdd = self.sym.bdd
        lo, hi = int(self.low[p]), int(self.high[p])

        def node(bit: int, prefix: int) -> BDD:
            if prefix > hi or prefix + (1 << (bit + 1)) - 1 < lo:
                return bdd.false  # no reachable marking has these bits
            if bit < 0:
                cases[0] += 1
                if cases[0] > MAX_ATOM_CASES:
                    raise LimitReached(SymbolicStatus.NODE_LIMIT,
                                       f"a comparison atom needs more than {MAX_ATOM_CASES} "
                                       "token-value cases")
                return leaf(c * prefix)
            var = bdd.var(enc.current(bit))
            return bdd.ite(var, node(bit - 1, prefix | (1 << bit)), node(bit - 1, prefix))

        return node(enc.bits - 1, 0)


def exists_reachable(space: SymbolicReachability, target: BDD) -> Verdict:
    """EF: whether some reachable marking lies in ``target`` (TRUE from a partial set).

    Parameters
    ----------
    space : SymbolicReachability
        The reachable set, complete or partial.
    target : BDD
        A set of markings over the current-state variables.

    Returns
    -------
    Verdict
        UNKNOWN when the set is partial and meets no marking of ``target``.
    """
    if (space.reached & target) != space.sym.bdd.false:
        return Verdict.TRUE
    return Verdict.FALSE if space.is_complete else Verdict.UNKNOWN


# -- witnesses -----------------------------------------------------------------------------
@dataclass(frozen=True)
class Witness:
    """A firing sequence from M0 into a target set, found backward and replayed forward.

    Attributes
    ----------
    trace : tuple of str
        Transition ids, in firing order.
    marking : np.ndarray, shape (n_places,), int64, tokens
        The marking the trace reaches.
    """

    trace: tuple[str, ...]
    marking: np.ndarray


def witness(space: SymbolicReachability, target: BDD,
            limits: SymbolicLimits | None = None) -> Witness | None:
    """A firing sequence from M0 to a marking of ``target``, or None if there is none.

    Backward: a chaining fixpoint of pre-images from ``target`` inside the reachable set,
    keeping the set before each step that grew it, until the set holds M0. Forward: from M0,
    the step that first took in the current marking names a transition it enables whose
    firing (by the explicit net) lands in the set before that step; repeat down to the
    target. Every step is checked against the net's own firing rule. The trace is not
    always a shortest one (chaining, unlike breadth-first layers, is what keeps the sets
    small on large nets).

    Parameters
    ----------
    space : SymbolicReachability
    target : BDD
    limits : SymbolicLimits, optional

    Returns
    -------
    Witness or None
        None when no marking of the set in ``target`` is reachable from M0 in the set.

    Raises
    ------
    LimitReached
        If the backward search exceeds the limits.
    """
    sym, net = space.sym, space.sym.net
    bdd = sym.bdd
    initial = sym.marking(net.initial_marking)
    grown = target & space.reached
    if grown == bdd.false:
        return None
    budget = Budget.start(sym, limits or SymbolicLimits(), what="the witness")
    relations = sorted(sym.relations, key=lambda r: -r.top_level)
    inside = [rel.relation & space.reached for rel in relations]  # see preimage
    steps: list[tuple[int, BDD]] = []  # (transition, the set before the step)
    while (grown & initial) == bdd.false:
        before_sweep = grown
        for rel, relation in zip(relations, inside, strict=True):
            new = sym.preimage(grown, rel, relation) & ~grown
            if new != bdd.false:
                steps.append((rel.transition, grown))
                grown |= new
                if (grown & initial) != bdd.false:
                    break
            budget.check()
        if grown == before_sweep:
            return None  # a partial set may hold the target but no path to it
    return _replay(sym, net, steps)


def _contains(sym: SymbolicNet, states: BDD, marking: np.ndarray) -> bool:
    return (sym.marking(marking) & states) != sym.bdd.false


def _replay(sym: SymbolicNet, net: PetriNet, steps: Sequence[tuple[int, BDD]]) -> Witness:
    marking = np.asarray(net.initial_marking, dtype=np.int64)
    trace: list[str] = []
    last = len(steps)  # the marking lies in the set after step ``last - 1``
    while last > 0:
        j = last - 1
        while j >= 0 and _contains(sym, steps[j][1], marking):
            j -= 1  # already in the set before step j: an earlier step took it in
        if j < 0:
            break  # in the set before the first step: the target
        t, before = steps[j]
        if not net.is_enabled(marking, t):
            raise AssertionError("witness replay: the step's transition is not enabled")
        marking = np.asarray(net.fire(marking, t), dtype=np.int64)
        if not _contains(sym, before, marking):
            raise AssertionError("witness replay: the firing left the backward set")
        trace.append(net.transition_ids[t])
        last = j
    return Witness(tuple(trace), marking)


def markings_of(sym: SymbolicNet, states: BDD, max_count: int = 1_000_000) -> np.ndarray:
    """Every marking of a set, enumerated (for tests and small sets).

    Parameters
    ----------
    sym : SymbolicNet
    states : BDD
    max_count : int
        Refuse sets larger than this.

    Returns
    -------
    np.ndarray, shape (n, n_places), int64, tokens
        In lexicographic order.
    """
    count = count_markings(sym, states)
    if count > max_count:
        raise IncompleteSetError(f"the set holds {count} markings, more than {max_count}")
    rows = []
    names = list(sym.current_names)
    for cube in sym.bdd.pick_iter(states, care_vars=names):
        rows.append([sym.value_of(p, cube) for p in range(sym.net.n_places)])
    out = np.array(rows, dtype=np.int64).reshape(-1, sym.net.n_places)
    return out[np.lexsort(out.T[::-1])] if len(out) else out
