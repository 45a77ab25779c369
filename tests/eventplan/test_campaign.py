"""Campaigns without a cluster: the per-run draw, the aggregate on synthetic records, the
command printed beside a worst case, and bad input."""

from __future__ import annotations

import json
import math
import shlex

import numpy as np
import pytest
from click.testing import CliRunner

from eventplan.campaign.aggregate import CampaignError, check_complete, format_summary, summarise
from eventplan.campaign.draw import CampaignRanges, cli_ranges, draw_run, draw_runs
from eventplan.campaign.execute import failed_record
from eventplan.cli import main
from eventplan.cli_support import InputError
from eventplan.experiment.runner import ControllerKind


def _record(index, seed=5, ranges=None, *, success=True, status="completed", steady=50.0,
            bound=100.0, latency=0.2, speed=0.1, v_max=0.4, touched=True, settled=()):
    spec = draw_run(seed, index, ranges)
    block = {**spec.config.blocks[0].to_dict(), "touched": touched,
             "force_tool_steady_n": steady, "force_bound_n": bound, "stop_latency_s": latency,
             "speed_after_release_max": speed, "v_max": v_max}
    return {"index": index, "law": str(spec.law), "params": spec.to_dict(), "status": status,
            "success": success, "delivered": int(success), "reason": None, "error": None,
            "blocks": [block], "settled": list(settled), "sim_time_s": 10.0,
            "wall_time_s": 20.0}


# ---------------------------------------------------------------- the draw
def test_a_run_is_drawn_alone_the_same_whatever_the_campaign_size():
    assert draw_run(11, 5) == draw_run(11, 5)
    assert draw_runs(11, 6)[5] == draw_runs(11, 40)[5] == draw_run(11, 5)


def test_the_draw_is_seedsequence_spawn():
    # run i draws from SeedSequence(S).spawn(...)[i // 2], as docs/campaigns.md says
    child = np.random.SeedSequence(11).spawn(4)[2]
    expected = np.random.default_rng(child).integers(1, 3)
    assert draw_run(11, 4).config.blocks[0].arm == expected
    assert draw_run(11, 5).config.blocks[0].arm == expected


def test_pairs_share_the_disturbance_under_both_laws():
    even, odd = draw_run(3, 6), draw_run(3, 7)
    assert even.law is ControllerKind.EVENT and odd.law is ControllerKind.TIME
    assert {**even.to_dict(), "law": None, "index": None} == \
        {**odd.to_dict(), "law": None, "index": None}
    assert draw_run(3, 8).config != draw_run(3, 6).config
    assert draw_run(4, 6).config != draw_run(3, 6).config


def test_draws_stay_in_their_ranges():
    ranges = CampaignRanges()
    for spec in draw_runs(0, 200):
        c, b = spec.config, spec.config.blocks[0]
        assert ranges.block_start_s[0] <= b.start_s <= ranges.block_start_s[1]
        assert ranges.block_duration_s[0] <= b.duration_s <= ranges.block_duration_s[1] == 60
        assert abs(c.payload_mass_error) <= ranges.payload_mass_error
        assert abs(c.payload_inertia_error) <= ranges.payload_inertia_error
        assert 0 <= c.joint_noise_rad <= ranges.joint_noise_rad
        assert ranges.camera_noise_m[0] <= c.camera_noise_m <= ranges.camera_noise_m[1]
    links = {s.config.blocks[0].link for s in draw_runs(0, 200)}
    assert links == {"upper_arm", "forearm", "wrist"}


@pytest.mark.parametrize("bad", [{"payload_mass_error": 1.5}, {"block_duration_s": (1, 61)},
                                 {"block_start_s": (0.1, 2)}, {"workpieces": 0},
                                 {"camera_noise_m": (0.002, 0.001)}])
def test_bad_ranges_are_refused_by_name(bad):
    with pytest.raises(InputError, match=next(iter(bad))):
        CampaignRanges(**bad)


def test_runs_zero_is_refused():
    with pytest.raises(InputError, match="--runs 0"):
        draw_runs(0, 0)


# ---------------------------------------------------------------- the aggregate
def test_every_index_exactly_once():
    records = [_record(i) for i in range(4)]
    check_complete(records, 4)
    with pytest.raises(CampaignError, match="missing 2"):
        check_complete(records[:2] + records[3:], 4)
    with pytest.raises(CampaignError, match="repeated 1"):
        check_complete(records + [records[1]], 4)
    with pytest.raises(CampaignError, match="unexpected 4"):
        check_complete(records + [_record(4)], 4)


