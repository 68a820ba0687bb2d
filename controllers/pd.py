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
on perfect tracking. Both scale the difference by period / (t_k - t_{k-1}) and take the
measured difference as zero at the first sample after :meth:`reset`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from controllers.distribution import Distribution, DistributionResult, make_distribution
from controllers.feedforward import FeedForward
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
        self._ref_a = np.ascontiguousarray(self.reference.theta[:, :3])
        self._vref_a = np.ascontiguousarray(self.reference.dtheta[:, :3]) * self.board.period  # [rad/period]
        self.reset()

    def reset(self) -> None:
        """Forget the previous sample (called by the simulator before a run)."""
        self._t_prev: float | None = None
        self._e_prev = np.zeros(3)
        self._th_prev = np.zeros(3)

    def feedback(self, t: float, theta_a: np.ndarray, k: int) -> np.ndarray:
        """Kp e + Kd de [counts] (eqs 29-30) at time t [s], measured theta_a (3,) [rad], row k."""
        th = np.asarray(theta_a, dtype=float)
        e = self._ref_a[k] - th
        t_prev = self._t_prev
        if t_prev is None:
            diff = np.zeros(3)
        else:
            scale = self.board.period / (t - t_prev) if t > t_prev else 1.0
            diff = (e - self._e_prev if self.derivative == "difference" else th - self._th_prev) * scale
        de = diff if self.derivative == "difference" else self._vref_a[k] - diff
        self._t_prev, self._e_prev, self._th_prev = t, e, th
        return self._kp * e + self._kd * de

    def __call__(self, t: float, theta_a: npt.ArrayLike) -> np.ndarray:
        """Motor commands (3,) [counts] at t [s] from the measured active angles (3,) [rad]."""
        u = self.feedback(t, theta_a, self.reference.index(t))
        if not math.isfinite(u.sum()):
            raise InputError(f"non-finite command {u} at t={t} s from theta_a={theta_a!r}")
        return u


class AugmentedPD(PD):
    """Augmented PD, eq 31: u_i = Kp e_i + Kd de_i + k D_i + f_i [counts].

    With ``distribution=None``, D_i is eq 32 (active rows of M ddtheta_d + C dtheta_d of the
    nominal model) and f_i eq 33 (nominal friction at the desired velocity), exactly as in the
    paper. With a strategy (a name of :data:`controllers.distribution.STRATEGIES` or a
    :class:`Distribution` built on the same board), k D_i + f_i is replaced by k tau_i, tau the
    strategy's sharing of the exact feed-forward FF (which includes f_a). The feed-forward is
    computed at every step from the desired sample (not tabulated). The last strategy result is
    kept in ``last`` and the count of each status in ``statuses``.

    Zero-order hold. The command of t_k is held over [t_k, t_k + T): an exact feed-forward of
    the motion at t_k then acts, on average, half a period late, and without feedback the error
    grows (to 0.3 mm in 1 s on a 0.2 m/s circle with the PD gains at 1e-3 of the paper's).
    ``lead = T / 2`` evaluates the feed-forward at the middle of the hold interval, t_k + T/2 (the
    ZOH's equivalent delay of T/2, a standard sampled-data result, e.g. Franklin, Powell and
    Workman, "Digital Control of Dynamic Systems"), which brings that open-loop error below 1 um
    (simulated with the RK4 plant, same circle, zero gains). The paper's eq 31 uses the sample at t_k:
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
        self.distribution = distribution
        self.feedforward = FeedForward(robot, self.board, self.friction) if distribution is None else ff
        self._k = float(self.board.k)
        self.last: DistributionResult | None = None
        self.statuses: dict[str, int] = {}

    def reset(self) -> None:
        super().reset()
        if getattr(self, "distribution", None) is not None:
            self.distribution.reset()
        self.last = None
        self.statuses = {}

    def feedforward_torque(self, t: float, k: int) -> np.ndarray:
        """The feed-forward [N m] (3,) of row k (time t_k + lead): eq 32 + eq 33 / k, or the strategy's."""
        ref = self.ff_reference
        th, dth, ddth = ref.theta[k], ref.dtheta[k], ref.ddtheta[k]
        if self.distribution is None:
            D = self.feedforward.inverse_dynamics(th, dth, ddth)
            return D[:3] + self.feedforward.friction(dth[:3])
        res = self.distribution.solve(self.feedforward.equation(th, dth, ddth), t)
        self.last = res
        self.statuses[res.status] = self.statuses.get(res.status, 0) + 1
        return res.tau

    def __call__(self, t: float, theta_a: npt.ArrayLike) -> np.ndarray:
        k = self.reference.index(t)
        u = self.feedback(t, theta_a, k) + self._k * self.feedforward_torque(t, k)
        if not math.isfinite(u.sum()):
            raise InputError(f"non-finite command {u} at t={t} s from theta_a={theta_a!r}")
        return u
