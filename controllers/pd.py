"""The paper's simple PD controller (section 5, eqs 29-30), the feedback of every joint-space controller.

It follows the simulator's controller protocol: called every control period at t = k period
with the measured (quantized) active angles theta_a (3,) [rad], they return the motor commands
(3,) [counts] held over the period. Gains, commands and friction are in board units, as in the
paper; the conversion to SI goes through :class:`gpm.Board` only.

Derivative of the error. The board differentiates encoder angles per sample (rad/2ms, paper
section 5.3). The default ``derivative="difference"`` takes de_k = e_k - e_{k-1} [rad/period]:
desired and measured angles pass through the same backward difference, so both carry the same
half-period lag and a mechanism exactly on the desired samples gets de = 0 (zero error gives zero
PD torque). ``derivative="velocity"`` takes de_k = dta_hat_k period - (ta_k - ta_{k-1}), the
desired velocity of the reference (Figs. 3-4 feed dtheta_d) minus the encoder difference: its
two terms are sampled half a period apart, a bias of about ddta_hat period^2 / 2 per sample even
on perfect tracking. Both scale the difference by period / (t_k - t_{k-1}), and both give
de = 0 at the first sample after :meth:`reset` (no previous reading: the command is Kp e).
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from controllers.command import board_command, control_inputs
from controllers.gains import PAPER_GAINS, PDGains
from controllers.reference import JointReference
from gpm import Board, Robot
from gpm.validation import choice, instance

DERIVATIVES = ("difference", "velocity")


class PD:
    """Simple PD, eqs 29-30: u_i = Kp e_i + Kd de_i [counts], e_i = ta_hat_i - ta_i [rad].

    Args:
        trajectory: End-effector reference (``t``, ``p``, ``dp``, ``ddp``), see
            :mod:`controllers.reference`.
        robot: Nominal model (its IK gives theta_d).
        board: Unit conversions and control period; default ``Board()``.
        gains: :class:`PDGains`; default the paper's.
        derivative: "difference" or "velocity" (module docstring).
    """

    def __init__(
        self,
        trajectory: object,
        robot: Robot,
        board: Board | None = None,
        gains: PDGains = PAPER_GAINS,
        derivative: str = "difference",
    ) -> None:
        instance("robot", robot, Robot)
        instance("gains", gains, PDGains)
        self.robot = robot
        self.board = Board() if board is None else board
        instance("board", self.board, Board)
        self.gains = gains
        self.derivative = choice("derivative", derivative, DERIVATIVES)
        self.reference = JointReference(trajectory, robot, self.board.period)
        self._kp, self._kd = float(gains.kp), float(gains.kd)
        self._ref_rows = self.reference.theta[:, :3].tolist()  # [rad]
        self._period = float(self.board.period)
        self._difference = derivative == "difference"
        # desired rates [rad/period], read by derivative="velocity" only
        self._vref_rows = None if self._difference else (self.reference.dtheta[:, :3] * self._period).tolist()
        self.reset()

    def reset(self) -> None:
        """Forget the previous sample (called by the simulator before a run)."""
        self._t_prev: float | None = None
        self._e_prev = (0.0, 0.0, 0.0)
        self._th_prev = (0.0, 0.0, 0.0)

    def _feedback(self, t: float, theta_a: np.ndarray, k: int) -> tuple[float, float, float]:
        """Kp e + Kd de [counts] (eqs 29-30) as three floats; scalar arithmetic (hot path)."""
        y1, y2, y3 = theta_a.tolist()
        r1, r2, r3 = self._ref_rows[k]
        e1, e2, e3 = r1 - y1, r2 - y2, r3 - y3  # eq 30
        t_prev = self._t_prev
        if t_prev is None:
            de1 = de2 = de3 = 0.0
        else:
            scale = self._period / (t - t_prev) if t > t_prev else 1.0
            if self._difference:  # de = e_k - e_{k-1} [rad/period]
                p1, p2, p3 = self._e_prev
                de1, de2, de3 = (e1 - p1) * scale, (e2 - p2) * scale, (e3 - p3) * scale
            else:  # de = dta_hat period - (ta_k - ta_{k-1})
                h1, h2, h3 = self._th_prev
                w1, w2, w3 = self._vref_rows[k]
                de1, de2, de3 = w1 - (y1 - h1) * scale, w2 - (y2 - h2) * scale, w3 - (y3 - h3) * scale
        self._t_prev, self._e_prev, self._th_prev = t, (e1, e2, e3), (y1, y2, y3)
        kp, kd = self._kp, self._kd
        return kp * e1 + kd * de1, kp * e2 + kd * de2, kp * e3 + kd * de3  # eq 29

    def __call__(self, t: float, theta_a: npt.ArrayLike) -> np.ndarray:
        """Motor commands (3,) [counts] at t [s] from the measured active angles (3,) [rad]."""
        t, y = control_inputs(t, theta_a)
        return board_command(np.array(self._feedback(t, y, self.reference.index(t))), t, y)
