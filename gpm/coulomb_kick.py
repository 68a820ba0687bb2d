"""The exact Coulomb kick of one plant step: eq 23's dry friction without regularisation.

Time stepping in the velocity-impulse form of Moreau (Moreau 1988, "Unilateral contact and dry
friction in finite freedom dynamics", CISM 302; Stewart and Trinkle 1996, Int. J. Numer. Meth.
Eng. 39; Brogliato, "Nonsmooth Mechanics", 3rd ed. 2016, ch. 1 and 5): over one step h the
smooth forces give the free velocity v_f, and the Coulomb impulses psi_k of the m dry elements
(an active joint, or an elbow's relative angle) are implicit in the end velocity,

    v' = v_f - K S^T psi,   w' = S v' = w - W psi,   psi_k in sigma_k Sign(w'_k),

with K the constrained inverse inertia of the closed chain (eq 15 with eq 18: a = K tau + terms
that do not depend on tau), S the elements' selection, w = S v_f their free rates [rad/s],
W = S K S^T their Delassus matrix [1/(kg m^2)], sigma_k = h fs_k the largest impulse [N m s] and
Sign the set-valued sign ([-1, 1] at 0): an element sticks (w'_k = 0) while the impulse that
holds it is within sigma_k, and slips with the full impulse otherwise. W has the rank r <= 2 of
the mechanism's degrees of freedom seen by the elements; with W = C C^T (:func:`factor`, rows
c_k (r,)) and z = -C^T psi, w' = w + C z, and the conditions are the optimality conditions of the
strictly convex

    F(z) = |z|^2 / 2 + sum_k sigma_k |w_k + c_k . z|,   z in R^r,

(the discrete Coulomb law as a minimum of dissipation, Moreau's sweeping process): its minimiser
is unique, and :func:`solve_kick` finds it exactly (closed forms, no iteration, no tolerance)
among finitely many candidates, each checked against the optimality conditions
0 in z + sum_k psi_k c_k, psi_k in sigma_k Sign(w'_k):

- *lock* (the mechanism stops; possible when the elements see every degree of freedom): the
  impulse that stops the motion, x = -z_s with z_s = argmin |w + C z| (the least-squares stop,
  which leaves the part of w that is not motion of the mechanism, loop-closure drift control and
  curvature, unchanged), lies in the zonotope {sum_k psi_k c_k : |psi_k| <= sigma_k}
  (:func:`gpm.static_hold.zonotope_contains`); or two kink lines cross with both impulses in their
  boxes. The caller then sets v' = 0 exactly;
- *line* (r = 2: one element sticks, one degree of freedom left): z on the line
  w_k + c_k . z = 0, a 1-D convex piecewise quadratic minimised in closed form
  (:func:`minimize_1d`), valid when the normal impulse is within sigma_k (elements parallel to
  it share the line and the box);
- *slip* with signs g: z = -sum_k sigma_k g_k c_k, valid when sign(w'_k) = g_k for every k.

Exactly one candidate satisfies the conditions; the likely ones are tried first (the lines of the
elements stuck at the step's start or reversing, the trial signs), so that a typical kick tries one
or two. For r = 1 the problem is itself 1-D and :func:`minimize_1d` solves it directly.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from typing import NamedTuple

from gpm.static_hold import Row, zonotope_contains

SLIP, LINE, LOCK = "slip", "line", "lock"
"""Kinds of kick: every dry element slips / some stick, motion left / the mechanism stops."""

RANK_TOL = 1e-9
"""A pivot of W below this fraction of the first one is rounding: W's rank is the pivots above it
(W comes from a KKT inverse accurate to about 1e-12 relative)."""

PARALLEL_TOL = 1e-12
"""|c_j x c_k| <= this |c_j| |c_k|: the two elements stick on the same line."""


class Kick(NamedTuple):
    """The solution of one kick.

    Attributes:
        kind: :data:`SLIP`, :data:`LINE` or :data:`LOCK`.
        z: The change of the mechanism's velocity coordinates (r,), w' = w + C z.
        psi: Coulomb impulses (m,) [N m s]; None for a lock by the static test, whose impulses
            are statically indeterminate (:func:`gpm.static_hold.holding_forces`).
        stuck: The elements whose end rate is zero (all of them for a lock).
        fallback: True when no candidate passed its test exactly (rounding on a boundary) and the
            candidate of least F was taken.
    """

    kind: str
    z: tuple[float, ...]
    psi: tuple[float, ...] | None
    stuck: tuple[int, ...]
    fallback: bool = False


def factor(W: Sequence[Sequence[float]]) -> list[Row]:
    """Rows c_k (r,) with W = C C^T, r <= 2 the rank of W (m x m, symmetric positive semidefinite).

    Pivoted Cholesky: the largest diagonal first, then the largest of the remainder; a pivot
    below :data:`RANK_TOL` times the first ends the factor. A third pivot is not sought: the
    elements of a mechanism of at most 2 degrees of freedom see at most 2.
    """
    m = len(W)
    if m == 0:
        return []
    j1, p1 = 0, W[0][0]
    for i in range(1, m):
        if W[i][i] > p1:
            j1, p1 = i, W[i][i]
    if not p1 > 0.0:
        return [() for _ in range(m)]
    s1 = math.sqrt(p1)
    c1 = [row[j1] / s1 for row in W]
    j2, p2 = 0, -1.0
    for i in range(m):
        r = W[i][i] - c1[i] * c1[i]
        if r > p2:
            j2, p2 = i, r
    if m == 1 or not p2 > RANK_TOL * p1:
        return [(x,) for x in c1]
    s2, c12 = math.sqrt(p2), c1[j2]
    return [(x, (row[j2] - x * c12) / s2) for x, row in zip(c1, W, strict=True)]


def minimize_1d(
    a: float, b: float, al: Sequence[float], be: Sequence[float], sg: Sequence[float]
) -> tuple[float, list[int]]:
    """argmin over t of a t^2 / 2 - b t + sum_j sg_j |al_j + be_j t| (a > 0, sg_j >= 0), exactly.

    The derivative a t - b + sum_j sg_j |be_j| sign(t - t_j), t_j = -al_j / be_j the kinks, is
    increasing: the kinks are swept in order and the minimum is either inside a piece (where the
    derivative vanishes) or on a kink (where it changes sign).

    Returns:
        (t, kinks): the minimiser and the elements whose kink it sits on (their rate
        al_j + be_j t is zero there), empty inside a piece.
    """
    kinks = sorted((-x / y, abs(y) * s, j) for j, (x, y, s) in enumerate(zip(al, be, sg, strict=True)) if y)
    slope = -b - sum(k[1] for k in kinks)  # a t + slope: the derivative left of every kink
    i, n = 0, len(kinks)
    while i < n:
        tk = kinks[i][0]
        t = -slope / a
        if t < tk:
            return t, []
        jump, at = 0.0, []
        while i < n and kinks[i][0] == tk:  # equal kinks act together
            jump += 2.0 * kinks[i][1]
            at.append(kinks[i][2])
            i += 1
        if a * tk + slope + jump >= 0.0:
            return tk, at
        slope += jump
    return -slope / a, []


def _sgn(x: float) -> float:
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)


def objective(z: Sequence[float], bs: Sequence[Row], ws: Sequence[float], sg: Sequence[float]) -> float:
    """F(z) of the module docstring [impulse x velocity units]."""
    val = 0.5 * sum(x * x for x in z)
    for b, w, s in zip(bs, ws, sg, strict=True):
        val += s * abs(w + sum(x * y for x, y in zip(b, z, strict=True)))
    return val


def least_squares_stop(bs: Sequence[Row], ws: Sequence[float]) -> tuple[float, ...]:
    """z_s = argmin |w + C z| (r,): the change that stops the mechanism's motion seen in w."""
    if len(bs[0]) == 1:
        return (-sum(b[0] * w for b, w in zip(bs, ws, strict=True)) / sum(b[0] * b[0] for b in bs),)
    n00 = n01 = n11 = t0 = t1 = 0.0
    for (b0, b1), w in zip(bs, ws, strict=True):
        n00 += b0 * b0
        n01 += b0 * b1
        n11 += b1 * b1
        t0 += b0 * w
        t1 += b1 * w
    det = n00 * n11 - n01 * n01
    return ((n01 * t1 - n11 * t0) / det, (n01 * t0 - n00 * t1) / det)


