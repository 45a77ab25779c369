"""Inner loops of the explicit-state explorer, run interpreted or compiled by numba.

Markings are rows of a 2-D unsigned array whose row width is padded to a multiple of 8
bytes, so the same buffer can be viewed as ``uint64`` words for fast comparison. The hash
of a marking is linear in its tokens, ``h(M) = sum_p M[p] * R[p] (mod 2**64)``, so a
successor's hash is updated from the arcs of one transition instead of recomputed over
every place; a finaliser mixes it before it picks a slot. The open-addressing table packs
a state index (low 40 bits) and 23 bits of the hash (high bits) into one ``int64``.

Every kernel is resumable: it expands states from ``head`` on, stops at a budget or when
the caller must grow an array, and never leaves a half-expanded state behind.

Each kernel is written once, as plain Python over numpy arrays. :func:`compiled` gives its
numba twin (``njit(cache=True)``); :func:`interpreted` runs the same code in the
interpreter. numba costs about a second per process before the first compiled call
(importing it, initialising LLVM, loading the cached machine code), so small inputs
(:data:`SMALL_STATES`) run interpreted and a small net never imports numba at all; the
answers are the same either way (``tests/petrikit/test_small_path.py``).
"""

from __future__ import annotations

import types
from collections.abc import Callable
from typing import Any

import numpy as np

INDEX_BITS = 40
INDEX_MASK = (1 << INDEX_BITS) - 1
TAG_SHIFT = INDEX_BITS + 1  # 23 tag bits keep every entry positive
EMPTY = -1

# Status codes returned by ``expand``.
DONE = 0  # every discovered state is expanded
BUDGET = 1  # the expansion budget of this call is spent
GROW_STATES = 2  # the marking store is full
GROW_EDGES = 3  # the edge store is full
INT64_MAX = np.int64(2**63 - 1)
OVERFLOW = 4  # a successor's token count does not fit the marking dtype
STATE_LIMIT = 5  # the caller's state limit stops the exploration
GROW_TABLE = 6  # the hash table is half full

#: Up to this many states (graph nodes) :func:`run` runs a kernel interpreted: Tarjan's
#: algorithm takes about 20 us a state so, 0.1 s at most, less than numba's start-up.
SMALL_STATES = 4096

_NJIT_OPTIONS: dict[str, dict[str, Any]] = {}
_compiled_namespace: dict[str, Any] | None = None


def _kernel(**options: Any) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """Register a function as a kernel with its ``njit`` options (compiled on demand)."""
    def register(func: Callable[..., Any]) -> Callable[..., Any]:
        _NJIT_OPTIONS[func.__name__] = options
        return func

    return register


def compiled(kernel: Callable[..., Any]) -> Any:
    """The numba-compiled twin of a kernel (numba is imported on the first call).

    The twins live in their own copy of this module's namespace, where every kernel name
    is bound to its dispatcher, so that compiled kernels call compiled helpers while the
    module's own functions stay plain Python.

    Parameters
    ----------
    kernel : callable
        A function of this module registered as a kernel.

    Returns
    -------
    numba.core.registry.CPUDispatcher
    """
    global _compiled_namespace
    if _compiled_namespace is None:
        _import_numba_without_blas_probe()
        from numba import njit

        namespace = dict(globals())
        namespace["_prefetch"] = _prefetch_intrinsic()
        for name, options in _NJIT_OPTIONS.items():
            plain = namespace[name]
            twin = types.FunctionType(plain.__code__, namespace, name, plain.__defaults__,
                                      plain.__closure__)
            twin.__qualname__ = plain.__qualname__
            twin.__doc__ = plain.__doc__
            namespace[name] = njit(cache=True, **options)(twin)
        _compiled_namespace = namespace
    return _compiled_namespace[kernel.__name__]


