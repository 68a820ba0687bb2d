"""Controllers (controllers.pd) and the experiments (gpm.app.experiments) against independent truth.

Truth: eqs 29-33 written out here with the paper's numbers (Kp = 800000, Kd = 5000000, k =
1481.6, Table 2), the closed form of tests/closed_form.py (IK eqs 1-4, M and C eqs 12-13, G),
central differences for the desired acceleration, and the simulated plant itself for the
closed-loop properties (a perfect model must track, a wrong one must not).

Scales: one encoder count is 2 pi / 2**17 = 4.8e-5 rad; at Kp = 800000 a 1e-3 rad error is 800
counts, so hand-computed commands are compared to 1e-6 counts (rounding of the same formulas).
"""

from __future__ import annotations

import json
import math

import closed_form as cf
import numpy as np
import pytest

import gpm
from controllers import NOMINAL, PAPER_GAINS, PD, PERFECT, AugmentedPD, MotorFailure, QPDistribution
from gpm import Friction, PlantParams, preset
from gpm.app.experiments import PAPER_RMSE_MM, distribute, track, tracking_table
from gpm.app.reproduction import reproduce

P0 = gpm.GPM2002
ROBOT = gpm.Robot()
KP, KD, K = 800000.0, 5000000.0, 1481.6  # section 5.3 and Table 2
FV = np.array([1425.5, 2363.1, 1947.0])  # Table 2 [counts/(rad/s)]
D_PLUS, D_MINUS = np.array([625.4, 392.6, 417.8]), np.array([-923.6, -567.8, -651.6])
T = 0.002  # section 5: 2 ms


def desired(traj, k):
    """theta_d, dtheta_d, ddtheta_d (6,) at sample k from the closed form (eqs 1-4, G, differences)."""
    p, dp, ddp = traj.p[k], traj.dp[k], traj.ddp[k]
    theta = cf.ik(P0, p)
    G = cf.velocity_map(P0, theta)
    eps = 1e-5  # [s]
    dG = (cf.velocity_map(P0, cf.ik(P0, p + eps * dp)) - cf.velocity_map(P0, cf.ik(P0, p - eps * dp))) / (
        2 * eps
    )
    return theta, G @ dp, G @ ddp + dG @ dp


# ------------------------------------------------------------------ eqs 29-33 by hand
def test_pd_reproduces_eqs_29_30_on_hand_computed_numbers():
    """u = Kp e + Kd de, e = ta_hat - ta [rad], de = e_k - e_{k-1} [rad/2ms] (encoder differences)."""
    traj = preset("circle-0.2")
    pd = PD(traj, ROBOT)
    pd.reset()
    offsets = [np.array([1e-3, -2e-3, 5e-4]), np.array([1.5e-3, -1e-3, 0.0]), np.array([0.0, 2e-4, -3e-4])]
    ta = [cf.ik(P0, traj.p[k])[:3] - offsets[k] for k in range(3)]  # measured = desired - offset
    u0, u1, u2 = (pd(k * T, ta[k]) for k in range(3))
    # first sample after reset: no previous reading, de = 0
    np.testing.assert_allclose(u0, KP * offsets[0], rtol=0, atol=1e-6)
    np.testing.assert_allclose(u0, [800.0, -1600.0, 400.0], rtol=0, atol=1e-6)  # by hand
    # then de_k = e_k - e_{k-1}: (1.5e-3 - 1e-3) Kd = 2500 counts on motor 1, etc.
    np.testing.assert_allclose(u1, KP * offsets[1] + KD * (offsets[1] - offsets[0]), rtol=0, atol=1e-6)
    np.testing.assert_allclose(u1, [1200.0 + 2500.0, -800.0 + 5000.0, 0.0 - 2500.0], rtol=0, atol=1e-6)
    np.testing.assert_allclose(u2, KP * offsets[2] + KD * (offsets[2] - offsets[1]), rtol=0, atol=1e-6)


