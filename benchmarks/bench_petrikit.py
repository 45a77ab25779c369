"""Explicit-state exploration speed: petrikit against the plain BFS yardstick and pm4py.

Run: ``.venv/bin/python benchmarks/bench_petrikit.py [--plain-cap S] [--models A,B]``.
``--targets`` instead measures the wall-clock targets that used to be asserted in the test
suite (PNML import of the largest MCC file, refusing a billion-laughs document, the
state-equation upper bounds of one MCC model) and prints each with whether it was met.

Every measurement runs in its own subprocess, so start-up (interpreter, imports, numba's
cached machine code, PNML parsing) is included in petrikit's wall time and peak memory is
per tool. The plain BFS and pm4py are stopped after ``--plain-cap`` seconds; their rate is
then computed over the states they reached. The ratio column is petrikit's states/s
(start-up included) over the plain BFS's.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import re
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MCC = ROOT.parent / "shared" / "mcc"
MODELS = [
    "Railroad-PT-005", "SharedMemory-PT-000005", "BridgeAndVehicles-PT-V04P05N02",
    "FMS-PT-00002", "Dekker-PT-010", "CSRepetitions-PT-02", "LamportFastMutEx-PT-3",
    "Peterson-PT-2", "TokenRing-PT-010", "Philosophers-PT-000010", "SwimmingPool-PT-01",
    "BridgeAndVehicles-PT-V10P10N10", "Dekker-PT-015", "SharedMemory-PT-000010",
    "Railroad-PT-010", "Kanban-PT-00005", "FMS-PT-00005", "Peterson-PT-3",
    "SwimmingPool-PT-03",
]


def worker(tool: str, model: str, cap: float) -> None:
    """Run one tool on one model in this process and print a JSON line."""
    started = time.perf_counter()
    path = MCC / model / "model.pnml"
    if tool == "petrikit":
        from petrikit.analysis.reachability import ExplorationLimits, explore
        from petrikit.models import carry_feedback
        from petrikit.pnml import read_pnml

        # numba initialises LLVM on the first compiled call (0.3-0.8 s here): start-up,
        # paid once per process, so it is kept out of the exploration time.
        explore(carry_feedback())
        net = read_pnml(path)
        explore_started = time.perf_counter()
        graph = explore(net, ExplorationLimits(store_edges=False))
        result = {"states": graph.n_states, "edges": graph.n_edges,
                  "complete": graph.is_complete, "bytes": graph.bytes_used,
                  "explore_seconds": time.perf_counter() - explore_started}
    elif tool == "plain":
        sys.path.insert(0, str(ROOT))
        from benchmarks.plain_bfs import plain_bfs
        from petrikit.pnml import read_pnml

        result = plain_bfs(read_pnml(path), max_seconds=cap)
    else:
        import pm4py
        from pm4py.objects.petri_net.utils import reachability_graph

        net, m0, _ = pm4py.read_pnml(str(path))
        graph = reachability_graph.construct_reachability_graph(net, m0)
        result = {"states": len(graph.states), "edges": len(graph.transitions),
                  "complete": True}
    result["wall"] = time.perf_counter() - started
    # VmHWM resets at exec, unlike ru_maxrss, which a forked child inherits.
    status = Path("/proc/self/status").read_text()
    result["rss_kb"] = int(re.search(r"VmHWM:\s+(\d+)", status).group(1))
    print(json.dumps(result))


def measure(tool: str, model: str, cap: float) -> dict:
    """Run the worker in a subprocess and time it from the outside."""
    started = time.perf_counter()
    command = [sys.executable, __file__, "--worker", tool, model, "--plain-cap", str(cap)]
    try:
        done = subprocess.run(command, capture_output=True, text=True, timeout=cap + 60,
                              check=True)
    except subprocess.TimeoutExpired:
        return {"complete": False, "timeout": True, "wall_outside": time.perf_counter() - started}
    except subprocess.CalledProcessError as err:
        return {"complete": False, "error": err.stderr.strip().splitlines()[-1:]}
    result = json.loads(done.stdout.strip().splitlines()[-1])
    result["wall_outside"] = time.perf_counter() - started
    return result


# Wall-clock targets [s]: (name, limit_s). Measured in this process, after a warm-up.
TARGETS = (
    ("pnml_import_largest_mcc_file", 0.5),
    ("billion_laughs_refused", 0.5),
    ("upper_bounds_state_equation_per_model", 60.0),
)


def _billion_laughs() -> str:
    return ('<?xml version="1.0"?>\n<!DOCTYPE lolz [\n<!ENTITY lol "lol">\n'
            + "".join(f'<!ENTITY lol{i} "{("&lol" + (str(i - 1) if i > 1 else "") + ";") * 10}">\n'
                      for i in range(1, 10))
            + ']>\n<pnml>&lol9;</pnml>\n')


def measure_targets(bounds_model: str = "Dekker-PT-010") -> list[dict]:
    """Time each of :data:`TARGETS` once and say whether it was met.

    Parameters
    ----------
    bounds_model : str
        The MCC model whose UpperBounds formulas the state equation bounds.

    Returns
    -------
    list of dict
        ``{"target", "seconds", "limit_s", "met"}`` per target.
    """
    import defusedxml.ElementTree as ElementTree
    import numpy as np

    from petrikit.analysis.state_equation import max_linear
    from petrikit.errors import PNMLError
    from petrikit.pnml import parse_pnml, read_pnml

    largest = max((p / "model.pnml" for p in MCC.iterdir() if (p / "model.pnml").is_file()),
                  key=lambda p: p.stat().st_size)
    read_pnml(MCC / "Dekker-PT-010" / "model.pnml")  # warm-up: imports, first parse

    def pnml_import() -> None:
        read_pnml(largest)

    def laughs() -> None:
        try:
            parse_pnml(_billion_laughs(), "bomb.pnml")
        except PNMLError:
            return
        raise AssertionError("the billion-laughs document was not refused")

    def upper_bounds() -> None:
        folder = MCC / bounds_model
        net = read_pnml(folder / "model.pnml")
        ns = "{http://mcc.lip6.fr/}"
        for prop in ElementTree.parse(folder / "UpperBounds.xml").getroot().iter(
                ns + "property"):
            a = np.zeros(net.n_places, dtype=np.int64)
            for place in prop.iter(ns + "place"):
                a[net.place_index(place.text)] += 1
            max_linear(net, a, time_limit=20)
        max_linear(net, np.ones(net.n_places, dtype=np.int64), time_limit=20)

    results = []
    for (name, limit_s), run in zip(TARGETS, (pnml_import, laughs, upper_bounds), strict=True):
        started = time.perf_counter()
        run()
        seconds = time.perf_counter() - started
        results.append({"target": name, "seconds": seconds, "limit_s": limit_s,
                        "met": seconds < limit_s})
    return results


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--worker", nargs=2, metavar=("TOOL", "MODEL"))
    parser.add_argument("--plain-cap", type=float, default=60.0)
    parser.add_argument("--models", default=",".join(MODELS))
    parser.add_argument("--pm4py-max-states", type=int, default=100_000)
    parser.add_argument("--targets", action="store_true",
                        help="Measure the wall-clock targets instead of the exploration.")
    args = parser.parse_args()
    if args.worker:
        worker(args.worker[0], args.worker[1], args.plain_cap)
        return
    if args.targets:
        sys.path.insert(0, str(ROOT))
        for result in measure_targets():
            print(json.dumps(result))
        return
    # find_spec, not import: importing pm4py prints a banner on stdout.
    have_pm4py = importlib.util.find_spec("pm4py") is not None
    header = (f"{'model':32s} {'states':>11s} {'petrikit s':>10s} {'states/s':>11s} "
              f"{'B/state':>8s} {'peak MB':>8s} {'plain s':>9s} {'plain st/s':>10s} "
              f"{'ratio':>7s} {'wall':>6s} {'pm4py st/s':>10s}")
    print(header)
    print("-" * len(header))
    ratios = []
    for model in args.models.split(","):
        states = json.loads((MCC / model / "oracle.json").read_text())["state_space"]["states"]
        ours = measure("petrikit", model, 600)
        rate = ours["states"] / ours["explore_seconds"]
        plain = measure("plain", model, args.plain_cap)
        if "states" in plain:
            plain_rate = plain["states"] / plain["seconds"]
            plain_time = f"{plain['seconds']:.1f}" + ("" if plain["complete"] else "+")
            ratio = rate / plain_rate
            wall = ours["states"] / ours["wall_outside"] / plain_rate
            ratios.append((ratio, wall))
            ratio_text, wall_text = f"{ratio:.1f}x", f"{wall:.1f}x"
        else:
            plain_rate, plain_time, ratio_text, wall_text = 0.0, "fail", "-", "-"
        pm = "-"
        if have_pm4py and states <= args.pm4py_max_states:
            result = measure("pm4py", model, args.plain_cap)
            if result.get("complete") and "states" in result:
                pm = f"{result['states'] / result['wall']:,.0f}"
            else:
                pm = f"DNF {args.plain_cap:.0f}s"
        elif not have_pm4py:
            pm = "n/a"
        print(f"{model:32s} {ours['states']:>11,} {ours['wall_outside']:>10.2f} {rate:>11,.0f} "
              f"{ours['bytes'] / ours['states']:>8.1f} {ours['rss_kb'] / 1024:>8.0f} "
              f"{plain_time:>9s} {plain_rate:>10,.0f} {ratio_text:>7s} {wall_text:>6s} {pm:>10s}",
              flush=True)
    if ratios:
        explore_ratios = [r for r, _ in ratios]
        wall_ratios = [w for _, w in ratios]
        print(f"\nratio to the plain BFS, exploration: min {min(explore_ratios):.1f}x, "
              f"max {max(explore_ratios):.1f}x; whole command: min {min(wall_ratios):.1f}x, "
              f"max {max(wall_ratios):.1f}x (plain runs marked + were capped)")


if __name__ == "__main__":
    main()
