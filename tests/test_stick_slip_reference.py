"""The exact-friction plant against an independent event-driven integration of the same law.

The reference (:mod:`event_driven`: the closed form of SPEC.md in chain charts, scipy DOP853 with
events at every stop, breakaway and lock, linear programs for the lock; no Pinocchio, no gpm
dynamics, its own error about 1e-15 m) and the plant (0.5 ms time stepping) run the same law from
the same state. The scale of the comparison: one encoder count is 4.8e-5 rad, 12 um at the end
effector (l = 0.244 m); the paper's tracking errors are 0.1 to 1.2 mm.
"""

from __future__ import annotations

import numpy as np
import pytest
from event_driven import ElementSpec, EventDrivenReference

import gpm
from controllers import PD
from gpm import PlantParams, simulate
from gpm.integrator import Integrator

K = 1481.6  # Table 2 [counts/(N m)]
FV = np.array([1425.5, 2363.1, 1947.0]) / K  # Table 2 rows, restated in N m, N m s/rad
UP, LO = np.array([625.4, 392.6, 417.8]) / K, np.array([-923.6, -567.8, -651.6]) / K
FS, D = (UP - LO) / 2, (UP + LO) / 2


def reference(coulomb=(0.0, 0.0, 0.0), viscous=(0.0, 0.0, 0.0)) -> EventDrivenReference:
    els = [ElementSpec("a", i, float(D[i]), float(FS[i]), float(FV[i])) for i in range(3)]
    # ElementSpec(kind, chain, centre c, Coulomb s, viscous k); an elbow has no offset
    els += [ElementSpec("e", i, 0.0, coulomb[i], viscous[i]) for i in range(3) if coulomb[i] or viscous[i]]
    return EventDrivenReference(gpm.GPM2002, els)


def tips(ref: EventDrivenReference, theta: np.ndarray) -> np.ndarray:
    return np.array([ref.cc.tip(th) for th in theta])


def closed_loop(robot: gpm.Robot, name: str, plant: PlantParams, ref: EventDrivenReference) -> tuple:
    """The paper's PD on exact angles, closed loop on the plant and on the reference: (max |dp| [m]
    over the control instants, the plant's run, the reference's modes at the period ends)."""
    traj = gpm.preset(name)
    ctl = PD(traj, robot, plant.board)
    res = simulate(robot, ctl, traj.duration, p0=traj.p[0], plant=plant)
    lim = plant.command_limit

    def torque(t: float, theta_a: np.ndarray) -> np.ndarray:
        return np.clip(np.asarray(ctl(t, np.asarray(theta_a, float)), float), -lim, lim) / K

    ctl.reset()
    n = len(res.t) - 1
    theta, _, modes = ref.run(res.theta[0], np.zeros((n, 3)), plant.period, controller=torque)
    return float(np.max(np.linalg.norm(res.p - tips(ref, theta), axis=1))), res, modes


EXACT_ANGLES = PlantParams(encoder_counts=None)


@pytest.mark.parametrize(("name", "measured_um"), [("line-0.5", 0.94), ("circle-0.2", 0.072)])
def test_closed_loop_agrees_with_the_event_driven_reference(robot, name: str, measured_um: float) -> None:
    """Closed loop, the end-effector paths agree to 3 um (a quarter of an encoder count; measured
    0.94 um on line-0.5, 0.072 um on circle-0.2, 6.85 s with 24 locked periods and 170 with a
    joint stuck): the difference is the plant's first-order step error (it halves with dt,
    next test), which the feedback keeps from accumulating. The same periods end at rest."""
    err, res, modes = closed_loop(robot, name, EXACT_ANGLES, reference())
    assert err < 3e-6
    assert err < 3.0 * measured_um * 1e-6
    locked = np.array([m == "locked" for m in modes])
    assert locked.sum() >= 2  # the run starts (and the line ends) at rest
    assert np.all(res.dtheta[1:][locked] == 0.0)


