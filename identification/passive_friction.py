"""The elbows' friction in the identification equations, and its report (issue 13).

An elbow i with Coulomb friction fs_i and viscous friction fv_i on its relative rate
w_i = dtb_i - dta_i exerts f_i = fs_i sign(w_i) + fv_i w_i (no offset: the board's drift d acts
on the motors only), whose generalized force in the paper's angles is f_i (e_tb_i - e_ta_i)
(power f_i w_i). Eq 24 extended with it, in counts (k f_i):

    B T^T Y (k pi) + B_a f_a + sum_i (B[:, 3+i] - B[:, i]) (k fv_i w_i + k fs_i sign(w_i)) = B_a u,

linear in k fv_i [counts/(rad/s)] and k fs_i [counts]: two columns per elbow
(:func:`passive_columns`), sign() by :func:`gpm.friction.friction` with the exact sign. SI
values are the identified ones divided by the full method's k.

Excitation. An elbow's columns vanish when it does not move relative to its link (a path along
a circle about that chain's base joint keeps d_i, hence tb_i - ta_i, constant), and its sign is
unreliable where its rate is small: samples with |w_i| <= the velocity threshold are left out,
and an elbow that moves in fewer than :data:`ELBOW_MOVING_FRACTION` of the samples is not
identified (reported, with why).

Reading the estimates (:meth:`PassiveFriction.status`). A friction coefficient is >= 0. An
estimate is *near zero* when it is within :data:`NEAR_ZERO_STD` standard deviations of zero or,
for states estimated from a measured log (``Samples.measured``), below
:data:`NEAR_ZERO_FRACTION` of the motors' identified coefficient of the same kind: on filtered,
quantized data the estimates carry biases larger than their deviations (the motors' friction is
off by about that fraction, tests/test_identification.py), so smaller values are not told from
zero. A negative estimate beyond that is *not identified*: friction cannot be
negative, the columns then absorb other model errors. Measured on the simulated GPM2002 (the
optimized excitation, 17-bit encoders, 20 Hz filter): elbows of 0.03-0.05 N m Coulomb are
recovered within 0.01 N m; viscous coefficients of 0.01-0.02 N m s/rad are near zero there.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from gpm.friction import friction_array

ELBOW_MOVING_FRACTION = 0.1
"""An elbow whose relative rate exceeds the velocity threshold in fewer than this fraction of the
samples kept for the motors is not identified (its Coulomb term would rest on too few)."""

NEAR_ZERO_STD = 3.0
"""An identified elbow parameter within this many standard deviations of zero is near zero."""

NEAR_ZERO_FRACTION = 0.05
"""... or below this fraction of the motors' identified coefficient of the same kind."""

NOT_MODELLED = "not modelled (passive_friction=False: frictionless elbows, the paper's model)"
"""The reason given for every elbow when the full method leaves their friction out."""


def parameter_names(elbows: tuple[int, ...]) -> list[str]:
    """Names of the columns of :func:`passive_columns`: fv_b<i>, fs_b<i> per elbow (1-based)."""
    return [name for i in elbows for name in (f"fv_b{i + 1}", f"fs_b{i + 1}")]


def elbow_rates(dtheta: np.ndarray) -> np.ndarray:
    """w = dtb - dta (N, 3) [rad/s] of joint velocities (N, 6) in the paper's order."""
    return dtheta[:, 3:] - dtheta[:, :3]


def passive_columns(B: np.ndarray, dtheta: np.ndarray, elbows: tuple[int, ...]) -> np.ndarray:
    """(N, r, 2 len(elbows)) columns of k fv_i, k fs_i (module docstring) from the left factor
    B (N, r, 6) and the joint velocities (N, 6) [rad/s]."""
    w = elbow_rates(dtheta)
    c = friction_array(w, 0.0, 1.0, 0.0)  # sign(w), 0 at rest (eq 23's kernel, exact sign)
    out = np.empty((B.shape[0], B.shape[1], 2 * len(elbows)))
    for k, i in enumerate(elbows):
        lever = B[:, :, 3 + i] - B[:, :, i]  # B (e_tb_i - e_ta_i)
        out[:, :, 2 * k] = lever * w[:, None, i]
        out[:, :, 2 * k + 1] = lever * c[:, None, i]
    return out


def excited_elbows(dtheta: np.ndarray, keep: np.ndarray, threshold: float) -> tuple[tuple[int, ...], dict]:
    """The elbows that move enough to be identified, and why the others are not.

    Args:
        dtheta: Joint velocities (N, 6) [rad/s].
        keep: The samples kept for the motors (N,) bool.
        threshold: The velocity threshold [rad/s].
    """
    w = np.abs(elbow_rates(dtheta[keep]))
    n = int(keep.sum())
    elbows, reasons = [], {}
    for i in range(3):
        moving = int(np.count_nonzero(w[:, i] > threshold))
        if n and moving >= ELBOW_MOVING_FRACTION * n:
            elbows.append(i)
        else:
            reasons[i] = (
                f"elbow {i + 1} barely moves relative to La{i + 1}: |dtb{i + 1} - dta{i + 1}| > "
                f"{threshold:g} rad/s in {moving} of {n} samples (fewer than {ELBOW_MOVING_FRACTION:.0%})"
            )
    return tuple(elbows), reasons


