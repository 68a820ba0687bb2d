"""The board-unit boundary (gpm/units.py, gpm/friction.py) and the PD gains' conversions, by hand.

Table 2: k = 1481.6 counts per N m; the control period is 2 ms, so 1 rad per sample = 500 rad/s.
The paper's gains (section 5): Kp = 800000 counts/rad -> 800000 / 1481.6 = 539.957 N m/rad;
Kd = 5000000 counts/(rad/2ms) -> 5000000 * 0.002 / 1481.6 = 6.74946 N m s/rad.
"""

from __future__ import annotations

import numpy as np
import pytest

import gpm
from controllers import PAPER_GAINS, PDGains
from gpm import TABLE2, Board


def test_torque_and_command_are_inverse_and_scaled_by_k():
    b = Board()
    np.testing.assert_allclose(b.to_torque([1481.6, -740.8, 32767]), [1.0, -0.5, 22.11595572], rtol=1e-9)
    np.testing.assert_allclose(b.to_command([1.0, -0.5]), [1481.6, -740.8], rtol=1e-15)
    x = np.array([0.3, -2.0, 7.5])
    np.testing.assert_allclose(b.to_torque(b.to_command(x)), x, rtol=1e-15)


def test_the_float_kernels_of_eq24_are_the_boards_conversion():
    """The loop's and the controllers' float path (torque_of, command_of) is Board's conversion."""
    from gpm.units import command_of, torque_of

    assert torque_of(1481.6, 1481.6) == 1.0 and command_of(-0.5, 1481.6) == -740.8
    b, u = Board(k=1000.0), [250.0, -32767.0, 1.5]
    assert [torque_of(x, b.k) for x in u] == b.to_torque(u).tolist() == [0.25, -32.767, 0.0015]
    assert (
        [command_of(x, b.k) for x in (0.25, -2.0)] == b.to_command([0.25, -2.0]).tolist() == [250.0, -2000.0]
    )


def test_velocity_per_sample_is_rad_per_period():
    b = Board()
    np.testing.assert_allclose(b.velocity_to_board([500.0, -1.0]), [1.0, -0.002], rtol=1e-15)
    np.testing.assert_allclose(b.velocity_from_board([1.0, -0.002]), [500.0, -1.0], rtol=1e-15)
    assert Board(period=0.001).velocity_from_board(1.0) == pytest.approx(1000.0, rel=1e-15)


def test_paper_gains_in_si_and_back():
    kp, kd = PAPER_GAINS.to_si(Board())
    assert kp == pytest.approx(539.9568034557235, rel=1e-12)
    assert kd == pytest.approx(6.749460043196544, rel=1e-12)
    back = PDGains.from_si(kp, kd, Board())
    assert (back.kp, back.kd) == (pytest.approx(800000.0, rel=1e-12), pytest.approx(5000000.0, rel=1e-12))


def test_table2_rows_are_those_of_the_paper():
    f = TABLE2
    np.testing.assert_allclose(f.fv, [1425.5, 2363.1, 1947.0], rtol=0)
    np.testing.assert_allclose(np.add(f.d, f.fs), [625.4, 392.6, 417.8], rtol=1e-12)
    np.testing.assert_allclose(np.subtract(f.d, f.fs), [-923.6, -567.8, -651.6], rtol=1e-12)


@pytest.mark.parametrize("kw", [{"k": 0.0}, {"k": float("nan")}, {"period": -0.002}])
def test_bad_board_is_refused_with_the_value(kw):
    ((name, value),) = kw.items()
    with pytest.raises(gpm.ParameterError, match=rf"board {name}={value!r}.* must be finite and > 0"):
        Board(**kw)
