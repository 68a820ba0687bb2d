"""Torque distribution (controllers.feedforward, .distribution, .explicit, .qp) against independent truth.

Truth: the paper's closed form (tests/closed_form.py: M, C, G, KKT forward dynamics, eqs 12-20),
Table 2 by hand, scipy's null space and bounded least squares, and the one-dimensional solution
line tau = tau_p + s n of G_a^T tau = b solved by hand inside the tests.

Scales: the feed-forward of motions up to 1 m/s and 10 m/s^2 is <= ~10 N m; b = G^T D is a
force at the end-effector, <= ~100 N. Relative 1e-9 on the equality is the brief's bound for the
QP (its eps_abs is 1e-11 N); 1e-12 N m is used where only rounding separates two computations.
"""

from __future__ import annotations

import closed_form as cf
import numpy as np
import pytest
import scipy.linalg
import scipy.optimize
from conftest import PROPERTY, ee_accelerations, ee_velocities, reachable_points
from hypothesis import given
from hypothesis import strategies as st

import gpm
from controllers import (
    STRATEGIES,
    DistributionResult,
    FeedForwardEquation,
    MotorFailure,
    Status,
    compare_distributions,
    make_distribution,
)
from controllers.solution_line import minmax as minmax_on_line
from gpm import TABLE2, Board

P0 = gpm.GPM2002
ROBOT = gpm.Robot()
BOARD = Board()
K = 1481.6  # Table 2
LIMIT = 32767.0 / K  # the default limit [N m]
S = {name: make_distribution(name, ROBOT) for name in STRATEGIES}
WIDE = {name: make_distribution(name, ROBOT, limit=1e3) for name in STRATEGIES}  # limits never active
SOLVER = make_distribution("qp", ROBOT, limit=1e3, solver="proxsuite")  # proxsuite at every sample


@st.composite
def motions(draw, max_speed: float = 0.5, max_acc: float = 10.0):
    """A loop-consistent desired motion (theta, dtheta, ddtheta) (6,) each, away from singularities.

    Up to the paper's 0.5 m/s and 10 m/s^2 (section 5.3), |sin(tb_i - ta_i)| >= 0.3.
    """
    p = draw(reachable_points(min_sine=0.3))
    jt = ROBOT.joint_trajectory(
        p[None], draw(ee_velocities(max_speed))[None], draw(ee_accelerations(max_acc))[None]
    )
    return jt.theta[0], jt.dtheta[0], jt.ddtheta[0]


def truth(theta, dtheta, ddtheta):
    """G_a, b = G^T D + G_a^T f_a, f_a, D, tau_p, unit null vector n (tension), from SPEC.md alone."""
    G = cf.velocity_map(P0, theta)
    Ga = G[:3]
    D = cf.mass_matrix(P0, theta) @ ddtheta + cf.coriolis(P0, theta, dtheta) @ dtheta
    v = dtheta[:3]
    fs = (np.array([625.4, 392.6, 417.8]) - np.array([-923.6, -567.8, -651.6])) / 2
    d = (np.array([625.4, 392.6, 417.8]) + np.array([-923.6, -567.8, -651.6])) / 2
    fa = (d + np.sign(v) * fs + np.array([1425.5, 2363.1, 1947.0]) * v) / K  # eq 33 [N m]
    b = G.T @ D + Ga.T @ fa
    tp = np.linalg.pinv(Ga.T) @ b
    n = scipy.linalg.null_space(Ga.T)[:, 0]
    sines = np.sin(theta[3:] - theta[:3])
    if np.sum(n / sines) > 0:  # tension: force n_i g_i on O points back to elbow B_i on balance
        n = -n
    return Ga, b, fa, D, tp, n


def box_interval(tp, n, lo, hi):
    """[s_lo, s_hi] with lo <= tp + s n <= hi, by hand (all |n_i| > 0 here)."""
    a, c = (lo - tp) / n, (hi - tp) / n
    return np.max(np.minimum(a, c)), np.min(np.maximum(a, c))


def eq_error(Ga, b, tau):
    """Relative residual of G_a^T tau = b."""
    return np.linalg.norm(Ga.T @ tau - b) / (np.linalg.norm(b) + np.linalg.norm(Ga) * np.linalg.norm(tau))


