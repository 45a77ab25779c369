"""Boundedness of any P/T net by the Karp-Miller coverability tree, with pumping witnesses.

The Karp-Miller construction explores markings as the reachability graph does, but when a
new marking M' strictly covers a marking M on its path from the root (M <= M', M != M'), the
places where M' exceeds M are set to omega: the firing sequence from M to M' can be repeated to
make them grow without bound. The construction always terminates (Dickson's lemma), and:

* a place is unbounded iff some node has omega in it;
* on a place that never gets omega, the largest value over the nodes is its exact bound;
* the set of node labels covers every reachable marking (a coverability set).

This module builds the tree with one node per distinct label (a node whose label was already
seen is a leaf), which keeps both properties. For every unbounded place it then constructs a
concrete witness from the tree: a firing sequence from M0 to a marking M1 and a pumping
sequence sigma with M1 -sigma-> M2 >= M1 and M2(p) > M1(p), and checks it by firing it
(docs/structural_analysis.md explains the construction).
"""

from __future__ import annotations

import enum
import math
import time
from collections import deque
from dataclasses import dataclass
from typing import Any

import numpy as np

from petrikit.analysis.bounds import json_bound
from petrikit.errors import FiringError, LimitError, NetDefinitionError
from petrikit.limits import COVERABILITY_SHARE, DEFAULT_MAX_SECONDS, share_of
from petrikit.net import PetriNet
from petrikit.verdict import Verdict

__all__ = [
    "CoverabilityResult",
    "CoverabilityStatus",
    "PumpingWitness",
    "check_pumping_witness",
    "coverability",
]


class CoverabilityStatus(enum.StrEnum):
    """How the construction of the coverability tree ended."""

    COMPLETE = "complete"
    PARTIAL_MAX_NODES = "partial_max_nodes"
    PARTIAL_MAX_SECONDS = "partial_max_seconds"


COMPLETE = CoverabilityStatus.COMPLETE
PARTIAL_NODES = CoverabilityStatus.PARTIAL_MAX_NODES
PARTIAL_TIME = CoverabilityStatus.PARTIAL_MAX_SECONDS

# Internal stand-in for omega, larger than any token count the tree holds, so that enabledness
# and covering compare correctly without special cases. In int64 the finite values are kept
# below _INT_FINITE_LIMIT and the incidence below _INT_WEIGHT_LIMIT, so that omega + C[:, t]
# cannot overflow; a net or a tree that goes past them is built again in Python integers
# (numpy object arrays), where omega is math.inf and nothing overflows.
_INT_OMEGA = np.int64(2**62)
_INT_FINITE_LIMIT = 2**61
_INT_WEIGHT_LIMIT = 2**59


class _NeedsExact(Exception):
    """A finite token count reached _INT_FINITE_LIMIT: redo the tree in Python integers."""


@dataclass(frozen=True)
class PumpingWitness:
    """A proof that a place is unbounded: M0 -prefix-> M1 -pump-> M2 >= M1, M2(p) > M1(p).

    Repeating ``pump`` from M1 is always possible (M2 >= M1 enables it again) and adds
    M2(p) - M1(p) > 0 tokens to the place each time.

    Every witness :func:`coverability` returns has been checked by firing it
    (:func:`check_pumping_witness`).

    Attributes
    ----------
    place : str
        The unbounded place.
    prefix : tuple of str
        Transition ids from M0 to M1.
    pump : tuple of str
        Transition ids of the pumping sequence sigma (non-empty).
    m1, m2 : tuple of int
        The markings before and after one round of ``pump`` [tokens].
    """

    place: str
    prefix: tuple[str, ...]
    pump: tuple[str, ...]
    m1: tuple[int, ...]
    m2: tuple[int, ...]

    def to_dict(self) -> dict[str, Any]:
        """The witness as JSON-ready data.

        Returns
        -------
        dict
            ``place``, ``prefix``, ``pump`` (lists of transition ids), ``m1``, ``m2``.
        """
        return {"place": self.place, "prefix": list(self.prefix), "pump": list(self.pump),
                "m1": list(self.m1), "m2": list(self.m2)}


