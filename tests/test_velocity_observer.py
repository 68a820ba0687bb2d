"""The velocity observer (controllers.VelocityObserver) against independent truth: the poles of its
error dynamics built here from the model it states, exact motions of constant acceleration, and the
statistics of white noise.

Scales: positions of 0.1 m moving at 0.5 m/s; after 40 periods at wo = 300 rad/s the initial error
has decayed by exp(-wo 40 T) = 4e-11 (times a polynomial factor of a triple pole), so 1e-9 m/s is
asserted on the velocity; the Monte Carlo standard deviation of 40000 correlated samples is known
to about 2 %, so 5 % is asserted.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from controllers import VelocityObserver
from gpm import InputError

T = 0.002


@pytest.mark.parametrize("wo", [100.0, 300.0, 1000.0])
def test_error_dynamics_have_the_triple_pole_exp_minus_wo_T(wo):
    """The estimation error e' = (I - L H) F e of the stated model (module docstring) has all three
    eigenvalues at z0 = exp(-wo T)."""
    alpha, beta, gamma = VelocityObserver(wo, T).gains
    F = np.array([[1.0, T, T * T / 2], [0.0, 1.0, T], [0.0, 0.0, 1.0]])
    L = np.array([[alpha], [beta / T], [2 * gamma / T**2]])
    A = (np.eye(3) - L @ np.array([[1.0, 0.0, 0.0]])) @ F
    # a triple eigenvalue is sensitive (cube root of round-off): compare the characteristic polynomial
    np.testing.assert_allclose(np.poly(A), np.poly([math.exp(-wo * T)] * 3), rtol=0, atol=1e-12)


def test_unmodelled_constant_acceleration_leaves_no_velocity_bias():
    """p(t) = p0 + v0 t + (a + d) t^2 / 2 with a known to the observer and d not: the velocity and
    the disturbance estimates converge to v0 + (a + d) t and d."""
    ob = VelocityObserver(300.0, T)
    p0, v0 = np.array([0.1, 0.2]), np.array([0.5, -0.3])
    a, d = np.array([2.0, -4.0]), np.array([0.7, 0.3])  # [m/s^2]
    for k in range(81):
        t = k * T
        _, v = ob.update(t, p0 + v0 * t + 0.5 * (a + d) * t * t, a, v0)
    np.testing.assert_allclose(v, v0 + (a + d) * 80 * T, rtol=0, atol=1e-9)
    np.testing.assert_allclose(ob.disturbance, d, rtol=0, atol=1e-6)


@pytest.mark.parametrize("wo", [150.0, 300.0, 600.0])
def test_noise_gain_is_the_standard_deviation_of_the_velocity_under_white_noise(wo):
    ob = VelocityObserver(wo, T)
    rng = np.random.default_rng(7)
    noise = rng.normal(0.0, 1.0, 40000)
    v = np.array([ob.update(k * T, noise[k : k + 1], [0.0], [0.0])[1][0] for k in range(noise.size)])
    np.testing.assert_allclose(np.std(v[1000:]), ob.noise_gain(), rtol=0.05)


def test_irregular_steps_and_repeated_times():
    """A call at an unchanged time returns the estimate unchanged; a step of 2 T is exact too
    (the gains are recomputed for it)."""
    ob = VelocityObserver(300.0, T)
    v0, a = np.array([0.3]), np.array([1.0])
    times = [0.0, T, 2 * T, 2 * T, 4 * T, 5 * T]
    out = [ob.update(t, v0 * t + 0.5 * a * t * t, a, v0) for t in times]
    np.testing.assert_array_equal(out[2][1], out[3][1])
    np.testing.assert_allclose(out[-1][1], v0 + a * 5 * T, rtol=0, atol=1e-12)
    with pytest.raises(InputError):
        VelocityObserver(-1.0, T)
    with pytest.raises(InputError, match="observer measurement"):
        ob.update(6 * T, [math.nan], a, v0)
