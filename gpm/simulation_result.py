"""The record of a simulated run (:func:`gpm.simulation.simulate`): states, readings, commands.

It can score itself against a reference trajectory (eq 34) and report its own health: the loop
closure's drift (eq 18), saturation, encoder error.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from gpm.devices import at_limit, saturate
from gpm.errors import InputError
from gpm.json_values import jsonable
from gpm.plant import PlantParams

if TYPE_CHECKING:
    from gpm.trajectory import Trajectory

_ARRAYS = (
    "t",
    "theta",
    "dtheta",
    "p",
    "theta_a_measured",
    "command",
    "tau",
    "friction",
    "constraint_residual",
    "passive_friction",
)


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """A simulated run, sampled at the N + 1 control instants (read-only arrays).

    Attributes:
        t: Control instants (N+1,) [s], t[0] = 0.
        theta: True joint angles (N+1, 6) [rad].
        dtheta: True joint velocities (N+1, 6) [rad/s].
        p: True end-effector point O, tip of chain 1 (N+1, 2) [m] (eq 4).
        theta_a_measured: Encoder readings given to the controller (N+1, 3) [rad].
        command: Commands as returned by the controller, before saturation (N+1, 3) [counts];
            what the board output is :attr:`applied_command`.
        tau: Motor torques after saturation, held over [t_k, t_k+1) (N+1, 3) [N m].
        friction: Active-joint friction at t_k, eq 23 / k incl. zero drift (N+1, 3) [N m]:
            the joint receives tau - friction. Under the exact law (``plant.friction_law``), a
            joint stuck at t_k (velocity exactly 0) gets the friction that holds it over the
            first plant step, within d -+ fs (the minimum-norm one when the hold is statically
            indeterminate, :mod:`gpm.stick_slip`).
        constraint_residual: H(theta) of eq 18 (N+1, 4) [m].
        plant: The plant parameters of the run.
        passive_friction: Friction torque of each elbow on its relative rate dtb_i - dta_i at
            t_k (N+1, 3) [N m] (``plant.passive_coulomb``, ``plant.passive_viscous``; zeros
            when None is given): Lb_i receives -passive_friction relative to La_i.
    """

    t: np.ndarray
    theta: np.ndarray
    dtheta: np.ndarray
    p: np.ndarray
    theta_a_measured: np.ndarray
    command: np.ndarray
    tau: np.ndarray
    friction: np.ndarray
    constraint_residual: np.ndarray
    plant: PlantParams
    passive_friction: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.passive_friction is None:
            object.__setattr__(self, "passive_friction", np.zeros((self.t.shape[0], 3)))
        for name in _ARRAYS:
            getattr(self, name).flags.writeable = False

    @property
    def duration(self) -> float:
        """Simulated time [s]."""
        return float(self.t[-1])

    @property
    def applied_command(self) -> np.ndarray:
        """Commands the board output (N+1, 3) [counts]: the DAC saturation
        (:func:`gpm.devices.saturate`) with the plant's ``command_limit``, so that
        tau = applied_command / k (eq 24). The last row (t_N) is computed but never applied (the
        run ends there)."""
        lim = self.plant.command_limit
        out = np.array([saturate(u, lim) for u in self.command.ravel().tolist()]).reshape(self.command.shape)
        out.flags.writeable = False
        return out

    @property
    def max_constraint_residual(self) -> float:
        """Largest |H_j| over the run [m] (closure drift, eq 18)."""
        return float(np.max(np.abs(self.constraint_residual)))

    def tracking_error(self, reference: Trajectory) -> np.ndarray:
        """p_hat(t_k) - p(t_k) (N+1, 2) [m]: desired minus actual (the sign of eq 30).

        The reference is evaluated by :meth:`Trajectory.sample` (held after its end).
        """
        p_ref, _, _ = _reference(reference).sample(self.t)
        return p_ref - self.p

    def rmse(self, reference: Trajectory) -> float:
        """Eq 34: sqrt(mean |p_hat_i - p_i|^2) [m] over the common samples.

        The common samples are the control instants within the reference's span
        [0, reference.duration] (its interpolation points when both share the 2 ms period).
        """
        duration = _reference(reference).duration
        keep = self.t <= duration + 1e-9 * max(1.0, duration)
        e = self.tracking_error(reference)[keep]
        return float(np.sqrt(np.mean(np.sum(e * e, axis=1))))

    def summary(self) -> dict[str, float]:
        """Headline figures: duration [s], samples, max |H| [m], max |tau| [N m], the fraction of
        saturated commands, and the largest encoder error |measured - true| [rad]."""
        lim = self.plant.command_limit
        return {
            "duration": self.duration,
            "samples": float(len(self.t)),
            "max_constraint_residual": self.max_constraint_residual,
            "max_abs_tau": float(np.max(np.abs(self.tau))),
            "saturated_fraction": float(np.mean(at_limit(self.command, lim))),
            "max_encoder_error": float(np.max(np.abs(self.theta_a_measured - self.theta[:, :3]))),
        }

    def as_dict(self) -> dict:
        """JSON-ready record: every array as nested lists of floats, :meth:`summary`, and the plant
        parameters (an infinite command limit, i.e. none, becomes None)."""
        out: dict = {name: getattr(self, name).tolist() for name in _ARRAYS}
        out["summary"] = self.summary()
        out["plant"] = jsonable(dataclasses.asdict(self.plant))
        return out

    def table(self, reference: Trajectory | None = None) -> str:
        """The summary for humans, plus the eq 34 RMSE [mm] against ``reference`` if given."""
        s = self.summary()
        rows = [
            (
                "simulated time",
                f"{s['duration']:.3f} s ({int(s['samples'])} samples at {self.plant.period * 1e3:g} ms)",
            ),
            (
                "plant",
                f"{self.plant.integrator}, dt {self.plant.dt * 1e3:g} ms, {self.plant.friction_law} friction",
            ),
            ("max |H| (loop closure)", f"{s['max_constraint_residual']:.3g} m"),
            ("max |tau|", f"{s['max_abs_tau']:.4g} N m (limit {self.plant.torque_limit:.4g} N m)"),
            ("saturated commands", f"{100 * s['saturated_fraction']:.2f} %"),
            ("max encoder error", f"{s['max_encoder_error']:.3g} rad"),
        ]
        if reference is not None:
            rows.append(("RMSE (eq 34)", f"{self.rmse(reference) * 1e3:.4f} mm"))
        width = max(len(name) for name, _ in rows)
        return "\n".join(f"{name:<{width}}  {value}" for name, value in rows)


def _reference(reference: object) -> Trajectory:
    """``reference`` if it is a trajectory (with ``sample(t)`` and ``duration``), else InputError."""
    if not (callable(getattr(reference, "sample", None)) and hasattr(reference, "duration")):
        raise InputError(
            f"reference must be a gpm.Trajectory (with sample(t)), got {type(reference).__name__}",
            name="reference",
            value=reference,
        )
    return reference  # type: ignore[return-value]