def solve_kick(
    bs: Sequence[Row],
    ws: Sequence[float],
    sg: Sequence[float],
    can_lock: bool,
    lines: Sequence[int] = (),
    sector: Sequence[float] | None = None,
    lock_first: bool = False,
) -> Kick:
    """The exact minimiser of F (module docstring).

    Args:
        bs: Rows c_k of the factor of W (:func:`factor`), all of length r (1 or 2).
        ws: Free rates w_k (m,) [rad/s].
        sg: Impulse bounds sigma_k = h fs_k > 0 (m,) [N m s].
        can_lock: Whether the elements see every degree of freedom (r equals the mechanism's):
            then stopping them all stops the mechanism, a lock.
        lines: Elements whose line is tried first (stuck at the step's start, or reversing).
        sector: A sign vector (m,) tried first for the slip.
        lock_first: Try the lock first (every element stuck at the start: the likely outcome).
    """
    m = len(bs)
    r = len(bs[0]) if m else 0
    if r == 0:  # the elements do not move with the mechanism: their rates are what they are
        psi = tuple(s * _sgn(w) for w, s in zip(ws, sg, strict=True))
        return Kick(SLIP, (), psi, tuple(k for k in range(m) if ws[k] == 0.0))
    if can_lock and lock_first:
        out = _static_lock(bs, ws, sg)
        if out is not None:
            return out
    if r == 1:
        return _solve_1(bs, ws, sg, can_lock)
    return _solve_2(bs, ws, sg, lines, sector, can_lock and not lock_first)


