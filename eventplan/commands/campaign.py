"""``eventplan campaign``: many closed-loop runs with random blocks, model mismatch and
sensor noise, both laws, on dask.distributed, and their aggregate.

Data on stdout (the table, or ``--json``: the aggregate and every run's record), progress
on stderr when it is a terminal, figures and ``campaign.json`` with ``--report DIR``. Exit
codes: 0 ran (unsuccessful runs included: the aggregate counts them), 1 bad input, a
scheduler that cannot be reached, or a run that failed after its retries (it is in the
output, with its error), 2 bad usage.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path
from typing import Any

import click

from eventplan.cli_support import InputError, fail_cleanly
from petrikit.cli_params import FiniteFloatRange

__all__ = ["campaign_command"]


@click.command("campaign")
@click.option("--runs", type=click.IntRange(1, 100_000), required=True,
              help="How many runs (even indices event-based, odd time-based, pairs sharing "
                   "one disturbance).")
@click.option("--seed", type=click.IntRange(0, 2**32 - 1), default=0, show_default=True,
              help="The campaign's seed: run I draws from SeedSequence(SEED, spawn_key=(I//2,)).")
@click.option("--scheduler", default=None, metavar="ADDRESS",
              help="A dask scheduler (tcp://host:8786); default: a LocalCluster.")
@click.option("--connect-timeout", "connect_timeout_s", type=FiniteFloatRange(0.1, 600.0),
              default=10.0, show_default=True,
              help="How long to wait for --scheduler [s].")
@click.option("--workers", type=click.IntRange(1, 256), default=2, show_default=True,
              help="Worker processes of the LocalCluster.")
@click.option("--retries", type=click.IntRange(0, 10), default=2, show_default=True,
              help="Further attempts of a run that raised or lost its worker.")
@click.option("--task", "task_file", default="carry", show_default=True,
              help="A task file (TOML), or the name of a built-in task.")
@click.option("--workpieces", type=click.IntRange(1, 100), default=1, show_default=True,
              help="Workpieces per run.")
@click.option("--max-time", "max_time_s", type=FiniteFloatRange(1.0, 36000.0), default=120.0,
              show_default=True, help="Simulated time limit of each run [s].")
@click.option("--max-block", "max_block_s", type=FiniteFloatRange(0.5, 60.0), default=60.0,
              show_default=True, help="Longest block drawn [s].")
@click.option("--json", "as_json", is_flag=True,
              help="Print the aggregate and every run's record as JSON.")
@click.option("--report", "report_dir", type=click.Path(file_okay=False, path_type=Path),
              help="Write campaign.json and the figures (force ratio, stop latency, speed "
                   "after release, success) into this folder.")
@fail_cleanly
def campaign_command(runs: int, seed: int, scheduler: str | None, connect_timeout_s: float,
                     workers: int, retries: int,
                     task_file: str, workpieces: int, max_time_s: float, max_block_s: float,
                     as_json: bool, report_dir: Path | None) -> None:
    """Run a campaign of the carry task on dask.distributed and print its aggregate."""
    from eventplan.campaign.aggregate import format_summary, summarise
    from eventplan.campaign.draw import cli_ranges, draw_runs
    from eventplan.campaign.execute import FAILED, run_campaign
    from eventplan.task import load_task

    ranges = cli_ranges(workpieces, max_time_s, max_block_s)
    specs = draw_runs(seed, runs, ranges)
    from eventplan.task.certify import certify, payload_start_interval

    # a bad task file fails here, before any cluster starts
    payload_start = payload_start_interval(certify(load_task(task_file)))
    done = [0]

    def show(record: dict[str, Any]) -> None:
        done[0] += 1
        click.echo(f"\r  {done[0]}/{runs} runs done (last: run {record['index']}, "
                   f"{record['law']}, {record['status']})", err=True, nl=False)

    progress = show if sys.stderr.isatty() else None
    wall = time.perf_counter()
    records = run_campaign(specs, task_file=task_file, scheduler=scheduler, workers=workers,
                           retries=retries, on_record=progress,
                           connect_timeout_s=connect_timeout_s)
    wall = time.perf_counter() - wall
    if progress is not None:
        click.echo("", err=True)
    summary = {**summarise(records, runs, seed, ranges, task_file, payload_start),
               "wall_time_s": wall}
    if report_dir is not None:
        from eventplan.campaign.plots import write_campaign_plots

        written = write_campaign_plots(records, report_dir)
        (report_dir / "campaign.json").write_text(
            json.dumps({**summary, "records": records}, indent=2, allow_nan=False))
        written.append(report_dir / "campaign.json")
        click.echo("wrote " + ", ".join(str(p) for p in written), err=True)
    if as_json:
        click.echo(json.dumps({**summary, "records": records}, indent=2, allow_nan=False))
    else:
        click.echo(format_summary(summary))
        click.echo(f"wall time {wall:.1f} s on "
                   + (scheduler or f"a LocalCluster of {workers} workers"))
    failed = [r["index"] for r in records if r["status"] == FAILED]
    if failed:
        raise InputError(f"{len(failed)} run(s) failed after {retries} retries: index "
                         + ", ".join(map(str, failed)) + " (their errors are in the output)")
