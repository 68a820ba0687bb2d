"""Identification from a measured log (``gpm identify --log FILE``): both methods, no truth.

:func:`identify_log` prepares the log as :func:`identification.samples.from_log` does (zero-phase
low-pass, differentiation, half-sample command delay; optionally dropping saturated samples) and
runs :func:`identification.paper_method.identify_paper` and :func:`identification.full_method.identify_full`
with their defaults for measured samples (velocity threshold
:data:`~identification.stacking.MEASURED_VELOCITY_THRESHOLD`, Newey-West standard deviations), the
same settings as the simulated run of :func:`identification.simulated_run.identify`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from gpm import Robot
from gpm.validation import instance
from identification.full_method import FullResult, identify_full
from identification.paper_method import PaperResult, identify_paper
from identification.records import full_record, paper_record
from identification.runlog import RunLog
from identification.samples import DEFAULT_CUTOFF, from_log


@dataclass(frozen=True, eq=False)
class LogReport:
    """Both identifications of one log.

    Attributes:
        source: Where the log came from (a file name), or "" if not given.
        log_samples: Samples in the log.
        samples: Samples after filtering and trimming (before the velocity selection).
        cutoff: Low-pass cut-off used [Hz].
        command_limit: Saturation used to drop samples [counts], None if none.
        paper: The paper's method (eq 26).
        full: The full method (base parameters and friction).
    """

    source: str
    log_samples: int
    samples: int
    cutoff: float
    command_limit: float | None
    paper: PaperResult
    full: FullResult

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready record (floats, lists, strings; None for no command limit), board units."""
        return {
            "log": self.source,
            "log_samples": self.log_samples,
            "samples": self.samples,
            "cutoff_hz": self.cutoff,
            "command_limit": self.command_limit,
            "units": "board units as in Table 2: k [counts/(N m)], fv [counts/(rad/s)], fs, d [counts]; "
            "full-method base parameters scaled by k",
            "paper_method": paper_record(self.paper),
            "full_method": full_record(self.full),
        }

    def table(self) -> str:
        """Both results as text (the layout of Table 2, then the base parameters)."""
        head = f"log {self.source or '(unnamed)'}: {self.log_samples} samples, {self.samples} after filtering"
        return f"{head}\n\n{self.paper.table()}\n\n{self.full.table()}"


def identify_log(
    log: RunLog,
    robot: Robot | None = None,
    *,
    cutoff: float = DEFAULT_CUTOFF,
    command_limit: float | None = None,
    source: str = "",
) -> LogReport:
    """Identify both methods from a measured log (module docstring).

    Args:
        log: The run (e.g. ``RunLog.load(path)``).
        robot: Geometry and link model (Table 1); the GPM2002 by default.
        cutoff: Low-pass cut-off of angles and commands [Hz].
        command_limit: Amplifier saturation [counts]: samples at it are dropped (with a warning);
            None if the logged commands are the applied ones.
        source: Name of the log for the record (e.g. its path).

    Raises:
        InputError: not a RunLog or Robot; bad filter settings (:func:`from_log`).
        IdentificationError: the data do not identify the parameters (named).
    """
    robot = Robot() if robot is None else robot
    instance("robot", robot, Robot)
    samples = from_log(log, robot, cutoff=cutoff, command_limit=command_limit)
    return LogReport(
        source=str(source),
        log_samples=len(log),
        samples=len(samples),
        cutoff=float(cutoff),
        command_limit=None if command_limit is None else float(command_limit),
        paper=identify_paper(robot, samples),
        full=identify_full(robot, samples),
    )
