"""Torque distribution: sharing the feed-forward of a redundantly actuated mechanism among 3 motors.

Every strategy solves, or approximates, equation (FF) of :mod:`controllers.feedforward`,
G_a^T tau_a = b, whose solutions are the line tau_a = tau_p + s n (s: internal force along the
unit null-space direction n, oriented as in :mod:`controllers.feedforward`). One interface: a strategy
is called with the desired pose and motion (theta, dtheta, ddtheta (6,) each, and the time t [s])
and returns a :class:`DistributionResult`. Strategies:

- ``paper``: eq 32 + eq 33, D_a + f_a (drops the passive rows and the constraint force);
- ``pinv``: tau_p, the minimum 2-norm solution (closed form);
- ``qp``: min tau^T W tau with motor limits and an optional torque-rate limit (proxsuite);
- ``preload``: ``qp`` plus |tau_i| >= margin by an antagonistic internal force (Mueller 2005;
  :mod:`controllers.preload`);
- ``minmax``: min max_i |tau_i| within the motor limits (exact, on the line).

Constraints are hard (motor limits, a failed motor held at zero torque) or soft (rate limit,
preload). Fallback, always reported in ``status``: a preload whose margins are met only in part
says so ("partial", with the per-motor mask ``preloaded``); when the soft constraints leave no
solution of FF, they are dropped ("relaxed"); when even the hard ones leave none, the torque
within the hard bounds closest to FF in least squares is applied ("infeasible", with its
residual), since a motor cannot exceed its limit anyway.

Failed motor j and singularity. The two remaining motors then have the unique solution of FF
with tau_j = 0, tau = tau_p - (tau_p,j / n_j) n, of norm sqrt(|tau_p|^2 + (tau_p,j / n_j)^2)
(tau_p is orthogonal to n): up to sqrt(1 + 1 / n_j^2) times the minimum-norm torque of all three
motors. n_j is the 2x2 minor of the two remaining rows of G_a over the norm of all three minors
(n is their cross product), so |n_j| -> 0 at the direct singularity of the remaining two-chain
mechanism (its distal links parallel). Where |n_j| < ``singular_tol`` (default 1e-2: an
amplification of up to 100) the sample is reported "singular" and the least-squares torque
within the hard bounds is applied (exact where it fits within them). A strategy never returns a
torque outside the hard bounds without saying so.
"""

from __future__ import annotations

import math
import time
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from controllers.fallback import least_squares_within
from controllers.feedforward import FeedForward, FeedForwardEquation
from gpm import Robot
from gpm.board import Board, Friction
from gpm.errors import InfeasibleError, InputError
from gpm.plant import DAC_LIMIT

OPTIMAL = "optimal"
APPROXIMATE = "approximate"
PARTIAL = "partial"
RELAXED = "relaxed"
INFEASIBLE = "infeasible"
SINGULAR = "singular"
NOT_CONVERGED = "not_converged"
STATUSES = (OPTIMAL, APPROXIMATE, PARTIAL, RELAXED, INFEASIBLE, SINGULAR, NOT_CONVERGED)
"""Result statuses: solved; eq 32 (not meant to solve FF); FF and every hard and rate bound met,
some preload margin not (``DistributionResult.preloaded``); soft constraints dropped; no torque
within the hard bounds (least-squares fallback); failed motor near the singularity of the two
remaining chains (|n_j| < singular_tol, same fallback); solver stopped early (exact 1-D solution
on the line applied instead)."""

SINGULAR_TOL = 1e-2
"""Default ``singular_tol``: a failed motor j's two remaining chains count as singular where
|n_j| < 1e-2, i.e. where they may need up to sqrt(1 + 1/n_j^2) > 100 times the minimum-norm
torque of the three motors (module docstring)."""


