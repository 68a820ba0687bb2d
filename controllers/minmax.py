"""The min-max distribution: the smallest peak motor torque that satisfies FF within the limits."""

from __future__ import annotations

import time

from controllers import solution_line as line
from controllers.distribution import Distribution
from controllers.distribution_result import DistributionResult, Status
from controllers.feedforward import FeedForwardEquation


class MinMaxDistribution(Distribution):
    """The torques satisfying FF with the smallest largest |tau_i|, within the motor limits.

    Exact on the 1-D solution line (:func:`controllers.solution_line.minmax`), with the feasible
    range of s set by the limits (and by a failed motor, which pins s to one point). Fallbacks as
    in :mod:`controllers.distribution`.
    """

    name = "minmax"
    honours_failure = True

    def solve(self, eq: FeedForwardEquation, t: float) -> DistributionResult:
        t0 = time.perf_counter()
        box, failed = self.hard_bounds(t)
        if failed is not None and abs(eq.n[failed]) < self.singular_tol:
            return self.fallback(eq, box, Status.SINGULAR, t0)
        tp, n = eq.tau_p.tolist(), eq.n.tolist()
        s_lo, s_hi = line.interval(tp, n, box.lo, box.hi)
        if not s_lo <= s_hi:
            return self.fallback(eq, box, Status.INFEASIBLE, t0)
        return self.result(eq, line.minmax(tp, n, s_lo, s_hi), box, Status.OPTIMAL, t0)
