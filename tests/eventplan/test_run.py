"""`eventplan run` and the closed loop: the carry task carried, blocked and resumed."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import Phase, example, given, settings
from hypothesis import strategies as st

from eventplan.campaign.draw import CampaignRanges, draw_run
from eventplan.cli import main
from eventplan.controller.law import speed_bound
from eventplan.experiment.blocks import Block, parse_block
from eventplan.experiment.runner import RunConfig, run_task
from eventplan.experiment.scenarios import SCENARIOS
from eventplan.task import load_task
from petrikit.analysis.reachability import explore


@pytest.fixture(scope="module")
def runner():
    return CliRunner()


def test_list_names_every_scenario(runner):
    result = runner.invoke(main, ["run", "--list"])
    assert result.exit_code == 0
    names = [line.split()[0] for line in result.output.splitlines()]
    assert names == ["nominal", "block-free", "block-free-long", "block-free-upper-arm",
                     "block-free-wrist", "block-sync"]


@pytest.mark.parametrize(("args", "code", "message"), [
    (["--block", "3:forearm:1:1"], 1,
     "error: --block '3:forearm:1:1': block arm 3 should be 1 or 2\n"),
    (["--block", "1:knee:1:1"], 1, "error: --block '1:knee:1:1': block link 'knee' should be one "
                                   "of upper_arm, forearm, wrist\n"),
    (["--block", "1:forearm:nan:1"], 1, "error: --block '1:forearm:nan:1': block start nan s "
                                        "should be a finite number >= 0\n"),
    (["--block", "1:forearm:2"], 1, "error: --block '1:forearm:2' should be "
                                    "ARM:LINK:START:DURATION, e.g. 1:forearm:2.5:1\n"),
    (["--block", "1:forearm:2:1e9"], 1, "error: --block '1:forearm:2:1e9': block duration "
                                        "1000000000.0 s should be at most 600 s\n"),
    (["--block", "1:forearm:1e308:1"], 1, "error: --block '1:forearm:1e308:1': start 1e+308 s "
                                          "is not before the run's time limit --max-time 600 s\n"),
    (["--scenario", "teleport"], 1, "error: unknown scenario 'teleport'; known: nominal, "),
    (["--task", "/no/such.toml"], 1, "error: /no/such.toml: cannot read the task file"),
    (["--workpieces", "0"], 2, "Invalid value for '--workpieces'"),
    (["--seed", "-1"], 2, "Invalid value for '--seed'"),
])
def test_bad_input_is_one_line_and_bad_usage_exit_2(runner, args, code, message):
    result = runner.invoke(main, ["run", *args])
    assert result.exit_code == code, result.output
    assert message in result.output
    assert "Traceback" not in result.output
    if code == 1:
        assert result.output.count("\n") == 1


def test_a_block_is_parsed():
    assert parse_block("2:wrist:3.5:60") == Block(2, "wrist", 3.5, 60.0)



@pytest.fixture(scope="module")
def nominal():
    return run_task(load_task("carry"), RunConfig(workpieces=2, seed=3))


@pytest.mark.sim
@pytest.mark.slow
def test_nominal_carries_every_workpiece_along_a_path_of_the_graph(nominal):
    r = nominal
    assert r.success and r.delivered == 2 and str(r.status) == "completed"
    assert all(e <= 5e-3 for e in r.delivery_errors_m)
    assert r.overlap_s > 1.0  # arm 1 fetches the next while arm 2 delivers
    assert r.saturated_fraction == 0.0
    net = load_task("carry", check_reach=False, certify_gains=False).net
    graph = explore(net)
    state = graph.index_of(net.initial_marking)
    for event in r.events:
        targets = dict(graph.successors(state))
        state = targets[event["transition"]]  # a KeyError would be a firing off the graph
        marking = net.marking(event["marking"])
        assert graph.index_of(marking) == state
    fired = [e["transition"] for e in r.events]
    assert fired[:4] == ["t1", "t2", "t3", "t0"] and fired.count("t7") == 2
    data = json.loads(json.dumps(r.to_dict(), allow_nan=False))
    assert data["delivered"] == 2 and len(data["cycle_time_s"]) == 2


@pytest.mark.sim
@pytest.mark.slow
def test_a_free_block_stops_one_arm_and_the_other_goes_on():
    r = run_task(load_task("carry"), RunConfig(
        workpieces=2, blocks=SCENARIOS["block-free"].blocks))
    assert r.success and r.saturated_fraction == 0.0
    (block,) = r.blocks
    assert block["touched"] and block["event"] == "t1" and not block["synchronised"]
    assert block["resumed"]
    # it leaned on the stick without moving it: 0.11 mm steady, after an impact that shoved
    # the stick 7 mm out of its hand for 0.2 s (the time-based arm: 45 mm steady)
    assert block["stick_held"] and block["stick_yield_peak_m"] > 1e-3
    assert block["force_steady_n"] <= block["force_bound_n"]
    # the same contact as a force at the tool, against the path (measured 57.1 N of 129.6)
    assert 20.0 < block["force_tool_steady_n"] <= block["force_bound_n"]
    start, end = block["contact_s"], block["at_s"] + block["duration_s"]
    # arm 2 went on with its own events (the delivery) while arm 1 was blocked
    arm2 = [i for i in r.intervals if i["arms"] == ["arm2"] and i["start_s"] < end
            and (i["end_s"] or r.sim_time_s) > start]
    assert arm2, r.intervals
    t = r.trace["t_s"]
    during = (t > start) & (t < end)
    assert np.nanmax(r.trace["speed2"][during]) > 0.05
    # issue 9: the arm leans on the stick until it has slid out (measured 20.69 s, nominal
    # end 19.77 s); let go 147 mm beside its path, it returns to it and goes on along it no
    # faster than its bounded velocity reference plus the bias (0.430 m/s; eq. 6 as printed
    # sprang back at 0.497 m/s), and along the path at the planned v_m + k0 / k_v
    row = load_task("carry", check_reach=False, certify_gains=False).events["t1"]
    bound, bias = speed_bound(row.limits, row.gains, row.bias), row.bias.k0 / row.gains.k_v
    assert block["release_s"] > end
    assert block["speed_after_release_max"] <= bound + bias + 2e-3
    assert block["path_speed_after_release_max"] <= row.limits.v_max + bias + 2e-3
    # shoved sideways, it creeps along the stick and settles (1.7 mm/s at release): it never
    # gets under the 1 mm/s of a stop while it touches (docs/experiment.md)
    assert block["slowest_touching_m_s"] < 5e-3


@pytest.mark.sim
@pytest.mark.slow
@pytest.mark.parametrize("block", [
    Block(2, "forearm", 2.0, 1.0, during="t3"),   # block-sync
    Block(1, "forearm", 1.0, 1.0, during="t3"),   # as the group sets off, arm 1 barely moving
], ids=["block-sync", "setting-off"])
def test_a_synchronised_block_stops_both_arms_and_both_resume(block):
    """Both arms stop, the tools keep their gap within 2 mm (issue 9 §2), nothing saturates.

    Measured: drift 0.88 and 0.21 mm with the follow rule (1.13 and 1.56 mm without), no
    torque saturated. With the stick aimed where the
    link's velocity pointed, the second block shoved arm 1 back and aside: 19 mm of drift,
    255 N at the torque limit (docs/experiment.md); here it runs into a stick at rest.
    """
    r = run_task(load_task("carry"), RunConfig(workpieces=1, blocks=(block,)))
    assert r.success
    (measured,) = r.blocks
    assert measured["touched"] and measured["event"] == "t3" and measured["synchronised"]
    assert measured["resumed"]
    assert measured["contact_s"] >= measured["at_s"]  # the stick was in place first
    assert measured["stick_held"]  # 0.07 and 0.10 mm steady off the hand's point
    assert not measured["struck_moving_in"]
    assert measured["stop_latency_s"] is not None
    assert measured["partner_stop_latency_s"] is not None
    assert measured["force_steady_n"] > 20.0
    if block.link == "forearm" and block.arm == 2:
        # the blocked pacer presses with eq. 6-7's bounded stall force (74 N of 149 N)
        assert measured["force_steady_n"] < measured["force_bound_n"]
    # at the tool, against the path, under the bound for either arm (arm 1's forearm: 108 N
    # at the contact against a 97 N tool bound, 62.3 N at the tool)
    assert 0.0 < measured["force_tool_steady_n"] <= measured["force_bound_n"]
    assert measured["tool_gap_drift_m"] < 2e-3
    assert r.saturated_fraction == 0.0
    t = r.trace["t_s"]
    end = measured["at_s"] + measured["duration_s"]
    resting = (t > end + 0.1) & (t < end + 0.3)  # against the stick, before it leaves
    assert resting.sum() >= 15
    blocked, free = ("speed2", "speed1") if block.arm == 2 else ("speed1", "speed2")
    assert np.max(r.trace[blocked][resting]) < 5e-3  # the blocked arm stands
    assert np.max(r.trace[free][resting]) < 5e-3  # and so does its free partner


@pytest.mark.sim
@pytest.mark.slow
@pytest.mark.parametrize("block", [
    Block(1, "upper_arm", 5.0, 1.7, during="t3"),
    Block(2, "forearm", 12.457, 2.447),
], ids=["arm1-upper-late", "arm2-forearm-late"])
def test_late_in_t3_the_follower_keeps_the_tools_gap(block):
    """Blocks late in t3, which pushed the blocked arm off its path with the free partner
    on its own (5.09 and 2.08 mm before the follow rule, 2026-12-17): the partner follows
    the leader's error and the gap stays within 2 mm (issue 9 §2), impact included.

    Measured with the rule: 0.33 and 0.40 mm.
    """
    r = run_task(load_task("carry"), RunConfig(workpieces=1, blocks=(block,),
                                               max_time_s=120.0))
    assert r.success, r.reason
    (measured,) = r.blocks
    assert measured["touched"] and measured["event"] == "t3" and measured["synchronised"]
    assert measured["resumed"]
    assert measured["tool_gap_drift_m"] < 2e-3
    assert 0.0 < measured["force_tool_steady_n"] <= measured["force_bound_n"]
    assert r.saturated_fraction == 0.0


@pytest.mark.sim
@pytest.mark.slow
def test_a_leader_ahead_along_its_path_does_not_stall_the_synchronised_move():
    """Campaign seed 1, run 2 (its payload 4.5 % heavier in the controller's model, joint and
    camera noise, arm 2's upper arm blocked at 12.4 s for 5.3 s): after the block arm 1 ran
    1.9 mm ahead of the common reference along its path; when the followers copied that lead
    (the whole error, before 2026-12-17 late), arm 2 was drawn back along its own path, held
    the common reference, and t3 stalled with both tools 5 mm short until the time limit.
    Since then a lead along the path makes no arm the leader (only a push across it does),
    and a follower's progress is measured at its shifted point: t3 completes and the
    workpiece is delivered, at 29.1 s, as with no follow rule at all.

    The same run kept the tools' gap only to 6.68 mm while the stick held: the blocked
    pacer's measured s jittered with the joint noise, the cap let go in 72 % of the cycles
    and each fed the field's acceleration forward to arm 1. Given the progress estimate
    (``sync.estimate_progress``) the cap holds, and the gap stays within 2 mm."""
    spec = draw_run(1, 2, CampaignRanges(max_time_s=90.0, block_duration_s=(0.5, 20.0)))
    assert spec.config.payload_mass_error == pytest.approx(0.0451, abs=1e-4)
    assert spec.config.joint_noise_rad == pytest.approx(9.8e-5, abs=1e-6)
    r = run_task(load_task("carry"), replace(spec.config, max_time_s=40.0))
    assert r.success, r.reason
    assert r.sim_time_s < 30.0
    (block,) = r.blocks
    assert block["event"] == "t3" and block["stick_held"]
    assert block["tool_gap_drift_m"] < 2e-3


@pytest.mark.sim
@pytest.mark.slow
@pytest.mark.parametrize("index", [10, 18])
def test_joint_noise_does_not_let_the_cap_go_under_a_synchronised_block(index):
    """Campaign seed 1, run 10 (arm 1's forearm blocked in t3, the stick held, 7.7e-5 rad of
    joint noise) and run 18 (arm 2's upper arm, the stick gives way, 8.6e-6 rad): on the raw
    measured s they drifted 4.52 and 2.81 mm, 0.56 and 0.35 mm given the progress estimate
    (docs/experiment.md, "The progress estimate")."""
    spec = draw_run(1, index, CampaignRanges(max_time_s=90.0, block_duration_s=(0.5, 20.0)))
    assert spec.config.joint_noise_rad > 5e-6
    r = run_task(load_task("carry"), replace(spec.config, max_time_s=45.0))
    assert r.success, r.reason
    (block,) = r.blocks
    assert block["event"] == "t3" and block["resumed"]
    assert block["tool_gap_drift_m"] < 2e-3


def _assert_ridden_out(arm: int, link: str, start: float, duration: float) -> dict:
    """One random block's run (issue 9 §6): it completes and the blocked event resumes, the
    steady force stays under the analysis' bound, no torque saturates, every firing is a
    graph edge, and where the stick held a synchronised pair the tools kept their gap.

    Returns
    -------
    dict
        The block's record.
    """
    r = run_task(load_task("carry"), RunConfig(workpieces=1, blocks=(
        Block(arm, link, start, duration),), max_time_s=start + duration + 60.0))
    assert r.success, r.reason
    (block,) = r.blocks
    if block["touched"] and block["event"] is not None:
        assert block["resumed"]
    # Every block is asked the stall force and the gap, a stick that met the arm on its way
    # in too: its hand stops it at the touch (and the aim checks its way in), so the arm then
    # runs into a stick at rest. Before both, arm 1's upper arm at 12.711 s and arm 2's at
    # 8.07 s for 39 s (this test's draws) were struck: 4.59 and 12.6 mm of gap drift, the
    # second knocked clear with no steady force (docs/experiment.md, "The stick's way in").
    if block["touched"] and block["force_bound_n"] is not None:
        # The analysis' bound is a force at the tool along the path; the contact force on a
        # link nearer the shoulder is larger for the same joint torques (arm 2's upper arm
        # in t3: 218 N against the 149 N bound), so the contact's joint torques are compared
        # as a force at the tool, on every link (measured 1 s into t3: 37.5-91.5 N against
        # bounds of 97-149 N). The stick's planned aim puts it in place before the link
        # arrives, so the stick hand does not push on the arm.
        assert block["force_tool_steady_n"] <= block["force_bound_n"]
        if block["stick_held"] and block["stop_latency_s"]:
            # stopped by the stick after the contact: it presses against its path. Not so
            # for an arm touched at rest (stop latency 0) that its event then drives along
            # the stick: arm 2's upper arm touched idle at 5.0 s for 12.5 s presses the
            # link with up to 200 N while t3 moves it on at 0.05-0.1 m/s, with no force at
            # the tool against its path (a draw of the long test, the same at 2672fe5)
            assert block["force_tool_steady_n"] > 0.0
    # Found by this test before the stick was aimed from the arm's plan (arm 1's forearm at
    # 7.66 s for 1.93 s, in t3): the stick shoved the pacer back at up to 0.22 m/s with 255 N,
    # at the torque limit for 0.44 % of the run (eventplan/experiment/stick_aim.py).
    assert r.saturated_fraction == 0.0
    if block["synchronised"]:
        # Issue 9's 2 mm while the arm is blocked (the follow rule, eventplan.controller.sync),
        # from IMPACT_S after contact, whether the stick held or gave way. Where an upper arm
        # pressed over the hand's 200 N it pushed the stick back 5-50 mm and ran ahead of
        # its partner along its path: 4.69 mm of drift for the long example below while the
        # rule followed the error across the path only (docs/experiment.md).
        assert block["tool_gap_drift_held_m"] < 2e-3
        assert block["tool_gap_drift_m"] < 6e-3
    net = load_task("carry", check_reach=False, certify_gains=False).net
    graph = explore(net)
    state = graph.index_of(net.initial_marking)
    for event in r.events:
        state = dict(graph.successors(state))[event["transition"]]
    return block


@pytest.mark.sim
@pytest.mark.slow
@settings(max_examples=2, deadline=None, derandomize=True,
          phases=[Phase.explicit, Phase.generate])
@given(arm=st.sampled_from([1, 2]), link=st.sampled_from(["upper_arm", "forearm", "wrist"]),
       start=st.floats(3.0, 14.0), duration=st.floats(0.2, 3.0))
@example(arm=1, link="forearm", start=7.65721977623024, duration=1.930605065528153)
@example(arm=2, link="upper_arm", start=11.771961092880158, duration=2.764174245470706)
@example(arm=1, link="upper_arm", start=12.711, duration=1.692)
def test_any_block_is_ridden_out_by_the_event_based_law(arm, link, start, duration):
    """Random short blocks (issue 9 §6, :func:`_assert_ridden_out`).

    Two drawn examples of about 30 s each, without shrinking (a failing run is reported as
    drawn, not minimised for minutes), derandomised: the same two on every machine, so
    that CI's verdict is this code's, not the draw's (random draws found the three cases
    above, which stay as explicit examples).
    """
    _assert_ridden_out(arm, link, start, duration)


@pytest.mark.sim
@pytest.mark.slow
@settings(max_examples=2, deadline=None, derandomize=True,
          phases=[Phase.explicit, Phase.generate])
@given(arm=st.sampled_from([1, 2]), link=st.sampled_from(["upper_arm", "forearm", "wrist"]),
       start=st.floats(3.0, 14.0), duration=st.floats(3.0, 60.0))
@example(arm=2, link="upper_arm", start=7.343, duration=5.752)
@example(arm=1, link="forearm", start=9.411, duration=54.853)
def test_any_long_block_is_ridden_out_by_the_event_based_law(arm, link, start, duration):
    """Random blocks of up to 60 s (issue 9 §6's slow set, :func:`_assert_ridden_out`): two
    drawn, derandomised (hypothesis seeds the draw from the test's source: the first is its
    simplest example, a 3 s block at 3 s), 20-95 s of simulated time each.

    The examples were drawn by a sweep (``random.Random(7)``, 6 long blocks). Arm 2's upper
    arm in t3 presses the stick back out of its 200 N hand (23 mm steady, up to 27 mm) and
    goes on at 0.03-0.10 m/s, ahead of its partner along its path by 4.6 mm: the record says
    the stick gave way. Arm 1's forearm holds both arms still in t3 for 55 s (57 N at the
    tool against the 97 N bound, gap drift 0.40 mm, 0.11 mm from the impact on).
    """
    block = _assert_ridden_out(arm, link, start, duration)
    if (arm, link, start, duration) == (2, "upper_arm", 7.343, 5.752):
        # the stick gave way, and the gap held (1.02 mm; 4.69 mm before the followers took
        # the part of the leader's error along its path)
        assert not block["stick_held"] and block["stick_yield_steady_m"] > 5e-3
        assert block["stop_latency_s"] is None
        assert block["tool_gap_drift_m"] < 2e-3


@pytest.mark.sim
@pytest.mark.slow
def test_a_stick_first_touching_an_idle_arm_is_the_block_of_the_event_that_meets_it():
    """Found by a sweep (``random.Random(31)``): the stick put against arm 2's upper arm at
    4.07 s, while the arm held its idle pose; t3 starts at 5.94 s and the arm moves into it.
    The record named no event (the first contact's), so this synchronised block's tool gap
    went unmeasured. It is t3's block now, from the contact in t3 on: the arm pushes the
    stick out of its 200 N hand (14.5 mm steady) and runs up to 9.8 mm ahead of its
    reference along its path. The gap drifted 11.6 mm while the follow rule took the error
    across the path only; with the whole error, 1.35 mm (docs/experiment.md, "The follow
    rule")."""
    r = run_task(load_task("carry"), RunConfig(workpieces=1, max_time_s=60.0,
                                               blocks=(Block(2, "upper_arm", 4.067, 10.718),)))
    assert r.success, r.reason
    (block,) = r.blocks
    # t3 starts as t2 (arm 1's fetch) completes
    t3_start = next(e["t_s"] for e in r.events if e["transition"] == "t2")
    assert block["event"] == "t3" and block["synchronised"] and block["resumed"]
    assert block["contact_s"] >= t3_start
    assert not block["stick_held"]
    assert block["tool_gap_drift_m"] < 2e-3
    assert r.saturated_fraction == 0.0


@pytest.mark.sim
@pytest.mark.slow
def test_a_block_past_the_last_delivery_keeps_the_run_until_its_event_completes():
    """Found by a sweep (``random.Random(31)``): arm 1's forearm blocked in t6, its way back,
    from 16.04 s for 11 s. The last delivery (t7) came at 22.16 s and the run ended there with
    the arm still pinned, ``resumed`` false. The run now completes when no arm's event still
    runs: t6 resumes once the stick is gone and completes, after the delivery."""
    r = run_task(load_task("carry"), RunConfig(workpieces=1, max_time_s=60.0,
                                               blocks=(Block(1, "forearm", 16.038, 11.038),)))
    assert r.success, r.reason
    (block,) = r.blocks
    assert block["touched"] and block["event"] == "t6" and block["resumed"]
    fired = [e["transition"] for e in r.events]
    assert fired[-2:] == ["t7", "t6"]
    assert r.events[-1]["t_s"] > block["release_s"] > 16.038 + 11.038
    assert r.saturated_fraction == 0.0


@pytest.mark.sim
@pytest.mark.slow
def test_the_stick_s_hand_stops_at_a_touch_instead_of_striking_the_link():
    """Found by a sweep (``random.Random(18)``, 2 workpieces): the stick put against arm 1's
    forearm while the arm stood at the end of t1 came in as t2 set off, and struck the
    forearm at 341 N, knocking the tool to 1.05 m/s (t2's v_max 0.1 m/s). Its hand now stops
    the stick at the first touch (``StickPush.stop_at_contact``): the arm goes on in t2, away
    from it, no faster than the law's bound, with no torque saturated and no filtered
    contact force over 1 N (``touched`` false)."""
    block = Block(1, "forearm", 21.84, 15.296)
    r = run_task(load_task("carry"), RunConfig(workpieces=2, max_time_s=24.0, blocks=(block,)))
    (measured,) = r.blocks
    assert not measured["touched"] and measured["force_peak_n"] < 1.0
    t = r.trace["t_s"]
    window = (t > block.start_s - 0.5) & (t < block.start_s + 2.0)  # the stick's way in
    assert window.sum() > 200  # sampled every 10 ms
    row = load_task("carry", check_reach=False, certify_gains=False).events["t2"]
    bound = speed_bound(row.limits, row.gains, row.bias) + row.bias.k0 / row.gains.k_v
    assert np.max(r.trace["speed1"][window]) <= bound + 2e-3
    assert r.saturated_fraction == 0.0


@pytest.mark.sim
def test_the_report_writes_its_figures_and_data(runner, tmp_path):
    result = runner.invoke(main, ["run", "--max-time", "2", "--workpieces", "1", "--block",
                                  "1:forearm:1:0.5", "--report", str(tmp_path / "rep"), "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["status"] == "time_limit" and data["reason"].startswith("the simulated time")
    for name in ("progress.png", "force.png", "gantt.png"):
        assert (tmp_path / "rep" / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert json.loads((tmp_path / "rep" / "run.json").read_text()) == data
    trace = np.load(tmp_path / "rep" / "trace.npz")
    assert len(trace["t_s"]) == 200 and json.loads(str(trace["events"])) == data["events"]


@pytest.mark.parametrize("args", [["--block", "1:knee:1:1"], ["--task", "/no/such.toml"]])
def test_bad_input_writes_nothing(runner, tmp_path, args):
    result = runner.invoke(main, ["run", *args, "--report", str(tmp_path / "rep")])
    assert result.exit_code == 1
    assert not (tmp_path / "rep").exists()


@pytest.mark.sim
@pytest.mark.slow
def test_a_block_on_an_arm_between_events_has_no_event_to_resume():
    """Arm 2 holds its idle pose until t3: a stick put against its upper arm then blocks no
    event, so the record says so (``event`` and ``resumed`` null), not that a blocked event
    failed to resume. (The stick's tip reaches the link's surface at its hand's 0.5 m/s:
    225 N peak. The forearm at 2.0 s, used before 2026-12-18, gave no contact over 1 N once
    the hand stopped at a touch: the stick's side met the forearm 60 mm before the point it
    was aimed at, and had shoved it on.)"""
    from eventplan.commands.run import format_run

    r = run_task(load_task("carry"), RunConfig(workpieces=1, max_time_s=5.0,
                                               blocks=(Block(2, "upper_arm", 4.067, 0.9),)))
    (block,) = r.blocks
    assert block["touched"] and block["event"] is None and block["resumed"] is None
    assert block["force_peak_n"] > 1.0
    data = r.to_dict()
    line = format_run(data).splitlines()[-1]
    assert "while the arm held its pose (no event running)" in line
    assert ", resumed -, the stick held (" in line and line.endswith(" mm off its hand)")
    # the text of a stick pushed out of its hand (as arm 2's upper arm in t3 does)
    data["blocks"][0] |= {"stick_held": False, "stick_yield_steady_m": 0.0234,
                          "stick_yield_peak_m": 0.0275}
    assert format_run(data).splitlines()[-1].endswith(
        ", the stick gave way: the arm pushed it 23 mm off its hand (steady; peak 28 mm)")
    # a record written before the stick's fields: no stick clause
    for key in ("stick_held", "stick_yield_steady_m", "stick_yield_peak_m"):
        del data["blocks"][0][key]
    assert format_run(data).splitlines()[-1].endswith("resumed -")
