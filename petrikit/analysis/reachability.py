"""Explicit-state reachability: the reachability graph of a net, breadth first.

The exploration is exact and bounded by explicit limits (states, bytes, seconds). When a
limit stops it, the result says so in ``status`` and keeps everything found so far: the
states discovered, the first ``n_expanded`` of them fully expanded, and their edges.
"""

from __future__ import annotations

import enum
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from petrikit.analysis import _kernels as k
from petrikit.errors import GraphError, LimitError, TokenOverflowError
from petrikit.limits import DEFAULT_MAX_BYTES, DEFAULT_MAX_SECONDS, DEFAULT_MAX_STATES
from petrikit.net import PetriNet

#: How a store holds a place's tokens, narrowest first: ``bool`` is one bit per place (a
#: net whose arcs all weigh 1, while every marking found is 1-safe), then whole bytes.
_DTYPES = (np.bool_, np.uint8, np.uint16, np.uint32, np.uint64)
MAX_STATES = 2**31 - 1
_CHUNK_STATES = 1 << 17
#: The explorer runs in Python up to this many states or enabled tests (one transition
#: tested in one state, about 0.5 us each in Python), whichever comes first, and the
#: compiled kernel takes over beyond (:func:`_explore_small`): numba's start-up costs about
#: half a second of CPU per process, so a small net never pays it. Counted in work, not
#: seconds, so that which path runs does not depend on the machine's load.
SMALL_STATES = 4096
SMALL_TESTS = 100_000


class ExplorationStatus(enum.StrEnum):
    """How an exploration ended."""

    COMPLETE = "complete"
    STATE_LIMIT = "state_limit"
    MEMORY_LIMIT = "memory_limit"
    TIME_LIMIT = "time_limit"
    TOKEN_LIMIT = "token_limit"

    @property
    def is_complete(self) -> bool:
        """Whether every reachable marking was found and expanded."""
        return self is ExplorationStatus.COMPLETE


class DecisionBasis(enum.StrEnum):
    """What a result's verdicts were decided on: an exploration (its end status), the net's
    structure, or its coverability tree."""

    COMPLETE = "complete"
    STATE_LIMIT = "state_limit"
    MEMORY_LIMIT = "memory_limit"
    TIME_LIMIT = "time_limit"
    TOKEN_LIMIT = "token_limit"
    STRUCTURAL = "structural"
    COVERABILITY = "coverability"
    RANDOM_WALK = "random_walk"

    @classmethod
    def of(cls, status: ExplorationStatus) -> DecisionBasis:
        """The basis of verdicts read off an exploration that ended with ``status``.

        Parameters
        ----------
        status : ExplorationStatus

        Returns
        -------
        DecisionBasis
        """
        return cls(status.value)


@dataclass(frozen=True)
class ExplorationLimits:
    """Explicit bounds on an exploration.

    Parameters
    ----------
    max_states : int
        Largest number of markings to store.
    max_bytes : int
        Largest memory for the state store, hash table and edges [bytes].
    max_seconds : float
        Wall-clock budget [s], > 0; a run that does more than explore (``verify``, the MCC
        examinations) gives its other steps shares of it (:mod:`petrikit.limits`).
    store_edges : bool
        Keep the edges (needed for liveness, reversibility, graph export).

    The defaults are those of :mod:`petrikit.limits`, which the command line shares.

    Raises
    ------
    LimitError
        If a limit is out of range.
    """

    max_states: int = DEFAULT_MAX_STATES
    max_bytes: int = DEFAULT_MAX_BYTES
    max_seconds: float = DEFAULT_MAX_SECONDS
    store_edges: bool = True

    def __post_init__(self) -> None:
        if not 1 <= self.max_states <= MAX_STATES:
            raise LimitError(
                f"max_states {self.max_states} must be between 1 and {MAX_STATES} "
                "(states are numbered with 32-bit integers)"
            )
        if self.max_bytes <= 0:
            raise LimitError(f"max_bytes {self.max_bytes} must be positive")
        if not self.max_seconds > 0:  # also refuses NaN
            raise LimitError(f"max_seconds {self.max_seconds} must be > 0")


