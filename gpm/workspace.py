"""The regular workspace of the GPM2002, as a check on whole reference trajectories (eqs 1-4).

A trajectory is refused before anything runs: :func:`check_trajectory` checks its arrays,
:func:`check_workspace` its points against the reach of every chain (eq 2) and the distance of
every chain from its inverse singularity (|sin(tb_i - ta_i)|, :mod:`gpm.kinematics`).
:meth:`gpm.Trajectory.joints` calls it before computing a joint reference.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from gpm._validate import as_array
from gpm.errors import InputError, WorkspaceError
from gpm.kinematics import chain_sines

if TYPE_CHECKING:
    from gpm.robot import Robot
    from gpm.trajectories import Trajectory


def check_trajectory(traj: Trajectory) -> None:
    """Shapes (N,), (N, 2) x 3, finite values, t[0] = 0 and a uniform period, or InputError."""
    if not all(hasattr(traj, name) for name in ("t", "p", "dp", "ddp")):
        raise InputError(f"expected a gpm.Trajectory (t, p, dp, ddp), got {type(traj).__name__}")
    n = np.shape(traj.t)[0] if np.ndim(traj.t) == 1 else -1
    if n < 2:
        raise InputError(f"trajectory t must be 1-D with at least 2 samples, got shape {np.shape(traj.t)}")
    as_array(traj.t, (n,), "trajectory t")
    for name in ("p", "dp", "ddp"):
        as_array(getattr(traj, name), (n, 2), f"trajectory {name}")
    h = np.diff(traj.t)
    if traj.t[0] != 0.0 or not (h[0] > 0 and np.allclose(h, h[0], rtol=1e-9, atol=1e-12)):
        raise InputError(
            f"trajectory t must start at 0 with a uniform period, got t[0]={traj.t[0]!r}, "
            f"steps in [{h.min():.6g}, {h.max():.6g}] s"
        )


def check_workspace(robot: Robot, traj: Trajectory, min_sine: float = 0.1) -> None:
    """Refuse a trajectory that leaves the regular workspace, before anything runs.

    Every point must be within 2 l of each base joint (eq 2) and keep every chain at
    |sin(tb_i - ta_i)| >= ``min_sine`` (away from the stretched or folded chain, the boundary of
    the workspace, where eq 1 loses its derivative). The default 0.1 keeps each elbow at least
    5.7 degrees from straight, so that |dta_i| <= |dp| / (l min_sine) = 41 rad/m |dp|; the
    paper's four trajectories keep |sin| >= 0.57.

    Raises:
        InputError: malformed trajectory.
        WorkspaceError: names the first offending sample (index, time, point), the chain and the
            violated bound.
    """
    check_trajectory(traj)
    params = robot.params
    base = np.asarray(params.base)
    d = np.hypot(traj.p[:, None, 0] - base[None, :, 0], traj.p[:, None, 1] - base[None, :, 1])  # (N, 3)
    bad = (d > params.reach) | (d < 1e-9 * params.length)
    if np.any(bad):
        k, i = np.unravel_index(int(np.argmax(bad)), bad.shape)
        raise WorkspaceError(
            f"trajectory leaves the workspace at sample {k} (t={traj.t[k]:.6g} s), "
            f"p={tuple(np.round(traj.p[k], 9))} m: its distance d={d[k, i]:.9g} m from A{i + 1}="
            f"{tuple(base[i])} m is outside (0, 2 l={params.reach:.9g} m] (eq 2)"
        )
    theta = robot.inverse_kinematics(traj.p)
    sines = np.abs(chain_sines(theta))
    if np.min(sines) < min_sine:
        k, i = np.unravel_index(int(np.argmin(sines)), sines.shape)
        raise WorkspaceError(
            f"trajectory reaches the workspace boundary at sample {k} (t={traj.t[k]:.6g} s), "
            f"p={tuple(np.round(traj.p[k], 9))} m: chain {i + 1} is nearly stretched or folded, "
            f"|sin(tb{i + 1} - ta{i + 1})|={sines[k, i]:.3g} < min_sine={min_sine:.3g}"
        )
