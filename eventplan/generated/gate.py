"""``eventplan verify-code``: every check of issue 10 §2 on a generated folder.

The checks run on the files as they are on disk (copied into a work folder), against the
task model the manifest names, reloaded now:

- ``compile``: gcc with the strict flags, ``gcc -fanalyzer`` and cppcheck on every C unit;
- ``eva``: Frama-C Eva on the supervisor (any reachable marking, any transition index, an
  unbounded loop), the planner (every finite input) and the controller (every input over
  its declared interval): 0 alarms and every precondition valid;
- ``wp``: Frama-C WP (cvc4, z3) on the supervisor's ACSL contracts (1-safe, P-invariants,
  firing only when enabled): all goals proved;
- ``spin``: the Promela model, searched exhaustively, against petrikit (states, edges,
  deadlocks, invariants);
- ``bisimulation``: the generated C and Python supervisors' graphs against petrikit's;
- ``planner``: the generated C and Python planners against ``trajgen.plan_profile``;
- ``back_to_back``: the generated C and Python controllers against the reference controller,
  and their common reference of a synchronised step against ``eventplan.controller.sync``;
- ``mutants``: seeded mutants of every C unit, and which check kills each; it passes when
  every mutant was checked and the kill rate is at least ``min_kill_rate`` (default 0: the
  figures and the survivors are reported, and the caller sets the bar).

Speed (issue 10 §2 asks for about a minute on two cores): the checks and the mutants are
independent jobs, run by a pool of forked worker processes, longest first (WP, the
controller's compile, the controller's mutants). A mutant is killed at its first failing
check, the checks ordered cheapest first (:data:`MUTANT_CHECKS`): its build (the strict
gcc, as the ``compile`` check's first tool runs it; built once, and the same build driven by
``bisimulation``, ``planner`` or ``back_to_back``), the behavioural check, then Eva and
``analyzers`` (the ``compile`` check's other two tools, gcc -fanalyzer and cppcheck) in the
order of their cost on that unit and, for the supervisor, WP. Every check still runs on
every mutant that the cheaper ones left alive, so a survivor has passed all of them; what
changes is that ``kills_by_check`` counts each killed mutant once, for its first killer.

A folder generated from another model than the task gives now (a digest in the manifest
that the task no longer produces) is refused before any check: its files would be checked
against a net they were not printed from.
"""

from __future__ import annotations

import dataclasses
import multiprocessing
import os
import shutil
import tempfile
import time
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from eventplan.cli_support import InputError
from eventplan.generated.files import GeneratedFolder, arm_models, read_generated, supervisor_of

__all__ = ["CHECKS", "GateResult", "controller_check_inputs", "verify_folder"]

CHECKS = ("compile", "eva", "wp", "spin", "bisimulation", "planner", "back_to_back",
          "mutants")


@dataclass(frozen=True)
class GateResult:
    """Every check's verdict on a generated folder.

    Attributes
    ----------
    passed : bool
        Every check run passed.
    folder : str
    task : str
    checks : dict of str to dict
        Per check of :data:`CHECKS` that ran, its ``to_dict()`` (each has ``passed``).
    seconds : float
        Wall time [s].
    workers : int
        Worker processes the checks and mutants ran on (1: in this process).
    """

    passed: bool
    folder: str
    task: str
    checks: dict[str, dict[str, Any]]
    seconds: float
    workers: int = 1

    def to_dict(self) -> dict[str, Any]:
        """The JSON of ``eventplan verify-code --json``: one key per check.

        Returns
        -------
        dict
            JSON-ready values.
        """
        return {"passed": self.passed, "folder": self.folder, "task": self.task,
                **self.checks, "seconds": self.seconds, "workers": self.workers}


def _all(results: dict[str, dict[str, Any]]) -> dict[str, Any]:
    return {"passed": all(r["passed"] for r in results.values()), "units": results}