# ------------------------------------------------------------------ the equation FF
@PROPERTY
@given(motions())
def test_feedforward_equation_matches_closed_form(m):
    Ga, b, fa, D, tp, n = truth(*m)
    eq = S["pinv"].feedforward(*m)
    np.testing.assert_allclose(eq.Ga, Ga, rtol=0, atol=1e-12)
    np.testing.assert_allclose(eq.b, b, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(eq.friction, fa, rtol=0, atol=1e-12)
    np.testing.assert_allclose(eq.D, D, rtol=0, atol=1e-10)
    np.testing.assert_allclose(eq.tau_p, tp, rtol=1e-9, atol=1e-10)
    np.testing.assert_allclose(eq.n, n, rtol=0, atol=1e-9)


def test_internal_force_pulls_the_distal_links_at_the_circle_centre():
    """Statics: torque n_i makes chain i push O with n_i g_i; tension means toward its elbow B_i."""
    p = np.array([0.2165, 0.25])
    theta = cf.ik(P0, p)
    eq = S["pinv"].feedforward(theta, np.zeros(6), np.zeros(6))
    G = cf.velocity_map(P0, theta)
    forces = eq.n[:, None] * G[:3]
    np.testing.assert_allclose(forces.sum(axis=0), 0.0, atol=1e-12)  # no net force: internal
    elbows = np.asarray(P0.base) + P0.length * np.column_stack([np.cos(theta[:3]), np.sin(theta[:3])])
    assert np.all(np.einsum("ij,ij->i", elbows - p, forces) > 0)


@PROPERTY
@given(motions(), st.sampled_from(["pinv", "qp", "preload", "minmax"]))
def test_exact_strategies_reproduce_the_desired_acceleration(m, name):
    """KKT forward dynamics (eqs 15, 18) under tau - f_a gives back ddtheta_d."""
    theta, dtheta, ddtheta = m
    res = WIDE[name](*m)
    _, _, fa, _, _, _ = truth(*m)
    dd, _ = cf.kkt_forward_dynamics(P0, theta, dtheta, res.tau - fa)
    # every strategy puts tau exactly on the line (closed form, or proxsuite polished onto it):
    # only rounding remains, amplified by the KKT matrix (condition ~1e3)
    np.testing.assert_allclose(dd, ddtheta, rtol=0, atol=1e-10 * (1 + np.abs(ddtheta).max()))
    assert res.feasible(atol=1e-9)


@PROPERTY
@given(motions())
def test_paper_is_eq32_plus_eq33_and_reports_its_residual(m):
    _, _, fa, D, tp, n = truth(*m)
    res = S["paper"](*m)
    np.testing.assert_allclose(res.tau, D[:3] + fa, rtol=0, atol=1e-10)
    along = tp + n * (n @ res.tau)  # projection of tau on the solution line
    np.testing.assert_allclose(res.residual, np.linalg.norm(res.tau - along), rtol=1e-6, atol=1e-12)
    assert res.status == "approximate"


# ------------------------------------------------------------------ pinv and qp
@PROPERTY
@given(motions())
def test_qp_equals_pinv_without_active_limits(m):
    """Screened (closed-form interior optimum) and through proxsuite at every sample alike."""
    Ga, b, _, _, tp, _ = truth(*m)
    pinv = S["pinv"](*m)
    assert np.abs(tp).max() < 1e3
    np.testing.assert_allclose(pinv.tau, tp, rtol=0, atol=1e-10)
    assert abs(pinv.internal) < 1e-12
    calls = SOLVER.solver_calls
    for qp in (WIDE["qp"](*m), SOLVER(*m)):
        np.testing.assert_allclose(qp.tau, tp, rtol=0, atol=1e-9)
        assert eq_error(Ga, b, qp.tau) < 1e-9
        assert qp.status == "optimal" and not qp.active.any()
    assert SOLVER.solver_calls == calls + 1 and WIDE["qp"].solver_calls == 0


@PROPERTY
@given(motions(), st.floats(0.3, 1.0), st.sampled_from([None, (1.0, 4.0, 0.25)]))
def test_qp_with_active_limits_is_the_line_optimum(m, shrink, weights):
    """Limits below |tau_p|: the QP must find min tau^T W tau on the line within the box."""
    Ga, b, _, _, tp, n = truth(*m)
    limit = shrink * np.abs(tp).max() + 1e-3
    res = make_distribution("qp", ROBOT, limit=limit, weights=weights)(*m)
    s_lo, s_hi = box_interval(tp, n, -limit, limit)
    if s_lo > s_hi:
        assert res.status == "infeasible"
        return
    W = np.diag(weights) if weights else np.eye(3)
    s_star = np.clip(-(n @ W @ tp) / (n @ W @ n), s_lo, s_hi)
    best = tp + s_star * n
    assert res.status == "optimal"
    assert eq_error(Ga, b, res.tau) < 1e-9
    assert np.all(np.abs(res.tau) <= limit + 1e-9)
    # polished onto the line at its active bound: exact up to rounding of s ~ 10 N m
    np.testing.assert_allclose(res.tau, best, rtol=0, atol=1e-9)
    # never above any other feasible torque: a scan of the feasible segment
    for s in np.linspace(s_lo, s_hi, 101):
        other = tp + s * n
        assert res.tau @ W @ res.tau <= other @ W @ other + 1e-9


@PROPERTY
@given(motions(), st.floats(0.01, 0.3))
def test_qp_infeasible_limits_give_status_and_nearest_torque_fallback(m, limit):
    """No torque within the limits meets FF: the torque within them nearest to the solution line
    (distance |(I - n n^T)(tau - tp)|, scipy's bounded least squares as the independent solver),
    whose distance is the reported residual [N m]."""
    _, _, _, _, tp, n = truth(*m)
    s_lo, s_hi = box_interval(tp, n, -limit, limit)
    res = make_distribution("qp", ROBOT, limit=limit)(*m)
    if s_lo <= s_hi:
        assert res.status == "optimal"
        return
    assert res.status == "infeasible"
    assert np.all(np.abs(res.tau) <= limit + 1e-12)
    across = np.eye(3) - np.outer(n, n)  # tp is orthogonal to n: across @ tp = tp
    lsq = scipy.optimize.lsq_linear(across, tp, bounds=(-limit, limit), method="bvls", tol=1e-14)
    np.testing.assert_allclose(res.residual, np.linalg.norm(across @ lsq.x - tp), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(res.residual, np.linalg.norm(across @ res.tau - tp), rtol=1e-12, atol=1e-15)
    assert res.residual > 0 and not res.feasible()
    with pytest.raises(gpm.InfeasibleError, match="infeasible"):
        res.check()


def test_failed_motor_gives_the_unique_two_chain_solution():
    theta, dtheta, ddtheta = (
        x[0] for x in ROBOT.joint_trajectory([[0.22, 0.26]], [[0.3, -0.1]], [[2.0, 3.0]])
    )
    Ga, b, _, _, _, _ = truth(theta, dtheta, ddtheta)
    for name in ("qp", "preload", "minmax"):
        for j in range(3):
            s = make_distribution(name, ROBOT, failure=MotorFailure(j, 0.5))
            before = s(theta, dtheta, ddtheta, t=0.0)
            assert before.tau[j] != 0.0
            res = s(theta, dtheta, ddtheta, t=0.5)
            keep = [i for i in range(3) if i != j]
            expected = np.zeros(3)
            expected[keep] = np.linalg.solve(Ga[keep].T, b)
            np.testing.assert_allclose(res.tau, expected, rtol=0, atol=1e-8, err_msg=f"{name} motor {j}")
            # the unique solution may miss a preload margin: then that one is dropped ("relaxed")
            assert res.status in (("optimal", "relaxed") if name == "preload" else ("optimal",))
            assert res.active[j] == -1


def test_failed_motor_at_a_two_chain_singularity_is_reported():
    """Rows 0 and 1 of G_a parallel (distal links Lb1 and Lb2 aligned): n_2 = 0."""
    Ga = np.array([[1.0, 0.0], [2.0, 0.0], [0.0, 1.0]])
    n = np.array([2.0, -1.0, 0.0]) / np.sqrt(5.0)
    b = np.array([3.0, 1.0])
    tp = np.linalg.pinv(Ga.T) @ b
    eq = FeedForwardEquation(Ga, b, n, np.zeros(6), np.zeros(3), tp)
    for name in ("qp", "minmax"):
        res = make_distribution(name, ROBOT, failure=MotorFailure(2, 0.0)).solve(eq, 0.0)
        assert res.status == "singular" and res.tau[2] == 0.0
        # with tau_3 = 0 no torque yields the y force: the nearest torque keeps x exact, y missing
        np.testing.assert_allclose(Ga.T @ res.tau, [3.0, 0.0], atol=1e-6)
        assert not res.feasible()


def test_failed_motor_3_on_the_circle_singular_infeasible_or_exact():
    """Motor 3 failing at 3.4 s on circle-0.2: chains 1 and 2 cross their direct singularity (Lb1
    parallel to Lb2, n_3 = 0). By hand, the two-chain torque is tp - (tp_3 / n_3) n, of norm
    sqrt(|tp|^2 + (tp_3 / n_3)^2): "singular" where |n_3| < 1e-2 (amplification up to 100),
    "infeasible" where it exceeds the 22.1 N m limit, else applied exactly. (With the former
    tolerance 1e-6 the status never said "singular": 303 samples "infeasible", 0 "singular".)"""
    traj = gpm.preset("circle-0.2")
    jt = traj.joints(ROBOT)
    counts = {"optimal": 0, "singular": 0, "infeasible": 0}
    for name in ("qp", "minmax"):
        d = make_distribution(name, ROBOT, failure=MotorFailure(2, 3.4))
        for k in np.flatnonzero(traj.t >= 3.4)[::2]:
            m = (jt.theta[k], jt.dtheta[k], jt.ddtheta[k])
            Ga, b, _, _, tp, n = truth(*m)
            res = d(*m, t=traj.t[k])
            two = tp - tp[2] / n[2] * n  # the point of the solution line with tau_3 = 0
            # = the unique torque of motors 1 and 2 alone: G_a[:2]^T tau_12 = b
            np.testing.assert_allclose(two[:2], np.linalg.solve(Ga[:2].T, b), rtol=1e-7, atol=1e-9)
            expected = (
                "singular" if abs(n[2]) < 1e-2 else ("infeasible" if np.abs(two).max() > LIMIT else "optimal")
            )
            assert res.status == expected, (name, traj.t[k], n[2])
            assert res.tau[2] == 0.0 and np.all(np.abs(res.tau) <= LIMIT + 1e-12)
            if expected == "optimal":
                np.testing.assert_allclose(res.tau, two, rtol=0, atol=1e-9)
            counts[expected] += 1
    # every sample after 3.4 s (reviewer's script): 74 singular, 235 infeasible of 1713
    assert counts["singular"] > 0 and counts["infeasible"] > 0


def test_rate_limit_binds_then_relaxes():
    jt = ROBOT.joint_trajectory(
        [[0.22, 0.26], [0.22, 0.26]], [[0.3, -0.1], [0.3, -0.1]], [[2.0, 3.0], [-6.0, 5.0]]
    )
    m1, m2 = [(jt.theta[k], jt.dtheta[k], jt.ddtheta[k]) for k in (0, 1)]
    Ga, b, _, _, tp, n = truth(*m2)
    tau1 = truth(*m1)[4]
    # smallest per-motor step reaching the new line: min over s of max |tp + s n - tau1|
    grid = np.linspace(-20, 20, 400001)
    need = np.abs(tp[None] + grid[:, None] * n[None] - tau1[None]).max(axis=1).min()
    dt = 0.002
    for rate, status in ((1.05 * need / dt, "optimal"), (0.5 * need / dt, "relaxed")):
        s = make_distribution("qp", ROBOT, rate_limit=rate)
        first = s(*m1, t=0.0)
        np.testing.assert_allclose(first.tau, tau1, atol=1e-9)
        res = s(*m2, t=dt)
        assert res.status == status
        assert eq_error(Ga, b, res.tau) < 1e-9
        if status == "optimal":
            assert np.all(np.abs(res.tau - tau1) <= rate * dt + 1e-9)
            lo, hi = np.maximum(-LIMIT, tau1 - rate * dt), np.minimum(LIMIT, tau1 + rate * dt)
            s_lo, s_hi = box_interval(tp, n, lo, hi)
            np.testing.assert_allclose(res.tau, tp + np.clip(0.0, s_lo, s_hi) * n, rtol=0, atol=1e-9)
        else:
            np.testing.assert_allclose(res.tau, tp, rtol=0, atol=1e-9)  # rate dropped: plain minimum norm


# ------------------------------------------------------------------ preload
MIN_NULL = 0.2  # the preload's default fading threshold on |n_i|


def preload_need(tp, n, margin, min_null=MIN_NULL):
    """The internal force s motor i asks for, by hand: sigma_i (tp_i + s n_i) >= margin with
    sigma_i = sign(n_i) is s >= s_i = (margin - sigma_i tp_i) / |n_i|; below |n_i| = min_null a
    positive s_i is weighted by w_i^2 = (|n_i| / min_null)^2 (controllers.preload)."""
    s_i = (margin - np.sign(n) * tp) / np.abs(n)
    w2 = np.minimum(1.0, np.abs(n) / min_null) ** 2
    return np.max(np.where(s_i > 0, w2 * s_i, s_i))


@PROPERTY
@given(motions(), st.floats(0.1, 2.0))
def test_preload_keeps_every_motor_away_from_zero_at_least_cost(m, margin):
    Ga, b, _, _, tp, n = truth(*m)
    res = make_distribution("preload", ROBOT, margin=margin)(*m)
    sigma = np.sign(n)
    s_min = preload_need(tp, n, margin)
    s_lo, s_hi = box_interval(tp, n, -LIMIT, LIMIT)
    if max(s_min, s_lo) > s_hi:
        assert res.status == "relaxed"
        np.testing.assert_allclose(res.tau, tp, rtol=0, atol=1e-9)  # limits not active: pinv
        return
    assert eq_error(Ga, b, res.tau) < 1e-9
    # least cost |tau|^2 = |tp|^2 + s^2 on [max(s_min, s_lo), s_hi]
    np.testing.assert_allclose(res.tau, tp + np.clip(0.0, max(s_min, s_lo), s_hi) * n, rtol=0, atol=1e-9)
    met = sigma * res.tau >= margin - 1e-9
    np.testing.assert_array_equal(res.preloaded, met)
    assert res.status == ("optimal" if met.all() else "partial")
    if np.abs(n).min() >= MIN_NULL:  # no fading: every margin met
        assert res.status == "optimal"
    assert res.internal >= -1e-9  # an internal force s >= 0 along n


@pytest.fixture(scope="module")
def circle_preload():
    """The preload along circle-0.2 (nominal robot, default margin 0.5 N m), sample by sample."""
    traj = gpm.preset("circle-0.2")
    jt = traj.joints(ROBOT)
    d = make_distribution("preload", ROBOT)
    d.reset()
    out = [d(jt.theta[k], jt.dtheta[k], jt.ddtheta[k], t=traj.t[k]) for k in range(len(traj.t))]
    eqs = [truth(jt.theta[k], jt.dtheta[k], jt.ddtheta[k]) for k in range(len(traj.t))]
    return out, eqs


def test_preload_along_the_circle_states_every_missed_margin(circle_preload):
    """Never "optimal" with a margin missed; missed margins only where |n_i| < min_null, where the
    margin fades; torque steps bounded (the Coulomb steps of eq 33 are 0.72 N m in pinv; with the
    former hard threshold on |n_i| the preload stepped by 2.2 N m where it switched motor 3's
    margin off, and still reported "optimal")."""
    results, eqs = circle_preload
    tau = np.array([r.tau for r in results])
    statuses = [r.status for r in results]
    assert set(statuses) == {"optimal", "partial"}
    for r, (Ga, b, _, _, tp, n) in zip(results, eqs, strict=True):
        # by hand (limits far: peak < 6 N m): tau = tp + max(0, s_min) n
        np.testing.assert_allclose(r.tau, tp + max(0.0, preload_need(tp, n, 0.5)) * n, rtol=0, atol=1e-9)
        met = np.sign(n) * r.tau >= 0.5 - 1e-9
        np.testing.assert_array_equal(r.preloaded, met)
        assert r.status == ("optimal" if met.all() else "partial")
        assert np.all(np.abs(n)[~met] < MIN_NULL)
        assert eq_error(Ga, b, r.tau) < 1e-9 and np.all(np.abs(r.tau) <= LIMIT)
    assert np.mean([s == "optimal" for s in statuses]) > 0.85  # measured 0.862
    steps = np.abs(np.diff(tau, axis=0)).max()
    assert steps < 1.2  # measured 1.159 N m (1.602 with min_null = 0.1)
    assert np.abs(tau).max() < 6.0  # measured 5.86 N m (8.16 with min_null = 0.1)


def test_preload_with_a_rate_limit_keeps_the_rate_and_reaches_the_margins(circle_preload):
    """Rate limit 20 N m/s: it is kept except where the feed-forward itself jumps (Coulomb),
    the margins are approached at the largest rate (before: both dropped, 3424 of 3425 samples
    plain pinv, rates up to 1049 N m/s)."""
    traj = gpm.preset("circle-0.2")
    jt = traj.joints(ROBOT)
    rate, dt = 20.0, 0.002
    d = make_distribution("preload", ROBOT, rate_limit=rate)
    d.reset()
    res = [d(jt.theta[k], jt.dtheta[k], jt.ddtheta[k], t=traj.t[k]) for k in range(len(traj.t))]
    free, eqs = circle_preload
    steps = np.abs(np.diff([r.tau for r in res], axis=0)).max(axis=1)
    kept = np.array([r.status != "relaxed" for r in res[1:]])
    assert np.all(steps[kept] <= rate * dt + 1e-9)
    assert kept.mean() > 0.99  # measured 20 relaxed samples of 3424
    for k in range(1, len(res)):
        Ga, b, _, _, tp, n = eqs[k]
        r, prev = res[k], res[k - 1].tau
        assert eq_error(Ga, b, r.tau) < 1e-9
        lo, hi = np.maximum(-LIMIT, prev - rate * dt), np.minimum(LIMIT, prev + rate * dt)
        s_lo, s_hi = box_interval(tp, n, lo, hi)
        if r.status == "relaxed":  # the rate box misses the new solution line entirely
            assert s_lo > s_hi
            continue
        s_min = preload_need(tp, n, 0.5)
        if s_min > s_hi:  # short of the margins: the largest internal force the rate box allows
            assert r.status == "partial"
            np.testing.assert_allclose(n @ r.tau, s_hi, rtol=0, atol=1e-9)
        else:
            np.testing.assert_allclose(
                r.tau, tp + np.clip(0.0, max(s_min, s_lo), s_hi) * n, rtol=0, atol=1e-9
            )
    # once caught up, the rate-limited preload is the free one
    late = [k for k in range(len(res)) if res[k].status == "optimal"]
    assert len(late) > 0.8 * len(res)
    np.testing.assert_allclose(
        np.array([res[k].tau for k in late]), np.array([free[k].tau for k in late]), rtol=0, atol=1e-8
    )


def test_preload_rate_limit_priorities_by_hand():
    """n = (1, 1, 1)/sqrt 3, tau = tp + u (1, 1, 1) (u = s / sqrt 3), margin 0.5 on every motor.
    Sample 1, tp = (1, 1, -2): motor 3 needs u >= 2.5, tau1 = (3.5, 3.5, 0.5). Sample 2,
    tp = (2, 2, -4): the margins need u >= 4.5. With a step of 2 N m per sample the rate box holds
    u in [2.5, 3.5]: it is kept and u = 3.5, tau = (5.5, 5.5, -0.5), "partial" (motor 3 short).
    With 1 N m the box misses the line (|u - 1.5| <= 1 and |u - 4.5| <= 1): rate dropped,
    margins kept, u = 4.5, tau = (6.5, 6.5, 0.5), "relaxed"."""
    Ga = np.array([[1.0, 0.0], [-1.0, 1.0], [0.0, -1.0]])  # G_a^T (1, 1, 1) = 0
    n = np.ones(3) / np.sqrt(3.0)

    def eq(tp):
        tp = np.array(tp)
        return FeedForwardEquation(Ga, Ga.T @ tp, n, np.zeros(6), np.zeros(3), tp)

    for step, tau2, status, met in (
        (2.0, [5.5, 5.5, -0.5], "partial", [True, True, False]),
        (1.0, [6.5, 6.5, 0.5], "relaxed", [True, True, True]),
    ):
        d = make_distribution("preload", ROBOT, rate_limit=step / 0.002)
        first = d.solve(eq([1.0, 1.0, -2.0]), 0.0)
        np.testing.assert_allclose(first.tau, [3.5, 3.5, 0.5], rtol=0, atol=1e-9)
        assert first.status == "optimal" and first.preloaded.all()
        res = d.solve(eq([2.0, 2.0, -4.0]), 0.002)
        np.testing.assert_allclose(res.tau, tau2, rtol=0, atol=1e-9)
        assert res.status == status and res.preloaded.tolist() == met
        assert res.residual < 1e-12


def test_preload_beyond_the_limits_is_relaxed():
    theta, dtheta, ddtheta = (
        x[0] for x in ROBOT.joint_trajectory([[0.22, 0.26]], [[0.3, -0.1]], [[2.0, 3.0]])
    )
    res = make_distribution("preload", ROBOT, margin=30.0)(theta, dtheta, ddtheta)
    assert res.status == "relaxed" and not res.preloaded.any()
    np.testing.assert_allclose(res.tau, S["pinv"](theta, dtheta, ddtheta).tau, rtol=0, atol=1e-12)


# ------------------------------------------------------------------ minmax
@PROPERTY
@given(motions())
def test_minmax_is_the_smallest_peak_on_the_line(m):
    Ga, b, _, _, tp, n = truth(*m)
    res = WIDE["minmax"](*m)
    peak = np.abs(res.tau).max()
    # f(s) = max_i |tp_i + s n_i| is convex piecewise linear: its minimum is at a crossing of two
    # of the six lines +/-(tp_i + s n_i), s = -(tp_i -/+ tp_j) / (n_i -/+ n_j) (i = j: tp_i + s n_i = 0)
    pairs = [(i, j, sg) for i in range(3) for j in range(i, 3) for sg in (1, -1) if i < j or sg == 1]
    cand = np.array(
        [-(tp[i] + sg * tp[j]) / (n[i] + sg * n[j]) for i, j, sg in pairs if n[i] + sg * n[j] != 0]
    )
    f = np.abs(tp[None] + cand[:, None] * n[None]).max(axis=1)
    np.testing.assert_allclose(peak, f.min(), rtol=1e-12, atol=0)
    s_star = n @ res.tau  # and a local (so global) minimum: f rises on both sides
    for h in (1e-6, -1e-6):
        assert np.abs(tp + (s_star + h) * n).max() >= peak - 1e-12
    assert peak <= np.abs(S["pinv"](*m).tau).max() + 1e-12
    # the paper's torque is not an exact feed-forward; its projection on the line is
    paper = S["paper"](*m).tau
    assert peak <= np.abs(tp + n * (n @ paper)).max() + 1e-12
    assert eq_error(Ga, b, res.tau) < 1e-12


def test_minmax_on_line_hand_case():
    """tp = (1, -3, 0), n = (1, 1, 1)/sqrt 3: max(|1+u|, |3-u|, |u|), u = s/sqrt 3, least at u = 1."""
    n = np.ones(3) / np.sqrt(3.0)
    s = minmax_on_line(np.array([1.0, -3.0, 0.0]), n, -np.inf, np.inf)
    np.testing.assert_allclose(s, np.sqrt(3.0), rtol=1e-14)
    assert minmax_on_line(np.array([1.0, -3.0, 0.0]), n, -1.0, 0.5) == 0.5  # clamped


def test_minmax_raw_paper_torque_can_have_the_lower_peak():
    """The paper's eq 32 drops the passive rows: here its peak is lower than the exact minimum
    peak (so minmax <= paper holds only against exact torques; ~1/3 of random motions)."""
    jt = ROBOT.joint_trajectory([[0.2, 0.25]], [[0.0, 0.5]], [[-10.0, 0.0]])
    m = (jt.theta[0], jt.dtheta[0], jt.ddtheta[0])
    free = make_distribution("minmax", ROBOT, friction=gpm.Friction.none())(*m)
    paper = make_distribution("paper", ROBOT, friction=gpm.Friction.none())(*m)
    assert np.abs(paper.tau).max() < np.abs(free.tau).max()


# ------------------------------------------------------------------ comparison statistics
@pytest.fixture(scope="module")
def line_truth():
    """line-0.5 on the control grid: the desired motion and truth() (tp, n) at every sample."""
    traj = gpm.preset("line-0.5")
    jt = traj.joints(ROBOT)
    rows = [truth(jt.theta[k], jt.dtheta[k], jt.ddtheta[k]) for k in range(len(traj.t))]
    return traj, np.array([r[4] for r in rows]), np.array([r[5] for r in rows])


def test_compare_distributions_statistics_against_closed_form(line_truth):
    traj, tp, n = line_truth
    c = compare_distributions(ROBOT, traj, ["pinv", "preload"], simulate=False)
    np.testing.assert_allclose(c.t, traj.t, rtol=0, atol=1e-12)
    pinv, pre = c.stats["pinv"], c.stats["preload"]
    np.testing.assert_allclose(c.torques["pinv"], tp, rtol=0, atol=1e-10)
    np.testing.assert_allclose(pinv.rms, np.sqrt(np.mean(tp**2, axis=0)), rtol=1e-10)
    np.testing.assert_allclose(pinv.peak, np.abs(tp).max(axis=0), rtol=1e-10)
    np.testing.assert_allclose(pinv.energy, np.sum(tp**2) * 0.002, rtol=1e-10)  # ZOH: sum tau^2 T
    assert pinv.internal_max < 1e-12 and pinv.violations == 0 and pinv.max_residual < 1e-12
    # preload: by hand, tau = tp + max(0, s_min) n (limits not reached on this line)
    s = np.array([max(0.0, preload_need(tp[k], n[k], 0.5)) for k in range(len(tp))])
    tau = c.torques["preload"]
    np.testing.assert_allclose(tau, tp + s[:, None] * n, rtol=0, atol=1e-9)
    internal = np.einsum("ij,ij->i", n, tau)
    np.testing.assert_allclose(pre.internal_rms, np.sqrt(np.mean(internal**2)), rtol=1e-9)
    np.testing.assert_allclose(pre.internal_max, np.abs(internal).max(), rtol=1e-9)
    np.testing.assert_allclose(pre.energy, np.sum(tau**2) * 0.002, rtol=1e-10)
    assert pre.violations == 0 and sum(pre.statuses.values()) == len(tp)
    assert pre.rmse != pre.rmse  # nan: not simulated
    assert "RMSE mm" in c.table() and "nan" not in c.table()


def test_compare_distributions_counts_limit_violations(line_truth):
    """Limit 0.8 N m: pinv reports the limit without enforcing it; a sample violates when some
    |tp_i| > 0.8 + 1e-9 (counted by hand); qp never exceeds it (infeasible samples fall back)."""
    traj, tp, _ = line_truth
    c = compare_distributions(ROBOT, traj, ["pinv", "qp"], limit=0.8, simulate=False)
    by_hand = int(np.count_nonzero(np.any(np.abs(tp) > 0.8 + 1e-9, axis=1)))
    assert 0 < by_hand < len(tp)
    assert c.stats["pinv"].violations == by_hand
    assert c.stats["qp"].violations == 0
    np.testing.assert_allclose(c.limit, 0.8, rtol=0)


# ------------------------------------------------------------------ records and bad input
def test_result_feasibility_check():
    """A hand-made line: G_a rows (1, 0), (0, 1), (1, 1), so n = (1, 1, -1) / sqrt 3; tau_p = (1, 0, 1)
    is orthogonal to n and b = G_a^T tau_p = (2, 1)."""
    Ga = np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    n = np.array([1.0, 1.0, -1.0]) / np.sqrt(3.0)
    tp = np.array([1.0, 0.0, 1.0])
    eq = FeedForwardEquation(Ga, Ga.T @ tp, n, np.zeros(6), np.zeros(3), tp)
    ok = DistributionResult(tp + 0.5 * n, Status.OPTIMAL, 0.0, -2 * np.ones(3), 2 * np.ones(3), eq)
    assert ok.feasible() and ok.check() is ok
    assert ok.residual < 1e-15 and ok.internal == pytest.approx(0.5, rel=1e-15)
    np.testing.assert_array_equal(ok.active, [0, 0, 0])
    out = ok._replace(tau=np.array([2.5, 0.0, 0.0]))  # beyond the upper bound of motor 1
    assert not out.feasible()
    np.testing.assert_array_equal(out.active, [1, 0, 0])
    with pytest.raises(gpm.InfeasibleError) as info:
        out.check()
    assert info.value.result is out
    off = ok._replace(tau=tp + np.array([1e-3, -1e-3, 0.0]))  # across the line (orthogonal to n)
    np.testing.assert_allclose(off.residual, np.sqrt(2.0) * 1e-3, rtol=1e-12)
    assert not off.feasible()


def test_bad_input_is_named():
    with pytest.raises(gpm.InputError, match=r"unknown distribution strategy 'lsq'; valid: paper, pinv"):
        make_distribution("lsq", ROBOT)
    with pytest.raises(gpm.InputError, match=r"limit=-1\.0 N m must be finite and > 0"):
        make_distribution("qp", ROBOT, limit=-1.0)
    with pytest.raises(gpm.InputError, match=r"strategy 'pinv' does not model a failed motor; use qp"):
        make_distribution("pinv", ROBOT, failure=MotorFailure(0, 0.0))
    with pytest.raises(gpm.InputError, match=r"failure motor=3 must be 0, 1 or 2"):
        MotorFailure(3, 0.0)
    with pytest.raises(gpm.InputError, match=r"weights=\(1\.0, -1\.0, 1\.0\) must be 3 positive values"):
        make_distribution("qp", ROBOT, weights=(1.0, -1.0, 1.0))
    with pytest.raises(gpm.InputError, match=r"margin=-1\.0 N m must be finite and >= 0"):
        make_distribution("preload", ROBOT, margin=-1.0)
    with pytest.raises(gpm.InputError, match=r"min_null=0\.0 must be in \(0, 1\)"):
        make_distribution("preload", ROBOT, min_null=0.0)
    with pytest.raises(gpm.InputError, match=r"rate_limit=0\.0 N m/s must be finite and > 0"):
        make_distribution("qp", ROBOT, rate_limit=0.0)
    with pytest.raises(
        gpm.InputError, match=r"singular_tol=1\.5 must be in \[0, 1\) \(a \|n_j\| threshold\)"
    ):
        make_distribution("qp", ROBOT, singular_tol=1.5)
    theta = cf.ik(P0, np.array([0.2165, 0.25]))
    with pytest.raises(gpm.InputError, match=r"dtheta contains NaN or inf \(first at index \(0,\)\)"):
        S["qp"](theta, np.full(6, np.nan), np.zeros(6))
    with pytest.raises(gpm.InputError, match=r"theta must have shape \(6,\), got \(3,\)"):
        S["qp"](theta[:3], np.zeros(6), np.zeros(6))
    stretched = cf.ik(P0, np.array([0.0, 0.25]) + np.array([P0.reach, 0.0]))  # chain 1 straight, loops closed
    with pytest.raises(
        gpm.SingularityError, match=r"chain 1 is at an inverse singularity .*\|sin\(tb1 - ta1\)\|=0 < tol"
    ):
        S["qp"](stretched, np.zeros(6), np.zeros(6))
    off = theta + np.array([0.0, 0.0, 0.0, 0.3, 0.0, 0.0])  # tb1 moved alone: O_1 moves by l de(tb1)
    move = P0.length * np.array([np.cos(off[3]) - np.cos(theta[3]), np.sin(off[3]) - np.sin(theta[3])])
    with pytest.raises(
        gpm.InputError, match=rf"does not close the loops: \|H\|={np.abs(move).max():.3g} m > 1e-05"
    ):
        S["qp"](off, np.zeros(6), np.zeros(6))


def test_friction_default_is_table2():
    assert S["qp"].feedforward.friction_model == TABLE2
    np.testing.assert_allclose(S["qp"].limit, LIMIT, rtol=1e-15)
