"""``eventplan demo``: the main job on its built-in default, the two-arm carry task.

1. The three carry-task nets of SPEC §3 verified, and the analyses must tell them apart
   (printed: deadlock after one cycle; no feedback: P1 unbounded; with the feedback place:
   1-safe, P0 + P1 = 1, live, reversible).
2. The closed loop in PyBullet: ``nominal`` (3 workpieces) and ``block-free`` (the stick on
   arm 1 for 1 s while it fetches the second workpiece), each with the event-based law
   (eq. 6–7) and the time-based law (eq. 5), two runs at a time; one comparison table.
3. The figures and every run's data in the report folder (``--report``, default ``report``).

Exit code 1 when a net's verdict differs from SPEC §3 or an event-based run does not succeed.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import click

from eventplan.cli_support import fail, fail_cleanly
from petrikit.analysis.reachability import ExplorationLimits
from petrikit.models import CARRY_MODELS
from petrikit.verify import format_report, verify_net

# What SPEC §3 says each variant must show, as (report key, expected value).
EXPECTED: dict[str, tuple[tuple[str, object], ...]] = {
    "carry-printed": (("bounded", True), ("deadlock", True), ("live", False)),
    "carry-no-feedback": (("bounded", False), ("unbounded_places", ["P1"])),
    "carry-feedback": (("bounded", True), ("safe", True), ("deadlock", False),
                       ("live", True), ("reversible", True)),
}
QUERIES = {"carry-feedback": ("AG P0 + P1 = 1", "EF P4 >= 1 and P8 >= 1")}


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


@click.command("demo")
@click.option("--json", "as_json", is_flag=True, help="Print the reports as JSON.")
@click.option("--nets-only", is_flag=True, help="Only verify the nets (step 1).")
@click.option("--report", "report_dir", type=click.Path(file_okay=False, path_type=Path),
              default=Path("report"), show_default=True,
              help="Folder for the figures and the runs' data.")
@fail_cleanly
def demo_command(as_json: bool, nets_only: bool, report_dir: Path) -> None:
    """Verify the carry-task nets and run the carry task with both laws (the main job)."""
    reports, failures = _verify_nets(as_json)
    if failures:
        if as_json:
            click.echo(json.dumps({"nets": reports, "as_spec_requires": False}, indent=2))
        fail("; ".join(failures))
    if not as_json:
        click.echo("carry-task nets: all verdicts as SPEC §3 requires "
                   "(printed deadlocks, no-feedback unbounded, feedback safe/live/reversible)")
    out: dict = {"nets": reports, "as_spec_requires": True}
    if not nets_only:
        from eventplan.experiment.main_job import comparison_table, run_all
        from eventplan.experiment.plots import write_run_plots

        def done(run, result) -> None:
            if sys.stderr.isatty():
                click.echo(f"  {run.label}: {result.status} in {result.wall_time_s:.0f} s",
                           err=True)

        if not as_json:
            click.echo("\nclosed loop in PyBullet (two PUMA 560s at 1 kHz), two runs at a time:")
        results = run_all(done=done)
        table = comparison_table(results)
        write_run_plots([(run.label, result) for run, result in results], report_dir)
        runs = {run.label: result.to_dict() for run, result in results}
        (report_dir / "runs.json").write_text(json.dumps(runs, indent=2, allow_nan=False))
        out["runs"] = runs
        if as_json:
            click.echo(json.dumps(out, indent=2, allow_nan=False))
        else:
            click.echo(table)
            click.echo(f"report: {report_dir}/ (progress.png, force.png, gantt.png, runs.json)")
        unsuccessful = [run.label for run, result in results
                        if run.controller == "event" and not result.success]
        if unsuccessful:
            fail("event-based runs that did not succeed: " + ", ".join(unsuccessful))
    elif as_json:
        click.echo(json.dumps(out, indent=2))
