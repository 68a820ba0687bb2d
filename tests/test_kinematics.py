"""Kinematics (SPEC.md section 2, eqs 1-4, 18-20) against the closed form, finite differences, geometry.

Length scale: l = 0.244 m, so 1e-12 m (a picometre) is far below any physical resolution yet
a thousand times above double-precision rounding of coordinates of about 0.5 m (1e-16 m).
"""

from __future__ import annotations

import math

import closed_form as cf
import numpy as np
import pytest
from conftest import PROPERTY, ee_velocities, reachable_points
from hypothesis import event, given
from hypothesis import strategies as st

import gpm

P0 = gpm.GPM2002
MODES = [(1, 1, 1), (-1, -1, -1), (1, -1, 1), (-1, 1, 1)]
ROBOTS = {m: gpm.Robot(modes=m) for m in MODES}


def _stretched_point(params: gpm.RobotParams, i: int) -> np.ndarray:
    """A_i + 2 l u, u the unit vector from A_i to the centroid of the bases: chain i stretched."""
    base = np.asarray(params.base)
    u = base.mean(axis=0) - base[i]
    return base[i] + params.reach * u / np.linalg.norm(u)


# ------------------------------------------------------------------ inverse kinematics (eqs 1-4)
@PROPERTY
@given(p=reachable_points(), modes=st.sampled_from(MODES))
def test_ik_equals_closed_form_in_every_working_mode(p, modes):
    theta = ROBOTS[modes].inverse_kinematics(p)
    expected = cf.ik(P0, p, modes)
    np.testing.assert_allclose(cf.angle_diff(theta, expected), 0.0, rtol=0, atol=1e-13)
    # tb_i is returned within pi of ta_i (continuous elbow angle), with the mode's bend sign:
    # eq 1 with +m arccos gives tb - ta = -2 m arccos(d / 2l), so sign(sin(tb - ta)) = -m.
    rel = theta[3:] - theta[:3]
    assert np.all(np.abs(rel) <= math.pi)
    np.testing.assert_array_equal(np.sign(np.sin(rel)), -np.asarray(modes, dtype=float))
    # every chain's tip is the point (eq 4), and Pinocchio's frame kinematics agree
    np.testing.assert_allclose(cf.tips(P0, theta), np.tile(p, (3, 1)), rtol=0, atol=1e-12)
    np.testing.assert_allclose(ROBOTS[modes].end_effector(theta), p, rtol=0, atol=1e-12)
    np.testing.assert_allclose(ROBOTS[modes].constraint_residual(theta), 0.0, rtol=0, atol=1e-12)


@PROPERTY
@given(points=st.lists(reachable_points(), min_size=1, max_size=20), modes=st.sampled_from(MODES))
def test_batch_ik_equals_per_point_ik(points, modes):
    robot = ROBOTS[modes]
    batch = robot.inverse_kinematics(np.array(points))
    assert batch.shape == (len(points), 6)
    single = np.array([robot.inverse_kinematics(p) for p in points])
    np.testing.assert_allclose(batch, single, rtol=0, atol=1e-15)


# ------------------------------------------------------------------ forward kinematics
@PROPERTY
@given(p=reachable_points(), modes=st.sampled_from(MODES))
def test_ik_then_fk_returns_the_point(p, modes):
    robot = ROBOTS[modes]
    theta = robot.inverse_kinematics(p)
    fk = robot.forward_kinematics(theta[:3])
    np.testing.assert_allclose(fk.p, p, rtol=0, atol=1e-12)
    np.testing.assert_allclose(cf.angle_diff(fk.theta, theta), 0.0, rtol=0, atol=1e-11)
    assert 0.0 <= fk.residual < 1e-12


