"""The simulated plant against independent truth: conservation laws, a separate integration of the
closed-form model (tests/closed_form.py, eqs 15-20) by scipy, and hand formulas for the motors,
encoders and the 2 ms zero-order hold.

The reference integrations use ``solve_ivp(method="DOP853", rtol=atol=1e-12)`` on the KKT system of
eq 15 with eq 18 differentiated twice (no drift control: over 1 s its own closure drift stays below
1e-14 m); their error is far below the 1e-6 rad compared.
"""

from __future__ import annotations

import json
import math
from functools import cache

import closed_form as cf
import numpy as np
import pytest
from scipy.integrate import solve_ivp

import gpm
from gpm import TABLE2, Friction, PlantParams, SimulationResult, Trajectory, preset, scaled_friction, simulate
from gpm import kinematics as kin

K = 1481.6  # Table 2: counts per N m
T = 0.002  # control period [s]
P0 = np.array([0.2165, 0.25])  # the circle's centre, well inside the workspace [m]
# Table 2 rows, restated here for an independent eq 23: fv, d + fs, d - fs [counts, counts/(rad/s)]
FV = np.array([1425.5, 2363.1, 1947.0])
D_PLUS_FS = np.array([625.4, 392.6, 417.8])
D_MINUS_FS = np.array([-923.6, -567.8, -651.6])

IDEAL = {"friction": Friction.none(), "command_limit": math.inf, "encoder_counts": None}
"""No friction, no saturation, exact encoders."""

# open-loop commands [counts]: sinusoids of 0.3 N m amplitude, keeping every |sin(tb - ta)| > 0.2
AMP = 0.3 * K * np.array([1.0, -0.7, 0.5])
OMEGA = 2 * np.pi * np.array([1.0, 1.5, 0.7])


def sine_commands(t: float, theta_a: np.ndarray) -> np.ndarray:
    """Open-loop controller: u(t) = AMP sin(OMEGA t) [counts]; ignores the encoders."""
    return AMP * np.sin(OMEGA * t)


def eq23(dta: np.ndarray, vc: float) -> np.ndarray:
    """Eq 23 / k [N m] from Table 2's rows, sign() regularized to clip(v / vc, -1, 1) (the plant's choice)."""
    fs, d = (D_PLUS_FS - D_MINUS_FS) / 2, (D_PLUS_FS + D_MINUS_FS) / 2
    return (d + fs * np.clip(dta / vc, -1.0, 1.0) + FV * dta) / K


def kinetic_energy(params: gpm.RobotParams, theta: np.ndarray, dtheta: np.ndarray) -> np.ndarray:
    """1/2 dtheta^T M dtheta (N,) [J] with the closed-form M of eq 16."""
    return np.array([0.5 * d @ cf.mass_matrix(params, th) @ d for th, d in zip(theta, dtheta, strict=True)])


def closed_form_run(
    params: gpm.RobotParams, theta0: np.ndarray, n: int, hold: bool = True, friction=None
) -> np.ndarray:
    """theta (n+1, 6) at t_k = k T of the KKT model under the commands of :func:`sine_commands`.

    hold: torque u(t_k) / k held over [t_k, t_k+1) (zero-order hold), else u(t) / k continuously.
    friction: optional callable dtheta (6,) -> f (6,) [N m] subtracted from the joint torques.
    """

    def rhs(t: float, x: np.ndarray, tk: float | None) -> np.ndarray:
        tau = np.concatenate([sine_commands(t if tk is None else tk, x[:3]) / K, np.zeros(3)])
        if friction is not None:
            tau = tau - friction(x[6:])
        ddtheta, _ = cf.kkt_forward_dynamics(params, x[:6], x[6:], tau)
        return np.concatenate([x[6:], ddtheta])

    x0 = np.concatenate([theta0, np.zeros(6)])
    tol = {"method": "DOP853", "rtol": 1e-12, "atol": 1e-12}
    if not hold:
        sol = solve_ivp(rhs, (0.0, n * T), x0, t_eval=np.arange(n + 1) * T, args=(None,), **tol)
        return sol.y[:6].T
    out = [x0[:6]]
    for k in range(n):
        x0 = solve_ivp(rhs, (k * T, (k + 1) * T), x0, args=(k * T,), **tol).y[:, -1]
        out.append(x0[:6])
    return np.array(out)