def _static_lock(bs: Sequence[Row], ws: Sequence[float], sg: Sequence[float]) -> Kick | None:
    z = least_squares_stop(bs, ws)
    if zonotope_contains(tuple(-x for x in z), bs, sg):
        return Kick(LOCK, z, None, tuple(range(len(bs))))
    return None


def _solve_1(bs: Sequence[Row], ws: Sequence[float], sg: Sequence[float], can_lock: bool) -> Kick:
    """r = 1: F is the 1-D problem itself."""
    cs = [b[0] for b in bs]
    t, at = minimize_1d(1.0, 0.0, ws, cs, sg)
    if not at:
        return Kick(SLIP, (t,), tuple(s * _sgn(w + c * t) for w, c, s in zip(ws, cs, sg, strict=True)), ())
    psi = [s * _sgn(w + c * t) for w, c, s in zip(ws, cs, sg, strict=True)]
    rest = t + sum(p * c for k, (p, c) in enumerate(zip(psi, cs, strict=True)) if k not in at)
    cap = sum(sg[j] * abs(cs[j]) for j in at)
    for j in at:  # sum_j psi_j c_j = -rest, shared within the boxes (|rest| <= cap at the kink)
        psi[j] = -rest * sg[j] * _sgn(cs[j]) / cap
    return Kick(LOCK if can_lock else LINE, (t,), tuple(psi), tuple(at))


