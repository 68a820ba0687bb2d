"""A simulated identification run of the GPM2002, identified by both methods (issue 5, ``gpm identify``).

:func:`identify` drives the simulator (:func:`gpm.simulation.simulate`: the true mechanism of
Table 1, the true friction of Table 2 and k, encoder quantization) along the paper's circle or the
optimized excitation (:data:`identification.excitation.EXCITATION`) with a controller built by the
caller (identification never imports :mod:`controllers`), keeps what the real robot logs
(:class:`~identification.runlog.RunLog`), and identifies

- the paper's ten parameters of eq 26 (:func:`identification.paper.identify_paper`), and
- the base inertial parameters with friction (:func:`identification.full.identify_full`),

against the truth the plant used. Board units as in Table 2 (velocity in rad/s, :mod:`gpm.board`).

Data preparation of a measured log (:func:`identification.samples.from_log`): zero-phase 4th-order
Butterworth at :data:`CUTOFF` Hz, central differences, commands delayed half a sample (zero-order
hold) and filtered alike. Samples with some |dta_i| <= :data:`MEASURED_VELOCITY_THRESHOLD` are left
out: the filter spreads each Coulomb step of eq 23 over about 1 / cut-off = 50 ms around a
velocity reversal, where the estimated sign(dta_i) and the filtered command disagree; at the joint
accelerations of these runs (about 2 rad/s^2) that window spans |dta_i| < 0.1 rad/s.
``exact=True`` uses the simulator's true states instead (:func:`identification.samples.from_simulation`).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np

from gpm.board import Friction
from gpm.errors import InputError
from gpm.plant import PlantParams
from gpm.robot import Robot
from gpm.simulation import Controller, simulate
from gpm.trajectories import Trajectory, check_workspace, preset
from identification import excitation as exc
from identification import inertial
from identification.full import FullResult, identify_full
from identification.paper import PaperResult, identify_paper
from identification.runlog import RunLog
from identification.samples import from_log, from_simulation
from identification.stacking import DEFAULT_VELOCITY_THRESHOLD

CIRCLE = "circle-0.2"
"""The paper's identification trajectory (section 4: "a circle"), preset of :mod:`gpm.trajectories`."""

CUTOFF = 20.0
"""Low-pass cut-off of the log's angles and commands [Hz]."""

MEASURED_VELOCITY_THRESHOLD = 0.1
"""Least |dta_i| of a sample used from a measured log [rad/s] (module docstring)."""

ControllerFactory = Callable[[Trajectory, Robot], Controller]


def _friction(fv: np.ndarray, up: np.ndarray, lo: np.ndarray) -> dict[str, list[float]]:
    """Eq 23's parameters in board units from fv and the rows d + fs, d - fs of Table 2."""
    fv, up, lo = (np.asarray(x, dtype=float) for x in (fv, up, lo))
    return {
        "fv": fv.tolist(),
        "fs": (0.5 * (up - lo)).tolist(),
        "d": (0.5 * (up + lo)).tolist(),
        "d_plus_fs": up.tolist(),
        "d_minus_fs": lo.tolist(),
    }


def _relative(est: dict[str, Any], truth: dict[str, Any]) -> dict[str, Any]:
    """(estimate - truth) / |truth| for each entry of a parameter dictionary."""
    out: dict[str, Any] = {}
    for key, t in truth.items():
        e, tt = np.asarray(est[key], dtype=float), np.asarray(t, dtype=float)
        r = (e - tt) / np.abs(tt)
        out[key] = float(r) if r.ndim == 0 else r.tolist()
    return out