def test_pd_velocity_derivative_on_hand_computed_numbers():
    """derivative="velocity": de_k = dta_hat_k T - (ta_k - ta_{k-1}) T / (t_k - t_{k-1}) [rad/2ms],
    the desired rate [rad/s] times T = 0.002 s; de = 0 at the first sample after reset."""
    traj = preset("circle-0.2")
    pd = PD(traj, ROBOT, derivative="velocity")
    pd.reset()
    k0 = 500  # 1 s into the circle, at full speed
    off = [np.array([1e-3, -2e-3, 5e-4]), np.array([1.5e-3, -1e-3, 0.0]), np.array([0.0, 2e-4, -3e-4])]
    th = [desired(traj, k0 + k) for k in (0, 1, 3)]
    ta = [th[i][0][:3] - off[i] for i in range(3)]  # measured = desired - offset
    u0 = pd(k0 * T, ta[0])
    np.testing.assert_allclose(u0, KP * off[0], rtol=0, atol=1e-6)
    u1 = pd((k0 + 1) * T, ta[1])
    de1 = th[1][1][:3] * T - (ta[1] - ta[0])  # [rad/s] x [s] - [rad]
    np.testing.assert_allclose(u1, KP * off[1] + KD * de1, rtol=0, atol=1e-3)
    # sample k0 + 2 skipped: t - t_prev = 2T, the measured difference is halved
    u3 = pd((k0 + 3) * T, ta[2])
    de3 = th[2][1][:3] * T - (ta[2] - ta[1]) / 2
    np.testing.assert_allclose(u3, KP * off[2] + KD * de3, rtol=0, atol=1e-3)
    # by hand on motor 1: the desired rate is in rad/s, the encoder difference in rad per 2 ms
    rate = th[1][1][0]  # [rad/s]
    assert abs(KD * rate * T) > 1000.0  # a wrong unit (rad/s) would be off by 500x
    step = th[1][0][0] - th[0][0][0]  # desired angle step over T [rad]; measured: step - 5e-4
    np.testing.assert_allclose(u1[0], KP * 1.5e-3 + KD * (rate * 0.002 - (step - 5e-4)), rtol=0, atol=1e-3)
    # the velocity form differs from the difference form by Kd (dta_hat T - desired step)
    diff = PD(traj, ROBOT)
    diff.reset()
    diff(k0 * T, ta[0])
    np.testing.assert_allclose(
        u1 - diff((k0 + 1) * T, ta[1]),
        KD * (th[1][1][:3] * T - (th[1][0][:3] - th[0][0][:3])),
        rtol=0,
        atol=1e-3,
    )


def test_zero_tracking_error_gives_zero_pd_command():
    """On the desired samples (closed-form IK, equal to the model's within rounding): u = 0."""
    traj = preset("line-0.5")
    pd = PD(traj, ROBOT)
    pd.reset()
    for k in range(60):
        # 1e-6 counts ~ Kp * 1e-12 rad: rounding of two IK implementations only
        np.testing.assert_allclose(pd(k * T, cf.ik(P0, traj.p[k])[:3]), 0.0, rtol=0, atol=1e-6)


def test_augmented_pd_reproduces_eqs_31_33_on_hand_computed_numbers():
    """u = Kp e + Kd de + k D_i + f_i: D_i = active rows of M dd + C d (eq 32), f_i eq 33 with Table 2."""
    traj = preset("circle-0.5")
    apd = AugmentedPD(traj, ROBOT)  # Table 2 friction, the paper's gains, eq 32
    apd.reset()
    k0, k1 = 300, 301
    th0, _, _ = desired(traj, k0)
    th1, dth1, ddth1 = desired(traj, k1)
    e0, e1 = np.array([2e-4, 0.0, -1e-4]), np.array([1e-4, 3e-4, -1e-4])
    apd(k0 * T, th0[:3] - e0)
    u = apd(k1 * T, th1[:3] - e1)
    D = (cf.mass_matrix(P0, th1) @ ddth1 + cf.coriolis(P0, th1, dth1) @ dth1)[:3]  # eq 32 [N m]
    v = dth1[:3]  # [rad/s]
    f = (D_PLUS + D_MINUS) / 2 + np.sign(v) * (D_PLUS - D_MINUS) / 2 + FV * v  # eq 33 [counts]
    expected = KP * e1 + KD * (e1 - e0) + K * D + f
    # 1e-3 counts: the central difference of ddtheta_d (O(eps^2)) and rounding
    np.testing.assert_allclose(u, expected, rtol=0, atol=1e-3)
    assert np.all(np.abs(v) > 0.05)  # the sign() of eq 33 is decided, Coulomb is in the numbers


