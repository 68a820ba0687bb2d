"""Minimum-torque distribution by quadratic programming (proxsuite).

    min_tau  tau^T W tau   s.t.  G_a^T tau = b   (FF),   lower <= tau <= upper           (QP)

The bounds hold the motor limits and a failed motor's zero torque (hard), intersected with an
optional torque-rate limit |tau - tau_prev| <= rate dt (soft; the preload margins of
:mod:`controllers.preload` are soft bounds too). All are box constraints of one proxsuite dense QP
(``box_constraints=True``), built once and warm-started from the previous sample
(``update`` + ``solve``). Before solving, the feasible range of the internal force s on the
solution line is computed exactly (:meth:`FeedForwardEquation.interval`), so that an
infeasible set of bounds is recognised by arithmetic, not by the solver's tolerances; the
fallbacks are those of :mod:`controllers.distribution`.

Screening (``screen=True``, the default). The minimizer of tau^T W tau on the solution line
alone is closed form, tau* = tau_p + s* n, s* = -n^T W tau_p / n^T W n (tau_p for W = I). When
tau* lies strictly inside the bounds it satisfies the KKT conditions of (QP) with every bound
multiplier zero, so it *is* the solution, and the solver is not called. proxsuite solves every
sample where a bound may be active (limits, failed motor, rate limit, preload); its warm start
is then its previous solution. On the paper's trajectories no limit binds, so the screened QP
costs about as much as ``pinv``; ``screen=False`` calls proxsuite at every sample
(``solver_calls`` counts the calls since :meth:`QPDistribution.reset`). :meth:`QPDistribution.screened`
is the same screened sample taken from the equation's numbers, without building the equation
and its result record (the controller's hot path; :class:`controllers.AugmentedPD` builds the
record only when ``last`` is read).
"""

from __future__ import annotations

import math
import time

import numpy as np
import numpy.typing as npt
import proxsuite

from controllers.distribution import (
    INFEASIBLE,
    NOT_CONVERGED,
    OPTIMAL,
    RELAXED,
    SINGULAR,
    SINGULAR_TOL,
    Distribution,
    DistributionResult,
    MotorFailure,
)
from controllers.feedforward import FeedForwardEquation
from gpm import Robot
from gpm.board import Board, Friction
from gpm.errors import InputError

_SOLVED = proxsuite.proxqp.PROXQP_SOLVED
_NONE_ACTIVE = np.zeros(3, dtype=np.int8)
_NONE_ACTIVE.flags.writeable = False


def _interior_range(lower: np.ndarray, upper: np.ndarray) -> tuple[float, ...]:
    """(lo_1, hi_1, lo_2, ...) [N m]: x_i is strictly inside its bounds when lo_i < x_i < hi_i,
    lo_i = lower_i + 1e-9 (1 + |lower_i|), hi_i = upper_i - 1e-9 (1 + |upper_i|)."""
    l1, l2, l3 = lower.tolist()
    u1, u2, u3 = upper.tolist()
    tol = 1e-9
    return (
        l1 + tol * (1.0 + abs(l1)), u1 - tol * (1.0 + abs(u1)),
        l2 + tol * (1.0 + abs(l2)), u2 - tol * (1.0 + abs(u2)),
        l3 + tol * (1.0 + abs(l3)), u3 - tol * (1.0 + abs(u3)),
    )  # fmt: skip


def _strictly_inside(x1: float, x2: float, x3: float, lower: np.ndarray, upper: np.ndarray) -> bool:
    """Every x_i strictly inside its bounds by 1e-9 (1 + |bound|) [N m] (:func:`_interior_range`)."""
    lo1, hi1, lo2, hi2, lo3, hi3 = _interior_range(lower, upper)
    return lo1 < x1 < hi1 and lo2 < x2 < hi2 and lo3 < x3 < hi3


