"""A study's tasks on local worker processes (:class:`concurrent.futures.ProcessPoolExecutor`).

Start method: ``forkserver`` on Linux (safe in a process that has threads, as any process that has
imported numpy has, unlike ``fork``; the default from Python 3.14), ``spawn`` elsewhere. The
forkserver is told to import this module and the worker function's module when it starts (once per
Python process): every worker forked from it starts with them imported, and the forkserver stays up
for the next studies of the process, so that their workers start in milliseconds instead of
importing numpy, Pinocchio and gpm each.

At most twice as many tasks as workers are handed to the pool at a time (enough to keep every
worker busy, few to cancel when the study stops). The first study of a process waits for the
forkserver to start and import those modules (a second or more: as long as tens of closed-loop
runs); meanwhile this process, otherwise idle, runs tasks itself, until the workers are forked. A
task's row does not depend on where it runs; a task that crashes a process in native code then ends
this one, as with ``workers=1``, and the file keeps every finished row.

A task that raises stops the study: no new task starts, those running finish and their rows are
kept. A worker that dies stops it with :class:`gpm.app.studies.errors.WorkerCrashError`. Workers
exit by themselves at once if the process running the study is killed (nobody would read their
results).
"""

from __future__ import annotations

import contextlib
import itertools
import multiprocessing
import os
import select
import sys
import threading
import time
from collections.abc import Callable, Iterator
from concurrent.futures import FIRST_COMPLETED, CancelledError, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from gpm.app.studies.errors import WorkerCrashError
from gpm.app.studies.outcome import Outcome, Work, describe, execute, task_error
from gpm.app.studies.task import Task
from gpm.app.studies.work_name import resolve

ORPHAN_POLL = 0.5
"""How often a local worker checks that the study is still running [s] (where no pidfd exists)."""

_WORKER: dict[str, Any] = {}


def run_pool(
    work: Work, work_name: str, n: int, items: list[tuple[Task, int]], finished: Callable[[Outcome], None]
) -> None:
    """Run ``items`` (task, index) on ``n`` local worker processes (and in this process while they
    start, module docstring); ``finished`` gets each outcome that has a row, in completion order.

    Raises:
        TaskError: a task raised (the first one; the others are named in the message).
        WorkerCrashError: a worker process died.
    """
    todo = iter(items)
    running: dict[Future[Outcome], Task] = {}
    window = 2 * n
    failures: list[tuple[Task, Outcome]] = []
    crashed: list[str] = []
    pool = ProcessPoolExecutor(
        max_workers=n,
        mp_context=_mp_context(work_name.partition(":")[0]),
        initializer=_init_worker,
        initargs=(work_name, os.getpid()),
    )

    def submit(batch: Iterator[tuple[Task, int]], into: dict[Future[Outcome], Task]) -> None:
        """Hand ``batch`` to the pool until ``into`` holds ``window`` futures (or the pool broke)."""
        for task, index in batch:
            try:
                into[pool.submit(_execute_in_worker, task, index)] = task
            except BrokenProcessPool:
                crashed.append(task.key)
                return
            if len(into) >= window:
                return

    # The first tasks are handed to the pool from a thread: a submission that starts a worker
    # waits for the forkserver to be up, meanwhile this thread runs tasks (module docstring).
    first = list(itertools.islice(todo, window))
    started: dict[Future[Outcome], Task] = {}
    errors: list[BaseException] = []

    def start() -> None:
        try:
            submit(iter(first), started)
        except BaseException as exc:  # re-raised by the study's thread
            errors.append(exc)

    starter = threading.Thread(target=start, name="gpm-study-pool-start", daemon=True)
    try:
        starter.start()
        while starter.is_alive() and not failures:
            item = next(todo, None)
            if item is None:
                break
            outcome = execute(work, *item)
            if outcome.line is None:
                failures.append((item[0], outcome))
            else:
                finished(outcome)
        starter.join()
        if errors:
            raise errors[0]
        running.update(started)
        if failures or crashed:
            for future in running:
                future.cancel()
        while running:
            done, _ = wait(running, return_when=FIRST_COMPLETED)
            for future in done:
                task = running.pop(future)
                try:
                    outcome = future.result()
                except CancelledError:
                    continue
                except BrokenProcessPool:
                    crashed.append(task.key)
                    continue
                if outcome.line is None:
                    failures.append((task, outcome))
                    continue
                finished(outcome)
            if failures or crashed:  # stop: let the running tasks end, start no new one
                for future in running:
                    future.cancel()
            else:
                submit(todo, running)
    except BaseException:  # KeyboardInterrupt: do not wait for long tasks
        starter.join()
        _stop_workers(pool)
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
    if crashed:
        raise WorkerCrashError(
            f"a worker process died (killed, out of memory or a crash in native code) while running "
            f"tasks {crashed}; the study stopped (rows finished before are kept; rerun to resume)",
            keys=crashed,
        )
    if failures:
        task, outcome = failures[0]
        err = task_error(task, outcome)
        if len(failures) > 1:
            err.args = (
                err.args[0] + f"\n(and {len(failures) - 1} other task(s) failed: "
                f"{[t.key for t, _ in failures[1:]]})",
            )
        raise err