def verify_folder(folder: Path, *, checks: tuple[str, ...] = CHECKS,
                  per_operator: int = 2, min_kill_rate: float = 0.0,
                  progress: Callable[[str], None] | None = None,
                  workers: int | None = None) -> GateResult:
    """Run the checks on a folder written by ``eventplan codegen``.

    Parameters
    ----------
    folder : Path
    checks : tuple of str
        Which of :data:`CHECKS`, reported in that order.
    per_operator : int
        Mutants per operator and C unit.
    min_kill_rate : float
        The ``mutants`` check fails below this fraction of mutants killed.
    progress : callable, optional
        Called with each check's name when it has finished.
    workers : int, optional
        Worker processes (default: the CPU count, at most 4; 1, or inside a daemonic
        process such as a dask worker: every job in this process, one after another).

    Returns
    -------
    GateResult

    Raises
    ------
    InputError
        A bad folder or manifest, an unknown check, a folder without the C units, or files
        generated from another model than the task gives now.
    """
    from eventplan.task import load_task

    unknown = [c for c in checks if c not in CHECKS]
    if unknown:
        raise InputError(f"unknown check {unknown[0]!r}: the checks are {', '.join(CHECKS)}")
    if workers is not None and workers < 1:
        raise InputError(f"workers = {workers}: it should be at least 1")
    started = time.perf_counter()
    generated = read_generated(folder)
    task = load_task(generated.task_source, check_reach=False, certify_gains=False)
    net = task.net
    model = supervisor_of(net, str(task.source))
    for role, language in (("supervisor", "c"), ("controller", "c"), ("planner", "c"),
                           ("promela", "promela")):
        if generated.unit(role, language) is None:
            raise InputError(f"{folder}: no {role} in {language} (write it with `eventplan "
                             f"codegen --target c` or all)")
    _check_provenance(generated, model.digest(), "supervisor")
    _check_provenance(generated, model.digest(), "promela")
    from eventplan.controller.generated import describe
    controller = describe(*arm_models(task), target_region=task.workpiece.region)
    _check_provenance(generated, controller.digest(), "controller")

    n = workers if workers is not None else max(1, min(4, os.cpu_count() or 1))
    if multiprocessing.current_process().daemon:
        n = 1  # a daemonic process may not start children
    work = Path(tempfile.mkdtemp(prefix="eventplan_verify_"))
    try:
        units = _c_units(generated, model, work)
        context = _Context(generated, task, net, model, units, work, per_operator,
                           min_kill_rate, controller_check_inputs(task))
        results = _run_checks(context, checks, n, progress)
        passed = all(r["passed"] for r in results.values())
        return GateResult(passed=passed, folder=str(folder), task=task.name, checks=results,
                          seconds=time.perf_counter() - started, workers=n)
    finally:
        shutil.rmtree(work, ignore_errors=True)


def _check_provenance(generated: GeneratedFolder, digest: str, role: str) -> None:
    for unit in generated.units:
        if unit.role == role and unit.digest != digest:
            raise InputError(
                f"{generated.folder}: the {role} ({', '.join(unit.files)}) was generated from "
                f"another model (sha256 {unit.digest[:12]}, the task gives {digest[:12]} now): "
                "regenerate it with `eventplan codegen`")


@dataclass(frozen=True)
class _Context:
    generated: GeneratedFolder
    task: Any
    net: Any
    model: Any
    units: dict[str, Any]
    work: Path
    per_operator: int
    min_kill_rate: float
    controller_inputs: tuple[Any, tuple[Any, ...], tuple[Any, ...]]

    def folder(self, name: str) -> Path:
        # the worker's pid in the name: two workers never race for one folder
        path = self.work / f"{name}-{os.getpid()}"
        k = 0
        while path.exists():
            k += 1
            path = self.work / f"{name}-{os.getpid()}-{k}"
        path.mkdir(parents=True)
        return path


def _c_units(generated: GeneratedFolder, model: Any, work: Path) -> dict[str, Any]:
    """The printed units with the disk's text (what the printers give, then the files')."""
    from codegen.c_printer import print_c
    from codegen.controller_c import ControllerCSources
    from codegen.profile_planner import PlannerCSources

    units: dict[str, Any] = {}
    for role in ("supervisor", "controller", "planner"):
        unit = generated.unit(role, "c")
        assert unit is not None
        header_name, source_name = unit.files[0], unit.files[-1]
        header, source = generated.text(header_name), generated.text(source_name)
        if role == "supervisor":
            units[role] = dataclasses.replace(print_c(model), header=header, source=source)
        elif role == "controller":
            units[role] = ControllerCSources(
                prefix=unit.prefix, header_name=header_name, header=header, source=source,
                cdef=_cdef_of(header), n_arms=2)
        else:
            units[role] = PlannerCSources(prefix=unit.prefix, header_name=header_name,
                                          header=header, source=source,
                                          cdef=_cdef_of(header), digest=unit.digest)
    return units


