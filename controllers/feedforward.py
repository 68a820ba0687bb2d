"""The exact feed-forward equation of the redundantly actuated GPM2002, tabulated along a reference.

Multiplying the dynamics (eq 15) by the velocity map G (6x2, dtheta = G dp) eliminates the
constraint force, because A G = 0 (eq 20), and leaves the passive rows' zero torque implicit:

    G^T (M ddtheta + C dtheta) = G^T (tau - f) = G_a^T (tau_a - f_a)

with G_a the active rows 0..2 of G and f_a the active joints' friction (eq 23; the passive joints
have none). Every motor torque tau_a (3,) with

    G_a^T tau_a = b,   b = G^T D + G_a^T f_a,   D = M ddtheta_d + C dtheta_d              (FF)

makes the mechanism follow the desired motion exactly. These are 2 equations in 3 unknowns: the
solutions form the line tau_a = tau_p + s n, tau_p the minimum-norm solution, n the unit vector
of the null space of G_a^T (the internal-force direction, :func:`gpm.kinematics.null_direction`:
an antagonistic torque pattern that produces no motion), on which every distribution strategy
works (:mod:`controllers.solution_line`).

FF depends only on the desired motion and the nominal model, so a controller following a known
reference tabulates it once (:meth:`FeedForward.equations`, one vectorized pass and one RNEA per
sample) and its control step only reads a row; :meth:`FeedForward.__call__` gives one validated
sample.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from gpm import TABLE2, Board, Friction, InputError, Robot
from gpm import kinematics as kin
from gpm.validation import as_array, as_points, instance


class FeedForwardEquation(NamedTuple):
    """Equation (FF) at one sample: G_a^T tau_a = b, and its solution line tau_p + s n.

    Attributes:
        Ga: Active rows of the velocity map G (3, 2) [rad/m].
        b: Right-hand side G^T D + G_a^T f_a (2,) [N] (a force at the end-effector).
        n: Unit internal-force direction (3,), G_a^T n = 0, oriented by sum c_i < 0
            (:func:`gpm.kinematics.null_direction`).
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

    def residual(self, tau_a: npt.ArrayLike) -> float:
        """Distance of tau_a from the solution line tau_p + s n [N m] (zero iff tau_a satisfies FF).

        The smallest torque correction that would satisfy FF: with d = tau_a - tau_p, the part
        |d - (n . d) n| of d across the line, equal to |G_a (G_a^T G_a)^-1 (G_a^T tau_a - b)|.
        """
        d1, d2, d3 = (np.asarray(tau_a, dtype=float) - self.tau_p).tolist()
        n1, n2, n3 = self.n.tolist()
        along = n1 * d1 + n2 * d2 + n3 * d3
        return math.hypot(d1 - along * n1, d2 - along * n2, d3 - along * n3)

    def paper_torque(self) -> np.ndarray:
        """Eq 32 + eq 33 / k, D_a + f_a (3,) [N m]: the active rows alone (passive rows dropped)."""
        return self.D[:3] + self.friction


def _read_only(x: np.ndarray) -> np.ndarray:
    x.flags.writeable = False
    return x


