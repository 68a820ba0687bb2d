"""Input checks shared by the whole project: types, shapes and finiteness, with specific messages.

Every check raises the project's error (:class:`gpm.InputError` by default, or the class given,
e.g. :class:`gpm.ParameterError` for parameter records) naming the argument, the value, its unit
and the valid range; the same facts are the error's attributes. Text, booleans, complex numbers
and objects are refused where numbers are expected: ``np.asarray("0.244", float)`` would accept
a string and ``np.asarray(1j, float)`` would drop an imaginary part silently.
"""

from __future__ import annotations

import math
import reprlib
from collections.abc import Sequence
from typing import TypeVar

import numpy as np
import numpy.typing as npt

from gpm.errors import GpmError, InputError

T = TypeVar("T")

_NUMERIC_KINDS = frozenset("iuf")  # signed and unsigned integers, floats (not bool, complex, text)

_SHOWN = reprlib.Repr()  # keyword arguments only from Python 3.12
_SHOWN.maxstring = _SHOWN.maxother = 80


def shown(value: object) -> str:
    """``repr(value)`` cut to about 80 characters, for messages (a whole trajectory or log passed
    by mistake would otherwise fill the screen)."""
    return _SHOWN.repr(value)


def instance(name: str, value: T, cls: type, error: type[GpmError] = InputError) -> T:
    """``value`` if it is a ``cls``, else ``error`` naming the expected class by its package
    (``robot must be a gpm.Robot, got str``)."""
    if not isinstance(value, cls):
        label = f"{cls.__module__.partition('.')[0]}.{cls.__qualname__}"
        raise error(
            f"{name} must be a {label}, got {type(value).__name__}", name=name, value=value, expected=label
        )
    return value


def _numeric(x: npt.ArrayLike, name: str, expected: str, error: type[GpmError]) -> np.ndarray:
    """``x`` as an array of a real numeric dtype, or ``error``."""
    if isinstance(x, str | bytes):
        raise error(f"{name} must be numeric, got {shown(x)} (text)", name=name, value=x, expected=expected)
    try:
        arr = np.asarray(x)
    except (TypeError, ValueError) as exc:  # ragged sequences
        raise error(f"{name} must be numeric, got {shown(x)}", name=name, value=x, expected=expected) from exc
    if arr.dtype.kind not in _NUMERIC_KINDS:
        what = {"b": "booleans", "c": "complex numbers", "U": "text", "S": "text", "O": "objects"}
        kind = what.get(arr.dtype.kind, arr.dtype.name)
        raise error(
            f"{name} must be numeric, got {shown(x)} ({kind}; expected real numbers, {expected})",
            name=name,
            value=x,
            expected=expected,
        )
    return arr


def _sum_is_finite(x: np.ndarray) -> bool:
    """Whether sum(x) is finite: a quick test that every entry of a float array is (NaN and inf
    propagate; a finite sum that overflows only sends the caller to the exact check). Short
    vectors sum as Python floats, about 4x faster than a NumPy reduction."""
    if x.ndim == 1 and x.size <= 16:
        return math.isfinite(sum(x.tolist()))
    return math.isfinite(x.sum())


def _finite(arr: np.ndarray, name: str, error: type[GpmError]) -> np.ndarray:
    if not np.all(np.isfinite(arr)):
        bad = tuple(int(i) for i in np.argwhere(~np.isfinite(arr))[0])
        raise error(
            f"{name} contains NaN or inf (first at index {bad}): {shown(arr)}",
            name=name,
            value=arr,
            expected="finite",
        )
    return arr


def as_array(
    x: npt.ArrayLike, shape: tuple[int, ...], name: str, error: type[GpmError] = InputError
) -> np.ndarray:
    """``x`` as a finite float array of exactly ``shape``, or ``error`` naming it."""
    if type(x) is np.ndarray and x.dtype.kind == "f" and x.shape == shape:  # hot loops: no copy
        if _sum_is_finite(x):
            return x.astype(float, copy=False)
        return _finite(x, name, error)
    expected = f"shape {shape}"
    arr = _numeric(x, name, expected, error).astype(float)
    if arr.shape != shape:
        raise error(f"{name} must have shape {shape}, got {arr.shape}", name=name, value=x, expected=expected)
    return _finite(arr, name, error)


def values(x: npt.ArrayLike, name: str, unit: str, error: type[GpmError] = InputError) -> np.ndarray:
    """``x`` of any shape as a finite float array (real numbers only), or ``error`` naming it."""
    if type(x) is np.ndarray and x.dtype.kind == "f" and _sum_is_finite(x):
        return x
    arr = _numeric(x, name, f"real numbers [{unit}]", error).astype(float)
    return _finite(arr, name, error)


def as_points(
    x: npt.ArrayLike, width: int, name: str, error: type[GpmError] = InputError
) -> tuple[np.ndarray, bool]:
    """``x`` of shape ``(width,)`` or ``(N, width)`` as a finite ``(N, width)`` float array.

    Returns:
        The array with a leading batch axis, and whether the input had one.
    """
    if type(x) is np.ndarray and x.dtype.kind == "f" and x.ndim in (1, 2) and x.shape[-1] == width and x.size:
        if _sum_is_finite(x):  # hot loops: no copy
            return (x[None] if x.ndim == 1 else x).astype(float, copy=False), x.ndim == 2
    expected = f"shape ({width},) or (N, {width})"
    arr = _numeric(x, name, expected, error).astype(float)
    if arr.ndim not in (1, 2) or arr.shape[-1] != width or arr.size == 0:
        raise error(f"{name} must have {expected}, got {arr.shape}", name=name, value=x, expected=expected)
    batched = arr.ndim == 2
    return _finite(np.atleast_2d(arr), name, error), batched


