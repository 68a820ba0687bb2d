"""Closed-form kinematics of the three chains (SPEC.md section 2, eqs 1-4), batched in numpy.

Angles are the paper's absolute angles theta = [ta1, ta2, ta3, tb1, tb2, tb3] [rad]. Each chain
i reaches the end-effector point O = A_i + l e(ta_i) + l e(tb_i), with e(t) = (cos t, sin t).
Its 2x2 Jacobian is J_i = l [e'(ta_i), e'(tb_i)], e'(t) = (-sin t, cos t), with
det J_i = l^2 sin(tb_i - ta_i); the chain is at an inverse singularity (stretched or folded)
when that sine vanishes. Inverting J_i gives the rows of the velocity map G (dtheta = G dp),
written once in :func:`jacobian_rows`; the chains' accelerations (eq 4 twice differentiated) in
:func:`centripetal`, :func:`tip_accelerations` and :func:`joint_accelerations`; the null
direction of the active rows, the internal force of the redundant actuation, in
:func:`null_direction`; the reach of eq 2 in :func:`check_reach`.
The forward kinematics from the three encoders is :mod:`gpm.forward_kinematics`.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from gpm.errors import SingularityError, WorkspaceError
from gpm.params import RobotParams

REACH_TOL = 1e-12
"""Relative tolerance on d_i = 2 l before a point counts as unreachable (eq 2)."""


class JointTrajectory(NamedTuple):
    """Joint positions [rad], velocities [rad/s] and accelerations [rad/s^2], each (N, 6)."""

    theta: np.ndarray
    dtheta: np.ndarray
    ddtheta: np.ndarray


def wrap(angle: np.ndarray) -> np.ndarray:
    """Angle folded into (-pi, pi] [rad]."""
    return np.pi - np.mod(np.pi - angle, 2.0 * np.pi)


def base_distances(params: RobotParams, p: np.ndarray) -> np.ndarray:
    """d_i = |O - A_i| (N, 3) [m] of points p (N, 2) (eq 2)."""
    base = np.asarray(params.base)
    return np.hypot(p[:, None, 0] - base[None, :, 0], p[:, None, 1] - base[None, :, 1])


def _out_of_reach(params: RobotParams, d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(beyond the reach, on the base joint) masks of the base distances d (N, 3) [m]: eq 2 needs
    0 < d_i <= 2 l (1 + :data:`REACH_TOL`)."""
    return d > params.reach * (1.0 + REACH_TOL), d < 1e-9 * params.length


def reachable(params: RobotParams, p: np.ndarray) -> np.ndarray:
    """Whether every chain reaches each point (N,) of p (N, 2) [m] (the test of :func:`check_reach`)."""
    far, near = _out_of_reach(params, base_distances(params, p))
    return ~np.any(far | near, axis=1)


def check_reach(params: RobotParams, p: np.ndarray, times: np.ndarray | None = None) -> np.ndarray:
    """Refuse points that a chain cannot reach: 0 < d_i <= 2 l (1 + :data:`REACH_TOL`) (eq 2).

    Args:
        params: Geometry.
        p: Points (N, 2) [m].
        times: Their times (N,) [s] when they are the samples of a trajectory (for the message).

    Returns:
        The distances d (N, 3) [m].

    Raises:
        WorkspaceError: names the first offending point (its sample and time in a trajectory), the
            chain, its distance from the base joint and the reach 2 l (attributes of the error).
    """
    d = base_distances(params, p)
    far, near = _out_of_reach(params, d)
    bad = far | near
    if np.any(bad):
        k, i = (int(x) for x in np.unravel_index(int(np.argmax(bad)), bad.shape))
        why = "beyond the reach" if far[k, i] else "on the base joint, where eq 1 is undefined;"
        point = tuple(p[k].round(9).tolist())
        where = (
            "" if times is None else f"trajectory leaves the workspace at sample {k} (t={times[k]:.6g} s): "
        )
        raise WorkspaceError(
            f"{where}point {point} m is unreachable by chain {i + 1}: its distance d={d[k, i]:.9g} m from "
            f"A{i + 1}={tuple(params.base[i])} is {why} 2 l={params.reach:.9g} m (eq 2)",
            point=point,
            chain=i + 1,
            distance=float(d[k, i]),
            reach=params.reach,
            sample=None if times is None and p.shape[0] == 1 else k,
            time=None if times is None else float(times[k]),
        )
    return d


