"""``eventplan sim``: run a plant scenario of the two-arm world and print what it measured.

Data on stdout (``--json``: exactly :meth:`HoldResult.to_dict`), messages on stderr.
Exit codes: 0 ran, 1 bad input or a failed run (one line on stderr), 2 bad usage.
"""

from __future__ import annotations

import json
import os
import sys
from typing import Any

import click

from eventplan.cli_support import InputError, fail, fail_cleanly
from petrikit.cli_params import FiniteFloatRange

SCENARIOS = ("hold",)


def _has_display() -> bool:
    return sys.platform in ("darwin", "win32") or bool(os.environ.get("DISPLAY")
                                                       or os.environ.get("WAYLAND_DISPLAY"))


def format_result(data: dict[str, Any]) -> str:
    """Human-readable lines for a hold result.

    Parameters
    ----------
    data : dict
        :meth:`verification.sim.scenarios.HoldResult.to_dict` of the run.

    Returns
    -------
    str
        The report, several lines without a final newline.
    """
    err = ", ".join(_number(v, ".3g") for v in data["max_joint_error_rad"])
    free = ", ".join(_number(v, ".3g") for v in data["max_joint_error_free_rad"])
    return "\n".join([
        f"scenario {data['scenario']}: {data['status']}, {_number(data['duration_s'], 'g')} s "
        f"simulated in {data['steps']} steps of {_number(data['dt_s'] * 1e3, 'g')} ms",
        f"real-time factor {_number(data['real_time_factor'], '.2f')} "
        f"(wall {_number(data['wall_s'], '.2f')} s)",
        f"contact force on arm 1: {_number(data['max_stick_force_n'], '.1f')} N max filtered, "
        f"{_number(data['peak_raw_stick_force_n'], '.1f')} N raw peak",
        f"max joint error [rad] (arm 1, arm 2): {err}; before the stick: {free}",
        "max torque [N m]: " + ", ".join(_number(v, ".1f") for v in data["max_torque_n_m"])
        + "; saturated steps: " + ", ".join(str(v) for v in data["saturated_steps"]),
    ] + ([f"log: {data['log_path']}"] if data["log_path"] else []))


def _number(value: float | str | None, spec: str) -> str:
    """A JSON-encoded number (docs/conventions.md: "inf" or None) as text."""
    if value is None:
        return "undefined"
    return value if isinstance(value, str) else format(value, spec)


@click.command("sim")
@click.option("--scenario", type=click.Choice(SCENARIOS), default="hold", show_default=True,
              help="hold: both arms hold their idle poses, the stick pushes arm 1.")
@click.option("--duration", "duration_s", type=FiniteFloatRange(min=0.001, max=3600.0),
              default=5.0, show_default=True, help="Simulated time [s].")
@click.option("--no-stick", is_flag=True, help="Leave the stick out.")
@click.option("--seed", type=click.IntRange(min=0), default=0, show_default=True,
              help="Seed of every noise.")
@click.option("--log", "log_path", type=click.Path(dir_okay=False, writable=True),
              default=None, help="Save the per-step log as a compressed .npz file.")
@click.option("--gui", is_flag=True, help="Show PyBullet's GUI (needs a display).")
@click.option("--json", "as_json", is_flag=True, help="Print the result as JSON.")
@fail_cleanly
def sim_command(scenario: str, duration_s: float, no_stick: bool, seed: int,
                log_path: str | None, gui: bool, as_json: bool) -> None:
    """Run the PyBullet plant (two PUMA 560s at 1 kHz) and report contact force,
    joint errors and the real-time factor."""
    if gui and not _has_display():
        raise InputError("--gui needs a display (DISPLAY is not set)")
    # PyBullet is loaded only by the command that runs it (and without its banner)
    from verification.sim.config import WorldConfig
    from verification.sim.scenarios import HoldStatus, run_hold

    result = run_hold(duration_s, config=WorldConfig(seed=seed), stick=not no_stick,
                      log_path=log_path, gui=gui)
    data = result.to_dict()
    click.echo(json.dumps(data, indent=2, allow_nan=False) if as_json else format_result(data))
    if result.status != HoldStatus.OK:
        fail(f"scenario {scenario} {result.status}")