@PROPERTY
@given(
    points=st.lists(reachable_points(min_sine=0.2), min_size=1, max_size=20),
    deltas=st.lists(st.floats(-1e-2, 1e-2), min_size=3, max_size=3),
    modes=st.sampled_from(MODES),
)
def test_batch_fk_equals_per_sample_fk(points, deltas, modes):
    """A batch (N, 3) gives, row by row, the single-sample record (perturbed angles: residual > 0)."""
    robot = ROBOTS[modes]
    theta_a = robot.inverse_kinematics(np.array(points))[:, :3] + np.array(deltas)
    try:
        singles = [robot.forward_kinematics(ta) for ta in theta_a]
    except (gpm.WorkspaceError, gpm.SingularityError):
        with pytest.raises((gpm.WorkspaceError, gpm.SingularityError), match="at sample"):
            robot.forward_kinematics(theta_a)
        return
    batch = robot.forward_kinematics(theta_a)
    n = len(points)
    assert batch.p.shape == (n, 2) and batch.theta.shape == (n, 6)
    assert batch.residual.shape == (n,) and batch.pair.shape == (n, 2)
    np.testing.assert_allclose(batch.p, [f.p for f in singles], rtol=0, atol=1e-15)
    np.testing.assert_allclose(batch.theta, [f.theta for f in singles], rtol=0, atol=1e-14)
    np.testing.assert_allclose(batch.residual, [f.residual for f in singles], rtol=0, atol=1e-15)
    np.testing.assert_array_equal(batch.pair, [f.pair for f in singles])


def test_fk_on_the_paper_circle_centre(robot):
    """Hand case: the circle centre (216.5, 250) mm (SPEC.md section 6)."""
    p = np.array([0.2165, 0.250])
    fk = robot.forward_kinematics(robot.inverse_kinematics(p)[:3])
    np.testing.assert_allclose(fk.p, p, rtol=0, atol=1e-12)


@PROPERTY
@given(
    p=reachable_points(min_sine=0.2),
    chain=st.integers(0, 2),
    delta=st.floats(1e-4, 1e-2) | st.floats(-1e-2, -1e-4),
)
def test_fk_residual_is_the_geometric_mismatch_of_a_perturbed_angle(robot, p, chain, delta):
    """One active angle off by delta: the loop cannot close, and the residual says by how much."""
    theta_a = robot.inverse_kinematics(p)[:3].copy()
    theta_a[chain] += delta
    fk = robot.forward_kinematics(theta_a)
    base, l = np.asarray(P0.base), P0.length
    B = base + l * np.stack([np.cos(theta_a), np.sin(theta_a)], axis=1)  # eq 4, perturbed elbows
    i, j = fk.pair
    k = 3 - i - j
    # the returned point closes the two chains of its pair ...
    np.testing.assert_allclose(np.linalg.norm(fk.p - B[[i, j]], axis=1), l, rtol=0, atol=1e-12)
    # ... and the residual is the third chain's distance mismatch
    np.testing.assert_allclose(fk.residual, abs(np.linalg.norm(fk.p - B[k]) - l), rtol=0, atol=1e-13)
    if chain == k:
        # the pair is untouched: O is the original point, and to first order the mismatch is
        # |d|O - B_k|/d ta_k| |delta| = l |sin(tb_k - ta_k)| |delta| (eq 4 differentiated)
        np.testing.assert_allclose(fk.p, p, rtol=0, atol=1e-12)
        th = cf.ik(P0, p)
        first_order = l * abs(math.sin(th[3 + k] - th[k])) * abs(delta)
        # second-order terms are relatively ~ |delta| / (2 |sin|) <= 0.025 here
        np.testing.assert_allclose(fk.residual, first_order, rtol=2.0 * abs(delta) / 0.2, atol=0)
        assert fk.residual > 1e-6  # >= 0.244 m * 1e-4 * 0.2 / 2
    event(f"perturbed chain in the pair: {chain != k}")


def test_fk_residual_hand_case(robot):
    """Perturb the chain outside the reported pair by 1 mrad at the circle centre."""
    p = np.array([0.2165, 0.250])
    theta = cf.ik(P0, p)
    k = 3 - sum(robot.forward_kinematics(theta[:3]).pair)
    theta_a = theta[:3].copy()
    theta_a[k] += 1e-3
    b = np.asarray(P0.base[k]) + P0.length * np.array([math.cos(theta_a[k]), math.sin(theta_a[k])])
    fk = robot.forward_kinematics(theta_a)
    assert fk.residual > 1e-5  # about 0.24 m * 1e-3 * |sin|: tenths of a millimetre
    np.testing.assert_allclose(fk.residual, abs(math.dist(p, b) - P0.length), rtol=1e-12, atol=0)


