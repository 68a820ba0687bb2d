"""Comparison of torque-distribution strategies along a trajectory, open and closed loop.

Open loop: each strategy shares the feed-forward of the desired motion (equation FF of
:mod:`controllers.feedforward`, nominal model and friction) at every control sample t_k. Held
over the period (zero-order hold), the torque is piecewise constant, so the integral of |tau|^2
is the sum of |tau_k|^2 T. Closed loop (optional): the augmented PD of eq 31 with the strategy's
feed-forward drives the simulated plant (:func:`gpm.simulation.simulate`), scored by eq 34.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from controllers.augmented_pd import AugmentedPD
from controllers.distribution import Distribution
from controllers.gains import PAPER_GAINS, PDGains
from controllers.reference import JointReference
from controllers.strategies import STRATEGIES, make_distribution
from gpm import TABLE2, Board, Friction, InputError, Robot
from gpm import simulate as run_simulation
from gpm.validation import shown


@dataclass(frozen=True)
class StrategyStats:
    """Figures of one strategy along a trajectory (open loop unless stated).

    Attributes:
        name: Strategy name.
        rms: RMS torque of each motor (3,) [N m].
        peak: Largest |tau_i| of each motor (3,) [N m].
        energy: Integral of |tau|^2 over the run (zero-order hold) [N^2 m^2 s].
        max_residual: Largest distance from the exact feed-forward FF [N m].
        violations: Samples with some |tau_i| above its motor limit (+1e-9 N m).
        internal_rms: RMS internal-force level s = n . tau [N m].
        internal_max: Largest |s| [N m].
        solve_time_median: Median distribution time per sample [s].
        solve_time_max: Largest distribution time per sample [s].
        statuses: Number of samples per result status.
        rmse: Closed-loop tracking error, eq 34 [m]; nan if not simulated.
    """

    name: str
    rms: np.ndarray
    peak: np.ndarray
    energy: float
    max_residual: float
    violations: int
    internal_rms: float
    internal_max: float
    solve_time_median: float
    solve_time_max: float
    statuses: dict[str, int] = field(default_factory=dict)
    rmse: float = math.nan

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready figures (floats, lists, str); ``rmse_mm`` is None when not simulated."""
        return {
            "strategy": self.name,
            "rms_torque_nm": [float(x) for x in self.rms],
            "peak_torque_nm": [float(x) for x in self.peak],
            "max_residual_nm": float(self.max_residual),
            "energy_n2m2s": float(self.energy),
            "limit_violations": int(self.violations),
            "internal_rms_nm": float(self.internal_rms),
            "internal_max_nm": float(self.internal_max),
            "solve_time_median_us": float(self.solve_time_median * 1e6),
            "solve_time_max_us": float(self.solve_time_max * 1e6),
            "statuses": {k: int(v) for k, v in sorted(self.statuses.items())},
            "rmse_mm": float(self.rmse * 1e3) if math.isfinite(self.rmse) else None,
        }


