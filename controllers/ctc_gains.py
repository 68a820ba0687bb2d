"""Gains of the computed-torque controllers in SI, from a bandwidth and a damping ratio.

A computed-torque law makes the error obey e'' + Kd e' + Kp e = 0 (Siciliano, Sciavicco, Villani,
Oriolo, "Robotics: Modelling, Planning and Control", Springer 2009, sections 8.5.2 and 8.6.3);
with Kp = wn^2 [1/s^2] and Kd = 2 zeta wn [1/s] that is the second-order system of natural
frequency wn [rad/s] and damping ratio zeta. The gains are accelerations per unit error, the same
for every coordinate (rad in joint space, m in task space): the model turns them into torques.

Sampled at T with a zero-order hold, the loop x_{k+1} = x_k + T v_k + T^2/2 u_k,
v_{k+1} = v_k + T u_k, u_k = -Kp x_k - Kd v_k (exact velocities) has the characteristic polynomial
z^2 - (2 - Kp T^2 / 2 - Kd T) z + (1 - Kd T + Kp T^2 / 2); by Jury's test it is stable iff
Kd T < 2 and Kd > Kp T / 2, i.e. zeta wn T < 1 and wn T < 4 zeta: :meth:`CTCGains.check_period`.

Defaults (:data:`CTC_GAINS`), for the 2 ms loop and 17-bit encoders (worked out in
docs/controllers-beyond-the-paper.md):

- wn = 100 rad/s (15.9 Hz), zeta = 1 (no overshoot). Nyquist is pi / T = 1571 rad/s, the Jury
  bound 1 / (zeta T) = 500 rad/s; the ZOH's delay of T / 2 costs wc T / 2 = 12 degrees of phase
  at the crossover wc = 2.06 wn of the critically damped loop (76 degrees in continuous time).
  The paper's PD gains are, in the same terms, wn = 70-100 rad/s with zeta = 0.43-0.63.
- The velocity observer (:class:`controllers.VelocityObserver`) at wo = 300 rad/s = 3 wn. One
  encoder count is r = 2 pi / 2^17 = 4.8e-5 rad; forward kinematics turns the quantization into
  about 3-4e-6 m rms at the end-effector, the observer into 267 x 3.4e-6 = 9e-4 m/s of velocity
  noise (a raw difference: sqrt(2) / T x 3.4e-6 = 2.4e-3 m/s), the closed loop into about
  7.4e4 x 3.4e-6 = 0.25 m/s^2 rms of commanded acceleration. Holding a point, the torques'
  standard deviation is then at most 0.10 N m, as with the paper's PD gains on the same plant;
  at wn = 150 rad/s (wo = 450 rad/s) it is 2.4 times more, at 200 rad/s 4.3 times.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from gpm import InputError, ParameterError
from gpm.validation import positive


@dataclass(frozen=True)
class CTCGains:
    """Bandwidth, damping and observer bandwidth of a computed-torque controller (SI).

    Attributes:
        bandwidth: Natural frequency wn of the error dynamics [rad/s], > 0.
        damping: Damping ratio zeta [-], > 0 (1: critically damped).
        observer: Bandwidth wo of the velocity observer's double pole [rad/s], > 0.
    """

    bandwidth: float = 100.0
    damping: float = 1.0
    observer: float = 300.0

    def __post_init__(self) -> None:
        for name, unit in (("bandwidth", "rad/s"), ("damping", ""), ("observer", "rad/s")):
            value = positive(f"CTC gain {name}", getattr(self, name), unit, error=ParameterError)
            object.__setattr__(self, name, value)

    @property
    def kp(self) -> float:
        """Kp = wn^2 [1/s^2]."""
        return self.bandwidth**2

    @property
    def kd(self) -> float:
        """Kd = 2 zeta wn [1/s]."""
        return 2.0 * self.damping * self.bandwidth

    def check_period(self, period: float) -> CTCGains:
        """These gains if the sampled loop at ``period`` [s] is stable (module docstring: Jury's
        test, zeta wn T < 1 and wn T < 4 zeta), else :class:`gpm.InputError` naming the bound."""
        T = positive("period", period, "s")
        limit = min(1.0 / (self.damping * T), 4.0 * self.damping / T)
        if not self.bandwidth < limit:
            raise InputError(
                f"CTC bandwidth={self.bandwidth:g} rad/s with damping={self.damping:g} is unstable "
                f"when sampled at {T:g} s: it must be below {limit:.4g} rad/s "
                f"(Jury: zeta wn T < 1, wn T < 4 zeta)",
                name="bandwidth",
                value=self.bandwidth,
                expected=f"< {limit:.4g} rad/s",
            )
        return self

    @classmethod
    def from_hz(cls, frequency: float, damping: float = 1.0, observer: float = 300.0) -> CTCGains:
        """Gains of natural frequency ``frequency`` [Hz] (wn = 2 pi f)."""
        f = positive("CTC frequency", frequency, "Hz", error=ParameterError)
        return cls(2.0 * math.pi * f, damping, observer)


CTC_GAINS = CTCGains()
"""wn = 100 rad/s, zeta = 1, observer 300 rad/s (module docstring)."""