def _cdef_of(header: str) -> str:
    """cffi's declarations from a generated header: the lines between the guards, without
    preprocessor lines and comments (the printers keep declarations to that form)."""
    import re

    text = re.sub(r"/\*.*?\*/", "", header, flags=re.DOTALL)
    kept = []
    for line in text.splitlines():
        stripped = line.strip()
        if stripped.startswith("#"):
            define = re.match(r"#define\s+(\w+)\s+(-?\d+)u?\s*$", stripped)
            if define:
                kept.append(f"#define {define.group(1)} {define.group(2)}")
            continue
        kept.append(line)
    return "\n".join(kept)


def _write(unit: Any, folder: Path, source: str | None = None) -> Path:
    from codegen.build import write_unit

    return write_unit(unit if source is None else dataclasses.replace(unit, source=source),
                      folder)


# ---------------------------------------------------------------------------------- checks

def _compile(ctx: _Context, role: str) -> dict[str, Any]:
    from verification.codecheck.compile_check import compile_check

    return compile_check([_write(ctx.units[role], ctx.folder(f"compile-{role}"))],
                         timeout_s=_TOOL_TIMEOUT_S).to_dict()


def controller_check_inputs(task: Any) -> tuple[Any, tuple[Any, ...], tuple[Any, ...]]:
    """The controller's description and the inputs its checks range over, from the task.

    The steps are the task's own (every Cartesian step of the event table planned from its
    poses, with its time profile), plus a turn alone (s in rad, no segment: arm 1 turning
    0.4 rad about z where it idles); the loads are link 6 bare, with the whole workpiece and
    with half of it (a handover), per arm, as verification.sim's held payload (a solid cube
    at the tool point).

    Parameters
    ----------
    task : TaskModel

    Returns
    -------
    model : ControllerModel
    steps : tuple of StepData
    loads : tuple of LinkSixData
    """
    import numpy as np

    from codegen.controller_model import link_six_data
    from eventplan.controller.back_to_back import carry_steps
    from eventplan.controller.generated import arm_step_data, describe
    from eventplan.controller.paths import plan_arm_path
    from eventplan.experiment.runner import _time_profile as time_profile
    from trajgen.paths import rotation_about
    from verification.robot import Payload

    models, names = arm_models(task)
    model = describe(models, names, target_region=task.workpiece.region)
    steps = [arm_step_data(s.path, s.gains, s.bias,
                           time_profile(s.path.s_f, task.events[s.transition].limits))
             for s in carry_steps(task)]
    first = task.arms[0].name
    start = task.poses[task.idle[first]].transform()
    goal = start.copy()
    goal[:3, :3] = rotation_about(np.array([0.0, 0.0, 1.0]), np.array([0.4]))[0] @ start[:3, :3]
    row = next(iter(task.events.values()))
    turn = plan_arm_path(first, start, goal, row.limits)
    if turn is not None:
        steps.append(arm_step_data(turn, row.gains, row.bias,
                                   time_profile(turn.s_f, row.limits)))
    wp = task.workpiece
    loads = [link_six_data(models[0])]
    for share in (1.0, 0.5):
        for i, arm in enumerate(task.arms):
            mass = share * wp.mass_kg
            payload = Payload(mass, np.array([0.0, 0.0, arm.tool_length_m]),
                              np.eye(3) * mass * wp.size_m ** 2 / 6.0)
            loads.append(link_six_data(models[i].with_payload(payload)))
    return model, tuple(steps), tuple(loads)


def _eva_unit(role: str, unit: Any, folder: Path, source: str | None = None,
              inputs: tuple[Any, tuple[Any, ...], tuple[Any, ...]] | None = None) -> Any:
    from verification.codecheck.eva import (
        check_supervisor_eva,
        print_planner_harness,
        run_eva,
    )

    if role == "supervisor":
        return check_supervisor_eva(unit if source is None
                                    else dataclasses.replace(unit, source=source), folder)
    path = _write(unit, folder, source)
    harness = folder / f"{unit.prefix}_eva_main.c"
    if role == "planner":
        harness.write_text(print_planner_harness(unit.header_name))
        return run_eva([path], harness, [folder], workdir=folder)
    from verification.codecheck.eva import check_controller_eva

    assert inputs is not None
    model, steps, loads = inputs
    return check_controller_eva(unit if source is None
                                else dataclasses.replace(unit, source=source),
                                model, steps, loads, folder)


