"""Covariance of a least-squares estimate whose equation errors are correlated in time (HAC).

The identification equations come from filtered signals (:func:`identification.samples.from_log`:
zero-phase low-pass of the angles and commands), so the residuals of neighbouring samples are
correlated over about 1 / cut-off; the ordinary covariance sigma^2 (W^T W)^-1 assumes them
independent and is then optimistic (by a factor 2 to 3 in standard deviation on the simulated runs
of ``gpm identify``). The heteroskedasticity and autocorrelation consistent estimator of Newey and
West (1987, "A simple, positive semi-definite, heteroskedasticity and autocorrelation consistent
covariance matrix", Econometrica 55(3), 703-708) replaces it by the sandwich

    cov = (W^T W)^-1 Omega (W^T W)^-1,   Omega = m/(m-n) sum_{|l|<=L} (1 - |l|/(L+1)) sum_s g_s g_{s+l}^T,

with the score g_s = W_s^T e_s of sample s (its rows W_s and residuals e_s summed, so that the
rows of one sample count as one observation in time; a sample's index s is its position in the
uniformly sampled series, so dropped samples leave gaps rather than shorten the lags), Bartlett
weights, and m / (m - n) the usual small-sample factor with m the effective number of equations.
The bandwidth L [samples] is, by default, Newey and West's automatic choice (1994, "Automatic lag
selection in covariance matrix estimation", Rev. Econ. Stud. 61(4), 631-653) for the Bartlett
kernel: L = 1.1447 (s1 / s0)^(2/3) T^(1/3), s0 = c_0 + 2 sum_j c_j, s1 = 2 sum_j j c_j over
j = 1..floor(4 (T/100)^(2/9)), c_j the autocovariances of the sum of the (column-normalized)
scores, T the number of samples.

It does not cover systematic errors (a model that misses an effect, e.g. a wrong command delay):
those bias the estimate whatever its stated deviation.
"""

from __future__ import annotations

import numpy as np


def scores(W: np.ndarray, residual: np.ndarray, sample_index: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per-sample scores g_s = sum of W_row^T e_row over the rows of sample s, on the full time grid.

    Args:
        W: Stacked regressor (m, n).
        residual: y - W x (m,).
        sample_index: Non-negative integer position in time of each row's sample (m,).

    Returns:
        g (S, n) with S = max(sample_index) + 1 (zero rows at gaps), and the mask of present samples (S,).
    """
    idx = np.asarray(sample_index, dtype=np.int64)
    order = np.argsort(idx, kind="stable")
    sorted_idx = idx[order]
    starts = np.flatnonzero(np.r_[True, sorted_idx[1:] != sorted_idx[:-1]])
    g = np.zeros((int(sorted_idx[-1]) + 1, W.shape[1]))
    g[sorted_idx[starts]] = np.add.reduceat((W * residual[:, None])[order], starts, axis=0)
    present = np.zeros(g.shape[0], dtype=bool)
    present[sorted_idx[starts]] = True
    return g, present


def bandwidth(g: np.ndarray, present: np.ndarray) -> int:
    """Newey and West's (1994) automatic Bartlett bandwidth L [samples] (module docstring)."""
    norms = np.linalg.norm(g, axis=0)
    h = (g / np.where(norms > 0, norms, 1.0)).sum(axis=1)
    T = int(present.sum())
    n_pre = min(int(4.0 * (T / 100.0) ** (2.0 / 9.0)), h.shape[0] - 1)
    c = np.array([h[j:] @ h[: h.shape[0] - j] for j in range(n_pre + 1)]) / T
    s0 = c[0] + 2.0 * c[1:].sum()
    s1 = 2.0 * (np.arange(1, n_pre + 1) @ c[1:])
    if not (s0 > 0):
        return 0
    gamma = 1.1447 * (s1 / s0) ** (2.0 / 3.0) if s1 > 0 else 0.0
    return int(min(np.floor(gamma * T ** (1.0 / 3.0)), h.shape[0] - 1))


def long_run_covariance(g: np.ndarray, lags: int) -> np.ndarray:
    """sum_{|l| <= lags} (1 - |l| / (lags + 1)) sum_s g_s g_{s+l}^T (n, n), Bartlett weights."""
    omega = g.T @ g
    for l in range(1, min(lags, g.shape[0] - 1) + 1):
        gamma_l = g[l:].T @ g[:-l]
        omega += (1.0 - l / (lags + 1.0)) * (gamma_l + gamma_l.T)
    return omega


def newey_west(
    W: np.ndarray,
    residual: np.ndarray,
    inverse_normal: np.ndarray,
    sample_index: np.ndarray,
    equations: float,
    lags: int | None = None,
) -> tuple[np.ndarray, int]:
    """The HAC covariance (module docstring) and the bandwidth used.

    Args:
        W: Stacked regressor (m, n).
        residual: y - W x (m,).
        inverse_normal: (W^T W)^-1 (n, n).
        sample_index: Position in time of each row's sample (m,), integers >= 0.
        equations: Effective number of independent equations (for the factor m / (m - n)).
        lags: Bandwidth L [samples]; None for the automatic choice.

    Returns:
        Covariance (n, n) and L.
    """
    g, present = scores(W, residual, sample_index)
    L = bandwidth(g, present) if lags is None else int(lags)
    n = W.shape[1]
    omega = long_run_covariance(g, L) * (equations / (equations - n))
    cov = inverse_normal @ omega @ inverse_normal
    return 0.5 * (cov + cov.T), L
