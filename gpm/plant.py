"""The simulated GPM2002, the "true" plant that the controllers never see: its parameters.

The integrator that advances it is :class:`gpm.integrator.Integrator`, driven by
:mod:`gpm.simulation`.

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
- **Integration** and **drift control**: :mod:`gpm.integrator`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import numpy.typing as npt

from gpm._validate import number, positive
from gpm.board import TABLE2, Board, Friction
from gpm.errors import ParameterError

DAC_LIMIT = 32767.0
"""Assumed command limit [counts]: a 16-bit signed DAC (the paper does not state one)."""

ENCODER_COUNTS = 2**17
"""Assumed absolute-encoder resolution [counts/rev] (17 bit; the paper does not state one)."""

INTEGRATORS = ("euler", "rk4")


def _number(name: str, value: object, unit: str) -> float:
    return number(f"plant {name}", value, unit, ParameterError)


def _positive(name: str, value: object, unit: str, allow_zero: bool = False) -> None:
    positive(f"plant {name}", value, unit, allow_zero=allow_zero, error=ParameterError)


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
        integrator: "euler" (drift-kick-drift Verlet, first order, default, fast) or "rk4"
            (reference accuracy); :mod:`gpm.integrator`.
        baumgarte: (Kp [1/s^2], Kd [1/s]) of the drift control; None for the defaults of
            :attr:`baumgarte_gains`; (0, 0) switches it off.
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
        "euler" (derivation in :mod:`gpm.integrator`); for "rk4" the critically damped
        (w^2, 2 w), w = 0.01 / dt (20 rad/s at 0.5 ms), since RK4's off-manifold stages make
        stiff gains a source of bias."""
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