def test_augmented_pd_on_the_reference_gives_the_feedforward_only():
    """On the desired samples the PD part is zero and u = k pinv(G_a^T) b, b = G^T D + G_a^T f_a
    (closed form: G, M, C eqs 12-13, f_a eq 33 with Table 2)."""
    traj = preset("circle-0.2")
    apd = AugmentedPD(traj, ROBOT, distribution="pinv")
    apd.reset()
    for k in (0, 1, 2, 500):
        th, dth, ddth = desired(traj, k)
        u = apd(k * T, th[:3])
        G = cf.velocity_map(P0, th)
        D = cf.mass_matrix(P0, th) @ ddth + cf.coriolis(P0, th, dth) @ dth
        v = dth[:3]
        fa = ((D_PLUS + D_MINUS) / 2 + np.sign(v) * (D_PLUS - D_MINUS) / 2 + FV * v) / K  # [N m]
        b = G.T @ D + G[:3].T @ fa
        tau = np.linalg.pinv(G[:3].T) @ b
        # 1e-3 counts: the central difference of ddtheta_d (O(eps^2)) and rounding
        np.testing.assert_allclose(u, K * tau, rtol=0, atol=1e-3)


# ------------------------------------------------------------------ closed loop on the simulated plant
def perfect_run(name, distribution, gains_factor, lead=T / 2):
    """Same Robot in plant and controller, no friction anywhere, exact encoders, RK4 plant."""
    traj = preset(name)
    plant = PlantParams(friction=Friction.none(), encoder_counts=None, integrator="rk4")
    ctl = AugmentedPD(
        traj, ROBOT, plant.board, Friction.none(), PAPER_GAINS.scaled(gains_factor), distribution, lead=lead
    )
    theta0 = ROBOT.inverse_kinematics(traj.p[0])
    res = gpm.simulate(
        ROBOT, ctl, traj.duration, theta0=theta0, dtheta0=ROBOT.velocity_map(theta0) @ traj.dp[0], plant=plant
    )
    return res, traj


def test_exact_feedforward_tracks_with_tiny_gains():
    """Circle at 0.5 m/s, gains 1e-3 of the paper's: the exact FF (qp) tracks within ~10 um RMSE
    (measured 3.0 um, peak 5.7 um; the ZOH lead T/2 compensates the hold's delay), while eq 32
    with the same tiny gains loses the path by tens of mm (measured 56 mm)."""
    exact, traj = perfect_run("circle-0.5", "qp", 1e-3)
    assert exact.rmse(traj) < 1e-5  # [m]
    assert np.abs(exact.tracking_error(traj)).max() < 2.5e-5
    approx, _ = perfect_run("circle-0.5", None, 1e-3)
    assert approx.rmse(traj) > 1e-2  # eq 32 is not an exact feed-forward of the closed chain


def test_failed_motor_gives_no_torque_and_the_others_track():
    traj = preset("line-0.2")
    run = track(traj, "apd-qp", nominal=PERFECT, failure=MotorFailure(0, 0.5))
    res = run.result
    after = res.t >= 0.5
    np.testing.assert_array_equal(res.command[after, 0], 0.0)
    assert np.all(np.abs(res.command[~after, 0]) > 0)
    assert run.rmse_m < 2e-4 and run.statuses == {"optimal": len(res.t)}
    # chains 2 and 3 stay clear of their direct singularity: |sin(tb3 - tb2)| of the plant itself
    sine = np.abs(np.sin(res.theta[after, 5] - res.theta[after, 4])).min()
    assert sine > 0.3
    np.testing.assert_allclose(run.min_distal_sine, sine, rtol=0, atol=1e-3)  # the reference's
    with pytest.raises(gpm.InputError, match="failed motor"):
        track(traj, "apd", failure=MotorFailure(0, 0.5))


