"""A study's tasks on an existing Dask cluster (``dask.distributed``, the optional extra ``dask``).

The cluster is given by its scheduler's address (``"tcp://host:8786"``), a cluster object
(``LocalCluster``) or a connected synchronous ``dask.distributed.Client`` (left open; a client made
here is closed at the end). Every task is one Dask task (``pure=False``); results come back with
their completions, in batches (one gather for all the futures that finished meanwhile). A task that
raises, or that Dask loses, stops the study: the others are cancelled, the rows that finished
meanwhile are kept. Dask is imported only here, and only when a study asks for it.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from gpm import DependencyError, InputError
from gpm.app.studies.errors import StudyError, WorkerCrashError
from gpm.app.studies.outcome import Outcome, Work, describe, execute, task_error
from gpm.app.studies.task import Task

CONNECT_TIMEOUT = 20.0
"""How long to try to reach a scheduler given by its address [s]."""


def run_dask(
    scheduler: Any, work: Work, items: list[tuple[Task, int]], finished: Callable[[Outcome], None]
) -> None:
    """Run ``items`` (task, index) on the Dask cluster ``scheduler``; ``finished`` gets each outcome
    that has a row, in completion order.

    Raises:
        gpm.DependencyError: Dask is not installed (``package="dask"``, ``extra="dask"``).
        gpm.InputError: an asynchronous client.
        StudyError: the scheduler cannot be reached, or the cluster cancelled a task.
        TaskError: a task raised (or the Dask workers cannot import the worker function).
        WorkerCrashError: a task killed its Dask workers.
    """
    try:
        from dask.distributed import Client, as_completed
        from distributed import KilledWorker
    except ImportError as exc:
        raise DependencyError(
            f'scheduler={scheduler!r} needs Dask, which is not installed ({exc}): pip install "gpm[dask]"',
            package="dask",
            extra="dask",
        ) from exc
    own = not isinstance(scheduler, Client)
    try:
        client = Client(scheduler, timeout=CONNECT_TIMEOUT) if own else scheduler
    except (OSError, TimeoutError) as exc:
        raise StudyError(
            f"cannot reach the Dask scheduler {scheduler!r} within {CONNECT_TIMEOUT:g} s ({describe(exc)}): "
            "start it (dask scheduler; dask worker ADDRESS) or check the address"
        ) from exc
    try:
        if client.asynchronous:
            raise InputError(
                "scheduler= must be a synchronous dask.distributed.Client (asynchronous=False)",
                name="scheduler",
                value=scheduler,
                expected="an address, a cluster or a synchronous Client",
            )
        futures = client.map(
            execute, [work] * len(items), [t for t, _ in items], [i for _, i in items], pure=False
        )
        by_key = {future.key: item for future, item in zip(futures, items, strict=True)}
        handled: set[Any] = set()
        failure: BaseException | None = None
        for batch in as_completed(futures, with_results=True, raise_errors=False).batches():
            for future, result in batch:
                handled.add(future.key)
                task, index = by_key[future.key]
                failure = _failure(future, result, task, index, KilledWorker)
                if failure is not None:
                    break
                finished(result)
            if failure is not None:
                client.cancel([f for f in futures if not f.done()])
                for other in futures:  # keep the rows that finished meanwhile
                    if other.key not in handled and other.status == "finished":
                        result = other.result()
                        if result.line is not None:
                            finished(result)
                raise failure
    finally:
        if own:
            client.close()


def _failure(future: Any, result: Any, task: Task, index: int, killed: type) -> BaseException | None:
    """The error that stops the study for this completed Dask future, or None if it has a row."""
    if future.status == "error":  # not the task's exception (caught in execute): Dask's own
        _, exc, _ = result
        if isinstance(exc, killed):
            return WorkerCrashError(
                f"task {task.key!r} killed its Dask workers ({exc}); the study stopped (rows finished "
                "before are kept; rerun to resume)",
                keys=[task.key],
            )
        # e.g. the Dask workers cannot import the worker function
        return task_error(task, Outcome(index, None, 0.0, describe(exc), ""), exc)
    if future.status != "finished" or not isinstance(result, Outcome):
        return StudyError(
            f"task {task.key!r} was cancelled on the Dask cluster ({result!r}); the study stopped"
        )
    if result.line is None:
        return task_error(task, result)
    return None
