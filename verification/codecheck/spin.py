"""The ``spin`` check (issue 10 §2): SPIN's exhaustive search of the printed Promela model
agrees with petrikit on the states, the deadlocks and the invariants.

The model (:func:`codegen.promela_printer.print_promela`) stores M0 as its initial state and
fires each transition in one ``d_step``, so SPIN's *states stored* are exactly the reachable
markings and its *transitions* (``= stored + matched``) are the reachability graph's edges
plus one (the initial state is stored without a transition). Compiled with ``-DSAFETY``
(no cycle search), ``-DNOREDUCE`` (no partial-order reduction: with one process it would
remove nothing, but the flag rules it out) and full state storage (no bitstate, no hash
compaction), the search is exhaustive unless pan says otherwise (depth limit, memory limit),
and each such end is reported as a status, never hidden.

pan runs on two builds of the model. The net alone (``spin -DBARE_NET``, pan ``-A``:
assertions off) gives the states, the edges and the invalid end states, i.e. the dead
markings (each is stored once, so reported once); these are the net's own even where a
property fails, since the monitors that would make such a marking a self-loop are left out.
The monitored model (pan ``-E``: end states off) gives the assertion violations. One run
could not tell invalid end states from assertion violations apart in its error count, and
pan prints a repeated error message only once (``dfs_uerror``).

The verdict compares, for a net and the model printed from it: states stored = petrikit's
states, edges = petrikit's edges, invalid end states = petrikit's dead markings (so the
deadlock verdicts agree), no assertion violated (every P-invariant petrikit computed and the
place bound hold on every reachable marking). The check passes on agreement: a net with a
deadlock passes when SPIN finds the same dead markings as petrikit.
"""

from __future__ import annotations

import contextlib
import enum
import math
import re
import shutil
import subprocess
import tempfile
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from codegen.errors import CodegenError
from codegen.promela_printer import BARE_NET, PromelaSource, place_invariants, print_promela
from codegen.supervisor import SupervisorModel, supervisor_model
from petrikit.analysis.bounds import state_space_bounds
from petrikit.analysis.invariants import invariant_analysis
from petrikit.analysis.properties import Evidence, decide_deadlock
from petrikit.analysis.reachability import ExplorationLimits, explore
from petrikit.errors import LimitError
from petrikit.net import PetriNet
from petrikit.verdict import Verdict
from verification.errors import ToolError

__all__ = ["PanRun", "SearchSettings", "SpinLimits", "SpinResult", "SpinSearch", "SpinStatus",
           "check_spin", "run_spin", "search_settings"]

#: pan prints its counts with ``%9.8g``: exact below 10**8.
_EXACT_COUNT = 10**8
_INSTALL = {"spin": "apt-get install spin", "gcc": "apt-get install gcc"}


class SpinStatus(enum.StrEnum):
    """How a pan search ended: ``complete`` (exhaustive) or what cut it short.

    ``depth_limit``, ``memory_limit``, ``timeout``: the limit pan (or the clock) hit;
    ``stopped``: pan printed no full-search summary, or counts past its printed precision.
    """

    COMPLETE = "complete"
    DEPTH_LIMIT = "depth_limit"
    MEMORY_LIMIT = "memory_limit"
    TIMEOUT = "timeout"
    STOPPED = "stopped"


@dataclass(frozen=True)
class SpinLimits:
    """The user's limits on one check; every setting of the search derives from them.

    Attributes
    ----------
    max_states : int
        Largest state space the check is sized for (petrikit's exploration and pan's depth
        and hash table) [states].
    memory_mb : int
        pan's memory limit (``-DMEMLIM``) [MiB].
    timeout_s : float
        Wall-clock budget for petrikit's exploration and for spin, gcc and pan on both
        builds together [s].

    Raises
    ------
    LimitError
        A limit is not positive.
    """

    max_states: int = 1_000_000
    memory_mb: int = 1024
    timeout_s: float = 60.0

    def __post_init__(self) -> None:
        if self.max_states < 1 or self.memory_mb < 1 or not self.timeout_s > 0:
            raise LimitError(f"SPIN limits max_states {self.max_states}, memory_mb "
                             f"{self.memory_mb}, timeout_s {self.timeout_s} must all be > 0")


