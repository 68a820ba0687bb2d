"""Exact dry friction (issue 13) against closed forms and linear programs.

(a) One joint (J dw/dt = tau - d - fv w - fs sign(w), set-valued at w = 0), whose motion under
held torques is known in closed form event by event (:func:`single_joint_exact`): a held joint
does not move at all, it breaks away at the analytic instant, its slip phase is the closed-form
solution. (b) The GPM2002 at rest: zero commands do not move it, an internal preload is held,
and it moves exactly when a command exceeds what static friction can hold (a linear program on
the closed-form velocity map, :mod:`closed_form`). (c) Without Coulomb friction the exact plant is
the regularized one.
"""

from __future__ import annotations

import math

import closed_form as cf
import numpy as np
import pinocchio as pin
import pytest
from scipy.optimize import linprog

import gpm
from gpm import Friction, PlantParams, simulate
from gpm.friction import JointFriction
from gpm.stick_slip import StickSlip

P0 = np.array([0.2165, 0.25])  # the circle's centre [m]
K = 1481.6  # Table 2 [counts/(N m)]


# ------------------------------------------------------------------------------ (a) one joint
J, C, S, FV = 0.05, -0.1, 0.5, 1.0  # kg m^2, N m (offset d), N m (Coulomb fs), N m s/rad
PERIOD, DT = 2e-3, 0.5e-3


def single_joint_exact(torques: np.ndarray, period: float = PERIOD) -> tuple[list, list, list]:
    """Angles and rates at the period boundaries, and the breakaway times, from rest at 0.

    Slip with sign g: w(t) = w_inf + (w0 - w_inf) exp(-t / T), w_inf = (tau - C - g S) / FV,
    T = J / FV; theta(t) = w_inf t + (w0 - w_inf) T (1 - exp(-t / T)). A slipping joint stops where
    w = 0 (t = T ln((w0 - w_inf) / -w_inf), when w_inf has the other sign); a joint at rest sticks
    while |tau - C| <= S and otherwise slips with g = sign(tau - C).
    """
    T = J / FV
    th, w = 0.0, 0.0
    TH, W, breaks = [th], [w], []
    for n, tau in enumerate(torques):
        t = 0.0
        while t < period:
            if w == 0.0:
                if abs(tau - C) <= S:
                    break  # stuck for the rest of the period
                g = 1.0 if tau > C else -1.0
                breaks.append(n * period + t)
            else:
                g = 1.0 if w > 0.0 else -1.0
            w_inf = (tau - C - g * S) / FV
            dt = period - t
            if g * w_inf < 0.0:  # decelerates to a stop
                t_stop = T * math.log((w - w_inf) / (-w_inf))
                if t_stop < dt:
                    th += w_inf * t_stop + (w - w_inf) * T * (1.0 - math.exp(-t_stop / T))
                    w, t = 0.0, t + t_stop
                    continue
            e = math.exp(-dt / T)
            th += w_inf * dt + (w - w_inf) * T * (1.0 - e)
            w, t = w_inf + (w - w_inf) * e, period
        TH.append(th)
        W.append(w)
    return TH, W, breaks


def joint_stepper(dt: float = DT, viscous_at: str = "midpoint") -> StickSlip:
    """The stepper on one revolute joint about z carrying J (no loop closure: 1 DOF)."""
    model = pin.Model()
    jid = model.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "a")
    model.appendBodyToJoint(jid, pin.Inertia(1.0, np.zeros(3), np.diag([1.0, 1.0, J])), pin.SE3.Identity())
    data = model.createData()
    cms, cds = pin.StdVec_RigidConstraintModel(), pin.StdVec_RigidConstraintData()
    pin.initConstraintDynamics(model, data, cms, cds)
    prox = pin.ProximalSettings(1e-12, 1e-12, 20)
    element = JointFriction(0, C, S, FV)
    return StickSlip(model, data, cms, cds, prox, [element], [0], dt, round(PERIOD / dt), 1, viscous_at)


