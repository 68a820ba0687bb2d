"""Controllers of the GPM2002 and torque-distribution strategies (built on :mod:`gpm`).

- :class:`PD` (eqs 29-30) and :class:`AugmentedPD` (eqs 31-33, or any distribution strategy),
  with gains :class:`PDGains` in board units, on the sampled reference :class:`JointReference`;
- the exact feed-forward equation FF (:class:`FeedForward`) and the distribution strategies
  (:data:`STRATEGIES`, :func:`make_distribution`): paper (eq 32), pinv, qp, preload, minmax, one
  :class:`Distribution` subclass each, solved exactly on the solution line
  (:mod:`controllers.solution_line`);
- :func:`compare_distributions` along a trajectory;
- the controllers' model :data:`NOMINAL` (:class:`NominalModel`);
- beyond the paper: computed torque in joint space (:class:`ComputedTorque`) and in task space
  (:class:`TaskSpaceComputedTorque`), with SI gains :class:`CTCGains` from a bandwidth and a
  damping ratio and the end-effector :class:`VelocityObserver`, sharing their torque by any
  strategy (:mod:`controllers.model_based`).

The paper's experiment runs, tables and figures are the application layer's (:mod:`gpm.app`).
"""

from controllers.augmented_pd import AugmentedPD
from controllers.comparison import Comparison, StrategyStats, compare_distributions
from controllers.computed_torque import ComputedTorque
from controllers.ctc_gains import CTC_GAINS, CTCGains
from controllers.distribution import SINGULAR_TOL, Distribution, MotorFailure
from controllers.distribution_result import DistributionResult, Status
from controllers.feedforward import FeedForward, FeedForwardEquation
from controllers.gains import PAPER_GAINS, PDGains
from controllers.minmax import MinMaxDistribution
from controllers.model_based import ControlStep, ModelBasedController
from controllers.nominal import NOMINAL, PERFECT, NominalModel
from controllers.paper_distribution import PaperDistribution
from controllers.pd import PD
from controllers.pinv import PinvDistribution
from controllers.preload import PreloadDistribution
from controllers.qp import QPDistribution
from controllers.reference import JointReference
from controllers.strategies import STRATEGIES, make_distribution
from controllers.task_space import TaskSpaceComputedTorque
from controllers.velocity_observer import VelocityObserver

__all__ = [
    "CTC_GAINS",
    "NOMINAL",
    "PAPER_GAINS",
    "PD",
    "PERFECT",
    "SINGULAR_TOL",
    "STRATEGIES",
    "AugmentedPD",
    "CTCGains",
    "Comparison",
    "ComputedTorque",
    "ControlStep",
    "Distribution",
    "DistributionResult",
    "FeedForward",
    "FeedForwardEquation",
    "JointReference",
    "MinMaxDistribution",
    "ModelBasedController",
    "MotorFailure",
    "NominalModel",
    "PDGains",
    "PaperDistribution",
    "PinvDistribution",
    "PreloadDistribution",
    "QPDistribution",
    "Status",
    "StrategyStats",
    "TaskSpaceComputedTorque",
    "VelocityObserver",
    "compare_distributions",
    "make_distribution",
]
