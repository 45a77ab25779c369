"""A campaign's runs as dask.distributed tasks, streamed back as they finish.

Each run is one task, keyed by the campaign's id and the run's index, submitted with
``retries`` so that a run whose worker died or raised is run again; the scheduler hands
each future back once (``distributed.as_completed``), and a run that still fails after
its retries comes back as a record with status ``failed`` and its error, never dropped.
dask is imported here only, when a campaign runs (``eventplan --help`` stays light).
"""

from __future__ import annotations

import functools
import uuid
from collections.abc import Callable, Sequence
from typing import Any

from eventplan.campaign.draw import RunSpec
from eventplan.cli_support import InputError

__all__ = ["CONNECT_TIMEOUT_S", "FAILED", "execute_run", "failed_record", "run_campaign"]

#: How long a campaign waits for a scheduler given by address [s].
CONNECT_TIMEOUT_S = 10.0
#: The status of a run that raised, or lost its worker, on every attempt.
FAILED = "failed"
#: How many times a run is tried again after its first attempt failed.
DEFAULT_RETRIES = 2

Runner = Callable[[RunSpec, str], dict[str, Any]]


@functools.lru_cache(maxsize=4)
def _task(task_file: str) -> Any:
    # once per worker process: loading certifies every event's gains
    from eventplan.task import load_task

    return load_task(task_file)


def execute_run(spec: RunSpec, task_file: str = "carry") -> dict[str, Any]:
    """Run one campaign run in this process (what a worker does).

    Parameters
    ----------
    spec : RunSpec
    task_file : str
        A task file or built-in name.

    Returns
    -------
    dict
        The run's record: ``index``, ``law``, ``params`` (:meth:`RunSpec.to_dict`),
        ``status``, ``success``, ``delivered``, ``reason``, ``error`` (None),
        ``blocks`` (each block's metrics, as ``RunResult.to_dict``), ``settled`` (the path
        steps that ended settled, as ``RunResult.to_dict``), ``sim_time_s``, ``wall_time_s``.
    """
    from eventplan.experiment.runner import run_task

    result = run_task(_task(task_file), spec.config).to_dict()
    return {"index": spec.index, "law": str(spec.law), "params": spec.to_dict(),
            "status": result["status"], "success": result["success"],
            "delivered": result["delivered"], "reason": result["reason"], "error": None,
            "blocks": result["blocks"], "settled": result["settled"],
            "sim_time_s": result["sim_time_s"], "wall_time_s": result["wall_time_s"]}


def failed_record(spec: RunSpec, error: str) -> dict[str, Any]:
    """The record of a run that failed after its retries.

    Parameters
    ----------
    spec : RunSpec
    error : str
        What the last attempt raised (or that its worker died).

    Returns
    -------
    dict
        The keys of :func:`execute_run`'s record, ``status`` ``failed``.
    """
    return {"index": spec.index, "law": str(spec.law), "params": spec.to_dict(),
            "status": FAILED, "success": False, "delivered": 0, "reason": None,
            "error": error, "blocks": [], "settled": [], "sim_time_s": None,
            "wall_time_s": None}


def run_campaign(specs: Sequence[RunSpec], *, task_file: str = "carry",
                 scheduler: str | None = None, workers: int = 2,
                 retries: int = DEFAULT_RETRIES,
                 on_record: Callable[[dict[str, Any]], None] | None = None,
                 connect_timeout_s: float = CONNECT_TIMEOUT_S,
                 runner: Runner = execute_run) -> list[dict[str, Any]]:
    """Run every spec as a dask task and collect one record per run.

    Parameters
    ----------
    specs : sequence of RunSpec
        Distinct indices.
    task_file : str
        The task every run carries out.
    scheduler : str, optional
        A dask scheduler's address (``tcp://host:8786``); default: a LocalCluster of
        ``workers`` processes, closed at the end.
    workers : int
        Processes of the LocalCluster.
    retries : int
        Further attempts of a run that raised or whose worker died.
    on_record : callable, optional
        Called with each record as its run finishes (in finishing order).
    connect_timeout_s : float, s
        How long to wait for ``scheduler``.
    runner : callable
        ``runner(spec, task_file) -> record`` (default :func:`execute_run`; a test gives
        one that kills its worker).

    Returns
    -------
    list of dict
        One record per spec, in index order.

    Raises
    ------
    InputError
        Two specs share an index.
    BatchError
        The scheduler cannot be reached, or ``workers`` < 1
        (:func:`petrikit.batch.dask_client`).
    """
    by_index = {spec.index: spec for spec in specs}
    if len(by_index) != len(specs):
        raise InputError("two campaign runs share an index")
    from distributed import as_completed

    from petrikit.batch import dask_client  # the one home of the cluster's set-up

    campaign = uuid.uuid4().hex[:12]
    records: dict[int, dict[str, Any]] = {}
    with dask_client(scheduler, workers, connect_timeout_s) as client:
        futures = {client.submit(runner, spec, task_file, key=f"campaign-{campaign}-{i}",
                                 retries=retries, pure=False): i
                   for i, spec in by_index.items()}
        for future in as_completed(futures):
            index = futures[future]
            if future.status == "finished":
                record = future.result()
            else:
                error = future.exception()
                record = failed_record(by_index[index], f"{type(error).__name__}: {error}")
            if index in records:  # as_completed yields a future once; say so if it did not
                raise RuntimeError(f"campaign run {index} came back twice")
            records[index] = record
            if on_record is not None:
                on_record(record)
            future.release()
    return [records[i] for i in sorted(records)]
