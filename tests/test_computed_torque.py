"""Computed torque in joint and task space (controllers.ComputedTorque, TaskSpaceComputedTorque)
against independent truth: the closed-form response of e'' + Kd e' + Kp e = 0 and the exact
sampled-data (zero-order hold) response of the same loop, the closed form of tests/closed_form.py
(A, dA dtheta, M, C, G of eqs 12-20), and Pinocchio's constrained forward dynamics.

Scales. The decay runs start 1 mm (about 4e-3 rad) off a point held at rest, with the default
gains (wn = 100 rad/s, zeta = 1). The sampled loop differs from the continuous one by O(wn T):
at most e0 wn T / 2 / e ~ 3.7 % of e0 for the critically damped response (its slope is at most
e0 wn / e, and the hold acts half a period early or late), so 5 % is asserted; against the exact
sampled response the task-space error must agree to 1e-4 e0 (RK4 at 0.5 ms: the held torque's
acceleration drifts with M_x(theta) over a period), the joint-space one to 2e-3 e0 (the
projection onto the loop closure is exact only to first order in e: 8e-4 e0 measured at 1 mm).
"""

from __future__ import annotations

import math

import closed_form as cf
import numpy as np
import pytest

import gpm
from controllers import (
    CTC_GAINS,
    ComputedTorque,
    CTCGains,
    MotorFailure,
    TaskSpaceComputedTorque,
    make_distribution,
)
from gpm import Friction, InputError, ParameterError, PlantParams

ROBOT = gpm.Robot()
P0 = gpm.GPM2002
T = 0.002
EXACT = PlantParams(integrator="rk4", encoder_counts=None, friction=Friction.none())
CENTRE = np.array([0.2165, 0.25])
OFFSET = np.array([1e-3, -0.5e-3])  # [m]


def held_point(duration: float = 0.3) -> gpm.Trajectory:
    n = round(duration / T) + 1
    zero = np.zeros((n, 2))
    return gpm.Trajectory(np.arange(n) * T, np.tile(CENTRE, (n, 1)), zero, zero)


def continuous(t: np.ndarray, wn: float, zeta: float) -> np.ndarray:
    """e(t) / e(0) of e'' + 2 zeta wn e' + wn^2 e = 0 from rest (closed form)."""
    if zeta < 1.0:
        wd = wn * math.sqrt(1.0 - zeta * zeta)
        return np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta * wn / wd * np.sin(wd * t))
    return (1.0 + wn * t) * np.exp(-wn * t)


def sampled(n: int, wn: float, zeta: float) -> np.ndarray:
    """e_k / e_0 of the double integrator under a zero-order hold of u_k = -Kp e_k - Kd de_k:
    e' = e + T de + T^2 / 2 u, de' = de + T u (exact over one period)."""
    kp, kd = wn * wn, 2.0 * zeta * wn
    phi = np.array([[1.0 - kp * T * T / 2, T - kd * T * T / 2], [-kp * T, 1.0 - kd * T]])
    x, out = np.array([1.0, 0.0]), []
    for _ in range(n):
        out.append(x[0])
        x = phi @ x
    return np.array(out)


@pytest.mark.parametrize("gains", [CTC_GAINS, CTCGains(60.0, 0.5)], ids=["default", "wn60-zeta0.5"])
def test_joint_space_error_decays_as_the_designed_second_order_system(gains):
    traj = held_point()
    ctl = ComputedTorque(traj, ROBOT, EXACT.board, Friction.none(), gains)
    run = gpm.simulate(ROBOT, ctl, 0.2, p0=CENTRE + OFFSET, plant=EXACT)
    e = ROBOT.inverse_kinematics(CENTRE) - run.theta  # all six joints [rad]
    e0 = np.abs(e[0]).max()
    wn, zeta = gains.bandwidth, gains.damping
    np.testing.assert_allclose(e, np.outer(continuous(run.t, wn, zeta), e[0]), rtol=0, atol=0.05 * e0)
    np.testing.assert_allclose(e, np.outer(sampled(len(run.t), wn, zeta), e[0]), rtol=0, atol=2e-3 * e0)


@pytest.mark.parametrize("gains", [CTC_GAINS, CTCGains(60.0, 0.5)], ids=["default", "wn60-zeta0.5"])
def test_task_space_error_decays_as_the_designed_second_order_system(gains):
    traj = held_point()
    ctl = TaskSpaceComputedTorque(traj, ROBOT, EXACT.board, Friction.none(), gains)
    run = gpm.simulate(ROBOT, ctl, 0.2, p0=CENTRE + OFFSET, plant=EXACT)
    e = CENTRE - run.p  # [m]
    e0 = np.abs(e[0]).max()
    wn, zeta = gains.bandwidth, gains.damping
    np.testing.assert_allclose(e, np.outer(continuous(run.t, wn, zeta), e[0]), rtol=0, atol=0.05 * e0)
    np.testing.assert_allclose(e, np.outer(sampled(len(run.t), wn, zeta), e[0]), rtol=0, atol=1e-4 * e0)


