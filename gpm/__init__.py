"""gpm: the Googol Tech GPM2002 redundantly actuated planar parallel manipulator.

A Pinocchio model of the three serial chains closed by loop constraints, with its kinematics
and dynamics in the coordinates of Zhang et al. (2007), see ``SPEC.md``.
"""

from gpm.errors import (
    GpmError,
    IdentificationError,
    InfeasibleError,
    InputError,
    ParameterError,
    SingularityError,
    WorkspaceError,
)
from gpm.kinematics import ForwardKinematics, JointTrajectory, Singularity
from gpm.params import GPM2002, LinkParams, RobotParams
from gpm.robot import Robot
from gpm.urdf import write_urdf

__version__ = "0.1.0"

__all__ = [
    "GPM2002",
    "ForwardKinematics",
    "GpmError",
    "IdentificationError",
    "InfeasibleError",
    "InputError",
    "JointTrajectory",
    "LinkParams",
    "ParameterError",
    "Robot",
    "RobotParams",
    "Singularity",
    "SingularityError",
    "WorkspaceError",
    "write_urdf",
]
