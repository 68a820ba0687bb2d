"""End-effector reference trajectories: the paper's line and circle (SPEC.md section 6).

Each generator samples p(t), dp(t), ddp(t) [m, m/s, m/s^2] at t_k = k h into a
:class:`gpm.Trajectory` (:mod:`gpm.trajectory`):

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

The generators return a :class:`gpm.Trajectory` that keeps its generator, so that its ``sample``
evaluates them exactly between the samples. They know no robot; a trajectory that leaves the
workspace of a given robot is refused with :class:`gpm.WorkspaceError` by
:func:`gpm.workspace.check_workspace`, which :meth:`gpm.Trajectory.joints` calls before computing
the joint reference (so before any run).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import partial

import numpy as np
import numpy.typing as npt

from gpm.errors import InputError
from gpm.profiles import speed_ramp, t_curve, t_curve_phases
from gpm.trajectory import Evaluate, Trajectory
from gpm.validation import as_array, at_most, positive

MAX_SAMPLES = 10_000_000
"""Largest number of samples a generator makes (5.6 hours at 2 ms): a guard against exhausting memory."""


def _generated(t: np.ndarray, evaluate: Evaluate, te: np.ndarray) -> Trajectory:
    """The trajectory sampled at t [s] by ``evaluate`` at the profile times te [s] (:func:`_grid`)."""
    return Trajectory(t, *evaluate(te), evaluate=evaluate)


# ---------------------------------------------------------------------------- generators
def _grid(duration: float, period: float, extra: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """t_k = k h up to the first sample at or after ``duration`` (within 1e-9 h), plus ``extra``
    seconds; and the times at which to evaluate the profile: t, with the sample within 1e-9 h
    of ``duration`` snapped onto it (so that it is exactly at rest)."""
    n = math.ceil(duration / period - 1e-9) + round(extra / period)
    at_most("trajectory samples", n + 1, MAX_SAMPLES, "samples")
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
        raise InputError(
            f"line start={tuple(a)} and end={tuple(b)} m coincide: no direction to move",
            name="end",
            value=tuple(b),
        )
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
    if isinstance(direction, bool) or direction not in (1, -1):
        raise InputError(
            f"direction={direction!r} must be +1 (anticlockwise) or -1 (clockwise)",
            name="direction",
            value=direction,
            expected="+1 or -1",
        )
    R = float(np.hypot(*(a - c)))
    if R < 1e-9:
        raise InputError(
            f"circle start={tuple(a)} m is its centre: the radius must be > 0", name="start", value=tuple(a)
        )
    total = laps * 2 * math.pi * R
    if total < speed * ramp:
        raise InputError(
            f"laps={laps} (arc {total:.6g} m) is shorter than the two speed ramps cover "
            f"(speed * ramp = {speed * ramp:.6g} m): lower ramp={ramp} s or raise laps",
            name="laps",
            value=laps,
            expected=f">= {speed * ramp / (2 * math.pi * R):.6g} turns",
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
    if not isinstance(name, str) or name not in PRESETS:
        raise InputError(
            f"unknown trajectory preset {name!r}; choose one of {sorted(PRESETS)}",
            name="preset",
            value=name,
            expected=f"one of {sorted(PRESETS)}",
        )
    return PRESETS[name](period=positive("period", period, "s"))
