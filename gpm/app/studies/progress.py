"""What a study reports after each finished task (:class:`Progress`), and the default report on
stderr (:func:`print_progress`)."""

from __future__ import annotations

import sys
from dataclasses import dataclass


@dataclass(frozen=True)
class Progress:
    """What the ``progress`` callback of :func:`gpm.app.studies.execution.run_study` gets after
    each finished task.

    Attributes:
        done: Tasks with a row, this run's and those read back from the file.
        total: Tasks in the study.
        key: The task that just finished.
        seconds: Its duration in the worker [s].
        elapsed: Wall time since this run started [s].
        resumed: Tasks whose rows were read back from the file (not run again).
    """

    done: int
    total: int
    key: str
    seconds: float
    elapsed: float
    resumed: int

    def __str__(self) -> str:
        s = self.seconds
        text = f"[{self.done}/{self.total}] {self.key} {s:.{2 if s < 10 else 1 if s < 100 else 0}f} s"
        ran = self.done - self.resumed
        if ran > 0 and self.done < self.total and self.elapsed > 0:
            text += f" (eta {duration(self.elapsed / ran * (self.total - self.done))})"
        return text


def print_progress(p: Progress) -> None:
    """Print ``p`` on stderr: the default progress callback of a study.

    One line per finished task: ``[17/200] mc-0016 1.3 s (eta 4.1 min)``.
    """
    print(p, file=sys.stderr, flush=True)


def duration(seconds: float) -> str:
    """A duration [s] for humans: seconds, minutes or hours."""
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 5400:
        return f"{seconds / 60:.1f} min"
    return f"{seconds / 3600:.1f} h"
