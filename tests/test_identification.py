"""Identification (SPEC.md section 4, eqs 21-28) on simulated runs, against the plant's truth.

Truth: the simulator's plant, Table 2 (k, fv, d + fs, d - fs, :data:`gpm.TABLE2`) and Table 1 (the
robot's links); the base parameters are checked against the closed form of eqs 9 and 14
(``tests/closed_form.py``), and the identification equations against the closed-form M, C and G.

The controller of these runs is written here (identification never imports ``controllers``): a PD
on the active angles plus the exact feed-forward of the reference, shared among the motors with the
least norm, u = k (G_a^+T G^T D + Kp e + Kd de) + f (eq 24 with gpm's model and Table 2).
"""

from __future__ import annotations

import json

import closed_form as cf
import numpy as np
import pytest
from conftest import PROPERTY, reachable_points
from hypothesis import given
from hypothesis import strategies as st

import gpm
from gpm import TABLE2, Board
from gpm.units import K_TABLE2
from identification import inertial
from identification.excitation import excitation_trajectory
from identification.full_method import full_equations, identify_full
from identification.measured_log import identify_log
from identification.paper_method import identify_paper, paper_equations
from identification.projection import projectors
from identification.runlog import RunLog
from identification.samples import from_log, from_simulation
from identification.simulated_run import IdentificationReport, identify

P0 = gpm.GPM2002
TRUTH = {
    "k": K_TABLE2,
    "fv": np.array([1425.5, 2363.1, 1947.0]),  # Table 2
    "fs": (np.array([625.4, 392.6, 417.8]) - np.array([-923.6, -567.8, -651.6])) / 2,
    "d": (np.array([625.4, 392.6, 417.8]) + np.array([-923.6, -567.8, -651.6])) / 2,
}
P_TRUE = np.array([K_TABLE2, 1425.5, 2363.1, 1947.0, 625.4, -923.6, 392.6, -567.8, 417.8, -651.6])  # eq 26


class FeedForwardPD:
    """PD (SI gains: the paper's Kp, Kd of section 5 through gpm.units) plus least-norm feed-forward."""

    def __init__(self, trajectory: gpm.Trajectory, robot: gpm.Robot, board: Board | None = None) -> None:
        board = Board() if board is None else board
        jt = trajectory.joints(robot)
        self.reference = jt.theta[:, :3]
        self.period, self.k = board.period, board.k
        self.kp, self.kd = board.gains_to_si(800000.0, 5000000.0)
        ff = np.empty((len(trajectory.t), 3))
        for n in range(len(trajectory.t)):
            D = robot.inverse_dynamics(jt.theta[n], jt.dtheta[n], jt.ddtheta[n])
            G = robot.velocity_map(jt.theta[n])
            ff[n] = G[:3] @ np.linalg.solve(G[:3].T @ G[:3], G.T @ D)
        self.ff = board.k * ff + TABLE2.command(jt.dtheta[:, :3])
        self.reset()

    def reset(self) -> None:
        self.e_prev: np.ndarray | None = None

    def __call__(self, t: float, theta_a: np.ndarray) -> np.ndarray:
        n = min(round(t / self.period), len(self.reference) - 1)
        e = self.reference[n] - theta_a
        de = np.zeros(3) if self.e_prev is None else (e - self.e_prev) / self.period
        self.e_prev = e
        return self.ff[n] + self.k * (self.kp * e + self.kd * de)


def closed_form_base(params: gpm.RobotParams) -> np.ndarray:
    """The ten base parameters of the closed chain from eqs 9, 14 (order of the reduction).

    Per chain alpha, beta, gamma (closed_form.chain_constants). The loop makes the distal first
    moments of chains 2, 3 act on chain 1: [alpha1 + gamma2 + gamma3, beta1 + gamma2 + gamma3,
    (gamma1 + gamma2 + gamma3) / l, 0, alpha2 - gamma2, beta2 - gamma2, 0, alpha3 - gamma3,
    beta3 - gamma3, 0]; the zeros are the first moments normal to the links (COM on the link axis).
    """
    (a1, b1, g1), (a2, b2, g2), (a3, b3, g3) = cf.chain_constants(params)
    l = params.length
    return np.array(
        [a1 + g2 + g3, b1 + g2 + g3, (g1 + g2 + g3) / l, 0.0, a2 - g2, b2 - g2, 0.0, a3 - g3, b3 - g3, 0.0]
    )


@pytest.fixture(scope="module")
def robot() -> gpm.Robot:
    return gpm.Robot()


@pytest.fixture(scope="module")
def circle_run(robot):
    traj = gpm.preset("circle-0.2")
    result = gpm.simulate(robot, FeedForwardPD(traj, robot), traj.duration, p0=traj.p[0])
    return result, from_simulation(result, robot)