def test_aggregate_per_law_on_synthetic_records():
    records = [
        _record(0, steady=50.0, latency=0.1),                       # event
        _record(1, steady=90.0, latency=0.5, success=False, status="time_limit"),  # time
        _record(2, steady=120.0, latency=0.3, speed=0.5,            # event: over bound, v_max
                settled=[{"t_s": 9.0, "transition": "t5", "step": 0, "errors_m": {"arm2": 2e-3}}]),
        failed_record(draw_run(5, 3), "KilledWorker: worker died"),  # time, no result
        _record(4, touched=False),                                   # event, never touched
    ]
    s = summarise(records, 5, 5)
    event, time = s["laws"]["event"], s["laws"]["time"]
    assert (event["runs"], event["succeeded"], event["failed"]) == (3, 3, 0)
    assert (time["runs"], time["succeeded"], time["failed"]) == (2, 0, 1)
    assert (event["settled"], time["settled"]) == (1, 0)
    assert time["success_rate"] == 0.0 and event["success_rate"] == 1.0
    assert event["blocks_touched"] == 2
    assert event["force_ratio"]["median"] == pytest.approx(0.85)
    assert event["force_ratio"]["max"] == pytest.approx(1.2)
    assert event["force_ratio"]["over_bound"] == 1
    assert event["over_v_max"] == 1
    assert time["stop_latency_s"]["max"] == pytest.approx(0.5)
    worst = s["worst"]["force_ratio"]
    assert [c["index"] for c in worst] == [2, 1, 0]
    assert worst[0]["command"] == "eventplan run --campaign-seed 5 --campaign-index 2"
    failures = {c["index"]: c for c in s["failures"]}
    assert set(failures) == {1, 3}
    assert failures[3]["status"] == "failed" and "KilledWorker" in failures[3]["why"]
    json.dumps(s, allow_nan=False)
    table = format_summary(s)
    header, event_row = table.splitlines()[1], table.splitlines()[2]
    assert header.split()[:4] == ["law", "runs", "ok", "settled"]
    assert event_row.split()[:4] == ["event", "3", "3", "1"]
    assert "run 3 (time): failed, KilledWorker" in table
    assert "eventplan run --campaign-seed 5 --campaign-index 2" in table


def test_runs_outside_the_payload_start_range_are_counted_and_marked():
    """With the task's start range given, each event-based run's drawn payload mass error is
    checked against the open interval; the time-based law's runs are not (its reference
    moves whatever the arm does)."""
    records = [_record(i, success=i != 2, status="completed" if i != 2 else "time_limit")
               for i in range(6)]
    errors = {r["index"]: r["params"]["payload_mass_error"] for r in records}
    laws = {r["index"]: r["law"] for r in records}
    event = sorted(i for i in errors if laws[i] == "event")
    high = errors[2] - 1e-9 if laws[2] == "event" else max(errors[i] for i in event) - 1e-9
    s = summarise(records, 6, 5, payload_start=(-1.0, high))
    outside = [i for i in event if not -1.0 < errors[i] < high]
    assert outside and s["payload_start"] == [-1.0, pytest.approx(high)]
    assert s["laws"]["event"]["outside_payload_start"] == {
        "runs": len(outside), "succeeded": sum(i != 2 for i in outside)}
    assert "outside_payload_start" not in s["laws"].get("time", {})
    for case in s["failures"]:
        assert case["outside_payload_start"] == (
            None if laws[case["index"]] != "event" else case["index"] in outside)
    table = format_summary(s)
    assert f"outside the range every held motion starts with (-100.0 % .. {100 * high:+.1f} %)" \
        f": {len(outside)}" in table
    json.dumps(s, allow_nan=False)
    # without a range nothing is checked, and a range without an upper end prints as inf
    assert summarise(records, 6, 5)["payload_start"] is None
    assert "(-24.0 % .. inf)" in format_summary(summarise(records, 6, 5,
                                                          payload_start=(-0.24, math.inf)))


def test_no_touched_block_gives_empty_statistics():
    s = summarise([_record(0, touched=False)], 1, 5)
    assert s["laws"]["event"]["force_ratio"] == {"n": 0, "median": None, "p90": None,
                                                 "max": None, "over_bound": 0}
    assert s["worst"]["force_ratio"] == []


# ---------------------------------------------------------------- re-running a run alone
def _config_of_run(monkeypatch, args):
    """The RunConfig `eventplan run ARGS` would simulate (the simulation itself stubbed)."""
    import eventplan.experiment.runner as runner

    seen = []

    class Stop(Exception):
        pass

    def fake_run_task(task, config, progress=None):
        seen.append(config)
        raise Stop

    monkeypatch.setattr(runner, "run_task", fake_run_task)
    result = CliRunner().invoke(main, args)
    assert isinstance(result.exception, Stop), result.output
    return seen[0]


@pytest.mark.parametrize("ranges", [CampaignRanges(), cli_ranges(2, 5.0, 3.0)])
def test_the_printed_command_reruns_the_same_run(monkeypatch, ranges):
    records = [_record(i, seed=9, ranges=ranges, success=False, status="time_limit")
               for i in range(3)]
    summary = summarise(records, 3, 9, ranges)
    for case in summary["failures"] + summary["worst"]["force_ratio"]:
        words = shlex.split(case["command"])
        assert words[:2] == ["eventplan", "run"]
        config = _config_of_run(monkeypatch, words[1:])
        assert config == draw_run(9, case["index"], ranges).config
        assert config.max_time_s == ranges.max_time_s
        assert config.workpieces == ranges.workpieces


