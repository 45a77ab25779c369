"""The main job's verdicts: every figure of the report checked against its bound.

:func:`build_summary` turns the job's data (:func:`eventplan.experiment.main_job.run_main_job`)
into ``summary.json``: the data as they are, plus ``checks``, one :class:`Check` per figure,
each saying what was compared with what and how the number was obtained. The page
(:mod:`eventplan.report.page`) is rendered from that summary alone.

A check's ``passed`` is True or False for what the method promises (a failure makes
``eventplan demo`` exit 1, one line each), or None for a figure that is shown and not a
bound of the method: the time-based baseline's figures (SPEC §4 shows it failing), the
wall time against the 5-minute budget (a loaded machine is not a failed check).
"""

from __future__ import annotations

import datetime
import json
import math
import os
import platform
from collections.abc import Callable, Iterable, Mapping
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

__all__ = ["PROFILE_TOLERANCE", "SUMMARY_VERSION", "TIME_BUDGET_S", "TOOL_TOLERANCE_M",
           "Check", "build_summary", "checks_of", "failed_lines", "format_value",
           "write_summary"]

SUMMARY_VERSION = 1
#: The main job's wall-time budget on 2 cores (issue 11 §1) [s].
TIME_BUDGET_S = 300.0
#: The derivation's arc lengths and peaks against the planner's (relative).
PROFILE_TOLERANCE = 1e-9
#: CasADi's w against the closed form, as a fraction of w_max (tests/trajgen/test_ocp.py).
OCP_W_TOLERANCE = 1e-2
#: The generated C controller's tool points against the reference code's [m].
TOOL_TOLERANCE_M = 1e-9

#: While one arm of a synchronised event is blocked, the two tools keep their distance
#: within this of its nominal value (issue 9 §2) [m].
TOOL_GAP_TOLERANCE_M = 2e-3
SECTIONS = ("nets", "profiles", "gains", "code", "runs", "time")
_ERROR_SECTIONS = {"certificates": "gains"}
SECTION_TITLES = {"nets": "1. The net", "profiles": "2. The profiles",
                  "gains": "3. The gains", "code": "4. The generated code",
                  "runs": "5. The closed loop", "time": "Time"}


@dataclass(frozen=True)
class Check:
    """One figure against its bound.

    Attributes
    ----------
    section : str
        One of :data:`SECTIONS`.
    name : str
        What is checked (``"carry-feedback: live"``).
    value : str
        The figure obtained.
    bound : str
        What it must be, or what it is shown against.
    passed : bool or None
        None: shown, not a bound of the method.
    how : str
        How the figure was obtained (module, function, technique).
    """

    section: str
    name: str
    value: str
    bound: str
    passed: bool | None
    how: str


def format_value(x: Any, fmt: str = ".4g") -> str:
    """A figure as the report's tables show it.

    Parameters
    ----------
    x : None, bool, str or number
        The figure.
    fmt : str
        Format specification of a number.

    Returns
    -------
    str
        ``-`` for None, ``yes``/``no`` for a bool, a string as it is, a number formatted.
    """
    if x is None:
        return "-"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, str):
        return x
    return f"{x:{fmt}}"


# ------------------------------------------------------------------------------- the nets

_NET_HOW = ("petrikit.verify.verify_net (reachability graph, structural LP, coverability, "
            "Commoner, rank theorem); technique: {}")
# How an expectation reads in the table: (report key, expected value) → name.
_NET_NAMES = {("bounded", True): "bounded", ("bounded", False): "unbounded",
              ("safe", True): "1-safe", ("deadlock", False): "deadlock-free",
              ("deadlock", True): "deadlocks", ("live", True): "live",
              ("live", False): "not live", ("reversible", True): "reversible",
              ("unbounded_places", ("P1",)): "the unbounded place"}


