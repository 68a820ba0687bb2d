"""The paper's reference trajectories against hand formulas and finite differences."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import gpm
from gpm import trajectories as tj

PAPER_LINE = (np.array([0.150, 0.300]), np.array([0.300, 0.150]))
CENTRE = np.array([0.2165, 0.250])


def central_differences(traj: gpm.Trajectory) -> tuple[np.ndarray, np.ndarray]:
    """(p[k+1] - p[k-1]) / 2h and (p[k+1] - 2 p[k] + p[k-1]) / h^2 at the interior samples."""
    h = traj.period
    p = traj.p
    return (p[2:] - p[:-2]) / (2 * h), (p[2:] - 2 * p[1:-1] + p[:-2]) / h**2


# ---------------------------------------------------------------------------- T-curve line
@pytest.mark.parametrize(("vmax", "amax"), [(0.2, 4.0), (0.5, 10.0)])
def test_line_t_curve_limits_and_rest_at_end(vmax: float, amax: float) -> None:
    traj = tj.line(vmax=vmax, amax=amax)
    a, b = PAPER_LINE
    length = math.hypot(*(b - a))  # 0.15 sqrt 2 m
    assert traj.speed.max() <= vmax * (1 + 1e-12)
    np.testing.assert_allclose(traj.speed.max(), vmax, rtol=1e-12)
    assert np.max(np.hypot(*traj.ddp.T)) <= amax * (1 + 1e-12)
    np.testing.assert_allclose(traj.p[0], a, atol=1e-15)
    np.testing.assert_allclose(traj.p[-1], b, atol=1e-15)
    np.testing.assert_array_equal(traj.dp[[0, -1]], 0.0)
    np.testing.assert_array_equal(traj.ddp[-1], 0.0)
    # hand formula of a trapezoid: arrival at L / vmax + vmax / amax; every point on the segment
    arrival = length / vmax + vmax / amax
    assert traj.duration == pytest.approx(math.ceil(arrival / traj.period) * traj.period)
    moving = traj.t < arrival - 1e-12
    assert np.all(np.hypot(*(traj.p[moving] - b).T) > 0)
    u = (b - a) / length
    cross = (traj.p - a) @ np.array([-u[1], u[0]])
    np.testing.assert_allclose(cross, 0.0, atol=1e-16)


def test_line_finite_differences_exact_on_quadratic_pieces() -> None:
    """p is quadratic between switches, so central differences are exact there."""
    traj = tj.line(vmax=0.2, amax=4.0)
    dp_fd, ddp_fd = central_differences(traj)
    ta, tc = 0.2 / 4.0, math.hypot(0.15, 0.15) / 0.2 - 0.2 / 4.0  # by hand: t_a = v / a, t_c = L / v - t_a
    switches = np.array([0.0, ta, ta + tc, 2 * ta + tc])
    tk = traj.t[1:-1]
    near = np.min(np.abs(tk[:, None] - switches[None]), axis=1) <= traj.period * (1 + 1e-9)
    assert np.count_nonzero(~near) > 500
    np.testing.assert_allclose(dp_fd[~near], traj.dp[1:-1][~near], rtol=0, atol=1e-12)
    np.testing.assert_allclose(ddp_fd[~near], traj.ddp[1:-1][~near], rtol=0, atol=1e-9)
    # across a switch the difference is bounded by the jump it straddles
    np.testing.assert_allclose(dp_fd, traj.dp[1:-1], rtol=0, atol=4.0 * traj.period)
    np.testing.assert_allclose(ddp_fd, traj.ddp[1:-1], rtol=0, atol=4.0 + 1e-9)


@settings(max_examples=40, deadline=None)
@given(
    length=st.floats(0.001, 0.3),
    angle=st.floats(-math.pi, math.pi),
    vmax=st.floats(0.01, 1.0),
    amax=st.floats(0.5, 20.0),
)
def test_t_curve_property(length: float, angle: float, vmax: float, amax: float) -> None:
    a = np.array([0.2, 0.25])
    b = a + length * np.array([math.cos(angle), math.sin(angle)])
    traj = tj.line(a, b, vmax=vmax, amax=amax, period=0.001)
    peak = min(vmax, math.sqrt(length * amax))  # trapezoid, or triangle if too short
    assert traj.speed.max() <= peak * (1 + 1e-12)
    assert np.max(np.hypot(*traj.ddp.T)) <= amax * (1 + 1e-12)
    np.testing.assert_allclose(traj.p[-1], b, atol=1e-14)
    np.testing.assert_array_equal(traj.dp[-1], 0.0)
    # distance = integral of the speed (trapezoid rule on a C^0, piecewise-linear speed)
    h = traj.period
    assert np.sum(0.5 * (traj.speed[1:] + traj.speed[:-1])) * h == pytest.approx(length, abs=amax * h * h)


def test_line_dwell_holds_the_end() -> None:
    base, held = tj.line(dwell=0.0), tj.line(dwell=0.1)
    assert held.n_samples == base.n_samples + 50
    np.testing.assert_array_equal(held.p[base.n_samples :], np.tile(PAPER_LINE[1], (50, 1)))


# ---------------------------------------------------------------------------- circle
@pytest.mark.parametrize("direction", [1, -1])
@pytest.mark.parametrize("speed", [0.2, 0.5])
def test_circle_radius_speed_and_laps(speed: float, direction: int) -> None:
    traj = tj.circle(speed=speed, laps=3.0, ramp=0.25, direction=direction)
    r = np.hypot(*(traj.p - CENTRE).T)
    np.testing.assert_allclose(r, 0.070, rtol=0, atol=1e-15)
    # tangent: dp = direction v e_t with the anticlockwise e_t = (-(y - yc), x - xc) / R
    et = np.stack([-(traj.p[:, 1] - CENTRE[1]), traj.p[:, 0] - CENTRE[0]], axis=1) / 0.070
    np.testing.assert_allclose(traj.dp, direction * traj.speed[:, None] * et, atol=1e-15)
    cruise = (traj.t >= 0.25) & (traj.t <= traj.duration - 0.25 - traj.period)
    np.testing.assert_allclose(traj.speed[cruise], speed, rtol=1e-12)
    # the cosine ramp: v = V (1 - cos(pi t / T_r)) / 2, from and to rest
    up = traj.t < 0.25
    np.testing.assert_allclose(
        traj.speed[up], speed * (1 - np.cos(np.pi * traj.t[up] / 0.25)) / 2, atol=1e-15
    )
    assert traj.speed[0] == 0.0 and traj.speed[-1] == 0.0
    # duration: arc / V + T_r for 3 laps of 2 pi 70 mm
    arrival = 3 * 2 * math.pi * 0.070 / speed + 0.25
    assert arrival - 1e-12 <= traj.duration < arrival + traj.period
    np.testing.assert_allclose(traj.p[-1], traj.p[0], atol=1e-15)
    # total angle swept = 3 turns (unwrapped), anticlockwise for direction 1
    phi = np.unwrap(np.arctan2(traj.p[:, 1] - CENTRE[1], traj.p[:, 0] - CENTRE[0]))
    assert phi[-1] - phi[0] == pytest.approx(direction * 6 * math.pi, abs=1e-9)
    assert np.all(direction * np.diff(phi) >= 0.0)


@pytest.mark.parametrize("direction", [1, -1])
def test_circle_finite_differences(direction: int) -> None:
    """Smooth pieces: central differences within h^2/6 |p'''| and h^2/12 |p''''| of dp, ddp."""
    traj = tj.circle(speed=0.5, laps=1.0, ramp=0.1, period=1e-4, direction=direction)
    h, V, Tr = traj.period, 0.5, 0.1
    dp_fd, ddp_fd = central_differences(traj)
    ddp_from_dp = (traj.dp[2:] - traj.dp[:-2]) / (2 * h)
    # smooth pieces: |p'''| < 600 m/s^3 (v^3/R^2 + 3 v |dv|/R + |ddv|), |p''''| < 2e4 m/s^4
    # (dominated by the ramp's V pi^3 / (2 T_r^3)); central differences err by h^2/6 |p'''| etc.
    np.testing.assert_allclose(dp_fd, traj.dp[1:-1], rtol=0, atol=600 * h**2 / 6)
    # the jerk jumps by dj = V pi^2 / (2 T_r^2) where the ramps end: O(h dj) there
    tk = traj.t[1:-1]
    T = 2 * math.pi * 0.07 / V + Tr
    kinks = np.array([Tr, T - Tr, T])
    near = np.min(np.abs(tk[:, None] - kinks[None]), axis=1) < 1.5 * h
    np.testing.assert_allclose(ddp_fd[~near], traj.ddp[1:-1][~near], rtol=0, atol=2e4 * h**2 / 12)
    np.testing.assert_allclose(ddp_from_dp[~near], traj.ddp[1:-1][~near], rtol=0, atol=2e4 * h**2 / 6)
    dj = V * math.pi**2 / (2 * Tr**2)
    np.testing.assert_allclose(ddp_fd[near], traj.ddp[1:-1][near], rtol=0, atol=h * dj)


