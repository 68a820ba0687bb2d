"""Identification of the GPM2002 from logged encoder angles and motor commands (built on :mod:`gpm`).

Entry points: :func:`identify` (a simulated identification run, both methods, against the truth,
:class:`IdentificationReport`) and :func:`identify_log` (a measured log, both methods,
:class:`LogReport`); both records have ``as_dict()`` and ``table()``.
Building blocks: :class:`RunLog` (the robot's log, CSV/NPZ), :func:`from_log` /
:func:`from_simulation` (joint states for eq 24), :func:`identify_paper` (SPEC.md section 4,
eqs 21-28), :func:`identify_full` (base inertial parameters through the loop closure, Pinocchio's
joint-torque regressor), :func:`optimize_excitation` (:class:`ExcitationDesign`) and
:data:`EXCITATION`, the optimized Fourier path.
"""

from identification.excitation import (
    EXCITATION,
    ExcitationDesign,
    ExcitationLimits,
    excitation_trajectory,
    optimize_excitation,
)
from identification.full_method import FullResult, identify_full
from identification.inertial import BaseParameters, base_parameters
from identification.lstsq import IdentificationWarning
from identification.measured_log import LogReport, identify_log
from identification.paper_method import PaperResult, identify_paper
from identification.runlog import RunLog
from identification.samples import Samples, from_log, from_simulation
from identification.simulated_report import IdentificationReport
from identification.simulated_run import identify

__all__ = [
    "EXCITATION",
    "BaseParameters",
    "ExcitationDesign",
    "ExcitationLimits",
    "FullResult",
    "IdentificationReport",
    "IdentificationWarning",
    "LogReport",
    "PaperResult",
    "RunLog",
    "Samples",
    "base_parameters",
    "excitation_trajectory",
    "from_log",
    "from_simulation",
    "identify",
    "identify_full",
    "identify_log",
    "identify_paper",
    "optimize_excitation",
]
