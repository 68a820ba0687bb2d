"""Joint states and motor commands ready for identification, and how to get them from a run log.

From a :class:`~identification.runlog.RunLog` (:func:`from_log`):

1. the passive angles from the measured active ones by the forward kinematics (intersection of
   the elbow circles, :meth:`gpm.Robot.forward_kinematics` on the whole batch);
2. the six angles low-pass filtered by a zero-phase Butterworth filter (``scipy.signal.butter`` and
   ``sosfiltfilt``: the squared magnitude response, no phase lag), then differentiated twice by
   central differences. The filter is linear and time-invariant, so the velocity is also the filtered
   derivative of the raw angles, as SPEC.md section 4 describes ("accelerations from a second
   differentiation of the low-pass filtered velocity");
3. the commands moved by half a sample (zero-order hold, see :func:`from_log`) and passed through
   the same filter, so that both sides of eq 24 see the same filtering;
4. the filter's start and end transients trimmed off;
5. optionally (``command_limit``), samples whose command reached the amplifier's limit dropped,
   with those the filter smears them into: there the logged command is not the torque applied.

Samples where an active joint barely moves are removed by :meth:`Samples.moving` at identification
time: there sign(dta_i) in eq 23 is undefined and the Coulomb term cannot be attributed.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
from scipy import signal

from gpm import IdentificationError, InputError, Robot
from gpm.devices import at_limit
from gpm.validation import in_range, number, positive
from identification.lstsq import IdentificationWarning
from identification.runlog import RunLog, as_series

DEFAULT_CUTOFF = 20.0
"""Default low-pass cut-off of :func:`from_log` [Hz]."""


@dataclass(frozen=True, eq=False)
class Samples:
    """Joint states and commands at N instants: the data of the identification equations (eq 24).

    Attributes:
        t: Times (N,) [s].
        theta: Joint angles (N, 6) [rad], paper order [ta1, ta2, ta3, tb1, tb2, tb3].
        dtheta: Joint velocities (N, 6) [rad/s].
        ddtheta: Joint accelerations (N, 6) [rad/s^2].
        command: Motor commands (N, 3) [counts] acting at those instants.
        measured: True for states estimated from a measured log (:func:`from_log`: filtered and
            differentiated), so that identification leaves out a wider band of slow samples
            (:data:`identification.stacking.MEASURED_VELOCITY_THRESHOLD`); False for exact states.

    Raises:
        InputError: wrong shapes, NaN or inf.
        IdentificationError: arrays of different lengths.
    """

    t: np.ndarray
    theta: np.ndarray
    dtheta: np.ndarray
    ddtheta: np.ndarray
    command: np.ndarray
    measured: bool = False

    def __post_init__(self) -> None:
        t = as_series(self.t, "t", None)
        fields = {"theta": 6, "dtheta": 6, "ddtheta": 6, "command": 3}
        arrays = {name: as_series(getattr(self, name), name, w) for name, w in fields.items()}
        lengths = {"t": t.shape[0], **{name: a.shape[0] for name, a in arrays.items()}}
        if len(set(lengths.values())) != 1:
            raise IdentificationError(
                f"all arrays must have the same number of samples, got {lengths}", parameters=tuple(lengths)
            )
        object.__setattr__(self, "t", t)
        for name, a in arrays.items():
            object.__setattr__(self, name, a)
        object.__setattr__(self, "measured", bool(self.measured))

    def __len__(self) -> int:
        return int(self.t.shape[0])

    def select(self, index: npt.ArrayLike) -> Samples:
        """The samples at ``index`` (boolean mask or integer indices)."""
        i = np.asarray(index)
        return Samples(
            self.t[i], self.theta[i], self.dtheta[i], self.ddtheta[i], self.command[i], self.measured
        )

    def moving_mask(self, threshold: float, elbows: tuple[int, ...] = ()) -> np.ndarray:
        """True (N,) where every active joint moves: |dta_i| > threshold [rad/s], i = 1, 2, 3,
        and so does each elbow of ``elbows`` (0-based) relative to its link, |dtb_i - dta_i|.

        Eq 23's sign(dta_i) is undefined at rest, and an estimated velocity near zero may have
        the wrong sign (likewise an elbow's, when its friction is identified).
        """
        threshold = positive("velocity_threshold", threshold, "rad/s", allow_zero=True)
        keep = np.all(np.abs(self.dtheta[:, :3]) > threshold, axis=1)
        for i in elbows:
            keep &= np.abs(self.dtheta[:, 3 + i] - self.dtheta[:, i]) > threshold
        return keep

    def moving(self, threshold: float) -> Samples:
        """The samples of :meth:`moving_mask`."""
        return self.select(self.moving_mask(threshold))


def from_simulation(result: Any, robot: Robot) -> Samples:
    """Exact samples of a :func:`gpm.simulate` run: true states, no quantization, no differentiation.

    The accelerations at each instant t_k are the constrained forward dynamics (eq 15) of the true
    state under the torque the joints received, ``tau - friction`` on the active joints and
    ``-passive_friction`` at the elbows (all recorded by the simulator);
    the commands are the applied (clipped) ones, ``result.applied_command``. Use
    them to test the identification equations exactly; a real log only has what
    :meth:`RunLog.from_simulation` keeps.
    """
    theta, dtheta = np.asarray(result.theta), np.asarray(result.dtheta)
    net = np.asarray(result.tau) - np.asarray(result.friction)
    elbow = -np.asarray(result.passive_friction)
    if not np.any(elbow):
        elbow = [None] * theta.shape[0]
    ddtheta = np.array(
        [robot.forward_dynamics(theta[n], dtheta[n], net[n], elbow[n]) for n in range(theta.shape[0])]
    )
    return Samples(result.t, theta, dtheta, ddtheta, result.applied_command)


def from_log(
    log: RunLog,
    robot: Robot,
    *,
    cutoff: float = DEFAULT_CUTOFF,
    order: int = 4,
    trim: float | None = None,
    command_delay: float = 0.5,
    filter_command: bool = True,
    max_loop_residual: float = 1e-3,
    command_limit: float | None = None,
) -> Samples:
    """Joint states and commands from a logged run (module docstring, steps 1 to 4).

    Args:
        log: The run: times, measured active angles, commands.
        robot: Geometry and working modes for the forward kinematics.
        cutoff: Butterworth cut-off frequency [Hz], below the Nyquist frequency 1 / (2 period).
        order: Butterworth order (applied forwards and backwards: twice that order in magnitude).
        trim: Time cut off at each end against the filter transients [s]; default 2 / cutoff.
        command_delay: Delay of the effective command behind the logged one, in samples. A command
            held from t[n] to t[n+1] acts, on the centred differences at t[n], as the mean of
            u[n-1] and u[n]: 0.5 for a zero-order hold. 0 keeps the log as it is.
        filter_command: Pass the commands through the same zero-phase filter.
        max_loop_residual: Largest accepted misfit of the redundant chain [m]: measured angles
            that do not close the loop (encoder offsets, wrong geometry) are rejected.
        command_limit: Saturation of the amplifier [counts], None if the logged commands are the
            applied ones. Samples with some |u_i| >= this are dropped, and so are those within
            the trim width of them (the filter spreads the difference between the logged and the
            applied command over that window), with an :class:`IdentificationWarning` naming
            how many. The result then has gaps (no parallel filter in identification).

    Returns:
        The samples, without the trimmed ends (velocities near zero are kept); ``measured`` set.

    Raises:
        InputError: non-uniform sampling, cut-off at or above Nyquist, bad filter settings,
            active angles that do not close the loop.
        IdentificationError: too few samples for the filter and the trim; every sample saturated.
    """
    if not isinstance(log, RunLog):
        raise InputError(
            f"log must be an identification.RunLog, got {type(log).__name__}", name="log", value=log
        )
    period = log.period
    dt = np.diff(log.t)
    if np.max(np.abs(dt - period)) > 1e-3 * period:
        n = int(np.argmax(np.abs(dt - period)))
        raise InputError(
            f"sampling must be uniform for the filter: t[{n + 1}] - t[{n}]={dt[n]!r} s differs from "
            f"the median period {period!r} s by more than 0.1 %",
            name="t",
            value=dt[n],
        )
    nyquist = 0.5 / period
    cutoff = number("cutoff", cutoff, "Hz")
    if not (np.isfinite(cutoff) and 0 < cutoff < nyquist):
        raise InputError(
            f"cutoff={cutoff!r} Hz must be in (0, {nyquist:.6g}) Hz (Nyquist of the log)",
            name="cutoff",
            value=cutoff,
            expected=f"(0, {nyquist:.6g}) Hz",
        )
    if isinstance(order, bool) or not isinstance(order, int | np.integer) or not 1 <= order <= 10:
        raise InputError(f"filter order={order!r} must be an integer in [1, 10]", name="order", value=order)
    trim = 2.0 / cutoff if trim is None else positive("trim", trim, "s", allow_zero=True)
    command_delay = in_range("command_delay", command_delay, 0.0, 1.0, "samples", closed=(True, True))
    if command_limit is not None:
        if not number("command_limit", command_limit, "counts") > 0:
            raise InputError(
                f"command_limit={command_limit!r} counts must be > 0 (None: no saturation)",
                name="command_limit",
                value=command_limit,
                expected="> 0 or None",
            )
    sos = signal.butter(int(order), cutoff, btype="low", fs=1.0 / period, output="sos")
    padlen = 3 * (2 * sos.shape[0] + 1)
    n_trim = max(1, int(np.ceil(trim / period - 1e-9)))
    n = len(log)
    if n <= max(padlen, 2 * n_trim + 2):
        raise IdentificationError(
            f"the log has {n} samples: too few for a filter of order {order} (needs more than "
            f"{padlen}) with {n_trim} samples trimmed at each end",
            parameters=(),
        )

    fk = robot.forward_kinematics(np.unwrap(log.theta_a, axis=0))
    theta, residual = fk.theta, fk.residual
    if np.max(residual) > max_loop_residual:
        m = int(np.argmax(residual))
        raise InputError(
            f"measured active angles do not close the loop: the redundant chain misses by "
            f"{residual[m]:.3g} m > max_loop_residual={max_loop_residual:.3g} m at sample {m} "
            f"(t={log.t[m]:.6g} s); check encoder offsets and geometry",
            name="theta_a",
            value=float(residual[m]),
            expected=f"<= {max_loop_residual:g} m",
        )
    theta_f = signal.sosfiltfilt(sos, theta, axis=0)
    dtheta = np.gradient(theta_f, period, axis=0, edge_order=2)
    ddtheta = np.empty_like(theta_f)
    ddtheta[1:-1] = (theta_f[2:] - 2.0 * theta_f[1:-1] + theta_f[:-2]) / period**2
    ddtheta[0], ddtheta[-1] = ddtheta[1], ddtheta[-2]  # trimmed below

    u = np.asarray(log.command)
    if command_delay > 0:
        u = (1.0 - command_delay) * u + command_delay * np.vstack([u[:1], u[:-1]])
    if filter_command:
        u = signal.sosfiltfilt(sos, u, axis=0)
    keep = np.zeros(n, dtype=bool)
    keep[n_trim : n - n_trim] = True
    if command_limit is not None:
        keep &= ~_near_saturation(log.command, command_limit, n_trim if filter_command else 1)
    return Samples(log.t[keep], theta_f[keep], dtheta[keep], ddtheta[keep], u[keep], measured=True)


def _near_saturation(command: np.ndarray, limit: float, spread: int) -> np.ndarray:
    """Samples within ``spread`` samples of one with some |u_i| >= limit (N,), with a warning."""
    saturated = np.any(at_limit(command, limit), axis=1)
    if not np.any(saturated):
        return saturated
    n = saturated.shape[0]
    window = np.convolve(saturated.astype(float), np.ones(2 * spread + 1), mode="same") > 0.5
    if np.all(window):
        raise IdentificationError(
            f"every sample is at or within {spread} samples of the command limit {limit:g} counts "
            f"({int(saturated.sum())} of {n} saturated): nothing to identify from",
            parameters=(),
        )
    warnings.warn(
        f"{int(saturated.sum())} of {n} logged samples have a command at or beyond the limit "
        f"{limit:g} counts; dropping {int(window.sum())} samples (those and {spread} on each side, "
        "where the filter spreads the unapplied part of the command)",
        IdentificationWarning,
        stacklevel=3,
    )
    return window
