"""The chains' accelerations (gpm.kinematics: centripetal, tip_accelerations, joint_accelerations)
against independent truth: the closed form of tests/closed_form.py (dA dtheta of eq 18 twice
differentiated, A of eq 20, G) and central differences of the chain tips (eq 4).

Scales: joint rates up to 10 rad/s and end-effector accelerations up to 10 m/s^2 give tip
accelerations up to l (10^2 + 10^2) ~ 50 m/s^2; the closed forms agree to round-off (1e-12
relative, so atol 1e-9 m/s^2), a central difference of step h = 1e-4 s to O(h^2 |dddO|) ~ 1e-4 m/s^2.
"""

from __future__ import annotations

import closed_form as cf
import numpy as np
from conftest import PROPERTY, ee_accelerations, ee_velocities, joint_velocities, reachable_points
from hypothesis import given

import gpm
from gpm import kinematics as kin

P = gpm.GPM2002


@PROPERTY
@given(p=reachable_points(), dtheta=joint_velocities())
def test_centripetal_terms_are_the_closed_form_drift_of_the_loop_closure(p, dtheta):
    """dA dtheta = (c_1 - c_2, c_1 - c_3) for any dtheta (eq 18 twice differentiated)."""
    theta = cf.ik(P, p)
    c = kin.centripetal(P, theta[None], dtheta[None])[0]
    np.testing.assert_allclose(
        np.concatenate([c[0] - c[1], c[0] - c[2]]), cf.dA_dtheta_times(P, theta, dtheta), rtol=0, atol=1e-9
    )


@PROPERTY
@given(p=reachable_points(), dp=ee_velocities(), ddp=ee_accelerations())
def test_joint_accelerations_close_the_loop_and_move_the_end_effector_by_ddp(p, dp, ddp):
    """A ddtheta + dA dtheta = 0 (closed form), and every chain's tip accelerates by ddp."""
    theta = cf.ik(P, p)
    dtheta = cf.velocity_map(P, theta) @ dp
    dd = kin.joint_accelerations(P, theta[None], dtheta[None], ddp[None])[0]
    np.testing.assert_allclose(
        cf.A(P, theta) @ dd + cf.dA_dtheta_times(P, theta, dtheta), 0.0, rtol=0, atol=1e-9
    )
    tips = kin.tip_accelerations(P, theta[None], dtheta[None], dd[None])[0]
    np.testing.assert_allclose(tips, np.tile(ddp, (3, 1)), rtol=0, atol=1e-9)


def test_tip_accelerations_are_second_differences_of_the_tips():
    """ddO_i of a joint motion theta(t) = theta0 + w t + a t^2 / 2 (not closed: each chain alone)
    equals the central second difference of cf.tips (eq 4), to O(h^2)."""
    rng = np.random.default_rng(3)
    theta0 = cf.ik(P, [0.2165, 0.25])
    w, a = rng.uniform(-5, 5, 6), rng.uniform(-50, 50, 6)
    h = 1e-4  # [s]

    def tips(t: float) -> np.ndarray:
        return cf.tips(P, theta0 + w * t + 0.5 * a * t * t)

    fd = (tips(h) - 2.0 * tips(0.0) + tips(-h)) / h**2
    ddo = kin.tip_accelerations(P, theta0[None], w[None], a[None])[0]
    np.testing.assert_allclose(ddo, fd, rtol=0, atol=1e-4)
