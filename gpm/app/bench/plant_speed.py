"""The plant's real-time factor under each friction law (issue 13), for ``gpm bench``.

The exact dry friction (``PlantParams(friction_law="exact")``, the default) beside the regularized
law it replaced, on the same run: :func:`gpm.simulate` of a preset under ``apd-qp``
(:class:`controllers.AugmentedPD` with the QP distribution, the set-up of the suite's simulation
item), plant step 0.5 ms, control period 2 ms; then the plant alone, the run's commands replayed
(the cost of the controller removed). The laws take turns repetition by repetition, so that both
see the same load of a shared machine; the figures are medians over the repetitions, after one
warm-up run of each. A real-time factor is simulated time / wall time.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import NamedTuple

import numpy as np

import gpm
from controllers import AugmentedPD, make_distribution
from gpm.plant import FRICTION_LAWS


class PlantSpeed(NamedTuple):
    """Real-time factors of one friction law.

    Attributes:
        law: The ``friction_law``.
        closed_loop: Median real-time factor of the closed loop under apd-qp.
        closed_loop_range: (least, largest) over the repetitions.
        plant_alone: Median real-time factor with the commands replayed.
        plant_alone_range: (least, largest) over the repetitions.
        repeats: Timed repetitions.
    """

    law: str
    closed_loop: float
    closed_loop_range: tuple[float, float]
    plant_alone: float
    plant_alone_range: tuple[float, float]
    repeats: int


class _Replay:
    """Open loop: a run's commands [counts], period by period."""

    def __init__(self, command: np.ndarray, period: float) -> None:
        self.command = [tuple(u) for u in np.asarray(command).tolist()]
        self.period = period

    def __call__(self, t: float, theta_a: np.ndarray) -> tuple[float, float, float]:
        return self.command[min(round(t / self.period), len(self.command) - 1)]


def _walls(robot: gpm.Robot, traj: gpm.Trajectory, law: str) -> tuple[float, float]:
    """Wall times [s] of the closed loop under apd-qp and of the plant alone, one law."""
    plant = gpm.PlantParams(dt=0.5e-3, friction_law=law)
    qp = make_distribution("qp", robot, plant.board, limit=plant.torque_limit)
    ctl = AugmentedPD(traj, robot, plant.board, distribution=qp)
    t0 = time.perf_counter()
    run = gpm.simulate(robot, ctl, traj.duration, p0=traj.p[0], plant=plant)
    closed = time.perf_counter() - t0
    replay = _Replay(run.command, plant.period)
    t0 = time.perf_counter()
    gpm.simulate(robot, replay, traj.duration, p0=traj.p[0], plant=plant)
    return closed, time.perf_counter() - t0


def plant_speeds(
    trajectory: str = "circle-0.2",
    repeats: int = 5,
    robot: gpm.Robot | None = None,
    progress: Callable[[str], object] | None = None,
) -> tuple[PlantSpeed, ...]:
    """The real-time factors of every friction law (module docstring), the default law first.

    Args:
        trajectory: A preset of :data:`gpm.PRESETS`.
        repeats: Timed repetitions of each law (after one warm-up run each), >= 1.
        robot: The mechanism (default the GPM2002).
        progress: Called with a short message before each repetition.
    """
    robot = gpm.Robot() if robot is None else robot
    traj = gpm.preset(trajectory)
    closed: dict[str, list[float]] = {law: [] for law in FRICTION_LAWS}
    alone: dict[str, list[float]] = {law: [] for law in FRICTION_LAWS}
    for law in FRICTION_LAWS:
        _walls(robot, traj, law)  # warm-up
    for k in range(max(1, int(repeats))):
        if progress is not None:
            progress(f"plant speed along {trajectory}: repetition {k + 1} of {repeats}")
        for law in FRICTION_LAWS:
            c, a = _walls(robot, traj, law)
            closed[law].append(traj.duration / c)
            alone[law].append(traj.duration / a)
    return tuple(
        PlantSpeed(
            law,
            float(np.median(closed[law])),
            (min(closed[law]), max(closed[law])),
            float(np.median(alone[law])),
            (min(alone[law]), max(alone[law])),
            len(closed[law]),
        )
        for law in FRICTION_LAWS
    )


def table(speeds: tuple[PlantSpeed, ...], trajectory: str = "circle-0.2") -> str:
    """The real-time factors as text, one row per law, with the ratio to the first (the default)."""
    first = speeds[0]
    lines = [
        f"plant speed along {trajectory} (x real time, median of {first.repeats}, range), "
        f"plant 0.5 ms, control 2 ms",
        f"{'friction law':<14}{'closed loop (apd-qp)':>26}{'plant alone':>24}{'ratio':>8}",
    ]
    for s in speeds:
        lines.append(
            f"{s.law:<14}{s.closed_loop:>9.1f} ({s.closed_loop_range[0]:.1f}-{s.closed_loop_range[1]:.1f})"
            f"{'':>6}{s.plant_alone:>9.1f} ({s.plant_alone_range[0]:.1f}-{s.plant_alone_range[1]:.1f})"
            f"{'':>4}{s.closed_loop / first.closed_loop:>6.2f}"
        )
    return "\n".join(lines)
