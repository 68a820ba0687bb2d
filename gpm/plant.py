"""The simulated GPM2002, the "true" plant that the controllers never see: its parameters
(:class:`PlantParams`) and its integrator (:class:`Integrator`, driven by :mod:`gpm.simulation`).

The mechanism itself (geometry, Table 1 inertias) is the :class:`gpm.Robot` given to
:func:`gpm.simulation.simulate`; the parameters hold everything else between the board's
commands and the encoders' readings:

- **Motors**: the torque of motor i is tau_i = clip(u_i, -u_max, u_max) / k [N m], u_i the
  command [counts], k of the :class:`~gpm.board.Board` (eq 24). *Assumption*: the board's output
  is a 16-bit signed DAC, u_max = 32767 counts, i.e. 22.1 N m with Table 2's k; the paper gives no
  limit. Amplifier and current dynamics are neglected (torque source).
- **Friction** on the active joints, eq 23 with the true :class:`~gpm.board.Friction` (Table 2 by
  default), converted to SI by the board: f_i = (d_i + fs_i sat(dta_i / v_c) + fv_i dta_i) / k
  [N m], dta_i [rad/s] (board docstring). *Choice*: sign() is regularized to the linear band
  sat(x) = clip(x, -1, 1) of half-width v_c = ``coulomb_velocity``, exact Coulomb outside it; the
  explicit integrator then needs dt (fs/k/v_c) lambda_max < 1 (checked by ``simulate``).
  Consequence: a joint "stuck" by static friction creeps at |v| <= v_c instead of stopping.
  The zero drift d_i is a constant offset of the board: it does work, it is not dissipation.
  The passive joints are frictionless (SPEC.md section 4) unless ``passive_viscous`` is set: a
  viscous torque -c_i (dtb_i - dta_i) on the elbow's relative rate, with its reaction on La_i.
- **Encoders**: absolute, on the active joints only. *Assumption*: 2**17 counts/rev; reading =
  round((ta + n) / r) r with r = 2 pi / counts (mid-tread quantizer, error within r / 2 =
  2.4e-5 rad) and n an optional white noise of ``encoder_noise`` rad rms (0 by default; drawn
  from ``simulate``'s seed). ``encoder_counts=None`` reads the exact angles (plus n).
- **Integration**: plant step ``dt`` [s], a divisor of the board's control period (2 ms);
  zero-order hold of the commands over each period. ``integrator``: "euler" is semi-implicit
  (symplectic) Euler, v += dt a(q, v); q += dt v, one ``pin.constraintDynamics`` per step, first
  order; "rk4" is classical Runge-Kutta (4 solves per step), for reference accuracy and energy.
- **Drift control**: Baumgarte stabilization (Baumgarte 1972) on the two loop closures, in the
  constraint-acceleration equation A a + dA v = -Kp H - Kd A v (eq 18 differentiated twice).
  Default gains Kp = 1/dt^2, Kd = 1/dt make the linearized closure error of semi-implicit Euler
  deadbeat (both eigenvalues of [[1 - Kp dt^2, dt (1 - Kd dt)], [-Kp dt, 1 - Kd dt]] vanish):
  the error never accumulates and stays at one step's local error, |H| ~ dt^2 |dA v| / 2
  (measured at 0.5 ms: 6e-8 m on the 0.2 m/s circle, 3.5e-7 m on the 0.5 m/s presets, against
  1e-3 m without drift control); with "rk4" (gentler default gains) |H| stays below 1e-10 m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Literal

import numpy as np
import numpy.typing as npt
import pinocchio as pin
from scipy.linalg.blas import daxpy

from gpm.board import TABLE2, Board, Friction
from gpm.errors import ParameterError

if TYPE_CHECKING:
    from gpm.robot import Robot

DAC_LIMIT = 32767.0
"""Assumed command limit [counts]: a 16-bit signed DAC (the paper does not state one)."""

ENCODER_COUNTS = 2**17
"""Assumed absolute-encoder resolution [counts/rev] (17 bit; the paper does not state one)."""

INTEGRATORS = ("euler", "rk4")


def _number(name: str, value: object, unit: str) -> float:
    try:
        return float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"plant {name} must be a number [{unit}], got {value!r}") from exc


def _positive(name: str, value: float, unit: str, allow_zero: bool = False) -> None:
    x = _number(name, value, unit)
    ok = math.isfinite(x) and (x >= 0.0 if allow_zero else x > 0.0)
    if not ok:
        bound = ">= 0" if allow_zero else "> 0"
        raise ParameterError(f"plant {name}={value!r} {unit} must be finite and {bound}")


@dataclass(frozen=True)
class PlantParams:
    """Motors, friction, encoders and integration of the simulated robot (module docstring).

    Attributes:
        board: True board (k [counts/(N m)] and control period [s]).
        friction: True active-joint friction, eq 23, board units (Table 2 by default).
        passive_viscous: Viscous friction of the elbows [N m s/rad] (3,), on dtb_i - dta_i.
        command_limit: Saturation of the commands [counts] (assumed 16-bit DAC), inf for none.
        encoder_counts: Encoder resolution [counts/rev], None for exact readings.
        encoder_noise: White noise on the angle before quantization [rad rms] (0: none).
        coulomb_velocity: Half-width v_c of the regularized sign() of eq 23 [rad/s].
        dt: Plant integration step [s]; the control period must be an integer multiple of it.
        integrator: "euler" (semi-implicit, default, fast) or "rk4" (reference accuracy).
        baumgarte: (Kp [1/s^2], Kd [1/s]) of the drift control; None for the deadbeat
            (1/dt^2, 1/dt); (0, 0) switches it off.
    """

    board: Board = field(default_factory=Board)
    friction: Friction = TABLE2
    passive_viscous: tuple[float, float, float] = (0.0, 0.0, 0.0)
    command_limit: float = DAC_LIMIT
    encoder_counts: int | None = ENCODER_COUNTS
    encoder_noise: float = 0.0
    coulomb_velocity: float = 0.01
    dt: float = 0.5e-3
    integrator: Literal["euler", "rk4"] = "euler"
    baumgarte: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.board, Board):
            raise ParameterError(f"plant board must be a gpm.board.Board, got {type(self.board).__name__}")
        if not isinstance(self.friction, Friction):
            raise ParameterError(
                f"plant friction must be a gpm.board.Friction, got {type(self.friction).__name__}"
            )
        try:
            c = np.asarray(self.passive_viscous, dtype=float)
        except (TypeError, ValueError):
            c = np.full(1, np.nan)
        if c.shape != (3,) or not np.all(np.isfinite(c)) or np.any(c < 0):
            raise ParameterError(
                f"plant passive_viscous={self.passive_viscous!r} must be 3 finite values >= 0"
            )
        object.__setattr__(self, "passive_viscous", tuple(float(x) for x in c))
        if not (_number("command_limit", self.command_limit, "counts") > 0.0):  # inf: no saturation
            raise ParameterError(f"plant command_limit={self.command_limit!r} counts must be > 0 (inf: none)")
        object.__setattr__(self, "command_limit", float(self.command_limit))
        n = self.encoder_counts
        if n is not None:
            if not isinstance(n, (int, np.integer)) or isinstance(n, bool) or n < 1:
                raise ParameterError(
                    f"plant encoder_counts={self.encoder_counts!r} must be a positive integer "
                    f"[counts/rev] or None"
                )
        _positive("encoder_noise", self.encoder_noise, "rad", allow_zero=True)
        _positive("coulomb_velocity", self.coulomb_velocity, "rad/s")
        _positive("dt", self.dt, "s")
        for name in ("encoder_noise", "coulomb_velocity", "dt"):
            object.__setattr__(self, name, float(getattr(self, name)))
        ratio = self.board.period / self.dt
        if abs(ratio - round(ratio)) > 1e-9 * ratio or round(ratio) < 1:
            raise ParameterError(
                f"plant dt={self.dt!r} s must divide the control period {self.board.period!r} s "
                f"into an integer number of steps (ratio {ratio:.9g})"
            )
        if self.integrator not in INTEGRATORS:
            raise ParameterError(f"plant integrator={self.integrator!r} must be one of {INTEGRATORS}")
        if self.baumgarte is not None:
            try:
                g = np.asarray(self.baumgarte, dtype=float)
            except (TypeError, ValueError):
                g = np.full(1, np.nan)
            if g.shape != (2,) or not np.all(np.isfinite(g)) or np.any(g < 0):
                raise ParameterError(f"plant baumgarte={self.baumgarte!r} must be (Kp, Kd), finite and >= 0")
            object.__setattr__(self, "baumgarte", (float(g[0]), float(g[1])))

    # ------------------------------------------------------------------ derived values
    @property
    def period(self) -> float:
        """Control period [s] (the board's)."""
        return self.board.period

    @property
    def substeps(self) -> int:
        """Plant steps per control period."""
        return round(self.board.period / self.dt)

    @property
    def torque_limit(self) -> float:
        """Largest motor torque [N m]: command_limit / k (22.1 N m by default)."""
        return float(self.board.to_torque(self.command_limit))

    @property
    def encoder_resolution(self) -> float:
        """One encoder count [rad], 0 without quantization."""
        return 0.0 if self.encoder_counts is None else 2.0 * math.pi / self.encoder_counts

    @property
    def baumgarte_gains(self) -> tuple[float, float]:
        """(Kp [1/s^2], Kd [1/s]) of the drift control, unless given: deadbeat (1/dt^2, 1/dt) for
        "euler"; for "rk4" the critically damped (w^2, 2 w), w = 0.01 / dt (20 rad/s at 0.5 ms),
        since RK4's off-manifold stages make stiff gains a source of bias."""
        if self.baumgarte is not None:
            return self.baumgarte
        if self.integrator == "euler":
            return (1.0 / self.dt**2, 1.0 / self.dt)
        w = 0.01 / self.dt
        return (w * w, 2.0 * w)

    # ------------------------------------------------------------------ the models
    def motor_torque(self, command: npt.ArrayLike) -> np.ndarray:
        """Motor torques [N m] of commands [counts]: clip(u, -u_max, u_max) / k."""
        u = np.asarray(command, dtype=float)
        return self.board.to_torque(np.clip(u, -self.command_limit, self.command_limit))

    def friction_torque(self, dtheta_a: npt.ArrayLike) -> np.ndarray:
        """Active-joint friction [N m] at dtheta_a (3,) or (N, 3) [rad/s], eq 23 regularized.

        f = (d + fs clip(dta / v_c, -1, 1) + fv dta) / k.
        """
        f = self.friction
        v = np.asarray(dtheta_a, dtype=float)
        sat = np.clip(v / self.coulomb_velocity, -1.0, 1.0)
        return self.board.to_torque(np.asarray(f.d) + np.asarray(f.fs) * sat + np.asarray(f.fv) * v)

    def friction_slopes(self) -> np.ndarray:
        """d f / d velocity (6,) [N m s/rad]: (fs_i / v_c + fv_i) / k on the active joints, then
        the elbows' c_i (the steepest slope of the regularized eq 23)."""
        f = self.friction
        active = self.board.to_torque(np.asarray(f.fs) / self.coulomb_velocity + np.asarray(f.fv))
        return np.concatenate([active, np.asarray(self.passive_viscous)])

    def quantize(self, theta_a: npt.ArrayLike) -> np.ndarray:
        """Encoder reading [rad] of exact angles [rad]: round(ta / r) r (no noise)."""
        th = np.asarray(theta_a, dtype=float)
        r = self.encoder_resolution
        return th.copy() if r == 0.0 else np.rint(th / r) * r


def pin_indices(T: np.ndarray) -> tuple[list[int], list[int]]:
    """(ia, ib): q = T theta holds active angle ta_i at q[ia[i]] and elbow i's relative angle
    tb_i - ta_i at q[ib[i]] (:mod:`gpm.robot`)."""
    ia = [int(np.flatnonzero((T[:, i] == 1) & (T[:, 3 + i] == 0))[0]) for i in range(3)]
    ib = [int(np.flatnonzero(T[:, 3 + i] == 1)[0]) for i in range(3)]
    return ia, ib


def check_friction_stiffness(robot: Robot, plant: PlantParams, theta: np.ndarray) -> None:
    """:class:`ParameterError` unless dt lambda_max(S^1/2 K_q S^1/2) < 1 at theta [rad], the
    condition for explicit friction to be monotone (no chatter).

    K = M^-1 - M^-1 A^T (A M^-1 A^T)^-1 A M^-1 is the constrained inverse inertia (a = K tau on
    the constraint manifold, eqs 15 and 20), K_q = T K T^T in Pinocchio coordinates, S the
    diagonal of friction slopes on q (active angles, elbows' relative angles).
    """
    Minv = np.linalg.inv(robot.mass_matrix(theta))
    A = robot.constraint_jacobian(theta)
    Kq = robot.T @ (Minv - Minv @ A.T @ np.linalg.solve(A @ Minv @ A.T, A @ Minv)) @ robot.T.T
    slopes = plant.friction_slopes()
    s = np.zeros(6)
    ia, ib = pin_indices(robot.T)
    s[ia], s[ib] = slopes[:3], slopes[3:]
    r = np.sqrt(s)
    stiffness = plant.dt * float(np.max(np.linalg.eigvalsh(r[:, None] * Kq * r[None, :])))
    if stiffness >= 1.0:
        raise ParameterError(
            f"friction too stiff for the explicit plant step: dt * lambda_max = {stiffness:.3g} >= 1 "
            f"(dt={plant.dt} s, steepest slope {slopes.max():.4g} N m s/rad); raise "
            f"coulomb_velocity={plant.coulomb_velocity} rad/s or lower dt"
        )


# ---------------------------------------------------------------------------- the integrator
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
        self.ia, self.ib = pin_indices(robot.T)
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
            plant.dt, plant.substeps, vc, 1.0 / vc, *self.ia, *self.ib,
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
        """One control period of semi-implicit Euler: v += dt a(q, v); q += dt v.

        Friction (eq 23, regularized) is evaluated on scalars at every step. Returns (q, v, the
        friction [N m] at the start of the period). Hot loop: the updates are BLAS daxpy calls
        (y += dt x, in place on contiguous arrays: 0.25 us against 1.4 us for four ufuncs).
        """
        (cd, model, data, cms, cds, prox, dt, nsub, vc, ivc, i0, i1, i2, j0, j1, j2, d0, d1, d2,
         s0, s1, s2, w0, w1, w2, c0, c1, c2, damped) = self._hot  # fmt: skip
        b0, b1, b2 = tm[0] - d0, tm[1] - d1, tm[2] - d2
        first = None
        for _ in range(nsub):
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
            v = daxpy(cd(model, data, q, v, tau, cms, cds, prox), v, a=dt)
            q = daxpy(v, q, a=dt)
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
