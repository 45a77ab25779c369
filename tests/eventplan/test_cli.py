"""The ``eventplan`` umbrella: its help, the demo, and the one error style of ``sim``.

``--help`` and the banner are checked on the installed console script in a subprocess (the
banner is written by C past Python's streams, which only a real process shows); the rest
uses click's runner, with the simulation replaced by a fixed result where it is not the
subject.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from dataclasses import fields
from pathlib import Path

import pytest
from click.testing import CliRunner

from eventplan.cli import SUBCOMMANDS, main

EVENTPLAN = Path(sys.executable).parent / "eventplan"


def _run(*args: str, timeout_s: float = 120.0, columns: int | None = None,
         ) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ)
    if columns is not None:
        env["COLUMNS"] = str(columns)
    return subprocess.run([str(EVENTPLAN), *args], capture_output=True, text=True,
                          timeout=timeout_s, check=False, env=env)


@pytest.fixture()
def runner() -> CliRunner:
    return CliRunner()


# ---------------------------------------------------------------- --help
@pytest.mark.parametrize("columns", [None, 40])
def test_help_lists_every_subcommand_with_its_whole_summary_and_nothing_else(columns):
    result = _run("--help", columns=columns)
    assert result.returncode == 0
    assert result.stderr == ""
    lines = result.stdout.splitlines()
    assert lines[0] == "Usage: eventplan [OPTIONS] COMMAND [ARGS]..."
    commands = lines[lines.index("Commands:") + 1:]
    assert len(commands) == len(SUBCOMMANDS)
    for line, name in zip(commands, sorted(SUBCOMMANDS), strict=True):
        assert line.split(None, 1) == [name, SUBCOMMANDS[name].summary]
    assert "build time" not in result.stdout + result.stderr  # PyBullet's banner


def test_help_imports_no_subcommand():
    code = ("import sys\nfrom eventplan.cli import main\n"
            "try:\n    main(['--help'])\nexcept SystemExit:\n    pass\n"
            "heavy = [m for m in ('pybullet', 'casadi', 'eventplan.commands.sim',"
            " 'eventplan.commands.profile', 'eventplan.commands.stability') if m in sys.modules]\n"
            "print('HEAVY', heavy, file=sys.stderr)")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            timeout=120, check=False)
    assert result.stderr.strip().splitlines()[-1] == "HEAVY []", result.stderr


def test_summaries_fit_on_one_line_and_subcommands_load(runner):
    for name, entry in SUBCOMMANDS.items():
        assert "\n" not in entry.summary and entry.summary.endswith(".")
        result = runner.invoke(main, [name, "--help"])
        assert result.exit_code == 0, (name, result.output)


def test_nets_is_gone_and_an_unknown_command_is_bad_usage():
    result = _run("nets")
    assert result.returncode == 2
    assert "No such command 'nets'" in result.stderr


# ---------------------------------------------------------------- demo
def test_demo_json_and_exit_code(runner):
    result = runner.invoke(main, ["demo", "--json", "--nets-only"])
    assert result.exit_code == 0, result.output
    assert result.stderr == ""
    data = json.loads(result.stdout)
    assert set(data) == {"nets", "as_spec_requires"}
    assert data["as_spec_requires"] is True
    assert set(data["nets"]) == {"carry-printed", "carry-no-feedback", "carry-feedback"}
    assert data["nets"]["carry-no-feedback"]["bounded"] is False
    assert data["nets"]["carry-feedback"]["live"] is True


def test_demo_reports_a_broken_expectation_in_one_line(runner, monkeypatch):
    import eventplan.commands.demo as demo

    monkeypatch.setitem(demo.EXPECTED, "carry-printed", (("live", True),))
    result = runner.invoke(main, ["demo", "--json", "--nets-only"])
    assert result.exit_code == 1
    assert result.stderr == "error: carry-printed: live is False, SPEC §3 expects True\n"
    assert json.loads(result.stdout)["as_spec_requires"] is False


# ---------------------------------------------------------------- sim: error style
# NaN as --duration is a usage error (exit 2) since FiniteFloatRange: tests/test_nan_options.py
@pytest.mark.parametrize(("args", "message"), [
    (["--gui"], "error: --gui needs a display (DISPLAY is not set)\n"),
])
def test_sim_bad_input_is_one_line_and_exit_1(runner, monkeypatch, args, message):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setattr("sys.platform", "linux")
    result = runner.invoke(main, ["sim", *args])
    assert result.exit_code == 1
    assert result.stdout == ""
    assert result.stderr == message


@pytest.mark.parametrize("args", [
    ["--seed", "-1"], ["--duration", "inf"], ["--duration", "0"], ["--duration", "x"],
    ["--scenario", "carry"], ["--no-such-option"],
])
def test_sim_bad_usage_is_exit_2(runner, args):
    result = runner.invoke(main, ["sim", *args])
    assert result.exit_code == 2, result.output
    assert result.stdout == ""
    assert result.stderr.startswith("Usage: ")


def _fixed_result(**changes):
    from verification.sim.scenarios import HoldResult, HoldStatus

    values = {"status": HoldStatus.OK, "scenario": "hold", "duration_s": 0.5, "dt_s": 1e-3,
              "steps": 500, "wall_s": 0.0, "real_time_factor": float("inf"),
              "max_joint_error_rad": [1e-4, 2e-4], "max_joint_error_free_rad": [0.0, 0.0],
              "max_stick_force_n": 12.5, "peak_raw_stick_force_n": 40.0,
              "max_torque_n_m": [50.0, 50.0], "saturated_steps": [0, 0],
              "events": [{"t": 0.1, "event": "stick_in", "target": [0.1, float("nan"), 0.2]}]}
    values.update(changes)
    return HoldResult(**values)


def test_sim_json_is_exactly_the_result_to_dict(runner, monkeypatch):
    result_value = _fixed_result()
    monkeypatch.setattr("verification.sim.scenarios.run_hold", lambda *a, **k: result_value)
    result = runner.invoke(main, ["sim", "--json"])
    assert result.exit_code == 0, result.output
    assert result.stdout == json.dumps(result_value.to_dict(), indent=2) + "\n"
    data = json.loads(result.stdout)
    assert set(data) == {f.name for f in fields(result_value)}
    # infinity is "inf", undefined is null, NaN is never written
    assert data["real_time_factor"] == "inf" and data["events"][0]["target"][1] is None
    assert "NaN" not in result.stdout and "Infinity" not in result.stdout
    text = runner.invoke(main, ["sim"])
    assert text.exit_code == 0 and "real-time factor inf (wall 0.00 s)" in text.stdout


def test_sim_diverged_run_prints_its_data_then_fails(runner, monkeypatch):
    from verification.sim.scenarios import HoldStatus

    diverged = _fixed_result(status=HoldStatus.DIVERGED)
    monkeypatch.setattr("verification.sim.scenarios.run_hold", lambda *a, **k: diverged)
    result = runner.invoke(main, ["sim", "--json"])
    assert result.exit_code == 1
    assert json.loads(result.stdout)["status"] == "diverged"
    assert result.stderr == "error: scenario hold diverged\n"


@pytest.mark.sim
def test_sim_prints_no_pybullet_banner():
    result = _run("sim", "--duration", "0.01", "--no-stick", "--json")
    assert result.returncode == 0, result.stderr
    assert result.stderr == ""
    assert json.loads(result.stdout)["steps"] == 10
