"""Exciting trajectories: a finite Fourier series of the end-effector, optimized for conditioning.

The end-effector follows p(t) = c + sum_{l=1..K} a_l sin(l w t) + b_l cos(l w t), w = 2 pi / T_f
(a periodic excitation: Swevers, Ganseman, Tukel, De Schutter and Van Brussel 1997, "Optimal robot
excitation and identification", IEEE Trans. Robotics and Automation 13(5), here in task space so
that the three chains stay consistent). It starts and ends each period at rest: dp(0) = 0 and
ddp(0) = 0 fix the first harmonic, a_1 = -sum_{l>=2} l a_l, b_1 = -sum_{l>=2} l^2 b_l.

The coefficients are chosen (scipy's Nelder-Mead from the best of a few random feasible starts) to
minimize the condition number of the stacked identification regressor (columns scaled to unit
norm, :mod:`identification.lstsq`) over one period, subject to :class:`ExcitationLimits`: every
chain keeps |sin(tb_i - ta_i)| >= a margin from its inverse singularity (which also keeps each
point within reach: the sine vanishes at d_i = 2 l), the active Jacobian G_a stays well
conditioned (away from direct singularities), and the end-effector speed and acceleration stay
below the paper's largest (0.5 m/s, 10 m/s^2, section 6).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import numpy.typing as npt
from scipy import optimize

from gpm import kinematics as kin
from gpm.errors import GpmError, InfeasibleError, InputError
from gpm.robot import Robot
from gpm.trajectories import Trajectory
from identification import inertial
from identification.full import full_regressor
from identification.lstsq import scaled_condition
from identification.paper import paper_regressor
from identification.samples import Samples
from identification.stacking import DEFAULT_VELOCITY_THRESHOLD


@dataclass(frozen=True, eq=False)
class FourierPath:
    """p(t) = centre + sum_l a_l sin(l w t) + b_l cos(l w t), w = 2 pi / period (module docstring).

    Attributes:
        centre: c (2,) [m].
        a: Sine coefficients (K, 2) [m], harmonic l = 1..K.
        b: Cosine coefficients (K, 2) [m].
        period: T_f [s].
    """

    centre: np.ndarray
    a: np.ndarray
    b: np.ndarray
    period: float

    def __post_init__(self) -> None:
        c = np.asarray(self.centre, dtype=float)
        a, b = np.atleast_2d(np.asarray(self.a, dtype=float)), np.atleast_2d(np.asarray(self.b, dtype=float))
        if c.shape != (2,) or a.shape != b.shape or a.ndim != 2 or a.shape[1] != 2:
            raise InputError(f"centre (2,) and a, b (K, 2) expected, got {c.shape}, {a.shape}, {b.shape}")
        if not (np.all(np.isfinite(c)) and np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
            raise InputError("Fourier coefficients must be finite")
        if not (np.isfinite(self.period) and self.period > 0):
            raise InputError(f"period={self.period!r} s must be finite and > 0")
        object.__setattr__(self, "centre", c)
        object.__setattr__(self, "a", a)
        object.__setattr__(self, "b", b)
        object.__setattr__(self, "period", float(self.period))

    @classmethod
    def at_rest(
        cls, centre: npt.ArrayLike, a_high: npt.ArrayLike, b_high: npt.ArrayLike, period: float
    ) -> FourierPath:
        """The path with harmonics 2..K given and harmonic 1 fixed so that dp(0) = ddp(0) = 0."""
        ah = np.asarray(a_high, dtype=float).reshape(-1, 2)
        bh = np.asarray(b_high, dtype=float).reshape(-1, 2)
        l = np.arange(2, ah.shape[0] + 2)[:, None]
        a1 = -np.sum(l * ah, axis=0)
        b1 = -np.sum(l**2 * bh, axis=0)
        return cls(np.asarray(centre, dtype=float), np.vstack([a1, ah]), np.vstack([b1, bh]), period)

    @property
    def harmonics(self) -> int:
        """Number K of harmonics."""
        return int(self.a.shape[0])

    def sample(self, t: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """p [m], dp [m/s], ddp [m/s^2] (N, 2) at times t (N,) [s]."""
        tt = np.atleast_1d(np.asarray(t, dtype=float))
        w = 2.0 * np.pi / self.period * np.arange(1, self.harmonics + 1)  # (K,)
        s, c = np.sin(np.outer(tt, w)), np.cos(np.outer(tt, w))  # (N, K)
        p = self.centre + s @ self.a + c @ self.b
        dp = (c * w) @ self.a - (s * w) @ self.b
        ddp = -(s * w**2) @ self.a - (c * w**2) @ self.b
        return p, dp, ddp

    def trajectory(self, duration: float, period: float = 0.002) -> Trajectory:
        """The path sampled every ``period`` [s] on [0, duration] [s], as a gpm Trajectory."""
        if not (np.isfinite(duration) and duration > 0 and np.isfinite(period) and 0 < period <= duration):
            raise InputError(
                f"duration={duration!r} s and period={period!r} s must be finite with 0 < period <= duration"
            )
        t = np.arange(round(duration / period) + 1) * period
        return Trajectory(t, *self.sample(t))


@dataclass(frozen=True)
class ExcitationLimits:
    """Feasibility of an excitation path (module docstring).

    Attributes:
        min_chain_sine: Least |sin(tb_i - ta_i)| of every chain (inverse-singularity margin).
        max_cond_active: Largest condition number of G_a (direct-singularity margin).
        max_speed: Largest end-effector speed [m/s].
        max_acceleration: Largest end-effector acceleration [m/s^2].
    """

    min_chain_sine: float = 0.3
    max_cond_active: float = 5.0
    max_speed: float = 0.5
    max_acceleration: float = 10.0


class PathCheck(NamedTuple):
    """Extremes of a path against :class:`ExcitationLimits`; ``feasible`` when all hold."""

    min_chain_sine: float
    max_cond_active: float
    max_speed: float
    max_acceleration: float
    feasible: bool


def check_path(
    robot: Robot, p: np.ndarray, dp: np.ndarray, ddp: np.ndarray, limits: ExcitationLimits
) -> PathCheck:
    """The path's margins; unreachable points count as infeasible (min_chain_sine 0)."""
    speed = float(np.max(np.hypot(dp[:, 0], dp[:, 1])))
    acc = float(np.max(np.hypot(ddp[:, 0], ddp[:, 1])))
    try:
        theta = kin.inverse_kinematics(robot.params, p, robot.modes)
    except GpmError:
        return PathCheck(0.0, np.inf, speed, acc, False)
    sines = float(np.min(np.abs(kin.chain_sines(theta))))
    if sines > 0:  # active block G_a of the velocity map: dta = G_a dp
        cond = float(np.max(np.linalg.cond(kin.velocity_map(robot.params, theta, 0.0)[:, :3])))
    else:
        cond = np.inf
    ok = (
        sines >= limits.min_chain_sine
        and cond <= limits.max_cond_active
        and speed <= limits.max_speed
        and acc <= limits.max_acceleration
    )
    return PathCheck(sines, cond, speed, acc, bool(ok))