# ------------------------------------------------------------------ velocity map G (eqs 4, 20)
@PROPERTY
@given(p=reachable_points(), modes=st.sampled_from(MODES))
def test_velocity_map_closes_the_loop_and_matches_independent_routes(p, modes):
    robot = ROBOTS[modes]
    theta = robot.inverse_kinematics(p)
    G = robot.velocity_map(theta)
    scale = np.abs(G).max()  # [rad/m], 1/(l |sin|) <= 41 rad/m here
    # A G = 0: both columns are loop-consistent motions (eq 20); A ~ l, so A G ~ l scale
    np.testing.assert_allclose(robot.constraint_jacobian(theta) @ G, 0.0, rtol=0, atol=1e-14 * scale)
    # G solved from [A; d tip_1/d theta] G = [0; I], another route
    np.testing.assert_allclose(G, cf.velocity_map(P0, theta), rtol=0, atol=1e-13 * scale)
    # active rows: eq 1 differentiated in p
    np.testing.assert_allclose(G[:3], cf.ik_active_jacobian(P0, p, modes), rtol=0, atol=1e-13 * scale)
    # central differences of the closed-form IK, step h = 1e-6 m: truncation h^2/6 |theta'''|
    # <= 1e-12 / 6 * 6 / (l sin)^3 ~ 1e-7 rad/m, rounding eps pi / h ~ 1e-9 rad/m
    h = 1e-6
    fd = np.stack(
        [
            cf.angle_diff(cf.ik(P0, p + h * e, modes), cf.ik(P0, p - h * e, modes)) / (2 * h)
            for e in np.eye(2)
        ],
        axis=1,
    )
    np.testing.assert_allclose(G, fd, rtol=0, atol=1e-6 * scale)


def _paper_circle(t: float, speed: float = 0.5) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The paper's circle (centre (216.5, 250) mm, radius 70 mm, start (216.5, 180) mm)."""
    c, r = np.array([0.2165, 0.250]), 0.070
    w = speed / r
    phi = w * t - math.pi / 2
    e, de = np.array([math.cos(phi), math.sin(phi)]), np.array([-math.sin(phi), math.cos(phi)])
    return c + r * e, r * w * de, -r * w * w * e