@pytest.mark.parametrize("direction", [1, -1])
@pytest.mark.parametrize(("speed", "laps"), [(0.2, 1.0), (0.07 * math.pi, 0.5)])
def test_circle_jump_start_when_no_ramp(speed: float, laps: float, direction: int) -> None:
    """ramp=0 starts and ends moving: every sample at V, the last one too, whether the arc's end
    T = 2 pi R laps / V falls between samples (0.2 m/s: T = 2.1991 s, t_N = 2.2 s) or on one
    (0.22 m/s, half a lap: T = 1 s); dp stays the derivative of p up to the end."""
    traj = tj.circle(speed=speed, laps=laps, ramp=0.0, direction=direction)
    h, R, T = traj.period, 0.07, 2 * math.pi * 0.07 * laps / speed
    assert T - 1e-12 <= traj.duration < T + h
    np.testing.assert_allclose(traj.speed, speed, rtol=1e-12)  # moving from t = 0: a jump, to t_N
    np.testing.assert_allclose(np.hypot(*traj.ddp.T), speed**2 / R, rtol=1e-12)  # centripetal
    # chords against the mean tangent: uniform circular motion, within V (V h / R)^2
    chords = np.diff(traj.p, axis=0) / h
    np.testing.assert_allclose(
        chords, (traj.dp[1:] + traj.dp[:-1]) / 2, rtol=0, atol=speed * (speed * h / R) ** 2
    )
    # the last sample is at most V h past the arc's end (the start after whole laps)
    end = CENTRE + R * np.array([math.sin(2 * math.pi * laps * direction), -math.cos(2 * math.pi * laps)])
    assert np.hypot(*(traj.p[-1] - end)) <= speed * (traj.duration - T) * (1 + 1e-9) + 1e-15


