"""The reachability graph as a networkx graph or as Graphviz DOT text."""

from __future__ import annotations

import networkx as nx

from petrikit.analysis.reachability import ReachabilityGraph


def _require_edges(graph: ReachabilityGraph) -> None:
    if not graph.has_edges:
        raise ValueError("export needs an exploration with store_edges=True")


def to_networkx(graph: ReachabilityGraph) -> nx.MultiDiGraph:
    """A ``MultiDiGraph``: node ``i`` per state, one edge per (state, transition).

    Node attributes: ``marking`` (tuple of ints, place order of the net), ``label``
    (marked places as text), ``initial`` (bool). Edge attribute: ``transition`` (id).
    Parallel edges stay separate, since two transitions may lead to the same marking.
    States discovered but not expanded by a partial exploration have no out-edges.

    Examples
    --------
    >>> from petrikit.analysis.reachability import explore
    >>> from petrikit.models import carry_printed
    >>> g = to_networkx(explore(carry_printed()))
    >>> g.number_of_nodes(), g.number_of_edges(), g.graph["status"]
    (10, 11, 'complete')
    """
    _require_edges(graph)
    net = graph.net
    result = nx.MultiDiGraph(net=net.name, status=graph.status.value)
    for i in range(graph.n_states):
        marking = graph.marking(i)
        result.add_node(i, marking=tuple(int(x) for x in marking),
                        label=net.format_marking(marking), initial=i == 0)
    for source in range(graph.n_expanded):
        lo, hi = graph.edge_offsets[source], graph.edge_offsets[source + 1]
        for target, t in zip(graph.edge_targets[lo:hi], graph.edge_labels[lo:hi], strict=True):
            result.add_edge(source, int(target), transition=net.transition_ids[int(t)])
    return result


def _quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def to_dot(graph: ReachabilityGraph, max_states: int = 10_000) -> str:
    """Graphviz DOT text of the graph (networkx needs pydot or pygraphviz for DOT).

    Raises
    ------
    ValueError
        If the graph has more than ``max_states`` states (a DOT file that large is
        unreadable; raise the cap explicitly if it is wanted).

    Examples
    --------
    >>> from petrikit.analysis.reachability import explore
    >>> from petrikit.models import carry_printed
    >>> print(to_dot(explore(carry_printed())).splitlines()[2])
      s0 [label="{P1: 1, P2: 1, P3: 1}", peripheries=2];
    """
    _require_edges(graph)
    if graph.n_states > max_states:
        raise ValueError(
            f"graph has {graph.n_states} states, more than max_states={max_states} for DOT"
        )
    net = graph.net
    lines = [f"digraph {_quote(net.name)} {{", "  node [shape=box];"]
    for i in range(graph.n_states):
        extra = ", peripheries=2" if i == 0 else ""
        lines.append(f"  s{i} [label={_quote(net.format_marking(graph.marking(i)))}{extra}];")
    for source in range(graph.n_expanded):
        lo, hi = graph.edge_offsets[source], graph.edge_offsets[source + 1]
        for target, t in zip(graph.edge_targets[lo:hi], graph.edge_labels[lo:hi], strict=True):
            label = _quote(net.transition_ids[int(t)])
            lines.append(f"  s{source} -> s{int(target)} [label={label}];")
    lines.append("}")
    return "\n".join(lines) + "\n"