@cache
def reference_zoh() -> tuple[np.ndarray, np.ndarray]:
    """(theta0, closed-form theta (501, 6)) of 1 s of sine commands under the zero-order hold."""
    theta0 = cf.ik(gpm.GPM2002, P0)
    return theta0, closed_form_run(gpm.GPM2002, theta0, 500)


class PD:
    """A cheap joint PD on the encoder readings, the paper's gains (Kp 8e5 counts/rad,
    Kd 5e6 counts/(rad/2ms)), velocity by backward difference; follows reference angles ta_ref."""

    def __init__(self, ta_ref: np.ndarray) -> None:
        self.ta_ref = ta_ref
        self.reset()

    def reset(self) -> None:
        self.k, self.prev = 0, None

    def __call__(self, t: float, theta_a: np.ndarray) -> np.ndarray:
        e = self.ta_ref[min(self.k, len(self.ta_ref) - 1)] - theta_a
        de = np.zeros(3) if self.prev is None else e - self.prev
        self.k, self.prev = self.k + 1, e
        return 8e5 * e + 5e6 * de


def idle(t: float, theta_a: np.ndarray) -> tuple[float, float, float]:
    return (0.0, 0.0, 0.0)


# ---------------------------------------------------------------------------- conservation
@pytest.mark.parametrize("dp", [(0.5, -0.3), (-0.2, 0.6)])
def test_energy_conserved_without_torque_and_friction(robot: gpm.Robot, dp) -> None:
    """Free motion: E = 1/2 dtheta^T M dtheta constant (the constraint force does no work, A dtheta = 0).

    Uses integrator="rk4" (default Baumgarte gains w = 20 rad/s): the default "euler" plant's energy
    error is O(dt), about 2e-3 relative at 0.5 ms (test_euler_energy_error_is_first_order), above
    the 1e-6 required here.
    """
    theta0 = robot.inverse_kinematics(P0)
    dtheta0 = cf.velocity_map(robot.params, theta0) @ np.array(dp)  # 0.6 m/s, joint rates ~3 rad/s
    res = simulate(
        robot, idle, 2.0, theta0=theta0, dtheta0=dtheta0, plant=PlantParams(**IDEAL, integrator="rk4")
    )
    E = kinetic_energy(robot.params, res.theta, res.dtheta)
    assert E[0] > 0.1  # [J]: a real motion
    assert np.max(np.abs(E / E[0] - 1.0)) < 1e-6
    assert np.max(np.abs(res.constraint_residual)) < 1e-9
    assert np.max(np.abs(res.p - res.p[0])) > 0.05  # it moved [m]


@pytest.mark.parametrize("dp", [(0.5, -0.3), (-0.2, 0.6)])
def test_euler_energy_error_is_first_order(robot: gpm.Robot, dp) -> None:
    """The default "euler" plant in free motion (no torque, no friction) over 2 s: the relative
    energy error stays below 9 dt [dt in s] (4.5e-3 at 0.5 ms; measured 1.6e-3 and 2.2e-3) and
    halves with dt (first order; measured ratios 1.93 and 1.99)."""
    theta0 = robot.inverse_kinematics(P0)
    dtheta0 = cf.velocity_map(robot.params, theta0) @ np.array(dp)
    errors = []
    for dt in (0.5e-3, 0.25e-3):
        res = simulate(robot, idle, 2.0, theta0=theta0, dtheta0=dtheta0, plant=PlantParams(**IDEAL, dt=dt))
        E = kinetic_energy(robot.params, res.theta, res.dtheta)
        errors.append(np.max(np.abs(E / E[0] - 1.0)))
        assert errors[-1] < 9.0 * dt
    assert 1.7 < errors[0] / errors[1] < 2.3