# ---------------------------------------------------------------------------- presets
def test_presets_are_the_papers_four_experiments(robot: gpm.Robot) -> None:
    assert set(tj.PRESETS) == {"line-0.2", "line-0.5", "circle-0.2", "circle-0.5"}
    spans = {
        "line-0.2": (1.0, 1.2),
        "line-0.5": (0.4, 0.5),
        "circle-0.2": (6.0, 7.0),
        "circle-0.5": (2.5, 3.0),
    }
    for name, (lo, hi) in spans.items():
        traj = tj.preset(name)
        assert traj.period == pytest.approx(0.002)
        assert lo < traj.duration < hi, name  # the paper's figure axes (module docstring)
        assert traj.speed.max() == pytest.approx(float(name.split("-")[1]), rel=1e-12)
        gpm.check_workspace(robot, traj)
    assert tj.preset("line-0.5", period=0.001).period == pytest.approx(0.001)


def test_unknown_preset() -> None:
    with pytest.raises(gpm.InputError, match=r"unknown trajectory preset 'circle-1'.*line-0\.2"):
        tj.preset("circle-1")


def test_joints_through_the_robot(robot: gpm.Robot) -> None:
    traj = tj.preset("circle-0.5")
    jt = traj.joints(robot)
    assert jt.theta.shape == (traj.n_samples, 6)
    # the tip of chain 1 (eq 4, by hand) is the reference point
    l, (x1, y1) = robot.params.length, robot.params.base[0]
    tip = np.stack(
        [
            x1 + l * (np.cos(jt.theta[:, 0]) + np.cos(jt.theta[:, 3])),
            y1 + l * (np.sin(jt.theta[:, 0]) + np.sin(jt.theta[:, 3])),
        ],
        axis=1,
    )
    np.testing.assert_allclose(tip, traj.p, atol=1e-12)


