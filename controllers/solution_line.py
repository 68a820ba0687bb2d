"""Exact torque distribution on the solution line of the feed-forward equation (pure functions).

At one control sample the three motor torques tau (3,) [N m] of the GPM2002 must satisfy the two
equations G_a^T tau = b (eq FF; G_a (3, 2) [rad/m] of rank 2, b (2,) [N]). Every solution lies on
one line

    tau(s) = tau_p + s n,

tau_p [N m] a point of the line (in gpm the minimum-norm solution G_a (G_a^T G_a)^-1 b,
orthogonal to n), n the null vector of G_a^T (unit in gpm) and s the internal force [N m]
(for a unit n; in general s is in N m per unit of n). Box constraints lower <= tau <= upper
(motor limits, a failed motor pinned at lower_j = upper_j = 0, a rate box) cut the line to one
segment s in [s_lo, s_hi] (:func:`interval`), and every strategy of gpm becomes a one-dimensional
problem on that segment, solved here exactly, in closed form or by a fixed enumeration of at most
a few cases, with scalar Python floats (no numpy, no solver, no iteration tolerance):

- :func:`interval`: the segment, s_lo <= s <= s_hi, or the empty (inf, -inf);
- :func:`weighted_min_norm`: min tau^T W tau on the segment (the QP of gpm's ``qp`` strategy);
- :func:`minmax`: min max_i |tau_i| on the segment, flat minima tie-broken by the least |tau|;
- :func:`nearest_on_box`: the infeasible fallback, the torque of the box nearest to the line
  [N m] (distance of the box from the line), tie-broken by the least tau^T W tau; on a nonempty
  segment it is :func:`weighted_min_norm` with distance 0.0.

Inputs are plain floats and 3-sequences of floats (tuples or lists; convert arrays once with
``.tolist()``: numpy arrays give the same results, more slowly).
Nothing here requires tau_p to be orthogonal to n or n to be of unit length; n must be nonzero
and finite. Bounds may be -inf (lower) or +inf (upper).

Recipes (one-liners of the functions above, deliberately not functions of their own):

- Rate limit |tau - tau_prev| <= rate dt: the box is the intersection, component by component,
  ``lo_i = max(lower_i, prev_i - rate_i dt)``, ``hi_i = min(upper_i, prev_i + rate_i dt)``; then
  ``interval(tau_p, n, lo, hi)``. An empty rate box (lo_i > hi_i) gives the empty interval.
- Preload, one-sided bound s >= s_min: ``s_lo, s_hi = interval(...)``; the margins are reachable
  iff ``s_min <= s_hi`` and then the preloaded QP is
  ``weighted_min_norm(tau_p, n, W, max(s_lo, s_min), s_hi)``. "Toward the margins at the largest
  rate" is s = s_hi of the rate box. (No box face is needed for the margins any more.)
- A failed motor j: lower_j = upper_j = 0 in the box; near the singularity of the two others
  (|n_j| small) the same calls stay exact: the pinned s = -tau_p,j / n_j is huge, the box then
  usually excludes it and :func:`nearest_on_box` gives the exact nearest torque.
- Screening (tau_p strictly inside the bounds) is not needed: :func:`interval` plus
  :func:`weighted_min_norm` is already exact and costs a few microseconds.
- Internal force of a result: s itself (equal to n . tau for the minimum-norm tau_p, unit n).
- Distance of any torque from the line [N m]: |d - (n . d) n| with d = tau - tau_p (unit n).

Rounding (see :func:`interval`). The only tolerance in this module is a backward-error one,
``ROUND`` = 32 machine epsilons: a bound within ROUND (|bound| + max_i |tau_p,i|) [N m] of being
met counts as met. It is used only where exact arithmetic cannot decide (an interval that comes
out inverted by rounding, e.g. a failed motor's pinned point on another motor's bound; a motor with
n_i == 0 exactly), never as an absolute threshold on s or on n_i.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Sequence

__all__ = [
    "EMPTY", "ROUND", "clamp", "interval", "is_empty", "minmax", "nearest_on_box", "on_box", "point",
    "weighted_min_norm",
]  # fmt: skip

Vector3 = Sequence[float]
"""Three floats, one per motor (tuple or list; an array works but is slower)."""

Weight = Sequence[float] | Sequence[Sequence[float]] | None
"""W of tau^T W tau: None (identity), 3 floats (diagonal) or a 3x3 nested sequence (or array),
symmetric positive definite (not checked)."""

ROUND = 32.0 * sys.float_info.epsilon
"""Relative rounding allowance of a bound (about 7.1e-15), see the module docstring."""

EMPTY = (math.inf, -math.inf)
"""The empty interval returned by :func:`interval`."""

_INF = math.inf


def interval(tau_p: Vector3, n: Vector3, lower: Vector3, upper: Vector3) -> tuple[float, float]:
    """The exact range [s_lo, s_hi] [N m] of s with lower <= tau_p + s n <= upper.

    Per motor with n_i != 0 the bounds give s between (lower_i - tau_p,i) / n_i and
    (upper_i - tau_p,i) / n_i (ordered by the sign of n_i), and the range is the intersection of
    the three. No absolute threshold on n_i:

    - n_i == 0 exactly: s does not move motor i; it only requires lower_i <= tau_p,i <= upper_i
      (within the rounding allowance below), else the range is empty.
    - tiny |n_i|: the bounds give a huge but correct range of s (possibly +-inf by overflow, which
      is also correct: no finite s is excluded, or none is reachable).
    - lower_i == upper_i (a failed motor pinned at 0): both quotients are the same float, so s is
      pinned to exactly the point -tau_p,i / n_i (when |n_i| > 0).

    Rounding. When the exact intersection comes out inverted (s_lo > s_hi) it is kept as one
    point if relaxing each of the two defining bounds by its rounding allowance
    e = ROUND (|bound| + max_k |tau_p,k|) [N m] would make it nonempty (a backward-error test, in
    torque units, so scaled by |n_i| as it must be); the point then splits the violation between
    the two motors in proportion to their allowances, so that each is violated by at most its own
    allowance. Typical case: a failed motor's pinned point that lies exactly on another motor's
    bound, inverted by 1 ulp. A torque tau_p + s n for s in the returned range is within the
    bounds up to that allowance; clip it to the box when exact bounds matter.

    Args:
        tau_p: A point of the solution line (the minimum-norm solution in gpm) [N m].
        n: Direction of the line (the unit null vector of G_a^T in gpm), nonzero.
        lower: Lower bounds of the torques [N m] (may be -inf).
        upper: Upper bounds of the torques [N m] (may be +inf).

    Returns:
        (s_lo, s_hi) [N m] with s_lo <= s_hi (possibly s_lo == s_hi, possibly infinite ends), or
        :data:`EMPTY` = (inf, -inf) when no torque of the line is within the bounds, also when some
        lower_i > upper_i or an input is NaN.
    """
    s_lo = -_INF
    s_hi = _INF
    i_lo = i_hi = -1
    for i in range(3):
        tp = tau_p[i]
        ni = n[i]
        lo = lower[i]
        hi = upper[i]
        if lo > hi:
            return EMPTY
        if ni > 0.0:
            a = (lo - tp) / ni
            c = (hi - tp) / ni
        elif ni < 0.0:
            a = (hi - tp) / ni
            c = (lo - tp) / ni
        elif ni == 0.0:
            if not lo <= tp <= hi:  # not moved by s: met within the rounding allowance, or never
                bound = lo if tp < lo else hi
                e = ROUND * (max(abs(tau_p[0]), abs(tau_p[1]), abs(tau_p[2])) + abs(bound))
                if not abs(tp - bound) <= e:
                    return EMPTY
            continue
        else:  # NaN
            return EMPTY
        if not a <= s_lo:  # (also takes a NaN, which then makes the range empty)
            s_lo = a
            i_lo = i
        if not c >= s_hi:
            s_hi = c
            i_hi = i
    if s_lo <= s_hi:
        return s_lo, s_hi
    if i_lo < 0 or i_hi < 0 or s_lo != s_lo or s_hi != s_hi:
        return EMPTY
    return _collapse(tau_p, n, lower, upper, s_lo, s_hi, i_lo, i_hi)


def _collapse(
    tau_p: Vector3,
    n: Vector3,
    lower: Vector3,
    upper: Vector3,
    s_lo: float,
    s_hi: float,
    i: int,
    j: int,
) -> tuple[float, float]:
    """An inverted range s_lo > s_hi (s_lo set by motor i, s_hi by motor j) as one point if it is
    inverted by rounding only (:func:`interval`), else :data:`EMPTY`."""
    ni, nj = n[i], n[j]
    ai, aj = abs(ni), abs(nj)
    bi = lower[i] if ni > 0.0 else upper[i]  # the bound of motor i that gives s >= s_lo
    bj = upper[j] if nj > 0.0 else lower[j]  # the bound of motor j that gives s <= s_hi
    scale = max(abs(tau_p[0]), abs(tau_p[1]), abs(tau_p[2]))
    ei = ROUND * (abs(bi) + scale)  # [N m]
    ej = ROUND * (abs(bj) + scale)
    den = ej * ai + ei * aj
    if s_hi > -_INF:  # violation of motor i's bound at s_hi [N m], |n_i| (s_lo - s_hi) exactly
        v = abs(tau_p[i] + s_hi * ni - bi)
        if aj * (v - ei) <= ej * ai and den > 0.0:
            s = s_hi + v * ej / den
            return s, s
    elif s_lo < _INF:  # violation of motor j's bound at s_lo
        v = abs(tau_p[j] + s_lo * nj - bj)
        if ai * (v - ej) <= ei * aj and den > 0.0:
            s = s_lo - v * ei / den
            return s, s
    return EMPTY


def _times(W: Weight, x1: float, x2: float, x3: float) -> tuple[float, float, float]:
    """W x for W None (identity), 3 floats (diagonal) or 3x3 (nested sequence or array)."""
    if W is None:
        return x1, x2, x3
    tolist = getattr(W, "tolist", None)
    if tolist is not None:
        W = tolist()
    r1, r2, r3 = W
    if isinstance(r1, (int, float)):
        return r1 * x1, r2 * x2, r3 * x3
    return (
        r1[0] * x1 + r1[1] * x2 + r1[2] * x3,
        r2[0] * x1 + r2[1] * x2 + r2[2] * x3,
        r3[0] * x1 + r3[1] * x2 + r3[2] * x3,
    )


def weighted_min_norm(tau_p: Vector3, n: Vector3, W: Weight, s_lo: float, s_hi: float) -> float:
    """argmin over s in [s_lo, s_hi] of (tau_p + s n)^T W (tau_p + s n): the exact QP solution.

    s* = clamp(-n^T W tau_p / n^T W n, s_lo, s_hi).

    Why this is the exact solution of the QP  min tau^T W tau  s.t.  G_a^T tau = b,
    lower <= tau <= upper: the equality leaves exactly the line tau_p + s n (G_a^T has rank 2, so
    its null space is the span of n), and the bounds cut it to the segment s in [s_lo, s_hi] of
    :func:`interval`; so the QP's feasible set *is* that segment. On it the objective is
    q(s) = tau_p^T W tau_p + 2 s n^T W tau_p + s^2 n^T W n, a convex quadratic of one variable,
    strictly convex since n^T W n > 0 (W SPD, n != 0). Its unconstrained minimizer is
    -n^T W tau_p / n^T W n, and the minimizer of a strictly convex function of one variable over
    an interval is the projection (clamp) of its unconstrained minimizer onto the interval (q is
    monotone on each side of it). Unique, and no active-set guess or solver tolerance is involved.
    For W = None (identity) and the minimum-norm tau_p (orthogonal to n) s* is the clamp of 0 up
    to rounding (it is computed, not assumed).

    Args:
        tau_p: A point of the solution line [N m].
        n: Direction of the line, nonzero.
        W: Weight of the cost, symmetric positive definite: None (identity), 3 floats (diagonal)
            or 3x3 (nested sequence; an array is converted with ``.tolist()`` at each call).
        s_lo: Lower end of the range of s [N m] (may be -inf).
        s_hi: Upper end of the range of s [N m] (may be +inf).

    Returns:
        s* [N m]; the torques are tau_p + s* n.

    Raises:
        ValueError: the range is empty (s_lo > s_hi, e.g. :data:`EMPTY`); use
            :func:`nearest_on_box`.
    """
    if not s_lo <= s_hi:
        raise ValueError(f"empty range of s [{s_lo!r}, {s_hi!r}]: no feasible torque (use nearest_on_box)")
    n1, n2, n3 = n
    m1, m2, m3 = _times(W, n1, n2, n3)
    t1, t2, t3 = tau_p
    s = -(m1 * t1 + m2 * t2 + m3 * t3) / (m1 * n1 + m2 * n2 + m3 * n3)
    return s_lo if s < s_lo else (s_hi if s > s_hi else s)


def minmax(tau_p: Vector3, n: Vector3, s_lo: float, s_hi: float) -> float:
    """argmin over s in [s_lo, s_hi] of max_i |tau_p,i + s n_i|, a flat minimum tie-broken by |tau|.

    F(s) = max_i |a_i + s b_i| (a = tau_p, b = n) is convex and piecewise linear. With sigma_i =
    sign(b_i), the increasing pieces are sigma_i (a_i + s b_i) and the decreasing ones their
    negatives; for the motors with b_i != 0 the unconstrained minimum lies where the upper
    envelope of the increasing pieces meets that of the decreasing ones. By Helly's theorem in
    one dimension the minimum of a maximum of convex functions is the largest of the pairwise
    minima, and the pair (i, j) has its minimum at its crossing

        s_ij = -(sigma_i a_i + sigma_j a_j) / (|b_i| + |b_j|),  value |a_i b_j - a_j b_i| / (|b_i| + |b_j|),

    so s_c = s_ij of the pair of largest value (3 pairs, no search). That minimum is unique (a
    strictly increasing envelope meets a strictly decreasing one), F is monotone on each side of
    it, and the minimizer on [s_lo, s_hi] is the clamp of s_c.

    A flat minimum exists only through a motor with b_k == 0 exactly (a constant piece |a_k|):
    when C = max over those |a_k| exceeds the pairwise maximum, F = C on the whole range of s where
    every moving motor has |a_i + s b_i| <= C. Among those s (intersected with [s_lo, s_hi]) the one
    of least Euclidean |tau| is taken, the clamp of -n . tau_p / n . n; if the flat range misses
    [s_lo, s_hi], the nearer end of [s_lo, s_hi] is the unique minimizer. With every n_i != 0 (the
    GPM2002 off the singularities of its two-chain sub-mechanisms) the minimizer is unique and the
    tie-break never applies; a tiny |n_k| gives a unique but sensitive minimizer (the near-flat
    piece is tilted by n_k).

    Args:
        tau_p: A point of the solution line [N m].
        n: Direction of the line, nonzero.
        s_lo: Lower end of the range of s [N m] (may be -inf).
        s_hi: Upper end of the range of s [N m] (may be +inf).

    Returns:
        s* [N m]; the torques are tau_p + s* n, with peak max_i |tau_i|.

    Raises:
        ValueError: the range is empty, or n == 0.
    """
    if not s_lo <= s_hi:
        raise ValueError(f"empty range of s [{s_lo!r}, {s_hi!r}]: no feasible torque (use nearest_on_box)")
    a1, a2, a3 = tau_p
    b1, b2, b3 = n
    if b1 != 0.0 and b2 != 0.0 and b3 != 0.0:  # every motor moves with s: unique minimizer
        c1 = a1 if b1 > 0.0 else -a1  # sigma_i a_i
        c2 = a2 if b2 > 0.0 else -a2
        c3 = a3 if b3 > 0.0 else -a3
        d1, d2, d3 = abs(b1), abs(b2), abs(b3)
        d12, d13, d23 = d1 + d2, d1 + d3, d2 + d3
        v12 = abs(a1 * b2 - a2 * b1) / d12
        v13 = abs(a1 * b3 - a3 * b1) / d13
        v23 = abs(a2 * b3 - a3 * b2) / d23
        if v12 >= v13 and v12 >= v23:
            s = -(c1 + c2) / d12
        elif v13 >= v23:
            s = -(c1 + c3) / d13
        else:
            s = -(c2 + c3) / d23
        return s_lo if s < s_lo else (s_hi if s > s_hi else s)
    return _minmax_flat(tau_p, n, s_lo, s_hi)


def _minmax_flat(tau_p: Vector3, n: Vector3, s_lo: float, s_hi: float) -> float:
    """:func:`minmax` when some n_k == 0 exactly (a constant piece |tau_p,k|: maybe a flat minimum)."""
    moving = [(a, b) for a, b in zip(tau_p, n, strict=True) if b != 0.0]
    if not moving:
        raise ValueError("n must be nonzero")
    flat = max(abs(a) for a, b in zip(tau_p, n, strict=True) if b == 0.0)
    if len(moving) == 1:
        (a, b) = moving[0]
        peak, s_c = 0.0, -a / b
    else:
        (a1, b1), (a2, b2) = moving
        d = abs(b1) + abs(b2)
        peak = abs(a1 * b2 - a2 * b1) / d
        s_c = -((a1 if b1 > 0.0 else -a1) + (a2 if b2 > 0.0 else -a2)) / d
    if peak >= flat:  # the moving motors' V-shaped minimum stands above the constant pieces
        return s_lo if s_c < s_lo else (s_hi if s_c > s_hi else s_c)
    # flat: F = flat wherever every moving |a + s b| <= flat
    s_a = max((-flat - (a if b > 0.0 else -a)) / abs(b) for a, b in moving)
    s_b = min((flat - (a if b > 0.0 else -a)) / abs(b) for a, b in moving)
    lo, hi = max(s_a, s_lo), min(s_b, s_hi)
    if lo > hi:  # the flat range misses [s_lo, s_hi]: its nearer end
        return s_hi if s_hi < s_a else s_lo
    return weighted_min_norm(tau_p, n, None, lo, hi)


def nearest_on_box(
    tau_p: Vector3, n: Vector3, lower: Vector3, upper: Vector3, W: Weight = None
) -> tuple[tuple[float, float, float], float]:
    """The torque of the box [lower, upper] nearest to the solution line, and its distance [N m].

    The infeasible fallback, exact. The distance (Euclidean, in torque space) between the line and
    the box is min over s of d(s), with

        d(s)^2 = sum_i dist(tau_p,i + s n_i, [lower_i, upper_i])^2,

    since for a fixed point x = tau_p + s n of the line the nearest point of the box is clip(x).
    d^2 is convex and piecewise quadratic in s, with at most 6 breakpoints (where a motor enters or
    leaves its bounds); between them it is the sum of n_i^2 (s - t_i)^2 over the violated motors
    (t_i the s at which motor i meets its violated bound beta_i), so its derivative is zero at
    s = sum n_i (beta_i - tau_p,i) / sum n_i^2 over those motors (least squares on the violated
    motors). The breakpoints inside the bracket [min_i q_i, max_i p_i] (p_i <= q_i the s at which
    motor i enters and leaves its bounds) are sorted and the pieces scanned: at most 7 small
    cases. The result is tau = clip(tau_p + s* n, lower, upper), and the distance returned is
    d(s*) = |tau - (tau_p + s* n)|, which is also tau's distance from the line (its FF residual in
    N m): what is reported is what is minimized.

    Minimizers and ties:

    - The box meets the line (:func:`interval` nonempty): distance 0.0 exactly, and among the
      feasible torques the one of least tau^T W tau, i.e. exactly
      clip(tau_p + s n) with s = :func:`weighted_min_norm` on :func:`interval` (the same floats).
    - Otherwise, when every motor violated at s* has n_i != 0 (always, unless some n_k == 0
      exactly), the derivative of d^2 is strictly increasing on the bracket (the motor that sets
      min_i q_i is violated, with weight n_i^2 > 0, all across it), so s* is unique.
    - A flat minimum arises only when motors with n_k == 0 exactly lie outside their bounds while the
      others can all be met: d is then constant on that segment of s, and the point of least
      tau^T W tau there is taken (tau_k fixed at its bound, the others on the line).

    Args:
        tau_p: A point of the solution line [N m].
        n: Direction of the line, nonzero (a unit n makes s an internal force in N m).
        lower: Lower bounds [N m] (may be -inf), lower <= upper.
        upper: Upper bounds [N m] (may be +inf).
        W: Tie-break weight (see :func:`weighted_min_norm`); the distance itself is Euclidean.

    Returns:
        (tau, distance): tau (3 floats) [N m] within the bounds exactly (clipped), and the
        distance [N m] of the box from the line (0.0 when they meet).

    Raises:
        ValueError: some lower_i > upper_i (the box is empty).
    """
    s_lo, s_hi = interval(tau_p, n, lower, upper)
    if s_lo <= s_hi:
        s = weighted_min_norm(tau_p, n, W, s_lo, s_hi)
        return on_box(tau_p, n, lower, upper, s), 0.0
    l1, l2, l3 = lower
    u1, u2, u3 = upper
    if not (l1 <= u1 and l2 <= u2 and l3 <= u3):
        raise ValueError(f"empty box: lower {lower!r} > upper {upper!r} for some motor")
    t1, t2, t3 = tau_p
    n1, n2, n3 = n
    s = None
    if n1 == 0.0 or n2 == 0.0 or n3 == 0.0:  # motors not moved by s: a flat minimum if the others fit
        c = [
            (lo if tp < lo else (hi if tp > hi else tp)) if ni == 0.0 else tp
            for tp, ni, lo, hi in ((t1, n1, l1, u1), (t2, n2, l2, u2), (t3, n3, l3, u3))
        ]
        s_lo, s_hi = interval(c, n, lower, upper)
        if s_lo <= s_hi:
            s = weighted_min_norm(c, n, W, s_lo, s_hi)
    if s is None:
        s = _root(tau_p, n, lower, upper)
    x1, x2, x3 = t1 + s * n1, t2 + s * n2, t3 + s * n3
    y1 = l1 if x1 < l1 else (u1 if x1 > u1 else x1)
    y2 = l2 if x2 < l2 else (u2 if x2 > u2 else x2)
    y3 = l3 if x3 < l3 else (u3 if x3 > u3 else x3)
    return (y1, y2, y3), math.hypot(x1 - y1, x2 - y2, x3 - y3)


def on_box(
    tau_p: Vector3, n: Vector3, lower: Vector3, upper: Vector3, s: float
) -> tuple[float, float, float]:
    """clip(tau_p + s n, lower, upper) as 3 floats [N m]: the line's point at s within the box."""
    x1, x2, x3 = point(tau_p, n, s)
    l1, l2, l3 = lower
    u1, u2, u3 = upper
    return (
        l1 if x1 < l1 else (u1 if x1 > u1 else x1),
        l2 if x2 < l2 else (u2 if x2 > u2 else x2),
        l3 if x3 < l3 else (u3 if x3 > u3 else x3),
    )


