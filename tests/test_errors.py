"""Every deliberate error of the core model: its class and its message (value and valid range)."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

import gpm

P0 = gpm.GPM2002
GOOD_P = (0.2165, 0.25)


def test_hierarchy():
    for cls in (gpm.InputError, gpm.ParameterError, gpm.WorkspaceError, gpm.SingularityError):
        assert issubclass(cls, gpm.GpmError) and issubclass(cls, ValueError)


# ------------------------------------------------------------------ workspace
@pytest.mark.parametrize("chain", [0, 1, 2])
def test_unreachable_point_names_point_chain_distance_and_reach(robot, chain):
    """1 cm beyond 2 l from A_i, toward the centroid: only chain i cannot reach it."""
    base = np.asarray(P0.base)
    u = base.mean(axis=0) - base[chain]
    p = base[chain] + (P0.reach + 0.01) * u / np.linalg.norm(u)
    d = np.linalg.norm(p - base, axis=1)
    assert d[chain] > P0.reach and np.all(np.delete(d, chain) < P0.reach)
    with pytest.raises(gpm.WorkspaceError, match=rf"unreachable by chain {chain + 1}\b") as info:
        robot.inverse_kinematics(p)
    msg = str(info.value)
    px, py = (float(v) for v in re.search(r"point \(([-\d.e]+), ([-\d.e]+)\) m", msg).groups())
    np.testing.assert_allclose((px, py), p, rtol=0, atol=1e-9)
    dist = float(re.search(r"d=([-\d.e]+) m", msg).group(1))
    np.testing.assert_allclose(dist, d[chain], rtol=1e-8)
    reach = float(re.search(r"2 l=([-\d.e]+) m", msg).group(1))
    assert reach == pytest.approx(2 * 0.244, rel=1e-12)
    assert re.search(rf"A{chain + 1}=\(", msg)


def test_unreachable_point_in_a_batch_is_named(robot):
    pts = np.array([GOOD_P, GOOD_P, (0.9, 0.9), GOOD_P])
    with pytest.raises(gpm.WorkspaceError, match=r"point \(0\.9, 0\.9\) m is unreachable by chain 1"):
        robot.inverse_kinematics(pts)
    with pytest.raises(gpm.WorkspaceError, match=r"point \(0\.9, 0\.9\) m"):
        robot.joint_trajectory(pts, np.zeros((4, 2)), np.zeros((4, 2)))


def test_point_on_a_base_joint(robot):
    with pytest.raises(gpm.WorkspaceError, match=r"chain 1: its distance d=0 m .* on the base joint"):
        robot.inverse_kinematics(P0.base[0])


def test_point_just_beyond_reach_within_the_tolerance_is_accepted(robot):
    """d = 2 l (1 + 1e-13): inside the relative tolerance 1e-12 of eq 2; taken as stretched."""
    p = np.asarray(P0.base[0]) + np.array([P0.reach * (1 + 1e-13), 0.0])
    theta = robot.inverse_kinematics(p)
    assert abs(math.sin(theta[3] - theta[0])) < 1e-6
    with pytest.raises(gpm.WorkspaceError, match="chain 1"):
        robot.inverse_kinematics(p + np.array([1e-9, 0.0]))


def test_active_angles_that_close_no_loop(robot):
    with pytest.raises(gpm.WorkspaceError, match=r"active angles \[3\. 3\. 3\.\] rad do not close any loop"):
        robot.forward_kinematics([3.0, 3.0, 3.0])


# ------------------------------------------------------------------ inputs
BAD_P = [
    ((1.0, 2.0, 3.0), r"p must have shape \(2,\) or \(N, 2\), got \(3,\)"),
    (np.zeros((2, 2, 2)), r"p must have shape \(2,\) or \(N, 2\), got \(2, 2, 2\)"),
    ((math.nan, 0.25), r"p contains NaN or inf \(first at index \(0, 0\)\)"),
    ([GOOD_P, (0.2, math.inf)], r"p contains NaN or inf \(first at index \(1, 1\)\)"),
    ("ab", r"p must be numeric, got 'ab'"),
]


@pytest.mark.parametrize(("p", "match"), BAD_P)
def test_bad_points(robot, p, match):
    with pytest.raises(gpm.InputError, match=match):
        robot.inverse_kinematics(p)


def _theta() -> np.ndarray:
    return gpm.Robot().inverse_kinematics(GOOD_P)


TH = _theta()
Z6 = np.zeros(6)
BAD_CALLS = [
    ("mass_matrix", (np.zeros(5),), r"theta must have shape \(6,\), got \(5,\)"),
    ("mass_matrix", ([0, 0, 0, math.inf, 0, 0],), r"theta contains NaN or inf \(first at index \(3,\)\)"),
    ("mass_matrix", (np.zeros((1, 6)),), r"theta must have shape \(6,\), got \(1, 6\)"),
    ("coriolis_matrix", (TH, np.zeros(3)), r"dtheta must have shape \(6,\), got \(3,\)"),
    ("coriolis_matrix", (TH, [math.nan] * 6), r"dtheta contains NaN or inf"),
    ("inverse_dynamics", (TH, Z6, np.zeros(7)), r"ddtheta must have shape \(6,\), got \(7,\)"),
    ("constraint_jacobian", (np.zeros(4),), r"theta must have shape \(6,\)"),
    ("constraint_residual", ([math.nan] * 6,), r"theta contains NaN or inf"),
    ("projector", (np.zeros(3),), r"theta must have shape \(6,\)"),
    ("forward_dynamics", (TH, Z6, Z6), r"tau_a must have shape \(3,\), got \(6,\)"),
    ("forward_dynamics", (TH, Z6, [0, math.inf, 0]), r"tau_a contains NaN or inf \(first at index \(1,\)\)"),
    ("forward_dynamics", (TH, np.zeros(2), np.zeros(3)), r"dtheta must have shape \(6,\)"),
    ("forward_kinematics", (np.zeros(6),), r"theta_a must have shape \(3,\) or \(N, 3\), got \(6,\)"),
    ("forward_kinematics", ([0.0, math.nan, 0.0],), r"theta_a contains NaN or inf"),
    ("velocity_map", (np.zeros(3),), r"theta must have shape \(6,\)"),
    ("singularity", ([math.inf] * 6,), r"theta contains NaN or inf"),
    ("end_effector", (np.zeros(2),), r"theta must have shape \(6,\)"),
    ("to_q", (np.zeros(3),), r"theta must have shape \(6,\)"),
    ("from_q", ([math.nan] * 6,), r"q contains NaN or inf"),
    ("tau_to_pin", (np.zeros(3),), r"tau must have shape \(6,\) or \(N, 6\), got \(3,\)"),
    ("tau_from_pin", (np.zeros(3),), r"tau_q must have shape \(6,\) or \(N, 6\), got \(3,\)"),
    ("joint_trajectory", (np.zeros((2, 2)), np.zeros((3, 2)), np.zeros((2, 2))), r"equal shapes"),
    ("joint_trajectory", ([GOOD_P], [(0.0, math.nan)], [(0.0, 0.0)]), r"dp contains NaN or inf"),
    ("joint_trajectory", ([GOOD_P], [(0.0, 0.0)], [(0.0, 0.0, 0.0)]), r"ddp must have shape"),
    (
        "inverse_kinematics",
        (GOOD_P, (1, 0, 1)),
        r"modes must be three values in \{\+1, -1\}, got \(1, 0, 1\)",
    ),
    ("inverse_kinematics", (GOOD_P, (1, 1)), r"modes must be three values in \{\+1, -1\}"),
    ("inverse_kinematics", (GOOD_P, "up"), r"modes must be three values in \{\+1, -1\}, got 'up'"),
]


@pytest.mark.parametrize(
    ("method", "args", "match"), BAD_CALLS, ids=[f"{m}-{i}" for i, (m, _, _) in enumerate(BAD_CALLS)]
)
def test_bad_arguments_raise_input_error(robot, method, args, match):
    with pytest.raises(gpm.InputError, match=match):
        getattr(robot, method)(*args)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"modes": (1, 0, 1)}, r"modes must be three values in \{\+1, -1\}, got \(1, 0, 1\)"),
        ({"modes": (1, 1, 1, 1)}, r"modes must be three values"),
        ({"modes": (1.0, -1.0, math.nan)}, r"modes must be three values"),
        ({"params": "GPM2002"}, r"params must be a gpm.RobotParams, got str"),
        ({"singular_tol": -1e-3}, r"singular_tol=-0\.001 must be in \[0, 1\) \(a \|sin\| threshold\)"),
        ({"singular_tol": math.nan}, r"singular_tol=nan must be"),
    ],
)
def test_bad_robot_construction(kwargs, match):
    with pytest.raises(gpm.InputError, match=match):
        gpm.Robot(**kwargs)


# ------------------------------------------------------------------ parameters
@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"mass": -1.0}, r"link mass=-1\.0 kg must be finite and > 0"),
        ({"mass": 0.0}, r"link mass=0\.0 kg must be finite and > 0"),
        ({"inertia": 0.0}, r"link inertia=0\.0 kg m\^2 must be finite and > 0"),
        ({"inertia": -0.01}, r"link inertia=-0\.01 kg m\^2 must be finite and > 0"),
        ({"com": math.nan}, r"link com=nan m must be finite"),
        ({"mass": math.inf}, r"link mass=inf kg must be finite"),
        ({"mass": "1.0"}, r"link mass must be a number \[kg\], got '1\.0' \(str\)"),
    ],
)
def test_bad_link_params(kwargs, match):
    good = {"mass": 1.0, "com": 0.1, "inertia": 0.01}
    with pytest.raises(gpm.ParameterError, match=match):
        gpm.LinkParams(**{**good, **kwargs})


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"length": 0.0}, r"length=0\.0 m must be finite and > 0"),
        ({"length": -0.244}, r"length=-0\.244 m must be finite and > 0"),
        ({"length": math.inf}, r"length=inf m must be finite and > 0"),
        ({"base": ((0.0, 0.25), (0.433, 0.0))}, r"base=.* must hold three \(x, y\) points \[m\]"),
        ({"base": ((0.0, 0.25, 0.0), (0.433, 0.0), (0.433, 0.5))}, r"must hold three \(x, y\) points"),
        ({"base": ((0.0, math.nan), (0.433, 0.0), (0.433, 0.5))}, r"base=.* must be finite"),
        ({"links_a": P0.links_a[:2]}, r"links_a and links_b must each hold three LinkParams"),
        ({"links_b": (*P0.links_b, P0.links_b[0])}, r"links_a and links_b must each hold three LinkParams"),
    ],
)
def test_bad_robot_params(kwargs, match):
    with pytest.raises(gpm.ParameterError, match=match):
        gpm.RobotParams(**kwargs)


# ------------------------------------------------------------------ singular poses
def _two_chain_stretched_point() -> np.ndarray:
    """The point at exactly 2 l from A1 and A2 (intersection of the two reach circles near A3)."""
    a1, a2 = np.asarray(P0.base[0]), np.asarray(P0.base[1])
    mid, half = 0.5 * (a1 + a2), 0.5 * np.linalg.norm(a2 - a1)
    n = np.array([-(a2 - a1)[1], (a2 - a1)[0]]) / (2 * half)
    cands = [mid + s * math.sqrt(P0.reach**2 - half**2) * n for s in (1.0, -1.0)]
    return min(cands, key=lambda c: np.linalg.norm(c - np.asarray(P0.base[2])))


def test_singular_poses_raise_singularity_error(robot):
    p = _two_chain_stretched_point()
    assert np.linalg.norm(p - np.asarray(P0.base[2])) < P0.reach
    theta = robot.inverse_kinematics(p)
    with pytest.raises(gpm.SingularityError, match=r"chain 1 is at an inverse singularity .* < tol=1e-06"):
        robot.velocity_map(theta)
    # Two stretched chains whose links are not collinear: A keeps rank 4, dynamics well-posed.
    assert np.all(np.isfinite(robot.forward_dynamics(theta, np.zeros(6), np.zeros(3))))
    # A geometry where chains 1 and 2 can both be stretched along x toward one point: both images
    # are the y axis, so A = [[J1, -J2, 0], [J1, 0, -J3]] has rank 3 and the constraint force is
    # not unique (not reachable with the GPM2002's bases, |A1 A2| = 0.5 m < 4 l).
    l = P0.length
    wide = gpm.Robot(gpm.RobotParams(base=((0.0, 0.0), (4 * l, 0.0), (2 * l, 0.3)), length=l))
    collinear = wide.inverse_kinematics([2 * l, 0.0])
    np.testing.assert_allclose(np.abs(np.sin(collinear[3:5] - collinear[:2])), 0.0, atol=1e-6)
    with pytest.raises(gpm.SingularityError, match=r"chains \[1, 2\] are singular .* loses rank"):
        wide.forward_dynamics(collinear, np.zeros(6), np.zeros(3))
    with pytest.raises(gpm.SingularityError, match=r"chain 1 is at an inverse singularity"):
        robot.joint_trajectory([GOOD_P, p], np.zeros((2, 2)), np.zeros((2, 2)))
