"""The record of one benchmark run (:func:`benchmarks.suite.run`) and its table.

Times are medians over repetitions with the warm-up excluded (:mod:`benchmarks.suite`). The
targets are those of issue 6: an ``apd-qp`` control step under 50 us and at most twice the
closed-form baseline; simulation at least 50 times faster than real time; identification from
10 s of data under 1 s, and linear in the number of samples.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

STEP_LIMIT_US = 50.0
"""Target: median ``apd-qp`` control step [us] (40x margin on the paper's 2 ms period)."""

STEP_RATIO_LIMIT = 2.0
"""Target: ``apd-qp`` step / closed-form baseline step of the paper's augmented PD."""

REALTIME_LIMIT = 50.0
"""Target: simulated time / wall time on the longest paper experiment."""

IDENTIFY_LIMIT_S = 1.0
"""Target: identification from 10 s of 2 ms data [s] (each method)."""

LINEAR_EXPONENT = 1.2
"""Growth exponent log(t_long / t_short) / log(n_long / n_short) still counted as linear."""


@dataclass(frozen=True)
class BenchReport:
    """Measured figures of one run (times [us] unless the name says [s]; memory [MB]).

    Attributes:
        control_step_us: One ``apd-qp`` step: AugmentedPD with QPDistribution, measured angles in,
            three commands out.
        baseline_step_us: The same step of the paper's augmented PD (eqs 30-33), closed form, scalars.
        baseline_matrix_step_us: The baseline step with eq 32 through the full M and C of eqs 16-17.
        apd_step_us: gpm's AugmentedPD with eq 32 (no distribution), the library's counterpart of
            the baseline.
        model_us: Library function name -> median call time (mass_matrix, coriolis_matrix,
            constraint_jacobian, forward_dynamics of ``gpm.Robot``).
        model_baseline_us: The same of :class:`benchmarks.baseline.ClosedFormModel`.
        qp_warm_us: ``QPDistribution.solve`` warm-started from the previous sample.
        qp_cold_us: The same after ``reset()`` (proxsuite ``init`` + ``solve``).
        realtime_factor: Simulated time / wall time of :func:`gpm.simulate` under ``apd-qp``.
        plant_realtime_factor: The same run with the recorded commands replayed: the plant alone.
        simulation: Preset simulated; simulation_s: its duration [s]; simulation_wall_s: wall time [s].
        identify_durations_s: Lengths of the identification logs [s] (short, long).
        identify_paper_s: Wall time of from_log + identify_paper per log [s].
        identify_full_s: Wall time of from_log + identify_full per log [s].
        identify_paper_mb: Peak traced memory of those runs [MB]; identify_full_mb likewise.
        identify_10s_s: The slower method on 10 s of data [s].
        quick: Whether the run used few repetitions and short runs.
        machine: Processor, core count, memory, versions; date: UTC time of the run.
    """

    control_step_us: float
    baseline_step_us: float
    baseline_matrix_step_us: float
    apd_step_us: float
    model_us: dict[str, float]
    model_baseline_us: dict[str, float]
    qp_warm_us: float
    qp_cold_us: float
    realtime_factor: float
    plant_realtime_factor: float
    simulation: str
    simulation_s: float
    simulation_wall_s: float
    identify_durations_s: tuple[float, float]
    identify_paper_s: tuple[float, float]
    identify_full_s: tuple[float, float]
    identify_paper_mb: tuple[float, float]
    identify_full_mb: tuple[float, float]
    quick: bool
    machine: str
    date: str

    @property
    def identify_10s_s(self) -> float:
        """The slower method's time on the 10 s log [s] (nan if no log lasted 10 s)."""
        for d, a, b in zip(
            self.identify_durations_s, self.identify_paper_s, self.identify_full_s, strict=True
        ):
            if abs(d - 10.0) < 1e-6:
                return max(a, b)
        return math.nan

    def growth_exponent(self, times: tuple[float, float]) -> float:
        """log(t_long / t_short) / log(duration ratio): 1 for linear cost."""
        (d0, d1), (t0, t1) = self.identify_durations_s, times
        return math.log(t1 / t0) / math.log(d1 / d0)

    def targets(self) -> dict[str, bool]:
        """Each target of issue 6 and whether it is met."""
        return {
            "control_step_under_50us": self.control_step_us < STEP_LIMIT_US,
            "control_step_within_2x_baseline": self.control_step_us
            <= STEP_RATIO_LIMIT * self.baseline_step_us,
            "realtime_factor_at_least_50": self.realtime_factor >= REALTIME_LIMIT,
            "identify_10s_under_1s": self.identify_10s_s < IDENTIFY_LIMIT_S,
            "identify_paper_linear": self.growth_exponent(self.identify_paper_s) <= LINEAR_EXPONENT,
            "identify_full_linear": self.growth_exponent(self.identify_full_s) <= LINEAR_EXPONENT,
        }

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: numbers, strings, booleans, lists and flat dicts of numbers."""
        out: dict[str, Any] = {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(self).items()}
        out["identify_10s_s"] = self.identify_10s_s
        out["control_step_ratio"] = self.control_step_us / self.baseline_step_us
        out["identify_paper_exponent"] = self.growth_exponent(self.identify_paper_s)
        out["identify_full_exponent"] = self.growth_exponent(self.identify_full_s)
        out["targets"] = self.targets()
        return out

    def table(self) -> str:
        """The figures as a fixed-width table: quantity, gpm, baseline, ratio, target, met."""
        met = self.targets()
        d0, d1 = self.identify_durations_s
        # (quantity, gpm, baseline or None, show the ratio, target, met or None)
        rows: list[tuple[str, float, float | None, bool, str, bool | None]] = [
            (
                "apd-qp control step [us]",
                self.control_step_us,
                self.baseline_step_us,
                True,
                "<50, <=2x",
                met["control_step_under_50us"] and met["control_step_within_2x_baseline"],
            ),
            (
                "  vs baseline with 6x6 M, C [us]",
                self.control_step_us,
                self.baseline_matrix_step_us,
                True,
                "",
                None,
            ),
            ("apd (eq 32) control step [us]", self.apd_step_us, self.baseline_step_us, True, "", None),
        ]
        rows += [
            (f"{k} [us]", t, self.model_baseline_us[k], True, "", None) for k, t in self.model_us.items()
        ]
        rows += [
            ("QP solve, warm [us]", self.qp_warm_us, None, False, "", None),
            ("QP solve, cold [us]", self.qp_cold_us, None, False, "", None),
            (
                f"simulation {self.simulation} [x real time]",
                self.realtime_factor,
                None,
                False,
                ">=50",
                met["realtime_factor_at_least_50"],
            ),
            ("  plant alone (commands replayed) [x]", self.plant_realtime_factor, None, False, "", None),
        ]
        for method, times, mem in (
            ("paper", self.identify_paper_s, self.identify_paper_mb),
            ("full", self.identify_full_s, self.identify_full_mb),
        ):
            ten = abs(d0 - 10.0) < 1e-6
            rows += [
                (
                    f"identify_{method} {d0:g} s [s]",
                    times[0],
                    None,
                    False,
                    "<1" if ten else "",
                    times[0] < IDENTIFY_LIMIT_S if ten else None,
                ),
                (f"identify_{method} {d1:g} s [s]", times[1], None, False, "", None),
                (
                    f"  growth exponent ({d1 / d0:g}x data)",
                    self.growth_exponent(times),
                    None,
                    False,
                    f"<={LINEAR_EXPONENT:g}",
                    met[f"identify_{method}_linear"],
                ),
                (f"  peak memory {d0:g} s [MB]", mem[0], None, False, "", None),
                (f"  peak memory {d1:g} s [MB]", mem[1], None, False, "", None),
            ]
        yes = {True: "yes", False: "NO", None: ""}
        lines = [f"{'quantity':<40}{'gpm':>12}{'baseline':>12}{'ratio':>8}  {'target':<11}met"]
        for name, value, base, show_ratio, target, ok in rows:
            ratio = f"{value / base:.2f}" if show_ratio and base else ""
            b = "" if base is None else f"{base:.4g}"
            lines.append(f"{name:<40}{value:>12.4g}{b:>12}{ratio:>8}  {target:<11}{yes[ok]}")
        lines.append(f"{'quick run; ' if self.quick else ''}{self.machine}; {self.date}")
        return "\n".join(lines)