def run_joint(torques: np.ndarray, **kwargs) -> tuple[np.ndarray, np.ndarray, list, StickSlip]:
    st = joint_stepper(**kwargs)
    q, v = np.zeros(1), np.zeros(1)
    TH, W, F = [0.0], [0.0], []
    for tau in torques:
        q, v, f = st.advance(q, v, (float(tau),))
        TH.append(float(q[0]))
        W.append(float(v[0]))
        F.append(f[0])
    return np.array(TH), np.array(W), F, st


@pytest.mark.parametrize("tau", [C + 0.99 * S, C - 0.99 * S, 0.0, C])
def test_a_held_joint_does_not_move_at_all(tau: float) -> None:
    """|tau - d| < fs for 1 s: the angle and the rate stay exactly 0 (not small), and the friction
    reported is the torque that holds the joint, tau itself."""
    TH, W, F, st = run_joint(np.full(500, tau))
    assert np.all(TH == 0.0) and np.all(W == 0.0)
    assert st.counts["locked_periods"] == 500  # tested once per torque, the period skipped
    np.testing.assert_allclose(F, tau, rtol=0, atol=1e-15)


def ramp_torques() -> np.ndarray:
    """Up at 1 N m/s from the offset (tau - d > fs from t = 0.5011 s on the continuous ramp), down
    at 1.5 N m/s from t = 0.8 s (the joint stops and sticks), floor d - 0.3 N m; held per period."""
    t = np.arange(800) * PERIOD
    tau = C + 1.0 * t - 0.0011
    tau[400:] = C + 0.6 - 1.5 * (t[400:] - t[400])
    return np.maximum(tau, C - 0.3)


def test_breakaway_at_the_analytic_time() -> None:
    """Under the ramp the joint breaks away in the first period whose held torque exceeds
    d + fs (k* T = 0.502 s, the continuous ramp's 0.5011 s rounded up to the staircase): not a
    bit of motion up to its start, motion within it."""
    tau = ramp_torques()
    TH, _, _, _ = run_joint(tau)
    k_star = int(np.argmax(tau - C > S))
    assert k_star * PERIOD == pytest.approx(0.502)
    assert 0.0 <= k_star * PERIOD - (S + 0.0011) < PERIOD
    assert np.all(TH[: k_star + 1] == 0.0)
    assert TH[k_star + 1] > 0.0
    _, _, breaks = single_joint_exact(tau)
    assert breaks[0] == pytest.approx(k_star * PERIOD, abs=1e-12)


@pytest.mark.parametrize(("viscous_at", "tol"), [("midpoint", 5e-7), ("start", 1e-4)])
def test_slip_phase_matches_the_closed_form(viscous_at: str, tol: float) -> None:
    """Slip, stop and stick again under the ramp, against the closed form: over the slip of
    0.046 rad the error is measured 1.7e-7 rad with the mid-step viscous prediction, 5.2e-5 rad
    with the viscous term at the step's start (the regularized plant's form, first order:
    h fv / J = 1 % of the rate per step); the stop is exact too: the same periods end frozen,
    bit for bit."""
    tau = ramp_torques()
    TH, W, _, _ = run_joint(tau, viscous_at=viscous_at)
    TH_x, W_x, _ = single_joint_exact(tau)
    assert np.max(np.abs(TH)) > 0.04  # [rad]: a real slip
    assert np.max(np.abs(TH - np.array(TH_x))) < tol
    assert np.max(np.abs(W - np.array(W_x))) < 50.0 * tol  # [rad/s]; measured 9e-6, 4e-4
    frozen, frozen_x = np.diff(TH) == 0.0, np.diff(TH_x) == 0.0
    assert np.array_equal(frozen, frozen_x)
    assert frozen[-100:].all()


