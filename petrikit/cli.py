"""``petrikit``: the net verification command line, thin over the library.

Data goes to stdout, messages to stderr, progress only to a terminal. Exit codes: 0 ran
(a FALSE verdict included), 1 bad input or a failed run (one line ``error: ...`` on stderr,
no traceback), 2 bad usage (click's usage message). Every command has ``--json``, which
prints exactly what the Python result's ``to_dict()`` returns.
"""

from __future__ import annotations

import functools
import json
import os
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import click

from petrikit.analysis.reachability import ExplorationLimits, Progress
from petrikit.cli_params import FiniteFloatRange
from petrikit.errors import PetriKitError
from petrikit.limits import DEFAULT_MAX_MEMORY_MIB, DEFAULT_MAX_SECONDS, DEFAULT_MAX_STATES
from petrikit.net import PetriNet
from petrikit.symbolic import ENGINES

EXIT_INPUT_ERROR = 1


def fail_cleanly(command: Callable[..., Any]) -> Callable[..., Any]:
    """Turn the errors a user can cause into one line on stderr and exit code 1.

    Only petrikit's own errors (bad input, a refused limit), the operating system's (a file
    that cannot be read or written) and running out of memory are the user's; any other
    exception is a bug and keeps its traceback.

    Parameters
    ----------
    command : callable
        A click command's function.

    Returns
    -------
    callable
        The wrapped function.
    """

    @functools.wraps(command)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return command(*args, **kwargs)
        except BrokenPipeError:
            # The reader went away (``petrikit mcc ... | head``): end quietly. Point stdout
            # at /dev/null so that the interpreter's last flush does not fail again.
            _silence_stdout()
            sys.exit(0)
        except PetriKitError as err:
            click.echo(f"error: {err}", err=True)
        except OSError as err:
            where = f"{err.filename}: " if err.filename else ""
            click.echo(f"error: {where}{err.strerror or err}", err=True)
        except MemoryError:
            click.echo("error: out of memory; lower --max-memory or --max-states", err=True)
        sys.exit(EXIT_INPUT_ERROR)

    return wrapper


def _silence_stdout() -> None:
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):  # no file descriptor (a test runner's capture)
        pass


NET_FORMATS = {".pnml": "PNML", ".net": "TINA", ".lola": "LoLA"}


def read_net(source: str) -> PetriNet:
    """The net of a file, by its suffix (``.pnml``, TINA ``.net``, ``.lola``), or of stdin.

    Parameters
    ----------
    source : str
        A path, or ``-`` (stdin, read as PNML).

    Returns
    -------
    PetriNet

    Raises
    ------
    PNMLError
        If the file cannot be read as a net of its format.
    """
    from petrikit.pnml import parse_pnml, read_pnml

    if source == "-":
        data = sys.stdin.buffer.read()
        return parse_pnml(data, "<stdin>")
    suffix = Path(source).suffix.lower()
    if suffix == ".net":
        from petrikit.tina import read_tina

        return read_tina(source)
    if suffix == ".lola":
        from petrikit.lola import read_lola

        return read_lola(source)
    return read_pnml(source)


def write_net(net: PetriNet, target: str) -> bytes:
    """The text of a net in the format that ``target``'s suffix names.

    Parameters
    ----------
    net : PetriNet
    target : str
        A file name ending in ``.pnml``, ``.net`` (TINA) or ``.lola``.

    Returns
    -------
    bytes
        The file's content, UTF-8.

    Raises
    ------
    PNMLError
        If the suffix names no format petrikit writes.
    """
    from petrikit.lola import write_lola
    from petrikit.pnml import write_pnml
    from petrikit.tina import write_tina

    out_format = net_format(target)
    if out_format == "TINA":
        return write_tina(net).encode("utf-8")
    if out_format == "LoLA":
        return write_lola(net).encode("utf-8")
    return write_pnml(net)


def net_format(target: str) -> str:
    """The format (``PNML``, ``TINA``, ``LoLA``) that a file name's suffix names.

    Parameters
    ----------
    target : str
        A file name.

    Returns
    -------
    str

    Raises
    ------
    PNMLError
        If the suffix is none of ``.pnml``, ``.net``, ``.lola``.
    """
    from petrikit.errors import PNMLError

    suffix = Path(target).suffix.lower()
    if suffix not in NET_FORMATS:
        raise PNMLError(f"cannot tell the format from the suffix '{suffix}'; use one of "
                        f"{', '.join(NET_FORMATS)}", path=target)
    return NET_FORMATS[suffix]


