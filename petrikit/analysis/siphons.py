"""Siphons, traps, Commoner's theorem and the rank theorem: liveness without a state space.

A *siphon* is a set of places D with •D ⊆ D• (every transition that puts a token into D
takes one from D), so an unmarked siphon stays unmarked; a *trap* is a set Q with Q• ⊆ •Q
(every transition that takes a token from Q puts one back), so a marked trap stays marked
(Murata 1989, §VI.B; Desel & Esparza 1995, Def. 4.1).

* :func:`minimal_siphons` enumerates the inclusion-minimal non-empty siphons by branching
  on excluded places (no SAT or LP solver), with an explicit ``max_count`` and
  ``max_seconds``; a stopped enumeration says it is partial.
* :func:`maximal_trap` is the largest trap inside a set of places (a fixpoint: traps are
  closed under union).
* :func:`commoner_liveness` applies Commoner's theorem: an (extended) free-choice system is
  live iff every proper siphon contains a trap marked at M0 (Desel & Esparza 1995,
  Thm. 4.21; Commoner 1972 and Hack 1972 for extended free choice). Minimal siphons suffice:
  every siphon contains a minimal one, and a trap inside it.
* :func:`rank_theorem` decides well-formedness (some marking makes the net live and bounded)
  of a connected free-choice net: it is well-formed iff it has a positive S-invariant, a
  positive T-invariant and rank(C) = |C_N| - 1, with C_N its clusters (Desel & Esparza 1995,
  Thm. 6.1, the Rank Theorem).

See docs/structural_analysis.md, "Siphons, traps and Commoner's theorem".
"""

from __future__ import annotations

import enum
import math
import time
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np

from petrikit.analysis.invariants import InvariantResult
from petrikit.analysis.structural import classify, is_conservative_lp, is_consistent_lp
from petrikit.errors import LimitError
from petrikit.net import PetriNet
from petrikit.verdict import Verdict

__all__ = [
    "CommonerResult",
    "CommonerStatus",
    "SiphonSet",
    "SiphonStatus",
    "WellFormednessResult",
    "WellFormednessStatus",
    "commoner_liveness",
    "incidence_rank",
    "is_extended_free_choice",
    "is_free_choice",
    "is_siphon",
    "is_trap",
    "maximal_siphon",
    "maximal_trap",
    "minimal_siphons",
    "rank_theorem",
]

DEFAULT_MAX_SIPHONS = 10_000
"""Default cap on the number of minimal siphons one enumeration returns."""


class SiphonStatus(enum.StrEnum):
    """How an enumeration of minimal siphons ended."""

    COMPLETE = "complete"
    PARTIAL_MAX_COUNT = "partial_max_count"
    PARTIAL_MAX_SECONDS = "partial_max_seconds"


class CommonerStatus(enum.StrEnum):
    """How Commoner's check ended."""

    DECIDED = "decided"
    NOT_APPLICABLE = "not_applicable"
    PARTIAL_MAX_COUNT = "partial_max_count"
    PARTIAL_MAX_SECONDS = "partial_max_seconds"


class WellFormednessStatus(enum.StrEnum):
    """How the rank-theorem check ended."""

    DECIDED = "decided"
    NOT_APPLICABLE = "not_applicable"
    UNKNOWN = "unknown"


@dataclass(frozen=True)
class SiphonSet:
    """The minimal siphons found by :func:`minimal_siphons`.

    Attributes
    ----------
    status : SiphonStatus
        ``COMPLETE`` when every minimal siphon is listed; otherwise the limit that stopped
        the enumeration (the listed ones are genuine minimal siphons, possibly not all).
    siphons : tuple of tuple of str
        Each minimal siphon as place ids in net order.
    seconds : float
        Wall time [s].
    """

    status: SiphonStatus
    siphons: tuple[tuple[str, ...], ...]
    seconds: float

    @property
    def is_complete(self) -> bool:
        """Whether every minimal siphon is listed."""
        return self.status is SiphonStatus.COMPLETE

    def to_dict(self) -> dict[str, Any]:
        """The set as JSON-ready data.

        Returns
        -------
        dict
            ``status``, ``siphons`` (lists of place ids), ``seconds``.
        """
        return {"status": self.status.value, "siphons": [list(s) for s in self.siphons],
                "seconds": self.seconds}


