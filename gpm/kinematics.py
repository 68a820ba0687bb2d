"""Closed-form kinematics of the three chains (SPEC.md section 2, eqs 1-4), batched in numpy.

Angles are the paper's absolute angles theta = [ta1, ta2, ta3, tb1, tb2, tb3] [rad]. Each chain
i reaches the end-effector point O = A_i + l e(ta_i) + l e(tb_i), with e(t) = (cos t, sin t).
Its 2x2 Jacobian is J_i = l [e'(ta_i), e'(tb_i)], e'(t) = (-sin t, cos t), with
det J_i = l^2 sin(tb_i - ta_i); the chain is at an inverse singularity (stretched or folded)
when that sine vanishes.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from gpm.errors import SingularityError, WorkspaceError
from gpm.params import RobotParams


class JointTrajectory(NamedTuple):
    """Joint positions [rad], velocities [rad/s] and accelerations [rad/s^2], each (N, 6)."""

    theta: np.ndarray
    dtheta: np.ndarray
    ddtheta: np.ndarray


def _wrap(angle: np.ndarray) -> np.ndarray:
    """Angle folded into (-pi, pi] [rad]."""
    return np.pi - np.mod(np.pi - angle, 2.0 * np.pi)


def inverse_kinematics(
    params: RobotParams, p: np.ndarray, modes: np.ndarray, tol: float = 1e-12
) -> np.ndarray:
    """Eqs 1-4 for a batch of points.

    ta_i = atan2(y - ya_i, x - xa_i) + m_i arccos(d_i / 2l) (eq 1, m_i = +1 is the paper's
    mode), d_i from eq 2, B_i from eq 4 and tb_i = atan2(y - yb_i, x - xb_i) (eq 3), returned
    modulo 2 pi within pi of ta_i, so that tb_i - ta_i, the elbow's relative angle, is continuous.

    Args:
        params: Geometry.
        p: End-effector points (N, 2) [m].
        modes: Working mode m_i = +1 or -1 of each chain (3,).
        tol: Relative tolerance on d_i = 2 l before a point counts as unreachable.

    Returns:
        theta (N, 6) [rad].

    Raises:
        WorkspaceError: a point is farther than 2 l from a base joint, or on a base joint.
    """
    l = params.length
    base = np.asarray(params.base)
    theta = np.empty((p.shape[0], 6))
    for i in range(3):
        rel = p - base[i]
        d = np.hypot(rel[:, 0], rel[:, 1])
        far = d > params.reach * (1.0 + tol)
        near = d < 1e-9 * l
        if np.any(far | near):
            k = int(np.argmax(far | near))
            why = "beyond the reach" if far[k] else "on the base joint, where eq 1 is undefined;"
            raise WorkspaceError(
                f"point {tuple(p[k].round(9).tolist())} m is unreachable by chain {i + 1}: its distance "
                f"d={d[k]:.9g} m from A{i + 1}={tuple(base[i].tolist())} is {why} 2 l={params.reach:.9g} m"
            )
        ta = np.arctan2(rel[:, 1], rel[:, 0]) + modes[i] * np.arccos(np.minimum(d / params.reach, 1.0))
        xb = base[i, 0] + l * np.cos(ta)
        yb = base[i, 1] + l * np.sin(ta)
        tb = np.arctan2(p[:, 1] - yb, p[:, 0] - xb)
        theta[:, i] = ta
        theta[:, 3 + i] = ta + _wrap(tb - ta)
    return theta


def elbows(params: RobotParams, theta_a: np.ndarray) -> np.ndarray:
    """Elbow points B_i = A_i + l e(ta_i) (eq 4), (N, 3, 2) [m] for theta_a (N, 3)."""
    base = np.asarray(params.base)
    e = np.stack([np.cos(theta_a), np.sin(theta_a)], axis=-1)
    return base[None] + params.length * e


def tips(params: RobotParams, theta: np.ndarray) -> np.ndarray:
    """Chain ends O_i = A_i + l e(ta_i) + l e(tb_i) (eq 4), (N, 3, 2) [m] for theta (N, 6)."""
    e = np.stack([np.cos(theta[:, 3:]), np.sin(theta[:, 3:])], axis=-1)
    return elbows(params, theta[:, :3]) + params.length * e


def loop_residual(params: RobotParams, theta: np.ndarray) -> np.ndarray:
    """H(theta) (N, 4) [m], eq 18: O_1 - O_2 and O_1 - O_3, zero on the closed mechanism."""
    o = tips(params, theta)
    return np.concatenate([o[:, 0] - o[:, 1], o[:, 0] - o[:, 2]], axis=1)


def chain_sines(theta: np.ndarray) -> np.ndarray:
    """sin(tb_i - ta_i) (N, 3): det J_i / l^2, zero at a chain's inverse singularity."""
    return np.sin(theta[:, 3:] - theta[:, :3])


