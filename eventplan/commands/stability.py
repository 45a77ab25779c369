"""``eventplan stability``: the verdicts and numbers of docs/stability.md for one gain set."""

from __future__ import annotations

import json
import math
from pathlib import Path

import click

from eventplan.cli_support import InputError, fail_cleanly
from verification.stability.report import DEFAULTS, StabilityReport, analyse

__all__ = ["stability_command", "plot_region"]


def _fmt(x: float) -> str:
    return f"{x:.6g}" if math.isfinite(x) else ("inf" if x > 0 else ("-inf" if x < 0 else "nan"))


def _text(report: StabilityReport) -> str:
    c, d, e = report.continuous, report.discrete, report.event_based
    i = report.inputs
    se, st = report.stall_event_based, report.stall_time_based
    lines = [
        f"overall: {report.status}",
        f"continuous (eq. 5): {c.status}; poles "
        + ", ".join(f"{p.real:.6g}{p.imag:+.6g}j" for p in c.poles)
        + f"; natural frequency {_fmt(c.natural_frequency_rad_s)} rad/s;"
        f" damping {_fmt(c.damping)}; phase margin {_fmt(c.phase_margin_deg)} deg;"
        f" gain margin {_fmt(c.gain_margin)}",
        f"sampled (T={_fmt(i['period_s'])} s, d={i['delay']}): {d.status}"
        f" (Schur-Cohn: {'stable' if d.stable_jury else 'unstable'});"
        f" spectral radius {_fmt(d.spectral_radius)}; gain margin {_fmt(d.gain_margin)};"
        f" phase margin {_fmt(d.phase_margin_deg)} deg;"
        f" real/model inertia allowed in ({_fmt(d.inertia_ratio_min)},"
        f" {_fmt(d.inertia_ratio_max)})",
        f"event-based (eq. 6-7, profile case {report.profile.case}): {e.status};"
        f" kv_min {_fmt(e.kv_min)} 1/s ({'met' if e.kv_condition else 'NOT met'});"
        f" goal condition k_v sqrt(u_m) + k0 k1 k2 - u_m = {_fmt(e.goal.condition)} 1/s^2"
        f" ({e.goal.status}); Lyapunov region {e.certificate.status}",
        f"stall: eq. 6-7 force <= {_fmt(se.force_bound_n)} N (sup {_fmt(se.force_sup_n)} N);"
        f" eq. 5 force grows {_fmt(st.growth_rate_n_per_s)} N/s to"
        f" {_fmt(st.plateau_n)} N",
    ]
    return "\n".join(lines)


