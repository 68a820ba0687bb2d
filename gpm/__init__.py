"""gpm: the Googol Tech GPM2002 redundantly actuated planar parallel manipulator.

A Pinocchio model of the three serial chains closed by loop constraints, with its kinematics
and dynamics in the coordinates of Y.-X. Zhang, S. Cong, W.-W. Shang, Z.-X. Li, S.-L. Jiang,
"Modeling, Identification and Control of a Redundant Planar 2-DOF Parallel Manipulator",
Int. J. of Control, Automation and Systems 5(5), 559-569, 2007 (equation numbers in the
docstrings are the paper's); the simulated plant, and the trajectories. The command line and the
paper's experiment runs are the application layer :mod:`gpm.app`, which this face does not import.
"""

from gpm.devices import DAC_LIMIT, ENCODER_COUNTS
from gpm.errors import (
    DependencyError,
    GpmError,
    IdentificationError,
    InfeasibleError,
    InputError,
    ParameterError,
    SingularityError,
    WorkspaceError,
)
from gpm.forward_kinematics import ForwardKinematics
from gpm.friction import TABLE2, Friction, scaled_friction
from gpm.kinematics import JointTrajectory
from gpm.params import GPM2002, LinkParams, RobotParams, scaled
from gpm.plant import PlantParams
from gpm.robot import Robot
from gpm.simulation import Controller, simulate
from gpm.simulation_result import SimulationResult
from gpm.singularity import Singularity
from gpm.trajectories import PRESETS, circle, line, preset
from gpm.trajectory import Trajectory
from gpm.trajectory_specs import from_csv, parse_trajectory
from gpm.units import Board
from gpm.urdf import write_urdf
from gpm.workspace import check_workspace

__version__ = "0.2.0"

__all__ = [
    "DAC_LIMIT",
    "ENCODER_COUNTS",
    "GPM2002",
    "PRESETS",
    "TABLE2",
    "Board",
    "Controller",
    "DependencyError",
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
    "from_csv",
    "line",
    "parse_trajectory",
    "preset",
    "scaled",
    "scaled_friction",
    "simulate",
    "write_urdf",
]
