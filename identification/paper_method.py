"""The paper's identification (SPEC.md section 4, eqs 21-28): k and the friction of eq 23.

With the link parameters of Table 1 known, D = M ddtheta + C dtheta [N m] is computed from the
states, and eq 24, P (k D + f - u) = 0 with u the commands [counts], is linear in
p = [k, fv1, fv2, fv3, d1+fs1, d1-fs1, d2+fs2, d2-fs2, d3+fs3, d3-fs3] (eq 26): per sample and per
row i of the left factor (eq 27, 28),

    W_i = [sum_j P_ij D_j, P_i1 dta1, P_i2 dta2, P_i3 dta3, u_i1, l_i1, u_i2, l_i2, u_i3, l_i3],
    t_i = sum_{j=1..3} P_ij u_j,   u_ik = P_ik [dta_k > 0],  l_ik = P_ik [dta_k < 0].

The left factor is the paper's P of eq 22 (``rows="paper"``, the default: its six rows, of rank
2) or, as an option, the two orthonormal motor-space rows B of
:func:`identification.projection.motion_basis` (``rows="motor"``); both have the null space
range(A^T) (module docstring there): the same equations, weighted differently in least squares
(with B, independent white noise on the three commands stays white). The statistics count two
independent equations per sample either way. Units (:mod:`gpm.units`): f in counts with dta in
rad/s, D in N m, u in counts, so k is in counts/(N m).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from gpm import Board, Friction, IdentificationError, InputError, Robot
from gpm.friction import coulomb_from_rows, regressor
from identification import projection, stacking
from identification.lstsq import COND_LIMIT, COND_WARN
from identification.prediction import Prediction, friction_counts, make_prediction
from identification.samples import Samples
from identification.stacking import velocity_threshold_for

PAPER_NAMES = ("k", "fv1", "fv2", "fv3", "d1+fs1", "d1-fs1", "d2+fs2", "d2-fs2", "d3+fs3", "d3-fs3")
"""The ten unknowns of eq 26, in that order."""

FRICTION_NAMES = PAPER_NAMES[1:]

RANK_PER_SAMPLE = 2
"""Independent equations per sample: the closed chain's degrees of freedom (rank of P and of B)."""


def std_kind(lags: int | None) -> str:
    """What a result's standard deviations are, for tables and JSON."""
    if lags is None:
        return "white: assumes independent residuals (optimistic for filtered data)"
    return f"Newey-West HAC, Bartlett bandwidth {lags} samples (correlated residuals)"


def left_factor(robot: Robot, theta: np.ndarray, rows: str) -> np.ndarray:
    """(N, r, 6) rows annihilating A^T: the paper's P (r = 6, eq 22) or the motor basis B (r = 2)."""
    if rows == "motor":
        return projection.motion_basis(robot, theta)
    if rows == "paper":
        return projection.projectors(robot, theta)
    raise InputError(
        f"rows={rows!r} must be 'motor' (2 orthonormal rows) or 'paper' (the 6 rows of P, eq 22)",
        name="rows",
        value=rows,
        expected=("motor", "paper"),
    )


def friction_regressor(Pa: np.ndarray, dta: np.ndarray) -> np.ndarray:
    """The nine friction columns of eq 27 (N, r, 9) from P's active block Pa (N, r, 3), dta (N, 3).

    Order fv1..3, then d_k + fs_k, d_k - fs_k per joint k (eq 26): P's column of joint k times
    eq 23's linear form in (fv, d + fs, d - fs) (:func:`gpm.friction.regressor`: dta_k, [dta_k > 0],
    [dta_k < 0], a half each at rest).
    """
    n, r, _ = Pa.shape
    cols = regressor(dta)  # (N, 3, 3): per joint (v, c+, c-)
    out = np.empty((n, r, 9))
    out[:, :, 0:3] = Pa * cols[:, None, :, 0]
    out[:, :, 3::2] = Pa * cols[:, None, :, 1]
    out[:, :, 4::2] = Pa * cols[:, None, :, 2]
    return out


def friction_hints(dta: np.ndarray) -> dict[str, str]:
    """Why a friction column may be zero: the joint never moves in that direction (dta (n, 3),
    or joint velocities (n, 6), active first [rad/s])."""
    hints = {}
    for k in range(3):
        if not np.any(dta[:, k] > 0):
            hints[f"d{k + 1}+fs{k + 1}"] = f"active joint {k + 1} never moves with dta{k + 1} > 0"
        if not np.any(dta[:, k] < 0):
            hints[f"d{k + 1}-fs{k + 1}"] = f"active joint {k + 1} never moves with dta{k + 1} < 0"
        if not np.any(dta[:, k] != 0):
            hints[f"fv{k + 1}"] = f"active joint {k + 1} does not move"
    return hints


