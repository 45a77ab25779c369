"""``eventplan verify-code DIR``: the checks of issue 10 §2 on a folder ``eventplan codegen``
wrote (:mod:`eventplan.generated.gate`).

Data on stdout (a table of the checks, or ``--json``: one key per check), progress on
stderr. Exit codes: 0 every check passed, 1 a check failed, a bad folder or a missing tool,
2 bad usage.
"""

from __future__ import annotations

import json
from pathlib import Path

import click

from eventplan.cli_support import fail_cleanly

__all__ = ["verify_code_command"]


def _figures(name: str, result: dict) -> str:
    """One line of figures for a check."""
    units = result.get("units")
    if name == "mutants":
        return (f"{result['killed']}/{result['mutants']} killed "
                f"({100 * result['kill_rate']:.0f}%)"
                + (f"; survivors: {', '.join(result['survivors'])}" if result["survivors"]
                   else ""))
    if name == "back_to_back":
        return (f"{result['examples']} inputs, C = Python bit for bit: "
                f"{result['mismatches'] == 0}, worst relative error {result['max_tau_error']:.1e} "
                f"(tau), {result['max_u_error']:.1e} (u)")
    if name == "wp":
        return f"{result['proved']}/{result['total']} goals proved"
    if name == "spin":
        states = result.get("states", {})
        return (f"{states.get('spin')} states (petrikit {states.get('petrikit')}), "
                f"{result.get('assertion_violations')} assertion violations"
                + "".join(f"; {failure}" for failure in result.get("failures", ())))
    if isinstance(units, dict):
        return ", ".join(f"{unit}: {'pass' if r['passed'] else 'FAIL'}"
                         for unit, r in units.items())
    return ""


@click.command("verify-code")
@click.argument("folder", type=click.Path(file_okay=False, path_type=Path))
@click.option("--check", "checks", multiple=True,
              help="Run only this check (repeatable); default: all of them.")
@click.option("--mutants-per-operator", default=2, show_default=True,
              type=click.IntRange(1, 50), help="Seeded mutants per operator and C unit.")
@click.option("--min-kill-rate", default=0.0, show_default=True, type=click.FloatRange(0, 1),
              help="The mutants check fails below this fraction killed (survivors are "
                   "always listed).")
@click.option("--json", "as_json", is_flag=True, help="Print every check's figures as JSON.")
@fail_cleanly
def verify_code_command(folder: Path, checks: tuple[str, ...], mutants_per_operator: int,
                        min_kill_rate: float, as_json: bool) -> None:
    """Check generated code: compile, eva, wp, spin, bisimulation, planner, back_to_back,
    mutants."""
    from eventplan.generated.gate import CHECKS, verify_folder

    if not 0.0 <= min_kill_rate <= 1.0:  # click's FloatRange lets NaN through
        raise click.BadParameter(f"{min_kill_rate} is not in the range 0<=x<=1",
                                 param_hint="'--min-kill-rate'")
    result = verify_folder(folder, checks=checks or CHECKS, per_operator=mutants_per_operator,
                           min_kill_rate=min_kill_rate,
                           progress=lambda name: click.echo(f"{name} ...", err=True))
    if as_json:
        click.echo(json.dumps(result.to_dict(), indent=2))
    else:
        for name, data in result.checks.items():
            click.echo(f"{name:13} {'pass' if data['passed'] else 'FAIL':5} "
                       f"{_figures(name, data)}")
        click.echo(f"{'all':13} {'pass' if result.passed else 'FAIL':5} "
                   f"{result.seconds:.1f} s")
    if not result.passed:
        raise SystemExit(1)