@dataclass(frozen=True)
class CoverabilityResult:
    """Outcome of :func:`coverability`.

    Attributes
    ----------
    status : CoverabilityStatus
        ``COMPLETE``: the tree was finished, every field is exact.
        ``PARTIAL_MAX_NODES`` / ``PARTIAL_MAX_SECONDS``: a limit stopped it; unbounded
        places found so far are proven (with witnesses), ``bounds`` of the other places are
        only lower bounds and ``is_bounded`` is UNKNOWN unless an unbounded place was found.
    is_bounded : Verdict
        Whether every place is bounded; UNKNOWN when partial and no omega was found.
    unbounded_places : tuple of str
        Places with omega in some node, in net order.
    bounds : dict
        Place id -> largest token count over the tree [tokens] (the exact bound when
        complete), or ``math.inf`` for an unbounded place.
    witnesses : dict
        Unbounded place id -> :class:`PumpingWitness`.
    missing_witnesses : tuple of str
        Unbounded places for which no witness was constructed within the witness limits
        (``witness_max_firings``, ``witness_max_seconds``); empty in every case the test-suite
        exercises (see the docs). Such a place is still proven unbounded by the tree.
    coverability_set : tuple of tuple
        The distinct node labels; entries are ints, or None for omega.
    n_nodes : int
        Tree nodes stored: one per distinct label, plus leaves where an acceleration led to a
        label already seen (``max_nodes`` limits this number).
    n_edges : int
        Tree edges (transition firings from expanded nodes), repeated labels included.
    seconds : float
        Wall time [s].
    """

    status: CoverabilityStatus
    is_bounded: Verdict
    unbounded_places: tuple[str, ...]
    bounds: dict[str, int | float]
    witnesses: dict[str, PumpingWitness]
    missing_witnesses: tuple[str, ...]
    coverability_set: tuple[tuple[int | None, ...], ...]
    n_nodes: int
    n_edges: int
    seconds: float

    @property
    def is_complete(self) -> bool:
        """Whether the tree was finished (all fields exact)."""
        return self.status == COMPLETE

    def is_k_bounded(self, k: int) -> Verdict:
        """Whether every place holds at most ``k`` tokens in every reachable marking.

        Parameters
        ----------
        k : int
            Tokens.

        Returns
        -------
        Verdict
            UNKNOWN when the tree is partial and every value seen is <= k.
        """
        if any(b > k for b in self.bounds.values()):
            return Verdict.FALSE
        return Verdict.TRUE if self.is_complete else Verdict.UNKNOWN

    def to_dict(self) -> dict[str, Any]:
        """The result as JSON-ready data (an unbounded place's bound is ``"inf"``).

        Returns
        -------
        dict
        """
        return {
            "status": self.status.value,
            "bounded": self.is_bounded.to_json(),
            "unbounded_places": list(self.unbounded_places),
            "bounds": {p: json_bound(b) for p, b in self.bounds.items()},
            "pumping": {p: w.to_dict() for p, w in self.witnesses.items()},
            "missing_witnesses": list(self.missing_witnesses),
            "nodes": self.n_nodes,
            "edges": self.n_edges,
            "seconds": self.seconds,
        }