def _import_numba_without_blas_probe() -> None:
    """Import numba, and its array registry without the BLAS probe's import of scipy.linalg.

    numba loads all its registries before the first kernel is compiled or loaded from its
    cache; one of them, ``numba.np.arraymath``, probes for BLAS once, by importing
    ``scipy.linalg`` (0.3 s of CPU here, a third of numba's start-up), for the float
    ``np.correlate`` / ``np.convolve`` only, which no kernel here uses. When scipy.linalg is
    not loaded yet, the probe is made to fail (``None`` in ``sys.modules`` stops that import)
    while that module loads, and the entry is removed after: a later ``import scipy.linalg``
    works as usual, and numba's ``np.dot`` and ``np.linalg`` still use BLAS (they probe
    again when they are compiled); only a numba-compiled float ``np.correlate`` in this
    process would use its own loop instead.
    """
    import sys

    probe = "scipy.linalg.cython_blas"
    if "numba.np.arraymath" in sys.modules or "scipy.linalg" in sys.modules:
        return
    sys.modules[probe] = None  # type: ignore[assignment]
    try:
        import numba.np.arraymath  # noqa: F401 - imported for its side effect, see above
    finally:
        if sys.modules.get(probe, 0) is None:
            del sys.modules[probe]


def interpreted(kernel: Callable[..., Any], *args: Any) -> Any:
    """Run a kernel in the interpreter, with numba's wrap-around uint64 arithmetic.

    Parameters
    ----------
    kernel : callable
        A function of this module registered as a kernel.
    *args
        Its arguments.

    Returns
    -------
    Whatever the kernel returns.
    """
    with np.errstate(over="ignore"):  # the hash multiplies wrap modulo 2**64, as compiled
        return kernel(*args)


def run(kernel: Callable[..., Any], n_states: int, *args: Any) -> Any:
    """Run a kernel interpreted on inputs of up to :data:`SMALL_STATES` states, else compiled.

    Parameters
    ----------
    kernel : callable
        A function of this module registered as a kernel.
    n_states : int
        The size that decides.
    *args
        The kernel's arguments.

    Returns
    -------
    Whatever the kernel returns.
    """
    if n_states <= SMALL_STATES:
        return interpreted(kernel, *args)
    return compiled(kernel)(*args)


@_kernel(inline="always")
def _mix(h):
    # splitmix64 finaliser: spreads the linear hash over all bits.
    h ^= h >> np.uint64(30)
    h *= np.uint64(0xBF58476D1CE4E5B9)
    h ^= h >> np.uint64(27)
    h *= np.uint64(0x94D049BB133111EB)
    h ^= h >> np.uint64(31)
    return h


@_kernel(inline="always")
def row_hash(row, randoms):
    """Linear hash of one marking row (before mixing)."""
    h = np.uint64(0)
    for p in range(randoms.shape[0]):
        h += np.uint64(row[p]) * randoms[p]
    return h


@_kernel(inline="always")
def _lookup_or_insert(table, mask, mixed, words, store_words, n_states):
    """Find ``words`` (mixed hash ``mixed``) in the table; insert it as state ``n_states``
    if absent.

    Returns the state index, whether it was inserted, and the slot it occupies.
    """
    tag = np.int64(mixed >> np.uint64(TAG_SHIFT))
    slot = np.int64(mixed & np.uint64(mask))
    n_words = words.shape[0]
    while True:
        entry = table[slot]
        if entry == EMPTY:
            table[slot] = (tag << INDEX_BITS) | n_states
            return n_states, True, slot
        if (entry >> INDEX_BITS) == tag:
            index = entry & INDEX_MASK
            same = True
            for k in range(n_words):
                if store_words[index, k] != words[k]:
                    same = False
                    break
            if same:
                return index, False, slot
        slot = (slot + 1) & mask


def _prefetch(array, index):
    """Hint that ``array[index]`` will be read soon (a no-op when interpreted; compiled,
    LLVM's prefetch intrinsic: see :func:`_prefetch_intrinsic`)."""


