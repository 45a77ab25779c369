"""The yardstick of issue 2 §5: a plain breadth-first search in pure Python.

Markings as ``bytes``, a ``dict`` of seen states, each transition filed under one input
place so that only transitions with a marked filing place are tried. Nothing compiled.
"""

from __future__ import annotations

import time
from collections import deque

import numpy as np

from petrikit.net import PetriNet


def plain_bfs(net: PetriNet, max_seconds: float = 300.0) -> dict:
    """Explore the state space; stop after ``max_seconds`` with ``complete=False``.

    ``seconds`` is the loop's wall time [s], ``cpu_seconds`` its CPU time [s] (less
    sensitive to a loaded machine).
    """
    pre = [
        [(int(p), int(net.pre[p, t])) for p in np.flatnonzero(net.pre[:, t])]
        for t in range(net.n_transitions)
    ]
    delta = [
        [(int(p), int(net.incidence[p, t])) for p in np.flatnonzero(net.incidence[:, t])]
        for t in range(net.n_transitions)
    ]
    filed: list[list[int]] = [[] for _ in range(net.n_places)]
    always: list[int] = []
    for t, arcs in enumerate(pre):
        if arcs:
            filed[arcs[0][0]].append(t)
        else:
            always.append(t)
    started = time.perf_counter()
    cpu_started = time.process_time()
    m0 = bytes(int(x) for x in net.initial_marking)
    seen = {m0: None}
    queue = deque([m0])
    n_edges = 0
    complete = True
    expanded = 0
    while queue:
        if expanded & 0x3FF == 0 and time.perf_counter() - started > max_seconds:
            complete = False
            break
        m = queue.popleft()
        expanded += 1
        candidates = list(always)
        for p, tokens in enumerate(m):
            if tokens:
                candidates.extend(filed[p])
        for t in candidates:
            if all(m[p] >= w for p, w in pre[t]):
                successor = bytearray(m)
                for p, d in delta[t]:
                    successor[p] += d
                key = bytes(successor)
                n_edges += 1
                if key not in seen:
                    seen[key] = None
                    queue.append(key)
    return {
        "states": len(seen),
        "edges": n_edges,
        "seconds": time.perf_counter() - started,
        "cpu_seconds": time.process_time() - cpu_started,
        "complete": complete,
    }