def _net_value(report: Mapping[str, Any], key: str) -> str:
    """The figure behind a verdict, with its witness (trace, pumping sequence, states)."""
    value = report.get(key)
    if key == "deadlock" and value:
        return (f"yes, after {' '.join(report['deadlock_trace']) or '-'} at "
                f"{report['deadlock_marking']}")
    if key == "bounded" and value is False:
        pumps = "; ".join(f"{p}: prefix [{' '.join(d['prefix'])}] pump [{' '.join(d['pump'])}]"
                          for p, d in (report.get("pumping") or {}).items())
        return f"no ({pumps or 'no pumping sequence'})"
    if key == "bounded":
        return f"{format_value(value)} ({report.get('states')} states)"
    if key == "safe":
        return f"{format_value(value)} (every place at most {report.get('k_bound')} token)"
    if key == "reversible":
        return f"{format_value(value)} ({report.get('home_markings')} home markings)"
    if isinstance(value, list):
        return ", ".join(str(v) for v in value) or "-"
    return format_value(value)


def _net_checks(nets: Mapping[str, Any]) -> Iterable[Check]:
    reports, expected = nets["reports"], nets.get("expected", {})
    for net, report in reports.items():
        for key, want in expected.get(net, ()):
            name = _NET_NAMES.get((key, tuple(want) if isinstance(want, list) else want),
                                  f"{key} = {want}")
            technique = report.get("techniques", {}).get(key, "coverability" if key in
                                                         ("unbounded_places",) else "-")
            got = report.get(key)
            yield Check("nets", f"{net}: {name}", _net_value(report, key),
                        format_value(want) if not isinstance(want, list) else ", ".join(want),
                        got == want, _NET_HOW.format(technique))
        for query in report.get("queries") or []:
            yield Check("nets", f"{net}: {query['query']}", format_value(query["verdict"]), "yes",
                        query["verdict"] is True,
                        f"petrikit query ({query['technique']})"
                        + (f"; witness {' '.join(query['trace'])}" if query["trace"] else ""))


# --------------------------------------------------------------------------- the profiles

def _motion_name(record: Mapping[str, Any]) -> str:
    return f"{record['transition']} {record['arm']} {record['from']}→{record['to']}"


def _profile_checks(records: Iterable[Mapping[str, Any]]) -> Iterable[Check]:
    for rec in records:
        name, sym, ocp = _motion_name(rec), rec["symbolic"], rec["casadi"]
        yield Check("profiles", f"{name}: closed form = derivation (case {rec['case']})",
                    f"{format_value(sym['max_relative_difference'], '.2g')}",
                    f"≤ {PROFILE_TOLERANCE:g}",
                    sym["max_relative_difference"] <= PROFILE_TOLERANCE
                    and sym["validity_min"] >= -PROFILE_TOLERANCE
                    and sym["terminal_residuals_zero"],
                    "trajgen.derivation (sympy: Pontryagin, case_arc_lengths, peaks, "
                    "case_validity, terminal_residuals = 0) at L = "
                    f"{rec['length_m']:.4g} m, v_max {rec['v_max']:g}, a_max {rec['a_max']:g},"
                    f" u_max {rec['u_max']:g} against trajgen.profile.plan_profile")
        yield Check("profiles", f"{name}: closed form = CasADi switching points",
                    f"{format_value(ocp['max_switch_deviation'], '.3g')} m",
                    f"≤ grid step {format_value(ocp['grid_step'], '.3g')} m",
                    ocp["max_switch_deviation"] <= ocp["grid_step"],
                    f"trajgen.ocp.solve_ocp (Ipopt, N = {ocp['n_intervals']}, "
                    f"{ocp['regularisation']}, {ocp['iterations']} iterations); Hausdorff "
                    "distance of the switching points")
        yield Check("profiles", f"{name}: closed form = CasADi w(s)",
                    f"{format_value(ocp['max_w_deviation'], '.3g')} of w_max",
                    f"≤ {OCP_W_TOLERANCE:g}",
                    ocp["max_w_deviation"] <= OCP_W_TOLERANCE,
                    "max over the CasADi grid of |w_k − w(s_k)| / w_max")


# ------------------------------------------------------------------------------ the gains

