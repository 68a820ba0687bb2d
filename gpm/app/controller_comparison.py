"""Controllers compared on the same plant: tracking, torque, and sensitivity to model error.

:func:`compare_controllers` runs every trajectory under every controller by
:func:`gpm.app.experiments.track` (so a row equals a separate ``track`` run with the same options)
and scores it by eq 34 (RMSE), the largest error |p_hat - p|, the peak motor torque and the
integral of tau^2 over the run. The sensitivity to model error repeats each run with the
controllers' link masses and inertias both off by a factor 1 + m, m in ``mismatches`` (default 0,
5, 10, 20 %; heavier than the truth, as :data:`controllers.NOMINAL`'s +5 %), the other factors
(COM distances, friction) those of ``nominal``; a mismatch equal to ``nominal``'s own reuses its run.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from controllers import CTC_GAINS, NOMINAL, PAPER_GAINS, CTCGains, NominalModel, PDGains
from gpm import InputError, PlantParams, Robot, Trajectory
from gpm.app.controller_specs import ControllerSpec
from gpm.app.experiments import PAPER_RMSE_MM, track
from gpm.app.tracking_run import TrackingRun
from gpm.validation import in_range

COMPARED = ("pd", "apd", "apd-qp", "ctc", "ctc-task")
"""The controllers of ``gpm compare`` by default."""

MISMATCHES = (0.0, 0.05, 0.10, 0.20)
"""Mass and inertia mismatches of the sensitivity [-] (0, 5, 10, 20 %)."""


@dataclass(frozen=True, eq=False)
class ComparisonRow:
    """One trajectory under one controller.

    Attributes:
        controller: The controller's name or label.
        trajectory: The trajectory's name (a preset, a text spec, or "custom").
        run: The tracking run with the comparison's nominal model.
        sensitivity: RMSE (eq 34) [m] per mass/inertia mismatch [-].
    """

    controller: str
    trajectory: str
    run: TrackingRun = field(repr=False)
    sensitivity: dict[float, float]

    @property
    def rmse_mm(self) -> float:
        """Eq 34 [mm]."""
        return self.run.rmse_mm

    @property
    def max_error_mm(self) -> float:
        """Largest |p_hat - p| [mm]."""
        return self.run.max_error_m * 1e3

    @property
    def peak_torque_nm(self) -> tuple[float, float, float]:
        """Largest |tau_i| per motor [N m] (as ``gpm track``'s key)."""
        return self.run.peak_torque_nm

    @property
    def tau_squared_integral(self) -> float:
        """Integral over the run of tau^T tau [N^2 m^2 s] (:attr:`TrackingRun.tau_squared_integral`)."""
        return self.run.tau_squared_integral

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: ``controller``, ``trajectory``, ``rmse_mm``, ``max_error_mm``,
        ``peak_torque_nm`` (per motor), ``tau_squared_integral_n2m2s``, ``sensitivity_rmse_mm``
        (mismatch in per cent -> RMSE), ``shape``, ``speed``."""
        return {
            "controller": self.controller,
            "trajectory": self.trajectory,
            "rmse_mm": self.rmse_mm,
            "max_error_mm": self.max_error_mm,
            "peak_torque_nm": list(self.peak_torque_nm),
            "tau_squared_integral_n2m2s": self.tau_squared_integral,
            "sensitivity_rmse_mm": {f"{100 * m:g}": r * 1e3 for m, r in self.sensitivity.items()},
            "shape": self.run.trajectory,
            "speed": self.run.speed,
        }


@dataclass(frozen=True, eq=False)
class ControllerComparison:
    """The rows of :func:`compare_controllers` (trajectory-major) and their settings.

    Attributes:
        rows: One per trajectory and controller.
        mismatches: The sensitivity's mass/inertia mismatches [-].
        nominal: The controllers' model of the main runs.
    """

    rows: tuple[ComparisonRow, ...]
    mismatches: tuple[float, ...]
    nominal: NominalModel

    def row(self, controller: str, trajectory: str) -> ComparisonRow:
        """The row of a controller and a trajectory, or :class:`gpm.InputError`."""
        for r in self.rows:
            if (r.controller, r.trajectory) == (controller, trajectory):
                return r
        raise InputError(
            f"no row for controller {controller!r} on {trajectory!r}",
            name="row",
            value=(controller, trajectory),
        )

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: ``rows`` (:meth:`ComparisonRow.as_dict`), ``mismatches_percent``, ``nominal``,
        and the paper's Tables 3-4 (``paper_rmse_mm``, per trajectory name)."""
        paper = {}
        for r in self.rows:
            values = PAPER_RMSE_MM.get((r.run.trajectory, r.run.speed))
            if values is not None:
                paper[r.trajectory] = values
        return {
            "rows": [r.as_dict() for r in self.rows],
            "mismatches_percent": [100 * m for m in self.mismatches],
            "nominal": self.nominal.as_dict(),
            "paper_rmse_mm": paper,
        }

    def table(self) -> str:
        """For humans: per trajectory and controller the figures, the sensitivity, and the
        paper's RMSE (Tables 3-4) where it has one."""
        sens = "".join(f"{f'{100 * m:g} %':>8}" for m in self.mismatches)
        lines = [
            "RMSE (eq 34), max error [mm], peak torque [N m], int tau^2 dt [N^2 m^2 s], the paper's RMSE "
            "(Tables 3-4); RMSE [mm] at a mass and inertia error of",
            f"{'trajectory':<12}{'controller':<12}{'RMSE':>8}{'max':>8}{'peak':>7}{'int t^2':>9}"
            f"{'paper':>8}{sens}",
        ]
        for r in self.rows:
            paper = PAPER_RMSE_MM.get((r.run.trajectory, r.run.speed), {}).get(r.controller)
            cells = "".join(f"{r.sensitivity[m] * 1e3:8.4f}" for m in self.mismatches)
            lines.append(
                f"{r.trajectory:<12}{r.controller:<12}{r.rmse_mm:8.4f}{r.max_error_mm:8.4f}"
                f"{max(r.peak_torque_nm):7.2f}{r.tau_squared_integral:9.3f}"
                f"{'-' if paper is None else f'{paper:.4f}':>8}{cells}"
            )
        return "\n".join(lines)


def _mismatch(nominal: NominalModel, m: float) -> NominalModel:
    return dataclasses.replace(nominal, mass=1.0 + m, inertia=1.0 + m)


def compare_controllers(
    trajectories: Sequence[str | Trajectory],
    controllers: Sequence[str | ControllerSpec] = COMPARED,
    *,
    mismatches: Sequence[float] = MISMATCHES,
    truth: Robot | None = None,
    nominal: NominalModel = NOMINAL,
    plant: PlantParams | None = None,
    gains: PDGains = PAPER_GAINS,
    ctc_gains: CTCGains = CTC_GAINS,
    seed: int = 0,
    progress: Callable[[str], None] | None = None,
) -> ControllerComparison:
    """Every trajectory under every controller (module docstring).

    Args:
        trajectories: Trajectory texts (:func:`gpm.parse_trajectory`) or ``gpm.Trajectory`` objects.
        controllers: Names (:func:`gpm.app.controller_specs.controller_names`) or a user's
            :class:`gpm.app.controller_specs.ControllerSpec`.
        mismatches: Mass/inertia mismatches of the sensitivity [-], each in [0, 1); empty for none.
        truth, nominal, plant, gains, ctc_gains, seed: As in :func:`gpm.app.experiments.track`.
        progress: Called with one line of text after each run.

    Raises:
        InputError: no trajectory or controller, a duplicate label, a mismatch out of [0, 1).
    """
    if not trajectories or not controllers:
        raise InputError("compare needs at least one trajectory and one controller", name="trajectories")
    labels = [c.label if isinstance(c, ControllerSpec) else c for c in controllers]
    if len(set(labels)) != len(labels):
        raise InputError(f"controller labels must differ, got {labels}", name="controllers", value=labels)
    ms = tuple(in_range("mismatch", m, 0.0, 1.0, "", meaning="a fraction: 0.05 is 5 %") for m in mismatches)
    truth = Robot() if truth is None else truth
    options: dict[str, Any] = {
        "truth": truth,
        "plant": plant,
        "gains": gains,
        "ctc_gains": ctc_gains,
        "seed": seed,
    }
    rows = []
    total = len(trajectories) * len(controllers) * (1 + len(ms))
    done = 0
    for traj in trajectories:
        for ctl in controllers:
            run = track(traj, ctl, nominal=nominal, **options)
            done += 1
            sensitivity = {}
            for m in ms:
                model = _mismatch(nominal, m)
                sensitivity[m] = (
                    run.rmse_m if model == nominal else track(traj, ctl, nominal=model, **options).rmse_m
                )
                done += 1
            rows.append(ComparisonRow(run.controller, run.preset, run, sensitivity))
            if progress is not None:
                progress(f"[{done}/{total}] {run.table()}")
    return ControllerComparison(tuple(rows), ms, nominal)
