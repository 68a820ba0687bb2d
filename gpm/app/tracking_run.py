"""The record of one closed-loop tracking run (:func:`gpm.app.experiments.track`)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from controllers import MotorFailure, NominalModel
from gpm import SimulationResult, Trajectory


@dataclass(frozen=True, eq=False)
class TrackingRun:
    """One closed-loop run of a trajectory under a controller.

    Attributes:
        trajectory: "line", "circle" or "custom".
        speed: Speed of the preset [m/s] (None for a custom trajectory).
        preset: Preset name, e.g. "circle-0.2", or "custom".
        controller: "pd", "apd", "apd-qp", ...
        rmse_m: Eq 34 [m].
        max_error_m: Largest |p_hat - p| [m].
        peak_torque_nm: Largest |tau_i| per motor (3,) [N m] (after saturation).
        rms_torque_nm: RMS tau_i per motor (3,) [N m].
        saturated: Control samples with some command at the board's limit.
        statuses: Distribution statuses counted over the run (empty for pd and apd).
        wall_time_s: Wall time of the simulation [s].
        nominal: The controllers' model (:class:`controllers.NominalModel`, or another model of
            its interface: :class:`gpm.app.experiments.ControllersModel`).
        failure: The failed motor, if any.
        min_distal_sine: With a failed motor j, the smallest |sin(tb_k - tb_i)| of the two other
            chains after the failure (their direct singularity is at 0); nan otherwise.
        result: The simulation record.
        reference: The desired trajectory.
    """

    trajectory: str
    speed: float | None
    preset: str
    controller: str
    rmse_m: float
    max_error_m: float
    peak_torque_nm: tuple[float, float, float]
    rms_torque_nm: tuple[float, float, float]
    saturated: int
    statuses: dict[str, int]
    wall_time_s: float
    nominal: NominalModel
    failure: MotorFailure | None = None
    min_distal_sine: float = math.nan
    result: SimulationResult | None = field(default=None, repr=False)
    reference: Trajectory | None = field(default=None, repr=False)

    @property
    def rmse_mm(self) -> float:
        """Eq 34 [mm]."""
        return self.rmse_m * 1e3

    @property
    def tau_squared_integral(self) -> float:
        """Integral over the run of tau^T tau [N^2 m^2 s]: the held torques (the last command is
        never applied) times the period; nan without the simulation record."""
        if self.result is None:
            return math.nan
        tau = np.asarray(self.result.tau)[:-1]
        return float(np.sum(tau * tau) * self.result.plant.period)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready summary (no arrays): the issue's keys "trajectory", "speed", "controller",
        "rmse_mm", and the other figures."""
        f = self.failure
        return {
            "trajectory": self.trajectory,
            "speed": self.speed,
            "preset": self.preset,
            "controller": self.controller,
            "rmse_mm": self.rmse_mm,
            "max_error_mm": self.max_error_m * 1e3,
            "peak_torque_nm": list(self.peak_torque_nm),
            "rms_torque_nm": list(self.rms_torque_nm),
            "saturated_samples": self.saturated,
            "statuses": dict(self.statuses),
            "wall_time_s": self.wall_time_s,
            "nominal": self.nominal.as_dict(),
            "failure": None if f is None else {"motor": f.motor + 1, "time_s": f.time},
            "min_distal_sine": None if math.isnan(self.min_distal_sine) else self.min_distal_sine,
        }

    def table(self) -> str:
        """One line for humans."""
        f = self.failure
        fail = "" if f is None else f", motor {f.motor + 1} fails at {f.time:g} s"
        peak = ", ".join(f"{x:.2f}" for x in self.peak_torque_nm)
        return (
            f"{self.preset} {self.controller}{fail}: RMSE {self.rmse_mm:.4f} mm, max error "
            f"{self.max_error_m * 1e3:.4f} mm, peak torque [{peak}] N m, {self.wall_time_s:.2f} s"
        )