@pytest.fixture(scope="module")
def exact_report(robot) -> IdentificationReport:
    return identify(robot, FeedForwardPD, exact=True)


@pytest.fixture(scope="module")
def measured_report(robot) -> IdentificationReport:
    return identify(robot, FeedForwardPD)


# ------------------------------------------------------------------ the equations themselves
def test_projected_regressors_times_truth_reproduce_the_simulated_commands(robot, circle_run):
    """W p = t (eqs 25-28) and [B T^T Y, friction] [k pi_base, friction] = B_a u hold on the run."""
    samples = circle_run[1]
    moving = np.all(np.abs(samples.dtheta[:, :3]) > 0.02, axis=1)  # outside the plant's sign band
    s = samples.select(moving)
    W, t = paper_equations(robot, s)
    scale = np.max(np.abs(s.command))
    np.testing.assert_allclose(W @ P_TRUE, t, rtol=0, atol=1e-9 * scale)
    base = inertial.base_parameters(robot)
    x_true = np.concatenate([K_TABLE2 * closed_form_base(P0), P_TRUE[1:]])
    Wf, y = full_equations(robot, s, base)
    np.testing.assert_allclose(Wf @ x_true, y, rtol=0, atol=1e-9 * scale)
    # and independently of gpm's model: G^T (k D + f - u) = 0 with the closed-form M, C, G (eq 24)
    for n in range(0, len(s), 97):
        th, dth, ddth = s.theta[n], s.dtheta[n], s.ddtheta[n]
        D = cf.mass_matrix(P0, th) @ ddth + cf.coriolis(P0, th, dth) @ dth
        r = K_TABLE2 * D
        r[:3] += TABLE2.command(dth[:3]) - s.command[n]
        np.testing.assert_allclose(cf.velocity_map(P0, th).T @ r, 0.0, rtol=0, atol=1e-8 * scale)


def test_base_parameters_are_the_closed_form_combinations(robot):
    base = inertial.base_parameters(robot)
    assert len(base) == 10 and base.gap[0] > 1e3 * base.gap[1]
    np.testing.assert_allclose(
        base.of(inertial.standard_parameters(robot)), closed_form_base(P0), rtol=1e-12, atol=1e-15
    )


# ------------------------------------------------------------------ exact data
def test_exact_data_paper_method_recovers_table2(exact_report):
    p = exact_report.paper
    np.testing.assert_allclose(p.p, P_TRUE, rtol=1e-6, atol=0)
    for key in ("fv", "fs", "d"):
        np.testing.assert_allclose(getattr(p, key), TRUTH[key], rtol=1e-6, atol=0)


def test_exact_data_with_the_paper_projector_p(robot, circle_run):
    """The six rows of the paper's P (eq 22) per sample give the same exact answer as the motor rows."""
    fit = identify_paper(robot, circle_run[1], rows="paper")
    np.testing.assert_allclose(fit.p, P_TRUE, rtol=1e-6, atol=0)


@PROPERTY
@given(points=st.lists(reachable_points(min_sine=0.05), min_size=1, max_size=6))
def test_batched_projectors_are_eq22(robot, points):
    """identification.projection.projectors (M G (G^T M G)^-1 G^T, batched) is eq 22's P of the
    independent closed form at poses across the workspace, near-singular ones included."""
    theta = np.array([robot.inverse_kinematics(p) for p in points])
    expected = np.array([cf.projector(P0, th) for th in theta])
    np.testing.assert_allclose(projectors(robot, theta), expected, rtol=0, atol=1e-9 * np.abs(expected).max())


def test_exact_data_full_method_recovers_base_parameters_and_friction(exact_report):
    f = exact_report.full
    np.testing.assert_allclose(f.k, K_TABLE2, rtol=1e-9)
    expected = K_TABLE2 * closed_form_base(P0)
    np.testing.assert_allclose(f.k_pi_base, expected, rtol=1e-9, atol=1e-9 * np.max(np.abs(expected)))
    np.testing.assert_allclose(f.x[len(f.base) :], P_TRUE[1:], rtol=1e-9)


def test_identified_model_predicts_the_commands_of_another_trajectory(robot, exact_report):
    """The model identified on the circle predicts the projected commands of the excitation run."""
    traj = excitation_trajectory(2.5)
    result = gpm.simulate(robot, FeedForwardPD(traj, robot), traj.duration, p0=traj.p[0])
    s = from_simulation(result, robot)
    s = s.select(np.all(np.abs(s.dtheta[:, :3]) > 0.02, axis=1))
    scale = np.max(np.abs(s.command))
    for model in (exact_report.paper, exact_report.full):
        pred = model.predict(robot, s)
        np.testing.assert_allclose(pred.residual(s.command), 0.0, rtol=0, atol=1e-8 * scale)