@dataclass(frozen=True)
class SearchSettings:
    """pan's settings, derived from the net's size and the limits (:func:`search_settings`).

    Attributes
    ----------
    state_bound : int
        min((bound + 1) ** n_places, max_states): no more markings than this exist within
        the limits [states].
    max_depth : int
        ``-m``: a depth-first path visits each state at most once, so ``state_bound + 1``
        never cuts a search that fits ``state_bound``.
    hash_bits : int
        ``-w``: a hash table of about twice ``state_bound`` slots.
    vector_bytes : int
        ``-DVECTORSZ``: room for the marking (one byte per place) and pan's process header.
    memory_mb : int
        ``-DMEMLIM`` [MiB].

    pan.c is compiled at ``-O0``: gcc's optimiser costs more than it saves here (measured on
    2 loaded cores: Railroad-PT-005's monitored pan.c, 656 invariants, compiles in 4 s at
    -O0 and 15-22 s at -O1/-O2 for a 1838-state search; Kanban-PT-00005, 2.5 million
    states, searches in 28 s at -O0 and 20 s at -O1).
    """

    state_bound: int
    max_depth: int
    hash_bits: int
    vector_bytes: int
    memory_mb: int

    def compile_flags(self) -> list[str]:
        """gcc's flags for pan.c.

        Returns
        -------
        list of str
        """
        return ["-O0", "-DSAFETY", "-DNOREDUCE",
                f"-DMEMLIM={self.memory_mb}", f"-DVECTORSZ={self.vector_bytes}"]

    def to_dict(self) -> dict[str, Any]:
        """The settings as JSON-ready data.

        Returns
        -------
        dict
        """
        return {"state_bound": self.state_bound, "max_depth": self.max_depth,
                "hash_bits": self.hash_bits, "vector_bytes": self.vector_bytes,
                "memory_mb": self.memory_mb, "compile_flags": self.compile_flags()}


def search_settings(model: SupervisorModel, limits: SpinLimits) -> SearchSettings:
    """pan's depth, hash size and memory for a model, from its size and the limits.

    Parameters
    ----------
    model : SupervisorModel
        The supervisor (its place count and bound size the search).
    limits : SpinLimits

    Returns
    -------
    SearchSettings

    Examples
    --------
    >>> from petrikit.models import carry_feedback
    >>> from codegen.supervisor import supervisor_model
    >>> s = search_settings(supervisor_model(carry_feedback(), 1), SpinLimits())
    >>> s.state_bound, s.max_depth, s.hash_bits
    (1024, 1025, 11)
    """
    state_bound = min((model.bound + 1) ** model.n_places, limits.max_states)
    hash_bits = min(max(math.ceil(math.log2(state_bound)) + 1, 10), 30)
    return SearchSettings(state_bound=state_bound, max_depth=state_bound + 1,
                          hash_bits=hash_bits, vector_bytes=max(1024, model.n_places + 64),
                          memory_mb=limits.memory_mb)


@dataclass(frozen=True)
class PanRun:
    """The figures of one pan run, as pan printed them.

    Attributes
    ----------
    status : SpinStatus
    states_stored, states_matched, transitions : int
        pan's counts (``transitions = stored + matched``).
    depth_reached : int
        The deepest depth-first path [steps].
    errors : int
        pan's error count (with ``-c0`` it counts every error and goes on).
    messages : tuple of str
        The distinct error messages printed (pan drops a message equal to the previous one).
    seconds : float
        Wall time [s].
    """

    status: SpinStatus
    states_stored: int
    states_matched: int
    transitions: int
    depth_reached: int
    errors: int
    messages: tuple[str, ...]
    seconds: float

    def to_dict(self) -> dict[str, Any]:
        """The run as JSON-ready data.

        Returns
        -------
        dict
        """
        return {"status": self.status.value, "states_stored": self.states_stored,
                "states_matched": self.states_matched, "transitions": self.transitions,
                "depth_reached": self.depth_reached, "errors": self.errors,
                "messages": list(self.messages), "seconds": self.seconds}


