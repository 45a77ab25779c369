"""``eventplan sim``: run a plant scenario of the two-arm world and print what it measured.

Data on stdout (``--json``: exactly :meth:`HoldResult.to_dict`), messages on stderr.
Exit codes: 0 ran, 1 bad input or a failed run (one line on stderr), 2 bad usage.
"""

from __future__ import annotations

import json
import os
import sys

import click

from verification.robot.errors import RobotError
from verification.sim.errors import SimError

SCENARIOS = ("hold",)


def _has_display() -> bool:
    return sys.platform in ("darwin", "win32") or bool(os.environ.get("DISPLAY")
                                                       or os.environ.get("WAYLAND_DISPLAY"))


def format_result(data: dict) -> str:
    """Human-readable lines for a hold result (the dict of :meth:`HoldResult.to_dict`)."""
    err = ", ".join(f"{v:.3g}" for v in data["max_joint_error_rad"])
    free = ", ".join(f"{v:.3g}" for v in data["max_joint_error_free_rad"])
    return "\n".join([
        f"scenario {data['scenario']}: {data['status']}, {data['duration_s']:g} s simulated "
        f"in {data['steps']} steps of {data['dt_s'] * 1e3:g} ms",
        f"real-time factor {data['real_time_factor']:.2f} (wall {data['wall_s']:.2f} s)",
        f"contact force on arm 1: {data['max_stick_force_n']:.1f} N max filtered, "
        f"{data['peak_raw_stick_force_n']:.1f} N raw peak",
        f"max joint error [rad] (arm 1, arm 2): {err}; before the stick: {free}",
        "max torque [N m]: " + ", ".join(f"{v:.1f}" for v in data["max_torque_n_m"])
        + "; saturated steps: " + ", ".join(str(v) for v in data["saturated_steps"]),
    ] + ([f"log: {data['log_path']}"] if data["log_path"] else []))


@click.command("sim")
@click.option("--scenario", type=click.Choice(SCENARIOS), default="hold", show_default=True,
              help="hold: both arms hold their idle poses, the stick pushes arm 1.")
@click.option("--duration", "duration_s", type=click.FloatRange(min=0.001, max=3600.0),
              default=5.0, show_default=True, help="Simulated time [s].")
@click.option("--no-stick", is_flag=True, help="Leave the stick out.")
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of every noise.")
@click.option("--log", "log_path", type=click.Path(dir_okay=False, writable=True),
              default=None, help="Save the per-step log as a compressed .npz file.")
@click.option("--gui", is_flag=True, help="Show PyBullet's GUI (needs a display).")
@click.option("--json", "as_json", is_flag=True, help="Print the result as JSON.")
def sim_command(scenario: str, duration_s: float, no_stick: bool, seed: int,
                log_path: str | None, gui: bool, as_json: bool) -> None:
    """Run the PyBullet plant (two PUMA 560s at 1 kHz) and report contact force,
    joint errors and the real-time factor."""
    if gui and not _has_display():
        click.echo("error: --gui needs a display (DISPLAY is not set)", err=True)
        sys.exit(1)
    from verification.sim.config import WorldConfig
    from verification.sim.scenarios import run_hold

    try:
        result = run_hold(duration_s, config=WorldConfig(seed=seed), stick=not no_stick,
                          log_path=log_path, gui=gui)
    except (SimError, RobotError) as err:
        click.echo(f"error: {err}", err=True)
        sys.exit(1)
    except OSError as err:
        where = f"{err.filename}: " if err.filename else ""
        click.echo(f"error: {where}{err.strerror or err}", err=True)
        sys.exit(1)
    data = result.to_dict()
    click.echo(json.dumps(data, indent=2) if as_json else format_result(data))
    if result.status != "ok":
        click.echo(f"error: scenario {scenario} {result.status}", err=True)
        sys.exit(1)