def _eva(ctx: _Context, role: str) -> dict[str, Any]:
    return dict(_eva_unit(role, ctx.units[role], ctx.folder(f"eva-{role}"),
                          inputs=ctx.controller_inputs).to_dict())


def _wp(ctx: _Context) -> dict[str, Any]:
    from verification.codecheck.wp import check_supervisor_wp

    return check_supervisor_wp(ctx.units["supervisor"], ctx.folder("wp")).to_dict()


def _spin(ctx: _Context) -> dict[str, Any]:
    from codegen.promela_printer import place_invariants, print_promela
    from petrikit.analysis.invariants import invariant_analysis
    from verification.codecheck.spin import check_spin

    unit = ctx.generated.unit("promela", "promela")
    assert unit is not None
    printed = print_promela(ctx.model, place_invariants(ctx.model, invariant_analysis(ctx.net)))
    on_disk = ctx.generated.text(unit.files[0])
    result = check_spin(ctx.net, ctx.model, workdir=ctx.folder("spin")).to_dict()
    same = on_disk == printed.text
    # SPIN searched the model's own print: a file edited after codegen is not what it checked
    failures = [*result["failures"], *([] if same else [
        f"{unit.files[0]} is not the model's print (edited after `eventplan codegen`)"])]
    return {**result, "passed": bool(result["passed"]) and same, "failures": failures,
            "file_is_the_models": same}


def _bisimulation(ctx: _Context) -> dict[str, Any]:
    from codegen.build import load_python
    from verification.codecheck.bisimulation import check_bisimulation

    out = {"c": check_bisimulation(ctx.net, ctx.units["supervisor"], ctx.folder("bisim-c"))}
    unit = ctx.generated.unit("supervisor", "python")
    if unit is not None:
        folder = ctx.folder("bisim-py")
        python = load_python(ctx.generated.text(unit.files[0]), folder / unit.files[0])
        out["python"] = check_bisimulation(ctx.net, python, folder)
    return _all({k: v.to_dict() for k, v in out.items()})


def _planner(ctx: _Context) -> dict[str, Any]:
    from codegen.profile_planner import build_c_planner, load_python_planner
    from verification.codecheck.planner_check import check_planner

    out = {"c": check_planner(build_c_planner(ctx.units["planner"],
                                              ctx.folder("planner-c")).plan).to_dict()}
    unit = ctx.generated.unit("planner", "python")
    if unit is not None:
        folder = ctx.folder("planner-py")
        module = load_python_planner(ctx.generated.text(unit.files[0]), folder / unit.files[0])
        out["python"] = check_planner(module.plan_profile).to_dict()
    return _all(out)


def _back_to_back_of(ctx: _Context, c: Any, py: Any, examples: int = 200) -> dict[str, Any]:
    """The generated C and Python controllers (built) against the reference controller on
    seeded inputs near the task's steps, and their common reference against eventplan's."""
    from eventplan.controller.back_to_back import back_to_back
    from eventplan.experiment.world_setup import world_config

    models, _ = arm_models(ctx.task)
    result = back_to_back(ctx.task, models, c, py, examples=examples,
                          dt_s=world_config(ctx.task).dt_s).to_dict()
    return {**result, "passed": result["status"] == "pass"}


def _controllers(ctx: _Context, c_sources: Any, python_text: str | None, folder: Path
                 ) -> tuple[Any, Any]:
    from eventplan.controller.generated import GeneratedController

    models, names = arm_models(ctx.task)
    region = ctx.task.workpiece.region
    return (GeneratedController(models, names, "c", folder, code=c_sources,
                                target_region=region),
            GeneratedController(models, names, "python", folder, code=python_text,
                                target_region=region))


def _back_to_back(ctx: _Context) -> dict[str, Any]:
    unit = ctx.generated.unit("controller", "python")
    text = ctx.generated.text(unit.files[0]) if unit is not None else None
    return _back_to_back_of(ctx, *_controllers(ctx, ctx.units["controller"], text,
                                               ctx.folder("b2b")))


