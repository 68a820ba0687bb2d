"""Every strategy against an independent convex solver, where bounds bind, motors fail and rate
limits act, one sample at a time and warm-started along the four presets.

Truth: cvxpy + Clarabel on the original three-variable problems built from the equation's G_a
and b (not from the line form the strategies use): the QP min tau^T W tau s.t. G_a^T tau = b,
lower <= tau <= upper; the LP min t s.t. |tau_i| <= t; the fallback min |tau - x|^2 over tau in
the box and x with G_a^T x = b (the distance of the box from the solution line, the reported
residual [N m]); and, along the presets, the exact line optimum written out in numpy.

Uniqueness where 1e-9 N m is required: the QP is strictly convex (W positive definite); the
min-max optimum is unique when every |n_i| >= 0.05 (the slopes of max_i |tau_i| on both sides
of its minimum are at least that); the fallback's minimizer is unique when the box misses the
line and every |n_i| > 0 (d(s)^2 is then strictly convex at its minimum).
"""

from __future__ import annotations

import cvxpy as cp
import numpy as np
import pytest

import gpm
from controllers import MotorFailure, Status, make_distribution

ROBOT = gpm.Robot()
TOL = 1e-9  # agreement with Clarabel [N m]


def clarabel(prob: cp.Problem) -> str:
    """Solve with Clarabel at tight tolerances; the status."""
    prob.solve(solver=cp.CLARABEL, tol_gap_abs=1e-13, tol_gap_rel=1e-13, tol_feas=1e-13, max_iter=200)
    return prob.status


def cvx_qp(Ga, b, lo, hi, W=None):
    """The QP's solution, or None when the box leaves no solution of G_a^T tau = b."""
    tau = cp.Variable(3)
    W = np.eye(3) if W is None else W
    prob = cp.Problem(cp.Minimize(cp.quad_form(tau, W)), [Ga.T @ tau == b, tau >= lo, tau <= hi])
    return tau.value if clarabel(prob) == cp.OPTIMAL else None


def cvx_minmax(Ga, b, lo, hi):
    tau, t = cp.Variable(3), cp.Variable()
    prob = cp.Problem(cp.Minimize(t), [Ga.T @ tau == b, tau >= lo, tau <= hi, cp.abs(tau) <= t])
    return tau.value if clarabel(prob) == cp.OPTIMAL else None


def cvx_nearest(Ga, b, lo, hi):
    """(tau, distance [N m]): the torque of the box nearest to the solution line."""
    tau, x = cp.Variable(3), cp.Variable(3)
    prob = cp.Problem(cp.Minimize(cp.sum_squares(tau - x)), [Ga.T @ x == b, tau >= lo, tau <= hi])
    assert clarabel(prob) == cp.OPTIMAL
    return tau.value, float(np.sqrt(max(prob.value, 0.0)))


def random_state(rng):
    """A desired (theta, dtheta, ddtheta) (6,) each: a point of the regular workspace (every
    |sin(tb_i - ta_i)| >= 0.3), |dp| up to 0.5 m/s, |ddp| up to 10 m/s^2 (section 5.3)."""
    while True:
        p = np.array([0.2165, 0.25]) + rng.uniform(-0.12, 0.12, 2)
        try:
            th = ROBOT.inverse_kinematics(p)
        except gpm.WorkspaceError:
            continue
        if np.abs(np.sin(th[3:] - th[:3])).min() >= 0.3:
            jt = ROBOT.joint_trajectory(p[None], rng.uniform(-0.35, 0.35, (1, 2)), rng.uniform(-7, 7, (1, 2)))
            return jt.theta[0], jt.dtheta[0], jt.ddtheta[0]


def bounds(res):
    return np.asarray(res.lower), np.asarray(res.upper)