class FeedForward:
    """Equation (FF) for the nominal model: tabulated for a reference, or one sample at a time.

    Args:
        robot: The nominal model (the controller's, which may differ from the plant).
        board: Unit conversions (k turns Table 2's friction into N m).
        friction: Nominal friction of the active joints (eq 23/33), board units; default Table 2.
    """

    def __init__(self, robot: Robot, board: Board | None = None, friction: Friction | None = None) -> None:
        instance("robot", robot, Robot)
        self.robot = robot
        self.board = Board() if board is None else board
        instance("board", self.board, Board)
        self.friction_model = TABLE2 if friction is None else friction
        instance("friction", self.friction_model, Friction)
        self.data = robot.model.createData()

    def equations(
        self,
        theta: npt.ArrayLike,
        dtheta: npt.ArrayLike,
        ddtheta: npt.ArrayLike,
        friction_velocity: npt.ArrayLike | None = None,
    ) -> list[FeedForwardEquation]:
        """Equation (FF) at N desired samples theta, dtheta, ddtheta (N, 6) [rad, rad/s, rad/s^2].

        G from :func:`gpm.kinematics.jacobian_rows`, n from :func:`gpm.kinematics.null_direction`,
        D by Pinocchio's RNEA, f_a by eq 23 (:meth:`gpm.Friction.torque`, exact sign) at the
        active velocities ``friction_velocity`` (N, 3) [rad/s] (default dtheta's), tau_p by the
        2x2 normal equations; all arrays of the records are read-only views.

        Raises:
            InputError: shapes that differ, NaN or inf.
            SingularityError: a chain within the robot's ``singular_tol`` of a singularity.
        """
        th, _ = as_points(theta, 6, "theta")
        dth, _ = as_points(dtheta, 6, "dtheta")
        ddth, _ = as_points(ddtheta, 6, "ddtheta")
        if not th.shape == dth.shape == ddth.shape:
            raise InputError(
                f"theta, dtheta, ddtheta must have equal shapes, got {th.shape}, {dth.shape}, {ddth.shape}",
                name="theta, dtheta, ddtheta",
            )
        vf = (
            dth[:, :3]
            if friction_velocity is None
            else as_points(friction_velocity, 3, "friction_velocity")[0]
        )
        if vf.shape[0] != th.shape[0]:
            raise InputError(
                f"friction_velocity must have shape ({th.shape[0]}, 3), got {vf.shape}",
                name="friction_velocity",
                value=friction_velocity,
                expected=f"({th.shape[0]}, 3)",
            )
        robot = self.robot
        sines = kin.check_regular(th, robot.singular_tol)
        G = kin.jacobian_rows(robot.params, th, sines)  # (N, 6, 2)
        Ga = G[:, :3]
        model, data = robot.model, self.data
        q, v, a = robot.to_q(th), robot.to_q(dth), robot.to_q(ddth)
        D_q = np.array([pin.rnea(model, data, *x) for x in zip(q, v, a, strict=True)])
        f = self.friction_model.torque(vf, self.board)  # eq 33 [N m]
        n = kin.null_direction(th)
        bad = (
            ~np.all(np.isfinite(D_q), axis=1)
            | ~np.all(np.isfinite(f), axis=1)
            | ~np.all(np.isfinite(n), axis=1)
        )
        if np.any(bad):
            k = int(np.argmax(bad))
            rate, acc = float(np.abs(dth[k]).max()), float(np.abs(ddth[k]).max())
            raise InputError(
                f"the feed-forward of sample {k} is not finite (max |dtheta| = {rate:.3g} rad/s, "
                f"max |ddtheta| = {acc:.3g} rad/s^2): a desired motion beyond double precision, or "
                f"distal links all parallel",
                name="dtheta, ddtheta",
                value=(dth[k], ddth[k]),
                expected="a motion whose torques are finite",
            )
        D = robot.tau_from_pin(D_q)
        b = np.einsum("nij,ni->nj", G, D) + np.einsum("nij,ni->nj", Ga, f)
        gram = np.einsum("nij,nik->njk", Ga, Ga)
        tau_p = np.einsum("nij,nj->ni", Ga, np.linalg.solve(gram, b[..., None])[..., 0])
        arrays = [_read_only(x) for x in (Ga, b, n, D, f, tau_p)]
        return [FeedForwardEquation(*row) for row in zip(*arrays, strict=True)]

    def __call__(
        self,
        theta: npt.ArrayLike,
        dtheta: npt.ArrayLike,
        ddtheta: npt.ArrayLike,
        friction_velocity: npt.ArrayLike | None = None,
    ) -> FeedForwardEquation:
        """Equation (FF) of one sample (each (6,); ``friction_velocity`` (3,) [rad/s], default
        dtheta[:3], as in :meth:`equations`), validated.

        Raises:
            InputError: wrong shape or non-finite value, or theta off the loop closure.
            SingularityError: a chain is within the robot's ``singular_tol`` of a singularity.
        """
        th = self.robot.check_closure(theta)
        dth, ddth = as_array(dtheta, (6,), "dtheta"), as_array(ddtheta, (6,), "ddtheta")
        vf = (
            None
            if friction_velocity is None
            else as_array(friction_velocity, (3,), "friction_velocity")[None]
        )
        return self.equations(th[None], dth[None], ddth[None], vf)[0]
