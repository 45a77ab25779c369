"""The main job on the built-in carry task (``eventplan demo``), step by step.

Each step computes one section of the report's data (JSON-ready dicts; the verdicts are
drawn from them by :mod:`eventplan.report.summary`):

1. :func:`net_section`: the three carry nets of SPEC §3 verified by petrikit, with the
   reachability graphs of the two bounded ones;
2. :func:`profile_section`: per path motion of the nominal cycle, the closed-form profile
   (``trajgen.profile``) against the sympy derivation (``trajgen.derivation``) and the CasADi
   solve (``trajgen.ocp``);
3. :func:`certificate_section`: per motion, the gains' certificate
   (``eventplan.task.certify``), and the sampled stable (k_p, k_v) region;
4. :func:`codegen_section`: the controller printed in C and Python
   (``eventplan.generated.files``) and passed through ``verify-code``
   (``eventplan.generated.gate``);
5. the closed-loop runs of :data:`DEMO_RUNS` (:func:`run_section`).

:func:`run_main_job` runs steps 4 and 5 in worker processes (each run owns its PyBullet
world; the gate is the longest single task, so it starts first), and steps 1–3 in this
process while they run.
"""

from __future__ import annotations

import math
import multiprocessing
import os
import time
from collections.abc import Callable, Sequence
from concurrent.futures import Future, ProcessPoolExecutor, wait
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np

from eventplan.experiment.runner import (
    CodeKind,
    ControllerKind,
    RunConfig,
    RunResult,
    run_task,
)
from eventplan.experiment.scenarios import SCENARIOS
from eventplan.report.summary import format_value
from eventplan.task import load_task
from trajgen.serialise import json_number

__all__ = ["DEMO_RUNS", "NET_EXPECTED", "NET_QUERIES", "REGION_GRID", "SERIES_EVERY", "DemoRun",
           "certificate_section", "codegen_section", "comparison_table", "net_section",
           "profile_section", "run_all", "run_main_job", "run_section"]

#: What SPEC §3 says each carry net must show, as (report key, expected value).
NET_EXPECTED: dict[str, tuple[tuple[str, object], ...]] = {
    "carry-printed": (("bounded", True), ("deadlock", True), ("live", False)),
    "carry-no-feedback": (("bounded", False), ("unbounded_places", ["P1"])),
    "carry-feedback": (("bounded", True), ("safe", True), ("deadlock", False),
                       ("live", True), ("reversible", True)),
}
#: The queries asked of each carry net, each to hold (the feedback place keeps P0 + P1 = 1).
NET_QUERIES: dict[str, tuple[str, ...]] = {
    "carry-feedback": ("AG P0 + P1 = 1", "EF P4 >= 1 and P8 >= 1")}
#: States explored at most per net (the no-feedback net is unbounded: a partial graph).
NET_MAX_STATES = 10**5
#: Points per axis of the sampled stable-region grid.
REGION_GRID = 61
#: The report keeps every this many samples of a run's 100 Hz trace (20 Hz); the force keeps
#: the largest magnitude of each window, so impacts stay visible.
SERIES_EVERY = 5


@dataclass(frozen=True)
class DemoRun:
    """One closed-loop run of the main job.

    Attributes
    ----------
    scenario : str
        A name of :data:`~eventplan.experiment.scenarios.SCENARIOS`.
    controller : ControllerKind
        The law.
    workpieces : int
        How many workpieces appear.
    code : CodeKind
        Which code computes the law.
    """

    scenario: str
    controller: ControllerKind
    workpieces: int
    code: CodeKind = CodeKind.REFERENCE

    @property
    def law(self) -> str:
        """``event-based``, ``time-based`` or ``generated C`` (event-based, generated code)."""
        if self.code is CodeKind.GENERATED_C:
            return "generated C"
        if self.code is CodeKind.GENERATED_PYTHON:
            return "generated Python"
        return f"{self.controller}-based"

    @property
    def label(self) -> str:
        """``scenario / law``."""
        return f"{self.scenario} / {self.law}"


