"""Hypothesis strategies for random P/T nets and markings, shared by the petrikit tests.

``nets()`` draws small nets (weights 1..max_weight, small initial markings, optional
self-loops and nodes without arcs); ``markings(net)`` draws markings of a given net;
``marking_matrices(net)`` draws an (n_states, n_places) batch of markings;
``state_formulas(place_ids, transition_ids)`` draws state formulas over given names.
"""

from __future__ import annotations

from collections import deque

import numpy as np
from hypothesis import strategies as st

from petrikit.formula import (
    And,
    BoolConstant,
    Comparison,
    Fireable,
    IntConstant,
    Not,
    Or,
    Scaled,
    Sum,
    TokenCount,
)
from petrikit.net import TOKEN_DTYPE, PetriNet

# Names that exercise the XML escaper; no leading/trailing blanks since importers strip them.
_NAME_ALPHABET = "abcXYZ019_-.&<>\"' é"
names = st.text(alphabet=_NAME_ALPHABET, min_size=1, max_size=8).map(str.strip).filter(bool)


@st.composite
def nets(
    draw,
    min_places: int = 1,
    max_places: int = 5,
    min_transitions: int = 1,
    max_transitions: int = 5,
    max_weight: int = 3,
    max_tokens: int = 3,
    with_names: bool = False,
) -> PetriNet:
    """A small random P/T net.

    Parameters
    ----------
    min_places, max_places, min_transitions, max_transitions : int
        Size ranges.
    max_weight : int
        Arc weights are drawn from 1..max_weight.
    max_tokens : int
        Initial tokens per place are drawn from 0..max_tokens.
    with_names : bool
        Draw names distinct from the ids (with XML special characters).
    """
    n_p = draw(st.integers(min_places, max_places))
    n_t = draw(st.integers(min_transitions, max_transitions))
    shape = (n_p, n_t)

    # About two cells in three are empty; shrinking goes towards no arc.
    cell = st.one_of(st.just(0), st.just(0), st.integers(1, max_weight))

    def matrix() -> np.ndarray:
        values = draw(st.lists(cell, min_size=n_p * n_t, max_size=n_p * n_t))
        return np.array(values, dtype=TOKEN_DTYPE).reshape(shape)

    pre, post = matrix(), matrix()
    m0 = np.array(draw(st.lists(st.integers(0, max_tokens), min_size=n_p, max_size=n_p)),
                  dtype=TOKEN_DTYPE)
    place_ids = tuple(f"p{i}" for i in range(n_p))
    transition_ids = tuple(f"t{j}" for j in range(n_t))
    if with_names:
        place_names = tuple(draw(st.lists(names, min_size=n_p, max_size=n_p)))
        transition_names = tuple(draw(st.lists(names, min_size=n_t, max_size=n_t)))
    else:
        place_names, transition_names = place_ids, transition_ids
    return PetriNet(
        place_ids=place_ids, transition_ids=transition_ids, pre=pre, post=post,
        initial_marking=m0, place_names=place_names, transition_names=transition_names,
        name=draw(names) if with_names else "random",
    )


def markings(net: PetriNet, max_tokens: int = 4) -> st.SearchStrategy[np.ndarray]:
    """One marking of ``net``: np.ndarray, shape (n_places,), int64 tokens."""
    return st.lists(
        st.integers(0, max_tokens), min_size=net.n_places, max_size=net.n_places
    ).map(lambda v: np.array(v, dtype=TOKEN_DTYPE))


def marking_matrices(
    net: PetriNet, max_states: int = 20, max_tokens: int = 4
) -> st.SearchStrategy[np.ndarray]:
    """A batch of markings: np.ndarray, shape (n_states, n_places), uint32 tokens."""
    return st.lists(markings(net, max_tokens), min_size=1, max_size=max_states).map(
        lambda rows: np.array(rows, dtype=np.uint32).reshape(len(rows), net.n_places)
    )


@st.composite
def matrix_nets(draw, max_places: int = 4, max_transitions: int = 4) -> PetriNet:
    """Random nets built from matrices: weights 1..3 on about a third of the cells,
    markings 0..3 (transitions without input or output arcs included)."""
    n_p = draw(st.integers(1, max_places))
    n_t = draw(st.integers(1, max_transitions))
    cell = st.one_of(st.just(0), st.just(0), st.integers(1, 3))
    pre = np.array(draw(st.lists(cell, min_size=n_p * n_t, max_size=n_p * n_t)))
    post = np.array(draw(st.lists(cell, min_size=n_p * n_t, max_size=n_p * n_t)))
    m0 = draw(st.lists(st.integers(0, 3), min_size=n_p, max_size=n_p))
    return PetriNet(
        place_ids=tuple(f"p{i}" for i in range(n_p)),
        transition_ids=tuple(f"t{j}" for j in range(n_t)),
        pre=pre.reshape(n_p, n_t), post=post.reshape(n_p, n_t), initial_marking=m0,
    )


def brute_force_graph(net: PetriNet, cap: int = 5_000):
    """Reference reachability by a textbook BFS over tuples (nothing compiled).

    Returns
    -------
    index : dict of tuple -> int
        Every marking found, numbered in BFS order.
    edges : list of (int, int, int)
        ``(source, transition, target)`` for every expanded state.
    finished : bool
        False when ``cap`` markings were found before the search ended.
    """
    start = tuple(int(v) for v in net.initial_marking)
    index = {start: 0}
    queue = deque([start])
    edges = []
    while queue:
        m = np.array(queue.popleft())
        source = index[tuple(int(v) for v in m)]
        for t in range(net.n_transitions):
            if np.all(net.pre[:, t] <= m):
                successor = tuple(int(v) for v in m + net.post[:, t] - net.pre[:, t])
                if successor not in index:
                    if len(index) >= cap:
                        return index, edges, False
                    index[successor] = len(index)
                    queue.append(successor)
                edges.append((source, t, index[successor]))
    return index, edges, True


