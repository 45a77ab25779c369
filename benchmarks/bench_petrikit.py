"""Explicit-state exploration speed: petrikit against the plain BFS yardstick, SPIN and pm4py.

Run: ``.venv/bin/python benchmarks/bench_petrikit.py [--plain-cap S] [--models A,B]
[--repeat N]``. ``--targets`` instead measures the wall-clock targets that used to be
asserted in the test suite (PNML import of the largest MCC file, refusing a billion-laughs
document, the state-equation upper bounds of one MCC model) and prints each with whether it
was met.

First, commands on a 10-state net from the shell (``petrikit verify``, ``petrikit mcc -e
StateSpace`` and the interpreter's own floor), median of ``--shell-runs`` runs, with the
heaviest imports of ``petrikit verify`` by ``python -X importtime``.

Then every measurement runs in its own subprocess, so start-up (interpreter, imports, numba's
cached machine code when the net is large enough to need it, PNML parsing) is included in
petrikit's wall time and peak memory is per tool; petrikit runs ``--repeat`` times and the
run of median wall time is shown. The plain BFS and pm4py are stopped after ``--plain-cap``
seconds; their rate is then computed over the states they reached. ``x plain`` is
petrikit's states per second over the whole command (start-up included) against the plain
BFS's over its bare loop; ``cpu x`` the same ratio on CPU time (user + system), which a
machine shared with other jobs inflates less than wall time. SPIN (when ``spin`` and
``gcc`` are installed) searches ``--spin-models``: ``spin s`` is pan's search alone,
compiled at -O2 (translation and compilation excluded), and ``x spin`` is that time over
petrikit's whole command (``cpu x``: on CPU time). The summary says for each target of
issue 12 whether this run met it.

``--baseline DIR`` (another checkout, say ``git archive <commit> petrikit | tar -x -C DIR``)
runs that tree's petrikit alternately with this one's on each model and prints its row
under this tree's, with its ratios against the same plain BFS and SPIN runs: a before and
after from one run. numba's on-disk cache of each tree is filled first (compiling is not
part of a user's run once the cache holds the kernels; loading it is, and is measured).
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import re
import resource
import shutil
import statistics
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


#: Models of at least this many states are "medium and large": the 10x target is theirs.
#: Below, the plain BFS finishes in a fraction of a second, less than an interpreter with
#: numpy takes to start, so no command is 10x faster from the shell.
MEDIUM_STATES = 100_000
#: SPIN is run on these by default (``--spin-models``), the two of issue 12.
SPIN_MODELS = ("Dekker-PT-015", "Kanban-PT-00005")
#: The targets of issue 12 (last section).
SHELL_TARGET_S = 0.3
PLAIN_TARGET = 10.0
SPIN_TARGET = 2.0


def _cpu_seconds() -> float:
    """CPU time [s] (user + system) of the waited-for children of this process so far."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _spin_search(model: str, cap: float) -> dict:
    """SPIN's exhaustive search of the net alone, compiled at -O2; pan's time measured alone.

    The Promela text is codegen's (``print_promela`` of the net, no invariants asserted,
    ``-DBARE_NET``), as the ``spin`` check of ``verify-code`` builds it; pan is compiled
    with ``-O2`` (faster searches than the check's ``-O0``), ``-DSAFETY -DNOREDUCE`` and
    full state storage, so its states stored are the reachable markings.
    """
    import tempfile

    from codegen.promela_printer import BARE_NET, print_promela
    from codegen.supervisor import supervisor_model
    from petrikit.pnml import read_pnml
    from verification.codecheck.spin import SpinLimits, search_settings

    oracle = json.loads((MCC / model / "oracle.json").read_text())["state_space"]
    net = read_pnml(MCC / model / "model.pnml")
    supervisor = supervisor_model(net, int(oracle["max_token_in_place"]), p_invariants=[])
    source = print_promela(supervisor, [])
    settings = search_settings(supervisor, SpinLimits(max_states=4 * oracle["states"],
                                                      memory_mb=4096))
    with tempfile.TemporaryDirectory(prefix="bench-spin-") as where:
        folder = Path(where)
        (folder / source.file_name).write_text(source.text)
        built = time.perf_counter()
        subprocess.run(["spin", f"-D{BARE_NET}", "-a", source.file_name], cwd=folder,
                       check=True, capture_output=True)
        subprocess.run(["gcc", "-O2", "-DSAFETY", "-DNOREDUCE", "-DMEMLIM=4096",
                        f"-DVECTORSZ={settings.vector_bytes}", "-o", "pan", "pan.c"],
                       cwd=folder, check=True, capture_output=True)
        build_seconds = time.perf_counter() - built
        cpu_before = _cpu_seconds()
        started = time.perf_counter()
        done = subprocess.run(["./pan", "-A", "-c0", "-n", f"-m{settings.max_depth}",
                               f"-w{settings.hash_bits}"], cwd=folder, capture_output=True,
                              text=True, timeout=cap, check=False)
        seconds = time.perf_counter() - started
        cpu = _cpu_seconds() - cpu_before
    stored = re.search(r"^\s*(\S+) states, stored", done.stdout, re.MULTILINE)
    complete = stored is not None and "Full statespace search" in done.stdout
    return {"states": int(float(stored.group(1))) if stored else 0, "complete": complete,
            "seconds": seconds, "cpu": cpu, "build_seconds": build_seconds}


