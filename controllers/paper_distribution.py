"""The paper's feed-forward as a distribution strategy: eq 32 + eq 33 (the passive rows dropped)."""

from __future__ import annotations

import time

from controllers.distribution import Distribution
from controllers.distribution_result import DistributionResult, Status
from controllers.feedforward import FeedForwardEquation


class PaperDistribution(Distribution):
    """The paper's feed-forward, eq 32 (active rows of M ddtheta + C dtheta) plus eq 33.

    tau_i = D_i + f_i: drops the passive rows of the dynamics and the constraint force, so it
    does not satisfy FF in general; ``residual`` says by how much (status "approximate").
    Motor limits are reported (``lower``/``upper``) but not enforced.
    """

    name = "paper"

    def solve(self, eq: FeedForwardEquation, t: float) -> DistributionResult:
        t0 = time.perf_counter()
        return self.torque_result(eq, eq.paper_torque(), self.free_box, Status.APPROXIMATE, t0)