def check_pumping_witness(net: PetriNet, witness: PumpingWitness) -> bool:
    """Fire a witness and check M1 -pump-> M2 >= M1 with more tokens in its place.

    Parameters
    ----------
    net : PetriNet
    witness : PumpingWitness

    Returns
    -------
    bool
        True when both sequences fire and the inequalities hold.

    Examples
    --------
    >>> from petrikit.models import carry_no_feedback
    >>> net = carry_no_feedback()
    >>> check_pumping_witness(net, coverability(net).witnesses["P1"])
    True
    """
    # Replayed in Python integers: a witness is checked exactly whatever its token counts.
    pre = [[int(v) for v in row] for row in net.pre.T]
    delta = [[int(v) for v in row] for row in net.incidence.T]

    def replay(word: tuple[str, ...], m: list[int]) -> list[int]:
        for tid in word:
            t = net.transition_index(tid)
            if any(have < need for have, need in zip(m, pre[t], strict=True)):
                raise FiringError(f"transition '{tid}' is not enabled")
            m = [have + d for have, d in zip(m, delta[t], strict=True)]
        return m

    try:
        m1 = replay(witness.prefix, [int(v) for v in net.initial_marking])
        m2 = replay(witness.pump, m1)
        p = net.place_index(witness.place)
    except (FiringError, NetDefinitionError):  # not enabled, or an unknown id
        return False
    return bool(
        len(witness.pump) > 0
        and all(b >= a for a, b in zip(m1, m2, strict=True))
        and m2[p] > m1[p]
        and tuple(m1) == tuple(witness.m1)
        and tuple(m2) == tuple(witness.m2)
    )


@dataclass
class _Node:
    label: np.ndarray
    parent: int
    transition: int
    depth: int
    # Ancestors (node indices) whose strict covering set omegas here, in application order.
    accelerations: list[int]
    # Places turned to omega at this node, per acceleration.
    new_omega: list[np.ndarray]


def coverability(
    net: PetriNet,
    max_nodes: int = 200_000,
    max_seconds: float | None = None,
    witness_max_firings: int = 20_000,
    witness_max_seconds: float | None = None,
) -> CoverabilityResult:
    """Build the Karp-Miller coverability tree and decide boundedness.

    Parameters
    ----------
    net : PetriNet
    max_nodes : int
        Largest number of tree nodes; beyond it the result is ``'partial_max_nodes'``.
    max_seconds : float, optional
        Wall-time limit [s]; when hit the result is ``'partial_max_seconds'``.
    witness_max_firings : int
        Longest concrete firing sequence tried when building a witness.
    witness_max_seconds : float, optional
        Wall-time budget [s] for building all witnesses (on top of ``max_seconds``); places
        not reached in time are listed in ``missing_witnesses`` (0 builds none). Default:
        ``max_seconds``, or when that is None the coverability share of the default run
        (:data:`petrikit.limits.COVERABILITY_SHARE` of 600 s, 30 s).

    Returns
    -------
    CoverabilityResult

    Raises
    ------
    LimitError
        If a limit is not positive.

    Examples
    --------
    >>> from petrikit.models import carry_no_feedback, carry_printed
    >>> r = coverability(carry_no_feedback())
    >>> r.is_bounded.value, r.unbounded_places, r.witnesses["P1"].pump
    ('false', ('P1',), ('t0',))
    >>> coverability(carry_printed()).bounds["P4"]
    1
    """
    if max_nodes < 1:
        raise LimitError(f"max_nodes is {max_nodes}; must be >= 1")
    if max_seconds is not None and max_seconds <= 0:
        raise LimitError(f"max_seconds is {max_seconds} s; must be > 0")
    if witness_max_seconds is None:
        witness_max_seconds = (max_seconds if max_seconds is not None
                               else share_of(DEFAULT_MAX_SECONDS, COVERABILITY_SHARE))
    if not witness_max_seconds >= 0:
        raise LimitError(f"witness_max_seconds is {witness_max_seconds} s; must be >= 0")
    start = time.perf_counter()
    exact = bool(net.incidence.size) and int(np.abs(net.incidence).max()) >= _INT_WEIGHT_LIMIT
    exact = exact or int(net.initial_marking.max(initial=0)) >= _INT_FINITE_LIMIT
    if not exact:
        try:
            tree = _tree(net, max_nodes, max_seconds, start, exact=False)
        except _NeedsExact:
            exact = True
    if exact:
        tree = _tree(net, max_nodes, max_seconds, start, exact=True)
    nodes, status, omega_seen, max_seen, n_edges = tree
    omega_value = _omega(exact)
    unbounded = tuple(p for i, p in enumerate(net.place_ids) if omega_seen[i])
    bounds = {
        p: (math.inf if omega_seen[i] else int(max_seen[i])) for i, p in enumerate(net.place_ids)
    }
    witnesses: dict[str, PumpingWitness] = {}
    missing: list[str] = []
    witness_start = time.perf_counter()
    for p in unbounded:
        if time.perf_counter() - witness_start >= witness_max_seconds:
            missing.append(p)
            continue
        w = _witness_for(net, nodes, net.place_index(p), witness_max_firings)
        if w is None or not check_pumping_witness(net, w):
            missing.append(p)
        else:
            witnesses[p] = w
    labels = []
    seen_out: set[bytes | tuple[Any, ...]] = set()
    for node in nodes:
        key = _key(node.label)
        if key in seen_out:
            continue
        seen_out.add(key)
        labels.append(tuple(None if v >= omega_value else int(v) for v in node.label))
    if unbounded:
        is_bounded = Verdict.FALSE
    else:
        is_bounded = Verdict.TRUE if status == COMPLETE else Verdict.UNKNOWN
    return CoverabilityResult(
        status=status,
        is_bounded=is_bounded,
        unbounded_places=unbounded,
        bounds=bounds,
        witnesses=witnesses,
        missing_witnesses=tuple(missing),
        coverability_set=tuple(labels),
        n_nodes=len(nodes),
        n_edges=n_edges,
        seconds=time.perf_counter() - start,
    )