def _solve_2(
    bs: Sequence[Row],
    ws: Sequence[float],
    sg: Sequence[float],
    lines: Sequence[int],
    sector: Sequence[float] | None,
    lock_later: bool,
) -> Kick:
    """r = 2: the candidates of the module docstring, likely ones first."""
    m = len(bs)

    def slip(sig: Sequence[float]) -> Kick | None:
        z0 = z1 = 0.0
        for (c0, c1), s, g in zip(bs, sg, sig, strict=True):
            z0 -= s * g * c0
            z1 -= s * g * c1
        for (c0, c1), w, g in zip(bs, ws, sig, strict=True):
            if not g * (w + c0 * z0 + c1 * z1) > 0.0:
                return None
        return Kick(SLIP, (z0, z1), tuple(s * g for s, g in zip(sg, sig, strict=True)), ())

    def vertex(j: int, k: int) -> Kick | None:
        (a0, a1), (b0, b1) = bs[j], bs[k]
        det = a0 * b1 - a1 * b0
        if abs(det) <= PARALLEL_TOL * math.hypot(a0, a1) * math.hypot(b0, b1):
            return None
        z0 = (ws[k] * a1 - ws[j] * b1) / det  # a . z = -w_j, b . z = -w_k
        z1 = (ws[j] * b0 - ws[k] * a0) / det
        R0, R1 = z0, z1
        psi = [0.0] * m
        for i, ((c0, c1), w, s) in enumerate(zip(bs, ws, sg, strict=True)):
            if i in (j, k):
                continue
            g = _sgn(w + c0 * z0 + c1 * z1)
            if g == 0.0:
                return None  # three concurrent lines: left to the static test or the fallback
            psi[i] = s * g
            R0 += psi[i] * c0
            R1 += psi[i] * c1
        pj = (R1 * b0 - R0 * b1) / det  # psi_j a + psi_k b = -R
        pk = (R0 * a1 - R1 * a0) / det
        if abs(pj) <= sg[j] and abs(pk) <= sg[k]:
            psi[j], psi[k] = pj, pk
            return Kick(LOCK, (z0, z1), tuple(psi), (j, k))
        return None

    def line(k: int) -> Kick | None:
        b0, b1 = bs[k]
        nb = b0 * b0 + b1 * b1
        group, off = [], []
        for j, (c0, c1) in enumerate(bs):
            if abs(b0 * c1 - b1 * c0) <= PARALLEL_TOL * math.sqrt(nb * (c0 * c0 + c1 * c1)):
                group.append(j)
            else:
                off.append(j)
        p0, p1 = -ws[k] * b0 / nb, -ws[k] * b1 / nb  # z = p + t u on the line, u = perp(b)
        al = [ws[j] + bs[j][0] * p0 + bs[j][1] * p1 for j in off]
        be = [bs[j][1] * b0 - bs[j][0] * b1 for j in off]
        t, at = minimize_1d(nb, 0.0, al, be, [sg[j] for j in off])
        if at:
            return vertex(k, off[at[0]])
        z0, z1 = p0 - t * b1, p1 + t * b0
        R0, R1 = z0, z1
        psi = [0.0] * m
        for j, a_, b_ in zip(off, al, be, strict=True):
            psi[j] = sg[j] * _sgn(a_ + b_ * t)
            R0 += psi[j] * bs[j][0]
            R1 += psi[j] * bs[j][1]
        rho = (b0 * R0 + b1 * R1) / nb  # the normal impulse the group must supply: -rho along b
        cap = sum(sg[j] * abs(bs[j][0] * b0 + bs[j][1] * b1) / nb for j in group)
        if abs(rho) > cap:
            return None
        for j in group:
            psi[j] = -rho * sg[j] * _sgn(bs[j][0] * b0 + bs[j][1] * b1) / cap
        return Kick(LINE, (z0, z1), tuple(psi), tuple(group))

    tried = set()
    for k in lines:
        if k not in tried:
            tried.add(k)
            out = line(k)
            if out is not None:
                return out
    if sector is not None:
        out = slip(sector)
        if out is not None:
            return out
    if lock_later:
        out = _static_lock(bs, ws, sg)
        if out is not None:
            return out
    for k in range(m):
        if k not in tried:
            out = line(k)
            if out is not None:
                return out
    signs = list(itertools.product((1.0, -1.0), repeat=m))
    for sig in signs:
        out = slip(sig)
        if out is not None:
            return out
    for j, k in itertools.combinations(range(m), 2):
        out = vertex(j, k)
        if out is not None:
            return out
    return _fallback(bs, ws, sg, signs)


def _fallback(bs: Sequence[Row], ws: Sequence[float], sg: Sequence[float], signs: list) -> Kick:
    """Rounding on a boundary between candidates: the lock or the slip of least F."""
    z = least_squares_stop(bs, ws)
    best, best_f = Kick(LOCK, z, None, tuple(range(len(bs))), True), objective(z, bs, ws, sg)
    for sig in signs:
        z0 = -sum(s * g * c[0] for c, s, g in zip(bs, sg, sig, strict=True))
        z1 = -sum(s * g * c[1] for c, s, g in zip(bs, sg, sig, strict=True))
        f = objective((z0, z1), bs, ws, sg)
        if f < best_f:
            psi = tuple(s * g for s, g in zip(sg, sig, strict=True))
            best, best_f = Kick(SLIP, (z0, z1), psi, (), True), f
    return best
