"""Identification of the closed chain's base inertial parameters together with friction.

Eq 24 with the inertial parameters unknown: D = T^T Y pi (:mod:`identification.inertial`), so with
the motor-space basis B (2 rows per sample, :mod:`identification.projection`)

    B T^T Y (k pi) + B_a f = B_a u,                     f of eq 23 in counts, u in counts.

k and pi enter only as their product: the unknowns are k pi_base (the base parameters scaled by k,
in counts times kg, kg m, kg m^2 per N m) and the nine friction parameters of eq 26 (counts), all
linear. The scale k is not separable from the data alone (doubling k and halving every inertia gives
the same commands); with a trusted model of the links (Table 1) it follows as the ratio of the
identified k pi_base to the model's pi_base, weighted by the regressor (:attr:`FullResult.k`):
k = argmin |W_b (x_b - k pi_b,model)|.

The elbows' friction (Coulomb and viscous on tb_i - ta_i, :mod:`identification.passive_friction`)
adds two columns per elbow with ``passive_friction=True``, identified with the rest for the elbows
the data excite (the others, and estimates the data cannot tell from zero, reported as such). By
default (False) it is left out, as in the paper (SPEC.md section 4: the passive joints are well
lubricated): on the paper's circle six more unknowns cost the other parameters more accuracy
than frictionless elbows do (module docstring there).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from gpm import IdentificationError, InputError, Robot
from identification import inertial, projection, stacking
from identification import passive_friction as pf
from identification.inertial import BaseParameters
from identification.lstsq import COND_LIMIT, COND_WARN
from identification.paper_method import (
    FRICTION_NAMES,
    RANK_PER_SAMPLE,
    check_scale,
    friction_hints,
    friction_regressor,
    std_kind,
)
from identification.prediction import Prediction, friction_counts, make_prediction
from identification.samples import Samples
from identification.stacking import velocity_threshold_for


def full_equations(
    robot: Robot, samples: Samples, base: BaseParameters, elbows: tuple[int, ...] = ()
) -> tuple[np.ndarray, np.ndarray]:
    """Per-sample [B T^T Y_base, friction columns, elbow columns] (N, 2, r + 9 + 2 len(elbows))
    and B_a u (N, 2) [counts]; ``elbows``: those (0-based) whose friction is a column pair
    (:func:`identification.passive_friction.passive_columns`)."""
    Yb = inertial.projected_regressor(robot, samples.theta, samples.dtheta, samples.ddtheta, base.base)
    B = projection.motion_basis(robot, samples.theta)
    Ba = B[:, :, :3]
    parts = [Yb, friction_regressor(Ba, samples.dtheta[:, :3])]
    if elbows:
        parts.append(pf.passive_columns(B, samples.dtheta, elbows))
    return np.concatenate(parts, axis=2), np.einsum("nij,nj->ni", Ba, samples.command)


def full_regressor(
    robot: Robot, samples: Samples, base: BaseParameters, elbows: tuple[int, ...] = ()
) -> tuple[np.ndarray, np.ndarray]:
    """Stacked :func:`full_equations` (2N, c) and (2N,) over all samples (no selection)."""
    W, y = full_equations(robot, samples, base, elbows)
    return W.reshape(-1, W.shape[2]), y.reshape(-1)


@dataclass(frozen=True, eq=False)
class FullResult:
    """Base inertial parameters (scaled by k) and friction, with statistics.

    Attributes:
        base: The reduction (names and combinations of the base parameters).
        x: Estimate: k pi_base (r,), then fv1..3, d1+fs1, d1-fs1, ... (9,), then fv_b<i>, fs_b<i>
            of each identified elbow [counts units].
        std: Standard deviations of x: Newey-West (:mod:`identification.hac`) by default, white if
            ``covariance="white"`` (:attr:`lags` None).
        cov: Covariance of x, the same kind.
        cond: Condition number of the stacked regressor (unit-norm columns).
        sigma: Residual standard deviation [counts].
        n_samples: Samples used.
        k: Scale k [counts/(N m)] from the model's link parameters (module docstring).
        k_std: Its standard deviation.
        model_base: The model's base parameters pi_base (r,) [SI], from ``robot`` (Table 1).
        white_std: Standard deviations of x assuming independent residuals (optimistic when filtered).
        lags: Bandwidth of the HAC covariance [samples], None if white.
        passive: The elbows' friction: estimates, deviations, or why an elbow is not identified.
    """

    base: BaseParameters
    x: np.ndarray
    std: np.ndarray
    cov: np.ndarray
    cond: float
    sigma: float
    n_samples: int
    k: float
    k_std: float
    model_base: np.ndarray
    white_std: np.ndarray
    lags: int | None
    passive: pf.PassiveFriction = field(default_factory=pf.PassiveFriction)

    @property
    def names(self) -> list[str]:
        """Names of x: the base combinations, the motors' friction, the elbows' friction."""
        return [*self.base.combinations(), *FRICTION_NAMES, *pf.parameter_names(self.passive.elbows)]

    @property
    def k_pi_base(self) -> np.ndarray:
        """k pi_base (r,) [counts/(N m) times kg, kg m, kg m^2]."""
        return self.x[: len(self.base)].copy()

    @property
    def pi_base(self) -> np.ndarray:
        """pi_base = (k pi_base) / k (r,) [kg, kg m, kg m^2], with k from the model (module docstring)."""
        return self.k_pi_base / self.k

    @property
    def fv(self) -> np.ndarray:
        """Viscous friction (3,) [counts/(rad/s)]."""
        return self.x[len(self.base) : len(self.base) + 3].copy()

    @property
    def d_plus_fs(self) -> np.ndarray:
        """d_i + fs_i (3,) [counts]."""
        r = len(self.base)
        return self.x[r + 3 : r + 9 : 2].copy()

    @property
    def d_minus_fs(self) -> np.ndarray:
        """d_i - fs_i (3,) [counts]."""
        r = len(self.base)
        return self.x[r + 4 : r + 9 : 2].copy()

    def predict(self, robot: Robot, samples: Samples) -> Prediction:
        """Commands of ``samples``' motion from the identified model (:mod:`.prediction`).

        k D is replaced by T^T Y pi_eq, pi_eq having the identified k pi_base and zero dependent
        parameters: the same projected torques (only those are determined).
        """
        pi_eq = self.base.expand(self.k_pi_base)
        kD = np.einsum(
            "nik,k->ni",
            inertial.joint_regressor(robot, samples.theta, samples.dtheta, samples.ddtheta),
            pi_eq,
        )
        B = projection.motion_basis(robot, samples.theta)
        f = friction_counts(self.fv, self.d_plus_fs, self.d_minus_fs, samples.dtheta[:, :3])
        elbows = self.passive.elbows
        if elbows:  # the elbows' generalized friction, f_i (e_tb_i - e_ta_i) [counts]
            r = len(self.base) + 9
            fe = pf.passive_columns(np.eye(6)[None].repeat(len(samples), 0), samples.dtheta, elbows)
            kD = kD + np.einsum("nic,c->ni", fe, self.x[r:])
        return make_prediction(samples.t, B, kD, f)

    def table(self) -> str:
        """Base parameters and friction as text: estimate, deviation, estimate / k, model value."""
        r = len(self.base)
        combos = self.base.combinations()
        width = max(len(c) for c in combos)
        lines = [
            f"{'base parameter':<{width}}  {'k*value':>12}  {'std':>9}  "
            f"{'value [SI]':>12}  {'model [SI]':>12}",
        ]
        for j in range(r):
            lines.append(
                f"{combos[j]:<{width}}  {self.x[j]:>12.5g}  {self.std[j]:>9.2g}  "
                f"{self.x[j] / self.k:>12.5g}  {self.model_base[j]:>12.5g}"
            )
        for j, name in enumerate(self.names[r:]):
            lines.append(f"{name:<{width}}  {self.x[r + j]:>12.5g}  {self.std[r + j]:>9.2g}")
        lines.append(
            f"k from the model's links: {self.k:.6g} ± {self.k_std:.2g} counts/(N m); condition number "
            f"{self.cond:.4g}; {self.n_samples} samples; residual sigma {self.sigma:.4g} counts"
        )
        lines.append(f"standard deviations: {std_kind(self.lags)}")
        lines.append("passive joints' friction (on dtb_i - dta_i):")
        lines += ["  " + line for line in self.passive.lines()]
        return "\n".join(lines)


def identify_full(
    robot: Robot,
    samples: Samples,
    *,
    base: BaseParameters | None = None,
    velocity_threshold: float | None = None,
    parallel_cutoff: float | None = None,
    weights: npt.ArrayLike | None = None,
    cond_limit: float = COND_LIMIT,
    cond_warn: float = COND_WARN,
    covariance: str = "hac",
    passive_friction: bool = False,
) -> FullResult:
    """Base parameters k pi_base and friction by least squares on the projected equations.

    Args:
        robot: Geometry (and the link model used only to derive k).
        samples: States and commands.
        base: Base-parameter reduction; computed by :func:`inertial.base_parameters` if None.
        velocity_threshold: Samples with some |dta_i| <= this are dropped [rad/s] (and with some
            |dtb_i - dta_i| <= this, for the elbows identified); by default 0.1 for a measured
            log (``samples.measured``), else 0.02
            (:func:`identification.stacking.velocity_threshold_for`).
        parallel_cutoff: Cut-off [Hz] of the parallel filter (:mod:`identification.stacking`), or None.
        weights: Optional positive weight per sample (N,), before the slow ones are dropped.
        cond_limit: Condition number above which the data count as not exciting (error).
        cond_warn: Condition number above which a warning is issued.
        covariance: "hac" (Newey-West, default) or "white" (independent residuals).
        passive_friction: Identify the elbows' friction too (:mod:`identification.passive_friction`)
            for the elbows that move enough; those that do not, or all of them when the data do
            not identify it with the other parameters, are reported in :attr:`FullResult.passive`
            with why. False (default): the paper's model, frictionless elbows.

    Raises:
        IdentificationError: too few samples, or parameters not excited (named).
        InputError: bad weights, threshold, covariance or passive_friction.
    """
    if not isinstance(samples, Samples):
        raise InputError(
            f"samples must be identification.Samples, got {type(samples).__name__}",
            name="samples",
            value=samples,
        )
    if not isinstance(passive_friction, bool):
        raise InputError(
            f"passive_friction={passive_friction!r} must be True or False",
            name="passive_friction",
            value=passive_friction,
        )
    base = inertial.base_parameters(robot) if base is None else base
    threshold = velocity_threshold_for(samples, velocity_threshold)
    args = (threshold, parallel_cutoff, weights, cond_limit, cond_warn, covariance)
    if not passive_friction:
        return _fit(robot, samples, base, (), dict.fromkeys(range(3), pf.NOT_MODELLED), *args)
    elbows, reasons = pf.excited_elbows(samples.dtheta, samples.moving_mask(threshold), threshold)
    try:
        return _fit(robot, samples, base, elbows, reasons, *args)
    except IdentificationError as exc:
        if not elbows:
            raise
        why = f"the data do not identify it with the other parameters ({exc})"
        return _fit(robot, samples, base, (), dict.fromkeys(range(3), why) | reasons, *args)


def _hints(dtheta: np.ndarray) -> dict[str, str]:
    return friction_hints(dtheta) | pf.passive_hints(dtheta)


def _fit(
    robot: Robot,
    samples: Samples,
    base: BaseParameters,
    elbows: tuple[int, ...],
    reasons: dict[int, str],
    threshold: float,
    parallel_cutoff: float | None,
    weights: npt.ArrayLike | None,
    cond_limit: float,
    cond_warn: float,
    covariance: str,
) -> FullResult:
    """One least-squares fit with the friction columns of ``elbows``."""
    names = [*base.combinations(), *FRICTION_NAMES, *pf.parameter_names(elbows)]
    W, y = full_equations(robot, samples, base, elbows)
    fit, W, mask = stacking.fit(
        W, y, samples, names, _hints, threshold, parallel_cutoff, weights,
        cond_limit, cond_warn, rank=RANK_PER_SAMPLE, covariance=covariance, elbows=elbows,
    )  # fmt: skip
    # k = argmin |W_b (x_b - k pi_b)|: linear in x_b, k = c^T x_b
    r = len(base)
    model_base = base.of(inertial.standard_parameters(robot))
    g = W[:, :r] @ model_base
    c = W[:, :r].T @ g / (g @ g)
    k = check_scale(float(c @ fit.x[:r]))
    k_std = float(np.sqrt(c @ fit.cov[:r, :r] @ c))
    values = [np.full(3, np.nan) for _ in range(4)]  # fv, fs, fv_std, fs_std
    for j, i in enumerate(elbows):
        for q, col in enumerate((r + 9 + 2 * j, r + 10 + 2 * j)):
            values[q][i], values[2 + q][i] = fit.x[col], fit.std[col]
    fv_motors, fs_motors = fit.x[r : r + 3], 0.5 * (fit.x[r + 3 : r + 9 : 2] - fit.x[r + 4 : r + 9 : 2])
    scale = (float(np.mean(np.abs(fv_motors))), float(np.mean(np.abs(fs_motors))))
    scale = scale if samples.measured else (0.0, 0.0)  # the bias floor of estimated states only
    passive = pf.PassiveFriction(*values, k=k, reasons=dict(sorted(reasons.items())), motor_scale=scale)
    return FullResult(
        base, fit.x, fit.std, fit.cov, fit.cond, fit.sigma, int(mask.sum()), k, k_std, model_base,
        fit.white_std, fit.lags, passive,
    )  # fmt: skip