@dataclass(frozen=True)
class SpinSearch:
    """SPIN's exhaustive search of one model: the end-state run and the assertion run.

    Attributes
    ----------
    net_run : PanRun
        The net alone (``spin -DBARE_NET``, ``pan -A``): its states, edges and invalid end
        states (its errors: dead markings).
    assertion_run : PanRun
        The monitored model (``pan -E``): its errors are assertion violations.
    settings : SearchSettings
    seconds : float
        Wall time of spin, gcc and both runs [s].
    """

    net_run: PanRun
    assertion_run: PanRun
    settings: SearchSettings
    seconds: float

    @property
    def status(self) -> SpinStatus:
        """``complete`` when both runs are, else the first run's limit."""
        for run in (self.net_run, self.assertion_run):
            if run.status is not SpinStatus.COMPLETE:
                return run.status
        return SpinStatus.COMPLETE

    @property
    def states(self) -> int:
        """States stored: the reachable markings."""
        return self.net_run.states_stored

    @property
    def edges(self) -> int:
        """Transitions executed, less the initial state's count: the graph's edges."""
        return max(self.net_run.transitions - 1, 0)

    @property
    def invalid_end_states(self) -> int:
        """Dead markings: states where no transition is enabled."""
        return self.net_run.errors

    @property
    def assertion_violations(self) -> int:
        """Failed assertions (P-invariants and the place bound)."""
        return self.assertion_run.errors

    def to_dict(self) -> dict[str, Any]:
        """The search as JSON-ready data.

        Returns
        -------
        dict
        """
        return {"status": self.status.value, "states": self.states, "edges": self.edges,
                "invalid_end_states": self.invalid_end_states,
                "assertion_violations": self.assertion_violations,
                "net_run": self.net_run.to_dict(),
                "assertion_run": self.assertion_run.to_dict(),
                "settings": self.settings.to_dict(), "seconds": self.seconds}


def _tool(name: str, package: str) -> str:
    path = shutil.which(name)
    if path is None:
        raise ToolError(f"{name}: not found on PATH; the spin check needs it "
                        f"(install it with `{_INSTALL[package]}`)")
    return path


def _remaining(deadline: float, step: str) -> float:
    left = deadline - time.perf_counter()
    if left <= 0:
        raise ToolError(f"the spin check's time limit ran out before {step}")
    return left


def _translate(command: list[str], folder: Path, deadline: float, step: str) -> None:
    try:
        done = subprocess.run(command, cwd=folder, capture_output=True, text=True,
                              timeout=_remaining(deadline, step), check=False)
    except subprocess.TimeoutExpired as exc:
        raise ToolError(f"{step} ran past the spin check's time limit") from exc
    if done.returncode != 0:
        tail = (done.stdout + done.stderr).strip().splitlines()[-3:]
        raise ToolError(f"{step} failed (exit {done.returncode}): {' | '.join(tail)}")


def _count(pattern: str, output: str) -> int | None:
    match = re.search(pattern, output, re.MULTILINE)
    return None if match is None else int(float(match.group(1)))


def _parse_pan(output: str, seconds: float) -> PanRun:
    stored = _count(r"^\s*(\S+) states, stored", output)
    if "pan: reached -DMEMLIM bound" in output or "out of memory" in output:
        status = SpinStatus.MEMORY_LIMIT
    elif "max search depth too small" in output:
        status = SpinStatus.DEPTH_LIMIT
    elif (stored is None or "Full statespace search" not in output
          or "Search not completed" in output or stored >= _EXACT_COUNT):
        status = SpinStatus.STOPPED
    else:
        status = SpinStatus.COMPLETE
    summary = re.search(r"depth reached (\d+), errors: (\d+)", output)
    messages = tuple(dict.fromkeys(re.findall(r"^pan:\d+: (.*) \(at depth \d+\)$", output,
                                              re.MULTILINE)))
    return PanRun(status=status, states_stored=stored or 0,
                  states_matched=_count(r"^\s*(\S+) states, matched", output) or 0,
                  transitions=_count(r"^\s*(\S+) transitions \(= stored\+matched\)",
                                     output) or 0,
                  depth_reached=int(summary.group(1)) if summary else 0,
                  errors=int(summary.group(2)) if summary else 0,
                  messages=messages, seconds=seconds)