def _omega(exact: bool) -> Any:
    return math.inf if exact else _INT_OMEGA


def _label(marking: np.ndarray, exact: bool) -> np.ndarray:
    return np.array([int(v) for v in marking], dtype=object) if exact else marking.copy()


def _key(label: np.ndarray) -> bytes | tuple[Any, ...]:
    return tuple(label.tolist()) if label.dtype == object else label.tobytes()


def _tree(
    net: PetriNet, max_nodes: int, max_seconds: float | None, start: float, exact: bool
) -> tuple[list[_Node], CoverabilityStatus, np.ndarray, np.ndarray, int]:
    """The Karp-Miller tree, in int64 (raises _NeedsExact past its range) or Python ints."""
    pre = net.pre
    c = net.incidence.astype(object) if exact else net.incidence
    omega_value = _omega(exact)
    n_t = net.n_transitions
    arc_place, arc_transition = np.nonzero(pre)
    arc_weight = pre[arc_place, arc_transition]
    root = _Node(_label(net.initial_marking, exact), -1, -1, 0, [], [])
    nodes = [root]
    seen: set[bytes | tuple[Any, ...]] = {_key(root.label)}
    queue = deque([0])
    status = COMPLETE
    omega_seen = np.zeros(net.n_places, dtype=bool)
    max_seen = root.label.copy()
    n_edges = 0
    while queue:
        if max_seconds is not None and time.perf_counter() - start > max_seconds:
            status = PARTIAL_TIME
            break
        k = queue.popleft()
        node = nodes[k]
        label = node.label
        # t is disabled iff one of its input arcs asks for more than the label holds.
        short = label[arc_place] < arc_weight
        enabled = np.flatnonzero(np.bincount(arc_transition[short], minlength=n_t) == 0)
        omega = label >= omega_value
        stop = False
        path_idx: list[int] | None = None
        path_labels = np.zeros((0, net.n_places), dtype=label.dtype)
        for t in enabled:
            if len(nodes) >= max_nodes:
                status = PARTIAL_NODES
                stop = True
                break
            m = label + c[:, t]
            m[omega] = omega_value
            accelerations: list[int] = []
            new_omega: list[np.ndarray] = []
            # A label already in the tree makes a leaf; its covering is expanded elsewhere, so
            # accelerating it would add nothing the coverability set needs.
            if _key(m) not in seen:
                if path_idx is None:
                    # Ancestors of the child, nearest first (the nearest gives the shortest pump).
                    path_idx = []
                    a = k
                    while a >= 0:
                        path_idx.append(a)
                        a = nodes[a].parent
                    path_labels = np.stack([nodes[a].label for a in path_idx])
                while True:
                    covers = np.all(path_labels <= m, axis=1)
                    grows = covers[:, None] & (path_labels < m) & (m < omega_value)
                    hits = np.flatnonzero(grows.any(axis=1))
                    if not len(hits):
                        break
                    grow = grows[hits[0]]
                    m[grow] = omega_value
                    accelerations.append(path_idx[hits[0]])
                    new_omega.append(grow)
            n_edges += 1
            key = _key(m)
            if key in seen and not accelerations:
                # A repeated label: a leaf that adds nothing; not stored.
                continue
            nodes.append(_Node(m, k, int(t), node.depth + 1, accelerations, new_omega))
            finite = m < omega_value
            if not exact and np.any(m[finite] >= _INT_FINITE_LIMIT):
                raise _NeedsExact
            omega_seen |= ~finite
            np.maximum(max_seen, np.where(finite, m, 0), out=max_seen)
            if key not in seen:
                seen.add(key)
                queue.append(len(nodes) - 1)
        if stop:
            break
    return nodes, status, omega_seen, max_seen, n_edges