def check_regular(theta: np.ndarray, tol: float) -> None:
    """Raise :class:`SingularityError` where a chain has |sin(tb_i - ta_i)| < tol."""
    s = np.abs(chain_sines(theta))
    if np.any(s < tol):
        n, i = np.unravel_index(int(np.argmin(s)), s.shape)
        raise SingularityError(
            f"chain {i + 1} is at an inverse singularity (link Lb{i + 1} aligned with La{i + 1}): "
            f"|sin(tb{i + 1} - ta{i + 1})|={s[n, i]:.3g} < tol={tol:.3g} at theta={theta[n].round(9)}"
        )


def velocity_map(params: RobotParams, theta: np.ndarray, tol: float) -> np.ndarray:
    """G(theta) (N, 6, 2), dtheta = G dp, from [dta_i, dtb_i] = J_i^-1 dp.

    J_i^-1 = 1 / (l sin(tb_i - ta_i)) [[cos tb_i, sin tb_i], [-cos ta_i, -sin ta_i]]. Every
    column of G is a constraint-consistent motion, so A(theta) G(theta) = 0 (eq 20).
    """
    check_regular(theta, tol)
    ta, tb = theta[:, :3], theta[:, 3:]
    inv = 1.0 / (params.length * np.sin(tb - ta))
    G = np.empty((theta.shape[0], 6, 2))
    G[:, :3, 0] = np.cos(tb) * inv
    G[:, :3, 1] = np.sin(tb) * inv
    G[:, 3:, 0] = -np.cos(ta) * inv
    G[:, 3:, 1] = -np.sin(ta) * inv
    return G


def joint_trajectory(
    params: RobotParams,
    p: np.ndarray,
    dp: np.ndarray,
    ddp: np.ndarray,
    modes: np.ndarray,
    tol: float,
) -> JointTrajectory:
    """theta, dtheta, ddtheta from p, dp, ddp analytically (eqs 1-4 differentiated).

    dtheta = G dp, and from J_i ddq_i + dJ_i dq_i = ddp with
    dJ_i dq_i = -l (e(ta_i) dta_i^2 + e(tb_i) dtb_i^2):
    ddq_i = J_i^-1 (ddp + l (e(ta_i) dta_i^2 + e(tb_i) dtb_i^2)).
    """
    theta = inverse_kinematics(params, p, modes)
    G = velocity_map(params, theta, tol)
    dtheta = np.einsum("nij,nj->ni", G, dp)
    l = params.length
    ta, tb = theta[:, :3], theta[:, 3:]
    dta, dtb = dtheta[:, :3], dtheta[:, 3:]
    rhs = ddp[:, None, :] + l * (
        np.stack([np.cos(ta), np.sin(ta)], -1) * dta[..., None] ** 2
        + np.stack([np.cos(tb), np.sin(tb)], -1) * dtb[..., None] ** 2
    )  # (N, 3, 2)
    inv = 1.0 / (l * np.sin(tb - ta))
    ddtheta = np.empty_like(theta)
    ddtheta[:, :3] = (np.cos(tb) * rhs[..., 0] + np.sin(tb) * rhs[..., 1]) * inv
    ddtheta[:, 3:] = -(np.cos(ta) * rhs[..., 0] + np.sin(ta) * rhs[..., 1]) * inv
    return JointTrajectory(theta, dtheta, ddtheta)


class ForwardKinematics(NamedTuple):
    """End-effector from the three measured active angles, for one sample or a batch of N.

    Attributes:
        p: End-effector point O (2,) or (N, 2) [m], from the two chains ``pair``.
        theta: All six angles (6,) or (N, 6) [rad]; the passive ones follow from O.
        residual: | |O - B_k| - l | for the redundant chain k not in ``pair`` [m], a float or
            (N,); zero for measurements consistent with the closed loop.
        pair: The two chains (0-based) whose elbow circles were intersected: a tuple, or (N, 2)
            integers.
    """

    p: np.ndarray
    theta: np.ndarray
    residual: float | np.ndarray
    pair: tuple[int, int] | np.ndarray


