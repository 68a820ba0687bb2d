"""Minimum-torque distribution: the quadratic program of the redundant actuation, solved exactly.

    min_tau  tau^T W tau   s.t.  G_a^T tau = b   (FF),   lower <= tau <= upper           (QP)

The bounds hold the motor limits and a failed motor's zero torque (hard), intersected with an
optional torque-rate limit |tau - tau_prev| <= rate (t - t_prev) (soft; the preload margins of
:mod:`controllers.preload` are soft bounds too). The equality leaves the line tau_p + s n, the
bounds an interval of s (:func:`controllers.solution_line.interval`), and the objective is a
convex quadratic in s: the solution is the clamp of its minimizer to the interval
(:func:`controllers.solution_line.weighted_min_norm`), exact and closed form, whether bounds
bind or not. ``solver="proxsuite"`` solves the same QP with proxsuite's dense solver instead
(``box_constraints``, warm-started from the previous sample, a truly cold restart when it fails;
its answer is put on the line, x -> s = n . x clamped to the interval), for comparison or for a
formulation beyond this one; the fallbacks are those of :mod:`controllers.distribution`.
"""

from __future__ import annotations

import math
import time

import numpy as np
import numpy.typing as npt
import proxsuite

from controllers import solution_line as line
from controllers.distribution import SINGULAR_TOL, Distribution, MotorFailure
from controllers.distribution_result import Box, DistributionResult, Status
from controllers.feedforward import FeedForwardEquation
from gpm import Board, Friction, InputError, Robot
from gpm.validation import choice, integer, per_motor, positive

SOLVERS = ("exact", "proxsuite")

EPS_ABS = 1e-11
"""proxsuite's default absolute accuracy on the residuals of (QP) [N for the equality, N m for the
bounds] (``solver="proxsuite"``)."""

MAX_ITER = 200
"""proxsuite's default iteration limit."""
"""``solver`` of :class:`QPDistribution`: the closed form on the solution line, or proxsuite."""

_SOLVED = proxsuite.proxqp.PROXQP_SOLVED


