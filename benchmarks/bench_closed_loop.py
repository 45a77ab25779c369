"""Real-time factor of the whole closed loop of the carry task (issue 9 §6: at least 10x).

Run: ``.venv/bin/python benchmarks/bench_closed_loop.py [--seconds S] [--repeats R]
[--baseline REV] [--json]``.

One run of the built-in carry task (both arms, the supervisor, the event-based controller
with its computed torque on the PUMA model, the PyBullet plant at 1 kHz), from the start for
S simulated seconds (default 20: the first fetch, the grasp and most of the handover move),
once with the reference controller (Python over numpy) and once with the generated C
controller in the loop (``--controller generated-c``: the same runner, supervisor and
common reference, the law's calls answered by the printed C through cffi). After the run the
same world is stepped with the torques held (CPU time): ``world.step`` alone (the plant: saturation,
the rotor-inertia torques, PyBullet, the contact bookkeeping; a lower bound on the loop
with any controller) and PyBullet's ``stepSimulation`` alone (the bound on any plant built
on PyBullet). The ratio is simulated time over wall time.

Each run is a fresh process (pinned to one core where the OS allows it), repeated R times;
on a machine shared with other work a run's time is its own cost plus what others took from
it, so the loop is timed in blocks of 100 cycles and each block's fastest repetition counts
(the runs are deterministic: block k is the same work in every repetition). CPU time
(``time.process_time``) is shown beside wall time. ``--baseline REV`` times the code of a git
revision (checked out in a temporary worktree) in the same session, alternating with the
working tree's runs, and prints the ratio new/old.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

TARGET_REAL_TIME = 10.0
BLOCK_CYCLES = 100
CODES = ("reference", "generated-c")
ROOT = Path(__file__).resolve().parent.parent


def _min_block(fn, blocks: int = 20, n: int = 100) -> float:
    """Fastest mean CPU time of ``fn`` over ``blocks`` blocks of ``n`` calls [s per call]."""
    best = float("inf")
    for _ in range(blocks):
        t0 = time.process_time()
        for _ in range(n):
            fn()
        best = min(best, (time.process_time() - t0) / n)
    return best


def worker(code: str, seconds: float) -> dict[str, Any]:
    """One timed run in this process (the code imported is whatever ``sys.path`` finds).

    Parameters
    ----------
    code : str
        ``"reference"`` or ``"generated-c"``.
    seconds : float
        Simulated time [s].

    Returns
    -------
    dict
        ``wall_s``, ``cpu_s`` (per block of 100 cycles), ``simulated_s``, ``plant_step_s``
        and ``pybullet_step_s`` (per step, torques held).
    """
    from eventplan.experiment.runner import CodeKind, RunConfig, _Run
    from eventplan.task import load_task
    from verification.sim._pybullet import pybullet as p

    task, config = load_task("carry"), RunConfig(workpieces=3, code=CodeKind(code))
    warm = _Run(task, config, None)  # compiles the numba kernels (and builds the C) untimed
    for _ in range(20):
        warm.cycle()
    warm.world.close()
    run = _Run(task, config, None)
    try:
        wall, cpu = [], []
        while run.world.t_s < seconds and run.status is None:
            t0, c0 = time.perf_counter(), time.process_time()
            for _ in range(BLOCK_CYCLES):
                run.cycle()
                if run.status is not None:
                    break
            wall.append(time.perf_counter() - t0)
            cpu.append(time.process_time() - c0)
        simulated = run.world.t_s
        world = run.world
        taus = [run.models[i].gravload(run.states[i].q_rad) for i in range(2)]
        plant = _min_block(lambda: world.step(taus))

        def pybullet_step() -> None:
            for arm, tau in zip(world.arms, taus, strict=True):
                arm.send_torques(tau)
            p.stepSimulation(physicsClientId=world.client)

        pybullet = _min_block(pybullet_step)
    finally:
        run.world.close()
    return {"wall_s": wall, "cpu_s": cpu, "simulated_s": simulated, "plant_step_s": plant,
            "pybullet_step_s": pybullet}


def _spawn(tree: Path, code: str, seconds: float) -> dict[str, Any]:
    env = {**os.environ, "PYTHONPATH": str(tree)}
    out = subprocess.run([sys.executable, str(Path(__file__).resolve()), "--worker", code,
                          "--seconds", str(seconds)], cwd=tree, env=env, capture_output=True,
                         text=True, check=False)
    if out.returncode != 0:
        raise SystemExit(f"bench_closed_loop: the run of {code} in {tree} failed: "
                         f"{out.stderr.strip().splitlines()[-1] if out.stderr.strip() else ''}")
    return json.loads(out.stdout)


def _summary(runs: list[dict[str, Any]]) -> dict[str, Any]:
    n = min(len(r["wall_s"]) for r in runs)
    wall = np.min([r["wall_s"][:n] for r in runs], axis=0).sum()
    cpu = np.min([r["cpu_s"][:n] for r in runs], axis=0).sum()
    cycles = min(round(r["simulated_s"] * 1e3) for r in runs)
    simulated = cycles * 1e-3
    plant = min(r["plant_step_s"] for r in runs)
    pybullet = min(r["pybullet_step_s"] for r in runs)
    return {"simulated_s": simulated, "wall_s": float(wall), "cpu_s": float(cpu),
            "real_time_factor": simulated / wall, "cpu_real_time_factor": simulated / cpu,
            "s_per_cycle": wall / cycles, "plant_s_per_cycle": plant,
            "plant_real_time_factor": 1e-3 / plant, "pybullet_s_per_cycle": pybullet,
            "pybullet_real_time_factor": 1e-3 / pybullet,
            "runs_wall_s": [float(np.sum(r["wall_s"])) for r in runs],
            "target_met": simulated / wall >= TARGET_REAL_TIME}


def _worktree(rev: str, folder: Path) -> Path:
    path = folder / "baseline"
    done = subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(path), rev],
                          capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise SystemExit(f"bench_closed_loop: --baseline {rev}: {done.stderr.strip()}")
    return path


def _print(result: dict[str, Any]) -> None:
    trees = list(result["trees"])
    print(f"carry task, closed loop at 1 kHz, {result['seconds']:g} s simulated from the start; "
          f"fastest of {result['repeats']} per block of {BLOCK_CYCLES} cycles")
    head = "".join(f" {t[:21]:>21}" for t in trees)
    print(f"{'':36}{head}")
    print(f"{'':36}" + "".join(f" {'us/cycle':>10} {'x real':>10}" for _ in trees))
    for code in CODES:
        rows = [result["trees"][t][code] for t in trees]
        print(f"{'closed loop, ' + code:36}" + "".join(
            f" {1e6 * r['s_per_cycle']:10.0f} {r['real_time_factor']:10.2f}" for r in rows))
        print(f"{'  CPU time':36}" + "".join(
            f" {1e6 * r['cpu_s'] / (r['simulated_s'] * 1e3):10.0f} "
            f"{r['cpu_real_time_factor']:10.2f}" for r in rows))
    for key, label in (("plant", "plant alone (world.step), CPU"),
                       ("pybullet", "PyBullet stepSimulation alone, CPU")):
        rows = [result["trees"][t]["reference"] for t in trees]
        print(f"{label:36}" + "".join(
            f" {1e6 * r[key + '_s_per_cycle']:10.0f} {r[key + '_real_time_factor']:10.2f}"
            for r in rows))
    for code, ratio in result.get("new_over_old", {}).items():
        print(f"new / old, {code}: {ratio:.2f}x (real-time factor, wall)")
    best = result["best_real_time_factor"]
    print(f"best {best:.2f}x real time against the {TARGET_REAL_TIME:g}x target "
          f"({'met' if best >= TARGET_REAL_TIME else 'not met'})")


def main() -> None:
    """Run the benchmark and print the table (or ``--json``)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=20.0, help="simulated time [s]")
    parser.add_argument("--repeats", type=int, default=3, help="runs per variant")
    parser.add_argument("--baseline", metavar="REV", help="also time this git revision")
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--worker", choices=CODES, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    if args.worker:
        print(json.dumps(worker(args.worker, args.seconds)))
        return
    with tempfile.TemporaryDirectory(prefix="bench_closed_loop_") as tmp:
        trees = {"working tree": ROOT}
        if args.baseline:
            trees = {f"baseline {args.baseline}": _worktree(args.baseline, Path(tmp)), **trees}
        try:
            runs: dict[str, dict[str, list]] = {t: {c: [] for c in CODES} for t in trees}
            for _ in range(args.repeats):
                for code in CODES:
                    for name, tree in trees.items():
                        runs[name][code].append(_spawn(tree, code, args.seconds))
        finally:
            if args.baseline:
                subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force",
                                str(trees[f"baseline {args.baseline}"])], check=False,
                               capture_output=True)
    summary = {t: {c: _summary(r) for c, r in by_code.items()} for t, by_code in runs.items()}
    result: dict[str, Any] = {"seconds": args.seconds, "repeats": args.repeats,
                              "trees": summary, "target_real_time_factor": TARGET_REAL_TIME}
    new = summary["working tree"]
    result["best_real_time_factor"] = max(r["real_time_factor"] for r in new.values())
    result["target_met"] = result["best_real_time_factor"] >= TARGET_REAL_TIME
    result["generated_c_over_reference"] = (new["generated-c"]["real_time_factor"]
                                            / new["reference"]["real_time_factor"])
    if args.baseline:
        old = summary[f"baseline {args.baseline}"]
        result["new_over_old"] = {c: new[c]["real_time_factor"] / old[c]["real_time_factor"]
                                  for c in CODES}
    if args.json:
        print(json.dumps(result, indent=2))
        return
    _print(result)


if __name__ == "__main__":
    main()
