"""eventplan.report.summary: every figure of a (synthetic) main job checked against its bound.

The synthetic job (:func:`synthetic_job`) has the shape of ``run_main_job``'s data with small
made-up numbers, so the report can be built in well under a second; the page tests
(``test_report_page.py``) use it too. Each test breaks one figure and expects exactly the
check that compares it to fail.
"""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest

from eventplan.experiment.main_job import NET_EXPECTED
from eventplan.report.summary import (
    TIME_BUDGET_S,
    build_summary,
    checks_of,
    failed_lines,
    write_summary,
)


def _net_report(**kw) -> dict:
    base = {"bounded": True, "safe": True, "k_bound": 1, "states": 10, "deadlock": False,
            "deadlock_trace": [], "deadlock_marking": None, "live": True, "reversible": True,
            "home_markings": 10, "unbounded_places": [], "pumping": {}, "queries": [],
            "techniques": {"bounded": "structural-lp", "live": "commoner"}}
    return {**base, **kw}


def _series(duration: float, blocked: bool) -> dict:
    t = np.arange(0.0, duration, 0.05)
    s = np.clip(0.1 * t, 0.0, 0.9)
    force = np.where((t > 5) & (t < 6), 90.0, 0.0) if blocked else np.zeros_like(t)
    nan_s = [None if x > 8.0 else float(y) for x, y in zip(t, s, strict=True)]
    return {"t_s": t.tolist(), "s1": nan_s, "s2": s.tolist(), "force1": force.tolist(),
            "force2": np.zeros_like(t).tolist()}


def _run(scenario: str, law: str, controller: str, code: str, blocked: bool) -> dict:
    block = {"arm": 1, "link": "forearm", "start_s": 1.0, "duration_s": 1.0, "during": "t1@2",
             "at_s": 5.0, "touched": True, "contact_s": 5.1, "event": "t1",
             "synchronised": False, "stop_latency_s": 0.3, "partner_stop_latency_s": None,
             "force_peak_n": 250.0, "force_steady_n": 90.0, "force_bound_n": 129.6,
             "saturated_fraction": 0.0, "speed_after_release_max": 0.45, "v_max": 0.4,
             "tool_gap_drift_m": None, "resumed": True}
    intervals = [{"transition": "t1", "arms": ["arm1"], "start_s": 0.0, "end_s": 4.0},
                 {"transition": "t0", "arms": [], "start_s": 4.0, "end_s": 4.2},
                 {"transition": "t3", "arms": ["arm1", "arm2"], "start_s": 4.2, "end_s": None}]
    record = {"label": f"{scenario} / {law}", "scenario": scenario, "law": law,
              "controller": controller, "code": code, "workpieces": 2,
              "result": {"status": "completed", "reason": None, "success": True,
                         "delivered": 2, "controller": controller, "code": code,
                         "delivery_errors_m": [2e-4, 1e-4], "workpiece_errors_m": [3e-3, 2e-3],
                         "cycle_time_s": [18.0, 18.2], "overlap_s": 9.0, "events": [],
                         "blocks": [block] if blocked else [], "intervals": intervals,
                         "saturated_fraction": 0.0, "sim_time_s": 10.0, "wall_time_s": 8.0,
                         "real_time_factor": 1.25},
              "series": _series(10.0, blocked)}
    if code != "reference":
        record["versus_reference"] = {"events_equal": True, "max_tool_difference_m": 1e-14}
    return record


