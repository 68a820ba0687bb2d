"""Periodic end-effector paths for identification: a finite Fourier series, and the cached optimum.

The end-effector follows p(t) = c + sum_{l=1..K} a_l sin(l w t) + b_l cos(l w t), w = 2 pi / T_f
(a periodic excitation: Swevers, Ganseman, Tukel, De Schutter and Van Brussel 1997, "Optimal robot
excitation and identification", IEEE Trans. Robotics and Automation 13(5), here in task space so
that the three chains stay consistent). It starts and ends each period at rest: dp(0) = 0 and
ddp(0) = 0 fix the first harmonic, a_1 = -sum_{l>=2} l a_l, b_1 = -sum_{l>=2} l^2 b_l.

:data:`EXCITATION` is the path :func:`identification.excitation.optimize_excitation` found for the
GPM2002, stored with its provenance so that runs need not repeat the optimization.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from gpm import InputError, Trajectory


@dataclass(frozen=True, eq=False)
class FourierPath:
    """p(t) = centre + sum_l a_l sin(l w t) + b_l cos(l w t), w = 2 pi / period (module docstring).

    Attributes:
        centre: c (2,) [m].
        a: Sine coefficients (K, 2) [m], harmonic l = 1..K.
        b: Cosine coefficients (K, 2) [m].
        period: T_f [s].
    """

    centre: np.ndarray
    a: np.ndarray
    b: np.ndarray
    period: float

    def __post_init__(self) -> None:
        c = np.asarray(self.centre, dtype=float)
        a, b = np.atleast_2d(np.asarray(self.a, dtype=float)), np.atleast_2d(np.asarray(self.b, dtype=float))
        if c.shape != (2,) or a.shape != b.shape or a.ndim != 2 or a.shape[1] != 2:
            raise InputError(
                f"centre (2,) and a, b (K, 2) expected, got {c.shape}, {a.shape}, {b.shape}",
                name="a, b",
                value=(c.shape, a.shape, b.shape),
            )
        if not (np.all(np.isfinite(c)) and np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
            raise InputError("Fourier coefficients must be finite", name="a, b")
        if not (np.isfinite(self.period) and self.period > 0):
            raise InputError(
                f"period={self.period!r} s must be finite and > 0", name="period", value=self.period
            )
        object.__setattr__(self, "centre", c)
        object.__setattr__(self, "a", a)
        object.__setattr__(self, "b", b)
        object.__setattr__(self, "period", float(self.period))

    @classmethod
    def at_rest(
        cls, centre: npt.ArrayLike, a_high: npt.ArrayLike, b_high: npt.ArrayLike, period: float
    ) -> FourierPath:
        """The path with harmonics 2..K given and harmonic 1 fixed so that dp(0) = ddp(0) = 0."""
        ah = np.asarray(a_high, dtype=float).reshape(-1, 2)
        bh = np.asarray(b_high, dtype=float).reshape(-1, 2)
        l = np.arange(2, ah.shape[0] + 2)[:, None]
        a1 = -np.sum(l * ah, axis=0)
        b1 = -np.sum(l**2 * bh, axis=0)
        return cls(np.asarray(centre, dtype=float), np.vstack([a1, ah]), np.vstack([b1, bh]), period)

    @property
    def harmonics(self) -> int:
        """Number K of harmonics."""
        return int(self.a.shape[0])

    def sample(self, t: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """p [m], dp [m/s], ddp [m/s^2] (N, 2) at times t (N,) [s]."""
        tt = np.atleast_1d(np.asarray(t, dtype=float))
        w = 2.0 * np.pi / self.period * np.arange(1, self.harmonics + 1)  # (K,)
        s, c = np.sin(np.outer(tt, w)), np.cos(np.outer(tt, w))  # (N, K)
        p = self.centre + s @ self.a + c @ self.b
        dp = (c * w) @ self.a - (s * w) @ self.b
        ddp = -(s * w**2) @ self.a - (c * w**2) @ self.b
        return p, dp, ddp

    def trajectory(self, duration: float, period: float = 0.002) -> Trajectory:
        """The path sampled every ``period`` [s] on [0, duration] [s], as a gpm Trajectory."""
        if not (np.isfinite(duration) and duration > 0 and np.isfinite(period) and 0 < period <= duration):
            raise InputError(
                f"duration={duration!r} s and period={period!r} s must be finite with 0 < period <= duration",
                name="duration, period",
                value=(duration, period),
            )
        t = np.arange(round(duration / period) + 1) * period
        return Trajectory(t, *self.sample(t))


EXCITATION = FourierPath(
    centre=np.array([0.3520717903102522, 0.20728720767352188]),
    a=np.array(
        [
            [0.02239973454390521, -0.03775300939995547],
            [-0.00496391141606085, -0.0002761376876346],
            [0.00101500066616645, 0.00611570264598023],
            [-0.00387922842757071, 0.00498954420932099],
        ]
    ),
    b=np.array(
        [
            [-0.09462867110144282, -0.10518086721341899],
            [0.00773799431086171, 0.00720520835639986],
            [0.00090187537581545, -0.00052741885967294],
            [0.00347248846722856, 0.00506917522030475],
        ]
    ),
    period=2.5,
)
"""The optimized excitation of the GPM2002, cached.

Obtained by ``optimize_excitation(Robot())`` with its defaults (4 harmonics, period 2.5 s,
method "full", 200 samples per period, 12 random starts, Nelder-Mead with 1500 evaluations,
seed 0; pin 4.1.0, numpy 2, 4.3 s): condition number 12.3 of the full regressor over one period
(best random start 31.7; the paper's circle at 0.2 m/s: 121), 6.5 for the paper's ten parameters
(circle: 10.0). Margins: |sin(tb_i - ta_i)| >= 0.548, cond(G_a) <= 2.68, speed <= 0.40 m/s,
acceleration <= 1.78 m/s^2 (:class:`ExcitationLimits`: 0.3, 5, 0.5 m/s, 10 m/s^2). It starts
and ends each period at rest.
"""


def excitation_trajectory(duration: float = 10.0, period: float = 0.002) -> Trajectory:
    """:data:`EXCITATION` sampled every ``period`` [s] over ``duration`` [s] (4 periods by default)."""
    return EXCITATION.trajectory(duration, period)
