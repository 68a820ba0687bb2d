"""The errors of a study (:func:`gpm.app.studies.execution.run_study`): each a :class:`gpm.GpmError`
carrying its facts as attributes. A missing Dask is :class:`gpm.DependencyError` (``package="dask"``,
``extra="dask"``); bad arguments are :class:`gpm.InputError`."""

from __future__ import annotations

from gpm import GpmError


class StudyError(GpmError):
    """A study cannot go on: its output file is in use or damaged, a Dask cluster is unreachable, or
    the cluster cancelled a task.

    Attributes:
        path: The output file concerned, or None.
    """

    fields = ("path",)


class StudyMismatchError(StudyError):
    """The output file holds the results of another study (another worker function, root seed, or
    tasks with other indices, seeds or parameters).

    Attributes:
        path: The output file.
        key: The task whose record differs (None when the header differs).
        found: What the file holds (header fields or the record's index, seed and params).
        wanted: What this study has.
    """

    fields = ("path", "key", "found", "wanted")


class TaskError(StudyError):
    """A task raised; the study stopped. The rows finished before are in the output file.

    Attributes:
        key: The failed task's key.
        index: Its index in the task list.
        error: ``"ExceptionType: message"``.
        worker_traceback: The traceback in the worker, as text.
    """

    fields = ("path", "key", "index", "error", "worker_traceback")


class WorkerCrashError(StudyError):
    """A worker process died while running tasks (killed, out of memory, crash in native code).

    Attributes:
        keys: The keys of the tasks that were running or queued and have no row.
    """

    fields = ("path", "keys")
