"""``petrikit batch``: every (model, examination) as a dask task (:mod:`petrikit.batch`).

:mod:`petrikit.cli` registers the command with its error handling (``fail_cleanly``,
given to :func:`make_batch_command`), so that this module need not import it.

Data on stdout (the answer lines in the contest's format, or ``--json``), the agreement with
the oracle and any timeout on stderr, progress only to a terminal. Exit codes: 0 ran
(timeouts and disagreements included: the output says so), 1 bad input (no model, an unknown
examination, a scheduler that cannot be reached), 2 bad usage.
"""

from __future__ import annotations

import csv
import json
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import click

from petrikit.cli_params import FiniteFloatRange
from petrikit.limits import DEFAULT_MAX_MEMORY_MIB, DEFAULT_MAX_STATES

__all__ = ["make_batch_command"]

CSV_COLUMNS = ("model", "examination", "key", "value", "techniques", "oracle", "agrees",
               "status", "wall_s", "line")


def make_batch_command(wrap: Callable[[Callable[..., None]], Callable[..., Any]]
                       ) -> click.Command:
    """The ``batch`` command, its body wrapped by ``wrap`` (``petrikit.cli.fail_cleanly``:
    this module does not import the command line it is registered in).

    Parameters
    ----------
    wrap : callable
        Takes the command's function and returns the function click calls.

    Returns
    -------
    click.Command
    """
    @click.command("batch")
    @click.argument("model_dirs", nargs=-1, required=True,
                    type=click.Path(exists=True, file_okay=False, path_type=Path))
    @click.option("--examination", "-e", "examinations", multiple=True, required=True,
                  help="MCC examination (repeatable): each model answers each.")
    @click.option("--scheduler", default=None, metavar="ADDRESS",
                  help="A dask scheduler (tcp://host:8786); default: a LocalCluster.")
    @click.option("--workers", type=click.IntRange(1, 256), default=2, show_default=True,
                  help="Worker processes of the LocalCluster.")
    @click.option("--timeout", "timeout_s", type=FiniteFloatRange(0.1, 86400.0), default=60.0,
                  show_default=True,
                  help="Wall-clock budget of each task [s]; its process is killed 10 s later "
                       "and its lines are CANNOT_COMPUTE.")
    @click.option("--max-states", type=click.IntRange(min=1, max=2**31 - 1),
                  default=DEFAULT_MAX_STATES, show_default=True,
                  help="Largest number of markings a task stores.")
    @click.option("--max-memory", "max_memory_mib", type=click.IntRange(min=1),
                  default=DEFAULT_MAX_MEMORY_MIB, show_default=True,
                  help="Memory for a task's states, table and edges [MiB].")
    @click.option("--connect-timeout", "connect_timeout_s", type=FiniteFloatRange(0.1, 600.0),
                  default=10.0, show_default=True, help="How long to wait for --scheduler [s].")
    @click.option("--csv", "csv_file", type=click.Path(dir_okay=False, path_type=Path),
                  help="Also write one row per answer line to this CSV file.")
    @click.option("--json", "as_json", is_flag=True,
                  help="Print {tasks, agreement, wall_time_s} as JSON.")
    def batch_command(**options: Any) -> None:
        """Answer MCC examinations for every model of MODEL_DIRS on dask (each folder is a
        model, or holds model folders), with per-task limits and the oracle's agreement."""
        wrap(_batch)(**options)

    return batch_command


def _batch(model_dirs: tuple[Path, ...], examinations: tuple[str, ...],
           scheduler: str | None, workers: int, timeout_s: float, max_states: int,
           max_memory_mib: int, connect_timeout_s: float, csv_file: Path | None,
           as_json: bool) -> None:
    from petrikit.batch import (
        BatchError,
        BatchTask,
        TaskLimits,
        agreement,
        find_models,
        run_batch,
    )
    from petrikit.mcc.examinations import EXAMINATIONS, NOT_COMPETING

    for exam in examinations:
        if exam not in EXAMINATIONS and exam not in NOT_COMPETING:
            raise BatchError(f"--examination {exam!r}: unknown; known: "
                             + ", ".join(EXAMINATIONS + NOT_COMPETING))
    tasks = [BatchTask(model, exam) for model in find_models(model_dirs)
             for exam in examinations]
    limits = TaskLimits(timeout_s, max_states, max_memory_mib)
    done = [0]

    def show(outcome: Any) -> None:
        done[0] += 1
        click.echo(f"\r  {done[0]}/{len(tasks)} tasks ({outcome.task.model} "
                   f"{outcome.task.examination}: {outcome.status})\033[K", err=True, nl=False)

    progress = show if sys.stderr.isatty() else None
    wall = time.perf_counter()
    outcomes = run_batch(tasks, limits, scheduler=scheduler, workers=workers,
                         connect_timeout_s=connect_timeout_s, on_outcome=progress)
    wall = time.perf_counter() - wall
    if progress is not None:
        click.echo("", err=True)
    summary = agreement(outcomes)
    if csv_file is not None:
        with csv_file.open("w", newline="") as handle:
            writer = csv.DictWriter(handle, CSV_COLUMNS)
            writer.writeheader()
            for outcome in outcomes:
                writer.writerows(outcome.rows())
    if as_json:
        click.echo(json.dumps({"tasks": [o.to_dict() for o in outcomes],
                               "agreement": summary, "wall_time_s": round(wall, 3)},
                              indent=2))
    else:
        for outcome in outcomes:
            for answer in outcome.answers:
                click.echo(answer.line())
    for outcome in outcomes:
        if outcome.status != "ok":
            click.echo(f"{outcome.status}: {outcome.task.model} {outcome.task.examination}: "
                       f"{outcome.error}", err=True)
    for wrong in summary["disagreements"]:
        click.echo(f"DISAGREES: {wrong['model']} {wrong['key']} {wrong['value']} "
                   f"(oracle {wrong['oracle']})", err=True)
    click.echo(f"{len(tasks)} tasks in {wall:.1f} s on "
               f"{scheduler or f'a LocalCluster of {workers} workers'}: "
               f"{summary['agree']} of {summary['with_oracle']} oracle answers agree, "
               f"{summary['disagree']} disagree, {summary['unanswered']} unanswered "
               f"({summary['timeouts']} tasks timed out, {summary['errors']} failed)", err=True)
