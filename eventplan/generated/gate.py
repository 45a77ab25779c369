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
- ``back_to_back``: the generated C and Python controllers against the reference controller;
- ``mutants``: seeded mutants of every C unit, and which check kills each; it passes when
  every mutant was checked and the kill rate is at least ``min_kill_rate`` (default 0: the
  figures and the survivors are reported, and the caller sets the bar).

A folder generated from another model than the task gives now (a digest in the manifest
that the task no longer produces) is refused before any check: its files would be checked
against a net they were not printed from.
"""

from __future__ import annotations

import dataclasses
import shutil
import tempfile
import time
from collections.abc import Callable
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
    """

    passed: bool
    folder: str
    task: str
    checks: dict[str, dict[str, Any]]
    seconds: float

    def to_dict(self) -> dict[str, Any]:
        """The JSON of ``eventplan verify-code --json``: one key per check.

        Returns
        -------
        dict
            JSON-ready values.
        """
        return {"passed": self.passed, "folder": self.folder, "task": self.task,
                **self.checks, "seconds": self.seconds}


def _all(results: dict[str, dict[str, Any]]) -> dict[str, Any]:
    return {"passed": all(r["passed"] for r in results.values()), "units": results}


def verify_folder(folder: Path, *, checks: tuple[str, ...] = CHECKS,
                  per_operator: int = 2, min_kill_rate: float = 0.0,
                  progress: Callable[[str], None] | None = None) -> GateResult:
    """Run the checks on a folder written by ``eventplan codegen``.

    Parameters
    ----------
    folder : Path
    checks : tuple of str
        Which of :data:`CHECKS`, in that order.
    per_operator : int
        Mutants per operator and C unit.
    min_kill_rate : float
        The ``mutants`` check fails below this fraction of mutants killed.
    progress : callable, optional
        Called with each check's name before it runs.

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
    controller = describe(*arm_models(task))
    _check_provenance(generated, controller.digest(), "controller")

    work = Path(tempfile.mkdtemp(prefix="eventplan_verify_"))
    try:
        units = _c_units(generated, model, work)
        context = _Context(generated, task, net, model, units, work, per_operator,
                           min_kill_rate, controller_check_inputs(task))
        results: dict[str, dict[str, Any]] = {}
        for name in checks:
            if progress is not None:
                progress(name)
            results[name] = _RUNNERS[name](context)
        passed = all(r["passed"] for r in results.values())
        return GateResult(passed=passed, folder=str(folder), task=task.name, checks=results,
                          seconds=time.perf_counter() - started)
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
        path = self.work / name
        k = 0
        while path.exists():
            k += 1
            path = self.work / f"{name}-{k}"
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

def _compile(ctx: _Context) -> dict[str, Any]:
    from verification.codecheck.compile_check import compile_check

    return _all({role: compile_check([_write(unit, ctx.folder(f"compile-{role}"))]).to_dict()
                 for role, unit in ctx.units.items()})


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
    model = describe(models, names)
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


def _eva(ctx: _Context) -> dict[str, Any]:
    return _all({role: _eva_unit(role, unit, ctx.folder(f"eva-{role}"),
                                 inputs=ctx.controller_inputs).to_dict()
                 for role, unit in ctx.units.items()})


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
    return {**result, "passed": bool(result["passed"]) and same, "file_is_the_models": same}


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


def _back_to_back_of(ctx: _Context, c_sources: Any, python_text: str | None, folder: Path,
                     examples: int = 200) -> dict[str, Any]:
    """The generated C (these sources) and Python (this text, or the printer's) against the
    reference controller on seeded inputs near the task's steps."""
    from eventplan.controller.back_to_back import back_to_back
    from eventplan.controller.generated import GeneratedController

    models, names = arm_models(ctx.task)
    c = GeneratedController(models, names, "c", folder, code=c_sources)
    py = GeneratedController(models, names, "python", folder, code=python_text)
    result = back_to_back(ctx.task, models, c, py, examples=examples).to_dict()
    return {**result, "passed": result["status"] == "pass"}


def _back_to_back(ctx: _Context) -> dict[str, Any]:
    unit = ctx.generated.unit("controller", "python")
    text = ctx.generated.text(unit.files[0]) if unit is not None else None
    return _back_to_back_of(ctx, ctx.units["controller"], text, ctx.folder("b2b"))


def _mutants(ctx: _Context) -> dict[str, Any]:
    from verification.codecheck.mutants import c_mutants, equivalent_comparisons, kill_matrix

    checks = _mutant_checks(ctx)
    matrices = {}
    skipped = {}
    for role, unit in ctx.units.items():
        skipped[role] = equivalent_comparisons(unit.source, f"{unit.prefix}.c")
        clamps = ("ep_clamp", "ep_nonneg", "ep_clamp_unit") if role != "supervisor" else ()
        mutants = c_mutants(unit.source, f"{unit.prefix}.c", per_operator=ctx.per_operator,
                            clamp_functions=clamps)
        matrices[role] = kill_matrix(mutants, checks[role], run_only_on_survivors=["wp"])
    total = sum(len(m.outcomes) for m in matrices.values())
    survivors = [s for m in matrices.values() for s in m.survivors]
    rate = (total - len(survivors)) / total if total else 1.0
    timed_out = sum(m.timed_out for m in matrices.values())
    return {"passed": timed_out == 0 and rate >= ctx.min_kill_rate, "mutants": total,
            "killed": total - len(survivors), "kill_rate": rate,
            "min_kill_rate": ctx.min_kill_rate, "timed_out": timed_out,
            "survivors": survivors,
            "units": {k: {**m.to_dict(), "equivalent_not_mutated": len(skipped[k])}
                      for k, m in matrices.items()}}


def _mutant_checks(ctx: _Context) -> dict[str, dict[str, Callable[[Any], bool]]]:
    from codegen.errors import CodegenError
    from codegen.profile_planner import build_c_planner
    from verification.codecheck.bisimulation import check_bisimulation
    from verification.codecheck.compile_check import compile_check
    from verification.codecheck.planner_check import check_planner
    from verification.codecheck.wp import check_supervisor_wp

    def compiles(role: str) -> Callable[[Any], bool]:
        def check(m: Any) -> bool:
            path = _write(ctx.units[role], ctx.folder(f"m-compile-{role}"), m.source)
            return compile_check([path]).passed
        return check

    def eva(role: str) -> Callable[[Any], bool]:
        def check(m: Any) -> bool:
            return bool(_eva_unit(role, ctx.units[role], ctx.folder(f"m-eva-{role}"),
                                  m.source, ctx.controller_inputs).passed)
        return check

    sup = ctx.units["supervisor"]

    def bisim(m: Any) -> bool:
        return check_bisimulation(ctx.net, dataclasses.replace(sup, source=m.source),
                                  ctx.folder("m-bisim")).passed

    def wp(m: Any) -> bool:
        return check_supervisor_wp(dataclasses.replace(sup, source=m.source),
                                   ctx.folder("m-wp")).passed

    def planner(m: Any) -> bool:
        unit = dataclasses.replace(ctx.units["planner"], source=m.source)
        try:
            built = build_c_planner(unit, ctx.folder("m-planner"))
        except CodegenError:
            return False
        return check_planner(built.plan).passed

    def back_to_back(m: Any) -> bool:
        unit = dataclasses.replace(ctx.units["controller"], source=m.source)
        try:
            return bool(_back_to_back_of(ctx, unit, None, ctx.folder("m-b2b"),
                                         examples=40)["passed"])
        except CodegenError:
            return False  # the mutant does not build

    return {
        "supervisor": {"compile": compiles("supervisor"), "eva": eva("supervisor"),
                       "bisimulation": bisim, "wp": wp},
        "planner": {"compile": compiles("planner"), "eva": eva("planner"),
                    "planner": planner},
        "controller": {"compile": compiles("controller"), "eva": eva("controller"),
                       "back_to_back": back_to_back},
    }


_RUNNERS: dict[str, Callable[[_Context], dict[str, Any]]] = {
    "compile": _compile, "eva": _eva, "wp": _wp, "spin": _spin, "bisimulation": _bisimulation,
    "planner": _planner, "back_to_back": _back_to_back, "mutants": _mutants,
}