class Comparison(NamedTuple):
    """Result of :func:`compare_distributions`.

    Attributes:
        t: Control instants of the open-loop samples (N,) [s].
        torques: Open-loop motor torques per strategy, (N, 3) [N m] each.
        stats: Figures per strategy.
        simulations: Closed-loop runs per strategy (``gpm.SimulationResult``); empty if not run.
        limit: Motor torque limits (3,) [N m].
        trajectory: Name of the reference (a preset name, or "custom").
    """

    t: np.ndarray
    torques: dict[str, np.ndarray]
    stats: dict[str, StrategyStats]
    simulations: dict[str, Any]
    limit: np.ndarray
    trajectory: str = "custom"

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: {"trajectory", "limit_nm", "samples", "strategies": [StrategyStats.as_dict()]}.

        Each strategy holds at least "strategy", "rms_torque_nm" [3], "peak_torque_nm" [3] and
        "max_residual_nm" (the issue's keys of ``gpm reproduce --json``'s "distribution" list).
        """
        return {
            "trajectory": self.trajectory,
            "limit_nm": [float(x) for x in self.limit],
            "samples": len(self.t),
            "strategies": [s.as_dict() for s in self.stats.values()],
        }

    def table(self) -> str:
        """The figures as a plain-text table (torques in N m, times in microseconds, RMSE in mm)."""
        head = (
            f"{'strategy':<10} {'rms tau1':>8} {'rms tau2':>8} {'rms tau3':>8} {'peak':>7} "
            f"{'int|tau|^2':>10} {'max res':>9} {'viol':>5} {'internal':>8} "
            f"{'t med us':>8} {'RMSE mm':>8}  status"
        )
        rows = [head]
        for s in self.stats.values():
            st = ", ".join(f"{k} {v}" for k, v in sorted(s.statuses.items()))
            rmse_mm = f"{s.rmse * 1e3:.4f}" if math.isfinite(s.rmse) else "-"
            rows.append(
                f"{s.name:<10} {s.rms[0]:8.4f} {s.rms[1]:8.4f} {s.rms[2]:8.4f} {s.peak.max():7.3f} "
                f"{s.energy:10.4f} {s.max_residual:9.2e} {s.violations:5d} {s.internal_rms:8.4f} "
                f"{s.solve_time_median * 1e6:8.1f} {rmse_mm:>8}  {st}"
            )
        return "\n".join(rows)


def _strategies(
    strategies: Sequence[str | Distribution],
    robot: Robot,
    board: Board,
    friction: Friction,
    limit: npt.ArrayLike | None,
    options: Mapping[str, Mapping[str, object]],
) -> dict[str, Distribution]:
    if isinstance(strategies, str) or not isinstance(strategies, Sequence):
        raise InputError(
            f"strategies must be a sequence of names or Distributions, got {shown(strategies)}",
            name="strategies",
            value=strategies,
            expected=f"e.g. [{', '.join(map(repr, STRATEGIES))}]",
        )
    out: dict[str, Distribution] = {}
    for s in strategies:
        if isinstance(s, str):
            opts = dict(options.get(s, {}))
            if limit is not None:
                opts.setdefault("limit", limit)
            d = make_distribution(s, robot, board, friction, **opts)
        elif isinstance(s, Distribution):
            d = s
        else:
            raise InputError(
                f"strategy {shown(s)} must be a name ({', '.join(STRATEGIES)}) or a Distribution",
                name="strategy",
                value=s,
            )
        name, i = d.name, 2
        while name in out:
            name, i = f"{d.name}-{i}", i + 1
        out[name] = d
    return out


def compare_distributions(
    robot: Robot,
    trajectory: object,
    strategies: Sequence[str | Distribution] = STRATEGIES,
    *,
    board: Board | None = None,
    friction: Friction | None = None,
    limit: npt.ArrayLike | None = None,
    options: Mapping[str, Mapping[str, object]] | None = None,
    simulate: bool = True,
    plant: Any = None,
    plant_robot: Robot | None = None,
    gains: PDGains = PAPER_GAINS,
    lead: float = 0.0,
    seed: int = 0,
    trajectory_name: str = "custom",
) -> Comparison:
    """Compare strategies along ``trajectory`` (module docstring).

    Args:
        robot: Nominal model of the controllers.
        trajectory: End-effector reference (``t``, ``p``, ``dp``, ``ddp``; ``gpm.trajectories``).
        strategies: Names of :data:`STRATEGIES` and/or :class:`Distribution` objects (built on
            ``robot``, ``board`` and ``friction`` to be simulated).
        board, friction: Nominal board and friction (defaults: ``Board()``, Table 2).
        limit: Motor limits [N m] for strategies given by name (default 32767 counts / k).
        options: Extra constructor options per strategy name, e.g. {"preload": {"margin": 1.0}}.
        simulate: Also run each in closed loop with :func:`gpm.simulate`.
        plant: ``gpm.plant.PlantParams`` of the closed-loop runs (default ``PlantParams()``).
        plant_robot: The true mechanism (default ``robot``: perfect model).
        gains: PD gains of the closed loop.
        lead: Feed-forward lead of :class:`AugmentedPD` [s] in the closed loop.
        seed: Seed of the simulations.
        trajectory_name: Name of the trajectory, kept in the result.

    Returns:
        :class:`Comparison`.
    """
    board = Board() if board is None else board
    friction = TABLE2 if friction is None else friction
    dists = _strategies(strategies, robot, board, friction, limit, options or {})
    ref = JointReference(trajectory, robot, board.period)
    N = ref.last
    torques: dict[str, np.ndarray] = {}
    stats: dict[str, StrategyStats] = {}
    sims: dict[str, Any] = {}
    tables: dict[tuple, list] = {}  # FF once per distinct nominal model
    for name, d in dists.items():
        d.reset()
        ff = d.feedforward
        key = id(ff.robot), ff.board, ff.friction_model
        if key not in tables:
            tables[key] = ff.equations(ref.theta[:N], ref.dtheta[:N], ref.ddtheta[:N])
        eqs = tables[key]
        tau = np.empty((N, 3))
        residual, internal, times = np.empty(N), np.empty(N), np.empty(N)
        statuses: dict[str, int] = {}
        for k in range(N):
            res = d.solve(eqs[k], float(ref.t[k]))
            tau[k], residual[k], internal[k], times[k] = res.tau, res.residual, res.internal, res.solve_time
            statuses[res.status.value] = statuses.get(res.status.value, 0) + 1
        torques[name] = tau
        stats[name] = StrategyStats(
            name=name,
            rms=np.sqrt(np.mean(tau**2, axis=0)),
            peak=np.abs(tau).max(axis=0),
            energy=float(np.sum(tau**2) * board.period),
            max_residual=float(residual.max()),
            violations=int(np.count_nonzero(np.any(np.abs(tau) > d.limit + 1e-9, axis=1))),
            internal_rms=float(np.sqrt(np.mean(internal**2))),
            internal_max=float(np.abs(internal).max()),
            solve_time_median=float(np.median(times)),
            solve_time_max=float(times.max()),
            statuses=statuses,
        )
        if simulate and N > 1:
            true = robot if plant_robot is None else plant_robot
            theta0 = true.inverse_kinematics(ref.p[0])
            dtheta0 = true.velocity_map(theta0) @ np.asarray(trajectory.dp, dtype=float)[0]
            ctl = AugmentedPD(trajectory, robot, board, friction, gains, distribution=d, lead=lead)
            sim = run_simulation(
                true, ctl, ref.duration, theta0=theta0, dtheta0=dtheta0, plant=plant, seed=seed
            )
            sims[name] = sim
            stats[name] = replace(stats[name], rmse=sim.rmse(trajectory))
    limits = next(iter(dists.values())).limit if dists else np.full(3, math.nan)
    return Comparison(ref.t, torques, stats, sims, limits, trajectory_name)
