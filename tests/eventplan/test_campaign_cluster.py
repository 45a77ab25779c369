"""Campaigns on a 2-worker dask LocalCluster: a killed worker's run retried and counted
once, a run failing on every attempt reported as failed, and a real campaign whose run is
reproduced alone by the command it prints."""

from __future__ import annotations

import json
import shlex

import pytest
from click.testing import CliRunner

from eventplan.campaign.aggregate import summarise
from eventplan.campaign.draw import draw_runs
from eventplan.campaign.execute import run_campaign
from eventplan.cli import main

pytestmark = [pytest.mark.slow]


def _killing_runner(marker_dir: str):
    # A closure, so that dask pickles it by value (the workers need not import this file).
    def runner(spec, task_file):
        import os
        import pathlib

        marker = pathlib.Path(marker_dir) / f"attempt-{spec.index}"
        first = not marker.exists()
        marker.write_text(str(int(marker.read_text() if not first else 0) + 1))
        if spec.index == 1 and first:
            os._exit(1)  # the worker process dies mid-run, on the first attempt only
        if spec.index == 2:
            raise RuntimeError("this run always fails")
        return {"index": spec.index, "law": str(spec.law), "params": spec.to_dict(),
                "status": "completed", "success": True, "delivered": 1, "reason": None,
                "error": None, "blocks": [], "settled": [], "sim_time_s": 1.0,
                "wall_time_s": 0.0}

    return runner


def test_a_killed_worker_s_run_is_retried_and_counted_once(tmp_path):
    specs = draw_runs(1, 5)
    seen = []
    records = run_campaign(specs, workers=2, retries=2, runner=_killing_runner(str(tmp_path)),
                           on_record=lambda r: seen.append(r["index"]))
    assert sorted(seen) == [0, 1, 2, 3, 4]
    assert [r["index"] for r in records] == [0, 1, 2, 3, 4]
    # run 1's first worker died (the marker says it was tried again) and it still came back
    assert int((tmp_path / "attempt-1").read_text()) >= 2
    assert records[1]["status"] == "completed"
    # run 2 raised on its first attempt and both retries: failed, with its error
    assert int((tmp_path / "attempt-2").read_text()) == 3
    assert records[2]["status"] == "failed"
    assert "this run always fails" in records[2]["error"]
    summary = summarise(records, 5, 1)
    assert summary["laws"]["event"]["failed"] == 1
    assert summary["laws"]["event"]["runs"] + summary["laws"]["time"]["runs"] == 5


@pytest.mark.sim
def test_a_campaign_and_the_rerun_of_its_run_agree(tmp_path):
    # short runs: 5 s simulated; seed 22's pair puts the stick on arm 1's forearm at 1.2 s
    # for 1.1 s, while arm 1 moves to the first pick
    result = CliRunner().invoke(main, ["campaign", "--runs", "2", "--seed", "22", "--max-time",
                                       "5", "--max-block", "2", "--json", "--report",
                                       str(tmp_path)])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert [r["index"] for r in data["records"]] == [0, 1]
    assert set(data["laws"]) == {"event", "time"}
    for name in ("force_ratio", "stop_latency", "speed_after_release", "success"):
        assert (tmp_path / f"{name}.png").stat().st_size > 1000
    assert json.loads((tmp_path / "campaign.json").read_text())["runs"] == 2
    assert all(r["blocks"][0]["touched"] for r in data["records"])
    assert data["laws"]["time"]["blocks_touched"] == 1
    case = next(c for c in data["failures"] if c["index"] == 1)  # 5 s delivers nothing
    words = shlex.split(case["command"])
    rerun = CliRunner().invoke(main, [*words[1:], "--json"])
    assert rerun.exit_code == 0, rerun.output
    alone = json.loads(rerun.stdout)
    record = data["records"][1]
    assert alone["controller"] == record["law"] == "time"
    assert alone["status"] == record["status"]
    assert alone["sim_time_s"] == record["sim_time_s"]
    assert alone["blocks"] == record["blocks"]


def test_a_campaign_on_a_scheduler_by_address(tmp_path):
    from distributed import LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                      dashboard_address=":0") as cluster:
        records = run_campaign(draw_runs(2, 3), scheduler=cluster.scheduler_address,
                               runner=_killing_runner(str(tmp_path)))
        # the campaign's client is gone, the cluster is not: it was the user's
        assert cluster.scheduler_address.startswith("tcp://")
        assert len(cluster.workers) == 1
    assert [r["index"] for r in records] == [0, 1, 2]
    assert [r["status"] for r in records] == ["completed", "completed", "failed"]
