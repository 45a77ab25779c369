"""Random and deadlock-directed firing sequences: witnesses where a state space is too large.

Everything found here is a real firing sequence from M0, so it proves reachability
(a TRUE for EF, a FALSE for AG, a deadlock, a token count); it never proves absence.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from petrikit.analysis import _kernels as k
from petrikit.analysis.reachability import compile_net
from petrikit.net import PetriNet


@dataclass(frozen=True, eq=False)
class WalkSample:
    """Markings visited by random walks, each with the firing sequence that reached it.

    Attributes
    ----------
    net : PetriNet
    markings : np.ndarray, shape (n_rows, n_places), int64, tokens
    walk_of : np.ndarray, shape (n_rows,), int64
    step_transition : np.ndarray, shape (n_rows,), int64
        Transition fired to reach the row (-1 at the start of a walk).
    """

    net: PetriNet
    markings: np.ndarray
    walk_of: np.ndarray
    step_transition: np.ndarray

    def trace(self, row: int) -> tuple[str, ...]:
        """The firing sequence from M0 to the marking of ``row``.

        Parameters
        ----------
        row : int
            A row of ``markings``.

        Returns
        -------
        tuple of str
        """
        walk = self.walk_of[row]
        start = row
        while start > 0 and self.walk_of[start - 1] == walk:
            start -= 1
        steps = self.step_transition[start + 1 : row + 1]
        return tuple(self.net.transition_ids[int(t)] for t in steps)

    def dead_rows(self) -> np.ndarray:
        """Rows whose marking enables no transition.

        Returns
        -------
        np.ndarray, int
            Row indices into ``markings``.
        """
        pre = self.net.pre
        enabled_any = np.zeros(len(self.markings), dtype=bool)
        for t in range(self.net.n_transitions):
            inputs = np.flatnonzero(pre[:, t])
            enabled_any |= np.all(self.markings[:, inputs] >= pre[inputs, t], axis=1)
        return np.flatnonzero(~enabled_any)

    def fired(self) -> np.ndarray:
        """Which transitions fired in some walk, shape (n_transitions,), bool.

        Returns
        -------
        np.ndarray, shape (n_transitions,), bool
        """
        fired = np.zeros(self.net.n_transitions, dtype=bool)
        steps = self.step_transition[self.step_transition >= 0]
        fired[np.unique(steps)] = True
        return fired


def random_walks(
    net: PetriNet,
    n_walks: int = 400,
    max_depth: int = 2000,
    greedy_share: float = 0.5,
    seed: int = 0,
    max_rows: int = 400_000,
) -> WalkSample:
    """Fire random sequences from M0; ``greedy_share`` of them head for deadlocks.

    Parameters
    ----------
    net : PetriNet
    n_walks, max_depth : int
        Number of walks and firings per walk.
    greedy_share : float
        Fraction of walks that always take the successor enabling the fewest transitions.
    seed : int
        Seed: the same arguments give the same sample.
    max_rows : int
        Cap on recorded markings (memory: ``max_rows * n_places * 8`` bytes).

    Returns
    -------
    WalkSample

    Examples
    --------
    >>> from petrikit.models import carry_printed
    >>> sample = random_walks(carry_printed(), n_walks=2, max_depth=20)
    >>> trace = sample.trace(int(sample.dead_rows()[0]))
    >>> len(trace), carry_printed().format_marking(carry_printed().fire_sequence(trace))
    (7, '{P2: 1, P3: 1}')
    """
    c = compile_net(net)
    visited = np.zeros((max_rows, net.n_places), dtype=np.int64)
    walk_of = np.zeros(max_rows, dtype=np.int64)
    step = np.zeros(max_rows, dtype=np.int64)
    n = k.random_walks(
        net.initial_marking.astype(np.int64), n_walks, max_depth, greedy_share, seed,
        c.pre_ptr, c.pre_place, c.pre_weight, c.delta_ptr, c.delta_place, c.delta_value,
        visited, walk_of, step,
    )
    return WalkSample(net, visited[:n], walk_of[:n], step[:n])
