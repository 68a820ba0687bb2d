"""The elbows' friction identified by the full method (issue 13), against the plant's truth.

Truth: the plant's ``passive_coulomb`` and ``passive_viscous`` (SI). Exact data (the simulator's
true states, :func:`identification.from_simulation`) must give it to rounding; measured data
(17-bit encoders, 20 Hz zero-phase filter) within the accuracy stated; without elbow friction the
report must read near zero (or not identified), never a friction the plant does not have.
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

import numpy as np
import pytest
from test_identification import FeedForwardPD

import gpm
from gpm.units import K_TABLE2
from identification import from_simulation, identify, identify_full

COULOMB = (0.05, 0.04, 0.03)  # elbows [N m]: about 6-10 % of the motors' fs
VISCOUS = (0.02, 0.01, 0.015)  # elbows [N m s/rad]: about 1 % of the motors' fv
PASSIVE = gpm.PlantParams(passive_coulomb=COULOMB, passive_viscous=VISCOUS)


@pytest.fixture(scope="module")
def robot() -> gpm.Robot:
    return gpm.Robot()


def exact_samples(robot: gpm.Robot, plant: gpm.PlantParams, traj: gpm.Trajectory):
    run = gpm.simulate(robot, FeedForwardPD(traj, robot), traj.duration, p0=traj.p[0], plant=plant)
    return from_simulation(run, robot)


def test_exact_data_recover_the_elbows_friction(robot) -> None:
    """Circle 0.2 m/s, true states: the elbows' Coulomb and viscous friction to 1e-6 relative, and
    everything else as without it (k to 1e-9); leaving the columns out biases the motors'
    friction instead (their Coulomb rows by more than 5 %)."""
    s = exact_samples(robot, PASSIVE, gpm.preset("circle-0.2"))
    fit = identify_full(robot, s, passive_friction=True)
    p = fit.passive
    assert p.elbows == (0, 1, 2)
    np.testing.assert_allclose(p.fs_si, COULOMB, rtol=1e-6)
    np.testing.assert_allclose(p.fv_si, VISCOUS, rtol=1e-6)
    assert {p.status(i, w) for i in range(3) for w in ("fv", "fs")} == {"identified"}
    np.testing.assert_allclose(fit.k, K_TABLE2, rtol=1e-9)
    np.testing.assert_allclose(fit.d_plus_fs, [625.4, 392.6, 417.8], rtol=1e-9)
    without = identify_full(robot, s)
    assert np.max(np.abs(without.d_plus_fs / [625.4, 392.6, 417.8] - 1.0)) > 0.05
    assert "not estimated: not modelled" in without.table()


def test_exact_data_without_elbow_friction_read_near_zero(robot) -> None:
    s = exact_samples(robot, gpm.PlantParams(), gpm.preset("circle-0.2"))
    p = identify_full(robot, s, passive_friction=True).passive
    assert np.max(np.abs(p.fs_si)) < 1e-9 and np.max(np.abs(p.fv_si)) < 1e-9
    assert {p.status(i, w) for i in range(3) for w in ("fv", "fs")} == {"near zero"}


@pytest.fixture(scope="module")
def measured(robot) -> dict:
    """Simulated identification runs along the optimized excitation (10 s), measured data."""
    return {
        name: identify(robot, FeedForwardPD, excitation=True, plant=plant, passive_friction=True)
        for name, plant in (("passive", PASSIVE), ("none", gpm.PlantParams()))
    }


def test_measured_data_recover_the_elbows_coulomb_friction(measured) -> None:
    """Measured on the excitation: the elbows' Coulomb friction within 0.01 N m (measured
    0.0045, 0.0070, 0.0086 N m off 0.05, 0.04, 0.03 N m), each read as identified; their viscous
    friction (0.01-0.02 N m s/rad, 1 % of the motors') within 0.015 N m s/rad (measured up to
    0.011), below what these data tell from zero: reported near zero, never negative; the
    motors' friction and k stay within 1 % and 2 % (with the elbows left out, d + fs is off by
    up to 60 %: their friction is charged to the motors)."""
    rep = measured["passive"]
    p = rep.full.passive
    np.testing.assert_allclose(p.fs_si, COULOMB, rtol=0, atol=0.01)
    np.testing.assert_allclose(p.fv_si, VISCOUS, rtol=0, atol=0.015)
    assert [p.status(i, "fs") for i in range(3)] == ["identified"] * 3
    assert all(p.status(i, "fv") in ("identified", "near zero") for i in range(3))
    np.testing.assert_allclose(rep.full.k, K_TABLE2, rtol=0.01)
    np.testing.assert_allclose(rep.full.fv, [1425.5, 2363.1, 1947.0], rtol=0.02)
    d = json.loads(json.dumps(rep.as_dict()))
    assert d["truth"]["passive_fs_si"] == list(COULOMB)
    assert d["full_method"]["passive_friction"]["status"]["elbow 1"]["fs"] == "identified"
    assert "passive joints' friction" in rep.table()


def test_measured_data_without_elbow_friction_report_none(measured) -> None:
    """Frictionless elbows (the default plant), measured data: every elbow estimate reads near
    zero (measured |fs| <= 0.009 N m, |fv| <= 0.011 N m s/rad: at most 2.5 % of the motors'),
    none is reported as a friction the plant does not have."""
    p = measured["none"].full.passive
    assert p.elbows == (0, 1, 2)
    assert {p.status(i, w) for i in range(3) for w in ("fv", "fs")} <= {"near zero", "negative"}
    assert np.max(np.abs(p.fs_si)) < 0.02


def test_an_elbow_the_path_does_not_move_is_reported_not_identified(robot) -> None:
    """Back and forth on an arc about A1: d_1, hence tb_1 - ta_1, stays constant (eq 1), so
    elbow 1 (frictionless here: with Coulomb friction it would stick, held by an unknown torque)
    does not move and its friction has no effect on these data: reported as such (its rate
    exceeds the threshold in none of the samples), the other two elbows and all else identified."""
    t = np.linspace(0.0, 6.0, 301)
    phi = 0.35 * np.sin(2 * np.pi * t / 3.0) * np.minimum(1.0, t / 0.5) * np.minimum(1.0, (6.0 - t) / 0.5)
    path = np.c_[t, 0.2165 * np.cos(phi), 0.25 + 0.2165 * np.sin(phi)]
    with tempfile.TemporaryDirectory() as d:
        csv = Path(d) / "arc.csv"
        np.savetxt(csv, path, delimiter=",", header="t,x,y", comments="")
        traj = gpm.from_csv(csv)
    plant = gpm.PlantParams(passive_coulomb=(0.0, *COULOMB[1:]), passive_viscous=(0.0, *VISCOUS[1:]))
    s = exact_samples(robot, plant, traj)
    fit = identify_full(robot, s, passive_friction=True)
    p = fit.passive
    assert p.elbows == (1, 2)
    assert "elbow 1 barely moves relative to La1" in p.reasons[0]
    assert p.status(0, "fs") == "not estimated" and np.isnan(p.fs[0])
    np.testing.assert_allclose(p.fs_si[1:], COULOMB[1:], rtol=1e-6)
    np.testing.assert_allclose(fit.k, K_TABLE2, rtol=1e-9)
    assert "elbow 1: not estimated: elbow 1 barely moves" in fit.table()