def condition_number(
    robot: Robot,
    path: Trajectory,
    method: str = "full",
    *,
    base: inertial.BaseParameters | None = None,
    velocity_threshold: float = DEFAULT_VELOCITY_THRESHOLD,
) -> float:
    """Condition number of the stacked regressor of ``method`` ("paper" or "full") along a path.

    Args:
        robot: The model (Table 1 for the "paper" method's D column).
        path: The end-effector path (anything with t, p, dp, ddp).
        method: "paper" (the ten parameters of eq 26) or "full" (base parameters and friction).
        base: Base parameters for "full" (computed if None).
        velocity_threshold: Samples with some |dta_i| <= this are left out, as in identification.
    """
    jt = robot.joint_trajectory(path.p, path.dp, path.ddp)
    s = Samples(np.asarray(path.t), jt.theta, jt.dtheta, jt.ddtheta, np.zeros((jt.theta.shape[0], 3)))
    s = s.moving(velocity_threshold)
    if method == "paper":
        W, _ = paper_regressor(robot, s)
    elif method == "full":
        W, _ = full_regressor(robot, s, inertial.base_parameters(robot) if base is None else base)
    else:
        raise InputError(f"method={method!r} must be 'paper' or 'full'")
    return scaled_condition(W)


class Excitation(NamedTuple):
    """Result of :func:`optimize_excitation`.

    Attributes:
        path: The optimized path.
        cond: Its regressor's condition number over one period.
        cond_start: That of the best random start.
        check: Its margins against the limits.
        evaluations: Objective evaluations.
        seconds: Wall time of the optimization [s].
    """

    path: FourierPath
    cond: float
    cond_start: float
    check: PathCheck
    evaluations: int
    seconds: float