def _init_worker(work_name: str, study_pid: int) -> None:
    """Initializer of a local worker process: exit with the study, import the worker function once."""
    threading.Thread(target=_exit_with, args=(study_pid,), daemon=True).start()
    try:
        _WORKER["work"] = resolve(work_name)
    except Exception as exc:
        _WORKER["error"] = (
            f"cannot import the worker function {work_name} in a worker process: {describe(exc)}"
        )


def _execute_in_worker(task: Task, index: int) -> Outcome:
    if "error" in _WORKER:
        return Outcome(index, None, 0.0, _WORKER["error"], "")
    return execute(_WORKER["work"], task, index)


def _exit_with(study_pid: int) -> None:
    """End this worker when the study process ends.

    Python's pool does not do it: a worker blocks on its queue forever, and under forkserver it is
    the forkserver's child, which itself stays up while the workers hold its liveness pipe.
    """
    try:
        fd = os.pidfd_open(study_pid)  # Linux >= 5.3: readable when the process ends
    except ProcessLookupError:
        os._exit(70)
    except (AttributeError, OSError):
        fd = None
    if fd is not None:
        select.select([fd], [], [])
        os._exit(70)
    if os.name != "posix":  # Windows: os.kill(pid, 0) would kill
        return
    ppid = os.getppid()
    while True:
        time.sleep(ORPHAN_POLL)
        if os.getppid() != ppid or not _alive(study_pid):
            os._exit(70)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # exists, not ours
        return True
    return True


def _mp_context(work_module: str) -> multiprocessing.context.BaseContext:
    """forkserver preloading this module and the worker's on Linux, spawn elsewhere (module docstring)."""
    if not (sys.platform.startswith("linux") and "forkserver" in multiprocessing.get_all_start_methods()):
        return multiprocessing.get_context("spawn")
    ctx = multiprocessing.get_context("forkserver")
    import multiprocessing.forkserver as forkserver

    preload = list(getattr(getattr(forkserver, "_forkserver", None), "_preload_modules", None) or [])
    wanted = [m for m in (__name__, work_module) if m not in preload]
    if wanted:  # a no-op once the forkserver runs
        ctx.set_forkserver_preload(preload + wanted)
    return ctx


def _stop_workers(pool: ProcessPoolExecutor) -> None:
    terminate = getattr(pool, "terminate_workers", None)  # Python >= 3.14
    if terminate is not None:
        terminate()
        return
    for process in list((getattr(pool, "_processes", None) or {}).values()):
        with contextlib.suppress(Exception):
            process.terminate()