def _three_laws(scenario: str, workpieces: int) -> tuple[DemoRun, ...]:
    return (DemoRun(scenario, ControllerKind.EVENT, workpieces),
            DemoRun(scenario, ControllerKind.TIME, workpieces),
            DemoRun(scenario, ControllerKind.EVENT, workpieces, CodeKind.GENERATED_C))


# Workpieces: two for block-free (its block comes in the second fetch, t1@2, and the second
# fetch runs while arm 2 delivers the first workpiece); one for nominal and block-sync (the
# block is in the first t3). One workpiece already has both arms moving at once (arm 1
# returns, t6, while arm 2 delivers, t5), and a cycle, so nominal's second and third (the
# README's 3) would add 40 s of simulation per law and no figure the others lack: a run
# costs about 1 CPU second per simulated second.
DEMO_RUNS: tuple[DemoRun, ...] = (
    *_three_laws("nominal", 1), *_three_laws("block-free", 2), *_three_laws("block-sync", 1))


# ------------------------------------------------------------------------------ 1. the nets

def _graph_data(net: Any) -> dict[str, Any]:
    """The reachability graph as nodes (marked places) and edges (source, target, id)."""
    from petrikit.analysis.graph_export import to_networkx
    from petrikit.analysis.reachability import ExplorationLimits, explore

    graph = to_networkx(explore(net, ExplorationLimits(max_states=NET_MAX_STATES)))
    return {"status": graph.graph["status"],
            "nodes": [graph.nodes[i]["label"] for i in sorted(graph.nodes)],
            "edges": [[int(a), int(b), d["transition"]] for a, b, d in graph.edges(data=True)],
            "deadlocks": [int(i) for i in sorted(graph.nodes) if graph.out_degree(i) == 0]}


def net_section() -> dict[str, Any]:
    """Step 1: every carry net verified, and the graphs of the bounded ones.

    Returns
    -------
    dict
        ``reports`` (net name → ``petrikit.verify`` report dict, with the queries of
        :data:`NET_QUERIES`), ``expected`` (:data:`NET_EXPECTED`) and ``graphs`` (net name
        → nodes, edges, deadlock states).
    """
    from petrikit.analysis.reachability import ExplorationLimits
    from petrikit.models import CARRY_MODELS
    from petrikit.verify import verify_net

    reports, graphs = {}, {}
    for name, make in CARRY_MODELS.items():
        net = make()
        report = verify_net(net, NET_QUERIES.get(name, ()),
                            ExplorationLimits(max_states=NET_MAX_STATES))
        reports[name] = report.to_dict()
        if reports[name]["bounded"]:
            graphs[name] = _graph_data(net)
    return {"reports": reports, "graphs": graphs,
            "expected": {net: [list(e) for e in expected]
                         for net, expected in NET_EXPECTED.items()}}


# --------------------------------------------------------------------------- 2. the profiles

@dataclass(frozen=True)
class _Motion:
    transition: str
    arm: str
    start_pose: str
    goal_pose: str
    length_m: float


def _motions(task: Any) -> list[_Motion]:
    """The nominal cycle's path motions with their lengths (the certificates' lengths)."""
    from eventplan.task.certify import certify

    return [_Motion(c.motion.transition, c.motion.arm, c.motion.start_pose,
                    c.motion.goal_pose, c.length_m) for c in certify(task)]


@cache
def _derivation_functions(case: str) -> tuple[Callable[..., Any], ...]:
    """The derivation's r, h, c, peaks and validity of a case, as numeric functions."""
    import sympy as sp

    from trajgen import derivation as dv

    symbols = (dv.L, dv.w_max, dv.a_max, dv.u_max, dv.w0)
    arcs = dv.case_arc_lengths(case)
    return (sp.lambdify(symbols, [arcs[dv.r], arcs[dv.h], arcs[dv.c]]),
            sp.lambdify(symbols, list(dv.peaks(case))),
            sp.lambdify(symbols, dv.case_validity(case)))