def optimize_excitation(
    robot: Robot,
    *,
    harmonics: int = 4,
    period: float = 2.5,
    method: str = "full",
    limits: ExcitationLimits | None = None,
    centre: npt.ArrayLike | None = None,
    samples: int = 200,
    starts: int = 12,
    max_evaluations: int = 1500,
    seed: int = 0,
) -> Excitation:
    """A Fourier path (module docstring) of low regressor condition number within the limits.

    Args:
        robot: The model.
        harmonics: K >= 2 (harmonic 1 is fixed by the rest conditions).
        period: T_f [s].
        method: Regressor to condition, "full" (base parameters and friction) or "paper".
        limits: Feasibility limits (defaults of :class:`ExcitationLimits`).
        centre: Initial centre [m]; the base joints' centroid by default.
        samples: Samples per period in the objective.
        starts: Random starting points tried (the best feasible one is refined).
        max_evaluations: Budget of the Nelder-Mead refinement.
        seed: Random seed of the starts.

    Raises:
        InfeasibleError: no random start satisfies the limits.
    """
    limits = ExcitationLimits() if limits is None else limits
    if int(harmonics) != harmonics or harmonics < 2:
        raise InputError(f"harmonics={harmonics!r} must be an integer >= 2")
    if method not in ("paper", "full"):
        raise InputError(f"method={method!r} must be 'paper' or 'full'")
    start = time.perf_counter()
    base = inertial.base_parameters(robot) if method == "full" else None
    c0 = np.mean(np.asarray(robot.params.base), axis=0) if centre is None else np.asarray(centre, dtype=float)
    t = np.arange(samples) * (period / samples)
    nh = harmonics - 1
    count = 0

    def make(z: np.ndarray) -> FourierPath:
        return FourierPath.at_rest(z[:2], z[2 : 2 + 2 * nh], z[2 + 2 * nh :], period)

    def cost(z: np.ndarray) -> float:
        nonlocal count
        count += 1
        fp = make(z)
        p, dp, ddp = fp.sample(t)
        chk = check_path(robot, p, dp, ddp, limits)
        if not chk.feasible:
            excess = (
                max(0.0, limits.min_chain_sine - chk.min_chain_sine) / limits.min_chain_sine
                + max(0.0, min(chk.max_cond_active, 1e3) / limits.max_cond_active - 1.0)
                + max(0.0, chk.max_speed / limits.max_speed - 1.0)
                + max(0.0, chk.max_acceleration / limits.max_acceleration - 1.0)
            )
            return 100.0 + 100.0 * excess
        try:
            cond = condition_number(robot, Trajectory(t, p, dp, ddp), method, base=base)
        except GpmError:
            return 100.0
        return float(np.log10(cond)) if np.isfinite(cond) else 50.0

    rng = np.random.default_rng(seed)
    scale = 0.03 / np.arange(2, harmonics + 1) ** 2  # amplitudes shrink with l^2: bounded accelerations
    best_z, best_cost = None, np.inf
    for _ in range(starts):
        z = np.concatenate(
            [
                c0,
                rng.normal(0, 1, 2 * nh) * np.repeat(scale, 2),
                rng.normal(0, 1, 2 * nh) * np.repeat(scale, 2),
            ]
        )
        f = cost(z)
        if f < best_cost:
            best_z, best_cost = z, f
    if best_z is None or best_cost >= 100.0:
        raise InfeasibleError(
            f"none of {starts} random Fourier paths around {c0} m satisfies {limits}; "
            f"lower the amplitudes (period={period} s) or relax the limits"
        )
    cond_start = 10.0**best_cost
    sol = optimize.minimize(
        cost,
        best_z,
        method="Nelder-Mead",
        options={"maxfev": max_evaluations, "xatol": 1e-5, "fatol": 1e-4, "adaptive": True},
    )
    z = sol.x if sol.fun <= best_cost else best_z
    fp = make(z)
    p, dp, ddp = fp.sample(t)
    chk = check_path(robot, p, dp, ddp, limits)
    cond = condition_number(robot, Trajectory(t, p, dp, ddp), method, base=base)
    return Excitation(fp, cond, cond_start, chk, count, time.perf_counter() - start)


EXCITATION = FourierPath(
    centre=np.array([0.3520717903102522, 0.20728720767352188]),
    a=np.array(
        [
            [0.02239973454390521, -0.03775300939995547],
            [-0.00496391141606085, -0.0002761376876346],
            [0.00101500066616645, 0.00611570264598023],
            [-0.00387922842757071, 0.00498954420932099],
        ]
    ),
    b=np.array(
        [
            [-0.09462867110144282, -0.10518086721341899],
            [0.00773799431086171, 0.00720520835639986],
            [0.00090187537581545, -0.00052741885967294],
            [0.00347248846722856, 0.00506917522030475],
        ]
    ),
    period=2.5,
)
"""The optimized excitation of the GPM2002, cached.

Obtained by ``optimize_excitation(Robot())`` with its defaults (4 harmonics, period 2.5 s,
method "full", 200 samples per period, 12 random starts, Nelder-Mead with 1500 evaluations,
seed 0; pin 4.1.0, numpy 2, 4.3 s): condition number 12.3 of the full regressor over one period
(best random start 31.7; the paper's circle at 0.2 m/s: 121), 6.5 for the paper's ten parameters
(circle: 10.0). Margins: |sin(tb_i - ta_i)| >= 0.548, cond(G_a) <= 2.68, speed <= 0.40 m/s,
acceleration <= 1.78 m/s^2 (:class:`ExcitationLimits`: 0.3, 5, 0.5 m/s, 10 m/s^2). It starts
and ends each period at rest.
"""


def excitation_trajectory(duration: float = 10.0, period: float = 0.002) -> Trajectory:
    """:data:`EXCITATION` sampled every ``period`` [s] over ``duration`` [s] (4 periods by default)."""
    return EXCITATION.trajectory(duration, period)


def condition_numbers(robot: Robot, path: Trajectory) -> dict[str, float]:
    """Condition numbers {"paper": ..., "full": ...} of both methods' regressors along a path."""
    return {m: condition_number(robot, path, m) for m in ("paper", "full")}
