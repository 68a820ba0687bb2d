"""The desired joint trajectory of a controller, sampled on its control grid.

A reference is any object with ``t`` (N,) [s] and ``p``, ``dp``, ``ddp`` (N, 2) [m, m/s, m/s^2]
(``gpm.trajectories.Trajectory``). The desired joint motion theta_d, dtheta_d, ddtheta_d
follows from the closed-form IK and its derivatives (eqs 1-4, ``Robot.joint_trajectory``), at
t_k = t_0 + k period; when the trajectory's own grid differs, p, dp and ddp are first
interpolated linearly onto the control grid. Before t_0 the first sample is used; after the end
the mechanism is held at the final pose with zero velocity and acceleration.
"""

from __future__ import annotations

import math

import numpy as np

from gpm import InputError, Robot, check_workspace
from gpm.validation import in_range, positive


class JointReference:
    """theta_d, dtheta_d, ddtheta_d (N + 1, 6) on the control grid; row N is the final hold.

    The end-effector reference of the same rows is ``p_d``, ``dp_d``, ``ddp_d`` (N + 1, 2)
    [m, m/s, m/s^2] (the hold row: the last point at rest); ``p`` (N, 2) holds the N points alone.

    Row k holds the desired motion at t_k + offset, t_k = t_0 + k period (k < N). A trajectory
    with a ``sample(t) -> (p, dp, ddp)`` method (``gpm.trajectories.Trajectory``) is sampled
    exactly; otherwise its t, p, dp, ddp are interpolated linearly (clamped at the ends) when the
    requested times are not its own.

    Args:
        trajectory: End-effector reference (``t``, ``p``, ``dp``, ``ddp``).
        robot: The nominal model whose IK gives the joint motion.
        period: Control period [s].
        offset: Time advance of the samples [s] (a feed-forward's zero-order-hold lead).

    Raises:
        InputError: malformed trajectory (shapes, non-increasing or non-finite times).
        WorkspaceError, SingularityError: the path leaves the workspace or meets a singularity.
    """

    def __init__(self, trajectory: object, robot: Robot, period: float, offset: float = 0.0) -> None:
        try:
            t = np.asarray(trajectory.t, dtype=float)
            p, dp, ddp = (np.asarray(getattr(trajectory, k), dtype=float) for k in ("p", "dp", "ddp"))
        except AttributeError as exc:
            raise InputError(
                f"trajectory must have t, p, dp, ddp; got {type(trajectory).__name__}",
                name="trajectory",
                value=trajectory,
            ) from exc
        if t.ndim != 1 or t.size < 1 or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
            raise InputError(
                f"trajectory.t must be finite and strictly increasing (N,), got shape {t.shape}",
                name="trajectory.t",
                value=t,
            )
        for name, x in (("p", p), ("dp", dp), ("ddp", ddp)):
            if x.shape != (t.size, 2):
                raise InputError(
                    f"trajectory.{name} must have shape ({t.size}, 2), got {x.shape}",
                    name=f"trajectory.{name}",
                    value=x.shape,
                    expected=(t.size, 2),
                )
        period = positive("period", period, "s")
        offset = in_range("offset", offset, 0.0, period, "s", closed=(True, True))
        self.t0 = float(t[0])
        self.period = float(period)
        self.offset = float(offset)
        n = math.floor((t[-1] - t[0]) / period + 1e-9) + 1
        self.t = self.t0 + period * np.arange(n)
        when = self.t + offset
        if offset == 0.0 and n == t.size and np.allclose(when, t, rtol=0.0, atol=1e-9 * period):
            pass
        elif callable(getattr(trajectory, "sample", None)):
            p, dp, ddp = (np.asarray(x, dtype=float) for x in trajectory.sample(np.minimum(when, t[-1])))
        else:
            p, dp, ddp = (
                np.column_stack([np.interp(when, t, x[:, j]) for j in range(2)]) for x in (p, dp, ddp)
            )
        check_workspace(robot, trajectory)  # the margin every consumer of a reference gets
        jt = robot.joint_trajectory(p, dp, ddp)
        self.p = p
        self.p_d = np.vstack([p, p[-1]])
        self.dp_d = np.vstack([dp, np.zeros(2)])
        self.ddp_d = np.vstack([ddp, np.zeros(2)])
        self.theta = np.vstack([jt.theta, jt.theta[-1]])
        self.dtheta = np.vstack([jt.dtheta, np.zeros(6)])
        self.ddtheta = np.vstack([jt.ddtheta, np.zeros(6)])
        self.last = n  # index of the hold sample

    def index(self, t: float) -> int:
        """Row of the sample at time t [s]: nearest grid point, clamped; the hold row after the end."""
        k = math.floor((t - self.t0) / self.period + 0.5)
        if k < 0:
            return 0
        return k if k < self.last else self.last

    @property
    def duration(self) -> float:
        """t_{N-1} - t_0 [s]."""
        return (self.last - 1) * self.period
