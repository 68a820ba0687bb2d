"""The board's devices between the controller and the mechanism: the DAC and the encoders.

- **Motors**: the board's output is a 16-bit signed DAC (*assumption*: the paper gives no limit),
  so a command u [counts] is saturated to [-u_max, u_max], u_max = :data:`DAC_LIMIT` = 32767
  counts (22.1 N m with Table 2's k); the torque is then u / k (eq 24, :mod:`gpm.units`).
  Amplifier and current dynamics are neglected (torque source).
- **Encoders**: absolute, on the active joints only (*assumption*: 2**17 counts/rev,
  :data:`ENCODER_COUNTS`); reading = round(ta / r) r, r = 2 pi / counts, a mid-tread quantizer
  (round half to even) whose error is within r / 2 = 2.4e-5 rad.

:func:`saturate` and :func:`quantize` are the scalar kernels, the one implementation: the
simulation loop calls them on every sample, :class:`gpm.PlantParams` on arrays; :func:`at_limit`
is what "saturated" means wherever samples are counted or dropped.
"""

from __future__ import annotations

import math
from typing import Any

DAC_LIMIT = 32767.0
"""Assumed command limit [counts]: a 16-bit signed DAC (the paper does not state one)."""

ENCODER_COUNTS = 2**17
"""Assumed absolute-encoder resolution [counts/rev] (17 bit; the paper does not state one)."""


def saturate(u: float, limit: float) -> float:
    """The command the DAC outputs [counts]: u clipped to [-limit, limit] (limit > 0, inf: none;
    a NaN stays NaN, for the caller's check to see)."""
    if u > limit:
        return limit
    if u < -limit:
        return -limit
    return u


def at_limit(u: Any, limit: float) -> Any:
    """Whether a command is saturated: |u| >= limit, at or beyond the DAC's limit [counts] (a
    float or an array of them; the one definition that every count of saturated samples uses)."""
    return abs(u) >= limit


def quantize(angle: float, resolution: float) -> float:
    """The encoder reading [rad] of an angle [rad]: round(angle / r) r (r = 0: exact reading)."""
    return round(angle / resolution) * resolution if resolution > 0.0 else angle


def resolution(counts: int | None) -> float:
    """One encoder count [rad], 2 pi / counts; 0 for exact readings (counts None)."""
    return 0.0 if counts is None else 2.0 * math.pi / counts
