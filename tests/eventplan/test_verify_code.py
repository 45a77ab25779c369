"""``eventplan codegen`` and ``eventplan verify-code`` (issue 10 §2–§3): the folder, its
manifest, the gate's verdicts on it, and one clear line for every bad folder."""

from __future__ import annotations

import dataclasses
import json
import shutil

import pytest
from click.testing import CliRunner

from codegen.controller_c import print_controller_c
from eventplan.cli import main
from eventplan.controller.back_to_back import RELATIVE_TOLERANCE, Status, back_to_back
from eventplan.controller.generated import GeneratedController, describe
from eventplan.generated.files import arm_models
from eventplan.generated.gate import verify_folder
from eventplan.task import load_task


@pytest.fixture(scope="module")
def generated(tmp_path_factory):
    """One folder written by ``eventplan codegen`` (the sympy planner takes ~10 s)."""
    folder = tmp_path_factory.mktemp("gen") / "carry"
    result = CliRunner().invoke(main, ["codegen", "--out", str(folder), "--json"])
    assert result.exit_code == 0, result.output
    return folder, json.loads(result.stdout)


def _copy(generated, tmp_path):
    folder = tmp_path / "copy"
    shutil.copytree(generated[0], folder)
    return folder


def _verify(folder, *checks):
    args = ["verify-code", str(folder), "--json"]
    for check in checks:
        args += ["--check", check]
    return CliRunner().invoke(main, args)


def test_codegen_writes_every_unit_and_a_manifest(generated):
    folder, manifest = generated
    units = {(u["role"], u["language"]) for u in manifest["units"]}
    assert units == {("supervisor", "c"), ("promela", "promela"), ("controller", "c"),
                     ("planner", "c"), ("supervisor", "python"), ("controller", "python"),
                     ("planner", "python")}
    assert manifest["task"] == "carry" and manifest["net"] == "carry-feedback"
    for unit in manifest["units"]:
        for name in unit["files"]:
            text = (folder / name).read_text()
            assert unit["digest"] in text.split("\n", 3)[0] + text.split("\n", 3)[1] \
                or unit["role"] == "planner", name
    assert json.loads((folder / "manifest.json").read_text())["units"] == manifest["units"]


@pytest.mark.cc
def test_the_cheap_checks_pass_on_the_folder(generated):
    result = _verify(generated[0], "compile", "spin", "bisimulation", "planner")
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["passed"] and set(data) >= {"compile", "spin", "bisimulation", "planner"}
    assert data["spin"]["states"] == {"spin": 26, "petrikit": 26}
    assert data["bisimulation"]["units"]["c"]["edges"] == 48
    assert data["compile"]["units"]["controller"]["counts"] == \
        {"gcc": 0, "gcc -fanalyzer": 0, "cppcheck": 0}


@pytest.mark.cc
def test_an_edited_table_on_disk_fails_bisimulation_and_exits_1(generated, tmp_path):
    folder = _copy(generated, tmp_path)
    source = folder / "ep_carry_feedback.c"
    text = source.read_text()
    row = "    {0u, 0u, 0u, 1u, 0u, 0u, 0u, 0u, 0u, 1u}, /* t1 */"  # N+ of t1
    assert text.count(row) == 1
    source.write_text(text.replace(row, row.replace("1u}, /* t1", "0u}, /* t1")))
    result = _verify(folder, "bisimulation")
    assert result.exit_code == 1
    data = json.loads(result.stdout)
    assert not data["passed"] and not data["bisimulation"]["units"]["c"]["passed"]
    assert data["bisimulation"]["units"]["python"]["passed"]  # the Python was not edited


@pytest.mark.cc
def test_an_edited_promela_file_fails_spin(generated, tmp_path):
    folder = _copy(generated, tmp_path)
    pml = folder / "ep_carry_feedback.pml"
    pml.write_text(pml.read_text() + "\n/* edited */\n")
    data = json.loads(_verify(folder, "spin").stdout)
    assert not data["spin"]["passed"] and not data["spin"]["file_is_the_models"]
    why = "ep_carry_feedback.pml is not the model's print (edited after `eventplan codegen`)"
    assert data["spin"]["failures"] == [why]
    text = CliRunner().invoke(main, ["verify-code", str(folder), "--check", "spin"])
    assert text.exit_code == 1
    assert text.stdout.splitlines()[0].endswith(f"assertion violations; {why}")


