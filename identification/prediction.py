"""Motor commands predicted by an identified model, compared where the model determines them.

The model fixes only the part of the command vector that produces motion: with the motor-space basis
B_a (2x3, orthonormal rows, :func:`identification.projection.motion_basis`), eq 24 reads
B_a u = B (k D) + B_a f. The remaining direction n (G_a^T n = 0) is the internal force of the
redundant actuation, chosen by the controller, not by the dynamics: no motion reveals it. So
predictions are compared in the projected space (:attr:`Prediction.projected` against
:meth:`Prediction.project` of measured commands). :attr:`Prediction.command` is one command vector
that realizes the prediction: friction per motor plus the minimum-norm share of the rest,
u = f + B_a^T B (k D), i.e. no internal force beyond what friction compensation adds. A controller
that distributes differently (e.g. the augmented PD of eq 32) gives other commands with the same
projection.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from gpm import InputError
from gpm.friction import coulomb_from_rows, friction_array


def friction_counts(
    fv: np.ndarray, d_plus_fs: np.ndarray, d_minus_fs: np.ndarray, dta: np.ndarray
) -> np.ndarray:
    """Eq 23 in counts (N, 3) at active velocities dta (N, 3) [rad/s], from the parameters of
    eq 26 (fv, d + fs, d - fs): :func:`gpm.friction.friction` with exact sign (d at rest)."""
    fs, d = coulomb_from_rows(d_plus_fs, d_minus_fs)
    return friction_array(dta, d, fs, fv)


class Prediction(NamedTuple):
    """Commands predicted at N samples.

    Attributes:
        t: Times (N,) [s].
        basis: B_a (N, 2, 3): orthonormal rows spanning the commands that produce motion.
        projected: Predicted B_a u (N, 2) [counts].
        command: A command vector with that projection (N, 3) [counts] (module docstring).
    """

    t: np.ndarray
    basis: np.ndarray
    projected: np.ndarray
    command: np.ndarray

    def project(self, command: npt.ArrayLike) -> np.ndarray:
        """B_a u (N, 2) [counts] of commands u (N, 3) [counts] at the same samples."""
        u = np.asarray(command, dtype=float)
        if u.shape != (self.t.shape[0], 3):
            raise InputError(
                f"command must have shape ({self.t.shape[0]}, 3), got {u.shape}",
                name="command",
                value=u.shape,
                expected=(self.t.shape[0], 3),
            )
        return np.einsum("nij,nj->ni", self.basis, u)

    def residual(self, command: npt.ArrayLike) -> np.ndarray:
        """B_a u - predicted (N, 2) [counts] for measured commands u (N, 3)."""
        return self.project(command) - self.projected


def make_prediction(t: np.ndarray, B: np.ndarray, kD: np.ndarray, f: np.ndarray) -> Prediction:
    """Prediction from the basis B (N, 2, 6), k D (N, 6) [counts] and friction f (N, 3) [counts]."""
    Ba = B[:, :, :3]
    motion = np.einsum("nij,nj->ni", B, kD)
    projected = motion + np.einsum("nij,nj->ni", Ba, f)
    command = f + np.einsum("nji,nj->ni", Ba, motion)
    return Prediction(t, Ba, projected, command)