@dataclass(frozen=True, eq=False)
class IdentificationReport:
    """One simulated identification run and both identifications.

    Attributes:
        trajectory: Name of the reference ("circle-0.2", "excitation" or "custom").
        exact: Whether the true states were used (no quantization, no differentiation).
        duration: Simulated time [s].
        log_samples: Samples in the log.
        tracking_rmse: End-effector tracking error of the run, eq 34 [m].
        paper: The paper's method (eq 26).
        full: The full method (base parameters and friction).
        truth_k: The plant's k [counts/(N m)].
        truth_friction: The plant's friction (board units).
        truth_base: The true base parameters pi_base [SI] (from the simulated robot).
        conditions: Condition numbers {"circle": {"paper", "full"}, "excitation": {...}} of the
            two reference paths (analytic states, one lap / period), besides those of this run.
        timing: Wall times [s]: "simulate", "prepare" (log to samples), "paper", "full", "identify".
    """

    trajectory: str
    exact: bool
    duration: float
    log_samples: int
    tracking_rmse: float
    paper: PaperResult
    full: FullResult
    truth_k: float
    truth_friction: Friction
    truth_base: np.ndarray
    conditions: Mapping[str, Mapping[str, float]] = field(default_factory=dict)
    timing: Mapping[str, float] = field(default_factory=dict)

    def _truth(self) -> dict[str, Any]:
        f = self.truth_friction
        up = np.asarray(f.d) + np.asarray(f.fs)
        lo = np.asarray(f.d) - np.asarray(f.fs)
        return {"k": self.truth_k, **_friction(np.asarray(f.fv), up, lo)}

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready record (floats, lists, strings): identified against true values, board units."""
        p, fr = self.paper, self.full
        truth = self._truth()
        paper = {"k": p.k, **_friction(p.fv, p.d_plus_fs, p.d_minus_fs)}
        full = {"k": fr.k, **_friction(fr.fv, fr.d_plus_fs, fr.d_minus_fs)}
        r = len(fr.base)
        base = [
            {
                "name": name,
                "value": float(fr.pi_base[j]),
                "truth": float(self.truth_base[j]),
                "std": float(fr.std[j] / fr.k),
                "k_value": float(fr.x[j]),
                "k_truth": float(self.truth_k * self.truth_base[j]),
            }
            for j, name in enumerate(fr.base.combinations()[:r])
        ]
        return {
            "run": {
                "trajectory": self.trajectory,
                "exact": self.exact,
                "duration_s": self.duration,
                "log_samples": self.log_samples,
                "tracking_rmse_mm": 1e3 * self.tracking_rmse,
            },
            "units": "board units as in Table 2: k [counts/(N m)], fv [counts/(rad/s)], fs, d [counts]; "
            "base parameters [kg, kg m, kg m^2]",
            "paper_method": {
                **paper,
                "std": {
                    "k": float(p.std[0]),
                    "fv": p.std[1:4].tolist(),
                    "fs": p.fs_std.tolist(),
                    "d": p.d_std.tolist(),
                },
                "condition_number": p.cond,
                "residual_sigma": p.sigma,
                "samples_used": p.n_samples,
            },
            "full_method": {
                **full,
                "k_std": fr.k_std,
                "base_parameters": base,
                "base_tolerance": fr.base.tol,
                "condition_number": fr.cond,
                "residual_sigma": fr.sigma,
                "samples_used": fr.n_samples,
            },
            "truth": truth,
            "relative_error": {
                "paper_method": _relative(paper, {k: truth[k] for k in ("k", "fv", "fs", "d")}),
                "full_method": _relative(full, {k: truth[k] for k in ("k", "fv", "fs", "d")}),
            },
            "condition_numbers": {
                "run": {"paper": p.cond, "full": fr.cond},
                **{name: dict(c) for name, c in self.conditions.items()},
            },
            "timing_s": dict(self.timing),
        }

    def table(self) -> str:
        """Identified against true values in the layout of Table 2, then the full method."""
        d = self.as_dict()
        p, t = d["paper_method"], d["truth"]
        run = d["run"]
        source = "true states" if self.exact else "quantized encoders, filtered"
        lines = [
            f"Identification run: {run['trajectory']}, {run['duration_s']:.3g} s, {run['log_samples']} "
            f"samples, {source}; tracking RMSE {run['tracking_rmse_mm']:.3g} mm",
            "",
            "Paper's method (eqs 21-28), board units (velocity in rad/s): identified / true",
            f"{'':<12}" + "".join(f"{'active joint ' + str(j):>24}" for j in (1, 2, 3)),
        ]
        for label, key in (("fv", "fv"), ("d + fs", "d_plus_fs"), ("d - fs", "d_minus_fs"),
                           ("fs", "fs"), ("d", "d")):  # fmt: skip
            cells = "".join(f"{e:>12.1f} /{v:>9.1f}  " for e, v in zip(p[key], t[key], strict=True))
            lines.append(f"{label:<12}{cells}")
        lines.append(f"{'k (shared)':<12}{p['k']:>12.1f} /{t['k']:>9.1f}")
        lines.append(
            f"condition number {p['condition_number']:.4g}; {p['samples_used']} samples; "
            f"residual sigma {p['residual_sigma']:.4g} counts"
        )
        f = d["full_method"]
        width = max(len(b["name"]) for b in f["base_parameters"])
        lines += ["", "Full method (Pinocchio regressor through the loop closure): base parameters [SI]",
                  f"{'combination':<{width}}  {'identified':>12}  {'true':>12}  {'std':>9}"]  # fmt: skip
        for b in f["base_parameters"]:
            lines.append(f"{b['name']:<{width}}  {b['value']:>12.6g}  {b['truth']:>12.6g}  {b['std']:>9.2g}")
        lines.append(
            f"k {f['k']:.1f} (true {t['k']:.1f}); fv {np.round(f['fv'], 1).tolist()}; "
            f"fs {np.round(f['fs'], 1).tolist()}; d {np.round(f['d'], 1).tolist()}"
        )
        lines.append(
            f"condition number {f['condition_number']:.4g}; {f['samples_used']} samples; "
            f"residual sigma {f['residual_sigma']:.4g} counts"
        )
        cond = d["condition_numbers"]
        lines.append("")
        lines.append(
            "condition numbers (paper / full): "
            + "; ".join(f"{name} {c['paper']:.3g} / {c['full']:.3g}" for name, c in cond.items())
        )
        lines.append("timing [s]: " + ", ".join(f"{k} {v:.3g}" for k, v in d["timing_s"].items()))
        return "\n".join(lines)


def identify(
    robot: Robot | None = None,
    controller_factory: ControllerFactory | None = None,
    *,
    trajectory: Trajectory | None = None,
    excitation: bool = False,
    plant: PlantParams | None = None,
    exact: bool = False,
    seed: int = 0,
    progress: Callable[[str], object] | None = None,
) -> IdentificationReport:
    """Simulate an identification run and identify with both methods (module docstring).

    Args:
        robot: The true mechanism, also the model of the identification (Table 1 known);
            the GPM2002 by default.
        controller_factory: ``controller_factory(trajectory, robot) -> controller`` for
            :func:`gpm.simulation.simulate` (e.g. ``controllers.AugmentedPD``). Required.
        trajectory: The end-effector reference; the paper's circle (:data:`CIRCLE`) by default.
        excitation: Use the optimized Fourier excitation (10 s, :func:`excitation.excitation_trajectory`)
            instead of the circle; not with ``trajectory``.
        plant: The true plant (Table 2 friction, k, 2**17-count encoders by default).
        exact: Identify from the simulator's true states (its dtheta, and ddtheta from
            :meth:`gpm.Robot.forward_dynamics` of the recorded state and torque) instead of the log.
        seed: Seed of the simulation's random elements.
        progress: Called with a short message before each stage.

    Returns:
        The report.

    Raises:
        InputError: no controller factory, both ``trajectory`` and ``excitation``, bad trajectory.
        WorkspaceError: the trajectory leaves the workspace.
        IdentificationError: the data do not identify the parameters (named).
    """
    say = progress if progress is not None else (lambda message: None)
    robot = Robot() if robot is None else robot
    if not isinstance(robot, Robot):
        raise InputError(f"robot must be a gpm.Robot, got {type(robot).__name__}")
    if controller_factory is None or not callable(controller_factory):
        raise InputError(
            "controller_factory(trajectory, robot) -> controller is required (e.g. controllers.AugmentedPD); "
            f"got {controller_factory!r}"
        )
    if trajectory is not None and excitation:
        raise InputError("give either trajectory or excitation=True, not both")
    name = "custom" if trajectory is not None else ("excitation" if excitation else CIRCLE)
    if trajectory is None:
        trajectory = exc.excitation_trajectory() if excitation else preset(CIRCLE)
    check_workspace(robot, trajectory)
    plant = PlantParams() if plant is None else plant
    timing: dict[str, float] = {}

    say(f"simulating {trajectory.duration:.3g} s along {name}")
    start = time.perf_counter()
    controller = controller_factory(trajectory, robot)
    result = simulate(robot, controller, trajectory.duration, p0=trajectory.p[0], plant=plant, seed=seed)
    timing["simulate"] = time.perf_counter() - start

    say("preparing samples")
    start = time.perf_counter()
    log = RunLog.from_simulation(result)
    if exact:
        samples, threshold = from_simulation(result, robot), DEFAULT_VELOCITY_THRESHOLD
    else:
        samples, threshold = from_log(log, robot, cutoff=CUTOFF), MEASURED_VELOCITY_THRESHOLD
    timing["prepare"] = time.perf_counter() - start

    say("identifying: paper's method")
    start = time.perf_counter()
    paper = identify_paper(robot, samples, velocity_threshold=threshold)
    timing["paper"] = time.perf_counter() - start

    say("identifying: full method")
    start = time.perf_counter()
    base = inertial.base_parameters(robot)
    full = identify_full(robot, samples, base=base, velocity_threshold=threshold)
    timing["full"] = time.perf_counter() - start
    timing["identify"] = timing["prepare"] + timing["paper"] + timing["full"]

    say("condition numbers of the circle and of the excitation")
    conditions = {
        "circle": exc.condition_numbers(robot, preset(CIRCLE)),
        "excitation": exc.condition_numbers(robot, exc.EXCITATION.trajectory(2.5)),
    }
    return IdentificationReport(
        trajectory=name,
        exact=bool(exact),
        duration=result.duration,
        log_samples=len(log),
        tracking_rmse=result.rmse(trajectory),
        paper=paper,
        full=full,
        truth_k=plant.board.k,
        truth_friction=plant.friction,
        truth_base=base.of(inertial.standard_parameters(robot)),
        conditions=MappingProxyType({k: MappingProxyType(v) for k, v in conditions.items()}),
        timing=MappingProxyType(timing),
    )