@dataclass(frozen=True)
class CommonerResult:
    """Liveness of an (extended) free-choice system by Commoner's theorem.

    Attributes
    ----------
    status : CommonerStatus
        ``DECIDED``; ``NOT_APPLICABLE`` when the net is not (extended) free choice (the
        theorem's condition is then neither necessary nor sufficient in general); or the
        limit that stopped the siphon enumeration before a verdict.
    is_live : Verdict
        TRUE or FALSE when decided, else UNKNOWN (never a guess).
    net_class : str
        ``"free_choice"``, ``"extended_free_choice"`` or ``"none"``.
    siphon : tuple of str
        When not live: a minimal siphon whose maximal trap is unmarked at M0; else empty.
    siphons_checked : int
        How many minimal siphons were checked.
    seconds : float
        Wall time [s].
    reason : str
        Why the check does not apply, or what stopped it; empty when decided.
    """

    status: CommonerStatus
    is_live: Verdict
    net_class: str
    siphon: tuple[str, ...]
    siphons_checked: int
    seconds: float
    reason: str = ""

    technique = "commoner"
    """The name ``verify`` reports for a verdict this check decided."""

    def to_dict(self) -> dict[str, Any]:
        """The result as JSON-ready data.

        Returns
        -------
        dict
            ``status``, ``live`` (true, false or null), ``net_class``, ``siphon``,
            ``siphons_checked``, ``seconds``, ``reason``.
        """
        return {"status": self.status.value, "live": self.is_live.to_json(),
                "net_class": self.net_class, "siphon": list(self.siphon),
                "siphons_checked": self.siphons_checked, "seconds": self.seconds,
                "reason": self.reason}


@dataclass(frozen=True)
class WellFormednessResult:
    """Well-formedness of a free-choice net by the rank theorem.

    Attributes
    ----------
    status : WellFormednessStatus
        ``DECIDED``; ``NOT_APPLICABLE`` (not free choice, not weakly connected, or without
        places or transitions: the theorem's hypotheses); ``UNKNOWN`` (an LP was not
        trusted or failed).
    is_well_formed : Verdict
        Whether some initial marking makes the net live and bounded; UNKNOWN unless decided.
    conservative, consistent : Verdict
        Whether a positive S-invariant (P-semiflow) and a positive T-invariant exist.
    rank : int
        Rank of the incidence matrix C (exact, in integers).
    n_clusters : int
        Number of clusters |C_N|.
    reason : str
        Which condition failed, or why the theorem does not apply; empty when well-formed.
    """

    status: WellFormednessStatus
    is_well_formed: Verdict
    conservative: Verdict
    consistent: Verdict
    rank: int
    n_clusters: int
    reason: str = ""

    technique = "rank-theorem"
    """The name ``verify`` reports for a verdict this check decided."""

    def to_dict(self) -> dict[str, Any]:
        """The result as JSON-ready data.

        Returns
        -------
        dict
            ``status``, ``well_formed``, ``conservative``, ``consistent`` (true, false or
            null), ``rank``, ``clusters``, ``reason``.
        """
        return {"status": self.status.value, "well_formed": self.is_well_formed.to_json(),
                "conservative": self.conservative.to_json(),
                "consistent": self.consistent.to_json(), "rank": self.rank,
                "clusters": self.n_clusters, "reason": self.reason}


class _Structure:
    """Adjacency lists of a net: •p, p•, •t, t• as index lists."""

    def __init__(self, net: PetriNet) -> None:
        pre, post = net.pre > 0, net.post > 0
        self.n_transitions = net.n_transitions
        self.in_t = [np.flatnonzero(post[p]).tolist() for p in range(net.n_places)]
        self.out_t = [np.flatnonzero(pre[p]).tolist() for p in range(net.n_places)]
        self.t_in = [np.flatnonzero(pre[:, t]).tolist() for t in range(net.n_transitions)]
        self.t_out = [np.flatnonzero(post[:, t]).tolist() for t in range(net.n_transitions)]

    def _largest(self, places: Iterable[int], siphon: bool) -> set[int]:
        # Remove p while it has a transition t in •p (siphon) or p• (trap) with no place of
        # the set on the other side of t: the greatest fixpoint is the largest such set.
        kept = set(places)
        towards, back = (self.in_t, self.t_out) if siphon else (self.out_t, self.t_in)
        count = [0] * self.n_transitions
        for p in kept:
            for t in (self.out_t[p] if siphon else self.in_t[p]):
                count[t] += 1
        queue = [p for p in kept if any(count[t] == 0 for t in towards[p])]
        while queue:
            p = queue.pop()
            if p not in kept:
                continue
            kept.remove(p)
            for t in (self.out_t[p] if siphon else self.in_t[p]):
                count[t] -= 1
                if count[t] == 0:
                    queue.extend(q for q in back[t] if q in kept)
        return kept

    def maximal_siphon(self, places: Iterable[int]) -> set[int]:
        return self._largest(places, siphon=True)

    def maximal_trap(self, places: Iterable[int]) -> set[int]:
        return self._largest(places, siphon=False)


