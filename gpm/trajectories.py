"""End-effector reference trajectories: the paper's line and circle (SPEC.md section 6).

A :class:`Trajectory` samples p(t), dp(t), ddp(t) [m, m/s, m/s^2] at t_k = k h, k = 0..N-1;
through a :class:`gpm.Robot` it gives theta, dtheta, ddtheta (eqs 1-4 and their derivatives).

- :func:`line`: straight segment with a trapezoidal speed profile (the paper's "T-curve"):
  constant acceleration amax up to vmax, cruise, constant deceleration to rest at the end
  (a triangle if the segment is too short to reach vmax). p is C^1, ddp jumps at the switches.
- :func:`circle`: constant tangential speed V on a circle. *Choice*: the start from rest (and the
  stop) is a smooth ramp of the tangential speed, v(t) = V (1 - cos(pi t / T_r)) / 2 over
  ``ramp`` = T_r seconds, so dp and ddp stay continuous (the peak tangential acceleration is
  pi V / (2 T_r)); ``ramp=0`` is the jump to V (the reference then starts and ends moving: every
  sample moves at V, so the last one, at t_N >= T = arc / V, lies up to V h past the arc's end,
  exactly at it when T falls on the grid).
  ``laps`` counts the whole arc, ramps included: an integer number of laps ends at the start.

Presets (:data:`PRESETS`, :func:`preset`) are the four experiments of section 5.3. The paper
does not state the number of laps of its circles; its Figs. 7 and 8 span 0-6000 ms and
0-2500 ms on tight axes, i.e. between 6 and 7 s at 0.2 m/s and between 2.5 and 3 s at 0.5 m/s
(Figs. 5 and 6 span 1000 and 400 ms for lines that last 1.11 and 0.47 s): 3 laps with 0.25 s
ramps last 6.85 s and 2.89 s, our choice.

After its end a trajectory holds its last point at rest (:meth:`Trajectory.sample`). The
generators return a :class:`GeneratedTrajectory`, whose ``sample`` evaluates them exactly
between the samples.

The generators know no robot; a trajectory that leaves the workspace of a given robot is refused
with :class:`gpm.WorkspaceError` by :func:`gpm.workspace.check_workspace`, which
:meth:`Trajectory.joints` calls before computing the joint reference (so before any run).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import partial
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from gpm._validate import as_array, positive
from gpm.errors import InputError
from gpm.kinematics import JointTrajectory
from gpm.profiles import speed_ramp, t_curve, t_curve_phases
from gpm.robot import Robot
from gpm.workspace import check_workspace


class Trajectory(NamedTuple):
    """End-effector reference sampled at a fixed period.

    Attributes:
        t: Sample times (N,) [s], t[k] = k h, t[0] = 0.
        p: Points (N, 2) [m].
        dp: Velocities (N, 2) [m/s].
        ddp: Accelerations (N, 2) [m/s^2].
    """

    t: np.ndarray
    p: np.ndarray
    dp: np.ndarray
    ddp: np.ndarray

    @property
    def duration(self) -> float:
        """Time of the last sample [s]."""
        return float(self.t[-1])

    @property
    def period(self) -> float:
        """Sampling period h [s]."""
        return float(self.t[1] - self.t[0]) if len(self.t) > 1 else math.inf

    @property
    def n_samples(self) -> int:
        """Number of samples N (``len()`` of a NamedTuple counts its four fields)."""
        return len(self.t)

    @property
    def speed(self) -> np.ndarray:
        """|dp| (N,) [m/s]."""
        return np.hypot(self.dp[:, 0], self.dp[:, 1])

    def joints(self, robot: Robot, min_sine: float = 0.1) -> JointTrajectory:
        """theta, dtheta, ddtheta (N, 6) through the robot's analytic kinematics (eqs 1-4).

        The whole trajectory is first checked by :func:`check_workspace` (``min_sine``), so a
        reference that leaves the workspace is refused before any joint motion, hence any
        controller built on it, exists.

        Raises:
            WorkspaceError: a sample is out of reach or too near the workspace boundary.
        """
        check_workspace(robot, self, min_sine)
        return robot.joint_trajectory(self.p, self.dp, self.ddp)

    def sample(self, t: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(p, dp, ddp) at time(s) t [s]: (2,) each for a scalar, (M, 2) for M times.

        On the sample grid (within 1e-9 h) the samples themselves. Between samples, a trajectory
        made by :func:`line` or :func:`circle` (a :class:`GeneratedTrajectory`, unchanged since)
        evaluates its generator: exact, including across the T-curve's acceleration switches.
        Any other (built by hand, or derived with ``_replace``) interpolates: p by cubic Hermite
        interpolation of (p, dp), dp by that of (dp, ddp), ddp linearly (errors O(h^4), O(h^4),
        O(h^2) on smooth pieces; across a jump of ddp, such as the line's switches, ddp is wrong
        by up to the jump over the straddling interval, p and dp by O(h^2), O(h) of it).
        Before 0 the first point, after the end the last point, both at rest (zero dp and ddp).

        Raises:
            InputError: t is not a finite time or a 1-D array of finite times.
        """
        h, n = self.period, len(self.t)
        if np.ndim(t) == 0:  # fast path for controllers: one time on the grid
            try:
                x = float(t) / h  # type: ignore[arg-type]
            except (TypeError, ValueError):
                x = math.nan
            if math.isfinite(x):
                k = round(x)
                if 0 <= k < n and abs(x - k) <= 1e-9 * max(1.0, abs(x)):
                    return self.p[k].copy(), self.dp[k].copy(), self.ddp[k].copy()
        try:
            tt = np.asarray(t, dtype=float)
        except (TypeError, ValueError):
            tt = np.full(2, np.nan)
        scalar = tt.ndim == 0
        tt = np.atleast_1d(tt)
        if tt.ndim != 1 or not np.all(np.isfinite(tt)):
            raise InputError(f"t must be a finite time or 1-D array of finite times [s], got {t!r}")
        x = tt / h
        evaluate = getattr(self, "evaluate", None)
        if evaluate is not None:
            p, dp, ddp = evaluate(np.clip(tt, 0.0, self.duration))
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
        h, n = self.period, len(self.t)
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


