"""``eventplan codegen``: print the task's supervisor to C99 and/or Python (issue 10, so far the
supervisor: the net's tables and step; the continuous controller follows).

Data on stdout (the files written, or ``--json``), messages on stderr. Exit codes: 0 written,
1 a bad task file or a net the generator refuses (unbounded, counts past 255), 2 bad usage.
"""

from __future__ import annotations

import json
from pathlib import Path

import click

from eventplan.cli_support import InputError, fail_cleanly

__all__ = ["codegen_command"]


@click.command("codegen")
@click.option("--task", "task_file", default="carry", show_default=True,
              help="A task file (TOML), or the name of a built-in task.")
@click.option("--target", type=click.Choice(["c", "python", "all"]), default="all",
              show_default=True, help="Which printer.")
@click.option("--out", "out_dir", type=click.Path(file_okay=False, path_type=Path),
              required=True, help="Folder to write into (created if missing).")
@click.option("--json", "as_json", is_flag=True, help="Print what was written as JSON.")
@fail_cleanly
def codegen_command(task_file: str, target: str, out_dir: Path, as_json: bool) -> None:
    """Print the task's supervisor (net tables and step) as C99 and/or Python."""
    from codegen.c_printer import print_c
    from codegen.errors import CodegenError
    from codegen.py_printer import print_python
    from codegen.supervisor import supervisor_model
    from eventplan.task import load_task
    from petrikit.analysis.bounds import state_space_bounds
    from petrikit.analysis.reachability import ExplorationLimits, explore

    task = load_task(task_file, check_reach=False, certify_gains=False)
    graph = explore(task.net, ExplorationLimits(max_states=10**6))
    if not graph.is_complete:
        raise InputError(f"{task.source}: the net's reachability graph is not complete within "
                         f"10^6 states ({graph.status}): no bound to size the tables with")
    try:
        model = supervisor_model(task.net, state_space_bounds(graph).max_tokens_in_place)
    except CodegenError as err:
        raise InputError(f"{task.source}: {err}") from None
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    if target in ("c", "all"):
        c = print_c(model)
        for name, text in ((c.header_name, c.header), (f"{c.prefix}.c", c.source)):
            (out_dir / name).write_text(text)
            written.append(out_dir / name)
    if target in ("python", "all"):
        path = out_dir / f"ep_{model.name.replace('-', '_')}_supervisor.py"
        path.write_text(print_python(model))
        written.append(path)
    if as_json:
        click.echo(json.dumps({"task": task.name, "net": model.name, "sha256": model.digest(),
                               "files": [str(p) for p in written]}, indent=2))
    else:
        for path in written:
            click.echo(str(path))
