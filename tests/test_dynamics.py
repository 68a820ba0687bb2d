"""Dynamics (SPEC.md section 3, eqs 12-22) from Pinocchio against the paper's closed form.

Scales of the GPM2002 (Table 1): entries of M are 1e-3..1e-1 kg m^2, of A up to l = 0.244 m/rad;
with joint rates <= 10 rad/s and accelerations <= 100 rad/s^2, M ddtheta + C dtheta is <= ~10 N m.
Double-precision rounding of those quantities is ~1e-17..1e-15, so an absolute 1e-12 in their own
unit (kg m^2, m/rad, N m) is a thousand times rounding yet far below anything physical.
"""

from __future__ import annotations

import closed_form as cf
import numpy as np
from conftest import (
    PROPERTY,
    active_torques,
    ee_velocities,
    joint_accelerations,
    joint_velocities,
    reachable_points,
)
from hypothesis import given

import gpm

P0 = gpm.GPM2002
ROBOT_M = gpm.Robot(modes=(-1, -1, -1))


# ------------------------------------------------------------------ M, C, D (eqs 12-17)
@PROPERTY
@given(p=reachable_points())
def test_mass_matrix_equals_eq16(robot, p):
    theta = robot.inverse_kinematics(p)
    M = robot.mass_matrix(theta)
    np.testing.assert_allclose(M, cf.mass_matrix(P0, theta), rtol=0, atol=1e-12)
    np.testing.assert_array_equal(M, M.T)


@PROPERTY
@given(theta=joint_velocities(4.0), dtheta=joint_velocities(10.0))
def test_coriolis_times_dtheta_equals_eq17_at_any_angles(robot, theta, dtheta):
    """M and C dtheta of eqs 16-17 hold for each open chain at any angles, not only closed poses."""
    C = robot.coriolis_matrix(theta, dtheta)
    np.testing.assert_allclose(C @ dtheta, cf.coriolis(P0, theta, dtheta) @ dtheta, rtol=0, atol=1e-12)
    np.testing.assert_allclose(robot.mass_matrix(theta), cf.mass_matrix(P0, theta), rtol=0, atol=1e-12)
    # Pinocchio's C (not the paper's factorization) makes dM/dt - 2 C skew-symmetric;
    # dM/dt from eq 16: d/dt [gamma cos(ta - tb)] = -gamma sin(ta - tb) (dta - dtb)
    dM = np.zeros((6, 6))
    for i, (_, _, gamma) in enumerate(cf.chain_constants(P0)):
        dM[i, 3 + i] = dM[3 + i, i] = -gamma * np.sin(theta[i] - theta[3 + i]) * (dtheta[i] - dtheta[3 + i])
    N = dM - 2 * C
    np.testing.assert_allclose(N + N.T, 0.0, rtol=0, atol=1e-12)


@PROPERTY
@given(p=reachable_points(), dp=ee_velocities(), dtheta=joint_velocities(), ddtheta=joint_accelerations())
def test_coriolis_and_inverse_dynamics_at_closed_poses(robot, p, dp, dtheta, ddtheta):
    theta = robot.inverse_kinematics(p)
    for dth in (dtheta, robot.velocity_map(theta) @ dp):  # any rates, and loop-consistent rates
        np.testing.assert_allclose(
            robot.coriolis_matrix(theta, dth) @ dth, cf.coriolis(P0, theta, dth) @ dth, rtol=0, atol=1e-12
        )
        D = cf.mass_matrix(P0, theta) @ ddtheta + cf.coriolis(P0, theta, dth) @ dth
        np.testing.assert_allclose(robot.inverse_dynamics(theta, dth, ddtheta), D, rtol=0, atol=1e-12)


def test_chain_constants_from_table1():
    """alpha, beta, gamma of eqs 9, 14 by hand for chain 1 of Table 1, and the params' own method."""
    l = 0.244
    alpha1 = 0.0124 + 1.2525 * 0.1156**2 + 1.0771 * l**2
    beta1 = 0.0098 + 1.0771 * 0.1621**2
    gamma1 = 1.0771 * l * 0.1621
    np.testing.assert_allclose(cf.chain_constants(P0)[0], [alpha1, beta1, gamma1], rtol=1e-15)
    np.testing.assert_allclose(np.array(P0.chain_constants()), cf.chain_constants(P0), rtol=1e-15)


