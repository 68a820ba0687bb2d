"""A record of one run as the real robot logs it: time, measured active angles, motor commands.

Only the three active angles are measured (absolute encoders, SPEC.md section 2) and the commands
are in the board's units (counts, :mod:`gpm.units`). Files:

- CSV: one header line ``t [s],theta_a1 [rad],theta_a2 [rad],theta_a3 [rad],u1 [counts],u2 [counts],
  u3 [counts]`` then one row per sample, comma separated;
- NPZ: arrays ``t`` (N,), ``theta_a`` (N, 3), ``command`` (N, 3) (``numpy.savez``).
"""

from __future__ import annotations

import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from gpm import DAC_LIMIT, IdentificationError, InputError
from gpm.validation import as_array, positive

CSV_HEADER = "t [s],theta_a1 [rad],theta_a2 [rad],theta_a3 [rad],u1 [counts],u2 [counts],u3 [counts]"

MIN_LOG_SAMPLES = 3


def as_series(x: npt.ArrayLike, name: str, width: int | None) -> np.ndarray:
    """``x`` as a read-only finite float array of shape (N,) (``width`` None) or (N, width)."""
    n = np.shape(x)[0] if np.ndim(x) >= 1 else 0
    arr = np.array(as_array(x, (n,) if width is None else (n, width), name), dtype=float)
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
                f"{t.shape[0]}, {theta_a.shape[0]} and {command.shape[0]}",
                parameters=("t", "theta_a", "command"),
            )
        if t.shape[0] < MIN_LOG_SAMPLES:
            raise IdentificationError(
                f"a run log needs at least {MIN_LOG_SAMPLES} samples, got {t.shape[0]}", parameters=()
            )
        dt = np.diff(t)
        if np.any(dt <= 0):
            n = int(np.argmax(dt <= 0))
            raise InputError(
                f"t must be strictly increasing: t[{n}]={t[n]!r} s, t[{n + 1}]={t[n + 1]!r} s",
                name="t",
                value=t[n : n + 2],
            )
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
        if not all(hasattr(result, k) for k in ("t", "theta_a_measured", "applied_command")):
            raise InputError(
                f"result must be a gpm.SimulationResult, got {type(result).__name__}",
                name="result",
                value=result,
            )
        return cls(t=result.t, theta_a=result.theta_a_measured, command=result.applied_command)

    # ---------------------------------------------------------------- files
    def save(self, path: str | Path) -> Path:
        """Write the log to ``path``; the format follows the suffix, ``.csv`` or ``.npz``."""
        path = Path(path)
        suffix = path.suffix.lower()
        if not path.parent.is_dir():
            raise InputError(
                f"run log file {str(path)!r}: its directory {str(path.parent)!r} does not exist",
                name="path",
                value=str(path),
            )
        if suffix == ".csv":
            data = np.column_stack([self.t, self.theta_a, self.command])
            np.savetxt(path, data, delimiter=",", header=CSV_HEADER, comments="", fmt="%.17g")
        elif suffix == ".npz":
            np.savez(path, t=self.t, theta_a=self.theta_a, command=self.command)
        else:
            raise InputError(
                f"run log file {str(path)!r} must end in .csv or .npz, got {suffix!r}",
                name="path",
                value=str(path),
            )
        return path

    @classmethod
    def load(cls, path: str | Path, command_limit: float = DAC_LIMIT) -> RunLog:
        """Read a log written by :meth:`save` (or by the robot, in the same layout).

        A CSV's first line is its header when it is not seven numbers (a log without a header
        loses no row); blank lines and lines starting with ``#`` are skipped.

        Args:
            path: A ``.csv`` or ``.npz`` file.
            command_limit: Largest |command| the board can output [counts] (the 16-bit DAC's
                32767 by default; ``math.inf`` for a log of another board): a larger logged
                command is a corrupt row, refused with its row and value.

        Raises:
            InputError: unknown suffix, missing file or a directory, no data rows, wrong columns or
                keys, a file that is not a readable archive, object arrays, bad values, a command
                beyond ``command_limit``.
            IdentificationError: fewer than :data:`MIN_LOG_SAMPLES` samples, lengths that differ.
        """
        path = Path(path)
        name = str(path)
        suffix = path.suffix.lower()
        if suffix not in (".csv", ".npz"):
            raise InputError(
                f"run log file {name!r} must end in .csv or .npz, got {suffix!r}", name="path", value=name
            )
        if path.is_dir():
            raise InputError(f"run log file {name!r} is a directory, not a file", name="path", value=name)
        if not path.is_file():
            raise InputError(f"run log file {name!r} does not exist", name="path", value=name)
        limit = positive("command_limit", command_limit, "counts")
        log = cls._load_npz(path) if suffix == ".npz" else cls._load_csv(path)
        over = np.abs(log.command) > limit
        if np.any(over):
            row, motor = (int(x) for x in np.argwhere(over)[0])
            value, when = float(log.command[row, motor]), float(log.t[row])
            raise InputError(
                f"run log file {name!r}: the command u{motor + 1}={value!r} counts of sample {row} "
                f"(t={when!r} s) is beyond the board's range +-{limit:g} counts (a corrupt row? "
                f"pass command_limit for another board)",
                name="command",
                value=float(value),
                expected=f"|u| <= {limit:g} counts",
            )
        return log

    @classmethod
    def _load_npz(cls, path: Path) -> RunLog:
        name = str(path)
        if not zipfile.is_zipfile(path):
            raise InputError(
                f"{name!r} is not a readable NPZ archive (not a zip file: truncated or another format)",
                name="path",
                value=name,
            )
        try:
            with np.load(path, allow_pickle=False) as npz:
                missing = {"t", "theta_a", "command"} - set(npz.files)
                if missing:
                    raise InputError(
                        f"{name!r} lacks the arrays {sorted(missing)} (has {npz.files})",
                        name="path",
                        value=name,
                    )
                arrays = {k: npz[k] for k in ("t", "theta_a", "command")}
        except ValueError as exc:
            if "allow_pickle" not in str(exc):
                raise InputError(
                    f"{name!r} is not a readable NPZ archive: {exc}", name="path", value=name
                ) from exc
            raise InputError(
                f"{name!r} holds object arrays (pickled data, not loaded for safety): save t, theta_a and "
                f"command as numeric arrays (numpy.savez)",
                name="path",
                value=name,
            ) from exc
        except (OSError, EOFError, zipfile.BadZipFile) as exc:
            raise InputError(
                f"{name!r} is not a readable NPZ archive (truncated or another format): {exc}",
                name="path",
                value=name,
            ) from exc
        return cls(**arrays)

    @classmethod
    def _load_csv(cls, path: Path) -> RunLog:
        name = str(path)
        lines = [(i + 1, r.strip()) for i, r in enumerate(path.read_text(errors="replace").splitlines())]
        lines = [(i, r) for i, r in lines if r and not r.startswith("#")]
        if lines and _numbers(lines[0][1]) is None:
            lines = lines[1:]  # the header
        if not lines:
            raise InputError(
                f"run log file {name!r} has no data rows ({CSV_HEADER})", name="path", value=name
            )
        rows = []
        for i, r in lines:
            values = _numbers(r)
            if values is None or len(values) != 7:
                got = "non-numeric fields" if values is None else f"{len(values)}"
                raise InputError(
                    f"run log file {name!r}, line {i}: {r!r}: every row must have 7 columns ({CSV_HEADER}), "
                    f"got {got}",
                    name="path",
                    value=name,
                )
            rows.append(values)
        data = np.array(rows)
        return cls(t=data[:, 0], theta_a=data[:, 1:4], command=data[:, 4:7])


def _numbers(row: str) -> list[float] | None:
    """The comma-separated numbers of a CSV row, or None if one is not a number."""
    try:
        return [float(x) for x in row.split(",")]
    except ValueError:
        return None