def _prefetch_intrinsic() -> Any:
    """``llvm.prefetch`` of one array element, as a numba intrinsic (imports numba)."""
    from llvmlite import ir
    from numba.core import cgutils, types
    from numba.extending import intrinsic

    @intrinsic
    def prefetch(typingctx, array, index):
        def codegen(context, builder, signature, args):
            array_type = signature.args[0]
            view = context.make_array(array_type)(context, builder, args[0])
            pointer = cgutils.get_item_pointer(context, builder, array_type, view, [args[1]],
                                               wraparound=False)
            byte_pointer = ir.IntType(8).as_pointer()
            i32 = ir.IntType(32)
            function = cgutils.get_or_insert_function(
                builder.module, ir.FunctionType(ir.VoidType(), [byte_pointer, i32, i32, i32]),
                "llvm.prefetch.p0")
            # read, high temporal locality, data cache
            builder.call(function, [builder.bitcast(pointer, byte_pointer), ir.Constant(i32, 0),
                                    ir.Constant(i32, 3), ir.Constant(i32, 1)])
            return context.get_dummy_value()

        return types.void(array, index), codegen

    return prefetch


@_kernel()
def rehash(table, markings, randoms, n_states):
    """Insert states ``0..n_states-1`` into an empty table (after growing it)."""
    mask = table.shape[0] - 1
    for i in range(n_states):
        mixed = _mix(row_hash(markings[i], randoms))
        tag = np.int64(mixed >> np.uint64(TAG_SHIFT))
        slot = np.int64(mixed & np.uint64(mask))
        while table[slot] != EMPTY:
            slot = (slot + 1) & mask
        table[slot] = (tag << INDEX_BITS) | i


@_kernel()
def expand(
    markings, store_words, n_states, head, budget, max_states,
    table, randoms, parent,
    pre_ptr, pre_place, pre_weight, delta_ptr, delta_place, delta_value,
    filed_ptr, filed_transition, unit_mask, heavy_ptr, heavy_place, heavy_weight, n_places,
    store_edges, edge_offsets, edge_targets, edge_labels, n_edges,
    fired, dead_info, scratch, scratch_words, token_max,
):
    """Breadth-first expansion from ``head`` (see the module docstring).

    Each transition is filed under one of its input places (``filed_ptr`` /
    ``filed_transition``, CSR by place; transitions without inputs under the extra row
    ``n_places``), so only the transitions filed under a marked place are tested. The test
    compares the transition's weight-1 input places as bits (``unit_mask``, one row of
    64-place words per transition) with the marked places of the state, without a branch
    per arc, then checks its heavier arcs (``heavy_*``, CSR by transition).

    Returns
    -------
    status, n_states, head, n_edges
    """
    n_transitions = pre_ptr.shape[0] - 1
    mask = table.shape[0] - 1
    capacity = markings.shape[0]
    edge_capacity = edge_targets.shape[0]
    n_words = scratch_words.shape[0]
    # A state's successors are all computed first, their table slots prefetched, and only
    # then looked up: the lookups' cache misses overlap instead of following one another.
    successors = np.empty((max(n_transitions, 1), n_words), dtype=np.uint64)
    successor_transition = np.empty(max(n_transitions, 1), dtype=np.int64)
    successor_hash = np.empty(max(n_transitions, 1), dtype=np.uint64)
    n_mask_words = unit_mask.shape[1]
    marked = np.zeros(n_mask_words, dtype=np.uint64)
    expanded = 0
    while head < n_states:
        if expanded >= budget:
            return BUDGET, n_states, head, n_edges
        if n_states + n_transitions > capacity:
            return GROW_STATES, n_states, head, n_edges
        if 2 * (n_states + n_transitions) > table.shape[0]:
            return GROW_TABLE, n_states, head, n_edges
        if store_edges and n_edges + n_transitions > edge_capacity:
            return GROW_EDGES, n_states, head, n_edges
        for k in range(n_words):
            scratch_words[k] = store_words[head, k]
        h0 = row_hash(scratch, randoms)
        for w in range(n_mask_words):
            marked[w] = 0
        for p in range(n_places):
            marked[p >> 6] |= np.uint64(scratch[p] != 0) << np.uint64(p & 63)
        n_successors = 0
        for p in range(n_places + 1):
            if p < n_places and scratch[p] == 0:
                continue
            for f in range(filed_ptr[p], filed_ptr[p + 1]):
                t = filed_transition[f]
                missing = np.uint64(0)
                for w in range(n_mask_words):
                    missing |= unit_mask[t, w] & ~marked[w]
                if missing != 0:
                    continue
                enabled = True
                for a in range(heavy_ptr[t], heavy_ptr[t + 1]):
                    if scratch[heavy_place[a]] < heavy_weight[a]:
                        enabled = False
                        break
                if not enabled:
                    continue
                h = h0
                for a in range(delta_ptr[t], delta_ptr[t + 1]):
                    q = delta_place[a]
                    value = np.int64(scratch[q])
                    # Compared before adding: value + delta could wrap around int64.
                    if delta_value[a] > 0 and value > token_max - delta_value[a]:
                        # Undo what this transition changed so far: nothing of this state
                        # is recorded yet, the caller widens the store and expands it again.
                        for b in range(delta_ptr[t], a):
                            scratch[delta_place[b]] -= delta_value[b]
                        return OVERFLOW, n_states, head, n_edges
                    scratch[q] = value + delta_value[a]
                    h += np.uint64(delta_value[a]) * randoms[q]
                mixed = _mix(h)
                _prefetch(table, np.int64(mixed & np.uint64(mask)))
                for k in range(n_words):
                    successors[n_successors, k] = scratch_words[k]
                successor_transition[n_successors] = t
                successor_hash[n_successors] = mixed
                n_successors += 1
                for a in range(delta_ptr[t], delta_ptr[t + 1]):
                    q = delta_place[a]
                    scratch[q] = scratch[q] - delta_value[a]
        code, n_states, n_edges = _record(
            n_successors, successors, successor_transition, successor_hash, table, mask,
            store_words, n_states, max_states, head, parent, fired, store_edges, edge_targets,
            edge_labels, n_edges)
        if code == STATE_LIMIT:
            return STATE_LIMIT, n_states, head, n_edges
        if n_successors == 0:
            if dead_info[0] == 0:
                dead_info[1] = head
            dead_info[0] += 1
        head += 1
        if store_edges:
            edge_offsets[head] = n_edges
        expanded += 1
    return DONE, n_states, head, n_edges


