"""Statics of a mechanism held by dry friction: can the friction boxes hold it, and with what torques.

m frictional elements act on a mechanism of r <= 2 degrees of freedom through the rows b_k (r,)
of its velocity map (w_k = b_k . y: the element's rate when the mechanism moves with velocity
coordinates y). Element k can exert any friction torque f_k in its box [lo_k, hi_k] while it
sticks (eq 23 at rest: lo = d - fs, hi = d + fs, or the Coulomb part alone, [-fs, fs]). The
mechanism is held against a generalized force x (r,) exactly when x = sum_k f_k b_k has a solution
in the boxes, i.e. when x lies in the zonotope (a Minkowski sum of segments)

    Z = {sum_k f_k b_k : lo_k <= f_k <= hi_k}.

For the symmetric boxes of the Coulomb part, Z is a centrally symmetric polygon (a segment or a
point when the b_k are parallel or absent) with support function h(u) = sum_k s_k |u . b_k|, and
x is in Z if and only if |u . x| <= h(u) on the normals u of its edges, u = perp(b_k), and for a
degenerate Z also u = b_k (Ziegler, "Lectures on Polytopes", 1995, lecture 7: zonotopes; the test
is the box-feasibility problem G^T (tau - f) = 0, f in the boxes, of a held mechanism in its exact
2-D form, no linear program and no tolerance). :func:`zonotope_contains`.

With three or more stuck elements the holding torques are statically indeterminate (Brogliato,
"Nonsmooth Mechanics", 3rd ed. 2016, section 5.4: the friction of a sticking multi-contact system
need not be unique): any f in the boxes with sum_k f_k b_k = x holds the mechanism. The one
reported is the minimum-norm f (:func:`holding_forces`), a definite, documented choice; the
dynamics never use it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

Row = tuple[float, ...]


def zonotope_contains(x: Sequence[float], bs: Sequence[Row], ss: Sequence[float]) -> bool:
    """Whether x (r,) lies in Z = {sum_k phi_k b_k : |phi_k| <= s_k}, exactly (module docstring).

    Args:
        x: The point, r = 1 or 2 coordinates.
        bs: The generators b_k, each r coordinates.
        ss: Their half-widths s_k >= 0.
    """
    if len(x) == 1:
        return abs(x[0]) <= sum(s * abs(b[0]) for b, s in zip(bs, ss, strict=True))
    x0, x1 = x
    if not bs:
        return x0 == 0.0 and x1 == 0.0
    for b0, b1 in bs:
        for u0, u1 in ((-b1, b0), (b0, b1)):  # the edge normal perp(b), and b for a degenerate Z
            cap = 0.0
            for (c0, c1), s in zip(bs, ss, strict=True):
                cap += s * abs(u0 * c0 + u1 * c1)
            if abs(u0 * x0 + u1 * x1) > cap:
                return False
    return True


def holding_forces(
    x: Sequence[float], bs: Sequence[Row], lo: Sequence[float], hi: Sequence[float]
) -> list[float]:
    """The minimum-norm f with sum_k f_k b_k = x and lo_k <= f_k <= hi_k, for x in that zonotope.

    Its dual is the concave piecewise quadratic D(lam) = lam . x - sum_k psi_k(b_k . lam), psi_k'
    = clip(., lo_k, hi_k), maximised over lam (r,); then f_k = clip(b_k . lam, lo_k, hi_k). Ascent
    from the minimum-norm solution without bounds (exact when no bound binds, the usual case):
    Newton directions on the unclipped elements (the gradient where those do not span the plane)
    with an exact line search along the breakpoints of D; it ends exact once the active set is
    right (at most a few iterations).

    Args:
        x: The generalized force to hold (r,), r = 1 or 2 [N m per unit of the rows].
        bs: The rows b_k (r,) of the m elements.
        lo: Lower ends of the boxes (m,) [N m].
        hi: Upper ends (m,) [N m], >= lo.

    Returns:
        f (m,) [N m]; for an x outside the zonotope, the f in the boxes whose sum comes nearest.
    """
    m = len(bs)
    if m == 0:
        return []
    if len(x) == 1:
        return holding_forces((x[0], 0.0), [(b[0], 0.0) for b in bs], lo, hi)
    x0, x1 = x

    def state(l0: float, l1: float) -> tuple:
        f, g0, g1 = [0.0] * m, x0, x1
        h00 = h01 = h11 = 0.0
        for j, (b0, b1) in enumerate(bs):
            z = b0 * l0 + b1 * l1
            if z >= hi[j]:
                z = hi[j]
            elif z <= lo[j]:
                z = lo[j]
            else:
                h00 += b0 * b0
                h01 += b0 * b1
                h11 += b1 * b1
            f[j] = z
            g0 -= z * b0
            g1 -= z * b1
        return f, g0, g1, h00, h01, h11

    def line_search(l0: float, l1: float, d0: float, d1: float) -> float:
        """argmax over t >= 0 of D(lam + t d): D' is decreasing and piecewise linear in t."""
        zs = [b0 * l0 + b1 * l1 for b0, b1 in bs]
        us = [b0 * d0 + b1 * d1 for b0, b1 in bs]
        cuts = sorted(
            {
                t
                for z, u, a, b in zip(zs, us, lo, hi, strict=True)
                if u != 0.0
                for t in ((a - z) / u, (b - z) / u)
                if t > 0.0
            }
        )
        t = 0.0
        for t_next in [*cuts, math.inf]:
            tm = t + 1.0 if t_next == math.inf else 0.5 * (t + t_next)
            slope0, curv = d0 * x0 + d1 * x1, 0.0
            for z, u, a, b in zip(zs, us, lo, hi, strict=True):  # D'(t) = slope0 - curv t there
                zm = z + tm * u
                if zm >= b:
                    slope0 -= u * b
                elif zm <= a:
                    slope0 -= u * a
                else:
                    slope0 -= u * z
                    curv += u * u
            if slope0 - curv * t <= 0.0:
                return t
            if curv > 0.0 and slope0 / curv < t_next:
                return slope0 / curv
            if t_next == math.inf:
                return t  # unbounded ascent: x outside the zonotope
            t = t_next
        return t

    n00 = sum(b0 * b0 for b0, _ in bs)
    n01 = sum(b0 * b1 for b0, b1 in bs)
    n11 = sum(b1 * b1 for _, b1 in bs)
    det = n00 * n11 - n01 * n01
    if det > 1e-12 * (n00 + n11) ** 2:
        l0, l1 = (n11 * x0 - n01 * x1) / det, (n00 * x1 - n01 * x0) / det
    else:
        l0 = l1 = 0.0
    scale = (
        abs(x0)
        + abs(x1)
        + max(max(abs(a), abs(b)) for a, b in zip(lo, hi, strict=True)) * math.sqrt(n00 + n11)
    )
    f = state(l0, l1)[0]
    for _ in range(100):
        f, g0, g1, h00, h01, h11 = state(l0, l1)
        if abs(g0) + abs(g1) <= 1e-14 * scale:
            break
        dh = h00 * h11 - h01 * h01
        if dh > 1e-10 * (h00 + h11) ** 2:
            d0, d1 = (h11 * g0 - h01 * g1) / dh, (h00 * g1 - h01 * g0) / dh
        else:
            d0, d1 = g0, g1
        t = line_search(l0, l1, d0, d1)
        if t == 0.0:
            d0, d1 = g0, g1
            t = line_search(l0, l1, d0, d1)
            if t == 0.0:
                break
        l0, l1 = l0 + t * d0, l1 + t * d1
    return f
