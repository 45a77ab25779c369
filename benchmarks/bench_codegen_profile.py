"""The generated C profile planner against ruckig and trajgen's Python planner, in one run.

Run: ``.venv/bin/python benchmarks/bench_codegen_profile.py [--json] [--problems N]``.

The problems: N one-axis rest-to-rest moves (a seeded draw of PUMA-scale lengths and limits,
every case A-D of SPEC eq. 4 among them), each planned by

- the generated C (``codegen.profile_planner``, built with ``codegen.build.C_FLAGS``): per
  planning inside a C loop that one cffi call runs over all N problems (the call overhead
  spread over N), and per cffi call from a Python loop (each call pays cffi's overhead, as
  every ruckig call pays pybind11's);
- ruckig's ``calculate`` from a Python loop (the pip wheel ships only the Python binding, so
  ruckig cannot be called from a C loop here), each problem a fresh input;
- trajgen's Python ``plan_profile`` from the same Python loop;
- an empty cffi call from the same loop: the floor under the cffi per-call figure;
- ruckig's ``validate_input`` on the same inputs from the same loop: the floor under ruckig's
  (the loop, the pybind11 call and the input check that ``calculate`` runs too), so that
  ``calculate`` less it estimates ruckig's own planning.

What "the same problem" means: the same length and the same v_max and a_max, from rest to
rest. The s-domain planner bounds u = da/ds <= u_max (SPEC eq. 2) and plans w(s) = v(s)^2;
ruckig bounds the jerk da/dt <= j_max in time, with j_max = u_max v_max (the mapping of
``benchmarks/bench_profile.py``: jerk = u v, ``trajgen.derivation.jerk_identity``, so the
two bounds agree at full speed). The two problems have different solutions (the s-domain
rest-to-rest duration is infinite, which is the paper's point: the planner's output is
indexed by s, not t), so the ratio compares the cost of planning a profile for the same move
under comparable limits, not two answers to one question. The start-speed variant (w0 > 0,
what the experiment runner times, with a finite duration) is timed as well.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from codegen import profile_planner as pp  # noqa: E402
from trajgen.profile import plan_profile  # noqa: E402
from trajgen.regularisation import StartSpeed  # noqa: E402

START_SPEED_FRACTION = 0.01
"""w0 = (0.01 v_max)^2 for the start-speed variant."""

# A C loop over the problems: one cffi call plans each problem `repeats` times; the sum of
# w_peak keeps the compiler from dropping the work. ep_plan_profile is in another object file
# (compiled with the strict flags, no LTO), so every planning is a real call.
LOOP_SOURCE = """
static double ep_bench_loop(const double *problems, int n, int repeats, double w0_fraction,
                            ep_profile *out)
{
    double sum = 0.0;
    int i, k;
    for (k = 0; k < repeats; ++k) {
        for (i = 0; i < n; ++i) {
            const double *p = problems + 4 * i;
            double w0 = w0_fraction * p[1] * p[1];
            if (ep_plan_profile(p[0], p[1], p[2], p[3], 0.0, w0, out) == EP_PROFILE_OK) {
                sum += out->w_peak;
            }
        }
    }
    return sum;
}

static int ep_bench_noop(double a, double b, double c, double d, double e, double f,
                         ep_profile *out)
{
    (void)a; (void)b; (void)c; (void)d; (void)e; (void)f; (void)out;
    return 0;
}
"""
LOOP_CDEF = """
double ep_bench_loop(const double *problems, int n, int repeats, double w0_fraction,
                     ep_profile *out);
int ep_bench_noop(double a, double b, double c, double d, double e, double f, ep_profile *out);
"""


def draw_problems(n: int, seed: int = 0) -> np.ndarray:
    """N problems (L [m], v_max [m/s], a_max [m/s^2], u_max [1/s^2]), log-uniform draws.

    Parameters
    ----------
    n : int
        How many.
    seed : int
        The generator's seed.

    Returns
    -------
    np.ndarray, shape (n, 4)
        One problem per row.
    """
    rng = np.random.default_rng(seed)
    lo = np.log10([0.01, 0.1, 0.5, 1.0])
    hi = np.log10([2.0, 2.0, 10.0, 100.0])
    return np.ascontiguousarray(10.0 ** rng.uniform(lo, hi, size=(n, 4)))


def best_of(fn, repeat: int = 15) -> float:
    """The smallest wall time of ``repeat`` runs of ``fn()`` [s]."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def ruckig_inputs(problems: np.ndarray) -> list:
    """One ruckig input per problem: rest to rest over L, j_max = u_max v_max."""
    from ruckig import InputParameter

    inputs = []
    for length, v_max, a_max, u_max in problems.tolist():
        inp = InputParameter(1)
        inp.current_position, inp.current_velocity = [0.0], [0.0]
        inp.current_acceleration = [0.0]
        inp.target_position, inp.target_velocity, inp.target_acceleration = [length], [0.0], [0.0]
        inp.max_velocity, inp.max_acceleration = [v_max], [a_max]
        inp.max_jerk = [u_max * v_max]
        inputs.append(inp)
    return inputs


