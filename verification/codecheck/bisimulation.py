"""The ``bisimulation`` check (issue 10 §2): the generated supervisor's graph is the net's.

The generated ``fire`` is driven from the initial marking by breadth-first search
(:func:`codegen.build.explore_generated`, through cffi for the C or by import for the
Python); its markings and labelled edges must equal those of petrikit's reachability graph of
the same net. Both graphs are deterministic (one successor per marking and transition), so
equal state and edge sets are a bisimulation.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from codegen.build import Supervisor, build_c, explore_generated
from codegen.c_printer import CSources
from codegen.errors import CodegenError
from petrikit.analysis.reachability import ExplorationLimits, explore
from petrikit.net import PetriNet

__all__ = ["BisimulationResult", "check_bisimulation", "net_graph"]

Edge = tuple[tuple[int, ...], int, tuple[int, ...]]


@dataclass(frozen=True)
class BisimulationResult:
    """The generated graph against petrikit's.

    Attributes
    ----------
    passed : bool
        The code built and both graphs are equal.
    built : bool
        False when the compiler refused the code (``message`` says why).
    states, edges : int
        petrikit's graph.
    generated_states, generated_edges : int
        The generated code's graph.
    missing_states, extra_states, missing_edges, extra_edges : int
        The differences (generated against petrikit).
    message : str
        Empty when passed; otherwise the first difference.
    seconds : float
    """

    passed: bool
    built: bool
    states: int
    edges: int
    generated_states: int
    generated_edges: int
    missing_states: int
    extra_states: int
    missing_edges: int
    extra_edges: int
    message: str
    seconds: float

    def to_dict(self) -> dict[str, Any]:
        """The JSON form (``eventplan verify-code --json``, key ``bisimulation``).

        Returns
        -------
        dict
            JSON-ready values.
        """
        return {"passed": self.passed, "built": self.built, "states": self.states,
                "edges": self.edges, "generated_states": self.generated_states,
                "generated_edges": self.generated_edges,
                "missing_states": self.missing_states, "extra_states": self.extra_states,
                "missing_edges": self.missing_edges, "extra_edges": self.extra_edges,
                "message": self.message, "seconds": self.seconds}


def net_graph(net: PetriNet, max_states: int = 100_000
              ) -> tuple[set[tuple[int, ...]], set[Edge]]:
    """petrikit's reachability graph as sets of markings and ``(m, t index, m')`` edges.

    Parameters
    ----------
    net : PetriNet
    max_states : int
        Exploration limit.

    Returns
    -------
    markings, edges : set

    Raises
    ------
    CodegenError
        The exploration is not complete within ``max_states``.
    """
    graph = explore(net, ExplorationLimits(max_states=max_states))
    if not graph.is_complete:
        raise CodegenError(f"net {net.name!r}: petrikit's exploration ended "
                           f"{graph.status.value} after {graph.n_states} states; bisimulation "
                           "compares complete graphs")
    markings = {tuple(int(v) for v in graph.marking(i)) for i in range(graph.n_states)}
    edges = {(tuple(int(v) for v in graph.marking(i)), net.transition_index(label),
              tuple(int(v) for v in graph.marking(j)))
             for i in range(graph.n_states) for label, j in graph.successors(i)}
    return markings, edges


def check_bisimulation(net: PetriNet, supervisor: CSources | Supervisor, folder: Path, *,
                       max_states: int = 100_000) -> BisimulationResult:
    """Build (if C sources) and explore the generated supervisor; compare with petrikit.

    Parameters
    ----------
    net : PetriNet
        The net the code was printed from.
    supervisor : CSources or Supervisor
        The printed C (built here through cffi into ``folder``) or a loaded supervisor.
    folder : Path
        Build folder.
    max_states : int
        Limit of both explorations (the generated code's also stops one marking past the
        net's count: equal graphs have equal counts).

    Returns
    -------
    BisimulationResult
    """
    started = time.perf_counter()
    markings, edges = net_graph(net, max_states)
    if isinstance(supervisor, CSources):
        try:
            supervisor = build_c(supervisor, folder)
        except CodegenError as err:
            return BisimulationResult(
                passed=False, built=False, states=len(markings), edges=len(edges),
                generated_states=0, generated_edges=0, missing_states=len(markings),
                extra_states=0, missing_edges=len(edges), extra_edges=0,
                message=f"the code does not build: {str(err).splitlines()[0]}",
                seconds=time.perf_counter() - started)
    # A graph with more markings than the net's is not the net's: the search stops there
    # (a mutant that breaks 1-safety would otherwise run on to max_states).
    limit = min(max_states, len(markings))
    generated = explore_generated(supervisor, limit)
    got_markings = set(generated.markings)
    missing, extra = markings - got_markings, got_markings - markings
    missing_edges, extra_edges = edges - generated.edges, generated.edges - edges
    message = ""
    if not generated.complete:
        message = (f"the generated code's graph has more markings than the net's "
                   f"{len(markings)}")
    elif missing or extra:
        message = (f"markings differ: {len(missing)} of the net's missing, "
                   f"{len(extra)} not the net's (e.g. {sorted(missing or extra)[0]})")
    elif missing_edges or extra_edges:
        example = sorted(missing_edges or extra_edges)[0]
        message = (f"edges differ: {len(missing_edges)} of the net's missing, "
                   f"{len(extra_edges)} not the net's (e.g. {example[0]} "
                   f"--{net.transition_ids[example[1]]}-> {example[2]})")
    return BisimulationResult(
        passed=not message, built=True, states=len(markings), edges=len(edges),
        generated_states=len(got_markings), generated_edges=len(generated.edges),
        missing_states=len(missing), extra_states=len(extra),
        missing_edges=len(missing_edges), extra_edges=len(extra_edges), message=message,
        seconds=time.perf_counter() - started)
