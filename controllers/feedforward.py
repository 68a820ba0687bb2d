"""The exact feed-forward equation of the redundantly actuated GPM2002, one sample at a time.

Multiplying the dynamics (eq 15) by the velocity map G (6x2, dtheta = G dp) eliminates the
constraint force, because A G = 0 (eq 20), and leaves the passive rows' zero torque implicit:

    G^T (M ddtheta + C dtheta) = G^T (tau - f) = G_a^T (tau_a - f_a)

with G_a the active rows 0..2 of G and f_a the active joints' friction (eq 23; the passive joints
have none). Every motor torque tau_a (3,) with

    G_a^T tau_a = b,   b = G^T D + G_a^T f_a,   D = M ddtheta_d + C dtheta_d              (FF)

makes the mechanism follow the desired motion exactly. These are 2 equations in 3 unknowns: the
solutions form the line tau_a = tau_p + s n, tau_p the minimum-norm solution, n the unit vector
of the null space of G_a^T (the internal-force direction: an antagonistic torque pattern that
produces no motion).

Null space in closed form. Row i of G_a is g_i = e(tb_i) / (l sin(tb_i - ta_i)), e(t) =
(cos t, sin t) (gpm.kinematics). The identity e(t1) sin(t3 - t2) + e(t2) sin(t1 - t3) +
e(t3) sin(t2 - t1) = 0 gives n_i ~ sin(tb_i - ta_i) c_i with c_i = sin(tb_k - tb_j), (i, j, k)
cyclic. The force that chain i's torque n_i applies on the end-effector, n_i g_i ~ c_i e(tb_i),
points from the elbow B_i to O when c_i > 0 (distal link Lb_i in compression) and back to B_i
when c_i < 0 (tension). Since sum_i c_i e(tb_i) = 0, the three c_i have one sign exactly when
the distal-link directions e(tb_i) positively span the plane, i.e. when O is inside the triangle
of the elbows B_1 B_2 B_3; outside it one c_i has the other sign (c_i changes sign where O
crosses the line B_j B_k, the distal links j and k parallel). n is oriented by sum_i c_i < 0:
a positive internal force s > 0 then pulls all three distal links when O is inside the elbow
triangle, and otherwise pulls two of them while compressing the third (313 of the 3425 samples
of circle-0.2, around the three sign changes of n_3). The preload uses this orientation
(:mod:`controllers.preload`).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from gpm import Robot
from gpm._validate import as_array
from gpm.board import TABLE2, Board, Friction
from gpm.errors import InputError
from gpm.kinematics import check_regular


class FeedForwardEquation(NamedTuple):
    """Equation (FF) at one sample: G_a^T tau_a = b, and its solution line tau_p + s n.

    Attributes:
        Ga: Active rows of the velocity map G (3, 2) [rad/m].
        b: Right-hand side G^T D + G_a^T f_a (2,) [N] (a force at the end-effector).
        n: Unit internal-force direction (3,), G_a^T n = 0, oriented by sum c_i < 0 (module doc).
        D: M ddtheta + C dtheta of the open chains (6,) [N m] (eq 32 uses D[:3]).
        friction: Nominal friction f_a of eq 33 at the desired velocity (3,) [N m].
        tau_p: Minimum 2-norm solution G_a (G_a^T G_a)^-1 b (3,) [N m], orthogonal to n.
    """

    Ga: np.ndarray
    b: np.ndarray
    n: np.ndarray
    D: np.ndarray
    friction: np.ndarray
    tau_p: np.ndarray

    def residual(self, tau_a: np.ndarray) -> float:
        """Distance of tau_a from the solution line tau_p + s n [N m] (zero iff tau_a satisfies FF).

        The smallest torque correction that would satisfy FF: with d = tau_a - tau_p, the part
        |d - (n . d) n| of d across the line, equal to |G_a (G_a^T G_a)^-1 (G_a^T tau_a - b)|.
        """
        d1, d2, d3 = (tau_a - self.tau_p).tolist()
        n1, n2, n3 = self.n.tolist()
        along = n1 * d1 + n2 * d2 + n3 * d3
        return math.hypot(d1 - along * n1, d2 - along * n2, d3 - along * n3)

    def interval(self, lower: np.ndarray, upper: np.ndarray, tol: float = 1e-12) -> tuple[float, float]:
        """Range [s_lo, s_hi] of the internal force s [N m] with lower <= tau_p + s n <= upper.

        Returns (inf, -inf), an empty interval, when no solution of FF is within the bounds
        (also when some lower_i > upper_i).
        A motor with |n_i| <= tol is not moved by s: it needs lower_i <= tau_p,i <= upper_i.
        """
        s_lo, s_hi = -math.inf, math.inf
        for tp, n, lo, hi in zip(
            self.tau_p.tolist(), self.n.tolist(), lower.tolist(), upper.tolist(), strict=True
        ):
            if lo > hi:
                return math.inf, -math.inf
            if abs(n) > tol:
                a, c = (lo - tp) / n, (hi - tp) / n
                s_lo, s_hi = max(s_lo, min(a, c)), min(s_hi, max(a, c))
            elif not (lo - 1e-12 * (1.0 + abs(lo)) <= tp <= hi + 1e-12 * (1.0 + abs(hi))):
                return math.inf, -math.inf
        # an interval of width ~ rounding (a failed motor pins s) counts as one point
        if s_lo > s_hi and s_lo - s_hi <= 1e-12 * (1.0 + abs(s_lo)):
            s_lo = s_hi = 0.5 * (s_lo + s_hi)
        return (s_lo, s_hi) if s_lo <= s_hi else (math.inf, -math.inf)


def equation_from_values(values: tuple[float, ...]) -> FeedForwardEquation:
    """The :class:`FeedForwardEquation` of the 23 numbers of :meth:`FeedForward.equation_values`:
    one buffer, six views (one allocation instead of six)."""
    buf = np.array(values)
    return FeedForwardEquation(
        buf[0:6].reshape(3, 2), buf[6:8], buf[8:11], buf[11:17], buf[17:20], buf[20:23]
    )


class FeedForward:
    """Evaluates equation (FF) of a nominal model: the controller's inverse dynamics.

    Holds its own Pinocchio data, so that it never disturbs a simulator using the same Robot.
    The hot paths (:meth:`equation_values`, :meth:`equation_pin`) do no validation (the desired
    trajectory is checked when a controller is built); :meth:`__call__` validates.

    Args:
        robot: The nominal model (the controller's, which may differ from the plant).
        board: Unit conversions (k turns Table 2's friction into N m).
        friction: Nominal friction of the active joints (eq 23/33), board units.
    """

    def __init__(self, robot: Robot, board: Board | None = None, friction: Friction | None = None) -> None:
        if not isinstance(robot, Robot):
            raise InputError(f"robot must be a gpm.Robot, got {type(robot).__name__}")
        self.robot = robot
        self.board = Board() if board is None else board
        self.friction_model = TABLE2 if friction is None else friction
        self.model = robot.model
        self.data = robot.model.createData()
        T = robot.T
        self._T = np.ascontiguousarray(T)
        self._Tt = np.ascontiguousarray(T.T)
        # q = T theta: q[ia_i] = ta_i, q[ib_i] = tb_i - ta_i; tau = T^T tau_q (gpm.robot)
        ia, ib = robot.ia, robot.ib
        self._idx = (*ia, *ib)
        self._l = float(robot.params.length)
        to_torque = self.board.to_torque  # Table 2 [counts], [counts/(rad/s)] -> [N m], [N m s/rad]
        self._fd = to_torque(self.friction_model.d)  # [N m]
        self._fs = to_torque(self.friction_model.fs)  # [N m]
        self._fv = to_torque(self.friction_model.fv)  # [N m s/rad]
        self._fric = (*self._fd.tolist(), *self._fs.tolist(), *self._fv.tolist())

    def to_pinocchio(self, theta: np.ndarray) -> np.ndarray:
        """Angles, rates or accelerations (..., 6) in Pinocchio coordinates, x T^T (gpm.robot)."""
        return np.ascontiguousarray(np.asarray(theta) @ self._Tt)

    def _rnea(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> tuple[float, ...]:
        """D = M ddtheta + C dtheta as 6 floats [N m] (active, passive) from Pinocchio's RNEA."""
        i0, i1, i2, j0, j1, j2 = self._idx
        tq = pin.rnea(self.model, self.data, q, v, a).tolist()
        p1, p2, p3 = tq[j0], tq[j1], tq[j2]  # tau = T^T tau_q
        return tq[i0] - p1, tq[i1] - p2, tq[i2] - p3, p1, p2, p3

    def _friction(self, dtheta: np.ndarray) -> tuple[float, float, float]:
        """Eq 33 [N m] as 3 floats at the active rates of dtheta (6,) [rad/s]: d + sign(v) fs + fv v."""
        fd1, fd2, fd3, fs1, fs2, fs3, fv1, fv2, fv3 = self._fric
        v1, v2, v3 = dtheta.tolist()[:3]
        return (
            fd1 + (fs1 if v1 > 0.0 else (-fs1 if v1 < 0.0 else 0.0)) + fv1 * v1,
            fd2 + (fs2 if v2 > 0.0 else (-fs2 if v2 < 0.0 else 0.0)) + fv2 * v2,
            fd3 + (fs3 if v3 > 0.0 else (-fs3 if v3 < 0.0 else 0.0)) + fv3 * v3,
        )

    def paper_pin(self, dtheta: np.ndarray, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        """Eq 32 + eq 33, D_a + f_a (3,) [N m], of a sample in Pinocchio coordinates (hot path)."""
        d1, d2, d3, _, _, _ = self._rnea(q, v, a)
        f1, f2, f3 = self._friction(dtheta)
        return np.array((d1 + f1, d2 + f2, d3 + f3))

    def equation(self, theta: np.ndarray, dtheta: np.ndarray, ddtheta: np.ndarray) -> FeedForwardEquation:
        """Equation (FF) at a desired sample (each (6,) [rad], [rad/s], [rad/s^2]); unchecked."""
        T = self._T
        return self.equation_pin(theta, dtheta, T @ theta, T @ dtheta, T @ ddtheta)

    def equation_pin(
        self, theta: np.ndarray, dtheta: np.ndarray, q: np.ndarray, v: np.ndarray, a: np.ndarray
    ) -> FeedForwardEquation:
        """Equation (FF) of a sample also given in Pinocchio coordinates q, v, a = T (theta,
        dtheta, ddtheta) (:meth:`to_pinocchio`, once for a whole reference); unchecked."""
        return equation_from_values(self.equation_values(theta, dtheta, q, v, a))

    def equation_values(
        self, theta: np.ndarray, dtheta: np.ndarray, q: np.ndarray, v: np.ndarray, a: np.ndarray
    ) -> tuple[float, ...]:
        """The 23 numbers of :meth:`equation_pin` as floats, in the order of
        :func:`equation_from_values` (Ga row by row, b, n, D, friction, tau_p): the hot path of a
        2 ms control step, no array built.

        Scalar arithmetic on the 3 chains: G_a rows e(tb_i) / (l s_i), G_p rows -e(ta_i) / (l s_i),
        s_i = sin(tb_i - ta_i) (gpm.kinematics).
        """
        d1, d2, d3, p1, p2, p3 = self._rnea(q, v, a)
        f1, f2, f3 = self._friction(dtheta)
        ta1, ta2, ta3, tb1, tb2, tb3 = theta.tolist()
        l = self._l
        sin, cos = math.sin, math.cos
        s1, s2, s3 = sin(tb1 - ta1), sin(tb2 - ta2), sin(tb3 - ta3)
        i1, i2, i3 = 1.0 / (l * s1), 1.0 / (l * s2), 1.0 / (l * s3)
        cb1, cb2, cb3 = cos(tb1), cos(tb2), cos(tb3)
        sb1, sb2, sb3 = sin(tb1), sin(tb2), sin(tb3)
        # G^T D + G_a^T f_a = G_a^T (D_a + f_a) + G_p^T D_p
        w1, w2, w3 = (d1 + f1) * i1, (d2 + f2) * i2, (d3 + f3) * i3
        q1, q2, q3 = p1 * i1, p2 * i2, p3 * i3
        bx = cb1 * w1 + cb2 * w2 + cb3 * w3 - (cos(ta1) * q1 + cos(ta2) * q2 + cos(ta3) * q3)
        by = sb1 * w1 + sb2 * w2 + sb3 * w3 - (sin(ta1) * q1 + sin(ta2) * q2 + sin(ta3) * q3)
        # n_i ~ s_i c_i, c_i = sin(tb_k - tb_j), (i, j, k) cyclic; oriented by sum c_i < 0 (module doc)
        c1, c2, c3 = sin(tb3 - tb2), sin(tb1 - tb3), sin(tb2 - tb1)
        n1, n2, n3 = s1 * c1, s2 * c2, s3 * c3
        scale = (-1.0 if c1 + c2 + c3 > 0.0 else 1.0) / math.sqrt(n1 * n1 + n2 * n2 + n3 * n3)
        g1x, g1y, g2x, g2y, g3x, g3y = cb1 * i1, sb1 * i1, cb2 * i2, sb2 * i2, cb3 * i3, sb3 * i3
        # tau_p = G_a (G_a^T G_a)^-1 b, explicit 2x2 inverse (G_a has rank 2 off singularities)
        a11 = g1x * g1x + g2x * g2x + g3x * g3x
        a12 = g1x * g1y + g2x * g2y + g3x * g3y
        a22 = g1y * g1y + g2y * g2y + g3y * g3y
        det = a11 * a22 - a12 * a12
        x, y = (a22 * bx - a12 * by) / det, (a11 * by - a12 * bx) / det
        return (
            g1x, g1y, g2x, g2y, g3x, g3y, bx, by, n1 * scale, n2 * scale, n3 * scale,
            d1, d2, d3, p1, p2, p3, f1, f2, f3,
            g1x * x + g1y * y, g2x * x + g2y * y, g3x * x + g3y * y,
        )  # fmt: skip

    def __call__(
        self, theta: npt.ArrayLike, dtheta: npt.ArrayLike, ddtheta: npt.ArrayLike
    ) -> FeedForwardEquation:
        """Equation (FF), validated: finite (6,) inputs away from a chain's inverse singularity.

        Raises:
            InputError: wrong shape or non-finite value.
            SingularityError: a chain is within the robot's ``singular_tol`` of a singularity.
        """
        th = as_array(theta, (6,), "theta")
        check_regular(th[None], self.robot.singular_tol)
        return self.equation(th, as_array(dtheta, (6,), "dtheta"), as_array(ddtheta, (6,), "ddtheta"))
