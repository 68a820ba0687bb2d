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
from typing import Any

import numpy as np

from controllers import MotorFailure
from gpm import InputError, PlantParams, Robot, SingularityError, check_workspace, parse_trajectory
from gpm.app.experiments import track
from gpm.app.studies.execution import run_study
from gpm.app.studies.model_error import ModelError, sample_model
from gpm.app.studies.montecarlo_options import (
    CONTROLLERS,
    ENCODER_NOISE,
    FAILURE_CONTROLLERS,
    FailureLaw,
    MonteCarloOptions,
)
from gpm.app.studies.montecarlo_result import MonteCarloResult
from gpm.app.studies.progress import Progress, print_progress
from gpm.app.studies.task import Task, derive_seed
from gpm.validation import integer

__all__ = [  # the study's face: its function, worker, tasks, and what it draws and runs
    "CONTROLLERS",
    "ENCODER_NOISE",
    "FAILURE_CONTROLLERS",
    "FailureLaw",
    "MonteCarloOptions",
    "MonteCarloResult",
    "montecarlo",
    "montecarlo_tasks",
    "run_sample",
]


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
