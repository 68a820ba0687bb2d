"""The paper's model in closed form, written from SPEC.md alone: the tests' independent truth.

Plain numpy, one pose at a time. It never imports :mod:`gpm.kinematics` nor calls a
:class:`gpm.Robot` method; it reads only the numbers of a :class:`gpm.RobotParams` (base points,
length l, Table 1 link data). Angles are the paper's absolute angles
theta = [ta1, ta2, ta3, tb1, tb2, tb3] [rad] (SPEC.md section 1).

API (``params`` is a RobotParams; ``theta``, ``dtheta`` (6,); ``p`` (2,)):
    chain_constants(params) -> (3, 3) rows (alpha_i, beta_i, gamma_i)        eqs 9, 14
    mass_matrix(params, theta) -> M (6, 6)                                   eqs 12, 16
    coriolis(params, theta, dtheta) -> C (6, 6)                              eqs 13, 17
    H(params, theta) -> (4,)                                                 eq 18
    A(params, theta) -> (4, 6)                                               eq 20
    dA_dtheta_times(params, theta, dtheta) -> dA/dt dtheta (4,)              eq 20, d/dt
    tips(params, theta) -> (3, 2) end points of the three chains             eq 4
    ik(params, p, modes=(1, 1, 1)) -> theta (6,)                             eqs 1-4
    ik_active_jacobian(params, p, modes=(1, 1, 1)) -> d ta / d p (3, 2)      eq 1, d/dp
    velocity_map(params, theta) -> G (6, 2), A G = 0, d tip_1 / dtheta G = I  eqs 4, 20
    kkt_forward_dynamics(params, theta, dtheta, tau) -> (ddtheta (6,), lambda (4,))  eqs 15, 18
    projector(params, theta) -> P (6, 6)                                     eq 22
    angle_diff(a, b) -> a - b folded into (-pi, pi]
"""

from __future__ import annotations

import math

import numpy as np


def chain_constants(params) -> np.ndarray:
    """(alpha_i, beta_i, gamma_i) per chain [kg m^2], eqs 9 and 14, from Table 1 directly.

    alpha = Ja + ma ra^2 + mb l^2,  beta = Jb + mb rb^2,  gamma = mb l rb.
    """
    l = params.length
    out = np.empty((3, 3))
    for i in range(3):
        ma, ra, Ja = params.links_a[i].mass, params.links_a[i].com, params.links_a[i].inertia
        mb, rb, Jb = params.links_b[i].mass, params.links_b[i].com, params.links_b[i].inertia
        out[i] = (Ja + ma * ra**2 + mb * l**2, Jb + mb * rb**2, mb * l * rb)
    return out


def mass_matrix(params, theta) -> np.ndarray:
    """M(theta) [kg m^2], eq 16: diag(alpha, beta), M[i, 3+i] = gamma_i cos(ta_i - tb_i) (eq 12)."""
    th = np.asarray(theta, dtype=float)
    M = np.zeros((6, 6))
    for i, (alpha, beta, gamma) in enumerate(chain_constants(params)):
        M[i, i] = alpha
        M[3 + i, 3 + i] = beta
        M[i, 3 + i] = M[3 + i, i] = gamma * math.cos(th[i] - th[3 + i])
    return M


def coriolis(params, theta, dtheta) -> np.ndarray:
    """C(theta, dtheta) [kg m^2/s], eq 17 built from eq 13 per chain.

    C[i, 3+i] = gamma_i sin(ta_i - tb_i) dtb_i,  C[3+i, i] = -gamma_i sin(ta_i - tb_i) dta_i.
    """
    th = np.asarray(theta, dtype=float)
    dth = np.asarray(dtheta, dtype=float)
    C = np.zeros((6, 6))
    for i, (_, _, gamma) in enumerate(chain_constants(params)):
        s = gamma * math.sin(th[i] - th[3 + i])
        C[i, 3 + i] = s * dth[3 + i]
        C[3 + i, i] = -s * dth[i]
    return C


def tips(params, theta) -> np.ndarray:
    """End points A_i + l e(ta_i) + l e(tb_i) of the three chains (3, 2) [m] (eq 4)."""
    th = np.asarray(theta, dtype=float)
    l = params.length
    return np.array(
        [
            [
                params.base[i][0] + l * math.cos(th[i]) + l * math.cos(th[3 + i]),
                params.base[i][1] + l * math.sin(th[i]) + l * math.sin(th[3 + i]),
            ]
            for i in range(3)
        ]
    )


def H(params, theta) -> np.ndarray:
    """Loop closure H(theta) (4,) [m], eq 18: tip 1 - tip 2, tip 1 - tip 3."""
    t = tips(params, theta)
    return np.concatenate([t[0] - t[1], t[0] - t[2]])


def A(params, theta) -> np.ndarray:
    """A(theta) = dH/dtheta (4, 6) [m/rad], eq 20 entry by entry."""
    l = params.length
    sa1, sa2, sa3, sb1, sb2, sb3 = np.sin(np.asarray(theta, dtype=float))
    ca1, ca2, ca3, cb1, cb2, cb3 = np.cos(np.asarray(theta, dtype=float))
    return l * np.array(
        [
            [-sa1, sa2, 0.0, -sb1, sb2, 0.0],
            [ca1, -ca2, 0.0, cb1, -cb2, 0.0],
            [-sa1, 0.0, sa3, -sb1, 0.0, sb3],
            [ca1, 0.0, -ca3, cb1, 0.0, -cb3],
        ]
    )