@dataclass(frozen=True)
class Progress:
    """A snapshot handed to the progress callback during a long exploration."""

    states: int
    expanded: int
    edges: int
    elapsed_s: float
    bytes_used: int


@dataclass(frozen=True, eq=False)
class ReachabilityGraph:
    """The (possibly partial) reachability graph of a net.

    Attributes
    ----------
    net : PetriNet
    status : ExplorationStatus
    markings : np.ndarray, shape (n_states, n_places), unsigned int, tokens
        State ``i`` is ``markings[i]``; state 0 is the initial marking.
    parent : np.ndarray, shape (n_states,), int32
        BFS-tree parent of each state (-1 for state 0): following it gives a shortest
        firing sequence.
    n_expanded : int
        States ``0..n_expanded-1`` have all their successors recorded.
    n_edges : int
        Edges (state, enabled transition) of the expanded states.
    edge_offsets, edge_targets, edge_labels : np.ndarray or None
        The edges in CSR form (state ``i`` owns ``edge_offsets[i]:edge_offsets[i+1]``);
        None when the exploration did not store edges.
    fired : np.ndarray, shape (n_transitions,), bool
        Whether each transition fired from some expanded state.
    n_dead : int
        Expanded states that enable no transition.
    first_dead : int
        The dead state nearest to M0 in firing steps (-1 when there is none).
    elapsed_s : float
        Wall-clock time of the exploration [s].
    bytes_used : int
        Memory of the state store, table and edges at the end [bytes].
    """

    net: PetriNet
    status: ExplorationStatus
    markings: np.ndarray
    parent: np.ndarray
    n_expanded: int
    n_edges: int
    edge_offsets: np.ndarray | None
    edge_targets: np.ndarray | None
    edge_labels: np.ndarray | None
    fired: np.ndarray
    n_dead: int
    first_dead: int
    elapsed_s: float
    bytes_used: int
    _index: dict[bytes, int] | None = field(default=None, repr=False)

    @property
    def n_states(self) -> int:
        """Number of markings discovered."""
        return int(self.markings.shape[0])

    @property
    def is_complete(self) -> bool:
        """Whether this is the whole reachability graph."""
        return self.status.is_complete

    @property
    def has_edges(self) -> bool:
        """Whether the edges were stored."""
        return self.edge_offsets is not None

    def marking(self, state: int) -> np.ndarray:
        """The marking of a state as an int64 array.

        Parameters
        ----------
        state : int

        Returns
        -------
        np.ndarray, shape (n_places,), int64, tokens
        """
        marking: np.ndarray = self.markings[state].astype(np.int64)
        return marking

    def path_to(self, state: int) -> tuple[int, ...]:
        """State indices from M0 to ``state`` along the BFS tree.

        Parameters
        ----------
        state : int

        Returns
        -------
        tuple of int
            Starts with 0 and ends with ``state``.
        """
        path = [state]
        while self.parent[path[-1]] >= 0:
            path.append(int(self.parent[path[-1]]))
        return tuple(reversed(path))

    def trace(self, state: int) -> tuple[str, ...]:
        """A shortest firing sequence (transition ids) from M0 to ``state``.

        Parameters
        ----------
        state : int

        Returns
        -------
        tuple of str
            As long as the BFS distance of ``state`` from M0.
        """
        path = self.path_to(state)
        net = self.net
        sequence = []
        for a, b in zip(path, path[1:], strict=False):
            delta = self.markings[b].astype(np.int64) - self.markings[a].astype(np.int64)
            source = self.markings[a].astype(np.int64)
            sequence.append(_transition_between(net, source, delta))
        return tuple(sequence)

    def successors(self, state: int) -> list[tuple[str, int]]:
        """``(transition id, target state)`` for each edge out of an expanded state.

        Parameters
        ----------
        state : int
            An expanded state (``< n_expanded``).

        Returns
        -------
        list of (str, int)

        Raises
        ------
        GraphError
            If the exploration did not store edges.
        """
        offsets, targets, labels = self.edge_offsets, self.edge_targets, self.edge_labels
        if offsets is None or targets is None or labels is None:
            raise GraphError("this exploration did not store edges")
        lo, hi = offsets[state], offsets[state + 1]
        return [
            (self.net.transition_ids[t], int(s))
            for t, s in zip(labels[lo:hi], targets[lo:hi], strict=True)
        ]

    def index_of(self, marking: np.ndarray) -> int | None:
        """The state index of a marking, or None if it was not reached.

        Parameters
        ----------
        marking : np.ndarray, shape (n_places,), int

        Returns
        -------
        int or None
        """
        index = self._index
        if index is None:
            rows = self.markings
            index = {rows[i].tobytes(): i for i in range(len(rows))}
            object.__setattr__(self, "_index", index)
        key = np.asarray(marking).astype(self.markings.dtype).tobytes()
        return index.get(key)