def test_unknown_names_are_refused():
    with pytest.raises(gpm.InputError, match="apd-qp"):
        track("line-0.2", "lqr")
    with pytest.raises(gpm.InputError, match=r"circle-0\.2"):
        track("square-0.2", "pd")


# ------------------------------------------------------------------ experiments: nominal model, records
def test_nominal_model_is_the_documented_perturbation():
    robot = NOMINAL.robot(ROBOT)
    for true, nom in zip(P0.links_a + P0.links_b, robot.params.links_a + robot.params.links_b, strict=True):
        assert nom.mass == pytest.approx(1.05 * true.mass, rel=1e-12)
        assert nom.inertia == pytest.approx(1.05 * true.inertia, rel=1e-12)
        assert nom.com == pytest.approx(true.com, rel=1e-12)
    f = NOMINAL.friction_of(gpm.TABLE2)
    np.testing.assert_allclose(f.fv, 0.9 * FV, rtol=1e-12)
    np.testing.assert_allclose(np.add(f.d, f.fs), 0.9 * D_PLUS, rtol=1e-12)
    assert PERFECT.robot(ROBOT) is ROBOT


def test_paper_values_are_tables_3_and_4():
    assert PAPER_RMSE_MM[("line", 0.2)] == {"pd": 0.7140, "apd": 0.1111}
    assert PAPER_RMSE_MM[("line", 0.5)] == {"pd": 1.1011, "apd": 0.2560}
    assert PAPER_RMSE_MM[("circle", 0.2)] == {"pd": 0.7210, "apd": 0.1029}
    assert PAPER_RMSE_MM[("circle", 0.5)] == {"pd": 1.2189, "apd": 0.4525}


@pytest.fixture(scope="module")
def reproduction(tmp_path_factory):
    return reproduce(out=tmp_path_factory.mktemp("figures"))


def test_reproduce_holds_the_issue_keys_and_the_paper_conclusion(reproduction):
    d = json.loads(json.dumps(reproduction.as_dict()))
    tracking = d["tracking"]
    assert len(tracking) == 12
    got = {(r["trajectory"], r["speed"], r["controller"]) for r in tracking}
    assert got == {(s, v, c) for s in ("line", "circle") for v in (0.2, 0.5) for c in ("pd", "apd", "apd-qp")}
    rmse = {(r["trajectory"], r["speed"], r["controller"]): r["rmse_mm"] for r in tracking}
    assert all(isinstance(v, float) for v in rmse.values())
    strategies = [r["strategy"] for r in d["distribution"]]
    assert strategies == ["paper", "pinv", "qp", "preload", "minmax"]
    for r in d["distribution"]:
        assert len(r["rms_torque_nm"]) == 3 and len(r["peak_torque_nm"]) == 3
        assert isinstance(r["max_residual_nm"], float)
    # the paper's conclusion, row by row: apd well below pd (measured ratios 0.10-0.15), apd-qp
    # at most apd; both simulated PD and APD within a factor 3 of the real robot's (Tables 3-4)
    for (shape, speed), paper in PAPER_RMSE_MM.items():
        pd, apd, qp = (rmse[shape, speed, c] for c in ("pd", "apd", "apd-qp"))
        assert apd < 0.3 * pd and qp <= apd, (shape, speed)
        assert paper["pd"] / 3 < pd < 3 * paper["pd"] and paper["apd"] / 3 < apd < 3 * paper["apd"]
    assert d["conclusions"] == {"apd_beats_pd": True, "apd_qp_beats_apd": True}


def test_reproduce_writes_the_figures_and_tables(reproduction):
    assert len(reproduction.figures) == 9
    for path in reproduction.figures:
        with open(path, "rb") as fh:
            assert fh.read(8) == b"\x89PNG\r\n\x1a\n"
    text = tracking_table(reproduction.runs)
    assert "0.7140" in text and "Table 4" in text
    assert "qp" in reproduction.table()