def paper_equations(robot: Robot, samples: Samples, rows: str = "paper") -> tuple[np.ndarray, np.ndarray]:
    """Per-sample W (N, r, 10) and t (N, r) of eqs 25-28, r rows per sample (module docstring)."""
    P = left_factor(robot, samples.theta, rows)
    D = projection.inverse_dynamics(robot, samples.theta, samples.dtheta, samples.ddtheta)
    Pa = P[:, :, :3]
    n, r, _ = P.shape
    W = np.empty((n, r, 10))
    W[:, :, 0] = np.einsum("nij,nj->ni", P, D)
    W[:, :, 1:] = friction_regressor(Pa, samples.dtheta[:, :3])
    t = np.einsum("nij,nj->ni", Pa, samples.command)
    return W, t


def paper_regressor(robot: Robot, samples: Samples, rows: str = "paper") -> tuple[np.ndarray, np.ndarray]:
    """Stacked W (N r, 10) and t (N r,) of eqs 25-28 over all samples (no selection, no filter)."""
    W, t = paper_equations(robot, samples, rows)
    return W.reshape(-1, 10), t.reshape(-1)


@dataclass(frozen=True, eq=False)
class PaperResult:
    """The ten parameters of eq 26 with their statistics.

    Attributes:
        p: Estimate in the order of :data:`PAPER_NAMES` [counts/(N m), counts/(rad/s), counts].
        std: Standard deviations of p: Newey-West (:mod:`identification.hac`, residuals correlated
            by the filter) by default, white if ``covariance="white"`` (:attr:`lags` None).
        cov: Covariance of p (10, 10), the same kind.
        cond: Condition number of the stacked W, columns scaled to unit norm.
        sigma: Residual standard deviation of eq 25 [counts], 2 independent equations per sample.
        n_samples: Samples used (after removing slow ones).
        rows: Left factor used, "motor" or "paper".
        white_std: Standard deviations assuming independent residuals (optimistic for filtered data).
        lags: Bandwidth of the HAC covariance [samples], None if white.
    """

    p: np.ndarray
    std: np.ndarray
    cov: np.ndarray
    cond: float
    sigma: float
    n_samples: int
    rows: str
    white_std: np.ndarray
    lags: int | None

    names = PAPER_NAMES

    @property
    def k(self) -> float:
        """Counts per newton-metre [counts/(N m)]."""
        return float(self.p[0])

    @property
    def fv(self) -> np.ndarray:
        """Viscous coefficients (3,) [counts/(rad/s)]."""
        return self.p[1:4].copy()

    @property
    def d_plus_fs(self) -> np.ndarray:
        """d_i + fs_i (3,) [counts]: the constant part of f when dta_i > 0."""
        return self.p[4::2].copy()

    @property
    def d_minus_fs(self) -> np.ndarray:
        """d_i - fs_i (3,) [counts]: the constant part of f when dta_i < 0."""
        return self.p[5::2].copy()

    @property
    def fs(self) -> np.ndarray:
        """Coulomb friction fs_i = ((d+fs) - (d-fs)) / 2 (3,) [counts]."""
        return coulomb_from_rows(self.d_plus_fs, self.d_minus_fs)[0]

    @property
    def d(self) -> np.ndarray:
        """Zero drift d_i = ((d+fs) + (d-fs)) / 2 (3,) [counts]."""
        return coulomb_from_rows(self.d_plus_fs, self.d_minus_fs)[1]

    def _half_std(self, sign: float) -> np.ndarray:
        i, j = np.arange(4, 10, 2), np.arange(5, 10, 2)
        var = self.cov[i, i] + self.cov[j, j] + 2 * sign * self.cov[i, j]
        return 0.5 * np.sqrt(np.maximum(var, 0.0))

    @property
    def fs_std(self) -> np.ndarray:
        """Standard deviation of fs (3,) [counts]."""
        return self._half_std(-1.0)

    @property
    def d_std(self) -> np.ndarray:
        """Standard deviation of d (3,) [counts]."""
        return self._half_std(+1.0)

    def board(self, period: float = Board().period) -> Board:
        """The board record with the identified k."""
        return Board(k=self.k, period=period)

    def friction(self) -> Friction:
        """The identified friction as a :class:`gpm.Friction` (raises if fv or fs < 0)."""
        return Friction(fv=tuple(self.fv), fs=tuple(self.fs), d=tuple(self.d))

    def predict(self, robot: Robot, samples: Samples) -> Prediction:
        """Commands of ``samples``' motion by eq 24 with these parameters (:mod:`.prediction`)."""
        B = projection.motion_basis(robot, samples.theta)
        D = projection.inverse_dynamics(robot, samples.theta, samples.dtheta, samples.ddtheta)
        f = friction_counts(self.fv, self.d_plus_fs, self.d_minus_fs, samples.dtheta[:, :3])
        return make_prediction(samples.t, B, self.k * D, f)

    def table(self) -> str:
        """The estimate in the layout of the paper's Table 2, with +/- one standard deviation."""

        def row(label: str, values: np.ndarray, stds: np.ndarray) -> str:
            cells = "".join(f"{v:>12.1f} ± {s:<8.2g}" for v, s in zip(values, stds, strict=True))
            return f"{label:<12}{cells}"

        i_up, i_lo = np.arange(4, 10, 2), np.arange(5, 10, 2)
        lines = [
            "Identified parameters (board units; velocity in rad/s), estimate ± 1 standard deviation",
            f"(standard deviation: {std_kind(self.lags)})",
            f"{'':<12}" + "".join(f"{'active joint ' + str(j):>23}" for j in (1, 2, 3)),
            row("fv", self.fv, self.std[1:4]),
            row("d + fs", self.d_plus_fs, self.std[i_up]),
            row("d - fs", self.d_minus_fs, self.std[i_lo]),
            row("fs", self.fs, self.fs_std),
            row("d", self.d, self.d_std),
            f"{'k (shared)':<12}{self.k:>12.1f} ± {self.std[0]:<8.2g}",
            f"condition number {self.cond:.4g}; {self.n_samples} samples ({self.rows} rows); "
            f"residual sigma {self.sigma:.4g} counts",
        ]
        return "\n".join(lines)