def measured_state(cls, strategy: str = "qp", friction: Friction | None = None, offset=OFFSET, k: int = 400):
    """A controller on circle-0.5 called once at sample k (full speed) with exact encoder angles of
    a point ``offset`` [m] off the reference: its state and command are then ``ctl.last``."""
    traj = gpm.preset("circle-0.5")
    friction = Friction.none() if friction is None else friction
    dist = make_distribution(strategy, ROBOT, None, friction)
    ctl = cls(traj, ROBOT, None, friction, distribution=dist)
    theta = cf.ik(P0, traj.p[k] + offset)
    u = ctl(k * T, theta[:3])
    return ctl, u


@pytest.mark.parametrize("cls", [ComputedTorque, TaskSpaceComputedTorque])
def test_commanded_acceleration_satisfies_the_loop_closure(cls):
    """A ddtheta_r + dA dtheta = 0 (closed form of eq 20 and of its derivative), at a measured
    state off the reference and moving; ddp_r is chain 1's tip acceleration of ddtheta_r."""
    ctl, _ = measured_state(cls)
    s = ctl.last
    assert np.abs(s.ddtheta_r).max() > 10.0  # the feedback acts [rad/s^2]
    np.testing.assert_allclose(cf.A(P0, s.theta) @ s.dtheta, 0.0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(
        cf.A(P0, s.theta) @ s.ddtheta_r + cf.dA_dtheta_times(P0, s.theta, s.dtheta), 0.0, rtol=0, atol=1e-10
    )


def test_joint_space_acceleration_is_the_kinetic_metric_projection_of_the_pd_law():
    """a - ddtheta_r is M-orthogonal to every closed-chain motion G dp (Gauss's principle):
    G^T M (a - ddtheta_r) = 0, a = ddtheta_d + Kd (dtheta_d - dtheta) + Kp (theta_d - theta)."""
    ctl, _ = measured_state(ComputedTorque)
    s, ref, k = ctl.last, ctl.reference, 400
    a = ref.ddtheta[k] + CTC_GAINS.kd * (ref.dtheta[k] - s.dtheta) + CTC_GAINS.kp * (ref.theta[k] - s.theta)
    G = cf.velocity_map(P0, s.theta)
    residual = G.T @ cf.mass_matrix(P0, s.theta) @ (a - s.ddtheta_r)  # [N]
    np.testing.assert_allclose(
        residual, 0.0, rtol=0, atol=1e-9 * np.abs(G.T @ cf.mass_matrix(P0, s.theta) @ a).max()
    )


@pytest.mark.parametrize("strategy", ["pinv", "qp", "preload", "minmax"])
@pytest.mark.parametrize("cls", [ComputedTorque, TaskSpaceComputedTorque])
def test_torque_reproduces_the_commanded_acceleration_through_forward_dynamics(cls, strategy):
    """Pinocchio's constraintDynamics under the shared torque gives back ddtheta_r (no friction:
    forward_dynamics has none). Scale: |ddtheta_r| ~ 1e2 rad/s^2; the proximal solver
    converges to 1e-12, so 1e-7 rad/s^2."""
    ctl, u = measured_state(cls, strategy)
    s = ctl.last
    np.testing.assert_allclose(u, gpm.Board().to_command(s.result.tau), rtol=0, atol=1e-9)
    dd = ROBOT.forward_dynamics(s.theta, s.dtheta, s.result.tau)
    np.testing.assert_allclose(dd, s.ddtheta_r, rtol=0, atol=1e-7)
    dd_kkt, _ = cf.kkt_forward_dynamics(P0, s.theta, s.dtheta, s.result.tau)
    np.testing.assert_allclose(dd_kkt, s.ddtheta_r, rtol=0, atol=1e-7)


def test_task_space_equation_is_the_reduced_dynamics_of_the_closed_form():
    """b = M_x ddp_r + h_x + G_a^T f_a with M_x = G^T M G, h_x = G^T (M x0 + C dtheta) from the
    closed form (x0: the closed-chain acceleration at ddp = 0, from [A; J_1] x0 = [-dA dtheta; -c_1])."""
    ctl, _ = measured_state(TaskSpaceComputedTorque, friction=gpm.TABLE2)
    s = ctl.last
    th, dth, l = s.theta, s.dtheta, P0.length
    c1 = -l * (np.array([math.cos(th[0]), math.sin(th[0])]) * dth[0] ** 2)
    c1 -= l * (np.array([math.cos(th[3]), math.sin(th[3])]) * dth[3] ** 2)
    J1 = np.zeros((2, 6))
    J1[:, 0] = l * np.array([-math.sin(th[0]), math.cos(th[0])])
    J1[:, 3] = l * np.array([-math.sin(th[3]), math.cos(th[3])])
    x0 = np.linalg.solve(
        np.vstack([cf.A(P0, th), J1]), np.concatenate([-cf.dA_dtheta_times(P0, th, dth), -c1])
    )
    G, M = cf.velocity_map(P0, th), cf.mass_matrix(P0, th)
    Mx, hx = G.T @ M @ G, G.T @ (M @ x0 + cf.coriolis(P0, th, dth) @ dth)
    eq = s.result.equation
    np.testing.assert_allclose(eq.b, Mx @ s.ddp_r + hx + G[:3].T @ eq.friction, rtol=1e-10, atol=1e-9)
    Mx_c, hx_c = ctl.end_effector_dynamics(th, dth)
    np.testing.assert_allclose(Mx_c, Mx, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(hx_c, hx, rtol=1e-10, atol=1e-10)


@pytest.mark.parametrize("choice", ["desired", "estimated"])
def test_friction_is_eq_23_at_the_desired_or_the_estimated_velocity(choice):
    """Eq 23 by hand with Table 2 / k (exact sign) at dtheta_d ("desired", eq 33's choice) or at
    the estimated dtheta; the run's first call estimates the reference's velocity, so a later
    call with the point moved off the path is used."""
    traj, k = gpm.preset("circle-0.5"), 400
    ctl = ComputedTorque(traj, ROBOT, None, gpm.TABLE2, friction_velocity=choice)
    ctl(k * T, cf.ik(P0, traj.p[k])[:3])
    ctl((k + 1) * T, cf.ik(P0, traj.p[k + 1] + OFFSET)[:3])
    s = ctl.last
    v = ctl.reference.dtheta[k + 1, :3] if choice == "desired" else s.dtheta[:3]
    assert np.abs(s.dtheta[:3] - ctl.reference.dtheta[k + 1, :3]).max() > 0.1  # the two differ [rad/s]
    fv, fs, d = (np.asarray(x) / 1481.6 for x in (gpm.TABLE2.fv, gpm.TABLE2.fs, gpm.TABLE2.d))
    np.testing.assert_allclose(s.result.equation.friction, d + fs * np.sign(v) + fv * v, rtol=1e-12)


def test_failed_motor_gives_no_torque_and_the_others_track():
    traj = gpm.preset("circle-0.5")
    failure = MotorFailure(0, 0.2)
    dist = make_distribution("qp", ROBOT, None, gpm.TABLE2, failure=failure)
    ctl = ComputedTorque(traj, ROBOT, None, gpm.TABLE2, distribution=dist)
    run = gpm.simulate(ROBOT, ctl, 0.6, p0=traj.p[0])
    after = run.t >= failure.time
    assert np.all(run.command[after, 0] == 0.0) and np.any(run.command[~after, 0] != 0.0)
    assert run.rmse(traj) < 0.2e-3  # [m] the two remaining motors keep tracking
    assert set(ctl.statuses) == {"optimal"}


def test_gains_are_si_from_bandwidth_and_damping_and_are_validated():
    g = CTCGains(50.0, 0.7)
    assert (g.kp, g.kd) == (2500.0, 70.0)
    np.testing.assert_allclose(CTCGains.from_hz(10.0).bandwidth, 20.0 * math.pi, rtol=1e-15)
    for bad in (dict(bandwidth=-1.0), dict(damping=0.0), dict(observer=math.inf), dict(bandwidth="100")):
        with pytest.raises(ParameterError):
            CTCGains(**bad)
    # Jury: zeta wn T < 1 at 2 ms means wn < 500 rad/s for zeta = 1
    assert CTCGains(499.0).check_period(T).bandwidth == 499.0
    with pytest.raises(InputError, match="below 500 rad/s") as exc:
        CTCGains(500.0).check_period(T)
    assert exc.value.name == "bandwidth"
    with pytest.raises(InputError, match="bandwidth"):
        ComputedTorque(held_point(), ROBOT, gains=CTCGains(600.0))


def test_bad_arguments_are_refused_by_name():
    traj = held_point()
    with pytest.raises(InputError, match="distribution"):
        ComputedTorque(traj, ROBOT, distribution=3)
    with pytest.raises(InputError, match="robot, board and friction"):
        ComputedTorque(traj, ROBOT, friction=Friction.none(), distribution=make_distribution("qp", ROBOT))
    with pytest.raises(InputError, match="friction_velocity"):
        TaskSpaceComputedTorque(traj, ROBOT, friction_velocity="measured")
    with pytest.raises(InputError, match="gains"):
        ComputedTorque(traj, ROBOT, gains=(100.0, 1.0))
    with pytest.raises(InputError, match="theta_a"):
        ComputedTorque(traj, ROBOT)(0.0, [0.1, 0.2])
