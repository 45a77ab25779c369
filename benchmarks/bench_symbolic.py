"""The symbolic (decision-diagram) engine against the explicit explorer, model by model.

Run: ``.venv/bin/python benchmarks/bench_symbolic.py [--models A,B] [--explicit-cap S]``.

Each measurement runs in its own subprocess, so peak memory (VmHWM) is per engine and run.
The explicit column is petrikit's exploration (``store_edges=False``, numba warmed up
first, stopped after ``--explicit-cap`` seconds: then its state count is marked ``+``);
the symbolic column is the StateSpace examination from the decision diagrams: encoding,
variable order, relations, the chaining fixpoint and the four figures (states, edges, both
token maxima), checked against the oracle. The ratio is explicit seconds over symbolic
seconds (above 1: the symbolic engine is faster; a ``+`` says the explicit run was capped).

Targets (issue 12), printed after the table with whether each was met:
Philosophers-PT-000020 StateSpace in under 60 s and 2 GB; SwimmingPool-PT-03 faster than
the explicit engine in the same run; every model whose explicit exploration needs more than
10**8 states (by the oracle's count) answered symbolically within 5 minutes.
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MCC = ROOT.parent / "shared" / "mcc"
MODELS = [
    "Philosophers-PT-000010", "SwimmingPool-PT-01", "Dekker-PT-015", "Kanban-PT-00005",
    "FMS-PT-00005", "SharedMemory-PT-000010", "Railroad-PT-010", "Peterson-PT-3",
    "SwimmingPool-PT-03", "Philosophers-PT-000020",
]
PHILOSOPHERS_SECONDS, PHILOSOPHERS_MB = 60.0, 2048.0
LARGE_STATES, LARGE_SECONDS = 10**8, 300.0


def worker(engine: str, model: str, cap: float) -> None:
    """Run one engine on one model in this process and print a JSON line."""
    import warnings

    warnings.simplefilter("ignore")  # dd's note on the unit of CUDD's memory statistic
    path = MCC / model / "model.pnml"
    from petrikit.pnml import read_pnml

    if engine == "explicit":
        from petrikit.analysis.reachability import ExplorationLimits, explore
        from petrikit.models import carry_feedback

        explore(carry_feedback())  # numba's first compiled call: start-up, kept out
        net = read_pnml(path)
        started = time.perf_counter()
        graph = explore(net, ExplorationLimits(store_edges=False, max_seconds=cap))
        result = {"states": graph.n_states, "complete": graph.is_complete,
                  "status": graph.status.value, "seconds": time.perf_counter() - started}
    else:
        from petrikit.symbolic.answers import (
            count_edges,
            count_states,
            max_tokens_per_marking,
        )
        from petrikit.symbolic.decisions import max_token_in_place
        from petrikit.symbolic.image import SymbolicLimits, reachable_set

        net = read_pnml(path)
        started = time.perf_counter()
        space = reachable_set(net, SymbolicLimits(max_seconds=cap))
        result = {"complete": space.is_complete, "status": space.status.value,
                  "sweeps": space.sweeps, "peak_nodes": space.peak_nodes}
        if space.is_complete:
            result.update(states=count_states(space), edges=count_edges(space),
                          max_token_in_place=max_token_in_place(space),
                          max_token_per_marking=max_tokens_per_marking(space))
        result["seconds"] = time.perf_counter() - started
    status = Path("/proc/self/status").read_text()
    result["rss_kb"] = int(re.search(r"VmHWM:\s+(\d+)", status).group(1))
    print(json.dumps(result))


def measure(engine: str, model: str, cap: float) -> dict:
    """Run the worker in a subprocess."""
    command = [sys.executable, __file__, "--worker", engine, model, "--explicit-cap", str(cap)]
    try:
        done = subprocess.run(command, capture_output=True, text=True, timeout=cap + 120,
                              check=True)
    except subprocess.TimeoutExpired:
        return {"complete": False, "status": "timeout", "seconds": cap + 120, "rss_kb": 0}
    except subprocess.CalledProcessError as err:
        return {"complete": False, "status": "error: " + " ".join(
            err.stderr.strip().splitlines()[-1:]), "seconds": float("nan"), "rss_kb": 0}
    return json.loads(done.stdout.strip().splitlines()[-1])


def _oracle(model: str) -> dict:
    return json.loads((MCC / model / "oracle.json").read_text())["state_space"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--worker", nargs=2, metavar=("ENGINE", "MODEL"))
    parser.add_argument("--explicit-cap", type=float, default=300.0,
                        help="Wall-clock cap of each run [s] (the symbolic one too).")
    parser.add_argument("--models", default=",".join(MODELS))
    args = parser.parse_args()
    if args.worker:
        worker(args.worker[0], args.worker[1], args.explicit_cap)
        return
    header = (f"{'model':26s} {'oracle states':>15s} {'expl s':>8s} {'expl MB':>8s} "
              f"{'expl states':>13s} {'symb s':>8s} {'symb MB':>8s} {'symb states':>15s} "
              f"{'=oracle':>7s} {'ratio':>7s}")
    print(header)
    print("-" * len(header))
    rows = {}
    for model in args.models.split(","):
        oracle = _oracle(model)
        explicit = measure("explicit", model, args.explicit_cap)
        symbolic = measure("symbolic", model, args.explicit_cap)
        rows[model] = (explicit, symbolic)
        figures = ("states", "edges", "max_token_in_place", "max_token_per_marking")
        exact = symbolic.get("complete") and all(
            symbolic.get(k) == oracle[k if k != "edges" else "transitions"] for k in figures)
        plus = "" if explicit.get("complete") else "+"
        ratio = explicit["seconds"] / symbolic["seconds"] if symbolic.get("complete") else 0
        symb_states = f"{symbolic['states']:,}" if "states" in symbolic else symbolic["status"]
        print(f"{model:26s} {oracle['states']:>15,} {explicit['seconds']:>8.2f} "
              f"{explicit['rss_kb'] / 1024:>8.0f} {explicit.get('states', 0):>12,}{plus:1s} "
              f"{symbolic['seconds']:>8.2f} {symbolic['rss_kb'] / 1024:>8.0f} "
              f"{symb_states:>15s} {'yes' if exact else 'NO':>7s} "
              f"{ratio:>6.1f}{plus or 'x'}", flush=True)
    print()
    for line in _targets(rows):
        print(line)


def _targets(rows: dict) -> list[str]:
    lines = []
    philosophers = rows.get("Philosophers-PT-000020")
    if philosophers is not None:
        s = philosophers[1]
        ok = (s.get("complete") and s["seconds"] < PHILOSOPHERS_SECONDS
              and s["rss_kb"] / 1024 < PHILOSOPHERS_MB)
        lines.append(f"target Philosophers-PT-000020 StateSpace < {PHILOSOPHERS_SECONDS:.0f} s "
                     f"and < {PHILOSOPHERS_MB:.0f} MB: {s['seconds']:.1f} s, "
                     f"{s['rss_kb'] / 1024:.0f} MB: {'met' if ok else 'NOT met'}")
    pool = rows.get("SwimmingPool-PT-03")
    if pool is not None:
        e, s = pool
        ok = s.get("complete") and s["seconds"] < e["seconds"]
        lines.append(f"target SwimmingPool-PT-03 symbolic faster than explicit: "
                     f"{s['seconds']:.1f} s against {e['seconds']:.1f} s: "
                     f"{'met' if ok else 'NOT met'}")
    for model, (_, s) in rows.items():
        if _oracle(model)["states"] > LARGE_STATES:
            ok = s.get("complete") and s["seconds"] < LARGE_SECONDS
            lines.append(f"target {model} (> 1e8 states) symbolic < {LARGE_SECONDS:.0f} s: "
                         f"{s['seconds']:.1f} s: {'met' if ok else 'NOT met'}")
    return lines


if __name__ == "__main__":
    main()
