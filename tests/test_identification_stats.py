"""Identification statistics: least-squares deviations, degrees of freedom, Newey-West covariance.

Truth: the ordinary least-squares formulas written out here with numpy (sigma = |y - W x| /
sqrt(m - n), cov = sigma^2 (W^T W)^-1), the Newey-West sum written as a dense Bartlett weight matrix
(G^T K G, K_st = max(0, 1 - |s - t| / (L + 1))), the linear error propagation of fs and d, and a
Monte Carlo of correlated noise for the HAC deviations.
"""

from __future__ import annotations

import numpy as np
import pytest

import gpm
from identification.lstsq import solve
from identification.paper_method import identify_paper, paper_regressor
from identification.samples import Samples

NAMES = ("a", "b", "c", "d", "e")
SCALES = 10.0 ** np.linspace(-3, 3, 5)


@pytest.fixture(scope="module")
def robot() -> gpm.Robot:
    return gpm.Robot()


def _problem(m: int = 400, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """W with columns scaled 1e-3..1e3, known x, y = W x + N(0, 0.1^2)."""
    rng = np.random.default_rng(seed)
    W = rng.normal(size=(m, 5)) * SCALES
    x = rng.normal(size=5) / SCALES
    return W, x, W @ x + rng.normal(0.0, 0.1, m)


def test_white_std_is_sigma_times_sqrt_of_the_inverse_normal_matrix():
    W, x, y = _problem()
    fit = solve(W, y, NAMES)
    m, n = W.shape
    x_hat = np.linalg.lstsq(W, y, rcond=None)[0]
    sigma = np.linalg.norm(y - W @ x_hat) / np.sqrt(m - n)
    std = sigma * np.sqrt(np.diag(np.linalg.inv(W.T @ W)))
    np.testing.assert_allclose(fit.x, x_hat, rtol=1e-10)
    np.testing.assert_allclose(fit.sigma, sigma, rtol=1e-10)
    np.testing.assert_allclose(fit.std, std, rtol=1e-10)
    np.testing.assert_allclose(fit.white_std, std, rtol=1e-10)
    np.testing.assert_allclose(fit.cov, sigma**2 * np.linalg.inv(W.T @ W), rtol=1e-8, atol=0)
    assert fit.lags is None
    assert np.all(np.abs(fit.x - x) < 5 * fit.std)  # the noise is what sigma says


@pytest.mark.parametrize("j", range(5))
def test_scaling_a_column_by_c_scales_its_std_by_1_over_c(j):
    W, _, y = _problem(seed=1)
    c = 37.0
    Wc = W.copy()
    Wc[:, j] *= c
    a, b = solve(W, y, NAMES), solve(Wc, y, NAMES)
    expected = a.std.copy()
    expected[j] /= c
    np.testing.assert_allclose(b.std, expected, rtol=1e-10)
    np.testing.assert_allclose(b.sigma, a.sigma, rtol=1e-10)


def test_sigma_counts_the_independent_equations():
    W, _, y = _problem(seed=2)
    m, n = W.shape
    fit = solve(W, y, NAMES, equations=m / 3)
    r = y - W @ np.linalg.lstsq(W, y, rcond=None)[0]
    np.testing.assert_allclose(fit.sigma, np.linalg.norm(r) / np.sqrt(m / 3 - n), rtol=1e-10)
    with pytest.raises(gpm.IdentificationError, match="independent equations"):
        solve(W, y, NAMES, equations=n)


def _dense_newey_west(W, e, index, lags, equations):
    """(W^T W)^-1 G^T K G (W^T W)^-1 m/(m-n), scores G per sample, K the dense Bartlett weights."""
    S = int(index.max()) + 1
    G = np.zeros((S, W.shape[1]))
    for row in range(W.shape[0]):
        G[index[row]] += W[row] * e[row]
    s = np.arange(S)
    K = np.maximum(0.0, 1.0 - np.abs(s[:, None] - s[None, :]) / (lags + 1.0))
    A = np.linalg.inv(W.T @ W)
    n = W.shape[1]
    return A @ (G.T @ K @ G) @ A * equations / (equations - n)


@pytest.mark.parametrize("lags", [0, 1, 7])
def test_newey_west_covariance_equals_the_dense_bartlett_sum(lags):
    """Two rows per sample, some samples missing (gaps keep their time lags)."""
    W, _, y = _problem(m=300, seed=3)
    index = np.repeat(np.flatnonzero(np.arange(200) % 7 != 3)[:150], 2)
    fit = solve(W, y, NAMES, sample_index=index, lags=lags, equations=300)
    e = y - W @ fit.x
    expected = _dense_newey_west(W, e, index, lags, 300)
    np.testing.assert_allclose(fit.cov, expected, rtol=1e-8, atol=0)
    np.testing.assert_allclose(fit.std, np.sqrt(np.diag(expected)), rtol=1e-8)
    assert fit.lags == lags


def test_newey_west_matches_the_spread_of_estimates_under_correlated_noise():
    """Monte Carlo: noise averaged over 15 samples, slowly varying regressor. The white deviation
    is several times too small; the automatic-bandwidth HAC one is within 25 % of the truth."""
    m, trials = 1500, 200
    t = np.arange(m) * 0.002
    W = np.column_stack([np.ones(m), np.sin(2 * np.pi * 0.7 * t), np.cos(2 * np.pi * 1.3 * t)])
    rng = np.random.default_rng(4)
    kernel = np.ones(15) / np.sqrt(15)
    x_hat, white, hac = [], [], []
    for _ in range(trials):
        e = np.convolve(rng.normal(size=m + 14), kernel, mode="valid")
        fit = solve(W, W @ np.array([1.0, 2.0, 3.0]) + e, ("c", "s", "k"), sample_index=np.arange(m))
        x_hat.append(fit.x)
        white.append(fit.white_std)
        hac.append(fit.std)
    spread = np.std(np.array(x_hat), axis=0, ddof=1)
    np.testing.assert_allclose(np.mean(hac, axis=0), spread, rtol=0.25)
    assert np.all(np.mean(white, axis=0) < 0.5 * spread)


# ------------------------------------------------------------------ the paper's result
@pytest.fixture(scope="module")
def paper_samples(robot) -> Samples:
    """Analytic states of the circle and the circle run backwards; noisy commands of eq 24."""
    jt = gpm.preset("circle-0.2").joints(robot)
    th, dth, ddth = (
        np.concatenate([x, s * x[::-1]]) for x, s in ((jt.theta, 1), (jt.dtheta, -1), (jt.ddtheta, 1))
    )
    n = th.shape[0]
    D = np.array([robot.inverse_dynamics(*z) for z in zip(th, dth, ddth, strict=True)])
    G = np.array([robot.velocity_map(q) for q in th])
    # commands realizing k D + f with the least-norm share (eq 24), plus noise
    tau = np.array([g[:3] @ np.linalg.solve(g[:3].T @ g[:3], g.T @ d) for g, d in zip(G, D, strict=True)])
    u = gpm.units.K_TABLE2 * tau + gpm.TABLE2.command(dth[:, :3])
    u += np.random.default_rng(5).normal(0.0, 20.0, u.shape)
    return Samples(np.arange(n) * 0.002, th, dth, ddth, u)


@pytest.mark.parametrize("covariance", ["white", "hac"])
def test_fs_and_d_deviations_propagate_the_covariance(robot, paper_samples, covariance):
    """The motor rows, where d+fs and d-fs are visibly correlated (with the paper's P the cross
    term is smaller; the propagation is the same code)."""
    p = identify_paper(robot, paper_samples, rows="motor", covariance=covariance)
    for i in range(3):
        up, lo = 4 + 2 * i, 5 + 2 * i
        C = p.cov[np.ix_([up, lo], [up, lo])]
        assert abs(C[0, 1]) > 0.05 * np.sqrt(C[0, 0] * C[1, 1])  # the cross term matters
        J_fs, J_d = np.array([0.5, -0.5]), np.array([0.5, 0.5])
        np.testing.assert_allclose(p.fs_std[i], np.sqrt(J_fs @ C @ J_fs), rtol=1e-12)
        np.testing.assert_allclose(p.d_std[i], np.sqrt(J_d @ C @ J_d), rtol=1e-12)


def test_paper_rows_count_two_equations_per_sample(robot, paper_samples):
    """With P's six rows (rank 2) sigma^2 = RSS / (2 N - 10), N the samples used."""
    p = identify_paper(robot, paper_samples, rows="paper", covariance="white")
    used = paper_samples.moving(0.02)
    assert p.n_samples == len(used)
    W, t = paper_regressor(robot, used, rows="paper")
    rss = np.sum((t - W @ p.p) ** 2)
    np.testing.assert_allclose(p.sigma, np.sqrt(rss / (2 * len(used) - 10)), rtol=1e-9)
    motor = identify_paper(robot, paper_samples, rows="motor", covariance="white")
    np.testing.assert_allclose(p.white_std[0], motor.white_std[0], rtol=0.3)  # same information


def test_bad_covariance_kind_is_named(robot, paper_samples):
    with pytest.raises(gpm.InputError, match=r"covariance='robust' must be one of \('hac', 'white'\)"):
        identify_paper(robot, paper_samples, covariance="robust")
