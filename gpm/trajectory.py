"""An end-effector reference trajectory sampled at a fixed period: the record and its sampling.

A :class:`Trajectory` holds p(t), dp(t), ddp(t) [m, m/s, m/s^2] at t_k = k h, k = 0..N-1; through
a :class:`gpm.Robot` it gives theta, dtheta, ddtheta (eqs 1-4 and their derivatives). The paper's
line and circle, and the other generators, are in :mod:`gpm.trajectories`; a generated trajectory
keeps its generator (``evaluate``) for exact sampling between the grid points. After its end a
trajectory holds its last point at rest (:meth:`Trajectory.sample`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from gpm.errors import InputError
from gpm.kinematics import JointTrajectory
from gpm.validation import as_array, shown
from gpm.workspace import MIN_SINE, check_workspace

Evaluate = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]
"""A generator: times (M,) [s] -> p, dp, ddp (M, 2) each."""


def _frozen(x: np.ndarray) -> np.ndarray:
    x = np.array(x, dtype=float)
    x.flags.writeable = False
    return x


@dataclass(frozen=True, eq=False)
class Trajectory:
    """End-effector reference sampled at a fixed period (read-only arrays); ``len()`` is N.

    Attributes:
        t: Sample times (N,) [s], t[0] = 0, uniform period, N >= 2.
        p: Points (N, 2) [m].
        dp: Velocities (N, 2) [m/s].
        ddp: Accelerations (N, 2) [m/s^2].
        evaluate: The generator of the samples (times -> p, dp, ddp), for exact :meth:`sample`
            between them; None for a trajectory given by its samples alone. ``dataclasses.replace``
            keeps it: pass ``evaluate=None`` with changed samples (or call :meth:`detached`).

    Raises:
        InputError: wrong shapes, NaN or inf, t not starting at 0 with a uniform period.
    """

    t: np.ndarray
    p: np.ndarray
    dp: np.ndarray
    ddp: np.ndarray
    evaluate: Evaluate | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        n = np.shape(self.t)[0] if np.ndim(self.t) == 1 else -1
        if n < 2:
            raise InputError(
                f"trajectory t must be 1-D with at least 2 samples, got shape {np.shape(self.t)}",
                name="t",
                value=self.t,
                expected="(N,), N >= 2",
            )
        object.__setattr__(self, "t", _frozen(as_array(self.t, (n,), "trajectory t")))
        for name in ("p", "dp", "ddp"):
            object.__setattr__(
                self, name, _frozen(as_array(getattr(self, name), (n, 2), f"trajectory {name}"))
            )
        h = np.diff(self.t)
        if self.t[0] != 0.0 or not (h[0] > 0 and np.allclose(h, h[0], rtol=1e-9, atol=1e-12)):
            raise InputError(
                f"trajectory t must start at 0 with a uniform period, got t[0]={self.t[0]!r}, "
                f"steps in [{h.min():.6g}, {h.max():.6g}] s",
                name="t",
                value=self.t,
                expected="t_k = k h",
            )
        if self.evaluate is not None and not callable(self.evaluate):
            raise InputError(
                f"trajectory evaluate must be callable or None, got {shown(self.evaluate)}",
                name="evaluate",
                value=self.evaluate,
            )

    def __len__(self) -> int:
        return int(self.t.shape[0])

    @property
    def duration(self) -> float:
        """Time of the last sample [s]."""
        return float(self.t[-1])

    @property
    def period(self) -> float:
        """Sampling period h [s]."""
        return float(self.t[1] - self.t[0])

    @property
    def n_samples(self) -> int:
        """Number of samples N (also ``len()``)."""
        return len(self)

    @property
    def speed(self) -> np.ndarray:
        """|dp| (N,) [m/s]."""
        return np.hypot(self.dp[:, 0], self.dp[:, 1])

    def detached(self) -> Trajectory:
        """The same samples without the generator: :meth:`sample` then interpolates."""
        return Trajectory(self.t, self.p, self.dp, self.ddp)

    def joints(self, robot: Any, min_sine: float = MIN_SINE) -> JointTrajectory:
        """theta, dtheta, ddtheta (N, 6) through the robot's analytic kinematics (eqs 1-4).

        The whole trajectory is first checked by :func:`gpm.workspace.check_workspace`
        (``min_sine``), so a reference that leaves the workspace is refused before any joint
        motion, hence any controller built on it, exists.

        Raises:
            WorkspaceError: a sample is out of reach or too near the workspace boundary.
        """
        check_workspace(robot, self, min_sine)
        return robot.joint_trajectory(self.p, self.dp, self.ddp)

    def sample(self, t: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(p, dp, ddp) at time(s) t [s]: (2,) each for a scalar, (M, 2) for M times.

        On the sample grid (within 1e-9 h) the samples themselves. Between samples, a trajectory
        with a generator (``evaluate``) evaluates it: exact, including across the T-curve's
        acceleration switches. Without one it interpolates: p by cubic Hermite interpolation of
        (p, dp), dp by that of (dp, ddp), ddp linearly (errors O(h^4), O(h^4), O(h^2) on smooth
        pieces; across a jump of ddp, such as the line's switches, ddp is wrong by up to the jump
        over the straddling interval, p and dp by O(h^2), O(h) of it). Before 0 the first point,
        after the end the last point, both at rest (zero dp and ddp).

        Raises:
            InputError: t is not a finite time or a 1-D array of finite times.
        """
        h, n = self.period, len(self)
        if np.ndim(t) == 0 and not isinstance(t, str | bytes | bool):  # controllers: one time on the grid
            try:
                x = float(t) / h  # type: ignore[arg-type]
            except (TypeError, ValueError):
                x = math.nan
            if math.isfinite(x):
                k = round(x)
                if 0 <= k < n and abs(x - k) <= 1e-9 * max(1.0, abs(x)):
                    return self.p[k].copy(), self.dp[k].copy(), self.ddp[k].copy()
        try:
            tt = np.asarray(t, dtype=float) if not isinstance(t, str | bytes | bool) else np.full(2, np.nan)
        except (TypeError, ValueError):
            tt = np.full(2, np.nan)
        scalar = tt.ndim == 0
        tt = np.atleast_1d(tt)
        if tt.ndim != 1 or not np.all(np.isfinite(tt)):
            raise InputError(
                f"t must be a finite time or 1-D array of finite times [s], got {shown(t)}",
                name="t",
                value=t,
                expected="finite times [s]",
            )
        x = tt / h
        if self.evaluate is not None:
            p, dp, ddp = (np.array(a, dtype=float) for a in self.evaluate(np.clip(tt, 0.0, self.duration)))
            k = np.rint(x)
            grid = (np.abs(x - k) <= 1e-9 * np.maximum(1.0, np.abs(x))) & (k >= 0) & (k < n)
            kg = k[grid].astype(int)
            p[grid], dp[grid], ddp[grid] = self.p[kg], self.dp[kg], self.ddp[kg]
        else:
            p, dp, ddp = self._interpolate(x)
        eps = 1e-9 * h
        before, after = tt < -eps, tt > self.duration + eps
        p[before], p[after] = self.p[0], self.p[-1]
        dp[before | after] = 0.0
        ddp[before | after] = 0.0
        return (p[0], dp[0], ddp[0]) if scalar else (p, dp, ddp)

    def _interpolate(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(p, dp, ddp) (M, 2) at x = t / h (M,) by Hermite and linear interpolation (:meth:`sample`)."""
        h, n = self.period, len(self)
        k = np.clip(np.floor(x + 1e-9), 0, max(n - 2, 0)).astype(int)
        u = np.clip(x - k, 0.0, 1.0)[:, None]
        k1 = np.minimum(k + 1, n - 1)
        # cubic Hermite basis on [0, 1]
        h00, h10 = 2 * u**3 - 3 * u**2 + 1, u**3 - 2 * u**2 + u
        h01, h11 = -2 * u**3 + 3 * u**2, u**3 - u**2
        p = h00 * self.p[k] + h10 * h * self.dp[k] + h01 * self.p[k1] + h11 * h * self.dp[k1]
        dp = h00 * self.dp[k] + h10 * h * self.ddp[k] + h01 * self.dp[k1] + h11 * h * self.ddp[k1]
        ddp = (1 - u) * self.ddp[k] + u * self.ddp[k1]
        return p, dp, ddp
