"""The contest's BenchKit workflow on a cluster: every (model, examination) as one dask
task with its own limits, the answer lines collected, and the agreement with the oracle.

A task runs ``petrikit mcc MODEL_DIR --examination EXAM --json`` in a child process of its
worker (:func:`answer_task`): the analyses get ``timeout_s`` as their wall-clock budget
(``--max-seconds``, so that they end with an honest partial answer), and the child is
killed ``KILL_GRACE_S`` later if it has not answered, when the task's lines become
``CANNOT_COMPUTE``. Limits inside one process are cooperative; only a separate process can
be stopped whatever step it is in, and a crash or an exhausted memory there costs one task,
not the worker.

dask is imported only when a batch runs (``petrikit --help`` stays light).
"""

from __future__ import annotations

import json
import logging
import subprocess
import sys
import time
import uuid
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from petrikit.errors import PetriKitError
from petrikit.limits import DEFAULT_MAX_MEMORY_MIB, DEFAULT_MAX_STATES
from petrikit.mcc.context import Answer

__all__ = ["KILL_GRACE_S", "ORACLE_SUFFIX", "BatchError", "BatchTask", "TaskLimits",
           "TaskOutcome", "agreement", "answer_task", "dask_client", "expected_keys",
           "find_models", "oracle_answers", "run_batch"]

#: How long after its budget a task's process is killed [s] (start-up and output).
KILL_GRACE_S = 10.0
#: How long a batch waits for a scheduler given by address [s].
CONNECT_TIMEOUT_S = 10.0
#: The suffix of each examination's oracle file, ``oracle/<model>-<SUFFIX>.out``.
ORACLE_SUFFIX = {"StateSpace": "SS", "ReachabilityDeadlock": "RD", "OneSafe": "OS",
                 "QuasiLiveness": "QL", "Liveness": "L", "StableMarking": "SM",
                 "UpperBounds": "UB", "ReachabilityCardinality": "RC",
                 "ReachabilityFireability": "RF"}
STATE_SPACE_KEYS = ("STATES", "TRANSITIONS", "MAX_TOKEN_IN_PLACE", "MAX_TOKEN_PER_MARKING")


class BatchError(PetriKitError, ValueError):
    """A batch that cannot start: no model, an unknown examination, no scheduler."""


@dataclass(frozen=True)
class TaskLimits:
    """What one task may use.

    Attributes
    ----------
    timeout_s : float, s
        Wall-clock budget of the analyses; the process is killed ``KILL_GRACE_S`` later.
    max_states : int
    max_memory_mib : int, MiB
        The state store's memory (``petrikit mcc --max-memory``).
    kill_grace_s : float, s
        How long after ``timeout_s`` the process is killed.
    """

    timeout_s: float = 60.0
    max_states: int = DEFAULT_MAX_STATES
    max_memory_mib: int = DEFAULT_MAX_MEMORY_MIB
    kill_grace_s: float = KILL_GRACE_S


@dataclass(frozen=True)
class BatchTask:
    """One (model, examination) pair.

    Attributes
    ----------
    model_dir : Path
        An MCC model folder (``model.pnml``, the formula files, maybe ``oracle/``).
    examination : str
    """

    model_dir: Path
    examination: str

    @property
    def model(self) -> str:
        """The model's name (its folder's)."""
        return self.model_dir.name


@dataclass(frozen=True)
class TaskOutcome:
    """What one task answered.

    Attributes
    ----------
    task : BatchTask
    status : str
        ``ok``, ``timeout`` (killed after its budget: every line CANNOT_COMPUTE) or
        ``error`` (the process failed: ``error`` says why).
    answers : tuple of Answer
    wall_s : float, s
    error : str
    oracle : dict of str to str, or None
        The oracle's value word per key (``TRUE``, ``FALSE``, a number), None without an
        oracle file.
    """

    task: BatchTask
    status: str
    answers: tuple[Answer, ...]
    wall_s: float
    error: str = ""
    oracle: dict[str, str] | None = field(default=None)

    def rows(self) -> list[dict[str, Any]]:
        """One JSON- and CSV-ready row per answer line.

        Returns
        -------
        list of dict
            ``model``, ``examination``, ``key``, ``value`` (the line's word: ``TRUE``,
            ``FALSE``, a number, ``CANNOT_COMPUTE``, ``DO_NOT_COMPETE``), ``techniques``,
            ``line``, ``oracle`` (the oracle's word or None), ``agrees`` (True, False, or
            None where there is nothing to compare), ``status``, ``wall_s``.
        """
        out = []
        for answer in self.answers:
            word = value_word(answer)
            expected = (self.oracle or {}).get(answer.key)
            agrees = None if expected is None or word in ("CANNOT_COMPUTE", "DO_NOT_COMPETE") \
                else word == expected
            out.append({"model": self.task.model, "examination": self.task.examination,
                        "key": answer.key, "value": word,
                        "techniques": " ".join(answer.techniques), "line": answer.line(),
                        "oracle": expected, "agrees": agrees, "status": self.status,
                        "wall_s": round(self.wall_s, 3)})
        return out

    def to_dict(self) -> dict[str, Any]:
        """The outcome as JSON-ready data.

        Returns
        -------
        dict
            ``model``, ``model_dir``, ``examination``, ``status``, ``error`` (or None),
            ``wall_s``, ``answers`` (:meth:`rows`).
        """
        return {"model": self.task.model, "model_dir": str(self.task.model_dir),
                "examination": self.task.examination, "status": self.status,
                "error": self.error or None, "wall_s": round(self.wall_s, 3),
                "answers": self.rows()}


