"""``index.html``: the main job's report as one self-contained page, from ``summary.json``.

:func:`render_page` takes the summary (:func:`eventplan.report.summary.build_summary`, as read
back from its JSON) and returns the page: the verdict, the table of every check, one section
per step with its own table and figures (PNG embedded as base64 data URIs), and how each
number was obtained. Nothing outside the page is loaded: no stylesheet, script, font or image
file. A small inline script records, once the page has loaded, each image's decoded width in
``data-natural-width`` and any script error in ``<body data-errors>``, so that a headless
browser's dumped DOM shows whether every image decoded (``tests/eventplan/test_report_page.py``).

:func:`write_report` writes ``summary.json`` and renders the page from the file just written,
so the page and the JSON cannot disagree.
"""

from __future__ import annotations

import base64
import json
from collections.abc import Iterable, Mapping, Sequence
from html import escape
from pathlib import Path
from typing import Any

from eventplan.report.figures import all_figures
from eventplan.report.summary import SECTION_TITLES, SECTIONS, write_summary

__all__ = ["FIGURE_SECTIONS", "PAGE_SECTIONS", "render_page", "write_report"]

#: The page's sections in order (``<section id=...>``): the summary, the steps, how.
PAGE_SECTIONS = ("summary", "nets", "profiles", "gains", "code", "runs", "how")
#: Which section shows which figure, with its caption.
FIGURE_SECTIONS: dict[str, tuple[tuple[str, str], ...]] = {
    "nets": (("graph", "The reachability graphs of the bounded carry nets (the printed net's "
                       "deadlock in red)."),),
    "profiles": (("profile", "v(s) of every motion of the nominal cycle: the closed form of "
                             "eq. 4 (line) and the CasADi solve (dots); grey: switching points."),),
    "gains": (("region", "The sampled stable (k_p, k_v) region of the loop at 1 kHz with one "
                         "sample of delay, and the task's gains."),),
    "runs": (("progress", "s(t) of both arms, per run; orange: the block."),
             ("force", "The contact force on the blocked arm, per scenario with a block, every "
                       "law."),
             ("gantt", "The events of each arm against time, per run.")),
}

_STYLE = """
body { font-family: sans-serif; margin: 1.5em auto; max-width: 1100px; color: #222; }
table { border-collapse: collapse; margin: 0.6em 0 1.2em; font-size: 0.85em; }
th, td { border: 1px solid #ccc; padding: 0.2em 0.5em; text-align: left; vertical-align: top; }
th { background: #f0f0f0; }
td.pass { background: #dff0d8; } td.fail { background: #f2dede; font-weight: bold; }
td.shown { background: #f5f5f5; color: #555; }
.verdict-pass { color: #2c662d; } .verdict-fail { color: #a94442; }
figure { margin: 0.5em 0 1.5em; } figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: 0.85em; color: #555; }
nav a { margin-right: 1em; }
code { font-size: 0.9em; }
"""

# Records what the browser made of the page, in the DOM (a dumped DOM shows it).
_SCRIPT = """
window.addEventListener('error', function (e) {
  var b = document.body; b.setAttribute('data-errors', (b.getAttribute('data-errors') || '')
    + (e.message || 'error') + ';');
});
window.addEventListener('load', function () {
  var images = document.querySelectorAll('img'), decoded = 0;
  images.forEach(function (img) {
    img.setAttribute('data-natural-width', String(img.naturalWidth));
    if (img.complete && img.naturalWidth > 0) { decoded += 1; }
  });
  document.body.setAttribute('data-images', decoded + '/' + images.length);
  document.body.setAttribute('data-loaded', 'yes');
});
"""

