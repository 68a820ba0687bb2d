"""A record of one run as the real robot logs it: time, measured active angles, motor commands.

Only the three active angles are measured (absolute encoders, SPEC.md section 2) and the commands
are in the board's units (counts, :mod:`gpm.board`). Files:

- CSV: one header line ``t [s],theta_a1 [rad],theta_a2 [rad],theta_a3 [rad],u1 [counts],u2 [counts],
  u3 [counts]`` then one row per sample, comma separated;
- NPZ: arrays ``t`` (N,), ``theta_a`` (N, 3), ``command`` (N, 3) (``numpy.savez``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from gpm import IdentificationError, InputError

CSV_HEADER = "t [s],theta_a1 [rad],theta_a2 [rad],theta_a3 [rad],u1 [counts],u2 [counts],u3 [counts]"

MIN_LOG_SAMPLES = 3


def as_series(x: npt.ArrayLike, name: str, width: int | None) -> np.ndarray:
    """``x`` as a read-only finite float array of shape (N,) (``width`` None) or (N, width)."""
    try:
        arr = np.array(x, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be numeric, got {type(x).__name__}") from exc
    if (width is None and arr.ndim != 1) or (width is not None and (arr.ndim != 2 or arr.shape[1] != width)):
        want = "(N,)" if width is None else f"(N, {width})"
        raise InputError(f"{name} must have shape {want}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[0]
        raise InputError(f"{name} contains NaN or inf (first at index {tuple(int(b) for b in bad)})")
    arr.flags.writeable = False
    return arr


@dataclass(frozen=True, eq=False)
class RunLog:
    """Time, measured active angles and motor commands of one run.

    Attributes:
        t: Sample times (N,) [s], strictly increasing.
        theta_a: Measured active angles ta1..3 (N, 3) [rad] (may be quantized; any 2 pi offset).
        command: Motor commands u1..3 (N, 3) [counts]; u[n] is the value the board output at t[n]
            and held until t[n+1] (zero-order hold), i.e. after any clipping to the DAC's range
            (a log of the controller's unclipped values needs ``from_log(..., command_limit=)``).

    Raises:
        InputError: wrong shapes, NaN or inf, time not strictly increasing.
        IdentificationError: lengths that differ, fewer than :data:`MIN_LOG_SAMPLES` samples.
    """

    t: np.ndarray
    theta_a: np.ndarray
    command: np.ndarray

    def __post_init__(self) -> None:
        t = as_series(self.t, "t", None)
        theta_a = as_series(self.theta_a, "theta_a", 3)
        command = as_series(self.command, "command", 3)
        if not (t.shape[0] == theta_a.shape[0] == command.shape[0]):
            raise IdentificationError(
                f"t, theta_a and command must have the same number of samples, got "
                f"{t.shape[0]}, {theta_a.shape[0]} and {command.shape[0]}"
            )
        if t.shape[0] < MIN_LOG_SAMPLES:
            raise IdentificationError(f"a run log needs at least {MIN_LOG_SAMPLES} samples, got {t.shape[0]}")
        dt = np.diff(t)
        if np.any(dt <= 0):
            n = int(np.argmax(dt <= 0))
            raise InputError(f"t must be strictly increasing: t[{n}]={t[n]!r} s, t[{n + 1}]={t[n + 1]!r} s")
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "theta_a", theta_a)
        object.__setattr__(self, "command", command)

    def __len__(self) -> int:
        return int(self.t.shape[0])

    @property
    def period(self) -> float:
        """Median sampling period [s]."""
        return float(np.median(np.diff(self.t)))

    @classmethod
    def from_simulation(cls, result: Any) -> RunLog:
        """What the robot would log of a :func:`gpm.simulate` run: t, ``theta_a_measured`` and the
        commands the board output, ``result.applied_command`` (clipped to the plant's limit)."""
        return cls(t=result.t, theta_a=result.theta_a_measured, command=result.applied_command)

    # ---------------------------------------------------------------- files
    def save(self, path: str | Path) -> Path:
        """Write the log to ``path``; the format follows the suffix, ``.csv`` or ``.npz``."""
        path = Path(path)
        suffix = path.suffix.lower()
        if suffix == ".csv":
            data = np.column_stack([self.t, self.theta_a, self.command])
            np.savetxt(path, data, delimiter=",", header=CSV_HEADER, comments="", fmt="%.17g")
        elif suffix == ".npz":
            np.savez(path, t=self.t, theta_a=self.theta_a, command=self.command)
        else:
            raise InputError(f"run log file {str(path)!r} must end in .csv or .npz, got {suffix!r}")
        return path

    @classmethod
    def load(cls, path: str | Path) -> RunLog:
        """Read a log written by :meth:`save` (or by the robot, in the same layout).

        Raises:
            InputError: unknown suffix, missing file, wrong columns or keys, bad values.
        """
        path = Path(path)
        suffix = path.suffix.lower()
        if suffix not in (".csv", ".npz"):
            raise InputError(f"run log file {str(path)!r} must end in .csv or .npz, got {suffix!r}")
        if not path.is_file():
            raise InputError(f"run log file {str(path)!r} does not exist")
        if suffix == ".npz":
            with np.load(path, allow_pickle=False) as npz:
                missing = {"t", "theta_a", "command"} - set(npz.files)
                if missing:
                    raise InputError(f"{str(path)!r} lacks the arrays {sorted(missing)} (has {npz.files})")
                return cls(t=npz["t"], theta_a=npz["theta_a"], command=npz["command"])
        try:
            data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
        except ValueError as exc:
            raise InputError(f"{str(path)!r} is not a numeric CSV after its header line: {exc}") from exc
        if data.shape[1] != 7:
            raise InputError(f"{str(path)!r} must have 7 columns ({CSV_HEADER}), got {data.shape[1]}")
        return cls(t=data[:, 0], theta_a=data[:, 1:4], command=data[:, 4:7])