def worker(tool: str, model: str, cap: float) -> None:
    """Run one tool on one model in this process and print a JSON line."""
    started = time.perf_counter()
    path = MCC / model / "model.pnml"
    if tool == "petrikit":
        # No warm-up: numba's start-up (imports, LLVM, cached machine code) is part of the
        # command, and a small net never pays it (docs/petrikit.md, "Performance").
        from petrikit.analysis.reachability import ExplorationLimits, explore
        from petrikit.pnml import read_pnml

        net = read_pnml(path)
        explore_started = time.perf_counter()
        graph = explore(net, ExplorationLimits(store_edges=False))
        result = {"states": graph.n_states, "edges": graph.n_edges,
                  "complete": graph.is_complete, "bytes": graph.bytes_used,
                  "explore_seconds": time.perf_counter() - explore_started,
                  "numba": "numba" in sys.modules,
                  "tree": str(Path(sys.modules[explore.__module__].__file__).parents[2])}
    elif tool == "plain":
        sys.path.insert(0, str(ROOT))
        from benchmarks.plain_bfs import plain_bfs
        from petrikit.pnml import read_pnml

        result = plain_bfs(read_pnml(path), max_seconds=cap)
    elif tool == "spin":
        sys.path.insert(0, str(ROOT))
        result = _spin_search(model, cap)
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


def measure(tool: str, model: str, cap: float, tree: Path | None = None) -> dict:
    """Run the worker in a subprocess and time it from the outside (wall and CPU).

    With ``tree`` (a checkout of this repository), the worker imports petrikit from there.
    """
    started = time.perf_counter()
    cpu_before = _cpu_seconds()
    command = [sys.executable, __file__, "--worker", tool, model, "--plain-cap", str(cap)]
    env = None if tree is None else {**os.environ, "PYTHONPATH": str(tree)}
    try:
        done = subprocess.run(command, capture_output=True, text=True, timeout=cap + 120,
                              check=True, env=env)
    except subprocess.TimeoutExpired:
        return {"complete": False, "timeout": True, "wall_outside": time.perf_counter() - started}
    except subprocess.CalledProcessError as err:
        return {"complete": False, "error": err.stderr.strip().splitlines()[-1:]}
    result = json.loads(done.stdout.strip().splitlines()[-1])
    result["wall_outside"] = time.perf_counter() - started
    result["cpu_outside"] = _cpu_seconds() - cpu_before
    return result


def measure_median(tool: str, model: str, cap: float, repeat: int) -> dict:
    """:func:`measure` ``repeat`` times; the run of median wall time, with the min and max."""
    return _median_run([measure(tool, model, cap) for _ in range(repeat)])


def measure_against(model: str, repeat: int, baseline: Path) -> tuple[dict, dict]:
    """petrikit of this tree and of ``baseline``, runs alternated; each its median run.

    Returns
    -------
    ours, base : dict
        As :func:`measure_median`.
    """
    ours, base = [], []
    for _ in range(repeat):
        ours.append(measure("petrikit", model, 600))
        base.append(measure("petrikit", model, 600, tree=baseline))
    trees = {run.get("tree") for run in base}
    if trees != {str(baseline.resolve())}:
        raise SystemExit(f"--baseline {baseline}: petrikit was imported from {trees}")
    return _median_run(ours), _median_run(base)


def fill_numba_cache(tree: Path | None = None) -> None:
    """Compile the explorer's kernels into numba's on-disk cache (of ``tree``'s checkout).

    Not a warm-up of the measured runs: each of those still starts a fresh interpreter and
    loads the cached machine code, as a user's second run does; this only keeps a first
    compilation (seconds, after a kernel's source changed) out of the table. The net is
    unbounded and starts 1-safe, so both the bit and the byte kernels are compiled.
    """
    code = ("from petrikit.analysis import reachability as r\n"
            "from petrikit.models import carry_no_feedback\n"
            "r.SMALL_STATES = 0\n"
            "r.explore(carry_no_feedback(), r.ExplorationLimits(max_states=20_000))\n")
    env = None if tree is None else {**os.environ, "PYTHONPATH": str(tree)}
    subprocess.run([sys.executable, "-c", code], check=True, env=env, cwd=tree or ROOT,
                   capture_output=True)


