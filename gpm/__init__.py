"""gpm: the Googol Tech GPM2002 redundantly actuated planar parallel manipulator.

A Pinocchio model of the three serial chains closed by loop constraints, with its kinematics
and dynamics in the coordinates of Y.-X. Zhang, S. Cong, W.-W. Shang, Z.-X. Li, S.-L. Jiang,
"Modeling, Identification and Control of a Redundant Planar 2-DOF Parallel Manipulator",
Int. J. of Control, Automation and Systems 5(5), 559-569, 2007 (equation numbers in the
docstrings are the paper's); the simulated plant, and the paper's trajectories.
"""

from gpm.board import TABLE2, Board, Friction, scaled_friction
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
from gpm.params import GPM2002, LinkParams, RobotParams, scaled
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
    "scaled",
    "scaled_friction",
    "simulate",
    "write_urdf",
]
