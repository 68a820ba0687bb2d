"""Linear least squares W x = y with the checks an identification needs, and its statistics.

The columns of W are scaled to unit Euclidean norm before the singular value decomposition: the
condition number of the scaled matrix does not depend on the units of the parameters and is within
a factor sqrt(n) of the smallest condition number over all column scalings (van der Sluis 1969,
"Condition numbers and equilibration of matrices", Numer. Math. 14). It is the condition number
reported everywhere in :mod:`identification`.

Statistics (ordinary least squares, e.g. Gautier and Khalil's identification practice): residual
variance sigma^2 = |y - W x|^2 / (m_eff - n), with m_eff the number of independent equations (m by
default; 2 per sample for the paper's six rows of P, which has rank 2), and the *white* covariance
sigma^2 (W^T W)^-1. That one assumes independent equation errors. Filtered data are correlated
over about 1 / cut-off, which makes it optimistic; given each row's position in time
(``sample_index``), :func:`solve` reports instead the Newey-West covariance of
:mod:`identification.hac`, which accounts for that correlation (the white one stays in
:attr:`Fit.white_std`).
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence
from typing import NamedTuple

import numpy as np

from gpm import IdentificationError
from identification import hac

COND_LIMIT = 1e6
"""Above this (column-scaled) condition number the data do not determine the parameters: error."""

COND_WARN = 1e3
"""Above this condition number the estimate is sensitive to noise: warning."""


class IdentificationWarning(UserWarning):
    """The data determine the parameters poorly (ill-conditioned, but not singular, regressor)."""


class Fit(NamedTuple):
    """Least-squares solution and its statistics.

    Attributes:
        x: Estimate (n,).
        std: Standard deviations (n,): Newey-West (HAC) if the rows' times were given, else white
            (module docstring).
        cov: Covariance (n, n), the same kind.
        residual: y - W x (m,), in the units of y (weighted rows if weights were given).
        sigma: Residual standard deviation |residual| / sqrt(m_eff - n).
        cond: Condition number of W with unit-norm columns.
        singular_values: Of the column-scaled W, descending.
        white_std: sigma sqrt(diag((W^T W)^-1)) (n,), assuming independent equation errors.
        lags: Bartlett bandwidth of the HAC covariance [samples], None for the white one.
    """

    x: np.ndarray
    std: np.ndarray
    cov: np.ndarray
    residual: np.ndarray
    sigma: float
    cond: float
    singular_values: np.ndarray
    white_std: np.ndarray
    lags: int | None


def _combination(v: np.ndarray, names: Sequence[str]) -> str:
    order = np.argsort(-np.abs(v))
    terms = [
        f"{v[k]:+.3f}*{'(' + names[k] + ')' if ' ' in names[k] else names[k]}"
        for k in order
        if abs(v[k]) >= 0.05
    ]
    return " ".join(terms)


def scaled_condition(W: np.ndarray) -> float:
    """Condition number of W with its columns scaled to unit norm (inf if a column is zero)."""
    norms = np.linalg.norm(W, axis=0)
    if np.any(norms == 0):
        return np.inf
    s = np.linalg.svd(W / norms, compute_uv=False)
    return float(s[0] / s[-1]) if s[-1] > 0 else np.inf


def solve(
    W: np.ndarray,
    y: np.ndarray,
    names: Sequence[str],
    *,
    hints: Mapping[str, str] | None = None,
    cond_limit: float = COND_LIMIT,
    cond_warn: float = COND_WARN,
    equations: float | None = None,
    sample_index: np.ndarray | None = None,
    lags: int | None = None,
) -> Fit:
    """Least squares with excitation checks.

    Args:
        W: Stacked regressor (m, n).
        y: Stacked observations (m,).
        names: Parameter names (n,), for the messages.
        hints: Reason to print when a parameter's column is zero, by name.
        cond_limit: Condition number above which :class:`IdentificationError` is raised.
        cond_warn: Condition number above which :class:`IdentificationWarning` is issued.
        equations: Number of independent equations m_eff in the m rows (default m), for the degrees
            of freedom m_eff - n of sigma (rows that are combinations of others add none).
        sample_index: Position in time (integer >= 0) of each row's sample (m,); given, the
            covariance is Newey-West's (:mod:`identification.hac`), else the white one.
        lags: Bartlett bandwidth for the HAC covariance [samples]; None: automatic.

    Raises:
        IdentificationError: not more equations than unknowns; a parameter without any effect
            (zero column); a combination of parameters without effect (cond > cond_limit), named.
    """
    m, n = W.shape
    if len(names) != n or y.shape != (m,):
        raise IdentificationError(f"internal: W {W.shape}, y {y.shape}, {len(names)} names")
    if sample_index is not None and np.shape(sample_index) != (m,):
        raise IdentificationError(f"internal: sample_index {np.shape(sample_index)} for {m} rows")
    if m <= n:
        raise IdentificationError(
            f"{m} equations for {n} unknowns ({', '.join(names)}): need more than {n}; use more samples",
            parameters=tuple(names),
        )
    m_eff = float(m if equations is None else equations)
    if not (n < m_eff <= m):
        raise IdentificationError(
            f"{m_eff:g} independent equations (of {m} rows) for {n} unknowns: need more than {n} and "
            f"at most {m}; use more samples",
            parameters=tuple(names),
        )
    norms = np.linalg.norm(W, axis=0)
    dead = norms <= 1e-12 * max(float(norms.max()), 1e-300)
    if np.any(dead):
        hints = hints or {}
        why = [
            f"{names[k]}{' (' + hints[names[k]] + ')' if names[k] in hints else ''}"
            for k in np.flatnonzero(dead)
        ]
        raise IdentificationError(
            "not identifiable from these data, their regressor columns are zero: " + "; ".join(why),
            parameters=tuple(names[k] for k in np.flatnonzero(dead)),
        )
    Ws = W / norms
    U, s, Vt = np.linalg.svd(Ws, full_matrices=False)
    cond = float(s[0] / s[-1]) if s[-1] > 0 else np.inf
    if not cond <= cond_limit:
        weak = [_combination(Vt[k], names) for k in np.flatnonzero(s * cond_limit < s[0])]
        raise IdentificationError(
            f"the regressor is rank-deficient or ill-conditioned (condition number {cond:.3g} > "
            f"{cond_limit:.3g}, columns scaled to unit norm): these combinations of parameters "
            f"have (almost) no effect on the data and are not identifiable: " + " | ".join(weak),
            parameters=tuple(weak),
            condition=cond,
        )
    if cond > cond_warn:
        warnings.warn(
            f"identification regressor poorly conditioned (condition number {cond:.3g} > {cond_warn:.3g}); "
            f"weakest combination: {_combination(Vt[-1], names)}",
            IdentificationWarning,
            stacklevel=3,
        )
    xs = Vt.T @ ((U.T @ y) / s)
    x = xs / norms
    residual = y - W @ x
    sigma = float(np.sqrt(residual @ residual / (m_eff - n)))
    Vs = Vt.T / s
    inverse_normal = (Vs @ Vs.T) / np.outer(norms, norms)  # (W^T W)^-1
    white = sigma**2 * inverse_normal
    white_std = np.sqrt(np.diag(white))
    if sample_index is None:
        return Fit(x, white_std, white, residual, sigma, cond, s, white_std, None)
    cov, used = hac.newey_west(W, residual, inverse_normal, sample_index, m_eff, lags)
    return Fit(x, np.sqrt(np.diag(cov)), cov, residual, sigma, cond, s, white_std, used)