def _transition_between(net: PetriNet, source: np.ndarray, delta: np.ndarray) -> str:
    candidates = np.flatnonzero(
        np.all(net.incidence == delta[:, None], axis=0) & np.all(net.pre <= source[:, None], axis=0)
    )
    return net.transition_ids[int(candidates[0])]


@dataclass(frozen=True)
class CompiledNet:
    """Sparse arrays of a net, as the kernels read them."""

    pre_ptr: np.ndarray
    pre_place: np.ndarray
    pre_weight: np.ndarray
    delta_ptr: np.ndarray
    delta_place: np.ndarray
    delta_value: np.ndarray
    filed_ptr: np.ndarray
    filed_transition: np.ndarray
    unit_mask: np.ndarray
    heavy_ptr: np.ndarray
    heavy_place: np.ndarray
    heavy_weight: np.ndarray
    output_mask: np.ndarray


def compile_net(net: PetriNet) -> CompiledNet:
    """The per-transition input arcs and non-zero token changes in CSR form.

    Each transition is also filed under one input place (the one whose tokens it needs
    most, ties to the first), so the explorer tests only transitions filed under a marked
    place; transitions without input places go in an extra last row.

    Parameters
    ----------
    net : PetriNet

    Returns
    -------
    CompiledNet
    """
    def csr(matrix: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        columns = matrix.T
        ptr = np.zeros(net.n_transitions + 1, dtype=np.int64)
        ptr[1:] = np.cumsum(np.count_nonzero(columns, axis=1))
        t_idx, p_idx = np.nonzero(columns)
        return ptr, p_idx.astype(np.int64), columns[t_idx, p_idx].astype(np.int64)

    pre_ptr, pre_place, pre_weight = csr(net.pre)
    delta_ptr, delta_place, delta_value = csr(net.incidence)
    has_input = net.pre.any(axis=0)
    # argmax of an empty axis is an error: a net without places files everything last.
    heaviest = (np.argmax(net.pre, axis=0) if net.n_places
                else np.zeros(net.n_transitions, dtype=np.int64))
    filed_under = np.where(has_input, heaviest, net.n_places)
    order = np.argsort(filed_under, kind="stable")
    filed_ptr = np.zeros(net.n_places + 2, dtype=np.int64)
    filed_ptr[1:] = np.cumsum(np.bincount(filed_under, minlength=net.n_places + 1))
    # The enabled test, split: arcs of weight 1 as one bit per place (a transition is
    # enabled only if its bits are all among the marked places'), heavier arcs as a list.
    unit_mask = _place_bits(net.pre == 1)
    heavy_ptr, heavy_place, heavy_weight = csr(np.where(net.pre > 1, net.pre, 0))
    return CompiledNet(pre_ptr, pre_place, pre_weight, delta_ptr, delta_place, delta_value,
                       filed_ptr, order.astype(np.int64), unit_mask, heavy_ptr, heavy_place,
                       heavy_weight, _place_bits(net.post == 1))


def _place_bits(arcs: np.ndarray) -> np.ndarray:
    """Each transition's places with an arc, as bits in words of 64 places.

    Parameters
    ----------
    arcs : np.ndarray, shape (n_places, n_transitions), bool

    Returns
    -------
    np.ndarray, shape (n_transitions, max(1, ceil(n_places / 64))), uint64
        Bit ``p % 64`` of word ``p // 64`` is set when place ``p`` has an arc.
    """
    n_places, n_transitions = arcs.shape
    bits = np.zeros((n_transitions, _bit_words(n_places)), dtype=np.uint64)
    t_idx, p_idx = np.nonzero(arcs.T)
    np.bitwise_or.at(bits, (t_idx, p_idx // 64),
                     np.left_shift(np.uint64(1), (p_idx % 64).astype(np.uint64)))
    return bits


def _bit_words(n_places: int) -> int:
    """64-bit words of a marking stored one bit per place."""
    return max(1, -(-n_places // 64))


def _row_width(n_places: int, dtype: np.dtype[Any]) -> int:
    """Columns per stored row, padded so a row is a whole number of uint64 words (for a
    store of one bit per place, the row's uint64 words)."""
    if dtype.type is np.bool_:
        return _bit_words(n_places)
    per_word = 8 // dtype.itemsize
    return max(per_word, -(-n_places // per_word) * per_word)


class _Store:
    """The growing arrays of one exploration."""

    def __init__(self, net: PetriNet, dtype: type, capacity: int, store_edges: bool) -> None:
        self.dtype: np.dtype[Any] = np.dtype(dtype)
        self.n_places = net.n_places
        self.width = _row_width(net.n_places, self.dtype)
        self.markings: np.ndarray = np.zeros((capacity, self.width),
                                             dtype=self._held_as(self.dtype))
        self.parent = np.full(capacity, -1, dtype=np.int32)
        self.table = np.full(_pow2(4 * capacity), k.EMPTY, dtype=np.int64)
        self.store_edges = store_edges
        label_dtype = np.int16 if net.n_transitions < 2**15 else np.int32
        edge_capacity = capacity * 4 if store_edges else 1
        self.edge_offsets = np.zeros(capacity + 1 if store_edges else 1, dtype=np.int64)
        self.edge_targets = np.zeros(edge_capacity, dtype=np.int32)
        self.edge_labels = np.zeros(edge_capacity, dtype=label_dtype)
        self.randoms = _hash_weights(net.n_places)
        self.scratch = np.zeros(self.width, dtype=self.dtype)

    @staticmethod
    def _held_as(dtype: np.dtype[Any]) -> type:
        return np.uint64 if dtype.type is np.bool_ else dtype.type

    @property
    def is_bits(self) -> bool:
        """Whether the store holds one bit per place."""
        return self.dtype.type is np.bool_

    @property
    def token_max(self) -> int:
        """The most tokens a place can hold in this store."""
        if self.is_bits:
            return 1
        return int(min(np.iinfo(self.dtype).max, np.iinfo(np.int64).max))

    @property
    def words(self) -> np.ndarray:
        return self.markings.view(np.uint64)

    def rows(self, n_states: int) -> np.ndarray:
        """The first ``n_states`` markings, shape (n_states, n_places), tokens (uint8 for a
        store of bits)."""
        if not self.is_bits:
            rows: np.ndarray = self.markings[:n_states, : self.n_places]
            return rows
        little = self.markings[:n_states].astype("<u8", copy=False).view(np.uint8)
        unpacked: np.ndarray = np.unpackbits(little, axis=1, count=self.n_places,
                                             bitorder="little")
        return unpacked

    def set_rows(self, rows: np.ndarray) -> None:
        """Store ``rows`` (shape (n, n_places), tokens) as the first n markings."""
        n_states = rows.shape[0]
        if not self.is_bits:
            self.markings[:n_states, : self.n_places] = rows
            return
        packed = np.packbits(rows.astype(np.uint8), axis=1, bitorder="little")
        little = self.markings[:n_states].astype("<u8", copy=False).view(np.uint8)
        little[:, : packed.shape[1]] = packed
        self.markings[:n_states] = little.view("<u8")

    def rehash(self, n_states: int) -> None:
        """Insert states ``0..n_states-1`` into the (empty) table."""
        if self.is_bits:
            k.compiled(k.rehash_bits)(self.table, self.markings, self.randoms, n_states)
        else:
            k.compiled(k.rehash)(self.table, self.markings, self.randoms, n_states)

    @property
    def nbytes(self) -> int:
        return sum(
            a.nbytes for a in (self.markings, self.parent, self.table, self.edge_offsets,
                               self.edge_targets, self.edge_labels)
        )

    def grow_states(self, n_states: int) -> None:
        capacity = 2 * self.markings.shape[0]
        self.markings = _grown(self.markings, capacity, n_states)
        self.parent = _grown(self.parent, capacity, n_states, fill=-1)
        if self.store_edges:
            self.edge_offsets = _grown(self.edge_offsets, capacity + 1, n_states + 1)

    def grow_table(self, n_states: int) -> None:
        self.table = np.full(2 * self.table.shape[0], k.EMPTY, dtype=np.int64)
        self.rehash(n_states)

    def grow_edges(self, n_edges: int) -> None:
        capacity = 2 * self.edge_targets.shape[0]
        self.edge_targets = _grown(self.edge_targets, capacity, n_edges)
        self.edge_labels = _grown(self.edge_labels, capacity, n_edges)

    def widen(self, n_states: int) -> _Store:
        """A copy holding the same states in the next wider dtype."""
        wider = _DTYPES[_DTYPES.index(self.dtype.type) + 1]
        new = object.__new__(_Store)
        new.__dict__.update(self.__dict__)
        new.dtype = np.dtype(wider)
        new.width = _row_width(self.n_places, new.dtype)
        new.markings = np.zeros((self.markings.shape[0], new.width), dtype=wider)
        # The hash is of the tokens, whatever the store: the table stays valid.
        new.markings[:n_states, : self.n_places] = self.rows(n_states)
        new.scratch = np.zeros(new.width, dtype=wider)
        return new

    def growth_bytes(self, status: int) -> int:
        if status == k.GROW_STATES:
            return self.markings.nbytes + self.parent.nbytes + self.edge_offsets.nbytes
        if status == k.GROW_TABLE:
            return self.table.nbytes
        if status == k.GROW_EDGES:
            return self.edge_targets.nbytes + self.edge_labels.nbytes
        if self.is_bits:  # to one byte per place
            return int(self.markings.shape[0]) * _row_width(self.n_places, np.dtype(np.uint8))
        return self.markings.nbytes  # widening at most doubles the marking store


def _hash_weights(n_places: int) -> np.ndarray:
    """The fixed odd multipliers ``R`` of the linear marking hash, one per place.

    A splitmix64 stream (the finaliser applied to multiples of the golden ratio), so that
    the weights need no ``numpy.random``, whose import alone costs about 20-50 ms here.
    """
    golden = np.arange(1, n_places + 1, dtype=np.uint64) * np.uint64(0x9E3779B97F4A7C15)
    weights: np.ndarray = k.interpreted(k._mix, golden) | np.uint64(1)
    return weights


def _hash_changes(net: PetriNet, weights: np.ndarray) -> np.ndarray:
    """How each transition changes the linear marking hash: ``sum_p C[p, t] R[p]`` mod 2^64.

    Parameters
    ----------
    net : PetriNet
    weights : np.ndarray, shape (n_places,), uint64
        The hash's place weights ``R`` (:func:`_hash_weights`).

    Returns
    -------
    np.ndarray, shape (n_transitions,), uint64
    """
    # int64 -> uint64 is two's complement, so the products and the sum wrap mod 2^64.
    changes: np.ndarray = (net.incidence.T.astype(np.int64).astype(np.uint64)
                           * weights).sum(axis=1, dtype=np.uint64)
    return changes


def _pow2(n: int) -> int:
    return 1 << max(4, int(n - 1).bit_length())


def _grown(array: np.ndarray, capacity: int, used: int, fill: int = 0) -> np.ndarray:
    shape = (capacity, *array.shape[1:])
    grown = np.full(shape, fill, dtype=array.dtype) if fill else np.zeros(shape, array.dtype)
    grown[:used] = array[:used]
    return grown


def _initial_dtype(net: PetriNet) -> type:
    largest = int(max(net.initial_marking.max(initial=0), net.post.max(initial=0)))
    if largest <= 1 and net.pre.max(initial=0) <= 1:
        return np.bool_
    for dtype in _DTYPES[1:]:
        if largest <= np.iinfo(dtype).max:
            return dtype
    raise TokenOverflowError(
        f"the initial marking or an arc weight of net '{net.name}' ({largest} tokens) does not "
        "fit 64 bits")


@dataclass
class _SmallRun:
    """Where the Python explorer stopped: ``status`` None hands the rest to the kernel."""

    n_states: int
    head: int
    n_edges: int
    fired: list[int]
    n_dead: int
    first_dead: int
    status: ExplorationStatus | None


def _explore_small(net: PetriNet, compiled: CompiledNet, limits: ExplorationLimits,
                   store: _Store, started: float) -> _SmallRun:
    """Breadth-first search in Python while the state space is small, into ``store``.

    It visits successors in exactly the kernel's order (places in order, each with the
    transitions filed under it, then those without inputs), so states, parents and edges
    are numbered as the kernel numbers them. It stops before a state whose expansion the
    kernel would have to interrupt (an array to grow, a token past the store's dtype), once
    more than :data:`SMALL_STATES` states are known and after :data:`SMALL_TESTS` enabled
    tests; then
    ``status`` is None and the kernel resumes from ``head``. State and time limits end it
    as they end the kernel.

    Parameters
    ----------
    net : PetriNet
    compiled : CompiledNet
    limits : ExplorationLimits
    store : _Store
        Empty; receives the markings, parents and edges found.
    started : float
        ``time.perf_counter()`` at the start of the exploration [s].

    Returns
    -------
    _SmallRun
    """
    def rows(ptr: np.ndarray, first: np.ndarray, second: np.ndarray) -> list[list[tuple[int, int]]]:
        return [list(zip(first[ptr[t]:ptr[t + 1]].tolist(), second[ptr[t]:ptr[t + 1]].tolist(),
                         strict=True)) for t in range(net.n_transitions)]

    pre = rows(compiled.pre_ptr, compiled.pre_place, compiled.pre_weight)
    delta = rows(compiled.delta_ptr, compiled.delta_place, compiled.delta_value)
    # The kernel's enabled test in Python ints: the weight-1 input places as one bit mask
    # (tested against the state's unmarked places in one operation), heavier arcs listed.
    bit = [1 << p for p in range(net.n_places)]
    entries = [(t, sum(bit[q] for q, w in pre[t] if w == 1),
                [(q, w) for q, w in pre[t] if w > 1], delta[t])
               for t in range(net.n_transitions)]
    filed_ptr = compiled.filed_ptr.tolist()
    filed_all = compiled.filed_transition.tolist()
    filed = [[entries[t] for t in filed_all[filed_ptr[p]:filed_ptr[p + 1]]]
             for p in range(net.n_places + 1)]
    without_inputs = filed[net.n_places]
    n_transitions = net.n_transitions
    token_max = store.token_max
    capacity, table_slots = store.markings.shape[0], store.table.shape[0]
    edge_capacity = store.edge_targets.shape[0]
    store_edges = limits.store_edges
    m0 = tuple(int(x) for x in net.initial_marking)
    index = {m0: 0}
    states = [m0]
    parent = [-1]
    targets: list[int] = []
    labels: list[int] = []
    offsets = [0]
    fired = bytearray(n_transitions)
    n_dead, first_dead, head, n_edges = 0, -1, 0, 0
    status: ExplorationStatus | None = ExplorationStatus.COMPLETE
    tests = 0
    while head < len(states):
        n_states = len(states)
        if (n_states > SMALL_STATES or n_states + n_transitions > capacity
                or 2 * (n_states + n_transitions) > table_slots
                or (store_edges and n_edges + n_transitions > edge_capacity)):
            status = None
            break
        if tests > SMALL_TESTS:
            status = None
            break
        if head & 63 == 63 and time.perf_counter() - started > limits.max_seconds:
            status = ExplorationStatus.TIME_LIMIT
            break
        m = states[head]
        edges_at_start, states_at_start = n_edges, n_states
        n_enabled = 0
        stop: ExplorationStatus | None = ExplorationStatus.COMPLETE
        marked = 0
        groups = []
        for p, tokens in enumerate(m):
            if tokens:
                marked |= bit[p]
                groups.append(filed[p])
        groups.append(without_inputs)
        unmarked = ~marked
        for candidates in groups:
            tests += len(candidates)
            for t, unit_bits, heavy, changes in candidates:
                if unit_bits & unmarked or (heavy and not all(m[q] >= w for q, w in heavy)):
                    continue
                n_enabled += 1
                successor = list(m)
                for q, d in changes:
                    successor[q] += d
                    if successor[q] > token_max:
                        stop = None  # the kernel widens the store: it takes over here
                        break
                if stop is None:
                    break
                key = tuple(successor)
                target = index.get(key)
                if target is None:
                    if len(states) >= limits.max_states:
                        stop = ExplorationStatus.STATE_LIMIT
                        break
                    target = index[key] = len(states)
                    states.append(key)
                    parent.append(head)
                fired[t] = 1
                if store_edges:
                    targets.append(target)
                    labels.append(t)
                n_edges += 1
            if stop is not ExplorationStatus.COMPLETE:
                break
        if stop is not ExplorationStatus.COMPLETE:
            # As the kernel does: this state's edges are dropped (a state limit keeps their
            # count when edges are not stored), the states it found stay.
            if store_edges or stop is None:
                n_edges = edges_at_start
            del targets[edges_at_start:], labels[edges_at_start:]
            if stop is None:  # the kernel will find them again, in the same order
                for key in states[states_at_start:]:
                    del index[key]
                del states[states_at_start:], parent[states_at_start:]
            status = stop
            break
        if n_enabled == 0:
            if n_dead == 0:
                first_dead = head
            n_dead += 1
        head += 1
        if store_edges:
            offsets.append(n_edges)
    n_states = len(states)
    store.set_rows(np.array(states, dtype=np.int64).reshape(n_states, net.n_places))
    store.parent[:n_states] = parent
    if store_edges:
        store.edge_offsets[: head + 1] = offsets
        store.edge_targets[:n_edges] = targets
        store.edge_labels[:n_edges] = labels
    return _SmallRun(n_states, head, n_edges, [t for t in range(n_transitions) if fired[t]],
                     n_dead, first_dead, status)


def explore(
    net: PetriNet,
    limits: ExplorationLimits | None = None,
    progress: Callable[[Progress], None] | None = None,
    progress_every_s: float = 1.0,
) -> ReachabilityGraph:
    """Build the reachability graph breadth first, within explicit limits.

    Parameters
    ----------
    net : PetriNet
    limits : ExplorationLimits, optional
        Bounds on states, memory and time; see :class:`ExplorationLimits`.
    progress : callable, optional
        Called with a :class:`Progress` about every ``progress_every_s`` seconds.
    progress_every_s : float
        Interval between progress calls [s].

    Returns
    -------
    ReachabilityGraph
        Complete, or partial with the limit that stopped it in ``status``.

    Examples
    --------
    >>> from petrikit.models import carry_feedback
    >>> graph = explore(carry_feedback())
    >>> graph.status.value, graph.n_states, graph.n_edges
    ('complete', 26, 48)
    """
    limits = limits or ExplorationLimits()
    started = time.perf_counter()
    compiled = compile_net(net)
    capacity = 1 << 12
    store = _Store(net, _initial_dtype(net), capacity, limits.store_edges)
    fired = np.zeros(net.n_transitions, dtype=np.bool_)
    dead_info = np.array([0, -1], dtype=np.int64)
    # A small state space is explored in Python, which needs no compiled code (numba's
    # start-up is about a second); a larger one is handed to the kernel where Python stopped.
    small = _explore_small(net, compiled, limits, store, started)
    n_states, head, n_edges = small.n_states, small.head, small.n_edges
    fired[small.fired] = True
    dead_info[:] = (small.n_dead, small.first_dead)
    status = small.status or ExplorationStatus.COMPLETE
    if small.status is None and head < n_states:
        store.rehash(n_states)
    last_report = started
    while small.status is None and head < n_states:
        if store.is_bits:
            code, n_states, head, n_edges = k.compiled(k.expand_bits)(
                store.markings, n_states, head, _CHUNK_STATES, limits.max_states,
                store.table, store.randoms, store.parent, compiled.filed_ptr,
                compiled.filed_transition, compiled.unit_mask, compiled.output_mask,
                _hash_changes(net, store.randoms), limits.store_edges, store.edge_offsets,
                store.edge_targets, store.edge_labels, n_edges, fired, dead_info,
            )
        else:
            code, n_states, head, n_edges = k.compiled(k.expand)(
                store.markings, store.words, n_states, head, _CHUNK_STATES,
                limits.max_states, store.table, store.randoms, store.parent,
                compiled.pre_ptr, compiled.pre_place, compiled.pre_weight,
                compiled.delta_ptr, compiled.delta_place, compiled.delta_value,
                compiled.filed_ptr, compiled.filed_transition, compiled.unit_mask,
                compiled.heavy_ptr, compiled.heavy_place, compiled.heavy_weight, net.n_places,
                limits.store_edges, store.edge_offsets, store.edge_targets, store.edge_labels,
                n_edges, fired, dead_info, store.scratch, store.scratch.view(np.uint64),
                np.int64(store.token_max),
            )
        if code == k.DONE:
            break
        if code == k.STATE_LIMIT:
            status = ExplorationStatus.STATE_LIMIT
            break
        now = time.perf_counter()
        if now - started > limits.max_seconds:
            status = ExplorationStatus.TIME_LIMIT
            break
        if code in (k.GROW_STATES, k.GROW_TABLE, k.GROW_EDGES, k.OVERFLOW):
            if store.nbytes + store.growth_bytes(code) > limits.max_bytes:
                status = ExplorationStatus.MEMORY_LIMIT
                break
            if code == k.GROW_STATES:
                store.grow_states(n_states)
            elif code == k.GROW_TABLE:
                store.grow_table(n_states)
            elif code == k.GROW_EDGES:
                store.grow_edges(n_edges)
            elif store.dtype.type is _DTYPES[-1]:
                status = ExplorationStatus.TOKEN_LIMIT
                break
            else:
                store = store.widen(n_states)
        if progress is not None and now - last_report >= progress_every_s:
            last_report = now
            progress(Progress(n_states, head, n_edges, now - started, store.nbytes))
    elapsed = time.perf_counter() - started
    edges = limits.store_edges
    return ReachabilityGraph(
        net=net,
        status=status,
        markings=store.rows(n_states),
        parent=store.parent[:n_states],
        n_expanded=head,
        n_edges=n_edges,
        edge_offsets=store.edge_offsets[: head + 1] if edges else None,
        edge_targets=store.edge_targets[:n_edges] if edges else None,
        edge_labels=store.edge_labels[:n_edges] if edges else None,
        fired=fired,
        n_dead=int(dead_info[0]),
        first_dead=int(dead_info[1]),
        elapsed_s=elapsed,
        bytes_used=store.nbytes,
    )