def value_word(answer: Answer) -> str:
    """The value part of an answer line (``TRUE``, ``FALSE``, ``42``, ``CANNOT_COMPUTE``).

    Parameters
    ----------
    answer : Answer

    Returns
    -------
    str
    """
    if not answer.competes:
        return "DO_NOT_COMPETE"
    if answer.value is None:
        return "CANNOT_COMPUTE"
    if isinstance(answer.value, bool):
        return "TRUE" if answer.value else "FALSE"
    return str(int(answer.value))


def find_models(paths: Sequence[Path]) -> list[Path]:
    """The model folders named: each path is one (it holds ``model.pnml``) or holds some.

    Parameters
    ----------
    paths : sequence of Path

    Returns
    -------
    list of Path
        In the order given, each folder's models sorted by name, no folder twice.

    Raises
    ------
    BatchError
        A path that is neither, naming it.
    """
    found: list[Path] = []
    for path in paths:
        if (path / "model.pnml").is_file():
            models = [path]
        elif path.is_dir():
            models = sorted(p for p in path.iterdir() if (p / "model.pnml").is_file())
        else:
            raise BatchError(f"{path}: no such folder")
        if not models:
            raise BatchError(f"{path}: neither holds model.pnml nor has a folder that does")
        found += [m for m in models if m not in found]
    return found


def expected_keys(model_dir: Path, examination: str) -> tuple[str, ...]:
    """The keys of an examination's answer lines, without answering it.

    Parameters
    ----------
    model_dir : Path
    examination : str

    Returns
    -------
    tuple of str
        The four StateSpace figures, the formula ids, or the examination's name.
    """
    from petrikit.mcc.examinations import FORMULA_EXAMINATIONS

    if examination == "StateSpace":
        return STATE_SPACE_KEYS
    if examination in FORMULA_EXAMINATIONS:
        from petrikit.mcc.formulas import read_examination

        try:
            return tuple(p.id for p in read_examination(model_dir, examination))
        except PetriKitError:
            return (examination,)
    return (examination,)


def oracle_answers(model_dir: Path, examination: str) -> dict[str, str] | None:
    """The oracle's value word per key, from ``oracle/<model>-<EX>.out``.

    Parameters
    ----------
    model_dir : Path
    examination : str

    Returns
    -------
    dict of str to str, or None
        None when there is no oracle file for it.
    """
    suffix = ORACLE_SUFFIX.get(examination)
    path = model_dir / "oracle" / f"{model_dir.name}-{suffix}.out"
    if suffix is None or not path.is_file():
        return None
    words: dict[str, str] = {}
    for line in path.read_text().splitlines()[1:]:  # the first line names model and exam
        parts = line.split()
        if len(parts) >= 3 and parts[0] in ("FORMULA", "STATE_SPACE"):
            words[parts[1]] = parts[2]
    return words


def answer_task(task: BatchTask, limits: TaskLimits) -> TaskOutcome:
    """Answer one examination of one model in a child process, within its limits.

    Parameters
    ----------
    task : BatchTask
    limits : TaskLimits

    Returns
    -------
    TaskOutcome
        ``timeout`` with CANNOT_COMPUTE lines when the process overran its budget by
        ``limits.kill_grace_s``; ``error`` with the process's last stderr line when it failed.
    """
    command = [sys.executable, "-m", "petrikit.cli", "mcc", str(task.model_dir),
               "--examination", task.examination, "--json",
               "--max-seconds", repr(limits.timeout_s), "--max-states", str(limits.max_states),
               "--max-memory", str(limits.max_memory_mib)]
    oracle = oracle_answers(task.model_dir, task.examination)
    start = time.perf_counter()
    try:
        done = subprocess.run(command, capture_output=True, text=True,
                              timeout=limits.timeout_s + limits.kill_grace_s, check=False)
    except subprocess.TimeoutExpired:  # subprocess.run killed the child
        wall = time.perf_counter() - start
        reason = f"killed after {wall:.1f} s (budget {limits.timeout_s:g} s)"
        answers = tuple(Answer(task.examination, key, None, reason=reason)
                        for key in expected_keys(task.model_dir, task.examination))
        return TaskOutcome(task, "timeout", answers, wall, reason, oracle)
    wall = time.perf_counter() - start
    if done.returncode != 0:
        last = (done.stderr.strip().splitlines() or [f"exit code {done.returncode}"])[-1]
        answers = tuple(Answer(task.examination, key, None, reason=last)
                        for key in expected_keys(task.model_dir, task.examination))
        return TaskOutcome(task, "error", answers, wall, last, oracle)
    answers = tuple(Answer(a["examination"], a["key"], a["value"], tuple(a["techniques"]),
                           a["reason"] or "", a["competes"]) for a in json.loads(done.stdout))
    return TaskOutcome(task, "ok", answers, wall, "", oracle)


