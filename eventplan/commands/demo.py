"""``eventplan demo``: the main job on its built-in default, the two-arm carry task.

1. The three carry-task nets of SPEC §3 verified, and the analyses must tell them apart
   (printed: deadlock after one cycle; no feedback: P1 unbounded; with the feedback place:
   1-safe, P0 + P1 = 1, live, reversible, deadlock-free).
2. The profile of every motion of the task: the closed form against the sympy derivation
   and the CasADi solve.
3. Every motion's gains certified (stability, the k_v bound, the goal condition, the stall
   force).
4. The controller generated in C and Python and passed through ``verify-code``.
5. The closed loop in PyBullet: ``nominal``, ``block-free`` and ``block-sync``, each with
   the event-based law, the time-based law and the generated C controller.
6. The report folder (``--report``, default ``report``): ``index.html`` (one self-contained
   page) and ``summary.json`` (the same figures), plus ``generated/``.

Progress on stderr when it is a terminal; the summary on stdout (``--json``: the summary
itself). Exit code 1 when a check fails, one line per failed check on stderr.
``--nets-only`` does step 1 alone and writes nothing.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import click

from eventplan.cli_support import fail, fail_cleanly
from eventplan.experiment.main_job import NET_EXPECTED, NET_QUERIES
from petrikit.analysis.reachability import ExplorationLimits
from petrikit.models import CARRY_MODELS
from petrikit.verify import format_report, verify_net

# What SPEC §3 says each variant must show, as (report key, expected value).
EXPECTED = NET_EXPECTED
QUERIES = NET_QUERIES


def _verify_nets(as_json: bool) -> tuple[dict, list[str]]:
    failures = []
    reports = {}
    for name, make in CARRY_MODELS.items():
        report = verify_net(make(), QUERIES.get(name, ()), ExplorationLimits(max_states=10**5))
        data = reports[name] = report.to_dict()
        for key, expected in EXPECTED[name]:
            if data[key] != expected:
                failures.append(f"{name}: {key} is {data[key]!r}, SPEC §3 expects {expected!r}")
        if not as_json:
            click.echo(format_report(report))
            click.echo("")
    return reports, failures


class _Progress:
    """``[  12 s] line`` on stderr, only when stderr is a terminal."""

    def __init__(self) -> None:
        self.started = time.perf_counter()
        self.enabled = sys.stderr.isatty()

    def __call__(self, line: str) -> None:
        if self.enabled:
            click.echo(f"[{time.perf_counter() - self.started:5.0f} s] {line}", err=True)


def _summary_text(summary: dict, report_dir: Path) -> str:
    from eventplan.experiment.main_job import format_runs
    from eventplan.report.summary import SECTION_TITLES

    job, counts = summary["job"], summary["counts"]
    lines = []
    for section, title in SECTION_TITLES.items():
        checks = [c for c in summary["checks"] if c["section"] == section]
        if not checks:
            continue
        passed = sum(c["passed"] is True for c in checks)
        failed = [c for c in checks if c["passed"] is False]
        lines.append(f"{title}: {passed}/{len(checks)} checks pass"
                     + (f", {len(failed)} FAIL" if failed else "")
                     + (f", {sum(c['passed'] is None for c in checks)} shown"
                        if any(c["passed"] is None for c in checks) else ""))
    lines.append("")
    lines.append(format_runs([(r["label"], r["result"]) for r in job["runs"]
                              if "result" in r]))
    timing, budget = job["timing"], summary["time_budget_s"]
    wall, cpu = timing["total_wall_s"], timing["total_cpu_s"]
    lines.append("")
    lines.append(f"{'every check passed' if summary['passed'] else 'FAILED'}: "
                 f"{counts['passed']} passed, {counts['failed']} failed, {counts['shown']} "
                 f"shown")
    lines.append(f"time: {wall:.0f} s wall ({'within' if wall <= budget else 'OVER'} the "
                 f"{budget:.0f} s budget), {cpu:.0f} CPU s = {cpu / 2:.0f} s on 2 idle cores")
    lines.append(f"report: {report_dir / 'index.html'} and {report_dir / 'summary.json'}")
    return "\n".join(lines)


@click.command("demo")
@click.option("--json", "as_json", is_flag=True, help="Print the summary as JSON.")
@click.option("--nets-only", is_flag=True, help="Only verify the nets (step 1), write nothing.")
@click.option("--report", "report_dir", type=click.Path(file_okay=False, path_type=Path),
              default=Path("report"), show_default=True,
              help="Folder for index.html, summary.json and the generated code.")
@click.option("--skip-gate", is_flag=True,
              help="Write the generated code but do not run verify-code (development).")
@click.option("--workers", type=click.IntRange(1, 64), default=2, show_default=True,
              help="Worker processes for verify-code and the closed-loop runs.")
@fail_cleanly
def demo_command(as_json: bool, nets_only: bool, report_dir: Path, skip_gate: bool,
                 workers: int) -> None:
    """Run the whole method on the carry task and write the report (the main job)."""
    if nets_only:
        reports, failures = _verify_nets(as_json)
        if as_json:
            click.echo(json.dumps({"nets": reports, "as_spec_requires": not failures},
                                  indent=2))
        if failures:
            fail("; ".join(failures))
        if not as_json:
            click.echo("carry-task nets: all verdicts as SPEC §3 requires "
                       "(printed deadlocks, no-feedback unbounded, feedback safe/live/"
                       "reversible)")
        return
    from eventplan.experiment.main_job import run_main_job
    from eventplan.report.page import write_report
    from eventplan.report.summary import build_summary, failed_lines

    _check_writable(report_dir)
    progress = _Progress()
    job = run_main_job(report_dir, workers=workers, gate=not skip_gate, progress=progress)
    progress("writing the report ...")
    summary = build_summary(job)
    summary_path, page_path = write_report(summary, report_dir)
    progress(f"wrote {page_path} and {summary_path}")
    if as_json:
        click.echo(summary_path.read_text(), nl=False)
    else:
        click.echo(_summary_text(summary, report_dir))
    failed = failed_lines(summary)
    if failed:
        for line in failed:
            click.echo(f"FAILED {line}", err=True)
        fail(f"{len(failed)} check(s) failed (listed above; the report has the figures)")


def _check_writable(folder: Path) -> None:
    """Refuse a report folder that cannot be created, before minutes of work."""
    from eventplan.cli_support import InputError

    try:
        folder.mkdir(parents=True, exist_ok=True)
        probe = folder / ".write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as err:
        raise InputError(f"--report {folder}: cannot write there ({err.strerror})") from None
