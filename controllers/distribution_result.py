"""The record of one distribution: its torques, how they were obtained (:class:`Status`), the
bounds they met (:class:`Box`), and what follows from them (residual, active set, internal force)."""

from __future__ import annotations

from enum import Enum
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from controllers.feedforward import FeedForwardEquation
from gpm import InfeasibleError


class Status(str, Enum):
    """How a distribution result was obtained (its value is the JSON string)."""

    OPTIMAL = "optimal"
    """Solved: FF and every bound met, the strategy's optimum."""
    APPROXIMATE = "approximate"
    """Eq 32, not meant to solve FF (``paper``)."""
    PARTIAL = "partial"
    """FF and every hard and rate bound met, some preload margin not (``preloaded``)."""
    RELAXED = "relaxed"
    """Soft constraints (rate limit, preload) dropped to meet FF within the hard bounds."""
    INFEASIBLE = "infeasible"
    """No torque within the hard bounds meets FF: the nearest one is applied."""
    SINGULAR = "singular"
    """Failed motor near the singularity of the two remaining chains (|n_j| < singular_tol)."""
    NOT_CONVERGED = "not_converged"
    """proxsuite stopped early (``solver="proxsuite"``): the exact line solution is applied."""
    LIMITS_EXCEEDED = "limits_exceeded"
    """A strategy that does not enforce the limits (``pinv``) returned torques beyond them."""

    def __str__(self) -> str:
        return self.value

    @property
    def feasible(self) -> bool:
        """Whether a result with this status meets FF within the hard bounds by construction."""
        return self in (Status.OPTIMAL, Status.PARTIAL, Status.RELAXED, Status.NOT_CONVERGED)


class Box(NamedTuple):
    """Bounds on the three motor torques [N m]: arrays for the records, tuples for the line kernels.

    Attributes:
        lower: Lower bounds (3,) [N m] (read-only).
        upper: Upper bounds (3,) [N m] (read-only).
        lo: The same lower bounds as floats.
        hi: The same upper bounds as floats.
    """

    lower: np.ndarray
    upper: np.ndarray
    lo: tuple[float, float, float]
    hi: tuple[float, float, float]

    @classmethod
    def of(cls, lower: npt.ArrayLike, upper: npt.ArrayLike) -> Box:
        """The box [lower, upper] (each (3,) [N m])."""
        lo, hi = _frozen(np.asarray(lower, dtype=float)), _frozen(np.asarray(upper, dtype=float))
        return cls(lo, hi, tuple(lo.tolist()), tuple(hi.tolist()))  # type: ignore[arg-type]


class DistributionResult(NamedTuple):
    """Motor torques of one sample and how well they do; what is derived from them is computed on
    access, from the sample's equation (:attr:`equation`).

    Attributes:
        tau: Motor torques (3,) [N m].
        status: A :class:`Status`.
        solve_time: Wall time of the distribution [s].
        lower: Lower bounds enforced on tau (3,) [N m].
        upper: Upper bounds enforced on tau (3,) [N m].
        equation: The sample's equation FF (:class:`controllers.FeedForwardEquation`).
        preloaded: ``preload`` only: per motor, True where its full margin is met,
            sign(n_i) tau_i >= margin_i (3,) bool; None for the other strategies.
    """

    tau: np.ndarray
    status: Status
    solve_time: float
    lower: np.ndarray
    upper: np.ndarray
    equation: FeedForwardEquation
    preloaded: np.ndarray | None = None

    @property
    def residual(self) -> float:
        """Distance of tau from the exact solutions of FF [N m] (0 if exact):
        :meth:`controllers.FeedForwardEquation.residual`."""
        return self.equation.residual(self.tau)

    @property
    def internal(self) -> float:
        """Internal-force level s = n . tau [N m] (0 for ``pinv``). s > 0 puts the three distal
        links in tension where their directions positively span the plane (O inside the triangle
        of the elbows B_i); elsewhere one of them is compressed (:func:`gpm.kinematics.null_direction`)."""
        return float(self.equation.n @ self.tau)

    @property
    def active(self) -> np.ndarray:
        """Per motor -1 at its lower bound (also a pinned one, lower = upper), +1 at its upper,
        0 free (3,), within 1e-8 N m."""
        return active_set(self.tau, self.lower, self.upper)

    def feasible(self, atol: float = 1e-6, bound_tol: float = 1e-8) -> bool:
        """True if tau satisfies FF within ``atol`` [N m] and lies within the bounds (+/- bound_tol)."""
        within = bool(
            np.all(self.tau >= self.lower - bound_tol) and np.all(self.tau <= self.upper + bound_tol)
        )
        return within and self.residual <= atol

    def check(self, atol: float = 1e-6, bound_tol: float = 1e-8) -> DistributionResult:
        """This result if :meth:`feasible`, else :class:`gpm.InfeasibleError` naming what failed."""
        if not self.feasible(atol, bound_tol):
            raise InfeasibleError(
                f"distribution status={self.status.value!r}: tau={self.tau.round(6)} N m, residual "
                f"{self.residual:.3g} N m (atol {atol:.3g}), "
                f"bounds [{self.lower.round(6)}, {self.upper.round(6)}]",
                result=self,
            )
        return self


def active_set(tau: npt.ArrayLike, lower: np.ndarray, upper: np.ndarray, tol: float = 1e-8) -> np.ndarray:
    """-1 where tau is at its lower bound (also a pinned one, lower = upper), +1 at its upper, else 0."""
    return np.array(
        [
            -1 if x <= lo + tol else (1 if x >= hi - tol else 0)
            for x, lo, hi in zip(np.asarray(tau).tolist(), lower.tolist(), upper.tolist(), strict=True)
        ],
        dtype=np.int8,
    )


def _frozen(x: np.ndarray) -> np.ndarray:
    x = np.array(x, dtype=float)
    x.flags.writeable = False
    return x
