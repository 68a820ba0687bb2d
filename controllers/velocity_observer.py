"""The end-effector velocity from quantized positions: an observer driven by the commanded acceleration.

Model over one control period T: the acceleration is the one commanded at t_k, a_k (the torque
is held over [t_k, t_k+1)), plus an unknown, slowly varying part d (model error, friction error,
saturation), so with x = (p, v, d):

    p_{k+1} = p_k + T v_k + T^2 / 2 (a_k + d_k),   v_{k+1} = v_k + T (a_k + d_k),   d_{k+1} = d_k

Each period predicts with that model, then corrects with the measured point y (forward kinematics
of the encoders): r = y - p^-, p = p^- + alpha r, v = v^- + (beta / T) r, d = d^- + (2 gamma / T^2) r.
This is the alpha-beta-gamma tracking filter (P. R. Kalata, "The tracking index", IEEE Trans.
Aerospace and Electronic Systems 20(2), 1984) with a known input, the steady state of a kinematic
Kalman filter. Its estimation error obeys

    z^3 + (alpha + beta + gamma - 3) z^2 + (3 - 2 alpha - beta + gamma) z - (1 - alpha) = 0;

a triple pole z0 = exp(-wo T) of bandwidth wo [rad/s] gives alpha = 1 - z0^3,
beta = 3/2 (1 - z0)^2 (1 + z0), gamma = (1 - z0)^3 / 2 (:func:`observer_gains`).

Why three states. With the commanded acceleration alone (alpha-beta, d = 0) a constant unmodelled
acceleration d leaves a velocity bias T d (alpha / beta - 1/2), about 2 d / wo: at wo = 300 rad/s
a lag of 6 ms, which the derivative gain Kd turns into a second disturbance of 4 zeta wn / wo
times d, as large as the first at the default gains. Estimating d removes the bias for a constant
d (the velocity error is then of the order of d' / wo^2).

Noise: white measurement noise of standard deviation sigma gives the velocity estimate a standard
deviation :meth:`VelocityObserver.noise_gain` x sigma, from the steady-state covariance of the
error, P = A P A^T + sigma^2 L L^T, A = (I - L H) F (a discrete Lyapunov equation).
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt
from scipy.linalg import solve_discrete_lyapunov

from gpm.validation import as_array, positive


def observer_gains(bandwidth: float, period: float) -> tuple[float, float, float]:
    """(alpha, beta, gamma) of the triple pole z0 = exp(-bandwidth period) (module docstring)."""
    z0 = math.exp(-bandwidth * period)
    w = 1.0 - z0
    return 1.0 - z0**3, 1.5 * w * w * (1.0 + z0), 0.5 * w**3


class VelocityObserver:
    """Observer of a point's position, velocity and unmodelled acceleration (module docstring),
    in any dimension n (the controllers use n = 2, the end-effector).

    Args:
        bandwidth: wo [rad/s] of the estimation error's triple pole, > 0.
        period: Nominal sampling period T [s], > 0; a step of another length recomputes the
            gains for it, a call at an unchanged (or earlier) time returns the estimate unchanged.

    Attributes:
        disturbance: Estimated unmodelled acceleration d (n,) [m/s^2] (empty before the first update).
    """

    def __init__(self, bandwidth: float, period: float) -> None:
        self.bandwidth = positive("observer bandwidth", bandwidth, "rad/s")
        self.period = positive("observer period", period, "s")
        self.gains = observer_gains(self.bandwidth, self.period)
        self.reset()

    def reset(self) -> None:
        """Forget the estimate: the next :meth:`update` starts from its measurement."""
        self._t: float | None = None
        self._p = np.zeros(0)
        self._v = np.zeros(0)
        self.disturbance = np.zeros(0)

    def noise_gain(self) -> float:
        """Standard deviation of the velocity estimate per unit white position noise [1/s]
        (module docstring)."""
        alpha, beta, gamma = self.gains
        # in the scaled state (p, T v, T^2 d) F and L have no T: a well-conditioned equation
        F = np.array([[1.0, 1.0, 0.5], [0.0, 1.0, 1.0], [0.0, 0.0, 1.0]])
        L = np.array([[alpha], [beta], [2.0 * gamma]])
        A = (np.eye(3) - L @ np.array([[1.0, 0.0, 0.0]])) @ F
        return float(math.sqrt(solve_discrete_lyapunov(A, L @ L.T)[1, 1])) / self.period

    def update(
        self, t: float, y: npt.ArrayLike, acceleration: npt.ArrayLike, initial_velocity: npt.ArrayLike
    ) -> tuple[np.ndarray, np.ndarray]:
        """Estimate at time t [s] from the measurement y (n,) [m].

        Args:
            t: Time of the measurement [s].
            y: Measured position (n,) [m].
            acceleration: Commanded acceleration (n,) [m/s^2] held since the previous update.
            initial_velocity: Velocity (n,) [m/s] assumed at the first update after a reset (the
                unmodelled acceleration starts at zero).

        Returns:
            (position, velocity) estimates (n,) [m, m/s] (fresh arrays).
        """
        y = as_array(y, np.shape(y), "observer measurement")
        if self._t is None:
            self._p = y.copy()
            self._v = as_array(initial_velocity, y.shape, "observer initial velocity").copy()
            self.disturbance = np.zeros_like(y)
            self._t = float(t)
            return self._p.copy(), self._v.copy()
        dt = float(t) - self._t
        if not dt > 0.0:
            return self._p.copy(), self._v.copy()
        same = abs(dt - self.period) <= 1e-9 * self.period
        alpha, beta, gamma = self.gains if same else observer_gains(self.bandwidth, dt)
        a = as_array(acceleration, y.shape, "observer acceleration") + self.disturbance
        p = self._p + dt * self._v + (0.5 * dt * dt) * a  # prediction over the held period
        v = self._v + dt * a
        r = y - p
        self._p = p + alpha * r
        self._v = v + (beta / dt) * r
        self.disturbance = self.disturbance + (2.0 * gamma / (dt * dt)) * r
        self._t = float(t)
        return self._p.copy(), self._v.copy()