class DistributionResult(NamedTuple):
    """Motor torques of one sample and how well they do.

    Attributes:
        tau: Motor torques (3,) [N m].
        residual: Distance of tau from the exact solutions of FF [N m] (0 if exact).
        active: Per motor -1 at its lower bound, +1 at its upper bound, 0 free (3,).
        status: One of :data:`STATUSES`.
        solve_time: Wall time of the distribution (solver included) [s].
        internal: Internal-force level s = n . tau [N m] (0 for ``pinv``). s > 0 puts the three
            distal links in tension where their directions positively span the plane (O inside the
            triangle of the elbows B_i); elsewhere one of them is compressed
            (:mod:`controllers.feedforward`).
        lower: Lower bounds enforced on tau (3,) [N m].
        upper: Upper bounds enforced on tau (3,) [N m].
        preloaded: ``preload`` only: per motor, True where its full margin is met,
            sign(n_i) tau_i >= margin_i (3,) bool; None for the other strategies.
    """

    tau: np.ndarray
    residual: float
    active: np.ndarray
    status: str
    solve_time: float
    internal: float
    lower: np.ndarray
    upper: np.ndarray
    preloaded: np.ndarray | None = None

    def feasible(self, atol: float = 1e-6, bound_tol: float = 1e-8) -> bool:
        """True if tau satisfies FF within ``atol`` [N m] and lies within the bounds (+/- bound_tol)."""
        within = bool(
            np.all(self.tau >= self.lower - bound_tol) and np.all(self.tau <= self.upper + bound_tol)
        )
        return within and self.residual <= atol

    def check(self, atol: float = 1e-6, bound_tol: float = 1e-8) -> DistributionResult:
        """This result if :meth:`feasible`, else :class:`InfeasibleError` naming what failed."""
        if not self.feasible(atol, bound_tol):
            raise InfeasibleError(
                f"distribution status={self.status!r}: tau={self.tau.round(6)} N m, residual "
                f"{self.residual:.3g} N m (atol {atol:.3g}), "
                f"bounds [{self.lower.round(6)}, {self.upper.round(6)}]"
            )
        return self


class MotorFailure(NamedTuple):
    """A motor whose torque is zero from a given time on.

    Attributes:
        motor: 0-based index (0, 1, 2 are the paper's motors 1, 2, 3).
        time: Time of failure [s].
    """

    motor: int
    time: float = 0.0


def _limit(limit: npt.ArrayLike | None, board: Board) -> np.ndarray:
    if limit is None:
        return np.full(3, float(board.to_torque(DAC_LIMIT)))
    lim = np.broadcast_to(np.asarray(limit, dtype=float), (3,)).copy()
    if not np.all(np.isfinite(lim) & (lim > 0)):
        raise InputError(f"limit={limit!r} N m must be finite and > 0 (scalar or 3 values)")
    return lim


def active_set(tau: np.ndarray, lower: np.ndarray, upper: np.ndarray, tol: float = 1e-8) -> np.ndarray:
    """-1 where tau is at its lower bound (also a pinned one, lower = upper), +1 at its upper, else 0."""
    return np.array(
        [
            -1 if x <= lo + tol else (1 if x >= hi - tol else 0)
            for x, lo, hi in zip(tau.tolist(), lower.tolist(), upper.tolist(), strict=True)
        ],
        dtype=np.int8,
    )


def _frozen(x: np.ndarray) -> np.ndarray:
    x = x.copy()
    x.flags.writeable = False
    return x