@pytest.mark.parametrize("seed", range(4))
def test_qp_and_minmax_equal_clarabel_where_limits_bind_and_motors_fail(seed):
    """Random states, limits from 0.3 to 1.5 times the minimum-norm peak (binding or infeasible),
    a failed motor in a third of the cases, diagonal weights in another third; the exact QP and
    proxsuite's equal Clarabel's QP to 1e-9 N m, min-max Clarabel's LP, with the status the
    convex solver's feasibility implies; infeasible samples get the nearest torque of the box."""
    rng = np.random.default_rng(seed)
    counts = {"optimal": 0, "infeasible": 0}
    for case in range(25):
        m = random_state(rng)
        eq = ROBOT_FF(*m)
        peak = float(np.abs(eq.tau_p).max())
        limit = rng.uniform(0.3, 1.5, 3) * peak
        kind = case % 3
        failure = MotorFailure(int(rng.integers(3)), 0.0) if kind == 1 else None
        weights = rng.uniform(0.2, 5.0, 3) if kind == 2 else None
        if failure is not None and abs(eq.n[failure.motor]) < 1e-2:
            continue  # the "singular" status: its own test
        W = None if weights is None else np.diag(weights)
        exact = make_distribution("qp", ROBOT, limit=limit, failure=failure, weights=weights)(*m, t=1.0)
        prox = make_distribution(
            "qp", ROBOT, limit=limit, failure=failure, weights=weights, solver="proxsuite"
        )
        prox = prox(*m, t=1.0)
        lo, hi = bounds(exact)
        truth = cvx_qp(eq.Ga, eq.b, lo, hi, W)
        if truth is None:
            near, dist = cvx_nearest(eq.Ga, eq.b, lo, hi)
            for res in (exact, prox):
                assert res.status == "infeasible"
                np.testing.assert_allclose(res.residual, dist, rtol=0, atol=TOL)
                if np.abs(eq.n).min() > 1e-3:  # the minimizer is unique
                    np.testing.assert_allclose(res.tau, near, rtol=0, atol=1e-8)
            counts["infeasible"] += 1
            continue
        counts["optimal"] += 1
        for res in (exact, prox):
            assert res.status == "optimal"
            np.testing.assert_allclose(res.tau, truth, rtol=0, atol=TOL)
            assert res.residual < 1e-12 and np.all(res.tau >= lo) and np.all(res.tau <= hi)
        if weights is None and np.abs(eq.n).min() >= 0.05:
            mm = make_distribution("minmax", ROBOT, limit=limit, failure=failure)(*m, t=1.0)
            np.testing.assert_allclose(mm.tau, cvx_minmax(eq.Ga, eq.b, lo, hi), rtol=0, atol=TOL)
    assert counts["optimal"] > 3 and counts["infeasible"] > 3


def ROBOT_FF(theta, dtheta, ddtheta):
    """Equation FF of the default nominal model (Table 2 friction), one sample."""
    return make_distribution("pinv", ROBOT).feedforward(theta, dtheta, ddtheta)


def line_optimum(tp, n, lo, hi):
    """The exact QP (W = I) on the line, by hand in numpy: s = clamp(0, [s_lo, s_hi]), or None."""
    if np.any(lo > hi):  # a rate box that a pinned motor empties
        return None
    with np.errstate(divide="ignore", invalid="ignore"):
        a, c = (lo - tp) / n, (hi - tp) / n
    s_lo, s_hi = np.max(np.minimum(a, c)), np.min(np.maximum(a, c))
    if s_lo > s_hi + 1e-12 * (1 + abs(s_lo)):
        return None
    return tp + min(max(0.0, s_lo), s_hi) * n