@_kernel(inline="always")
def bits_hash(words, randoms):
    """The linear hash of a marking stored one bit per place (``row_hash``'s value for the
    same tokens, so a table stays valid when the store is widened to bytes)."""
    h = np.uint64(0)
    for p in range(randoms.shape[0]):
        if (words[p >> 6] >> np.uint64(p & 63)) & np.uint64(1):
            h += randoms[p]
    return h


@_kernel()
def rehash_bits(table, store_words, randoms, n_states):
    """:func:`rehash` for a store of one bit per place."""
    mask = table.shape[0] - 1
    for i in range(n_states):
        mixed = _mix(bits_hash(store_words[i], randoms))
        tag = np.int64(mixed >> np.uint64(TAG_SHIFT))
        slot = np.int64(mixed & np.uint64(mask))
        while table[slot] != EMPTY:
            slot = (slot + 1) & mask
        table[slot] = (tag << INDEX_BITS) | i


@_kernel(inline="always")
def _record(n_successors, successors, successor_transition, successor_hash, table, mask,
            store_words, n_states, max_states, head, parent, fired, store_edges, edge_targets,
            edge_labels, n_edges):
    """Look up a state's successors, insert the new ones and record the edges.

    Returns ``(status, n_states, n_edges)``: ``STATE_LIMIT`` (nothing of this state is
    recorded when edges are stored) or ``DONE``.
    """
    n_words = store_words.shape[1]
    edges_at_start = n_edges
    for j in range(n_successors):
        target, inserted, slot = _lookup_or_insert(
            table, mask, successor_hash[j], successors[j], store_words, n_states
        )
        t = successor_transition[j]
        if inserted:
            if n_states >= max_states:
                # Undo the insertion: nothing was inserted after it, so emptying its
                # slot restores the table exactly. Without stored edges the count
                # keeps those found from this state (the partial run's note has
                # always counted them).
                table[slot] = EMPTY
                if store_edges:
                    n_edges = edges_at_start
                return STATE_LIMIT, n_states, n_edges
            for k in range(n_words):
                store_words[n_states, k] = successors[j, k]
            parent[n_states] = head
            n_states += 1
        fired[t] = True
        if store_edges:
            edge_targets[n_edges] = target
            edge_labels[n_edges] = t
        n_edges += 1
    return DONE, n_states, n_edges