def _median_run(runs: list[dict]) -> dict:
    timed = sorted((r for r in runs if "wall_outside" in r and "states" in r),
                   key=lambda r: r["wall_outside"])
    if not timed:
        return runs[-1]
    result = dict(timed[len(timed) // 2])
    result["wall_min"], result["wall_max"] = timed[0]["wall_outside"], timed[-1]["wall_outside"]
    result["cpu_median"] = statistics.median(r["cpu_outside"] for r in timed)
    return result


def ten_state_net_pnml() -> bytes:
    """A ring of 10 places with one token: exactly 10 reachable markings, 10 edges."""
    from petrikit.net import NetBuilder
    from petrikit.pnml import write_pnml

    builder = NetBuilder("ring10")
    for i in range(10):
        builder.place(f"p{i}", tokens=1 if i == 0 else 0)
    for i in range(10):
        builder.transition(f"t{i}", inputs={f"p{i}": 1}, outputs={f"p{(i + 1) % 10}": 1})
    return write_pnml(builder.build())


def shell_timings(runs: int) -> tuple[list[dict], list[tuple[str, float]]]:
    """Median wall time [s] of commands on the 10-state net, each run ``runs`` times.

    Returns
    -------
    rows : list of dict
        ``{"command", "median_s", "min_s", "max_s"}``, the interpreter floors first.
    imports : list of (str, float)
        The heaviest imports of ``petrikit verify`` on it (:func:`heaviest_imports`).
    """
    import tempfile

    petrikit = str(Path(sys.executable).with_name("petrikit"))
    with tempfile.TemporaryDirectory(prefix="bench-ring10-") as where:
        folder = Path(where)
        (folder / "model.pnml").write_bytes(ten_state_net_pnml())
        net = str(folder / "model.pnml")
        commands = {
            "python -c pass": [sys.executable, "-c", "pass"],
            "python -c 'import numpy'": [sys.executable, "-c", "import numpy"],
            "petrikit verify ring10.pnml": [petrikit, "verify", net],
            "petrikit mcc ring10 -e StateSpace": [petrikit, "mcc", where, "-e", "StateSpace"],
        }
        rows = []
        for name, command in commands.items():
            subprocess.run(command, check=True, capture_output=True)  # file-system caches
            times = []
            for _ in range(runs):
                started = time.perf_counter()
                subprocess.run(command, check=True, capture_output=True)
                times.append(time.perf_counter() - started)
            rows.append({"command": name, "median_s": statistics.median(times),
                         "min_s": min(times), "max_s": max(times)})
        imports = heaviest_imports(["-m", "petrikit.cli", "verify", net])
    return rows, imports


def heaviest_imports(command: list[str], top: int = 8) -> list[tuple[str, float]]:
    """The top-level imports of a command that take longest, by ``python -X importtime``.

    Returns
    -------
    list of (str, float)
        Module and cumulative import time [s], longest first.
    """
    done = subprocess.run([sys.executable, "-X", "importtime", *command], capture_output=True,
                          text=True, check=False)
    found = []
    for line in done.stderr.splitlines():
        match = re.match(r"import time:\s+\d+ \|\s+(\d+) \| ( *)(\S+)", line)
        if match and len(match.group(2)) <= 2:  # a module imported by the command itself
            found.append((match.group(3), int(match.group(1)) / 1e6))
    return sorted(found, key=lambda item: -item[1])[:top]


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


def _verdict(met: bool) -> str:
    return "met" if met else "NOT met"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--worker", nargs=2, metavar=("TOOL", "MODEL"))
    parser.add_argument("--plain-cap", type=float, default=60.0)
    parser.add_argument("--models", default=",".join(MODELS))
    parser.add_argument("--spin-models", default=",".join(SPIN_MODELS),
                        help="Models SPIN searches too (when spin and gcc are installed).")
    parser.add_argument("--repeat", type=int, default=3,
                        help="Runs of petrikit per model (median reported).")
    parser.add_argument("--peer-repeat", type=int, default=1,
                        help="Runs of the plain BFS and of SPIN per model (median reported).")
    parser.add_argument("--shell-runs", type=int, default=9,
                        help="Runs of each command on the 10-state net (median reported).")
    parser.add_argument("--pm4py-max-states", type=int, default=100_000)
    parser.add_argument("--baseline", type=Path,
                        help="Another checkout of this repository (say, the commit before a "
                             "change): its petrikit runs alternately with this tree's, and "
                             "its ratios against the same plain BFS and SPIN runs are shown.")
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
    fill_numba_cache()
    if args.baseline:
        fill_numba_cache(args.baseline)
    print(f"10-state net from the shell (median of {args.shell_runs} runs, wall):")
    shell, imports = shell_timings(args.shell_runs)
    for row in shell:
        print(f"  {row['command']:36s} {row['median_s']:6.3f} s  "
              f"(min {row['min_s']:.3f}, max {row['max_s']:.3f})")
    verify_s = next(r["median_s"] for r in shell if r["command"].startswith("petrikit verify"))
    print("  heaviest imports of petrikit verify (python -X importtime, cumulative): "
          + ", ".join(f"{name} {seconds:.3f} s" for name, seconds in imports))
    print()
    have_spin = shutil.which("spin") is not None and shutil.which("gcc") is not None
    spin_models = set(args.spin_models.split(",")) if have_spin else set()
    # find_spec, not import: importing pm4py prints a banner on stdout.
    have_pm4py = importlib.util.find_spec("pm4py") is not None
    header = (f"{'model':32s} {'states':>11s} {'petrikit s':>10s} {'cpu s':>6s} "
              f"{'explore s':>9s} {'B/state':>8s} {'peak MB':>8s} {'plain s':>9s} "
              f"{'plain st/s':>10s} {'x plain':>8s} {'cpu x':>6s} {'spin s':>7s} "
              f"{'x spin':>7s} {'cpu x':>6s} {'pm4py st/s':>10s}")
    print(header)
    print("-" * len(header))
    plain_ratios: list[tuple[str, int, float, float]] = []
    spin_ratios: list[tuple[str, float, float]] = []
    baseline_rows: list[tuple[str, int, dict, str, str, str, str]] = []
    runs_of: dict[str, dict] = {}
    for model in args.models.split(","):
        states = json.loads((MCC / model / "oracle.json").read_text())["state_space"]["states"]
        if args.baseline:
            ours, base = measure_against(model, args.repeat, args.baseline)
            runs_of[model] = ours
        else:
            ours, base = measure_median("petrikit", model, 600, args.repeat), None
        plain = measure_median("plain", model, args.plain_cap, args.peer_repeat)
        if "states" in plain:
            plain_rate = plain["states"] / plain["seconds"]
            plain_time = f"{plain['seconds']:.2f}" + ("" if plain["complete"] else "+")
            # petrikit's whole command (start-up included) against the plain bare loop.
            ratio = ours["states"] / ours["wall_outside"] / plain_rate
            # The same on CPU time [s], which a loaded machine inflates less than wall time.
            cpu_ratio = (ours["states"] / ours["cpu_median"]
                         / (plain["states"] / plain["cpu_seconds"]))
            plain_ratios.append((model, states, ratio, cpu_ratio))
            ratio_text, cpu_text = f"{ratio:.1f}x", f"{cpu_ratio:.1f}x"
        else:
            plain_rate, plain_time, ratio_text, cpu_text = 0.0, "fail", "-", "-"
        spin_time, spin_text, spin_cpu_text = "-", "-", "-"
        if model in spin_models:
            spin = measure_median("spin", model, args.plain_cap * 5, args.peer_repeat)
            if spin.get("complete") and spin["states"] == ours["states"]:
                spin_ratio = spin["seconds"] / ours["wall_outside"]
                spin_cpu_ratio = spin["cpu"] / ours["cpu_median"]
                spin_ratios.append((model, spin_ratio, spin_cpu_ratio))
                spin_time, spin_text = f"{spin['seconds']:.2f}", f"{spin_ratio:.1f}x"
                spin_cpu_text = f"{spin_cpu_ratio:.1f}x"
            else:
                spin_time = "fail"
        pm = "-"
        if have_pm4py and states <= args.pm4py_max_states:
            result = measure("pm4py", model, args.plain_cap)
            if result.get("complete") and "states" in result:
                pm = f"{result['states'] / result['wall']:,.0f}"
            else:
                pm = f"DNF {args.plain_cap:.0f}s"
        elif not have_pm4py:
            pm = "n/a"
        print(f"{model:32s} {ours['states']:>11,} {ours['wall_outside']:>10.2f} "
              f"{ours['cpu_median']:>6.2f} {ours['explore_seconds']:>9.2f} "
              f"{ours['bytes'] / ours['states']:>8.1f} {ours['rss_kb'] / 1024:>8.0f} "
              f"{plain_time:>9s} {plain_rate:>10,.0f} {ratio_text:>8s} {cpu_text:>6s} "
              f"{spin_time:>7s} {spin_text:>7s} {spin_cpu_text:>6s} {pm:>10s}", flush=True)
        if base is not None and "states" in base:
            # The baseline against the same peer runs: a before/after from one run.
            x_plain = x_cpu = x_spin = x_spin_cpu = "-"
            if "states" in plain:
                x_plain = f"{base['states'] / base['wall_outside'] / plain_rate:.1f}x"
                plain_cpu_rate = plain["states"] / plain["cpu_seconds"]
                x_cpu = f"{base['states'] / base['cpu_median'] / plain_cpu_rate:.1f}x"
            if spin_text != "-" and spin_time != "fail":
                x_spin = f"{spin['seconds'] / base['wall_outside']:.1f}x"
                x_spin_cpu = f"{spin['cpu'] / base['cpu_median']:.1f}x"
            baseline_rows.append((model, states, base, x_plain, x_cpu, x_spin, x_spin_cpu))
            print(f"{'  baseline':32s} {base['states']:>11,} {base['wall_outside']:>10.2f} "
                  f"{base['cpu_median']:>6.2f} {base['explore_seconds']:>9.2f} "
                  f"{base['bytes'] / base['states']:>8.1f} {base['rss_kb'] / 1024:>8.0f} "
                  f"{'':>9s} {'':>10s} {x_plain:>8s} {x_cpu:>6s} {'':>7s} {x_spin:>7s} "
                  f"{x_spin_cpu:>6s}", flush=True)
    if baseline_rows:
        print(f"\nWall / CPU time of this tree against the baseline {args.baseline} "
              "(median runs, alternated):")
        for model, _, base, *_ in baseline_rows:
            ours_run = runs_of[model]
            print(f"  {model:32s} {base['wall_outside'] / ours_run['wall_outside']:5.2f}x wall"
                  f" ({base['wall_min']:.2f}-{base['wall_max']:.2f} s against "
                  f"{ours_run['wall_min']:.2f}-{ours_run['wall_max']:.2f} s), "
                  f"{base['cpu_median'] / ours_run['cpu_median']:5.2f}x CPU")
    print("\nTargets (issue 12):")
    print(f"  petrikit verify on a 10-state net under {SHELL_TARGET_S} s: {verify_s:.3f} s, "
          f"{_verdict(verify_s < SHELL_TARGET_S)}")
    medium = [(m, r, c) for m, n, r, c in plain_ratios if n >= MEDIUM_STATES]
    if medium:
        short = [f"{m} {r:.1f}x" for m, r, _ in medium if r < PLAIN_TARGET]
        print(f"  >= {PLAIN_TARGET:.0f}x the plain BFS, start-up included, on the "
              f"{len(medium)} models of >= {MEDIUM_STATES:,} states: wall min "
              f"{min(r for _, r, _ in medium):.1f}x, max {max(r for _, r, _ in medium):.1f}x, "
              f"{_verdict(not short)}" + (f" ({', '.join(short)})" if short else "")
              + f"; CPU time min {min(c for _, _, c in medium):.1f}x "
              f"({_verdict(min(c for _, _, c in medium) >= PLAIN_TARGET)} on CPU time)")
    small = [r for _, n, r, _ in plain_ratios if n < MEDIUM_STATES]
    if small:
        print(f"  (models under {MEDIUM_STATES:,} states, not a target: "
              f"{min(small):.1f}x to {max(small):.1f}x)")
    if spin_ratios:
        short = [f"{m} {r:.1f}x" for m, r, _ in spin_ratios if r < SPIN_TARGET]
        cpu_short = [m for m, _, c in spin_ratios if c < SPIN_TARGET]
        print(f"  >= {SPIN_TARGET:.0f}x SPIN (pan's search alone, -O2, compile excluded) on "
              f"{', '.join(m for m, _, _ in spin_ratios)}: wall "
              + ", ".join(f"{m} {r:.1f}x" for m, r, _ in spin_ratios)
              + f", {_verdict(not short)}; CPU time "
              + ", ".join(f"{m} {c:.1f}x" for m, _, c in spin_ratios)
              + f", {_verdict(not cpu_short)} on CPU time")
    elif spin_models:
        print("  >= 2x SPIN: SPIN did not finish a model here (no ratio)")
    else:
        print("  >= 2x SPIN: spin or gcc not installed (not measured)")


if __name__ == "__main__":
    main()