def inverse_kinematics(params: RobotParams, p: np.ndarray, modes: np.ndarray) -> np.ndarray:
    """Eqs 1-4 for a batch of points.

    ta_i = atan2(y - ya_i, x - xa_i) + m_i arccos(d_i / 2l) (eq 1, m_i = +1 is the paper's
    mode), d_i from eq 2, B_i from eq 4 and tb_i = atan2(y - yb_i, x - xb_i) (eq 3), returned
    modulo 2 pi within pi of ta_i, so that tb_i - ta_i, the elbow's relative angle, is continuous.

    Args:
        params: Geometry.
        p: End-effector points (N, 2) [m].
        modes: Working mode m_i = +1 or -1 of each chain (3,).

    Returns:
        theta (N, 6) [rad].

    Raises:
        WorkspaceError: a point is out of reach (:func:`check_reach`).
    """
    d = check_reach(params, p)
    l = params.length
    base = np.asarray(params.base)
    theta = np.empty((p.shape[0], 6))
    for i in range(3):
        rel = p - base[i]
        ta = np.arctan2(rel[:, 1], rel[:, 0]) + modes[i] * np.arccos(np.minimum(d[:, i] / params.reach, 1.0))
        xb = base[i, 0] + l * np.cos(ta)
        yb = base[i, 1] + l * np.sin(ta)
        tb = np.arctan2(p[:, 1] - yb, p[:, 0] - xb)
        theta[:, i] = ta
        theta[:, 3 + i] = ta + wrap(tb - ta)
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


def check_regular(theta: np.ndarray, tol: float) -> np.ndarray:
    """The chain sines (N, 3), or :class:`SingularityError` where a chain has |sin(tb_i - ta_i)| < tol."""
    sines = chain_sines(theta)
    s = np.abs(sines)
    if not np.all(s >= tol):  # NaN angles fail too (they were refused by the validation first)
        n, i = (int(x) for x in np.unravel_index(int(np.argmin(s)), s.shape))
        raise SingularityError(
            f"chain {i + 1} is at an inverse singularity (link Lb{i + 1} aligned with La{i + 1}): "
            f"|sin(tb{i + 1} - ta{i + 1})|={s[n, i]:.3g} < tol={tol:.3g} at theta={theta[n].round(9)}",
            chains=(i + 1,),
            theta=theta[n].copy(),
            measure=float(s[n, i]),
            tolerance=tol,
        )
    return sines


def jacobian_rows(params: RobotParams, theta: np.ndarray, sines: np.ndarray | None = None) -> np.ndarray:
    """The rows of the velocity map G (N, 6, 2) [rad/m]: dtheta = G dp, from [dta_i, dtb_i] = J_i^-1 dp.

    J_i^-1 = 1 / (l sin(tb_i - ta_i)) [[cos tb_i, sin tb_i], [-cos ta_i, -sin ta_i]]: active row
    g_i = e(tb_i) / (l s_i), passive row -e(ta_i) / (l s_i), s_i = sin(tb_i - ta_i). No regularity
    check (inf or NaN at a singular chain): :func:`velocity_map` checks.

    Args:
        params: Geometry.
        theta: Angles (N, 6) [rad].
        sines: :func:`chain_sines` of theta, if already computed.
    """
    ta, tb = theta[:, :3], theta[:, 3:]
    inv = 1.0 / (params.length * (chain_sines(theta) if sines is None else sines))
    G = np.empty((theta.shape[0], 6, 2))
    G[:, :3, 0] = np.cos(tb) * inv
    G[:, :3, 1] = np.sin(tb) * inv
    G[:, 3:, 0] = -np.cos(ta) * inv
    G[:, 3:, 1] = -np.sin(ta) * inv
    return G


def velocity_map(params: RobotParams, theta: np.ndarray, tol: float) -> np.ndarray:
    """G(theta) (N, 6, 2) [rad/m] of :func:`jacobian_rows`, after :func:`check_regular` (tol).

    Every column of G is a constraint-consistent motion, so A(theta) G(theta) = 0 (eq 20).
    """
    return jacobian_rows(params, theta, check_regular(theta, tol))


def null_direction(theta: np.ndarray) -> np.ndarray:
    """The unit internal-force direction n (N, 3): G_a^T n = 0, oriented by sum_i c_i < 0.

    The identity e(t1) sin(t3 - t2) + e(t2) sin(t1 - t3) + e(t3) sin(t2 - t1) = 0 and the active
    rows g_i = e(tb_i) / (l s_i) give n_i ~ s_i c_i, c_i = sin(tb_k - tb_j), (i, j, k) cyclic. The
    force that motor i's torque n_i applies on the end-effector, n_i g_i ~ c_i e(tb_i), points from
    the elbow B_i to O when c_i > 0 (distal link Lb_i in compression) and back to B_i when c_i < 0
    (tension). Since sum_i c_i e(tb_i) = 0, the three c_i have one sign exactly when O is inside
    the triangle of the elbows; with sum c_i < 0 a positive internal force s > 0 then pulls all
    three distal links, and otherwise pulls two of them while compressing the third.

    Args:
        theta: Angles (N, 6) [rad], no chain exactly singular and not all distal links parallel.
    """
    tb = theta[:, 3:]
    c = np.sin(np.stack([tb[:, 2] - tb[:, 1], tb[:, 0] - tb[:, 2], tb[:, 1] - tb[:, 0]], axis=1))
    n = chain_sines(theta) * c
    sign = np.where(c.sum(axis=1) > 0.0, -1.0, 1.0)
    return n * (sign / np.linalg.norm(n, axis=1))[:, None]