def synthetic_job() -> dict:
    """A main job's data, small and made up, with every section and every figure's data."""
    s = np.linspace(0.0, 0.5, 41)
    v = np.minimum(0.4, np.sqrt(np.maximum(0.0, 2 * np.minimum(s, 0.5 - s))))
    profile = {"transition": "t1", "arm": "arm1", "from": "idle_1", "to": "above_pick",
               "length_m": 0.5, "v_max": 0.4, "a_max": 1.0, "u_max": 16.0, "case": "A",
               "switch_points": [0.06, 0.08, 0.14, 0.36, 0.42, 0.44],
               "symbolic": {"case": "A", "max_relative_difference": 1e-16,
                            "validity_min": 0.01, "terminal_residuals": ["0", "0"],
                            "terminal_residuals_zero": True},
               "casadi": {"regularisation": "epsilon = 0.00016", "n_intervals": 40,
                          "grid_step": 0.0125, "iterations": 20, "max_switch_deviation": 1e-4,
                          "max_w_deviation": 1e-3, "max_a_deviation": 1e-2,
                          "solve_time_s": 0.1},
               "samples": {"s": s.tolist(), "v_closed_form": v.tolist(),
                           "v_casadi": (v * 1.001).tolist()}}
    certificate = {"transition": "t1", "arm": "arm1", "from": "idle_1", "to": "above_pick",
                   "holding": False, "length_m": 0.5, "stable": True, "kv_min": 4.0,
                   "goal_condition": 34.0, "mass_kg": 21.6, "stall_force_n": 129.6,
                   "force_allowed_n": 167.7, "k_p": 36.0, "k_v": 12.0, "violations": []}
    kps, kvs = np.geomspace(1e-3, 1e5, 12), np.geomspace(1e-2, 1e3, 12)
    region = {"period_s": 1e-3, "delay": 1, "k_p": kps.tolist(), "k_v": kvs.tolist(),
              "stable": [[int(p < 50 * v * v) for p in kps] for v in kvs],
              "boundary": [[1.0, 0.1], [100.0, 1.0], [1e4, 100.0]], "gains": [[36.0, 12.0]]}
    gate = {"passed": True, "folder": "report/generated", "task": "carry", "seconds": 120.0,
            "compile": {"passed": True, "units": {"supervisor": {"passed": True}}},
            "wp": {"passed": True, "proved": 106, "total": 106},
            "mutants": {"passed": True, "mutants": 15, "killed": 13, "kill_rate": 13 / 15,
                        "survivors": ["m1", "m2"]}}
    nets = {
        "reports": {
            "carry-printed": _net_report(deadlock=True, deadlock_trace=["t1", "t2"],
                                         deadlock_marking="{P2: 1}", live=False,
                                         reversible=False),
            "carry-no-feedback": _net_report(bounded=False, safe=False, k_bound=None,
                                             states=None, unbounded_places=["P1"],
                                             pumping={"P1": {"prefix": [], "pump": ["t0"]}}),
            "carry-feedback": _net_report(states=3, queries=[
                {"query": "AG P0 + P1 = 1", "verdict": True, "technique": "state_equation",
                 "trace": [], "marking": None}]),
        },
        "expected": {net: [list(e) for e in exp] for net, exp in NET_EXPECTED.items()},
        "graphs": {"carry-feedback": {"status": "complete", "nodes": ["{P0: 1}", "{P1: 1}",
                                                                     "{P2: 1}"],
                                      "edges": [[0, 1, "t0"], [1, 2, "t1"], [2, 0, "t2"]],
                                      "deadlocks": []},
                   "carry-printed": {"status": "complete", "nodes": ["{P1: 1}", "{P2: 1}"],
                                     "edges": [[0, 1, "t1"]], "deadlocks": [1]}},
    }
    runs = [_run(scenario, law, controller, code, scenario != "nominal")
            for scenario in ("nominal", "block-free")
            for law, controller, code in (("event-based", "event", "reference"),
                                          ("time-based", "time", "reference"),
                                          ("generated C", "event", "generated-c"))]
    return {"task": "carry", "seed": 0, "workers": 2, "nets": nets, "profiles": [profile],
            "certificates": {"motions": [certificate], "region": region},
            "codegen": {"folder": "report/generated", "write_s": 1.0, "gate": gate,
                        "units": [{"role": "controller", "language": "c",
                                   "files": ["ep_carry.h", "ep_carry.c"], "digest": "ab" * 32,
                                   "prefix": "ep_carry"}]},
            "loop_controller_digest": "ab" * 32, "runs": runs,
            "timing": {"parts": [{"name": "nets", "where": "main", "wall_s": 1.0,
                                  "cpu_s": 1.0, "done_at_s": 1.0}],
                       "total_wall_s": 200.0, "total_cpu_s": 380.0}}


