"""The paper's experiments (section 5.3) on the simulated GPM2002: the entry functions of the CLI.

- :func:`track`: one trajectory under one controller ("pd", "apd", "apd-qp", or "apd-<strategy>"
  for any strategy of :data:`controllers.distribution.STRATEGIES`; the computed-torque "ctc",
  "ctc-task" and their "-<strategy>" forms; a user's ControllerSpec:
  :mod:`gpm.app.controller_specs`), scored by eq 34;
- :func:`reproduce_tracking`: the four experiments of Tables 3-4 with pd, apd and apd-qp, and
  :func:`tracking_table` to print them beside the paper's :data:`PAPER_RMSE_MM`;
- :func:`distribute`: the distribution comparison of :func:`controllers.compare_distributions` on
  a named trajectory with the nominal model;
- :func:`motor_failures`: ``apd-qp`` with each motor failing in turn;
- the figures of :mod:`gpm.app.figures` and :func:`gpm.app.reproduction.reproduce`, all of it as
  ``gpm reproduce`` runs it.

Truth and nominal model. The plant is ``truth`` (default ``gpm.Robot()``: geometry and Table 1)
with ``gpm.PlantParams`` (default: Table 2 friction, 16-bit commands, 17-bit encoders). The
controllers never see it: they use the nominal model :data:`NOMINAL`, which differs from the
truth in a documented way, as a real controller's model differs from its robot.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from typing import Any, Protocol

import numpy as np

from controllers import (
    CTC_GAINS,
    NOMINAL,
    PAPER_GAINS,
    STRATEGIES,
    Comparison,
    CTCGains,
    MotorFailure,
    NominalModel,
    PDGains,
    compare_distributions,
)
from gpm import PRESETS, Friction, InputError, PlantParams, Robot, Trajectory, simulate
from gpm.app.controller_specs import ControllerSpec, make_controller
from gpm.app.tracking_run import TrackingRun
from gpm.devices import at_limit
from gpm.trajectory_specs import SPEC_HELP, parse_trajectory

EXPERIMENTS = ("line-0.2", "line-0.5", "circle-0.2", "circle-0.5")
"""The four experiments of section 5.3 (:data:`gpm.trajectories.PRESETS`)."""

CONTROLLERS = ("pd", "apd", "apd-qp")
"""The controllers of ``gpm reproduce``: PD (eqs 29-30), augmented PD (eqs 31-33), and augmented
PD with the minimum-torque QP feed-forward."""

PAPER_RMSE_MM: dict[tuple[str, float], dict[str, float]] = {
    ("line", 0.2): {"pd": 0.7140, "apd": 0.1111},  # Table 3, row 0.2 m/s
    ("line", 0.5): {"pd": 1.1011, "apd": 0.2560},  # Table 3, row 0.5 m/s
    ("circle", 0.2): {"pd": 0.7210, "apd": 0.1029},  # Table 4, row 0.2 m/s
    ("circle", 0.5): {"pd": 1.2189, "apd": 0.4525},  # Table 4, row 0.5 m/s
}
"""RMSE (eq 34) [mm] on the real robot: Table 3 (line) and Table 4 (circle), PD and augmented PD."""

Progress = Callable[[str], None]


class ControllersModel(Protocol):
    """What :func:`track` asks of the controllers' model: :class:`controllers.NominalModel`'s
    interface (also :class:`gpm.app.studies.model_error.SampledModel`'s, per-link factors)."""

    def robot(self, truth: Robot) -> Robot:
        """The nominal mechanism of the true one."""
        ...

    def friction_of(self, true: Friction) -> Friction:
        """The nominal friction (board units) of the true one."""
        ...

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready description."""
        ...


def describe(trajectory: str | Trajectory) -> tuple[str, Trajectory, str, float | None]:
    """(name, trajectory, shape, speed [m/s]) of a trajectory text (:func:`gpm.parse_trajectory`:
    a preset, ``line:...``, ``circle:...`` or a CSV file) or a :class:`gpm.Trajectory` ("custom").

    The shape is "line", "circle" or "custom"; the speed is the preset's, or the largest of the
    reference (None for a custom trajectory).
    """
    if isinstance(trajectory, str):
        ref = parse_trajectory(trajectory)
        if trajectory in PRESETS:
            shape, _, speed = trajectory.partition("-")
            return trajectory, ref, shape, float(speed)
        kind = trajectory.partition(":")[0]
        shape = kind if kind in ("line", "circle") else "custom"
        return trajectory, ref, shape, float(np.round(ref.speed.max(), 9)) if shape != "custom" else None
    if isinstance(trajectory, Trajectory):
        return "custom", trajectory, "custom", None
    raise InputError(
        f"trajectory must be a text ({SPEC_HELP}) or a gpm.Trajectory, got {trajectory!r}",
        name="trajectory",
        value=trajectory,
    )


def track(
    trajectory: str | Trajectory,
    controller: str | ControllerSpec,
    *,
    truth: Robot | None = None,
    nominal: NominalModel | ControllersModel = NOMINAL,
    plant: PlantParams | None = None,
    gains: PDGains = PAPER_GAINS,
    failure: MotorFailure | None = None,
    lead: float = 0.0,
    seed: int = 0,
    ctc_gains: CTCGains = CTC_GAINS,
) -> TrackingRun:
    """Simulate ``trajectory`` under ``controller`` (module docstring) and score it by eq 34.

    The plant starts on the reference (true IK of its first point, at its first velocity).

    Args:
        trajectory: A preset name of :data:`EXPERIMENTS` or a ``gpm.Trajectory``.
        controller: "pd", "apd" (eq 32), "apd-qp", "apd-<strategy>", "ctc", "ctc-task",
            "ctc[-task]-<strategy>" (:mod:`gpm.app.controller_specs`), or a user's
            :class:`gpm.app.controller_specs.ControllerSpec`.
        truth: The true mechanism (default ``gpm.Robot()``).
        nominal: The controllers' model relative to the truth (default :data:`NOMINAL`; any
            :class:`ControllersModel`).
        plant: True plant parameters (default ``gpm.PlantParams()``); its board is the controllers'.
        gains: PD gains (board units; default the paper's).
        failure: A motor failing (needs a strategy that honours it: qp, preload, minmax).
        lead: Feed-forward lead [s] of :class:`AugmentedPD` (0: the paper's eq 31).
        seed: Simulation seed.
        ctc_gains: Gains of the computed-torque controllers (SI; default :data:`CTC_GAINS`).

    Raises:
        InputError: unknown trajectory or controller, or a failure with pd / apd.
    """
    name, ref, shape, speed = describe(trajectory)
    truth = Robot() if truth is None else truth
    plant = PlantParams() if plant is None else plant
    robot = nominal.robot(truth)
    friction = nominal.friction_of(plant.friction)
    ctl, label = make_controller(
        controller, ref, robot, plant, friction, gains=gains, ctc_gains=ctc_gains, failure=failure, lead=lead
    )
    theta0 = truth.inverse_kinematics(ref.p[0])
    dtheta0 = truth.velocity_map(theta0) @ ref.dp[0]
    t0 = time.perf_counter()
    res = simulate(truth, ctl, ref.duration, theta0=theta0, dtheta0=dtheta0, plant=plant, seed=seed)
    wall = time.perf_counter() - t0
    err = res.tracking_error(ref)[res.t <= ref.duration + 1e-9]
    tau = res.tau[:-1]  # the last command is never applied
    saturated = int(np.count_nonzero(np.any(at_limit(res.command, plant.command_limit), axis=1)))
    sine = math.nan
    if failure is not None:
        after = ctl.reference.theta[: ctl.reference.last][ctl.reference.t >= failure.time]
        i, k = (j for j in range(3) if j != failure.motor)
        sine = float(np.min(np.abs(np.sin(after[:, 3 + k] - after[:, 3 + i])))) if len(after) else math.nan
    return TrackingRun(
        trajectory=shape,
        speed=speed,
        preset=name,
        controller=label,
        rmse_m=res.rmse(ref),
        max_error_m=float(np.max(np.hypot(err[:, 0], err[:, 1]))),
        peak_torque_nm=tuple(float(x) for x in np.abs(tau).max(axis=0)),
        rms_torque_nm=tuple(float(x) for x in np.sqrt(np.mean(tau**2, axis=0))),
        saturated=saturated,
        statuses=dict(getattr(ctl, "statuses", {})),
        wall_time_s=wall,
        nominal=nominal,
        failure=failure,
        min_distal_sine=sine,
        result=res,
        reference=ref,
    )


def reproduce_tracking(
    progress: Progress | None = None,
    *,
    experiments: Sequence[str | Trajectory] = EXPERIMENTS,
    controllers: Sequence[str] = CONTROLLERS,
    **options: Any,
) -> list[TrackingRun]:
    """The paper's tracking experiments: every trajectory under every controller.

    Args:
        progress: Called with one line of text after each run (e.g. print to stderr).
        experiments: Trajectories (preset names or Trajectory objects).
        controllers: Controller names (see :func:`track`).
        **options: Passed to :func:`track` (truth, nominal, plant, gains, lead, seed).

    Returns:
        The runs, trajectory-major (all controllers of the first trajectory first).
    """
    runs: list[TrackingRun] = []
    total = len(experiments) * len(controllers)
    for traj in experiments:
        for ctl in controllers:
            run = track(traj, ctl, **options)
            runs.append(run)
            if progress is not None:
                progress(f"[{len(runs)}/{total}] {run.table()}")
    return runs


def tracking_table(runs: Sequence[TrackingRun]) -> str:
    """RMSE (eq 34) [mm] per experiment and controller, beside the paper's Tables 3-4."""
    ctls = list(dict.fromkeys(r.controller for r in runs))
    rows: dict[str, dict[str, float]] = {}
    for r in runs:
        rows.setdefault(r.preset, {})[r.controller] = r.rmse_mm
    head = f"{'experiment':<12}" + "".join(f"{c:>10}" for c in ctls)
    head += f"{'paper PD':>10}{'paper APD':>10}  table"
    lines = ["RMSE [mm] (eq 34), simulation beside the real robot (Tables 3-4)", head]
    kinds = {r.preset: (r.trajectory, r.speed) for r in runs}
    for name, vals in rows.items():
        paper = PAPER_RMSE_MM.get(kinds[name], {})
        ref = {"line": "Table 3", "circle": "Table 4"}.get(kinds[name][0], "-") if paper else "-"
        cells = "".join(f"{vals[c]:10.4f}" if c in vals else f"{'-':>10}" for c in ctls)
        pp = "".join(f"{paper[c]:10.4f}" if c in paper else f"{'-':>10}" for c in ("pd", "apd"))
        lines.append(f"{name:<12}{cells}{pp}  {ref}")
    return "\n".join(lines)


def distribute(
    trajectory: str | Trajectory = "circle-0.2",
    strategies: Sequence[str] | None = None,
    *,
    closed_loop: bool = False,
    truth: Robot | None = None,
    nominal: NominalModel = NOMINAL,
    plant: PlantParams | None = None,
    failure: MotorFailure | None = None,
    options: dict[str, dict[str, Any]] | None = None,
    gains: PDGains = PAPER_GAINS,
    seed: int = 0,
) -> Comparison:
    """Compare distribution strategies along a trajectory with the nominal model.

    Open loop: the strategies share the nominal feed-forward FF of the desired motion; closed
    loop (``closed_loop=True``): also the augmented PD with each strategy on the true plant
    (RMSE of eq 34 in the stats). The motor limit is the plant's (32767 counts / k).

    Args:
        trajectory: A preset name of :data:`EXPERIMENTS` or a ``gpm.Trajectory``.
        strategies: Names of :data:`STRATEGIES`; default all, or those that honour a failure.
        closed_loop: Also simulate each strategy in closed loop.
        truth, nominal, plant, gains, seed: As in :func:`track`.
        failure: A failed motor, given to every strategy (qp, preload and minmax honour one).
        options: Extra constructor options per strategy, e.g. {"preload": {"margin": 1.0}}.

    Returns:
        :class:`controllers.Comparison` (``.as_dict()``, ``.table()``).
    """
    name, ref, _, _ = describe(trajectory)
    truth = Robot() if truth is None else truth
    plant = PlantParams() if plant is None else plant
    if strategies is None:
        strategies = STRATEGIES if failure is None else ("qp", "preload", "minmax")
    opts: dict[str, dict[str, Any]] = {s: dict((options or {}).get(s, {})) for s in strategies}
    if failure is not None:
        for s in strategies:
            opts[s]["failure"] = failure
    return compare_distributions(
        nominal.robot(truth),
        ref,
        list(strategies),
        board=plant.board,
        friction=nominal.friction_of(plant.friction),
        limit=plant.torque_limit,
        options=opts,
        simulate=closed_loop,
        plant=plant,
        plant_robot=truth,
        gains=gains,
        seed=seed,
        trajectory_name=name,
    )


def motor_failures(
    trajectory: str | Trajectory = "circle-0.2",
    controller: str = "apd-qp",
    at: float | None = None,
    progress: Progress | None = None,
    **options: Any,
) -> list[TrackingRun]:
    """``controller`` with each motor failing in turn at time ``at`` [s] (default mid-trajectory).

    Each run's ``min_distal_sine`` says how close the two remaining chains come to their direct
    singularity after the failure, its ``statuses`` how often the distribution found it
    "singular" (|n_j| < :data:`controllers.distribution.SINGULAR_TOL`, where the two motors may
    need over 100 times the three motors' torque) or "infeasible" (the two-chain torque exceeds
    the limits). On circle-0.2 with motor 3 failing at mid-path (apd-qp, default plant): 74
    samples singular, 229 infeasible, RMSE 91 mm; motors 1 and 2: all optimal, RMSE ~0.11 mm.
    ``options`` go to :func:`track`.
    """
    _, ref, _, _ = describe(trajectory)
    when = 0.5 * ref.duration if at is None else float(at)
    runs = []
    for j in range(3):
        runs.append(track(trajectory, controller, failure=MotorFailure(j, when), **options))
        if progress is not None:
            progress(f"[{j + 1}/3] {runs[-1].table()}")
    return runs
