"""The end-effector from the three measured active angles (eq 4), for one sample or a batch."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from gpm.errors import SingularityError, WorkspaceError
from gpm.kinematics import elbows, wrap
from gpm.params import RobotParams

PAIRS = ((0, 1), (0, 2), (1, 2))
"""The two-chain sub-mechanisms (0-based chain indices)."""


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
    I, J, K = np.array(PAIRS)[:, 0], np.array(PAIRS)[:, 1], 3 - np.array(PAIRS).sum(axis=1)
    Bi, Bj, Bk = B[:, I], B[:, J], B[:, K]  # (N, 3 pairs, 2)
    chord = Bj - Bi
    h = 0.5 * np.hypot(chord[..., 0], chord[..., 1])
    valid = (h <= l) & (h >= 1e-12)
    hs = np.where(valid, h, 1.0)
    s = np.sqrt(np.maximum(l * l - hs * hs, 0.0))
    normal = np.stack([-chord[..., 1], chord[..., 0]], axis=-1) / (2.0 * hs[..., None])
    # both intersections of every pair: (N, 3 pairs, 2 signs, 2)
    O = (
        0.5 * (Bi + Bj)[:, :, None]
        + np.array([1.0, -1.0])[None, None, :, None] * (s[..., None] * normal)[:, :, None]
    )

    def bends_as_mode(Bc: np.ndarray, c: np.ndarray) -> np.ndarray:
        """Chain c bends as its mode says: sign(l^2 sin(tb_c - ta_c)) = -m_c (or it is straight)."""
        a, r = (Bc - base[c])[:, :, None], O - Bc[:, :, None]
        bend = a[..., 0] * r[..., 1] - a[..., 1] * r[..., 0]
        return (np.sign(bend) == -modes[c][None, :, None]) | (np.abs(bend) < 1e-15)

    rk = np.abs(np.hypot(*np.moveaxis(O - Bk[:, :, None], -1, 0)) - l)  # the third chain's misfit
    ok = valid[..., None] & bends_as_mode(Bi, I) & bends_as_mode(Bj, J)
    rk = np.where(ok, rk, np.inf)
    sign = np.argmin(rk, axis=2)  # the assembly the redundant chain confirms (ties: the first)
    rows, pairs = np.arange(n)[:, None], np.arange(3)[None, :]
    chosen, res = O[rows, pairs, sign], rk[rows, pairs, sign]  # (N, 3, 2), (N, 3)
    ri, rj = chosen - Bi, chosen - Bj
    # distal links Lb_i, Lb_j: conditioning |sin| of the angle between them
    quality = np.where(
        np.isfinite(res), np.abs(ri[..., 0] * rj[..., 1] - ri[..., 1] * rj[..., 0]) / (l * l), -1.0
    )
    pick = np.argmax(quality, axis=1)  # the best-conditioned pair (ties: the first)
    best_q, best_o, best_r = quality[np.arange(n), pick], chosen[np.arange(n), pick], res[np.arange(n), pick]
    best_pair = np.array(PAIRS)[pick]
    where = "" if single else " at sample {m}"
    if np.any(best_q < 0):
        m = int(np.argmax(best_q < 0))
        raise WorkspaceError(
            f"active angles {ta[m].round(9)} rad{where.format(m=m)} do not close any loop in working "
            f"modes {modes}: every pair of elbows is more than 2 l={params.reach:.9g} m apart, or "
            f"bends a chain against its mode",
            reach=params.reach,
            sample=None if single else m,
        )
    if np.any(best_q < 1e-9):
        m = int(np.argmin(best_q))
        raise SingularityError(
            f"active angles {ta[m].round(9)} rad{where.format(m=m)} put all distal links parallel "
            f"(direct singularity): the end-effector is not determined",
            chains=(1, 2, 3),
            measure=float(best_q[m]),
            tolerance=1e-9,
        )
    rel = best_o[:, None, :] - B  # (N, 3, 2)
    tb = np.arctan2(rel[..., 1], rel[..., 0])
    theta = np.concatenate([ta, ta + wrap(tb - ta)], axis=1)
    if single:
        return ForwardKinematics(
            best_o[0], theta[0], float(best_r[0]), (int(best_pair[0, 0]), int(best_pair[0, 1]))
        )
    return ForwardKinematics(best_o, theta, best_r, best_pair)