# ------------------------------------------------------------------ A, H (eqs 18-20)
@PROPERTY
@given(p=reachable_points())
def test_constraint_jacobian_equals_eq20_and_finite_differences_of_H(robot, p):
    theta = robot.inverse_kinematics(p)
    A = robot.constraint_jacobian(theta)
    np.testing.assert_allclose(A, cf.A(P0, theta), rtol=0, atol=1e-12)
    # central differences of Pinocchio's H (frame kinematics), step h = 1e-5 rad: truncation
    # <= l h^2 / 6 = 4e-12 m/rad (|d^3 H/d theta^3| <= l), rounding ~ eps 0.5 m / h = 1e-11 m/rad
    h = 1e-5
    fd = np.stack(
        [
            (robot.constraint_residual(theta + h * e) - robot.constraint_residual(theta - h * e)) / (2 * h)
            for e in np.eye(6)
        ],
        axis=1,
    )
    np.testing.assert_allclose(A, fd, rtol=0, atol=1e-10)
    # the same for the closed form: eq 20 is the derivative of eq 18
    fd_cf = np.stack(
        [(cf.H(P0, theta + h * e) - cf.H(P0, theta - h * e)) / (2 * h) for e in np.eye(6)], axis=1
    )
    np.testing.assert_allclose(cf.A(P0, theta), fd_cf, rtol=0, atol=1e-10)
    np.testing.assert_allclose(robot.constraint_residual(theta), cf.H(P0, theta), rtol=0, atol=1e-12)


# ------------------------------------------------------------------ forward dynamics (eqs 15, 18)
def _fd_tolerance(ddtheta: np.ndarray) -> float:
    """Absolute tolerance [rad/s^2] of a constrained forward-dynamics solution.

    Pinocchio solves the KKT system by proximal iterations with mu = 1e-12 (gpm.Robot's
    ProximalSettings): each iteration contracts the error by mu / (mu + sigma_min(A M^-1 A^T)),
    sigma_min ~ 1 here, so after the first iteration the solution is exact to rounding; what remains
    is eps times the conditioning of the KKT matrix (~1e4 with sines >= 0.1). 1e-10 relative leaves
    a margin of ~1e2 over that.
    """
    return 1e-10 * max(1.0, float(np.abs(ddtheta).max()))


def _check_forward_dynamics(robot, params, theta, dtheta, tau_a):
    ddtheta = robot.forward_dynamics(theta, dtheta, tau_a)
    tau = np.concatenate([tau_a, np.zeros(3)])
    atol = _fd_tolerance(ddtheta)
    M, C, A = (cf.mass_matrix(params, theta), cf.coriolis(params, theta, dtheta), cf.A(params, theta))
    # eq 18 twice differentiated: A ddtheta + dA dtheta = 0 [m/s^2]; A ~ l
    np.testing.assert_allclose(
        A @ ddtheta + cf.dA_dtheta_times(params, theta, dtheta), 0.0, rtol=0, atol=params.length * atol
    )
    # eq 15: M ddtheta + C dtheta - tau lies in the range of A^T (least-squares lambda, residual 0)
    f = M @ ddtheta + C @ dtheta - tau
    lam, *_ = np.linalg.lstsq(A.T, f, rcond=None)
    np.testing.assert_allclose(A.T @ lam - f, 0.0, rtol=0, atol=1e-10 * max(1.0, np.abs(tau).max()))
    # and equals the KKT solve of the closed-form matrices
    ddtheta_kkt, lam_kkt = cf.kkt_forward_dynamics(params, theta, dtheta, tau_a)
    np.testing.assert_allclose(ddtheta, ddtheta_kkt, rtol=0, atol=atol)
    np.testing.assert_allclose(lam, lam_kkt, rtol=0, atol=1e-8 * max(1.0, np.abs(lam_kkt).max()))
    return ddtheta, f


@PROPERTY
@given(p=reachable_points(), dp=ee_velocities(), tau_a=active_torques())
def test_forward_dynamics_satisfies_eq15_and_equals_kkt(robot, p, dp, tau_a):
    theta = robot.inverse_kinematics(p)
    dtheta = cf.velocity_map(P0, theta) @ dp
    _check_forward_dynamics(robot, P0, theta, dtheta, tau_a)


@PROPERTY
@given(p=reachable_points(), dp=ee_velocities(), tau_a=active_torques())
def test_forward_dynamics_in_the_other_working_mode(p, dp, tau_a):
    theta = ROBOT_M.inverse_kinematics(p)
    np.testing.assert_allclose(cf.angle_diff(theta, cf.ik(P0, p, (-1, -1, -1))), 0.0, atol=1e-13)
    np.testing.assert_allclose(ROBOT_M.mass_matrix(theta), cf.mass_matrix(P0, theta), rtol=0, atol=1e-12)
    np.testing.assert_allclose(ROBOT_M.constraint_jacobian(theta), cf.A(P0, theta), rtol=0, atol=1e-12)
    dtheta = cf.velocity_map(P0, theta) @ dp
    _check_forward_dynamics(ROBOT_M, P0, theta, dtheta, tau_a)