def _check_limits(max_count: int | None, max_seconds: float | None) -> None:
    if max_count is not None and max_count < 1:
        raise LimitError(f"max_count is {max_count}; it should be at least 1")
    if max_seconds is not None and not max_seconds > 0:
        raise LimitError(f"max_seconds is {max_seconds}; it should be greater than 0")


class _OutOfTime(Exception):
    """The enumeration passed its deadline (caught inside this module)."""


def _iter_minimal_siphons(net: PetriNet, structure: _Structure,
                          deadline: float | None = None) -> Iterator[frozenset[int]]:
    """Every minimal siphon once, as place indices (exponentially many in the worst case).

    Raises :class:`_OutOfTime` once ``deadline`` (``time.perf_counter``) has passed: the
    search between two minimal siphons can itself be long.

    For each place p, in net order, over the universe without the places before p: the
    inclusion-minimal siphons containing p are enumerated by excluding, in turn, each other
    place of the one just found (any other such siphon lacks one of them); the minimal
    siphons are those among them with no non-empty siphon inside D minus p.
    """
    # An isolated place is a siphon and a trap on its own but constrains no transition; it
    # says nothing about liveness, so it is left out (Desel & Esparza assume connected nets).
    connected = [p for p in range(net.n_places) if structure.in_t[p] or structure.out_t[p]]
    for i, p in enumerate(connected):
        universe = frozenset(connected[i:])
        found: set[frozenset[int]] = set()
        seen: set[frozenset[int]] = {frozenset()}
        stack: list[frozenset[int]] = [frozenset()]
        while stack:
            if deadline is not None and time.perf_counter() > deadline:
                raise _OutOfTime
            excluded = stack.pop()
            siphon = structure.maximal_siphon(universe - excluded)
            if p not in siphon:
                continue
            for q in sorted(siphon - {p}):
                if q in siphon:
                    smaller = structure.maximal_siphon(siphon - {q})
                    if p in smaller:
                        siphon = smaller
            minimal = frozenset(siphon)
            if minimal not in found:
                found.add(minimal)
                if not structure.maximal_siphon(minimal - {p}):
                    yield minimal
            for q in minimal - {p}:
                branch = excluded | {q}
                if branch not in seen:
                    seen.add(branch)
                    stack.append(branch)


def _ids(net: PetriNet, places: Iterable[int]) -> tuple[str, ...]:
    return tuple(net.place_ids[p] for p in sorted(places))


def is_siphon(net: PetriNet, places: Iterable[str]) -> bool:
    """Whether a set of places is a siphon: •D ⊆ D•.

    Parameters
    ----------
    net : PetriNet
    places : iterable of str
        Place ids.

    Returns
    -------
    bool

    Examples
    --------
    >>> from petrikit.models import carry_printed
    >>> is_siphon(carry_printed(), ["P1"]), is_siphon(carry_printed(), ["P4"])
    (True, False)
    """
    rows = [net.place_index(p) for p in places]
    fed: np.ndarray = np.asarray(net.post[rows].any(axis=0))
    drained: np.ndarray = np.asarray(net.pre[rows].any(axis=0))
    return bool(np.all(drained[fed]))


def is_trap(net: PetriNet, places: Iterable[str]) -> bool:
    """Whether a set of places is a trap: D• ⊆ •D.

    Parameters
    ----------
    net : PetriNet
    places : iterable of str
        Place ids.

    Returns
    -------
    bool

    Examples
    --------
    >>> from petrikit.models import carry_printed
    >>> is_trap(carry_printed(), ["P2", "P6", "P8", "P9"])
    True
    """
    rows = [net.place_index(p) for p in places]
    fed: np.ndarray = np.asarray(net.post[rows].any(axis=0))
    drained: np.ndarray = np.asarray(net.pre[rows].any(axis=0))
    return bool(np.all(fed[drained]))