def _gain_checks(motions: Iterable[Mapping[str, Any]]) -> Iterable[Check]:
    how = ("eventplan.task.certify.certify → verification.stability.analyse (T = 1 ms, "
           "one sample of delay)")
    for m in motions:
        name = _motion_name(m)
        yield Check("gains", f"{name}: loop stable", format_value(m["stable"]), "yes", m["stable"],
                    how + ": continuous poles, sampled eigenvalues, event-based law")
        yield Check("gains", f"{name}: k_v bound", f"k_v = {format_value(m['k_v'])} 1/s",
                    f"> sqrt(u_m) = {format_value(m['kv_min'])} 1/s", m["k_v"] > m["kv_min"], how)
        yield Check("gains", f"{name}: goal condition",
                    f"{format_value(m['goal_condition'])} 1/s²",
                    "> 0 (k_v sqrt(u_m) + k0 k1 k2 − u_m)",
                    m["goal_condition"] > 0, how)
        yield Check("gains", f"{name}: stall force",
                    f"{format_value(m['stall_force_n'])} N "
                    f"({format_value(m['mass_kg'], '.3g')} kg)",
                    f"≤ {format_value(m['force_allowed_n'])} N the torque limits allow",
                    m["stall_force_n"] <= m["force_allowed_n"],
                    how + "; |Λ n| (a_m + k_v v_m + k0) against min_j (τ_max − |g_j|) / "
                    "|J_jᵀ n| at both ends")


# ---------------------------------------------------------------------- the generated code

def _gate_value(name: str, result: Mapping[str, Any]) -> str:
    if name == "mutants":
        return (f"{result['killed']}/{result['mutants']} killed; survivors: "
                f"{', '.join(result['survivors']) or 'none'}")
    if name == "wp":
        return f"{result['proved']}/{result['total']} goals proved"
    if name == "back_to_back":
        return f"{result['examples']} inputs, {result['mismatches']} mismatches"
    if name == "spin":
        states = result.get("states", {})
        return f"{states.get('spin')} states (petrikit {states.get('petrikit')})"
    units = result.get("units")
    if isinstance(units, dict):
        return ", ".join(f"{u}: {'pass' if r['passed'] else 'FAIL'}" for u, r in units.items())
    return format_value(result["passed"])


def _code_checks(codegen: Mapping[str, Any], loop_digest: str | None) -> Iterable[Check]:
    gate = codegen.get("gate")
    if codegen.get("error"):
        yield Check("code", "generate and verify-code", codegen["error"], "runs", False,
                    "eventplan.generated.files.write_generated, gate.verify_folder")
        return
    if gate is None:
        yield Check("code", "verify-code", "skipped (--skip-gate)", "every check passes",
                    None, "eventplan.generated.gate.verify_folder was not run")
    else:
        from eventplan.generated.gate import CHECKS

        for name in CHECKS:
            if name in gate:
                yield Check("code", f"verify-code: {name}", _gate_value(name, gate[name]),
                            "pass", bool(gate[name]["passed"]),
                            f"eventplan.generated.gate.verify_folder on {codegen['folder']}")
    digests = [u["digest"] for u in codegen["units"] if u["role"] == "controller"]
    if loop_digest is not None:
        yield Check("code", "the closed loop's C controller is the one checked",
                    f"description {loop_digest[:12]}…",
                    "= the manifest's controller digest",
                    bool(digests) and all(d == loop_digest for d in digests),
                    "eventplan.controller.generated.describe of the runner's arm models "
                    "against manifest.json")


# ------------------------------------------------------------------------------- the runs

