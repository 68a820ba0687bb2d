"""Inertial-parameter regressor of the closed chain, and its base (identifiable) parameters.

Pinocchio's joint-torque regressor Y(q, v, a) (nv x 10 n_bodies) satisfies Y pi = RNEA(q, v, a)
for the standard parameters pi_j = [m, mx, my, mz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz] of each body j
(mass, first moments m c, inertia about the joint frame's origin: ``Inertia.toDynamicParameters``).
In the paper's coordinates (q = T theta, tau = T^T tau_q, :mod:`gpm.robot`), D = T^T Y pi, and the
constraint forces vanish under the motor-space basis B (:mod:`identification.projection`): the
closed chain's *projected regressor* is B T^T Y (2 x 60 per sample).

Base parameters (Gautier 1991, "Numerical calculation of the base inertial parameters of robots",
J. Robotic Systems 8(4); Khalil and Dombre, "Modeling, Identification and Control of Robots",
ch. 12): the projected regressor of random constraint-consistent states is stacked, its columns
(scaled to unit norm) are taken in a fixed order, and a column is kept if its distance to the span
of the kept ones (|R_jj| of a QR factorization without pivoting) exceeds a tolerance; the others are
exact combinations W_dep = W_base beta. Then W pi = W_base (pi_base + beta pi_dep): each base
parameter is one kept parameter plus the dependent ones it absorbs. The order (per body Izz, mx,
my, m, then the rest; bodies La1, Lb1, La2, ...) makes the familiar regroupings appear, e.g.
Izz_La1 + l^2 m_Lb1 = alpha_1 of eq 9.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from gpm import Robot, WorkspaceError
from gpm import kinematics as kin
from identification import projection

FIELDS = ("m", "mx", "my", "mz", "Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz")
"""Pinocchio's order of a body's ten standard parameters [kg, kg m, kg m^2]."""

_PRIORITY = (9, 1, 2, 0, 3, 4, 5, 6, 7, 8)  # Izz, mx, my, m, then mz and the other inertias

BASE_TOL = 1e-8
"""A unit-norm column is dependent when its distance to the span of the kept ones is below this."""


def body_names(robot: Robot) -> list[str]:
    """Name of the body moved by each joint 1..njoints (the URDF link, e.g. "La1")."""
    names = []
    for j in range(1, robot.model.njoints):
        frames = [f.name for f in robot.model.frames if f.type == pin.FrameType.BODY and f.parentJoint == j]
        names.append(frames[0] if frames else robot.model.names[j])
    return names


def standard_names(robot: Robot) -> list[str]:
    """The 10 n_bodies standard parameter names, e.g. "m_La1", "Izz_Lb3", in Pinocchio's order."""
    return [f"{field}_{body}" for body in body_names(robot) for field in FIELDS]


def standard_parameters(robot: Robot) -> np.ndarray:
    """pi (10 n_bodies,) of the robot's model (Table 1 for the GPM2002) [kg, kg m, kg m^2]."""
    return np.concatenate(
        [robot.model.inertias[j].toDynamicParameters() for j in range(1, robot.model.njoints)]
    )


def joint_regressor(robot: Robot, theta: np.ndarray, dtheta: np.ndarray, ddtheta: np.ndarray) -> np.ndarray:
    """T^T Y (N, 6, 10 n_bodies): D = T^T Y pi in paper coordinates [N m per unit parameter]."""
    q, v, a = (
        np.atleast_2d(robot.to_q(theta)),
        np.atleast_2d(robot.to_q(dtheta)),
        np.atleast_2d(robot.to_q(ddtheta)),
    )
    model, data = robot.model, robot.data
    n, c = theta.shape[0], 10 * (model.njoints - 1)
    Y = np.empty((n, model.nv, c))
    for k in range(n):
        Y[k] = pin.computeJointTorqueRegressor(model, data, q[k], v[k], a[k])
    # each column is a generalized force: tau = T^T tau_q, column by column
    return robot.tau_from_pin(Y.transpose(0, 2, 1).reshape(-1, model.nv)).reshape(n, c, 6).transpose(0, 2, 1)


def projected_regressor(
    robot: Robot,
    theta: np.ndarray,
    dtheta: np.ndarray,
    ddtheta: np.ndarray,
    columns: np.ndarray | None = None,
    chunk: int = 2048,
) -> np.ndarray:
    """B T^T Y (N, 2, c): the closed chain's inertial regressor, ``columns`` of it (default all).

    Computed by chunks of samples so that memory stays proportional to N c.
    """
    n = theta.shape[0]
    ncol = 10 * (robot.model.njoints - 1) if columns is None else len(columns)
    out = np.empty((n, 2, ncol))
    for s in range(0, n, chunk):
        e = min(n, s + chunk)
        Y = joint_regressor(robot, theta[s:e], dtheta[s:e], ddtheta[s:e])
        if columns is not None:
            Y = Y[:, :, columns]
        B = projection.motion_basis(robot, theta[s:e])
        out[s:e] = B @ Y
    return out