def maximal_siphon(net: PetriNet, places: Iterable[str]) -> tuple[str, ...]:
    """The largest siphon inside a set of places (empty when there is none).

    Siphons are closed under union, so the largest one exists; it is the greatest fixpoint
    of removing a place with an input transition that takes nothing from the set.

    Parameters
    ----------
    net : PetriNet
    places : iterable of str
        Place ids.

    Returns
    -------
    tuple of str
        Place ids in net order.

    Examples
    --------
    >>> from petrikit.models import carry_printed
    >>> maximal_siphon(carry_printed(), ["P1", "P5"])
    ('P1',)
    """
    rows = [net.place_index(p) for p in places]
    return _ids(net, _Structure(net).maximal_siphon(rows))


def maximal_trap(net: PetriNet, places: Iterable[str]) -> tuple[str, ...]:
    """The largest trap inside a set of places (empty when there is none).

    Traps are closed under union, so the largest one exists; it is the greatest fixpoint of
    removing a place with an output transition that puts nothing back into the set. A set
    contains a marked trap iff its maximal trap is marked.

    Parameters
    ----------
    net : PetriNet
    places : iterable of str
        Place ids.

    Returns
    -------
    tuple of str
        Place ids in net order.

    Examples
    --------
    >>> from petrikit.models import carry_printed
    >>> maximal_trap(carry_printed(), ["P1", "P2", "P6", "P8", "P9"])
    ('P2', 'P6', 'P8', 'P9')
    >>> maximal_trap(carry_printed(), ["P1"])
    ()
    """
    rows = [net.place_index(p) for p in places]
    return _ids(net, _Structure(net).maximal_trap(rows))


def minimal_siphons(net: PetriNet, *, max_count: int = DEFAULT_MAX_SIPHONS,
                    max_seconds: float | None = None) -> SiphonSet:
    """The minimal (non-empty, inclusion-minimal) siphons of a net, within explicit limits.

    Places without any arc are left out. The count can grow exponentially with the net, so
    the enumeration stops at ``max_count`` siphons or ``max_seconds`` and says so.

    Parameters
    ----------
    net : PetriNet
    max_count : int
        Largest number of siphons to return, >= 1.
    max_seconds : float, optional
        Wall-time limit [s], > 0.

    Returns
    -------
    SiphonSet

    Raises
    ------
    LimitError
        If a limit is out of range.

    Examples
    --------
    >>> from petrikit.models import carry_printed
    >>> result = minimal_siphons(carry_printed())
    >>> result.status.value, result.siphons
    ('complete', (('P1',), ('P2', 'P6', 'P8', 'P9'), ('P3', 'P4', 'P5', 'P6', 'P7')))
    """
    _check_limits(max_count, max_seconds)
    start = time.perf_counter()
    deadline = None if max_seconds is None else start + max_seconds
    found: list[tuple[str, ...]] = []
    status = SiphonStatus.COMPLETE
    try:
        for siphon in _iter_minimal_siphons(net, _Structure(net), deadline):
            if len(found) == max_count:
                status = SiphonStatus.PARTIAL_MAX_COUNT
                break
            found.append(_ids(net, siphon))
    except _OutOfTime:
        status = SiphonStatus.PARTIAL_MAX_SECONDS
    return SiphonSet(status, tuple(sorted(found)), time.perf_counter() - start)


def is_free_choice(net: PetriNet) -> bool:
    """Whether the net is free choice: ordinary, and p• = {t} or •t = {p} for every arc p->t.

    Parameters
    ----------
    net : PetriNet

    Returns
    -------
    bool

    Examples
    --------
    >>> from petrikit.models import carry_feedback
    >>> is_free_choice(carry_feedback())
    True
    """
    return classify(net).free_choice.holds


def is_extended_free_choice(net: PetriNet) -> bool:
    """Whether the net is extended free choice: ordinary, and places that share an output
    transition have equal postsets.

    Parameters
    ----------
    net : PetriNet

    Returns
    -------
    bool

    Examples
    --------
    >>> from petrikit.net import NetBuilder
    >>> net = (NetBuilder().place("a", 1).place("b", 1)
    ...        .transition("t", {"a": 1, "b": 1}).transition("u", {"a": 1, "b": 1}).build())
    >>> is_free_choice(net), is_extended_free_choice(net)
    (False, True)
    """
    return classify(net).extended_free_choice.holds


