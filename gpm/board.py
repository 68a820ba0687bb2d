"""The control board's numerical units: the one boundary between board units and SI.

The paper's motor commands, gains and friction values (Table 2, eqs 23-33) are in the board's
numerical units ("counts"). Inside the project everything is SI; this module is the only place
where the two meet, with explicit conversions:

- torque: command [counts] = k * torque [N m], with k of Table 2 (eq 24);
- positions: rad in both;
- velocities: the controller section of the paper differentiates encoder angles per sample,
  rad/2ms; SI is rad/s, so dq [rad/2ms] = dq [rad/s] * period;
- friction (eq 23): the paper does not state its velocity unit. We read fv of Table 2 as
  counts per rad/s. Then fv_1 = 1425.5 / 1481.6 = 0.96 N m s/rad, and a joint moving at 1 rad/s
  (0.24 m/s at the elbow) loses about 1 N m to viscous friction, the same order as the Coulomb
  part |d - fs| / k = 0.5 N m: plausible for these servo drives. Read per rad/2ms, fv would be
  481 N m s/rad, which would need about 400 N m at 1 rad/s: implausible for 2 kg links.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from gpm.errors import ParameterError

K_TABLE2 = 1481.6
"""Table 2: board counts per newton-metre (k, shared by the three motors)."""

PERIOD = 0.002
"""The paper's sampling period [s] (section 5)."""


@dataclass(frozen=True)
class Board:
    """Unit conversions of the motion-control board.

    Attributes:
        k: Board counts per newton-metre [counts/(N m)] (Table 2).
        period: Control sampling period [s] (section 5: 2 ms).
    """

    k: float = K_TABLE2
    period: float = PERIOD

    def __post_init__(self) -> None:
        if not (np.isfinite(self.k) and self.k > 0):
            raise ParameterError(f"board k={self.k!r} counts/(N m) must be finite and > 0")
        if not (np.isfinite(self.period) and self.period > 0):
            raise ParameterError(f"board period={self.period!r} s must be finite and > 0")

    def to_torque(self, command: npt.ArrayLike) -> np.ndarray:
        """Torque [N m] of a command [counts]: tau = u / k."""
        return np.asarray(command, dtype=float) / self.k

    def to_command(self, torque: npt.ArrayLike) -> np.ndarray:
        """Command [counts] of a torque [N m]: u = k tau."""
        return np.asarray(torque, dtype=float) * self.k

    def velocity_to_board(self, dq: npt.ArrayLike) -> np.ndarray:
        """Velocity [rad/s] to the board's per-sample velocity [rad/period]."""
        return np.asarray(dq, dtype=float) * self.period

    def velocity_from_board(self, dq_board: npt.ArrayLike) -> np.ndarray:
        """Per-sample velocity [rad/period] to [rad/s]."""
        return np.asarray(dq_board, dtype=float) / self.period

    def gains_to_si(self, kp: float, kd: float) -> tuple[float, float]:
        """PD gains in board units (Kp [counts/rad], Kd [counts/(rad/period)]) to SI.

        Returns:
            (Kp [N m/rad], Kd [N m s/rad]): tau = Kp e + Kd de with de in rad/s.
        """
        return kp / self.k, kd * self.period / self.k


@dataclass(frozen=True)
class Friction:
    """Friction and zero drift of the active joints, eq 23, in board units (default: Table 2).

    f_i = d_i + sign(dta_i) fs_i + fv_i dta_i  [counts], with dta_i in rad/s (module docstring).

    Attributes:
        fv: Viscous coefficients [counts/(rad/s)] (3,).
        fs: Static (Coulomb) friction [counts] (3,).
        d: Zero drift of the board [counts] (3,).
    """

    fv: tuple[float, float, float] = (1425.5, 2363.1, 1947.0)
    fs: tuple[float, float, float] = ((625.4 + 923.6) / 2, (392.6 + 567.8) / 2, (417.8 + 651.6) / 2)
    d: tuple[float, float, float] = ((625.4 - 923.6) / 2, (392.6 - 567.8) / 2, (417.8 - 651.6) / 2)

    def __post_init__(self) -> None:
        for name in ("fv", "fs", "d"):
            value = np.asarray(getattr(self, name), dtype=float)
            if value.shape != (3,) or not np.all(np.isfinite(value)):
                raise ParameterError(f"friction {name}={getattr(self, name)!r} must be 3 finite values")
            object.__setattr__(self, name, tuple(float(x) for x in value))
        if min(self.fv) < 0 or min(self.fs) < 0:
            raise ParameterError(f"friction fv={self.fv} and fs={self.fs} must be >= 0")

    @classmethod
    def from_table2(cls, fv: npt.ArrayLike, d_plus_fs: npt.ArrayLike, d_minus_fs: npt.ArrayLike) -> Friction:
        """From the rows of Table 2: fs = ((d+fs) - (d-fs)) / 2, d = ((d+fs) + (d-fs)) / 2."""
        up, lo = np.asarray(d_plus_fs, dtype=float), np.asarray(d_minus_fs, dtype=float)
        return cls(fv=tuple(np.asarray(fv, float)), fs=tuple((up - lo) / 2), d=tuple((up + lo) / 2))

    @classmethod
    def none(cls) -> Friction:
        """No friction and no drift."""
        return cls(fv=(0.0, 0.0, 0.0), fs=(0.0, 0.0, 0.0), d=(0.0, 0.0, 0.0))

    def command(self, dtheta_a: npt.ArrayLike) -> np.ndarray:
        """f of eq 23 [counts] at active-joint velocities dtheta_a (3,) or (N, 3) [rad/s]."""
        v = np.asarray(dtheta_a, dtype=float)
        return np.asarray(self.d) + np.sign(v) * np.asarray(self.fs) + np.asarray(self.fv) * v

    def torque(self, dtheta_a: npt.ArrayLike, board: Board) -> np.ndarray:
        """f of eq 23 in SI [N m]: f / k."""
        return self.command(dtheta_a) / board.k


TABLE2 = Friction.from_table2(
    fv=(1425.5, 2363.1, 1947.0), d_plus_fs=(625.4, 392.6, 417.8), d_minus_fs=(-923.6, -567.8, -651.6)
)
"""Table 2's friction, as identified on the real robot (board units, velocity in rad/s)."""


def scaled_friction(friction: Friction, fv: float = 1.0, fs: float = 1.0, d: float = 1.0) -> Friction:
    """A copy of ``friction`` with fv, fs and d multiplied by the given factors."""
    return Friction(
        fv=tuple(x * fv for x in friction.fv),
        fs=tuple(x * fs for x in friction.fs),
        d=tuple(x * d for x in friction.d),
    )
