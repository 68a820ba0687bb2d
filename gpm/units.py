"""The control board's numerical units: the one boundary between board units and SI.

The paper's motor commands, gains and friction values (Table 2, eqs 23-33) are in the board's
numerical units ("counts"). Inside the project everything is SI; this module is the only place
where the two meet, with explicit conversions:

- torque: command [counts] = k * torque [N m], with k of Table 2 (eq 24);
- positions: rad in both;
- velocities: the controller section of the paper differentiates encoder angles per sample,
  rad/2ms; SI is rad/s, so dq [rad/2ms] = dq [rad/s] * period;
- PD gains (section 5.3): Kp [counts/rad] and Kd [counts/(rad/period)];
- friction (eq 23, :mod:`gpm.friction`): the paper does not state its velocity unit. We read fv
  of Table 2 as counts per rad/s. Then fv_1 = 1425.5 / 1481.6 = 0.96 N m s/rad, and a joint
  moving at 1 rad/s (0.24 m/s at the elbow) loses about 1 N m to viscous friction, the same order
  as the Coulomb part |d - fs| / k = 0.5 N m: plausible for these servo drives. Read per
  rad/2ms, fv would be 481 N m s/rad, which would need about 400 N m at 1 rad/s: implausible for
  2 kg links.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from gpm.errors import ParameterError
from gpm.validation import finite, positive, values

K_TABLE2 = 1481.6
"""Table 2: board counts per newton-metre (k, shared by the three motors)."""

PERIOD = 0.002
"""The paper's sampling period [s] (section 5)."""


def torque_of(command: Any, k: float) -> Any:
    """Eq 24 read backwards: the torque tau = u / k [N m] of a command u [counts], k
    [counts/(N m)]. The one conversion, on floats (the simulation loop) or arrays
    (:meth:`Board.to_torque`, which validates first)."""
    return command / k


def command_of(torque: Any, k: float) -> Any:
    """Eq 24: the command u = k tau [counts] of a torque tau [N m], k [counts/(N m)]; on floats
    (the controllers' step) or arrays (:meth:`Board.to_command`, which validates first)."""
    return torque * k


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
        object.__setattr__(self, "k", positive("board k", self.k, "counts/(N m)", error=ParameterError))
        object.__setattr__(self, "period", positive("board period", self.period, "s", error=ParameterError))

    def to_torque(self, command: npt.ArrayLike) -> np.ndarray:
        """Torque [N m] of a command [counts]: tau = u / k (eq 24)."""
        return torque_of(values(command, "command", "counts"), self.k)

    def to_command(self, torque: npt.ArrayLike) -> np.ndarray:
        """Command [counts] of a torque [N m]: u = k tau (eq 24)."""
        return command_of(values(torque, "torque", "N m"), self.k)

    def velocity_to_board(self, dq: npt.ArrayLike) -> np.ndarray:
        """Velocity [rad/s] to the board's per-sample velocity [rad/period]."""
        return values(dq, "dq", "rad/s") * self.period

    def velocity_from_board(self, dq_board: npt.ArrayLike) -> np.ndarray:
        """Per-sample velocity [rad/period] to [rad/s]."""
        return values(dq_board, "dq_board", "rad/period") / self.period

    def gains_to_si(self, kp: float, kd: float) -> tuple[float, float]:
        """PD gains in board units (Kp [counts/rad], Kd [counts/(rad/period)]) to SI.

        Returns:
            (Kp [N m/rad], Kd [N m s/rad]): tau = Kp e + Kd de with de in rad/s.
        """
        kp, kd = finite("kp", kp, "counts/rad"), finite("kd", kd, "counts/(rad/period)")
        return kp / self.k, kd * self.period / self.k

    def gains_from_si(self, kp: float, kd: float) -> tuple[float, float]:
        """PD gains in SI (Kp [N m/rad], Kd [N m s/rad]) to board units: Kp k, Kd k / period."""
        kp, kd = finite("kp", kp, "N m/rad"), finite("kd", kd, "N m s/rad")
        return kp * self.k, kd * self.k / self.period

    def torque_limit(self, command_limit: float) -> float:
        """The torque [N m] of a command limit [counts] (eq 24), e.g. the DAC's 32767 counts."""
        return float(self.to_torque(command_limit))