#: Each unit's mutant checks, cheapest first: a mutant is killed at the first that fails.
MUTANT_CHECKS = {
    "supervisor": ("compile", "bisimulation", "analyzers", "eva", "wp"),
    "planner": ("compile", "planner", "eva", "analyzers"),
    "controller": ("compile", "back_to_back", "eva", "analyzers"),
}
_CLAMPS = ("ep_clamp", "ep_nonneg", "ep_clamp_unit")
# cppcheck takes 9 s of CPU on the controller: on a 2-core machine shared with other work
# its wall time passed compile_check's default 60 s (measured at a load average of 13)
_TOOL_TIMEOUT_S = 300.0
_MUTANTS_TIMEOUT_S = 600.0


def _unit_mutants(ctx: _Context, role: str) -> tuple[Any, ...]:
    from verification.codecheck.mutants import c_mutants

    unit = ctx.units[role]
    spread = c_mutants(unit.source, f"{unit.prefix}.c", per_operator=ctx.per_operator,
                       clamp_functions=_CLAMPS if role != "supervisor" else ())
    if role != "controller":
        return spread
    return spread + _target_check_removed(unit) + _speed_bound_removed(unit)


def _named_mutant(unit: Any, anchor: str, original: str, replacement: str, operator: str,
                  what: str) -> tuple[Any, ...]:
    """The mutant replacing the first ``original`` after ``anchor`` (none if either is
    missing), named ``operator@file:line:column (what: original -> replacement)``."""
    from verification.codecheck.mutants import Mutant

    source = unit.source
    start = source.find(anchor)
    at = source.find(original, max(start, 0))
    if start < 0 or at < 0:
        return ()
    line = source.count("\n", 0, at) + 1
    column = at - source.rfind("\n", 0, at)
    name = (f"{operator}@{unit.prefix}.c:{line}:{column} ({what}: "
            f"{original} -> {replacement})")
    return (Mutant(name, operator, f"{unit.prefix}.c", line, original, replacement,
                   source[:at] + replacement + source[at + len(original):]),)


def _target_check_removed(unit: Any) -> tuple[Any, ...]:
    """A named mutant beside the operators' even spread: the controller's vision-target
    safe stop removed (``FLAG_TARGET_RANGE`` never set), which back_to_back must kill."""
    from codegen.controller_program import FLAG_TARGET_RANGE

    return _named_mutant(unit, "inp->target[i] <= T_TARGET_MAX[i]",
                         f"flags |= {FLAG_TARGET_RANGE};", "flags |= 0;", "check_removed",
                         "the vision target's safe stop")


def _speed_bound_removed(unit: Any) -> tuple[Any, ...]:
    """A named mutant: the event mode's bound on the velocity reference removed (its guard
    never true, a limit being >= 0: eq. 6 as printed beside the path too), which
    back_to_back must kill."""
    return _named_mutant(unit, "event mode with a speed limit", "p->speed_limit > 0.0 &&",
                         "p->speed_limit < 0.0 &&", "bound_removed",
                         "the velocity reference's bound")


def _mutants_result(ctx: _Context, outcomes: dict[str, list[Any]],
                    seconds: dict[str, float]) -> dict[str, Any]:
    """The ``mutants`` check from every mutant's :func:`run_mutant` result, per unit."""
    from verification.codecheck.mutants import equivalent_comparisons, matrix_of

    matrices = {role: matrix_of(outcomes[role], MUTANT_CHECKS[role], seconds[role])
                for role in ctx.units}
    total = sum(len(m.outcomes) for m in matrices.values())
    survivors = [s for m in matrices.values() for s in m.survivors]
    rate = (total - len(survivors)) / total if total else 1.0
    timed_out = sum(m.timed_out for m in matrices.values())
    return {"passed": timed_out == 0 and rate >= ctx.min_kill_rate, "mutants": total,
            "killed": total - len(survivors), "kill_rate": rate,
            "min_kill_rate": ctx.min_kill_rate, "timed_out": timed_out,
            "survivors": survivors, "checks_in_order": {k: list(v) for k, v in
                                                        MUTANT_CHECKS.items()},
            "units": {role: {**m.to_dict(), "equivalent_not_mutated": len(
                equivalent_comparisons(ctx.units[role].source,
                                       f"{ctx.units[role].prefix}.c"))}
                for role, m in matrices.items()}}


