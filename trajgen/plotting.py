"""Figures of a profile (matplotlib): u, a, w, v against s, and v against t.

Builds figures only; saving them is the caller's business (the CLI, the notebooks). Any
profile of the common interface (``trajgen.profile.PathProfile``: a ``Profile`` or a
``JerkProfile``) is drawn the same way.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from trajgen.profile import PathProfile


def profile_curves(profile: PathProfile, n: int = 2001) -> dict[str, np.ndarray]:
    """s, u, a, w, v on a grid that contains every switching point, and t where it is finite.

    Parameters
    ----------
    profile : PathProfile
        A ``Profile`` or a ``JerkProfile``.
    n : int
        Points of the uniform part of the grid.

    Returns
    -------
    dict of np.ndarray
        Keys ``s`` [m], ``u``, ``a`` [m/s^2], ``w`` [m^2/s^2], ``v`` [m/s] and ``t`` [s];
        ``t`` is NaN where the profile's clock does not reach (everywhere when the duration
        is infinite, outside the timed part of a truncation).
    """
    s = np.unique(np.concatenate([np.linspace(profile.s0, profile.s_f, n),
                                  profile.arc_starts]))
    x = profile.evaluate(s)
    if math.isfinite(profile.duration_s):
        t = profile.time_at(s)
        t = np.where((t >= 0.0) & (t <= profile.duration_s), t, math.nan)
    else:
        t = np.full_like(s, math.nan)
    return {"s": s, "u": x.u, "a": x.a, "w": x.w, "v": x.v, "t": t}


def figure_profile(profile: PathProfile, title: str | None = None) -> Any:
    """A 5-panel figure: u, a, w, v against s, and v against t (when t is finite).

    Parameters
    ----------
    profile : PathProfile
        A ``Profile`` or a ``JerkProfile``.
    title : str, optional
        The figure's title; by default the case and the duration.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    c = profile_curves(profile)
    fig = Figure(figsize=(8, 10), layout="constrained")
    axes = fig.subplots(5, 1)
    labels = (("u", "u = da/ds [1/s²]"), ("a", "a [m/s²]"), ("w", "w = v² [m²/s²]"),
              ("v", "v [m/s]"))
    for ax, (key, label) in zip(axes[:4], labels, strict=True):
        values = c[key]
        if key == "u" and profile.bound == "jerk":
            # u = j / v is unbounded at rest: clip it where it leaves the scale of the plot.
            j_max = max(abs(x) for x in profile.arc_levels)
            values = np.clip(values, -5 * j_max / profile.v_peak, 5 * j_max / profile.v_peak)
            label = "u = j/v [1/s²] (clipped)"
        ax.plot(c["s"], values, drawstyle="steps-post" if key == "u" else "default")
        for x in profile.arc_starts[1:]:
            ax.axvline(x, color="0.85", lw=0.8, zorder=0)
        ax.set_ylabel(label)
    axes[3].set_xlabel("s [m]")
    finite = np.isfinite(c["t"])
    if finite.any():
        axes[4].plot(c["t"][finite], c["v"][finite])
        axes[4].set_xlabel("t [s]")
        axes[4].set_ylabel("v [m/s]")
    else:
        axes[4].text(0.5, 0.5, "no finite time: the pure s-domain motion never leaves s0",
                     ha="center", va="center", transform=axes[4].transAxes)
        axes[4].set_axis_off()
    fig.suptitle(title or f"case {profile.case}, duration {profile.duration_s:.6g} s")
    return fig
