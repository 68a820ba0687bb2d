"""The regular workspace of the GPM2002, as a check on whole reference trajectories (eqs 1-4).

A trajectory is refused before anything runs: :func:`check_workspace` checks its points against
the reach of every chain (eq 2, :func:`gpm.kinematics.check_reach`) and the distance of every
chain from its inverse singularity (|sin(tb_i - ta_i)|, :mod:`gpm.kinematics`).
:meth:`gpm.Trajectory.joints` and the controllers' references call it.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from gpm.errors import InputError, WorkspaceError
from gpm.kinematics import chain_sines, check_reach
from gpm.validation import as_array, as_points, in_range

MIN_SINE = 0.1
"""Default margin |sin(tb_i - ta_i)| >= 0.1 from the workspace boundary (:func:`check_workspace`)."""


def check_workspace(robot: Any, traj: Any, min_sine: float = MIN_SINE) -> None:
    """Refuse a trajectory that leaves the regular workspace, before anything runs.

    Every point must be within 2 l of each base joint (eq 2) and keep every chain at
    |sin(tb_i - ta_i)| >= ``min_sine`` (away from the stretched or folded chain, the boundary of
    the workspace, where eq 1 loses its derivative). The default 0.1 keeps each elbow at least
    5.7 degrees from straight, so that |dta_i| <= |dp| / (l min_sine) = 41 rad/m |dp|; the
    paper's four trajectories keep |sin| >= 0.57.

    Args:
        robot: A :class:`gpm.Robot` (its geometry and working modes).
        traj: A :class:`gpm.Trajectory` (anything with ``t`` (N,) [s] and ``p`` (N, 2) [m]).
        min_sine: The margin.

    Raises:
        WorkspaceError: names the first offending sample (index, time, point), the chain and the
            violated bound (also as attributes).
    """
    if not (hasattr(traj, "t") and hasattr(traj, "p")):
        raise InputError(
            f"check_workspace needs a trajectory with t (N,) [s] and p (N, 2) [m], got {type(traj).__name__}",
            name="traj",
            value=traj,
            expected="a gpm.Trajectory",
        )
    min_sine = in_range("min_sine", min_sine, 0.0, 1.0, "", closed=(True, False), meaning="a |sin| margin")
    p, _ = as_points(traj.p, 2, "trajectory p")
    t = as_array(traj.t, (p.shape[0],), "trajectory t")
    check_reach(robot.params, p, t)
    sines = np.abs(chain_sines(robot.inverse_kinematics(p)))
    if np.min(sines) < min_sine:
        k, i = (int(x) for x in np.unravel_index(int(np.argmin(sines)), sines.shape))
        point = tuple(np.round(p[k], 9).tolist())
        raise WorkspaceError(
            f"trajectory reaches the workspace boundary at sample {k} (t={t[k]:.6g} s), "
            f"p={point} m: chain {i + 1} is nearly stretched or folded, "
            f"|sin(tb{i + 1} - ta{i + 1})|={sines[k, i]:.3g} < min_sine={min_sine:.3g}",
            point=point,
            chain=i + 1,
            sample=k,
            time=float(t[k]),
            sine=float(sines[k, i]),
            reach=robot.params.reach,
        )