def test_distribute_record():
    c = distribute("line-0.5", ("paper", "pinv", "qp"))
    d = json.loads(json.dumps(c.as_dict()))
    assert d["trajectory"] == "line-0.5" and len(d["strategies"]) == 3
    qp, pinv, paper = (
        next(s for s in d["strategies"] if s["strategy"] == n) for n in ("qp", "pinv", "paper")
    )
    np.testing.assert_allclose(qp["rms_torque_nm"], pinv["rms_torque_nm"], rtol=1e-8)  # no limit active
    assert qp["max_residual_nm"] < 1e-8 < paper["max_residual_nm"]
    assert qp["rmse_mm"] is None
    assert math.isclose(d["limit_nm"][0], 32767 / K, rel_tol=1e-12)


class Recording(QPDistribution):
    """A QP strategy that keeps every sample it solves (a user's subclass of a strategy)."""

    def solve(self, eq, t):
        res = super().solve(eq, t)
        self.log.append((t, eq, res))
        return res

    def reset(self):
        super().reset()
        self.log = []


@pytest.mark.parametrize(
    "options", [{}, {"failure": MotorFailure(2, 0.2)}, {"limit": 1.2}], ids=["default", "failure", "limit"]
)
def test_tabulated_feedforward_in_closed_loop_is_the_closed_form(robot, options):
    """In closed loop the strategy receives, at every control instant t_k, equation FF of the
    desired sample k built from the closed form (IK eqs 1-4, M, C eqs 12-13, G, eq 33 with
    Table 2; tests/closed_form.py), and the exact line optimum: tau_p + clamp(0, [s_lo, s_hi]) n
    within the limits (a failed motor pinned at 0), by hand."""
    traj = preset("line-0.5")
    qp = Recording(robot, **options)
    ctl = AugmentedPD(traj, robot, distribution=qp)
    res = gpm.simulate(robot, ctl, 0.4, p0=traj.p[0])
    assert len(qp.log) == len(res.t)
    lim = options.get("limit", 32767 / K)
    for t, eq, r in qp.log[::7]:
        k = round(t / T)
        th, dth, ddth = desired(traj, k)
        G = cf.velocity_map(P0, th)
        D = cf.mass_matrix(P0, th) @ ddth + cf.coriolis(P0, th, dth) @ dth
        v = dth[:3]
        fa = ((D_PLUS + D_MINUS) / 2 + np.sign(v) * (D_PLUS - D_MINUS) / 2 + FV * v) / K
        b = G.T @ D + G[:3].T @ fa
        tp = np.linalg.pinv(G[:3].T) @ b
        # 1e-6 N: the central difference of ddtheta_d (O(eps^2)) in the closed-form reference
        np.testing.assert_allclose(eq.b, b, rtol=0, atol=1e-6)
        np.testing.assert_allclose(eq.tau_p, tp, rtol=0, atol=1e-6)
        lo, hi = np.full(3, -lim), np.full(3, lim)
        failed = options.get("failure")
        if failed is not None and t >= failed.time:
            lo[failed.motor] = hi[failed.motor] = 0.0
        n = eq.n
        with np.errstate(divide="ignore"):
            a, c = (lo - tp) / n, (hi - tp) / n
        s_lo, s_hi = np.max(np.minimum(a, c)), np.min(np.maximum(a, c))
        if s_lo <= s_hi + 1e-9:
            assert r.status == "optimal"
            np.testing.assert_allclose(r.tau, tp + np.clip(0.0, s_lo, s_hi) * n, rtol=0, atol=1e-6)
        else:
            assert r.status == "infeasible"
        assert np.all(np.abs(r.tau) <= lim + 1e-12)
    assert sum(ctl.statuses.values()) == len(res.t)


def test_controllers_refuse_a_reference_at_the_workspace_boundary(robot):
    """d1 = 0.4875 m < 2 l: reachable, but |sin(tb1 - ta1)| = sin(2 arccos(d1 / 2l)) = 0.09 < 0.1:
    a controller is not built on it (as gpm.Trajectory.joints refuses it)."""
    edge = gpm.line(start=(0.40, 0.25), end=(0.4875, 0.25), vmax=0.1, amax=1.0)
    for make in (lambda: PD(edge, robot), lambda: AugmentedPD(edge, robot, distribution="qp")):
        with pytest.raises(gpm.WorkspaceError, match=r"chain 1 is nearly stretched"):
            make()
