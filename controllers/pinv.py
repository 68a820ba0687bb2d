"""The minimum-norm distribution: the Moore-Penrose solution of FF, no internal force."""

from __future__ import annotations

import time

from controllers.distribution import Distribution
from controllers.distribution_result import DistributionResult, Status
from controllers.feedforward import FeedForwardEquation


class PinvDistribution(Distribution):
    """Minimum 2-norm torques satisfying FF: tau = G_a (G_a^T G_a)^-1 b = tau_p, no internal force.

    The pseudo-inverse solution of G_a^T tau = b. Limits are reported, not enforced (``feasible()``
    says whether tau_p is within them).
    """

    name = "pinv"

    def solve(self, eq: FeedForwardEquation, t: float) -> DistributionResult:
        t0 = time.perf_counter()
        return self.torque_result(eq, eq.tau_p, self.free_box, Status.OPTIMAL, t0)
