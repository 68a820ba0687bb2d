"""The plant's integrator: constrained forward dynamics of the closed chain, stepped in time.

Integration: plant step ``dt`` = h [s], a divisor of the board's control period (2 ms);
zero-order hold of the commands over each period. ``integrator``:

- "euler" (default): Stormer-Verlet in its drift-kick-drift (position Verlet) form, one
  ``pin.constraintDynamics`` per step: q_m = q + h v / 2; v' = v + h a(q_m, v);
  q' = q_m + h v' / 2. So q' = q + h (v + v') / 2, the trapezoid, exact for a constant
  acceleration over the step; the half drifts of consecutive steps are merged (one BLAS call per
  update, the cost of semi-implicit Euler). First order, since the velocity-dependent forces
  (Coriolis, friction) are taken at the step's start v.

  *Choice* (review of the identification bias): semi-implicit Euler (v' = v + h a(q, v),
  q' = q + h v') made the sampled angles lead the zero-order-hold command by h / 2: from rest
  under a constant torque its displacement over RK4's was 1.25, 1.125, 1.05 after 1, 2, 5
  control periods (now 1 + 3e-7, 6e-7, 1.4e-6), and the paper-method k of ``gpm identify``
  came out -0.85 % (circle) and -1.01 % (excitation) off (now -0.34 % and -0.49 %; "rk4" about
  +0.2 % and +0.05 %; the rest of the gap is the first-order velocity error, -0.06 % on the
  circle at dt = 0.25 ms). The plain trapezoid with a(q, v) (explicit Euler in v) was tried and
  refused: same k errors and |H| 50x smaller, but not symplectic: its free-motion energy grew
  steadily, +5.6 % and +8.0 % over 2 s at 0.6 m/s and 0.5 ms. Drift-kick-drift keeps semi-
  implicit Euler's energy behaviour (relative error within 1.6e-3 and 2.2e-3 over those 2 s,
  2.4e-3 before, O(h)) and cuts the error against the closed-form integration 6x (6.3e-5 rad
  over 1 s of open-loop torques).
- "rk4": classical Runge-Kutta (4 solves per step), for reference accuracy and energy.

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
alpha = 1, beta = 3/2. The error then stays at one step's local error, O(h^2 |dA v|):
measured at 0.5 ms under the paper's PD, |H| <= 7e-8 m on the 0.2 m/s presets and 4.4e-7 m on
the 0.5 m/s ones (5.6e-8 and 3.5e-7 m with semi-implicit Euler), against 2e-4 to 9e-4 m
without drift control; with "rk4" (gentler default gains) |H| stays below 1e-10 m.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from scipy.linalg.blas import daxpy

from gpm.errors import ParameterError
from gpm.plant import PlantParams

if TYPE_CHECKING:
    from gpm.robot import Robot


def friction_stiffness(robot: Robot, plant: PlantParams, theta: np.ndarray) -> float:
    """dt lambda_max(S^1/2 K_q S^1/2) at theta (6,) [rad], dimensionless; explicit friction is
    monotone (no chatter) while it is < 1.

    K = M^-1 - M^-1 A^T (A M^-1 A^T)^-1 A M^-1 is the constrained inverse inertia (a = K tau on
    the constraint manifold, eqs 15 and 20), K_q = T K T^T in Pinocchio coordinates, S the
    diagonal of friction slopes on q (active angles, elbows' relative angles).
    """
    K = np.linalg.solve(robot.mass_matrix(theta), robot.projector(theta))  # M^-1 P, P of eq 22
    Kq = robot.T @ K @ robot.T.T
    slopes = plant.friction_slopes()
    s = np.zeros(6)
    ia, ib = robot.ia, robot.ib
    s[ia], s[ib] = slopes[:3], slopes[3:]
    r = np.sqrt(s)
    return plant.dt * float(np.max(np.linalg.eigvalsh(r[:, None] * Kq * r[None, :])))


def check_friction_stiffness(robot: Robot, plant: PlantParams, theta: np.ndarray) -> None:
    """:class:`ParameterError` unless :func:`friction_stiffness` < 1 at theta (6,) [rad].

    One pose only (``simulate`` checks the initial one); the margin elsewhere is not checked:
    with Table 2 friction, v_c = 0.01 rad/s and dt = 0.5 ms, dt lambda_max is at most 0.41
    along the four presets and 0.61 over 300 random poses keeping every |sin(tb_i - ta_i)| >= 0.1.
    """
    stiffness = friction_stiffness(robot, plant, theta)
    slopes = plant.friction_slopes()
    if stiffness >= 1.0:
        raise ParameterError(
            f"friction too stiff for the explicit plant step: dt * lambda_max = {stiffness:.3g} >= 1 "
            f"(dt={plant.dt} s, steepest slope {slopes.max():.4g} N m s/rad); raise "
            f"coulomb_velocity={plant.coulomb_velocity} rad/s or lower dt"
        )


class Integrator:
    """The plant's dynamics for one run (module docstring): Pinocchio buffers of its own, copies
    of the loop closures that carry the Baumgarte gains (the robot's models stay untouched), and
    ``advance(q, v, tm, tau) -> (q, v, friction)``, one control period under held motor torques
    tm (3,) [N m], friction [N m] at the period's start; q, v in Pinocchio coordinates."""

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
        b = plant.board
        f = plant.friction
        self.d = b.to_torque(f.d).tolist()  # [N m]
        self.fs = b.to_torque(f.fs).tolist()  # [N m]
        self.fv = b.to_torque(f.fv).tolist()  # [N m s/rad]
        self.cp = list(plant.passive_viscous)
        vc = plant.coulomb_velocity
        self.advance = self._advance_euler if plant.integrator == "euler" else self._advance_rk4
        self._hot = (  # everything the Euler loop reads, bound once
            pin.constraintDynamics, self.model, self.data, self.cmodels, self.cdatas, self.prox,
            plant.dt, (plant.dt,) * (plant.substeps - 1) + (0.5 * plant.dt,), vc, 1.0 / vc, self.model.nv,
            *self.ia, *self.ib,
            *self.d, *self.fs, *self.fv, *self.cp, max(self.cp) > 0,
        )  # fmt: skip

    def accel(self, q: np.ndarray, v: np.ndarray, tm: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """a (6,) [rad/s^2] under motor torques tm (3,) [N m] and friction at v (generic path)."""
        plant = self.plant
        va = v[self.ia]
        tau[self.ia] = tm - plant.friction_torque(va)
        tau[self.ib] = -np.asarray(self.cp) * v[self.ib]
        return pin.constraintDynamics(self.model, self.data, q, v, tau, self.cmodels, self.cdatas, self.prox)

    def _advance_euler(self, q: np.ndarray, v: np.ndarray, tm: tuple, tau: np.ndarray) -> tuple:
        """One control period of "euler" (drift-kick-drift): q += dt v / 2; v += dt a(q, v);
        q += dt v / 2, the half drifts between two kicks merged into one.

        Friction (eq 23, regularized) is evaluated on scalars at every step. Returns (q, v, the
        friction [N m] at the start of the period). Hot loop: the updates are BLAS daxpy calls
        (y += c x, in place on contiguous arrays: about 0.15 us each against 0.35 us per ufunc;
        positional arguments, daxpy(x, y, n, c): keywords cost 0.07 us more).
        """
        (cd, model, data, cms, cds, prox, dt, drifts, vc, ivc, nv, i0, i1, i2, j0, j1, j2, d0, d1, d2,
         s0, s1, s2, w0, w1, w2, c0, c1, c2, damped) = self._hot  # fmt: skip
        b0, b1, b2 = tm[0] - d0, tm[1] - d1, tm[2] - d2
        first = None
        q = daxpy(v, q, nv, 0.5 * dt)  # drift to the first midpoint
        for drift in drifts:  # dt, ..., dt, dt / 2: two half drifts merged between kicks
            vl = v.tolist()
            x0, x1, x2 = vl[i0], vl[i1], vl[i2]
            # eq 23 / k with sign() regularized to clip(x / v_c, -1, 1)
            f0 = s0 * (x0 * ivc if -vc < x0 < vc else (1.0 if x0 > 0.0 else -1.0)) + w0 * x0
            f1 = s1 * (x1 * ivc if -vc < x1 < vc else (1.0 if x1 > 0.0 else -1.0)) + w1 * x1
            f2 = s2 * (x2 * ivc if -vc < x2 < vc else (1.0 if x2 > 0.0 else -1.0)) + w2 * x2
            tau[i0] = b0 - f0
            tau[i1] = b1 - f1
            tau[i2] = b2 - f2
            if damped:
                tau[j0] = -c0 * vl[j0]
                tau[j1] = -c1 * vl[j1]
                tau[j2] = -c2 * vl[j2]
            if first is None:
                first = (d0 + f0, d1 + f1, d2 + f2)
            v = daxpy(cd(model, data, q, v, tau, cms, cds, prox), v, nv, dt)  # kick at the midpoint
            q = daxpy(v, q, nv, drift)
        return q, v, first

    def _advance_rk4(self, q: np.ndarray, v: np.ndarray, tm: tuple, tau: np.ndarray) -> tuple:
        """One control period of classical RK4 on (q, v), in place; returns (q, v, the friction
        [N m] at the start of the period)."""
        dt = self.plant.dt
        tm = np.asarray(tm)
        first = self.plant.friction_torque(v[self.ia])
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