def limit_options(command: Callable[..., Any]) -> Callable[..., Any]:
    """The limits shared by the analysis commands, with the defaults of petrikit.limits.

    Parameters
    ----------
    command : callable
        A click command's function.

    Returns
    -------
    callable
        The command with ``--max-states``, ``--max-memory`` and ``--max-seconds``.
    """
    options = [
        click.option("--max-states", type=click.IntRange(min=1, max=2**31 - 1),
                     default=DEFAULT_MAX_STATES,
                     show_default=True, help="Largest number of markings to store."),
        click.option("--max-memory", "max_memory_mb", type=click.IntRange(min=1),
                     default=DEFAULT_MAX_MEMORY_MIB, show_default=True,
                     help="Memory for states, table and edges [MiB]."),
        click.option("--max-seconds", type=FiniteFloatRange(min=0, min_open=True),
                     default=DEFAULT_MAX_SECONDS, show_default=True,
                     help="Wall-clock budget of the run [s]; coverability, the semiflows, "
                          "the LP bounds and the directed walks get fixed shares of it."),
    ]
    for option in reversed(options):
        command = option(command)
    return command


def make_limits(max_states: int, max_memory_mb: int, max_seconds: float,
                store_edges: bool = True) -> ExplorationLimits:
    """Limits from the command-line options.

    Parameters
    ----------
    max_states : int
    max_memory_mb : int
        [MiB].
    max_seconds : float
        [s].
    store_edges : bool

    Returns
    -------
    ExplorationLimits
    """
    return ExplorationLimits(max_states, max_memory_mb * 2**20, max_seconds, store_edges)


def terminal_progress() -> Callable[[Progress], None] | None:
    """A progress printer on stderr when it is a terminal, else None.

    Returns
    -------
    callable or None
    """
    if not sys.stderr.isatty():
        return None

    def show(p: Progress) -> None:
        rate = p.states / p.elapsed_s if p.elapsed_s else 0.0
        click.echo(
            f"\r{p.states:,} states, {p.expanded:,} expanded, {p.edges:,} edges, "
            f"{rate:,.0f} states/s, {p.bytes_used / 2**20:,.0f} MiB",
            err=True, nl=False,
        )

    return show


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="eventplan")
def main() -> None:
    """Verify Place/Transition nets: bounds, deadlocks, liveness, invariants, queries."""


@main.command("mcc")
@click.argument("model_dir", type=click.Path(file_okay=False, allow_dash=True, path_type=Path))
@click.option("--examination", "-e", "examinations", multiple=True,
              help="MCC examination (repeatable); default: $BK_EXAMINATION.")
@click.option("--json", "as_json", is_flag=True,
              help="Print the answers as a JSON list of {examination, key, value, techniques}.")
@click.option("--engine", type=click.Choice(ENGINES), default="auto", show_default=True,
              help="State space: explicit, symbolic (decision diagrams), or auto (explicit "
                   "while it fits the limits, symbolic beyond).")
@limit_options
@fail_cleanly
def mcc_command(model_dir: Path, examinations: tuple[str, ...], as_json: bool, engine: str,
                max_states: int, max_memory_mb: int, max_seconds: float) -> None:
    """Answer MCC examinations for MODEL_DIR/model.pnml in the contest's format.

    MODEL_DIR '-' reads the net from stdin (the formula examinations then have no file).
    LTL and CTL examinations answer DO_NOT_COMPETE; a formula that cannot be read answers
    CANNOT_COMPUTE, with a warning on stderr, and the others are answered.
    """
    from petrikit.mcc.examinations import ExaminationError, answer_examinations

    if not examinations:
        from_env = os.environ.get("BK_EXAMINATION")
        if not from_env:
            raise ExaminationError("no examination: give --examination or set BK_EXAMINATION")
        examinations = (from_env,)
    from_stdin = str(model_dir) == "-"
    net = read_net("-" if from_stdin else str(model_dir / "model.pnml"))
    limits = make_limits(max_states, max_memory_mb, max_seconds)
    progress = terminal_progress()
    def explored(graph) -> None:
        if not graph.is_complete:  # the contest lines have no place for it: a message
            click.echo(f"note: exploration stopped ({graph.status}) after {graph.n_states} "
                       f"states and {graph.n_edges} edges", err=True)

    answers = answer_examinations(net, examinations, None if from_stdin else model_dir,
                                  limits, progress, explored, engine)
    if progress is not None:
        click.echo("", err=True)
    for answer in answers:
        if answer.reason:
            click.echo(f"warning: {answer.reason}", err=True)
    if as_json:
        click.echo(json.dumps([answer.to_dict() for answer in answers], indent=2))
        return
    for answer in answers:
        click.echo(answer.line())


@main.command("export-model")
@click.argument("name")
@click.option("--json", "as_json", is_flag=True,
              help='Print {"name": NAME, "pnml": the PNML text} as JSON.')