def _paper_line(t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The paper's line (150, 300) -> (300, 150) mm with a quintic s(t) over 0.5 s (nonzero ddp)."""
    a, b, T = np.array([0.150, 0.300]), np.array([0.300, 0.150]), 0.5
    u = t / T
    s = 10 * u**3 - 15 * u**4 + 6 * u**5
    ds = (30 * u**2 - 60 * u**3 + 30 * u**4) / T
    dds = (60 * u - 180 * u**2 + 120 * u**3) / T**2
    return a + s * (b - a), ds * (b - a), dds * (b - a)


@pytest.mark.parametrize("path", [_paper_circle, _paper_line], ids=["circle 0.5 m/s", "quintic line"])
def test_joint_trajectory_equals_finite_differences_of_ik(robot, path):
    """dtheta, ddtheta of joint_trajectory vs 4th-order central differences of closed-form IK in time.

    Step h = 1e-3 s. Truncation of the 5-point stencils: h^4/30 |theta^(5)| and h^4/90 |theta^(6)|,
    with |theta^(n)| ~ w^n and w ~ 7 rad/s on the circle: ~1e-9..1e-8; rounding: eps 3 * 64 /
    (12 h^2) ~ 4e-9 rad/s^2, against accelerations up to ~30 rad/s^2. Measured: 2e-9 (velocity)
    and 5e-9 (acceleration) relative; the tolerances 2e-8 and 1e-7 keep a factor ~10-20.
    """
    times = np.linspace(0.01, 0.49, 25)
    pts, vel, acc = (np.array(x) for x in zip(*(path(t) for t in times), strict=True))
    traj = robot.joint_trajectory(pts, vel, acc)
    h = 1e-3
    for n, t in enumerate(times):
        th0 = cf.ik(P0, path(t)[0])
        f = {k: th0 + cf.angle_diff(cf.ik(P0, path(t + k * h)[0]), th0) for k in (-2, -1, 1, 2)}
        d1 = (f[-2] - 8 * f[-1] + 8 * f[1] - f[2]) / (12 * h)
        d2 = (-f[-2] + 16 * f[-1] - 30 * th0 + 16 * f[1] - f[2]) / (12 * h * h)
        np.testing.assert_allclose(cf.angle_diff(traj.theta[n], th0), 0.0, rtol=0, atol=1e-13)
        np.testing.assert_allclose(traj.dtheta[n], d1, rtol=0, atol=2e-8 * max(1.0, np.abs(d1).max()))
        np.testing.assert_allclose(traj.ddtheta[n], d2, rtol=0, atol=1e-7 * max(1.0, np.abs(d2).max()))
        # and G maps the path velocity: dtheta = G dp
        np.testing.assert_allclose(traj.dtheta[n], robot.velocity_map(th0) @ vel[n], rtol=1e-12, atol=1e-12)


@PROPERTY
@given(p=reachable_points(), dp=ee_velocities())
def test_joint_velocities_keep_the_loop_closed_to_second_order(robot, p, dp):
    """A dtheta = 0 (eq 20) and A ddtheta + dA dtheta = 0 for ddp = 0 (eq 18 twice in time)."""
    traj = robot.joint_trajectory(p[None], dp[None], np.zeros((1, 2)))
    th, dth, ddth = traj.theta[0], traj.dtheta[0], traj.ddtheta[0]
    np.testing.assert_allclose(cf.A(P0, th) @ dth, 0.0, rtol=0, atol=1e-13)
    np.testing.assert_allclose(cf.A(P0, th) @ ddth + cf.dA_dtheta_times(P0, th, dth), 0.0, rtol=0, atol=1e-11)
    # the tip of chain 1 accelerates by ddp = 0: d tip_1/d theta ddtheta + centripetal = 0
    l = P0.length
    acc1 = l * (
        np.array([-math.sin(th[0]), math.cos(th[0])]) * ddth[0]
        + np.array([-math.sin(th[3]), math.cos(th[3])]) * ddth[3]
        - np.array([math.cos(th[0]), math.sin(th[0])]) * dth[0] ** 2
        - np.array([math.cos(th[3]), math.sin(th[3])]) * dth[3] ** 2
    )
    np.testing.assert_allclose(acc1, 0.0, rtol=0, atol=1e-11)


# ------------------------------------------------------------------ singularity measures
@pytest.mark.parametrize("chain", [0, 1, 2])
def test_stretched_chain_is_singular(robot, chain):
    """Point at exactly 2 l from A_i (toward the centroid, inside the other chains' reach)."""
    p = _stretched_point(P0, chain)
    others = [i for i in range(3) if i != chain]
    assert np.all(np.linalg.norm(p - np.asarray(P0.base)[others], axis=1) < P0.reach)
    theta = robot.inverse_kinematics(p)
    sing = robot.singularity(theta)
    assert sing.chain_sines[chain] < 1e-7  # arccos(1 - eps) ~ 2e-8 at worst
    assert np.all(sing.chain_sines[others] > 0.5)
    assert sing.cond_active > 1e6
    with pytest.raises(gpm.SingularityError, match=rf"chain {chain + 1} is at an inverse singularity"):
        robot.velocity_map(theta)
    with pytest.raises(gpm.SingularityError, match=rf"chain {chain + 1}"):
        robot.joint_trajectory(p[None], np.zeros((1, 2)), np.zeros((1, 2)))
    # the sub-mechanism without the stretched chain stays well conditioned
    free = next(n for n, pair in enumerate(((0, 1), (0, 2), (1, 2))) if chain not in pair)
    assert sing.cond_pairs[free] < 1e2


def _cond_2x2(g: np.ndarray) -> float:
    """Condition number of a 2x2 matrix by hand: s1 s2 = |det|, s1^2 + s2^2 = |g|_F^2."""
    det, fro2 = abs(np.linalg.det(g)), float(np.sum(g * g))
    return math.inf if det == 0.0 else (fro2 + math.sqrt(max(fro2 * fro2 - 4 * det * det, 0.0))) / (2 * det)


@PROPERTY
@given(p=reachable_points())
def test_condition_numbers_equal_an_independent_computation(robot, p):
    """cond of G_a (3x2) and of its 2x2 row pairs, with G_a from eq 1 differentiated in p."""
    sing = robot.singularity(robot.inverse_kinematics(p))
    Ga = cf.ik_active_jacobian(P0, p)
    ev = np.linalg.eigvalsh(Ga.T @ Ga)  # squared singular values of Ga
    np.testing.assert_allclose(sing.cond_active, math.sqrt(ev[1] / ev[0]), rtol=1e-9)
    expected = np.array([_cond_2x2(Ga[list(pr)]) for pr in ((0, 1), (0, 2), (1, 2))])
    # the SVD's smallest singular value carries an absolute error ~eps s_max: relative error ~eps cond
    tol = (1e-10 + 1e-13 * expected) * expected
    assert np.all(np.abs(sing.cond_pairs - expected) <= tol), (sing.cond_pairs, expected)
    th = robot.inverse_kinematics(p)
    np.testing.assert_allclose(sing.chain_sines, np.abs(np.sin(th[3:] - th[:3])), rtol=1e-14, atol=1e-15)


def test_cond_pair_goes_to_infinity_where_two_distal_links_are_parallel(robot):
    """Bisect along y = 0.25 m for sin(tb_2 - tb_1) = 0 (Lb_1 parallel to Lb_2): cond_pairs[0] -> inf."""

    def cross(x: float) -> float:
        th = cf.ik(P0, (x, 0.25))
        return math.sin(th[4] - th[3])

    lo, hi = 0.10, 0.15
    assert cross(lo) * cross(hi) < 0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if cross(mid) * cross(lo) > 0 else (lo, mid)
    x_star = 0.5 * (lo + hi)
    conds = []
    for gap in (1e-2, 1e-3, 1e-4, 1e-5):
        sing = robot.singularity(robot.inverse_kinematics((x_star + gap, 0.25)))
        conds.append(sing.cond_pairs[0])
        assert np.all(sing.chain_sines > 0.3)  # no chain near its inverse singularity
        assert sing.cond_pairs[1] < 1e2 and sing.cond_pairs[2] < 1e2  # the others stay regular
    # cond ~ 1 / |sin(tb2 - tb1)|, linear in the gap: x10 per decade
    np.testing.assert_allclose(np.array(conds[1:]) / np.array(conds[:-1]), 10.0, rtol=0.05)
    at = robot.singularity(robot.inverse_kinematics((x_star, 0.25)))
    assert at.cond_pairs[0] > 1e12
    assert at.cond_active < 1e2  # the redundant mechanism is not singular there


def test_singularity_at_exact_inverse_singularity_keeps_the_free_pair_finite(robot):
    theta = robot.inverse_kinematics(_stretched_point(P0, 0))
    theta[3] = theta[0]  # exactly stretched: sin(tb1 - ta1) = 0
    sing = robot.singularity(theta)
    assert sing.chain_sines[0] == 0.0
    assert sing.cond_active == math.inf and sing.cond_pairs[0] == sing.cond_pairs[1] == math.inf
    assert math.isfinite(sing.cond_pairs[2])


def test_reachable_is_the_reach_of_eq2_for_every_chain():
    """Hand cases: a base joint is on no chain's domain; a point 2 l from A_1 along A_1 A_2's
    direction is just reachable by chain 1 (d_1 = 2 l), a point 1e-9 m further is not."""
    params = gpm.RobotParams()
    a1, reach = np.array(params.base[0]), params.reach
    centre = np.mean(np.asarray(params.base), axis=0)
    u = (centre - a1) / np.linalg.norm(centre - a1)
    p = np.array([centre, a1, a1 + reach * u, a1 + (reach + 1e-9) * u, [10.0, 10.0]])
    d = np.linalg.norm(p[:, None, :] - np.asarray(params.base)[None], axis=2)
    expected = np.all((d <= reach * (1 + 1e-12)) & (d > 0.0), axis=1)
    np.testing.assert_array_equal(gpm.kinematics.reachable(params, p), expected)
    assert expected[0] and not expected[1] and not expected[3] and not expected[4]
