"""The baseline of the benchmarks: the paper's closed-form model, hand-written in plain numpy.

What a competent user would write for one sample without Pinocchio, straight from SPEC.md:
the lumped chain constants (eqs 9, 14), M (eq 16), C (eq 17), the loop closure H (eq 18) and its
Jacobian A (eq 20), the constrained forward dynamics as one KKT solve (eqs 15 and 18 twice
differentiated), the closed-form IK (eqs 1-4, and its time derivatives for the desired joint
motion) and the paper's augmented PD (eqs 30-33) with the board gains. Scalars from :mod:`math`
and small arrays; nothing is shared with :mod:`gpm.kinematics`, :class:`gpm.Robot` or the
:mod:`controllers` package (only the parameter records and the board's numbers are read).

Angles are the paper's absolute angles theta = [ta1, ta2, ta3, tb1, tb2, tb3] [rad]. Motor
commands, gains and friction are in board units (``gpm.units``: u = k tau, Table 2 with the
velocity in rad/s, Kd per rad/period).
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from gpm import GPM2002, TABLE2, Board, Friction, RobotParams


class ClosedFormModel:
    """Eqs 1-4 and 9-20 for one sample at a time.

    Args:
        params: Geometry and Table 1 link data; the GPM2002 by default.
    """

    def __init__(self, params: RobotParams = GPM2002) -> None:
        self.params = params
        l = self.l = float(params.length)
        self.base = tuple((float(x), float(y)) for x, y in params.base)
        # eqs 9, 14: alpha = Ja + ma ra^2 + mb l^2, beta = Jb + mb rb^2, gamma = mb l rb [kg m^2]
        self.alpha = tuple(a.inertia + a.mass * a.com**2 + b.mass * l * l for a, b in self._links())
        self.beta = tuple(b.inertia + b.mass * b.com**2 for _, b in self._links())
        self.gamma = tuple(b.mass * l * b.com for _, b in self._links())

    def _links(self) -> zip:
        return zip(self.params.links_a, self.params.links_b, strict=True)

    def mass_matrix(self, theta: npt.ArrayLike) -> np.ndarray:
        """M(theta) (6, 6) [kg m^2], eq 16: diag(alpha, beta), M[i, 3+i] = gamma_i cos(ta_i - tb_i)."""
        ta1, ta2, ta3, tb1, tb2, tb3 = theta
        a1, a2, a3 = self.alpha
        b1, b2, b3 = self.beta
        g1, g2, g3 = self.gamma
        m1, m2, m3 = g1 * math.cos(ta1 - tb1), g2 * math.cos(ta2 - tb2), g3 * math.cos(ta3 - tb3)
        return np.array(
            [
                [a1, 0.0, 0.0, m1, 0.0, 0.0],
                [0.0, a2, 0.0, 0.0, m2, 0.0],
                [0.0, 0.0, a3, 0.0, 0.0, m3],
                [m1, 0.0, 0.0, b1, 0.0, 0.0],
                [0.0, m2, 0.0, 0.0, b2, 0.0],
                [0.0, 0.0, m3, 0.0, 0.0, b3],
            ]
        )

    def coriolis_matrix(self, theta: npt.ArrayLike, dtheta: npt.ArrayLike) -> np.ndarray:
        """C(theta, dtheta) (6, 6) [kg m^2/s], eq 17 (eq 13 per chain).

        C[i, 3+i] = gamma_i sin(ta_i - tb_i) dtb_i,  C[3+i, i] = -gamma_i sin(ta_i - tb_i) dta_i.
        """
        ta1, ta2, ta3, tb1, tb2, tb3 = theta
        da1, da2, da3, db1, db2, db3 = dtheta
        g1, g2, g3 = self.gamma
        s1, s2, s3 = g1 * math.sin(ta1 - tb1), g2 * math.sin(ta2 - tb2), g3 * math.sin(ta3 - tb3)
        return np.array(
            [
                [0.0, 0.0, 0.0, s1 * db1, 0.0, 0.0],
                [0.0, 0.0, 0.0, 0.0, s2 * db2, 0.0],
                [0.0, 0.0, 0.0, 0.0, 0.0, s3 * db3],
                [-s1 * da1, 0.0, 0.0, 0.0, 0.0, 0.0],
                [0.0, -s2 * da2, 0.0, 0.0, 0.0, 0.0],
                [0.0, 0.0, -s3 * da3, 0.0, 0.0, 0.0],
            ]
        )

    def constraint_residual(self, theta: npt.ArrayLike) -> np.ndarray:
        """H(theta) (4,) [m], eq 18: tip of chain 1 minus tip 2, tip 1 minus tip 3."""
        l = self.l
        x, y = [], []
        for (xa, ya), ta, tb in zip(self.base, theta[:3], theta[3:], strict=True):
            x.append(xa + l * math.cos(ta) + l * math.cos(tb))
            y.append(ya + l * math.sin(ta) + l * math.sin(tb))
        return np.array([x[0] - x[1], y[0] - y[1], x[0] - x[2], y[0] - y[2]])

    def constraint_jacobian(self, theta: npt.ArrayLike) -> np.ndarray:
        """A(theta) = dH/dtheta (4, 6) [m/rad], eq 20."""
        ta1, ta2, ta3, tb1, tb2, tb3 = theta
        l = self.l
        sa1, sa2, sa3 = l * math.sin(ta1), l * math.sin(ta2), l * math.sin(ta3)
        sb1, sb2, sb3 = l * math.sin(tb1), l * math.sin(tb2), l * math.sin(tb3)
        ca1, ca2, ca3 = l * math.cos(ta1), l * math.cos(ta2), l * math.cos(ta3)
        cb1, cb2, cb3 = l * math.cos(tb1), l * math.cos(tb2), l * math.cos(tb3)
        return np.array(
            [
                [-sa1, sa2, 0.0, -sb1, sb2, 0.0],
                [ca1, -ca2, 0.0, cb1, -cb2, 0.0],
                [-sa1, 0.0, sa3, -sb1, 0.0, sb3],
                [ca1, 0.0, -ca3, cb1, 0.0, -cb3],
            ]
        )

    def forward_dynamics(
        self, theta: npt.ArrayLike, dtheta: npt.ArrayLike, tau_a: npt.ArrayLike
    ) -> np.ndarray:
        """Constrained accelerations ddtheta (6,) [rad/s^2] under active torques tau_a (3,) [N m].

        One KKT solve of eq 15 (no friction, passive torques zero) with eq 18 differentiated
        twice, A ddtheta = -dA dtheta, where the velocity-product part of tip i's acceleration is
        -l (e(ta_i) dta_i^2 + e(tb_i) dtb_i^2) (eq 4 differentiated twice):

            [[M, -A^T], [A, 0]] [ddtheta; lambda] = [tau - C dtheta; -dA dtheta].
        """
        l = self.l
        M = self.mass_matrix(theta)
        C = self.coriolis_matrix(theta, dtheta)
        A = self.constraint_jacobian(theta)
        cx, cy = [], []
        for ta, tb, da, db in zip(theta[:3], theta[3:], dtheta[:3], dtheta[3:], strict=True):
            cx.append(-l * (math.cos(ta) * da * da + math.cos(tb) * db * db))
            cy.append(-l * (math.sin(ta) * da * da + math.sin(tb) * db * db))
        K = np.zeros((10, 10))
        K[:6, :6] = M
        K[:6, 6:] = -A.T
        K[6:, :6] = A
        rhs = np.empty(10)
        rhs[:3] = tau_a
        rhs[3:6] = 0.0
        rhs[:6] -= C @ np.asarray(dtheta, dtype=float)
        rhs[6:] = (cx[1] - cx[0], cy[1] - cy[0], cx[2] - cx[0], cy[2] - cy[0])
        return np.linalg.solve(K, rhs)[:6]

    def inverse_kinematics(self, p: npt.ArrayLike) -> np.ndarray:
        """theta (6,) [rad] of the point p (2,) [m], eqs 1-4 in the paper's working mode (+ arccos)."""
        x, y = float(p[0]), float(p[1])
        l = self.l
        theta = np.empty(6)
        for i, (xa, ya) in enumerate(self.base):
            d = math.hypot(x - xa, y - ya)  # eq 2
            ta = math.atan2(y - ya, x - xa) + math.acos(d / (2.0 * l))  # eq 1
            theta[i] = ta
            theta[3 + i] = math.atan2(y - ya - l * math.sin(ta), x - xa - l * math.cos(ta))  # eqs 3, 4
        return theta

    def joint_motion(
        self, p: npt.ArrayLike, dp: npt.ArrayLike, ddp: npt.ArrayLike
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """theta [rad], dtheta [rad/s], ddtheta [rad/s^2] (6,) of an end-effector sample.

        Each chain's tip A_i + l e(ta_i) + l e(tb_i) = p (eq 4) differentiated: J_i [dta_i, dtb_i] = dp
        with J_i = l [e'(ta_i), e'(tb_i)], det J_i = l^2 sin(tb_i - ta_i), and
        J_i [ddta_i, ddtb_i] = ddp + l (e(ta_i) dta_i^2 + e(tb_i) dtb_i^2).
        """
        theta = self.inverse_kinematics(p)
        dx, dy = float(dp[0]), float(dp[1])
        ax, ay = float(ddp[0]), float(ddp[1])
        l = self.l
        dtheta, ddtheta = np.empty(6), np.empty(6)
        for i in range(3):
            ta, tb = theta[i], theta[3 + i]
            ca, sa, cb, sb = math.cos(ta), math.sin(ta), math.cos(tb), math.sin(tb)
            inv = 1.0 / (l * math.sin(tb - ta))
            da, db = (cb * dx + sb * dy) * inv, -(ca * dx + sa * dy) * inv
            rx = ax + l * (ca * da * da + cb * db * db)
            ry = ay + l * (sa * da * da + sb * db * db)
            dtheta[i], dtheta[3 + i] = da, db
            ddtheta[i], ddtheta[3 + i] = (cb * rx + sb * ry) * inv, -(ca * rx + sa * ry) * inv
        return theta, dtheta, ddtheta


class BaselineAPD:
    """The paper's augmented PD (eqs 30-33) as a controller ``(t, theta_a) -> commands [counts]``.

    u_i = Kp e_i + Kd de_i + k D_i + f_i (eq 31), e = ta_hat - ta (eq 30), de the per-sample
    difference of e [rad/period] (zero at the first sample), D_i the active rows of
    M ddtheta_hat + C dtheta_hat (eq 32) and f_i = d_i + sign(dta_hat_i) fs_i + fv_i dta_hat_i
    (eq 33, dta_hat in rad/s). The desired joint motion is tabulated on the control grid by
    :meth:`ClosedFormModel.joint_motion`; after the end the final pose is held at rest.

    ``matrices=False`` (default) evaluates eq 32 in scalars, using that M and C couple only ta_i
    with tb_i (eqs 16-17): D_i = alpha_i ddta_i + gamma_i (cos(ta_i - tb_i) ddtb_i
    + sin(ta_i - tb_i) dtb_i^2). ``matrices=True`` builds M and C (6x6) and takes their active rows.

    Args:
        trajectory: End-effector reference sampled at the board period (``t``, ``p``, ``dp``, ``ddp``).
        model: The closed-form model; default the GPM2002's.
        board: k [counts/(N m)] and period [s].
        friction: Nominal friction (board units), default Table 2.
        kp: Kp [counts/rad]; kd: Kd [counts/(rad/period)] (section 5.3).
        matrices: Evaluate eq 32 with the full matrices of eqs 16-17.
    """

    def __init__(
        self,
        trajectory: object,
        model: ClosedFormModel | None = None,
        board: Board | None = None,
        friction: Friction = TABLE2,
        kp: float = 800000.0,
        kd: float = 5000000.0,
        matrices: bool = False,
    ) -> None:
        self.model = ClosedFormModel() if model is None else model
        board = Board() if board is None else board
        self.k, self.period = float(board.k), float(board.period)
        self.kp, self.kd = float(kp), float(kd)
        self.fv, self.fs, self.fd = friction.fv, friction.fs, friction.d
        self.matrices = matrices
        t = np.asarray(trajectory.t, dtype=float)
        self.t0 = float(t[0])
        rows = [
            self.model.joint_motion(*s) for s in zip(trajectory.p, trajectory.dp, trajectory.ddp, strict=True)
        ]
        rows.append((rows[-1][0], np.zeros(6), np.zeros(6)))
        self.theta = [r[0].tolist() for r in rows]
        self.dtheta = [r[1].tolist() for r in rows]
        self.ddtheta = [r[2].tolist() for r in rows]
        self.last = len(rows) - 1
        self.reset()

    def reset(self) -> None:
        """Forget the previous sample."""
        self._t_prev: float | None = None
        self._e_prev = (0.0, 0.0, 0.0)

    def __call__(self, t: float, theta_a: npt.ArrayLike) -> np.ndarray:
        """Commands (3,) [counts] at t [s] from the measured active angles theta_a (3,) [rad]."""
        k = min(max(math.floor((t - self.t0) / self.period + 0.5), 0), self.last)
        ta1, ta2, ta3, tb1, tb2, tb3 = th = self.theta[k]
        va1, va2, va3, vb1, vb2, vb3 = dth = self.dtheta[k]
        aa1, aa2, aa3, ab1, ab2, ab3 = ddth = self.ddtheta[k]
        y1, y2, y3 = theta_a.tolist() if isinstance(theta_a, np.ndarray) else theta_a
        e1, e2, e3 = ta1 - y1, ta2 - y2, ta3 - y3  # eq 30
        t_prev = self._t_prev
        if t_prev is None:
            de1 = de2 = de3 = 0.0
        else:
            scale = self.period / (t - t_prev) if t > t_prev else 1.0
            p1, p2, p3 = self._e_prev
            de1, de2, de3 = (e1 - p1) * scale, (e2 - p2) * scale, (e3 - p3) * scale
        self._t_prev, self._e_prev = t, (e1, e2, e3)
        if self.matrices:  # eq 32 literally: active rows of M ddtheta + C dtheta (eqs 16-17)
            m = self.model
            D1, D2, D3 = (m.mass_matrix(th)[:3] @ ddth + m.coriolis_matrix(th, dth)[:3] @ dth).tolist()
        else:  # eq 32 with the sparsity of eqs 16-17: chain i couples ta_i and tb_i only
            (a1, a2, a3), (g1, g2, g3) = self.model.alpha, self.model.gamma
            cos, sin = math.cos, math.sin
            D1 = a1 * aa1 + g1 * (cos(ta1 - tb1) * ab1 + sin(ta1 - tb1) * vb1 * vb1)
            D2 = a2 * aa2 + g2 * (cos(ta2 - tb2) * ab2 + sin(ta2 - tb2) * vb2 * vb2)
            D3 = a3 * aa3 + g3 * (cos(ta3 - tb3) * ab3 + sin(ta3 - tb3) * vb3 * vb3)
        kp, kd, kk = self.kp, self.kd, self.k
        (fd1, fd2, fd3), (fs1, fs2, fs3), (fv1, fv2, fv3) = self.fd, self.fs, self.fv
        # eq 33: d + sign(dta_hat) fs + fv dta_hat, sign(0) = 0
        f1 = fd1 + (fs1 if va1 > 0.0 else -fs1 if va1 < 0.0 else 0.0) + fv1 * va1
        f2 = fd2 + (fs2 if va2 > 0.0 else -fs2 if va2 < 0.0 else 0.0) + fv2 * va2
        f3 = fd3 + (fs3 if va3 > 0.0 else -fs3 if va3 < 0.0 else 0.0) + fv3 * va3
        return np.array(  # eq 31
            (
                kp * e1 + kd * de1 + kk * D1 + f1,
                kp * e2 + kd * de2 + kk * D2 + f2,
                kp * e3 + kd * de3 + kk * D3 + f3,
            )
        )