def dA_dtheta_times(params, theta, dtheta) -> np.ndarray:
    """(d/dt A) dtheta (4,) [m/s^2]: d^2 H / dt^2 = A ddtheta + dA dtheta (eq 18 twice in t).

    Each tip moves as A_i + l e(ta_i) + l e(tb_i); its acceleration's velocity-product part is
    -l (e(ta_i) dta_i^2 + e(tb_i) dtb_i^2).
    """
    th = np.asarray(theta, dtype=float)
    dth = np.asarray(dtheta, dtype=float)
    l = params.length
    cent = [
        -l
        * (
            np.array([math.cos(th[i]), math.sin(th[i])]) * dth[i] ** 2
            + np.array([math.cos(th[3 + i]), math.sin(th[3 + i])]) * dth[3 + i] ** 2
        )
        for i in range(3)
    ]
    return np.concatenate([cent[0] - cent[1], cent[0] - cent[2]])


def ik(params, p, modes=(1, 1, 1)) -> np.ndarray:
    """theta (6,) [rad] of point p [m], eqs 1-4; tb_i in (-pi, pi] (eq 3).

    ta_i = atan2(y - ya_i, x - xa_i) + m_i arccos(d_i / 2l), m_i = +1 the paper's mode.
    """
    x, y = float(p[0]), float(p[1])
    l = params.length
    theta = np.empty(6)
    for i in range(3):
        xa, ya = params.base[i]
        d = math.hypot(x - xa, y - ya)  # eq 2
        if d > 2.0 * l:
            raise ValueError(f"closed_form.ik: {p} is beyond the reach of chain {i + 1}")
        ta = math.atan2(y - ya, x - xa) + modes[i] * math.acos(d / (2.0 * l))  # eq 1
        xb, yb = xa + l * math.cos(ta), ya + l * math.sin(ta)  # eq 4
        theta[i] = ta
        theta[3 + i] = math.atan2(y - yb, x - xb)  # eq 3
    return theta


def ik_active_jacobian(params, p, modes=(1, 1, 1)) -> np.ndarray:
    """d ta_i / d p (3, 2) [rad/m]: eq 1 differentiated with respect to p = (x, y).

    With r = p - A_i and d = |r|: d atan2(ry, rx) = (-ry, rx) / d^2 and
    d arccos(d / 2l) = -(r / d) / (2 l sqrt(1 - (d / 2l)^2)).
    """
    l = params.length
    out = np.empty((3, 2))
    for i in range(3):
        r = np.asarray(p, dtype=float) - np.asarray(params.base[i])
        d = math.hypot(*r)
        u = d / (2.0 * l)
        out[i] = np.array([-r[1], r[0]]) / d**2 - modes[i] * (r / d) / (2.0 * l * math.sqrt(1.0 - u * u))
    return out


def velocity_map(params, theta) -> np.ndarray:
    """G (6, 2) [rad/m]: the joint velocities with A dtheta = 0 whose tip 1 moves by dp.

    Solves [A; d tip_1 / d theta] G = [0; I] (eqs 4, 20), a different route from per-chain inverses.
    """
    l = params.length
    th = np.asarray(theta, dtype=float)
    J1 = np.zeros((2, 6))
    J1[:, 0] = l * np.array([-math.sin(th[0]), math.cos(th[0])])
    J1[:, 3] = l * np.array([-math.sin(th[3]), math.cos(th[3])])
    K = np.vstack([A(params, th), J1])
    rhs = np.vstack([np.zeros((4, 2)), np.eye(2)])
    return np.linalg.solve(K, rhs)


def kkt_forward_dynamics(params, theta, dtheta, tau) -> tuple[np.ndarray, np.ndarray]:
    """ddtheta [rad/s^2] and lambda [N] of eq 15 (no friction) with eq 18 twice differentiated.

    [[M, -A^T], [A, 0]] [ddtheta; lambda] = [tau - C dtheta; -dA dtheta], tau (6,) [N m]
    (or (3,) active torques, padded with the passive zeros).
    """
    tau6 = np.zeros(6)
    tau = np.asarray(tau, dtype=float)
    tau6[: tau.size] = tau
    M = mass_matrix(params, theta)
    C = coriolis(params, theta, dtheta)
    Ac = A(params, theta)
    K = np.block([[M, -Ac.T], [Ac, np.zeros((4, 4))]])
    rhs = np.concatenate(
        [tau6 - C @ np.asarray(dtheta, dtype=float), -dA_dtheta_times(params, theta, dtheta)]
    )
    sol = np.linalg.solve(K, rhs)
    return sol[:6], sol[6:]


def projector(params, theta) -> np.ndarray:
    """P = I - A^T (A M^-1 A^T)^-1 A M^-1 (eq 22)."""
    M = mass_matrix(params, theta)
    Ac = A(params, theta)
    Minv = np.linalg.inv(M)
    return np.eye(6) - Ac.T @ np.linalg.inv(Ac @ Minv @ Ac.T) @ Ac @ Minv


def angle_diff(a, b) -> np.ndarray:
    """a - b folded into (-pi, pi] [rad], to compare angles defined modulo 2 pi."""
    d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    return np.pi - np.mod(np.pi - d, 2.0 * np.pi)