def _symbolic_check(length: float, v_max: float, a_max: float, u_max: float,
                    profile: Any) -> dict[str, Any]:
    """The derivation's r, h, c and peaks at these numbers against the planner's."""
    from trajgen import derivation as dv

    case = str(profile.case)
    arcs, peaks, validity = _derivation_functions(case)
    args = (length, v_max * v_max, a_max, u_max, 0.0)
    symbolic = [float(x) for x in arcs(*args)]
    a_peak, w_peak = (float(x) for x in peaks(*args))
    closed = [profile.arc_lengths[0], profile.arc_lengths[1], profile.arc_lengths[3]]
    differences = [abs(x - y) / length for x, y in zip(symbolic, closed, strict=True)]
    differences += [abs(a_peak - profile.a_peak) / a_max, abs(w_peak - profile.w_peak)
                    / (v_max * v_max)]
    residuals = dv.terminal_residuals(case)
    return {"case": case, "arc_lengths_symbolic": symbolic, "arc_lengths_closed_form": closed,
            "peaks_symbolic": [a_peak, w_peak],
            "peaks_closed_form": [profile.a_peak, profile.w_peak],
            "max_relative_difference": max(differences),
            "validity_min": min(float(x) for x in validity(*args))
            / max(length, v_max * v_max, a_max),
            "terminal_residuals": [str(x) for x in residuals],
            "terminal_residuals_zero": all(x == 0 for x in residuals)}


def _profile_record(motion: _Motion, limits: Any) -> dict[str, Any]:
    from trajgen.ocp import CHECK_EPS_FRACTION, CHECK_INTERVALS, CostEpsilon, solve_ocp
    from trajgen.profile import evaluate, plan_profile

    v_max, a_max, u_max = limits.v_max, limits.a_max, limits.u_max
    profile = plan_profile(motion.length_m, v_max, a_max, u_max)
    ocp = solve_ocp(motion.length_m, v_max, a_max, u_max, n_intervals=CHECK_INTERVALS,
                    regularisation=CostEpsilon(CHECK_EPS_FRACTION * v_max**2))
    exact = evaluate(profile, ocp.s)
    return {"transition": motion.transition, "arm": motion.arm, "from": motion.start_pose,
            "to": motion.goal_pose, "length_m": motion.length_m, "v_max": v_max,
            "a_max": a_max, "u_max": u_max, "case": str(profile.case),
            "switch_points": list(profile.switch_points),
            "symbolic": _symbolic_check(motion.length_m, v_max, a_max, u_max, profile),
            "casadi": {**ocp.to_dict(), "solve_time_s": ocp.solve_time_s},
            "samples": {"s": ocp.s.tolist(), "v_closed_form": np.sqrt(exact.w).tolist(),
                        "v_casadi": np.sqrt(np.maximum(ocp.w, 0.0)).tolist()}}


def profile_section(task: Any) -> list[dict[str, Any]]:
    """Step 2: per path motion, the closed form against the derivation and CasADi.

    Parameters
    ----------
    task : TaskModel

    Returns
    -------
    list of dict
        Per motion: its event, arm, poses, length [m] and limits, the case and switching
        points, ``symbolic`` (the derivation's arc lengths and peaks at these numbers, the
        largest relative difference, the case's validity, the terminal residuals),
        ``casadi`` (``OcpResult.to_dict()`` and the solve time) and ``samples`` (s [m] and
        both speeds [m/s] on the CasADi grid, for the figure).
    """
    return [_profile_record(m, task.events[m.transition].limits) for m in _motions(task)]


# ----------------------------------------------------------------------- 3. the certificates

