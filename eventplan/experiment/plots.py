"""The figures of closed-loop runs (matplotlib): s(t), contact force, Gantt chart.

- s(t) of both arms (the measured action reference of the path each is on), the block
  intervals shaded;
- the filtered contact force on the blocked arms against time, one line per run with a
  block (so both laws show side by side);
- the events of each arm against time.

The drawing functions take a run as plain data (:class:`RunView`: time series, blocks,
intervals), so that ``eventplan run --report`` (from a :class:`RunResult`) and the main
job's page (from ``summary.json``, :mod:`eventplan.report`) draw the same figures.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from eventplan.experiment.runner import RunResult

__all__ = ["RunView", "draw_force", "draw_gantt", "draw_progress", "figure_force",
           "figure_gantt", "figure_progress", "write_run_plots"]

_COLOURS = {"t0": "#999999", "t1": "#1f77b4", "t2": "#aec7e8", "t3": "#d62728",
            "t4": "#ff9896", "t5": "#2ca02c", "t6": "#98df8a", "t7": "#9467bd"}


@dataclass(frozen=True)
class RunView:
    """What the figures need of one run.

    Attributes
    ----------
    label : str
        Its title (``"nominal / event-based"``).
    series : mapping of str to array
        ``t_s`` [s], ``s1``, ``s2`` [m], ``force1``, ``force2`` [N] (the runner's trace keys).
    blocks : sequence of dict
        The run's block records (``arm``, ``link``, ``at_s``, ``duration_s``).
    intervals : sequence of dict
        The run's event intervals (``transition``, ``arms``, ``start_s``, ``end_s``).
    sim_time_s : float, s
        Simulated time (the end of an unfinished interval).
    """

    label: str
    series: Mapping[str, Any]
    blocks: Sequence[Mapping[str, Any]]
    intervals: Sequence[Mapping[str, Any]]
    sim_time_s: float

    @classmethod
    def of(cls, label: str, result: RunResult) -> RunView:
        """The view of a run result.

        Parameters
        ----------
        label : str
        result : RunResult

        Returns
        -------
        RunView
        """
        return cls(label, result.trace, result.blocks, result.intervals, result.sim_time_s)

    def array(self, key: str) -> np.ndarray:
        """One series as floats (``None`` in JSON data is NaN).

        Parameters
        ----------
        key : str
            The series' name in the run's data.

        Returns
        -------
        np.ndarray, float
        """
        return np.array([np.nan if x is None else x for x in self.series[key]], dtype=float)


def _shade_blocks(ax: Any, run: RunView) -> None:
    for block in run.blocks:
        start = block.get("at_s")
        if start is not None:
            ax.axvspan(start, start + block["duration_s"], color="orange", alpha=0.25,
                       label=f"block arm {block['arm']} {block['link']}")


def draw_progress(ax: Any, run: RunView) -> None:
    """s(t) of both arms on one axis, the blocks shaded.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Where to draw.
    run : RunView
        The run's data.
    """
    t = run.array("t_s")
    for arm in (1, 2):
        ax.plot(t, run.array(f"s{arm}"), label=f"arm {arm}")
    _shade_blocks(ax, run)
    ax.set_title(run.label, fontsize=9)
    ax.set_ylabel("s [m]")
    ax.legend(loc="upper right", fontsize=7)


def draw_force(ax: Any, runs: Sequence[RunView]) -> None:
    """The contact force on the blocked arm(s) of each run, against time.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Where to draw.
    runs : sequence of RunView
        The runs' data.
    """
    blocked = [r for r in runs if r.blocks] or list(runs)
    for i, run in enumerate(blocked):
        arms = sorted({b["arm"] for b in run.blocks}) or [1]
        for arm in arms:
            # Runs that agree (the generated code and the reference) stay visible dashed.
            ax.plot(run.array("t_s"), run.array(f"force{arm}"), ("-", "--", ":")[i % 3],
                    label=f"{run.label}, arm {arm}")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("contact force [N] (5-step median)")
    ax.legend(fontsize=7)


def draw_gantt(ax: Any, run: RunView) -> None:
    """The events of each arm against time (a transition without arms on top).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Where to draw.
    run : RunView
        The run's data.
    """
    rows = {"arm1": 1, "arm2": 0}
    for interval in run.intervals:
        end = interval["end_s"] if interval["end_s"] is not None else run.sim_time_s
        for arm in interval["arms"] or ["arm1"]:
            y = rows.get(arm, 0) if interval["arms"] else 1.45
            ax.broken_barh([(interval["start_s"], end - interval["start_s"])],
                           (y - 0.35, 0.7 if interval["arms"] else 0.2),
                           color=_COLOURS.get(interval["transition"], "#555555"))
            if end - interval["start_s"] > 1.0:
                ax.text(interval["start_s"] + 0.1, y, interval["transition"], fontsize=7,
                        va="center")
    _shade_blocks(ax, run)
    ax.set_yticks([0, 1], ["arm 2", "arm 1"])
    ax.set_title(run.label, fontsize=9)


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def figure_progress(runs: Sequence[RunView]) -> Any:
    """One s(t) axis per run, stacked.

    Parameters
    ----------
    runs : sequence of RunView

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = _pyplot()
    fig, axes = plt.subplots(len(runs), 1, figsize=(10, 2.2 * len(runs)), squeeze=False)
    for ax, run in zip(axes[:, 0], runs, strict=True):
        draw_progress(ax, run)
    axes[-1, 0].set_xlabel("t [s]")
    fig.tight_layout()
    return fig


def figure_force(groups: Sequence[tuple[str, Sequence[RunView]]]) -> Any:
    """One force axis per group of runs (e.g. one scenario with every law).

    Parameters
    ----------
    groups : sequence of (title, runs)

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = _pyplot()
    fig, axes = plt.subplots(len(groups), 1, figsize=(10, 3.2 * len(groups)), squeeze=False)
    for ax, (title, runs) in zip(axes[:, 0], groups, strict=True):
        draw_force(ax, runs)
        if title:
            ax.set_title(title, fontsize=9)
    fig.tight_layout()
    return fig


def figure_gantt(runs: Sequence[RunView]) -> Any:
    """One Gantt axis per run, stacked.

    Parameters
    ----------
    runs : sequence of RunView

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = _pyplot()
    fig, axes = plt.subplots(len(runs), 1, figsize=(10, 1.5 * len(runs) + 0.6), squeeze=False)
    for ax, run in zip(axes[:, 0], runs, strict=True):
        draw_gantt(ax, run)
    axes[-1, 0].set_xlabel("t [s]")
    fig.tight_layout()
    return fig


def write_run_plots(results: Sequence[tuple[str, RunResult]], folder: Path) -> list[Path]:
    """Write ``progress.png``, ``force.png`` and ``gantt.png`` for a set of named runs.

    Parameters
    ----------
    results : sequence of (str, RunResult)
        The runs, each with a label (``"nominal / event"``).
    folder : Path
        Where to write; created if missing.

    Returns
    -------
    list of Path
        The files written.
    """
    plt = _pyplot()
    folder.mkdir(parents=True, exist_ok=True)
    views = [RunView.of(label, result) for label, result in results]
    written = []
    for name, fig in (("progress.png", figure_progress(views)),
                      ("force.png", figure_force([("", views)])),
                      ("gantt.png", figure_gantt(views))):
        written.append(folder / name)
        fig.savefig(written[-1], dpi=90)
        plt.close(fig)
    return written
