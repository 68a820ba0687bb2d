"""Trajectories named by text (gpm.parse_trajectory) and read from CSV (gpm.from_csv), against hand
formulas, the generators' own definitions in SI, and finite differences."""

from __future__ import annotations

import math

import numpy as np
import pytest

import gpm


def test_presets_line_and_circle_specs_equal_the_generators():
    np.testing.assert_array_equal(gpm.parse_trajectory("circle-0.5").p, gpm.preset("circle-0.5").p)
    spec = gpm.parse_trajectory("line:0.15,0.3,0.3,0.15,0.5,10")
    ref = gpm.line((0.15, 0.3), (0.3, 0.15), vmax=0.5, amax=10.0)
    np.testing.assert_array_equal(spec.p, ref.p)
    np.testing.assert_array_equal(gpm.parse_trajectory("line:0.15,0.3,0.3,0.15").p, gpm.preset("line-0.2").p)
    # the paper's circle: centre (216.5, 250) mm, R = 70 mm, start below the centre
    c = gpm.parse_trajectory("circle:0.2165,0.25,0.07,0.2,3")
    np.testing.assert_allclose(c.p, gpm.preset("circle-0.2").p, rtol=0, atol=1e-15)
    one = gpm.parse_trajectory("circle:0.2,0.25,0.05,0.3,1")
    np.testing.assert_allclose(one.p[0], (0.2, 0.2), atol=1e-15)
    np.testing.assert_allclose(np.hypot(*(one.p - (0.2, 0.25)).T), 0.05, rtol=1e-12)
    assert one.speed.max() == pytest.approx(0.3, rel=1e-12)
    # one lap of 2 pi 0.05 m at 0.3 m/s, ramps of 0.25 s: T = L / V + T_r (gpm.profiles)
    assert one.duration == pytest.approx(math.ceil((2 * math.pi * 0.05 / 0.3 + 0.25) / 0.002) * 0.002)


@pytest.mark.parametrize(
    ("spec", "match"),
    [
        ("square-0.2", r"unknown trajectory 'square-0\.2'; give a preset"),
        ("line:0.1,0.2,0.3", r"needs 4 to 6 finite numbers x0,y0,x1,y1"),
        ("line:0.1,0.2,0.3,x", r"'0\.1,0\.2,0\.3,x' must be numbers"),
        ("circle:0.2,0.25,-0.05", r"circle radius r=-0\.05 m must be finite and > 0"),
        ("circle:0.2,0.25,nan", r"finite numbers"),
        ("line:0.1,0.2,0.1,0.2", r"coincide"),
        (["circle-0.2"], r"trajectory must be a text"),
    ],
)
def test_bad_specs_are_named(spec, match):
    with pytest.raises(gpm.InputError, match=match):
        gpm.parse_trajectory(spec)


def write(path, rows, header="t,x,y"):
    path.write_text(
        (header + "\n" if header else "") + "\n".join(",".join(map(repr, r)) for r in rows) + "\n"
    )
    return path


def test_csv_spline_passes_the_points_and_its_derivatives_are_analytic(tmp_path):
    """A cubic spline through the points (clamped: at rest at both ends): p at the given times
    equals the points, dp and ddp equal central differences of p sampled finely (O(h^2))."""
    t = np.array([0.0, 0.3, 0.7, 1.0, 1.6])
    pts = np.array([[0.20, 0.25], [0.21, 0.26], [0.23, 0.255], [0.235, 0.24], [0.22, 0.23]])
    traj = gpm.from_csv(write(tmp_path / "p.csv", np.column_stack([t + 5.0, pts]).tolist()))  # shifted to 0
    assert traj.duration == pytest.approx(1.6) and traj.period == pytest.approx(0.002)
    p, dp, _ = traj.sample(t)
    np.testing.assert_allclose(p, pts, rtol=0, atol=1e-15)
    np.testing.assert_allclose(dp[[0, -1]], 0.0, atol=1e-15)  # at rest at both ends
    h = 1e-5
    s = np.linspace(0.05, 1.55, 301)
    pp, pd, pdd = traj.sample(s)
    fwd, bwd = traj.sample(s + h)[0], traj.sample(s - h)[0]
    np.testing.assert_allclose(pd, (fwd - bwd) / (2 * h), rtol=0, atol=1e-6)
    np.testing.assert_allclose(pdd, (fwd - 2 * pp + bwd) / h**2, rtol=0, atol=1e-3)
    # on the control grid the samples are the spline's own
    np.testing.assert_array_equal(traj.sample(traj.t[:5])[1], traj.dp[:5])
    assert gpm.parse_trajectory(str(tmp_path / "p.csv")).n_samples == traj.n_samples


def test_csv_outside_the_workspace_is_refused_with_time_and_point(tmp_path, robot):
    rows = [[0.0, 0.2, 0.25], [1.0, 0.3, 0.25], [2.0, 0.6, 0.25]]  # x = 0.6 m: 0.6 m from A1 > 2 l
    traj = gpm.from_csv(write(tmp_path / "far.csv", rows, header=""))
    with pytest.raises(
        gpm.WorkspaceError, match=r"leaves the workspace at sample \d+ \(t=[\d.]+ s\): point"
    ) as e:
        gpm.check_workspace(robot, traj)
    assert e.value.chain == 1 and e.value.time == pytest.approx(traj.t[e.value.sample])
    assert e.value.distance > e.value.reach == pytest.approx(0.488)


@pytest.mark.parametrize(
    ("content", "match"),
    [
        ("t,x,y\n", r"has no data rows"),
        ("", r"has no data rows"),
        ("t,x,y\n0,0.2,0.25\n1,0.2\n", r"row 2 '1,0\.2' is not three numbers"),
        ("t,x,y\n0,0.2,0.25\n0,0.21,0.25\n", r"strictly increasing"),
        ("t,x,y\n0,0.2,0.25\n1,nan,0.25\n", r"contains NaN or inf"),
    ],
)
def test_bad_csv_files(tmp_path, content, match):
    path = tmp_path / "bad.csv"
    path.write_text(content)
    with pytest.raises(gpm.InputError, match=match):
        gpm.from_csv(path)


def test_missing_csv_file(tmp_path):
    with pytest.raises(gpm.InputError, match=r"does not exist"):
        gpm.from_csv(tmp_path / "none.csv")
    (tmp_path / "d.csv").mkdir()
    with pytest.raises(gpm.InputError, match=r"is a directory"):
        gpm.from_csv(tmp_path / "d.csv")