def _region(period_s: float, delay: int, gains: Sequence[tuple[float, float]]
            ) -> dict[str, Any]:
    """The sampled stable (k_p, k_v) region on a log grid around the gains."""
    from verification.stability.sampled import is_stable_eigen, stability_boundary

    boundary = stability_boundary(period_s, delay)
    finite = boundary[np.all(np.isfinite(boundary), axis=1)]
    kp_max = max(1.5 * max(k for k, _ in gains), 1.2 * float(np.max(finite[:, 0], initial=1)))
    kv_max = max(1.5 * max(k for _, k in gains), 1.2 * float(np.max(finite[:, 1], initial=1)))
    kps = np.geomspace(kp_max * 1e-6, kp_max, REGION_GRID)
    kvs = np.geomspace(kv_max * 1e-4, kv_max, REGION_GRID)
    stable = [[int(is_stable_eigen(p, v, period_s, delay)) for p in kps] for v in kvs]
    return {"period_s": period_s, "delay": delay, "k_p": kps.tolist(), "k_v": kvs.tolist(),
            "stable": stable, "boundary": finite.tolist(),
            "gains": [list(g) for g in gains]}


def certificate_section(task: Any) -> dict[str, Any]:
    """Step 3: every nominal motion's certificate, and the stable region.

    Parameters
    ----------
    task : TaskModel

    Returns
    -------
    dict
        ``motions``: per motion ``Certificate.to_dict()`` with the event's ``k_p``, ``k_v``
        and its ``violations`` (empty when certified); ``region``: the sampled stable
        region (grid, boundary, the task's gains).
    """
    from eventplan.task.certify import DELAY_SAMPLES, PERIOD_S, certify

    motions = []
    for cert in certify(task):
        gains = task.events[cert.motion.transition].gains
        motions.append({**cert.to_dict(), "k_p": gains.k_p, "k_v": gains.k_v,
                        "violations": cert.violations(gains.k_v)})
    pairs = sorted({(m["k_p"], m["k_v"]) for m in motions})
    return {"motions": motions, "region": _region(PERIOD_S, DELAY_SAMPLES, pairs)}


# --------------------------------------------------------------------- 4. the generated code

def codegen_section(task_name: str, folder: Path, *, run_gate: bool = True
                    ) -> dict[str, Any]:
    """Step 4: write the generated folder and run every check of ``verify-code`` on it.

    Parameters
    ----------
    task_name : str
        The task (a built-in name or a file).
    folder : Path
        Where the generated files go.
    run_gate : bool
        False: write the files only (``gate`` is then None).

    Returns
    -------
    dict
        ``folder``, ``units`` (role, language, files, digest), ``write_s`` [s] and ``gate``
        (``GateResult.to_dict()``, or None).
    """
    from eventplan.generated.files import write_generated
    from eventplan.generated.gate import verify_folder

    started = time.perf_counter()
    generated = write_generated(task_name, folder)
    written = time.perf_counter() - started
    gate = verify_folder(folder).to_dict() if run_gate else None
    return {"folder": str(folder), "units": [u.to_dict() for u in generated.units],
            "write_s": written, "gate": gate}


def _loop_controller_digest(task: Any, seed: int) -> str:
    """The digest of the controller description the runner prints for the generated runs."""
    from eventplan.controller.generated import describe
    from eventplan.experiment.world_setup import world_config
    from verification.sim.scenarios import controller_model

    config = world_config(task, seed=seed)
    return str(describe([controller_model(config, i) for i in range(2)],
                        [arm.name for arm in task.arms],
                        target_region=task.workpiece.region).digest())


# ------------------------------------------------------------------------------ 5. the runs

def _run_one(task_name: str, run: DemoRun, seed: int) -> RunResult:
    # The main process checks reach and certifies the gains (steps 2-3); a worker only
    # needs the model.
    task = load_task(task_name, check_reach=False, certify_gains=False)
    config = RunConfig(controller=run.controller, code=run.code, workpieces=run.workpieces,
                       seed=seed, blocks=SCENARIOS[run.scenario].blocks)
    return run_task(task, config)