@pytest.mark.parametrize("damage, message", [
    (lambda f: (f / "manifest.json").unlink(), "manifest.json: missing"),
    (lambda f: (f / "manifest.json").write_text("{not json"), "manifest.json: not JSON"),
    (lambda f: (f / "manifest.json").write_text('{"units": 3}'), "units should be a list"),
    (lambda f: (f / "ep_carry.c").unlink(), "ep_carry.c: listed in"),
    (lambda f: (f / "manifest.json").write_text(
        (f / "manifest.json").read_text().replace('"role": "planner"', '"role": "oven"', 1)),
     "role 'oven' should be one of"),
    (lambda f: (f / "manifest.json").write_text(
        (f / "manifest.json").read_text().replace('"digest": "', '"digest": "0', 1)),
     "was generated from another model"),
])
def test_a_bad_folder_is_one_line_and_exit_1(generated, tmp_path, damage, message):
    folder = _copy(generated, tmp_path)
    damage(folder)
    result = _verify(folder, "compile")
    assert result.exit_code == 1
    assert message in result.stderr and result.stderr.count("\n") == 1, result.stderr
    assert "Traceback" not in result.output


def test_usage_errors(tmp_path):
    result = CliRunner().invoke(main, ["verify-code", str(tmp_path / "none")])
    assert result.exit_code == 1 and "no such folder" in result.stderr
    result = CliRunner().invoke(main, ["verify-code", str(tmp_path), "--check", "lint"])
    assert result.exit_code == 1 and "unknown check 'lint'" in result.stderr
    result = CliRunner().invoke(main, ["codegen", "--out", str(tmp_path / "x"), "--target",
                                       "java"])
    assert result.exit_code == 2
    for rate in ("nan", "1e308", "-1"):
        result = CliRunner().invoke(main, ["verify-code", str(tmp_path), "--min-kill-rate", rate])
        assert result.exit_code == 2 and "--min-kill-rate" in result.stderr, rate


@pytest.mark.cc
@pytest.mark.slow
def test_the_whole_gate_on_the_shipped_task(generated):
    """Every check of issue 10 §2 on what `eventplan codegen` writes (80-240 s here, with
    the load of other work on this 2-core VM)."""
    result = _verify(generated[0])
    data = json.loads(result.stdout)
    assert result.exit_code == 0, {k: v for k, v in data.items() if isinstance(v, dict)
                                   and not v.get("passed")}
    assert data["wp"]["proved"] == data["wp"]["total"] > 0
    for unit in ("supervisor", "controller", "planner"):
        eva = data["eva"]["units"][unit]
        assert eva["alarms"] == 0 and not eva["preconditions_not_valid"], unit
    assert data["back_to_back"]["mismatches"] == 0
    assert data["back_to_back"]["max_tau_error"] <= 1e-12
    advance = data["back_to_back"]["advance"]
    assert advance["examples"] == 200 and advance["mismatches"] == 0
    assert advance["max_error"] <= 1e-12 and advance["capped"] > 0
    follow_rule = data["back_to_back"]["follow"]
    assert follow_rule["examples"] == 200 and follow_rule["mismatches"] == 0
    assert follow_rule["leaders"] > 0
    assert data["back_to_back"]["estimate"] == {"examples": 200, "mismatches": 0}
    mutants = data["mutants"]
    assert mutants["timed_out"] == 0 and mutants["mutants"] >= 12
    # killed at the first failing check, cheapest first; a survivor ran every check
    for unit, matrix in mutants["units"].items():
        order = mutants["checks_in_order"][unit]
        for outcome in matrix["outcomes"]:
            if outcome["killed_by"]:
                (killer,) = outcome["killed_by"]
                assert outcome["not_run"] == order[order.index(killer) + 1:], outcome
            else:
                assert outcome["not_run"] == [], outcome
    # measured: 12 of 15 killed; two survivors are equivalent (a reciprocal's sign at an
    # exactly zero pivot, whose solution is discarded as singular; a sign before an exact
    # zero in the RNE) and one a flip at an exact threshold (a rounding loss of exactly
    # 1e-9 L): docs/controller_codegen.md
    assert mutants["kill_rate"] >= 0.8, mutants["survivors"]
    assert len(mutants["survivors"]) == mutants["mutants"] - mutants["killed"]


