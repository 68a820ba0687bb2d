"""Task-space computed torque (W. Shang, S. Cong, Y. Ge, "Coordination motion control in the task
space for parallel manipulators with actuation redundancy", IEEE T-ASE 10(3), 2013; Siciliano et
al. 2009, section 8.6.3, operational space inverse dynamics control).

The end-effector p (2,) is the mechanism's minimal coordinate. Every motion of the closed chain is
dtheta = G dp, ddtheta = G ddp + x0 with x0 = :func:`gpm.kinematics.joint_accelerations` at
ddp = 0 (A G = 0, eq 20). Multiplying eq 15 by G^T eliminates the constraint force and gives the
dynamics in p:

    M_x ddp + h_x = G_a^T (tau_a - f_a),   M_x = G^T M G,   h_x = G^T (M x0 + C dtheta)

(:meth:`TaskSpaceComputedTorque.end_effector_dynamics`). The law commands

    ddp_r = ddp_d + Kd (dp_d - dp) + Kp (p_d - p)                        [m/s^2]

with e_p = p_d - p from forward kinematics, and the torques are any solution of
G_a^T tau_a = M_x ddp_r + h_x + G_a^T f_a: exactly equation FF of :mod:`controllers.feedforward`
at (theta, dtheta, ddtheta_r = G ddp_r + x0), since G^T (M ddtheta_r + C dtheta) =
M_x ddp_r + h_x. So the strategies share it as in joint space (:mod:`controllers.model_based`);
with a perfect model the error obeys e_p'' + Kd e_p' + Kp e_p = 0 exactly (in continuous time).
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from controllers.model_based import ModelBasedController
from gpm import kinematics as kin
from gpm.validation import as_array

_ZERO = np.zeros((1, 2))


class TaskSpaceComputedTorque(ModelBasedController):
    """Task-space computed torque (module docstring); arguments of
    :class:`controllers.model_based.ModelBasedController`."""

    def acceleration(
        self, k: int, theta: np.ndarray, dtheta: np.ndarray, p: np.ndarray, dp: np.ndarray, G: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """ddtheta_r = G ddp_r + x0 (6,) [rad/s^2] and ddp_r (2,) [m/s^2] (module docstring)."""
        ref = self.reference
        ddp_r = ref.ddp_d[k] + self._kd * (ref.dp_d[k] - dp) + self._kp * (ref.p_d[k] - p)
        ddtheta_r = kin.joint_accelerations(
            self.robot.params, theta[None], dtheta[None], ddp_r[None], G[None]
        )
        return ddtheta_r[0], ddp_r

    def end_effector_dynamics(
        self, theta: npt.ArrayLike, dtheta: npt.ArrayLike
    ) -> tuple[np.ndarray, np.ndarray]:
        """(M_x (2, 2) [kg], h_x (2,) [N]) of the nominal model at a closed pose theta (6,) [rad]
        moving at dtheta = G dp (6,) [rad/s] (module docstring): M_x = G^T M G, h_x = G^T D(theta,
        dtheta, x0), D = M ddtheta + C dtheta by RNEA (:meth:`gpm.Robot.inverse_dynamics`)."""
        robot = self.robot
        th = robot.check_closure(theta)
        dth = as_array(dtheta, (6,), "dtheta")
        G = robot.velocity_map(th)
        x0 = kin.joint_accelerations(robot.params, th[None], dth[None], _ZERO, G[None])[0]
        return G.T @ robot.mass_matrix(th) @ G, G.T @ robot.inverse_dynamics(th, dth, x0)