def _path(nodes: list[_Node], k: int) -> list[int]:
    path = []
    while k >= 0:
        path.append(k)
        k = nodes[k].parent
    return path[::-1]


def _concrete_word(
    nodes: list[_Node], path: list[int], reps: list[int], max_length: int
) -> tuple[list[int], dict[int, int]] | None:
    """The tree path as a firing sequence with each acceleration's segment repeated.

    ``reps[q]`` is the number of rounds for the q-th acceleration along the path. Returns the
    transition indices and, per path node, the position in the word after its pumps.
    """
    word: list[int] = []
    pos = {path[0]: 0}
    q = 0
    for k in path[1:]:
        node = nodes[k]
        word.append(node.transition)
        for a in node.accelerations:
            segment = word[pos[a]:]
            if len(word) + len(segment) * (reps[q] - 1) > max_length:
                return None
            word.extend(segment * (reps[q] - 1))
            q += 1
        pos[k] = len(word)
    return word, pos


def _markings_along(net: PetriNet, word: list[int]) -> np.ndarray | None:
    """Markings before and after each step, shape (len(word) + 1, n_places), or None if some
    step is not enabled."""
    m0 = net.initial_marking
    if not word:
        return m0[None, :].copy()
    w = np.asarray(word)
    steps = net.incidence[:, w].T
    if int(np.abs(steps).max(initial=0)) * len(word) + int(m0.max(initial=0)) >= 2**62:
        m0, steps = m0.astype(object), steps.astype(object)  # Python ints: no overflow
    marks = np.vstack([m0[None, :], m0[None, :] + np.cumsum(steps, axis=0)])
    if np.any(marks[:-1] < net.pre[:, w].T):
        return None
    return marks