def _series(result: RunResult) -> dict[str, list[float | None]]:
    """The trace at 20 Hz (force: the largest magnitude of each window), NaN as None."""
    out: dict[str, list[float | None]] = {}
    n = len(result.trace["t_s"])
    starts = np.arange(0, n, SERIES_EVERY)
    for key in ("t_s", "s1", "s2", "force1", "force2"):
        x = np.asarray(result.trace[key], dtype=float)
        if key.startswith("force"):
            filled = np.where(np.isfinite(x), np.abs(x), 0.0)
            x = np.maximum.reduceat(filled, starts) if n else x
        else:
            x = x[starts]
        out[key] = [None if not math.isfinite(v) else float(v) for v in x]
    return out


def _tool_difference(a: RunResult, b: RunResult) -> float | None:
    """Largest difference of the tool points between two runs of the same length [m]."""
    keys = [f"tool{arm}_{axis}" for arm in (1, 2) for axis in "xyz"]
    if len(a.trace["t_s"]) != len(b.trace["t_s"]):
        return None
    return max(float(np.nanmax(np.abs(a.trace[k] - b.trace[k]))) for k in keys)


def run_section(results: Sequence[tuple[DemoRun, RunResult]]) -> list[dict[str, Any]]:
    """Step 5's data: per run its configuration, ``RunResult.to_dict()`` and the series.

    A generated-code run also gets ``versus_reference``: whether its events (times and
    transitions) equal those of the reference run of the same scenario and law, and the
    largest difference of the tool points [m].

    Parameters
    ----------
    results : sequence of (DemoRun, RunResult)

    Returns
    -------
    list of dict
    """
    by_key = {(run.scenario, run.controller, run.code): result for run, result in results}
    out = []
    for run, result in results:
        record: dict[str, Any] = {
            "label": run.label, "scenario": run.scenario, "law": run.law,
            "controller": str(run.controller), "code": str(run.code),
            "workpieces": run.workpieces, "result": result.to_dict(),
            "series": _series(result)}
        reference = by_key.get((run.scenario, run.controller, CodeKind.REFERENCE))
        if run.code is not CodeKind.REFERENCE and reference is not None:
            difference = _tool_difference(result, reference)
            record["versus_reference"] = {
                "events_equal": [(e["t_s"], e["transition"]) for e in result.events]
                == [(e["t_s"], e["transition"]) for e in reference.events],
                "max_tool_difference_m": None if difference is None
                else json_number(difference)}
        out.append(record)
    return out


def _pool(workers: int) -> ProcessPoolExecutor:
    return ProcessPoolExecutor(max_workers=workers,
                               mp_context=multiprocessing.get_context("spawn"))


def run_all(runs: Sequence[DemoRun] = DEMO_RUNS, *, task: str = "carry", seed: int = 0,
            workers: int = 2, done: Callable[[DemoRun, RunResult], None] | None = None
            ) -> list[tuple[DemoRun, RunResult]]:
    """Run closed-loop runs only, ``workers`` at a time.

    Parameters
    ----------
    runs : sequence of DemoRun
        What to run.
    task : str
        The task (a built-in name or a file).
    seed : int
        Seed of every run.
    workers : int
        Worker processes (each run is independent and owns its world).
    done : callable, optional
        Called as each run finishes (progress).

    Returns
    -------
    list of (DemoRun, RunResult)
        In the order of ``runs``.
    """
    with _pool(workers) as pool:
        futures = {pool.submit(_run_one, task, run, seed): run for run in runs}
        results: dict[DemoRun, RunResult] = {}
        pending = set(futures)
        while pending:
            finished, pending = wait(pending, return_when="FIRST_COMPLETED")
            for future in finished:
                run = futures[future]
                results[run] = future.result()
                if done is not None:
                    done(run, results[run])
    return [(run, results[run]) for run in runs]


# ---------------------------------------------------------------------------- the whole job

def _expected_work(run: DemoRun) -> float:
    # Longest first keeps both workers busy to the end: blocks and workpieces add time.
    return run.workpieces + 0.5 * bool(SCENARIOS[run.scenario].blocks)


def _cpu_s() -> float:
    """CPU time of this process and its waited-for children (the provers, gcc) [s]."""
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


