"""``eventplan codegen``: print the task's controller to C99 and/or Python (issue 10 §3).

The folder gets the supervisor (the net's tables and step), its Promela model, the
continuous controller of both arms and the profile planner, and ``manifest.json``
(:mod:`eventplan.generated.files`); ``eventplan verify-code`` checks what is there.

Data on stdout (the files written, or ``--json``: the manifest), messages on stderr. Exit
codes: 0 written, 1 a bad task file or a net the generator refuses (unbounded, counts past
255), 2 bad usage.
"""

from __future__ import annotations

import json
from pathlib import Path

import click

from eventplan.cli_support import fail_cleanly

__all__ = ["codegen_command"]


@click.command("codegen")
@click.option("--task", "task_file", default="carry", show_default=True,
              help="A task file (TOML), or the name of a built-in task.")
@click.option("--target", type=click.Choice(["c", "python", "all"]), default="all",
              show_default=True, help="Which printer (the Promela model comes with the C).")
@click.option("--out", "out_dir", type=click.Path(file_okay=False, path_type=Path),
              required=True, help="Folder to write into (created if missing).")
@click.option("--json", "as_json", is_flag=True, help="Print the manifest as JSON.")
@fail_cleanly
def codegen_command(task_file: str, target: str, out_dir: Path, as_json: bool) -> None:
    """Print the task's supervisor, controller and planner as C99 and/or Python."""
    from eventplan.generated.files import MANIFEST, write_generated

    folder = write_generated(task_file, out_dir, target)
    if as_json:
        click.echo(json.dumps({**folder.to_dict(), "folder": str(out_dir)}, indent=2))
        return
    for unit in folder.units:
        for name in unit.files:
            click.echo(str(out_dir / name))
    click.echo(str(out_dir / MANIFEST))
