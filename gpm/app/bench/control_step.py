"""The control step's time per call, p50 / p99 / max, for every strategy and status (``gpm bench``).

A case is a trajectory, a strategy and its bounds (limits that bind, a failed motor, a rate
limit), chosen so that every status occurs: optimal, infeasible, relaxed, singular, partial. Its
closed loop is simulated once (true plant, nominal controller) to record what the encoders read;
then the controller is reset and replayed on those readings, each call timed on its own
(``time.perf_counter_ns``), for a few passes after a warm-up pass. p50 and p99 are taken over all
the calls of all passes; the max is the worst sample, each sample's cost being the least of its
passes (what the computation costs there: a shared machine's preemptions land on one pass, not on
all), and the largest single call of any pass is reported beside it. The budget (issue 10): p50 at
most 25 us, p99 at most 100 us (5 % of the 2 ms period), max at most 1 ms.
"""

from __future__ import annotations

import gc
import time
from collections.abc import Callable
from typing import NamedTuple

import numpy as np

import gpm
from controllers import AugmentedPD, MotorFailure, make_distribution

P50_US, P99_US, MAX_US = 25.0, 100.0, 1000.0
"""The step budget [us]: median, 99th percentile, largest."""


class StepCase(NamedTuple):
    """One benchmark case: a trajectory, a strategy and its options."""

    name: str
    trajectory: str
    strategy: str | None
    options: dict


CASES = (
    StepCase("apd (eq 32), circle-0.2", "circle-0.2", None, {}),
    StepCase("pinv, circle-0.2", "circle-0.2", "pinv", {}),
    StepCase("qp, circle-0.2, no bound binds", "circle-0.2", "qp", {}),
    StepCase("qp, circle-0.5, limit 4.0 N m", "circle-0.5", "qp", {"limit": 4.0}),
    StepCase("qp, circle-0.5, limit 3.0 N m", "circle-0.5", "qp", {"limit": 3.0}),
    StepCase("minmax, circle-0.5, limit 3.5 N m", "circle-0.5", "minmax", {"limit": 3.5}),
    StepCase("preload, circle-0.5, limit 4.0 N m", "circle-0.5", "preload", {"limit": 4.0}),
    StepCase("qp, circle-0.2, motor 3 fails at 3.4 s", "circle-0.2", "qp", {"failure": MotorFailure(2, 3.4)}),
    StepCase(
        "qp, circle-0.5, limit 3.3, rate 150 N m/s", "circle-0.5", "qp", {"limit": 3.3, "rate_limit": 150.0}
    ),
    StepCase(
        "preload, circle-0.5, limit 4.0, rate 150",
        "circle-0.5",
        "preload",
        {"limit": 4.0, "rate_limit": 150.0},
    ),
)
"""The cases of issue 10's table, and one per strategy and status besides (default settings)."""

SOLVER_CASES = (
    StepCase(
        "qp proxsuite, circle-0.5, limit 3.0", "circle-0.5", "qp", {"limit": 3.0, "solver": "proxsuite"}
    ),
)
"""The QP through proxsuite (``solver="proxsuite"``, not the default): for comparison."""


class StepTimes(NamedTuple):
    """Per-call times of one case [us] and the statuses met.

    Attributes:
        name: The case.
        p50_us, p99_us: Median and 99th percentile of every call [us].
        max_us: The worst sample's cost, the least of its passes [us].
        raw_max_us: The largest single call of any pass [us] (machine noise included).
        calls: Samples timed (per pass).
        statuses: The distribution's statuses over the closed-loop run.
    """

    name: str
    p50_us: float
    p99_us: float
    max_us: float
    raw_max_us: float
    calls: int
    statuses: dict[str, int]

    def met(self) -> bool:
        """Whether the case is within the budget (:data:`P50_US`, :data:`P99_US`, :data:`MAX_US`)."""
        return self.p50_us <= P50_US and self.p99_us <= P99_US and self.max_us <= MAX_US


def _controller(case: StepCase, truth: gpm.Robot, plant: gpm.PlantParams) -> AugmentedPD:
    """The case's augmented PD on the plant's own model (the limits of :data:`CASES` are set for
    its torques: with :data:`controllers.NOMINAL`'s 10 % smaller friction fewer samples bind)."""
    traj = gpm.parse_trajectory(case.trajectory)
    robot, friction = truth, plant.friction
    dist = None
    if case.strategy is not None:
        dist = make_distribution(case.strategy, robot, plant.board, friction, **case.options)
    return AugmentedPD(traj, robot, plant.board, friction, distribution=dist)


def time_case(case: StepCase, passes: int = 3, clock: Callable[[], int] = time.perf_counter_ns) -> StepTimes:
    """The case's closed loop once, then ``passes`` timed replays of the controller (module doc).

    The garbage collector runs as usual; only what exists before the replay is frozen out of its
    full collections (``gc.freeze()``, as a real-time loop would), so that a pause caused by the
    benchmark's own records is not charged to the step.
    """
    truth, plant = gpm.Robot(), gpm.PlantParams()
    ctl = _controller(case, truth, plant)
    traj = gpm.parse_trajectory(case.trajectory)
    run = gpm.simulate(truth, ctl, traj.duration, p0=traj.p[0], plant=plant)
    statuses = dict(ctl.statuses)
    samples = list(zip(run.t.tolist(), np.array(run.theta_a_measured), strict=True))
    times = np.empty((passes, len(samples)), dtype=np.int64)
    gc.collect()
    gc.freeze()
    for p in range(passes + 1):
        ctl.reset()
        row = times[p - 1] if p else np.empty(len(samples), dtype=np.int64)
        for k, (t, y) in enumerate(samples):
            t0 = clock()
            ctl(t, y)
            row[k] = clock() - t0
    gc.unfreeze()
    calls, worst = times.ravel() / 1e3, times.min(axis=0) / 1e3
    return StepTimes(
        case.name,
        float(np.median(calls)),
        float(np.percentile(calls, 99)),
        float(worst.max()),
        float(times.max() / 1e3),
        len(worst),
        statuses,
    )


def time_cases(cases: tuple[StepCase, ...] = CASES, passes: int = 3) -> list[StepTimes]:
    """:func:`time_case` of every case."""
    return [time_case(c, passes) for c in cases]


def table(rows: list[StepTimes]) -> str:
    """The figures as text: case, p50, p99, max [us], within the budget, statuses."""
    head = (
        f"{'control step, per call':<44}{'p50 us':>8}{'p99 us':>8}{'max us':>8}{'raw max':>9}  met  statuses"
    )
    lines = [
        head,
        "(p50, p99: every call; max: the worst sample, the least of its passes; raw max: the largest call)",
    ]
    for r in rows:
        st = ", ".join(f"{k} {v}" for k, v in sorted(r.statuses.items()))
        met = "yes" if r.met() else "NO"
        lines.append(
            f"{r.name:<44}{r.p50_us:8.1f}{r.p99_us:8.1f}{r.max_us:8.1f}{r.raw_max_us:9.0f}  {met:<4} {st}"
        )
    lines.append(
        f"budget: p50 <= {P50_US:g} us, p99 <= {P99_US:g} us, max <= {MAX_US:g} us (of a 2 ms period)"
    )
    return "\n".join(lines)


def budget_met(rows: list[StepTimes]) -> bool:
    """Whether every default-settings case (:data:`CASES`) is within the budget."""
    names = {c.name for c in CASES}
    return all(r.met() for r in rows if r.name in names)
