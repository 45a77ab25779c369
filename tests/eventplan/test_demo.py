"""``eventplan demo``: the main job's command (issue 11 §1).

Fast tests drive the command over a synthetic job (``run_main_job`` replaced): the exit code,
one line per failed check, the report folder, ``--json``. The slow test runs the real job
end to end, as ``make demo`` does, and loads its page in headless Chromium; it records the
wall time against the 5-minute budget (printed by the command and kept in summary.json), and
does not assert it: on a loaded machine it is a measurement, not a property.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time

import pytest
from click.testing import CliRunner

import eventplan.experiment.main_job as main_job
from eventplan.cli import main
from tests.eventplan.test_report_page import EVERY_FIGURE, assert_page_is_whole, load_page
from tests.eventplan.test_report_summary import synthetic_job


@pytest.fixture
def runner():
    return CliRunner()


def _fake(job, calls=None):
    def run_main_job(report_dir, **kwargs):
        if calls is not None:
            calls.append((report_dir, kwargs))
        return job
    return run_main_job


def test_a_passing_job_writes_the_report_and_exits_0(runner, monkeypatch, tmp_path):
    calls = []
    monkeypatch.setattr(main_job, "run_main_job", _fake(synthetic_job(), calls))
    result = runner.invoke(main, ["demo", "--report", str(tmp_path / "r"), "--workers", "3"])
    assert result.exit_code == 0, result.output + result.stderr
    assert result.stderr == ""  # progress only on a terminal
    assert calls == [(tmp_path / "r", {"workers": 3, "gate": True,
                                       "progress": calls[0][1]["progress"]})]
    assert "every check passed" in result.stdout
    assert "time: 200 s wall (within the 300 s budget), 380 CPU s = 190 s on 2 idle cores" \
        in result.stdout
    assert f"report: {tmp_path / 'r' / 'index.html'}" in result.stdout
    summary = json.loads((tmp_path / "r" / "summary.json").read_text())
    assert summary["passed"] is True
    assert (tmp_path / "r" / "index.html").stat().st_size > 10_000


def test_skip_gate_reaches_the_job(runner, monkeypatch, tmp_path):
    calls = []
    monkeypatch.setattr(main_job, "run_main_job", _fake(synthetic_job(), calls))
    result = runner.invoke(main, ["demo", "--report", str(tmp_path), "--skip-gate"])
    assert result.exit_code == 0, result.stderr
    assert calls[0][1]["gate"] is False


def test_each_failed_check_is_one_line_and_the_exit_code_1(runner, monkeypatch, tmp_path):
    job = synthetic_job()
    job["certificates"]["motions"][0]["goal_condition"] = -2.0
    job["runs"][0]["result"]["success"] = False
    monkeypatch.setattr(main_job, "run_main_job", _fake(job))
    result = runner.invoke(main, ["demo", "--report", str(tmp_path)])
    assert result.exit_code == 1
    assert result.stderr.splitlines() == [
        "FAILED gains: t1 arm1 idle_1→above_pick: goal condition: -2 1/s² "
        "(required: > 0 (k_v sqrt(u_m) + k0 k1 k2 − u_m))",
        "FAILED runs: nominal / event-based: every workpiece delivered: 2/2 (completed), tool "
        "within 0.2 mm (required: all, within 5 mm)",
        "error: 2 check(s) failed (listed above; the report has the figures)"]
    assert json.loads((tmp_path / "summary.json").read_text())["passed"] is False
    assert "2 check(s) FAILED" in (tmp_path / "index.html").read_text()


def test_json_prints_summary_json(runner, monkeypatch, tmp_path):
    monkeypatch.setattr(main_job, "run_main_job", _fake(synthetic_job()))
    result = runner.invoke(main, ["demo", "--json", "--report", str(tmp_path)])
    assert result.exit_code == 0, result.stderr
    assert json.loads(result.stdout) == json.loads((tmp_path / "summary.json").read_text())


def test_an_unwritable_report_folder_is_refused_before_any_work(runner, monkeypatch):
    calls = []
    monkeypatch.setattr(main_job, "run_main_job", _fake(synthetic_job(), calls))
    result = runner.invoke(main, ["demo", "--report", "/dev/null/report"])
    assert result.exit_code == 1
    assert result.stderr == ("error: --report /dev/null/report: cannot write there "
                             "(Not a directory)\n")
    assert calls == []


def test_workers_must_be_positive(runner):
    result = runner.invoke(main, ["demo", "--workers", "0"])
    assert result.exit_code == 2
    assert "Invalid value for '--workers'" in result.stderr


@pytest.mark.slow
@pytest.mark.sim
@pytest.mark.cc
@pytest.mark.casadi
def test_the_main_job_end_to_end(tmp_path):
    report = tmp_path / "report"
    started = time.perf_counter()
    result = subprocess.run([sys.executable, "-m", "eventplan.cli", "demo", "--report",
                             str(report)], capture_output=True, text=True, timeout=3600,
                            check=False)
    elapsed = time.perf_counter() - started
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    summary = json.loads((report / "summary.json").read_text())
    assert summary["passed"] is True and summary["counts"]["failed"] == 0
    job = summary["job"]
    labels = {r["label"] for r in job["runs"]}
    assert labels == {f"{s} / {law}" for s in ("nominal", "block-free", "block-sync")
                      for law in ("event-based", "time-based", "generated C")}
    assert job["codegen"]["gate"]["passed"] is True
    assert len(job["profiles"]) == len(job["certificates"]["motions"]) > 0
    # the budget is recorded and printed, not asserted (a loaded machine is no failure)
    wall = job["timing"]["total_wall_s"]
    assert 0 < wall <= elapsed
    assert f"time: {wall:.0f} s wall" in result.stdout
    print(f"\neventplan demo: {wall:.0f} s wall, {job['timing']['total_cpu_s']:.0f} CPU s "
          f"(budget {summary['time_budget_s']:.0f} s on 2 cores)")
    dom, console = load_page(report / "index.html")
    assert_page_is_whole(dom, console, EVERY_FIGURE)
