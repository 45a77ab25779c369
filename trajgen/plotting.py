"""Figures of a profile (matplotlib): u, a, w, v against s, and v against t.

Builds figures only; saving them is the caller's business (the CLI, the notebooks).
"""

from __future__ import annotations

import math

import numpy as np

from trajgen.jerk import JerkProfile, jerk_evaluate, jerk_time_at
from trajgen.profile import Profile, ProfileStatus, evaluate, time_at
from trajgen.regularisation import Truncation


def profile_curves(profile: Profile | JerkProfile, n: int = 2001) -> dict[str, np.ndarray]:
    """s, u, a, w, v on a grid that contains every switching point, and t where it is finite."""
    s = np.unique(np.concatenate([np.linspace(profile.s0, profile.s_f, n),
                                  profile.arc_starts]))
    if isinstance(profile, JerkProfile):
        x, t = jerk_evaluate(profile, s), jerk_time_at(profile, s)
    else:
        x = evaluate(profile, s)
        if profile.status is ProfileStatus.DIVERGENT:
            t = np.full_like(s, math.nan)
        else:
            t = time_at(profile, s)
            if isinstance(profile.regularisation, Truncation):
                t = np.where((t >= 0.0) & (t <= profile.duration), t, math.nan)
    return {"s": s, "u": x.u, "a": x.a, "w": x.w, "v": x.v, "t": t}


def figure_profile(profile: Profile | JerkProfile, title: str | None = None):
    """A 5-panel figure: u, a, w, v against s, and v against t (when t is finite).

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
        if key == "u" and isinstance(profile, JerkProfile):
            values = np.clip(values, -5 * profile.j_max / profile.v_peak,
                             5 * profile.j_max / profile.v_peak)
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
    fig.suptitle(title or f"case {profile.case}, duration {profile.duration:.6g} s")
    return fig
