"""The record of one benchmark run (:func:`gpm.app.bench.suite.run`) and its table.

Times are medians over repetitions with the warm-up excluded (:mod:`gpm.app.bench.suite`). The
targets are those of issue 6: an ``apd-qp`` control step under 50 us and at most twice the
closed-form baseline; simulation at least 50 times faster than real time; identification from
10 s of data under 1 s, and linear in the number of samples; and (issue 10) every strategy's
control step within p50 <= 25 us, p99 <= 100 us, max <= 1 ms (:mod:`gpm.app.bench.control_step`).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

from gpm.app.bench import control_step, plant_speed
from gpm.app.bench.study_throughput import TARGET_EFFICIENCY, StudyThroughput

STEP_LIMIT_US = 50.0
"""Target: median ``apd-qp`` control step [us] (40x margin on the paper's 2 ms period)."""

STEP_RATIO_LIMIT = 2.0
"""Target: ``apd-qp`` step / closed-form baseline step of the paper's augmented PD."""

REALTIME_LIMIT = 50.0
"""Target: simulated time / wall time on the longest paper experiment."""

IDENTIFY_LIMIT_S = 1.0
"""Target: identification from 10 s of 2 ms data [s] (each method)."""

MUJOCO_REALTIME = 56.0
"""Target (issue 13): MuJoCo's fastest set-up at the same 0.5 ms step on this machine [x real time]."""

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
        model_baseline_us: The same of :class:`gpm.app.bench.baseline.ClosedFormModel`.
        control_step_solver_us: The apd-qp step with proxsuite at every sample (``solver="proxsuite"``).
        qp_warm_us: ``QPDistribution.solve`` (default settings) along the path, warm-started.
        qp_cold_us: The same after ``reset()`` at every sample (proxsuite ``init`` where it is called).
        qp_solver_warm_us, qp_solver_cold_us: The same with proxsuite at every sample.
        realtime_factor: Simulated time / wall time of :func:`gpm.simulate` under ``apd-qp``.
        plant_realtime_factor: The same run with the recorded commands replayed: the plant alone.
        simulation: Preset simulated; simulation_s: its duration [s]; simulation_wall_s: wall time [s].
        identify_durations_s: Lengths of the identification logs [s] (short, long).
        identify_paper_s: Wall time of from_log + identify_paper per log [s].
        identify_full_s: Wall time of from_log + identify_full per log [s].
        identify_paper_mb: Peak traced memory of those runs [MB]; identify_full_mb likewise.
        identify_10s_s: The slower method on 10 s of data [s].
        quick: Whether the run used few repetitions and short runs.
        control_steps: p50 / p99 / max of the control step per strategy and status
            (:mod:`gpm.app.bench.control_step`).
        plant_speeds: Real-time factors per friction law (:mod:`gpm.app.bench.plant_speed`).
        study_throughput: Closed-loop runs per second of a Monte Carlo study per backend
            (:mod:`gpm.app.bench.study_throughput`), None if not measured.
        machine: Processor, core count, memory, versions; date: UTC time of the run.
    """

    control_step_us: float
    baseline_step_us: float
    baseline_matrix_step_us: float
    apd_step_us: float
    model_us: dict[str, float]
    model_baseline_us: dict[str, float]
    control_step_solver_us: float
    qp_warm_us: float
    qp_cold_us: float
    qp_solver_warm_us: float
    qp_solver_cold_us: float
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
    control_steps: tuple[control_step.StepTimes, ...] = ()
    plant_speeds: tuple[plant_speed.PlantSpeed, ...] = ()
    study_throughput: StudyThroughput | None = None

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
            "control_step_budget": control_step.budget_met(list(self.control_steps)),
            "exact_friction_at_least_56x": bool(
                self.plant_speeds and self.plant_speeds[0].closed_loop >= MUJOCO_REALTIME
            ),
            "study_efficiency_at_least_85pc": self.study_throughput is not None
            and all(
                self.study_throughput.efficiency(name) >= TARGET_EFFICIENCY
                for name, n in self.study_throughput.workers.items()
                if n > 1
            ),
        }

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: numbers, strings, booleans, lists and flat dicts of numbers."""
        out: dict[str, Any] = {
            k: (list(v) if isinstance(v, tuple) else v)
            for k, v in asdict(self).items()
            if k not in ("control_steps", "plant_speeds", "study_throughput")
        }
        out["control_steps"] = [r._asdict() for r in self.control_steps]
        out["plant_speeds"] = [r._asdict() for r in self.plant_speeds]
        out["study_throughput"] = None if self.study_throughput is None else self.study_throughput.as_dict()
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
        rows: list[tuple[str, float, float | None, str, bool | None]] = []

        def row(name: str, value: float, base: float | None = None, target: str = "", ok=None) -> None:
            rows.append((name, value, base, target, ok))

        step_ok = met["control_step_under_50us"] and met["control_step_within_2x_baseline"]
        row("apd-qp control step [us]", self.control_step_us, self.baseline_step_us, "<50, <=2x", step_ok)
        row("  vs baseline with 6x6 M, C [us]", self.control_step_us, self.baseline_matrix_step_us)
        row("  proxsuite at every step [us]", self.control_step_solver_us, self.baseline_step_us)
        row("apd (eq 32) control step [us]", self.apd_step_us, self.baseline_step_us)
        for name, t in self.model_us.items():
            row(f"{name} [us]", t, self.model_baseline_us[name])
        row("QP solve, warm [us]", self.qp_warm_us)
        row("QP solve, cold [us]", self.qp_cold_us)
        row("  proxsuite at every sample, warm [us]", self.qp_solver_warm_us)
        row("  proxsuite at every sample, cold [us]", self.qp_solver_cold_us)
        row(
            f"simulation {self.simulation} [x real time]",
            self.realtime_factor,
            None,
            ">=50",
            met["realtime_factor_at_least_50"],
        )
        row("  plant alone (commands replayed) [x]", self.plant_realtime_factor)
        ten = abs(d0 - 10.0) < 1e-6
        for method, times, mem in (
            ("paper", self.identify_paper_s, self.identify_paper_mb),
            ("full", self.identify_full_s, self.identify_full_mb),
        ):
            row(
                f"identify_{method} {d0:g} s [s]",
                times[0],
                None,
                "<1" if ten else "",
                times[0] < IDENTIFY_LIMIT_S if ten else None,
            )
            row(f"identify_{method} {d1:g} s [s]", times[1])
            exponent = self.growth_exponent(times)
            row(
                f"  growth exponent ({d1 / d0:g}x data)",
                exponent,
                None,
                f"<={LINEAR_EXPONENT:g}",
                met[f"identify_{method}_linear"],
            )
            row(f"  peak memory {d0:g} s [MB]", mem[0])
            row(f"  peak memory {d1:g} s [MB]", mem[1])
        yes = {True: "yes", False: "NO", None: ""}
        lines = [f"{'quantity':<40}{'gpm':>12}{'baseline':>12}{'ratio':>8}  {'target':<11}met"]
        for name, value, base, target, ok in rows:
            ratio = "" if base is None else f"{value / base:.2f}"
            b = "" if base is None else f"{base:.4g}"
            lines.append(f"{name:<40}{value:>12.4g}{b:>12}{ratio:>8}  {target:<11}{yes[ok]}")
        if self.plant_speeds:
            lines += ["", plant_speed.table(self.plant_speeds, self.simulation)]
            lines.append(
                f"target (issue 13): the default law's closed loop >= {MUJOCO_REALTIME:g}x (MuJoCo's fastest "
                f"set-up here): {'yes' if met['exact_friction_at_least_56x'] else 'NO'}"
            )
        if self.control_steps:
            lines += ["", control_step.table(list(self.control_steps))]
        if self.study_throughput is not None:
            lines += ["", self.study_throughput.table()]
        lines.append(f"{'quick run; ' if self.quick else ''}{self.machine}; {self.date}")
        return "\n".join(lines)