def test_library_only_ranges_print_no_command():
    ranges = CampaignRanges(payload_mass_error=0.5)
    assert draw_run(1, 0, ranges).command(ranges) is None
    assert "draw_run" in format_summary(summarise([_record(0, 1, ranges)], 1, 1, ranges))


@pytest.mark.parametrize("args, message", [
    (["--campaign-seed", "3"], "give both --campaign-seed and --campaign-index"),
    (["--campaign-index", "3"], "give both"),
    (["--campaign-seed", "3", "--campaign-index", "1", "--controller", "time"],
     "--controller contradicts it"),
    (["--campaign-seed", "3", "--campaign-index", "1", "--block", "1:forearm:2:1"],
     "--blocks contradicts it"),
    (["--campaign-seed", "3", "--campaign-index", "1", "--seed", "4"], "--seed contradicts"),
])
def test_run_refuses_campaign_options_that_contradict(args, message):
    result = CliRunner().invoke(main, ["run", *args])
    assert result.exit_code == 1
    assert message in result.output and "Traceback" not in result.output


# ---------------------------------------------------------------- bad input of the command
def test_campaign_runs_zero_is_a_usage_error():
    result = CliRunner().invoke(main, ["campaign", "--runs", "0"])
    assert result.exit_code == 2
    assert "--runs" in result.output and "Traceback" not in result.output


@pytest.mark.parametrize("address, message", [
    ("tcp://127.0.0.1:1", "cannot connect within 1 s"),
    ("nonsense", "not a scheduler address"),
])
def test_a_bad_scheduler_is_one_line_and_no_hang(address, message):
    result = CliRunner().invoke(main, ["campaign", "--runs", "2", "--scheduler", address,
                                       "--connect-timeout", "1"])
    assert result.exit_code == 1, result.output
    assert message in result.output
    assert "Traceback" not in result.output and len(result.output.strip().splitlines()) == 1


def test_nan_free_failed_record():
    record = failed_record(draw_run(0, 0), "boom")
    json.dumps(record, allow_nan=False)
    assert record["status"] == "failed" and record["error"] == "boom"


# ---------------------------------------------------------------- the runner's mismatch and noise
def test_the_controller_s_payload_is_off_by_the_configured_errors():
    from eventplan.experiment.runner import RunConfig, _believed_payload
    from verification.robot import Payload

    true = Payload(0.5, np.zeros(3), np.eye(3) * 2e-4)
    config = RunConfig(payload_mass_error=-0.2, payload_inertia_error=0.3)
    believed = _believed_payload(true, config)
    assert believed.mass_kg == pytest.approx(0.4)
    np.testing.assert_allclose(believed.inertia, np.eye(3) * 2.6e-4)
    np.testing.assert_array_equal(believed.com, true.com)
    assert _believed_payload(true, RunConfig()) is true
    assert _believed_payload(None, config) is None


def test_the_sensor_noise_reaches_the_world(monkeypatch):
    import eventplan.experiment.runner as runner
    from eventplan.task import load_task

    seen = {}

    class Stop(Exception):
        pass

    def fake_world_config(task, **kwargs):
        seen.update(kwargs)
        raise Stop

    monkeypatch.setattr(runner, "world_config", fake_world_config)
    config = draw_run(2, 0).config
    with pytest.raises(Stop):
        runner.run_task(load_task("carry"), config)
    assert seen == {"seed": config.seed, "joint_noise_rad": config.joint_noise_rad,
                    "camera_noise_m": config.camera_noise_m}
    assert config.joint_noise_rad > 0 and config.camera_noise_m > 0


def test_the_command_prints_everything_then_fails_on_a_failed_run(monkeypatch, tmp_path):
    import eventplan.campaign.execute as execute

    def fake_run_campaign(specs, **options):
        return [_record(0, seed=6), failed_record(specs[1], "KilledWorker: died 3 times")]

    monkeypatch.setattr(execute, "run_campaign", fake_run_campaign)
    result = CliRunner().invoke(main, ["campaign", "--runs", "2", "--seed", "6", "--json",
                                       "--report", str(tmp_path)])
    assert result.exit_code == 1
    assert "error: 1 run(s) failed after 2 retries: index 1" in result.stderr
    data = json.loads(result.stdout)
    assert data["records"][1]["error"] == "KilledWorker: died 3 times"
    assert data["laws"]["time"]["failed"] == 1
    assert json.loads((tmp_path / "campaign.json").read_text())["records"] == data["records"]


def test_records_written_before_the_settled_field_count_as_none_settled():
    old = {k: v for k, v in _record(0).items() if k != "settled"}
    s = summarise([old, _record(1, settled=[{"t_s": 9.0, "transition": "t5", "step": 0,
                                             "errors_m": {"arm2": 2e-3}}])], 2, 5)
    assert (s["laws"]["event"]["settled"], s["laws"]["time"]["settled"]) == (0, 1)
