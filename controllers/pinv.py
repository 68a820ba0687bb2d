"""The minimum-norm distribution: the Moore-Penrose solution of FF, no internal force."""

from __future__ import annotations

import time

from controllers.distribution import Distribution
from controllers.distribution_result import DistributionResult, Status
from controllers.feedforward import FeedForwardEquation


class PinvDistribution(Distribution):
    """Minimum 2-norm torques satisfying FF: tau = G_a (G_a^T G_a)^-1 b = tau_p, no internal force.

    The pseudo-inverse solution of G_a^T tau = b. Limits are not enforced: where tau_p exceeds
    them the status says so (:attr:`Status.LIMITS_EXCEEDED`).
    """

    name = "pinv"

    def solve(self, eq: FeedForwardEquation, t: float) -> DistributionResult:
        t0 = time.perf_counter()
        box = self.free_box
        x, lo, hi = eq.tau_p.tolist(), box.lo, box.hi
        within = lo[0] <= x[0] <= hi[0] and lo[1] <= x[1] <= hi[1] and lo[2] <= x[2] <= hi[2]
        return self.torque_result(eq, eq.tau_p, box, Status.OPTIMAL if within else Status.LIMITS_EXCEEDED, t0)
