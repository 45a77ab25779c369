"""``eventplan run``: a scenario of the carry task in closed loop in the PyBullet world.

Data on stdout (a summary, or ``--json``: exactly :meth:`RunResult.to_dict` of the run),
progress on stderr when it is a terminal, figures with ``--report DIR``. Exit codes: 0 ran
(even when the task did not succeed: ``success`` says so), 1 bad input (a task file, a
``--block`` value) or a failed run, 2 bad usage.
"""

from __future__ import annotations

import json
import sys
from dataclasses import replace
from pathlib import Path
from typing import Any

import click
import numpy as np

from eventplan.cli_support import InputError, fail_cleanly
from eventplan.experiment.blocks import parse_block
from petrikit.cli_params import FiniteFloatRange

__all__ = ["format_run", "run_command"]


def format_run(data: dict) -> str:
    """Human-readable lines for a run (the dict of ``RunResult.to_dict``).

    Parameters
    ----------
    data : dict
        A run's data.

    Returns
    -------
    str
        A few lines: outcome, cycle times, overlap, and one line per block.
    """
    def num(x, unit="", fmt=".3g"):
        return "-" if x is None else (x if isinstance(x, str) else f"{x:{fmt}}{unit}")

    cycles = ", ".join(num(c, " s", ".4g") for c in data["cycle_time_s"]) or "-"
    errors = ", ".join(num(e * 1000, " mm", ".2g") for e in data["delivery_errors_m"]) or "-"
    lines = [
        f"{data['controller']}-based: {data['status']}, success {data['success']}, delivered "
        f"{data['delivered']} (tool error at release {errors})"
        + (f"; {data['reason']}" if data["reason"] else ""),
        f"  cycle time {cycles}; both arms moving at once {num(data['overlap_s'], ' s', '.4g')};"
        f" torque saturated {num(100 * data['saturated_fraction'], ' %', '.2g')} of cycles; "
        f"{num(data['sim_time_s'], ' s', '.4g')} simulated at "
        f"{num(data['real_time_factor'], 'x', '.3g')} real time",
    ]
    for x in data.get("settled", ()):
        lines.append(f"  {x['transition']} step {x['step']} ended settled at "
                     f"{num(x['t_s'], ' s', '.4g')}, at rest off the completion tolerance: "
                     # finite: a settled arm is within DELIVERY_TOL_M of its goal
                     + ", ".join(f"{arm} {num(e * 1000, ' mm', '.2g')} from its goal"
                                 for arm, e in x["errors_m"].items()))
    for b in data["blocks"]:
        lines.append(
            f"  block arm {b['arm']} {b['link']} at {num(b['at_s'], ' s', '.4g')} for "
            f"{num(b['duration_s'], ' s', '.3g')}: "
            + ("never touched the arm" if not b["touched"] else
               (f"in {b['event']}" if b["event"] is not None
                else "while the arm held its pose (no event running)")
               + (" (struck by the stick as its hand moved it in)"
                  if b.get("struck_moving_in") else "")
               + f", stopped after {num(b['stop_latency_s'], ' s')}, "
               f"force peak {num(b['force_peak_n'], ' N')} steady {num(b['force_steady_n'], ' N')}"
               f" ({num(b.get('force_tool_steady_n'), ' N')} at the tool, bound "
               f"{num(b['force_bound_n'], ' N')}), speed after release "
               f"{num(b['speed_after_release_max'], ' m/s')} "
               f"(v_max {num(b['v_max'], ' m/s')}), resumed "
               f"{'-' if b['resumed'] is None else b['resumed']}"
               + _stick_text(b, num)
               + (f", tool gap drift {num(b['tool_gap_drift_m'] * 1000, ' mm')}"
                  f" ({num(b['tool_gap_drift_held_m'] * 1000, ' mm')} after the impact)"
                  if b["tool_gap_drift_m"] is not None else "")))
    return "\n".join(lines)


