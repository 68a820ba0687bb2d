"""Controllers of the GPM2002 and torque-distribution strategies (built on :mod:`gpm`).

- :class:`PD` (eqs 29-30) and :class:`AugmentedPD` (eqs 31-33, or any distribution strategy),
  with gains :class:`PDGains` in board units;
- distribution strategies (:data:`STRATEGIES`, :func:`make_distribution`): paper (eq 32), pinv,
  qp, preload, minmax, all sharing the exact feed-forward of :mod:`controllers.feedforward`;
- :func:`compare_distributions` and the figures of :mod:`controllers.plots`.
"""

from controllers.compare import Comparison, StrategyStats, compare_distributions, rmse, tracking_error
from controllers.distribution import (
    STATUSES,
    STRATEGIES,
    Distribution,
    DistributionResult,
    MotorFailure,
    make_distribution,
)
from controllers.explicit import MinMaxDistribution, PaperDistribution, PinvDistribution
from controllers.feedforward import FeedForward, FeedForwardEquation
from controllers.pd import PAPER_GAINS, PD, AugmentedPD, PDGains
from controllers.plots import plot_torques, plot_tracking_errors
from controllers.qp import PreloadDistribution, QPDistribution
from controllers.reference import JointReference

__all__ = [
    "PAPER_GAINS",
    "PD",
    "STATUSES",
    "STRATEGIES",
    "AugmentedPD",
    "Comparison",
    "Distribution",
    "DistributionResult",
    "FeedForward",
    "FeedForwardEquation",
    "JointReference",
    "MinMaxDistribution",
    "MotorFailure",
    "PDGains",
    "PaperDistribution",
    "PinvDistribution",
    "PreloadDistribution",
    "QPDistribution",
    "StrategyStats",
    "compare_distributions",
    "make_distribution",
    "plot_torques",
    "plot_tracking_errors",
    "rmse",
    "tracking_error",
]
