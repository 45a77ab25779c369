"""The report page's figures, drawn from ``summary.json``'s data alone (matplotlib, PNG).

Each function takes one section of the job's data (:mod:`eventplan.experiment.main_job`)
and returns the PNG's bytes; :func:`all_figures` draws every figure the data allow:

- ``profile``: v(s) of every motion, closed form against the CasADi solve;
- ``region``: the sampled stable (k_p, k_v) region with the task's gains;
- ``progress``, ``force``, ``gantt``: the closed-loop runs (:mod:`eventplan.experiment.plots`);
- ``graph``: the reachability graphs of the bounded carry nets (networkx layout).
"""

from __future__ import annotations

import io
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from eventplan.experiment.plots import RunView, figure_force, figure_gantt, figure_progress

__all__ = ["DPI", "FIGURES", "all_figures", "graph_png", "profile_png", "region_png",
           "run_pngs"]

DPI = 80


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def _png(fig: Any) -> bytes:
    plt = _pyplot()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=DPI)
    plt.close(fig)
    return buffer.getvalue()


def profile_png(profiles: Sequence[Mapping[str, Any]]) -> bytes:
    """v(s) of each motion: the closed form (line) and CasADi's nodes (dots).

    Parameters
    ----------
    profiles : sequence of dict
        The job's ``profiles`` (each with ``samples``).

    Returns
    -------
    bytes
        PNG.
    """
    plt = _pyplot()
    n = len(profiles)
    cols = min(n, 4) or 1
    rows = -(-n // cols) or 1
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 2.5 * rows), squeeze=False)
    for ax in axes.ravel()[n:]:
        ax.set_visible(False)
    for ax, rec in zip(axes.ravel(), profiles, strict=False):
        samples = rec["samples"]
        ax.plot(samples["s"], samples["v_closed_form"], "-", lw=1.5, label="closed form")
        ax.plot(samples["s"][::4], samples["v_casadi"][::4], ".", ms=3, label="CasADi")
        for s in rec["switch_points"]:
            ax.axvline(s, color="#bbbbbb", lw=0.5)
        ax.set_title(f"{rec['transition']} {rec['arm']}: {rec['from']}→{rec['to']} "
                     f"(case {rec['case']})", fontsize=7)
        ax.set_xlabel("s [m]", fontsize=7)
        ax.set_ylabel("v [m/s]", fontsize=7)
        ax.tick_params(labelsize=6)
    axes[0, 0].legend(fontsize=6)
    fig.tight_layout()
    return _png(fig)


def region_png(region: Mapping[str, Any]) -> bytes:
    """The sampled stable (k_p, k_v) region, its D-decomposition boundary and the gains.

    Parameters
    ----------
    region : dict
        The job's ``certificates.region``.

    Returns
    -------
    bytes
        PNG.
    """
    plt = _pyplot()
    kps, kvs = np.array(region["k_p"]), np.array(region["k_v"])
    stable = np.array(region["stable"], dtype=float)
    fig, ax = plt.subplots(figsize=(6, 4.2))
    ax.contourf(kps, kvs, stable, levels=[0.5, 1.5], colors=["#cde8cd"])
    boundary = np.array(region["boundary"], dtype=float).reshape(-1, 2)
    if len(boundary):
        ax.plot(boundary[:, 0], boundary[:, 1], "k-", lw=1, label="boundary (D-decomposition)")
    for k_p, k_v in region["gains"]:
        ax.plot([k_p], [k_v], "r*", ms=11)
        ax.annotate(f"k_p {k_p:g}, k_v {k_v:g}", (k_p, k_v), fontsize=7,
                    textcoords="offset points", xytext=(6, -10))
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(kps[0], kps[-1])
    ax.set_ylim(kvs[0], kvs[-1])
    ax.set_xlabel("k_p [1/s²]")
    ax.set_ylabel("k_v [1/s]")
    ax.set_title(f"stable region (green), T = {region['period_s']:g} s, "
                 f"delay {region['delay']} sample(s); stars: the task's gains", fontsize=9)
    ax.legend(loc="upper left", fontsize=7)
    fig.tight_layout()
    return _png(fig)


def _views(runs: Sequence[Mapping[str, Any]]) -> list[RunView]:
    return [RunView(r["label"], r["series"], r["result"]["blocks"], r["result"]["intervals"],
                    float(r["result"]["sim_time_s"])) for r in runs]


