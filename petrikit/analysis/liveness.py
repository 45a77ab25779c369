"""Liveness, quasi-liveness, reversibility and home markings, on the reachability graph.

On a finite reachability graph a transition is live (L4) iff it labels an edge inside
every bottom strongly connected component: from any reachable marking some bottom
component is reachable, and once there the net never leaves it. The net is reversible iff
the graph is one strongly connected component, and the home markings are the states of the
bottom component when there is exactly one.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from petrikit.analysis import _kernels as k
from petrikit.analysis.reachability import DecisionBasis, ReachabilityGraph
from petrikit.errors import GraphError
from petrikit.verdict import Verdict


@dataclass(frozen=True)
class ComponentStructure:
    """The strongly connected components of a complete reachability graph.

    Attributes
    ----------
    component : np.ndarray, shape (n_states,), int32
        Component id of each state.
    n_components : int
    is_bottom : np.ndarray, shape (n_components,), bool
    live_count : np.ndarray, shape (n_transitions,), int64
        In how many bottom components each transition fires.
    """

    component: np.ndarray
    n_components: int
    is_bottom: np.ndarray
    live_count: np.ndarray

    @property
    def n_bottom(self) -> int:
        """Number of bottom components."""
        return int(self.is_bottom.sum())


@dataclass(frozen=True)
class LivenessResult:
    """Per-transition quasi-liveness (L1) and liveness (L4), reversibility, home markings.

    ``status`` is ``COMPLETE`` when decided on the whole graph, else the exploration's
    status (or ``COVERABILITY`` when read off a coverability set), and the verdicts that a
    partial graph cannot settle are UNKNOWN. ``technique`` names what decided ``is_live``:
    ``"state-space"``, ``"commoner"`` (:mod:`petrikit.analysis.siphons`), ``"deadlock"`` (a
    reachable dead marking), ``"dead-transition"``, or ``""`` while it is UNKNOWN.
    """

    status: DecisionBasis
    quasi_live: dict[str, Verdict]
    live: dict[str, Verdict]
    is_quasi_live: Verdict
    is_live: Verdict
    is_reversible: Verdict
    home_states: tuple[int, ...]
    n_bottom_components: int | None
    technique: str = ""

    def to_dict(self) -> dict[str, Any]:
        """The result as JSON-ready data; every verdict is true, false or null.

        Returns
        -------
        dict
            ``status``, ``quasi_live``, ``live``, ``reversible``, ``quasi_live_transitions``
            and ``live_transitions`` (transition id -> verdict), ``home_markings`` (their
            number, or null when not known) and ``bottom_components``.
        """
        known = self.n_bottom_components is not None
        return {
            "status": self.status.value,
            "quasi_live": self.is_quasi_live.to_json(),
            "live": self.is_live.to_json(),
            "reversible": self.is_reversible.to_json(),
            "quasi_live_transitions": {t: v.to_json() for t, v in self.quasi_live.items()},
            "live_transitions": {t: v.to_json() for t, v in self.live.items()},
            "home_markings": len(self.home_states) if known else None,
            "bottom_components": self.n_bottom_components,
        }

    @property
    def dead_transitions(self) -> tuple[str, ...]:
        """Transitions that can never fire (L0)."""
        return tuple(t for t, v in self.quasi_live.items() if v is Verdict.FALSE)

    @property
    def non_live_transitions(self) -> tuple[str, ...]:
        """Transitions that are not live."""
        return tuple(t for t, v in self.live.items() if v is Verdict.FALSE)


def components(graph: ReachabilityGraph) -> ComponentStructure:
    """Strongly connected components and bottom-component summary of a complete graph.

    Parameters
    ----------
    graph : ReachabilityGraph
        Complete, with edges.

    Returns
    -------
    ComponentStructure

    Raises
    ------
    GraphError
        If the graph is partial or was explored without edges.
    """
    if not graph.is_complete or not graph.has_edges:
        raise GraphError("components need a complete reachability graph with edges")
    component, n_components = k.strongly_connected_components(
        graph.n_states, graph.edge_offsets, graph.edge_targets
    )
    order = np.argsort(component, kind="stable")
    is_bottom, live_count = k.bottom_component_summary(
        graph.n_states, graph.edge_offsets, graph.edge_targets, graph.edge_labels,
        component, n_components, graph.net.n_transitions, order,
    )
    return ComponentStructure(component, int(n_components), is_bottom, live_count)


def liveness(graph: ReachabilityGraph) -> LivenessResult:
    """Decide quasi-liveness, liveness and reversibility from the reachability graph.

    Quasi-liveness ``TRUE`` verdicts hold even on a partial graph (a transition that fired
    is quasi-live); everything else needs the complete graph with edges.

    Parameters
    ----------
    graph : ReachabilityGraph
        Complete with edges for every verdict; partial graphs give quasi-liveness TRUEs and a
        FALSE liveness when a dead marking was found.

    Returns
    -------
    LivenessResult

    Examples
    --------
    >>> from petrikit.analysis.reachability import explore
    >>> from petrikit.models import carry_feedback
    >>> result = liveness(explore(carry_feedback()))
    >>> result.is_live.value, result.is_reversible.value
    ('true', 'true')
    """
    net = graph.net
    ids = net.transition_ids
    if not (graph.is_complete and graph.has_edges):
        quasi = {t: Verdict.TRUE if graph.fired[i] else Verdict.UNKNOWN for i, t in enumerate(ids)}
        return LivenessResult(
            status=DecisionBasis.of(graph.status),
            quasi_live=quasi,
            live=dict.fromkeys(ids, Verdict.UNKNOWN),
            is_quasi_live=Verdict.TRUE if graph.fired.all() else Verdict.UNKNOWN,
            is_live=Verdict.FALSE if graph.n_dead else Verdict.UNKNOWN,
            is_reversible=Verdict.UNKNOWN,
            home_states=(),
            n_bottom_components=None,
            technique="deadlock" if graph.n_dead else "",
        )
    structure = components(graph)
    n_bottom = structure.n_bottom
    live = structure.live_count == n_bottom
    if n_bottom == 1:
        bottom_id = int(np.flatnonzero(structure.is_bottom)[0])
        home = tuple(int(s) for s in np.flatnonzero(structure.component == bottom_id))
    else:
        home = ()
    return LivenessResult(
        status=DecisionBasis.COMPLETE,
        quasi_live={t: Verdict.of(bool(graph.fired[i])) for i, t in enumerate(ids)},
        live={t: Verdict.of(bool(live[i])) for i, t in enumerate(ids)},
        is_quasi_live=Verdict.of(bool(graph.fired.all())),
        is_live=Verdict.of(bool(live.all())),
        is_reversible=Verdict.of(structure.n_components == 1),
        home_states=home,
        n_bottom_components=n_bottom,
        technique="state-space",
    )