def test_forward_dynamics_hand_case_at_rest(robot):
    """At rest with 1 N m on motor 1, at the circle centre: the reduced (2-DOF) dynamics.

    At rest A ddtheta = 0, so ddtheta = G ddp; projecting eq 15 on the motions G (virtual work,
    G^T A^T = 0) gives (G^T M G) ddp = G^T tau, a 2x2 system solved here by hand.
    """
    theta = robot.inverse_kinematics((0.2165, 0.25))
    tau = np.array([1.0, 0, 0, 0, 0, 0])
    ddtheta = robot.forward_dynamics(theta, np.zeros(6), tau[:3])
    G = cf.velocity_map(P0, theta)
    ddp = np.linalg.solve(G.T @ cf.mass_matrix(P0, theta) @ G, G.T @ tau)  # [m/s^2]
    np.testing.assert_allclose(ddtheta, G @ ddp, rtol=0, atol=1e-10 * np.abs(ddtheta).max())


def test_forward_dynamics_with_elbow_torques(robot):
    """A torque te_i of elbow joint i on Lb_i (reaction on La_i) is the generalized force
    -te_i on ta_i, +te_i on tb_i (power te_i (dtb_i - dta_i)): the KKT solve of eq 15 with it."""
    theta = robot.inverse_kinematics((0.2165, 0.25))
    dtheta = cf.velocity_map(P0, theta) @ np.array([0.1, -0.2])
    tau_a, te = np.array([0.3, -0.2, 0.1]), np.array([0.05, -0.02, 0.03])
    ddtheta = robot.forward_dynamics(theta, dtheta, tau_a, elbow_torque=te)
    expected, _ = cf.kkt_forward_dynamics(P0, theta, dtheta, np.concatenate([tau_a - te, te]))
    np.testing.assert_allclose(ddtheta, expected, rtol=0, atol=_fd_tolerance(expected))
    assert np.max(np.abs(ddtheta - robot.forward_dynamics(theta, dtheta, tau_a))) > 1e-2  # [rad/s^2]


# ------------------------------------------------------------------ projector (eq 22)
@PROPERTY
@given(p=reachable_points(), dp=ee_velocities(), tau_a=active_torques())
def test_projector_annihilates_constraint_forces(robot, p, dp, tau_a):
    theta = robot.inverse_kinematics(p)
    Pm = robot.projector(theta)
    A = cf.A(P0, theta)
    np.testing.assert_allclose(Pm, cf.projector(P0, theta), rtol=0, atol=1e-10)
    np.testing.assert_allclose(Pm @ A.T, 0.0, rtol=0, atol=1e-12)  # [m/rad]: A ~ 0.24
    np.testing.assert_allclose(Pm @ Pm, Pm, rtol=0, atol=1e-10)  # entries of P are O(1..100)
    dtheta = cf.velocity_map(P0, theta) @ dp
    _, f = _check_forward_dynamics(robot, P0, theta, dtheta, tau_a)
    # eq 22: P (M ddtheta + C dtheta - tau) = 0 [N m]
    np.testing.assert_allclose(Pm @ f, 0.0, rtol=0, atol=1e-9 * max(1.0, np.abs(tau_a).max()))


# ------------------------------------------------------------------ coordinate maps
@PROPERTY
@given(theta=joint_velocities(4.0), dtheta=joint_velocities(), tau=joint_velocities(5.0))
def test_coordinate_maps(robot, theta, dtheta, tau):
    q = robot.to_q(theta)
    # Pinocchio's q: base angle, then the elbow's angle relative to La_i, chain by chain
    expected = np.ravel([[theta[i], theta[3 + i] - theta[i]] for i in range(3)])
    np.testing.assert_allclose(q, expected, rtol=0, atol=1e-15)
    np.testing.assert_allclose(robot.from_q(q), theta, rtol=0, atol=1e-15)
    # power is invariant: tau_q^T v = tau^T dtheta [W]
    v = robot.to_q(dtheta)
    tau_q = robot.tau_to_pin(tau)
    np.testing.assert_allclose(tau_q @ v, tau @ dtheta, rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(robot.tau_from_pin(tau_q), tau, rtol=0, atol=1e-14)
