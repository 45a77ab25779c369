"""Real-time factor of the whole closed loop of the carry task (issue 9 §6: at least 10x).

Run: ``.venv/bin/python benchmarks/bench_closed_loop.py [--seconds S] [--json]``.

One run of the built-in carry task (both arms, the supervisor, the event-based controller
with its computed torque on the PUMA model, the PyBullet plant at 1 kHz), from the start for
S simulated seconds (default 20: the first fetch, the grasp and most of the handover move),
once with the reference controller (Python over numpy) and once with the generated C
controller in the loop (``--controller generated-c``: the same runner, supervisor and
common reference, the law's six calls answered by the printed C through cffi). The plant is
timed in the same process with the torques held (a lower bound on any controller's cost), so
the table shows what the controller adds; the ratio is simulated time over wall time. The
process is pinned to one core where the OS allows it.
"""

from __future__ import annotations

import argparse
import json
import os
import time

from eventplan.experiment.runner import CodeKind, RunConfig, _Run
from eventplan.task import load_task

TARGET_REAL_TIME = 10.0


def _closed_loop(seconds: float, code: CodeKind = CodeKind.REFERENCE
                 ) -> tuple[float, float, dict[str, float]]:
    run = _Run(load_task("carry"), RunConfig(workpieces=3, code=code), None)
    try:
        cycle = plant = 0.0
        wall = time.perf_counter()
        while run.world.t_s < seconds and run.status is None:
            run.cycle()
        cycle = time.perf_counter() - wall
        # the plant alone: the same world, the last torques held (no controller work)
        taus = [run.models[i].gravload(run.states[i].q_rad) for i in range(2)]
        n = 2000
        wall = time.perf_counter()
        for _ in range(n):
            run.world.step(taus)
        plant = (time.perf_counter() - wall) / n
        return run.world.t_s - n * run.dt, cycle, {"plant_s_per_cycle": plant}
    finally:
        run.world.close()


def main() -> None:
    """Run the benchmark and print the table (or ``--json``)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=20.0)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    rows = {}
    for code in (CodeKind.REFERENCE, CodeKind.GENERATED_C):
        sim_s, wall_s, parts = _closed_loop(args.seconds, code)
        per_cycle = wall_s / (sim_s / 1e-3)
        factor = sim_s / wall_s
        rows[str(code)] = {
            "simulated_s": sim_s, "wall_s": wall_s, "real_time_factor": factor,
            "s_per_cycle": per_cycle, "plant_s_per_cycle": parts["plant_s_per_cycle"],
            "controller_s_per_cycle": per_cycle - parts["plant_s_per_cycle"],
            "target_met": factor >= TARGET_REAL_TIME}
    best = max(r["real_time_factor"] for r in rows.values())
    result = {"rows": rows, "target_real_time_factor": TARGET_REAL_TIME,
              "target_met": best >= TARGET_REAL_TIME,
              "generated_c_over_reference": rows["generated-c"]["real_time_factor"]
              / rows["reference"]["real_time_factor"]}
    if args.json:
        print(json.dumps(result, indent=2))
        return
    print(f"{'loop':44} {'us/cycle':>9} {'x real time':>11}")
    for code, r in rows.items():
        print(f"{'closed loop, ' + code + ' controller':44} {1e6 * r['s_per_cycle']:9.0f} "
              f"{r['real_time_factor']:11.2f}")
        print(f"{'  plant alone (torques held)':44} {1e6 * r['plant_s_per_cycle']:9.0f} "
              f"{1e-3 / r['plant_s_per_cycle']:11.2f}")
        print(f"{'  controller, supervisor, runner':44} "
              f"{1e6 * r['controller_s_per_cycle']:9.0f}")
    print(f"generated-c / reference: {result['generated_c_over_reference']:.2f}x; best "
          f"{best:.2f}x real time against the {TARGET_REAL_TIME:g}x target "
          f"({'met' if result['target_met'] else 'not met'})")


if __name__ == "__main__":
    main()
