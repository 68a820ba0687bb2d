"""The paper's joint-space controllers (section 5): simple PD (eqs 29-30), augmented PD (eqs 31-33).

Both follow the simulator's controller protocol: called every control period at t = k period
with the measured (quantized) active angles theta_a (3,) [rad], they return the motor commands
(3,) [counts] held over the period. Gains, commands and friction are in board units, as in the
paper; the conversion to SI goes through :class:`gpm.board.Board` only.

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

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from controllers.distribution import OPTIMAL, Distribution, DistributionResult, make_distribution
from controllers.feedforward import FeedForward, equation_from_values
from controllers.reference import JointReference
from gpm import Robot
from gpm.board import TABLE2, Board, Friction
from gpm.errors import InputError, ParameterError


@dataclass(frozen=True)
class PDGains:
    """PD gains in board units (section 5.3: Kp = 800000, Kd = 5000000 for both controllers).

    Attributes:
        kp: Proportional gain [counts/rad].
        kd: Derivative gain [counts/(rad/period)], de being an angle difference per period.
    """

    kp: float = 800000.0
    kd: float = 5000000.0

    def __post_init__(self) -> None:
        for name in ("kp", "kd"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ParameterError(f"PD gain {name}={value!r} must be finite and >= 0 (board units)")

    def to_si(self, board: Board) -> tuple[float, float]:
        """(Kp [N m/rad], Kd [N m s/rad]): Kp / k and Kd period / k (``Board.gains_to_si``)."""
        return board.gains_to_si(self.kp, self.kd)

    @classmethod
    def from_si(cls, kp: float, kd: float, board: Board) -> PDGains:
        """Gains from Kp [N m/rad] and Kd [N m s/rad]: kp = Kp k, kd = Kd k / period."""
        return cls(kp=kp * board.k, kd=kd * board.k / board.period)

    def scaled(self, factor: float) -> PDGains:
        """Both gains multiplied by ``factor``."""
        return PDGains(self.kp * factor, self.kd * factor)


PAPER_GAINS = PDGains()
"""Kp = 800000 counts/rad, Kd = 5000000 counts/(rad/2ms) (section 5.3)."""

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
        if not isinstance(robot, Robot):
            raise InputError(f"robot must be a gpm.Robot, got {type(robot).__name__}")
        if not isinstance(gains, PDGains):
            raise InputError(f"gains must be a PDGains, got {type(gains).__name__}")
        if derivative not in DERIVATIVES:
            raise InputError(f"derivative={derivative!r}; valid: {', '.join(DERIVATIVES)}")
        self.robot = robot
        self.board = Board() if board is None else board
        self.gains = gains
        self.derivative = derivative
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

    def _feedback(self, t: float, theta_a: npt.ArrayLike, k: int) -> tuple[float, float, float]:
        """Kp e + Kd de [counts] (eqs 29-30) as three floats; scalar arithmetic (hot path)."""
        y1, y2, y3 = theta_a.tolist() if isinstance(theta_a, np.ndarray) else (float(x) for x in theta_a)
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
        u1, u2, u3 = self._feedback(t, theta_a, self.reference.index(t))
        if not math.isfinite(u1 + u2 + u3):
            raise InputError(f"non-finite command {(u1, u2, u3)} at t={t} s from theta_a={theta_a!r}")
        return np.array((u1, u2, u3))


class AugmentedPD(PD):
    """Augmented PD, eq 31: u_i = Kp e_i + Kd de_i + k D_i + f_i [counts].

    With ``distribution=None``, D_i is eq 32 (active rows of M ddtheta_d + C dtheta_d of the
    nominal model) and f_i eq 33 (nominal friction at the desired velocity), exactly as in the
    paper. With a strategy (a name of :data:`controllers.distribution.STRATEGIES` or a
    :class:`Distribution` built on the same board), k D_i + f_i is replaced by k tau_i, tau the
    strategy's sharing of the exact feed-forward FF (which includes f_a). The feed-forward is
    computed at every step from the desired sample (not tabulated). The last strategy result is
    kept in ``last`` and the count of each status in ``statuses``. A strategy with a failed motor
    (:class:`controllers.distribution.MotorFailure`) shares the feed-forward among the two other
    motors, and the failed motor's whole command (feedback included) is zero from its failure
    time: it gives no torque.

    Zero-order hold. The command of t_k is held over [t_k, t_k + T): an exact feed-forward of
    the motion at t_k then acts, on average, half a period late, and without feedback the error
    grows. ``lead = T / 2`` evaluates the feed-forward at the middle of the hold interval,
    t_k + T/2 (the ZOH's equivalent delay of T/2, a standard sampled-data result, e.g. Franklin,
    Powell and Workman, "Digital Control of Dynamic Systems"). Measured on the 0.2 m/s circle
    (perfect model, no friction, exact encoders, RK4 plant, ``qp``): with zero PD gains the error
    after 1 s is 196 um with ``lead = 0`` and 8 um with T/2; with gains at 1e-3 of the paper's,
    the RMSE is 956 um and 3.3 um. On the line, whose acceleration jumps at the T-curve's
    switches, the mid-interval sample interpolates the acceleration across the jump (see
    ``gpm.Trajectory.sample``) and the lead does not help. The paper's eq 31 uses the sample at t_k:
    ``lead = 0`` by default. The PD part always uses t_k.

    Args:
        trajectory, robot, board, gains, derivative: see :class:`PD`.
        friction: Nominal friction (board units); default Table 2.
        distribution: None, a strategy name, or a :class:`Distribution`.
        lead: Time advance of the feed-forward sample [s], in [0, period].
        **options: Passed to :func:`make_distribution` when ``distribution`` is a name.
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
        **options: object,
    ) -> None:
        super().__init__(trajectory, robot, board, gains, derivative)
        self.lead = float(lead)
        self.ff_reference = (
            self.reference
            if self.lead == 0.0
            else JointReference(trajectory, robot, self.board.period, self.lead)
        )
        self.friction = TABLE2 if friction is None else friction
        if isinstance(distribution, str):
            distribution = make_distribution(distribution, robot, self.board, self.friction, **options)
        elif options:
            raise InputError(f"options {sorted(options)} need a distribution given by name")
        if distribution is not None:
            if not isinstance(distribution, Distribution):
                raise InputError(
                    f"distribution must be a name or a Distribution, got {type(distribution).__name__}"
                )
            ff = distribution.feedforward
            if ff.robot is not robot or ff.board != self.board or ff.friction_model != self.friction:
                raise InputError(
                    "a Distribution given to AugmentedPD must use the controller's robot, board and friction"
                )
        self._distribution = distribution
        self.feedforward = FeedForward(robot, self.board, self.friction) if distribution is None else ff
        self._k = float(self.board.k)
        self._failure = None if distribution is None else distribution.failure
        ref = self.ff_reference
        pin_rows = (self.feedforward.to_pinocchio(x) for x in (ref.theta, ref.dtheta, ref.ddtheta))
        # per row: theta_d, dtheta_d and (q, v, a) = T (theta_d, dtheta_d, ddtheta_d), built once
        self._ff_rows = list(zip(ref.theta, ref.dtheta, *pin_rows, strict=True))
        # the strategy's fast path for its usual sample (QPDistribution.screened), if it has one
        self._screened = getattr(distribution, "screened", None)
        self.last = None
        self.statuses: dict[str, int] = {}

    @property
    def distribution(self) -> Distribution | None:
        """The strategy sharing the feed-forward (None: eq 32); fixed at construction, since the
        feed-forward model and the fast path are bound to it (build a new controller to change it)."""
        return self._distribution

    @property
    def last(self) -> DistributionResult | None:
        """The last strategy result (None before the first sample or without a strategy); a
        screened sample's record is built here, on first access, not at every step."""
        pending = self._pending
        if pending is not None:
            self._last, self._pending = self.distribution.screened_result(*pending), None
        return self._last

    @last.setter
    def last(self, value: DistributionResult | None) -> None:
        self._last, self._pending = value, None

    def reset(self) -> None:
        super().reset()
        if getattr(self, "_distribution", None) is not None:
            self._distribution.reset()
        self.last = None
        self.statuses = {}

    def _feedforward(self, t: float, k: int) -> tuple[float, float, float] | np.ndarray:
        """:meth:`feedforward_torque` as 3 floats when a strategy screened the sample, else (3,)."""
        row = self._ff_rows[k]
        if self.distribution is None:
            return self.feedforward.paper_pin(*row[1:])
        screened = self._screened
        if screened is not None:
            values = self.feedforward.equation_values(*row)
            fast = screened(values, t)
            if fast is not None:
                self._pending = (values, fast)
                statuses = self.statuses
                statuses[OPTIMAL] = statuses.get(OPTIMAL, 0) + 1
                return fast[:3]
            eq = equation_from_values(values)
        else:
            eq = self.feedforward.equation_pin(*row)
        res = self.distribution.solve(eq, t)
        self.last = res
        self.statuses[res.status] = self.statuses.get(res.status, 0) + 1
        return res.tau

    def feedforward_torque(self, t: float, k: int) -> np.ndarray:
        """The feed-forward [N m] (3,) of row k (time t_k + lead): eq 32 + eq 33 / k, or the strategy's."""
        tau = self._feedforward(t, k)
        return tau if isinstance(tau, np.ndarray) else np.array(tau)

    def __call__(self, t: float, theta_a: npt.ArrayLike) -> np.ndarray:
        k = self.reference.index(t)
        u1, u2, u3 = self._feedback(t, theta_a, k)
        tau = self._feedforward(t, k)
        f1, f2, f3 = tau.tolist() if isinstance(tau, np.ndarray) else tau
        kk = self._k
        u = np.array((u1 + kk * f1, u2 + kk * f2, u3 + kk * f3))  # eq 31
        if not math.isfinite(u1 + u2 + u3 + f1 + f2 + f3):
            raise InputError(f"non-finite command {u} at t={t} s from theta_a={theta_a!r}")
        failure = self._failure
        if failure is not None and t >= failure.time:
            u[failure.motor] = 0.0  # a failed motor gives no torque: feedback included
        return u
