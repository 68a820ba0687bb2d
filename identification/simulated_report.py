"""The record of a simulated identification run: both methods against the plant's truth.

:class:`IdentificationReport` is what :func:`identification.simulated_run.identify` returns; its
:meth:`~IdentificationReport.as_dict` is the JSON of ``gpm identify``. Board units as in Table 2
(velocity in rad/s, :mod:`gpm.units`). Standard deviations are Newey-West's (correlated residuals,
:mod:`identification.hac`); ``z`` entries are (estimate - truth) / std, which also show systematic
errors (biases the deviations do not cover).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from gpm import Friction
from identification.full_method import FullResult
from identification.paper_method import PaperResult
from identification.records import friction_record, full_record, paper_record


def _z(
    est: dict[str, Any],
    k_std: float,
    fv_std: np.ndarray,
    fs_std: np.ndarray,
    d_std: np.ndarray,
    truth: dict[str, Any],
) -> dict[str, Any]:
    """(estimate - truth) / std for k, fv, fs, d (standard normal if unbiased and the std right)."""
    stds = {"k": k_std, "fv": fv_std, "fs": fs_std, "d": d_std}
    out: dict[str, Any] = {}
    for key, sd in stds.items():
        z = (np.asarray(est[key], dtype=float) - np.asarray(truth[key], dtype=float)) / np.asarray(sd)
        out[key] = float(z) if z.ndim == 0 else z.tolist()
    return out


def _relative(est: dict[str, Any], truth: dict[str, Any]) -> dict[str, Any]:
    """(estimate - truth) / |truth| for each entry of a parameter dictionary."""
    out: dict[str, Any] = {}
    for key, t in truth.items():
        e, tt = np.asarray(est[key], dtype=float), np.asarray(t, dtype=float)
        r = (e - tt) / np.abs(tt)
        out[key] = float(r) if r.ndim == 0 else r.tolist()
    return out


@dataclass(frozen=True, eq=False)
class IdentificationReport:
    """One simulated identification run and both identifications.

    Attributes:
        trajectory: Name of the reference ("circle-0.2", "excitation" or "custom").
        exact: Whether the true states were used (no quantization, no differentiation).
        duration: Simulated time [s].
        log_samples: Samples in the log.
        tracking_rmse: End-effector tracking error of the run, eq 34 [m].
        paper: The paper's method (eq 26).
        full: The full method (base parameters and friction).
        truth_k: The plant's k [counts/(N m)].
        truth_friction: The plant's friction (board units).
        truth_base: The true base parameters pi_base [SI] (from the simulated robot).
        truth_passive: The plant's elbow friction (viscous (3,) [N m s/rad], Coulomb (3,) [N m]).
        conditions: Condition numbers {"circle": {"paper", "full"}, "excitation": {...}} of the
            two reference paths (analytic states, one lap / period), besides those of this run.
        timing: Wall times [s]: "simulate", "prepare" (log to samples), "paper", "full", "identify".
    """

    trajectory: str
    exact: bool
    duration: float
    log_samples: int
    tracking_rmse: float
    paper: PaperResult
    full: FullResult
    truth_k: float
    truth_friction: Friction
    truth_base: np.ndarray
    conditions: Mapping[str, Mapping[str, float]] = field(default_factory=dict)
    truth_passive: tuple[tuple[float, ...], tuple[float, ...]] = ((0.0,) * 3, (0.0,) * 3)
    timing: Mapping[str, float] = field(default_factory=dict)

    def _truth(self) -> dict[str, Any]:
        f = self.truth_friction
        return {"k": self.truth_k, **friction_record(np.asarray(f.fv), f.d_plus_fs, f.d_minus_fs)}

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready record (floats, lists, strings): identified against true values, board units."""
        p, fr = self.paper, self.full
        truth = self._truth()
        paper, full = paper_record(p), full_record(fr)
        r = len(fr.base)
        base = [
            {
                "name": name,
                "value": float(fr.pi_base[j]),
                "truth": float(self.truth_base[j]),
                "std": float(fr.std[j] / fr.k),
                "white_std": float(fr.white_std[j] / fr.k),
                "k_value": float(fr.x[j]),
                "k_truth": float(self.truth_k * self.truth_base[j]),
                "z": float((fr.x[j] - self.truth_k * self.truth_base[j]) / fr.std[j]),
            }
            for j, name in enumerate(fr.base.combinations()[:r])
        ]
        return {
            "run": {
                "trajectory": self.trajectory,
                "exact": self.exact,
                "duration_s": self.duration,
                "log_samples": self.log_samples,
                "tracking_rmse_mm": 1e3 * self.tracking_rmse,
            },
            "units": "board units as in Table 2: k [counts/(N m)], fv [counts/(rad/s)], fs, d [counts]; "
            "base parameters [kg, kg m, kg m^2]",
            "paper_method": {**paper, "z": _z(paper, p.std[0], p.std[1:4], p.fs_std, p.d_std, truth)},
            "full_method": {**full, "k_z": (fr.k - self.truth_k) / fr.k_std, "base_parameters": base},
            "truth": {
                **truth,
                "passive_fv_si": list(self.truth_passive[0]),
                "passive_fs_si": list(self.truth_passive[1]),
            },
            "relative_error": {
                "paper_method": _relative(paper, {k: truth[k] for k in ("k", "fv", "fs", "d")}),
                "full_method": _relative(full, {k: truth[k] for k in ("k", "fv", "fs", "d")}),
            },
            "condition_numbers": {
                "run": {"paper": p.cond, "full": fr.cond},
                **{name: dict(c) for name, c in self.conditions.items()},
            },
            "timing_s": dict(self.timing),
        }

    def table(self) -> str:
        """Identified against true values in the layout of Table 2, then the full method."""
        d = self.as_dict()
        p, t = d["paper_method"], d["truth"]
        run = d["run"]
        source = "true states" if self.exact else "quantized encoders, filtered"
        lines = [
            f"Identification run: {run['trajectory']}, {run['duration_s']:.3g} s, {run['log_samples']} "
            f"samples, {source}; tracking RMSE {run['tracking_rmse_mm']:.3g} mm",
            "",
            "Paper's method (eqs 21-28), board units (velocity in rad/s): identified / true",
            f"{'':<12}" + "".join(f"{'active joint ' + str(j):>24}" for j in (1, 2, 3)),
        ]
        for label, key in (("fv", "fv"), ("d + fs", "d_plus_fs"), ("d - fs", "d_minus_fs"),
                           ("fs", "fs"), ("d", "d")):  # fmt: skip
            cells = "".join(f"{e:>12.1f} /{v:>9.1f}  " for e, v in zip(p[key], t[key], strict=True))
            lines.append(f"{label:<12}{cells}")
        lines.append(f"{'k (shared)':<12}{p['k']:>12.1f} /{t['k']:>9.1f}")
        zmax = max(abs(z) for v in p["z"].values() for z in np.atleast_1d(v))
        lines.append(
            f"condition number {p['condition_number']:.4g}; {p['samples_used']} samples; "
            f"residual sigma {p['residual_sigma']:.4g} counts; largest |error| / std {zmax:.2g}"
        )
        lines.append(f"standard deviations: {p['std_kind']}")
        f = d["full_method"]
        width = max(len(b["name"]) for b in f["base_parameters"])
        head = f"{'combination':<{width}}  {'identified':>12}  {'true':>12}  {'std':>9}  {'z':>6}"
        lines += [
            "",
            "Full method (Pinocchio regressor through the loop closure): base parameters [SI]",
            head,
        ]
        for b in f["base_parameters"]:
            lines.append(
                f"{b['name']:<{width}}  {b['value']:>12.6g}  {b['truth']:>12.6g}  {b['std']:>9.2g}  "
                f"{b['z']:>6.2f}"
            )
        lines.append(
            f"k {f['k']:.1f} (true {t['k']:.1f}); fv {np.round(f['fv'], 1).tolist()}; "
            f"fs {np.round(f['fs'], 1).tolist()}; d {np.round(f['d'], 1).tolist()}"
        )
        lines.append(
            f"condition number {f['condition_number']:.4g}; {f['samples_used']} samples; "
            f"residual sigma {f['residual_sigma']:.4g} counts"
        )
        lines.append(f"standard deviations: {f['std_kind']}; z = (k*value - k*true) / std")
        if estimated := self.full.passive.elbows:
            tv, tc = self.truth_passive
            lines.append("passive joints' friction (on dtb_i - dta_i), identified; true in SI:")
            lines += [
                f"  {line}; true fv {tv[i]:.3g} N m s/rad, fs {tc[i]:.3g} N m"
                for i, line in enumerate(self.full.passive.lines())
                if i in estimated
            ]
        cond = d["condition_numbers"]
        lines.append("")
        lines.append(
            "condition numbers (paper / full): "
            + "; ".join(f"{name} {c['paper']:.3g} / {c['full']:.3g}" for name, c in cond.items())
        )
        lines.append("timing [s]: " + ", ".join(f"{k} {v:.3g}" for k, v in d["timing_s"].items()))
        return "\n".join(lines)