def centripetal(params: RobotParams, theta: np.ndarray, dtheta: np.ndarray) -> np.ndarray:
    """The velocity-product part of each chain's tip acceleration (N, 3, 2) [m/s^2].

    O_i = A_i + l e(ta_i) + l e(tb_i) (eq 4) twice differentiated is
    ddO_i = J_i ddq_i + c_i with c_i = -l (e(ta_i) dta_i^2 + e(tb_i) dtb_i^2), J_i ddq_i =
    l (e'(ta_i) ddta_i + e'(tb_i) ddtb_i); so d^2 H / dt^2 = A ddtheta + dA dtheta (eq 18) has
    dA dtheta = (c_1 - c_2, c_1 - c_3).

    Args:
        params: Geometry.
        theta: Angles (N, 6) [rad].
        dtheta: Velocities (N, 6) [rad/s].
    """
    e = np.stack([np.cos(theta), np.sin(theta)], axis=-1)  # (N, 6, 2)
    w2 = dtheta[..., None] ** 2
    return -params.length * (e[:, :3] * w2[:, :3] + e[:, 3:] * w2[:, 3:])


def tip_accelerations(
    params: RobotParams, theta: np.ndarray, dtheta: np.ndarray, ddtheta: np.ndarray
) -> np.ndarray:
    """Accelerations ddO_i = J_i ddq_i + c_i of the three chain ends (N, 3, 2) [m/s^2] (eq 4
    twice differentiated, :func:`centripetal`); all three equal ddp on the closed mechanism."""
    de = np.stack([-np.sin(theta), np.cos(theta)], axis=-1) * ddtheta[..., None]  # e'(t) ddt
    return params.length * (de[:, :3] + de[:, 3:]) + centripetal(params, theta, dtheta)


def joint_accelerations(
    params: RobotParams,
    theta: np.ndarray,
    dtheta: np.ndarray,
    ddp: np.ndarray,
    G: np.ndarray | None = None,
) -> np.ndarray:
    """ddtheta (N, 6) [rad/s^2] of the closed mechanism whose end-effector accelerates by ddp (N, 2).

    Each chain: ddq_i = J_i^-1 (ddp - c_i) (:func:`centripetal`), i.e. ddtheta = G w with w_i
    = ddp - c_i that chain's corrected acceleration (rows of :func:`jacobian_rows`). With dtheta
    on the closure (A dtheta = 0) the result satisfies A ddtheta + dA dtheta = 0 (eq 18).

    Args:
        params: Geometry.
        theta: Angles (N, 6) [rad].
        dtheta: Velocities (N, 6) [rad/s].
        ddp: End-effector accelerations (N, 2) [m/s^2].
        G: :func:`jacobian_rows` of theta (N, 6, 2), if already computed.
    """
    G = jacobian_rows(params, theta) if G is None else G
    w = ddp[:, None, :] - centripetal(params, theta, dtheta)  # (N, 3, 2)
    ddtheta = np.empty_like(theta)
    ddtheta[:, :3] = np.einsum("nij,nij->ni", G[:, :3], w)
    ddtheta[:, 3:] = np.einsum("nij,nij->ni", G[:, 3:], w)
    return ddtheta


def joint_trajectory(
    params: RobotParams,
    p: np.ndarray,
    dp: np.ndarray,
    ddp: np.ndarray,
    modes: np.ndarray,
    tol: float,
) -> JointTrajectory:
    """theta, dtheta, ddtheta from p, dp, ddp analytically (eqs 1-4 differentiated).

    dtheta = G dp, and ddtheta from J_i ddq_i + c_i = ddp (:func:`joint_accelerations`).
    """
    theta = inverse_kinematics(params, p, modes)
    G = velocity_map(params, theta, tol)
    dtheta = np.einsum("nij,nj->ni", G, dp)
    return JointTrajectory(theta, dtheta, joint_accelerations(params, theta, dtheta, ddp, G))
