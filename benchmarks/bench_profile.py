"""trajgen's closed-form planner against CasADi and Ruckig, in one run.

Run: ``.venv/bin/python benchmarks/bench_profile.py [--json] [--points N]``.

Times (best of several repeats, in this process): planning one profile (each
regularisation, and the jerk-limited bound), one scalar evaluation (the controller's path),
evaluating N = 10^6 points in one vectorised call, t(s) and s(t) on the same points, one
CasADi/ipopt solve of the regularised problem (N = 200 intervals), and Ruckig's
``calculate`` for comparable limits j_max = u_max v_max. Targets (issue 3): planning under
5 us and evaluation above 10^7 points/s, in Python.
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import platform
import sys
import timeit
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from trajgen.jerk import plan_jerk_limited  # noqa: E402
from trajgen.ocp import solve_ocp  # noqa: E402
from trajgen.profile import evaluate, plan_profile, s_at_time, state_at, time_at  # noqa: E402
from trajgen.regularisation import StartSpeed, Truncation, VelocityBias  # noqa: E402

LENGTH, V_MAX, A_MAX, U_MAX = 0.8, 0.5, 1.0, 20.0   # a PUMA-scale Cartesian move, case A
PLAN_TARGET_S = 5e-6
EVAL_TARGET_PER_S = 1e7


def best(fn, number: int, repeat: int = 7) -> float:
    """Seconds per call, best of ``repeat`` runs of ``number`` calls."""
    return min(timeit.repeat(fn, number=number, repeat=repeat)) / number


def ruckig_calculate():
    from ruckig import InputParameter, Result, Ruckig, Trajectory

    def make(target: float) -> InputParameter:
        inp = InputParameter(1)
        inp.current_position, inp.current_velocity = [0.0], [0.0]
        inp.current_acceleration = [0.0]
        inp.target_position, inp.target_velocity, inp.target_acceleration = [target], [0.0], [0.0]
        inp.max_velocity, inp.max_acceleration = [V_MAX], [A_MAX]
        inp.max_jerk = [U_MAX * V_MAX]          # comparable limits: j_max = u_max v_max
        return inp

    otg, trajectory = Ruckig(1), Trajectory(1)
    assert otg.calculate(make(LENGTH), trajectory) == Result.Working
    duration = trajectory.duration
    # Alternate between two targets so that nothing can be reused between calls.
    inputs = itertools.cycle([make(LENGTH), make(LENGTH * 1.001)])

    def run():
        otg.calculate(next(inputs), trajectory)

    return run, duration


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print the results as JSON")
    parser.add_argument("--points", type=int, default=1_000_000)
    args = parser.parse_args()

    rows = []   # (name, seconds per call, per-unit note)
    regs = {"none": None, "w0": StartSpeed(1e-4), "delta": Truncation(1e-4),
            "bias": VelocityBias(1e-2)}
    for name, reg in regs.items():
        rows.append((f"plan_profile ({name})",
                     best(lambda reg=reg: plan_profile(LENGTH, V_MAX, A_MAX, U_MAX,
                                                       regularisation=reg), 20000), 1))
    rows.append(("plan_jerk_limited",
                 best(lambda: plan_jerk_limited(LENGTH, V_MAX, A_MAX, U_MAX * V_MAX), 20000), 1))
    profile = plan_profile(LENGTH, V_MAX, A_MAX, U_MAX, regularisation=StartSpeed(1e-4))
    rows.append(("state_at (one s)", best(lambda: state_at(profile, 0.3137), 100000), 1))
    rng = np.random.default_rng(0)
    s_random = rng.uniform(0.0, LENGTH, args.points)
    s_sorted = np.sort(s_random)
    rows.append((f"evaluate ({args.points:g} sorted s)",
                 best(lambda: evaluate(profile, s_sorted), 3, 5), args.points))
    rows.append((f"evaluate ({args.points:g} random s)",
                 best(lambda: evaluate(profile, s_random), 3, 5), args.points))
    rows.append((f"time_at ({args.points:g} s)", best(lambda: time_at(profile, s_sorted), 2, 3),
                 args.points))
    t_sorted = time_at(profile, s_sorted)
    rows.append((f"s_at_time ({args.points:g} t)",
                 best(lambda: s_at_time(profile, t_sorted), 2, 3), args.points))
    ocp = solve_ocp(LENGTH, V_MAX, A_MAX, U_MAX, regularisation=StartSpeed(1e-4),
                    n_intervals=200)
    rows.append(("CasADi/ipopt solve (N = 200)",
                 best(lambda: solve_ocp(LENGTH, V_MAX, A_MAX, U_MAX,
                                        regularisation=StartSpeed(1e-4), n_intervals=200),
                      1, 3), 1))
    calculate, ruckig_duration = ruckig_calculate()
    rows.append(("ruckig calculate (j = u v)", best(calculate, 20000), 1))

    times = {name: sec for name, sec, _ in rows}
    plan = times["plan_profile (w0)"]
    evaluation_rate = args.points / times[f"evaluate ({args.points:g} sorted s)"]
    ratios = {
        "CasADi solve / plan_profile": times["CasADi/ipopt solve (N = 200)"] / plan,
        "ruckig calculate / plan_profile": times["ruckig calculate (j = u v)"] / plan,
        "ruckig calculate / plan_jerk_limited": times["ruckig calculate (j = u v)"]
        / times["plan_jerk_limited"],
    }
    slowest_plan = max(times[f"plan_profile ({k})"] for k in regs)
    # Each target with its threshold, the measured figure and whether it is met.
    targets = {
        "planning under 5 us": {"threshold": PLAN_TARGET_S, "measured": slowest_plan,
                                "unit": "s per plan", "met": slowest_plan < PLAN_TARGET_S},
        "evaluation over 1e7 points/s": {"threshold": EVAL_TARGET_PER_S,
                                         "measured": evaluation_rate, "unit": "points/s",
                                         "met": evaluation_rate > EVAL_TARGET_PER_S},
    }
    machine = f"{platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, " \
              f"Python {platform.python_version()}, numpy {np.__version__}"
    jerk = plan_jerk_limited(LENGTH, V_MAX, A_MAX, U_MAX * V_MAX)
    checks = {"ocp_max_switch_deviation_m": ocp.max_switch_deviation,
              "jerk_duration_s": jerk.duration_s, "ruckig_duration_s": ruckig_duration}
    if args.json:
        print(json.dumps({"machine": machine, "seconds_per_call": times, "ratios": ratios,
                          "targets_met": targets, "evaluation_points_per_s": evaluation_rate,
                          "checks": checks}, indent=2))
        return
    print(f"trajgen profile benchmark ({machine})")
    print(f"limits: L = {LENGTH} m, v_max = {V_MAX} m/s, a_max = {A_MAX} m/s^2, "
          f"u_max = {U_MAX} 1/s^2 (case {profile.case}); ruckig j_max = {U_MAX * V_MAX} m/s^3")
    print(f"{'what':<34} {'per call':>12} {'per point':>12} {'points/s':>12}")
    for name, sec, n in rows:
        per_point = f"{sec / n * 1e9:9.2f} ns" if n > 1 else ""
        rate = f"{n / sec:12.3g}" if n > 1 else ""
        unit = f"{sec * 1e6:9.3f} us" if sec < 1e-2 else f"{sec * 1e3:9.2f} ms"
        print(f"{name:<34} {unit:>12} {per_point:>12} {rate:>12}")
    print("\nratios")
    for name, value in ratios.items():
        print(f"  {name:<40} {value:12.4g}x")
    print("\ntargets")
    for name, target in targets.items():
        print(f"  {name:<40} {'met' if target['met'] else 'NOT met'} "
              f"(measured {target['measured']:.4g} {target['unit']})")
    print(f"\nchecks: CasADi switch deviation {ocp.max_switch_deviation:.3g} m "
          f"(grid step {LENGTH / 200:.3g} m); jerk-limited duration {jerk.duration_s:.12g} s, "
          f"ruckig {ruckig_duration:.12g} s")


if __name__ == "__main__":
    main()