@_kernel()
def expand_bits(
    store_words, n_states, head, budget, max_states, table, randoms, parent,
    filed_ptr, filed_transition, take_bits, give_bits, hash_change,
    store_edges, edge_offsets, edge_targets, edge_labels, n_edges, fired, dead_info,
):
    """:func:`expand` for a store of one bit per place (every marking so far 1-safe, every
    arc of weight 1).

    A transition is enabled when its input places (``take_bits``, one row of 64-place words
    per transition) are all marked; its successor is the state without them, with its
    output places (``give_bits``) added, and its hash the state's plus ``hash_change[t]``
    (the transition's token changes times the place weights). An output place that is still
    marked would hold two tokens: the kernel returns ``OVERFLOW`` before it records
    anything of the state, and the caller widens the store to bytes. Successors, states,
    edges and statistics are those :func:`expand` finds, in the same order.

    Returns
    -------
    status, n_states, head, n_edges
    """
    n_places = randoms.shape[0]
    n_transitions = filed_transition.shape[0]
    mask = table.shape[0] - 1
    capacity = store_words.shape[0]
    edge_capacity = edge_targets.shape[0]
    n_words = store_words.shape[1]
    successors = np.empty((max(n_transitions, 1), n_words), dtype=np.uint64)
    successor_transition = np.empty(max(n_transitions, 1), dtype=np.int64)
    successor_hash = np.empty(max(n_transitions, 1), dtype=np.uint64)
    state = np.empty(n_words, dtype=np.uint64)
    expanded = 0
    while head < n_states:
        if expanded >= budget:
            return BUDGET, n_states, head, n_edges
        if n_states + n_transitions > capacity:
            return GROW_STATES, n_states, head, n_edges
        if 2 * (n_states + n_transitions) > table.shape[0]:
            return GROW_TABLE, n_states, head, n_edges
        if store_edges and n_edges + n_transitions > edge_capacity:
            return GROW_EDGES, n_states, head, n_edges
        for w in range(n_words):
            state[w] = store_words[head, w]
        h0 = bits_hash(state, randoms)
        n_successors = 0
        for p in range(n_places + 1):
            if p < n_places and (state[p >> 6] >> np.uint64(p & 63)) & np.uint64(1) == 0:
                continue
            for f in range(filed_ptr[p], filed_ptr[p + 1]):
                t = filed_transition[f]
                missing = np.uint64(0)
                for w in range(n_words):
                    missing |= take_bits[t, w] & ~state[w]
                if missing != 0:
                    continue
                clash = np.uint64(0)
                for w in range(n_words):
                    kept = state[w] & ~take_bits[t, w]
                    clash |= kept & give_bits[t, w]
                    successors[n_successors, w] = kept | give_bits[t, w]
                if clash != 0:
                    return OVERFLOW, n_states, head, n_edges
                mixed = _mix(h0 + hash_change[t])
                _prefetch(table, np.int64(mixed & np.uint64(mask)))
                successor_transition[n_successors] = t
                successor_hash[n_successors] = mixed
                n_successors += 1
        code, n_states, n_edges = _record(
            n_successors, successors, successor_transition, successor_hash, table, mask,
            store_words, n_states, max_states, head, parent, fired, store_edges, edge_targets,
            edge_labels, n_edges)
        if code == STATE_LIMIT:
            return STATE_LIMIT, n_states, head, n_edges
        if n_successors == 0:
            if dead_info[0] == 0:
                dead_info[1] = head
            dead_info[0] += 1
        head += 1
        if store_edges:
            edge_offsets[head] = n_edges
        expanded += 1
    return DONE, n_states, head, n_edges


