"""The parameters of the simulated GPM2002, the "true" plant that the controllers never see.

The mechanism itself (geometry, Table 1 inertias) is the :class:`gpm.Robot` given to
:func:`gpm.simulation.simulate`; :class:`PlantParams` holds everything else between the board's
commands and the encoders' readings. The laws are written once elsewhere and called here:

- **Motors**: tau_i = saturate(u_i, u_max) / k [N m] (:func:`gpm.devices.saturate`, eq 24),
  u_max = ``command_limit`` (16-bit DAC by default, 22.1 N m with Table 2's k).
- **Friction** on the active joints: eq 23 (:func:`gpm.friction.friction`) with the true
  :class:`~gpm.friction.Friction` (Table 2 by default) converted to SI by the board. The law
  (``friction_law``):

  - "exact" (default): dry friction without regularisation, the law of a real machine: a joint
    sticks (does not move at all) while the torque it needs to stay still lies within d -+ fs, and
    slips with d + fs sign(v) + fv v otherwise; stick, slip and the transitions are decided
    exactly within each plant step by Moreau time stepping (:mod:`gpm.stick_slip`,
    :mod:`gpm.coulomb_kick`). ``viscous_at`` chooses the rate at which its viscous terms are
    taken in a step: the predicted mid-step rate (default) or the start rate.
  - "regularized": sign() replaced by the linear band clip(v / v_c, -1, 1) of half-width v_c =
    ``coulomb_velocity``, exact Coulomb outside it, all explicit (the plant before issue 13, kept
    for comparison). The explicit step then needs dt (fs/k/v_c) lambda_max < 1 (checked by
    ``simulate``), and a joint "stuck" by static friction creeps at |v| <= v_c instead of stopping.

  The zero drift d_i is a constant offset of the board: it does work, it is not dissipation.
  The passive joints are frictionless (SPEC.md section 4) unless ``passive_coulomb`` or
  ``passive_viscous`` is set: on the elbow's relative rate w_i = dtb_i - dta_i, a friction torque
  fs_i sign(w_i) + fv_i w_i (no offset), with its reaction on La_i, under the same law.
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
from gpm.stick_slip import VISCOUS_AT
from gpm.units import Board
from gpm.validation import as_array, choice, number, positive, shown, values

INTEGRATORS = ("euler", "rk4")

MAX_SUBSTEPS = 10_000
"""Largest number of plant steps per control period (0.2 us at 2 ms): a guard against exhausting memory."""

FRICTION_LAWS = ("exact", "regularized")
"""Dry-friction laws of the plant (module docstring)."""


def _positive(name: str, value: object, unit: str, allow_zero: bool = False) -> float:
    return positive(f"plant {name}", value, unit, allow_zero=allow_zero, error=ParameterError)


def _three_nonnegative(name: str, value: object, unit: str) -> tuple[float, float, float]:
    """Three finite values >= 0, or :class:`ParameterError` naming the value and the range."""
    try:
        c = as_array(value, (3,), f"plant {name}", ParameterError)
    except ParameterError:
        c = np.full(3, np.nan)
    if not np.all(c >= 0):
        raise ParameterError(
            f"plant {name}={shown(value)} must be 3 finite values >= 0 [{unit}]",
            name=name,
            value=value,
            expected="3 finite values >= 0",
        )
    return (float(c[0]), float(c[1]), float(c[2]))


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
        coulomb_velocity: Half-width v_c of the regularized sign() of eq 23 [rad/s]
            (``friction_law="regularized"`` only).
        dt: Plant integration step [s]; the control period must be an integer multiple of it.
        integrator: "euler" (drift-kick-drift Verlet, first order, default, fast) or "rk4"
            (reference accuracy); :mod:`gpm.integrator`.
        baumgarte: (Kp [1/s^2], Kd [1/s]) of the drift control; None for the defaults of
            :attr:`baumgarte_gains`; (0, 0) switches it off.
        friction_law: "exact" (default: stick-slip, Moreau time stepping) or "regularized"
            (the linear band ``coulomb_velocity``); "rk4" takes "exact" only without Coulomb
            friction (fs = 0 and ``passive_coulomb`` = 0: a smooth integrator needs a smooth law).
        passive_coulomb: Coulomb friction of the elbows [N m] (3,), on dtb_i - dta_i.
        viscous_at: "midpoint" (default: the viscous torques at the predicted mid-step rate) or
            "start" (at the step's start rate, as the regularized plant); exact law only.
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
    friction_law: Literal["exact", "regularized"] = "exact"
    passive_coulomb: tuple[float, float, float] = (0.0, 0.0, 0.0)
    viscous_at: Literal["midpoint", "start"] = "midpoint"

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
        for name, unit in (("passive_viscous", "N m s/rad"), ("passive_coulomb", "N m")):
            object.__setattr__(self, name, _three_nonnegative(name, getattr(self, name), unit))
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
        if round(ratio) > MAX_SUBSTEPS:
            raise ParameterError(
                f"plant dt={self.dt!r} s makes {round(ratio)} steps per control period, above the largest "
                f"accepted {MAX_SUBSTEPS}",
                name="dt",
                value=self.dt,
                expected=f">= {self.board.period / MAX_SUBSTEPS:g} s",
            )
        choice("plant integrator", self.integrator, INTEGRATORS, ParameterError)
        choice("plant friction_law", self.friction_law, FRICTION_LAWS, ParameterError)
        choice("plant viscous_at", self.viscous_at, VISCOUS_AT, ParameterError)
        if self.integrator == "rk4" and self.friction_law == "exact" and self.has_coulomb:
            raise ParameterError(
                f"plant integrator='rk4' cannot integrate the exact dry friction (fs={self.friction.fs} "
                f"counts, passive_coulomb={self.passive_coulomb} N m): use friction_law='regularized' "
                f"with 'rk4', or integrator='euler' (time stepping)",
                name="friction_law",
                value=self.friction_law,
                expected="'regularized' with integrator='rk4' when there is Coulomb friction",
            )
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
        return self.board.torque_limit(self.command_limit)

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
        u = values(command, "command", "counts")
        out = np.array([devices.saturate(x, self.command_limit) for x in u.ravel().tolist()])
        return self.board.to_torque(out.reshape(u.shape))

    @property
    def has_coulomb(self) -> bool:
        """Whether any joint has Coulomb friction (an active fs_i > 0 or a passive_coulomb_i > 0)."""
        return max(self.friction.fs) > 0.0 or max(self.passive_coulomb) > 0.0

    @property
    def coulomb_band(self) -> float:
        """The ``band`` of :func:`gpm.friction.friction` for this law [rad/s]: ``coulomb_velocity``
        for "regularized", 0 (the exact sign, c(0) = 0) for "exact"."""
        return self.coulomb_velocity if self.friction_law == "regularized" else 0.0

    def friction_torque(self, dtheta_a: npt.ArrayLike) -> np.ndarray:
        """Active-joint friction [N m] at dtheta_a (3,) or (N, 3) [rad/s]: eq 23
        (:func:`gpm.friction.friction`) with the law's band (:attr:`coulomb_band`), divided by k.

        Under the exact law this is the slip branch, and d at a zero rate: a joint at rest
        receives whatever friction in [d - fs, d + fs] holds it, which depends on the torques
        (:class:`gpm.SimulationResult` records the one the plant applied)."""
        return self.friction.torque(dtheta_a, self.board, band=self.coulomb_band)

    def friction_slopes(self) -> np.ndarray:
        """d f / d velocity (6,) [N m s/rad] of the explicitly integrated part of the friction:
        the active joints, then the elbows (the steepest slope of eq 23 as stepped).

        "regularized": (fs_i / v_c + fv_i) / k and passive_coulomb_i / v_c + passive_viscous_i;
        "exact": fv_i / k and passive_viscous_i (the Coulomb part is implicit, unconditionally
        stable)."""
        f = self.friction
        fv, cv = np.asarray(f.fv, dtype=float), np.asarray(self.passive_viscous)
        if self.friction_law == "regularized":
            fv = fv + np.asarray(f.fs) / self.coulomb_velocity
            cv = cv + np.asarray(self.passive_coulomb) / self.coulomb_velocity
        return np.concatenate([self.board.to_torque(fv), cv])

    def quantize(self, theta_a: npt.ArrayLike) -> np.ndarray:
        """Encoder reading [rad] of exact angles [rad] (:func:`gpm.devices.quantize`, no noise)."""
        th = values(theta_a, "theta_a", "rad")
        r = self.encoder_resolution
        return np.array([devices.quantize(x, r) for x in th.ravel().tolist()]).reshape(th.shape)
