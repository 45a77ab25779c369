"""``eventplan profile``: plan one profile from the command line (thin over trajgen.profile).

Data on stdout (a table, or ``--json``: exactly the profile's ``to_dict()``, with the CasADi
check's ``OcpResult.to_dict()`` under ``"casadi"`` when asked), messages on stderr. Exit
codes: 0 planned, 1 error in the input or the run (a limit that breaks its rule, a CasADi
solve that fails: one line ``error: ...``), 2 bad usage.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import click

from eventplan.cli_support import InputError, fail_cleanly
from petrikit.cli_params import FiniteFloatRange
from trajgen.ocp import CHECK_EPS_FRACTION, CHECK_INTERVALS
from trajgen.profile import PathProfile


def _fmt(x: float | str | None) -> str:
    # to_dict's encoding: "inf"/"-inf" for infinities, None for undefined.
    if x is None:
        return "-"
    if isinstance(x, str):
        return x
    return f"{x:.6g}"


def _table(rec: dict) -> str:
    bound = "jerk [m/s^3]" if rec["bound"] == "jerk" else "u [1/s^2]"
    reg = rec["regularisation"]
    reg_text = "none" if reg is None else ", ".join(f"{k} = {v}" for k, v in reg.items()
                                                    if k != "kind")
    lines = [
        f"case {rec['case']}  status {rec['status']}  regularisation {reg_text}",
        f"duration {_fmt(rec['duration_s'])} s  a_peak {_fmt(rec['a_peak'])} m/s^2  "
        f"w_peak {_fmt(rec['w_peak'])} m^2/s^2  v_peak {_fmt(rec['v_peak'])} m/s",
        "switch points s1..s6 [m]: " + " ".join(_fmt(x) for x in rec["switch_points"]),
        f"{'arc':>3} {bound:>13} {'s_start [m]':>12} {'length [m]':>11} {'w_start':>11} "
        f"{'a_start':>11} {'time [s]':>11}",
    ]
    starts = [0.0, *rec["switch_points"]]
    for k in range(7):
        lines.append(f"{k + 1:>3} {_fmt(rec['arc_levels'][k]):>13} {_fmt(starts[k]):>12} "
                     f"{_fmt(rec['arc_lengths'][k]):>11} {_fmt(rec['arc_start_w'][k]):>11} "
                     f"{_fmt(rec['arc_start_a'][k]):>11} {_fmt(rec['arc_times'][k]):>11}")
    check = rec.get("casadi")
    if check:
        lines.append(f"CasADi ({check['regularisation']}, N = {check['n_intervals']}, "
                     f"{check['iterations']} iterations): switch points "
                     + " ".join(_fmt(x) for x in check["switch_points"]))
        lines.append("  closed form: " + " ".join(_fmt(x) for x in
                                                   check["closed_form_switch_points"]))
        lines.append(f"  largest deviation {_fmt(check['max_switch_deviation'])} m "
                     f"(grid step {_fmt(check['grid_step'])} m), "
                     f"w {_fmt(check['max_w_deviation'])} of w_max")
    return "\n".join(lines)


@click.command("profile")
@click.option("--length", "length", type=float, required=True, help="Path length L [m].")
@click.option("--v-max", type=float, required=True, help="Maximum speed [m/s].")
@click.option("--a-max", type=float, required=True, help="Maximum acceleration [m/s^2].")
@click.option("--u-max", type=float, default=None,
              help="Bound on u = da/ds [1/s^2] (eq. 4).")
@click.option("--j-max", type=float, default=None,
              help="Jerk bound [m/s^3]: |u| <= j_max/sqrt(w), finite rest-to-rest time.")
@click.option("--w0", type=float, default=None,
              help="Regularise: start/stop at w(s0) = w(s_f) = W [m^2/s^2].")
@click.option("--delta", type=float, default=None,
              help="Regularise: time only [s0 + D, s_f - D] [m].")
@click.option("--bias", type=float, default=None,
              help="Regularise: move at ds/dt = sqrt(w) + B [m/s].")
@click.option("--json", "as_json", is_flag=True, help="Print the profile as JSON.")
@click.option("--plot", type=click.Path(dir_okay=False, writable=True), default=None,
              help="Save a figure of u, a, w, v against s and v against t to FILE.png.")
@click.option("--check-casadi", is_flag=True,
              help="Solve the regularised problem with CasADi and compare switching points.")
@click.option("--intervals", type=click.IntRange(min=8), default=CHECK_INTERVALS,
              show_default=True,
              help="Grid intervals of the CasADi check.")
@click.option("--max-seconds", type=FiniteFloatRange(min=0.0, min_open=True), default=None,
              help="Wall-time limit of the CasADi check [s] (default: "
                   "trajgen.ocp.DEFAULT_MAX_SECONDS, 600).")
@fail_cleanly
def profile_command(length, v_max, a_max, u_max, j_max, w0, delta, bias, as_json, plot,
                    check_casadi, intervals, max_seconds):
    """Plan the minimum-time s-domain profile of SPEC eq. 4 (any case A-D)."""
    if (u_max is None) == (j_max is None):
        raise click.UsageError("give exactly one of --u-max and --j-max")
    given = [name for name, value in (("--w0", w0), ("--delta", delta), ("--bias", bias))
             if value is not None]
    if len(given) > 1:
        raise click.UsageError(f"{' and '.join(given)} exclude each other: give at most one "
                               "regularisation")
    if j_max is not None and given:
        raise click.UsageError(f"{given[0]} applies to --u-max profiles; a jerk-limited "
                               "profile reaches rest in finite time without one")
    if j_max is not None and check_casadi:
        raise click.UsageError("--check-casadi applies to --u-max profiles")
    profile = _plan(length, v_max, a_max, u_max, j_max, w0, delta, bias)
    rec = profile.to_dict()
    if check_casadi:
        rec["casadi"] = _check(length, v_max, a_max, u_max, w0, intervals, max_seconds)
    if plot:
        from trajgen.plotting import figure_profile

        # matplotlib adds ".png" to a name without a suffix: name the file that is written.
        plot = plot if Path(plot).suffix else f"{plot}.png"
        try:
            figure_profile(profile).savefig(plot, dpi=110)
        except ValueError as err:  # matplotlib: an unknown file extension
            raise InputError(f"cannot write plot {plot!r}: {err}") from None
        click.echo(f"figure written to {plot}", err=True)
    if as_json:
        click.echo(json.dumps(rec, indent=2, allow_nan=False))
    else:
        click.echo(_table(rec))


def _plan(length, v_max, a_max, u_max, j_max, w0, delta, bias) -> PathProfile:
    if j_max is not None:
        from trajgen.jerk import plan_jerk_limited

        return plan_jerk_limited(length, v_max, a_max, j_max)
    from trajgen.profile import plan_profile
    from trajgen.regularisation import StartSpeed, Truncation, VelocityBias

    reg = (StartSpeed(w0) if w0 is not None else Truncation(delta) if delta is not None
           else VelocityBias(bias) if bias is not None else None)
    return plan_profile(length, v_max, a_max, u_max, regularisation=reg)


def _check(length, v_max, a_max, u_max, w0, intervals, max_seconds) -> dict[str, Any]:
    from trajgen.ocp import DEFAULT_MAX_SECONDS, CostEpsilon, solve_ocp
    from trajgen.regularisation import StartSpeed

    reg = StartSpeed(w0) if w0 is not None else CostEpsilon(CHECK_EPS_FRACTION * v_max**2)
    result = solve_ocp(length, v_max, a_max, u_max, regularisation=reg, n_intervals=intervals,
                       max_seconds=DEFAULT_MAX_SECONDS if max_seconds is None else max_seconds)
    return result.to_dict()