def _root(tau_p: Vector3, n: Vector3, lower: Vector3, upper: Vector3) -> float:
    """The unique minimizer s of d(s)^2 (:func:`nearest_on_box`) when no s meets the bounds of the
    motors with n_i != 0: the zero of its nondecreasing, piecewise-linear derivative."""
    motors = []  # (tau_p,i, n_i, bound met from below in s, bound met from above in s)
    p_max, q_min = -_INF, _INF
    cuts = []
    for tp, ni, lo, hi in zip(tau_p, n, lower, upper, strict=True):
        if ni == 0.0:
            continue
        # s < p: x below lo (n > 0) / above hi (n < 0); s > q: x above hi (n > 0) / below lo (n < 0)
        below, above = (lo, hi) if ni > 0.0 else (hi, lo)
        p, q = (below - tp) / ni, (above - tp) / ni
        motors.append((tp, ni, below, above))
        cuts.append(p)
        cuts.append(q)
        if p > p_max:
            p_max = p
        if q < q_min:
            q_min = q
    # d^2 has its minimum in [q_min, p_max] (its derivative is <= 0 left of every q and >= 0 right
    # of every p); scan the pieces between the breakpoints inside
    pts = sorted(x for x in cuts if q_min < x < p_max)
    pts.append(p_max)
    left = q_min
    for right in pts:
        if not right > left:
            continue
        if left > -_INF and right < _INF:
            mid = 0.5 * left + 0.5 * right
        elif right < _INF:
            mid = right - (1.0 + abs(right))
        elif left > -_INF:
            mid = left + (1.0 + abs(left))
        else:
            mid = 0.0
        num = den = 0.0
        for tp, ni, below, above in motors:  # violated motors on this piece, in torque space
            x = tp + mid * ni
            if (x < below) if ni > 0.0 else (x > below):
                num += ni * (below - tp)
                den += ni * ni
            elif (x > above) if ni > 0.0 else (x < above):
                num += ni * (above - tp)
                den += ni * ni
        if den > 0.0:
            s = num / den
            if s <= right:
                return left if s < left else s
        left = right
    return p_max if p_max < _INF else q_min


def is_empty(s_range: tuple[float, float]) -> bool:
    """Whether a range of :func:`interval` is empty (:data:`EMPTY`)."""
    return not s_range[0] <= s_range[1]


def clamp(x: float, lo: float, hi: float) -> float:
    """x within [lo, hi] (lo <= hi)."""
    return lo if x < lo else (hi if x > hi else x)


def point(tau_p: Vector3, n: Vector3, s: float) -> tuple[float, float, float]:
    """tau_p + s n (3 floats) [N m]."""
    return (tau_p[0] + s * n[0], tau_p[1] + s * n[1], tau_p[2] + s * n[2])
