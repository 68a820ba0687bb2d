"""Antagonistic preload: the minimum-torque QP with every motor's torque kept away from zero.

Backlash avoidance (Mueller 2005). On the solution line tau = tau_p + s n of FF
(:mod:`controllers.feedforward`) motor i's torque is kept on the side sigma_i = sign(n_i):

    sigma_i tau_i >= margin_i,   i.e.   s >= s_i = (margin_i - sigma_i tau_p,i) / |n_i|,

a lower bound on the internal force s for every motor (the sign pattern a large enough internal
force always reaches). It is continuous along a path as long as n_i keeps its sign.

Fading (``min_null``). Where |n_i| is small (two distal links nearly parallel; on the paper's
circle n_3 changes sign near Lb1 || Lb2) the internal force hardly moves motor i, and s_i grows
like 1 / |n_i|. The margin therefore fades with w_i = min(1, |n_i| / min_null): motor i asks for

    sigma_i tau_i >= m_i' = min(margin_i, w_i^2 margin_i + (1 - w_i^2) sigma_i tau_p,i),

i.e. s >= w_i^2 s_i where s_i > 0: the interpolation between tau_p (w = 0) and the full margin
(w = 1). The internal force it asks for, |n_i| (margin_i - sigma_i tau_p,i) / min_null^2 below
min_null, is bounded and tends to 0 as n_i does, continuously through the sign change of n_i, so
the torques have no jump from the rule itself (only the Coulomb steps of the feed-forward, eq 33,
amplified by at most 1 / min_null on the motors carrying the internal force). A failed motor is
not preloaded. Measured along circle-0.2 (nominal model, default margin 0.5 N m and limits): the
largest one-sample torque step is 1.15 N m with min_null = 0.2 (the default; 1.51 N m with 0.1,
0.65 N m for ``pinv``, whose steps are the Coulomb terms alone), against 2.16 N m for the former
hard threshold, which also dropped motor 3's preload while reporting "optimal"; the peak torque
of motor 2 is 5.37 N m (7.53 N m with 0.1 or the former rule); 94.8 % of the samples meet every
full margin, the others are reported "partial".

Priorities, each step reported in ``status`` (and per motor in ``DistributionResult.preloaded``,
True where sigma_i tau_i >= margin_i):

1. hard bounds, rate limit and margins m_i': the QP (:class:`controllers.qp.QPDistribution`);
   "optimal" if every full margin is met, else "partial";
2. the margins are reachable within the hard bounds but not within this sample's rate box: the
   point of the rate box closest to the margins (the largest s it allows: every margin violation
   decreases with s), i.e. toward the margins at the largest rate ("partial");
3. the margins are not reachable within the hard bounds: no preload, rate limit kept ("relaxed");
4. the rate box leaves no solution of FF: rate limit dropped, margins kept if reachable
   ("relaxed"); then no soft bound at all ("relaxed"); then the least-squares fallback
   ("infeasible").
"""

from __future__ import annotations

import time

import numpy as np
import numpy.typing as npt

from controllers.distribution import (
    INFEASIBLE,
    OPTIMAL,
    PARTIAL,
    RELAXED,
    SINGULAR,
    DistributionResult,
)
from controllers.feedforward import FeedForwardEquation
from controllers.qp import QPDistribution
from gpm import Robot
from gpm.board import Board, Friction
from gpm.errors import InputError