def forward_kinematics(params: RobotParams, theta_a: np.ndarray, modes: np.ndarray) -> ForwardKinematics:
    """O as the intersection of the circles of radius l about two elbows B_i, B_j (eq 4).

    O = (B_i + B_j) / 2 +/- sqrt(l^2 - h^2) n, with h = |B_j - B_i| / 2 and n the unit normal
    of B_j - B_i. A candidate must bend both chains i and j as their working modes say (sign of
    sin(tb - ta) = -m); where both intersections do, the one closer to the third chain's circle
    is the assembly the redundant chain confirms. The pair is the one whose distal links are
    farthest from parallel (best conditioned); the third chain gives the consistency residual.

    Args:
        params: Geometry.
        theta_a: Active angles (3,) or (N, 3) [rad]; a batch is processed without a Python loop.
        modes: Working modes (3,).

    Returns:
        One record, its fields with a leading axis N for a batch (see :class:`ForwardKinematics`).

    Raises:
        WorkspaceError: no pair of elbows is within 2 l of each other (angles inconsistent).
        SingularityError: every pair of distal links is parallel (direct singularity).
    """
    single = theta_a.ndim == 1
    ta = theta_a[None] if single else theta_a
    l = params.length
    base = np.asarray(params.base)
    B = elbows(params, ta)  # (N, 3, 2)
    n = ta.shape[0]

    def bends_as_mode(o: np.ndarray, c: int) -> np.ndarray:
        a, r = B[:, c] - base[c], o - B[:, c]
        bend = a[:, 0] * r[:, 1] - a[:, 1] * r[:, 0]  # l^2 sin(tb_c - ta_c)
        return (np.sign(bend) == -modes[c]) | (np.abs(bend) < 1e-15)

    best_q, best_o = np.full(n, -1.0), np.zeros((n, 2))
    best_r, best_pair = np.zeros(n), np.zeros((n, 2), dtype=int)
    for i, j in PAIRS:
        k = 3 - i - j
        chord = B[:, j] - B[:, i]
        h = 0.5 * np.hypot(chord[:, 0], chord[:, 1])
        valid = (h <= l) & (h >= 1e-12)
        hs = np.where(valid, h, 1.0)
        s = np.sqrt(np.maximum(l * l - hs * hs, 0.0))
        normal = np.stack([-chord[:, 1], chord[:, 0]], axis=1) / (2.0 * hs[:, None])
        mid = 0.5 * (B[:, i] + B[:, j])
        chosen, res = np.zeros((n, 2)), np.full(n, np.inf)
        for sign in (1.0, -1.0):
            o = mid + sign * s[:, None] * normal
            rk = np.abs(np.hypot(*(o - B[:, k]).T) - l)
            ok = valid & bends_as_mode(o, i) & bends_as_mode(o, j) & (rk < res)
            chosen[ok], res[ok] = o[ok], rk[ok]
        found = np.isfinite(res)
        ri, rj = chosen - B[:, i], chosen - B[:, j]
        # distal links Lb_i, Lb_j: conditioning |sin| of the angle between them
        quality = np.where(found, np.abs(ri[:, 0] * rj[:, 1] - ri[:, 1] * rj[:, 0]) / (l * l), -1.0)
        better = quality > best_q
        best_q[better], best_o[better], best_r[better] = quality[better], chosen[better], res[better]
        best_pair[better] = (i, j)
    where = "" if single else " at sample {m}"
    if np.any(best_q < 0):
        m = int(np.argmax(best_q < 0))
        raise WorkspaceError(
            f"active angles {ta[m].round(9)} rad{where.format(m=m)} do not close any loop in working "
            f"modes {modes}: every pair of elbows is more than 2 l={params.reach:.9g} m apart, or "
            f"bends a chain against its mode"
        )
    if np.any(best_q < 1e-9):
        m = int(np.argmin(best_q))
        raise SingularityError(
            f"active angles {ta[m].round(9)} rad{where.format(m=m)} put all distal links parallel "
            f"(direct singularity): the end-effector is not determined"
        )
    rel = best_o[:, None, :] - B  # (N, 3, 2)
    tb = np.arctan2(rel[..., 1], rel[..., 0])
    theta = np.concatenate([ta, ta + _wrap(tb - ta)], axis=1)
    if single:
        return ForwardKinematics(
            best_o[0], theta[0], float(best_r[0]), (int(best_pair[0, 0]), int(best_pair[0, 1]))
        )
    return ForwardKinematics(best_o, theta, best_r, best_pair)


class Singularity(NamedTuple):
    """Singularity measures at a pose (SPEC.md section 2; Gosselin and Angeles 1990).

    The active-joint velocities are dta = G_a dp with G_a = diag(1 / (l sin(tb_i - ta_i))) E,
    E the 3x2 matrix of rows e(tb_i)^T (eq 4 differentiated: e(tb_i)^T dO = l sin(tb_i - ta_i) dta_i).

    Attributes:
        chain_sines: |sin(tb_i - ta_i)| (3,): zero at chain i's inverse singularity.
        cond_active: Condition number of G_a (3x2), the three-motor mechanism.
        cond_pairs: Condition numbers of the 2x2 rows (1,2), (1,3), (2,3) of G_a: the
            two-chain sub-mechanisms; inf at their direct singularity (Lb_i parallel to Lb_j).
    """

    chain_sines: np.ndarray
    cond_active: float
    cond_pairs: np.ndarray


PAIRS = ((0, 1), (0, 2), (1, 2))


def singularity(params: RobotParams, theta: np.ndarray) -> Singularity:
    """Singularity measures of a pose theta (6,)."""
    sines = np.sin(theta[3:] - theta[:3])
    E = np.stack([np.cos(theta[3:]), np.sin(theta[3:])], axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        Ga = E / (params.length * sines[:, None])

    def cond(rows: tuple[int, ...]) -> float:
        g = Ga[list(rows)]  # inf where one of these chains is exactly singular
        return float(np.linalg.cond(g)) if np.all(np.isfinite(g)) else np.inf

    pairs = np.array([cond(pr) for pr in PAIRS])
    return Singularity(np.abs(sines), cond((0, 1, 2)), pairs)
