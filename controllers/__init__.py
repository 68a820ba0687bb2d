"""Controllers of the GPM2002 and torque-distribution strategies (built on :mod:`gpm`).

- :class:`PD` (eqs 29-30) and :class:`AugmentedPD` (eqs 31-33, or any distribution strategy),
  with gains :class:`PDGains` in board units, on the sampled reference :class:`JointReference`;
- the exact feed-forward equation FF (:class:`FeedForward`) and the distribution strategies
  (:data:`STRATEGIES`, :func:`make_distribution`): paper (eq 32), pinv, qp, preload, minmax, one
  :class:`Distribution` subclass each, solved exactly on the solution line
  (:mod:`controllers.solution_line`);
- :func:`compare_distributions` along a trajectory;
- the controllers' model :data:`NOMINAL` (:class:`NominalModel`).

The paper's experiment runs, tables and figures are the application layer's (:mod:`gpm.app`).
"""

from controllers.augmented_pd import AugmentedPD
from controllers.comparison import Comparison, StrategyStats, compare_distributions
from controllers.distribution import SINGULAR_TOL, Distribution, DistributionResult, MotorFailure, Status
from controllers.feedforward import FeedForward, FeedForwardEquation
from controllers.gains import PAPER_GAINS, PDGains
from controllers.minmax import MinMaxDistribution
from controllers.nominal import NOMINAL, PERFECT, NominalModel
from controllers.paper_distribution import PaperDistribution
from controllers.pd import PD
from controllers.pinv import PinvDistribution
from controllers.preload import PreloadDistribution
from controllers.qp import QPDistribution
from controllers.reference import JointReference
from controllers.strategies import STRATEGIES, make_distribution

__all__ = [
    "NOMINAL",
    "PAPER_GAINS",
    "PD",
    "PERFECT",
    "SINGULAR_TOL",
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
    "NominalModel",
    "PDGains",
    "PaperDistribution",
    "PinvDistribution",
    "PreloadDistribution",
    "QPDistribution",
    "Status",
    "StrategyStats",
    "compare_distributions",
    "make_distribution",
]
