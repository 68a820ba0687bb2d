"""The fallback of every strategy when no torque within the hard bounds satisfies FF.

Equation (FF) of :mod:`controllers.feedforward`, G_a^T tau = b, may have no solution within the
motor limits (or with a failed motor near the singularity of the two remaining chains); a motor
cannot exceed its limit anyway, so the torque within the limits closest to FF in least squares is
applied and reported (:mod:`controllers.distribution`).
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from controllers.feedforward import FeedForwardEquation


def least_squares_within(
    eq: FeedForwardEquation, lower: np.ndarray, upper: np.ndarray, W: np.ndarray
) -> np.ndarray:
    """The torque within [lower, upper] closest to FF: min |G_a^T tau - b|^2 + eps tau^T W tau.

    The fallback when no torque within the bounds satisfies FF. eps = 1e-9 trace(G_a G_a^T) / 3
    only picks a unique point where the least-squares minimizer is not unique. Solved exactly by
    enumerating the 27 active sets of the 3 box constraints (each motor free, at its lower or at
    its upper bound): the optimum of this strictly convex QP is the feasible candidate of least
    cost. Off the hot path (~0.3 ms).
    """
    GG = eq.Ga @ eq.Ga.T
    H = GG + 1e-9 * np.trace(GG) / 3.0 * W
    g = -(eq.Ga @ eq.b)
    best, best_cost = np.clip(eq.tau_p, lower, upper), math.inf
    for pattern in itertools.product((0, -1, 1), repeat=3):
        x = np.where(np.array(pattern) < 0, lower, upper)
        free = [i for i in range(3) if pattern[i] == 0]
        if free:
            fixed = [i for i in range(3) if pattern[i] != 0]
            rhs = -g[free] - H[np.ix_(free, fixed)] @ x[fixed]
            x[free] = np.linalg.solve(H[np.ix_(free, free)], rhs)
        if np.all(x >= lower - 1e-12) and np.all(x <= upper + 1e-12):
            cost = 0.5 * x @ H @ x + g @ x
            if cost < best_cost:
                best, best_cost = np.clip(x, lower, upper), cost
    return best
