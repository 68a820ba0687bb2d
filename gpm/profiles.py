"""Timing laws s(t) along a path: the paper's trapezoidal "T-curve" and a cosine-ramped constant
speed (SPEC.md section 6). Each returns the arc s [m], its rate ds [m/s] and dds [m/s^2] at the
times t [s], exactly (no differentiation); :mod:`gpm.trajectories` maps them onto the line and
the circle.
"""

from __future__ import annotations

import math

import numpy as np


def t_curve_phases(length: float, vmax: float, amax: float) -> tuple[float, float, float]:
    """(v_p [m/s], t_a [s], t_c [s]) of the T-curve over ``length`` [m] (see :func:`t_curve`)."""
    if length >= vmax * vmax / amax:
        return vmax, vmax / amax, (length - vmax * vmax / amax) / vmax
    vp = math.sqrt(length * amax)
    return vp, vp / amax, 0.0


def t_curve(t: np.ndarray, length: float, vmax: float, amax: float) -> tuple[np.ndarray, ...]:
    """Trapezoidal speed profile: arc s(t), ds, dds [m, m/s, m/s^2] from rest to rest.

    Accelerate at amax for t_a = v_p / amax, cruise at v_p for t_c, decelerate; v_p = vmax and
    t_c = (L - vmax t_a) / vmax if L >= vmax^2 / amax, else the triangle v_p = sqrt(L amax),
    t_c = 0. Total T = 2 t_a + t_c. Right-continuous at the switches; s = L after T.
    """
    vp, ta, tc = t_curve_phases(length, vmax, amax)
    T = 2 * ta + tc
    s, ds, dds = np.empty_like(t), np.empty_like(t), np.empty_like(t)
    acc, cru, dec, end = t < ta, (t >= ta) & (t < ta + tc), (t >= ta + tc) & (t < T), t >= T
    # the speeds are clamped to v_p: amax (T - t) rounds above it by ~amax ulp(T) where T is large
    s[acc], ds[acc], dds[acc] = 0.5 * amax * t[acc] ** 2, np.minimum(amax * t[acc], vp), amax
    s[cru], ds[cru], dds[cru] = 0.5 * vp * ta + vp * (t[cru] - ta), vp, 0.0
    r = T - t[dec]
    s[dec], ds[dec], dds[dec] = length - 0.5 * amax * r**2, np.minimum(amax * r, vp), -amax
    s[end], ds[end], dds[end] = length, 0.0, 0.0
    return s, ds, dds


def speed_ramp(t: np.ndarray, total: float, speed: float, ramp: float) -> tuple[np.ndarray, ...]:
    """Arc s(t), speed v, dv of a cosine-ramped constant speed over the arc ``total`` [m].

    v = V (1 - cos(pi t / T_r)) / 2 for t < T_r, V in the middle, mirrored in the last T_r;
    s = V (t - T_r sin(pi t / T_r) / pi) / 2 on the first ramp. Duration T = total / V + T_r.
    T_r = 0: v = V on [0, T]. s = total, v = 0 after T.
    """
    V, Tr = speed, ramp
    T = total / V + Tr
    s, v, dv = np.empty_like(t), np.empty_like(t), np.empty_like(t)
    up, mid, down, end = t < Tr, (t >= Tr) & (t <= T - Tr), (t > T - Tr) & (t <= T), t > T
    if Tr > 0:
        w = math.pi / Tr
        x = t[up]
        s[up], v[up], dv[up] = (
            0.5 * V * (x - np.sin(w * x) / w),
            0.5 * V * (1 - np.cos(w * x)),
            0.5 * V * w * np.sin(w * x),
        )
        r = T - t[down]
        s[down] = total - 0.5 * V * (r - np.sin(w * r) / w)
        v[down], dv[down] = 0.5 * V * (1 - np.cos(w * r)), -0.5 * V * w * np.sin(w * r)
    s[mid], v[mid], dv[mid] = 0.5 * V * Tr + V * (t[mid] - Tr), V, 0.0
    s[end], v[end], dv[end] = total, 0.0, 0.0
    return s, v, dv