def commoner_liveness(net: PetriNet, *, max_count: int = DEFAULT_MAX_SIPHONS,
                      max_seconds: float | None = None) -> CommonerResult:
    """Decide liveness of an (extended) free-choice system by Commoner's theorem.

    The system is live iff every minimal siphon D contains a trap marked at M0, i.e. iff
    the maximal trap inside D is marked (Desel & Esparza 1995, Thm. 4.21, and their
    Sect. 4.3 for extended free choice). The check stops at the first minimal siphon without
    a marked trap (FALSE, that siphon is the witness); a limit that stops the enumeration
    before one is found leaves the verdict UNKNOWN. For other nets it does not apply.

    Parameters
    ----------
    net : PetriNet
    max_count : int
        Largest number of minimal siphons to check, >= 1.
    max_seconds : float, optional
        Wall-time limit [s], > 0.

    Returns
    -------
    CommonerResult

    Raises
    ------
    LimitError
        If a limit is out of range.

    Examples
    --------
    >>> from petrikit.models import carry_feedback, carry_printed
    >>> commoner_liveness(carry_feedback()).is_live.value
    'true'
    >>> result = commoner_liveness(carry_printed())
    >>> result.is_live.value, result.siphon
    ('false', ('P1',))
    """
    _check_limits(max_count, max_seconds)
    start = time.perf_counter()
    classes = classify(net)
    if classes.free_choice.holds:
        net_class = "free_choice"
    elif classes.extended_free_choice.holds:
        net_class = "extended_free_choice"
    else:
        return CommonerResult(
            CommonerStatus.NOT_APPLICABLE, Verdict.UNKNOWN, "none", (), 0,
            time.perf_counter() - start,
            "Commoner's theorem needs an (extended) free-choice net: "
            + classes.extended_free_choice.reason)
    structure = _Structure(net)
    marked = net.initial_marking > 0
    checked = 0
    deadline = None if max_seconds is None else start + max_seconds
    siphons = _iter_minimal_siphons(net, structure, deadline)
    try:
        for siphon in siphons:
            if not any(marked[q] for q in structure.maximal_trap(siphon)):
                return CommonerResult(CommonerStatus.DECIDED, Verdict.FALSE, net_class,
                                      _ids(net, siphon), checked + 1,
                                      time.perf_counter() - start)
            checked += 1
            if checked >= max_count and next(siphons, None) is not None:
                return CommonerResult(
                    CommonerStatus.PARTIAL_MAX_COUNT, Verdict.UNKNOWN, net_class, (), checked,
                    time.perf_counter() - start,
                    f"stopped before every minimal siphon was checked: max_count {max_count} "
                    "siphons checked")
    except _OutOfTime:
        return CommonerResult(
            CommonerStatus.PARTIAL_MAX_SECONDS, Verdict.UNKNOWN, net_class, (), checked,
            time.perf_counter() - start,
            f"stopped before every minimal siphon was checked: max_seconds {max_seconds} s "
            "passed")
    return CommonerResult(CommonerStatus.DECIDED, Verdict.TRUE, net_class, (), checked,
                          time.perf_counter() - start)


