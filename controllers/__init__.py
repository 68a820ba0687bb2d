"""Controllers of the GPM2002 and torque-distribution strategies (built on :mod:`gpm`).

- :class:`PD` (eqs 29-30) and :class:`AugmentedPD` (eqs 31-33, or any distribution strategy),
  with gains :class:`PDGains` in board units;
- distribution strategies (:data:`STRATEGIES`, :func:`make_distribution`): paper (eq 32), pinv,
  qp, preload, minmax, all sharing the exact feed-forward of :mod:`controllers.feedforward`;
- :func:`compare_distributions` and the figures of :mod:`controllers.plots`;
- the paper's experiments (:mod:`controllers.experiments`: :func:`track`,
  :func:`reproduce_tracking`, :func:`distribute`, :func:`motor_failures`, the nominal model
  :data:`NOMINAL`) and :func:`reproduce` (:mod:`controllers.reproduce`), the CLI's entry points.
"""

from controllers.compare import Comparison, StrategyStats, compare_distributions
from controllers.distribution import (
    SINGULAR_TOL,
    STATUSES,
    STRATEGIES,
    Distribution,
    DistributionResult,
    MotorFailure,
    make_distribution,
)
from controllers.experiments import (
    CONTROLLERS,
    EXPERIMENTS,
    PAPER_RMSE_MM,
    TrackingRun,
    distribute,
    motor_failures,
    reproduce_tracking,
    track,
    tracking_table,
)
from controllers.explicit import MinMaxDistribution, PaperDistribution, PinvDistribution
from controllers.feedforward import FeedForward, FeedForwardEquation
from controllers.nominal import NOMINAL, PERFECT, NominalModel
from controllers.pd import PAPER_GAINS, PD, AugmentedPD, PDGains
from controllers.plots import plot_torque_panels, plot_torques, plot_tracking_errors, write_figures
from controllers.preload import PreloadDistribution
from controllers.qp import QPDistribution
from controllers.reference import JointReference
from controllers.reproduce import Reproduction, reproduce

__all__ = [
    "CONTROLLERS",
    "EXPERIMENTS",
    "NOMINAL",
    "PAPER_GAINS",
    "PAPER_RMSE_MM",
    "PD",
    "PERFECT",
    "SINGULAR_TOL",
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
    "NominalModel",
    "PDGains",
    "PaperDistribution",
    "PinvDistribution",
    "PreloadDistribution",
    "QPDistribution",
    "Reproduction",
    "StrategyStats",
    "TrackingRun",
    "compare_distributions",
    "distribute",
    "make_distribution",
    "motor_failures",
    "plot_torque_panels",
    "plot_torques",
    "plot_tracking_errors",
    "reproduce",
    "reproduce_tracking",
    "track",
    "tracking_table",
    "write_figures",
]
