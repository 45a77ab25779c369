"""``eventplan demo``: the main job on its built-in default, the two-arm carry task.

Until the closed-loop carry task lands, the demo verifies the three carry-task nets of
SPEC §3 and checks that the analyses tell them apart as the method requires.
"""

from __future__ import annotations

import json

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


@click.command("demo")
@click.option("--json", "as_json", is_flag=True, help="Print the reports as JSON.")
@fail_cleanly
def demo_command(as_json: bool) -> None:
    """Verify the carry-task nets (SPEC §3) and print the verdicts."""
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
    if as_json:
        click.echo(json.dumps({"nets": reports, "as_spec_requires": not failures}, indent=2))
    if failures:
        fail("; ".join(failures))
    if not as_json:
        click.echo("carry-task nets: all verdicts as SPEC §3 requires "
                   "(printed deadlocks, no-feedback unbounded, feedback safe/live/reversible)")