def number(name: str, value: object, unit: str, error: type[GpmError] = InputError) -> float:
    """``value`` as a float (an int or a float, not text, bool or complex), or ``error``."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise error(
            f"{name} must be a number [{unit}], got {shown(value)} ({type(value).__name__})",
            name=name,
            value=value,
            expected=f"a number [{unit}]",
        )
    return float(value)


def finite(name: str, value: object, unit: str, error: type[GpmError] = InputError) -> float:
    """``value`` as a finite float, or ``error``."""
    if type(value) is float and math.isfinite(value):  # hot loops: the usual case first
        return value
    x = number(name, value, unit, error)
    if not math.isfinite(x):
        raise error(f"{name}={shown(value)} {unit} must be finite", name=name, value=value, expected="finite")
    return x


def positive(
    name: str, value: object, unit: str, *, allow_zero: bool = False, error: type[GpmError] = InputError
) -> float:
    """``value`` as a finite float > 0 (>= 0 with ``allow_zero``), or ``error`` naming the value,
    its unit and the valid range."""
    x = number(name, value, unit, error)
    if not (math.isfinite(x) and (x >= 0.0 if allow_zero else x > 0.0)):
        valid = ">= 0" if allow_zero else "> 0"
        raise error(
            f"{name}={shown(value)} {unit} must be finite and {valid}",
            name=name,
            value=value,
            expected=f"finite, {valid}",
        )
    return x


def at_most(name: str, value: float, limit: float, unit: str, error: type[GpmError] = InputError) -> float:
    """``value`` if it is <= ``limit``, else ``error`` (guards sizes that would exhaust memory)."""
    if value > limit:
        raise error(
            f"{name}={shown(value)} {unit} is above the largest accepted {limit:g} {unit}",
            name=name,
            value=value,
            expected=f"<= {limit:g}",
        )
    return value


def in_range(
    name: str,
    value: object,
    lo: float,
    hi: float,
    unit: str,
    *,
    closed: tuple[bool, bool] = (True, False),
    meaning: str = "",
    error: type[GpmError] = InputError,
) -> float:
    """``value`` as a float within [lo, hi) (``closed`` says which ends belong), or ``error``
    (``meaning`` says what the value is, for the message)."""
    x = number(name, value, unit, error)
    ok_lo = x >= lo if closed[0] else x > lo
    ok_hi = x <= hi if closed[1] else x < hi
    if not (math.isfinite(x) and ok_lo and ok_hi):
        valid = f"{'[' if closed[0] else '('}{lo:g}, {hi:g}{']' if closed[1] else ')'}"
        unit_text, note = (f" {unit}" if unit else ""), (f" ({meaning})" if meaning else "")
        raise error(
            f"{name}={shown(value)}{unit_text} must be in {valid}{note}",
            name=name,
            value=value,
            expected=valid,
        )
    return x


def integer(
    name: str, value: object, *, minimum: int | None = None, error: type[GpmError] = InputError
) -> int:
    """``value`` as an int (an integer, not a bool or a float), >= ``minimum`` if given."""
    valid = "an integer" + ("" if minimum is None else f" >= {minimum}")
    if (
        isinstance(value, bool)
        or not isinstance(value, int | np.integer)
        or (minimum is not None and value < minimum)
    ):
        raise error(f"{name}={shown(value)} must be {valid}", name=name, value=value, expected=valid)
    return int(value)


def choice(name: str, value: object, choices: Sequence[str], error: type[GpmError] = InputError) -> str:
    """``value`` if it is one of the strings ``choices``, else ``error`` listing them."""
    if not isinstance(value, str) or value not in choices:
        raise error(
            f"{name}={shown(value)} must be one of {tuple(choices)}",
            name=name,
            value=value,
            expected=f"one of {list(choices)}",
        )
    return value


def per_motor(
    name: str,
    value: npt.ArrayLike,
    unit: str,
    *,
    allow_zero: bool = False,
    allow_inf: bool = False,
    error: type[GpmError] = InputError,
) -> np.ndarray:
    """A scalar or 3 values [unit] as a (3,) float array, each > 0 (>= 0 with ``allow_zero``)."""
    arr = _numeric(value, name, f"a number or 3 numbers [{unit}]", error).astype(float)
    if arr.shape not in ((), (3,)):
        raise error(
            f"{name} must be a number or 3 numbers [{unit}], got shape {arr.shape}",
            name=name,
            value=value,
            expected="shape () or (3,)",
        )
    arr = np.broadcast_to(arr, (3,)).copy()
    ok = (arr >= 0.0) if allow_zero else (arr > 0.0)
    ok &= np.isfinite(arr) | (allow_inf & np.isposinf(arr))
    if not np.all(ok):
        valid = ">= 0" if allow_zero else "> 0"
        raise error(
            f"{name}={shown(value)} {unit} must be {'' if allow_inf else 'finite and '}{valid}",
            name=name,
            value=value,
            expected=valid,
        )
    return arr
