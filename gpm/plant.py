"""The parameters of the simulated GPM2002, the "true" plant that the controllers never see.

The mechanism itself (geometry, Table 1 inertias) is the :class:`gpm.Robot` given to
:func:`gpm.simulation.simulate`; :class:`PlantParams` holds everything else between the board's
commands and the encoders' readings. The laws are written once elsewhere and called here:

- **Motors**: tau_i = saturate(u_i, u_max) / k [N m] (:func:`gpm.devices.saturate`, eq 24),
  u_max = ``command_limit`` (16-bit DAC by default, 22.1 N m with Table 2's k).
- **Friction** on the active joints: eq 23 (:func:`gpm.friction.friction`) with the true
  :class:`~gpm.friction.Friction` (Table 2 by default) converted to SI by the board. *Choice*:
  sign() is regularized to the linear band clip(v / v_c, -1, 1) of half-width v_c =
  ``coulomb_velocity``, exact Coulomb outside it; the explicit integrator then needs
  dt (fs/k/v_c) lambda_max < 1 (checked by ``simulate``). Consequence: a joint "stuck" by static
  friction creeps at |v| <= v_c instead of stopping. The zero drift d_i is a constant offset of
  the board: it does work, it is not dissipation. The passive joints are frictionless (SPEC.md
  section 4) unless ``passive_viscous`` is set: a viscous torque -c_i (dtb_i - dta_i) on the
  elbow's relative rate, with its reaction on La_i.
- **Encoders**: reading = quantize(ta + n, r) (:func:`gpm.devices.quantize`), r = 2 pi / counts,
  n an optional white noise of ``encoder_noise`` rad rms (0 by default; drawn from
  ``simulate``'s seed). ``encoder_counts=None`` reads the exact angles (plus n).
- **Integration** and **drift control**: :mod:`gpm.integrator`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import numpy.typing as npt

from gpm import devices
from gpm.devices import DAC_LIMIT, ENCODER_COUNTS
from gpm.errors import ParameterError
from gpm.friction import TABLE2, Friction
from gpm.units import Board
from gpm.validation import as_array, choice, number, positive

INTEGRATORS = ("euler", "rk4")


def _positive(name: str, value: object, unit: str, allow_zero: bool = False) -> float:
    return positive(f"plant {name}", value, unit, allow_zero=allow_zero, error=ParameterError)


@dataclass(frozen=True)
class PlantParams:
    """Motors, friction, encoders and integration of the simulated robot (module docstring).

    Attributes:
        board: True board (k [counts/(N m)] and control period [s], :class:`gpm.Board`).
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
            raise ParameterError(
                f"plant board must be a gpm.Board, got {type(self.board).__name__}",
                name="board",
                value=self.board,
            )
        if not isinstance(self.friction, Friction):
            raise ParameterError(
                f"plant friction must be a gpm.Friction, got {type(self.friction).__name__}",
                name="friction",
                value=self.friction,
            )
        try:
            c = as_array(self.passive_viscous, (3,), "plant passive_viscous", ParameterError)
        except ParameterError:
            c = np.full(3, np.nan)
        if not np.all(c >= 0):
            raise ParameterError(
                f"plant passive_viscous={self.passive_viscous!r} must be 3 finite values >= 0 [N m s/rad]",
                name="passive_viscous",
                value=self.passive_viscous,
                expected="3 finite values >= 0",
            )
        object.__setattr__(self, "passive_viscous", tuple(float(x) for x in c))
        limit = number("plant command_limit", self.command_limit, "counts", ParameterError)
        if not limit > 0.0:  # inf: no saturation
            raise ParameterError(
                f"plant command_limit={self.command_limit!r} counts must be > 0 (inf: none)",
                name="command_limit",
                value=self.command_limit,
                expected="> 0",
            )
        object.__setattr__(self, "command_limit", limit)
        n = self.encoder_counts
        if n is not None and (isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1):
            raise ParameterError(
                f"plant encoder_counts={n!r} must be a positive integer [counts/rev] or None",
                name="encoder_counts",
                value=n,
                expected="a positive integer or None",
            )
        for name, unit, zero in (
            ("encoder_noise", "rad", True),
            ("coulomb_velocity", "rad/s", False),
            ("dt", "s", False),
        ):
            object.__setattr__(self, name, _positive(name, getattr(self, name), unit, zero))
        ratio = self.board.period / self.dt
        if abs(ratio - round(ratio)) > 1e-9 * ratio or round(ratio) < 1:
            raise ParameterError(
                f"plant dt={self.dt!r} s must divide the control period {self.board.period!r} s "
                f"into an integer number of steps (ratio {ratio:.9g})",
                name="dt",
                value=self.dt,
                expected=f"{self.board.period} s / an integer",
            )
        choice("plant integrator", self.integrator, INTEGRATORS, ParameterError)
        if self.baumgarte is not None:
            try:
                g = as_array(self.baumgarte, (2,), "plant baumgarte", ParameterError)
            except ParameterError:
                g = np.full(1, np.nan)
            if g.shape != (2,) or not np.all(g >= 0):
                raise ParameterError(
                    f"plant baumgarte={self.baumgarte!r} must be (Kp, Kd), finite and >= 0 [1/s^2, 1/s]",
                    name="baumgarte",
                    value=self.baumgarte,
                    expected="(Kp, Kd) >= 0",
                )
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
        """One encoder count [rad], 0 without quantization (:func:`gpm.devices.resolution`)."""
        return devices.resolution(self.encoder_counts)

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
        """Motor torques [N m] of commands [counts]: saturate(u, u_max) / k (:mod:`gpm.devices`)."""
        u = np.asarray(command, dtype=float)
        out = np.array([devices.saturate(x, self.command_limit) for x in u.ravel().tolist()])
        return self.board.to_torque(out.reshape(u.shape))

    def friction_torque(self, dtheta_a: npt.ArrayLike) -> np.ndarray:
        """Active-joint friction [N m] at dtheta_a (3,) or (N, 3) [rad/s]: eq 23 regularized with
        the band ``coulomb_velocity`` (:func:`gpm.friction.friction`), divided by k."""
        return self.friction.torque(dtheta_a, self.board, band=self.coulomb_velocity)

    def friction_slopes(self) -> np.ndarray:
        """d f / d velocity (6,) [N m s/rad]: (fs_i / v_c + fv_i) / k on the active joints, then
        the elbows' c_i (the steepest slope of the regularized eq 23)."""
        f = self.friction
        active = self.board.to_torque(np.asarray(f.fs) / self.coulomb_velocity + np.asarray(f.fv))
        return np.concatenate([active, np.asarray(self.passive_viscous)])

    def quantize(self, theta_a: npt.ArrayLike) -> np.ndarray:
        """Encoder reading [rad] of exact angles [rad] (:func:`gpm.devices.quantize`, no noise)."""
        th = np.asarray(theta_a, dtype=float)
        r = self.encoder_resolution
        return np.array([devices.quantize(x, r) for x in th.ravel().tolist()]).reshape(th.shape)
