"""controllers.solution_line (every strategy's exact optimum on the line of FF) against independent truth.

Truth, never the module's own formulas:

- the line: G_a built from angles (rows e(tb_i) / (l sin(tb_i - ta_i)), l = 0.244 m,
  |sin| >= 0.1), n from numpy's SVD of G_a^T, tau_p from numpy's lstsq;
- cvxpy + Clarabel (gaps and feasibility 1e-13) on the original 3-variable problems, not their
  line form: the QP min tau^T W tau s.t. G_a^T tau = b, box; the LP min t s.t. |tau_i| <= t,
  G_a^T tau = b, box; the fallback min |tau - x|^2 over tau in the box and x with G_a^T x = b
  (and, for a flat minimum, a second solve with that distance fixed, minimizing tau^T W tau);
  LPs min / max n . tau for the range of the internal force;
- dense scans (1e5 points) of s along the line, in numpy;
- cases solved by hand (pinned motor: the 2x2 system of the two remaining motors; boxes at a
  known distance; flat minima).

Uniqueness, where a 1e-9 N m agreement is required: the QP's objective is strictly convex (W
SPD); the min-max objective max_i |tau_p,i + s n_i| has slopes >= min_i |n_i| >= 0.05 on both
sides of its minimum (no n_i == 0 in the random instances), so its minimizer is unique; the
fallback's d(s)^2 is, near its minimum with d > 0, a sum of n_i^2 (s - t_i)^2 over the violated
motors with every n_i != 0, hence strictly convex there, so its minimizer (tau, x) is unique.
"""

from __future__ import annotations

import math
from fractions import Fraction

import cvxpy as cp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from controllers import solution_line as sl

L = 0.244  # link length [m]
TOL = 1e-9  # agreement with Clarabel [N m]
MIN_SIN = 0.1
SETTINGS = settings(max_examples=300, deadline=None)


# ------------------------------------------------------------------ independent instances
def ga_from_angles(ta: np.ndarray, tb: np.ndarray) -> np.ndarray:
    """G_a (3, 2) [rad/m]: rows e(tb_i) / (l sin(tb_i - ta_i))."""
    return np.column_stack([np.cos(tb), np.sin(tb)]) / (L * np.sin(tb - ta))[:, None]


