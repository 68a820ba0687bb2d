"""The plant's integrator: constrained forward dynamics of the closed chain, stepped in time.

Integration: plant step ``dt`` = h [s], a divisor of the board's control period (2 ms);
zero-order hold of the commands over each period. ``integrator``:

- "euler" (default): Stormer-Verlet in its drift-kick-drift (position Verlet) form, one
  ``pin.constraintDynamics`` per step: q_m = q + h v / 2; v' = v + h a(q_m, v);
  q' = q_m + h v' / 2. So q' = q + h (v + v') / 2, the trapezoid, exact for a constant
  acceleration over the step; the half drifts of consecutive steps are merged (one BLAS call per
  update, the cost of semi-implicit Euler). First order, since the velocity-dependent forces
  (Coriolis, friction) are taken at the step's start v.

  *Choice*: semi-implicit Euler (v' = v + h a(q, v), q' = q + h v') would sample the angles
  h / 2 ahead of the zero-order-hold command (a bias of the identification of k), and the plain
  trapezoid with a(q, v) is not symplectic (its free-motion energy grows); drift-kick-drift
  keeps semi-implicit Euler's bounded O(h) energy error without the lead.
- "rk4": classical Runge-Kutta (4 solves per step), for reference accuracy and energy.

Friction (``PlantParams.friction_law``): with "exact" (default) the "euler" scheme's kick takes
the Coulomb impulses implicitly and exactly, :class:`gpm.stick_slip.StickSlip`, which this module
builds and hands its Pinocchio buffers; with "regularized" every friction torque is explicit,
eq 23 with the band ``coulomb_velocity`` (:meth:`Integrator._advance_euler`). "rk4" takes the
friction explicitly (a smooth law only: no Coulomb friction under "exact", checked by
:class:`gpm.PlantParams`).

Drift control: Baumgarte stabilization (Baumgarte 1972) on the two loop closures, in the
constraint-acceleration equation A a + dA v = -Kp H - Kd A v (eq 18 differentiated twice),
applied at the point (q_m, v) where the acceleration is evaluated. Linearized closure error
e = H, rate r = A v, x = (e, h r), alpha = h^2 Kp, beta = h Kd: e_m = e + h r / 2,
h r' = h r - alpha e_m - beta h r, e' = e_m + h r' / 2, i.e.
x' = [[1 - alpha/2, 1 - alpha/4 - beta/2], [-alpha, 1 - alpha/2 - beta]] x,
trace 2 - alpha - beta, determinant 1 - beta. Both vanish, and the matrix is nilpotent (any
closure error is gone after two steps: deadbeat), for alpha = beta = 1: default gains
Kp = 1/h^2, Kd = 1/h, as for semi-implicit Euler (whose matrix [[1 - alpha, 1 - beta],
[-alpha, 1 - beta]] has the same deadbeat point); for the plain trapezoid it would have been
alpha = 1, beta = 3/2. The error then stays at one step's local error, O(h^2 |dA v|) (the
tests bound it along the presets); "rk4" uses gentler gains (:attr:`gpm.PlantParams.baumgarte_gains`).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from scipy.linalg.blas import daxpy

from gpm.errors import ParameterError
from gpm.friction import JointFriction, friction
from gpm.plant import PlantParams
from gpm.robot import CONSTRAINT_ROWS, Robot
from gpm.stick_slip import StickSlip


def friction_stiffness(robot: Robot, plant: PlantParams, theta: np.ndarray) -> float:
    """dt lambda_max(S^1/2 K_q S^1/2) at theta (6,) [rad], dimensionless; explicit friction is
    monotone (no chatter) while it is < 1.

    K = M^-1 - M^-1 A^T (A M^-1 A^T)^-1 A M^-1 is the constrained inverse inertia (a = K tau on
    the constraint manifold, eqs 15 and 20), K_q = T K T^T in Pinocchio coordinates, S the
    diagonal of friction slopes on q (active angles, elbows' relative angles).
    """
    Kq = robot.constrained_inverse_inertia(theta, pinocchio=True)
    slopes = plant.friction_slopes()
    s = np.zeros(6)
    s[robot.ia], s[robot.ib] = slopes[:3], slopes[3:]
    r = np.sqrt(s)
    return plant.dt * float(np.max(np.linalg.eigvalsh(r[:, None] * Kq * r[None, :])))


def check_friction_stiffness(robot: Robot, plant: PlantParams, theta: np.ndarray) -> None:
    """:class:`ParameterError` unless :func:`friction_stiffness` < 1 at theta (6,) [rad].

    One pose only (``simulate`` checks the initial one); the margin elsewhere is not checked:
    with Table 2 friction, v_c = 0.01 rad/s and dt = 0.5 ms, the regularized law's dt lambda_max
    is at most 0.41 along the four presets and 0.61 over 300 random poses keeping every
    |sin(tb_i - ta_i)| >= 0.1. The exact law steps only the viscous terms explicitly (its Coulomb
    part is implicit): Table 2's fv give dt lambda_max = 0.0095 at (0.2165, 0.25) m. The bound 1 is the
    stability limit of the exact law's mid-step viscous prediction (a two-step Adams-Bashforth
    form, stable for dt lambda < 1).
    """
    stiffness = friction_stiffness(robot, plant, theta)
    slopes = plant.friction_slopes()
    if stiffness >= 1.0:
        remedy = (
            f"raise coulomb_velocity={plant.coulomb_velocity} rad/s or lower dt"
            if plant.friction_law == "regularized"
            else "lower the viscous coefficients or dt"
        )
        raise ParameterError(
            f"friction too stiff for the explicit plant step: dt * lambda_max = {stiffness:.3g} >= 1 "
            f"(dt={plant.dt} s, steepest slope {slopes.max():.4g} N m s/rad); {remedy}",
            name="coulomb_velocity" if plant.friction_law == "regularized" else "dt",
            value=plant.coulomb_velocity if plant.friction_law == "regularized" else plant.dt,
            expected=f"dt lambda_max < 1 (now {stiffness:.3g})",
        )


class Integrator:
    """The plant's dynamics for one run (module docstring): Pinocchio buffers of its own, copies
    of the loop closures that carry the Baumgarte gains (the robot's models stay untouched), and
    ``advance(q, v, tm, tau) -> (q, v, friction)``, one control period under held motor torques
    tm (3,) [N m]; q, v in Pinocchio coordinates. The friction (6,) [N m] is that at the period's
    start, of the active joints (eq 23) then of the elbows (on their relative rates); under the
    exact law a stuck joint's is the torque that holds it (:mod:`gpm.stick_slip`)."""

    def __init__(self, robot: Robot, plant: PlantParams) -> None:
        self.model = robot.model
        self.data = robot.model.createData()
        kp, kd = plant.baumgarte_gains
        self.cmodels = pin.StdVec_RigidConstraintModel()
        self.cdatas = pin.StdVec_RigidConstraintData()
        for cm in robot.constraint_models:
            c = pin.RigidConstraintModel(cm)
            c.setBaumgarteCorrectorParameters(pin.BaumgarteCorrectorParameters(kp, kd))
            self.cmodels.append(c)
        for c in self.cmodels:
            self.cdatas.append(c.createData())
        pin.initConstraintDynamics(self.model, self.data, self.cmodels, self.cdatas)
        ps = robot.prox_settings  # a copy: the solver writes its iteration counts into it
        self.prox = pin.ProximalSettings(ps.absolute_accuracy, ps.relative_accuracy, ps.mu, ps.max_iter)
        # a torque tau_a on ta_i (tb_i free) is tau_q[ia[i]] = tau_a, tau_q[ib[i]] = 0 (tau = T^T tau_q)
        self.ia, self.ib = robot.ia, robot.ib
        self.plant = plant
        self.active = tuple(
            JointFriction(i, *law) for i, law in zip(self.ia, plant.friction.in_si(plant.board), strict=True)
        )
        # the elbows' friction acts on their relative rate, q's own coordinate (gpm.robot)
        self.passive = tuple(
            JointFriction(j, 0.0, fs, fv)
            for j, fs, fv in zip(self.ib, plant.passive_coulomb, plant.passive_viscous, strict=True)
            if fs > 0.0 or fv > 0.0
        )
        self.band = plant.coulomb_band
        self.drifts = (plant.dt,) * (plant.substeps - 1) + (0.5 * plant.dt,)
        self.stick_slip: StickSlip | None = None
        if plant.integrator == "rk4":
            self.advance = self._advance_rk4
        elif plant.friction_law == "regularized":
            self.advance = self._advance_euler
        else:
            self.stick_slip = StickSlip(
                self.model, self.data, self.cmodels, self.cdatas, self.prox, self.active + self.passive,
                self.ia, plant.dt, plant.substeps, dof=self.model.nv - len(CONSTRAINT_ROWS),
                viscous_at=plant.viscous_at, report=[*self.ia, *self.ib],
            )  # fmt: skip
            self.advance = self.stick_slip.advance

    def friction_torques(self, v: list[float], tau: np.ndarray) -> tuple[float, ...]:
        """Write -f of eq 23 (the law's band) of every joint at velocities v (Pinocchio's, a
        list) into tau [N m]; returns f (6,) [N m], active joints then elbows (explicit laws)."""
        band = self.band
        f = [0.0] * 6
        for k, (i, d, fs, fv) in enumerate(self.active):
            f[k] = x = friction(v[i], d, fs, fv, band)
            tau[i] = -x
        for j, d, fs, fv in self.passive:
            f[3 + self.ib.index(j)] = x = friction(v[j], d, fs, fv, band)
            tau[j] = -x
        return tuple(f)

    def friction_at(self, q: np.ndarray, v: np.ndarray, tm: tuple) -> tuple[float, ...]:
        """The friction (6,) [N m] that a period starting at (q, v) under held tm [N m] reports."""
        if self.stick_slip is not None:
            return self.stick_slip.friction_at(q, v, tm)
        return self.friction_torques(v.tolist(), np.zeros(self.model.nv))

    def accel(self, q: np.ndarray, v: np.ndarray, tm: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """a (6,) [rad/s^2] under motor torques tm (3,) [N m] and friction at v (RK4's path)."""
        tau[:] = 0.0
        self.friction_torques(v.tolist(), tau)
        tau[self.ia] += tm
        return pin.constraintDynamics(self.model, self.data, q, v, tau, self.cmodels, self.cdatas, self.prox)

    def _advance_euler(self, q: np.ndarray, v: np.ndarray, tm: tuple, tau: np.ndarray) -> tuple:
        """One control period of "euler" (drift-kick-drift): q += dt v / 2; v += dt a(q, v);
        q += dt v / 2, the half drifts between two kicks merged into one.

        Friction (eq 23 regularized, :func:`gpm.friction.friction`) is evaluated at every step.
        Returns (q, v, the friction (6,) [N m] at the start of the period). The updates are BLAS
        daxpy calls (y += c x, in place on contiguous arrays), one ``constraintDynamics`` per step.
        """
        solve, model, data, cms, cds, prox = (
            pin.constraintDynamics, self.model, self.data, self.cmodels, self.cdatas, self.prox,
        )  # fmt: skip
        (i0, d0, s0, w0), (i1, d1, s1, w1), (i2, d2, s2, w2) = self.active
        t0, t1, t2 = tm
        band, passive = self.band, self.passive
        nv, dt = model.nv, self.plant.dt
        first = None
        elbows = self.friction_torques(v.tolist(), tau)[3:] if passive else (0.0, 0.0, 0.0)
        q = daxpy(v, q, nv, 0.5 * dt)  # drift to the first midpoint
        for drift in self.drifts:  # dt, ..., dt, dt / 2: two half drifts merged between kicks
            vl = v.tolist()
            f0 = friction(vl[i0], d0, s0, w0, band)
            f1 = friction(vl[i1], d1, s1, w1, band)
            f2 = friction(vl[i2], d2, s2, w2, band)
            tau[i0], tau[i1], tau[i2] = t0 - f0, t1 - f1, t2 - f2
            for j, d, fs, fv in passive:
                tau[j] = -friction(vl[j], d, fs, fv, band)
            if first is None:
                first = (f0, f1, f2, *elbows)
            v = daxpy(solve(model, data, q, v, tau, cms, cds, prox), v, nv, dt)  # kick at the midpoint
            q = daxpy(v, q, nv, drift)
        return q, v, first

    def _advance_rk4(self, q: np.ndarray, v: np.ndarray, tm: tuple, tau: np.ndarray) -> tuple:
        """One control period of classical RK4 on (q, v), in place; returns (q, v, the friction
        (6,) [N m] at the start of the period)."""
        dt = self.plant.dt
        tm = np.asarray(tm)
        first = self.friction_torques(v.tolist(), tau)
        for _ in range(self.plant.substeps):
            a1 = self.accel(q, v, tm, tau)
            v2 = v + 0.5 * dt * a1
            a2 = self.accel(q + 0.5 * dt * v, v2, tm, tau)
            v3 = v + 0.5 * dt * a2
            a3 = self.accel(q + 0.5 * dt * v2, v3, tm, tau)
            v4 = v + dt * a3
            a4 = self.accel(q + dt * v3, v4, tm, tau)
            q += (dt / 6.0) * (v + 2.0 * v2 + 2.0 * v3 + v4)
            v += (dt / 6.0) * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
        return q, v, first
