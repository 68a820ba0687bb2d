"""The plant's parameter record: motor, friction and encoder models against hand formulas."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import PROPERTY
from hypothesis import given
from hypothesis import strategies as st

import gpm
from gpm import TABLE2, Board, Friction, PlantParams

K = 1481.6  # Table 2 [counts/(N m)]
FV = np.array([1425.5, 2363.1, 1947.0])  # Table 2 rows, restated
D_PLUS_FS = np.array([625.4, 392.6, 417.8])
D_MINUS_FS = np.array([-923.6, -567.8, -651.6])


def test_defaults() -> None:
    plant = PlantParams()
    assert plant.period == 0.002 and plant.dt == 0.5e-3 and plant.substeps == 4
    assert plant.torque_limit == pytest.approx(32767 / 1481.6) == pytest.approx(22.116, abs=1e-3)
    assert plant.encoder_resolution == pytest.approx(2 * math.pi / 2**17)  # 4.8e-5 rad
    assert plant.friction == TABLE2 and plant.integrator == "euler"
    assert plant.friction_law == "exact" and plant.viscous_at == "midpoint"  # issue 13
    assert plant.passive_coulomb == plant.passive_viscous == (0.0, 0.0, 0.0)
    assert plant.baumgarte_gains == (4e6, 2e3)  # deadbeat 1/dt^2, 1/dt
    rk4 = PlantParams(integrator="rk4", friction_law="regularized")  # Table 2's fs: a smooth law
    assert rk4.baumgarte_gains == (400.0, 40.0)  # w = 20 rad/s, critical
    assert PlantParams(baumgarte=(1, 2)).baumgarte_gains == (1.0, 2.0)
    assert PlantParams(encoder_counts=None).encoder_resolution == 0.0


def test_motor_torque_saturates_at_the_dac_limit() -> None:
    plant = PlantParams()
    np.testing.assert_array_equal(
        plant.motor_torque([1e6, -1e6, 1481.6]), [32767 / K, -32767 / K, 1481.6 / K]
    )
    np.testing.assert_array_equal(PlantParams(command_limit=math.inf).motor_torque([1e6]), [1e6 / K])


def test_a_command_at_the_limit_counts_as_saturated() -> None:
    """at_limit: |u| >= limit, on floats and arrays alike (every saturated-sample count uses it)."""
    from gpm.devices import at_limit

    assert at_limit(32767.0, 32767.0) and at_limit(-4e4, 32767.0) and not at_limit(32766.9, 32767.0)
    np.testing.assert_array_equal(
        at_limit(np.array([32767.0, -32767.0, 0.0, math.inf]), 32767.0), [1, 1, 0, 1]
    )


@PROPERTY
@given(st.lists(st.floats(-5.0, 5.0), min_size=3, max_size=3))
def test_friction_is_eq23_outside_the_coulomb_band(v: list[float]) -> None:
    """|v| >= v_c: exactly f = (d + sign(v) fs + fv v) / k from Table 2's rows, in N m with v in rad/s."""
    dta = np.array(v)
    plant = PlantParams()
    fs, d = (D_PLUS_FS - D_MINUS_FS) / 2, (D_PLUS_FS + D_MINUS_FS) / 2
    outside = np.abs(dta) >= plant.coulomb_velocity
    expected = (d + np.sign(dta) * fs + FV * dta) / K
    np.testing.assert_allclose(plant.friction_torque(dta)[outside], expected[outside], rtol=1e-12, atol=1e-15)
    # the upper and lower Table 2 rows: d + fs at creep forward, d - fs backward
    f = plant.friction_torque([[0.01, 0.01, 0.01], [-0.01, -0.01, -0.01]]) * K
    np.testing.assert_allclose(f, [D_PLUS_FS + FV * 0.01, D_MINUS_FS - FV * 0.01], rtol=1e-12)


