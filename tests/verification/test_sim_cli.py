"""``eventplan sim``: exit codes, exact error lines, JSON equal to the Python API's data."""

from __future__ import annotations

import json
from dataclasses import fields

import numpy as np
import pytest
from click.testing import CliRunner

from eventplan.cli import main
from verification.sim.logger import load_log
from verification.sim.scenarios import HoldResult

pytestmark = pytest.mark.sim


@pytest.fixture()
def runner() -> CliRunner:
    return CliRunner()


def test_sim_json_is_the_api_data(runner, tmp_path):
    log = tmp_path / "hold.npz"
    result = runner.invoke(main, ["sim", "--scenario", "hold", "--duration", "0.3", "--json",
                                  "--log", str(log)])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert set(data) == {f.name for f in fields(HoldResult)}
    assert data["status"] == "ok" and data["steps"] == 300
    assert data["log_path"] == str(log)
    arrays, _ = load_log(log)
    assert arrays["t"].shape == (300,)
    np.testing.assert_allclose(np.abs(arrays["q"] - arrays["q"][0]).max(axis=(0, 2)),
                               data["max_joint_error_rad"], atol=1e-12)


def test_sim_text_output(runner):
    result = runner.invoke(main, ["sim", "--duration", "0.05", "--no-stick"])
    assert result.exit_code == 0, result.output
    assert result.stdout.startswith("scenario hold: ok, 0.05 s simulated in 50 steps of 1 ms")
    assert "real-time factor" in result.stdout


def test_sim_gui_without_display(runner, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setattr("sys.platform", "linux")
    result = runner.invoke(main, ["sim", "--gui", "--duration", "0.1"])
    assert result.exit_code == 1
    assert result.stderr == "error: --gui needs a display (DISPLAY is not set)\n"


def test_sim_bad_usage_and_bad_log_path(runner, tmp_path):
    assert runner.invoke(main, ["sim", "--duration", "-1"]).exit_code == 2
    assert runner.invoke(main, ["sim", "--scenario", "carry"]).exit_code == 2
    missing = tmp_path / "no" / "such" / "dir" / "log.npz"
    result = runner.invoke(main, ["sim", "--duration", "0.01", "--log", str(missing)])
    assert result.exit_code == 1
    assert result.stderr.startswith("error: ") and result.stderr.count("\n") == 1
    assert "No such file or directory" in result.stderr
