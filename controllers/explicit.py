"""Distribution strategies in closed form: eq 32 of the paper, minimum norm, and min-max.

All three work on the solution line of FF, tau = tau_p + s n (:mod:`controllers.feedforward`).
"""

from __future__ import annotations

import math
import time

import numpy as np

from controllers.distribution import (
    APPROXIMATE,
    INFEASIBLE,
    OPTIMAL,
    SINGULAR,
    Distribution,
    DistributionResult,
)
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
        tau = eq.D[:3] + eq.friction
        return self.result(eq, tau, *self._free_bounds, APPROXIMATE, t0)


class PinvDistribution(Distribution):
    """Minimum 2-norm torques satisfying FF: tau = G_a (G_a^T G_a)^-1 b, no internal force.

    The Moore-Penrose solution (pseudo-inverse of G_a^T). Limits are reported, not enforced.
    """

    name = "pinv"

    def solve(self, eq: FeedForwardEquation, t: float) -> DistributionResult:
        t0 = time.perf_counter()
        return self.result(eq, eq.tau_p, *self._free_bounds, OPTIMAL, t0)


def minmax_on_line(tp: np.ndarray, n: np.ndarray, s_lo: float, s_hi: float) -> float:
    """argmin over s in [s_lo, s_hi] of max_i |tp_i + s n_i| (a convex piecewise-linear function).

    Its minimum is at a breakpoint or an end of the interval: where one of the six affine pieces
    +/-(tp_i + s n_i) crosses another, i.e. tp_i + s n_i = 0, or tp_i + s n_i = +/-(tp_j + s n_j).
    All candidates are evaluated; ties (a flat minimum) go to the smallest |tau|.
    """
    cand = [s_lo, s_hi]
    for i in range(3):
        if n[i] != 0.0:
            cand.append(-tp[i] / n[i])
        for j in range(i + 1, 3):
            if n[i] != n[j]:
                cand.append((tp[j] - tp[i]) / (n[i] - n[j]))
            if n[i] != -n[j]:
                cand.append(-(tp[i] + tp[j]) / (n[i] + n[j]))
    s = np.clip(np.array([c for c in cand if math.isfinite(c)] or [0.0]), s_lo, s_hi)
    taus = tp[None, :] + s[:, None] * n[None, :]
    peak = np.abs(taus).max(axis=1)
    best = peak <= peak.min() * (1.0 + 1e-12) + 1e-15
    norms = np.where(best, np.einsum("ij,ij->i", taus, taus), np.inf)
    return float(s[int(np.argmin(norms))])


class MinMaxDistribution(Distribution):
    """The torques satisfying FF with the smallest largest |tau_i|, within the motor limits.

    Exact on the 1-D solution line (:func:`minmax_on_line`), with the feasible range of s set by
    the limits (and by a failed motor, which pins s to one point). Fallbacks as in
    :mod:`controllers.distribution`.
    """

    name = "minmax"
    honours_failure = True

    def solve(self, eq: FeedForwardEquation, t: float) -> DistributionResult:
        t0 = time.perf_counter()
        lower, upper, failed = self.hard_bounds(t)
        if failed is not None and abs(eq.n[failed]) < self.singular_tol:
            return self.fallback(eq, lower, upper, SINGULAR, t0)
        s_lo, s_hi = eq.interval(lower, upper)
        if s_lo > s_hi:
            return self.fallback(eq, lower, upper, INFEASIBLE, t0)
        tp = eq.tau_p
        s = minmax_on_line(tp, eq.n, s_lo, s_hi)
        tau = np.clip(tp + s * eq.n, lower, upper)  # clip: rounding only, s is within the range
        return self.result(eq, tau, lower, upper, OPTIMAL, t0)
