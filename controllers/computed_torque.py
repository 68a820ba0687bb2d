"""Joint-space computed torque for the closed chain (W. Shang, S. Cong, "Nonlinear computed torque
control for a high-speed planar parallel manipulator", Mechatronics 19(6), 2009; Siciliano et al.
2009, section 8.5.2, inverse dynamics control).

The commanded acceleration of all six joints is the reference's plus a PD on the joint error,

    a = ddtheta_d + Kd (dtheta_d - dtheta) + Kp (theta_d - theta)          [rad/s^2],

which is in general not an acceleration of the closed mechanism. It is made one by the projection
of eqs 20-22: with x0 = the joint acceleration of the closed chain at rest end-effector
acceleration (:func:`gpm.kinematics.joint_accelerations` with ddp = 0, so A x0 + dA dtheta = 0),

    ddtheta_r = x0 + P^T (a - x0),   P = I - A^T (A M^-1 A^T)^-1 A M^-1       (eq 22)

Since A P^T = 0, A ddtheta_r + dA dtheta = 0; and a - ddtheta_r = M^-1 A^T (A M^-1 A^T)^-1
A (a - x0) is M-orthogonal to the closure's motions: ddtheta_r is the closed-chain acceleration
nearest to a in the kinetic-energy metric, the one that the generalized force M a + C dtheta
would produce (Gauss's principle of least constraint). The torque M ddtheta_r + C dtheta + f is
then shared by the strategy (:mod:`controllers.model_based`). With a perfect model each joint
error obeys e'' + Kd e' + Kp e = 0 to first order in e (the projection removes only what is
inconsistent with the closure, of second order in e).
"""

from __future__ import annotations

import numpy as np

from controllers.model_based import ModelBasedController
from gpm import kinematics as kin

_ZERO = np.zeros((1, 2))


class ComputedTorque(ModelBasedController):
    """Joint-space computed torque (module docstring); arguments of
    :class:`controllers.model_based.ModelBasedController`."""

    def acceleration(
        self, k: int, theta: np.ndarray, dtheta: np.ndarray, p: np.ndarray, dp: np.ndarray, G: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """ddtheta_r (6,) [rad/s^2] (module docstring) and the end-effector acceleration ddp_r
        (2,) [m/s^2] it gives (:func:`gpm.kinematics.tip_accelerations`)."""
        ref, params = self.reference, self.robot.params
        e = kin.wrap(ref.theta[k] - theta)
        a = ref.ddtheta[k] + self._kd * (ref.dtheta[k] - dtheta) + self._kp * e
        th, dth = theta[None], dtheta[None]
        x0 = kin.joint_accelerations(params, th, dth, _ZERO, G[None])[0]
        ddtheta_r = x0 + self.robot.projector(theta).T @ (a - x0)  # eq 22
        ddp_r = kin.tip_accelerations(params, th, dth, ddtheta_r[None])[0, 0]
        return ddtheta_r, ddp_r
