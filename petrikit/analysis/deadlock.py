"""Reachable dead markings and a shortest firing sequence to one."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from petrikit.analysis.reachability import DecisionBasis, ReachabilityGraph
from petrikit.verdict import Verdict


@dataclass(frozen=True)
class DeadlockResult:
    """Whether a dead marking is reachable, with a shortest witness.

    Attributes
    ----------
    status : DecisionBasis
        The exploration's end status, or ``STRUCTURAL`` (a transition with no input place
        is always enabled, so no marking is dead).
    has_deadlock : Verdict
        TRUE with a witness even on a partial graph; FALSE only on a complete one.
    n_dead : int
        Dead markings among the expanded states.
    marking : np.ndarray or None, shape (n_places,), tokens
        The dead marking nearest to M0, or None when there is none.
    trace : tuple of str
        A shortest firing sequence from M0 to that marking (empty when none).
    """

    status: DecisionBasis
    has_deadlock: Verdict
    n_dead: int
    marking: np.ndarray | None
    trace: tuple[str, ...]

    def to_dict(self) -> dict[str, Any]:
        """The result as JSON-ready data.

        Returns
        -------
        dict
            ``status``, ``deadlock`` (true, false or null), ``dead_markings``, ``marking``
            (tokens per place in net order, or null) and ``trace``.
        """
        return {"status": self.status.value, "deadlock": self.has_deadlock.to_json(),
                "dead_markings": self.n_dead,
                "marking": None if self.marking is None else [int(v) for v in self.marking],
                "trace": list(self.trace)}


def deadlocks(graph: ReachabilityGraph) -> DeadlockResult:
    """Dead markings of the explored graph; BFS order makes the first one nearest M0.

    Parameters
    ----------
    graph : ReachabilityGraph

    Returns
    -------
    DeadlockResult

    Examples
    --------
    >>> from petrikit.analysis.reachability import explore
    >>> from petrikit.models import carry_printed
    >>> result = deadlocks(explore(carry_printed()))
    >>> result.has_deadlock.value, len(result.trace)
    ('true', 7)
    """
    if graph.first_dead >= 0:
        return DeadlockResult(
            status=DecisionBasis.of(graph.status),
            has_deadlock=Verdict.TRUE,
            n_dead=graph.n_dead,
            marking=graph.marking(graph.first_dead),
            trace=graph.trace(graph.first_dead),
        )
    verdict = Verdict.FALSE if graph.is_complete else Verdict.UNKNOWN
    return DeadlockResult(DecisionBasis.of(graph.status), verdict, 0, None, ())