def test_friction_band_is_linear_and_continuous() -> None:
    """The regularized law (the plant before issue 13): a linear band of half-width v_c."""
    plant = PlantParams(coulomb_velocity=0.02, friction_law="regularized")
    fs, d = (D_PLUS_FS - D_MINUS_FS) / 2, (D_PLUS_FS + D_MINUS_FS) / 2
    np.testing.assert_allclose(plant.friction_torque([0.0, 0.0, 0.0]), d / K, rtol=1e-12)
    np.testing.assert_allclose(plant.friction_torque([0.01] * 3), (d + fs / 2 + FV * 0.01) / K, rtol=1e-12)
    slopes = plant.friction_slopes()
    np.testing.assert_allclose(slopes[:3], (fs / 0.02 + FV) / K, rtol=1e-12)
    np.testing.assert_array_equal(slopes[3:], 0.0)
    assert np.all(PlantParams(friction=Friction.none()).friction_torque([1.0, -2.0, 3.0]) == 0.0)


def test_quantize_is_a_mid_tread_quantizer() -> None:
    plant = PlantParams()
    r = 2 * math.pi / 2**17
    theta = np.random.default_rng(1).uniform(-math.pi, math.pi, 10_000)
    y = plant.quantize(theta)
    np.testing.assert_allclose(y / r, np.round(y / r), rtol=0, atol=1e-6)  # whole counts
    assert np.max(np.abs(y - theta)) <= r / 2 * (1 + 1e-9)
    assert np.max(np.abs(y - theta)) > 0.49 * r  # uniform error over [-r/2, r/2]
    np.testing.assert_array_equal(plant.quantize([0.4 * r, 0.6 * r, -0.6 * r]), [0.0, r, -r])
    np.testing.assert_array_equal(PlantParams(encoder_counts=None).quantize(theta), theta)
    coarse = PlantParams(encoder_counts=4)  # quarter turns
    np.testing.assert_allclose(coarse.quantize([0.7, 0.8, 2.5]), [0.0, math.pi / 2, math.pi])


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"board": 1481.6}, r"board must be a gpm.Board, got float"),
        ({"friction": (1, 2, 3)}, r"friction must be a gpm.Friction, got tuple"),
        (
            {"passive_viscous": (0.0, -1.0, 0.0)},
            r"passive_viscous=\(0\.0, -1\.0, 0\.0\) must be 3 finite values >= 0",
        ),
        ({"passive_viscous": (0.0, 0.0)}, r"passive_viscous=.* must be 3 finite"),
        ({"command_limit": 0.0}, r"command_limit=0\.0 counts must be > 0 \(inf: none\)"),
        ({"command_limit": math.nan}, r"command_limit=nan"),
        ({"command_limit": "big"}, r"command_limit must be a number \[counts\], got 'big'"),
        ({"encoder_counts": 0}, r"encoder_counts=0 must be a positive integer \[counts/rev\] or None"),
        ({"encoder_counts": 2.5}, r"encoder_counts=2\.5 must be a positive integer"),
        ({"encoder_noise": -1e-3}, r"encoder_noise=-0\.001 rad must be finite and >= 0"),
        ({"coulomb_velocity": 0.0}, r"coulomb_velocity=0\.0 rad/s must be finite and > 0"),
        ({"dt": -1e-3}, r"dt=-0\.001 s must be finite and > 0"),
        ({"dt": 0.3e-3}, r"dt=0\.0003 s must divide the control period 0\.002 s .*ratio 6\.6666"),
        ({"dt": 3e-3}, r"dt=0\.003 s must divide the control period"),
        ({"integrator": "rk2"}, r"integrator='rk2' must be one of \('euler', 'rk4'\)"),
        ({"baumgarte": (-1.0, 0.0)}, r"baumgarte=\(-1\.0, 0\.0\) must be \(Kp, Kd\), finite and >= 0"),
        ({"baumgarte": (1.0,)}, r"baumgarte=\(1\.0,\) must be \(Kp, Kd\)"),
        ({"baumgarte": "stiff"}, r"baumgarte='stiff' must be \(Kp, Kd\)"),
    ],
)
def test_bad_parameters(kwargs: dict, match: str) -> None:
    with pytest.raises(gpm.ParameterError, match=match):
        PlantParams(**kwargs)


def test_other_board_period() -> None:
    plant = PlantParams(board=Board(period=0.001), dt=0.25e-3)
    assert plant.substeps == 4 and plant.period == 0.001
    with pytest.raises(gpm.ParameterError, match=r"must divide the control period 0\.001 s"):
        PlantParams(board=Board(period=0.001), dt=0.4e-3)
