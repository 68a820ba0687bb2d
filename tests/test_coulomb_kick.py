"""The exact kick's mathematics against independent solvers: linear programs (scipy's HiGHS), a
derivative-free minimiser of F (Nelder-Mead from several starts), dense scans, and the optimality
conditions of the Coulomb law written out here."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import linprog, minimize

from gpm.coulomb_kick import LINE, LOCK, SLIP, factor, minimize_1d, objective, solve_kick
from gpm.static_hold import holding_forces, zonotope_contains


def lp_feasible(x: np.ndarray, bs: list, lo: list, hi: list) -> bool:
    """Exists f with sum_k f_k b_k = x and lo <= f <= hi (a linear feasibility program)."""
    B = np.array(bs, dtype=float).T
    res = linprog(np.zeros(len(lo)), A_eq=B, b_eq=x, bounds=list(zip(lo, hi, strict=True)), method="highs")
    return res.status == 0


@pytest.mark.parametrize("m", [1, 2, 3, 4, 6])
def test_zonotope_test_equals_the_linear_program(m: int) -> None:
    rng = np.random.default_rng(m)
    agree = 0
    for _ in range(300):
        bs = [tuple(rng.normal(size=2)) for _ in range(m)]
        ss = list(rng.uniform(0.05, 1.0, size=m))
        x = rng.normal(size=2) * rng.uniform(0.1, 2.0)
        inside = zonotope_contains(tuple(x), bs, ss)
        assert inside == lp_feasible(x, bs, [-s for s in ss], ss)
        agree += inside
    assert 0 < agree < 300 or m == 1  # both answers occur (one generator: a segment, never)


def test_zonotope_in_one_dimension() -> None:
    assert zonotope_contains((0.7,), [(1.0,), (-0.5,)], [0.5, 0.4])  # capacity 0.5 + 0.2
    assert not zonotope_contains((0.71,), [(1.0,), (-0.5,)], [0.5, 0.4])


def test_holding_forces_are_feasible_and_of_least_norm() -> None:
    rng = np.random.default_rng(7)
    for _ in range(200):
        m = int(rng.integers(2, 7))
        bs = [tuple(rng.normal(size=2)) for _ in range(m)]
        lo = list(-rng.uniform(0.05, 1.0, size=m))
        hi = list(rng.uniform(0.05, 1.0, size=m))
        f_in = rng.uniform(lo, hi)  # a point of the zonotope, and one feasible f
        x = np.array(bs).T @ f_in
        f = np.array(holding_forces(tuple(x), bs, lo, hi))
        assert np.all(f >= np.array(lo) - 1e-12) and np.all(f <= np.array(hi) + 1e-12)
        assert np.max(np.abs(np.array(bs).T @ f - x)) < 1e-10
        assert f @ f <= f_in @ f_in + 1e-12


def test_minimize_1d_matches_a_dense_scan() -> None:
    rng = np.random.default_rng(3)
    for _ in range(200):
        m = int(rng.integers(0, 5))
        a, b = rng.uniform(0.2, 3.0), rng.normal()
        al, be, sg = rng.normal(size=m), rng.normal(size=m), rng.uniform(0.0, 1.0, size=m)

        def phi(t, a=a, b=b, al=al, be=be, sg=sg):
            kinks = np.sum(sg[:, None] * np.abs(al[:, None] + be[:, None] * t), axis=0)
            return 0.5 * a * t * t - b * t + kinks

        t, kinks = minimize_1d(a, b, al, be, sg)
        grid = np.linspace(t - 3.0, t + 3.0, 60001)
        assert phi(np.array([t]))[0] <= phi(grid).min() + 1e-12
        for j in kinks:
            assert abs(al[j] + be[j] * t) < 1e-12


def test_factor_reconstructs_a_rank_two_delassus_matrix() -> None:
    rng = np.random.default_rng(5)
    for m in (1, 2, 3, 6):
        C = rng.normal(size=(m, min(m, 2)))
        W = C @ C.T
        rows = np.array(factor(W.tolist()))
        assert rows.shape == (m, min(m, 2))
        np.testing.assert_allclose(rows @ rows.T, W, rtol=0, atol=1e-12 * np.abs(W).max())
    rank_one = np.outer([1.0, -2.0, 0.5], [1.0, -2.0, 0.5])
    assert np.array(factor(rank_one.tolist())).shape == (3, 1)


def problem(rng: np.random.Generator, m: int, r: int, scale: float) -> tuple[list, list, list]:
    bs = [tuple(rng.normal(size=r)) for _ in range(m)]
    ws = list(scale * rng.normal(size=m))
    sg = list(rng.uniform(0.05, 1.0, size=m))
    return bs, ws, sg


def check_optimal(kick, bs: list, ws: list, sg: list) -> None:
    """0 = z + sum_k psi_k c_k with psi_k in sg_k Sign(w_k + c_k . z), every k."""
    z = np.array(kick.z)
    r = z + sum(p * np.array(b) for p, b in zip(kick.psi, bs, strict=True))
    assert np.max(np.abs(r)) < 1e-12 * (1.0 + np.abs(ws).max() + np.max(sg))
    for k, (b, w, s, p) in enumerate(zip(bs, ws, sg, kick.psi, strict=True)):
        rate = w + float(np.dot(b, z))
        assert abs(p) <= s * (1.0 + 1e-12)
        if k in kick.stuck:
            assert abs(rate) < 1e-12 * (1.0 + abs(w))
        else:
            assert p == pytest.approx(s * math.copysign(1.0, rate), rel=1e-12)


@pytest.mark.parametrize(("m", "r"), [(3, 2), (4, 2), (6, 2), (2, 2), (3, 1), (1, 1)])
def test_kick_is_the_exact_minimiser(m: int, r: int) -> None:
    """Random problems of every kind: the kick's z minimises F (no start of Nelder-Mead does
    better) and meets the optimality conditions exactly; a static lock is the LP's."""
    rng = np.random.default_rng(10 * m + r)
    kinds = set()
    for _ in range(60):
        bs, ws, sg = problem(rng, m, r, rng.choice([0.1, 1.0, 3.0]))
        kick = solve_kick(bs, ws, sg, can_lock=(r == 2 or m == 1))
        kinds.add(kick.kind)
        assert not kick.fallback
        if kick.psi is None:  # the static lock: the impulse that stops the motion is in the boxes
            assert kick.kind == LOCK and lp_feasible(-np.array(kick.z), bs, [-s for s in sg], sg)
            continue
        check_optimal(kick, bs, ws, sg)
        f = objective(kick.z, bs, ws, sg)
        best = min(
            minimize(
                lambda z, bs=bs, ws=ws, sg=sg: objective(z, bs, ws, sg),
                x0,
                method="Nelder-Mead",
                options={"xatol": 1e-12, "fatol": 1e-14, "maxiter": 4000},
            ).fun
            for x0 in (np.zeros(r), -np.array(ws[:r] + [0.0] * (r - len(ws[:r]))), rng.normal(size=r))
        )
        assert f <= best + 1e-9 * (1.0 + abs(best))
    assert SLIP in kinds and (LINE in kinds or LOCK in kinds)


def test_lock_first_and_hints_do_not_change_the_answer() -> None:
    """The candidates' order (lines first, a sector, the lock first) changes the cost only. The
    static lock ignores the part of w outside range(C) (not a motion of the mechanism: drift
    control, curvature), so with such a part the lock may be declared where F's own minimiser is
    a crossing of two lines (a lock too) or a slow line: the answers are compared on pure motions
    w = C y, and elsewhere where no lock is declared."""
    rng = np.random.default_rng(11)
    locks = 0
    for pure in (True, False):
        for _ in range(200):
            bs, ws, sg = problem(rng, 3, 2, 0.5)
            if pure:
                ws = list(np.array(bs) @ rng.normal(size=2))
            answers = [
                solve_kick(bs, ws, sg, True),
                solve_kick(bs, ws, sg, True, lines=(2, 0), sector=(1.0, -1.0, 1.0)),
                solve_kick(bs, ws, sg, True, lines=(1,), lock_first=True),
            ]
            if not pure and any(a.kind == LOCK for a in answers):
                continue
            locks += answers[0].kind == LOCK
            for other in answers[1:]:
                assert other.kind == answers[0].kind
                np.testing.assert_allclose(other.z, answers[0].z, rtol=0, atol=1e-12)
    assert locks > 10
