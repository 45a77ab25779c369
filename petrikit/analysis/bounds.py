"""Token bounds read off an explored state space: per place, per marking, k-safety."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from petrikit.analysis.reachability import ExplorationStatus, ReachabilityGraph


@dataclass(frozen=True)
class StateSpaceBounds:
    """Largest token counts over the explored markings.

    On a partial graph these are lower bounds of the true maxima (``status`` says so).

    Attributes
    ----------
    status : ExplorationStatus
    place_bounds : np.ndarray, shape (n_places,), int64, tokens
    place_minima : np.ndarray, shape (n_places,), int64, tokens
    max_tokens_in_place : int
    max_tokens_per_marking : int
    """

    status: ExplorationStatus
    place_bounds: np.ndarray
    place_minima: np.ndarray
    max_tokens_in_place: int
    max_tokens_per_marking: int

    def to_dict(self) -> dict[str, Any]:
        """The bounds as JSON-ready data (per place, in net order).

        Returns
        -------
        dict
            ``status``, ``place_bounds``, ``place_minima`` (lists of int),
            ``max_tokens_in_place``, ``max_tokens_per_marking``.
        """
        return {"status": self.status.value,
                "place_bounds": [int(v) for v in self.place_bounds],
                "place_minima": [int(v) for v in self.place_minima],
                "max_tokens_in_place": self.max_tokens_in_place,
                "max_tokens_per_marking": self.max_tokens_per_marking}

    def is_k_safe(self, k: int) -> bool:
        """Whether no place exceeds ``k`` tokens in the explored markings.

        Parameters
        ----------
        k : int
            Tokens.

        Returns
        -------
        bool
        """
        return bool(self.max_tokens_in_place <= k)

    @property
    def stable_places(self) -> np.ndarray:
        """Indices of places whose token count is the same in every explored marking."""
        return np.flatnonzero(self.place_bounds == self.place_minima)


def state_space_bounds(graph: ReachabilityGraph, chunk: int = 1 << 20) -> StateSpaceBounds:
    """Per-place maxima and minima and the largest marking total, in chunks of states.

    Parameters
    ----------
    graph : ReachabilityGraph
        Complete or partial (then the maxima are lower bounds).
    chunk : int
        States read at a time.

    Returns
    -------
    StateSpaceBounds
    """
    n_places = graph.net.n_places
    maxima = np.zeros(n_places, dtype=np.int64)
    minima = np.full(n_places, np.iinfo(np.int64).max, dtype=np.int64)
    largest_total = 0
    for lo in range(0, graph.n_states, chunk):
        rows = graph.markings[lo : lo + chunk]
        # Every token count fits int64 (the explorer stops at its top); a marking's total
        # may not, and is then summed in Python integers.
        np.maximum(maxima, rows.max(axis=0).astype(np.int64), out=maxima)
        np.minimum(minima, rows.min(axis=0).astype(np.int64), out=minima)
        if float(rows.sum(axis=1, dtype=np.float64).max(initial=0)) < 2.0**62:
            largest_total = max(largest_total, int(rows.sum(axis=1, dtype=np.int64).max()))
        else:
            largest_total = max(largest_total, max(sum(int(v) for v in row) for row in rows))
    return StateSpaceBounds(
        status=graph.status,
        place_bounds=maxima,
        place_minima=minima,
        max_tokens_in_place=int(maxima.max(initial=0)),
        max_tokens_per_marking=largest_total,
    )


def json_bound(bound: int | float | None) -> int | str | None:
    """A token bound in JSON: an int, ``"inf"`` for an unbounded place, null if unknown.

    Parameters
    ----------
    bound : int, float or None
        ``math.inf`` for unbounded, None for unknown.

    Returns
    -------
    int, str or None
    """
    if bound is None:
        return None
    if bound == math.inf:
        return "inf"
    return int(bound)