_HOW = {
    "nets": "The three carry nets of SPEC §3 (<code>petrikit.models.CARRY_MODELS</code>) go "
            "through <code>petrikit.verify.verify_net</code> with at most 100 000 states: the "
            "reachability graph (bounds, deadlocks with their shortest firing sequence, "
            "liveness, reversibility), the structural LP and coverability (unboundedness with "
            "a pumping sequence), Commoner's theorem, and the queries (state equation, then "
            "the graph). Each verdict names its technique.",
    "profiles": "For every path motion of the nominal cycle (<code>eventplan.task.certify."
                "nominal_motions</code>, its length from the task's poses), "
                "<code>trajgen.profile.plan_profile</code> gives the closed form of eq. 4; the "
                "sympy derivation (<code>trajgen.derivation</code>: Pontryagin's principle, the "
                "case's arc lengths, peaks, validity and terminal residuals) is evaluated at "
                "the same numbers; <code>trajgen.ocp.solve_ocp</code> solves the problem with "
                "CasADi/Ipopt from a neutral start on 200 intervals, the cost regularised "
                "(ε = 10⁻³ v_max², which leaves the switching structure unchanged), and its "
                "switching points are compared with the closed form's.",
    "gains": "<code>eventplan.task.certify.certify</code> runs "
             "<code>verification.stability.analyse</code> per motion with the event's gains, "
             "limits and bias: the continuous poles, the sampled loop's eigenvalues (T = 1 ms, "
             "one sample of delay), the k_v condition k_v > √u_m, the goal condition "
             "k_v √u_m + k0 k1 k2 > u_m, and the blocked-arm force |Λ n| (a_m + k_v v_m + k0) "
             "(task-space inertia along the path, payload included while held) against the "
             "force the torque limits allow along the path. The region is "
             "<code>verification.stability.sampled.is_stable_eigen</code> on a log grid.",
    "code": "<code>eventplan.generated.files.write_generated</code> prints the supervisor, "
            "the Promela model, the controller and the planner in C and Python into "
            "<code>generated/</code>; <code>eventplan.generated.gate.verify_folder</code> "
            "(<code>eventplan verify-code</code>) checks the files on disk: gcc and cppcheck, "
            "Frama-C Eva and WP, SPIN, bisimulation, the planners, back-to-back against the "
            "reference controller, and seeded mutants.",
    "runs": "<code>eventplan.experiment.runner.run_task</code> in the PyBullet world (two "
            "PUMA 560s at 1 kHz, the supervisor over the feedback net, vision, grasp, "
            "handover), one seed for every run, per scenario with the event-based law "
            "(eq. 6–7), the time-based law (eq. 5) and the event-based law computed by the "
            "generated C controller (through cffi). Forces are the net contact force after "
            "a 5-step median; the steady force is the median of the block's second half; the bound "
            "is the certificate's stall force for that event and arm. The time-based law is "
            "the baseline: its figures are shown, not held to the method's bounds.",
    "time": "Wall time of each step with <code>time.perf_counter</code>; the gate and the "
            "runs in worker processes, the nets, profiles and certificates in the main "
            "process meanwhile.",
}


def _cell(x: Any) -> str:
    if x is None:
        return "-"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, float):
        return f"{x:.4g}"
    if isinstance(x, list | tuple):
        return escape(" ".join(_cell(v) for v in x))
    return escape(str(x))


def _table(head: Sequence[str], rows: Iterable[Sequence[Any]], cls: str = "") -> str:
    body = "".join("<tr>" + "".join(f"<td>{_cell(x)}</td>" for x in row) + "</tr>"
                   for row in rows)
    head_html = "".join(f"<th>{escape(h)}</th>" for h in head)
    return f'<table class="{cls}"><thead><tr>{head_html}</tr></thead><tbody>{body}</tbody></table>'


def _verdict_cell(passed: bool | None) -> str:
    if passed is None:
        return '<td class="shown">shown</td>'
    return '<td class="pass">pass</td>' if passed else '<td class="fail">FAIL</td>'


def _counts_table(checks: Sequence[Mapping[str, Any]]) -> str:
    rows = []
    for section in SECTIONS:
        mine = [c for c in checks if c["section"] == section]
        if mine:
            rows.append([SECTION_TITLES[section], sum(c["passed"] is True for c in mine),
                         sum(c["passed"] is False for c in mine),
                         sum(c["passed"] is None for c in mine)])
    return _table(["step", "passed", "failed", "shown"], rows, "counts")


def _checks_table(checks: Sequence[Mapping[str, Any]], with_how: bool = True) -> str:
    head = ["section", "check", "value", "bound", "verdict"] + (["how"] if with_how else [])
    rows = []
    for c in checks:
        cells = [f"<td>{escape(SECTION_TITLES.get(c['section'], c['section']))}</td>",
                 f"<td>{escape(c['name'])}</td>", f"<td>{escape(c['value'])}</td>",
                 f"<td>{escape(c['bound'])}</td>", _verdict_cell(c["passed"])]
        if with_how:
            cells.append(f"<td>{escape(c['how'])}</td>")
        rows.append("<tr>" + "".join(cells) + "</tr>")
    head_html = "".join(f"<th>{h}</th>" for h in head)
    return (f'<table class="checks"><thead><tr>{head_html}</tr></thead>'
            f"<tbody>{''.join(rows)}</tbody></table>")


def _figure(name: str, caption: str, pngs: Mapping[str, bytes]) -> str:
    png = pngs.get(name)
    if png is None:
        return f'<p class="missing-figure">No data for the figure "{escape(name)}".</p>'
    data = base64.b64encode(png).decode("ascii")
    return (f'<figure><img id="fig-{name}" alt="{escape(caption)}" '
            f'src="data:image/png;base64,{data}"><figcaption>{escape(caption)}</figcaption>'
            "</figure>")