@_kernel()
def _tarjan(n_states, edge_offsets, edge_targets):
    """Iterative Tarjan over a CSR graph.

    Returns
    -------
    component : np.ndarray, shape (n_states,), int32
        Component id of each state; ids are in reverse topological order (a component's
        successors have smaller ids), so bottom components are the ones with no edge to a
        smaller id.
    n_components : int
    """
    # int32 state numbers (the edge targets are int32 too); edge positions stay int64.
    index = np.full(n_states, -1, dtype=np.int32)
    low = np.zeros(n_states, dtype=np.int32)
    on_stack = np.zeros(n_states, dtype=np.bool_)
    component = np.full(n_states, -1, dtype=np.int32)
    stack = np.empty(n_states, dtype=np.int32)
    call_node = np.empty(n_states, dtype=np.int32)
    call_edge = np.empty(n_states, dtype=np.int64)
    stack_top = 0
    counter = 0
    n_components = 0
    for root in range(n_states):
        if index[root] != -1:
            continue
        depth = 0
        call_node[0] = root
        call_edge[0] = edge_offsets[root]
        index[root] = counter
        low[root] = counter
        counter += 1
        stack[stack_top] = root
        stack_top += 1
        on_stack[root] = True
        while depth >= 0:
            v = call_node[depth]
            e = call_edge[depth]
            if e < edge_offsets[v + 1]:
                call_edge[depth] = e + 1
                w = edge_targets[e]
                if index[w] == -1:
                    index[w] = counter
                    low[w] = counter
                    counter += 1
                    stack[stack_top] = w
                    stack_top += 1
                    on_stack[w] = True
                    depth += 1
                    call_node[depth] = w
                    call_edge[depth] = edge_offsets[w]
                elif on_stack[w] and index[w] < low[v]:
                    low[v] = index[w]
            else:
                if low[v] == index[v]:
                    while True:
                        stack_top -= 1
                        w = stack[stack_top]
                        on_stack[w] = False
                        component[w] = n_components
                        if w == v:
                            break
                    n_components += 1
                depth -= 1
                if depth >= 0:
                    u = call_node[depth]
                    if low[v] < low[u]:
                        low[u] = low[v]
    return component, n_components


@_kernel()
def _bottom_components(
    n_states, edge_offsets, edge_targets, edge_labels, component, n_components, n_transitions,
    order,
):
    """Which components are bottom, and in how many bottom components each transition fires.

    ``order`` lists the states grouped by component (``argsort(component)``), so each
    transition is counted once per component.

    Returns
    -------
    is_bottom : np.ndarray, shape (n_components,), bool
    live_count : np.ndarray, shape (n_transitions,), int64
        Number of bottom components holding an edge labelled with the transition.
    """
    is_bottom = np.ones(n_components, dtype=np.bool_)
    for v in range(n_states):
        c = component[v]
        for e in range(edge_offsets[v], edge_offsets[v + 1]):
            if component[edge_targets[e]] != c:
                is_bottom[c] = False
    live_count = np.zeros(n_transitions, dtype=np.int64)
    stamp = np.full(n_transitions, -1, dtype=np.int64)
    for v in order:
        c = component[v]
        if not is_bottom[c]:
            continue
        for e in range(edge_offsets[v], edge_offsets[v + 1]):
            t = edge_labels[e]
            if stamp[t] != c:
                stamp[t] = c
                live_count[t] += 1
    return is_bottom, live_count


@_kernel()
def _n_enabled(marking, pre_ptr, pre_place, pre_weight):
    count = 0
    for t in range(pre_ptr.shape[0] - 1):
        ok = True
        for a in range(pre_ptr[t], pre_ptr[t + 1]):
            if marking[pre_place[a]] < pre_weight[a]:
                ok = False
                break
        if ok:
            count += 1
    return count


