"""Per-sample dynamics and constraint elimination of the closed chain, from :class:`gpm.Robot`.

Every function takes N samples at once, theta, dtheta, ddtheta (N, 6) [rad, rad/s, rad/s^2] in the
paper's absolute angles (SPEC.md section 1), and evaluates the robot's own model sample by sample:
D = M ddtheta + C dtheta by Pinocchio's RNEA (:meth:`gpm.Robot.inverse_dynamics`), M by its CRBA,
the paper's P of eq 22 (the matrix of :meth:`gpm.Robot.projector`, batched by :func:`projectors`),
and the velocity map G (dtheta = G dp, A G = 0) of :func:`gpm.kinematics.velocity_map` (analytic,
batched).

Constraint forces A^T lambda are eliminated by a left factor whose null space is range(A^T).
Two such factors are offered:

- the paper's oblique projector P of eq 22 (6 rows per sample, rank 2), and
- the *motor-space basis* B = L^-1 G^T (2 rows per sample), with L L^T = G_a^T G_a (Cholesky),
  G_a = G[:3]. Its active block B_a = L^-1 G_a^T has orthonormal rows, spanning the command
  directions that produce motion; the remaining direction n (G_a^T n = 0) is the internal force of
  the redundant actuation, which no motion reveals. Since range(P^T) = null(A) = range(G),
  P x = 0 if and only if B x = 0: both give the same equations (eq 24); they only weight them
  differently in least squares. With B, a residual of the projected commands is in counts per
  motor, and independent white noise on the three commands stays white (the ordinary
  least-squares estimate is then the best linear unbiased one).
"""

from __future__ import annotations

import numpy as np

from gpm import Robot, SingularityError
from gpm import kinematics as kin


def inverse_dynamics(robot: Robot, theta: np.ndarray, dtheta: np.ndarray, ddtheta: np.ndarray) -> np.ndarray:
    """D = M ddtheta + C dtheta (N, 6) [N m] of the open chains (eqs 15-17, the D of eq 24), by RNEA."""
    D = [robot.inverse_dynamics(*x) for x in zip(theta, dtheta, ddtheta, strict=True)]
    return np.array(D).reshape(-1, 6)


def mass_matrices(robot: Robot, theta: np.ndarray) -> np.ndarray:
    """M (N, 6, 6) [kg m^2] of eq 16 per sample, Pinocchio's CRBA (:meth:`gpm.Robot.mass_matrix`)."""
    return np.array([robot.mass_matrix(th) for th in theta]).reshape(-1, 6, 6)


def projectors(robot: Robot, theta: np.ndarray) -> np.ndarray:
    """The paper's P = I - A^T (A M^-1 A^T)^-1 A M^-1 (N, 6, 6) of eq 22, batched.

    Computed as P = M G (G^T M G)^-1 G^T, the same matrix: both are projectors (P^2 = P) whose null
    space is range(A^T) (P A^T = 0 from either form, since A G = 0 and G^T x = 0 iff x is in
    null(G^T) = range(A^T)) and whose range is M null(A) = M range(G) (P M g = M g for A g = 0);
    a projector is fixed by its range and null space. G is analytic and batched
    (:func:`gpm.kinematics.velocity_map`), so the only per-sample Pinocchio call is the CRBA;
    G^T M G (2x2) is positive definite wherever G is defined (G has rank 2: p is a function of
    theta).

    Raises:
        SingularityError: a chain is at an inverse singularity (G undefined) at some sample.
    """
    G = kin.velocity_map(robot.params, theta, robot.singular_tol)  # (N, 6, 2)
    MG = mass_matrices(robot, theta) @ G
    Gt = np.swapaxes(G, 1, 2)
    return MG @ np.linalg.solve(Gt @ MG, Gt)


def motion_basis(robot: Robot, theta: np.ndarray) -> np.ndarray:
    """B = L^-1 G^T (N, 2, 6) [-]: rows spanning range(G), the motions allowed by eq 18.

    L is the Cholesky factor of G_a^T G_a, so B[:, :, :3] = L^-1 G_a^T has orthonormal rows
    (module docstring). B A^T = 0 since A G = 0 (eq 20): B (M ddtheta + C dtheta - tau) = 0 holds
    without the constraint force, like P of eq 22.

    Raises:
        SingularityError: a chain is at an inverse singularity (G undefined), or G_a loses rank.
    """
    G = kin.velocity_map(robot.params, theta, robot.singular_tol)  # (N, 6, 2)
    Ga = G[:, :3]
    gram = np.swapaxes(Ga, 1, 2) @ Ga
    ev = np.linalg.eigvalsh(gram)
    if np.any(ev[:, 0] <= 1e-12 * ev[:, 1]):
        n = int(np.argmin(ev[:, 0] / ev[:, 1]))
        raise SingularityError(
            f"G_a has rank < 2 at sample {n} (all distal links parallel), theta={theta[n].round(9)}",
            chains=(1, 2, 3),
            theta=theta[n],
        )
    L = np.linalg.cholesky(gram)
    return np.linalg.solve(L, np.swapaxes(G, 1, 2))