def _measured(step: Callable[..., Any], *args: Any, **kwargs: Any) -> tuple[Any, float, float]:
    """(value, wall [s], CPU [s]) of one step, in whichever process runs it."""
    wall, cpu = time.perf_counter(), _cpu_s()
    value = step(*args, **kwargs)
    return value, time.perf_counter() - wall, _cpu_s() - cpu


def _error_of(future: Future[Any]) -> str | None:
    error = future.exception()
    return None if error is None else f"{type(error).__name__}: {error}"


def run_main_job(report_dir: Path, *, task_name: str = "carry", seed: int = 0,
                 workers: int = 2, runs: Sequence[DemoRun] = DEMO_RUNS, gate: bool = True,
                 progress: Callable[[str], None] | None = None) -> dict[str, Any]:
    """Every step of the main job; the data of every section and the time each took.

    A step that raises in a worker (a missing prover, a crashed run) is recorded with its
    error (``codegen.error``, a run's ``error``) and the job goes on: the summary's checks
    then fail, with that error as their value.

    Parameters
    ----------
    report_dir : Path
        The report folder (the generated code goes to ``report_dir / "generated"``).
    task_name : str
        The task.
    seed : int
        Seed of every run.
    workers : int
        Worker processes for the gate and the runs.
    runs : sequence of DemoRun
        The closed-loop runs.
    gate : bool
        Run ``verify-code`` on the generated folder (False: write it only).
    progress : callable, optional
        Called with one line as each step starts or ends.

    Returns
    -------
    dict
        ``task``, ``seed``, ``workers``, ``nets``, ``profiles``, ``certificates``,
        ``codegen``, ``runs`` (see the step functions), ``loop_controller_digest``,
        ``errors`` (per main-process step that raised: ``section``, ``error``) and
        ``timing``: ``parts`` (per step: ``name``, ``where`` (main or worker), ``wall_s``,
        ``cpu_s`` (with the child processes it waited for), ``done_at_s`` since the start),
        ``total_wall_s`` and ``total_cpu_s``.
    """
    say = progress or (lambda _line: None)
    started, cpu_started = time.perf_counter(), _cpu_s()
    parts: list[dict[str, Any]] = []

    def record(name: str, where: str, wall: float, cpu: float) -> None:
        parts.append({"name": name, "where": where, "wall_s": wall, "cpu_s": cpu,
                      "done_at_s": time.perf_counter() - started})

    order = sorted(runs, key=_expected_work, reverse=True)
    with _pool(workers) as pool:
        futures: dict[Future[Any], str] = {}
        codegen_future = pool.submit(_measured, codegen_section, task_name,
                                     report_dir / "generated", run_gate=gate)
        futures[codegen_future] = "codegen"
        say("generated code + verify-code: started in a worker" if gate else
            "generated code: started in a worker (--skip-gate: no verify-code)")
        run_futures = {}
        for run in order:
            run_futures[run] = pool.submit(_measured, _run_one, task_name, run, seed)
            futures[run_futures[run]] = run.label
        say(f"{len(runs)} closed-loop runs queued, {workers} worker processes")

        errors: list[dict[str, str]] = []

        def timed(name: str, step: Callable[[], Any], empty: Any) -> Any:
            # A step that raises is an error of its section; the workers' steps go on.
            say(f"{name} ...")
            try:
                value, wall, cpu = _measured(step)
            except Exception as error:  # reported as the section's failure
                errors.append({"section": name, "error": f"{type(error).__name__}: {error}"})
                say(f"{name} FAILED: {errors[-1]['error']}")
                return empty
            record(name, "main", wall, cpu)
            say(f"{name}: {wall:.1f} s")
            return value

        nets = timed("nets", net_section, {"reports": {}, "graphs": {}, "expected": {}})
        task = load_task(task_name)  # a bad task is the user's error: it ends the job
        profiles = timed("profiles", lambda: profile_section(task), [])
        certificates = timed("certificates", lambda: certificate_section(task),
                             {"motions": []})
        digest = _loop_controller_digest(task, seed)
        pending = set(futures)
        while pending:
            finished, pending = wait(pending, return_when="FIRST_COMPLETED")
            for future in finished:
                name, error = futures[future], _error_of(future)
                if error is None:
                    _, wall, cpu = future.result()
                    record(name, "worker", wall, cpu)
                left = sum(1 for f in pending if futures[f] != "codegen")
                say(f"{name} {'FAILED: ' + error if error else 'done'} at "
                    f"{time.perf_counter() - started:.0f} s ({left} runs left)")
        error = _error_of(codegen_future)
        codegen = ({"error": error, "folder": str(report_dir / "generated"), "units": [],
                    "gate": None} if error else codegen_future.result()[0])
        results = [(run, run_futures[run].result()[0]) for run in runs
                   if _error_of(run_futures[run]) is None]
        failed_runs = [{"label": run.label, "scenario": run.scenario, "law": run.law,
                        "error": _error_of(run_futures[run])} for run in runs
                       if _error_of(run_futures[run]) is not None]
    timing = {"parts": parts, "total_wall_s": time.perf_counter() - started,
              # the pool's workers have been joined: their CPU time (and that of the
              # provers they ran) is in this process' children time now
              "total_cpu_s": _cpu_s() - cpu_started}
    return {"task": task.name, "seed": seed, "workers": workers, "nets": nets,
            "profiles": profiles, "certificates": certificates, "codegen": codegen,
            "loop_controller_digest": digest, "errors": errors,
            "runs": run_section(results) + failed_runs, "timing": timing}


