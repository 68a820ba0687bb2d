"""Identification's data handling: run-log files, bad inputs (each error and its message), excitation.

States here come from the analytic kinematics of end-effector paths (eqs 1-4 differentiated,
:meth:`gpm.Robot.joint_trajectory`); no simulation.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import gpm
from identification import excitation as exc
from identification.full_method import identify_full
from identification.lstsq import IdentificationWarning
from identification.paper_method import identify_paper
from identification.runlog import CSV_HEADER, RunLog
from identification.samples import Samples, from_log
from identification.stacking import DEFAULT_VELOCITY_THRESHOLD, MEASURED_VELOCITY_THRESHOLD


@pytest.fixture(scope="module")
def robot() -> gpm.Robot:
    return gpm.Robot()


def _samples(robot: gpm.Robot, traj: gpm.Trajectory, back: bool = False, seed: int = 0) -> Samples:
    """Analytic states of a path (and, with ``back``, of the same path run backwards) with the
    commands of eq 24 (k D + f, the least-norm share of D, Table 2) plus 100 counts of noise."""
    jt = traj.joints(robot)
    th, dth, ddth = jt.theta, jt.dtheta, jt.ddtheta
    if back:  # reversed in time: same poses, velocities negated, accelerations unchanged
        th, dth, ddth = (np.concatenate([x, s * x[::-1]]) for x, s in ((th, 1), (dth, -1), (ddth, 1)))
    n = th.shape[0]
    D = np.array([robot.inverse_dynamics(*z) for z in zip(th, dth, ddth, strict=True)])
    G = gpm.kinematics.velocity_map(robot.params, th, robot.singular_tol)
    tau = np.array([g[:3] @ np.linalg.solve(g[:3].T @ g[:3], g.T @ d) for g, d in zip(G, D, strict=True)])
    u = gpm.units.K_TABLE2 * tau + gpm.TABLE2.command(dth[:, :3])
    u += np.random.default_rng(seed).normal(0.0, 100.0, (n, 3))
    return Samples(np.arange(n) * 0.002, th, dth, ddth, u)


def _log(n: int = 400, seed: int = 1) -> RunLog:
    rng = np.random.default_rng(seed)
    return RunLog(np.arange(n) * 0.002, rng.uniform(-3, 3, (n, 3)), rng.normal(0, 1e3, (n, 3)))


# ------------------------------------------------------------------ run-log files
@pytest.mark.parametrize("suffix", [".csv", ".npz"])
def test_runlog_save_load_round_trip_is_exact(tmp_path, suffix):
    log = _log()
    path = log.save(tmp_path / f"run{suffix}")
    back = RunLog.load(path)
    for name in ("t", "theta_a", "command"):
        np.testing.assert_array_equal(getattr(back, name), getattr(log, name))
    if suffix == ".csv":
        assert path.read_text().splitlines()[0] == CSV_HEADER


def test_runlog_file_errors(tmp_path):
    with pytest.raises(gpm.InputError, match=r"must end in \.csv or \.npz, got '\.txt'"):
        _log().save(tmp_path / "run.txt")
    with pytest.raises(gpm.InputError, match="does not exist"):
        RunLog.load(tmp_path / "missing.csv")
    bad = tmp_path / "bad.csv"
    bad.write_text(CSV_HEADER + "\n0,1,2,3\n0.002,1,2,3\n")
    with pytest.raises(gpm.InputError, match=r"must have 7 columns .* got 4"):
        RunLog.load(bad)
    np.savez(tmp_path / "bad.npz", t=np.zeros(3))
    with pytest.raises(gpm.InputError, match=r"lacks the arrays \['command', 'theta_a'\]"):
        RunLog.load(tmp_path / "bad.npz")


# ------------------------------------------------------------------ saturation
def test_a_real_simulation_logs_clipped_commands(robot):
    traj = gpm.preset("circle-0.2")
    plant = gpm.PlantParams(command_limit=200.0)
    kp = 5e5  # counts/rad: a P controller that saturates on the initial error
    ref = traj.joints(robot).theta[0, :3]
    result = gpm.simulate(robot, lambda t, th: kp * (ref + 0.01 - th), 0.05, p0=traj.p[0], plant=plant)
    assert np.max(np.abs(result.command)) > 200.0
    # the log holds what the board output: the torque the plant applied, times k (eq 24)
    np.testing.assert_allclose(RunLog.from_simulation(result).command, result.tau * 1481.6, rtol=1e-12)
    assert np.max(np.abs(RunLog.from_simulation(result).command)) == 200.0


def test_from_log_drops_saturated_samples_and_their_filter_window(robot):
    jt = gpm.preset("circle-0.2").joints(robot)
    n = jt.theta.shape[0]
    u = np.random.default_rng(2).normal(0.0, 100.0, (n, 3))
    u[1000, 1] = 500.0
    u[2000:2003, 2] = -600.0
    log = RunLog(np.arange(n) * 0.002, jt.theta[:, :3], u)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        plain = from_log(log, robot, command_limit=1e4)  # nothing at the limit: no warning
    with pytest.warns(IdentificationWarning, match=rf"4 of {n} logged samples have a command at or beyond"):
        s = from_log(log, robot, command_limit=500.0)
    n_trim = 50  # 2 / cutoff = 0.1 s at 2 ms; the window is the trim width on each side
    expected = np.ones(n, dtype=bool)
    expected[:n_trim] = expected[n - n_trim :] = False
    expected[1000 - n_trim : 1000 + n_trim + 1] = False
    expected[2000 - n_trim : 2002 + n_trim + 1] = False
    np.testing.assert_array_equal(s.t, log.t[expected])
    assert len(plain) == n - 2 * n_trim and s.measured and plain.measured
    with pytest.raises(gpm.InputError, match=r"command_limit=0.0 counts must be > 0"):
        from_log(log, robot, command_limit=0.0)


def test_velocity_threshold_default_follows_the_kind_of_samples(robot):
    """Samples from a log (filtered) drop |dta_i| <= 0.1 rad/s by default, exact ones <= 0.02."""
    exact = _samples(robot, gpm.preset("circle-0.2"))
    n = len(exact)
    measured = from_log(RunLog(np.arange(n) * 0.002, exact.theta[:, :3], exact.command), robot)
    assert measured.measured and not exact.measured
    assert measured.select(np.arange(5)).measured
    for s, threshold in ((measured, MEASURED_VELOCITY_THRESHOLD), (exact, DEFAULT_VELOCITY_THRESHOLD)):
        expected = int(np.sum(np.all(np.abs(s.dtheta[:, :3]) > threshold, axis=1)))
        assert identify_paper(robot, s).n_samples == expected
        assert identify_full(robot, s).n_samples == expected
    assert MEASURED_VELOCITY_THRESHOLD == 0.1 and DEFAULT_VELOCITY_THRESHOLD == 0.02


# ------------------------------------------------------------------ bad input
def test_mismatched_lengths():
    t = np.arange(10) * 0.002
    with pytest.raises(gpm.IdentificationError, match=r"same number of samples, got 10, 9 and 10"):
        RunLog(t, np.zeros((9, 3)), np.zeros((10, 3)))
    with pytest.raises(gpm.IdentificationError, match=r"same number of samples, got \{'t': 10, "):
        Samples(t, np.zeros((10, 6)), np.zeros((10, 6)), np.zeros((10, 6)), np.zeros((11, 3)))


def test_nan_is_refused_with_its_position():
    t = np.arange(5) * 0.002
    u = np.zeros((5, 3))
    u[3, 2] = math.nan
    with pytest.raises(gpm.InputError, match=r"command contains NaN or inf \(first at index \(3, 2\)\)"):
        RunLog(t, np.zeros((5, 3)), u)
    th = np.zeros((5, 6))
    th[1, 4] = math.inf
    with pytest.raises(gpm.InputError, match=r"theta contains NaN or inf \(first at index \(1, 4\)\)"):
        Samples(t, th, np.zeros((5, 6)), np.zeros((5, 6)), np.zeros((5, 3)))


def test_too_few_samples(robot):
    s = _samples(robot, gpm.preset("circle-0.2"), back=True)
    few = s.select(np.flatnonzero(np.all(np.abs(s.dtheta[:, :3]) > 0.02, axis=1))[:6])
    with pytest.raises(gpm.IdentificationError, match=r"only 6 of 6 samples .* need at least 10 for 10"):
        identify_paper(robot, few)
    with pytest.raises(gpm.IdentificationError, match=r"only 6 of 6 samples .* need at least 19 for 19"):
        identify_full(robot, few)
    with pytest.raises(gpm.IdentificationError, match=r"the log has 30 samples: too few for a filter"):
        from_log(_log(30), robot)
    with pytest.raises(gpm.IdentificationError, match=r"a run log needs at least 3 samples, got 2"):
        RunLog([0.0, 0.002], np.zeros((2, 3)), np.zeros((2, 3)))


def test_one_way_motion_names_the_coulomb_terms_it_cannot_see(robot):
    """The paper's line, run once: every joint turns one way, so d_i -/+ fs_i of the other is unseen."""
    s = _samples(robot, gpm.preset("line-0.2"))
    msg = (
        r"not identifiable from these data, their regressor columns are zero: d1\+fs1 \(active joint 1 "
        r"never moves with dta1 > 0\); d2-fs2 \(active joint 2 never moves with dta2 < 0\); d3-fs3"
    )
    for method in (identify_paper, identify_full):
        with pytest.raises(gpm.IdentificationError, match=msg):
            method(robot, s)


