"""eventplan.experiment.main_job: the main job's steps on the carry task, each alone.

The closed-loop runs and the gate are exercised end to end by ``test_demo.py`` (slow); here
the quick steps run for real and the run bookkeeping on made-up results.
"""

from __future__ import annotations

import numpy as np
import pytest

from eventplan.experiment import main_job
from eventplan.experiment.main_job import (
    DEMO_RUNS,
    DemoRun,
    certificate_section,
    net_section,
    profile_section,
    run_section,
)
from eventplan.experiment.runner import CodeKind, ControllerKind, RunResult, RunStatus
from eventplan.report.summary import checks_of
from eventplan.task import load_task
from trajgen.ocp import CHECK_INTERVALS


@pytest.fixture(scope="module")
def task():
    return load_task("carry")


def test_the_runs_are_three_scenarios_by_three_laws():
    assert {(r.scenario, r.law) for r in DEMO_RUNS} == {
        (s, law) for s in ("nominal", "block-free", "block-sync")
        for law in ("event-based", "time-based", "generated C")}
    assert len(DEMO_RUNS) == 9
    # block-free's block comes in the second fetch: it needs a second workpiece
    assert all(r.workpieces == 2 for r in DEMO_RUNS if r.scenario == "block-free")


def test_the_nets_section_passes_and_has_the_graphs():
    nets = net_section()
    checks = checks_of({"nets": nets})
    assert checks and all(c.passed for c in checks), [c for c in checks if not c.passed]
    assert set(nets["graphs"]) == {"carry-printed", "carry-feedback"}  # the bounded ones
    printed = nets["graphs"]["carry-printed"]
    assert len(printed["nodes"]) == 10 and len(printed["deadlocks"]) == 1
    assert len(nets["graphs"]["carry-feedback"]["nodes"]) == 26
    names = {c.name for c in checks}
    assert {"carry-feedback: AG P0 + P1 = 1", "carry-feedback: 1-safe",
            "carry-feedback: deadlock-free", "carry-printed: deadlocks",
            "carry-no-feedback: unbounded"} <= names


@pytest.mark.casadi
def test_every_motion_s_profile_agrees_with_the_derivation_and_casadi(task):
    profiles = profile_section(task)
    assert len(profiles) == 7
    checks = checks_of({"profiles": profiles})
    assert len(checks) == 3 * len(profiles)
    assert all(c.passed for c in checks), [c for c in checks if not c.passed]
    for p in profiles:
        assert p["symbolic"]["terminal_residuals_zero"] is True
        assert len(p["samples"]["s"]) == CHECK_INTERVALS + 1


def test_a_wrong_closed_form_is_caught_by_the_derivation(task, monkeypatch):
    """Break the planner's arc lengths: the derivation's numbers no longer agree."""
    import dataclasses

    from trajgen.profile import plan_profile

    motion = main_job._motions(task)[0]
    limits = task.events[motion.transition].limits
    good = plan_profile(motion.length_m, limits.v_max, limits.a_max, limits.u_max)
    bad = dataclasses.replace(good, arc_lengths=(good.arc_lengths[0] * 1.01,
                                                 *good.arc_lengths[1:]))
    check = main_job._symbolic_check(motion.length_m, limits.v_max, limits.a_max,
                                     limits.u_max, bad)
    assert check["max_relative_difference"] > 1e-4
    good_check = main_job._symbolic_check(motion.length_m, limits.v_max, limits.a_max,
                                          limits.u_max, good)
    assert good_check["max_relative_difference"] < 1e-12


def test_every_motion_is_certified_and_the_region_holds_the_gains(task):
    certificates = certificate_section(task)
    checks = checks_of({"certificates": certificates})
    assert len(checks) == 4 * len(certificates["motions"]) == 28
    assert all(c.passed for c in checks)
    region = certificates["region"]
    stable = np.array(region["stable"])
    kps, kvs = np.array(region["k_p"]), np.array(region["k_v"])
    for k_p, k_v in region["gains"]:  # every gain pair lies in the sampled stable set
        i, j = np.searchsorted(kvs, k_v), np.searchsorted(kps, k_p)
        assert stable[min(i, len(kvs) - 1), min(j, len(kps) - 1)] == 1
    assert 0 < stable.sum() < stable.size