def _pan(folder: Path, settings: SearchSettings, mode: str, deadline: float) -> PanRun:
    command = ["./pan", mode, "-c0", "-n", f"-m{settings.max_depth}", f"-w{settings.hash_bits}"]
    started = time.perf_counter()
    try:
        done = subprocess.run(command, cwd=folder, capture_output=True, text=True,
                              timeout=_remaining(deadline, f"pan {mode}"), check=False)
    except subprocess.TimeoutExpired as exc:
        # TimeoutExpired carries the output read so far as bytes, even with text=True.
        raw = exc.stdout or b""
        partial = raw.decode(errors="replace") if isinstance(raw, bytes) else raw
        run = _parse_pan(partial, time.perf_counter() - started)
        return PanRun(SpinStatus.TIMEOUT, run.states_stored, run.states_matched,
                      run.transitions, run.depth_reached, run.errors, run.messages,
                      run.seconds)
    run = _parse_pan(done.stdout, time.perf_counter() - started)
    if run.status is SpinStatus.STOPPED and done.returncode != 0:
        tail = (done.stdout + done.stderr).strip().splitlines()[-3:]
        raise ToolError(f"pan {mode} failed (exit {done.returncode}): {' | '.join(tail)}")
    return run


def run_spin(source: PromelaSource, settings: SearchSettings, timeout_s: float, *,
             spin: str = "spin", cc: str = "gcc", workdir: Path | None = None) -> SpinSearch:
    """Translate, compile and search a Promela model exhaustively.

    Parameters
    ----------
    source : PromelaSource
        The model.
    settings : SearchSettings
        pan's depth, hash size and memory (:func:`search_settings`).
    timeout_s : float
        Wall-clock budget for the six subprocesses together (spin, gcc and pan on each
        build) [s].
    spin, cc : str
        The SPIN and C compiler executables.
    workdir : Path, optional
        Where to write the model and pan (kept); a temporary folder otherwise.

    Returns
    -------
    SpinSearch
        Both runs' figures; a run cut by a limit says so in its status (a run that the
        time limit left no time to start is a ``timeout`` with zero counts).

    Raises
    ------
    ToolError
        ``spin`` or the compiler is missing (the message names it and its Debian package),
        fails, or runs past the time limit.
    """
    spin_path, cc_path = _tool(spin, "spin"), _tool(cc, "gcc")
    started = time.perf_counter()
    deadline = started + timeout_s
    keep = workdir is not None
    with (contextlib.nullcontext(str(workdir)) if keep
          else tempfile.TemporaryDirectory(prefix="ep-spin-")) as where:
        folder = Path(where)
        folder.mkdir(parents=True, exist_ok=True)
        runs: list[PanRun] = []
        for build, defines, mode in (("net", [f"-D{BARE_NET}"], "-A"),
                                     ("monitored", [], "-E")):
            if runs and runs[-1].status is SpinStatus.TIMEOUT:  # no time left to build
                runs.append(PanRun(SpinStatus.TIMEOUT, 0, 0, 0, 0, 0, (), 0.0))
                continue
            place = folder / build
            place.mkdir(exist_ok=True)
            (place / source.file_name).write_text(source.text)
            _translate([spin_path, *defines, "-a", source.file_name], place, deadline,
                       " ".join(["spin", *defines, "-a"]))
            _translate([cc_path, *settings.compile_flags(), "-o", "pan", "pan.c"], place,
                       deadline, f"{cc} pan.c")
            runs.append(_pan(place, settings, mode, deadline))
        net_run, assertion_run = runs
    return SpinSearch(net_run, assertion_run, settings, time.perf_counter() - started)