def test_short_stroke_does_not_excite_the_inertial_parameters(robot):
    """2 cm back and forth: the paper's ten are determined, the base inertial parameters are not."""
    traj = gpm.line((0.2165, 0.25), (0.2365, 0.25), vmax=0.05, amax=1.0)
    s = _samples(robot, traj, back=True)
    fit = identify_paper(robot, s, velocity_threshold=0.0)
    assert fit.cond < 1e3
    with pytest.raises(
        gpm.IdentificationError,
        match=r"rank-deficient or ill-conditioned \(condition number .* > 1e\+06.*not identifiable: .*mx_Lb",
    ):
        identify_full(robot, s, velocity_threshold=0.0)


def test_poorly_conditioned_data_warn(robot):
    """The paper's line back and forth: the full regressor's condition number is about 2e3 (> 1e3)."""
    s = _samples(robot, gpm.preset("line-0.2"), back=True)
    with pytest.warns(IdentificationWarning, match=r"poorly conditioned \(condition number .* > 1e\+03\)"):
        identify_full(robot, s)


def test_log_must_close_the_loop_and_be_uniform(robot):
    traj = gpm.preset("circle-0.2")
    theta_a = traj.joints(robot).theta[:, :3]
    n = theta_a.shape[0]
    offset = theta_a + np.array([0.0, 0.01, 0.0])  # encoder 2 off by 10 mrad
    with pytest.raises(gpm.InputError, match=r"do not close the loop: the redundant chain misses by"):
        from_log(RunLog(traj.t, offset, np.zeros((n, 3))), robot)
    t = traj.t.copy()
    t[100:] += 0.001
    with pytest.raises(gpm.InputError, match=r"sampling must be uniform for the filter: t\[100\] - t\[99\]"):
        from_log(RunLog(t, theta_a, np.zeros((n, 3))), robot)
    with pytest.raises(gpm.InputError, match=r"cutoff=300.0 Hz must be in \(0, 250\) Hz"):
        from_log(RunLog(traj.t, theta_a, np.zeros((n, 3))), robot, cutoff=300.0)