@pytest.mark.parametrize("name", sorted(gpm.PRESETS))
@pytest.mark.parametrize("solver", ["exact", "proxsuite"])
def test_warm_started_sequences_along_the_presets(name, solver):
    """The QP with a limit at 70 % of the path's minimum-norm peak, a rate limit that binds, and
    motor 3 failing at mid-path, sample after sample as a controller calls it: every sample equals
    the exact line optimum within the rate box (or the hard box when the rate box misses the
    line: "relaxed"), written out here, to 1e-9 N m, and every 25th Clarabel's QP; the status is
    the one these boxes imply. (The warm start is proxsuite's own; a stale one must not show.)"""
    traj = gpm.preset(name)
    jt = traj.joints(ROBOT)
    eqs = make_distribution("pinv", ROBOT).feedforward.equations(jt.theta, jt.dtheta, jt.ddtheta)
    peak = max(float(np.abs(e.tau_p).max()) for e in eqs)
    limit, rate, fail = 0.7 * peak, 60.0, MotorFailure(2, 0.5 * traj.duration)
    d = make_distribution("qp", ROBOT, limit=limit, rate_limit=rate, failure=fail, solver=solver)
    d.reset()
    prev, seen = None, set()
    for k, eq in enumerate(eqs):
        t = float(traj.t[k])
        res = d.solve(eq, t)
        lo, hi = np.full(3, -limit), np.full(3, limit)
        if t >= fail.time:
            lo[2] = hi[2] = 0.0
        if t >= fail.time and abs(eq.n[2]) < 1e-2:
            assert res.status == "singular"
        else:
            tp, n = eq.tau_p, eq.n
            rated = (
                None
                if prev is None
                else (np.maximum(lo, prev - rate * 0.002), np.minimum(hi, prev + rate * 0.002))
            )
            best = None if rated is None else line_optimum(tp, n, *rated)
            if best is not None:
                expected = "optimal"
            else:
                best = line_optimum(tp, n, lo, hi)
                expected = "infeasible" if best is None else ("optimal" if rated is None else "relaxed")
            assert res.status == expected, (name, k)
            if best is not None:
                np.testing.assert_allclose(res.tau, best, rtol=0, atol=TOL, err_msg=f"{name} {k}")
                if k % 25 == 0:
                    box = rated if expected == "optimal" and rated is not None else (lo, hi)
                    np.testing.assert_allclose(res.tau, cvx_qp(eq.Ga, eq.b, *box), rtol=0, atol=TOL)
        seen.add(res.status.value)
        prev = res.tau
    assert "optimal" in seen and len(seen) >= 2, seen


def test_rate_limit_needs_the_sample_time():
    m = random_state(np.random.default_rng(7))
    d = make_distribution("qp", ROBOT, rate_limit=10.0)
    with pytest.raises(gpm.InputError, match=r"rate limit needs the sample time t"):
        d(*m)
    d(*m, t=0.0)
    with pytest.raises(gpm.InputError, match=r"increasing sample times: t=0\.0 s after t=0\.0 s"):
        d(*m, t=0.0)
    d.reset()
    assert d(*m, t=0.0).status == "optimal"


# ------------------------------------------------------------------ issue 10's reproductions
def test_an_interior_optimum_stays_interior():
    """circle-0.2 sample 1054 with limits just above |tau_p|: the optimum is tau_p, strictly inside
    the box (the former polish moved it onto motor 3's bound, 5.8e-4 N m away)."""
    jt = gpm.preset("circle-0.2").joints(ROBOT)
    k, lim = 1054, [4.727041159086193, 4.727041159086193, 1.1323842177545114]
    m = (jt.theta[k], jt.dtheta[k], jt.ddtheta[k])
    exact = np.array([-1.2423470530, 0.8791793934, 1.1323841278])  # the issue's, to 1e-10 N m
    for solver in ("exact", "proxsuite"):
        res = make_distribution("qp", ROBOT, limit=lim, solver=solver)(*m)
        assert res.status == "optimal" and not res.active.any()
        np.testing.assert_allclose(res.tau, exact, rtol=0, atol=1e-9)
        assert res.tau[2] < lim[2]


@pytest.mark.parametrize(
    ("name", "options", "samples"),
    [
        ("circle-0.5", {"limit": 3.296649004135895, "rate_limit": 150.0}, (676, 1116, 1401)),
        (
            "circle-0.2",
            {"limit": 1.5566773727713137, "rate_limit": 100.0, "failure": MotorFailure(2, 3.4)},
            (806, 1494, 3370),
        ),
    ],
)
def test_warm_started_proxsuite_converges_where_the_problem_is_solvable(name, options, samples):
    """The issue's warm-started runs where proxsuite said "not_converged" on exactly solvable
    samples: no sample of the whole run says so now, and those samples equal the exact QP."""
    traj = gpm.preset(name)
    jt = traj.joints(ROBOT)
    prox = make_distribution("qp", ROBOT, solver="proxsuite", **options)
    exact = make_distribution("qp", ROBOT, **options)
    for k in range(max(samples) + 1):
        m = (jt.theta[k], jt.dtheta[k], jt.ddtheta[k])
        a, b = prox(*m, t=traj.t[k]), exact(*m, t=traj.t[k])
        assert a.status != "not_converged", k
        assert a.status == b.status, k
        if k in samples:
            np.testing.assert_allclose(a.tau, b.tau, rtol=0, atol=TOL)


