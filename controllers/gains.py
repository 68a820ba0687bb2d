"""The PD gains of the paper's controllers, in board units (section 5.3), and their SI values."""

from __future__ import annotations

from dataclasses import dataclass

from gpm import Board, ParameterError
from gpm.validation import instance, positive


@dataclass(frozen=True)
class PDGains:
    """PD gains in board units (section 5.3: Kp = 800000, Kd = 5000000 for both controllers).

    Attributes:
        kp: Proportional gain [counts/rad], >= 0.
        kd: Derivative gain [counts/(rad/period)], de being an angle difference per period, >= 0.
    """

    kp: float = 800000.0
    kd: float = 5000000.0

    def __post_init__(self) -> None:
        for name, unit in (("kp", "counts/rad"), ("kd", "counts/(rad/period)")):
            value = positive(
                f"PD gain {name}", getattr(self, name), unit, allow_zero=True, error=ParameterError
            )
            object.__setattr__(self, name, value)

    def to_si(self, board: Board) -> tuple[float, float]:
        """(Kp [N m/rad], Kd [N m s/rad]) by :meth:`gpm.Board.gains_to_si`."""
        instance("board", board, Board, ParameterError)
        return board.gains_to_si(self.kp, self.kd)

    @classmethod
    def from_si(cls, kp: float, kd: float, board: Board) -> PDGains:
        """Gains from Kp [N m/rad] and Kd [N m s/rad] by :meth:`gpm.Board.gains_from_si`."""
        return cls(*board.gains_from_si(kp, kd))

    def scaled(self, factor: float) -> PDGains:
        """Both gains multiplied by ``factor``."""
        return PDGains(self.kp * factor, self.kd * factor)


PAPER_GAINS = PDGains()
"""Kp = 800000 counts/rad, Kd = 5000000 counts/(rad/2ms) (section 5.3)."""