@_kernel()
def _random_walks(
    m0, n_walks, max_depth, greedy_share, seed,
    pre_ptr, pre_place, pre_weight, delta_ptr, delta_place, delta_value,
    visited, walk_of, step_transition,
):
    """Random firing sequences from M0, recording every marking they pass.

    A ``greedy_share`` of the walks steer towards deadlocks: at each step they take the
    successor that enables the fewest transitions (ties broken at random).

    Returns the number of rows written to ``visited``; row ``r`` was reached by walk
    ``walk_of[r]`` with ``step_transition[r]`` its last transition (-1 at a walk's start).
    """
    np.random.seed(seed)  # noqa: NPY002 - nopython mode has only the legacy generator
    n_transitions = pre_ptr.shape[0] - 1
    n_places = m0.shape[0]
    capacity = visited.shape[0]
    enabled = np.empty(n_transitions, dtype=np.int64)
    marking = np.empty(n_places, dtype=np.int64)
    trial = np.empty(n_places, dtype=np.int64)
    row = 0
    for walk in range(n_walks):
        if row >= capacity:
            break
        greedy = walk < greedy_share * n_walks
        marking[:] = m0
        visited[row] = marking
        walk_of[row] = walk
        step_transition[row] = -1
        row += 1
        for _ in range(max_depth):
            if row >= capacity:
                break
            n_enabled = 0
            for t in range(n_transitions):
                ok = True
                for a in range(pre_ptr[t], pre_ptr[t + 1]):
                    if marking[pre_place[a]] < pre_weight[a]:
                        ok = False
                        break
                # A firing that would wrap int64 around is not taken: the walk ends there
                # rather than record a marking that is not reachable.
                for a in range(delta_ptr[t], delta_ptr[t + 1]):
                    if ok and delta_value[a] > 0 and (
                            marking[delta_place[a]] > INT64_MAX - delta_value[a]):
                        ok = False
                if ok:
                    enabled[n_enabled] = t
                    n_enabled += 1
            if n_enabled == 0:
                break
            choice = enabled[np.random.randint(n_enabled)]  # noqa: NPY002
            if greedy:
                best = n_transitions + 1
                ties = 0
                for i in range(n_enabled):
                    t = enabled[i]
                    trial[:] = marking
                    for a in range(delta_ptr[t], delta_ptr[t + 1]):
                        trial[delta_place[a]] += delta_value[a]
                    score = _n_enabled(trial, pre_ptr, pre_place, pre_weight)
                    if score < best:
                        best = score
                        choice = t
                        ties = 1
                    elif score == best:
                        ties += 1
                        if np.random.randint(ties) == 0:  # noqa: NPY002
                            choice = t
            for a in range(delta_ptr[choice], delta_ptr[choice + 1]):
                marking[delta_place[a]] += delta_value[a]
            visited[row] = marking
            walk_of[row] = walk
            step_transition[row] = choice
            row += 1
    return row


def strongly_connected_components(n_states, edge_offsets, edge_targets):
    """Strongly connected components of a CSR graph (iterative Tarjan, :func:`_tarjan`).

    Interpreted up to :data:`SMALL_STATES` states, compiled beyond.

    Returns
    -------
    component : np.ndarray, shape (n_states,), int32
        Component id of each state, in reverse topological order.
    n_components : int
    """
    return run(_tarjan, n_states, n_states, edge_offsets, edge_targets)


def bottom_component_summary(n_states, edge_offsets, edge_targets, edge_labels, component,
                             n_components, n_transitions, order):
    """Bottom components and the transitions live in them (:func:`_bottom_components`).

    Interpreted up to :data:`SMALL_STATES` states, compiled beyond.

    Returns
    -------
    is_bottom : np.ndarray, shape (n_components,), bool
    live_count : np.ndarray, shape (n_transitions,), int64
    """
    return run(_bottom_components, n_states, n_states, edge_offsets, edge_targets,
               edge_labels, component, n_components, n_transitions, order)


def random_walks(m0, n_walks, max_depth, greedy_share, seed, pre_ptr, pre_place, pre_weight,
                 delta_ptr, delta_place, delta_value, visited, walk_of, step_transition):
    """Random firing sequences from M0 (:func:`_random_walks`), always compiled.

    Always compiled: numba's random generator is not numpy's, so an interpreted run would
    take other walks for the same seed.

    Returns
    -------
    int
        The number of rows written to ``visited``.
    """
    return compiled(_random_walks)(
        m0, n_walks, max_depth, greedy_share, seed, pre_ptr, pre_place, pre_weight,
        delta_ptr, delta_place, delta_value, visited, walk_of, step_transition)