# ------------------------------------------------------------------ measured data
def test_quantized_filtered_data_paper_method_within_2_and_5_percent(measured_report):
    """Measured (2**17-count encoders, 20 Hz zero-phase filter, circle 0.2 m/s, this test's
    controller). Measured: k -0.30 %, fv within 0.31 %, fs within 0.54 %, d within 1.9 % of the
    truth; most of the remaining k bias is the plant's first-order velocity error (0.5 ms steps)."""
    p = measured_report.paper
    np.testing.assert_allclose(p.k, TRUTH["k"], rtol=0.02)
    np.testing.assert_allclose(p.fv, TRUTH["fv"], rtol=0.02)
    np.testing.assert_allclose(p.fs, TRUTH["fs"], rtol=0.05)
    np.testing.assert_allclose(p.d, TRUTH["d"], rtol=0.05)


def test_report_as_dict_is_json_with_the_documented_keys(measured_report):
    d = json.loads(json.dumps(measured_report.as_dict()))
    for key in ("paper_method", "truth", "full_method"):
        assert isinstance(d[key]["k"], float)
        for name in ("fv", "fs", "d"):
            assert len(d[key][name]) == 3 and all(isinstance(x, float) for x in d[key][name])
    np.testing.assert_allclose(d["truth"]["fv"], TRUTH["fv"], rtol=1e-15)
    np.testing.assert_allclose(d["truth"]["d"], TRUTH["d"], rtol=1e-12)
    assert d["truth"]["k"] == K_TABLE2
    assert len(d["full_method"]["base_parameters"]) == 10
    np.testing.assert_allclose(
        [b["truth"] for b in d["full_method"]["base_parameters"]],
        closed_form_base(P0),
        rtol=1e-12,
        atol=1e-15,
    )
    cond = d["condition_numbers"]
    assert set(cond) == {"run", "circle", "excitation"}
    assert cond["excitation"]["full"] < cond["circle"]["full"]
    assert set(d["timing_s"]) >= {"simulate", "prepare", "paper", "full", "identify"}
    table = measured_report.table()
    assert "fv" in table and "d + fs" in table and "d - fs" in table and "k (shared)" in table


def test_measured_deviations_cover_the_errors(measured_report):
    """Newey-West deviations (filter-correlated residuals): on the circle, every error of the base
    parameters and of k is within 4 of them (at the time of writing: 2.3 and 1.4; the white
    deviations, about 3 times smaller, gave 7.2 and 4.6)."""
    d = measured_report.as_dict()
    z_base = [b["z"] for b in d["full_method"]["base_parameters"]]
    assert max(abs(z) for z in z_base) < 4
    assert abs(d["paper_method"]["z"]["k"]) < 4 and abs(d["full_method"]["k_z"]) < 4
    p = measured_report.paper
    assert p.lags is not None and 10 <= p.lags <= 60  # about 1 / cut-off = 25 samples
    assert p.std[0] > 1.5 * p.white_std[0]
    assert "Newey-West" in d["paper_method"]["std_kind"] and "Newey-West" in measured_report.table()


def test_identify_log_equals_from_log_then_both_methods_with_measured_defaults(robot, circle_run):
    log = RunLog.from_simulation(circle_run[0])
    report = identify_log(log, robot, source="run.csv")
    samples = from_log(log, robot)
    np.testing.assert_array_equal(report.paper.p, identify_paper(robot, samples, velocity_threshold=0.1).p)
    np.testing.assert_array_equal(report.full.x, identify_full(robot, samples, velocity_threshold=0.1).x)
    d = json.loads(json.dumps(report.as_dict()))
    assert d["log"] == "run.csv" and d["log_samples"] == len(log) and d["samples"] == len(samples)
    np.testing.assert_allclose(d["paper_method"]["k"], K_TABLE2, rtol=0.02)
    assert set(d["full_method"]["estimate"]) == set(report.full.names)
    assert "run.csv" in report.table() and "k (shared)" in report.table()


def test_identify_needs_a_controller_and_one_trajectory(robot):
    with pytest.raises(gpm.InputError, match=r"controller_factory\(trajectory, robot\) -> controller is req"):
        identify(robot, None)
    with pytest.raises(gpm.InputError, match="either trajectory or excitation=True, not both"):
        identify(robot, FeedForwardPD, trajectory=gpm.preset("circle-0.2"), excitation=True)


def test_full_method_on_the_exact_excitation_matches_closed_form(robot):
    """The optimized excitation is better conditioned than the circle, and exact there too."""
    traj = excitation_trajectory(2.5)
    result = gpm.simulate(robot, FeedForwardPD(traj, robot), traj.duration, p0=traj.p[0])
    fit = identify_full(robot, from_simulation(result, robot))
    np.testing.assert_allclose(fit.pi_base, closed_form_base(P0), rtol=1e-9, atol=1e-12)
    assert fit.cond < 30