def _stick_text(block: dict[str, Any], num: Any) -> str:
    """``, the stick held`` or ``, the stick gave way (... off its hand)``; nothing for a
    record written before the field, or when the hold never began."""
    steady = block.get("stick_yield_steady_m")
    if steady is None:
        return ""
    if block["stick_held"]:
        return f", the stick held ({num(steady * 1000, ' mm', '.2g')} off its hand)"
    return (f", the stick gave way: the arm pushed it {num(steady * 1000, ' mm', '.2g')} off "
            f"its hand (steady; peak {num(block['stick_yield_peak_m'] * 1000, ' mm', '.2g')})")


def _campaign_config(campaign_seed: int | None, campaign_index: int | None,
                     max_block_s: float | None, workpieces: int, max_time_s: float) -> Any:
    """The RunConfig of a campaign's run: what ``eventplan campaign`` drew for it."""
    from eventplan.campaign.draw import CampaignRanges, cli_ranges, draw_run

    if campaign_seed is None or campaign_index is None:
        raise InputError("--campaign-seed, --campaign-index and --max-block go together: give "
                         "both --campaign-seed and --campaign-index")
    ctx = click.get_current_context()
    drawn = ("scenario", "controller", "code", "blocks", "seed")
    given = [name for name in drawn
             if ctx.get_parameter_source(name) is not click.core.ParameterSource.DEFAULT]
    if given:
        raise InputError(f"--campaign-seed draws the run's law, block and seed; "
                         f"--{given[0]} contradicts it")
    defaults = CampaignRanges()

    def chosen(name: str, value: Any, default: Any) -> Any:
        explicit = ctx.get_parameter_source(name) is not click.core.ParameterSource.DEFAULT
        return value if explicit else default

    ranges = cli_ranges(chosen("workpieces", workpieces, defaults.workpieces),
                        chosen("max_time_s", max_time_s, defaults.max_time_s),
                        max_block_s if max_block_s is not None
                        else defaults.block_duration_s[1])
    spec = draw_run(campaign_seed, campaign_index, ranges)
    click.echo("campaign run: " + json.dumps(spec.to_dict()), err=True)
    return spec.config


def _progress(t_s: float, delivered: int) -> None:
    click.echo(f"\r  t = {t_s:6.1f} s simulated, {delivered} delivered", err=True, nl=False)


@click.command("run")
@click.option("--scenario", default="nominal", show_default=True,
              help="A named scenario (see --list).")
@click.option("--task", "task_file", default="carry", show_default=True,
              help="A task file (TOML), or the name of a built-in task.")
@click.option("--controller",
              type=click.Choice(["event", "time", "generated-c", "generated-python"]),
              default="event", show_default=True,
              help="Eq. 6-7 (event-based) or eq. 5 (time-based), computed by the reference "
                   "controller; generated-c / generated-python: eq. 6-7 computed by the code "
                   "`eventplan codegen` prints (built here).")
@click.option("--code", "code", type=click.Choice(["reference", "generated-c",
                                                   "generated-python"]),
              default=None, help="Which code computes --controller event|time (default: the "
                                 "reference; generated-c|generated-python as --controller).")
@click.option("--block", "blocks", multiple=True, metavar="ARM:LINK:START:DURATION",
              help="Put the stick against ARM (1|2) LINK (upper_arm|forearm|wrist) at START "
                   "s for DURATION s; repeatable.")
@click.option("--workpieces", type=click.IntRange(1, 100), default=3, show_default=True,
              help="How many workpieces appear.")
@click.option("--seed", type=click.IntRange(0, 2**32 - 1), default=0, show_default=True,
              help="Seed of the noise and of where workpieces appear.")
@click.option("--max-time", "max_time_s", type=FiniteFloatRange(1.0, 36000.0), default=600.0,
              show_default=True, help="Simulated time limit [s].")
@click.option("--campaign-seed", type=click.IntRange(0, 2**32 - 1), default=None,
              help="With --campaign-index: run that run of `eventplan campaign --seed` alone "
                   "(its law, block, model mismatch and noise; --workpieces, --max-time and "
                   "--max-block as the campaign's).")
