"""A campaign's aggregate: per law, the success rate, the steady contact force against the
derived bound, the stop latency and the speed after release, and the worst cases.

Pure: it takes the runs' records (:func:`eventplan.campaign.execute.execute_run`'s dicts,
JSON-ready, so that a saved campaign can be summarised again) and returns JSON-ready data.
Every index of the campaign must be there exactly once: a run that failed is a record with
status ``failed``, counted as a failure of its law, never left out.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from eventplan.campaign.draw import LAWS, CampaignRanges, draw_run
from eventplan.cli_support import InputError
from eventplan.experiment.runner import ControllerKind
from trajgen.serialise import json_number

__all__ = ["CampaignError", "block_metrics", "check_complete", "format_summary", "summarise"]

#: How many worst cases of each metric the summary lists.
WORST = 3


class CampaignError(InputError):
    """A campaign's records do not hold every run exactly once."""


def check_complete(records: Sequence[dict[str, Any]], runs: int) -> None:
    """Check that the records hold runs 0 .. ``runs - 1``, each exactly once.

    Parameters
    ----------
    records : sequence of dict
    runs : int

    Raises
    ------
    CampaignError
        Naming the missing, repeated or unexpected indices.
    """
    seen: dict[int, int] = {}
    for record in records:
        seen[record["index"]] = seen.get(record["index"], 0) + 1
    missing = sorted(set(range(runs)) - set(seen))
    repeated = sorted(i for i, n in seen.items() if n > 1)
    unexpected = sorted(i for i in seen if not 0 <= i < runs)
    problems = [f"{name} {_indices(found)}" for name, found in
                (("missing", missing), ("repeated", repeated), ("unexpected", unexpected))
                if found]
    if problems:
        raise CampaignError(f"campaign of {runs} runs: run index " + "; ".join(problems))


def _indices(found: list[int]) -> str:
    shown = ", ".join(map(str, found[:10]))
    return shown + (f" (+{len(found) - 10} more)" if len(found) > 10 else "")


def _stats(values: list[float]) -> dict[str, Any]:
    finite = np.array([v for v in values if v is not None and math.isfinite(v)], dtype=float)
    if not len(finite):
        return {"n": 0, "median": None, "p90": None, "max": None}
    return {"n": int(len(finite)), "median": json_number(float(np.median(finite))),
            "p90": json_number(float(np.percentile(finite, 90))),
            "max": json_number(float(finite.max()))}


def block_metrics(record: dict[str, Any]) -> list[dict[str, float | None]]:
    """The metrics of each block of a run that touched an arm.

    Parameters
    ----------
    record : dict
        A run's record.

    Returns
    -------
    list of dict
        Per touched block: ``force_ratio`` (force_tool_steady_n / force_bound_n: both
        forces at the tool along the path, whichever link the stick touched),
        ``stop_latency_s`` [s], ``speed_after_release_m_s`` [m/s] and ``speed_ratio``
        (over the event's v_max); None where the run did not measure it.
    """
    out = []
    for block in record["blocks"]:
        if not block.get("touched"):
            continue
        steady, bound = block.get("force_tool_steady_n"), block.get("force_bound_n")
        speed, v_max = block.get("speed_after_release_max"), block.get("v_max")
        out.append({
            "force_ratio": steady / bound if steady is not None and bound else None,
            "stop_latency_s": block.get("stop_latency_s"),
            "speed_after_release_m_s": speed,
            "speed_ratio": speed / v_max if speed is not None and v_max else None,
        })
    return out


