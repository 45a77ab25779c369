"""The aggregate's figures (matplotlib PNGs): per law, the steady contact force against its
bound, the stop latency, the speed after release, and the success rate.

- ``force_ratio.png``: histogram of force_tool_steady_n / force_bound_n (1 is the bound);
- ``stop_latency.png``: histogram of the time from contact to standing still;
- ``speed_after_release.png``: the largest tool speed after the stick left, per run,
  against the event's v_max;
- ``success.png``: success rate per law.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from eventplan.campaign.aggregate import block_metrics

__all__ = ["write_campaign_plots"]

_COLOURS = {"event": "#1f77b4", "time": "#d62728"}


def _legend(ax: Any) -> None:
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=8)
    else:  # no block touched an arm: say so rather than show empty axes
        ax.text(0.5, 0.5, "no block touched an arm", ha="center", va="center",
                transform=ax.transAxes)


def write_campaign_plots(records: Sequence[dict[str, Any]], folder: Path) -> list[Path]:
    """Write the campaign's four figures.

    Parameters
    ----------
    records : sequence of dict
        The runs' records.
    folder : Path
        Created if missing.

    Returns
    -------
    list of Path
        The files written.
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    folder.mkdir(parents=True, exist_ok=True)
    laws = sorted({r["law"] for r in records})
    per_law = {law: [m for r in records if r["law"] == law for m in block_metrics(r)]
               for law in laws}
    written = []

    for name, key, xlabel, bound in (
            ("force_ratio", "force_ratio", "steady contact force / derived bound", 1.0),
            ("stop_latency", "stop_latency_s", "stop latency (contact to < 1 mm/s) [s]", None)):
        fig, ax = plt.subplots(figsize=(7, 3.5))
        for law in laws:
            values = [float(v) for m in per_law[law] if (v := m[key]) is not None]
            if values:
                ax.hist(values, bins=20, alpha=0.6, color=_COLOURS.get(law),
                        label=f"{law}-based ({len(values)})")
        if bound is not None:
            ax.axvline(bound, color="black", linestyle="--", label="bound")
        ax.set_xlabel(xlabel)
        ax.set_ylabel("blocks")
        _legend(ax)
        fig.tight_layout()
        written.append(folder / f"{name}.png")
        fig.savefig(written[-1], dpi=90)
        plt.close(fig)

    fig, ax = plt.subplots(figsize=(7, 3.5))
    for law in laws:
        pairs = [(r["index"], m["speed_after_release_m_s"], b.get("v_max"))
                 for r in records if r["law"] == law
                 for m, b in zip(block_metrics(r), [b for b in r["blocks"] if b.get("touched")],
                                 strict=True)
                 if m["speed_after_release_m_s"] is not None]
        if pairs:
            ax.scatter([p[0] for p in pairs], [p[1] for p in pairs], color=_COLOURS.get(law),
                       label=f"{law}-based")
            ax.scatter([p[0] for p in pairs if p[2]], [p[2] for p in pairs if p[2]],
                       marker="_", color="black", s=200)
    ax.set_xlabel("run index")
    ax.set_ylabel("speed after release [m/s] (bar: v_max)")
    _legend(ax)
    fig.tight_layout()
    written.append(folder / "speed_after_release.png")
    fig.savefig(written[-1], dpi=90)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(4, 3.5))
    rates = [sum(bool(r["success"]) for r in records if r["law"] == law)
             / max(1, sum(r["law"] == law for r in records)) for law in laws]
    ax.bar([f"{law}-based" for law in laws], rates,
           color=[_COLOURS.get(law, "grey") for law in laws])
    ax.set_ylim(0, 1)
    ax.set_ylabel("success rate")
    fig.tight_layout()
    written.append(folder / "success.png")
    fig.savefig(written[-1], dpi=90)
    plt.close(fig)
    return written