def _witness_for(
    net: PetriNet, nodes: list[_Node], p: int, max_length: int
) -> PumpingWitness | None:
    # Nodes where p was turned to omega, shallowest first: each gives a candidate pump.
    origins = [
        k for k, node in enumerate(nodes) if any(g[p] for g in node.new_omega)
    ]
    origins.sort(key=lambda k: nodes[k].depth)
    schedules = [(1, 1)] + [(k, g) for g in (1, 2, 4, 8) for k in (2, 3, 4, 6, 8)]
    best: PumpingWitness | None = None
    for rank, k in enumerate(origins[:20]):
        path = _path(nodes, k)
        n_acc = sum(len(nodes[i].accelerations) for i in path)
        for base, growth in schedules:
            # Earlier accelerations get more rounds, so later segments cannot drain them.
            reps = [base * growth ** (n_acc - 1 - q) for q in range(n_acc)]
            built = _concrete_word(nodes, path, reps, max_length)
            if built is None:
                continue
            word, pos = built
            # The word up to node k's own transition, before k's own pump rounds.
            end = pos[nodes[k].parent] + 1
            marks = _markings_along(net, word[:end])
            if marks is None:
                continue
            found = _split(net, word[:end], marks, p, [pos[i] for i in path[:-1]])
            if found is not None:
                if best is None or _length(found) < _length(best):
                    best = found
                break
        # The shallowest origins give the shortest witnesses; look a little further only.
        if best is not None and rank >= 2:
            break
    if best is None:
        best = _search_witness(net, p)
    return best


def _length(w: PumpingWitness) -> int:
    return len(w.prefix) + len(w.pump)


def _search_witness(net: PetriNet, p: int, max_nodes: int = 20_000) -> PumpingWitness | None:
    """Fallback: breadth-first search of the computation tree for M1 <= M2, M1(p) < M2(p)
    on one path. Complete in the limit (a witness exists at finite depth); a child equal to
    one of its ancestors is pruned, which loses no witness."""
    pre, c = net.pre, net.incidence.astype(object)  # Python ints: no overflow
    marks = [net.initial_marking.astype(object)]
    parents = [-1]
    via = [-1]
    queue = deque([0])
    while queue and len(marks) < max_nodes:
        k = queue.popleft()
        m = marks[k]
        for t in np.flatnonzero(np.all(pre <= m[:, None], axis=0)):
            child = m + c[:, t]
            a, repeat, found = k, False, -1
            while a >= 0:
                anc = marks[a]
                if np.all(anc <= child):
                    if anc[p] < child[p]:
                        found = a
                        break
                    if np.array_equal(anc, child):
                        repeat = True
                        break
                a = parents[a]
            marks.append(child)
            parents.append(k)
            via.append(int(t))
            if found >= 0:
                word = _word_to(parents, via, len(marks) - 1)
                split = len(_word_to(parents, via, found))
                tid = net.transition_ids
                return PumpingWitness(
                    place=net.place_ids[p],
                    prefix=tuple(tid[t] for t in word[:split]),
                    pump=tuple(tid[t] for t in word[split:]),
                    m1=tuple(int(v) for v in marks[found]),
                    m2=tuple(int(v) for v in child),
                )
            if not repeat:
                queue.append(len(marks) - 1)
    return None


def _word_to(parents: list[int], via: list[int], k: int) -> list[int]:
    word = []
    while parents[k] >= 0:
        word.append(via[k])
        k = parents[k]
    return word[::-1]


def _split(
    net: PetriNet, word: list[int], marks: np.ndarray, p: int, ends: list[int]
) -> PumpingWitness | None:
    """Find b < e <= len(word) with marks[b] <= marks[e] and marks[b, p] < marks[e, p]."""
    best = None
    # Ends in increasing order: the first hit gives the shortest prefix + pump.
    for e in sorted({len(word), *[e for e in ends if 0 < e <= len(word)]}):
        ok = np.all(marks[:e] <= marks[e], axis=1) & (marks[:e, p] < marks[e, p])
        bs = np.flatnonzero(ok)
        if len(bs):
            best = (int(bs[-1]), e)  # the latest start: the shortest pump ending at e
            break
    if best is None:
        return None
    b, e = best
    tid = net.transition_ids
    return PumpingWitness(
        place=net.place_ids[p],
        prefix=tuple(tid[t] for t in word[:b]),
        pump=tuple(tid[t] for t in word[b:e]),
        m1=tuple(int(v) for v in marks[b]),
        m2=tuple(int(v) for v in marks[e]),
    )
