"""Workspace maps (gpm.app.studies.maps) at grid points against independent computations: the
active-joint Jacobian of eqs 1-4 by finite differences of the closed-form IK
(tests/closed_form.py), and brute-force scans over force directions (also with a failed motor) and
along the solution line."""

from __future__ import annotations

import json

import closed_form as cf
import numpy as np
import pytest
import scipy.linalg

import gpm
from gpm.app.studies.maps import MAPS, workspace_maps

ROBOT = gpm.Robot()
P0 = gpm.GPM2002


@pytest.fixture(scope="module")
def maps():
    return workspace_maps(ROBOT, step=0.02, limit=5.0)


def grid_points(maps, count=6, seed=0):
    """A few valid grid points (iy, ix), spread over the workspace."""
    iy, ix = np.nonzero(maps.valid)
    pick = np.random.default_rng(seed).choice(len(iy), count, replace=False)
    return [(int(iy[k]), int(ix[k])) for k in pick]


def test_grid_and_validity(maps):
    assert maps.valid.shape == (len(maps.y), len(maps.x)) and 50 < maps.valid.sum() < maps.valid.size
    for iy, ix in zip(*np.nonzero(~maps.valid), strict=True):
        for name in MAPS:
            assert np.all(np.isnan(getattr(maps, name)[..., iy, ix]))
    # a valid point: within 2 l of every base and every |sin(tb_i - ta_i)| >= 0.1 (eqs 1-3)
    for iy, ix in grid_points(maps, 20):
        p = np.array([maps.x[ix], maps.y[iy]])
        th = cf.ik(P0, p)
        assert np.all(np.abs(np.sin(th[3:] - th[:3])) >= 0.1)
    assert maps.valid[np.argmin(np.abs(maps.y - 0.25)), np.argmin(np.abs(maps.x - 0.2165))]


def test_conditioning_equals_the_closed_form_jacobian(maps):
    """G_a from finite differences of the closed-form IK (dta = G_a dp): cond(G_a) and the pairs."""
    for iy, ix in grid_points(maps):
        p = np.array([maps.x[ix], maps.y[iy]])
        h = 1e-7
        Ga = np.column_stack(
            [(cf.ik(P0, p + h * e)[:3] - cf.ik(P0, p - h * e)[:3]) / (2 * h) for e in np.eye(2)]
        )
        np.testing.assert_allclose(maps.cond_active[iy, ix], np.linalg.cond(Ga), rtol=1e-5)
        for j in range(3):
            rest = [i for i in range(3) if i != j]
            np.testing.assert_allclose(maps.cond_pair[j, iy, ix], np.linalg.cond(Ga[rest]), rtol=1e-5)
        n = scipy.linalg.null_space(Ga.T)[:, 0]
        np.testing.assert_allclose(maps.null_share[:, iy, ix], np.abs(n), rtol=0, atol=1e-6)


def test_peak_torques_and_preload_against_brute_force(maps):
    """For every unit force direction (720), the least peak max_i |tau_i| on the solution line by a
    dense scan of s, and the minimum-norm torque; the worst direction of each. The preload: the
    largest margin m with sign(n_i) s n_i >= m, |s n_i| <= L, by a scan of s."""
    phi = np.linspace(0.0, 2 * np.pi, 720, endpoint=False)
    F = np.column_stack([np.cos(phi), np.sin(phi)])  # unit forces [N]
    for iy, ix in grid_points(maps, 4, seed=1):
        th = cf.ik(P0, np.array([maps.x[ix], maps.y[iy]]))
        Ga = cf.velocity_map(P0, th)[:3]
        n = scipy.linalg.null_space(Ga.T)[:, 0]
        tp = F @ np.linalg.pinv(Ga.T).T  # (720, 3) minimum-norm torques
        np.testing.assert_allclose(maps.minnorm_peak[iy, ix], np.linalg.norm(tp, axis=1).max(), rtol=1e-4)
        for j in range(3):  # motor j failed: the two others' unique torque, Ga[rest]^T tau = F
            rest = [i for i in range(3) if i != j]
            two = np.linalg.solve(Ga[rest].T, F.T).T
            np.testing.assert_allclose(
                maps.failed_peak[j, iy, ix], np.linalg.norm(two, axis=1).max(), rtol=1e-4
            )
        span = 4.0 * np.abs(tp).max()
        s = np.linspace(-span, span, 40001)
        peaks = np.abs(tp[:, None, :] + s[None, :, None] * n).max(axis=2).min(axis=1)
        # the scan resolves s to span / 20000 (peak error ~1e-5 relative) and the worst direction
        # to 0.25 deg (a relative error of about (pi / 720)^2 / 2 = 1e-5 near a smooth maximum)
        np.testing.assert_allclose(maps.minmax_peak[iy, ix], peaks.max(), rtol=1e-4)
        sl = np.linspace(0.0, 5.0 / np.abs(n).min(), 200001)
        tau = sl[:, None] * n[None]
        ok = np.all(np.abs(tau) <= 5.0, axis=1)
        margin = np.min(np.sign(n) * tau, axis=1)
        np.testing.assert_allclose(maps.preload[iy, ix], margin[ok].max(), rtol=1e-4)


def test_maps_save_and_json(tmp_path, maps):
    paths = maps.save(tmp_path)
    data = np.load(paths[0])
    np.testing.assert_array_equal(data["minmax_peak"], maps.minmax_peak)

    obj = json.loads(paths[1].read_text())  # strict JSON: NaN outside the workspace is null
    assert obj["units"]["preload"] == "N m" and obj["summary"]["cond_active"]["min"] >= 1.0
    assert len(obj["maps"]["cond_pair"]) == 3
