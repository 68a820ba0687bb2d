"""Trajectories named by a short text: the presets, a line or circle with its parameters, a CSV file.

:func:`parse_trajectory` is what every command that takes a trajectory accepts (:data:`SPEC_HELP`):

- a preset name of :data:`gpm.PRESETS` (``line-0.2``, ``circle-0.5``, ...);
- ``line:x0,y0,x1,y1[,vmax,amax]``: :func:`gpm.line` from (x0, y0) to (x1, y1) [m], cruise speed
  vmax [m/s] (default 0.2) and acceleration amax [m/s^2] (default 4), the paper's T-curve;
- ``circle:cx,cy,r[,speed,laps]``: :func:`gpm.circle` about (cx, cy) of radius r [m], starting
  below the centre at (cx, cy - r) as the paper's circle, tangential speed [m/s] (default 0.2)
  and laps (default 3), with the presets' cosine speed ramps;
- a file ``*.csv`` of rows ``t,x,y`` [s, m, m] (a header line is allowed): :func:`from_csv`.

Every result is a :class:`gpm.Trajectory` with its generator; a robot's workspace is checked
where the trajectory is used (:func:`gpm.check_workspace`, which names the offending time and
point).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from gpm.errors import InputError
from gpm.trajectories import MAX_SAMPLES, PRESETS, circle, line, preset
from gpm.trajectory import Trajectory
from gpm.validation import as_array, at_most, positive

SPEC_HELP = (
    f"a preset ({', '.join(sorted(PRESETS))}), line:x0,y0,x1,y1[,vmax,amax] [m, m/s, m/s^2], "
    "circle:cx,cy,r[,speed,laps] [m, m/s, turns], or a CSV file of t,x,y [s, m]"
)
"""What :func:`parse_trajectory` accepts, for help texts."""


def _numbers(spec: str, body: str, least: int, most: int, names: str) -> list[float]:
    """The comma-separated numbers of ``body``, between ``least`` and ``most`` of them."""
    parts = [x.strip() for x in body.split(",")] if body.strip() else []
    try:
        values = [float(x) for x in parts]
    except ValueError as exc:
        raise InputError(
            f"trajectory {spec!r}: {body!r} must be numbers {names}",
            name="trajectory",
            value=spec,
            expected=names,
        ) from exc
    if not least <= len(values) <= most or not all(math.isfinite(x) for x in values):
        raise InputError(
            f"trajectory {spec!r} needs {least} to {most} finite numbers {names}, got {len(values)}",
            name="trajectory",
            value=spec,
            expected=names,
        )
    return values


def parse_trajectory(spec: str, period: float = 0.002) -> Trajectory:
    """The trajectory a text names (module docstring), sampled every ``period`` [s].

    Raises:
        InputError: an unknown name, malformed numbers, a missing or malformed CSV file.
    """
    if not isinstance(spec, str):
        raise InputError(
            f"trajectory must be a text ({SPEC_HELP}), got {spec!r}",
            name="trajectory",
            value=spec,
            expected=SPEC_HELP,
        )
    period = positive("period", period, "s")
    kind, sep, body = spec.partition(":")
    if sep and kind == "line":
        x0, y0, x1, y1, *rest = _numbers(spec, body, 4, 6, "x0,y0,x1,y1[,vmax,amax] [m, m/s, m/s^2]")
        vmax, amax = (rest + [0.2, 4.0][len(rest) :])[:2]
        return line((x0, y0), (x1, y1), vmax=vmax, amax=amax, period=period)
    if sep and kind == "circle":
        cx, cy, r, *rest = _numbers(spec, body, 3, 5, "cx,cy,r[,speed,laps] [m, m/s, turns]")
        speed, laps = (rest + [0.2, 3.0][len(rest) :])[:2]
        positive("circle radius r", r, "m")
        return circle(start=(cx, cy - r), centre=(cx, cy), speed=speed, laps=laps, period=period)
    if spec.lower().endswith(".csv"):
        return from_csv(spec, period)
    if spec in PRESETS:
        return preset(spec, period)
    raise InputError(
        f"unknown trajectory {spec!r}; give {SPEC_HELP}", name="trajectory", value=spec, expected=SPEC_HELP
    )


def from_csv(path: str | Path, period: float = 0.002) -> Trajectory:
    """The trajectory through the points of a CSV file of ``t,x,y`` rows [s, m, m].

    The points are interpolated by a cubic spline in time (``scipy.interpolate.CubicSpline``,
    clamped: at rest at both ends, so p, dp and ddp are continuous and dp, ddp are the spline's
    analytic derivatives, not differences), then sampled every ``period`` from the first time
    (shifted to t = 0) to the first sample at or after the last time (at rest there).

    Raises:
        InputError: missing file, no data rows, not three numeric columns, times not strictly
            increasing, NaN or inf.
    """
    path = Path(path)
    if not path.is_file():
        what = "is a directory" if path.is_dir() else "does not exist"
        raise InputError(f"trajectory file {str(path)!r} {what}", name="path", value=str(path))
    rows = [r.strip() for r in path.read_text(errors="replace").splitlines()]
    rows = [r for r in rows if r and not r.startswith("#")]
    if rows and not _is_numeric_row(rows[0]):
        rows = rows[1:]  # the header line
    if not rows:
        raise InputError(
            f"trajectory file {str(path)!r} has no data rows (t,x,y)", name="path", value=str(path)
        )
    data = []
    for i, r in enumerate(rows):
        if not _is_numeric_row(r):
            raise InputError(
                f"trajectory file {str(path)!r}: row {i + 1} {r!r} is not three numbers t,x,y [s, m, m]",
                name="path",
                value=str(path),
            )
        data.append([float(x) for x in r.split(",")])
    arr = as_array(data, (len(data), 3), f"trajectory file {str(path)!r}")
    t, p = arr[:, 0], arr[:, 1:]
    if len(t) < 2 or np.any(np.diff(t) <= 0):
        k = int(np.argmax(np.diff(t) <= 0)) if len(t) > 1 else 0
        raise InputError(
            f"trajectory file {str(path)!r}: times must be strictly increasing with at least 2 rows "
            f"(row {k + 2} at t={t[min(k + 1, len(t) - 1)]!r} s)",
            name="path",
            value=str(path),
        )
    period = positive("period", period, "s")
    from scipy.interpolate import CubicSpline  # here: scipy.interpolate takes 0.3 s to import

    spline = CubicSpline(t - t[0], p, bc_type="clamped")
    duration = float(t[-1] - t[0])

    def evaluate(times: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        tt = np.clip(times, 0.0, duration)
        return spline(tt), spline(tt, 1), spline(tt, 2)

    n = math.ceil(duration / period - 1e-9)  # the last sample at or after the end, at rest there
    at_most("trajectory samples", n + 1, MAX_SAMPLES, "samples")
    grid = np.arange(n + 1) * period
    return Trajectory(grid, *evaluate(grid), evaluate=evaluate)


def _is_numeric_row(row: str) -> bool:
    parts = row.split(",")
    if len(parts) != 3:
        return False
    try:
        [float(x) for x in parts]
    except ValueError:
        return False
    return True