@pytest.mark.parametrize(
    ("integrator", "law"), [("euler", "exact"), ("euler", "regularized"), ("rk4", "regularized")]
)
def test_energy_never_increases_with_friction(robot: gpm.Robot, integrator: str, law: str) -> None:
    """Table 2 friction without the zero drift d (a board offset that does work): E never rises,
    under the exact dry friction (default) and the regularized law.

    Margin: while E > 1e-3 E0 friction removes at least 7 % of E per 2 ms sample, against a
    per-sample energy error of at most 2.3e-5 E0 (Euler) or 1.2e-10 E0 (RK4) without friction; the
    tolerance 1e-12 E0 only absorbs rounding once the robot has stopped (E ~ 1e-27 E0). The exact
    law stops the mechanism for good: E = 0 exactly at the end (a locked mechanism's velocity is
    set to zero), where the regularized law only decays.
    """
    theta0 = robot.inverse_kinematics(P0)
    dtheta0 = cf.velocity_map(robot.params, theta0) @ np.array([0.5, -0.3])
    plant = PlantParams(
        **{**IDEAL, "friction": scaled_friction(TABLE2, d=0.0)}, integrator=integrator, friction_law=law
    )
    res = simulate(robot, idle, 1.0, theta0=theta0, dtheta0=dtheta0, plant=plant)
    E = kinetic_energy(robot.params, res.theta, res.dtheta)
    assert np.max(np.diff(E)) <= 1e-12 * E[0]
    assert E[-1] < 1e-6 * E[0]  # friction acted
    if law == "exact":
        assert E[-1] == 0.0 and np.all(res.dtheta[-1] == 0.0)


@pytest.mark.parametrize(("baumgarte", "bound"), [(None, 1e-6), ((0.0, 0.0), math.inf)])
def test_drift_control_keeps_the_loops_closed(robot: gpm.Robot, baumgarte, bound: float) -> None:
    """Default Euler plant under the paper's PD on the 0.5 m/s line: deadbeat Baumgarte keeps |H| < 1e-6 m;
    without drift control the loop opens by more than 1e-5 m (so the check is not vacuous)."""
    traj = preset("line-0.5")
    theta = traj.joints(robot).theta
    res = simulate(
        robot, PD(theta[:, :3]), traj.duration, theta0=theta[0], plant=PlantParams(baumgarte=baumgarte)
    )
    h = np.max(np.abs([cf.H(robot.params, th) for th in res.theta]))
    if baumgarte is None:
        assert h < bound
    else:
        assert h > 1e-5
    np.testing.assert_allclose(res.max_constraint_residual, h, rtol=1e-6, atol=1e-15)


# ---------------------------------------------------------------------------- closed-form agreement
def test_matches_closed_form_integration_under_open_loop_torque(robot: gpm.Robot) -> None:
    """RK4 plant (dt 0.5 ms, its default Baumgarte gains Kp = 400 1/s^2, Kd = 40 1/s) against the
    scipy integration of eqs 15-20 under the same held torques: within 1e-6 rad over 1 s."""
    theta0, ref = reference_zoh()
    res = simulate(robot, sine_commands, 1.0, theta0=theta0, plant=PlantParams(**IDEAL, integrator="rk4"))
    assert res.plant.baumgarte_gains == (400.0, 40.0)
    assert np.min(np.abs(kin.chain_sines(res.theta))) > 0.2  # away from singularities
    assert np.max(np.abs(res.theta - theta0)) > 0.3  # a real motion [rad]
    np.testing.assert_allclose(res.theta, ref, rtol=0, atol=1e-6)
    np.testing.assert_allclose(res.tau, res.command / K, rtol=1e-15)


def test_euler_converges_to_the_closed_form_at_first_order(robot: gpm.Robot) -> None:
    """The "euler" plant is first order: halving dt halves the error against the same reference
    (measured 6.3e-5 rad at 0.5 ms, ratio 2.004; semi-implicit Euler's was 3.7e-4 rad)."""
    theta0, ref = reference_zoh()
    errors = [
        np.max(
            np.abs(
                simulate(robot, sine_commands, 1.0, theta0=theta0, plant=PlantParams(**IDEAL, dt=dt)).theta
                - ref
            )
        )
        for dt in (0.5e-3, 0.25e-3)
    ]
    assert errors[0] < 1.3e-4
    assert 1.7 < errors[0] / errors[1] < 2.3


