"""A BDD variable order from the net's structure: FORCE over transitions and P-semiflows.

Places that the same transition touches, or that the same P-invariant ties together, should
sit close in the order: a relation's BDD then spans few levels, and the reachable set's
correlations stay local. FORCE (Aloul, Markov and Sakallah, 2003) moves every place to the
mean of the centres of its hyperedges and sorts, a few dozen times; the order with the least
total hyperedge span wins. The current and next bits of a place are interleaved, most
significant bit first (docs/symbolic.md).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from petrikit.net import PetriNet

FORCE_ITERATIONS = 40
"""Rounds of the FORCE heuristic."""


def hyperedges(net: PetriNet, semiflow_supports: Sequence[Sequence[int]] = ()) -> list[np.ndarray]:
    """The groups of places that should stay close: each transition's places, each P-semiflow.

    Parameters
    ----------
    net : PetriNet
    semiflow_supports : sequence of sequences of int
        Place rows of each P-semiflow's support.

    Returns
    -------
    list of np.ndarray of int
        Only groups of at least two places.
    """
    touched = (net.pre != 0) | (net.post != 0)
    edges = [np.flatnonzero(touched[:, t]) for t in range(net.n_transitions)]
    edges.extend(np.asarray(sorted(s), dtype=np.intp) for s in semiflow_supports)
    return [e for e in edges if e.size >= 2]


def total_span(rank: np.ndarray, edges: Sequence[np.ndarray]) -> int:
    """Sum over hyperedges of (last rank - first rank), the cost FORCE lowers.

    Parameters
    ----------
    rank : np.ndarray, shape (n_places,), int
        Rank of each place in the order (a count, not a physical position).
    edges : sequence of np.ndarray
        Hyperedges, each the place rows of a transition or a P-semiflow support.

    Returns
    -------
    int
    """
    return int(sum(int(rank[e].max() - rank[e].min()) for e in edges))


def place_order(net: PetriNet, semiflow_supports: Sequence[Sequence[int]] = (),
                iterations: int = FORCE_ITERATIONS) -> tuple[int, ...]:
    """Places from the top of the BDD to its bottom.

    Parameters
    ----------
    net : PetriNet
    semiflow_supports : sequence of sequences of int
        Place rows of each P-semiflow's support (optional hyperedges).
    iterations : int
        FORCE rounds.

    Returns
    -------
    tuple of int
        A permutation of ``range(net.n_places)``.

    Examples
    --------
    >>> from petrikit.models import carry_feedback
    >>> sorted(place_order(carry_feedback())) == list(range(carry_feedback().n_places))
    True
    """
    n = net.n_places
    edges = hyperedges(net, semiflow_supports)
    order = np.arange(n)
    if not edges:
        return tuple(int(p) for p in order)
    position = np.empty(n, dtype=np.float64)
    position[order] = np.arange(n)
    best_order, best_span = order.copy(), total_span(position.astype(np.int64), edges)
    members = np.concatenate(edges)
    owner = np.repeat(np.arange(len(edges)), [e.size for e in edges])
    degree = np.bincount(members, minlength=n).astype(np.float64)
    for _ in range(iterations):
        centre = np.bincount(owner, weights=position[members]) / np.array(
            [e.size for e in edges], dtype=np.float64)
        pull = np.bincount(members, weights=centre[owner], minlength=n)
        target = np.where(degree > 0, pull / np.maximum(degree, 1.0), position)
        # Stable: ties keep the previous order, so the heuristic converges.
        order = np.lexsort((position, target))
        position[order] = np.arange(n)
        span = total_span(position.astype(np.int64), edges)
        if span < best_span:
            best_order, best_span = order.copy(), span
        elif span == best_span:
            break
    return tuple(int(p) for p in best_order)