class PreloadDistribution(QPDistribution):
    """(QP) plus an antagonistic preload: every motor's torque at least ``margin`` away from zero.

    Rules, fading and priorities: module docstring. The preload is an internal force s > 0 along
    n (oriented as in :mod:`controllers.feedforward`: all three distal links in tension where the
    end-effector is inside the triangle of the elbows, one of them compressed elsewhere).

    Args:
        margin: Smallest |tau_i| [N m], scalar or (3,).
        min_null: |n_i| below which motor i's margin fades (module docstring), in (0, 1).
        other arguments: see :class:`controllers.qp.QPDistribution`.
    """

    name = "preload"

    def __init__(
        self,
        robot: Robot,
        board: Board | None = None,
        friction: Friction | None = None,
        *,
        margin: npt.ArrayLike = 0.5,
        min_null: float = 0.2,
        **options: object,
    ) -> None:
        m = np.broadcast_to(np.asarray(margin, dtype=float), (3,)).copy()
        if not np.all(np.isfinite(m) & (m >= 0)):
            raise InputError(f"margin={margin!r} N m must be finite and >= 0")
        if not 0.0 < min_null < 1.0:
            raise InputError(f"min_null={min_null!r} must be in (0, 1) (|n| = 1)")
        self.margin = m
        self.min_null = float(min_null)
        super().__init__(robot, board, friction, **options)

    def needs(self, eq: FeedForwardEquation, failed: int | None) -> list[float]:
        """The internal force [N m] each preloaded motor asks for: s >= min(s_i, w_i^2 s_i) (module
        docstring), w_i^2 s_i = |n_i| (margin_i - sigma_i tau_p,i) / min_null^2 below min_null."""
        out = []
        mn = self.min_null
        for i, (n, tp, m) in enumerate(
            zip(eq.n.tolist(), eq.tau_p.tolist(), self.margin.tolist(), strict=True)
        ):
            a = abs(n)
            if i != failed and a > 0.0:
                short = m - (tp if n > 0.0 else -tp)  # margin_i - sigma_i tau_p,i
                out.append(short * a / (mn * mn) if 0.0 < short and a < mn else short / a)
        return out

    @staticmethod
    def with_needs(
        eq: FeedForwardEquation, lower: np.ndarray, upper: np.ndarray, needs: list[float]
    ) -> tuple[np.ndarray, np.ndarray]:
        """The box [lower, upper] with the faded margins: s >= max(needs) on the solution line.

        Enforced as one bound on the motor j of largest |n_j|, sigma_j tau_j >= sigma_j tau_p,j +
        |n_j| max(needs): the same solutions as a bound sigma_i tau_i >= m_i' on every motor, but a
        box face cutting the line steeply, which proxsuite meets to its accuracy (faces of motors
        with |n_i| ~ 0.05 made it stall).
        """
        lo, hi = lower.copy(), upper.copy()
        if needs:
            n = eq.n.tolist()
            j = max(range(3), key=lambda i: abs(n[i]))
            x = float(eq.tau_p[j]) + max(needs) * n[j]
            if n[j] > 0.0:
                lo[j] = max(lo[j], x)
            else:
                hi[j] = min(hi[j], x)
        return lo, hi

    def preloaded(self, eq: FeedForwardEquation, tau: np.ndarray, failed: int | None) -> np.ndarray:
        """Per motor: the full margin met, sign(n_i) tau_i >= margin_i - 1e-9 N m (failed: False)."""
        met = np.sign(eq.n) * tau >= self.margin - 1e-9
        if failed is not None:
            met[failed] = False
        return met

    def _done(
        self, eq: FeedForwardEquation, res: DistributionResult, failed: int | None, t: float
    ) -> DistributionResult:
        """res with its ``preloaded`` mask ("optimal" turned "partial" if a full margin is missed)."""
        met = self.preloaded(eq, res.tau, failed)
        status = res.status
        if status == OPTIMAL and not all(met[i] for i in range(3) if i != failed):
            status = PARTIAL
        return self._remember(res._replace(status=status, preloaded=met), t)

    def solve(self, eq: FeedForwardEquation, t: float) -> DistributionResult:
        t0 = time.perf_counter()
        lower, upper, failed = self.hard_bounds(t)
        if failed is not None and abs(eq.n[failed]) < self.singular_tol:
            return self._done(eq, self.fallback(eq, lower, upper, SINGULAR, t0), failed, t)
        needs = self.needs(eq, failed)
        rated = self.rate_bounds(t, lower, upper)
        reachable = self._feasible(eq, *self.with_needs(eq, lower, upper, needs))
        if rated is not None and self._feasible(eq, *rated):
            lo, hi = rated
            if reachable:
                box = self.with_needs(eq, lo, hi, needs)
                if self._feasible(eq, *box):  # 1.
                    return self._done(eq, self.box_solution(eq, *box, OPTIMAL, t0), failed, t)
                s_hi = eq.interval(lo, hi)[1]  # 2. toward the margins at the largest rate
                tau = np.clip(eq.tau_p + s_hi * eq.n, lo, hi)
                return self._done(eq, self.result(eq, tau, lo, hi, PARTIAL, t0), failed, t)
            return self._done(eq, self.box_solution(eq, lo, hi, RELAXED, t0), failed, t)  # 3.
        status = OPTIMAL if rated is None else RELAXED  # 4.
        if reachable:
            box = self.with_needs(eq, lower, upper, needs)
            return self._done(eq, self.box_solution(eq, *box, status, t0), failed, t)
        if not self._feasible(eq, lower, upper):
            return self._done(eq, self.fallback(eq, lower, upper, INFEASIBLE, t0), failed, t)
        return self._done(eq, self.box_solution(eq, lower, upper, RELAXED, t0), failed, t)