def test_euler_samples_are_not_ahead_of_the_held_command(robot: gpm.Robot) -> None:
    """From rest under a constant held torque the sampled displacement equals the closed form's
    (scipy on eqs 15-20) within 1e-5 relative after 1, 2 and 5 control periods (measured 3e-7 to
    1.4e-6): the trapezoid q update does not run h/2 ahead of the zero-order hold, as semi-implicit
    Euler did (ratios ((t + h/2) / t)^2 = 1.25, 1.125, 1.05)."""
    theta0 = cf.ik(gpm.GPM2002, P0)
    tau = np.array([0.3, -0.2, 0.25, 0.0, 0.0, 0.0])  # [N m]

    def rhs(t: float, x: np.ndarray) -> np.ndarray:
        return np.concatenate([x[6:], cf.kkt_forward_dynamics(gpm.GPM2002, x[:6], x[6:], tau)[0]])

    t_k = np.array([1, 2, 5]) * T
    tol = {"method": "DOP853", "rtol": 1e-12, "atol": 1e-14}
    ref = solve_ivp(rhs, (0.0, t_k[-1]), np.concatenate([theta0, np.zeros(6)]), t_eval=t_k, **tol).y[:6].T
    res = simulate(robot, lambda t, y: tau[:3] * K, 5 * T, theta0=theta0, plant=PlantParams(**IDEAL))
    moved, expected = res.theta[[1, 2, 5]] - theta0, ref - theta0
    np.testing.assert_allclose(
        np.linalg.norm(moved, axis=1) / np.linalg.norm(expected, axis=1), 1.0, rtol=1e-5, atol=0
    )
    np.testing.assert_allclose(moved, expected, rtol=0, atol=1e-5 * np.max(np.abs(expected)))


C_PASSIVE = np.array([0.02, 0.01, 0.015])  # elbow viscous coefficients [N m s/rad]


def passive_viscous(dtheta: np.ndarray) -> np.ndarray:
    """-c (dtb - dta) on tb, its reaction +c (dtb - dta) on ta, as friction f (6,) = -those [N m]."""
    rel = C_PASSIVE * (dtheta[3:] - dtheta[:3])
    return np.concatenate([-rel, rel])


@pytest.mark.parametrize("case", ["table2", "passive"])
def test_friction_matches_the_closed_form(robot: gpm.Robot, case: str) -> None:
    """Table 2 friction (zero drift included) against eq 23 written from the table's rows, or the
    optional elbow damping, over 0.5 s at dt 0.25 ms: the RK4 plant agrees with the scipy
    integration with tau - f within 1e-6 rad (measured 2e-12 rad) while friction changes the motion
    by 1e-2 to 0.3 rad; the default drift-kick-drift plant is within 5 % of that change (measured
    1e-2 %, 1 %)."""
    theta0, free = reference_zoh()
    ideal = {"command_limit": math.inf, "encoder_counts": None, "dt": 0.25e-3}
    if case == "table2":  # the regularized law (eq23 above); the exact law: tests/test_stick_slip*.py
        ideal |= {"coulomb_velocity": 0.01, "friction_law": "regularized"}
        vc = 0.01
        f = lambda dth: np.concatenate([eq23(dth[:3], vc), np.zeros(3)])  # noqa: E731
    else:
        ideal |= {"friction": Friction.none(), "passive_viscous": tuple(C_PASSIVE)}
        f = passive_viscous
    res = simulate(robot, sine_commands, 0.5, theta0=theta0, plant=PlantParams(**ideal, integrator="rk4"))
    ref = closed_form_run(robot.params, theta0, 250, friction=f)
    np.testing.assert_allclose(res.theta, ref, rtol=0, atol=1e-6)
    effect = np.max(np.abs(free[:251] - ref))
    assert effect > 1e-2  # [rad]
    recorded = [f(d)[:3] for d in res.dtheta] if case == "table2" else 0.0  # eq 23 only, not the elbows
    np.testing.assert_allclose(res.friction, recorded, rtol=0, atol=1e-15)
    euler = simulate(robot, sine_commands, 0.5, theta0=theta0, plant=PlantParams(**ideal))
    assert np.max(np.abs(euler.theta - ref)) < 0.05 * effect
    # the Euler plant's friction at each period's start, against eq 23 by hand (every joint, the band)
    recorded = [f(d)[:3] for d in euler.dtheta] if case == "table2" else 0.0
    np.testing.assert_allclose(euler.friction, recorded, rtol=0, atol=1e-15)