BENCH_PROFILE_PROBLEM = (0.8, 0.5, 1.0, 20.0)
"""``benchmarks/bench_profile.py``'s move (case A), there alternated with a 0.1 % longer one."""


def bench_profile_problems(n: int) -> np.ndarray:
    """``bench_profile.py``'s problem and its 0.1 % longer twin, alternating, n rows.

    Parameters
    ----------
    n : int
        How many rows.

    Returns
    -------
    np.ndarray, shape (n, 4)
        (L [m], v_max [m/s], a_max [m/s^2], u_max [1/s^2]) per row.
    """
    length, v_max, a_max, u_max = BENCH_PROFILE_PROBLEM
    pair = [[length, v_max, a_max, u_max], [length * 1.001, v_max, a_max, u_max]]
    return np.ascontiguousarray(np.array(pair * (n // 2 + 1))[:n])


def _time_set(planner: pp.CPlanner, problems: np.ndarray, loop_repeats: int
              ) -> tuple[dict[str, float], int]:
    """Seconds per plan of every row of the table on one set of problems."""
    from ruckig import Result, Ruckig, Trajectory

    ffi, lib = planner.ffi, planner.lib
    n = len(problems)
    rows = problems.tolist()
    out = ffi.new("ep_profile *")
    flat = ffi.from_buffer("double[]", problems)
    plan, noop = lib.ep_plan_profile, lib.ep_bench_noop

    def loop(w0_fraction: float) -> float:
        return best_of(lambda: lib.ep_bench_loop(flat, n, loop_repeats, w0_fraction, out)) \
            / (n * loop_repeats)

    def cffi_calls() -> None:
        for length, v_max, a_max, u_max in rows:
            plan(length, v_max, a_max, u_max, 0.0, 0.0, out)

    def empty_calls() -> None:
        for length, v_max, a_max, u_max in rows:
            noop(length, v_max, a_max, u_max, 0.0, 0.0, out)

    otg, trajectory = Ruckig(1), Trajectory(1)
    inputs = ruckig_inputs(problems)
    calculate = otg.calculate
    working = sum(calculate(inp, trajectory) == Result.Working for inp in inputs)

    def ruckig_calls() -> None:
        for inp in inputs:
            calculate(inp, trajectory)

    validate = otg.validate_input

    def ruckig_floor() -> None:
        for inp in inputs:
            validate(inp, False, False)

    def trajgen_calls() -> None:
        for length, v_max, a_max, u_max in rows:
            plan_profile(length, v_max, a_max, u_max)

    seconds = {
        "generated C, C loop (rest to rest)": loop(0.0),
        "generated C, C loop (start speed w0)": loop(START_SPEED_FRACTION ** 2),
        "generated C, one cffi call each": best_of(cffi_calls) / n,
        "empty cffi call (the floor)": best_of(empty_calls) / n,
        "ruckig calculate (j = u v)": best_of(ruckig_calls) / n,
        "ruckig validate_input (its floor)": best_of(ruckig_floor) / n,
        "trajgen plan_profile (Python)": best_of(trajgen_calls, 3) / n,
    }
    return seconds, working


def _ratios(seconds: dict[str, float]) -> dict[str, float]:
    ruckig = seconds["ruckig calculate (j = u v)"]
    loop = seconds["generated C, C loop (rest to rest)"]
    return {
        "generated C in a C loop / ruckig": loop / ruckig,
        "generated C per cffi call / ruckig": seconds["generated C, one cffi call each"] / ruckig,
        # ruckig's figure includes a Python loop step and a pybind11 call. validate_input
        # through the same binding, on the same inputs, costs the loop, the call and the
        # input check that calculate also runs: the difference estimates ruckig's planning
        # alone, generously to ruckig (its input check is left out).
        "generated C in a C loop / (ruckig - its floor)":
            loop / max(ruckig - seconds["ruckig validate_input (its floor)"], 1e-12),
        "trajgen Python / ruckig": seconds["trajgen plan_profile (Python)"] / ruckig,
    }


def _check(planner: pp.CPlanner, problems: np.ndarray) -> tuple[float, dict[str, int]]:
    """The planner timed is the one checked: the C against trajgen on every problem."""
    worst, cases = 0.0, dict.fromkeys(pp.CASES, 0)
    for length, v_max, a_max, u_max in problems.tolist():
        for w0 in (0.0, (START_SPEED_FRACTION * v_max) ** 2):
            code, record = planner.plan(length, v_max, a_max, u_max, 0.0, w0)
            reg = StartSpeed(w0) if w0 > 0.0 else None
            ref = plan_profile(length, v_max, a_max, u_max, regularisation=reg)
            if code != 0 or record["case"] != str(ref.case):
                return math.inf, cases
            worst = max(worst, *(abs(x - y) / length for x, y in
                                 zip(record["arc_starts"], ref.arc_starts, strict=True)))
            if w0 > 0.0:
                worst = max(worst, abs(record["duration_s"] - ref.duration_s) / ref.duration_s)
            else:
                cases[record["case"]] += 1
    return worst, cases


def measure(n_problems: int, loop_repeats: int) -> dict:
    """Every timing of the module docstring, in this process, on both sets of problems.

    Parameters
    ----------
    n_problems : int
        How many problems per set.
    loop_repeats : int
        How many times the C loop plans each problem per timing.

    Returns
    -------
    dict
        Per set (``mixed``, ``bench_profile``): ``seconds_per_plan``, ``ratios``; and
        ``cases`` and ``checks`` of the mixed set.
    """
    sets = {"mixed": draw_problems(n_problems),
            "bench_profile": bench_profile_problems(n_problems)}
    with tempfile.TemporaryDirectory() as folder:
        planner = pp.build_c_planner(pp.print_c(pp.planner_model()), Path(folder),
                                     extra_source=LOOP_SOURCE, extra_cdef=LOOP_CDEF)
        report: dict = {}
        working = {}
        for name, problems in sets.items():
            seconds, working[name] = _time_set(planner, problems, loop_repeats)
            report[name] = {"seconds_per_plan": seconds, "ratios": _ratios(seconds)}
        worst, cases = _check(planner, sets["mixed"])
    ratio = report["mixed"]["ratios"]["generated C in a C loop / ruckig"]
    report["cases"] = cases
    report["checks"] = {"c_against_trajgen_max_relative": worst,
                        "ruckig_working": f"{working['mixed']}/{n_problems}",
                        "c_faster_than_ruckig": ratio < 1.0}
    return report


def cpu_model() -> str:
    """The processor's name (``/proc/cpuinfo`` where there is one).

    Returns
    -------
    str
        The name.
    """
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def main() -> None:
    """Print the table (or ``--json``)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print the results as JSON")
    parser.add_argument("--problems", type=int, default=1000, help="how many problems")
    parser.add_argument("--repeats", type=int, default=50,
                        help="how many times the C loop plans each problem per timing")
    args = parser.parse_args()
    report = measure(args.problems, args.repeats)
    machine = f"{cpu_model()}, {os.cpu_count()} CPUs, Python {platform.python_version()}"
    report["machine"] = machine
    report["problems"] = args.problems
    if args.json:
        print(json.dumps(report, indent=2))
        return
    print(f"generated C profile planner against ruckig ({machine})")
    cases = ", ".join(f"{k} {v}" for k, v in report["cases"].items())
    print(f"mixed: {args.problems} one-axis rest-to-rest problems (cases: {cases}); "
          f"bench_profile: L = {BENCH_PROFILE_PROBLEM[0]} m and 1.001 L alternating; "
          "ruckig j_max = u_max v_max")
    mixed, single = report["mixed"], report["bench_profile"]
    print(f"{'per plan':<42} {'mixed':>10} {'bench_profile':>14}")
    for name, sec in mixed["seconds_per_plan"].items():
        other = single["seconds_per_plan"][name]
        print(f"{name:<42} {sec * 1e9:7.1f} ns {other * 1e9:11.1f} ns")
    print("\nratios (measured in this run)")
    for name, value in mixed["ratios"].items():
        print(f"  {name:<48} {value:6.3f}x {single['ratios'][name]:11.3f}x")
    checks = report["checks"]
    print(f"\nchecks: C against trajgen, max relative deviation "
          f"{checks['c_against_trajgen_max_relative']:.2g} (arc starts / L, durations); "
          f"ruckig Working on {checks['ruckig_working']} problems")
    if not math.isfinite(checks["c_against_trajgen_max_relative"]):
        raise SystemExit("the generated planner disagrees with trajgen")


if __name__ == "__main__":
    main()