class Distribution:
    """Base of the strategies: nominal model, motor limits, optional failed motor.

    Args:
        robot: Nominal model (the controller's).
        board: Unit conversions; default ``Board()``.
        friction: Nominal friction (eq 33) included in FF; default Table 2.
        limit: Motor torque limits [N m], scalar or (3,); default 32767 counts / k = 22.1 N m.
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
        self.limit = _limit(limit, self.board)
        if failure is not None:
            if not self.honours_failure:
                raise InputError(
                    f"strategy {self.name!r} does not model a failed motor; use qp, preload or minmax"
                )
            if failure.motor not in (0, 1, 2) or not math.isfinite(failure.time):
                raise InputError(f"failure={failure!r}: motor must be 0, 1 or 2 and time finite [s]")
        self.failure = failure
        W = np.eye(3) if weights is None else np.asarray(weights, dtype=float)
        if W.shape == (3,):
            W = np.diag(W)
        if W.shape != (3, 3) or not np.allclose(W, W.T) or np.linalg.eigvalsh(W).min() <= 0:
            raise InputError(f"weights={weights!r} must be 3 positive values or a 3x3 SPD matrix")
        self.W = W
        if not 0.0 <= singular_tol < 1.0:
            raise InputError(f"singular_tol={singular_tol!r} must be a |n_j| threshold in [0, 1)")
        self.singular_tol = float(singular_tol)
        # the hard bounds, built once (read-only: results share them)
        lo, hi = -self.limit, self.limit.copy()
        self._free_bounds = (_frozen(lo), _frozen(hi))
        if failure is not None:
            lo[failure.motor] = hi[failure.motor] = 0.0
        self._failed_bounds = (_frozen(lo), _frozen(hi))

    def __call__(
        self, theta: npt.ArrayLike, dtheta: npt.ArrayLike, ddtheta: npt.ArrayLike, t: float = 0.0
    ) -> DistributionResult:
        """Motor torques for the desired theta [rad], dtheta [rad/s], ddtheta [rad/s^2] (6,) at t [s]."""
        return self.solve(self.feedforward(theta, dtheta, ddtheta), float(t))

    def solve(self, eq: FeedForwardEquation, t: float) -> DistributionResult:
        """Motor torques for the equation of one sample (hot path: no validation)."""
        raise NotImplementedError

    def reset(self) -> None:
        """Forget the previous sample (warm start, rate limit) before a new run."""

    def hard_bounds(self, t: float) -> tuple[np.ndarray, np.ndarray, int | None]:
        """Motor limits, with a failed motor's torque pinned to 0 after its failure time (read-only)."""
        f = self.failure
        if f is not None and t >= f.time:
            return (*self._failed_bounds, f.motor)
        return (*self._free_bounds, None)

    def fallback(
        self, eq: FeedForwardEquation, lower: np.ndarray, upper: np.ndarray, status: str, t0: float
    ) -> DistributionResult:
        """The least-squares torque within the hard bounds, reported with ``status``."""
        tau = least_squares_within(eq, lower, upper, self.W)
        return self.result(eq, tau, lower, upper, status, t0)

    def result(
        self,
        eq: FeedForwardEquation,
        tau: np.ndarray,
        lower: np.ndarray,
        upper: np.ndarray,
        status: str,
        t0: float,
    ) -> DistributionResult:
        x1, x2, x3 = tau.tolist()
        n1, n2, n3 = eq.n.tolist()
        return DistributionResult(
            tau,
            eq.residual(tau),
            active_set(tau, lower, upper),
            status,
            time.perf_counter() - t0,
            n1 * x1 + n2 * x2 + n3 * x3,
            lower,
            upper,
        )

    def __repr__(self) -> str:
        return f"{type(self).__name__}(limit={self.limit.round(4).tolist()}, failure={self.failure})"


STRATEGIES = ("paper", "pinv", "qp", "preload", "minmax")


def make_distribution(
    name: str, robot: Robot, board: Board | None = None, friction: Friction | None = None, **options: object
) -> Distribution:
    """A strategy by name (one of :data:`STRATEGIES`), options passed to its constructor."""
    from controllers.explicit import MinMaxDistribution, PaperDistribution, PinvDistribution
    from controllers.preload import PreloadDistribution
    from controllers.qp import QPDistribution

    classes = {
        "paper": PaperDistribution,
        "pinv": PinvDistribution,
        "qp": QPDistribution,
        "preload": PreloadDistribution,
        "minmax": MinMaxDistribution,
    }
    if name not in classes:
        raise InputError(f"unknown distribution strategy {name!r}; valid: {', '.join(STRATEGIES)}")
    return classes[name](robot, board, friction, **options)
