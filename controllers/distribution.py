"""Torque distribution: sharing the feed-forward of a redundantly actuated mechanism among 3 motors.

Every strategy solves, or approximates, equation (FF) of :mod:`controllers.feedforward`,
G_a^T tau_a = b, whose solutions are the line tau_a = tau_p + s n (s: internal force along the
unit null-space direction n). One interface, the base class :class:`Distribution`: a strategy is
called with the desired pose and motion (theta, dtheta, ddtheta (6,) each, and the time t [s]) or,
in a control loop, given the tabulated equation of the sample (:meth:`Distribution.solve`), and
returns a :class:`DistributionResult`. The strategies (:mod:`controllers.strategies`) are one
subclass each: ``paper`` (eq 32 + eq 33), ``pinv``, ``qp``, ``preload``, ``minmax``; their exact
solutions on the line are :mod:`controllers.solution_line`'s.

Constraints are hard (motor limits, a failed motor held at zero torque) or soft (rate limit,
preload). Fallback, always reported in ``status``: a preload whose margins are met only in part
says so (:attr:`Status.PARTIAL`, with the per-motor mask ``preloaded``); when the soft constraints
leave no solution of FF, they are dropped (:attr:`Status.RELAXED`); when even the hard ones leave
none, the torque within the hard bounds closest to the solution line is applied
(:attr:`Status.INFEASIBLE`, with that distance as its residual [N m]), since a motor cannot exceed
its limit anyway.

Failed motor j and singularity. The two remaining motors then have the unique solution of FF
with tau_j = 0, tau = tau_p - (tau_p,j / n_j) n, of norm sqrt(|tau_p|^2 + (tau_p,j / n_j)^2)
(tau_p is orthogonal to n): up to sqrt(1 + 1 / n_j^2) times the minimum-norm torque of all three
motors. n_j is the 2x2 minor of the two remaining rows of G_a over the norm of all three minors
(n is their cross product), so |n_j| -> 0 at the direct singularity of the remaining two-chain
mechanism (its distal links parallel). Where |n_j| < ``singular_tol`` (default 1e-2: an
amplification of up to 100) the sample is reported :attr:`Status.SINGULAR` and the torque within
the hard bounds nearest to FF is applied (the exact two-motor torque where it fits). A strategy
never returns a torque outside the hard bounds without saying so.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from controllers import solution_line as line
from controllers.distribution_result import Box, DistributionResult, Status
from controllers.feedforward import FeedForward, FeedForwardEquation
from gpm import DAC_LIMIT, Board, Friction, InputError, Robot
from gpm.validation import as_array, finite, in_range, integer, per_motor, shown

SINGULAR_TOL = 1e-2
"""Default ``singular_tol``: a failed motor j's two remaining chains count as singular where
|n_j| < 1e-2, i.e. where they may need up to sqrt(1 + 1/n_j^2) > 100 times the minimum-norm
torque of the three motors (module docstring)."""


@dataclass(frozen=True)
class MotorFailure:
    """A motor whose torque is zero from a given time on.

    Attributes:
        motor: 0-based index (0, 1, 2 are the paper's motors 1, 2, 3).
        time: Time of failure [s].
    """

    motor: int
    time: float = 0.0

    def __post_init__(self) -> None:
        motor = integer("failure motor (0-based)", self.motor, minimum=0)
        if motor > 2:
            raise InputError(
                f"failure motor={motor} must be 0, 1 or 2 (0-based: the paper's motors 1, 2, 3)",
                name="motor",
                value=motor,
                expected="0, 1 or 2",
            )
        object.__setattr__(self, "motor", motor)
        object.__setattr__(self, "time", finite("failure time", self.time, "s"))


def weight_matrix(weights: npt.ArrayLike | None) -> np.ndarray | None:
    """W of the cost tau^T W tau: None (identity), (3,) positive diagonal or (3, 3) symmetric
    positive definite, scaled to a largest eigenvalue of 1 (the optimum does not depend on the
    scale, and W = c I then gives tau_p exactly whatever c); else :class:`gpm.InputError`."""
    if weights is None:
        return None
    expected = "3 positive values or a 3x3 symmetric positive definite matrix"

    def refuse(cause: Exception | None = None) -> InputError:
        err = InputError(
            f"weights={shown(weights)} must be {expected}", name="weights", value=weights, expected=expected
        )
        err.__cause__ = cause
        return err

    try:
        W = np.array(as_array(weights, np.shape(weights), "weights"))  # type: ignore[arg-type]
    except (InputError, ValueError) as exc:  # ragged nested lists: numpy's ValueError from np.shape
        raise refuse(exc) from exc
    if W.shape == (3,):
        W = np.diag(W)
    if W.shape != (3, 3):
        raise refuse()
    scale = float(np.abs(W).max())
    if not scale > 0 or not np.allclose(W, W.T, rtol=1e-12, atol=1e-12 * scale):
        raise refuse()
    eig = np.linalg.eigvalsh(0.5 * (W + W.T) / scale)
    if not eig.min() > 1e-12 * eig.max():
        raise refuse()
    return 0.5 * (W + W.T) / (scale * eig.max())


class Distribution:
    """Base of the strategies: nominal model, motor limits, optional failed motor.

    Args:
        robot: Nominal model (the controller's).
        board: Unit conversions; default ``Board()``.
        friction: Nominal friction (eq 33) included in FF; default Table 2.
        limit: Motor torque limits [N m], scalar or (3,); default the DAC's, 32767 counts / k =
            22.1 N m (:data:`gpm.DAC_LIMIT`).
        failure: A motor forced to zero torque from a time on (strategies that honour it).
        weights: W of the cost tau^T W tau, (3,) diagonal or (3, 3) symmetric positive definite.
        singular_tol: A failed motor j's two remaining chains count as singular where |n_j| < this
            (module docstring; default :data:`SINGULAR_TOL`).
    """

    name = "base"
    honours_failure = False

    def __init__(
        self,
        robot: Robot,
        board: Board | None = None,
        friction: Friction | None = None,
        *,
        limit: npt.ArrayLike | None = None,
        failure: MotorFailure | None = None,
        weights: npt.ArrayLike | None = None,
        singular_tol: float = SINGULAR_TOL,
    ) -> None:
        self.feedforward = FeedForward(robot, board, friction)
        self.board = self.feedforward.board
        default = self.board.torque_limit(DAC_LIMIT)
        self.limit = np.full(3, default) if limit is None else per_motor("limit", limit, "N m")
        if failure is not None:
            if not isinstance(failure, MotorFailure):
                raise InputError(
                    f"failure must be a controllers.MotorFailure, got {shown(failure)}",
                    name="failure",
                    value=failure,
                )
            if not self.honours_failure:
                raise InputError(
                    f"strategy {self.name!r} does not model a failed motor; use qp, preload or minmax",
                    name="failure",
                    value=failure,
                )
        self.failure = failure
        self.W = weight_matrix(weights)
        self._W_rows = None if self.W is None else self.W.tolist()
        self.singular_tol = in_range("singular_tol", singular_tol, 0.0, 1.0, "", meaning="a |n_j| threshold")
        # the hard bounds, built once (read-only: results share them)
        self.free_box = Box.of(-self.limit, self.limit)
        lo, hi = -self.limit, self.limit.copy()
        if failure is not None:
            lo[failure.motor] = hi[failure.motor] = 0.0
        self.failed_box = Box.of(lo, hi)

    def __call__(
        self, theta: npt.ArrayLike, dtheta: npt.ArrayLike, ddtheta: npt.ArrayLike, t: float | None = None
    ) -> DistributionResult:
        """Motor torques for the desired theta [rad], dtheta [rad/s], ddtheta [rad/s^2] (6,) at t [s].

        ``t`` decides a failed motor's state and the rate limit's step; without it the sample is
        taken at t = 0 (a strategy with a rate limit requires it).
        """
        return self.solve(self.feedforward(theta, dtheta, ddtheta), self._time(t))

    def _time(self, t: float | None) -> float:
        return 0.0 if t is None else finite("t", t, "s")

    def solve(self, eq: FeedForwardEquation, t: float) -> DistributionResult:
        """Motor torques for the equation of one sample at time t [s] (the control loop's call)."""
        raise NotImplementedError

    def reset(self) -> None:
        """Forget the previous sample (rate limit, solver warm start) before a new run."""

    def hard_bounds(self, t: float) -> tuple[Box, int | None]:
        """The motor limits, with a failed motor's torque pinned to 0 after its failure time, and
        that motor (None before its failure or without one)."""
        f = self.failure
        if f is not None and t >= f.time:
            return self.failed_box, f.motor
        return self.free_box, None

    def result(
        self,
        eq: FeedForwardEquation,
        s: float,
        box: Box,
        status: Status,
        t0: float,
        preloaded: np.ndarray | None = None,
    ) -> DistributionResult:
        """The record of the torque tau_p + s n of the solution line, clipped to the box (rounding
        only, s being in its range; :func:`controllers.solution_line.on_box`), timed since t0."""
        tau = np.array(line.on_box(eq.tau_p.tolist(), eq.n.tolist(), box.lo, box.hi, s))
        return DistributionResult(tau, status, time.perf_counter() - t0, box.lower, box.upper, eq, preloaded)

    def torque_result(
        self, eq: FeedForwardEquation, tau: npt.ArrayLike, box: Box, status: Status, t0: float
    ) -> DistributionResult:
        """The record of a torque tau (3,) [N m] that is not a point of the line (eq 32's, or a
        fallback's), timed since t0."""
        tau = np.array(tau, dtype=float)
        return DistributionResult(tau, status, time.perf_counter() - t0, box.lower, box.upper, eq)

    def fallback(self, eq: FeedForwardEquation, box: Box, status: Status, t0: float) -> DistributionResult:
        """The torque within the box nearest to the solution line (its distance is the residual
        [N m]; :func:`controllers.solution_line.nearest_on_box`), reported with ``status``."""
        tau, _ = line.nearest_on_box(eq.tau_p.tolist(), eq.n.tolist(), box.lo, box.hi, self._W_rows)
        return self.torque_result(eq, tau, box, status, t0)

    def __repr__(self) -> str:
        return f"{type(self).__name__}(limit={self.limit.round(4).tolist()}, failure={self.failure})"
