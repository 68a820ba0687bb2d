"""Exciting trajectories: the Fourier path of :mod:`identification.fourier`, optimized for conditioning.

The coefficients are chosen (scipy's Nelder-Mead from the best of a few random feasible starts) to
minimize the condition number of the stacked identification regressor (columns scaled to unit
norm, :mod:`identification.lstsq`) over one period, subject to :class:`ExcitationLimits`: every
chain keeps |sin(tb_i - ta_i)| >= a margin from its inverse singularity (which also keeps each
point within reach: the sine vanishes at d_i = 2 l), the active Jacobian G_a stays well
conditioned (away from direct singularities), and the end-effector speed and acceleration stay
below the paper's largest (0.5 m/s, 10 m/s^2, section 6). The result for the GPM2002 is cached as
:data:`identification.fourier.EXCITATION` (re-exported here with :func:`excitation_trajectory`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import numpy.typing as npt
from scipy import optimize

from gpm import GpmError, InfeasibleError, InputError, Robot, Trajectory
from gpm import kinematics as kin
from identification import inertial
from identification.fourier import EXCITATION, FourierPath, excitation_trajectory
from identification.full_method import full_regressor
from identification.lstsq import scaled_condition
from identification.paper_method import paper_regressor
from identification.samples import Samples
from identification.stacking import DEFAULT_VELOCITY_THRESHOLD

__all__ = [
    "EXCITATION",
    "ExcitationDesign",
    "ExcitationLimits",
    "FourierPath",
    "PathCheck",
    "check_path",
    "condition_number",
    "condition_numbers",
    "excitation_trajectory",
    "optimize_excitation",
]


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
        raise InputError(f"method={method!r} must be 'paper' or 'full'", name="method", value=method)
    return scaled_condition(W)


class ExcitationDesign(NamedTuple):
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
) -> ExcitationDesign:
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
        raise InputError(
            f"harmonics={harmonics!r} must be an integer >= 2", name="harmonics", value=harmonics
        )
    if method not in ("paper", "full"):
        raise InputError(f"method={method!r} must be 'paper' or 'full'", name="method", value=method)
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
    return ExcitationDesign(fp, cond, cond_start, chk, count, time.perf_counter() - start)


def condition_numbers(robot: Robot, path: Trajectory) -> dict[str, float]:
    """Condition numbers {"paper": ..., "full": ...} of both methods' regressors along a path."""
    return {m: condition_number(robot, path, m) for m in ("paper", "full")}
