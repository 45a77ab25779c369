"""``eventplan codegen`` and ``eventplan verify-code`` (issue 10 §2–§3): the folder, its
manifest, the gate's verdicts on it, and one clear line for every bad folder."""

from __future__ import annotations

import json
import shutil

import pytest
from click.testing import CliRunner

from eventplan.cli import main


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
    """Every check of issue 10 §2 on what `eventplan codegen` writes (about 3 minutes here)."""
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
    mutants = data["mutants"]
    assert mutants["timed_out"] == 0 and mutants["mutants"] >= 12
    # measured: 13 of 15 killed; the survivors are flips at exact thresholds (a pivot at
    # exactly 1e-9, a rounding loss at exactly 1e-9 L) that no check's inputs reach
    assert mutants["kill_rate"] >= 0.8, mutants["survivors"]
    assert len(mutants["survivors"]) == mutants["mutants"] - mutants["killed"]