def summarise(records: Sequence[dict[str, Any]], runs: int, campaign_seed: int,
              ranges: CampaignRanges | None = None, task: str = "carry",
              payload_start: tuple[float, float] | None = None) -> dict[str, Any]:
    """The campaign's aggregate.

    Parameters
    ----------
    records : sequence of dict
        One per run (any order).
    runs : int
        How many runs the campaign had.
    campaign_seed : int
    ranges : CampaignRanges, optional
        The campaign's (default: the defaults); they and the seed make the worst cases'
        commands.
    task : str
    payload_start : (float, float), optional
        The open interval of payload mass errors with which every motion of the task that
        holds the workpiece starts under the event-based law (:func:`payload_start_range`
        of the task's certificates); with it, each event-based run is checked against it.

    Returns
    -------
    dict
        ``runs``, ``campaign_seed``, ``ranges``, ``payload_start`` (the interval, or None),
        ``laws`` (per law: ``runs``,
        ``succeeded``, ``settled`` (runs with a path step that ended settled, at rest off
        the completion tolerance), ``failed`` (no result after the retries), ``success_rate``,
        ``blocks_touched``, ``force_ratio`` (force_tool_steady_n / force_bound_n:
        ``n``/``median``/``p90``/``max`` and ``over_bound``), ``stop_latency_s``,
        ``never_stopped`` (touched, but not slower than 1 mm/s before the stick left),
        ``speed_after_release_m_s``, ``over_v_max``, and for the event-based law with
        ``payload_start``: ``outside_payload_start`` {``runs``, ``succeeded``}, the runs whose
        drawn mass error is outside it), ``worst`` (per metric, the runs with their
        parameters and command), ``failures`` (index, law, status, reason or error,
        command, and ``outside_payload_start``: true, false, or None where not checked).

    Raises
    ------
    CampaignError
        An index missing or repeated.
    """
    check_complete(records, runs)
    ranges = ranges or CampaignRanges()
    ordered = sorted(records, key=lambda r: r["index"])
    laws: dict[str, Any] = {}
    rows: list[tuple[dict[str, Any], dict[str, float | None]]] = []
    for law in (str(k) for k in LAWS):
        mine = [r for r in ordered if r["law"] == law]
        if not mine:
            continue
        metrics = [(r, m) for r in mine for m in block_metrics(r)]
        rows += metrics
        succeeded = sum(bool(r["success"]) for r in mine)
        ratios = [m["force_ratio"] for _, m in metrics if m["force_ratio"] is not None]
        speed_ratios = [m["speed_ratio"] for _, m in metrics if m["speed_ratio"] is not None]
        laws[law] = {
            "runs": len(mine), "succeeded": succeeded,
            # records written before this field existed count as none
            "settled": sum(bool(r.get("settled")) for r in mine),
            "failed": sum(r["status"] == "failed" for r in mine),
            "success_rate": json_number(succeeded / len(mine)),
            "blocks_touched": len(metrics),
            "force_ratio": {**_stats(ratios), "over_bound": sum(x > 1 for x in ratios)},
            "stop_latency_s": _stats([m["stop_latency_s"] for _, m in metrics
                                      if m["stop_latency_s"] is not None]),
            "never_stopped": sum(m["stop_latency_s"] is None for _, m in metrics),
            "speed_after_release_m_s": _stats([m["speed_after_release_m_s"] for _, m in metrics
                                               if m["speed_after_release_m_s"] is not None]),
            "over_v_max": sum(x > 1 for x in speed_ratios),
        }
        if payload_start is not None and law == str(ControllerKind.EVENT):
            outside = [r for r in mine if _outside(r, payload_start)]
            laws[law]["outside_payload_start"] = {
                "runs": len(outside), "succeeded": sum(bool(r["success"]) for r in outside)}

    def case(record: dict[str, Any], **values: Any) -> dict[str, Any]:
        spec = draw_run(campaign_seed, record["index"], ranges)
        return {"index": record["index"], "law": record["law"], **values,
                "params": record["params"], "command": spec.command(ranges, task)}

    worst: dict[str, list[dict[str, Any]]] = {}
    for metric in ("force_ratio", "stop_latency_s", "speed_after_release_m_s"):
        ranked: list[tuple[float, dict[str, Any]]] = sorted(
            ((float(v), r) for r, m in rows if (v := m[metric]) is not None),
            key=lambda pair: -pair[0])
        worst[metric] = [case(r, value=json_number(v)) for v, r in ranked[:WORST]]
    failures = [case(r, status=r["status"], why=r["error"] or r["reason"]
                     or f"delivered {r['delivered']} of {r['params']['workpieces']}",
                     outside_payload_start=(_outside(r, payload_start)
                                            if payload_start is not None
                                            and r["law"] == str(ControllerKind.EVENT)
                                            else None))
                for r in ordered if not r["success"]]
    return {"runs": runs, "campaign_seed": campaign_seed, "task": task,
            "ranges": ranges.to_dict(),
            "payload_start": (None if payload_start is None
                              else [json_number(x) for x in payload_start]),
            "laws": laws, "worst": worst, "failures": failures}