# ---------------------------------------------------------------------------- zero-order hold
def test_zero_order_hold_and_control_instants(robot: gpm.Robot) -> None:
    """Plant dt 0.25 ms (8 steps per period): the controller runs once per 2 ms, at t_k = k T, on the
    recorded readings, and its torque is held: the run matches the closed form with held torques
    (1e-6 rad) and not the one with the continuous sinusoid (they differ by more than 1e-4 rad)."""
    calls: list[tuple[float, np.ndarray]] = []

    def logged(t: float, theta_a: np.ndarray) -> np.ndarray:
        calls.append((t, theta_a.copy()))
        return sine_commands(t, theta_a)

    theta0, ref_held = reference_zoh()
    plant = PlantParams(**IDEAL, integrator="rk4", dt=0.25e-3)
    res = simulate(robot, logged, 1.0, theta0=theta0, plant=plant)
    assert plant.substeps == 8
    assert len(calls) == len(res.t) == 501
    np.testing.assert_allclose([c[0] for c in calls], np.arange(501) * T, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(np.array([c[1] for c in calls]), res.theta_a_measured)
    np.testing.assert_allclose(res.theta, ref_held, rtol=0, atol=1e-6)
    ref_continuous = closed_form_run(robot.params, theta0, 500, hold=False)
    assert np.max(np.abs(res.theta - ref_continuous)) > 1e-4


# ---------------------------------------------------------------------------- motors and encoders
def test_saturation_clips_commands_at_the_limit(robot: gpm.Robot) -> None:
    """Commands beyond +-32767 counts give tau = +-32767 / k exactly, and the motion of commands at
    the limit; without the limit the same commands move the robot differently."""
    theta0 = robot.inverse_kinematics(P0)
    huge = lambda t, y: (1e9, -1e9, 10.0)  # noqa: E731
    at_limit = lambda t, y: (32767.0, -32767.0, 10.0)  # noqa: E731
    plant = PlantParams(friction=Friction.none(), encoder_counts=None)
    res = simulate(robot, huge, 0.02, theta0=theta0, plant=plant)
    np.testing.assert_array_equal(res.command[:, :2], [[1e9, -1e9]] * len(res.t))
    np.testing.assert_array_equal(res.tau, [[32767 / K, -32767 / K, 10.0 / K]] * len(res.t))
    # what the board output: the DAC's +-32767, not the controller's +-1e9
    np.testing.assert_array_equal(res.applied_command, [[32767.0, -32767.0, 10.0]] * len(res.t))
    np.testing.assert_allclose(res.applied_command / K, res.tau, rtol=1e-15, atol=0)
    assert not res.applied_command.flags.writeable
    np.testing.assert_array_equal(
        res.theta, simulate(robot, at_limit, 0.02, theta0=theta0, plant=plant).theta
    )
    over = lambda t, y: (5e4, -5e4, 10.0)  # noqa: E731  (33.7 N m)
    clipped = simulate(robot, over, 0.02, theta0=theta0, plant=plant)
    np.testing.assert_array_equal(clipped.theta, res.theta)
    free = simulate(robot, over, 0.02, theta0=theta0, plant=PlantParams(**IDEAL))
    np.testing.assert_array_equal(free.tau[:, :2], [[5e4 / K, -5e4 / K]] * len(res.t))
    np.testing.assert_array_equal(free.applied_command, free.command)  # no limit: nothing clipped
    assert np.max(np.abs(free.theta - res.theta)) > 1e-3


def test_encoders_quantize_the_active_angles(robot: gpm.Robot) -> None:
    """Readings are round(ta / r) r with r = 2 pi / 2^17, not the exact angles, and the controller
    sees only those; with encoder_counts=None it sees the exact angles."""
    theta0 = robot.inverse_kinematics(P0)
    r = 2 * math.pi / 2**17
    plant = PlantParams(friction=Friction.none())
    res = simulate(robot, sine_commands, 0.2, theta0=theta0, plant=plant)
    exact = res.theta[:, :3]
    np.testing.assert_array_equal(res.theta_a_measured, np.round(exact / r) * r)
    assert np.all(np.abs(res.theta_a_measured - exact) <= r / 2 * (1 + 1e-9))
    assert np.count_nonzero(res.theta_a_measured != exact) > 0.9 * exact.size
    assert np.max(np.abs(res.theta_a_measured - exact)) > r / 4
    exact_plant = PlantParams(friction=Friction.none(), encoder_counts=None)
    res = simulate(robot, sine_commands, 0.2, theta0=theta0, plant=exact_plant)
    np.testing.assert_array_equal(res.theta_a_measured, res.theta[:, :3])


def test_encoder_noise_statistics_and_seeds(robot: gpm.Robot) -> None:
    """White noise of the requested rms; same seed same run, another seed another run (closed loop)."""
    traj = preset("line-0.2")
    theta = traj.joints(robot).theta
    plant = PlantParams(encoder_counts=None, encoder_noise=1e-4)

    def run(seed: int) -> SimulationResult:
        return simulate(robot, PD(theta[:, :3]), 0.3, theta0=theta[0], plant=plant, seed=seed)

    a, b, c = run(7), run(7), run(8)
    n = a.theta_a_measured - a.theta[:, :3]
    assert abs(np.std(n) - 1e-4) < 0.1e-4  # 453 samples: std's relative error ~ 1 / sqrt(2 N) = 3 %
    assert abs(np.mean(n)) < 0.2e-4
    for name in ("theta", "dtheta", "theta_a_measured", "command", "tau"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert np.max(np.abs(c.theta_a_measured - a.theta_a_measured)) > 1e-5
    assert np.max(np.abs(c.theta - a.theta)) > 0  # the noise goes round the loop


# ---------------------------------------------------------------------------- the record
def test_record_shapes_and_independent_kinematics(robot: gpm.Robot) -> None:
    theta0 = robot.inverse_kinematics(P0)
    res = simulate(robot, sine_commands, 0.101, theta0=theta0)  # rounded up to 51 periods
    n = 52
    assert res.t.shape == (n,) and res.duration == pytest.approx(0.102)
    np.testing.assert_allclose(res.t, np.arange(n) * T, rtol=0, atol=1e-15)
    for name, width in [("theta", 6), ("dtheta", 6), ("p", 2), ("theta_a_measured", 3), ("command", 3)]:
        assert getattr(res, name).shape == (n, width), name
    assert res.tau.shape == res.friction.shape == (n, 3) and res.constraint_residual.shape == (n, 4)
    np.testing.assert_allclose(res.p, [cf.tips(robot.params, th)[0] for th in res.theta], rtol=0, atol=1e-15)
    np.testing.assert_allclose(
        res.constraint_residual, [cf.H(robot.params, th) for th in res.theta], rtol=0, atol=1e-15
    )
    with pytest.raises(ValueError, match="read-only"):
        res.theta[0, 0] = 1.0


def test_as_dict_is_json_and_table_reports(robot: gpm.Robot) -> None:
    res = simulate(robot, lambda t, y: (1e5, 0.0, 0.0), 0.01, p0=P0)  # motor 1 saturated
    d = json.loads(json.dumps(res.as_dict(), allow_nan=False))
    np.testing.assert_array_equal(d["theta"], res.theta)
    np.testing.assert_array_equal(d["tau"], res.tau)
    assert d["summary"]["saturated_fraction"] == pytest.approx(1 / 3)
    assert d["summary"]["max_abs_tau"] == pytest.approx(32767 / K)
    assert d["plant"]["friction"]["fv"] == list(FV) and d["plant"]["command_limit"] == 32767
    free = simulate(robot, idle, 0.01, p0=P0, plant=PlantParams(**IDEAL))
    assert json.loads(json.dumps(free.as_dict(), allow_nan=False))["plant"]["command_limit"] is None
    text = res.table(preset("line-0.2"))
    assert "saturated commands      33.33 %" in text and "RMSE (eq 34)" in text and "mm" in text


def test_rmse_eq34_and_tracking_error_sign(robot: gpm.Robot) -> None:
    """At rest at P0 against a reference offset by (3, 4) mm: e = p_hat - p = (3, 4) mm, RMSE 5 mm;
    a reference shorter than the run counts only its own span."""
    res = simulate(robot, idle, 0.2, p0=P0, plant=PlantParams(**IDEAL))
    t = np.arange(51) * T  # 0.1 s
    offset = np.array([0.003, 0.004])
    ramp = P0 + offset * (t / t[-1])[:, None]  # 0 to (3, 4) mm over 0.1 s, then held
    ref = Trajectory(t, ramp, np.tile(offset / t[-1], (51, 1)), np.zeros((51, 2)))
    np.testing.assert_allclose(res.tracking_error(ref)[:51], ramp - P0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(res.tracking_error(ref)[51:], np.tile(offset, (50, 1)), rtol=0, atol=1e-12)
    hand = math.sqrt(np.mean(np.sum((ramp - P0) ** 2, axis=1)))  # eq 34 over the 51 common samples
    assert res.rmse(ref) == pytest.approx(hand, rel=1e-9)
    still = Trajectory(t, np.tile(P0 + offset, (51, 1)), np.zeros((51, 2)), np.zeros((51, 2)))
    assert res.rmse(still) == pytest.approx(0.005, rel=1e-9)


def test_initial_state_is_made_consistent_and_reset_is_called(robot: gpm.Robot) -> None:
    theta0 = robot.inverse_kinematics(P0) + 1e-8 * np.array([1, -1, 1, 0, 0, 0])  # |H| ~ 1e-9 m
    G = cf.velocity_map(robot.params, theta0)
    dtheta0 = G @ np.array([0.1, 0.2]) + 1e-9
    resets: list[int] = []

    class Counting:
        def reset(self) -> None:
            resets.append(len(calls))

        def __call__(self, t: float, y: np.ndarray):
            calls.append(t)
            return (0.0, 0.0, 0.0)

    calls: list[float] = []
    res = simulate(robot, Counting(), 0.004, theta0=theta0, dtheta0=dtheta0, plant=PlantParams(**IDEAL))
    assert resets == [0] and len(calls) == 3
    assert np.max(np.abs(cf.H(robot.params, res.theta[0]))) < 1e-14
    assert np.max(np.abs(cf.A(robot.params, res.theta[0]) @ res.dtheta[0])) < 1e-12


# ---------------------------------------------------------------------------- workspace, bad input
def test_initial_point_out_of_the_workspace_is_refused(robot: gpm.Robot) -> None:
    """(0.6, 0.25) m is 0.6 m from A1, beyond 2 l = 0.488 m: refused before the run starts
    (references are refused by Trajectory.joints, tests/test_trajectories.py)."""
    calls: list[float] = []
    with pytest.raises(gpm.WorkspaceError, match=r"unreachable by chain 1: .* beyond the reach 2 l=0\.488 m"):
        simulate(robot, lambda t, y: calls.append(t) or (0.0, 0.0, 0.0), 0.1, p0=(0.6, 0.25))
    assert calls == []


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"duration": -1.0}, gpm.InputError, r"duration=-1\.0 s must be finite and > 0"),
        ({"duration": math.nan}, gpm.InputError, r"duration=nan"),
        ({"duration": "long"}, gpm.InputError, r"duration must be a number \[s\], got 'long'"),
        ({"p0": None}, gpm.InputError, r"exactly one of theta0 \(6,\) \[rad\] or p0"),
        ({"theta0": np.zeros(6)}, gpm.InputError, r"exactly one of theta0"),
        ({"p0": (0.2, np.nan)}, gpm.InputError, r"p0 contains NaN"),
        (
            {"p0": None, "theta0": np.zeros(6)},
            gpm.InputError,
            r"does not close the loops: \|H\|=.* > 1e-6 m",
        ),
        ({"dtheta0": np.ones(6)}, gpm.InputError, r"violates the velocity closure: \|A dtheta\|="),
        ({"dtheta0": np.ones(5)}, gpm.InputError, r"dtheta0 must have shape \(6,\)"),
        ({"controller": 3.0}, gpm.InputError, r"controller must be callable"),
        (
            {"controller": lambda t, y: (1.0, 2.0)},
            gpm.InputError,
            r"must return 3 commands \[counts\] at t=0",
        ),
        ({"controller": lambda t, y: (1.0, 2.0, math.inf)}, gpm.InputError, r"non-finite commands"),
        ({"plant": {"dt": 1e-3}}, gpm.InputError, r"plant must be a gpm.PlantParams, got dict"),
        ({"robot": "GPM2002"}, gpm.InputError, r"robot must be a gpm.Robot, got str"),
        ({"seed": -1}, gpm.InputError, r"seed=-1 must be an integer >= 0"),
        ({"seed": 1.5}, gpm.InputError, r"seed=1\.5 must be an integer"),
        (
            {"plant": PlantParams(coulomb_velocity=1e-4, friction_law="regularized")},
            gpm.ParameterError,
            r"friction too stiff .* raise coulomb_velocity=0\.0001 rad/s or lower dt",
        ),
        (
            {"plant": PlantParams(passive_viscous=(200.0, 200.0, 200.0))},  # dt lambda_max 2.9
            gpm.ParameterError,
            r"friction too stiff .* steepest slope 200 N m s/rad\); lower the viscous coefficients or dt",
        ),
    ],
)
def test_simulate_bad_inputs(robot: gpm.Robot, kwargs: dict, error: type, match: str) -> None:
    args = {"robot": robot, "controller": idle, "duration": 0.01, "p0": P0} | kwargs
    with pytest.raises(error, match=match):
        simulate(**args)