def plot_region(report: StabilityReport, path: str) -> None:
    """Draw the sampled stable (k_p, k_v) region with the chosen gains marked, to ``path``.

    Parameters
    ----------
    report : StabilityReport
        The analysis whose gains, period and delay are drawn.
    path : str
        The image file to write (PNG).

    The region is shaded from a verdict on a grid of 121 x 121 gain pairs: the eigenvalues'
    up to :data:`~verification.stability.sampled.JURY_SYMBOLIC_MAX_DELAY` samples of delay,
    the numeric Schur-Cohn recursion beyond (O(d^2) against the eigenvalues' O(d^3): at
    d = 100, 0.5 against 4.2 ms a pair). The boundary curve is the D-decomposition of
    :func:`verification.stability.sampled.stability_boundary`.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from verification.stability.sampled import (
        JURY_SYMBOLIC_MAX_DELAY,
        is_stable_eigen,
        is_stable_schur_cohn,
        stability_boundary,
    )

    i = report.inputs
    period, delay = float(i["period_s"]), int(i["delay"])
    k_p, k_v = float(i["k_p"]), float(i["k_v"])
    boundary = stability_boundary(period, delay)
    finite = boundary[np.all(np.isfinite(boundary), axis=1)]
    kp_max = max(1.5 * k_p, 1.2 * float(np.max(finite[:, 0], initial=1.0)), 1.0)
    kv_max = max(1.5 * k_v, 1.2 * float(np.max(finite[:, 1], initial=1.0)), 1.0)
    # Log axes: practical gains sit orders of magnitude inside the sampled region.
    kps = np.geomspace(kp_max * 1e-6, kp_max, 121)
    kvs = np.geomspace(kv_max * 1e-4, kv_max, 121)
    stable = is_stable_eigen if delay <= JURY_SYMBOLIC_MAX_DELAY else is_stable_schur_cohn
    grid = np.array([[stable(p, v, period, delay) for p in kps] for v in kvs])
    fig, ax = plt.subplots(figsize=(6, 4.5))
    ax.contourf(kps, kvs, grid.astype(float), levels=[0.5, 1.5], colors=["#cde8cd"])
    ax.plot(finite[:, 0], finite[:, 1], "k-", lw=1, label="boundary (D-decomposition)")
    kv_min = report.event_based.kv_min
    ax.axhline(kv_min, color="tab:orange", ls="--", lw=1, label=f"k_v condition {kv_min:.3g}")
    ax.plot([k_p], [k_v], "r*", ms=12, label="chosen gains")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(kps[0], kp_max)
    ax.set_ylim(kvs[0], kv_max)
    ax.set_xlabel("k_p [1/s²]")
    ax.set_ylabel("k_v [1/s]")
    ax.set_title(f"sampled eq. 5 stable region, T = {period:g} s, d = {delay}")
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


@click.command("stability")
@click.option("--kp", "k_p", type=float, required=True, help="Position gain k_p [1/s^2].")
@click.option("--kv", "k_v", type=float, required=True, help="Velocity gain k_v [1/s].")
@click.option(
    "--period",
    "period_s",
    type=float,
    default=DEFAULTS["period_s"],
    show_default=True,
    help="Control period T [s].",
)
@click.option(
    "--delay",
    type=str,
    default=str(int(DEFAULTS["delay"])),
    show_default=True,
    help="Computation delay d [samples], an integer from 0 to 100.",
)
@click.option(
    "--length",
    "length_m",
    type=float,
    default=DEFAULTS["length_m"],
    show_default=True,
    help="Path length [m].",
)
@click.option(
    "--v-max",
    type=float,
    default=DEFAULTS["v_max"],
    show_default=True,
    help="Speed limit v_m [m/s].",
)
@click.option(
    "--a-max",
    type=float,
    default=DEFAULTS["a_max"],
    show_default=True,
    help="Acceleration limit a_m [m/s^2].",
)
@click.option(
    "--u-max",
    type=float,
    default=DEFAULTS["u_max"],
    show_default=True,
    help="Limit on u = da/ds [1/s^2].",
)
@click.option(
    "--k0",
    type=float,
    default=DEFAULTS["k0"],
    show_default=True,
    help="Bias size k0 [m/s^2] (eq. 7).",
)
@click.option(
    "--k1", type=float, default=DEFAULTS["k1"], show_default=True, help="Bias shape gain k1 [-]."
)
@click.option(
    "--k2",
    type=float,
    default=DEFAULTS["k2"],
    show_default=True,
    help="Bias length weight k2 [1/m].",
)
@click.option(
    "--mass",
    "mass_kg",
    type=float,
    default=DEFAULTS["mass_kg"],
    show_default=True,
    help="Task-space inertia along the path [kg], for the stall forces (at most 1e12).",
)
@click.option("--json", "as_json", is_flag=True, help="Print the report as JSON.")
@click.option(
    "--plot",
    "plot_path",
    type=click.Path(dir_okay=False),
    help="Draw the stable (k_p, k_v) region with the gains marked to FILE.png.",
)
@fail_cleanly
def stability_command(
    k_p: float,
    k_v: float,
    period_s: float,
    delay: str,
    length_m: float,
    v_max: float,
    a_max: float,
    u_max: float,
    k0: float,
    k1: float,
    k2: float,
    mass_kg: float,
    as_json: bool,
    plot_path: str | None,
) -> None:
    """Stability of eq. 5 (continuous and sampled) and eq. 6-7 (along the path) for one gain set.

    Prints the verdicts, poles, margins, the k_v and goal conditions and the stall forces
    (docs/stability.md). Exit 0 whatever the verdict; 1 on bad input.
    """  # fmt: skip
    try:
        delay_int = int(delay)
    except ValueError:
        raise InputError(
            f"delay {delay!r} samples should be a non-negative integer number of samples"
        ) from None
    report = analyse(
        k_p, k_v, period_s, delay_int, length_m, v_max, a_max, u_max, k0, k1, k2, mass_kg
    )
    if plot_path:
        # matplotlib adds ".png" to a name without a suffix: name the file that is written.
        plot_path = plot_path if Path(plot_path).suffix else f"{plot_path}.png"
        try:
            plot_region(report, plot_path)
        except OSError as error:
            raise InputError(f"cannot write plot {plot_path!r}: {error.strerror}") from None
        except ValueError as error:  # matplotlib: an unknown file extension
            raise InputError(f"cannot write plot {plot_path!r}: {error}") from None
    if as_json:
        click.echo(json.dumps(report.to_dict(), indent=2))
    else:
        click.echo(_text(report))
    if plot_path:
        click.echo(f"wrote {plot_path}", err=True)