def _back_to_back_against_a_mutant(tmp_path, line: str, old: str, new: str):
    """back_to_back on the carry task's generated C and Python, then on a C with ``old``
    replaced by ``new`` in its one ``line``: (good, bad) results, 150 sync cases each."""
    task = load_task("carry")
    models, names = arm_models(task)
    region = task.workpiece.region
    py = GeneratedController(models, names, "python", tmp_path / "py", target_region=region)
    good = back_to_back(task, models, GeneratedController(models, names, "c", tmp_path / "c",
                                                          target_region=region),
                        py, examples=7, advance_examples=150)
    sources = print_controller_c(describe(models, names, target_region=region))
    assert sources.source.count(line) == 1
    mutant = dataclasses.replace(sources, source=sources.source.replace(
        line, line.replace(old, new)))
    bad = back_to_back(task, models, GeneratedController(models, names, "c", tmp_path / "m",
                                                         code=mutant, target_region=region),
                       py, examples=7, advance_examples=150)
    return good, bad


@pytest.mark.cc
def test_back_to_back_compares_the_common_reference(tmp_path):
    """The synchronised step's advance of the generated C and Python against eventplan's
    (trajgen's action set and common profile): exact here, capped and free cycles both;
    a C advance with the lead subtracted fails, its event-based steps still agree."""
    good, bad = _back_to_back_against_a_mutant(tmp_path, "    lead = scaled[pacer] + g->lead;",
                                               "+ g->lead", "- g->lead")
    assert good.status is Status.PASS and good.advance_examples == 150
    assert good.advance_mismatches == 0 and good.max_advance_error <= RELATIVE_TOLERANCE
    assert 0 < good.advance_capped < 300  # of 2 x 150 cycles: both branches ran
    assert good.to_dict()["advance"]["examples"] == 150
    assert bad.status is Status.FAIL and bad.mismatches == 0
    assert bad.advance_mismatches > 0 and bad.max_advance_error > RELATIVE_TOLERANCE


@pytest.mark.cc
def test_back_to_back_compares_the_follow_rule(tmp_path):
    """The follow rule of the generated C and Python against eventplan's, bit for bit, with
    and without a leader; a C follow that takes a follower's error for the offset fails,
    while the steps and the advance still agree."""
    good, bad = _back_to_back_against_a_mutant(
        tmp_path, "            out->offset[k] = errors[3 * leader + k];", "leader", "pushed")
    assert good.status is Status.PASS and good.follow_examples == 150
    assert good.follow_mismatches == 0 and 0 < good.follow_leaders < 150
    assert good.to_dict()["follow"] == {"examples": 150, "mismatches": 0,
                                        "leaders": good.follow_leaders}
    assert bad.status is Status.FAIL and bad.mismatches == 0 and bad.advance_mismatches == 0
    assert bad.follow_mismatches > 0


@pytest.mark.cc
def test_back_to_back_compares_the_progress_estimate(tmp_path):
    """The progress estimate of the generated C and Python against eventplan's, bit for bit;
    a C estimate drawn half way to the measured s each cycle (its gain ignored) fails, while
    the steps, the advance and the follow rule still agree."""
    good, bad = _back_to_back_against_a_mutant(
        tmp_path, "            out->s[i] = predicted + gain * (measured[i] - predicted);",
        "gain *", "0.5 *")
    assert good.status is Status.PASS
    assert good.to_dict()["estimate"] == {"examples": 150, "mismatches": 0}
    assert bad.status is Status.FAIL and bad.mismatches == 0 and bad.advance_mismatches == 0
    assert bad.follow_mismatches == 0 and bad.estimate_mismatches > 0


@pytest.mark.cc
def test_the_checks_run_the_same_in_workers_and_in_this_process(generated):
    """The pool of workers changes the wall time, not a verdict or a figure."""
    checks = ("spin", "bisimulation", "planner")

    def figures(value):
        """The result without its timings (and without the build folders it names)."""
        if isinstance(value, dict):
            return {k: figures(v) for k, v in value.items()
                    if "second" not in k and k not in ("workdir", "folder")}
        if isinstance(value, list):
            return [figures(v) for v in value]
        return value

    here = verify_folder(generated[0], checks=checks, workers=1)
    pooled = verify_folder(generated[0], checks=checks, workers=2)
    assert here.passed and pooled.passed and (here.workers, pooled.workers) == (1, 2)
    assert list(pooled.checks) == list(checks)
    assert figures(here.checks) == figures(pooled.checks)
