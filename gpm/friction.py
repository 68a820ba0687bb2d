"""Friction of the GPM2002's joints, eq 23: the law written once, and Table 2's values.

    f = d + fs c(v) + fv v,   c(v) = sign(v), or its regularisation clip(v / v_c, -1, 1)

f is the friction torque of a joint moving at v (d: the board's constant zero drift, an offset
that acts whatever the motion; fs: Coulomb friction; fv: viscous friction). :func:`friction` is the
scalar kernel, in any consistent units (counts and counts/(rad/s) as in Table 2, or N m and
N m s/rad); ``band`` = v_c > 0 selects the regularised form, 0 the exact sign (with c(0) = 0).
Every user calls it: the plant's integrator on scalars, :meth:`Friction.torque` and the
controllers' feed-forward on arrays, the identification's regressor (:func:`regressor`, the law's
linear form in the parameters (fv, d + fs, d - fs) of eq 26).

Units: the paper does not state fv's velocity unit; it is read per rad/s (:mod:`gpm.units`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from gpm.errors import ParameterError
from gpm.units import Board
from gpm.validation import as_array, instance, positive, values


def friction(v: float, d: float, fs: float, fv: float, band: float = 0.0) -> float:
    """Eq 23 for one joint: d + fs c(v) + fv v [N m or counts].

    Args:
        v: Joint velocity [rad/s].
        d: Constant offset (zero drift) [N m or counts].
        fs: Coulomb friction [N m or counts], >= 0.
        fv: Viscous coefficient [per rad/s], >= 0.
        band: Half-width v_c of the regularised sign [rad/s]: c = v / v_c for |v| < v_c; 0 for
            the exact sign (c(0) = 0).
    """
    if v > band:
        c = 1.0
    elif v < -band:
        c = -1.0
    elif band > 0.0:
        c = v / band
    else:
        c = 0.0
    return d + fs * c + fv * v


class JointFriction(NamedTuple):
    """The SI parameters of eq 23 for one joint of the plant (:func:`friction`'s arguments).

    Attributes:
        index: The joint's position in Pinocchio's velocity vector v.
        d: Constant offset [N m].
        fs: Coulomb friction [N m], >= 0.
        fv: Viscous coefficient [N m s/rad], >= 0.
    """

    index: int
    d: float
    fs: float
    fv: float


_FRICTION = np.frompyfunc(friction, 5, 1)  # the kernel broadcast over arrays (object results)


def friction_array(
    v: npt.ArrayLike, d: npt.ArrayLike, fs: npt.ArrayLike, fv: npt.ArrayLike, band: float = 0.0
) -> np.ndarray:
    """:func:`friction` broadcast over arrays (e.g. v (N, 3) with d, fs, fv (3,)), as floats.

    Raises:
        InputError: a velocity that is not a finite real number, or a negative band.
    """
    band = positive("band (the Coulomb band v_c)", band, "rad/s", allow_zero=True)
    return np.asarray(_FRICTION(values(v, "velocity", "rad/s"), d, fs, fv, band), dtype=float)


def regressor(v: npt.ArrayLike, band: float = 0.0) -> np.ndarray:
    """Eq 23 as linear in (fv, d + fs, d - fs): columns (..., 3) with f = columns @ (fv, d+fs, d-fs).

    Since d + fs c = (d + fs) (1 + c) / 2 + (d - fs) (1 - c) / 2, the columns are
    (v, (1 + c) / 2, (1 - c) / 2), c = :func:`friction` (v, 0, 1, 0, band): [v > 0], [v < 0]
    for the exact sign, with 1/2 each at rest (where f = d).
    """
    vv = np.asarray(v, dtype=float)
    c = friction_array(vv, 0.0, 1.0, 0.0, band)
    return np.stack([vv, 0.5 * (1.0 + c), 0.5 * (1.0 - c)], axis=-1)


def coulomb_from_rows(d_plus_fs: npt.ArrayLike, d_minus_fs: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """(fs, d) from Table 2's rows d + fs and d - fs: fs = (up - lo) / 2, d = (up + lo) / 2."""
    up, lo = np.asarray(d_plus_fs, dtype=float), np.asarray(d_minus_fs, dtype=float)
    return 0.5 * (up - lo), 0.5 * (up + lo)


def _three(name: str, value: object) -> tuple[float, float, float]:
    arr = as_array(value, (3,), f"friction {name}", ParameterError)
    return tuple(float(x) for x in arr)  # type: ignore[return-value]


@dataclass(frozen=True)
class Friction:
    """Friction and zero drift of the three active joints, eq 23, in board units (default: Table 2).

    Attributes:
        fv: Viscous coefficients [counts/(rad/s)] (3,).
        fs: Static (Coulomb) friction [counts] (3,), >= 0.
        d: Zero drift of the board [counts] (3,).
    """

    fv: tuple[float, float, float] = (1425.5, 2363.1, 1947.0)
    fs: tuple[float, float, float] = ((625.4 + 923.6) / 2, (392.6 + 567.8) / 2, (417.8 + 651.6) / 2)
    d: tuple[float, float, float] = ((625.4 - 923.6) / 2, (392.6 - 567.8) / 2, (417.8 - 651.6) / 2)

    def __post_init__(self) -> None:
        for name in ("fv", "fs", "d"):
            object.__setattr__(self, name, _three(name, getattr(self, name)))
        if min(self.fv) < 0 or min(self.fs) < 0:
            raise ParameterError(
                f"friction fv={self.fv} and fs={self.fs} must be >= 0 (board units)",
                name="fv" if min(self.fv) < 0 else "fs",
                value=self.fv if min(self.fv) < 0 else self.fs,
                expected=">= 0",
            )

    @classmethod
    def from_table2(cls, fv: npt.ArrayLike, d_plus_fs: npt.ArrayLike, d_minus_fs: npt.ArrayLike) -> Friction:
        """From the rows of Table 2 (:func:`coulomb_from_rows`)."""
        fs, d = coulomb_from_rows(d_plus_fs, d_minus_fs)
        return cls(fv=tuple(np.asarray(fv, float)), fs=tuple(fs), d=tuple(d))

    @classmethod
    def none(cls) -> Friction:
        """No friction and no drift."""
        return cls(fv=(0.0, 0.0, 0.0), fs=(0.0, 0.0, 0.0), d=(0.0, 0.0, 0.0))

    @property
    def d_plus_fs(self) -> np.ndarray:
        """Table 2's row d + fs (3,) [counts]."""
        return np.add(self.d, self.fs)

    @property
    def d_minus_fs(self) -> np.ndarray:
        """Table 2's row d - fs (3,) [counts]."""
        return np.subtract(self.d, self.fs)

    def in_si(self, board: Board) -> tuple[tuple[float, float, float], ...]:
        """Per joint (d [N m], fs [N m], fv [N m s/rad]): the board values as torques (eq 24)."""
        d, fs, fv = (board.to_torque(x).tolist() for x in (self.d, self.fs, self.fv))
        return tuple(zip(d, fs, fv, strict=True))

    def command(self, dtheta_a: npt.ArrayLike, band: float = 0.0) -> np.ndarray:
        """f of eq 23 [counts] at active-joint velocities dtheta_a (3,) or (N, 3) [rad/s]."""
        return friction_array(dtheta_a, self.d, self.fs, self.fv, band)

    def torque(self, dtheta_a: npt.ArrayLike, board: Board, band: float = 0.0) -> np.ndarray:
        """f of eq 23 in SI [N m]: f / k (eq 24)."""
        return board.to_torque(self.command(dtheta_a, band))


TABLE2 = Friction.from_table2(
    fv=(1425.5, 2363.1, 1947.0), d_plus_fs=(625.4, 392.6, 417.8), d_minus_fs=(-923.6, -567.8, -651.6)
)
"""Table 2's friction, as identified on the real robot (board units, velocity in rad/s)."""


def scaled_friction(friction: Friction, fv: float = 1.0, fs: float = 1.0, d: float = 1.0) -> Friction:
    """A copy of ``friction`` with fv, fs and d multiplied by the given factors (finite, >= 0)."""
    instance("friction", friction, Friction, ParameterError)
    fv, fs = (
        positive(f"factor {k}", x, "", allow_zero=True, error=ParameterError)
        for k, x in (("fv", fv), ("fs", fs))
    )
    d = positive("factor d", d, "", allow_zero=True, error=ParameterError)
    return Friction(
        fv=tuple(x * fv for x in friction.fv),
        fs=tuple(x * fs for x in friction.fs),
        d=tuple(x * d for x in friction.d),
    )
