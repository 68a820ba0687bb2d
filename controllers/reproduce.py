"""``gpm reproduce``: the paper's experiments, the distribution comparison and the figures in one record.

:func:`reproduce` runs :func:`controllers.experiments.reproduce_tracking` (4 experiments x pd, apd,
apd-qp), :func:`controllers.experiments.distribute` in closed loop, optionally
:func:`controllers.experiments.motor_failures`, and writes the figures
(:func:`controllers.plots.write_figures`); :class:`Reproduction` holds the results, with
``as_dict()`` for ``--json`` and ``table()`` for humans.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from controllers.compare import Comparison
from controllers.experiments import (
    PAPER_RMSE_MM,
    Progress,
    TrackingRun,
    distribute,
    motor_failures,
    reproduce_tracking,
    tracking_table,
)
from controllers.plots import write_figures
from gpm import Trajectory


@dataclass(frozen=True, eq=False)
class Reproduction:
    """Everything ``gpm reproduce`` prints: tracking runs, the distribution comparison, figures.

    Attributes:
        runs: The tracking runs of :func:`reproduce_tracking`.
        comparison: The distribution comparison of :func:`distribute`.
        failures: Runs of :func:`motor_failures` (empty if not run).
        figures: Paths of the PNG figures written (empty if none).
        wall_time_s: Total wall time [s].
    """

    runs: tuple[TrackingRun, ...]
    comparison: Comparison
    failures: tuple[TrackingRun, ...] = ()
    figures: tuple[str, ...] = ()
    wall_time_s: float = 0.0

    def conclusions(self) -> dict[str, bool]:
        """The paper's conclusion, checked: apd beats pd in every experiment, apd-qp <= apd."""
        by = {(r.preset, r.controller): r.rmse_m for r in self.runs}
        names = list(dict.fromkeys(r.preset for r in self.runs))

        def every(a: str, b: str) -> bool:
            pairs = [(by[n, a], by[n, b]) for n in names if (n, a) in by and (n, b) in by]
            return bool(pairs) and all(x < y for x, y in pairs)

        return {"apd_beats_pd": every("apd", "pd"), "apd_qp_beats_apd": every("apd-qp", "apd")}

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: "tracking" (one entry per run, keys of :meth:`TrackingRun.as_dict`),
        "distribution" (one entry per strategy, :meth:`StrategyStats.as_dict`), "paper"
        (Tables 3-4), "conclusions", "failures", "figures", "wall_time_s"."""
        paper = [
            {"trajectory": shape, "speed": speed, "controller": c, "rmse_mm": v, "source": table}
            for (shape, speed), row in PAPER_RMSE_MM.items()
            for c, v in row.items()
            for table in ["Table 3" if shape == "line" else "Table 4"]
        ]
        return {
            "tracking": [r.as_dict() for r in self.runs],
            "distribution": self.comparison.as_dict()["strategies"],
            "distribution_trajectory": self.comparison.trajectory,
            "paper": paper,
            "conclusions": self.conclusions(),
            "failures": [r.as_dict() for r in self.failures],
            "figures": list(self.figures),
            "wall_time_s": self.wall_time_s,
        }

    def table(self) -> str:
        parts = [tracking_table(self.runs)]
        c = ", ".join(f"{k}: {'yes' if v else 'NO'}" for k, v in self.conclusions().items())
        parts.append(f"paper's conclusion in simulation: {c}")
        parts.append(f"distribution along {self.comparison.trajectory}:\n{self.comparison.table()}")
        if self.failures:
            parts.append("failed motor:\n" + "\n".join(r.table() for r in self.failures))
        if self.figures:
            parts.append("figures:\n" + "\n".join(self.figures))
        return "\n\n".join(parts)


def reproduce(
    progress: Progress | None = None,
    *,
    out: str | Path | None = None,
    distribution_trajectory: str | Trajectory = "circle-0.2",
    failures: bool = False,
    **options: Any,
) -> Reproduction:
    """``gpm reproduce``: the four experiments x (pd, apd, apd-qp), the distribution comparison
    (closed loop), optionally the failed motors, and the figures into ``out``.

    Args:
        progress: Called with one line of text per step (e.g. print to stderr).
        out: Directory of the PNG figures (:func:`controllers.plots.write_figures`); None: none.
        distribution_trajectory: Trajectory of the distribution comparison.
        failures: Also run :func:`motor_failures` on circle-0.2.
        **options: truth, nominal, plant, gains, seed (as in :func:`track`).
    """
    t0 = time.perf_counter()
    runs = reproduce_tracking(progress, **options)
    dist_opts = {k: v for k, v in options.items() if k in ("truth", "nominal", "plant", "gains", "seed")}
    comparison = distribute(distribution_trajectory, closed_loop=True, **dist_opts)
    if progress is not None:
        progress(f"distribution comparison along {comparison.trajectory}: {len(comparison.stats)} strategies")
    failed = motor_failures(progress=progress, **options) if failures else []
    figures: list[Path] = []
    if out is not None:
        figures = write_figures(runs + failed, out, [comparison])
        if progress is not None:
            progress(f"{len(figures)} figures written to {out}")
    return Reproduction(
        tuple(runs), comparison, tuple(failed), tuple(str(p) for p in figures), time.perf_counter() - t0
    )