def test_from_log_of_exact_angles_recovers_the_analytic_states(robot):
    """Filtering and central differences of exact angles give the path's velocities and accelerations.

    Compared on the constant-speed part, 0.1 s (two filter time constants 1 / cut-off) away from
    the speed ramps, where the 20 Hz filter leaves the 0.45 Hz lap frequency untouched (measured:
    6.5e-8 rad, 1.5e-5 and 2.1e-4 of the largest velocity and acceleration; one encoder count of
    the plant is 4.8e-5 rad).
    """
    traj = gpm.preset("circle-0.2")
    jt = traj.joints(robot)
    s = from_log(RunLog(traj.t, jt.theta[:, :3], np.zeros((len(traj.t), 3))), robot)
    k = np.searchsorted(traj.t, s.t)
    steady = (s.t > 0.35) & (s.t < traj.duration - 0.35)
    k = k[steady]
    np.testing.assert_allclose(s.theta[steady], jt.theta[k], rtol=0, atol=2e-7)
    np.testing.assert_allclose(s.dtheta[steady], jt.dtheta[k], rtol=0, atol=5e-5 * np.abs(jt.dtheta).max())
    np.testing.assert_allclose(s.ddtheta[steady], jt.ddtheta[k], rtol=0, atol=1e-3 * np.abs(jt.ddtheta).max())


# ------------------------------------------------------------------ excitation
def test_fourier_path_starts_at_rest_and_differentiates_consistently():
    path = exc.EXCITATION
    p, dp, ddp = path.sample([0.0, path.period])
    np.testing.assert_allclose(dp, 0.0, atol=1e-15)
    np.testing.assert_allclose(ddp, 0.0, atol=1e-13)
    np.testing.assert_allclose(p[0], p[1], atol=1e-15)
    t, h = np.linspace(0.1, 2.4, 7), 1e-5
    (pp, dpp, _), (pm, dpm, _) = path.sample(t + h), path.sample(t - h)
    _, dp, ddp = path.sample(t)
    np.testing.assert_allclose((pp - pm) / (2 * h), dp, rtol=0, atol=1e-8)
    np.testing.assert_allclose((dpp - dpm) / (2 * h), ddp, rtol=0, atol=1e-6)


def test_cached_excitation_is_feasible_and_better_conditioned_than_the_circle(robot):
    traj = exc.excitation_trajectory(exc.EXCITATION.period)
    limits = exc.ExcitationLimits()
    check = exc.check_path(robot, traj.p, traj.dp, traj.ddp, limits)
    assert check.feasible
    assert check.max_speed <= limits.max_speed and check.min_chain_sine >= limits.min_chain_sine
    gpm.check_workspace(robot, traj, min_sine=limits.min_chain_sine)
    circle = exc.condition_numbers(robot, gpm.preset("circle-0.2"))
    fourier = exc.condition_numbers(robot, traj)
    assert fourier["paper"] < circle["paper"] and fourier["full"] < circle["full"] / 5


def test_optimize_excitation_lowers_the_condition_number_within_limits(robot):
    result = exc.optimize_excitation(robot, starts=3, max_evaluations=60, samples=100, seed=3)
    assert result.check.feasible
    # the optimizer must do better than its best random start (measured: 87.6 -> 53.0 here); the
    # return rule (never worse than the start) alone would pass a no-op optimizer
    assert result.cond < 0.8 * result.cond_start
    assert result.evaluations <= 3 + 60 + 5