# ------------------------------------------------------------------------------- the table

def comparison_table(results: Sequence[tuple[DemoRun, RunResult]]) -> str:
    """The runs' table: one row per run, the block's figures where there is one.

    Parameters
    ----------
    results : sequence of (DemoRun, RunResult)
        From :func:`run_all`.

    Returns
    -------
    str
        A fixed-width table.
    """
    return format_runs([(run.label, result.to_dict()) for run, result in results])


def _millimetres(metres: float | None) -> str:
    return format_value(None if metres is None else 1e3 * metres, '.2g')


def format_runs(rows: Sequence[tuple[str, dict[str, Any]]]) -> str:
    """The runs' table from ``RunResult.to_dict()`` data.

    Parameters
    ----------
    rows : sequence of (label, dict)

    Returns
    -------
    str
        A fixed-width table.
    """
    head = (f"{'run':30} {'success':>7} {'deliv':>5} {'cycle s':>8} {'overlap s':>9} "
            f"{'stop s':>7} {'F peak N':>8} {'F steady N':>10} {'bound N':>7} {'sat %':>6} "
            f"{'v after':>7} {'resumed':>7} {'stick mm':>8}")
    lines = [head, "-" * len(head)]
    for label, data in rows:
        cycles = data["cycle_time_s"]
        mean_cycle = sum(cycles) / len(cycles) if cycles else None
        block = data["blocks"][0] if data["blocks"] else {}
        lines.append(
            f"{label:30} {format_value(data['success'], '.3g'):>7} {data['delivered']:>5} "
            f"{format_value(mean_cycle, '.4g'):>8} {format_value(data['overlap_s'], '.4g'):>9} "
            f"{format_value(block.get('stop_latency_s'), '.3g'):>7} "
            f"{format_value(block.get('force_peak_n'), '.4g'):>8} "
            f"{format_value(block.get('force_steady_n'), '.4g'):>10} "
            f"{format_value(block.get('force_bound_n'), '.4g'):>7} "
            f"{format_value(100 * data['saturated_fraction'], '.2g'):>6} "
            f"{format_value(block.get('speed_after_release_max'), '.3g'):>7} "
            f"{format_value(block.get('resumed'), '.3g') if block else '-':>7} "
            f"{_millimetres(block.get('stick_yield_steady_m')):>8}")
    return "\n".join(lines)