def run_pngs(runs: Sequence[Mapping[str, Any]]) -> dict[str, bytes]:
    """s(t), the contact forces (one axis per scenario with a block) and the Gantt chart.

    Parameters
    ----------
    runs : sequence of dict
        The job's ``runs`` (each with ``series``).

    Returns
    -------
    dict
        ``progress``, ``force`` (absent when no run has a block) and ``gantt``: PNG bytes.
    """
    runs = [r for r in runs if "series" in r]  # a run that raised has no data
    if not runs:
        return {}
    views = _views(runs)
    out = {"progress": _png(figure_progress(views)), "gantt": _png(figure_gantt(views))}
    scenarios = [s for s in dict.fromkeys(r["scenario"] for r in runs)
                 if any(r["result"]["blocks"] for r in runs if r["scenario"] == s)]
    if scenarios:
        groups = [(s, [v for v, r in zip(views, runs, strict=True) if r["scenario"] == s])
                  for s in scenarios]
        out["force"] = _png(figure_force(groups))
    return out


def graph_png(graphs: Mapping[str, Mapping[str, Any]]) -> bytes:
    """The reachability graph of each bounded net: the initial state green, deadlocks red.

    Parameters
    ----------
    graphs : mapping
        The job's ``nets.graphs`` (net → nodes, edges, deadlocks).

    Returns
    -------
    bytes
        PNG.
    """
    import networkx as nx

    plt = _pyplot()
    fig, axes = plt.subplots(1, len(graphs), figsize=(6.2 * len(graphs), 5.6), squeeze=False)
    for ax, (name, data) in zip(axes[0], graphs.items(), strict=True):
        graph = nx.MultiDiGraph()
        graph.add_nodes_from(range(len(data["nodes"])))
        graph.add_edges_from((a, b, {"transition": t}) for a, b, t in data["edges"])
        # Kamada-Kawai is deterministic: the same graph, the same picture.
        layout = nx.kamada_kawai_layout(nx.Graph(graph)) if len(graph) > 1 else {0: (0, 0)}
        colours = ["#2ca02c" if i == 0 else "#d62728" if i in data["deadlocks"] else "#9ecae1"
                   for i in graph.nodes]
        nx.draw_networkx_nodes(graph, layout, ax=ax, node_color=colours, node_size=160)
        nx.draw_networkx_edges(graph, layout, ax=ax, arrows=True, arrowsize=8, width=0.8,
                               node_size=160, connectionstyle="arc3,rad=0.08")
        labels = {(a, b, k): d["transition"] for a, b, k, d in graph.edges(keys=True, data=True)}
        nx.draw_networkx_edge_labels(graph, layout, edge_labels=labels, ax=ax, font_size=6)
        nx.draw_networkx_labels(graph, layout, ax=ax, font_size=6)
        ax.set_title(f"{name}: {len(data['nodes'])} states, {len(data['edges'])} edges "
                     f"(green: initial, red: deadlock)", fontsize=9)
        ax.set_axis_off()
    fig.tight_layout()
    return _png(fig)


#: Figure name → (title, drawing from the job's data, whether the data allow it).
FIGURES: dict[str, tuple[str, Callable[[Mapping[str, Any]], bytes],
                         Callable[[Mapping[str, Any]], bool]]] = {
    "graph": ("Reachability graphs of the bounded carry nets",
              lambda job: graph_png(job["nets"]["graphs"]),
              lambda job: bool(job.get("nets", {}).get("graphs"))),
    "profile": ("Profiles v(s): closed form against CasADi",
                lambda job: profile_png(job["profiles"]), lambda job: bool(job.get("profiles"))),
    "region": ("Stable region of the gains",
               lambda job: region_png(job["certificates"]["region"]),
               lambda job: "region" in job.get("certificates", {})),
}


def all_figures(job: Mapping[str, Any]) -> dict[str, bytes]:
    """Every figure the job's data allow, as PNG bytes.

    Parameters
    ----------
    job : mapping
        The summary's ``job``.

    Returns
    -------
    dict
        Name (``graph``, ``profile``, ``region``, ``progress``, ``force``, ``gantt``) → PNG.
    """
    out = {name: draw(job) for name, (_, draw, allowed) in FIGURES.items() if allowed(job)}
    if job.get("runs"):
        out.update(run_pngs(job["runs"]))
    return out