def _nets_body(job: Mapping[str, Any]) -> str:
    reports = job.get("nets", {}).get("reports", {})
    rows = []
    for name, r in reports.items():
        trace = " ".join(r.get("deadlock_trace") or []) or "-"
        pumping = "; ".join(f"{p}: [{' '.join(d['prefix'])}] then [{' '.join(d['pump'])}] "
                            f"repeated" for p, d in (r.get("pumping") or {}).items()) or "-"
        queries = "; ".join(f"{q['query']}: {_cell(q['verdict'])}"
                            for q in r.get("queries") or []) or "-"
        rows.append([name, r.get("states"), r["bounded"], r.get("k_bound"), r["deadlock"],
                     trace, r["live"], r.get("reversible"), pumping, queries])
    return _table(["net", "states", "bounded", "k-bound", "deadlock", "deadlock trace",
                   "live", "reversible", "unbounded: pumping", "queries"], rows)


def _profiles_body(job: Mapping[str, Any]) -> str:
    rows = []
    for p in job.get("profiles", []):
        ocp = p["casadi"]
        rows.append([f"{p['transition']} {p['arm']}", f"{p['from']}→{p['to']}", p["length_m"],
                     f"{p['v_max']:g} / {p['a_max']:g} / {p['u_max']:g}", p["case"],
                     [round(s, 5) for s in p["switch_points"]],
                     p["symbolic"]["max_relative_difference"],
                     ocp["max_switch_deviation"], ocp["grid_step"], ocp["max_w_deviation"],
                     ocp["iterations"]])
    return _table(["event", "motion", "L [m]", "v_max / a_max / u_max", "case",
                   "switch points s1..s6 [m]", "derivation: rel. diff.",
                   "CasADi: switch dev. [m]", "grid step [m]", "CasADi: w dev. / w_max",
                   "Ipopt iterations"], rows)


def _gains_body(job: Mapping[str, Any]) -> str:
    rows = []
    for m in job.get("certificates", {}).get("motions", []):
        rows.append([f"{m['transition']} {m['arm']}", f"{m['from']}→{m['to']}", m["holding"],
                     m["k_p"], m["k_v"], m["kv_min"], m["goal_condition"], m["mass_kg"],
                     m["stall_force_n"], m["force_allowed_n"], m["stable"],
                     _payload_start(m.get("payload_start")),
                     "; ".join(m["violations"]) or "none"])
    return _table(["event", "motion", "holding", "k_p [1/s²]", "k_v [1/s]", "√u_m [1/s]",
                   "goal cond. [1/s²]", "|Λ n| [kg]", "stall force [N]", "allowed [N]",
                   "stable", "starts with payload mass error", "violations"], rows)


def _payload_start(start: Mapping[str, Any] | None) -> str:
    """The open interval of payload mass errors a held motion starts with, in percent."""
    if start is None:
        return "-"
    ends = [x if isinstance(x, str) else f"{100 * x:+.1f} %" for x in (start["low"],
                                                                      start["high"])]
    return f"({ends[0]}, {ends[1]})"


def _code_body(job: Mapping[str, Any]) -> str:
    codegen = job.get("codegen")
    if not codegen:
        return "<p>Not run.</p>"
    units = _table(["role", "language", "files", "digest"],
                   [[u["role"], u["language"], u["files"], u["digest"][:16] + "…"]
                    for u in codegen["units"]])
    gate = codegen.get("gate")
    gate_text = ("<p>verify-code was skipped (<code>--skip-gate</code>).</p>" if gate is None
                 else f"<p>verify-code: {'every check passed' if gate['passed'] else 'FAILED'}"
                      f" in {gate['seconds']:.0f} s.</p>")
    return f"<p>Files in <code>{escape(codegen['folder'])}</code>:</p>{units}{gate_text}"


def _runs_body(job: Mapping[str, Any]) -> str:
    rows = []
    for run in job.get("runs", []):
        if "result" not in run:
            rows.append([run["label"], "-", "error: " + run.get("error", "?")] + ["-"] * 13)
            continue
        d = run["result"]
        cycles = d["cycle_time_s"]
        block = d["blocks"][0] if d["blocks"] else {}
        rows.append([run["label"], run["workpieces"], d["success"], d["delivered"],
                     sum(cycles) / len(cycles) if cycles else None, d["overlap_s"],
                     block.get("stop_latency_s"), block.get("force_peak_n"),
                     block.get("force_steady_n"), block.get("force_bound_n"),
                     100 * d["saturated_fraction"], block.get("speed_after_release_max"),
                     block.get("v_max"), block.get("resumed"), d["sim_time_s"],
                     d["wall_time_s"]])
    head = ["run", "workpieces", "success", "delivered", "mean cycle [s]", "overlap [s]",
            "stop latency [s]", "F peak [N]", "F steady [N]", "bound [N]", "saturated [%]",
            "v after release [m/s]", "v_max [m/s]", "resumed", "simulated [s]", "wall [s]"]
    return f"<p>Seed {_cell(job.get('seed'))} for every run.</p>" + _table(head, rows)