def identify_paper(
    robot: Robot,
    samples: Samples,
    *,
    velocity_threshold: float | None = None,
    rows: str = "paper",
    parallel_cutoff: float | None = None,
    weights: npt.ArrayLike | None = None,
    cond_limit: float = COND_LIMIT,
    cond_warn: float = COND_WARN,
    covariance: str = "hac",
) -> PaperResult:
    """Eqs 24-28 by least squares, with Table 1 (``robot.params``) known.

    Args:
        robot: The model whose link parameters give D.
        samples: States and commands (e.g. :func:`identification.samples.from_log`).
        velocity_threshold: Samples with some |dta_i| <= this are dropped [rad/s]; by default
            0.1 for a measured log (``samples.measured``), else 0.02
            (:func:`identification.stacking.velocity_threshold_for`).
        rows: "paper" (the 6 rows of P, eq 22: the paper's method, default) or "motor" (2
            orthonormal rows per sample: the same equations, weighted so that white command
            noise stays white; module docstring).
        parallel_cutoff: Cut-off [Hz] of the parallel filter of both sides
            (:mod:`identification.stacking`), None for none.
        weights: Optional positive weight per sample (N,), before the slow ones are dropped.
        cond_limit: Condition number above which the data count as not exciting (error).
        cond_warn: Condition number above which a warning is issued.
        covariance: "hac" (Newey-West, default) or "white" (independent residuals).

    Raises:
        IdentificationError: too few samples, or parameters not excited (named).
        InputError: bad rows, weights, threshold, cut-off or covariance.
        SingularityError: a sample at a singular pose.
    """
    if not isinstance(samples, Samples):
        raise InputError(
            f"samples must be identification.Samples, got {type(samples).__name__}",
            name="samples",
            value=samples,
        )
    W, t = paper_equations(robot, samples, rows)
    threshold = velocity_threshold_for(samples, velocity_threshold)
    fit, _, mask = stacking.fit(
        W, t, samples, PAPER_NAMES, friction_hints, threshold, parallel_cutoff, weights,
        cond_limit, cond_warn, rank=RANK_PER_SAMPLE, covariance=covariance,
    )  # fmt: skip
    check_scale(float(fit.x[0]))
    return PaperResult(
        fit.x, fit.std, fit.cov, fit.cond, fit.sigma, int(mask.sum()), rows, fit.white_std, fit.lags
    )


def check_scale(k: float) -> float:
    """k [counts/(N m)] if it is a positive finite scale, else :class:`gpm.IdentificationError`.

    A board scale of eq 24 that is zero or negative means the commands do not explain the motion
    (a corrupt command, a sign convention opposite to the encoders', or commands logged from
    another run).
    """
    if not (np.isfinite(k) and k > 0):
        raise IdentificationError(
            f"identified k={k:.6g} counts/(N m) is not a positive scale: the logged commands do not "
            f"explain the motion (a corrupt command, a sign opposite to the encoders', another run's log)",
            parameters=("k",),
        )
    return k