class QPDistribution(Distribution):
    """Minimum tau^T W tau satisfying FF within motor limits (and a rate limit): the exact QP.

    Without active bounds and with W = I this is ``pinv``. Honours a failed motor: the two
    remaining motors then have the unique solution of FF, if it exists within their limits.

    Args:
        robot, board, friction, limit, failure, weights, singular_tol: see :class:`Distribution`.
        rate_limit: Largest torque rate |dtau/dt| [N m/s], scalar or (3,); None for none. With a
            rate limit every call needs its time t, increasing since :meth:`reset`.
        solver: "exact" (closed form on the solution line, default) or "proxsuite".
        eps_abs: proxsuite's absolute accuracy on the residuals [N, N m] (``solver="proxsuite"``).
        max_iter: proxsuite's iteration limit.
    """

    name = "qp"
    honours_failure = True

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
        rate_limit: npt.ArrayLike | None = None,
        solver: str = "exact",
        eps_abs: float = EPS_ABS,
        max_iter: int = MAX_ITER,
    ) -> None:
        super().__init__(
            robot, board, friction, limit=limit, failure=failure, weights=weights, singular_tol=singular_tol
        )
        self.rate_limit = None if rate_limit is None else per_motor("rate_limit", rate_limit, "N m/s")
        self.solver = choice("solver", solver, SOLVERS)
        self.eps_abs = positive("eps_abs", eps_abs, "N m")
        self.max_iter = integer("max_iter", max_iter, minimum=1)
        self._H = 2.0 * (np.eye(3) if self.W is None else self.W)
        self.reset()

    def reset(self) -> None:
        """Forget the previous torque of the rate limit and the solver's warm start."""
        self.solver_calls = 0
        self._qp: proxsuite.proxqp.dense.QP | None = None
        self._tau_prev: tuple[float, float, float] | None = None
        self._t_prev = -math.inf

    def _time(self, t: float | None) -> float:
        if t is None and self.rate_limit is not None:
            raise InputError(
                "a strategy with a rate limit needs the sample time t [s] of every call",
                name="t",
                value=None,
                expected="the sample time [s]",
            )
        return super()._time(t)

    def rate_bounds(self, t: float, hard: Box) -> Box | None:
        """Hard bounds intersected with |tau - tau_prev| <= rate (t - t_prev) [N m] (None without a
        rate limit or before the first sample since :meth:`reset`); possibly empty.

        Raises:
            InputError: t is not after the previous sample's time.
        """
        if self.rate_limit is None or self._tau_prev is None:
            return None
        if not t > self._t_prev:
            raise InputError(
                f"the rate limit needs increasing sample times: t={t!r} s after t={self._t_prev!r} s; "
                f"call reset() before a new run",
                name="t",
                value=t,
                expected=f"> {self._t_prev!r} s",
            )
        step = self.rate_limit * (t - self._t_prev)
        prev = np.array(self._tau_prev)
        return Box.of(np.maximum(hard.lower, prev - step), np.minimum(hard.upper, prev + step))

    def solve(self, eq: FeedForwardEquation, t: float) -> DistributionResult:
        t0 = time.perf_counter()
        hard, failed = self.hard_bounds(t)
        if failed is not None and abs(eq.n[failed]) < self.singular_tol:
            return self._remember(self.fallback(eq, hard, Status.SINGULAR, t0), t)
        tp, n = eq.tau_p.tolist(), eq.n.tolist()
        status = Status.OPTIMAL
        rated = self.rate_bounds(t, hard)
        if rated is not None:
            s_range = line.interval(tp, n, rated.lo, rated.hi)
            if not line.is_empty(s_range):
                return self._remember(self.optimum(eq, rated, s_range, status, t0), t)
            status = Status.RELAXED
        s_range = line.interval(tp, n, hard.lo, hard.hi)
        if line.is_empty(s_range):
            return self._remember(self.fallback(eq, hard, Status.INFEASIBLE, t0), t)
        return self._remember(self.optimum(eq, hard, s_range, status, t0), t)

    def optimum(
        self, eq: FeedForwardEquation, box: Box, s_range: tuple[float, float], status: Status, t0: float
    ) -> DistributionResult:
        """(QP) within the box, whose interval of s on the line is ``s_range`` (nonempty)."""
        s = line.weighted_min_norm(eq.tau_p.tolist(), eq.n.tolist(), self._W_rows, *s_range)
        if self.solver == "proxsuite":
            x = self._proxsuite(eq, box.lower, box.upper)
            if x is None:  # a soft constraint dropped stays the status: only "optimal" is replaced
                status = Status.NOT_CONVERGED if status == Status.OPTIMAL else status
            else:  # the solver's point put on the line: s = n . (x - tau_p) / n . n
                n = eq.n
                s = line.clamp(float(n @ (x - eq.tau_p)) / float(n @ n), *s_range)
        return self.result(eq, s, box, status, t0)

    def _new_qp(self, warm: bool) -> proxsuite.proxqp.dense.QP:
        qp = proxsuite.proxqp.dense.QP(3, 2, 0, True)
        qp.settings.eps_abs = self.eps_abs
        qp.settings.eps_rel = 0.0
        qp.settings.max_iter = self.max_iter
        qp.settings.verbose = False
        guess = proxsuite.proxqp.InitialGuess
        qp.settings.initial_guess = (
            guess.WARM_START_WITH_PREVIOUS_RESULT if warm else guess.EQUALITY_CONSTRAINED_INITIAL_GUESS
        )
        return qp

    def _proxsuite(self, eq: FeedForwardEquation, lower: np.ndarray, upper: np.ndarray) -> np.ndarray | None:
        """proxsuite's solution x (3,) of (QP), warm-started; None if it did not converge even from
        a fresh, cold solver (which then also starts the next sample)."""
        self.solver_calls += 1
        A, b, g = np.ascontiguousarray(eq.Ga.T), eq.b, np.zeros(3)
        qp = self._qp
        if qp is None:
            qp = self._new_qp(warm=True)
            qp.init(self._H, g, A, b, None, None, None, lower, upper)
        else:
            qp.update(A=A, b=b, l_box=lower, u_box=upper)
        qp.solve()
        if qp.results.info.status != _SOLVED:  # a stale warm start: once more, truly cold
            qp = self._new_qp(warm=False)
            qp.init(self._H, g, A, b, None, None, None, lower, upper)
            qp.solve()
            qp.settings.initial_guess = proxsuite.proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
            if qp.results.info.status != _SOLVED:
                self._qp = None
                return None
        self._qp = qp
        return np.array(qp.results.x)

    def _remember(self, res: DistributionResult, t: float) -> DistributionResult:
        self._tau_prev, self._t_prev = tuple(res.tau.tolist()), t
        return res

    def __repr__(self) -> str:
        rate = None if self.rate_limit is None else self.rate_limit.round(4).tolist()
        limit = self.limit.round(4).tolist()
        return f"{type(self).__name__}(limit={limit}, failure={self.failure}, rate_limit={rate})"