def brute_force_reachable(net: PetriNet, cap: int = 5_000) -> tuple[set[tuple], bool]:
    """The markings found by :func:`brute_force_graph`, and whether the search finished."""
    index, _, finished = brute_force_graph(net, cap)
    return set(index), finished


def bfs_distances(index: dict[tuple, int], edges: list[tuple[int, int, int]]) -> dict[tuple, int]:
    """Firing steps from M0 to each marking of :func:`brute_force_graph`, by its own BFS.

    Parameters
    ----------
    index, edges
        As :func:`brute_force_graph` returns them (a finished search).

    Returns
    -------
    dict of tuple -> int
        The length of a shortest firing sequence from M0 to each marking.
    """
    successors: dict[int, list[int]] = {}
    for source, _, target in edges:
        successors.setdefault(source, []).append(target)
    distance = {0: 0}
    queue = deque([0])
    while queue:
        state = queue.popleft()
        for target in successors.get(state, ()):
            if target not in distance:
                distance[target] = distance[state] + 1
                queue.append(target)
    return {marking: distance[i] for marking, i in index.items()}


@st.composite
def free_choice_nets(draw, max_places: int = 6, max_transitions: int = 6,
                     max_tokens: int = 2, extended: bool = False,
                     marking: int | None = None, covered: bool = False) -> PetriNet:
    """A random ordinary (extended) free-choice net, built cluster by cluster.

    Each cluster is one place with one or more output transitions (a choice), or one or
    more places with a single output transition (a synchronisation); with ``extended``, a
    cluster may also join several places to several transitions, all arcs present (extended
    free choice). Output arcs are drawn freely; places left over have no output transition.

    Parameters
    ----------
    max_places, max_transitions : int
        Size limits.
    max_tokens : int
        Initial tokens per place are drawn from 0..max_tokens.
    extended : bool
        Allow extended free-choice clusters.
    marking : int, optional
        Put exactly this many tokens on every place instead of drawing them.
    covered : bool
        Give every transition an output place and every place an input transition.
    """
    n_p = draw(st.integers(1, max_places))
    n_t = draw(st.integers(1, max_transitions))
    pre = np.zeros((n_p, n_t), dtype=TOKEN_DTYPE)
    p_next = t_next = 0
    while p_next < n_p and t_next < n_t:
        shape = draw(st.sampled_from(("choice", "sync", "full") if extended
                                     else ("choice", "sync")))
        places = 1 if shape == "choice" else draw(st.integers(1, min(3, n_p - p_next)))
        transitions = 1 if shape == "sync" else draw(st.integers(1, min(3, n_t - t_next)))
        pre[p_next:p_next + places, t_next:t_next + transitions] = 1
        p_next, t_next = p_next + places, t_next + transitions
    n_t = t_next  # every transition has an input place
    pre = pre[:, :n_t]
    post = np.array(draw(st.lists(st.sampled_from((0, 0, 1)), min_size=n_p * n_t,
                                  max_size=n_p * n_t)), dtype=TOKEN_DTYPE).reshape(n_p, n_t)
    if covered:
        # Every transition outputs somewhere, every place has a producer: liveness is then
        # common enough for a test to meet both verdicts.
        for t in np.flatnonzero(~post.any(axis=0)):
            post[draw(st.integers(0, n_p - 1)), t] = 1
        for p in np.flatnonzero(~post.any(axis=1)):
            post[p, draw(st.integers(0, n_t - 1))] = 1
    if marking is None:
        m0 = draw(st.lists(st.integers(0, max_tokens), min_size=n_p, max_size=n_p))
    else:
        m0 = [marking] * n_p
    return PetriNet(
        place_ids=tuple(f"p{i}" for i in range(n_p)),
        transition_ids=tuple(f"t{j}" for j in range(n_t)),
        pre=pre, post=post, initial_marking=np.array(m0, dtype=TOKEN_DTYPE), name="fc",
    )


def state_formulas(place_ids, transition_ids, *, max_counted: int = 3,
                   constants: tuple[int, int] = (-1, 4), max_fireable: int = 3,
                   min_junction: int = 1, max_leaves: int = 6) -> st.SearchStrategy:
    """State formulas over the given names: comparisons of token counts, constants, scaled
    counts and sums; fireability of up to ``max_fireable`` transitions; booleans; and their
    negations, conjunctions and disjunctions (of ``min_junction`` to 3 parts)."""
    count = st.lists(st.sampled_from(place_ids), min_size=1, max_size=max_counted).map(
        lambda ps: TokenCount(tuple(ps)))
    term = st.one_of(count, st.integers(*constants).map(IntConstant),
                     st.tuples(st.integers(-2, 3), count).map(lambda cs: Scaled(*cs)))
    expr = st.one_of(term, st.lists(term, min_size=2, max_size=3).map(
        lambda ts: Sum(tuple(ts))))
    atom = st.one_of(
        st.builds(Comparison, expr, st.sampled_from(["<=", "<", ">=", ">", "=", "!="]), expr),
        st.lists(st.sampled_from(transition_ids), min_size=1, max_size=max_fireable).map(
            lambda ts: Fireable(tuple(ts))),
        st.booleans().map(BoolConstant),
    )
    return st.recursive(atom, lambda inner: st.one_of(
        inner.map(Not),
        st.lists(inner, min_size=min_junction, max_size=3).map(lambda xs: And(tuple(xs))),
        st.lists(inner, min_size=min_junction, max_size=3).map(lambda xs: Or(tuple(xs))),
    ), max_leaves=max_leaves)
