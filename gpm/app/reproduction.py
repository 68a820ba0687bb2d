"""``gpm reproduce``: the paper's experiments, the distribution comparison, the identification and
the figures in one record.

:func:`reproduce` runs :func:`gpm.app.experiments.reproduce_tracking` (4 experiments x pd, apd,
apd-qp), :func:`gpm.app.experiments.distribute` in closed loop, optionally
:func:`gpm.app.experiments.motor_failures`, the simulated identification along the paper's circle
and along the optimized excitation (:func:`identification.identify`, augmented PD), and writes the
figures (:func:`gpm.app.figures.write_figures`); :class:`Reproduction` holds the results, with
``as_dict()`` for ``--json`` and ``table()`` for humans.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import controllers
import identification
from controllers import Comparison
from gpm import Trajectory
from gpm.app.experiments import (
    PAPER_RMSE_MM,
    Progress,
    distribute,
    motor_failures,
    reproduce_tracking,
    tracking_table,
)
from gpm.app.figures import write_figures
from gpm.app.tracking_run import TrackingRun


@dataclass(frozen=True, eq=False)
class Reproduction:
    """Everything ``gpm reproduce`` prints: tracking runs, the distribution comparison, figures.

    Attributes:
        runs: The tracking runs of :func:`reproduce_tracking`.
        comparison: The distribution comparison of :func:`distribute`.
        failures: Runs of :func:`motor_failures` (empty if not run).
        identifications: The simulated identification runs by key ("identification" along the
            paper's circle, "identification_excitation" along the optimized excitation), empty
            if not run.
        figures: Paths of the PNG figures written (empty if none).
        wall_time_s: Total wall time [s].
    """

    runs: tuple[TrackingRun, ...]
    comparison: Comparison
    failures: tuple[TrackingRun, ...] = ()
    identifications: dict[str, identification.IdentificationReport] = field(default_factory=dict)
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
            **{key: report.as_dict() for key, report in self.identifications.items()},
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
        text = "\n\n".join(parts)
        for key, report in self.identifications.items():
            what = IDENTIFICATION_RUNS[key][1]
            text += f"\n\nidentification along {what} (simulated, quantized encoders):\n{report.table()}"
        return text


IDENTIFICATION_RUNS = {
    "identification": (False, "the paper's circle"),
    "identification_excitation": (True, "the optimized Fourier excitation"),
}
"""Key of the record -> (excitation, description) of the identification runs of :func:`reproduce`."""


def reproduce(
    progress: Progress | None = None,
    *,
    out: str | Path | None = None,
    distribution_trajectory: str | Trajectory = "circle-0.2",
    failures: bool = False,
    identify: bool = False,
    **options: Any,
) -> Reproduction:
    """``gpm reproduce``: the four experiments x (pd, apd, apd-qp), the distribution comparison
    (closed loop), optionally the failed motors and the identification runs, and the figures.

    Args:
        progress: Called with one line of text per step (e.g. print to stderr).
        out: Directory of the PNG figures (:func:`gpm.app.figures.write_figures`); None: none.
        distribution_trajectory: Trajectory of the distribution comparison.
        failures: Also run :func:`motor_failures` on circle-0.2.
        identify: Also the two simulated identification runs (augmented PD on the true plant,
            quantized encoders): along the paper's circle and along the optimized excitation.
        **options: truth, nominal, plant, gains, seed (as in :func:`track`).
    """
    t0 = time.perf_counter()
    runs = reproduce_tracking(progress, **options)
    dist_opts = {k: v for k, v in options.items() if k in ("truth", "nominal", "plant", "gains", "seed")}
    comparison = distribute(distribution_trajectory, closed_loop=True, **dist_opts)
    if progress is not None:
        progress(f"distribution comparison along {comparison.trajectory}: {len(comparison.stats)} strategies")
    failed = motor_failures(progress=progress, **options) if failures else []
    reports = {}
    if identify:
        seed = options.get("seed", 0)
        for key, (excitation, _) in IDENTIFICATION_RUNS.items():
            reports[key] = identification.identify(
                None, controllers.AugmentedPD, excitation=excitation, seed=seed, progress=progress
            )
    figures: list[Path] = []
    if out is not None:
        figures = write_figures(runs + failed, out, [comparison])
        if progress is not None:
            progress(f"{len(figures)} figures written to {out}")
    return Reproduction(
        tuple(runs),
        comparison,
        tuple(failed),
        reports,
        tuple(str(p) for p in figures),
        time.perf_counter() - t0,
    )