def _run_checks(runs: Iterable[Mapping[str, Any]]) -> Iterable[Check]:
    for run in runs:
        label = run["label"]
        if "error" in run:
            yield Check("runs", f"{label}: the run", run["error"], "runs to its end", False,
                        "eventplan.experiment.runner.run_task raised")
            continue
        data = run["result"]
        # The baseline is shown, not held to the method's bounds (SPEC §4 shows it failing).
        method = run["controller"] == "event"

        def verdict(ok: bool, method: bool = method) -> bool | None:
            return ok if method else None

        how = ("eventplan.experiment.runner.run_task (PyBullet, two PUMA 560s at 1 kHz, "
               f"{run['workpieces']} workpieces, "
               f"code {run['code']})")
        errors = data["delivery_errors_m"]
        yield Check("runs", f"{label}: every workpiece delivered",
                    f"{data['delivered']}/{run['workpieces']} ({data['status']}), tool within "
                    f"{format_value(max(errors) * 1e3 if errors else None, '.3g')} mm",
                    "all, within 5 mm", verdict(bool(data["success"])), how)
        if run["scenario"] == "nominal":
            yield Check("runs", f"{label}: both arms move at once",
                        f"{format_value(data['overlap_s'])} s",
                        "> 0", verdict(data["overlap_s"] > 0),
                        how + "; time with both arms in path motions of different events")
        yield Check("runs", f"{label}: no torque saturated",
                    f"{format_value(100 * data['saturated_fraction'], '.3g')} % of cycles", "0 %",
                    verdict(data["saturated_fraction"] == 0), how)
        for block in data["blocks"]:
            where = (f"arm {block['arm']} {block['link']} "
                     + (f"in {block['event']}" if block["event"] is not None
                        else "between events"))
            yield Check("runs", f"{label}: blocked arm resumed ({where})",
                        format_value(block["resumed"]) + ("" if block["touched"] else
                                                " (the stick never touched it)"),
                        "yes", verdict(bool(block["touched"] and block["resumed"])), how)
            steady, bound = block["force_steady_n"], block["force_bound_n"]
            yield Check("runs", f"{label}: steady contact force",
                        f"{format_value(steady)} N (peak {format_value(block['force_peak_n'])} N)",
                        f"≤ {format_value(bound)} N (stall bound of the certificate)",
                        verdict(bound is not None and steady <= bound),
                        how + "; median of the second half of the block, 5-step median "
                        "filter; bound: eventplan.task.certify")
            yield Check("runs", f"{label}: speed after release",
                        f"{format_value(block['speed_after_release_max'])} m/s",
                        f"shown against v_max = {format_value(block['v_max'])} m/s", None,
                        how + "; largest tool speed in the 2.7 s after the stick leaves")
            drift = block.get("tool_gap_drift_m")
            if drift is not None:
                yield Check("runs", f"{label}: tool gap drift",
                            f"{format_value(drift * 1e3, '.3g')} mm",
                            f"≤ {TOOL_GAP_TOLERANCE_M * 1e3:g} mm (issue 9 §2)",
                            verdict(drift <= TOOL_GAP_TOLERANCE_M),
                            how + "; largest deviation of the tools' distance from its value "
                            "at the same common reference")
        versus = run.get("versus_reference")
        if versus is not None:
            diff = versus["max_tool_difference_m"]
            yield Check("runs", f"{label}: repeats the reference code's run",
                        f"events {'equal' if versus['events_equal'] else 'DIFFER'}, tool "
                        f"points within {format_value(diff, '.2g')} m",
                        f"equal events, ≤ {TOOL_TOLERANCE_M:g} m",
                        bool(versus["events_equal"]) and diff is not None
                        and diff <= TOOL_TOLERANCE_M,
                        "the same seed and scenario with code = reference; event times and "
                        "transitions, and the tool points at 100 Hz")


def _time_checks(timing: Mapping[str, Any], workers: int) -> Iterable[Check]:
    wall, cpu = timing["total_wall_s"], timing["total_cpu_s"]
    cpus = os.cpu_count() or 1
    yield Check("time", "the whole job's wall time", f"{wall:.0f} s",
                f"shown against the {TIME_BUDGET_S:.0f} s budget on 2 cores "
                f"({'within' if wall <= TIME_BUDGET_S else 'OVER'})", None,
                f"time.perf_counter around eventplan demo's steps, {workers} worker "
                f"processes on {cpus} CPUs (a loaded machine stretches it)")
    yield Check("time", "the whole job's CPU time / 2 cores",
                f"{cpu / 2:.0f} s ({cpu:.0f} CPU s)",
                f"shown against the {TIME_BUDGET_S:.0f} s budget "
                f"({'within' if cpu / 2 <= TIME_BUDGET_S else 'OVER'})", None,
                "os.times (user + system, with every child process: workers, provers, "
                "compilers); what two otherwise idle cores would need at best")