# ---------------------------------------------------------------------------- sample()
@pytest.mark.parametrize("generated", [True, False])
def test_sample_on_grid_between_and_outside(generated: bool) -> None:
    """Between samples, against the exact samples of a finer grid: the generator's own trajectory
    is exact (1e-15), a copy of its samples alone (``detached``) interpolates within the stated error."""
    traj = tj.circle(speed=0.5, laps=1.0, ramp=0.1, period=0.002)
    fine = tj.circle(speed=0.5, laps=1.0, ramp=0.1, period=0.001)
    if not generated:
        traj = traj.detached()
        assert traj.evaluate is None
    p, dp, ddp = traj.sample(traj.t[7])
    np.testing.assert_array_equal(p, traj.p[7])
    np.testing.assert_array_equal(ddp, traj.ddp[7])
    np.testing.assert_array_equal(traj.sample(traj.t[5:9])[1], traj.dp[5:9])  # grid times: the samples
    # midpoints, against the exact samples of the finer grid
    mid = fine.t[1:-1:2]
    p, dp, ddp = traj.sample(mid)
    if generated:
        for got, want in zip((p, dp, ddp), (fine.p, fine.dp, fine.ddp), strict=True):
            np.testing.assert_allclose(got, want[1:-1:2], rtol=0, atol=1e-12)
    h, T = traj.period, 2 * math.pi * 0.07 / 0.5 + 0.1
    dj = 0.5 * math.pi**2 / (2 * 0.1**2)  # jerk jump where a ramp starts or ends [m/s^3]
    near = np.min(np.abs(mid[:, None] - np.array([0.0, 0.1, T - 0.1, T])[None]), axis=1) < h
    ref = fine.p[1:-1:2], fine.dp[1:-1:2], fine.ddp[1:-1:2]
    # smooth pieces: cubic Hermite errs by h^4/384 max|f''''| (|p''''| < 2e4 m/s^4, |p^(5)| < 6e5
    # m/s^5: V pi^4 / (2 T_r^4) = 2.4e5 and coupling terms), linear interpolation by h^2/8 max|f''|
    np.testing.assert_allclose(p[~near], ref[0][~near], rtol=0, atol=h**4 / 384 * 2e4)
    np.testing.assert_allclose(dp[~near], ref[1][~near], rtol=0, atol=h**4 / 384 * 6e5)
    np.testing.assert_allclose(ddp[~near], ref[2][~near], rtol=0, atol=2e4 * h**2 / 8)
    # next to a jerk jump: O(h^3 dj), O(h^2 dj), O(h dj)
    np.testing.assert_allclose(p[near], ref[0][near], rtol=0, atol=h**3 * dj)
    np.testing.assert_allclose(dp[near], ref[1][near], rtol=0, atol=h**2 * dj)
    np.testing.assert_allclose(ddp[near], ref[2][near], rtol=0, atol=h * dj)
    p, dp, ddp = traj.sample(traj.duration + 1.0)
    np.testing.assert_array_equal(p, traj.p[-1])
    np.testing.assert_array_equal(dp, 0.0)
    p, _, _ = traj.sample(-0.5)
    np.testing.assert_array_equal(p, traj.p[0])
    with pytest.raises(gpm.InputError, match="finite"):
        traj.sample([0.0, np.nan])


@pytest.mark.parametrize("t", [math.nan, math.inf, -math.inf, np.float64("nan"), "soon", None])
def test_sample_refuses_a_non_finite_scalar_time(t) -> None:
    traj = tj.preset("line-0.2")
    with pytest.raises(
        gpm.InputError, match=r"t must be a finite time or 1-D array of finite times \[s\], got"
    ):
        traj.sample(t)