class Replay:
    """Open loop: held torques [N m] as commands [counts], period by period."""

    def __init__(self, torques: np.ndarray, period: float) -> None:
        self.command = [tuple(u) for u in (np.asarray(torques) * K).tolist()]
        self.period = period

    def __call__(self, t: float, theta_a: np.ndarray) -> tuple:
        return self.command[min(round(t / self.period), len(self.command) - 1)]


def test_open_loop_difference_is_the_first_order_step_error(robot) -> None:
    """The closed loop's torques on line-0.5 replayed open loop on both: 7.9 um at 0.5 ms (below
    one encoder count), 4.0 um at 0.25 ms: the ratio 2 of a first-order error, so the difference
    is the plant's discretisation, not a different law (the regularized plant is 309 um away)."""
    traj = gpm.preset("line-0.5")
    ref = reference()
    _, res, _ = closed_loop(robot, "line-0.5", EXACT_ANGLES, ref)
    torques = res.tau[:-1]
    theta, _, _ = ref.run(res.theta[0], torques, EXACT_ANGLES.period)
    p_ref = tips(ref, theta)
    errors = []
    for dt in (0.5e-3, 0.25e-3):
        run = simulate(robot, Replay(torques, 2e-3), traj.duration, p0=traj.p[0], plant=PlantParams(dt=dt))
        errors.append(float(np.max(np.linalg.norm(run.p - p_ref, axis=1))))
    assert errors[0] < 12e-6
    assert 1.7 < errors[0] / errors[1] < 2.3


def test_passive_friction_agrees_with_the_reference(robot) -> None:
    """Elbow friction on tb_i - ta_i (Coulomb 0.3 N m, viscous 0.02 / 0 / 0.05 N m s/rad),
    closed loop on line-0.5: the elbows stick on the way (the reference's modes say so) and
    the paths agree to 3 um (measured 0.90 um)."""
    coulomb, viscous = (0.3, 0.3, 0.3), (0.02, 0.0, 0.05)
    plant = PlantParams(encoder_counts=None, passive_coulomb=coulomb, passive_viscous=viscous)
    ref = reference(coulomb, viscous)
    err, res, modes = closed_loop(robot, "line-0.5", plant, ref)
    assert "stuck" in modes
    assert np.any(res.passive_friction != 0.0)
    assert err < 3e-6


def test_a_stuck_elbow_keeps_its_angle_exactly(robot) -> None:
    """5 N m of Coulomb friction on elbow 1 and 1.5 N m on motor 1: chain 1 turns as one rigid
    link about A1, its elbow's relative angle does not change at all (Pinocchio's coordinate
    q[ib] is that angle) while the mechanism moves by 0.05 rad; the reference agrees to 1e-6 m
    (measured 0.05 um)."""
    coulomb = (5.0, 0.0, 0.0)
    plant = PlantParams(passive_coulomb=coulomb)
    integ = Integrator(robot, plant)
    theta0 = robot.inverse_kinematics([0.2165, 0.25])
    q, v = robot.to_q(theta0), np.zeros(6)
    tm = (1.5, 0.0, 0.0)
    Q = [q.copy()]
    for _ in range(150):
        q, v, _ = integ.advance(q, v, tm, np.zeros(6))
        Q.append(q.copy())
        assert v[robot.ib[0]] == 0.0
    Q = np.array(Q)
    assert np.all(Q[:, robot.ib[0]] == Q[0, robot.ib[0]])
    assert np.max(np.abs(Q[-1] - Q[0])) > 5e-2
    ref = reference(coulomb)
    theta, _, _ = ref.run(theta0, np.tile(tm, (150, 1)), plant.period)
    p = np.array([robot.end_effector(robot.from_q(x)) for x in Q])
    assert np.max(np.linalg.norm(p - tips(ref, theta), axis=1)) < 1e-6
