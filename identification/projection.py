"""The paper's dynamic model and its constraint projection, batched over samples (numpy).

Every function takes N samples at once: theta, dtheta, ddtheta (N, 6) [rad, rad/s, rad/s^2] in the
paper's absolute angles (SPEC.md section 1). The formulas are those of SPEC.md section 3, written
entry by entry from the lumped constants (alpha_i, beta_i, gamma_i) of eqs 9 and 14, so that a
whole log is processed without a Python loop over samples.

Constraint forces A^T lambda are eliminated by a left factor whose null space is range(A^T).
Two such factors are offered:

- the paper's oblique projector P of eq 22 (6 rows per sample, rank 2), and
- the *motor-space basis* B = L^-1 G^T (2 rows per sample), with G the velocity map
  (dtheta = G dp, A G = 0) and L L^T = G_a^T G_a (Cholesky), G_a = G[:3]. Its active block
  B_a = L^-1 G_a^T has orthonormal rows, spanning the command directions that produce motion; the
  remaining direction n (G_a^T n = 0) is the internal force of the redundant actuation, which no
  motion reveals. Since range(P^T) = null(A) = range(G), P x = 0 if and only if B x = 0: both give
  the same equations (eq 24); they only weight them differently in least squares. With B, a residual
  of the projected commands is in counts per motor, and independent white noise on the three
  commands stays white (the ordinary least-squares estimate is then the best linear unbiased one).
"""

from __future__ import annotations

import numpy as np

from gpm import kinematics as kin
from gpm.errors import SingularityError
from gpm.params import RobotParams


def _constants(params: RobotParams) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    c = np.asarray(params.chain_constants())  # (3, 3): alpha, beta, gamma (eqs 9, 14)
    return c[:, 0], c[:, 1], c[:, 2]


def mass_matrices(params: RobotParams, theta: np.ndarray) -> np.ndarray:
    """M(theta) (N, 6, 6) [kg m^2], eq 16: diag(alpha, beta), M[i, 3+i] = gamma_i cos(ta_i - tb_i)."""
    alpha, beta, gamma = _constants(params)
    n = theta.shape[0]
    M = np.zeros((n, 6, 6))
    idx = np.arange(3)
    M[:, idx, idx] = alpha
    M[:, 3 + idx, 3 + idx] = beta
    off = gamma * np.cos(theta[:, :3] - theta[:, 3:])
    M[:, idx, 3 + idx] = off
    M[:, 3 + idx, idx] = off
    return M


def inverse_dynamics(
    params: RobotParams, theta: np.ndarray, dtheta: np.ndarray, ddtheta: np.ndarray
) -> np.ndarray:
    """D = M ddtheta + C dtheta (N, 6) [N m] of the open chains, eqs 12, 13 (the D of eq 24).

    Per chain: D_a = alpha ddta + gamma cos(ta - tb) ddtb + gamma sin(ta - tb) dtb^2,
    D_b = gamma cos(ta - tb) ddta + beta ddtb - gamma sin(ta - tb) dta^2.
    """
    alpha, beta, gamma = _constants(params)
    diff = theta[:, :3] - theta[:, 3:]
    gc, gs = gamma * np.cos(diff), gamma * np.sin(diff)
    dta, dtb = dtheta[:, :3], dtheta[:, 3:]
    ddta, ddtb = ddtheta[:, :3], ddtheta[:, 3:]
    D = np.empty_like(theta)
    D[:, :3] = alpha * ddta + gc * ddtb + gs * dtb**2
    D[:, 3:] = gc * ddta + beta * ddtb - gs * dta**2
    return D


def constraint_jacobians(params: RobotParams, theta: np.ndarray) -> np.ndarray:
    """A(theta) = dH/dtheta (N, 4, 6) [m/rad], eq 20."""
    l = params.length
    s, c = l * np.sin(theta), l * np.cos(theta)
    A = np.zeros((theta.shape[0], 4, 6))
    for row, k in ((0, 1), (2, 2)):  # rows (0, 1): tip 1 - tip 2; rows (2, 3): tip 1 - tip 3
        A[:, row, [0, 3]] = -s[:, [0, 3]]
        A[:, row + 1, [0, 3]] = c[:, [0, 3]]
        A[:, row, [k, 3 + k]] = s[:, [k, 3 + k]]
        A[:, row + 1, [k, 3 + k]] = -c[:, [k, 3 + k]]
    return A


def projectors(params: RobotParams, theta: np.ndarray) -> np.ndarray:
    """The paper's P = I - A^T (A M^-1 A^T)^-1 A M^-1 (N, 6, 6), eq 22.

    Raises:
        SingularityError: A M^-1 A^T is singular (two chains at an inverse singularity).
    """
    M = mass_matrices(params, theta)
    A = constraint_jacobians(params, theta)
    MinvAt = np.linalg.solve(M, np.swapaxes(A, 1, 2))  # (N, 6, 4)
    S = A @ MinvAt
    cond = np.linalg.cond(S)
    if np.any(cond > 1e12):
        n = int(np.argmax(cond))
        raise SingularityError(
            f"A M^-1 A^T is singular (cond={cond[n]:.3g}) at sample {n}, theta={theta[n].round(9)}"
        )
    return np.eye(6) - np.swapaxes(A, 1, 2) @ np.linalg.solve(S, np.swapaxes(MinvAt, 1, 2))


def motion_basis(params: RobotParams, theta: np.ndarray, singular_tol: float = 1e-6) -> np.ndarray:
    """B = L^-1 G^T (N, 2, 6) [-]: rows spanning range(G), the motions allowed by eq 18.

    L is the Cholesky factor of G_a^T G_a, so B[:, :, :3] = L^-1 G_a^T has orthonormal rows
    (module docstring). B A^T = 0 since A G = 0 (eq 20): B (M ddtheta + C dtheta - tau) = 0 holds
    without the constraint force, like P of eq 22.

    Raises:
        SingularityError: a chain is at an inverse singularity (G undefined), or G_a loses rank.
    """
    G = kin.velocity_map(params, theta, singular_tol)  # (N, 6, 2)
    Ga = G[:, :3]
    gram = np.swapaxes(Ga, 1, 2) @ Ga
    ev = np.linalg.eigvalsh(gram)
    if np.any(ev[:, 0] <= 1e-12 * ev[:, 1]):
        n = int(np.argmin(ev[:, 0] / ev[:, 1]))
        raise SingularityError(
            f"G_a has rank < 2 at sample {n} (all distal links parallel), theta={theta[n].round(9)}"
        )
    L = np.linalg.cholesky(gram)
    return np.linalg.solve(L, np.swapaxes(G, 1, 2))