def checks_of(job: Mapping[str, Any]) -> list[Check]:
    """Every check of the job's data, in the order of the report's sections.

    Parameters
    ----------
    job : mapping
        What :func:`eventplan.experiment.main_job.run_main_job` returns (any section may be
        missing: its checks are then absent).

    Returns
    -------
    list of Check
    """
    steps: list[Callable[[], Iterable[Check]]] = []
    steps.append(lambda: (Check(_ERROR_SECTIONS.get(e["section"], e["section"]),
                                f"{e['section']}: the step", e["error"], "runs", False,
                                "raised in eventplan.experiment.main_job")
                          for e in job.get("errors", ())))
    if "nets" in job:
        steps.append(lambda: _net_checks(job["nets"]))
    if "profiles" in job:
        steps.append(lambda: _profile_checks(job["profiles"]))
    if "certificates" in job:
        steps.append(lambda: _gain_checks(job["certificates"]["motions"]))
    if "codegen" in job:
        steps.append(lambda: _code_checks(job["codegen"], job.get("loop_controller_digest")))
    if "runs" in job:
        steps.append(lambda: _run_checks(job["runs"]))
    if "timing" in job:
        steps.append(lambda: _time_checks(job["timing"], job.get("workers", 1)))
    return [check for step in steps for check in step()]


def failed_lines(summary: Mapping[str, Any]) -> list[str]:
    """One line per failed check: ``section: name: value (required: bound)``.

    Parameters
    ----------
    summary : mapping
        From :func:`build_summary`.

    Returns
    -------
    list of str
    """
    return [f"{c['section']}: {c['name']}: {c['value']} (required: {c['bound']})"
            for c in summary["checks"] if c["passed"] is False]


def build_summary(job: Mapping[str, Any]) -> dict[str, Any]:
    """``summary.json``: the job's data, its checks and the verdict.

    Parameters
    ----------
    job : mapping
        From :func:`eventplan.experiment.main_job.run_main_job`.

    Returns
    -------
    dict
        ``version``, ``created`` (UTC, ISO 8601), ``machine``, ``passed`` (no check
        failed), ``counts`` (passed, failed, shown), ``checks`` (list of
        :class:`Check` as dicts) and ``job`` (the data as given).
    """
    checks = [asdict(c) for c in checks_of(job)]
    counts = {"passed": sum(c["passed"] is True for c in checks),
              "failed": sum(c["passed"] is False for c in checks),
              "shown": sum(c["passed"] is None for c in checks)}
    return {"version": SUMMARY_VERSION,
            "created": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
            "machine": {"cpus": os.cpu_count(), "python": platform.python_version(),
                        "platform": platform.platform()},
            "passed": counts["failed"] == 0, "counts": counts, "checks": checks,
            "time_budget_s": TIME_BUDGET_S, "job": dict(job)}


def _finite(x: Any) -> Any:
    """NaN and infinities as the project's JSON strings (docs/conventions.md)."""
    if isinstance(x, float) and not math.isfinite(x):
        return None if math.isnan(x) else ("inf" if x > 0 else "-inf")
    if isinstance(x, dict):
        return {k: _finite(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_finite(v) for v in x]
    return x


def write_summary(summary: Mapping[str, Any], folder: Path) -> Path:
    """Write ``summary.json`` (strict JSON: no NaN) into the folder.

    Parameters
    ----------
    summary : mapping
    folder : Path
        Created if missing.

    Returns
    -------
    Path
        The file written.
    """
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "summary.json"
    path.write_text(json.dumps(_finite(dict(summary)), indent=1, allow_nan=False) + "\n")
    return path
