"""What running one task gives back (:class:`Outcome`): its record line for the study's file, or
its error; made in the worker (:func:`execute`), so that the worker pays for the JSON and a row
that is not JSON is that task's error."""

from __future__ import annotations

import time
import traceback
from collections.abc import Callable, Mapping
from typing import Any, NamedTuple

from gpm.app.studies.errors import TaskError
from gpm.app.studies.task import Task, dumps

Work = Callable[[Task], Mapping[str, Any]]
"""``work(task) -> row``: a study's worker function (:func:`gpm.app.studies.execution.run_study`)."""


class Outcome(NamedTuple):
    """What a worker sends back for one task.

    Attributes:
        index: The task's index in the study.
        line: Its record line (:mod:`gpm.app.studies.study_file`), None if it failed.
        seconds: Its duration in the worker [s].
        error: ``"ExceptionType: message"`` of a failure.
        worker_traceback: The worker's traceback of a failure, as text.
    """

    index: int
    line: str | None
    seconds: float
    error: str = ""
    worker_traceback: str = ""


def execute(work: Work, task: Task, index: int) -> Outcome:
    """Run one task and make its record line; an exception becomes the outcome's error."""
    t0 = time.perf_counter()
    try:
        row = work(task)
        seconds = time.perf_counter() - t0
        return Outcome(index, record(task, index, row, seconds), seconds)
    except Exception as exc:
        return Outcome(index, None, time.perf_counter() - t0, describe(exc), traceback.format_exc())


def record(task: Task, index: int, row: Any, seconds: float) -> str:
    """The file line of a finished task.

    Raises:
        TypeError: the row is not a JSON object of plain values.
    """
    if not isinstance(row, Mapping):
        raise TypeError(f"the worker returned a {type(row).__name__}, not a dict (the row)")
    try:
        row_text = dumps(dict(row))
    except (TypeError, ValueError) as exc:
        raise TypeError(f"the row is not plain JSON ({exc}): convert arrays, numpy scalars, NaN") from None
    head = dumps({"key": task.key, "index": index, "seed": task.seed})[:-1]
    return f'{head},"params":{dumps(dict(task.params))},"seconds":{round(seconds, 6)!r},"row":{row_text}}}'


def describe(exc: BaseException) -> str:
    """``"ExceptionType: message"``."""
    return f"{type(exc).__qualname__}: {exc}"


def task_error(task: Task, outcome: Outcome, cause: BaseException | None = None) -> TaskError:
    """The error that stops the study when ``task`` failed with ``outcome``."""
    message = (
        f"task {task.key!r} (index {outcome.index}) failed: {outcome.error}; the study stopped "
        "(rows finished before are kept; rerun to resume)\n--- worker traceback ---\n"
        f"{outcome.worker_traceback}"
    )
    err = TaskError(
        message,
        key=task.key,
        index=outcome.index,
        error=outcome.error,
        worker_traceback=outcome.worker_traceback,
    )
    err.__cause__ = cause
    return err