@pytest.mark.parametrize(("viscous_at", "order"), [("midpoint", 2), ("start", 1)])
def test_slip_error_order(viscous_at: str, order: int) -> None:
    """Halving the step divides the error against the closed form by 2^order: the viscous term at
    the start rate is first order; the mid-step prediction makes this case (no other
    rate-dependent force, two transitions) second order (measured ratios 2.0 and 4.0)."""
    tau = ramp_torques()
    TH_x, _, _ = single_joint_exact(tau)
    errors = [
        np.max(np.abs(run_joint(tau, dt=dt, viscous_at=viscous_at)[0] - TH_x)) for dt in (0.5e-3, 0.25e-3)
    ]
    assert 0.8 * 2**order < errors[0] / errors[1] < 1.25 * 2**order


# ------------------------------------------------------------------------------ (b) the GPM2002 at rest
def idle(t: float, theta_a: np.ndarray) -> tuple[float, float, float]:
    return (0.0, 0.0, 0.0)


def test_zero_commands_from_rest_do_not_move_the_mechanism(robot: gpm.Robot) -> None:
    """1 s of zero commands from rest at (0.2165, 0.25) m: every offset d of Table 2 is within its
    fs, so the real machine stays still; the plant moves by exactly 0 rad (the issue asks < 1e-9),
    where the regularized law creeps (1.2e-3 rad, 184 um at the end effector, in the issue)."""
    res = simulate(robot, idle, 1.0, p0=P0)
    assert np.max(np.abs(res.theta - res.theta[0])) < 1e-9
    assert np.all(res.theta == res.theta[0]) and np.all(res.dtheta == 0.0)  # exactly
    creep = simulate(robot, idle, 1.0, p0=P0, plant=PlantParams(friction_law="regularized"))
    assert np.max(np.abs(creep.theta - creep.theta[0])) > 1e-4


def motion_rows(robot: gpm.Robot) -> np.ndarray:
    """G_a (3, 2) at P0 from the closed form (A G = 0, an independent route from gpm's)."""
    return cf.velocity_map(robot.params, cf.ik(robot.params, P0))[:3]


def boxes() -> tuple[np.ndarray, np.ndarray]:
    """Table 2's holding boxes d -+ fs [N m], from its rows d + fs, d - fs restated here."""
    return np.array([-923.6, -567.8, -651.6]) / K, np.array([625.4, 392.6, 417.8]) / K


def holding_limit(robot: gpm.Robot, direction: np.ndarray) -> float:
    """The largest lam with lam * direction [N m] held at rest: f in the boxes with
    G_a^T (lam direction - f) = 0 (a linear program, scipy's HiGHS)."""
    Ga = motion_rows(robot)
    lo, hi = boxes()
    A = np.hstack([(Ga.T @ direction)[:, None], -Ga.T])
    bounds = [(0, None), *zip(lo, hi, strict=True)]
    res = linprog(np.array([-1.0, 0, 0, 0]), A_eq=A, b_eq=np.zeros(2), bounds=bounds, method="highs")
    assert res.status == 0
    return float(res.x[0])


@pytest.mark.parametrize("direction", [(1.0, 0.0, 0.0), (0.0, -1.0, 0.0), (0.3, 0.5, -0.8)])
def test_moves_once_the_command_exceeds_static_friction(robot: gpm.Robot, direction) -> None:
    """Constant commands at 0.999 of the linear program's holding limit: not a bit of motion in
    0.1 s; at 1.001 of it, motion (the decision is exact at rest: no band, no tolerance)."""
    u = np.asarray(direction) / np.linalg.norm(direction)
    lam = holding_limit(robot, u)
    for factor, moves in ((0.999, False), (1.001, True)):
        command = tuple(factor * lam * u * K)
        res = simulate(robot, lambda t, y, c=command: c, 0.1, p0=P0)
        assert (np.max(np.abs(res.theta - res.theta[0])) > 0.0) == moves


