"""The paper's augmented PD controller (section 5, eqs 31-33), with any distribution strategy.

u_i = Kp e_i + Kd de_i + k D_i + f_i [counts]: the PD of :mod:`controllers.pd` plus a
feed-forward of the desired motion, eq 32 + eq 33 as in the paper, or the exact feed-forward FF
(:mod:`controllers.feedforward`) shared among the three motors by a strategy
(:mod:`controllers.strategies`). The feed-forward equation depends only on the reference and the
nominal model: it is tabulated once at construction, and each control step reads its row and
calls the strategy, whose state (rate limit, failed motor) follows the step's time.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from controllers.command import board_command, control_inputs
from controllers.distribution import Distribution
from controllers.distribution_result import DistributionResult
from controllers.feedforward import FeedForward
from controllers.gains import PAPER_GAINS, PDGains
from controllers.pd import PD
from controllers.reference import JointReference
from controllers.strategies import resolve_distribution
from gpm import TABLE2, Board, Friction, Robot
from gpm.units import command_of
from gpm.validation import in_range


class AugmentedPD(PD):
    """Augmented PD, eq 31: u_i = Kp e_i + Kd de_i + k D_i + f_i [counts].

    With ``distribution=None``, D_i is eq 32 (active rows of M ddtheta_d + C dtheta_d of the
    nominal model) and f_i eq 33 (nominal friction at the desired velocity), exactly as in the
    paper. With a strategy (a name of :data:`controllers.STRATEGIES`, built with its defaults, or a
    :class:`controllers.Distribution` built on the same robot, board and friction), k D_i + f_i is
    replaced by k tau_i, tau the strategy's sharing of the exact feed-forward FF (which includes
    f_a). The last strategy result is kept in ``last`` and the count of each status in
    ``statuses``. A strategy with a failed motor (:class:`controllers.MotorFailure`) shares the
    feed-forward among the two other motors, and the failed motor's whole command (feedback
    included) is zero from its failure time: it gives no torque.

    Zero-order hold. The command of t_k is held over [t_k, t_k + T): an exact feed-forward of
    the motion at t_k then acts, on average, half a period late, and without feedback the error
    grows. ``lead = T / 2`` evaluates the feed-forward at the middle of the hold interval,
    t_k + T/2 (the ZOH's equivalent delay of T/2, a standard sampled-data result, e.g. Franklin,
    Powell and Workman, "Digital Control of Dynamic Systems"). On the line, whose acceleration
    jumps at the T-curve's switches, the mid-interval sample straddles the jump and the lead does
    not help. The paper's eq 31 uses the sample at t_k: ``lead = 0`` by default. The PD part
    always uses t_k.

    Args:
        trajectory, robot, board, gains, derivative: see :class:`controllers.PD`.
        friction: Nominal friction (board units); default Table 2.
        distribution: None (eq 32), a strategy name, or a :class:`controllers.Distribution`.
        lead: Time advance of the feed-forward sample [s], in [0, period].
    """

    def __init__(
        self,
        trajectory: object,
        robot: Robot,
        board: Board | None = None,
        friction: Friction | None = None,
        gains: PDGains = PAPER_GAINS,
        distribution: str | Distribution | None = None,
        derivative: str = "difference",
        lead: float = 0.0,
    ) -> None:
        super().__init__(trajectory, robot, board, gains, derivative)
        self.lead = in_range("lead", lead, 0.0, self.board.period, "s", closed=(True, True))
        self.friction = TABLE2 if friction is None else friction
        if distribution is not None:
            distribution = resolve_distribution(distribution, robot, self.board, self.friction)
        self._distribution = distribution
        self.feedforward = (
            FeedForward(robot, self.board, self.friction)
            if distribution is None
            else distribution.feedforward
        )
        self.ff_reference = (
            self.reference
            if self.lead == 0.0
            else JointReference(trajectory, robot, self.board.period, self.lead)
        )
        ref = self.ff_reference
        self.equations = self.feedforward.equations(ref.theta, ref.dtheta, ref.ddtheta)
        """Equation FF of every reference row (the last is the final hold)."""
        self._paper = (
            [tuple(eq.paper_torque().tolist()) for eq in self.equations] if distribution is None else None
        )
        self._failure = None if distribution is None else distribution.failure
        self.last: DistributionResult | None = None
        self.statuses: dict[str, int] = {}

    @property
    def distribution(self) -> Distribution | None:
        """The strategy sharing the feed-forward (None: eq 32); fixed at construction, since the
        tabulated feed-forward is bound to its model (build a new controller to change it)."""
        return self._distribution

    def reset(self) -> None:
        super().reset()
        if getattr(self, "_distribution", None) is not None:
            self._distribution.reset()
        self.last = None
        self.statuses = {}

    def feedforward_torque(self, t: float, k: int) -> np.ndarray:
        """The feed-forward [N m] (3,) of reference row k at time t [s]: eq 32 + eq 33 / k, or the
        strategy's share of FF (then recorded in ``last`` and ``statuses``)."""
        if self._paper is not None:
            return np.array(self._paper[k])
        res = self._distribution.solve(self.equations[k], t)  # type: ignore[union-attr]
        self.last = res
        status = res.status.value
        self.statuses[status] = self.statuses.get(status, 0) + 1
        return res.tau

    def __call__(self, t: float, theta_a: npt.ArrayLike) -> np.ndarray:
        t, y = control_inputs(t, theta_a)
        k = self.reference.index(t)
        e1, e2, e3 = self._feedback(t, y, k)
        f1, f2, f3 = self._paper[k] if self._paper is not None else self.feedforward_torque(t, k).tolist()
        kb = self.board.k
        # eq 31: Kp e + Kd de + k (D + f / k), on floats (the step's hot path)
        u = np.array((e1 + command_of(f1, kb), e2 + command_of(f2, kb), e3 + command_of(f3, kb)))
        return board_command(u, t, y, self._failure)