def random_states(
    robot: Robot, n: int, seed: int = 0, min_sine: float = 0.3
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """n random constraint-consistent states: points in the workspace, random dp, ddp (eqs 1-4)."""
    rng = np.random.default_rng(seed)
    base = np.asarray(robot.params.base)
    centre, radius = base.mean(axis=0), robot.params.length
    pts: list[np.ndarray] = []
    while len(pts) < n:
        p = centre + rng.uniform(-radius, radius, size=(4 * n, 2))
        for x in p:
            try:
                th = robot.inverse_kinematics(x)
            except WorkspaceError:
                continue
            if (
                np.min(np.abs(kin.chain_sines(th[None]))) > min_sine
                and robot.singularity(th).cond_active < 10
            ):
                pts.append(x)
            if len(pts) == n:
                break
    p = np.array(pts)
    jt = robot.joint_trajectory(p, rng.normal(0, 0.3, (n, 2)), rng.normal(0, 3.0, (n, 2)))
    return jt.theta, jt.dtheta, jt.ddtheta


@dataclass(frozen=True, eq=False)
class BaseParameters:
    """The identifiable combinations of the standard parameters for the closed chain.

    Attributes:
        names: Standard parameter names (n,).
        base: Indices of the kept parameters (r,), in the reduction order.
        dependent: Indices of the others (n - r,).
        beta: (r, n - r): base_j = pi[base_j] + sum_k beta[j, k] pi[dependent_k].
        unseen: Indices of parameters with no effect at all (zero regressor column).
        tol: Tolerance used (:data:`BASE_TOL`).
        gap: (smallest |R_jj| kept, largest |R_jj| dropped): a wide gap means an unambiguous rank.
    """

    names: tuple[str, ...]
    base: np.ndarray
    dependent: np.ndarray
    beta: np.ndarray
    unseen: np.ndarray
    tol: float
    gap: tuple[float, float]

    def __len__(self) -> int:
        return int(self.base.shape[0])

    def of(self, pi: np.ndarray) -> np.ndarray:
        """Base parameter values (r,) of standard parameters pi (n,)."""
        pi = np.asarray(pi, dtype=float)
        return pi[self.base] + self.beta @ pi[self.dependent]

    def expand(self, pi_base: np.ndarray) -> np.ndarray:
        """A standard vector (n,) with these base values (dependents zero): same projected torques."""
        out = np.zeros(len(self.names))
        out[self.base] = pi_base
        return out

    def combinations(self, digits: int = 6) -> list[str]:
        """Each base parameter as text, e.g. "Izz_La1 + 0.059536*m_Lb1"."""
        out = []
        for j, b in enumerate(self.base):
            text = self.names[b]
            for k, d in enumerate(self.dependent):
                c = self.beta[j, k]
                if c != 0.0:
                    text += f" {'+' if c > 0 else '-'} {abs(c):.{digits}g}*{self.names[d]}"
            out.append(text)
        return out


def base_parameters(
    robot: Robot, n_samples: int = 60, seed: int = 0, tol: float = BASE_TOL
) -> BaseParameters:
    """Base parameters of the closed chain from random states (module docstring)."""
    names = tuple(standard_names(robot))
    theta, dtheta, ddtheta = random_states(robot, n_samples, seed)
    W = projected_regressor(robot, theta, dtheta, ddtheta).reshape(2 * n_samples, -1)
    nb = robot.model.njoints - 1
    order = np.array([10 * j + f for j in range(nb) for f in _PRIORITY])
    norms = np.linalg.norm(W, axis=0)
    scale = max(float(norms.max()), 1e-300)
    unseen = np.flatnonzero(norms <= 1e-12 * scale)
    seen = np.array([c for c in order if c not in set(unseen)])
    R = np.linalg.qr(W[:, seen] / norms[seen], mode="r")
    rdiag = np.abs(np.diag(R))
    keep = rdiag > tol
    base, dep_seen = seen[keep], seen[~keep]
    dependent = np.concatenate([dep_seen, unseen]).astype(int)
    beta = np.zeros((base.size, dependent.size))
    if dep_seen.size:
        sol = np.linalg.lstsq(W[:, base], W[:, dep_seen], rcond=None)[0]
        sol[np.abs(sol) < 1e-9 * max(1.0, float(np.abs(sol).max()))] = 0.0
        beta[:, : dep_seen.size] = sol
    gap = (float(rdiag[keep].min()), float(rdiag[~keep].max()) if np.any(~keep) else 0.0)
    return BaseParameters(names, base, dependent, beta, unseen, tol, gap)