def _result(events, tool_offset=0.0, code=CodeKind.REFERENCE, n=23):
    t = np.arange(n) * 0.01
    trace = {"t_s": t, "s1": np.linspace(0, 1, n), "s2": np.full(n, np.nan),
             "speed1": t, "speed2": t, "force1": np.where(t > 0.1, 5.0, 0.0),
             "force2": -t}
    trace.update({f"tool{a}_{x}": np.full(n, 0.5 + tool_offset) for a in (1, 2)
                  for x in "xyz"})
    return RunResult(status=RunStatus.COMPLETED, reason=None, success=True, delivered=1,
                     delivery_errors_m=(1e-4,), workpiece_errors_m=(2e-3,),
                     cycle_time_s=(18.0,), overlap_s=3.0,
                     events=tuple({"t_s": x, "transition": f"t{i}"}
                                  for i, x in enumerate(events)),
                     blocks=(), intervals=(), trace=trace, saturated_fraction=0.0,
                     sim_time_s=0.22, wall_time_s=0.1, controller=ControllerKind.EVENT,
                     code=code)


def test_the_generated_run_is_compared_with_the_reference_run():
    reference = DemoRun("nominal", ControllerKind.EVENT, 1)
    generated = DemoRun("nominal", ControllerKind.EVENT, 1, CodeKind.GENERATED_C)
    same = run_section([(reference, _result([0.0, 1.0])),
                        (generated, _result([0.0, 1.0], 1e-12, CodeKind.GENERATED_C))])
    assert "versus_reference" not in same[0]
    assert same[1]["versus_reference"]["events_equal"] is True
    assert same[1]["versus_reference"]["max_tool_difference_m"] == pytest.approx(1e-12)
    moved = run_section([(reference, _result([0.0, 1.0])),
                         (generated, _result([0.0, 1.5], 0.0, CodeKind.GENERATED_C))])
    assert moved[1]["versus_reference"]["events_equal"] is False
    shorter = run_section([(reference, _result([0.0])),
                           (generated, _result([0.0], 0.0, CodeKind.GENERATED_C, n=20))])
    assert shorter[1]["versus_reference"]["max_tool_difference_m"] is None


def test_the_series_keep_every_fifth_sample_and_each_window_s_largest_force():
    series = run_section([(DemoRun("nominal", ControllerKind.EVENT, 1),
                           _result([0.0]))])[0]["series"]
    assert series["t_s"] == pytest.approx(list(np.arange(0, 23, 5) * 0.01))
    assert series["s2"] == [None] * 5  # NaN (no path) is null in JSON
    assert series["force2"] == pytest.approx([0.04, 0.09, 0.14, 0.19, 0.22])  # |min| kept
    assert series["force1"][2] == 5.0  # window 10..14 holds t = 0.11 s > 0.1 s


def test_the_table_shows_how_far_the_stick_was_pushed_out_of_its_hand():
    block = {"stop_latency_s": None, "force_peak_n": 223.8, "force_steady_n": 220.4,
             "force_bound_n": 129.6, "speed_after_release_max": 0.824, "resumed": True,
             "stick_yield_steady_m": 0.045227}
    run = {"success": True, "delivered": 2, "cycle_time_s": [20.8], "overlap_s": 11.3,
           "saturated_fraction": 0.0, "blocks": [block]}
    header, _, blocked, nominal = main_job.format_runs(
        [("block-free / time-based", run), ("nominal / time-based", run | {"blocks": []})]
    ).splitlines()
    assert header.split()[-3:] == ["resumed", "stick", "mm"]
    assert blocked.split()[-2:] == ["yes", "45"]
    assert nominal.split()[-2:] == ["-", "-"]
    assert len({len(header), len(blocked), len(nominal)}) == 1  # fixed width