def line_of(Ga: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """tau_p by lstsq (minimum norm) and the unit null vector n of G_a^T by SVD."""
    tp = np.linalg.lstsq(Ga.T, b, rcond=None)[0]
    n = np.linalg.svd(Ga.T)[2][2]
    return tp, n


def random_line(rng: np.random.Generator, min_null: float = 0.05):
    """(G_a, b, tau_p, n) with |sin(tb_i - ta_i)| >= 0.1 and every |n_i| >= min_null."""
    while True:
        ta = rng.uniform(-np.pi, np.pi, 3)
        tb = ta + rng.choice([-1.0, 1.0], 3) * rng.uniform(math.asin(MIN_SIN), np.pi - math.asin(MIN_SIN), 3)
        Ga = ga_from_angles(ta, tb)
        b = rng.normal(0.0, 30.0, 2)
        tp, n = line_of(Ga, b)
        if np.abs(n).min() >= min_null:
            return Ga, b, tp, n


def np_interval(tp, n, lo, hi):
    """Range of s by hand, every n_i != 0: max of the lower quotients, min of the upper ones."""
    if np.any(lo > hi):
        return np.inf, -np.inf
    a, c = (lo - tp) / n, (hi - tp) / n
    return np.max(np.minimum(a, c)), np.min(np.maximum(a, c))


def two_motor(Ga, b, j):
    """Failed motor j: the unique torque of the two others, from their own 2x2 system [N m]."""
    k = [i for i in range(3) if i != j]
    tau = np.zeros(3)
    tau[k] = np.linalg.solve(Ga[k].T, b)
    return tau


def orth(n, rng):
    """A random unit vector orthogonal to n."""
    v = rng.normal(size=3)
    v -= (v @ n) * n
    return v / np.linalg.norm(v)


def make_box(rng, kind, Ga, b, tp, n):
    """Bounds of a kind: 'limits' (symmetric, binding), 'pinned' (a failed motor, feasible or
    not), 'tight' (small box around a point of the line), 'rate' (limits cut by tau_prev +- step),
    'off' (a box off the line: infeasible)."""
    peak = np.abs(tp).max()
    if kind == "limits":
        lim = rng.uniform(0.3, 1.5, 3) * peak
        return -lim, lim
    if kind == "pinned":
        j = int(rng.integers(3))
        two = two_motor(Ga, b, j)
        lim = rng.uniform(0.5, 2.0, 3) * np.abs(two).max()
        lo, hi = -lim, lim
        lo[j] = hi[j] = 0.0
        return lo, hi
    if kind == "tight":
        c = tp + rng.normal(0.0, peak) * n
        return c - rng.uniform(1e-3, 1.0, 3), c + rng.uniform(1e-3, 1.0, 3)
    if kind == "rate":
        lim = rng.uniform(0.5, 1.5, 3) * peak
        prev = tp + rng.normal(0.0, 0.3 * peak) * n + rng.normal(0.0, 0.05, 3)
        step = rng.uniform(0.01, 0.5, 3)
        return np.maximum(-lim, prev - step), np.minimum(lim, prev + step)
    if kind == "off":
        half = rng.uniform(1e-3, 1.0, 3)
        c = tp + rng.normal(0.0, peak) * n + rng.uniform(1.05, 3.0) * np.linalg.norm(half) * orth(n, rng)
        return c - half, c + half
    raise ValueError(kind)


def random_weight(rng, kind):
    """W as a numpy (3, 3) SPD matrix, and the form passed to the module."""
    if kind == "identity":
        return np.eye(3), None
    if kind == "diag":
        w = rng.uniform(0.2, 5.0, 3)
        return np.diag(w), tuple(w.tolist())
    A = rng.normal(size=(3, 3))
    W = A @ A.T + 0.2 * np.eye(3)
    return W, tuple(tuple(r) for r in W.tolist())


def args(tp, n, lo, hi):
    return tp.tolist(), n.tolist(), lo.tolist(), hi.tolist()


def eq_error(Ga, b, tau):
    """Relative residual of G_a^T tau = b."""
    tau = np.asarray(tau)
    return np.linalg.norm(Ga.T @ tau - b) / (np.linalg.norm(b) + np.linalg.norm(Ga) * np.linalg.norm(tau))


def assert_in_box(tau, lo, hi, tp, rel=1e-12):
    """Bounds met within 1e-12 relative to |bound| + max |tau_p|."""
    tau = np.asarray(tau)
    scale = np.abs(tp).max()
    assert np.all(tau >= lo - rel * (np.abs(lo) + scale)), (tau, lo)
    assert np.all(tau <= hi + rel * (np.abs(hi) + scale)), (tau, hi)


def exact_slope(tp, n, lo, hi, s):
    """Half the derivative of d(s)^2 = sum_i dist(tp_i + s n_i, [lo_i, hi_i])^2, i.e.
    sum_i n_i (x_i - clip(x_i)), in exact rational arithmetic on the given floats: zero at the
    minimizer (d^2 is convex and continuously differentiable)."""
    s = Fraction(float(s))
    out = Fraction(0)
    for t, m, a, c in zip(tp.tolist(), n.tolist(), lo.tolist(), hi.tolist(), strict=True):
        x = Fraction(t) + s * Fraction(m)
        y = max(x, Fraction(a)) if a > -math.inf else x
        y = min(y, Fraction(c)) if c < math.inf else y
        out += Fraction(m) * (x - y)
    return float(out)


def line_distance(tau, tp, n):
    """Distance of tau from the line tp + s n [N m] (unit n), by projection."""
    d = np.asarray(tau) - tp
    return float(np.linalg.norm(d - (d @ n) * n))


# ------------------------------------------------------------------ cvxpy / Clarabel truth
class Clarabel:
    """The original 3-variable problems, one DPP problem per pattern of pinned motors."""

    def __init__(self) -> None:
        self._cache: dict = {}

    @staticmethod
    def solve(prob: cp.Problem, tols=(1e-13, 1e-12, 1e-11), accept=(cp.OPTIMAL, cp.INFEASIBLE)) -> None:
        for tol in tols:
            try:
                prob.solve(
                    solver=cp.CLARABEL,
                    tol_gap_abs=tol,
                    tol_gap_rel=tol,
                    tol_feas=tol,
                    tol_ktratio=1e-8,
                    max_iter=500,
                )
            except cp.error.SolverError:
                continue
            if prob.status in accept:
                return
        raise AssertionError(f"Clarabel failed: {prob.status}")

    def _problem(self, kind: str, pinned: tuple[int, ...]):
        key = (kind, pinned)
        if key in self._cache:
            return self._cache[key]
        tau = cp.Variable(3)
        p = {
            "GT": cp.Parameter((2, 3)),
            "b": cp.Parameter(2),
            "lo": cp.Parameter(3),
            "hi": cp.Parameter(3),
            "Lt": cp.Parameter((3, 3)),
            "n": cp.Parameter(3),
            "d": cp.Parameter(nonneg=True),
        }
        box = []
        for i in range(3):  # a pinned motor (lower == upper) as an equality: the box has no interior
            if i in pinned:
                box.append(tau[i] == p["lo"][i])
            else:
                box += [tau[i] >= p["lo"][i], tau[i] <= p["hi"][i]]
        if kind == "qp":
            prob = cp.Problem(cp.Minimize(cp.sum_squares(p["Lt"] @ tau)), [p["GT"] @ tau == p["b"], *box])
        elif kind in ("smin", "smax"):
            obj = p["n"] @ tau
            prob = cp.Problem(
                cp.Minimize(obj) if kind == "smin" else cp.Maximize(obj), [p["GT"] @ tau == p["b"], *box]
            )
        elif kind == "minmax":
            t = cp.Variable()
            prob = cp.Problem(cp.Minimize(t), [p["GT"] @ tau == p["b"], tau <= t, -tau <= t, *box])
        elif kind == "nearest":
            x = cp.Variable(3)
            prob = cp.Problem(cp.Minimize(cp.sum_squares(tau - x)), [p["GT"] @ x == p["b"], *box])
            p["x"] = x
        elif kind == "nearest_tie":
            x = cp.Variable(3)
            prob = cp.Problem(
                cp.Minimize(cp.sum_squares(p["Lt"] @ tau)),
                [p["GT"] @ x == p["b"], cp.norm(tau - x, 2) <= p["d"], *box],
            )
        else:
            raise ValueError(kind)
        assert prob.is_dpp()
        self._cache[key] = (prob, tau, p)
        return self._cache[key]

    def run(self, kind, Ga, b, lo, hi, W=None, n=None, d=0.0):
        pinned = tuple(int(i) for i in np.flatnonzero(lo == hi))
        prob, tau, p = self._problem(kind, pinned)
        p["GT"].value, p["b"].value, p["lo"].value, p["hi"].value = Ga.T, b, lo, hi
        p["Lt"].value = np.linalg.cholesky(np.eye(3) if W is None else W).T
        p["n"].value = np.zeros(3) if n is None else n
        p["d"].value = d
        if kind == "nearest_tie":  # no Slater point: Clarabel reports "inaccurate"
            self.solve(prob, (1e-12, 1e-11, 1e-10), (cp.OPTIMAL, cp.OPTIMAL_INACCURATE))
        else:
            self.solve(prob)
        if prob.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
            return None, prob
        return tau.value.copy(), prob


@pytest.fixture(scope="module")
def clarabel() -> Clarabel:
    return Clarabel()


def cases(seed, kinds, count, min_null=0.05):
    rng = np.random.default_rng(seed)
    for k in range(count):
        Ga, b, tp, n = random_line(rng, min_null)
        kind = kinds[k % len(kinds)]
        lo, hi = make_box(rng, kind, Ga, b, tp, n)
        yield rng, kind, Ga, b, tp, n, lo, hi


def robustly(tp, n, lo, hi, margin=1e-6):
    """'feasible' / 'infeasible' when the numpy range says so by margin (scaled), else None."""
    s_lo, s_hi = np_interval(tp, n, lo, hi)
    scale = 1.0 + np.abs(tp).max() + np.abs(np.r_[lo, hi]).max()
    pinned = np.any(lo == hi)
    if s_hi - s_lo > margin * scale or (pinned and s_hi - s_lo >= -1e-14 * scale):
        return "feasible"
    if s_lo - s_hi > margin * scale:
        return "infeasible"
    return None


# ------------------------------------------------------------------ interval
def test_interval_matches_lp_on_the_original_problem(clarabel):
    """s_lo, s_hi = min / max of n . tau - n . tau_p over {G_a^T tau = b, box} (|n| = 1)."""
    worst = 0.0
    seen = {"feasible": 0, "infeasible": 0}
    for _, _kind, Ga, b, tp, n, lo, hi in cases(10, ["limits", "pinned", "tight", "rate", "off"], 100):
        verdict = robustly(tp, n, lo, hi)
        if verdict is None:
            continue
        got = sl.interval(*args(tp, n, lo, hi))
        tmin, prob = clarabel.run("smin", Ga, b, lo, hi, n=n)
        if verdict == "infeasible":
            assert got == sl.EMPTY
            assert prob.status == cp.INFEASIBLE
        else:
            tmax, _ = clarabel.run("smax", Ga, b, lo, hi, n=n)
            assert got[0] <= got[1]
            worst = max(worst, abs(got[0] - n @ (tmin - tp)), abs(got[1] - n @ (tmax - tp)))
        seen[verdict] += 1
    print(f"\ninterval vs Clarabel LPs: {seen}, worst {worst:.2e}")
    assert worst < TOL, worst
    assert seen["feasible"] > 20 and seen["infeasible"] > 5, seen


@SETTINGS
@given(
    st.lists(st.floats(-math.pi, math.pi), min_size=3, max_size=3),
    st.lists(st.floats(0.1, 3.04), min_size=3, max_size=3),
    st.lists(st.floats(-50.0, 50.0), min_size=2, max_size=2),
    st.lists(st.floats(-8.0, 8.0), min_size=3, max_size=3),
    st.lists(st.floats(0.0, 6.0), min_size=3, max_size=3),
)
def test_interval_property(ta, d, b, center, width):
    """Ends feasible, just beyond them not; equal to the numpy range; empty iff numpy says so."""
    ta, d = np.array(ta), np.array(d)
    Ga = ga_from_angles(ta, ta + d)
    tp, n = line_of(Ga, np.array(b))
    if np.any(n == 0.0):
        return
    lo = np.array(center) - 0.5 * np.array(width)
    hi = lo + np.array(width)
    s_lo, s_hi = sl.interval(*args(tp, n, lo, hi))
    r_lo, r_hi = np_interval(tp, n, lo, hi)
    if (s_lo, s_hi) == sl.EMPTY:
        assert r_lo > r_hi
        # and not by rounding only: some motor misses its bound by more than the allowance
        return
    if r_lo <= r_hi:
        assert (s_lo, s_hi) == (r_lo, r_hi)  # the same quotients
    else:  # inverted by rounding only: one point
        assert s_lo == s_hi and r_lo - r_hi <= 1e-13 * (1 + abs(r_lo))
    for s in (s_lo, s_hi):
        assert_in_box(tp + s * n, lo, hi, tp, rel=1e-13)
    for s in (s_lo - 1e-9 * (1 + abs(s_lo)), s_hi + 1e-9 * (1 + abs(s_hi))):
        if math.isfinite(s):
            x = tp + s * n
            assert np.any(x < lo) or np.any(x > hi)


def test_interval_pinned_motor_pins_s_exactly():
    rng = np.random.default_rng(3)
    for _ in range(50):
        Ga, b, tp, n = random_line(rng)
        j = int(rng.integers(3))
        lo, hi = np.full(3, -1e3), np.full(3, 1e3)
        lo[j] = hi[j] = 0.0
        s_lo, s_hi = sl.interval(*args(tp, n, lo, hi))
        assert s_lo == s_hi == -tp[j] / n[j]
        np.testing.assert_allclose(tp + s_lo * n, two_motor(Ga, b, j), rtol=0, atol=1e-12 * np.abs(tp).max())


def test_interval_corner_on_the_line_inverted_by_rounding_is_one_point():
    """A failed motor j whose pinned point lies exactly (in exact arithmetic) on motor k's bound:
    the floats often give s_lo > s_hi by an ulp; that is one point, not an empty range."""
    rng = np.random.default_rng(4)
    inverted = 0
    for _ in range(300):
        Ga, b, tp, n = random_line(rng)
        j, k = rng.choice(3, 2, replace=False)
        two = two_motor(Ga, b, j)
        lo, hi = -2 * np.abs(two) - 1, 2 * np.abs(two) + 1
        lo[j] = hi[j] = 0.0
        x = tp - tp[j] / n[j] * n  # the pinned point of the line, in floats
        if rng.random() < 0.5:
            lo[k] = x[k]
        else:
            hi[k] = x[k]
        r_lo, r_hi = np_interval(tp, n, lo, hi)
        inverted += r_lo > r_hi
        s_lo, s_hi = sl.interval(*args(tp, n, lo, hi))
        assert s_lo <= s_hi and s_hi - s_lo <= 1e-13 * (1 + abs(s_lo))
        assert_in_box(tp + s_lo * n, lo, hi, tp, rel=1e-13)
        # the same box missed by 1e-9 N m on motor k is empty: s is pinned by motor j
        if lo[k] == x[k]:
            lo[k] = x[k] + 1e-9
        else:
            hi[k] = x[k] - 1e-9
        assert sl.interval(*args(tp, n, lo, hi)) == sl.EMPTY
        _, dist = sl.nearest_on_box(*args(tp, n, lo, hi))
        assert 0.0 < dist < 1e-9
    assert inverted > 20, inverted  # the rounding case is really exercised


def test_interval_zero_and_tiny_null_components():
    """n_i == 0: motor i not moved (needs its tau_p,i within bounds); tiny n_i: huge, exact range."""
    n = [0.6, 0.8, 0.0]
    tp = [0.8, -0.6, 2.0]
    assert sl.interval(tp, n, [-1, -1, -3], [1, 1, 3]) == (
        max((-1 - 0.8) / 0.6, (-1 + 0.6) / 0.8),
        min((1 - 0.8) / 0.6, (1 + 0.6) / 0.8),
    )
    assert sl.interval(tp, n, [-1, -1, -3], [1, 1, 1.5]) == sl.EMPTY
    assert sl.interval(tp, n, [-1, -1, -math.inf], [1, 1, 1.5]) == sl.EMPTY  # allowance of the violated bound
    # within rounding of the bound: met
    assert sl.interval(tp, n, [-1, -1, -3], [1, 1, math.nextafter(2.0, 0.0)]) != sl.EMPTY
    # tiny n_3: motor 3 limits s to |s| <~ 1e300, the others decide
    tiny = [0.6, 0.8, 1e-300]
    assert sl.interval(tp, tiny, [-1, -1, -3], [1, 1, 3]) == sl.interval(tp, n, [-1, -1, -3], [1, 1, 3])
    # tiny n_3 and tau_p,3 out of bounds: needs s ~ -5e299, the others forbid it: empty
    assert sl.interval(tp, tiny, [-1, -1, -3], [1, 1, 1.5]) == sl.EMPTY
    # overflow to inf is handled: no finite s reaches motor 3's bound
    assert sl.interval(tp, [0.6, 0.8, 1e-320], [-1, -1, -3], [1, 1, 1.5]) == sl.EMPTY
    # pinned, n_i tiny: s pinned far away (correct), then empty by the others
    assert sl.interval([0.0, 0.0, 1e-3], [0.6, 0.8, 1e-12], [-1, -1, 0], [1, 1, 0]) == sl.EMPTY
    # infinite bounds and NaN
    assert sl.interval(tp, n, [-math.inf] * 3, [math.inf] * 3) == (-math.inf, math.inf)
    assert sl.interval(tp, [0.6, math.nan, 0.0], [-1, -1, -3], [1, 1, 3]) == sl.EMPTY
    assert sl.interval(tp, n, [-1, 2, -3], [1, 1, 3]) == sl.EMPTY  # lower > upper


# ------------------------------------------------------------------ weighted_min_norm (the QP)
@pytest.mark.parametrize("wkind", ["identity", "diag", "full"])
def test_qp_matches_clarabel(clarabel, wkind):
    worst, count = 0.0, 0
    for rng, _, Ga, b, tp, n, lo, hi in cases(20, ["limits", "pinned", "tight", "rate"], 120):
        if robustly(tp, n, lo, hi) != "feasible":
            continue
        W, w = random_weight(rng, wkind)
        truth, _ = clarabel.run("qp", Ga, b, lo, hi, W=W)
        s = sl.weighted_min_norm(tp.tolist(), n.tolist(), w, *sl.interval(*args(tp, n, lo, hi)))
        tau = tp + s * n
        worst = max(worst, np.abs(tau - truth).max())
        assert_in_box(tau, lo, hi, tp)
        assert eq_error(Ga, b, tau) < 1e-9
        # the fallback on a feasible box is the same torque, distance exactly 0
        near, dist = sl.nearest_on_box(*args(tp, n, lo, hi), w)
        assert dist == 0.0
        np.testing.assert_array_equal(near, np.clip(tau, lo, hi))
        count += 1
    print(f"\nweighted_min_norm ({wkind}) vs Clarabel QP: {count} cases, worst {worst:.2e} N m")
    assert count > 30
    assert worst < TOL, worst


def test_qp_optimum_just_inside_a_bound_is_not_moved():
    """Defect (1): an interior optimum 1e-8 N m from a bound stays the line optimum, exactly."""
    rng = np.random.default_rng(5)
    for _ in range(50):
        _, _, tp, n = random_line(rng)
        W, w = random_weight(rng, "full")
        star = tp - (n @ W @ tp) / (n @ W @ n) * n  # line optimum, by numpy
        i = int(rng.integers(3))
        lo, hi = star - 5.0, star + 5.0
        hi[i] = star[i] + 1e-8
        s = sl.weighted_min_norm(tp.tolist(), n.tolist(), w, *sl.interval(*args(tp, n, lo, hi)))
        assert np.abs(tp + s * n - star).max() < 1e-13 * (1 + np.abs(star).max())


def test_weight_forms_agree():
    rng = np.random.default_rng(6)
    _, _, tp, n = random_line(rng)
    wd = rng.uniform(0.5, 2.0, 3)
    a = sl.weighted_min_norm(tp.tolist(), n.tolist(), tuple(wd), -1.0, 1.0)
    assert a == sl.weighted_min_norm(tp.tolist(), n.tolist(), np.diag(wd).tolist(), -1.0, 1.0)
    assert a == sl.weighted_min_norm(tp.tolist(), n.tolist(), np.diag(wd), -1.0, 1.0)
    assert a == sl.weighted_min_norm(tp.tolist(), n.tolist(), wd, -1.0, 1.0)
    assert sl.weighted_min_norm(tp.tolist(), n.tolist(), None, -1, 1) == pytest.approx(0.0, abs=1e-14)
    assert sl.weighted_min_norm(tp.tolist(), n.tolist(), None, 0.5, 1) == 0.5  # clamped
    with pytest.raises(ValueError):
        sl.weighted_min_norm(tp.tolist(), n.tolist(), None, *sl.EMPTY)


@SETTINGS
@given(st.integers(0, 2**32 - 1), st.sampled_from(["limits", "pinned", "tight", "rate"]))
def test_weighted_min_norm_is_least_on_the_segment(seed, kind):
    rng = np.random.default_rng(seed)
    Ga, b, tp, n = random_line(rng)
    lo, hi = make_box(rng, kind, Ga, b, tp, n)
    s_lo, s_hi = sl.interval(*args(tp, n, lo, hi))
    if s_lo > s_hi:
        return
    W, w = random_weight(rng, "full")
    s = sl.weighted_min_norm(tp.tolist(), n.tolist(), w, s_lo, s_hi)
    assert s_lo <= s <= s_hi
    q = lambda t: (tp + t * n) @ W @ (tp + t * n)  # noqa: E731
    for t in rng.uniform(s_lo, s_hi, 20):
        assert q(s) <= q(t) * (1 + 1e-13) + 1e-13


# ------------------------------------------------------------------ minmax
def test_minmax_matches_clarabel_and_a_dense_scan(clarabel):
    worst, count = 0.0, 0
    for _, _, Ga, b, tp, n, lo, hi in cases(30, ["limits", "pinned", "tight", "rate"], 150):
        if robustly(tp, n, lo, hi) != "feasible":
            continue
        s_lo, s_hi = sl.interval(*args(tp, n, lo, hi))
        s = sl.minmax(tp.tolist(), n.tolist(), s_lo, s_hi)
        tau = tp + s * n
        truth, _ = clarabel.run("minmax", Ga, b, lo, hi)
        worst = max(worst, np.abs(tau - truth).max())
        assert_in_box(tau, lo, hi, tp)
        assert eq_error(Ga, b, tau) < 1e-9
        # dense scan of the segment
        r_lo, r_hi = np_interval(tp, n, lo, hi)
        grid = np.linspace(r_lo, r_hi, 100_001)
        peak = np.abs(tp[None] + grid[:, None] * n[None]).max(axis=1)
        assert np.abs(tau).max() <= peak.min() + 1e-12
        h = (r_hi - r_lo) / 1e5
        assert abs(s - grid[np.argmin(peak)]) <= 20 * h + 1e-12  # slopes in [0.05, 1] on both sides
        count += 1
    print(f"\nminmax vs Clarabel LP: {count} cases, worst {worst:.2e} N m")
    assert count > 30
    assert worst < TOL, worst


def test_minmax_hand_cases():
    r = 1 / math.sqrt(3)
    n = [r, r, r]
    # max(|1+u|, |3-u|, |u|), u = s / sqrt 3: least at u = 1
    assert sl.minmax([1.0, -3.0, 0.0], n, -math.inf, math.inf) == pytest.approx(math.sqrt(3), rel=1e-15)
    assert sl.minmax([1.0, -3.0, 0.0], n, -1.0, 0.5) == 0.5
    assert sl.minmax([1.0, -3.0, 0.0], n, 2.0, 5.0) == 2.0
    # a constant piece (n_3 == 0): F = max(|1+u|, |u-3|, 5), u = s / sqrt 2, flat for u in [-2, 4];
    # least |tau|^2 = (1+u)^2 + (u-3)^2 + 25 at u = 1
    q = 1 / math.sqrt(2)
    m = [q, q, 0.0]
    assert sl.minmax([1.0, -3.0, 5.0], m, -math.inf, math.inf) == pytest.approx(math.sqrt(2), rel=1e-15)
    assert sl.minmax([1.0, -3.0, 5.0], m, 3 * math.sqrt(2), 10.0) == pytest.approx(
        3 * math.sqrt(2), rel=1e-15
    )
    assert sl.minmax([1.0, -3.0, 5.0], m, 5 * math.sqrt(2), 10.0) == 5 * math.sqrt(2)  # flat part missed
    assert sl.minmax([1.0, -3.0, 5.0], m, -10.0, -3 * math.sqrt(2)) == -3 * math.sqrt(2)
    # constant piece below the V: unique minimum at the crossing u = 1 (value 2 > 1.5)
    assert sl.minmax([1.0, -3.0, 1.5], m, -math.inf, math.inf) == pytest.approx(math.sqrt(2), rel=1e-15)
    # one moving motor: its zero unless the constant pieces dominate (then least |tau|: s = 0 here)
    assert sl.minmax([2.0, 0.0, 0.0], [1.0, 0.0, 0.0], -5, 5) == -2.0
    with pytest.raises(ValueError):
        sl.minmax([0.0, 0.0, 0.0], [0.0, 0.0, 0.0], -1, 1)
    with pytest.raises(ValueError):
        sl.minmax([0.0, 0.0, 0.0], n, *sl.EMPTY)


@SETTINGS
@given(st.integers(0, 2**32 - 1), st.sampled_from(["limits", "pinned", "tight", "rate"]), st.floats(0.0, 0.3))
def test_minmax_is_least_on_the_segment(seed, kind, min_null):
    rng = np.random.default_rng(seed)
    Ga, b, tp, n = random_line(rng, min_null)
    lo, hi = make_box(rng, kind, Ga, b, tp, n)
    s_lo, s_hi = sl.interval(*args(tp, n, lo, hi))
    if s_lo > s_hi:
        return
    s = sl.minmax(tp.tolist(), n.tolist(), s_lo, s_hi)
    assert s_lo <= s <= s_hi
    F = lambda t: np.abs(tp + t * n).max()  # noqa: E731
    scale = 1e-13 * (1 + np.abs(tp).max())
    for t in [*rng.uniform(s_lo, s_hi, 20).tolist(), s_lo, s_hi]:
        assert F(s) <= F(t) + scale


# ------------------------------------------------------------------ nearest_on_box (fallback)
def scan_nearest(tp, n, lo, hi, count=100_001):
    """Dense scan of d(s) = |x(s) - clip(x(s))| on [-R, R], R = 5 (max|tau_p| + max|bound|), which
    holds the minimizer (d(s) >= |s|/sqrt 3 - max|tau_p| - max|bound| on the motor of largest |n_i|,
    d(0) <= sqrt 3 (max|tau_p| + max|bound|))."""
    R = 5 * (np.abs(tp).max() + np.abs(np.r_[lo, hi]).max())
    grid = np.linspace(-R, R, count)
    x = tp[None] + grid[:, None] * n[None]
    d = np.linalg.norm(x - np.clip(x, lo, hi), axis=1)
    return grid, d, 2 * R / (count - 1)


def test_nearest_matches_clarabel_and_a_dense_scan(clarabel):
    worst_tau = worst_d = worst_g = 0.0
    count = 0
    for rng, _, Ga, b, tp, n, lo, hi in cases(40, ["off", "pinned", "rate", "limits", "tight"], 300):
        if robustly(tp, n, lo, hi) != "infeasible" or np.any(lo > hi):
            continue
        _, w = random_weight(rng, ["identity", "diag", "full"][count % 3])
        tau, dist = sl.nearest_on_box(*args(tp, n, lo, hi), w)
        truth, prob = clarabel.run("nearest", Ga, b, lo, hi)
        worst_tau = max(worst_tau, np.abs(np.array(tau) - truth).max())
        worst_d = max(worst_d, abs(dist - math.sqrt(max(prob.value, 0.0))))
        assert np.all(np.array(tau) >= lo) and np.all(np.array(tau) <= hi)  # exactly (clipped)
        assert dist > 0.0
        # the reported distance is tau's distance from the line (its FF residual in N m)
        assert abs(dist - line_distance(tau, tp, n)) < 1e-12 * (1 + np.abs(tp).max())
        grid, d, h = scan_nearest(tp, n, lo, hi)
        assert dist <= d.min() + 1e-12
        # location: s* = n . (tau - tau_p) (the line point nearest to tau); d^2 grows at least like
        # 0.05^2 (s - s*)^2 near s* and at most like (s - s*)^2
        s = n @ (np.array(tau) - tp)
        assert abs(grid[np.argmin(d)] - s) <= 20 * h + 1e-9
        # first-order condition, exactly: |g(s)| <= rounding (slope >= 0.05^2: |s - s*| < 1e-11)
        worst_g = max(worst_g, abs(exact_slope(tp, n, lo, hi, s)) / (1 + np.abs(np.r_[tp, lo, hi]).max()))
        count += 1
    print(
        f"\nnearest_on_box vs Clarabel: {count} cases, worst tau {worst_tau:.2e}, distance {worst_d:.2e} N m"
    )
    assert count > 40, count
    assert worst_tau < TOL and worst_d < TOL, (worst_tau, worst_d)


def test_nearest_hand_cases():
    r = 1 / math.sqrt(3)
    n = [r, r, r]
    # a box that is one point q: its distance from the line through 0 along n
    tau, d = sl.nearest_on_box([0.0, 0.0, 0.0], n, [1.0, -1.0, 0.0], [1.0, -1.0, 0.0])
    assert tau == (1.0, -1.0, 0.0) and d == pytest.approx(math.sqrt(2), rel=1e-15)
    # a cube [2, 3]^3 minus... the line along (1, 1, 1) through (0, 0, -3) (tau_p . n != 0 allowed):
    # x(s) = (u, u, u - 3) with u = s / sqrt 3; box [0, 1] x [0, 1] x [5, 6]: nearest u solves
    # min over u of dist(u, [0, 1])^2 * 2 + dist(u - 3, [5, 6])^2 -> u in [1, 8]: 2 (u - 1)^2 + (u - 8)^2
    # least at u = 10 / 3, distance sqrt(2 (7/3)^2 + (14/3)^2) = 7 sqrt(6) / 3
    tau, d = sl.nearest_on_box([0.0, 0.0, -3.0], n, [0.0, 0.0, 5.0], [1.0, 1.0, 6.0])
    assert d == pytest.approx(7 * math.sqrt(6) / 3, rel=1e-14)
    np.testing.assert_allclose(tau, [1.0, 1.0, 5.0], rtol=0, atol=1e-15)
    # flat minimum: n = e_3, box [1, 2] x [3, 4] x [-1, 1], line x = y = 0: distance sqrt(10) for
    # every s in [-1, 1]; least |tau|: s = 0; least tau^T W tau: tau_3 = -(W31 + 3 W32) / W33
    tau, d = sl.nearest_on_box([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [1.0, 3.0, -1.0], [2.0, 4.0, 1.0])
    assert tau == (1.0, 3.0, 0.0) and d == pytest.approx(math.sqrt(10), rel=1e-15)
    W = ((2.0, 0.5, 0.3), (0.5, 1.0, 0.1), (0.3, 0.1, 2.0))
    tau, d = sl.nearest_on_box([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [1.0, 3.0, -1.0], [2.0, 4.0, 1.0], W)
    assert tau[:2] == (1.0, 3.0) and tau[2] == pytest.approx(-(0.3 + 0.3) / 2.0, rel=1e-15)
    W = ((2.0, 0.5, 1.0), (0.5, 1.0, 0.5), (1.0, 0.5, 1.0))  # -(1 + 1.5) / 1, clamped at tau_3 = -1
    assert (
        sl.nearest_on_box([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [1.0, 3.0, -1.0], [2.0, 4.0, 1.0], W)[0][2]
        == -1.0
    )
    # one-sided (infinite) bounds: x = u (1, 1, 1), tau_1 >= 2, tau_2 <= -2: d^2 = (2 - u)^2 + (u + 2)^2
    inf = math.inf
    tau, d = sl.nearest_on_box([0.0, 0.0, 0.0], n, [2.0, -inf, -inf], [inf, -2.0, inf])
    assert tau == (2.0, -2.0, 0.0) and d == pytest.approx(2 * math.sqrt(2), rel=1e-15)
    assert sl.interval([0.0, 0.0, 0.0], [0.0, 0.6, 0.8], [-inf, -1.0, -1.0], [-1.0, 1.0, 1.0]) == sl.EMPTY
    with pytest.raises(ValueError):
        sl.nearest_on_box([0.0, 0.0, 0.0], n, [1.0, 0.0, 0.0], [0.0, 1.0, 1.0])


def zoom_argmin(f, lo, hi, levels=3, count=20_001):
    """argmin of a vectorized f on [lo, hi] by nested dense scans (each +-2 steps around the last
    winner; valid for f convex on an interval, +inf outside it)."""
    for _ in range(levels):
        grid = np.linspace(lo, hi, count)
        k = int(np.argmin(f(grid)))
        h = (hi - lo) / (count - 1)
        lo, hi = grid[k] - 2 * h, grid[k] + 2 * h
    return grid[k]


@pytest.mark.filterwarnings("ignore:Solution may be inaccurate")
def test_nearest_flat_minimum(clarabel):
    """n_k == 0 exactly with tau_p,k outside its bounds: d is flat on the segment where the other
    two motors fit, and the tie-break takes the least tau^T W tau there.

    Truth: (1) the distance, Clarabel's first solve, to 1e-9; (2) the tie-break by nested dense
    scans of s (flat set = where the float d(s) equals its minimum: it overshoots the flat ends by
    ~1e-8, where d^2 rises by less than an ulp; hence 1e-7); (3) Clarabel's second solve with the
    distance fixed (|tau - x| <= d (1 + 1e-13)): it has no Slater point (the optimal set is a
    segment), Clarabel stops "inaccurate" and its accuracy is ~sqrt of that slack: 2e-6 N m."""
    rng = np.random.default_rng(7)
    worst = {"distance": 0.0, "scan": 0.0, "clarabel": 0.0}
    for k in range(12):
        k3 = k % 3
        # G_a with rows i, j parallel (n_k = 0 exactly): n = unit vector with n_k = 0, G_a any
        # basis of its orthogonal complement times a random invertible 2x2
        n = np.zeros(3)
        n[[i for i in range(3) if i != k3]] = rng.normal(size=2)
        n /= np.linalg.norm(n)
        Q = np.linalg.svd(n[None])[2][1:].T  # (3, 2), orthogonal to n
        Ga = Q @ rng.normal(size=(2, 2)) * 10
        b = rng.normal(0, 30, 2)
        tp = np.linalg.lstsq(Ga.T, b, rcond=None)[0]
        lo, hi = tp - rng.uniform(1, 3, 3), tp + rng.uniform(1, 3, 3)
        miss = rng.uniform(0.1, 1.0)
        if rng.random() < 0.5:
            lo[k3], hi[k3] = tp[k3] + miss, tp[k3] + miss + 1
        else:
            lo[k3], hi[k3] = tp[k3] - miss - 1, tp[k3] - miss
        W, w = random_weight(rng, "full")
        tau, dist = sl.nearest_on_box(*args(tp, n, lo, hi), w)
        tau = np.array(tau)
        assert np.all(tau >= lo) and np.all(tau <= hi)
        _, prob = clarabel.run("nearest", Ga, b, lo, hi)
        worst["distance"] = max(worst["distance"], abs(math.sqrt(max(prob.value, 0)) - dist))

        grid, d, _ = scan_nearest(tp, n, lo, hi)
        flat_d = d.min()

        def q(grid, tp=tp, n=n, lo=lo, hi=hi, W=W, flat_d=flat_d):
            x = tp[None] + grid[:, None] * n[None]
            y = np.clip(x, lo, hi)
            out = np.einsum("ij,jk,ik->i", y, W, y)
            out[np.linalg.norm(x - y, axis=1) > flat_d] = np.inf
            return out

        s = zoom_argmin(q, grid[0], grid[-1])
        worst["scan"] = max(worst["scan"], np.abs(np.clip(tp + s * n, lo, hi) - tau).max())
        second, _ = clarabel.run("nearest_tie", Ga, b, lo, hi, W=W, d=dist * (1 + 1e-13))
        worst["clarabel"] = max(worst["clarabel"], np.abs(tau - second).max())
    print("\nflat nearest_on_box:", {k: f"{v:.2e}" for k, v in worst.items()})
    assert worst["distance"] < TOL and worst["scan"] < 1e-7 and worst["clarabel"] < 2e-6, worst


def test_failed_motor_near_singularity(clarabel):
    """Defect (2): a failed motor j near the singularity of the two others (|n_j| < 1e-2).

    With a huge limit (383.9 N m) the two-motor torque (their own 2x2 system) fits: the fallback
    returns it exactly, distance 0. With the default-size limit (22.1 N m) it does not fit: the
    nearest torque of the box (unique: d > 0 and every n_i != 0), checked by the exact first-order
    condition (rational arithmetic) and against Clarabel. Clarabel's own error grows as |n_j| -> 0
    (2-4e-9 N m at |n_j| = 1e-5, where the exact slope of d^2 at its point is ~1e-9 and at ours
    ~4e-16): 1e-9 is required for |n_j| >= 1e-4, 1e-8 below."""
    rng = np.random.default_rng(8)
    exact = infeasible = 0
    worst = 0.0
    while exact < 30 or infeasible < 15:
        ta = rng.uniform(-np.pi, np.pi, 3)
        tb = ta + rng.choice([-1.0, 1.0], 3) * rng.uniform(0.3, np.pi - 0.3, 3)
        j = int(rng.integers(3))
        i, k = [m for m in range(3) if m != j]
        tb[k] = tb[i] + rng.uniform(-0.02, 0.02)  # distal links i, k nearly parallel: n_j ~ 0
        if abs(math.sin(tb[k] - ta[k])) < 0.1:
            continue
        Ga = ga_from_angles(ta, tb)
        b = rng.normal(0, 10, 2)
        tp, n = line_of(Ga, b)
        two = two_motor(Ga, b, j)
        if not abs(n[j]) < 1e-2:
            continue
        limit = 383.9 if np.abs(two).max() < 383.9 else 22.1
        lo, hi = np.full(3, -limit), np.full(3, limit)
        lo[j] = hi[j] = 0.0
        tau, dist = sl.nearest_on_box(*args(tp, n, lo, hi))
        assert tau[j] == 0.0
        if limit == 383.9 and exact < 30:
            assert dist == 0.0
            assert np.abs(np.array(tau) - two).max() < 1e-12 * 383.9
            exact += 1
        elif limit == 22.1 and np.abs(two).max() > 23.0 and infeasible < 15:
            truth, prob = clarabel.run("nearest", Ga, b, lo, hi)
            err = max(np.abs(np.array(tau) - truth).max(), abs(dist - math.sqrt(prob.value)))
            assert err < (TOL if abs(n[j]) >= 1e-4 else 10 * TOL), (err, n[j])
            worst = max(worst, err)
            assert abs(dist - line_distance(tau, tp, n)) < 1e-12 * limit
            assert abs(exact_slope(tp, n, lo, hi, n @ (np.array(tau) - tp))) < 1e-14 * limit
            infeasible += 1
    print(f"\nfailed motor near singularity, infeasible: worst {worst:.2e} N m (vs Clarabel)")


def test_nearest_zero_and_tiny_null_components():
    """n_3 == 0: flat minimum, tie-broken; n_3 = 1e-300: the exact minimizer is unique and goes to
    the end of the others' segment (motor 3's violation decreases, imperceptibly, along s)."""
    tp, lo, hi = [0.8, -0.6, 2.0], [-1.0, -1.0, -3.0], [1.0, 1.0, 1.5]
    tau, d = sl.nearest_on_box(tp, [0.6, 0.8, 0.0], lo, hi)
    assert d == pytest.approx(0.5, rel=1e-15)
    np.testing.assert_allclose(tau, [0.8, -0.6, 1.5], atol=1e-15)  # s = 0: least |tau|
    tau, d = sl.nearest_on_box(tp, [0.6, 0.8, 1e-300], lo, hi)
    s_lo, _ = sl.interval(tp, [0.6, 0.8, 0.0], [*lo[:2], -9.0], [*hi[:2], 9.0])
    assert d == pytest.approx(0.5, rel=1e-15)
    np.testing.assert_allclose(tau, [0.8 + 0.6 * s_lo, -0.6 + 0.8 * s_lo, 1.5], atol=1e-15)


@SETTINGS
@given(
    st.integers(0, 2**32 - 1),
    st.sampled_from(["off", "pinned", "rate", "limits", "tight"]),
    st.sampled_from(["identity", "diag", "full"]),
)
def test_nearest_property(seed, kind, wkind):
    """tau in the box exactly; its distance from the line is the one reported; no point of a
    coarse scan or a random s is nearer; on a feasible box it is the QP's torque."""
    rng = np.random.default_rng(seed)
    Ga, b, tp, n = random_line(rng, 0.0)
    lo, hi = make_box(rng, kind, Ga, b, tp, n)
    _, w = random_weight(rng, wkind)
    if np.any(lo > hi):  # an empty rate box
        with pytest.raises(ValueError):
            sl.nearest_on_box(*args(tp, n, lo, hi), w)
        return
    tau, dist = sl.nearest_on_box(*args(tp, n, lo, hi), w)
    tau = np.array(tau)
    assert np.all(tau >= lo) and np.all(tau <= hi)
    scale = 1e-12 * (1 + np.abs(tp).max() + np.abs(np.r_[lo, hi]).max())
    assert abs(dist - line_distance(tau, tp, n)) <= scale
    _, d, _ = scan_nearest(tp, n, lo, hi, 2001)
    assert dist <= d.min() + scale
    s_lo, s_hi = sl.interval(*args(tp, n, lo, hi))
    if s_lo <= s_hi:
        assert dist == 0.0
        s = sl.weighted_min_norm(tp.tolist(), n.tolist(), w, s_lo, s_hi)
        np.testing.assert_array_equal(tau, np.clip(tp + s * n, lo, hi))
    else:
        assert dist > 0.0


# ------------------------------------------------------------------ inputs
def test_numpy_inputs_give_the_same_results():
    rng = np.random.default_rng(9)
    Ga, b, tp, n = random_line(rng)
    lo, hi = make_box(rng, "tight", Ga, b, tp, n)
    s = sl.interval(tp, n, lo, hi)
    assert s == sl.interval(*args(tp, n, lo, hi))
    assert sl.minmax(tp, n, *s) == sl.minmax(tp.tolist(), n.tolist(), *s)
    t1 = sl.nearest_on_box(tp, n, lo, hi, np.eye(3))
    t2 = sl.nearest_on_box(*args(tp, n, lo, hi), None)
    np.testing.assert_allclose(t1[0], t2[0], rtol=0, atol=1e-15)