def agreement(outcomes: Sequence[TaskOutcome]) -> dict[str, Any]:
    """How the answers compare with the oracle.

    Parameters
    ----------
    outcomes : sequence of TaskOutcome

    Returns
    -------
    dict
        ``answers`` (lines), ``with_oracle`` (lines the oracle answers), ``agree``,
        ``disagree``, ``unanswered`` (CANNOT_COMPUTE where the oracle has a value),
        ``tasks`` and ``timeouts``, ``errors`` (tasks), ``disagreements`` (model,
        examination, key, value, oracle).
    """
    rows = [row for o in outcomes for row in o.rows()]
    with_oracle = [r for r in rows if r["oracle"] is not None]
    wrong = [r for r in with_oracle if r["agrees"] is False]
    return {"answers": len(rows), "with_oracle": len(with_oracle),
            "agree": sum(r["agrees"] is True for r in with_oracle), "disagree": len(wrong),
            "unanswered": sum(r["agrees"] is None for r in with_oracle),
            "tasks": len(outcomes), "timeouts": sum(o.status == "timeout" for o in outcomes),
            "errors": sum(o.status == "error" for o in outcomes),
            "disagreements": [{k: r[k] for k in ("model", "examination", "key", "value",
                                                 "oracle")} for r in wrong]}


@contextmanager
def dask_client(scheduler: str | None, workers: int,
                connect_timeout_s: float = CONNECT_TIMEOUT_S) -> Iterator[Any]:
    """A dask client: of the scheduler at ``scheduler``, or of a LocalCluster of
    ``workers`` single-threaded processes, closed on exit.

    Parameters
    ----------
    scheduler : str or None
        ``tcp://host:8786``.
    workers : int
    connect_timeout_s : float, s
        How long to wait for ``scheduler``.

    Yields
    ------
    distributed.Client

    Raises
    ------
    BatchError
        The address is not one, the scheduler does not answer in time, or ``workers`` < 1.
    """
    from distributed import Client, LocalCluster

    if scheduler is not None:
        try:
            client = Client(scheduler, timeout=connect_timeout_s)
        except (ValueError, TypeError) as err:
            raise BatchError(f"--scheduler {scheduler!r}: not a scheduler address "
                             f"({err})") from None
        except OSError as err:  # TimeoutError and refused connections included
            raise BatchError(f"--scheduler {scheduler!r}: cannot connect within "
                             f"{connect_timeout_s:g} s ({err})") from None
        with client:
            yield client
        return
    if workers < 1:
        raise BatchError(f"--workers {workers}: a local cluster needs at least one worker")
    # one thread per process: a killed or crashed process loses one task, not several
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                      dashboard_address=":0", silence_logs=logging.CRITICAL) as cluster, \
            Client(cluster) as client:
        yield client


def run_batch(tasks: Sequence[BatchTask], limits: TaskLimits | None = None, *,
              scheduler: str | None = None, workers: int = 2, retries: int = 1,
              connect_timeout_s: float = CONNECT_TIMEOUT_S,
              on_outcome: Callable[[TaskOutcome], None] | None = None) -> list[TaskOutcome]:
    """Answer every task on dask, each once.

    Parameters
    ----------
    tasks : sequence of BatchTask
    limits : TaskLimits, optional
    scheduler : str, optional
        A scheduler's address; default: a LocalCluster of ``workers`` processes.
    workers : int
    retries : int
        Further attempts of a task whose worker died.
    connect_timeout_s : float, s
    on_outcome : callable, optional
        Called with each outcome as it arrives.

    Returns
    -------
    list of TaskOutcome
        In the order of ``tasks``; a task whose worker failed on every attempt has status
        ``error``.

    Raises
    ------
    BatchError
        No task, or the cluster cannot be had.
    """
    if not tasks:
        raise BatchError("no (model, examination) to answer")
    limits = limits or TaskLimits()
    from distributed import as_completed

    batch = uuid.uuid4().hex[:12]
    outcomes: dict[int, TaskOutcome] = {}
    with dask_client(scheduler, workers, connect_timeout_s) as client:
        futures = {client.submit(answer_task, task, limits, key=f"batch-{batch}-{i}",
                                 retries=retries, pure=False): i
                   for i, task in enumerate(tasks)}
        for future in as_completed(futures):
            i = futures[future]
            if future.status == "finished":
                outcome = future.result()
            else:
                error = future.exception()
                why = f"{type(error).__name__}: {error}"
                outcome = TaskOutcome(tasks[i], "error", tuple(
                    Answer(tasks[i].examination, key, None, reason=why)
                    for key in expected_keys(tasks[i].model_dir, tasks[i].examination)),
                    0.0, why, oracle_answers(tasks[i].model_dir, tasks[i].examination))
            outcomes[i] = outcome
            if on_outcome is not None:
                on_outcome(outcome)
            future.release()
    return [outcomes[i] for i in range(len(tasks))]
