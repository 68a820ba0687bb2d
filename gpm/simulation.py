"""Closed-loop simulation of the GPM2002 under a sampled controller (plant: :mod:`gpm.plant`).

Timeline. Control instants t_k = k T, k = 0..N, T the board's period (2 ms) and
N = ceil(duration / T). At t_k the encoders read the active angles, the controller returns the
three commands u_k [counts], and the motors hold clip(u_k) / k over [t_k, t_k+1) (zero-order
hold) while the plant integrates the closed chain at the step dt: M a + C v = tau - f + A^T
lambda with A a + dA v = -Kp H - Kd A v (eqs 15, 18 and Baumgarte's drift control), solved by
Pinocchio's ``constraintDynamics`` in Pinocchio coordinates q = T theta (:mod:`gpm.robot`). The
record holds the state at every t_k and what was read and commanded there; the command at t_N is
computed and recorded but never applied (the run ends at t_N).

The controller is any callable ``controller(t, theta_a) -> u`` (:class:`Controller`): gpm never
imports the ``controllers`` package.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from gpm._validate import as_array
from gpm.errors import InputError, ParameterError
from gpm.plant import PlantParams
from gpm.robot import Robot

if TYPE_CHECKING:
    from gpm.trajectories import Trajectory


class Controller(Protocol):
    """What :func:`simulate` drives: a function of time and measured active angles.

    ``__call__(t, theta_a)`` is called at every control instant t = k T [s] with the encoder
    readings theta_a (3,) [rad] (quantized, a fresh array each call) and returns the three motor
    commands (3,) in board counts, as the real board takes them. If the object also has a
    ``reset()`` method, :func:`simulate` calls it once before the run.
    """

    def __call__(self, t: float, theta_a: np.ndarray) -> npt.ArrayLike: ...


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """A simulated run, sampled at the N + 1 control instants (read-only arrays).

    Attributes:
        t: Control instants (N+1,) [s], t[0] = 0.
        theta: True joint angles (N+1, 6) [rad].
        dtheta: True joint velocities (N+1, 6) [rad/s].
        p: True end-effector point O, tip of chain 1 (N+1, 2) [m] (eq 4).
        theta_a_measured: Encoder readings given to the controller (N+1, 3) [rad].
        command: Commands as returned by the controller (N+1, 3) [counts].
        tau: Motor torques after saturation, held over [t_k, t_k+1) (N+1, 3) [N m].
        friction: Active-joint friction at t_k, eq 23 / k incl. zero drift (N+1, 3) [N m]:
            the joint receives tau - friction.
        constraint_residual: H(theta) of eq 18 (N+1, 4) [m].
        plant: The plant parameters of the run.
    """

    t: np.ndarray
    theta: np.ndarray
    dtheta: np.ndarray
    p: np.ndarray
    theta_a_measured: np.ndarray
    command: np.ndarray
    tau: np.ndarray
    friction: np.ndarray
    constraint_residual: np.ndarray
    plant: PlantParams

    def __post_init__(self) -> None:
        for name in ("t", "theta", "dtheta", "p", "theta_a_measured", "command", "tau", "friction"):
            getattr(self, name).flags.writeable = False
        self.constraint_residual.flags.writeable = False

    @property
    def duration(self) -> float:
        """Simulated time [s]."""
        return float(self.t[-1])

    @property
    def max_constraint_residual(self) -> float:
        """Largest |H_j| over the run [m] (closure drift, eq 18)."""
        return float(np.max(np.abs(self.constraint_residual)))

    def tracking_error(self, reference: Trajectory) -> np.ndarray:
        """p_hat(t_k) - p(t_k) (N+1, 2) [m]: desired minus actual (the sign of eq 30).

        The reference is evaluated by :meth:`Trajectory.sample` (held after its end).
        """
        p_ref, _, _ = reference.sample(self.t)
        return p_ref - self.p

    def rmse(self, reference: Trajectory) -> float:
        """Eq 34: sqrt(mean |p_hat_i - p_i|^2) [m] over the common samples.

        The common samples are the control instants within the reference's span
        [0, reference.duration] (its interpolation points when both share the 2 ms period).
        """
        keep = self.t <= reference.duration + 1e-9 * max(1.0, reference.duration)
        e = self.tracking_error(reference)[keep]
        return float(np.sqrt(np.mean(np.sum(e * e, axis=1))))


def simulate(
    robot: Robot,
    controller: Controller,
    duration: float,
    *,
    theta0: npt.ArrayLike | None = None,
    p0: npt.ArrayLike | None = None,
    dtheta0: npt.ArrayLike | None = None,
    plant: PlantParams | None = None,
    seed: int = 0,
) -> SimulationResult:
    """Simulate the closed chain under ``controller`` for ``duration`` seconds (module docstring).

    Args:
        robot: The true mechanism (geometry and Table 1 inertias); never modified.
        controller: ``controller(t, theta_a_measured) -> commands [counts]`` (:class:`Controller`).
        duration: Simulated time [s], > 0; rounded up to whole control periods.
        theta0: Initial angles (6,) [rad]; must close the loops (|H| <= 1e-6 m, then refined).
        p0: Initial end-effector point (2,) [m] instead (theta0 by eqs 1-4, robot's modes).
        dtheta0: Initial velocities (6,) [rad/s], default rest; must satisfy |A dtheta| <= 1e-6
            m/s, then projected onto A dtheta = 0 in the metric of M.
        plant: Motors, friction, encoders, integrator (default :class:`PlantParams`).
        seed: Seed of every random element (encoder noise).

    Returns:
        The record of the run.

    Raises:
        InputError: bad duration, initial state, or a controller output that is not 3 finite values.
        WorkspaceError: p0 out of reach.  SingularityError: initial pose at a chain singularity.
        ParameterError: the plant's friction is too stiff for its explicit step (see PlantParams).
    """
    plant = PlantParams() if plant is None else plant
    if not isinstance(plant, PlantParams):
        raise InputError(f"plant must be a gpm.PlantParams, got {type(plant).__name__}")
    if not isinstance(robot, Robot):
        raise InputError(f"robot must be a gpm.Robot, got {type(robot).__name__}")
    if not callable(controller):
        raise InputError(f"controller must be callable as controller(t, theta_a), got {controller!r}")
    try:
        duration = float(duration)
    except (TypeError, ValueError) as exc:
        raise InputError(f"duration must be a number of seconds, got {duration!r}") from exc
    if not (math.isfinite(duration) and duration > 0.0):
        raise InputError(f"duration={duration!r} s must be finite and > 0")
    theta, dtheta = _initial_state(robot, theta0, p0, dtheta0)
    _check_friction_stiffness(robot, plant, theta)
    n = max(1, math.ceil(duration / plant.period - 1e-9))
    rng = np.random.default_rng(seed)
    noise = rng.normal(0.0, plant.encoder_noise, (n + 1, 3)) if plant.encoder_noise > 0 else None
    if hasattr(controller, "reset") and callable(controller.reset):
        controller.reset()
    run = _Run(robot, plant)
    Q, V, Y, U, TAU, F = run.execute(controller, robot.T @ theta, robot.T @ dtheta, n, noise)
    th = Q @ robot.T_inv.T
    return SimulationResult(
        t=np.arange(n + 1) * plant.period,
        theta=th,
        dtheta=V @ robot.T_inv.T,
        p=_tips(robot, th)[:, 0],
        theta_a_measured=Y,
        command=U,
        tau=TAU,
        friction=F,
        constraint_residual=_closure(robot, th),
        plant=plant,
    )


# ---------------------------------------------------------------------------- set-up
def _initial_state(
    robot: Robot, theta0: npt.ArrayLike | None, p0: npt.ArrayLike | None, dtheta0: npt.ArrayLike | None
) -> tuple[np.ndarray, np.ndarray]:
    """Consistent initial theta (|H| ~ 1e-15 m) and dtheta (A dtheta = 0)."""
    if (theta0 is None) == (p0 is None):
        raise InputError("give exactly one of theta0 (6,) [rad] or p0 (2,) [m] as the initial state")
    if p0 is not None:
        theta = robot.inverse_kinematics(as_array(p0, (2,), "p0"))
    else:
        theta = as_array(theta0, (6,), "theta0").copy()
        h = _closure(robot, theta[None])[0]
        if np.max(np.abs(h)) > 1e-6:
            raise InputError(
                f"theta0={theta.round(9)} rad does not close the loops: |H|={np.max(np.abs(h)):.3g} m "
                f"> 1e-6 m (eq 18); give p0 or consistent angles"
            )
        for _ in range(3):  # Gauss-Newton on H = 0, minimum-norm steps
            theta -= np.linalg.lstsq(robot.constraint_jacobian(theta), h, rcond=None)[0]
            h = _closure(robot, theta[None])[0]
    robot.velocity_map(theta)  # SingularityError at a chain singularity
    if dtheta0 is None:
        return theta, np.zeros(6)
    dtheta = as_array(dtheta0, (6,), "dtheta0")
    A = robot.constraint_jacobian(theta)
    r = A @ dtheta
    if np.max(np.abs(r)) > 1e-6:
        raise InputError(
            f"dtheta0={dtheta.round(9)} rad/s violates the velocity closure: |A dtheta|="
            f"{np.max(np.abs(r)):.3g} m/s > 1e-6 m/s (eq 20); use dtheta = G(theta) dp"
        )
    Minv_At = np.linalg.solve(robot.mass_matrix(theta), A.T)
    return theta, dtheta - Minv_At @ np.linalg.solve(A @ Minv_At, r)


def _check_friction_stiffness(robot: Robot, plant: PlantParams, theta: np.ndarray) -> None:
    """Explicit friction is monotone (no chatter) only if dt lambda_max(S^1/2 K_q S^1/2) < 1.

    K = M^-1 - M^-1 A^T (A M^-1 A^T)^-1 A M^-1 is the constrained inverse inertia (a = K tau on
    the constraint manifold, eqs 15 and 20), K_q = T K T^T in Pinocchio coordinates, S the
    diagonal of friction slopes on q (active angles, elbows' relative angles).
    """
    Minv = np.linalg.inv(robot.mass_matrix(theta))
    A = robot.constraint_jacobian(theta)
    Kq = robot.T @ (Minv - Minv @ A.T @ np.linalg.solve(A @ Minv @ A.T, A @ Minv)) @ robot.T.T
    slopes = plant.friction_slopes()
    s = np.zeros(6)
    for i in range(3):  # q[ia] = ta_i, q[ib] = tb_i - ta_i (gpm.robot)
        s[int(np.flatnonzero((robot.T[:, i] == 1) & (robot.T[:, 3 + i] == 0))[0])] = slopes[i]
        s[int(np.flatnonzero(robot.T[:, 3 + i] == 1)[0])] = slopes[3 + i]
    r = np.sqrt(s)
    stiffness = plant.dt * float(np.max(np.linalg.eigvalsh(r[:, None] * Kq * r[None, :])))
    if stiffness >= 1.0:
        raise ParameterError(
            f"friction too stiff for the explicit plant step: dt * lambda_max = {stiffness:.3g} >= 1 "
            f"(dt={plant.dt} s, steepest slope {slopes.max():.4g} N m s/rad); raise "
            f"coulomb_velocity={plant.coulomb_velocity} rad/s or lower dt"
        )


def _tips(robot: Robot, theta: np.ndarray) -> np.ndarray:
    """Chain ends A_i + l e(ta_i) + l e(tb_i) (N, 3, 2) [m] (eq 4)."""
    l = robot.params.length
    base = np.asarray(robot.params.base)
    ta, tb = theta[:, :3], theta[:, 3:]
    return base[None] + l * (np.stack([np.cos(ta), np.sin(ta)], -1) + np.stack([np.cos(tb), np.sin(tb)], -1))


def _closure(robot: Robot, theta: np.ndarray) -> np.ndarray:
    """H(theta) (N, 4) [m], eq 18: tip 1 - tip 2, tip 1 - tip 3."""
    o = _tips(robot, theta)
    return np.concatenate([o[:, 0] - o[:, 1], o[:, 0] - o[:, 2]], axis=1)


def _command(u: npt.ArrayLike, t: float) -> tuple[float, float, float]:
    """The controller's output as three finite floats [counts], or :class:`InputError`."""
    try:
        u0, u1, u2 = u  # type: ignore[misc]
        u0, u1, u2 = float(u0), float(u1), float(u2)
    except (TypeError, ValueError) as exc:
        raise InputError(f"controller must return 3 commands [counts] at t={t:.6g} s, got {u!r}") from exc
    if not (math.isfinite(u0) and math.isfinite(u1) and math.isfinite(u2)):
        raise InputError(f"controller returned non-finite commands {(u0, u1, u2)} at t={t:.6g} s")
    return u0, u1, u2


# ---------------------------------------------------------------------------- the plant
class _Run:
    """Pinocchio buffers of one run: its own data, and copies of the loop closures that carry
    the Baumgarte gains (the robot's own models stay untouched)."""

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
        self.prox = robot.prox_settings
        # q = T theta: active angle i is q[ia[i]], elbow i's relative angle q[ib[i]]; a torque
        # tau_a on ta_i (tb_i free) is tau_q[ia[i]] = tau_a, tau_q[ib[i]] = 0 (tau = T^T tau_q).
        T = robot.T
        self.ia = [int(np.flatnonzero((T[:, i] == 1) & (T[:, 3 + i] == 0))[0]) for i in range(3)]
        self.ib = [int(np.flatnonzero(T[:, 3 + i] == 1)[0]) for i in range(3)]
        self.plant = plant
        b = plant.board
        f = plant.friction
        self.d = [x / b.k for x in f.d]  # [N m]
        self.fs = [x / b.k for x in f.fs]  # [N m]
        self.fv = [x / b.k for x in f.fv]  # [N m s/rad]
        self.cp = list(plant.passive_viscous)
        vc = plant.coulomb_velocity
        self._hot = (  # everything the Euler loop reads, bound once
            pin.constraintDynamics, self.model, self.data, self.cmodels, self.cdatas, self.prox,
            np.full(6, plant.dt), np.empty(6), plant.substeps, vc, 1.0 / vc, *self.ia, *self.ib,
            *self.d, *self.fs, *self.fv, *self.cp, max(self.cp) > 0,
        )  # fmt: skip

    def accel(self, q: np.ndarray, v: np.ndarray, tm: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """a (6,) [rad/s^2] under motor torques tm (3,) [N m] and friction at v (generic path)."""
        plant = self.plant
        va = v[self.ia]
        tau[self.ia] = tm - plant.friction_torque(va)
        tau[self.ib] = -np.asarray(self.cp) * v[self.ib]
        return pin.constraintDynamics(self.model, self.data, q, v, tau, self.cmodels, self.cdatas, self.prox)

    def execute(
        self, controller: Controller, q: np.ndarray, v: np.ndarray, n: int, noise: np.ndarray | None
    ) -> tuple[np.ndarray, ...]:
        """Run n control periods from (q, v), in place; returns the records Q, V, Y, U, TAU, F.

        Per control instant: read the encoders, call the controller, saturate, then advance the
        plant by one period under the held torques. Records are Python lists until the end.
        """
        plant = self.plant
        Qs, Vs, Ys, Us, Ts, Fs = [], [], [], [], [], []
        i0, i1, i2 = self.ia
        res = plant.encoder_resolution
        inv_res = 1.0 / res if res > 0 else 0.0
        nz = noise.tolist() if noise is not None else None
        lim, k = plant.command_limit, plant.board.k
        period = plant.period
        step = self._advance_euler if plant.integrator == "euler" else self._advance_rk4
        tau = np.zeros(6)
        for j in range(n + 1):
            t = j * period
            ql = q.tolist()
            Qs.append(ql)
            Vs.append(v.tolist())
            y0, y1, y2 = ql[i0], ql[i1], ql[i2]  # q[ia] = ta (absolute encoders, eq 30's ta)
            if nz is not None:
                y0, y1, y2 = y0 + nz[j][0], y1 + nz[j][1], y2 + nz[j][2]
            if res > 0:  # mid-tread quantizer (round half to even, as np.rint)
                y0, y1, y2 = round(y0 * inv_res) * res, round(y1 * inv_res) * res, round(y2 * inv_res) * res
            Ys.append((y0, y1, y2))
            u = _command(controller(t, np.array((y0, y1, y2))), t)
            Us.append(u)
            tm = (min(lim, max(-lim, u[0])) / k, min(lim, max(-lim, u[1])) / k, min(lim, max(-lim, u[2])) / k)
            Ts.append(tm)
            if j == n:
                Fs.append(plant.friction_torque(v[self.ia]))
                break
            Fs.append(step(q, v, tm, tau))
        return tuple(np.array(x, dtype=float) for x in (Qs, Vs, Ys, Us, Ts, Fs))

    def _advance_euler(self, q: np.ndarray, v: np.ndarray, tm: tuple, tau: np.ndarray) -> tuple:
        """One control period of semi-implicit Euler, in place: v += dt a(q, v); q += dt v.

        Friction (eq 23, regularized) is evaluated on scalars at every step; returns the friction
        [N m] at the start of the period. Hot loop: no allocation but the solver's output.
        """
        (cd, model, data, cms, cds, prox, dtv, tmp, nsub, vc, ivc, i0, i1, i2, j0, j1, j2, d0, d1, d2,
         s0, s1, s2, w0, w1, w2, c0, c1, c2, damped) = self._hot  # fmt: skip
        copysign = math.copysign
        b0, b1, b2 = tm[0] - d0, tm[1] - d1, tm[2] - d2
        first = None
        for _ in range(nsub):
            vl = v.tolist()
            x0, x1, x2 = vl[i0], vl[i1], vl[i2]
            # eq 23 / k with sign() regularized to clip(x / v_c, -1, 1)
            f0 = s0 * (x0 * ivc if -vc < x0 < vc else copysign(1.0, x0)) + w0 * x0
            f1 = s1 * (x1 * ivc if -vc < x1 < vc else copysign(1.0, x1)) + w1 * x1
            f2 = s2 * (x2 * ivc if -vc < x2 < vc else copysign(1.0, x2)) + w2 * x2
            tau[i0] = b0 - f0
            tau[i1] = b1 - f1
            tau[i2] = b2 - f2
            if damped:
                tau[j0] = -c0 * vl[j0]
                tau[j1] = -c1 * vl[j1]
                tau[j2] = -c2 * vl[j2]
            if first is None:
                first = (d0 + f0, d1 + f1, d2 + f2)
            a = cd(model, data, q, v, tau, cms, cds, prox)
            a *= dtv  # (array operands: half the cost of a Python-float scalar)
            v += a
            np.multiply(v, dtv, out=tmp)
            q += tmp
        return first

    def _advance_rk4(self, q: np.ndarray, v: np.ndarray, tm: tuple, tau: np.ndarray) -> np.ndarray:
        """One control period of classical RK4 on (q, v), in place; friction at the start [N m]."""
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
        return first