_BODIES = {"nets": _nets_body, "profiles": _profiles_body, "gains": _gains_body,
           "code": _code_body, "runs": _runs_body}


def _how_section(summary: Mapping[str, Any]) -> str:
    items = "".join(f"<dt>{escape(SECTION_TITLES[s])}</dt><dd>{_HOW[s]}</dd>"
                    for s in SECTIONS)
    timing = summary["job"].get("timing", {})
    rows = [[p["name"], p["where"], p["wall_s"], p["cpu_s"], p["done_at_s"]]
            for p in timing.get("parts", [])]
    if timing:
        rows.append(["the whole job", "", timing["total_wall_s"], timing["total_cpu_s"],
                     timing["total_wall_s"]])
    timing_table = _table(["step", "process", "wall [s]", "CPU [s]", "done at [s]"], rows)
    return (f'<section id="how" data-section="how"><h2>How each number was obtained</h2>'
            f"<dl>{items}</dl><p>The <em>how</em> column of the summary table names the "
            f"function behind each figure. Times of this run (CPU: user + system of the "
            f"process and the tools it ran):</p>{timing_table}</section>")


def render_page(summary: Mapping[str, Any], figures: Mapping[str, bytes] | None = None
                ) -> str:
    """The report page.

    Parameters
    ----------
    summary : mapping
        ``summary.json``'s content.
    figures : mapping, optional
        Name → PNG bytes (default: :func:`eventplan.report.figures.all_figures` of the
        summary's ``job``).

    Returns
    -------
    str
        HTML5, self-contained.
    """
    job = summary["job"]
    pngs = all_figures(job) if figures is None else figures
    counts = summary["counts"]
    verdict = ("every check passed" if summary["passed"] else
               f"{counts['failed']} check(s) FAILED")
    css = "verdict-pass" if summary["passed"] else "verdict-fail"
    total = job.get("timing", {}).get("total_wall_s")
    nav = "".join(f'<a href="#{s}">{escape(SECTION_TITLES.get(s, s.title()))}</a>'
                  for s in PAGE_SECTIONS)
    parts = [
        "<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>eventplan demo: the {escape(str(job.get('task', '?')))} task</title>",
        f"<style>{_STYLE}</style></head>",
        f'<body data-passed="{"yes" if summary["passed"] else "no"}">',
        f"<h1>eventplan demo: the {escape(str(job.get('task', '?')))} task</h1>",
        f'<p class="{css}"><strong>{verdict}</strong>: {counts["passed"]} passed, '
        f'{counts["failed"]} failed, {counts["shown"]} shown (not bounds of the method). '
        f"Created {escape(summary['created'])}"
        + (f", {total:.0f} s on {summary['machine']['cpus']} CPUs" if total is not None else "")
        + ".</p>", f"<nav>{nav}</nav>",
        '<section id="summary" data-section="summary"><h2>Summary</h2>'
        + _counts_table(summary["checks"]) + _checks_table(summary["checks"]) + "</section>"]
    for section in ("nets", "profiles", "gains", "code", "runs"):
        figures_html = "".join(_figure(name, caption, pngs)
                               for name, caption in FIGURE_SECTIONS.get(section, ()))
        parts.append(f'<section id="{section}" data-section="{section}">'
                     f"<h2>{escape(SECTION_TITLES[section])}</h2>"
                     f"<p>{_HOW[section]}</p>{_BODIES[section](job)}{figures_html}"
                     "</section>")
    parts.append(_how_section(summary))
    parts.append(f"<script>{_SCRIPT}</script></body></html>")
    return "\n".join(parts) + "\n"


def write_report(summary: Mapping[str, Any], folder: Path) -> tuple[Path, Path]:
    """Write ``summary.json`` and ``index.html`` (rendered from the JSON as written).

    Parameters
    ----------
    summary : mapping
        From :func:`eventplan.report.summary.build_summary`.
    folder : Path
        The report folder (created if missing).

    Returns
    -------
    (Path, Path)
        The summary and the page.
    """
    summary_path = write_summary(summary, folder)
    page_path = folder / "index.html"
    page_path.write_text(render_page(json.loads(summary_path.read_text())))
    return summary_path, page_path
