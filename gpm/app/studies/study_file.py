"""The output file of a study: JSON Lines, validated, locked, appended one fsynced line at a time.

Line 1 is the header ``{"format": "study/1", "work": "module:function", "seed": root, "created":
...}``; every other line is one finished task, appended in completion order and flushed and fsynced
before the next one, so that a run that is killed loses no line that was written, and at most a torn
last line, which the next run drops (with a warning)::

    {"key": "mc-0017", "index": 17, "seed": 4211..., "params": {...}, "seconds": 1.3, "row": {...}}

A file belongs to one study: same worker function and root seed in the header, and for every key
already in it the same index, seed and params (:func:`check_record`); anything else is refused with
:class:`gpm.app.studies.errors.StudyMismatchError` naming the file. A lock (``flock``, POSIX)
refuses a second run on the same file at the same time.
"""

from __future__ import annotations

import contextlib
import datetime
import json
import os
import warnings
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from gpm.app.studies.errors import StudyError, StudyMismatchError
from gpm.app.studies.task import Task, dumps

FORMAT = "study/1"
"""The ``format`` of the header line of an output file."""


class StudyFile:
    """An open output file (or none: ``path`` None), with the records it held when opened.

    Attributes:
        path: The file, or None when the study keeps no file.
        recorded: The records already in the file by key (the first of each).
    """

    def __init__(self, path: Path | None, fd: int | None, recorded: dict[str, dict[str, Any]]) -> None:
        self.path = path
        self._fd = fd
        self.recorded = recorded

    @classmethod
    @contextlib.contextmanager
    def open(cls, out: str | os.PathLike[str] | None, header: dict[str, Any]) -> Iterator[StudyFile]:
        """The file ``out`` locked, checked against ``header`` (format, work, seed) and read; a new or
        empty file gets the header line. ``out=None``: a study without a file.

        Raises:
            StudyError: the file is in use by another run, or is not a study file, or is damaged.
            StudyMismatchError: its header is another study's.
        """
        if out is None:
            yield cls(None, None, {})
            return
        path = Path(out)
        path.parent.mkdir(parents=True, exist_ok=True)
        created = not path.exists()
        fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_APPEND, 0o644)
        try:
            _lock(fd, path)
            recorded = _read(fd, path, header)
            output = cls(path, fd, recorded)
            if os.fstat(fd).st_size == 0:
                stamp = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
                output.write(dumps({**header, "created": stamp}))
                if created:
                    _fsync_dir(path.parent)
            yield output
        finally:
            os.close(fd)

    def write(self, line: str) -> None:
        """Append one line (ASCII JSON, no newline) and fsync it; nothing without a file."""
        if self._fd is None:
            return
        data = (line + "\n").encode("ascii")
        while data:
            data = data[os.write(self._fd, data) :]
        os.fsync(self._fd)


def check_record(path: Path | None, record: dict[str, Any], task: Task, index: int) -> None:
    """Refuse a record of the file that is not this task's (index, seed, params).

    Raises:
        StudyMismatchError: naming the file, the key, what it holds and what the study has.
    """
    found = {k: record.get(k) for k in ("index", "seed", "params")}
    wanted = {"index": index, "seed": task.seed, "params": task.params}
    if found != wanted or not isinstance(record.get("row"), dict):
        raise StudyMismatchError(
            f"{path}: task {task.key!r} is recorded with {dumps(found)[:300]}, but this study has "
            f"{dumps(wanted)[:300]}: this file holds another study (or tasks were reordered or "
            "changed); use another file, or delete this one to start over",
            path=path,
            key=task.key,
            found=found,
            wanted=wanted,
        )


def _lock(fd: int, path: Path) -> None:
    try:
        import fcntl
    except ImportError:  # Windows: no lock
        return
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        raise StudyError(
            f"{path} is being written by another run of a study; wait for it or use another file",
            path=path,
        ) from None


def _fsync_dir(directory: Path) -> None:
    try:
        dfd = os.open(directory, os.O_RDONLY)
    except OSError:  # Windows
        return
    try:
        os.fsync(dfd)
    except OSError:
        pass
    finally:
        os.close(dfd)


def _read(fd: int, path: Path, header: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """The records of the file by key (first of each), after checking its header; a torn last line
    (the run writing it was killed) is cut off, the header's own included."""
    os.lseek(fd, 0, os.SEEK_SET)
    chunks = []
    while chunk := os.read(fd, 1 << 20):
        chunks.append(chunk)
    data = b"".join(chunks)
    end = data.rfind(b"\n") + 1
    if end < len(data):
        os.ftruncate(fd, end)
        os.fsync(fd)
        warnings.warn(f"{path}: dropped a torn last line (a run was killed while writing it)", stacklevel=6)
        data = data[:end]
    if not data:  # new, empty, or killed while writing its header
        return {}
    lines = data.decode("utf-8", errors="replace").split("\n")
    try:
        first = json.loads(lines[0]) if lines[0] else None
    except json.JSONDecodeError:
        first = None
    if not isinstance(first, dict) or first.get("format") != FORMAT:
        raise StudyError(
            f"{path} is not a study output file (no {FORMAT!r} header line); refusing to append to it",
            path=path,
        )
    theirs = {k: first.get(k) for k in header}
    if theirs != header:
        raise StudyMismatchError(
            f"{path} holds another study (work={theirs['work']}, seed={theirs['seed']}); this study is "
            f"work={header['work']}, seed={header['seed']}: use another file, or delete it to start over",
            path=path,
            found=theirs,
            wanted=dict(header),
        )
    recorded: dict[str, dict[str, Any]] = {}
    for number, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        try:
            record = json.loads(line)
        except json.JSONDecodeError as exc:
            raise StudyError(
                f"{path}:{number}: not a JSON record ({exc}): the file is damaged", path=path
            ) from None
        if not isinstance(record, dict) or not isinstance(record.get("key"), str):
            raise StudyError(f"{path}:{number}: not a study record (no key): the file is damaged", path=path)
        recorded.setdefault(record["key"], record)
    return recorded