@dataclass(frozen=True)
class SpinResult:
    """SPIN's search of the printed model against petrikit's analysis of the net.

    Attributes
    ----------
    net : str
        The net's name.
    digest : str
        The SupervisorModel's SHA-256 (as printed in the model's header).
    search : SpinSearch
        SPIN's figures.
    petrikit_states, petrikit_edges, petrikit_dead : int
        petrikit's complete reachability graph: markings, labelled edges, dead markings.
    petrikit_deadlock : Verdict
        :func:`petrikit.analysis.properties.decide_deadlock` on that graph.
    n_invariants : int
        P-invariants asserted (petrikit's minimal P-semiflows).
    invariants_complete : bool
        Whether petrikit's P-semiflow set is complete.
    violated : tuple of str
        The distinct failed assertions, with places named (``((P1+P0)==1)``).
    failures : tuple of str
        Why the check fails, one line each; empty when it passes.
    """

    net: str
    digest: str
    search: SpinSearch
    petrikit_states: int
    petrikit_edges: int
    petrikit_dead: int
    petrikit_deadlock: Verdict
    n_invariants: int
    invariants_complete: bool
    violated: tuple[str, ...]
    failures: tuple[str, ...] = field(default=())

    @property
    def passed(self) -> bool:
        """Whether SPIN agrees with petrikit and no assertion failed."""
        return not self.failures

    @property
    def states_agree(self) -> bool:
        """SPIN's states stored equal petrikit's markings."""
        return self.search.states == self.petrikit_states

    @property
    def deadlock_free(self) -> Verdict:
        """SPIN's verdict: TRUE when an exhaustive search met no invalid end state."""
        if self.search.invalid_end_states:
            return Verdict.FALSE
        complete = self.search.status is SpinStatus.COMPLETE
        return Verdict.TRUE if complete else Verdict.UNKNOWN

    @property
    def deadlock_agrees(self) -> bool:
        """SPIN's deadlock freedom is petrikit's, with the same number of dead markings."""
        petrikit_free = {Verdict.TRUE: Verdict.FALSE, Verdict.FALSE: Verdict.TRUE}.get(
            self.petrikit_deadlock, Verdict.UNKNOWN)
        return (self.deadlock_free is petrikit_free
                and self.search.invalid_end_states == self.petrikit_dead)

    @property
    def invariants_hold(self) -> bool:
        """No P-invariant assertion failed in an exhaustive search."""
        return (self.search.status is SpinStatus.COMPLETE
                and not any("==" in message for message in self.violated))

    @property
    def bound_holds(self) -> bool:
        """No place-bound assertion failed in an exhaustive search."""
        return (self.search.status is SpinStatus.COMPLETE
                and not any("<=" in message for message in self.violated))

    def to_dict(self) -> dict[str, Any]:
        """The check as JSON-ready data (the ``spin`` entry of ``verify-code --json``).

        Returns
        -------
        dict
            ``passed``, ``status``, ``failures``; ``states``, ``edges``, ``dead_markings``
            and ``deadlock_free`` each as ``{"spin": .., "petrikit": ..}`` (a verdict is
            true, false or null); ``invariants`` (count, complete, hold), ``bound_holds``,
            ``assertion_violations``, ``violated``, ``digest`` and SPIN's ``search``.
        """
        petrikit_free = {Verdict.TRUE: False, Verdict.FALSE: True}.get(self.petrikit_deadlock)
        return {"passed": self.passed, "status": self.search.status.value, "net": self.net,
                "failures": list(self.failures),
                "states": {"spin": self.search.states, "petrikit": self.petrikit_states},
                "edges": {"spin": self.search.edges, "petrikit": self.petrikit_edges},
                "dead_markings": {"spin": self.search.invalid_end_states,
                                  "petrikit": self.petrikit_dead},
                "deadlock_free": {"spin": self.deadlock_free.to_json(),
                                  "petrikit": petrikit_free},
                "invariants": {"count": self.n_invariants,
                               "complete": self.invariants_complete,
                               "hold": self.invariants_hold},
                "bound_holds": self.bound_holds,
                "assertion_violations": self.search.assertion_violations,
                "violated": list(self.violated), "digest": self.digest,
                "search": self.search.to_dict()}