def _mutant_checks(ctx: _Context) -> dict[str, dict[str, Callable[[Any], bool]]]:
    """Per unit, its mutant checks in :data:`MUTANT_CHECKS` order.

    ``compile`` is the mutant's one build (the strict gcc, through cffi where it is driven
    from Python); the next check drives that build. A job runs one mutant's checks in turn,
    so the build is kept from one check to the next of the same mutant.
    """
    from codegen.build import build_c
    from codegen.errors import CodegenError
    from codegen.profile_planner import build_c_planner
    from verification.codecheck.bisimulation import check_bisimulation
    from verification.codecheck.compile_check import compile_check
    from verification.codecheck.planner_check import check_planner
    from verification.codecheck.wp import check_supervisor_wp

    built: dict[str, tuple[str, Any]] = {}
    shared: dict[str, Any] = {}

    def unit_of(role: str, m: Any) -> Any:
        return dataclasses.replace(ctx.units[role], source=m.source)

    def python_controller() -> Any:
        # the same for every mutant of the C: built once per worker
        if "python" not in shared:
            from eventplan.controller.generated import GeneratedController

            models, names = arm_models(ctx.task)
            shared["python"] = GeneratedController(models, names, "python",
                                                   ctx.folder("m-b2b-py"),
                                                   target_region=ctx.task.workpiece.region)
        return shared["python"]

    def build(role: str) -> Callable[[Any], bool]:
        def check(m: Any) -> bool:
            built.pop(role, None)
            folder = ctx.folder(f"m-build-{role}")
            try:
                if role == "supervisor":
                    done: Any = build_c(unit_of(role, m), folder)
                elif role == "planner":
                    done = build_c_planner(unit_of(role, m), folder)
                else:
                    from eventplan.controller.generated import GeneratedController

                    models, names = arm_models(ctx.task)
                    done = GeneratedController(models, names, "c", folder,
                                               code=unit_of(role, m),
                                               target_region=ctx.task.workpiece.region)
            except CodegenError:
                return False
            built[role] = (m.name, done)
            return True
        return check

    def the_build(role: str, m: Any) -> Any:
        name, done = built.get(role, ("", None))
        return done if name == m.name else None

    def analyzers(role: str) -> Callable[[Any], bool]:
        def check(m: Any) -> bool:
            path = _write(ctx.units[role], ctx.folder(f"m-analyzers-{role}"), m.source)
            return compile_check([path], tools=("gcc -fanalyzer", "cppcheck"),
                                 timeout_s=_TOOL_TIMEOUT_S).passed
        return check

    def eva(role: str) -> Callable[[Any], bool]:
        def check(m: Any) -> bool:
            return bool(_eva_unit(role, ctx.units[role], ctx.folder(f"m-eva-{role}"),
                                  m.source, ctx.controller_inputs).passed)
        return check

    def bisim(m: Any) -> bool:
        supervisor = the_build("supervisor", m)
        return supervisor is not None and check_bisimulation(
            ctx.net, supervisor, ctx.folder("m-bisim")).passed

    def wp(m: Any) -> bool:
        return check_supervisor_wp(unit_of("supervisor", m), ctx.folder("m-wp")).passed

    def planner(m: Any) -> bool:
        done = the_build("planner", m)
        return done is not None and check_planner(done.plan).passed

    def back_to_back(m: Any) -> bool:
        c = the_build("controller", m)
        return c is not None and bool(
            _back_to_back_of(ctx, c, python_controller(), examples=40)["passed"])

    behaviour = {"bisimulation": bisim, "planner": planner, "back_to_back": back_to_back}
    out: dict[str, dict[str, Callable[[Any], bool]]] = {}
    for role, names in MUTANT_CHECKS.items():
        row: dict[str, Callable[[Any], bool]] = {}
        for name in names:
            row[name] = (build(role) if name == "compile" else analyzers(role)
                         if name == "analyzers" else eva(role) if name == "eva"
                         else wp if name == "wp" else behaviour[name])
        out[role] = row
    return out


# ------------------------------------------------------------------------------ scheduling

def _job(kind: str, arg: Any) -> Any:
    """One job, in a worker (or in this process): a check, one unit of one, or a mutant."""
    ctx: _Context = _STATE["ctx"]
    started = time.perf_counter()
    out: Any
    if kind == "mutant":
        from verification.codecheck.mutants import run_mutant

        role, index = arg
        out = run_mutant(_STATE["mutants"][role][index], _STATE["mutant_checks"][role],
                         first_kill=True, deadline=_STATE["deadline"])
    elif kind in _PER_UNIT:
        out = _PER_UNIT[kind](ctx, arg)
    else:
        out = _RUNNERS[kind](ctx)
    return out, time.perf_counter() - started


