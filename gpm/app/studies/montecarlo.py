"""Monte Carlo robustness: each controller closed loop on one trajectory, over N random samples.

Sample s (s = 0..N-1) draws, from its seed ``derive_seed(root, s)`` (:mod:`gpm.app.studies.task`)
split into three independent streams (``numpy.random.SeedSequence(seed).spawn(3)``):

1. the controllers' model error (:mod:`gpm.app.studies.model_error`: per-link masses, inertias, COM
   distances and per-joint friction, each factor 1 + sigma Z);
2. the failed motor and its failure time, when the study has a :class:`FailureLaw` (a motor given
   or drawn among the three, a time uniform on a window);
3. the seed of :func:`gpm.simulate`, whose encoder noise (white, ``encoder_noise`` rad rms before
   the 17-bit quantization, :class:`gpm.PlantParams`) it draws.

Every controller runs on every sample with the same draws (paired samples: the controllers differ by
their own doing, not by their luck), by :func:`gpm.app.experiments.track` on the true plant
(``gpm.Robot()``, Table 2 friction), with the sampled model as the controllers' model and the
study's torque limit as the plant's command limit (so also the strategies' limit). One run is one
task of :func:`gpm.app.studies.execution.run_study`: its row is the same whatever the number of
workers or the backend, since all its randomness comes from the sample's seed.

A run's row (:func:`run_sample`): RMSE (eq 34) and largest |p_hat - p| [mm], the peak motor torque
max_i max_t |tau_i| [N m], the integral of tau^T tau over the run [N^2 m^2 s], and whether it was
*infeasible*: the motors could not give what was asked at some control step, because the
distribution found no torque within the limits meeting FF (status ``infeasible``), or the two chains
left by a failed motor were singular (``singular``), or a command saturated at the DAC's limit, or
the simulation diverged (then the other figures are null). The statistics per controller are
:mod:`gpm.app.studies.montecarlo_result`'s.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from controllers import MotorFailure
from controllers.strategies import CLASSES
from gpm import (
    DAC_LIMIT,
    ENCODER_COUNTS,
    Board,
    InputError,
    PlantParams,
    Robot,
    SingularityError,
    check_workspace,
    parse_trajectory,
)
from gpm.app.controller_specs import controller_names, parse_controller
from gpm.app.experiments import track
from gpm.app.studies.execution import run_study
from gpm.app.studies.model_error import ModelError, sample_model
from gpm.app.studies.montecarlo_result import MonteCarloResult
from gpm.app.studies.progress import Progress, print_progress
from gpm.app.studies.task import Task, derive_seed
from gpm.validation import integer, positive

CONTROLLERS = ("pd", "apd", "apd-pinv", "apd-qp", "apd-preload", "apd-minmax")
"""The controllers of a study by default: the paper's PD and augmented PD (eq 32), and the augmented
PD with its exact feed-forward shared by each strategy (apd-paper equals apd)."""

FAILURE_CONTROLLERS = ("apd-qp", "apd-preload", "apd-minmax")
"""The default with a failed motor: the strategies that model one (pd, apd, pinv cannot)."""

ENCODER_NOISE = 2.0 * math.pi / ENCODER_COUNTS
"""Default encoder noise: one count of the 17-bit encoders rms [rad] (4.8e-5 rad)."""


@dataclass(frozen=True)
class FailureLaw:
    """Which motor fails in each sample, and when.

    Attributes:
        motor: The failed motor, 1-based (the paper's 1, 2, 3); None: drawn with equal
            probability among the three in each sample.
        start: Earliest failure time [s] (>= 0).
        end: Latest failure time [s] (None: the trajectory's end); the time is uniform on
            [start, end], fixed if they are equal.
    """

    motor: int | None = None
    start: float = 0.0
    end: float | None = None

    def __post_init__(self) -> None:
        if self.motor is not None:
            motor = integer("failed motor", self.motor, minimum=1)
            if motor > 3:
                raise InputError(
                    f"failed motor={motor} must be 1, 2 or 3 (or None: drawn per sample)",
                    name="motor",
                    value=motor,
                    expected="1, 2, 3 or None",
                )
        object.__setattr__(self, "start", positive("failure start", self.start, "s", allow_zero=True))
        if self.end is not None:
            end = positive("failure end", self.end, "s", allow_zero=True)
            if end < self.start:
                raise InputError(
                    f"failure window [{self.start:g}, {end:g}] s: the end must not precede the start",
                    name="end",
                    value=end,
                    expected=f">= {self.start:g} s",
                )
            object.__setattr__(self, "end", end)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: ``motor`` (1-based or null), ``start_s``, ``end_s`` (null: the trajectory's end)."""
        return {"motor": self.motor, "start_s": self.start, "end_s": self.end}


@dataclass(frozen=True)
class MonteCarloOptions:
    """What a Monte Carlo study draws and runs (module docstring).

    Attributes:
        samples: Number of samples N (each runs every controller).
        controllers: Controller names (:func:`gpm.app.controller_specs.controller_names`); None:
            :data:`CONTROLLERS`, or :data:`FAILURE_CONTROLLERS` with a failure.
        error: The controllers' model error (default: 5 % masses, inertias, COM, 10 % friction).
        encoder_noise: Encoder noise before quantization [rad rms] (default one count, 0: none).
        failure: A failed motor per sample (None: none).
        torque_limit: Motor torque limit [N m] of the plant and the strategies (None: the DAC's,
            22.1 N m).
    """

    samples: int = 100
    controllers: tuple[str, ...] | None = None
    error: ModelError = field(default_factory=ModelError)
    encoder_noise: float = ENCODER_NOISE
    failure: FailureLaw | None = None
    torque_limit: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "samples", integer("samples", self.samples, minimum=1))
        object.__setattr__(
            self, "encoder_noise", positive("encoder noise", self.encoder_noise, "rad", allow_zero=True)
        )
        if not isinstance(self.error, ModelError):
            raise InputError(
                f"error must be a gpm.app.studies.model_error.ModelError, got {self.error!r}",
                name="error",
                value=self.error,
            )
        if self.failure is not None and not isinstance(self.failure, FailureLaw):
            raise InputError(
                f"failure must be a FailureLaw or None, got {self.failure!r}",
                name="failure",
                value=self.failure,
            )
        if self.torque_limit is not None:
            top = float(Board().to_torque(DAC_LIMIT))
            limit = positive("torque limit", self.torque_limit, "N m")
            if limit > top:
                raise InputError(
                    f"torque limit={limit:g} N m must be in (0, {top:.4g}] N m (the 16-bit DAC's)",
                    name="torque_limit",
                    value=limit,
                    expected=f"(0, {top:.4g}] N m",
                )
            object.__setattr__(self, "torque_limit", limit)
        names = self.controllers
        if names is None:
            names = CONTROLLERS if self.failure is None else FAILURE_CONTROLLERS
        if isinstance(names, str) or not names:
            raise InputError(
                f"controllers must be a non-empty sequence of names, got {names!r}",
                name="controllers",
                value=names,
                expected=f"names of {list(controller_names())}",
            )
        names = tuple(names)
        if len(set(names)) != len(names):
            raise InputError(f"controllers must differ, got {list(names)}", name="controllers", value=names)
        for name in names:
            _, strategy = parse_controller(name)
            if self.failure is not None and (strategy is None or not CLASSES[strategy].honours_failure):
                raise InputError(
                    f"controller {name!r} does not model a failed motor; with a failure use "
                    f"{', '.join(FAILURE_CONTROLLERS)} (or ctc[-task]-<qp|preload|minmax>)",
                    name="controllers",
                    value=name,
                    expected="a controller whose strategy honours a failure",
                )
        object.__setattr__(self, "controllers", names)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: every field (``error`` and ``failure`` as dicts, limits in N m, noise in rad)."""
        return {
            "samples": self.samples,
            "controllers": list(self.controllers or ()),
            "error": self.error.as_dict(),
            "encoder_noise_rad": self.encoder_noise,
            "failure": None if self.failure is None else self.failure.as_dict(),
            "torque_limit_nm": self.torque_limit,
        }


def montecarlo_tasks(trajectory: str, options: MonteCarloOptions, seed: int = 0) -> list[Task]:
    """The study's tasks, sample-major (sample 0's controllers, then sample 1's, ...), so that more
    samples append tasks to a study and leave the others' keys, indices and seeds unchanged.

    Task ``s{sample:06d}:{controller}`` carries the sample's seed ``derive_seed(seed, sample)`` and
    the params its worker needs (trajectory text, controller, model error, noise, the failure
    window resolved to times, the torque limit).

    Raises:
        gpm.InputError: the trajectory is not a text or leaves the workspace, a bad seed.
        gpm.WorkspaceError: the trajectory leaves the regular workspace (time and point named).
    """
    if not isinstance(trajectory, str):
        raise InputError(
            f"a study's trajectory must be a text (its tasks carry it to the workers), got {trajectory!r}",
            name="trajectory",
            value=trajectory,
            expected="a preset, line:..., circle:... or a CSV file",
        )
    seed = integer("seed", seed, minimum=0)
    ref = parse_trajectory(trajectory)
    check_workspace(Robot(), ref)
    failure = None
    if options.failure is not None:
        f = options.failure
        end = ref.duration if f.end is None else f.end
        if end > ref.duration or f.start > end:
            raise InputError(
                f"failure window [{f.start:g}, {end:g}] s must lie within the trajectory's "
                f"[0, {ref.duration:g}] s",
                name="failure",
                value=(f.start, end),
                expected=f"within [0, {ref.duration:g}] s",
            )
        failure = {"motor": f.motor, "start": f.start, "end": end}
    common = {
        "trajectory": trajectory,
        "error": options.error.as_dict(),
        "encoder_noise": options.encoder_noise,
        "failure": failure,
        "torque_limit": options.torque_limit,
    }
    return [
        Task(f"s{s:06d}:{name}", {**common, "controller": name, "sample": s}, seed=derive_seed(seed, s))
        for s in range(options.samples)
        for name in options.controllers  # type: ignore[union-attr]
    ]


def run_sample(task: Task) -> dict[str, Any]:
    """The worker of a Monte Carlo study: one controller on one sample (module docstring).

    Returns:
        The run's row: ``controller``, ``sample``, ``rmse_mm``, ``max_error_mm``,
        ``peak_torque_nm``, ``tau_squared_n2m2s`` (null if diverged), ``infeasible``,
        ``infeasible_steps`` (steps with status infeasible or singular), ``saturated_steps``,
        ``diverged``, ``statuses`` (counts), ``failure`` ({"motor" (1-based), "time_s"} or null),
        ``min_distal_sine`` (after a failure, else null).
    """
    p = task.params
    model_seq, failure_seq, noise_seq = np.random.SeedSequence(task.seed).spawn(3)
    model = sample_model(ModelError(**p["error"]), np.random.default_rng(model_seq))
    failure = _draw_failure(p["failure"], np.random.default_rng(failure_seq))
    sim_seed = int(noise_seq.generate_state(1, np.uint64)[0]) >> 1
    plant = PlantParams(encoder_noise=p["encoder_noise"])
    if p["torque_limit"] is not None:
        plant = PlantParams(
            encoder_noise=p["encoder_noise"], command_limit=float(plant.board.to_command(p["torque_limit"]))
        )
    row: dict[str, Any] = {
        "controller": p["controller"],
        "sample": p["sample"],
        "failure": None if failure is None else {"motor": failure.motor + 1, "time_s": failure.time},
    }
    try:
        run = track(
            p["trajectory"], p["controller"], nominal=model, plant=plant, failure=failure, seed=sim_seed
        )
    except SingularityError:
        empty = dict.fromkeys(("rmse_mm", "max_error_mm", "peak_torque_nm", "tau_squared_n2m2s"))
        return {
            **row,
            **empty,
            "infeasible": True,
            "infeasible_steps": None,
            "saturated_steps": None,
            "diverged": True,
            "statuses": {},
            "min_distal_sine": None,
        }
    bad = run.statuses.get("infeasible", 0) + run.statuses.get("singular", 0)
    return {
        **row,
        "rmse_mm": run.rmse_mm,
        "max_error_mm": run.max_error_m * 1e3,
        "peak_torque_nm": max(run.peak_torque_nm),
        "tau_squared_n2m2s": run.tau_squared_integral,
        "infeasible": bool(bad > 0 or run.saturated > 0),
        "infeasible_steps": bad,
        "saturated_steps": run.saturated,
        "diverged": False,
        "statuses": dict(sorted(run.statuses.items())),
        "min_distal_sine": None if math.isnan(run.min_distal_sine) else run.min_distal_sine,
    }


def _draw_failure(law: dict[str, Any] | None, rng: np.random.Generator) -> MotorFailure | None:
    """The sample's failed motor (0-based) and time [s], from its failure stream: the motor first
    (drawn even when given, so that the time's draw does not depend on it), then the time."""
    if law is None:
        return None
    drawn = int(rng.integers(3))
    motor = drawn if law["motor"] is None else law["motor"] - 1
    time = float(rng.uniform(law["start"], law["end"])) if law["end"] > law["start"] else float(law["start"])
    return MotorFailure(motor, time)


def montecarlo(
    trajectory: str,
    options: MonteCarloOptions | None = None,
    *,
    seed: int = 0,
    out: str | None = None,
    workers: int | None = None,
    scheduler: Any = None,
    progress: Callable[[Progress], None] | None = print_progress,
) -> MonteCarloResult:
    """Run a Monte Carlo study of ``trajectory`` (module docstring) and summarise it per controller.

    Args:
        trajectory: A trajectory text (:func:`gpm.parse_trajectory`: a preset, ``line:...``,
            ``circle:...`` or a CSV file that every worker can read).
        options: What to draw and run (default :class:`MonteCarloOptions`).
        seed: Root seed of the study (int >= 0).
        out: The study's JSON Lines file (:mod:`gpm.app.studies.study_file`): every finished run is
            appended to it, and a study run again with the same file resumes where it stopped.
        workers, scheduler, progress: As in :func:`gpm.app.studies.execution.run_study` (default:
            one local worker process per CPU; a Dask scheduler address, cluster or Client).

    Returns:
        The per-run rows and the statistics per controller.

    Raises:
        gpm.InputError, gpm.WorkspaceError: bad options or trajectory, before any run.
        StudyError and its subclasses: the engine's (:func:`gpm.app.studies.execution.run_study`).
    """
    options = MonteCarloOptions() if options is None else options
    if not isinstance(options, MonteCarloOptions):
        raise InputError(f"options must be MonteCarloOptions, got {options!r}", name="options", value=options)
    tasks = montecarlo_tasks(trajectory, options, seed)
    rows = run_study(
        tasks, run_sample, seed=seed, out=out, workers=workers, scheduler=scheduler, progress=progress
    )
    return MonteCarloResult.of(trajectory, options, seed, rows)
