"""A simulated identification run of the GPM2002, identified by both methods (issue 5, ``gpm identify``).

:func:`identify` drives the simulator (:func:`gpm.simulation.simulate`: the true mechanism of
Table 1, the true friction of Table 2 and k, encoder quantization) along the paper's circle or the
optimized excitation (:data:`identification.excitation.EXCITATION`) with a controller built by the
caller (identification never imports :mod:`controllers`), keeps what the real robot logs
(:class:`~identification.runlog.RunLog`), and identifies

- the paper's ten parameters of eq 26 (:func:`identification.paper_method.identify_paper`), and
- the base inertial parameters with friction (:func:`identification.full_method.identify_full`),

against the truth the plant used. Board units as in Table 2 (velocity in rad/s, :mod:`gpm.units`).

Data preparation of the log as for a measured one (:func:`identification.samples.from_log`):
zero-phase 4th-order Butterworth at :data:`CUTOFF` Hz, central differences, commands delayed half a
sample (zero-order hold) and filtered alike; the identification then leaves out samples with some
|dta_i| <= :data:`~identification.stacking.MEASURED_VELOCITY_THRESHOLD` (the default for measured
samples). ``exact=True`` uses the simulator's true states instead
(:func:`identification.samples.from_simulation`). The record is :mod:`identification.simulated_report`'s.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from types import MappingProxyType

from gpm import Controller, InputError, PlantParams, Robot, Trajectory, check_workspace, preset, simulate
from gpm.validation import instance
from identification import excitation as exc
from identification import inertial
from identification.full_method import identify_full
from identification.paper_method import identify_paper
from identification.runlog import RunLog
from identification.samples import DEFAULT_CUTOFF, from_log, from_simulation
from identification.simulated_report import IdentificationReport
from identification.stacking import MEASURED_VELOCITY_THRESHOLD

__all__ = ["CIRCLE", "CUTOFF", "MEASURED_VELOCITY_THRESHOLD", "IdentificationReport", "identify"]

CIRCLE = "circle-0.2"
"""The paper's identification trajectory (section 4: "a circle"), preset of :mod:`gpm.trajectories`."""

CUTOFF = DEFAULT_CUTOFF
"""Low-pass cut-off of the log's angles and commands [Hz]."""

ControllerFactory = Callable[[Trajectory, Robot], Controller]


def identify(
    robot: Robot | None,
    controller_factory: ControllerFactory,
    *,
    trajectory: Trajectory | None = None,
    excitation: bool = False,
    plant: PlantParams | None = None,
    exact: bool = False,
    seed: int = 0,
    progress: Callable[[str], object] | None = None,
    passive_friction: bool = False,
) -> IdentificationReport:
    """Simulate an identification run and identify with both methods (module docstring).

    Args:
        robot: The true mechanism, also the model of the identification (Table 1 known);
            None for the GPM2002.
        controller_factory: ``controller_factory(trajectory, robot) -> controller`` for
            :func:`gpm.simulation.simulate` (e.g. ``controllers.AugmentedPD``).
        trajectory: The end-effector reference; the paper's circle (:data:`CIRCLE`) by default.
        excitation: Use the optimized Fourier excitation (10 s, :func:`excitation.excitation_trajectory`)
            instead of the circle; not with ``trajectory``.
        plant: The true plant (Table 2 friction, k, 2**17-count encoders by default).
        exact: Identify from the simulator's true states (its dtheta, and ddtheta from
            :meth:`gpm.Robot.forward_dynamics` of the recorded state and torque) instead of the log.
        seed: Seed of the simulation's random elements.
        progress: Called with a short message before each stage.
        passive_friction: Also identify the elbows' friction by the full method
            (:func:`identification.full_method.identify_full`).

    Returns:
        The report.

    Raises:
        InputError: no controller factory, both ``trajectory`` and ``excitation``, bad trajectory.
        WorkspaceError: the trajectory leaves the workspace.
        IdentificationError: the data do not identify the parameters (named).
    """
    say = progress if progress is not None else (lambda message: None)
    robot = Robot() if robot is None else robot
    instance("robot", robot, Robot)
    if controller_factory is None or not callable(controller_factory):
        raise InputError(
            "controller_factory(trajectory, robot) -> controller is required (e.g. controllers.AugmentedPD); "
            f"got {controller_factory!r}",
            name="controller_factory",
            value=controller_factory,
        )
    if trajectory is not None and excitation:
        raise InputError("give either trajectory or excitation=True, not both", name="trajectory, excitation")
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
    samples = from_simulation(result, robot) if exact else from_log(log, robot, cutoff=CUTOFF)
    timing["prepare"] = time.perf_counter() - start

    say("identifying: paper's method")
    start = time.perf_counter()
    paper = identify_paper(robot, samples)  # velocity threshold by the kind of samples
    timing["paper"] = time.perf_counter() - start

    say("identifying: full method")
    start = time.perf_counter()
    base = inertial.base_parameters(robot)
    full = identify_full(robot, samples, base=base, passive_friction=passive_friction)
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
        truth_passive=(plant.passive_viscous, plant.passive_coulomb),
        conditions=MappingProxyType({k: MappingProxyType(v) for k, v in conditions.items()}),
        timing=MappingProxyType(timing),
    )