# What the forked workers read: set before the pool starts (fork copies it, closures too).
_STATE: dict[str, Any] = {}

# The order jobs are handed out: the longest first, so that the two cores finish together.
_ORDER = ("wp", "compile:controller", "mutants:controller", "eva:controller",
          "compile:planner", "mutants:planner", "mutants:supervisor", "eva:supervisor",
          "back_to_back", "eva:planner", "bisimulation", "planner", "spin",
          "compile:supervisor")


def _jobs(ctx: _Context, checks: tuple[str, ...]) -> list[tuple[str, str, Any]]:
    """(check, job kind, argument) of every job of the checks, in hand-out order."""
    jobs: list[tuple[str, str, Any]] = []
    for entry in _ORDER:
        name, _, role = entry.partition(":")
        if name not in checks:
            continue
        if name == "mutants":
            jobs += [("mutants", "mutant", (role, k))
                     for k in range(len(_STATE["mutants"][role]))]
        elif role:
            jobs.append((name, name, role))
        else:
            jobs.append((name, name, None))
    return jobs


def _run_checks(ctx: _Context, checks: tuple[str, ...], workers: int,
                progress: Callable[[str], None] | None) -> dict[str, dict[str, Any]]:
    _STATE.clear()
    _STATE["ctx"] = ctx
    if "mutants" in checks:
        _STATE["mutants"] = {role: _unit_mutants(ctx, role) for role in ctx.units}
        _STATE["mutant_checks"] = _mutant_checks(ctx)
    _STATE["deadline"] = time.perf_counter() + _MUTANTS_TIMEOUT_S
    jobs = _jobs(ctx, checks)
    left = {name: sum(1 for j in jobs if j[0] == name) for name in checks}
    done: list[tuple[tuple[str, str, Any], Any, float]] = []

    def finished(job: tuple[str, str, Any], out: Any, seconds: float) -> None:
        done.append((job, out, seconds))
        left[job[0]] -= 1
        if left[job[0]] == 0 and progress is not None:
            progress(job[0])

    try:
        if workers == 1:
            for job in jobs:
                finished(job, *_job(job[1], job[2]))
        else:
            with ProcessPoolExecutor(max_workers=workers,
                                     mp_context=multiprocessing.get_context("fork")) as pool:
                futures: dict[Future[Any], tuple[str, str, Any]] = {
                    pool.submit(_job, job[1], job[2]): job for job in jobs}
                pending = set(futures)
                while pending:
                    ready, pending = wait(pending, return_when=FIRST_COMPLETED)
                    for future in ready:
                        error = future.exception()
                        if error is not None:
                            for other in pending:
                                other.cancel()
                            raise error
                        finished(futures[future], *future.result())
    finally:
        _STATE.clear()
    return _assemble(ctx, checks, done)


def _assemble(ctx: _Context, checks: tuple[str, ...],
              done: list[tuple[tuple[str, str, Any], Any, float]]) -> dict[str, dict[str, Any]]:
    results: dict[str, dict[str, Any]] = {}
    for name in checks:
        mine = [(job, out, seconds) for job, out, seconds in done if job[0] == name]
        if name == "mutants":
            order = {role: k for k, role in enumerate(ctx.units)}
            mine.sort(key=lambda d: (order[d[0][2][0]], d[0][2][1]))
            outcomes: dict[str, list[Any]] = {role: [] for role in ctx.units}
            seconds = dict.fromkeys(ctx.units, 0.0)
            for job, out, took in mine:
                outcomes[job[2][0]].append(out)
                seconds[job[2][0]] += took
            results[name] = _mutants_result(ctx, outcomes, seconds)
        elif name in _PER_UNIT:
            by_role = {job[2]: out for job, out, _ in mine}
            results[name] = _all({role: by_role[role] for role in ctx.units})
        else:
            results[name] = mine[0][1]
    return results


_PER_UNIT: dict[str, Callable[[_Context, str], dict[str, Any]]] = {
    "compile": _compile, "eva": _eva}
_RUNNERS: dict[str, Callable[[_Context], dict[str, Any]]] = {
    "wp": _wp, "spin": _spin, "bisimulation": _bisimulation, "planner": _planner,
    "back_to_back": _back_to_back,
}