def test_two_motor_fallback_is_exact_where_it_fits():
    """circle-0.5 sample 1295, motor 3 failed, limit 383.9 N m: |n_3| < 1e-2 ("singular"), yet
    the two-motor torque fits the limits, so it is applied exactly (it missed by 0.017 N m)."""
    traj = gpm.preset("circle-0.5")
    jt = traj.joints(ROBOT)
    k = 1295
    d = make_distribution("qp", ROBOT, limit=383.9, failure=MotorFailure(2, 0.0))
    res = d(jt.theta[k], jt.dtheta[k], jt.ddtheta[k], t=traj.t[k])
    eq = d.feedforward(jt.theta[k], jt.dtheta[k], jt.ddtheta[k])
    two = np.zeros(3)
    two[:2] = np.linalg.solve(eq.Ga[:2].T, eq.b)  # the two remaining motors' own 2x2 system
    assert res.status == "singular" and abs(eq.n[2]) < 1e-2
    np.testing.assert_allclose(res.tau, two, rtol=1e-12, atol=1e-9)


def test_statuses_say_what_was_met():
    """Which statuses meet FF within the hard bounds by construction; pinv, which ignores the
    limits, says when its torque exceeds them."""
    assert {s.value for s in Status if s.feasible} == {"optimal", "partial", "relaxed", "not_converged"}
    m = random_state(np.random.default_rng(3))
    peak = float(np.abs(ROBOT_FF(*m).tau_p).max())
    wide, tight = (make_distribution("pinv", ROBOT, limit=x)(*m) for x in (2 * peak, 0.5 * peak))
    assert wide.status == "optimal" and wide.feasible()
    assert tight.status == "limits_exceeded" and not tight.feasible()
    np.testing.assert_array_equal(tight.tau, wide.tau)


def test_weights_scale_does_not_change_the_optimum():
    """min tau^T (c W) tau has the optimum of W for any c > 0; W = c I gives tau_p exactly."""
    m = random_state(np.random.default_rng(4))
    eq = ROBOT_FF(*m)
    limit = 0.6 * float(np.abs(eq.tau_p).max())
    base = make_distribution("qp", ROBOT, limit=limit, weights=[1.0, 2.0, 3.0])(*m)
    for c in (1e-300, 1e-6, 1e12):
        res = make_distribution("qp", ROBOT, limit=limit, weights=[c, 2 * c, 3 * c])(*m)
        np.testing.assert_allclose(res.tau, base.tau, rtol=0, atol=1e-12)
    tiny = make_distribution("qp", ROBOT, weights=[1e-320] * 3)(*m)
    np.testing.assert_allclose(tiny.tau, eq.tau_p, rtol=0, atol=1e-12)


def test_preload_margin_is_met_to_rounding_only():
    """A motor whose torque is 1e-6 N m short of its margin is not preloaded (the tolerance is
    rounding's, 1e-9 N m), one exactly at it is."""
    from controllers import FeedForwardEquation

    Ga = np.array([[1.0, 0.0], [-1.0, 1.0], [0.0, -1.0]])
    n = np.ones(3) / np.sqrt(3.0)
    tp = np.array([1.0, 1.0, -2.0])
    eq = FeedForwardEquation(Ga, Ga.T @ tp, n, np.zeros(6), np.zeros(3), tp)
    d = make_distribution("preload", ROBOT, margin=0.5)
    tau = eq.tau_p + 2.5 * np.sqrt(3.0) * n  # motor 3 exactly at 0.5 N m
    np.testing.assert_array_equal(d.preloaded(eq, tau, None), [True, True, True])
    np.testing.assert_array_equal(d.preloaded(eq, tau - np.array([0, 0, 1e-6]), None), [True, True, False])
