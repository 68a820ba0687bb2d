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
not preloaded. The default min_null = 0.2 trades the largest one-sample torque step against the
share of samples that meet every full margin (figures along the paper's circle: README).

Priorities, each step reported in ``status`` (and per motor in ``DistributionResult.preloaded``,
True where sigma_i tau_i >= margin_i):

1. hard bounds, rate limit and margins m_i': the QP (:class:`controllers.qp.QPDistribution`) on
   the part s >= s_need of the line that they leave;
   "optimal" if every full margin is met, else "partial";
2. the margins are reachable within the hard bounds but not within this sample's rate box: the
   point of the rate box closest to the margins (the largest s it allows: every margin violation
   decreases with s), i.e. toward the margins at the largest rate ("partial");
3. the margins are not reachable within the hard bounds: no preload, rate limit kept ("relaxed");
4. the rate box leaves no solution of FF: rate limit dropped, margins kept if reachable
   ("relaxed"); then no soft bound at all ("relaxed"); then the fallback of
   :mod:`controllers.distribution`, the torque within the hard bounds nearest to FF ("infeasible").
"""

from __future__ import annotations

import math
import time

import numpy as np
import numpy.typing as npt

from controllers import solution_line as line
from controllers.distribution import SINGULAR_TOL, MotorFailure
from controllers.distribution_result import DistributionResult, Status
from controllers.feedforward import FeedForwardEquation
from controllers.qp import EPS_ABS, MAX_ITER, QPDistribution
from gpm import Board, Friction, Robot
from gpm.validation import in_range, per_motor


class PreloadDistribution(QPDistribution):
    """(QP) plus an antagonistic preload: every motor's torque at least ``margin`` away from zero.

    Rules, fading and priorities: module docstring. The preload is an internal force s > 0 along
    n (oriented as in :func:`gpm.kinematics.null_direction`: all three distal links in tension
    where the end-effector is inside the triangle of the elbows, one of them compressed elsewhere).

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
        limit: npt.ArrayLike | None = None,
        failure: MotorFailure | None = None,
        weights: npt.ArrayLike | None = None,
        singular_tol: float = SINGULAR_TOL,
        rate_limit: npt.ArrayLike | None = None,
        solver: str = "exact",
        eps_abs: float = EPS_ABS,
        max_iter: int = MAX_ITER,
    ) -> None:
        self.margin = per_motor("margin", margin, "N m", allow_zero=True)
        self.min_null = in_range("min_null", min_null, 0.0, 1.0, "", closed=(False, False))
        super().__init__(
            robot, board, friction, limit=limit, failure=failure, weights=weights, singular_tol=singular_tol,
            rate_limit=rate_limit, solver=solver, eps_abs=eps_abs, max_iter=max_iter,
        )  # fmt: skip

    def needs(self, eq: FeedForwardEquation, failed: int | None) -> float:
        """The internal force [N m] the preload asks for: s >= max_i min(s_i, w_i^2 s_i) (module
        docstring), w_i^2 s_i = |n_i| (margin_i - sigma_i tau_p,i) / min_null^2 below min_null;
        -inf when no motor asks."""
        need = -math.inf
        mn = self.min_null
        for i, (n, tp, m) in enumerate(
            zip(eq.n.tolist(), eq.tau_p.tolist(), self.margin.tolist(), strict=True)
        ):
            a = abs(n)
            if i != failed and a > 0.0:
                short = m - (tp if n > 0.0 else -tp)  # margin_i - sigma_i tau_p,i
                need = max(need, short * a / (mn * mn) if 0.0 < short and a < mn else short / a)
        return need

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
        if status == Status.OPTIMAL and not all(met[i] for i in range(3) if i != failed):
            status = Status.PARTIAL
        return self._remember(res._replace(status=status, preloaded=met), t)

    def solve(self, eq: FeedForwardEquation, t: float) -> DistributionResult:
        t0 = time.perf_counter()
        hard_box, failed = self.hard_bounds(t)
        if failed is not None and abs(eq.n[failed]) < self.singular_tol:
            return self._done(eq, self.fallback(eq, hard_box, Status.SINGULAR, t0), failed, t)
        tp, n = eq.tau_p.tolist(), eq.n.tolist()
        need = self.needs(eq, failed)
        hard = line.interval(tp, n, hard_box.lo, hard_box.hi)
        reachable = hard[0] <= hard[1] and need <= hard[1]
        rated = self.rate_bounds(t, hard_box)
        rate = None if rated is None else line.interval(tp, n, rated.lo, rated.hi)
        if rated is not None and rate[0] <= rate[1]:  # type: ignore[index]
            if reachable:
                if need <= rate[1]:  # type: ignore[index]  # 1.
                    res = self.optimum(eq, rated, (max(rate[0], need), rate[1]), Status.OPTIMAL, t0)  # type: ignore[index]
                else:  # 2. toward the margins at the largest rate
                    res = self.result(eq, rate[1], rated, Status.PARTIAL, t0)  # type: ignore[index]
                return self._done(eq, res, failed, t)
            return self._done(eq, self.optimum(eq, rated, rate, Status.RELAXED, t0), failed, t)  # type: ignore[arg-type]  # 3.
        status = Status.OPTIMAL if rated is None else Status.RELAXED  # 4.
        if reachable:
            res = self.optimum(eq, hard_box, (max(hard[0], need), hard[1]), status, t0)
        elif hard[0] <= hard[1]:
            res = self.optimum(eq, hard_box, hard, Status.RELAXED, t0)
        else:
            res = self.fallback(eq, hard_box, Status.INFEASIBLE, t0)
        return self._done(eq, res, failed, t)