@fail_cleanly
def export_model_command(name: str, as_json: bool) -> None:
    """Print a built-in net (carry-printed, carry-no-feedback, carry-feedback) as PNML."""
    from petrikit.models import carry_model
    from petrikit.pnml import write_pnml

    pnml = write_pnml(carry_model(name))
    if as_json:
        click.echo(json.dumps({"name": name, "pnml": pnml.decode("utf-8")}, indent=2))
        return
    sys.stdout.buffer.write(pnml)


@main.command("convert")
@click.argument("in_file", type=click.Path(dir_okay=False, allow_dash=True, path_type=Path))
@click.argument("out_file", type=click.Path(dir_okay=False, allow_dash=True, path_type=Path))
@click.option("--to", "to_format", type=click.Choice(["pnml", "net", "lola"]),
              help="Output format; default: OUT_FILE's suffix (needed when OUT_FILE is '-').")
@click.option("--json", "as_json", is_flag=True,
              help='Print {"in", "out", "format", "places", "transitions", "arcs"} as JSON '
                   '(and "text", the converted net, when OUT_FILE is \'-\').')
@fail_cleanly
def convert_command(in_file: Path, out_file: Path, to_format: str | None,
                    as_json: bool) -> None:
    """Convert IN_FILE to OUT_FILE between PNML (.pnml), TINA (.net) and LoLA (.lola).

    The formats come from the suffixes ('-' reads PNML from stdin; '-' as OUT_FILE writes
    to stdout in the --to format). Inhibitor, read and timed arcs are refused.
    """
    to_stdout = str(out_file) == "-"
    if to_stdout and to_format is None:
        raise click.UsageError("writing to stdout ('-') needs --to pnml|net|lola")
    target = f"out.{to_format}" if to_format else str(out_file)
    out_format = net_format(target)  # a bad suffix fails before the input is read
    net = read_net(str(in_file))
    data = write_net(net, target)
    summary = {"in": str(in_file), "out": str(out_file),
               "format": out_format, "places": net.n_places,
               "transitions": net.n_transitions, "arcs": net.n_arcs}
    if not to_stdout:
        out_file.write_bytes(data)
    if as_json:
        if to_stdout:
            summary["text"] = data.decode("utf-8")
        click.echo(json.dumps(summary, indent=2))
    elif to_stdout:
        sys.stdout.buffer.write(data)
    else:
        click.echo(f"{out_file}: {net.n_places} places, {net.n_transitions} transitions, "
                   f"{net.n_arcs} arcs ({summary['format']})", err=True)


@main.command("verify")
@click.argument("net_file", type=click.Path(dir_okay=False, allow_dash=True, path_type=Path))
@click.option("--query", "-q", "queries", multiple=True,
              help="Reachability query, e.g. 'EF P6 >= 1 and P2 = 0' (repeatable).")
@click.option("--json", "as_json", is_flag=True, help="Print the report as JSON.")
@click.option("--dot", "dot_file", type=click.Path(dir_okay=False, path_type=Path),
              help="Also write the reachability graph as Graphviz DOT to this file.")
@click.option("--engine", type=click.Choice(ENGINES), default="auto", show_default=True,
              help="State space: explicit, symbolic (decision diagrams), or auto (explicit "
                   "while it fits the limits, symbolic beyond).")
@limit_options
@fail_cleanly
def verify_command(net_file: Path, queries: tuple[str, ...], as_json: bool,
                   dot_file: Path | None, engine: str, max_states: int, max_memory_mb: int,
                   max_seconds: float) -> None:
    """Verify NET_FILE (.pnml, TINA .net, .lola; '-' reads PNML from stdin): bounds, safety,
    deadlocks, liveness, invariants."""
    from petrikit.errors import GraphError
    from petrikit.verify import format_report, verify_net

    net = read_net(str(net_file))
    limits = make_limits(max_states, max_memory_mb, max_seconds)
    report = verify_net(net, queries, limits, terminal_progress(), engine)
    # The report first: a --dot that cannot be written does not lose it.
    if as_json:
        click.echo(json.dumps(report.to_dict(), indent=2))
    else:
        click.echo(format_report(report))
    if dot_file is not None:
        from petrikit.analysis.graph_export import to_dot  # networkx: only for --dot

        try:
            dot_file.write_text(to_dot(report.graph))
        except GraphError as err:
            raise GraphError(f"--dot: {err}") from None
        if not report.graph.is_complete:
            click.echo(f"{dot_file}: partial graph ({report.graph.status.value}, "
                       f"{report.graph.n_states} states)", err=True)


from petrikit.batch_cli import make_batch_command  # noqa: E402  (its body lives there)

main.add_command(make_batch_command(fail_cleanly))

if __name__ == "__main__":
    main()
