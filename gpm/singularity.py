"""Singularity measures of a pose: the conditioning of the three-motor mechanism and of each pair.

SPEC.md section 2; Gosselin and Angeles 1990. The active-joint velocities are dta = G_a dp with
G_a the active rows of the velocity map (:func:`gpm.kinematics.jacobian_rows`): row i is
e(tb_i)^T / (l sin(tb_i - ta_i)) (eq 4 differentiated: e(tb_i)^T dO = l sin(tb_i - ta_i) dta_i).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from gpm.forward_kinematics import PAIRS
from gpm.kinematics import chain_sines, jacobian_rows
from gpm.params import RobotParams


class Singularity(NamedTuple):
    """Singularity measures at a pose.

    Attributes:
        chain_sines: |sin(tb_i - ta_i)| (3,): zero at chain i's inverse singularity.
        cond_active: Condition number of G_a (3x2), the three-motor mechanism.
        cond_pairs: Condition numbers of the 2x2 rows (1,2), (1,3), (2,3) of G_a: the
            two-chain sub-mechanisms; inf at their direct singularity (Lb_i parallel to Lb_j).
    """

    chain_sines: np.ndarray
    cond_active: float
    cond_pairs: np.ndarray


def singularity(params: RobotParams, theta: np.ndarray) -> Singularity:
    """Singularity measures of a pose theta (6,) [rad]."""
    sines = chain_sines(theta[None])
    with np.errstate(divide="ignore", invalid="ignore"):
        Ga = jacobian_rows(params, theta[None], sines)[0, :3]

    def cond(rows: tuple[int, ...]) -> float:
        g = Ga[list(rows)]  # inf where one of these chains is exactly singular
        return float(np.linalg.cond(g)) if np.all(np.isfinite(g)) else np.inf

    pairs = np.array([cond(pr) for pr in PAIRS])
    return Singularity(np.abs(sines[0]), cond((0, 1, 2)), pairs)
