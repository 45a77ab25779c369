"""`eventplan codegen`: the files written, and the refusals."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from eventplan.cli import main
from eventplan.task import BUILTIN_TASKS


@pytest.mark.parametrize(("target", "suffixes"), [
    ("c", {".h", ".c", ".pml", ".json"}), ("python", {".py", ".json"}),
    ("all", {".h", ".c", ".pml", ".py", ".json"})])
def test_codegen_writes_the_units_and_the_manifest(tmp_path, target, suffixes):
    result = CliRunner().invoke(main, ["codegen", "--target", target, "--out",
                                       str(tmp_path / "out"), "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["net"] == "carry-feedback"
    files = sorted(tmp_path.joinpath("out").iterdir())
    assert {f.suffix for f in files} == suffixes
    listed = sorted(name for unit in data["units"] for name in unit["files"])
    assert listed == sorted(f.name for f in files if f.name != "manifest.json")
    for unit in data["units"]:
        assert len(unit["digest"]) == 64
        for name in unit["files"]:
            assert unit["digest"] in (tmp_path / "out" / name).read_text()


def test_an_unbounded_net_is_refused_in_one_line(tmp_path):
    task = tmp_path / "task.toml"
    task.write_text(BUILTIN_TASKS["carry"].read_text().replace(
        'net = "carry-feedback"', 'net = "carry-no-feedback"'))
    result = CliRunner().invoke(main, ["codegen", "--task", str(task), "--out",
                                       str(tmp_path / "out")])
    assert result.exit_code == 1
    assert result.stderr.startswith(f"error: {task}: the net's reachability graph is not "
                                    "complete within 10^6 states")
    assert result.stderr.count("\n") == 1
    assert not (tmp_path / "out").exists()