def _checks(job) -> dict:
    return {c.name: c for c in checks_of(job)}


def test_the_synthetic_job_passes_and_every_section_has_checks():
    summary = build_summary(synthetic_job())
    assert summary["passed"] is True, failed_lines(summary)
    assert failed_lines(summary) == []
    sections = {c["section"] for c in summary["checks"]}
    assert sections == {"nets", "profiles", "gains", "code", "runs", "time"}
    assert summary["counts"]["failed"] == 0
    assert summary["counts"]["passed"] + summary["counts"]["shown"] == len(summary["checks"])


@pytest.mark.parametrize(("net", "key", "value", "failing"), [
    ("carry-feedback", "live", False, "carry-feedback: live"),
    ("carry-feedback", "safe", False, "carry-feedback: 1-safe"),
    ("carry-feedback", "deadlock", True, "carry-feedback: deadlock-free"),
    ("carry-feedback", "reversible", False, "carry-feedback: reversible"),
    ("carry-printed", "deadlock", False, "carry-printed: deadlocks"),
    ("carry-no-feedback", "bounded", True, "carry-no-feedback: unbounded"),
    ("carry-no-feedback", "unbounded_places", ["P1", "P2"],
     "carry-no-feedback: the unbounded place"),
])
def test_a_net_verdict_other_than_spec_fails_its_check(net, key, value, failing):
    job = synthetic_job()
    job["nets"]["reports"][net][key] = value
    failed = [c.name for c in checks_of(job) if c.passed is False]
    assert failed == [failing]


def test_a_false_query_fails():
    job = synthetic_job()
    job["nets"]["reports"]["carry-feedback"]["queries"][0]["verdict"] = False
    summary = build_summary(job)
    assert failed_lines(summary) == ["nets: carry-feedback: AG P0 + P1 = 1: no (required: yes)"]


@pytest.mark.parametrize(("path", "value", "failing"), [
    (("symbolic", "max_relative_difference"), 1e-6, "closed form = derivation"),
    (("symbolic", "terminal_residuals_zero"), False, "closed form = derivation"),
    (("casadi", "max_switch_deviation"), 0.02, "closed form = CasADi switching points"),
    (("casadi", "max_w_deviation"), 0.05, "closed form = CasADi w(s)"),
])
def test_a_profile_that_disagrees_fails(path, value, failing):
    job = synthetic_job()
    job["profiles"][0][path[0]][path[1]] = value
    failed = [c.name for c in checks_of(job) if c.passed is False]
    assert len(failed) == 1 and failing in failed[0], failed


@pytest.mark.parametrize(("key", "value", "failing"), [
    ("stable", False, "loop stable"), ("k_v", 3.0, "k_v bound"),
    ("goal_condition", -1.0, "goal condition"), ("stall_force_n", 200.0, "stall force"),
])
def test_an_uncertified_gain_fails(key, value, failing):
    job = synthetic_job()
    job["certificates"]["motions"][0][key] = value
    failed = [c.name for c in checks_of(job) if c.passed is False]
    assert failed == [f"t1 arm1 idle_1→above_pick: {failing}"]


def test_a_failed_gate_check_and_another_loop_controller_fail():
    job = synthetic_job()
    job["codegen"]["gate"]["wp"] = {"passed": False, "proved": 100, "total": 106}
    job["loop_controller_digest"] = "cd" * 32
    failed = failed_lines(build_summary(job))
    assert failed == ["code: verify-code: wp: 100/106 goals proved (required: pass)",
                      "code: the closed loop's C controller is the one checked: description "
                      "cdcdcdcdcdcd… (required: = the manifest's controller digest)"]


def test_a_skipped_gate_is_shown_not_failed_and_a_gate_error_fails():
    job = synthetic_job()
    job["codegen"]["gate"] = None
    assert _checks(job)["verify-code"].passed is None
    job["codegen"] = {"error": "InputError: frama-c is missing", "folder": "x", "units": [],
                      "gate": None}
    assert failed_lines(build_summary(job))[0] == (
        "code: generate and verify-code: InputError: frama-c is missing (required: runs)")


