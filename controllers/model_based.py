"""The skeleton of the computed-torque controllers: state from the encoders, model torque, sharing.

Every control period, from the three quantized encoder angles theta_a (3,) [rad]:

1. **Pose.** Forward kinematics (:meth:`gpm.Robot.forward_kinematics`, eq 4) gives the
   end-effector point p from the best-conditioned pair of chains; the pose used is
   theta = IK(p) (eqs 1-4), the closed-loop pose of that point: the two chains of the pair
   keep their measured angles, the third (whose encoder only checks the loop) is put on the loop.
2. **Velocity.** The end-effector velocity dp from :class:`controllers.VelocityObserver`, driven
   by the acceleration ddp_r commanded in the previous period; dtheta = G dp (A dtheta = 0, eq 20).
3. **Acceleration.** The subclass's law gives ddtheta_r (6,) with A ddtheta_r + dA dtheta = 0
   (eq 18 twice differentiated) and the end-effector acceleration ddp_r it means.
4. **Torque.** M ddtheta_r + C dtheta + f (eqs 15-17, 23), of the nominal model, at the measured
   state, with the constraint force eliminated exactly: equation FF of
   :mod:`controllers.feedforward` built at (theta, dtheta, ddtheta_r), G_a^T tau_a =
   G^T (M ddtheta_r + C dtheta) + G_a^T f_a, shared among the three motors by a strategy
   (:meth:`controllers.Distribution.solve`), and sent as k tau_a [counts] (eq 24).

Friction f_a (eq 23, nominal) is taken at the desired active velocities, as eq 33 does
(``friction_velocity="desired"``, default), or at the estimated ones ("estimated"). Both give the
same RMSE on the paper's paths (within 0.3 %), but at rest the sign of the estimated velocity
(noise of about 1e-3 m/s) switches the Coulomb term fs / k = 0.3-0.5 N m back and forth: holding
a point, the torque's standard deviation is 0.24-0.36 N m instead of 0.01-0.10 N m.

A failed motor (:class:`controllers.MotorFailure` of the strategy) is honoured as in
:class:`controllers.AugmentedPD`: the strategy shares the torque among the two others and the
failed motor's command is zero from its failure time.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from controllers.command import board_command, control_inputs
from controllers.ctc_gains import CTC_GAINS, CTCGains
from controllers.distribution import Distribution
from controllers.distribution_result import DistributionResult
from controllers.reference import JointReference
from controllers.strategies import resolve_distribution
from controllers.velocity_observer import VelocityObserver
from gpm import TABLE2, Board, Friction, Robot
from gpm.validation import as_array, choice, instance

FRICTION_VELOCITIES = ("desired", "estimated")


class ControlStep(NamedTuple):
    """What a computed-torque controller saw and decided at one control instant.

    Attributes:
        t: Time [s].
        theta: Pose on the loop closure (6,) [rad] (step 1 of the module docstring).
        dtheta: Estimated velocities (6,) [rad/s], A dtheta = 0.
        p: Measured end-effector point (2,) [m].
        dp: Estimated end-effector velocity (2,) [m/s].
        ddtheta_r: Commanded joint accelerations (6,) [rad/s^2], A ddtheta_r + dA dtheta = 0.
        ddp_r: Commanded end-effector acceleration (2,) [m/s^2].
        result: The strategy's sharing of the torque (its ``tau`` (3,) [N m], ``equation``).
    """

    t: float
    theta: np.ndarray
    dtheta: np.ndarray
    p: np.ndarray
    dp: np.ndarray
    ddtheta_r: np.ndarray
    ddp_r: np.ndarray
    result: DistributionResult


class ModelBasedController:
    """Base of :class:`controllers.ComputedTorque` and :class:`controllers.TaskSpaceComputedTorque`.

    Follows the simulator's controller protocol: ``controller(t, theta_a) -> commands`` (3,)
    [counts], and ``reset()``. Subclasses define :meth:`acceleration`.

    Args:
        trajectory: End-effector reference (``t``, ``p``, ``dp``, ``ddp``), see
            :class:`controllers.JointReference`.
        robot: Nominal model (its IK gives the reference; its M, C and G the torque).
        board: Unit conversions and control period; default ``Board()``.
        friction: Nominal friction (eq 23, board units); default Table 2.
        gains: :class:`controllers.CTCGains` (checked for the board's period).
        distribution: A strategy name of :data:`controllers.STRATEGIES` or a
            :class:`controllers.Distribution` on the same robot, board and friction.
        friction_velocity: "desired" or "estimated": where eq 23 is evaluated (module docstring).

    Attributes:
        last: The :class:`ControlStep` of the last call (None after :meth:`reset`).
        statuses: Count of each distribution status since the reset.
    """

    def __init__(
        self,
        trajectory: object,
        robot: Robot,
        board: Board | None = None,
        friction: Friction | None = None,
        gains: CTCGains = CTC_GAINS,
        distribution: str | Distribution = "qp",
        friction_velocity: str = "desired",
    ) -> None:
        instance("robot", robot, Robot)
        self.board = Board() if board is None else board
        instance("board", self.board, Board)
        instance("gains", gains, CTCGains)
        self.robot = robot
        self.friction = TABLE2 if friction is None else friction
        self.gains = gains.check_period(self.board.period)
        self._distribution = resolve_distribution(distribution, robot, self.board, self.friction)
        self.feedforward = self._distribution.feedforward
        self.reference = JointReference(trajectory, robot, self.board.period)
        self.friction_velocity = choice("friction_velocity", friction_velocity, FRICTION_VELOCITIES)
        self.observer = VelocityObserver(gains.observer, self.board.period)
        self._failure = self._distribution.failure
        self._kp, self._kd = gains.kp, gains.kd
        self.reset()

    @property
    def distribution(self) -> Distribution:
        """The strategy sharing the torque (fixed at construction)."""
        return self._distribution

    def reset(self) -> None:
        """Forget the previous samples (observer, strategy state) before a run."""
        self.observer.reset()
        self._distribution.reset()
        self._ddp = np.zeros(2)
        self.last: ControlStep | None = None
        self.statuses: dict[str, int] = {}

    def acceleration(
        self, k: int, theta: np.ndarray, dtheta: np.ndarray, p: np.ndarray, dp: np.ndarray, G: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """(ddtheta_r (6,) [rad/s^2], ddp_r (2,) [m/s^2]) of reference row k at the state theta
        (6,) [rad], dtheta (6,) [rad/s], p (2,) [m], dp (2,) [m/s], G = G(theta) (6, 2) [rad/m]."""
        raise NotImplementedError

    def state(
        self, t: float, theta_a: npt.ArrayLike
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(theta (6,), dtheta (6,), p (2,), dp (2,), G (6, 2)) from the encoders at t [s]: steps
        1-2 of the module docstring (advances the observer)."""
        robot = self.robot
        fk = robot.forward_kinematics(as_array(theta_a, (3,), "theta_a"))
        theta = robot.inverse_kinematics(fk.p)
        k = self.reference.index(t)
        _, dp = self.observer.update(t, fk.p, self._ddp, self.reference.dp_d[k])
        G = robot.velocity_map(theta)
        return theta, G @ dp, fk.p, dp, G

    def __call__(self, t: float, theta_a: npt.ArrayLike) -> np.ndarray:
        """Motor commands (3,) [counts] at t [s] from the measured active angles (3,) [rad]."""
        t, theta_a = control_inputs(t, theta_a)
        k = self.reference.index(t)
        theta, dtheta, p, dp, G = self.state(t, theta_a)
        ddtheta_r, ddp_r = self.acceleration(k, theta, dtheta, p, dp, G)
        vf = self.reference.dtheta[k, :3] if self.friction_velocity == "desired" else None
        eq = self.feedforward(theta, dtheta, ddtheta_r, vf)  # FF at the measured state (step 4)
        res = self._distribution.solve(eq, t)
        status = res.status.value
        self.statuses[status] = self.statuses.get(status, 0) + 1
        self._ddp = ddp_r
        self.last = ControlStep(float(t), theta, dtheta, p, dp, ddtheta_r, ddp_r, res)
        return board_command(self.board.to_command(res.tau), t, theta_a, self._failure)  # eq 24
