"""The statistics of a Monte Carlo study per controller, from its per-run rows.

For each controller and each figure of a run (RMSE, max error, peak torque, integral of tau^2:
:data:`METRICS`), over the runs that did not diverge: the mean, the sample standard deviation
(ddof = 1) and the 95 % confidence interval of the mean, mean +/- t_{0.975, n-1} s / sqrt(n)
(Student's t quantile, ``scipy.special.stdtrit``: the samples are independent draws of one
distribution, of unknown variance; not scipy.stats, a heavy import every worker would pay); and over
all the runs the fraction that were infeasible (:mod:`gpm.app.studies.montecarlo`), and apart the
fractions where a command saturated and where the distribution found no solution. With one run the
deviation and the interval are undefined (null in JSON).
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from scipy.special import stdtrit

from gpm.json_values import jsonable

if TYPE_CHECKING:
    from gpm.app.studies.montecarlo_options import MonteCarloOptions

METRICS = {
    "rmse_mm": "RMSE (eq 34) [mm]",
    "max_error_mm": "max |p_hat - p| [mm]",
    "peak_torque_nm": "peak motor torque [N m]",
    "tau_squared_n2m2s": "integral of tau^T tau [N^2 m^2 s]",
}
"""The figures of a run summarised per controller (row key: what it is [unit])."""

CONFIDENCE = 0.95
"""The level of the confidence interval of the mean."""


@dataclass(frozen=True)
class MetricStats:
    """One figure of one controller over a study's runs.

    Attributes:
        n: Runs with a value (those that did not diverge).
        mean: Their mean (nan if none).
        std: Their sample standard deviation, ddof = 1 (nan below two).
        ci95: The 95 % confidence interval of the mean (nan below two).
    """

    n: int
    mean: float
    std: float
    ci95: tuple[float, float]

    @classmethod
    def of(cls, values: Sequence[float | None]) -> MetricStats:
        """The statistics of the values that are not None (module docstring)."""
        v = np.array([x for x in values if x is not None], dtype=float)
        n = len(v)
        mean = float(np.mean(v)) if n else math.nan
        if n < 2:
            return cls(n, mean, math.nan, (math.nan, math.nan))
        std = float(np.std(v, ddof=1))
        half = float(stdtrit(n - 1, 0.5 + CONFIDENCE / 2)) * std / math.sqrt(n)  # Student's t quantile
        return cls(n, mean, std, (mean - half, mean + half))


@dataclass(frozen=True)
class StrategySummary:
    """One controller's statistics over a study.

    Attributes:
        strategy: The controller's name ("pd", "apd", "apd-qp", ...).
        n: Its runs (one per sample).
        metrics: :class:`MetricStats` per figure of :data:`METRICS`.
        infeasible_fraction: Fraction of its runs that were infeasible [-]: one of the two next,
            or diverged.
        saturated_fraction: Fraction of its runs where some command saturated at the DAC's limit
            (feed-forward and feedback together asked more than the motor gives) [-].
        unsolved_fraction: Fraction of its runs where the distribution found, at some step, no
            torque within the limits meeting FF (status infeasible or singular) [-].
        diverged: Its runs whose simulation diverged.
    """

    strategy: str
    n: int
    metrics: dict[str, MetricStats]
    infeasible_fraction: float
    saturated_fraction: float
    unsolved_fraction: float
    diverged: int

    @classmethod
    def of(cls, strategy: str, runs: Sequence[dict[str, Any]]) -> StrategySummary:
        """The summary of one controller's run rows."""
        metrics = {name: MetricStats.of([r[name] for r in runs]) for name in METRICS}
        n = len(runs)
        infeasible = sum(bool(r["infeasible"]) for r in runs) / n
        saturated = sum(bool(r["saturated_steps"]) for r in runs) / n
        unsolved = sum(bool(r["infeasible_steps"]) for r in runs) / n
        diverged = sum(bool(r["diverged"]) for r in runs)
        return cls(strategy, n, metrics, infeasible, saturated, unsolved, diverged)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: ``strategy``, ``n``, per figure ``<figure>_mean``, ``_std``, ``_ci95`` (pair),
        ``infeasible_fraction``, ``saturated_fraction``, ``unsolved_fraction``, ``diverged``."""
        out: dict[str, Any] = {"strategy": self.strategy, "n": self.n}
        for name, s in self.metrics.items():
            out.update({f"{name}_mean": s.mean, f"{name}_std": s.std, f"{name}_ci95": list(s.ci95)})
        out.update(
            {
                "infeasible_fraction": self.infeasible_fraction,
                "saturated_fraction": self.saturated_fraction,
                "unsolved_fraction": self.unsolved_fraction,
                "diverged": self.diverged,
            }
        )
        return out


@dataclass(frozen=True, eq=False)
class MonteCarloResult:
    """A Monte Carlo study's runs and statistics (:func:`gpm.app.studies.montecarlo.montecarlo`).

    Attributes:
        trajectory: The trajectory's text.
        options: What was drawn and run.
        seed: The root seed.
        runs: The per-run rows in task order (sample-major).
        summaries: One per controller, in the study's order.
    """

    trajectory: str
    options: MonteCarloOptions
    seed: int
    runs: tuple[dict[str, Any], ...]
    summaries: tuple[StrategySummary, ...]

    @classmethod
    def of(
        cls, trajectory: str, options: MonteCarloOptions, seed: int, runs: Sequence[dict[str, Any]]
    ) -> MonteCarloResult:
        """The result of a study's rows."""
        names = tuple(dict.fromkeys(r["controller"] for r in runs))
        summaries = tuple(StrategySummary.of(c, [r for r in runs if r["controller"] == c]) for c in names)
        return cls(trajectory, options, seed, tuple(runs), summaries)

    def summary(self, strategy: str) -> StrategySummary:
        """The summary of one controller (KeyError if it was not in the study)."""
        return {s.strategy: s for s in self.summaries}[strategy]

    def rows(self) -> list[dict[str, Any]]:
        """The statistics, one JSON-ready row per controller (:meth:`StrategySummary.as_dict`)."""
        return [s.as_dict() for s in self.summaries]

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: ``trajectory``, ``seed``, ``samples``, ``options``, ``rows`` (the statistics)."""
        return {
            "trajectory": self.trajectory,
            "seed": self.seed,
            "samples": self.options.samples,
            "options": self.options.as_dict(),
            "rows": self.rows(),
        }

    def arrays(self) -> dict[str, np.ndarray]:
        """Per figure a (controllers, samples) array (nan where a run diverged), ``infeasible``
        (bool) likewise, and ``controllers`` (the row order)."""
        names = [s.strategy for s in self.summaries]
        out: dict[str, np.ndarray] = {"controllers": np.array(names)}
        for key in (*METRICS, "infeasible"):
            table = np.full((len(names), self.options.samples), np.nan)
            for r in self.runs:
                value = r[key]
                table[names.index(r["controller"]), r["sample"]] = np.nan if value is None else float(value)
            out[key] = table.astype(bool) if key == "infeasible" else table
        return out

    def save(self, directory: str | Path) -> list[Path]:
        """``montecarlo.json`` (:meth:`as_dict` with the per-run rows under ``runs``) and
        ``montecarlo.npz`` (:meth:`arrays`) into ``directory``; returns the paths."""
        out = Path(directory)
        out.mkdir(parents=True, exist_ok=True)
        (out / "montecarlo.json").write_text(
            json.dumps(jsonable({**self.as_dict(), "runs": list(self.runs)}), allow_nan=False)
        )
        np.savez(out / "montecarlo.npz", **self.arrays())
        return [out / "montecarlo.json", out / "montecarlo.npz"]

    def table(self) -> str:
        """For humans: per controller the mean and 95 % interval of each figure, the infeasible share."""
        o = self.options
        lines = [
            f"Monte Carlo on {self.trajectory}: {o.samples} samples (seed {self.seed}), model error sigma "
            f"mass {o.error.mass:.0%}, inertia {o.error.inertia:.0%}, COM {o.error.com:.0%}, friction "
            f"{o.error.friction:.0%} ({o.error.law}), encoder noise {o.encoder_noise:.3g} rad"
            + ("" if o.torque_limit is None else f", torque limit {o.torque_limit:g} N m")
            + ("" if o.failure is None else f", {_failure_text(o)}"),
            "mean [95 % interval of the mean]",
            f"{'controller':<12}{'RMSE [mm]':>24}{'max error [mm]':>24}{'peak torque [N m]':>24}"
            f"{'int tau^2 [N^2 m^2 s]':>26}{'infeasible':>11}{'saturated':>10}{'no FF sol.':>11}",
        ]
        for s in self.summaries:
            cells = "".join(_cell(s.metrics[m], 26 if m == "tau_squared_n2m2s" else 24) for m in METRICS)
            note = f" ({s.diverged} diverged)" if s.diverged else ""
            lines.append(
                f"{s.strategy:<12}{cells}{s.infeasible_fraction:>11.1%}{s.saturated_fraction:>10.1%}"
                f"{s.unsolved_fraction:>11.1%}{note}"
            )
        return "\n".join(lines)


def _cell(s: MetricStats, width: int) -> str:
    digits = 4 if abs(s.mean) < 10 else 2
    text = f"{s.mean:.{digits}f} [{s.ci95[0]:.{digits}f}, {s.ci95[1]:.{digits}f}]"
    return f"{text:>{width}}"


def _failure_text(o: MonteCarloOptions) -> str:
    f = o.failure
    assert f is not None
    who = "a random motor" if f.motor is None else f"motor {f.motor}"
    end = "the end" if f.end is None else f"{f.end:g} s"
    return f"{who} fails between {f.start:g} s and {end}"