def test_the_event_based_law_is_held_to_its_bounds_and_the_baseline_is_shown():
    job = synthetic_job()
    for run in job["runs"]:
        if run["scenario"] == "block-free":
            run["result"]["blocks"][0]["force_steady_n"] = 140.0  # above the 129.6 N bound
            run["result"]["saturated_fraction"] = 0.01
    checks = _checks(job)
    for law in ("event-based", "generated C"):
        assert checks[f"block-free / {law}: steady contact force"].passed is False
        assert checks[f"block-free / {law}: no torque saturated"].passed is False
    assert checks["block-free / time-based: steady contact force"].passed is None
    assert checks["block-free / time-based: no torque saturated"].passed is None
    assert checks["block-free / event-based: speed after release"].passed is None


def test_the_tool_gap_of_a_synchronised_block_is_held_to_2_mm_for_the_method_only():
    job = synthetic_job()
    for run in job["runs"]:
        if run["scenario"] == "block-free":
            run["result"]["blocks"][0].update(synchronised=True, tool_gap_drift_m=1.9e-3)
    checks = _checks(job)
    assert checks["block-free / event-based: tool gap drift"].passed is True
    assert checks["block-free / time-based: tool gap drift"].passed is None
    for run in job["runs"]:
        if run["scenario"] == "block-free":
            run["result"]["blocks"][0]["tool_gap_drift_m"] = 2.1e-3
    checks = _checks(job)
    assert checks["block-free / event-based: tool gap drift"].passed is False
    assert checks["block-free / generated C: tool gap drift"].passed is False
    assert checks["block-free / time-based: tool gap drift"].passed is None


@pytest.mark.parametrize("breakage", ["undelivered", "no overlap", "not resumed",
                                      "events differ", "tools apart", "run raised"])
def test_a_broken_run_fails_its_check(breakage):
    job = synthetic_job()
    runs = {r["label"]: r for r in job["runs"]}
    event, generated = runs["nominal / event-based"], runs["block-free / generated C"]
    if breakage == "undelivered":
        event["result"]["success"] = False
    elif breakage == "no overlap":
        event["result"]["overlap_s"] = 0.0
    elif breakage == "not resumed":
        generated["result"]["blocks"][0]["resumed"] = False
    elif breakage == "events differ":
        generated["versus_reference"]["events_equal"] = False
    elif breakage == "tools apart":
        generated["versus_reference"]["max_tool_difference_m"] = 1e-6
    else:
        job["runs"][0] = {"label": "nominal / event-based", "scenario": "nominal",
                          "law": "event-based", "error": "RuntimeError: boom"}
    failed = failed_lines(build_summary(job))
    assert len(failed) == 1, failed


def test_the_time_budget_is_recorded_not_failed():
    job = synthetic_job()
    job["timing"]["total_wall_s"] = 2 * TIME_BUDGET_S
    checks = _checks(job)
    assert checks["the whole job's wall time"].passed is None
    assert "OVER" in checks["the whole job's wall time"].bound
    assert checks["the whole job's CPU time / 2 cores"].value == "190 s (380 CPU s)"


def test_summary_json_is_strict_and_keeps_every_figure(tmp_path):
    job = synthetic_job()
    job["profiles"][0]["casadi"]["cost"] = float("inf")
    job["profiles"][0]["casadi"]["odd"] = float("nan")
    path = write_summary(build_summary(job), tmp_path)
    text = path.read_text()
    assert "NaN" not in text and "Infinity" not in text
    data = json.loads(text)
    assert data["job"]["profiles"][0]["casadi"]["cost"] == "inf"
    assert data["job"]["profiles"][0]["casadi"]["odd"] is None
    assert data["job"]["runs"][0]["series"]["t_s"][:2] == [0.0, 0.05]
    assert copy.deepcopy(data["checks"]) == build_summary(job)["checks"]


def test_a_step_that_raised_is_a_failed_check_of_its_section():
    job = synthetic_job()
    job["errors"] = [{"section": "certificates", "error": "TaskError: no pose"}]
    job["certificates"] = {"motions": []}
    summary = build_summary(job)
    assert failed_lines(summary) == [
        "gains: certificates: the step: TaskError: no pose (required: runs)"]
