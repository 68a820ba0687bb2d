"""Input checks shared by the whole project: shapes and finiteness, with specific messages."""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from gpm.errors import GpmError, InputError


def as_array(x: npt.ArrayLike, shape: tuple[int, ...], name: str) -> np.ndarray:
    """``x`` as a finite float array of exactly ``shape``, or :class:`InputError`."""
    try:
        arr = np.asarray(x, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be numeric, got {x!r}") from exc
    if arr.shape != shape:
        raise InputError(f"{name} must have shape {shape}, got {arr.shape}")
    # Fast path (hot loops call this): a NaN or inf entry makes the sum non-finite.
    if math.isfinite(arr.sum()):
        return arr
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[0]
        raise InputError(f"{name} contains NaN or inf (first at index {tuple(bad.tolist())}): {arr!r}")
    return arr


def as_points(x: npt.ArrayLike, width: int, name: str) -> tuple[np.ndarray, bool]:
    """``x`` of shape ``(width,)`` or ``(N, width)`` as a finite ``(N, width)`` array.

    Returns:
        The array with a leading batch axis, and whether the input had one.
    """
    try:
        arr = np.asarray(x, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be numeric, got {x!r}") from exc
    batched = arr.ndim == 2
    if arr.ndim not in (1, 2) or arr.shape[-1] != width:
        raise InputError(f"{name} must have shape ({width},) or (N, {width}), got {arr.shape}")
    arr = np.atleast_2d(arr)
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[0]
        raise InputError(f"{name} contains NaN or inf (first at index {tuple(bad.tolist())})")
    return arr, batched


def number(name: str, value: object, unit: str, error: type[GpmError] = InputError) -> float:
    """``value`` as a float, or ``error`` naming it and its unit."""
    try:
        return float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError) as exc:
        raise error(f"{name} must be a number [{unit}], got {value!r}") from exc


def positive(
    name: str, value: object, unit: str, *, allow_zero: bool = False, error: type[GpmError] = InputError
) -> float:
    """``value`` as a finite float > 0 (>= 0 with ``allow_zero``), or ``error`` naming the value,
    its unit and the valid range."""
    x = number(name, value, unit, error)
    if not (math.isfinite(x) and (x >= 0.0 if allow_zero else x > 0.0)):
        raise error(f"{name}={value!r} {unit} must be finite and {'>= 0' if allow_zero else '> 0'}")
    return x
