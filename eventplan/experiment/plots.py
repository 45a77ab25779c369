"""The report's figures of closed-loop runs (matplotlib, written as PNG files).

- ``progress.png``: s(t) of both arms (the measured action reference of the path each is
  on), the block intervals shaded;
- ``force.png``: the filtered contact force on the blocked arms against time, one line per
  run with a block (so both laws show side by side);
- ``gantt.png``: the events of each arm against time.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from eventplan.experiment.runner import RunResult

__all__ = ["write_run_plots"]

_COLOURS = {"t0": "#999999", "t1": "#1f77b4", "t2": "#aec7e8", "t3": "#d62728",
            "t4": "#ff9896", "t5": "#2ca02c", "t6": "#98df8a", "t7": "#9467bd"}


def _shade_blocks(ax, result: RunResult) -> None:
    for block in result.blocks:
        start = block.get("at_s")
        if start is not None:
            ax.axvspan(start, start + block["duration_s"], color="orange", alpha=0.25,
                       label=f"block arm {block['arm']} {block['link']}")


def write_run_plots(results: Sequence[tuple[str, RunResult]], folder: Path) -> list[Path]:
    """Write the three figures for a set of named runs.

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
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    folder.mkdir(parents=True, exist_ok=True)
    written = []

    fig, axes = plt.subplots(len(results), 1, figsize=(10, 2.6 * len(results)), squeeze=False)
    for ax, (label, result) in zip(axes[:, 0], results, strict=True):
        t = result.trace["t_s"]
        for arm in (1, 2):
            ax.plot(t, result.trace[f"s{arm}"], label=f"arm {arm}")
        _shade_blocks(ax, result)
        ax.set_title(label)
        ax.set_ylabel("s [m]")
        ax.legend(loc="upper right", fontsize=7)
    axes[-1, 0].set_xlabel("t [s]")
    fig.tight_layout()
    written.append(folder / "progress.png")
    fig.savefig(written[-1], dpi=90)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(10, 3.5))
    blocked = [(label, r) for label, r in results if r.blocks] or list(results)
    for label, result in blocked:
        arms = sorted({b["arm"] for b in result.blocks}) or [1]
        for arm in arms:
            ax.plot(result.trace["t_s"], result.trace[f"force{arm}"],
                    label=f"{label}, arm {arm}")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("contact force [N] (5-step median)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    written.append(folder / "force.png")
    fig.savefig(written[-1], dpi=90)
    plt.close(fig)

    fig, axes = plt.subplots(len(results), 1, figsize=(10, 1.6 * len(results) + 0.6),
                             squeeze=False)
    for ax, (label, result) in zip(axes[:, 0], results, strict=True):
        rows = {"arm1": 1, "arm2": 0}
        for interval in result.intervals:
            end = interval["end_s"] if interval["end_s"] is not None else result.sim_time_s
            for arm in interval["arms"] or ["arm1"]:
                y = rows.get(arm, 0) if interval["arms"] else 1.45
                ax.broken_barh([(interval["start_s"], end - interval["start_s"])],
                               (y - 0.35, 0.7 if interval["arms"] else 0.2),
                               color=_COLOURS.get(interval["transition"], "#555555"))
                if end - interval["start_s"] > 1.0:
                    ax.text(interval["start_s"] + 0.1, y, interval["transition"], fontsize=7,
                            va="center")
        _shade_blocks(ax, result)
        ax.set_yticks([0, 1], ["arm 2", "arm 1"])
        ax.set_title(label, fontsize=9)
    axes[-1, 0].set_xlabel("t [s]")
    fig.tight_layout()
    written.append(folder / "gantt.png")
    fig.savefig(written[-1], dpi=90)
    plt.close(fig)
    return written
