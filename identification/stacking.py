"""From per-sample equations to one least-squares system: parallel filtering, selection, weights.

Per sample n the identification equations are W_n x = y_n (r rows). Before stacking:

1. *Parallel filtering* (optional; off by default, ``parallel_cutoff=None``): every column of W and
   y is passed, as a time series, through the same zero-phase Butterworth low-pass filter. A linear
   filter applied to both sides keeps W x = y exact for any x, so nothing is lost on exact data; on
   measured data it removes, identically from both sides, what the state estimate cannot follow,
   chiefly the steps of the Coulomb term of eq 23 at velocity reversals, which the command contains
   but a filtered velocity smooths (Gautier 1997, "Dynamic identification of robots with power
   model", ICRA, and Khalil and Dombre 2002, section 12.5.2, "parallel filtering"). It needs
   uniformly sampled data.
2. *Selection*: samples where some |dta_i| <= the velocity threshold are dropped (sign(dta_i) in
   eq 23 undefined there, the estimated sign unreliable), after the filter so that the filter sees
   a continuous series.
3. *Weights*: optional positive weight per sample, applied as sqrt(w) to its rows.

The least-squares statistics (:func:`fit`) count r_eff independent equations per sample (the rank
of its rows: 2 for both left factors of :mod:`identification.paper_method`) and, by default, take the
residuals' correlation in time into account (Newey-West, :mod:`identification.hac`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np
import numpy.typing as npt
from scipy import signal

from gpm import IdentificationError, InputError
from identification.lstsq import Fit, solve
from identification.samples import Samples

DEFAULT_VELOCITY_THRESHOLD = 0.02
"""Samples with some |dta_i| at or below this are not used [rad/s] (eq 23's sign undefined)."""

MEASURED_VELOCITY_THRESHOLD = 0.1
"""The same for samples from a measured, filtered log (``Samples.measured``) [rad/s].

The low-pass filter of :func:`identification.samples.from_log` spreads each Coulomb step of eq 23
over about 1 / cut-off = 50 ms (at 20 Hz) around a velocity reversal, where the estimated
sign(dta_i) and the filtered command disagree; at the joint accelerations of the identification
runs (about 2 rad/s^2) that window spans |dta_i| < 0.1 rad/s.
"""

COVARIANCES = ("hac", "white")
"""Covariance kinds of :func:`fit`: Newey-West (correlated residuals) or white (independent)."""


def velocity_threshold_for(samples: Samples, velocity_threshold: float | None) -> float:
    """``velocity_threshold``, or by default the one for the kind of samples [rad/s].

    :data:`MEASURED_VELOCITY_THRESHOLD` for samples of a measured log (``samples.measured``, set by
    :func:`identification.samples.from_log`), :data:`DEFAULT_VELOCITY_THRESHOLD` otherwise.
    """
    if velocity_threshold is not None:
        return velocity_threshold
    return MEASURED_VELOCITY_THRESHOLD if samples.measured else DEFAULT_VELOCITY_THRESHOLD


PARALLEL_ORDER = 4
"""Order of the parallel Butterworth filter (applied forwards and backwards)."""


def time_positions(t: np.ndarray) -> np.ndarray:
    """Position of each sample on the uniform grid of the median period (N,) (integers from 0).

    Samples dropped from a uniform series (e.g. saturated ones) leave gaps; for scattered samples
    whose grid would be much longer than the series, the array order is used instead.
    """
    n = t.shape[0]
    dt = np.diff(t)
    period = float(np.median(dt)) if n > 1 else 0.0
    if not period > 0:
        return np.arange(n)
    pos = np.rint((t - t[0]) / period).astype(np.int64)
    if pos[-1] > 10 * n or np.any(np.diff(pos) < 0):
        return np.arange(n)
    return pos


def parallel_filter(x: np.ndarray, t: np.ndarray, cutoff: float) -> np.ndarray:
    """x (N, ...) filtered along time by the zero-phase Butterworth low-pass at ``cutoff`` [Hz].

    Raises:
        InputError: non-uniform t, cut-off not below Nyquist.
        IdentificationError: too few samples for the filter.
    """
    dt = np.diff(t)
    period = float(np.median(dt)) if dt.size else 0.0
    if dt.size == 0 or np.max(np.abs(dt - period)) > 1e-3 * period:
        raise InputError(
            "parallel filtering needs uniformly sampled data (contiguous samples, e.g. from "
            "identification.from_log); pass parallel_cutoff=None for scattered samples",
            name="parallel_cutoff",
            value=cutoff,
        )
    nyquist = 0.5 / period
    if not (np.isfinite(cutoff) and 0 < cutoff < nyquist):
        raise InputError(
            f"parallel_cutoff={cutoff!r} Hz must be in (0, {nyquist:.6g}) Hz (Nyquist)",
            name="parallel_cutoff",
            value=cutoff,
            expected=f"(0, {nyquist:.6g}) Hz",
        )
    sos = signal.butter(PARALLEL_ORDER, cutoff, btype="low", fs=1.0 / period, output="sos")
    padlen = 3 * (2 * sos.shape[0] + 1)
    if x.shape[0] <= padlen:
        raise IdentificationError(
            f"{x.shape[0]} samples are too few for the parallel filter (needs more than {padlen})",
            parameters=(),
        )
    return signal.sosfiltfilt(sos, x, axis=0)


def sample_weights(weights: npt.ArrayLike | None, n: int) -> np.ndarray | None:
    """Validated per-sample weights (n,), or None."""
    if weights is None:
        return None
    w = np.asarray(weights, dtype=float)
    if w.shape != (n,) or not np.all(np.isfinite(w)) or np.any(w <= 0):
        raise InputError(
            f"weights must be {n} finite positive values (one per sample), got shape {w.shape}",
            name="weights",
            value=w.shape,
            expected=(n,),
        )
    return w


def stack(
    W: np.ndarray,
    y: np.ndarray,
    samples: Samples,
    *,
    velocity_threshold: float,
    parallel_cutoff: float | None,
    weights: npt.ArrayLike | None,
    min_samples: int,
    elbows: tuple[int, ...] = (),
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Stacked (m, c) system and the mask of used samples, from W (N, r, c), y (N, r) (module docstring).

    ``elbows``: elbows (0-based) whose friction is identified; their relative rates must exceed
    the threshold too (:meth:`identification.samples.Samples.moving_mask`).

    Raises:
        IdentificationError: fewer than ``min_samples`` samples left after the selection.
    """
    n = len(samples)
    w = sample_weights(weights, n)
    mask = samples.moving_mask(velocity_threshold, elbows)
    used = int(mask.sum())
    if used < min_samples:
        also = f" and |dtb_i - dta_i| of elbows {[i + 1 for i in elbows]}" if elbows else ""
        raise IdentificationError(
            f"only {used} of {n} samples have every |dta_i|{also} > {velocity_threshold!r} rad/s: need "
            f"at least {min_samples} for {W.shape[2]} parameters",
            parameters=(),
        )
    if parallel_cutoff is not None:
        W = parallel_filter(W, samples.t, parallel_cutoff)
        y = parallel_filter(y, samples.t, parallel_cutoff)
    W, y = W[mask], y[mask]
    if w is not None:
        sw = np.sqrt(w[mask])
        W, y = W * sw[:, None, None], y * sw[:, None]
    return W.reshape(-1, W.shape[2]), y.reshape(-1), mask


def fit(
    W: np.ndarray,
    y: np.ndarray,
    samples: Samples,
    names: list[str] | tuple[str, ...],
    hints: Callable[[np.ndarray], Mapping[str, str]],
    velocity_threshold: float,
    parallel_cutoff: float | None,
    weights: npt.ArrayLike | None,
    cond_limit: float,
    cond_warn: float,
    *,
    rank: int | None = None,
    covariance: str = "hac",
    elbows: tuple[int, ...] = (),
) -> tuple[Fit, np.ndarray, np.ndarray]:
    """:func:`stack` then :func:`identification.lstsq.solve`, one sample per parameter at least.

    Args:
        W, y: Per-sample equations (N, r, c) and (N, r).
        samples: Their samples.
        names: Parameter names (c,).
        hints: Reasons for zero columns from the used samples' joint velocities (n, 6) [rad/s].
        velocity_threshold, parallel_cutoff, weights, elbows: See :func:`stack`.
        cond_limit, cond_warn: See :func:`identification.lstsq.solve`.
        rank: Independent equations per sample (default r), for the degrees of freedom.
        covariance: "hac" (Newey-West over the samples' positions in time) or "white".

    Returns:
        The fit, the stacked regressor (m, c) and the mask of used samples (N,).
    """
    if covariance not in COVARIANCES:
        raise InputError(
            f"covariance={covariance!r} must be one of {COVARIANCES}", name="covariance", value=covariance
        )
    if not np.any(samples.command):
        raise IdentificationError(
            "every command of the log is zero: nothing in it drives the motion, so k and friction are "
            "not identifiable (eq 24 has u = 0 on its right-hand side)",
            parameters=tuple(names),
        )
    r = W.shape[1]
    Ws, ys, mask = stack(
        W,
        y,
        samples,
        velocity_threshold=velocity_threshold,
        parallel_cutoff=parallel_cutoff,
        weights=weights,
        min_samples=len(names),
        elbows=elbows,
    )
    used = time_positions(samples.t)[mask]
    result = solve(
        Ws,
        ys,
        names,
        hints=hints(samples.dtheta[mask]),
        cond_limit=cond_limit,
        cond_warn=cond_warn,
        equations=(r if rank is None else rank) * int(mask.sum()),
        sample_index=np.repeat(used, r) if covariance == "hac" else None,
    )
    return result, Ws, mask