def incidence_rank(net: PetriNet) -> int:
    """Rank of the incidence matrix C, exactly (fraction-free elimination in Python ints).

    Parameters
    ----------
    net : PetriNet

    Returns
    -------
    int

    Examples
    --------
    >>> from petrikit.models import carry_feedback
    >>> incidence_rank(carry_feedback())
    7
    """
    rows = [[int(v) for v in row] for row in net.incidence]
    rank = 0
    n_cols = net.n_transitions
    for col in range(n_cols):
        pivot = next((r for r in range(rank, len(rows)) if rows[r][col]), None)
        if pivot is None:
            continue
        rows[rank], rows[pivot] = rows[pivot], rows[rank]
        top = rows[rank]
        for r in range(rank + 1, len(rows)):
            factor = rows[r][col]
            if factor:
                # Exact: scale both rows, then divide out the gcd to keep the entries small.
                row = [top[col] * a - factor * b for a, b in zip(rows[r], top, strict=True)]
                g = math.gcd(*row)
                rows[r] = [v // g for v in row] if g > 1 else row
        rank += 1
    return rank


def _clusters(net: PetriNet) -> int:
    """Number of clusters: classes of places and transitions joined by the arcs p -> t."""
    parent = list(range(net.n_places + net.n_transitions))

    def root(x: int) -> int:
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for p, t in np.argwhere(net.pre > 0):
        parent[root(int(p))] = root(net.n_places + int(t))
    return len({root(x) for x in range(len(parent))})


def _weakly_connected(net: PetriNet) -> bool:
    arcs = (net.pre > 0) | (net.post > 0)
    seen = {0}
    stack = [0]  # nodes: places 0..n_p-1, then transitions
    n_p = net.n_places
    while stack:
        x = stack.pop()
        if x < n_p:
            nxt = [n_p + int(t) for t in np.flatnonzero(arcs[x])]
        else:
            nxt = [int(p) for p in np.flatnonzero(arcs[:, x - n_p])]
        for y in nxt:
            if y not in seen:
                seen.add(y)
                stack.append(y)
    return len(seen) == n_p + net.n_transitions


def rank_theorem(net: PetriNet, invariants: InvariantResult | None = None
                 ) -> WellFormednessResult:
    """Decide well-formedness of a connected free-choice net by the rank theorem.

    A weakly connected free-choice net with at least one place and one transition is
    well-formed (live and bounded for some initial marking) iff it has a positive
    S-invariant (conservative), a positive T-invariant (consistent) and
    rank(C) = |C_N| - 1, where C_N is its set of clusters (Desel & Esparza 1995, Thm. 6.1).
    The invariants are found by the exact-checked LPs of :mod:`petrikit.analysis.structural`
    (or read from ``invariants``) and the rank in integers.

    Parameters
    ----------
    net : PetriNet
    invariants : InvariantResult, optional
        The net's :func:`~petrikit.analysis.invariants.invariant_analysis`: where it decided
        conservativeness or consistency (exactly, from its semiflows), that verdict is used
        and the LP is not solved.

    Returns
    -------
    WellFormednessResult

    Examples
    --------
    >>> from petrikit.models import carry_feedback, carry_printed
    >>> rank_theorem(carry_feedback()).is_well_formed.value
    'true'
    >>> result = rank_theorem(carry_printed())
    >>> result.is_well_formed.value, result.rank, result.n_clusters
    ('false', 7, 7)
    """
    rank = incidence_rank(net)
    n_clusters = _clusters(net)
    unknown = Verdict.UNKNOWN

    def refuse(reason: str) -> WellFormednessResult:
        return WellFormednessResult(WellFormednessStatus.NOT_APPLICABLE, unknown, unknown,
                                    unknown, rank, n_clusters, reason)

    if net.n_places == 0 or net.n_transitions == 0:
        return refuse("the rank theorem needs at least one place and one transition")
    check = classify(net).free_choice
    if not check.holds:
        return refuse("the rank theorem needs a free-choice net: " + check.reason)
    if not _weakly_connected(net):
        return refuse("the rank theorem needs a weakly connected net")
    conservative = invariants.is_conservative if invariants is not None else Verdict.UNKNOWN
    if not conservative.is_known:
        conservative = is_conservative_lp(net).holds
    consistent = invariants.is_consistent if invariants is not None else Verdict.UNKNOWN
    if not consistent.is_known:
        consistent = is_consistent_lp(net).holds
    rank_ok = rank == n_clusters - 1
    failed = []
    if conservative is Verdict.FALSE:
        failed.append("no positive S-invariant (not conservative)")
    if consistent is Verdict.FALSE:
        failed.append("no positive T-invariant (not consistent)")
    if not rank_ok:
        failed.append(f"rank(C) = {rank}, but |clusters| - 1 = {n_clusters - 1}")
    if failed:
        return WellFormednessResult(WellFormednessStatus.DECIDED, Verdict.FALSE, conservative,
                                    consistent, rank, n_clusters, "; ".join(failed))
    if conservative is unknown or consistent is unknown:
        return WellFormednessResult(WellFormednessStatus.UNKNOWN, unknown, conservative,
                                    consistent, rank, n_clusters,
                                    "an invariant LP was not trusted or failed")
    return WellFormednessResult(WellFormednessStatus.DECIDED, Verdict.TRUE, conservative,
                                consistent, rank, n_clusters)
