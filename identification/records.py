"""JSON-ready records of both identification methods (board units as in Table 2), shared by the
simulated run's report (:mod:`identification.simulated_report`) and a log's
(:mod:`identification.measured_log`)."""

from __future__ import annotations

from typing import Any

import numpy as np

from gpm.friction import coulomb_from_rows
from identification.full_method import FullResult
from identification.paper_method import PaperResult, std_kind


def friction_record(fv: np.ndarray, up: np.ndarray, lo: np.ndarray) -> dict[str, list[float]]:
    """Eq 23's parameters in board units from fv and the rows d + fs, d - fs of Table 2."""
    fv, up, lo = (np.asarray(x, dtype=float) for x in (fv, up, lo))
    fs, d = coulomb_from_rows(up, lo)
    return {
        "fv": fv.tolist(),
        "fs": fs.tolist(),
        "d": d.tolist(),
        "d_plus_fs": up.tolist(),
        "d_minus_fs": lo.tolist(),
    }


def paper_record(p: PaperResult) -> dict[str, Any]:
    """JSON-ready summary of the paper's method: estimate, deviations and their kind, fit figures."""
    return {
        "k": p.k,
        **friction_record(p.fv, p.d_plus_fs, p.d_minus_fs),
        "std": {
            "k": float(p.std[0]),
            "fv": p.std[1:4].tolist(),
            "fs": p.fs_std.tolist(),
            "d": p.d_std.tolist(),
        },
        "std_kind": std_kind(p.lags),
        "hac_lags": p.lags,
        "white_std": {"k": float(p.white_std[0]), "fv": p.white_std[1:4].tolist()},
        "condition_number": p.cond,
        "residual_sigma": p.sigma,
        "samples_used": p.n_samples,
    }


def full_record(fr: FullResult) -> dict[str, Any]:
    """JSON-ready summary of the full method: k, friction, every estimate with its deviation."""
    return {
        "k": fr.k,
        **friction_record(fr.fv, fr.d_plus_fs, fr.d_minus_fs),
        "k_std": fr.k_std,
        "estimate": dict(zip(fr.names, fr.x.tolist(), strict=True)),
        "std": dict(zip(fr.names, fr.std.tolist(), strict=True)),
        "std_kind": std_kind(fr.lags),
        "hac_lags": fr.lags,
        "base_tolerance": fr.base.tol,
        "condition_number": fr.cond,
        "residual_sigma": fr.sigma,
        "samples_used": fr.n_samples,
        "passive_friction": fr.passive.as_dict(),
    }
