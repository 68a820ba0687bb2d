"""Smoke test of the benchmarks: the closed-form baseline agrees with gpm, and the suite runs.

The baseline (:mod:`gpm.app.bench.baseline`, eqs 1-4 and 9-33 by hand in numpy) and gpm (Pinocchio's
CRBA, Coriolis matrix, constraint Jacobian and constraintDynamics; controllers.AugmentedPD) are
independent implementations of the same equations: agreement to 1e-10 is a real check of both.
No timing is asserted (speed is reported by ``gpm bench``, not tested).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import (
    PROPERTY,
    active_torques,
    ee_accelerations,
    ee_velocities,
    joint_velocities,
    reachable_points,
)
from hypothesis import given

import gpm
from controllers import AugmentedPD
from gpm.app.bench.baseline import BaselineAPD, ClosedFormModel
from gpm.app.bench.suite import run

MODEL = ClosedFormModel()


@PROPERTY
@given(
    p=reachable_points(),
    dp=ee_velocities(),
    ddp=ee_accelerations(),
    rates=joint_velocities(),
    tau=active_torques(),
)
def test_baseline_model_equals_gpm(robot: gpm.Robot, p, dp, ddp, rates, tau) -> None:
    """M, C, H, A, forward dynamics and the desired joint motion agree with gpm to 1e-10."""
    theta = robot.inverse_kinematics(p)
    dtheta = robot.velocity_map(theta) @ dp  # loop-consistent (A G = 0), for the forward dynamics
    np.testing.assert_allclose(MODEL.mass_matrix(theta), robot.mass_matrix(theta), rtol=0, atol=1e-12)
    np.testing.assert_allclose(
        MODEL.coriolis_matrix(theta, rates), robot.coriolis_matrix(theta, rates), rtol=0, atol=1e-12
    )
    np.testing.assert_allclose(
        MODEL.constraint_jacobian(theta), robot.constraint_jacobian(theta), rtol=0, atol=1e-12
    )
    np.testing.assert_allclose(MODEL.constraint_residual(theta), np.zeros(4), rtol=0, atol=1e-12)
    dd_gpm = robot.forward_dynamics(theta, dtheta, tau)
    scale = 1.0 + float(np.abs(dd_gpm).max())  # [rad/s^2]
    np.testing.assert_allclose(MODEL.forward_dynamics(theta, dtheta, tau), dd_gpm, rtol=0, atol=1e-10 * scale)
    th, dth, ddth = MODEL.joint_motion(p, dp, ddp)
    jt = robot.joint_trajectory(p[None], dp[None], ddp[None])
    np.testing.assert_allclose(np.cos(th - jt.theta[0]), np.ones(6), rtol=0, atol=1e-12)  # modulo 2 pi
    np.testing.assert_allclose(dth, jt.dtheta[0], rtol=0, atol=1e-10 * (1.0 + np.abs(jt.dtheta[0]).max()))
    np.testing.assert_allclose(ddth, jt.ddtheta[0], rtol=0, atol=1e-10 * (1.0 + np.abs(jt.ddtheta[0]).max()))


@pytest.mark.parametrize("matrices", [False, True])
def test_baseline_apd_equals_augmented_pd(robot: gpm.Robot, matrices: bool) -> None:
    traj = gpm.preset("line-0.5")
    ref = AugmentedPD(traj, robot)
    base = BaselineAPD(traj, matrices=matrices)
    jt = traj.joints(robot)
    rng = np.random.default_rng(1)
    period = gpm.Board().period
    for k in range(0, jt.theta.shape[0] + 5, 3):  # past the end: the final pose is held at rest
        theta_a = jt.theta[min(k, jt.theta.shape[0] - 1), :3] + rng.normal(0.0, 1e-3, 3)
        u_gpm, u_base = ref(k * period, theta_a), base(k * period, theta_a)
        scale = 1.0 + float(np.abs(u_gpm).max())  # [counts]
        np.testing.assert_allclose(u_base, u_gpm, rtol=0, atol=1e-10 * scale)


def test_run_quick_returns_finite_figures() -> None:
    messages: list[str] = []
    report = run(quick=True, progress=messages.append)
    d = report.as_dict()
    for key in ("control_step_us", "baseline_step_us", "realtime_factor", "identify_10s_s"):
        assert isinstance(d[key], float) and math.isfinite(d[key]) and d[key] > 0, key
    for key in ("model_us", "model_baseline_us"):
        assert set(d[key]) == {"mass_matrix", "coriolis_matrix", "constraint_jacobian", "forward_dynamics"}
        assert all(math.isfinite(v) and v > 0 for v in d[key].values())
    for key in ("identify_paper_s", "identify_full_s", "identify_paper_mb", "identify_full_mb"):
        assert len(d[key]) == 2 and all(math.isfinite(v) and v > 0 for v in d[key]), key
    assert all(isinstance(v, bool) for v in d["targets"].values())
    studies = d["study_throughput"]["backends"]  # 1 and 2 local workers (no Dask in a quick run)
    assert len(studies) == 3 and all(b["runs_per_s"] > 0 for b in studies.values())
    assert "study throughput: 8 closed-loop runs" in report.table()
    header = report.table().splitlines()[0].split()
    assert header == ["quantity", "gpm", "baseline", "ratio", "target", "met"]
    assert messages


def test_plant_speed_table_has_both_friction_laws() -> None:
    """The real-time factors of the exact law (the default, first) and of the regularized one."""
    from gpm.app.bench.plant_speed import plant_speeds, table

    speeds = plant_speeds("circle-0.5", repeats=1)
    assert [s.law for s in speeds] == ["exact", "regularized"]
    for s in speeds:
        assert math.isfinite(s.closed_loop) and s.closed_loop > 0 and s.plant_alone > 0
        assert s.closed_loop_range[0] <= s.closed_loop <= s.closed_loop_range[1]
    text = table(speeds, "circle-0.5")
    assert "exact" in text and "regularized" in text and "closed loop (apd-qp)" in text