@click.option("--campaign-index", type=click.IntRange(0), default=None,
              help="The campaign run's index (see --campaign-seed).")
@click.option("--max-block", "max_block_s", type=FiniteFloatRange(0.5, 60.0), default=None,
              help="With --campaign-seed: the campaign's --max-block [s] (default 60).")
@click.option("--allow-unsafe", is_flag=True, help="Run gains the stability analysis refuses.")
@click.option("--json", "as_json", is_flag=True, help="Print the run as JSON.")
@click.option("--report", "report_dir", type=click.Path(file_okay=False, path_type=Path),
              help="Write the figures (s(t), forces, Gantt), run.json and trace.npz (the 100 Hz "
                   "time series and the event log) into this folder.")
@click.option("--list", "list_scenarios", is_flag=True, help="List the scenarios and exit.")
@fail_cleanly
def run_command(scenario: str, task_file: str, controller: str, code: str | None,
                blocks: tuple[str, ...],
                workpieces: int, seed: int, max_time_s: float, campaign_seed: int | None,
                campaign_index: int | None, max_block_s: float | None, allow_unsafe: bool,
                as_json: bool, report_dir: Path | None, list_scenarios: bool) -> None:
    """Run a scenario of the carry task in closed loop (SPEC §4) and print its metrics."""
    from eventplan.experiment.scenarios import SCENARIOS

    if list_scenarios:
        for s in SCENARIOS.values():
            click.echo(f"{s.name:22s} {s.summary}")
        return
    if scenario not in SCENARIOS:
        raise InputError(f"unknown scenario {scenario!r}; known: " + ", ".join(SCENARIOS))
    extra = tuple(parse_block(b) for b in blocks)
    for text, block in zip(blocks, extra, strict=True):
        if block.start_s >= max_time_s:
            raise InputError(f"--block {text!r}: start {block.start_s:g} s is not before the "
                             f"run's time limit --max-time {max_time_s:g} s")
    from eventplan.experiment.runner import CodeKind, ControllerKind, RunConfig, run_task
    from eventplan.task import load_task

    if controller.startswith("generated-"):
        if code not in (None, controller):
            raise InputError(f"--controller {controller} runs the generated code; "
                             f"--code {code} contradicts it")
        code, controller = controller, "event"
    task = load_task(task_file, allow_unsafe=allow_unsafe)
    if campaign_seed is not None or campaign_index is not None or max_block_s is not None:
        config = _campaign_config(campaign_seed, campaign_index, max_block_s, workpieces,
                                  max_time_s)
        scenario, controller = f"campaign {campaign_seed} run {campaign_index}", \
            str(config.controller)
    else:
        config = RunConfig(controller=ControllerKind(controller),
                           code=CodeKind(code or "reference"), workpieces=workpieces,
                           seed=seed, blocks=SCENARIOS[scenario].blocks + extra,
                           max_time_s=max_time_s)
    progress = _progress if sys.stderr.isatty() else None
    result = run_task(task, replace(config), progress=progress)
    if progress is not None:
        click.echo("", err=True)
    data = result.to_dict()
    if report_dir is not None:
        from eventplan.experiment.plots import write_run_plots

        written = write_run_plots([(f"{scenario} / {controller}-based", result)], report_dir)
        (report_dir / "run.json").write_text(json.dumps(data, indent=2, allow_nan=False))
        # the 100 Hz time series and the event log, compressed (numpy's npz)
        arrays: dict[str, Any] = {**result.trace, "events": np.array(json.dumps(data["events"]))}
        np.savez_compressed(report_dir / "trace.npz", **arrays)
        written += [report_dir / "run.json", report_dir / "trace.npz"]
        click.echo("wrote " + ", ".join(str(p) for p in written), err=True)
    if as_json:
        click.echo(json.dumps(data, indent=2, allow_nan=False))
    else:
        click.echo(f"scenario {scenario}, task {task.name}")
        click.echo(format_run(data))