class QPDistribution(Distribution):
    """Minimum tau^T W tau satisfying FF within motor limits (and a rate limit), by proxsuite.

    Without active bounds and with W = I this is ``pinv``. Honours a failed motor: the two
    remaining motors then have the unique solution of FF, if it exists within their limits.

    Args:
        robot, board, friction, limit, failure, weights, singular_tol: see :class:`Distribution`.
        rate_limit: Largest torque rate |dtau/dt| [N m/s], scalar or (3,); None for none.
        eps_abs: proxsuite's absolute accuracy on the residuals [N, N m].
        max_iter: proxsuite's iteration limit.
        screen: Return the line optimum without the solver when it is strictly inside the
            bounds (module docstring).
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
        eps_abs: float = 1e-11,
        max_iter: int = 200,
        screen: bool = True,
    ) -> None:
        super().__init__(
            robot, board, friction, limit=limit, failure=failure, weights=weights, singular_tol=singular_tol
        )
        if rate_limit is None:
            self.rate_limit = None
        else:
            rate = np.broadcast_to(np.asarray(rate_limit, dtype=float), (3,)).copy()
            if not np.all(np.isfinite(rate) & (rate > 0)):
                raise InputError(f"rate_limit={rate_limit!r} N m/s must be finite and > 0")
            self.rate_limit = rate
        if not (math.isfinite(eps_abs) and eps_abs > 0):
            raise InputError(f"eps_abs={eps_abs!r} must be finite and > 0")
        self.eps_abs = float(eps_abs)
        self.screen = bool(screen)
        self.max_iter = int(max_iter)
        self._H = 2.0 * self.W
        self._identity = bool(np.array_equal(self.W, np.eye(3)))
        self._g = np.zeros(3)
        self._At = np.empty((2, 3))
        self.qp = self._new_qp()
        # screened() may stand in for solve() only where the methods it mirrors are this class's own
        cls = type(self)
        self._plain = all(
            getattr(cls, name) is getattr(QPDistribution, name)
            for name in ("solve", "interior_optimum", "hard_bounds", "screened", "screened_result")
        )
        self._range_cache: tuple = (None, None, ())
        self.reset()

    def _new_qp(self) -> proxsuite.proxqp.dense.QP:
        qp = proxsuite.proxqp.dense.QP(3, 2, 0, True)
        qp.settings.eps_abs = self.eps_abs
        qp.settings.eps_rel = 0.0
        qp.settings.max_iter = self.max_iter
        qp.settings.verbose = False
        qp.settings.initial_guess = proxsuite.proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
        return qp

    def reset(self) -> None:
        """Cold start at the next sample; forget the previous torque of the rate limit."""
        self._ready = False
        self.solver_calls = 0
        self._boxes: tuple[np.ndarray, np.ndarray] | None = None
        self._tau_prev: np.ndarray | None = None
        self._t_prev = -math.inf

    def rate_bounds(
        self, t: float, lower: np.ndarray, upper: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray] | None:
        """Hard bounds intersected with the rate limit |tau - tau_prev| <= rate (t - t_prev)
        (None without a rate limit or a previous sample)."""
        if self.rate_limit is None or self._tau_prev is None or not t > self._t_prev:
            return None
        step = self.rate_limit * (t - self._t_prev)
        return np.maximum(lower, self._tau_prev - step), np.minimum(upper, self._tau_prev + step)

    def qp_solve(self, eq: FeedForwardEquation, lower: np.ndarray, upper: np.ndarray) -> np.ndarray | None:
        """Solve (QP) with these bounds (a nonempty range on the line); None if not converged.

        Warm start: ``update`` + ``solve`` from the previous solution; the boxes are passed only
        when they changed (the motor limits are one pair of arrays, :meth:`hard_bounds`).
        """
        self.solver_calls += 1
        At = self._At
        At[:, :] = eq.Ga.T
        qp = self.qp
        if not self._ready:
            qp.init(self._H, self._g, At, eq.b, None, None, None, lower, upper)
            self._ready, self._boxes = True, (lower, upper)
        elif self._boxes is not None and lower is self._boxes[0] and upper is self._boxes[1]:
            qp.update(A=At, b=eq.b)
        else:
            qp.update(A=At, b=eq.b, l_box=lower, u_box=upper)
            self._boxes = (lower, upper)
        qp.solve()
        if qp.results.info.status != _SOLVED:  # once more from a cold start
            qp.init(self._H, self._g, At, eq.b, None, None, None, lower, upper)
            self._boxes = (lower, upper)
            qp.solve()
            if qp.results.info.status != _SOLVED:
                self._ready = False  # the next sample starts cold rather than from a bad iterate
                return None
        return self.polish(eq, qp.results.x, lower, upper)

    @staticmethod
    def polish(eq: FeedForwardEquation, x: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
        """The solver's x put exactly on the solution line, at its active bound if it has one.

        proxsuite meets the equality and the bounds to its tolerance (~1e-11). With the active
        set it identified (motors within 1e-7 N m of a bound), the optimum is the point of the
        line tau_p + s n where the best-conditioned active motor (largest |n_i|) is exactly at
        its bound; with none active, s = n . x. (Active-set polishing, as in OSQP.)
        """
        tp, n = eq.tau_p.tolist(), eq.n.tolist()
        xs, lo, hi = x.tolist(), lower.tolist(), upper.tolist()
        s = n[0] * xs[0] + n[1] * xs[1] + n[2] * xs[2]
        best = 1e-6
        for i in range(3):
            bound = lo[i] if xs[i] - lo[i] < 1e-7 else (hi[i] if hi[i] - xs[i] < 1e-7 else None)
            if bound is not None and abs(n[i]) > best:
                s, best = (bound - tp[i]) / n[i], abs(n[i])
        return np.array((tp[0] + s * n[0], tp[1] + s * n[1], tp[2] + s * n[2])).clip(lower, upper)

    def line_solution(self, eq: FeedForwardEquation, s_lo: float, s_hi: float) -> np.ndarray:
        """(QP) exactly on the line: s = -n^T W tau_p / n^T W n clamped to [s_lo, s_hi]."""
        tp = eq.tau_p
        Wn = self.W @ eq.n
        s = min(max(-float(tp @ Wn) / float(eq.n @ Wn), s_lo), s_hi)
        return tp + s * eq.n

    def interior_optimum(
        self, eq: FeedForwardEquation, lower: np.ndarray, upper: np.ndarray
    ) -> np.ndarray | None:
        """tau* = tau_p + s* n, the minimizer on the line alone, if strictly inside the bounds
        (by 1e-9 (1 + |bound|) N m; then it solves (QP) exactly), else None."""
        tp = eq.tau_p
        if self._identity:
            x1, x2, x3 = tp.tolist()
        else:
            x1, x2, x3 = self.line_solution(eq, -math.inf, math.inf).tolist()
        if _strictly_inside(x1, x2, x3, lower, upper):
            return tp if self._identity else np.array((x1, x2, x3))
        return None

    @staticmethod
    def _feasible(eq: FeedForwardEquation, lower: np.ndarray, upper: np.ndarray) -> bool:
        """Some solution of FF within the bounds: tau_p itself (the usual case, 3 comparisons),
        else a nonempty range of the internal force (:meth:`FeedForwardEquation.interval`)."""
        x1, x2, x3 = eq.tau_p.tolist()
        l1, l2, l3 = lower.tolist()
        u1, u2, u3 = upper.tolist()
        if l1 <= x1 <= u1 and l2 <= x2 <= u2 and l3 <= x3 <= u3:
            return True
        s_lo, s_hi = eq.interval(lower, upper)
        return s_lo <= s_hi

    def solve(self, eq: FeedForwardEquation, t: float) -> DistributionResult:
        t0 = time.perf_counter()
        lower, upper, failed = self.hard_bounds(t)
        if failed is not None and abs(eq.n[failed]) < self.singular_tol:
            return self._remember(self.fallback(eq, lower, upper, SINGULAR, t0), t)
        status = OPTIMAL
        rated = self.rate_bounds(t, lower, upper)
        if rated is None and self.screen:  # the usual sample: no rate limit, no bound active
            tau = self.interior_optimum(eq, lower, upper)
            if tau is not None:
                return self._remember(self._interior(eq, tau, lower, upper, status, t0), t)
        if rated is not None and self._feasible(eq, *rated):
            lower, upper = rated
        else:
            if rated is not None:
                status = RELAXED
            if not self._feasible(eq, lower, upper):
                return self._remember(self.fallback(eq, lower, upper, INFEASIBLE, t0), t)
        return self._remember(self.box_solution(eq, lower, upper, status, t0, rated is not None), t)

    def box_solution(
        self,
        eq: FeedForwardEquation,
        lower: np.ndarray,
        upper: np.ndarray,
        status: str,
        t0: float,
        screen: bool = True,
    ) -> DistributionResult:
        """(QP) with these bounds (some solution of FF within them): the screened interior optimum
        (if ``screen`` and :attr:`screen`), else proxsuite, else the exact line solution
        ("not_converged")."""
        tau = self.interior_optimum(eq, lower, upper) if self.screen and screen else None
        if tau is not None:
            return self._interior(eq, tau, lower, upper, status, t0)
        tau = self.qp_solve(eq, lower, upper)
        if tau is None:
            tau, status = self.line_solution(eq, *eq.interval(lower, upper)), NOT_CONVERGED
        return self.result(eq, tau, lower, upper, status, t0)

    def _interior(
        self,
        eq: FeedForwardEquation,
        tau: np.ndarray,
        lower: np.ndarray,
        upper: np.ndarray,
        status: str,
        t0: float,
    ) -> DistributionResult:
        """The result of a screened sample: on the line by construction (residual 0 for tau_p,
        rounding otherwise), no bound active."""
        x1, x2, x3 = tau.tolist()
        n1, n2, n3 = eq.n.tolist()
        residual = 0.0 if tau is eq.tau_p else eq.residual(tau)
        elapsed = time.perf_counter() - t0
        return DistributionResult(
            tau, residual, _NONE_ACTIVE, status, elapsed, n1 * x1 + n2 * x2 + n3 * x3, lower, upper
        )

    def screened(self, values: tuple[float, ...], t: float) -> tuple | None:
        """:meth:`solve`'s usual sample without building its equation or result: the equation's
        23 numbers (:meth:`FeedForward.equation_values`) in, and, when :meth:`solve` would return
        the screened tau_p (W = I, ``screen``, no rate limit, tau_p strictly inside the hard
        bounds, the test of :meth:`interior_optimum`), ``(tau_1, tau_2, tau_3, lower, upper,
        solve_time)`` out ([N m], [s]; :meth:`screened_result` makes it the record); else None
        (call :meth:`solve`). Leaves the state :meth:`solve` leaves, except that the previous
        torque of the rate limit is forgotten (there is no rate limit)."""
        if not (self._plain and self._identity and self.screen and self.rate_limit is None):
            return None
        t0 = time.perf_counter()
        lower, upper, failed = self.hard_bounds(t)
        if failed is not None and abs(values[8 + failed]) < self.singular_tol:
            return None
        x1, x2, x3 = values[20:23]
        cache = self._range_cache  # the hard bounds are read-only arrays: cached by identity
        if cache[0] is lower and cache[1] is upper:
            lo1, hi1, lo2, hi2, lo3, hi3 = cache[2]
        else:
            lo1, hi1, lo2, hi2, lo3, hi3 = rng = _interior_range(lower, upper)
            if not (lower.flags.writeable or upper.flags.writeable):
                self._range_cache = (lower, upper, rng)
        if lo1 < x1 < hi1 and lo2 < x2 < hi2 and lo3 < x3 < hi3:
            self._tau_prev, self._t_prev = None, t
            return x1, x2, x3, lower, upper, time.perf_counter() - t0
        return None

    @staticmethod
    def screened_result(values: tuple[float, ...], screened: tuple) -> DistributionResult:
        """The record :meth:`solve` returns for a sample :meth:`screened` answered (same fields:
        tau = tau_p, residual 0, no bound active, internal n . tau)."""
        x1, x2, x3, lower, upper, elapsed = screened
        n1, n2, n3 = values[8:11]
        internal = n1 * x1 + n2 * x2 + n3 * x3
        return DistributionResult(
            np.array((x1, x2, x3)), 0.0, _NONE_ACTIVE, OPTIMAL, elapsed, internal, lower, upper
        )

    def _remember(self, res: DistributionResult, t: float) -> DistributionResult:
        self._tau_prev, self._t_prev = res.tau.copy(), t  # the caller may write into res.tau
        return res
