"""Run a study: many independent tasks, on local worker processes or an existing Dask cluster.

A study is a list of :class:`gpm.app.studies.task.Task` records (a stable string ``key`` and small
JSON ``params``) and a worker function ``work(task) -> dict`` that returns one JSON-ready row.
:func:`run_study` runs every task once and returns the rows **in task order**, the same whatever
the backend and the number of workers:

- ``workers=1``: in this process, one task after the other (no set-up; a debugger works);
- ``workers=N`` (default: the CPUs this process may use): N local worker processes
  (:mod:`gpm.app.studies.local_pool`; this process runs tasks too while they start);
- ``scheduler=``: an existing Dask cluster, by its address, a cluster object or a connected
  ``dask.distributed.Client`` (:mod:`gpm.app.studies.dask_backend`; Dask is an optional extra).

Seeds: task i gets ``derive_seed(root, i)`` unless it carries its own
(:func:`gpm.app.studies.task.derive_seed`); the worker uses ``task.seed`` for all its randomness.

Output file (``out=``, :mod:`gpm.app.studies.study_file`): every finished task is appended to it
(fsynced), so that a study that is killed loses nothing that finished. Running the same study again
with the same file reruns only the tasks whose keys are not in it (resume; all of them finished:
nothing runs, the rows are read back). Tasks may be appended to a study; rows of keys no longer in
the task list stay in the file and are not returned.

Failure policy. A task that raises stops the study: no new task is started, the tasks already
running finish and their rows are written (Dask: they are cancelled), and
:class:`gpm.app.studies.errors.TaskError` names the task, the exception and the worker's traceback
(in-process, the exception itself is chained as ``__cause__``). A failed task writes no row, so the
next run retries it once the cause is fixed. Outcomes that are results (a diverged simulation) are
the worker's to catch and return as a row. A worker process that dies stops the study with
:class:`gpm.app.studies.errors.WorkerCrashError`; the file stays valid since only this process
writes it.
"""

from __future__ import annotations

import dataclasses
import json
import os
import time
import traceback
from collections.abc import Callable, Iterable
from typing import TYPE_CHECKING, Any

from gpm import InputError
from gpm.app.studies.dask_backend import run_dask
from gpm.app.studies.local_pool import run_pool
from gpm.app.studies.outcome import Outcome, Work, describe, record, task_error
from gpm.app.studies.progress import Progress, print_progress
from gpm.app.studies.study_file import FORMAT, StudyFile, check_record
from gpm.app.studies.task import Task, derive_seed
from gpm.app.studies.work_name import check_importable, work_name
from gpm.validation import integer

if TYPE_CHECKING:
    from dask.distributed import Client