class GeneratedTrajectory(Trajectory):
    """A :class:`Trajectory` made by :func:`line` or :func:`circle`, which also keeps its generator
    ``evaluate(t) -> (p, dp, ddp)`` ((M,) [s] -> (M, 2) each) for exact :meth:`~Trajectory.sample`.

    Same fields, same tuple; ``_replace`` gives a copy without the generator (its arrays may no
    longer be the generator's), which interpolates. Do not modify the arrays in place.
    """

    evaluate: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]


def _generated(t: np.ndarray, evaluate: Callable, te: np.ndarray) -> GeneratedTrajectory:
    """The trajectory sampled at t [s] by ``evaluate`` at the profile times te [s] (:func:`_grid`)."""
    traj = GeneratedTrajectory(t, *evaluate(te))
    traj.evaluate = evaluate
    return traj


# ---------------------------------------------------------------------------- generators
def _grid(duration: float, period: float, extra: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """t_k = k h up to the first sample at or after ``duration`` (within 1e-9 h), plus ``extra``
    seconds; and the times at which to evaluate the profile: t, with the sample within 1e-9 h
    of ``duration`` snapped onto it (so that it is exactly at rest)."""
    n = math.ceil(duration / period - 1e-9) + round(extra / period)
    t = np.arange(n + 1) * period
    return t, np.where(np.abs(t - duration) <= 1e-9 * period, duration, t)


def line(
    start: npt.ArrayLike = (0.150, 0.300),
    end: npt.ArrayLike = (0.300, 0.150),
    vmax: float = 0.2,
    amax: float = 4.0,
    period: float = 0.002,
    dwell: float = 0.0,
) -> Trajectory:
    """The paper's line: start to end with a T-curve speed profile (:func:`gpm.profiles.t_curve`).

    Args:
        start, end: End points (2,) [m] (paper: (150, 300) mm to (300, 150) mm).
        vmax: Cruise speed [m/s] (paper: 0.2, then 0.5).
        amax: Acceleration and deceleration [m/s^2] (paper: 4, then 10).
        period: Sampling period h [s].
        dwell: Time held at rest at the end point after arrival [s].
    """
    a, b = as_array(start, (2,), "start"), as_array(end, (2,), "end")
    vmax, amax = positive("vmax", vmax, "m/s"), positive("amax", amax, "m/s^2")
    period, dwell = positive("period", period, "s"), positive("dwell", dwell, "s", allow_zero=True)
    length = float(np.hypot(*(b - a)))
    if length < 1e-12:
        raise InputError(f"line start={tuple(a)} and end={tuple(b)} m coincide: no direction to move")
    _, ta, tc = t_curve_phases(length, vmax, amax)
    t, te = _grid(2 * ta + tc, period, dwell)
    return _generated(t, partial(_line_state, a.copy(), (b - a) / length, length, vmax, amax), te)


def _line_state(
    a: np.ndarray, u: np.ndarray, length: float, vmax: float, amax: float, t: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """p, dp, ddp (M, 2) of the line from a along the unit vector u at the times t (M,) [s]."""
    s, ds, dds = t_curve(t, length, vmax, amax)
    return a + s[:, None] * u, ds[:, None] * u, dds[:, None] * u


def circle(
    start: npt.ArrayLike = (0.2165, 0.180),
    centre: npt.ArrayLike = (0.2165, 0.250),
    speed: float = 0.2,
    laps: float = 3.0,
    period: float = 0.002,
    ramp: float = 0.25,
    direction: int = 1,
) -> Trajectory:
    """The paper's circle at constant tangential speed, from rest to rest (module docstring).

    With phi = phi_0 + direction s / R and e_r = (cos phi, sin phi), e_t = (-sin phi, cos phi):
    p = c + R e_r, dp = direction v e_t, ddp = direction dv e_t - v^2 / R e_r.

    Args:
        start: First point (2,) [m] (paper: (216.5, 180) mm).
        centre: Centre (2,) [m] (paper: (216.5, 250) mm, so R = 70 mm).
        speed: Tangential speed V after the ramp [m/s] (paper: 0.2, then 0.5).
        laps: Arc length in turns, ramps included.
        period: Sampling period h [s].
        ramp: Duration T_r of the speed ramps at start and end [s] (0: jump to V).
        direction: +1 anticlockwise, -1 clockwise (the paper does not say; +1 here).
    """
    a, c = as_array(start, (2,), "start"), as_array(centre, (2,), "centre")
    speed, laps = positive("speed", speed, "m/s"), positive("laps", laps, "turns")
    period, ramp = positive("period", period, "s"), positive("ramp", ramp, "s", allow_zero=True)
    if direction not in (1, -1):
        raise InputError(f"direction={direction!r} must be +1 (anticlockwise) or -1 (clockwise)")
    R = float(np.hypot(*(a - c)))
    if R < 1e-9:
        raise InputError(f"circle start={tuple(a)} m is its centre: the radius must be > 0")
    total = laps * 2 * math.pi * R
    if total < speed * ramp:
        raise InputError(
            f"laps={laps} (arc {total:.6g} m) is shorter than the two speed ramps cover "
            f"(speed * ramp = {speed * ramp:.6g} m): lower ramp={ramp} s or raise laps"
        )
    t, te = _grid(total / speed + ramp, period)
    return _generated(t, partial(_circle_state, a.copy(), c.copy(), speed, total, ramp, direction), te)


def _circle_state(
    a: np.ndarray, c: np.ndarray, speed: float, total: float, ramp: float, direction: int, t: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """p, dp, ddp (M, 2) of the circle about c from a at the times t (M,) [s] (:func:`circle`)."""
    if ramp > 0.0:
        s, v, dv = speed_ramp(t, total, speed, ramp)
    else:  # the jump to V: moving at V on the whole grid, up to V h past the arc's end at t_N > T
        s, v, dv = speed * t, np.full_like(t, speed), np.zeros_like(t)
    R = float(np.hypot(*(a - c)))
    phi = math.atan2(a[1] - c[1], a[0] - c[0]) + direction * s / R
    er = np.stack([np.cos(phi), np.sin(phi)], axis=1)
    et = np.stack([-np.sin(phi), np.cos(phi)], axis=1)
    return c + R * er, direction * v[:, None] * et, direction * dv[:, None] * et - (v * v / R)[:, None] * er


PRESETS: dict[str, Callable[..., Trajectory]] = {
    "line-0.2": partial(line, vmax=0.2, amax=4.0),
    "line-0.5": partial(line, vmax=0.5, amax=10.0),
    "circle-0.2": partial(circle, speed=0.2, laps=3.0, ramp=0.25),
    "circle-0.5": partial(circle, speed=0.5, laps=3.0, ramp=0.25),
}
"""The four experiments of section 5.3 (Tables 3 and 4), each a generator of ``period``."""


def preset(name: str, period: float = 0.002) -> Trajectory:
    """One of :data:`PRESETS` sampled at ``period`` [s]."""
    if name not in PRESETS:
        raise InputError(f"unknown trajectory preset {name!r}; choose one of {sorted(PRESETS)}")
    return PRESETS[name](period=period)
