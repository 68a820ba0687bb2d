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

Cost: the default "euler" plant (drift-kick-drift Verlet) makes one ``constraintDynamics`` call
per 0.5 ms step, "rk4" four; the exact dry friction adds an exact kick on the steps where a dry
joint stops, starts or reverses, and skips the periods the mechanism spends locked at rest
(measured real-time factors: the README's benchmark section). The
records are flat lists of floats: the loop keeps no container per period, so the garbage
collector does not run during the loop.
"""

from __future__ import annotations

import math
from typing import Protocol

import numpy as np
import numpy.typing as npt

from gpm import kinematics as kin
from gpm.devices import quantize, saturate
from gpm.errors import InputError, SingularityError
from gpm.integrator import Integrator, check_friction_stiffness
from gpm.plant import PlantParams
from gpm.robot import Robot
from gpm.simulation_result import SimulationResult
from gpm.trajectory import Trajectory
from gpm.units import torque_of
from gpm.validation import as_array, instance, integer, positive, shown

_F64 = np.dtype(np.float64)  # the native float64 descriptor (other byte orders take the slow path)

MAX_PERIODS = 10_000_000
"""Largest number of control periods of one run (5.6 hours at 2 ms): a guard against exhausting memory."""


class Controller(Protocol):
    """What :func:`simulate` drives: a function of time and measured active angles.

    ``__call__(t, theta_a)`` is called at every control instant t = k T [s] with the encoder
    readings theta_a (3,) [rad] (quantized, a fresh array each call) and returns the three motor
    commands (3,) in board counts, as the real board takes them. If the object also has a
    ``reset()`` method, :func:`simulate` calls it once before the run.
    """

    def __call__(self, t: float, theta_a: np.ndarray) -> npt.ArrayLike: ...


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
        seed: Seed (int >= 0) of every random element (encoder noise): same seed, same run.

    Returns:
        The record of the run.

    Raises:
        InputError: bad robot, controller, plant, duration, seed or initial state, or a
            controller output that is not 3 finite values.
        WorkspaceError: p0 out of reach.
        SingularityError: initial pose at a chain singularity, or the run diverged (state no
            longer finite: a singularity was reached, or the torques are too large for dt).
        ParameterError: the friction the plant steps explicitly (the regularized law's band, the
            viscous terms) is too stiff for its step (see PlantParams), checked at the initial
            pose only: dt lambda_max depends on the pose through the constrained inverse
            inertia, and the check does not follow the run
            (:func:`gpm.integrator.check_friction_stiffness`).
    """
    plant = PlantParams() if plant is None else plant
    instance("plant", plant, PlantParams)
    instance("robot", robot, Robot)
    if not callable(controller):
        raise InputError(
            f"controller must be callable as controller(t, theta_a), got {shown(controller)}",
            name="controller",
            value=controller,
        )
    if isinstance(duration, Trajectory):  # simulate(robot, controller, traj): the usual slip
        raise InputError(
            f"duration must be a number [s], got a Trajectory: pass its duration "
            f"(trajectory.duration = {duration.duration:g} s)",
            name="duration",
            value=duration,
            expected="a number [s]",
        )
    duration = positive("duration", duration, "s")
    integer("seed", seed, minimum=0)
    theta, dtheta = _initial_state(robot, theta0, p0, dtheta0)
    check_friction_stiffness(robot, plant, theta)
    n = max(1, math.ceil(duration / plant.period - 1e-9))
    if n > MAX_PERIODS:
        raise InputError(
            f"duration={duration!r} s is {n} control periods, above the largest accepted {MAX_PERIODS}",
            name="duration",
            value=duration,
            expected=f"<= {MAX_PERIODS * plant.period:g} s",
        )
    rng = np.random.default_rng(seed)
    noise = rng.normal(0.0, plant.encoder_noise, (n + 1, 3)) if plant.encoder_noise > 0 else None
    if hasattr(controller, "reset") and callable(controller.reset):
        controller.reset()
    integ = Integrator(robot, plant)
    Q, V, Y, U, TAU, F = _execute(robot, integ, controller, robot.to_q(theta), robot.to_q(dtheta), n, noise)
    th = robot.from_q(Q)
    return SimulationResult(
        t=np.arange(n + 1) * plant.period,
        theta=th,
        dtheta=robot.from_q(V),
        p=kin.tips(robot.params, th)[:, 0],
        theta_a_measured=Y,
        command=U,
        tau=TAU,
        friction=F[:, :3],
        constraint_residual=kin.loop_residual(robot.params, th),
        plant=plant,
        passive_friction=F[:, 3:],
    )


# ---------------------------------------------------------------------------- set-up
def _initial_state(
    robot: Robot, theta0: npt.ArrayLike | None, p0: npt.ArrayLike | None, dtheta0: npt.ArrayLike | None
) -> tuple[np.ndarray, np.ndarray]:
    """Consistent initial theta (|H| ~ 1e-15 m) and dtheta (A dtheta = 0)."""
    if (theta0 is None) == (p0 is None):
        raise InputError(
            "give exactly one of theta0 (6,) [rad] or p0 (2,) [m] as the initial state", name="theta0, p0"
        )
    if p0 is not None:
        theta = robot.inverse_kinematics(as_array(p0, (2,), "p0"))
    else:
        theta = as_array(theta0, (6,), "theta0").copy()
        h = kin.loop_residual(robot.params, theta[None])[0]
        if np.max(np.abs(h)) > 1e-6:
            raise InputError(
                f"theta0={theta.round(9)} rad does not close the loops: |H|={np.max(np.abs(h)):.3g} m "
                f"> 1e-6 m (eq 18); give p0 or consistent angles",
                name="theta0",
                value=theta,
                expected="|H(theta0)| <= 1e-6 m",
            )
        for _ in range(3):  # Gauss-Newton on H = 0, minimum-norm steps
            theta -= np.linalg.lstsq(robot.constraint_jacobian(theta), h, rcond=None)[0]
            h = kin.loop_residual(robot.params, theta[None])[0]
    robot.velocity_map(theta)  # SingularityError at a chain singularity
    if dtheta0 is None:
        return theta, np.zeros(6)
    dtheta = as_array(dtheta0, (6,), "dtheta0")
    A = robot.constraint_jacobian(theta)
    r = A @ dtheta
    if np.max(np.abs(r)) > 1e-6:
        raise InputError(
            f"dtheta0={dtheta.round(9)} rad/s violates the velocity closure: |A dtheta|="
            f"{np.max(np.abs(r)):.3g} m/s > 1e-6 m/s (eq 20); use dtheta = G(theta) dp",
            name="dtheta0",
            value=dtheta,
            expected="|A dtheta0| <= 1e-6 m/s",
        )
    # P^T dtheta = dtheta - M^-1 A^T (A M^-1 A^T)^-1 A dtheta: the M-orthogonal projection (eq 22)
    return theta, robot.projector(theta).T @ dtheta


def _command(u: npt.ArrayLike, t: float) -> tuple[float, float, float]:
    """The controller's output as three finite floats [counts], or :class:`InputError` (the
    general path; the loop of :func:`_execute` takes a finite float64 (3,) array directly)."""
    try:
        u0, u1, u2 = u  # type: ignore[misc]
        u0, u1, u2 = float(u0), float(u1), float(u2)
    except (TypeError, ValueError) as exc:
        raise InputError(
            f"controller must return 3 commands [counts] at t={t:.6g} s, got {shown(u)}",
            name="command",
            value=u,
        ) from exc
    if not (math.isfinite(u0) and math.isfinite(u1) and math.isfinite(u2)):
        raise InputError(
            f"controller returned non-finite commands {(u0, u1, u2)} at t={t:.6g} s", name="command", value=u
        )
    return u0, u1, u2


def _diverged(t: float, theta: np.ndarray, dtheta: np.ndarray, plant: PlantParams) -> SingularityError:
    """The error raised when the integrated state stops being finite (theta, dtheta: the last
    finite state [rad, rad/s])."""
    sines = np.abs(kin.chain_sines(theta[None])[0])
    chain = int(np.argmin(sines)) + 1
    return SingularityError(
        f"the simulation diverged before t={t:.6g} s (state not finite); at t={t - plant.period:.6g} s "
        f"max |dtheta|={np.max(np.abs(dtheta)):.3g} rad/s and min |sin(tb_i - ta_i)|={sines.min():.3g} "
        f"(chain {chain}): the motion reached a singularity, or torques up to "
        f"{plant.torque_limit:.4g} N m are too large for dt={plant.dt} s",
        chains=(chain,),
        theta=theta,
        measure=float(sines.min()),
    )


# ---------------------------------------------------------------------------- the loop
def _execute(
    robot: Robot,
    integ: Integrator,
    controller: Controller,
    q: np.ndarray,
    v: np.ndarray,
    n: int,
    noise: np.ndarray | None,
) -> tuple[np.ndarray, ...]:
    """Run n control periods from (q, v); returns the records Q, V, Y, U, TAU, F (F: the
    friction of the active joints, then of the elbows, (n+1, 6)).

    Per control instant: read the encoders, call the controller, saturate, then advance the
    plant by one period under the held torques. Records are flat Python lists of floats until
    the end: a list or tuple kept per row would be a container tracked by the garbage collector,
    whose collections (a full one traverses every live object) then come with the run's length.
    """
    q, v = np.array(q, dtype=float), np.array(v, dtype=float)  # contiguous copies (daxpy)
    plant = integ.plant
    Qs, Vs, Ys, Us, Ts, Fs = [], [], [], [], [], []
    i0, i1, i2 = integ.ia
    res = plant.encoder_resolution
    nz = noise.tolist() if noise is not None else None
    lim, k = plant.command_limit, plant.board.k  # tau = saturate(u) / k (eq 24)
    period = plant.period
    step = integ.advance
    tau = np.zeros(6)
    isfinite, ndarray, f64 = math.isfinite, np.ndarray, _F64
    for j in range(n + 1):
        t = j * period
        ql, vl = q.tolist(), v.tolist()
        if not isfinite(sum(ql) + sum(vl)):
            raise _diverged(
                t, robot.from_q(np.array(Qs[-len(ql) :])), robot.from_q(np.array(Vs[-len(vl) :])), plant
            )
        Qs += ql
        Vs += vl
        y0, y1, y2 = ql[i0], ql[i1], ql[i2]  # q[ia] = ta (absolute encoders, eq 30's ta)
        if nz is not None:
            y0, y1, y2 = y0 + nz[j][0], y1 + nz[j][1], y2 + nz[j][2]
        y0, y1, y2 = quantize(y0, res), quantize(y1, res), quantize(y2, res)
        Ys += (y0, y1, y2)
        u = controller(t, np.array((y0, y1, y2)))
        if type(u) is ndarray and u.dtype is f64 and u.shape == (3,):  # the usual output, no copy
            u0, u1, u2 = u.tolist()
            if not isfinite(u0 + u1 + u2):  # inf - inf is nan: any non-finite entry fails
                u0, u1, u2 = _command(u, t)  # raises
        else:
            u0, u1, u2 = _command(u, t)
        Us += (u0, u1, u2)
        u0, u1, u2 = saturate(u0, lim), saturate(u1, lim), saturate(u2, lim)  # the DAC
        tm = (torque_of(u0, k), torque_of(u1, k), torque_of(u2, k))
        Ts += tm
        if j == n:
            Fs += integ.friction_at(q, v, tm)
            break
        q, v, f = step(q, v, tm, tau)
        Fs += f
    return tuple(np.array(x, dtype=float).reshape(n + 1, -1) for x in (Qs, Vs, Ys, Us, Ts, Fs))
