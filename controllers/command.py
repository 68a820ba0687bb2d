"""What every controller of the simulator's protocol does at its boundary: read the protocol's
inputs, and hand back the motor commands.

``controller(t, theta_a) -> u``: t the control instant [s], theta_a the three encoder readings
(3,) [rad], u the three commands (3,) [counts] (eq 24: u = k tau). :func:`control_inputs` refuses
what is not a finite time and three finite angles; :func:`board_command` refuses a non-finite
command and zeroes a failed motor's from its failure time (a failed motor gives no torque,
feedback included).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt

from gpm import InputError
from gpm.validation import as_array, finite, shown


def control_inputs(t: object, theta_a: npt.ArrayLike) -> tuple[float, np.ndarray]:
    """(t [s], theta_a (3,) [rad]) validated: a finite time and three finite angles."""
    return finite("t", t, "s"), as_array(theta_a, (3,), "theta_a")


def board_command(u: np.ndarray, t: float, theta_a: np.ndarray, failure: Any = None) -> np.ndarray:
    """The commands u (3,) [counts] at t [s], finite, with a failed motor's zero from its failure
    time (``failure``: a :class:`controllers.MotorFailure` or None).

    Raises:
        InputError: a command is not finite (names t and the readings that gave it).
    """
    if not math.isfinite(float(u[0] + u[1] + u[2])):
        raise InputError(
            f"non-finite command {u} at t={t} s from theta_a={shown(theta_a)}", name="theta_a", value=theta_a
        )
    if failure is not None and t >= failure.time:
        u[failure.motor] = 0.0
    return u
