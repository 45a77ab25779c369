"""The reachability graph as a networkx graph or as Graphviz DOT text."""

from __future__ import annotations

import networkx as nx
import numpy as np

from petrikit.analysis.reachability import ReachabilityGraph
from petrikit.errors import GraphError


def _edges(graph: ReachabilityGraph) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The CSR edge arrays (offsets, targets, labels) of a graph that stored them."""
    if graph.edge_offsets is None or graph.edge_targets is None or graph.edge_labels is None:
        raise GraphError("export needs an exploration with store_edges=True")
    return graph.edge_offsets, graph.edge_targets, graph.edge_labels


def to_networkx(graph: ReachabilityGraph) -> nx.MultiDiGraph:
    """A ``MultiDiGraph``: node ``i`` per state, one edge per (state, transition).

    Node attributes: ``marking`` (tuple of ints, place order of the net), ``label``
    (marked places as text), ``initial`` (bool). Edge attribute: ``transition`` (id).
    Parallel edges stay separate, since two transitions may lead to the same marking.
    States discovered but not expanded by a partial exploration have no out-edges.

    Parameters
    ----------
    graph : ReachabilityGraph
        Explored with ``store_edges=True``.

    Returns
    -------
    networkx.MultiDiGraph

    Raises
    ------
    GraphError
        If the graph has no edges.

    Examples
    --------
    >>> from petrikit.analysis.reachability import explore
    >>> from petrikit.models import carry_printed
    >>> g = to_networkx(explore(carry_printed()))
    >>> g.number_of_nodes(), g.number_of_edges(), g.graph["status"]
    (10, 11, 'complete')
    """
    offsets, targets, labels = _edges(graph)
    net = graph.net
    result = nx.MultiDiGraph(net=net.name, status=graph.status.value)
    for i in range(graph.n_states):
        marking = graph.marking(i)
        result.add_node(i, marking=tuple(int(x) for x in marking),
                        label=net.format_marking(marking), initial=i == 0)
    for source in range(graph.n_expanded):
        lo, hi = offsets[source], offsets[source + 1]
        for target, t in zip(targets[lo:hi], labels[lo:hi], strict=True):
            result.add_edge(source, int(target), transition=net.transition_ids[int(t)])
    return result


def _quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def to_dot(graph: ReachabilityGraph, max_states: int = 10_000) -> str:
    """Graphviz DOT text of the graph (networkx needs pydot or pygraphviz for DOT).

    Parameters
    ----------
    graph : ReachabilityGraph
        Explored with ``store_edges=True``; a partial graph is written as far as it goes,
        with a comment and a graph label ``partial (<status>): ...``.
    max_states : int
        Largest graph written.

    Returns
    -------
    str

    Raises
    ------
    GraphError
        If the graph has no edges, or more than ``max_states`` states (a DOT file that large
        is unreadable; raise the cap explicitly if it is wanted).

    Examples
    --------
    >>> from petrikit.analysis.reachability import explore
    >>> from petrikit.models import carry_printed
    >>> print(to_dot(explore(carry_printed())).splitlines()[2])
      s0 [label="{P1: 1, P2: 1, P3: 1}", peripheries=2];
    """
    offsets, targets, labels = _edges(graph)
    if graph.n_states > max_states:
        raise GraphError(
            f"graph has {graph.n_states} states, more than max_states={max_states} for DOT"
        )
    net = graph.net
    lines = [f"digraph {_quote(net.name)} {{", "  node [shape=box];"]
    if not graph.is_complete:
        # What a limit left: every state found, the edges of the expanded ones.
        note = (f"partial ({graph.status.value}): {graph.n_states} states, "
                f"{graph.n_expanded} expanded, {graph.n_edges} edges")
        lines.insert(1, f"  // {note}")
        lines.insert(2, f"  label={_quote(note)}; labelloc=t;")
    for i in range(graph.n_states):
        extra = ", peripheries=2" if i == 0 else ""
        lines.append(f"  s{i} [label={_quote(net.format_marking(graph.marking(i)))}{extra}];")
    for source in range(graph.n_expanded):
        lo, hi = offsets[source], offsets[source + 1]
        for target, t in zip(targets[lo:hi], labels[lo:hi], strict=True):
            label = _quote(net.transition_ids[int(t)])
            lines.append(f"  s{source} -> s{int(target)} [label={label}];")
    lines.append("}")
    return "\n".join(lines) + "\n"