def run_study(
    tasks: Iterable[Task],
    work: Work,
    *,
    seed: int = 0,
    out: str | os.PathLike[str] | None = None,
    workers: int | None = None,
    scheduler: str | Client | Any | None = None,
    progress: Callable[[Progress], None] | None = print_progress,
) -> list[dict[str, Any]]:
    """Run every task of a study once and return the rows in task order (module docstring).

    Args:
        tasks: The study's tasks; keys unique.
        work: ``work(task) -> row``, a top-level function importable as
            ``work.__module__:work.__qualname__`` (worker processes and the file's header name it
            so), deterministic given the task (params and seed); the row is a JSON object (dict of
            plain JSON values, no NaN: it is stored in the file, and returned as read back from
            JSON, hence identical for every backend).
        seed: Root seed of the study, int >= 0; task i gets ``derive_seed(seed, i)``.
        out: JSON Lines file to append the rows to and resume from; ``None``: no file.
        workers: Local worker processes (default: the CPUs this process may use, at most the tasks
            left to run); ``1`` runs the tasks in this process. Not with ``scheduler``.
        scheduler: Run on Dask instead: a scheduler address, a cluster object, or a connected
            ``dask.distributed.Client``.
        progress: Called in this process after each finished task with a
            :class:`gpm.app.studies.progress.Progress`; default: on stderr; ``None``: quiet.

    Returns:
        One row per task, ``rows[i]`` being the row of ``tasks[i]``.

    Raises:
        gpm.InputError: duplicate keys, bad seed or workers, ``workers`` with ``scheduler``, a
            ``work`` that worker processes cannot import.
        StudyMismatchError: ``out`` holds another study.
        StudyError: ``out`` is in use by another run, is not a study file, or is damaged; the Dask
            scheduler cannot be reached.
        TaskError: a task raised (the study stopped; finished rows are in ``out``).
        WorkerCrashError: a worker process died (finished rows are in ``out``).
        gpm.DependencyError: ``scheduler`` given without Dask installed.
    """
    started = time.perf_counter()
    tasks = list(tasks)
    seed = integer("seed", seed, minimum=0)
    if workers is not None:
        workers = integer("workers", workers, minimum=1)
        if scheduler is not None:
            raise InputError(
                "workers= is for local processes: give either workers or scheduler, not both",
                name="workers",
                value=workers,
                expected="None when scheduler is given",
            )
    name = work_name(work)
    n_local = workers or cpus()
    if scheduler is None and n_local > 1:
        check_importable(work, name)
    seeded = _seeded(tasks, seed)

    rows: list[dict[str, Any] | None] = [None] * len(seeded)
    header = {"format": FORMAT, "work": name, "seed": seed}
    with StudyFile.open(out, header) as output:
        for i, task in enumerate(seeded):
            found = output.recorded.get(task.key)
            if found is not None:
                check_record(output.path, found, task, i)
                rows[i] = found["row"]
        pending = [i for i, row in enumerate(rows) if row is None]
        resumed = len(seeded) - len(pending)
        done = resumed

        def finished(outcome: Outcome) -> None:
            nonlocal done
            assert outcome.line is not None
            output.write(outcome.line)
            rows[outcome.index] = json.loads(outcome.line)["row"]
            done += 1
            if progress is not None:
                key = seeded[outcome.index].key
                elapsed = time.perf_counter() - started
                progress(Progress(done, len(seeded), key, outcome.seconds, elapsed, resumed))

        items = [(seeded[i], i) for i in pending]
        if not items:
            pass
        elif scheduler is not None:
            run_dask(scheduler, work, items, finished)
        elif n_local == 1:
            _run_here(work, items, finished)
        else:
            run_pool(work, name, min(n_local, len(items)), items, finished)
    assert all(row is not None for row in rows)
    return rows  # type: ignore[return-value]


def cpus() -> int:
    """The CPUs this process may use (its affinity on Linux)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def _seeded(tasks: list[Task], seed: int) -> list[Task]:
    """The tasks with their seeds (derived where they carry none), keys checked unique."""
    keys: set[str] = set()
    seeded: list[Task] = []
    for i, task in enumerate(tasks):
        if not isinstance(task, Task):
            raise InputError(
                f"tasks[{i}] is a {type(task).__name__}, not a Task",
                name="tasks",
                value=task,
                expected="gpm.app.studies.task.Task records",
            )
        if task.key in keys:
            raise InputError(
                f"duplicate task key {task.key!r} (tasks[{i}]): keys must be unique in a study",
                name="tasks",
                value=task.key,
                expected="unique keys",
            )
        keys.add(task.key)
        seeded.append(task if task.seed is not None else dataclasses.replace(task, seed=derive_seed(seed, i)))
    return seeded


def _run_here(work: Work, items: list[tuple[Task, int]], finished: Callable[[Outcome], None]) -> None:
    """The tasks one after the other in this process; the first failure raises at once."""
    for task, index in items:
        t0 = time.perf_counter()
        try:
            row = work(task)
            seconds = time.perf_counter() - t0
            line = record(task, index, row, seconds)
        except Exception as exc:
            outcome = Outcome(index, None, time.perf_counter() - t0, describe(exc), traceback.format_exc())
            raise task_error(task, outcome, exc) from exc
        finished(Outcome(index, line, seconds))