def test_internal_preload_is_held_and_the_holding_torques_balance(robot: gpm.Robot) -> None:
    """Torques of about 2 N m along the internal-force direction n (G_a^T n = 0) plus a little:
    held exactly for 1 s; the friction reported lies in the boxes and balances the commands on
    the motion space, G_a^T (tau - f) = 0, to the accuracy of the constrained inverse inertia."""
    Ga = motion_rows(robot)
    n = np.linalg.svd(Ga.T)[2][-1]
    tau = 3.0 * n + np.array([0.1, -0.05, 0.05])
    res = simulate(robot, lambda t, y: tuple(tau * K), 1.0, p0=P0)
    assert np.all(res.theta == res.theta[0])
    lo, hi = boxes()
    f = res.friction
    assert np.all(f >= lo - 1e-12) and np.all(f <= hi + 1e-12)
    np.testing.assert_allclose((res.tau - f) @ Ga, 0.0, rtol=0, atol=1e-9)


# ------------------------------------------------------------------------------ (c) no Coulomb
FS0 = Friction(fv=gpm.TABLE2.fv, fs=(0.0, 0.0, 0.0), d=gpm.TABLE2.d)


class Replay:
    """Open loop: the commands [counts] of a recorded run, period by period."""

    def __init__(self, command: np.ndarray) -> None:
        self.command = [tuple(u) for u in np.asarray(command).tolist()]

    def __call__(self, t: float, theta_a: np.ndarray) -> tuple:
        return self.command[min(round(t / PERIOD), len(self.command) - 1)]


def test_without_coulomb_the_exact_plant_is_the_regularized_one(robot: gpm.Robot) -> None:
    """fs = 0 (viscous and offsets kept), the paper's PD's commands on line-0.5 replayed: with the
    viscous term at the step's start the exact plant is the regularized one (same scheme, same
    arithmetic: measured equal bit for bit); with the default mid-step prediction it differs by
    less than the regularized plant's own first-order error, its Richardson estimate against
    dt / 2 (measured 138 um against 143 um: the prediction removes most of that error)."""
    from controllers import PD

    traj = gpm.preset("line-0.5")
    plant = PlantParams(friction=FS0, friction_law="regularized")
    closed = simulate(robot, PD(traj, robot), traj.duration, p0=traj.p[0], plant=plant)
    replay = Replay(closed.applied_command)

    def run(**kw) -> gpm.SimulationResult:
        return simulate(robot, replay, traj.duration, p0=traj.p[0], plant=PlantParams(friction=FS0, **kw))

    reg, start, mid = run(friction_law="regularized"), run(viscous_at="start"), run()
    assert np.max(np.abs(start.theta - reg.theta)) < 1e-12
    assert np.max(np.abs(start.dtheta - reg.dtheta)) < 1e-10
    own = 2.0 * np.max(np.linalg.norm(reg.p - run(friction_law="regularized", dt=0.25e-3).p, axis=1))
    assert own > 1e-5  # [m]: a real error to compare with
    assert np.max(np.linalg.norm(mid.p - reg.p, axis=1)) < 1.2 * own


# ------------------------------------------------------------------------------ parameters
@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"friction_law": "smooth"}, r"friction_law='smooth' must be one of \('exact', 'regularized'\)"),
        ({"viscous_at": "end"}, r"viscous_at='end' must be one of \('midpoint', 'start'\)"),
        ({"passive_coulomb": (0.0, -0.1, 0.0)}, r"passive_coulomb=\(0\.0, -0\.1, 0\.0\) must be 3 finite"),
        ({"passive_coulomb": (0.1, 0.1)}, r"passive_coulomb=.* must be 3 finite values >= 0 \[N m\]"),
        ({"integrator": "rk4"}, r"integrator='rk4' cannot integrate the exact dry friction"),
        ({"integrator": "rk4", "friction": Friction.none(), "passive_coulomb": (0.1, 0, 0)}, r"rk4"),
    ],
)
def test_bad_friction_parameters(kwargs: dict, match: str) -> None:
    with pytest.raises(gpm.ParameterError, match=match):
        PlantParams(**kwargs)


def test_rk4_takes_the_exact_law_without_coulomb_friction() -> None:
    assert PlantParams(integrator="rk4", friction=Friction.none()).friction_law == "exact"
    assert PlantParams(integrator="rk4", friction_law="regularized").has_coulomb
