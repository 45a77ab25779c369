"""The main job on the built-in carry task: the closed-loop comparison of the two laws.

``eventplan demo`` verifies the nets, then runs the scenarios of :data:`DEMO_RUNS` with the
event-based law (eq. 6–7) and the time-based law (eq. 5), two at a time in worker processes
(each owns its own PyBullet world), and prints one comparison table.
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from typing import Any

from eventplan.experiment.runner import ControllerKind, RunConfig, RunResult, run_task
from eventplan.experiment.scenarios import SCENARIOS
from eventplan.task import load_task

__all__ = ["DEMO_RUNS", "DemoRun", "comparison_table", "run_all"]


@dataclass(frozen=True)
class DemoRun:
    """One run of the main job.

    Attributes
    ----------
    scenario : str
        A name of :data:`~eventplan.experiment.scenarios.SCENARIOS`.
    controller : ControllerKind
        The law.
    workpieces : int
        How many workpieces appear.
    """

    scenario: str
    controller: ControllerKind
    workpieces: int

    @property
    def label(self) -> str:
        """``scenario / law``."""
        return f"{self.scenario} / {self.controller}-based"


DEMO_RUNS: tuple[DemoRun, ...] = (
    DemoRun("nominal", ControllerKind.EVENT, 3),
    DemoRun("nominal", ControllerKind.TIME, 3),
    DemoRun("block-free", ControllerKind.EVENT, 2),
    DemoRun("block-free", ControllerKind.TIME, 2),
)


def _run_one(task_name: str, run: DemoRun, seed: int) -> RunResult:
    task = load_task(task_name)
    config = RunConfig(controller=run.controller, workpieces=run.workpieces, seed=seed,
                       blocks=SCENARIOS[run.scenario].blocks)
    return run_task(task, config)


def run_all(runs: Sequence[DemoRun] = DEMO_RUNS, *, task: str = "carry", seed: int = 0,
            workers: int = 2, done: Callable[[DemoRun, RunResult], None] | None = None
            ) -> list[tuple[DemoRun, RunResult]]:
    """Run the main job's closed-loop runs, ``workers`` at a time.

    Parameters
    ----------
    runs : sequence of DemoRun
        What to run.
    task : str
        The task (a built-in name or a file).
    seed : int
        Seed of every run.
    workers : int
        Worker processes (each run is independent and owns its world).
    done : callable, optional
        Called as each run finishes (progress).

    Returns
    -------
    list of (DemoRun, RunResult)
        In the order of ``runs``.
    """
    results: dict[DemoRun, RunResult] = {}
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool:
        futures = {pool.submit(_run_one, task, run, seed): run for run in runs}
        for future in as_completed(futures):
            run = futures[future]
            results[run] = future.result()
            if done is not None:
                done(run, results[run])
    return [(run, results[run]) for run in runs]


def _fmt(x: Any, fmt: str = ".3g") -> str:
    if x is None:
        return "-"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, str):
        return x
    return f"{x:{fmt}}"


def comparison_table(results: Sequence[tuple[DemoRun, RunResult]]) -> str:
    """The main job's table: one row per run, the block's figures where there is one.

    Parameters
    ----------
    results : sequence of (DemoRun, RunResult)
        From :func:`run_all`.

    Returns
    -------
    str
        A fixed-width table.
    """
    head = (f"{'run':28} {'success':>7} {'deliv':>5} {'cycle s':>8} {'overlap s':>9} "
            f"{'stop s':>7} {'F peak N':>8} {'F steady N':>10} {'bound N':>7} {'sat %':>6} "
            f"{'v after':>7} {'resumed':>7}")
    lines = [head, "-" * len(head)]
    for run, result in results:
        data = result.to_dict()
        cycles = data["cycle_time_s"]
        mean_cycle = sum(cycles) / len(cycles) if cycles else None
        block = data["blocks"][0] if data["blocks"] else {}
        lines.append(
            f"{run.label:28} {_fmt(data['success']):>7} {data['delivered']:>5} "
            f"{_fmt(mean_cycle, '.4g'):>8} {_fmt(data['overlap_s'], '.4g'):>9} "
            f"{_fmt(block.get('stop_latency_s')):>7} {_fmt(block.get('force_peak_n'), '.4g'):>8} "
            f"{_fmt(block.get('force_steady_n'), '.4g'):>10} "
            f"{_fmt(block.get('force_bound_n'), '.4g'):>7} "
            f"{_fmt(100 * data['saturated_fraction'], '.2g'):>6} "
            f"{_fmt(block.get('speed_after_release_max')):>7} "
            f"{_fmt(block.get('resumed')) if block else '-':>7}")
    return "\n".join(lines)