def test_line_sample_is_exact_across_the_t_curve_switches() -> None:
    """The line between its samples, at 10 points per period over the whole run: the T-curve by hand
    (t_a = v / a = 0.05 s, t_c = L / v - t_a, T = 2 t_a + t_c = 1.1107 s; the last two switches
    fall between samples), to 1e-15: ddp is the piecewise constant +-amax, not a linear blend."""
    traj = tj.preset("line-0.2")
    a, b = PAPER_LINE
    length, v, acc = math.hypot(*(b - a)), 0.2, 4.0
    u = (b - a) / length
    ta = v / acc
    tc = length / v - ta
    T = 2 * ta + tc
    t = np.linspace(0.0, traj.duration, 10 * traj.n_samples + 1)
    s = np.where(
        t < ta,
        acc * t**2 / 2,
        np.where(t < ta + tc, v * (t - ta / 2), length - acc * np.clip(T - t, 0, None) ** 2 / 2),
    )
    ds = np.where(t < ta, acc * t, np.where(t < ta + tc, v, acc * np.clip(T - t, 0, None)))
    dds = np.where(t < ta, acc, np.where(t < ta + tc, 0.0, np.where(t < T, -acc, 0.0)))
    p, dp, ddp = traj.sample(t)
    np.testing.assert_allclose(p, a + s[:, None] * u, rtol=0, atol=1e-15)
    np.testing.assert_allclose(dp, ds[:, None] * u, rtol=0, atol=1e-15)
    np.testing.assert_allclose(ddp, dds[:, None] * u, rtol=0, atol=1e-12)
    # the interpolating copy blends ddp linearly across the switch at t_a + t_c (between samples)
    _, _, blended = traj.detached().sample(t)
    assert np.max(np.abs(blended - dds[:, None] * u)) > 1.0


# ---------------------------------------------------------------------------- workspace, bad input
def test_check_workspace_refuses_unreachable_and_boundary(robot: gpm.Robot) -> None:
    far = tj.line(start=(0.2, 0.25), end=(0.6, 0.25), vmax=0.5, amax=10.0)
    with pytest.raises(gpm.WorkspaceError, match=r"leaves the workspace at sample \d+ .*A1"):
        gpm.check_workspace(robot, far)
    with pytest.raises(gpm.WorkspaceError, match=r"leaves the workspace at sample \d+ .*A1"):
        far.joints(robot)  # refused before any joint reference (so any run) exists
    # d1 = 0.4875 m < 2 l = 0.488 m: reachable, but |sin(tb1 - ta1)| = sin(2 arccos(d1 / 2l)) = 0.09
    edge = tj.line(start=(0.40, 0.25), end=(0.4875, 0.25), vmax=0.1, amax=1.0)
    with pytest.raises(gpm.WorkspaceError, match=r"boundary .* chain 1 is nearly stretched"):
        gpm.check_workspace(robot, edge)
    with pytest.raises(gpm.WorkspaceError, match=r"chain 1 is nearly stretched"):
        edge.joints(robot)
    assert edge.joints(robot, min_sine=0.05).theta.shape == (edge.n_samples, 6)
    line = tj.preset("line-0.2")
    with pytest.raises(gpm.InputError, match="trajectory p must have shape"):
        gpm.Trajectory(line.t, np.full((3, 2), np.nan), line.dp, line.ddp)
    with pytest.raises(gpm.InputError, match="trajectory p contains NaN"):
        dataclasses.replace(line, p=np.full_like(line.p, np.nan))


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: tj.line(vmax=-0.2), r"vmax=-0\.2 m/s must be finite and > 0"),
        (lambda: tj.line(amax=float("nan")), r"amax=nan"),
        (lambda: tj.line(start=(np.nan, 0.3)), r"start contains NaN"),
        (lambda: tj.line(start=(0.2, 0.2), end=(0.2, 0.2)), r"coincide"),
        (lambda: tj.line(period=0.0), r"period=0\.0 s must be finite and > 0"),
        (lambda: tj.circle(speed=0.0), r"speed=0\.0"),
        (lambda: tj.circle(start=(0.2165, 0.25)), r"radius must be > 0"),
        (lambda: tj.circle(laps=0.1, ramp=3.0), r"shorter than the two speed ramps"),
        (lambda: tj.circle(direction=2), r"direction=2"),
    ],
)
def test_bad_inputs(call, match: str) -> None:
    with pytest.raises(gpm.InputError, match=match):
        call()