def _outside(record: dict[str, Any], payload_start: tuple[float, float]) -> bool:
    """Whether a run's drawn payload mass error is outside the open start interval."""
    error = float(record["params"]["payload_mass_error"])
    low, high = payload_start
    return not low < error < high


def format_summary(summary: dict[str, Any]) -> str:
    """The aggregate as a table and the worst cases with their commands.

    Parameters
    ----------
    summary : dict
        :func:`summarise`'s.

    Returns
    -------
    str
    """
    def num(x: Any, fmt: str = ".3g") -> str:
        return "-" if x is None else f"{x:{fmt}}"

    header = (f"{'law':6s} {'runs':>4s} {'ok':>4s} {'settled':>7s} {'failed':>6s} {'success':>7s} "
              f"{'touched':>7s} {'F/Fbound med':>12s} {'p90':>6s} {'max':>6s} {'>1':>3s} "
              f"{'stop med [s]':>12s} {'max':>6s} {'v_after max':>11s} {'>vmax':>5s}")
    lines = [f"campaign seed {summary['campaign_seed']}, {summary['runs']} runs, task "
             f"{summary['task']}", header]
    for law, s in summary["laws"].items():
        f, stop, speed = s["force_ratio"], s["stop_latency_s"], s["speed_after_release_m_s"]
        lines.append(
            f"{law:6s} {s['runs']:4d} {s['succeeded']:4d} {s['settled']:7d} {s['failed']:6d} "
            f"{100 * s['success_rate']:6.0f}% {s['blocks_touched']:7d} "
            f"{num(f['median']):>12s} {num(f['p90']):>6s} {num(f['max']):>6s} "
            f"{f['over_bound']:3d} {num(stop['median']):>12s} {num(stop['max']):>6s} "
            f"{num(speed['max']):>11s} {s['over_v_max']:5d}")
    titles = {"force_ratio": "steady force / bound", "stop_latency_s": "stop latency [s]",
              "speed_after_release_m_s": "speed after release [m/s]"}
    for metric, cases in summary["worst"].items():
        if cases:
            lines.append(f"worst {titles[metric]}:")
            lines += [f"  {c['value']:.3g}  run {c['index']} ({c['law']})  "
                      f"{c['command'] or '(library ranges: draw_run)'}" for c in cases]
    start = summary.get("payload_start")
    event = summary["laws"].get(str(ControllerKind.EVENT), {}).get("outside_payload_start")
    if start is not None and event is not None:
        low, high = (f"{100 * x:+.1f} %" if isinstance(x, float) else str(x) for x in start)
        lines.append(f"event-based runs with a payload mass error outside the range every "
                     f"held motion starts with ({low} .. {high}): {event['runs']}, "
                     f"{event['succeeded']} of them successful")
    if summary["failures"]:
        lines.append(f"not successful ({len(summary['failures'])}):")
        lines += [f"  run {c['index']} ({c['law']}): {c['status']}, {c['why']}"
                  + (" [payload mass error outside the start range]"
                     if c.get("outside_payload_start") else "")
                  + f"  {c['command'] or ''}".rstrip() for c in summary["failures"]]
    return "\n".join(lines)