def _named(message: str, place_ids: tuple[str, ...]) -> str:
    return re.sub(r"m\[(\d+)\]", lambda hit: place_ids[int(hit.group(1))], message)


def _failures(result: SpinResult) -> tuple[str, ...]:
    search, out = result.search, []
    if search.status is not SpinStatus.COMPLETE:
        out.append(f"SPIN's search is not exhaustive: {search.status.value} "
                   f"(depth {search.settings.max_depth}, {search.settings.memory_mb} MiB)")
    if search.net_run.states_stored != search.assertion_run.states_stored:
        out.append(f"pan's two runs stored {search.net_run.states_stored} and "
                   f"{search.assertion_run.states_stored} states")
    if not result.states_agree:
        out.append(f"states: SPIN stored {search.states}, petrikit reached "
                   f"{result.petrikit_states}")
    if search.edges != result.petrikit_edges:
        out.append(f"edges: SPIN executed {search.edges}, petrikit's graph has "
                   f"{result.petrikit_edges}")
    if not result.deadlock_agrees:
        out.append(f"deadlocks: SPIN found {search.invalid_end_states} invalid end states, "
                   f"petrikit {result.petrikit_dead} dead markings "
                   f"(deadlock {result.petrikit_deadlock.value})")
    if search.assertion_violations:
        out.append(f"{search.assertion_violations} assertion violations: "
                   f"{'; '.join(result.violated)}")
    return tuple(out)


def check_spin(net: PetriNet, model: SupervisorModel | None = None, *,
               limits: SpinLimits | None = None, spin: str = "spin", cc: str = "gcc",
               workdir: Path | None = None) -> SpinResult:
    """Run the ``spin`` check: the net's Promela model, searched by SPIN, against petrikit.

    Parameters
    ----------
    net : PetriNet
        The net petrikit analyses (the reference).
    model : SupervisorModel, optional
        The supervisor printed to Promela; by default the one built from ``net`` with the
        bound petrikit found. Pass another (a mutant) to see the check fail.
    limits : SpinLimits, optional
        State, memory and time limits.
    spin, cc : str
        The SPIN and C compiler executables.
    workdir : Path, optional
        Keep the model and pan there.

    Returns
    -------
    SpinResult
        ``passed`` and the figures of both sides.

    Raises
    ------
    CodegenError
        petrikit's exploration is not complete within ``limits.max_states`` (there is no
        supervisor to print), or ``model`` is over other places or transitions than ``net``.
    ToolError
        ``spin`` or ``gcc`` is missing, fails or runs past the time limit.
    """
    limits = limits or SpinLimits()
    started = time.perf_counter()
    graph = explore(net, ExplorationLimits(max_states=limits.max_states,
                                           max_seconds=limits.timeout_s))
    if not graph.is_complete:
        raise CodegenError(f"net {net.name!r}: petrikit's exploration ended {graph.status.value} "
                           f"after {graph.n_states} states (max_states {limits.max_states}); "
                           "the spin check compares complete state spaces")
    if model is None:
        model = supervisor_model(net, state_space_bounds(graph).max_tokens_in_place)
    if (model.place_ids, model.transition_ids) != (net.place_ids, net.transition_ids):
        raise CodegenError(f"the supervisor of {model.name!r} is over other places or "
                           f"transitions than net {net.name!r}")
    analysis = invariant_analysis(net)
    source = print_promela(model, place_invariants(model, analysis))
    search = run_spin(source, search_settings(model, limits),
                      limits.timeout_s - (time.perf_counter() - started), spin=spin, cc=cc,
                      workdir=workdir)
    violated = tuple(_named(m, model.place_ids) for m in search.assertion_run.messages)
    result = SpinResult(net=net.name, digest=source.digest, search=search,
                        petrikit_states=graph.n_states, petrikit_edges=graph.n_edges,
                        petrikit_dead=graph.n_dead,
                        petrikit_deadlock=decide_deadlock(Evidence(net, graph)).has_deadlock,
                        n_invariants=source.n_invariants,
                        invariants_complete=analysis.p_semiflows.is_complete,
                        violated=violated)
    return replace(result, failures=_failures(result))
