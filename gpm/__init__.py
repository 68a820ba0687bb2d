"""gpm: the Googol Tech GPM2002 redundantly actuated planar parallel manipulator.

A Pinocchio model of the three serial chains closed by loop constraints, with its kinematics
and dynamics in the coordinates of Zhang et al. (2007), see ``SPEC.md``.
"""

from gpm.board import TABLE2, Board, Friction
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
from gpm.plant import PlantParams
from gpm.robot import Robot
from gpm.simulation import Controller, SimulationResult, simulate
from gpm.trajectories import PRESETS, Trajectory, check_workspace, circle, line, preset
from gpm.urdf import write_urdf

__version__ = "0.1.0"

__all__ = [
    "GPM2002",
    "PRESETS",
    "TABLE2",
    "Board",
    "Controller",
    "ForwardKinematics",
    "Friction",
    "GpmError",
    "IdentificationError",
    "InfeasibleError",
    "InputError",
    "JointTrajectory",
    "LinkParams",
    "ParameterError",
    "PlantParams",
    "Robot",
    "RobotParams",
    "SimulationResult",
    "Singularity",
    "SingularityError",
    "Trajectory",
    "WorkspaceError",
    "check_workspace",
    "circle",
    "line",
    "preset",
    "simulate",
    "write_urdf",
]