def passive_hints(dtheta: np.ndarray) -> dict[str, str]:
    """Why an elbow's column may be zero in the samples used (velocities (n, 6) [rad/s])."""
    w = elbow_rates(dtheta)
    hints = {}
    for i in range(3):
        if not np.any(w[:, i] != 0):
            hints[f"fv_b{i + 1}"] = hints[f"fs_b{i + 1}"] = (
                f"elbow {i + 1} does not move relative to La{i + 1}"
            )
    return hints


def _nan3() -> np.ndarray:
    return np.full(3, np.nan)


@dataclass(frozen=True, eq=False)
class PassiveFriction:
    """The elbows' friction as the full method identified it, in counts (like Table 2), or why not.

    Attributes:
        fv: Viscous friction k fv_i (3,) [counts/(rad/s)]; NaN for an elbow not identified.
        fs: Coulomb friction k fs_i (3,) [counts]; NaN likewise.
        fv_std: Standard deviations of fv (3,), the full method's kind; NaN likewise.
        fs_std: Standard deviations of fs (3,); NaN likewise.
        k: The full method's k [counts/(N m)], for the SI values.
        reasons: Elbow index (0-based) -> why it was not identified.
        motor_scale: The motors' mean identified |fv| [counts/(rad/s)] and fs [counts], the
            scale of :data:`NEAR_ZERO_FRACTION` (zeros for exact states).
    """

    fv: np.ndarray = field(default_factory=_nan3)
    fs: np.ndarray = field(default_factory=_nan3)
    fv_std: np.ndarray = field(default_factory=_nan3)
    fs_std: np.ndarray = field(default_factory=_nan3)
    k: float = float("nan")
    reasons: dict[int, str] = field(default_factory=lambda: dict.fromkeys(range(3), NOT_MODELLED))
    motor_scale: tuple[float, float] = (float("nan"), float("nan"))

    @property
    def elbows(self) -> tuple[int, ...]:
        """The elbows whose friction was estimated (0-based)."""
        return tuple(i for i in range(3) if i not in self.reasons)

    @property
    def fv_si(self) -> np.ndarray:
        """fv_i [N m s/rad] (3,): fv / k."""
        return self.fv / self.k

    @property
    def fs_si(self) -> np.ndarray:
        """fs_i [N m] (3,): fs / k."""
        return self.fs / self.k

    def status(self, elbow: int, which: str) -> str:
        """ "identified", "near zero", "negative" (not identified) or "not estimated" for
        ``which`` ("fv" or "fs") of elbow (0-based) (module docstring)."""
        if elbow in self.reasons:
            return "not estimated"
        j = ("fv", "fs").index(which)
        x, sd = ((self.fv, self.fv_std), (self.fs, self.fs_std))[j]
        if abs(x[elbow]) <= max(NEAR_ZERO_STD * sd[elbow], NEAR_ZERO_FRACTION * self.motor_scale[j]):
            return "near zero"
        return "identified" if x[elbow] > 0.0 else "negative"

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready (None where not estimated)."""

        def values(x: np.ndarray) -> list[float | None]:
            return [None if np.isnan(v) else float(v) for v in x]

        return {
            "fv": values(self.fv),
            "fs": values(self.fs),
            "fv_std": values(self.fv_std),
            "fs_std": values(self.fs_std),
            "fv_si": values(self.fv_si),
            "fs_si": values(self.fs_si),
            "status": {f"elbow {i + 1}": {w: self.status(i, w) for w in ("fv", "fs")} for i in range(3)},
            "not_estimated": {f"elbow {i + 1}": why for i, why in self.reasons.items()},
        }

    def lines(self) -> list[str]:
        """The report: per elbow, the estimates (counts and SI) and their reading, or why none."""
        out = []
        for i in range(3):
            if i in self.reasons:
                out.append(f"elbow {i + 1}: not estimated: {self.reasons[i]}")
                continue
            parts = []
            for name, x, sd, si, unit in (
                ("fv", self.fv[i], self.fv_std[i], self.fv_si[i], "N m s/rad"),
                ("fs", self.fs[i], self.fs_std[i], self.fs_si[i], "N m"),
            ):
                status = self.status(i, name)
                tag = {
                    "identified": "",
                    "near zero": " (near zero)",
                    "negative": " (negative: not identified)",
                }
                parts.append(f"{name} {x:.4g} ± {sd:.2g} counts = {si:.3g} {unit}{tag[status]}")
            out.append(f"elbow {i + 1}: " + "; ".join(parts))
        return out
