"""The controllers' nominal model: how it differs from the simulated plant's truth.

On the real robot the controller's model (Table 1 weighed and measured, Table 2 identified) is
not the robot. In simulation the plant is the truth (``gpm.Robot()`` with Table 1, Table 2
friction in ``gpm.PlantParams``) and the controllers get :data:`NOMINAL`, a stated perturbation
of it, unless told otherwise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from gpm import Friction, InputError, Robot, scaled, scaled_friction
from gpm.validation import shown


@dataclass(frozen=True)
class NominalModel:
    """The controllers' model as factors on the plant's truth.

    The link masses, inertias (about the centres of mass) and COM distances of every link of the
    true robot are multiplied by ``mass``, ``inertia`` and ``com`` (``gpm.params.scaled``), and the
    true friction's fv, fs and d (eq 23) by ``friction`` (``gpm.scaled_friction``).

    Attributes:
        mass: Factor on every link mass [-].
        inertia: Factor on every link inertia [-].
        com: Factor on every COM distance [-].
        friction: Factor on fv, fs and d of every active joint [-].
    """

    mass: float = 1.05
    inertia: float = 1.05
    com: float = 1.0
    friction: float = 0.9

    def __post_init__(self) -> None:
        for name in ("mass", "inertia", "com", "friction"):
            x = getattr(self, name)
            if isinstance(x, bool) or not (isinstance(x, int | float) and math.isfinite(x) and x > 0):
                raise InputError(
                    f"nominal {name}={shown(x)} must be a finite factor > 0",
                    name=name,
                    value=x,
                    expected="> 0",
                )

    def robot(self, truth: Robot) -> Robot:
        """The nominal mechanism: the truth's geometry and modes, scaled link parameters."""
        if (self.mass, self.inertia, self.com) == (1.0, 1.0, 1.0):
            return truth
        return Robot(scaled(truth.params, self.mass, self.inertia, self.com), truth.modes)

    def friction_of(self, true: Friction) -> Friction:
        """The nominal friction (board units): the true one scaled."""
        f = self.friction
        return true if f == 1.0 else scaled_friction(true, fv=f, fs=f, d=f)

    def as_dict(self) -> dict[str, float]:
        return {"mass": self.mass, "inertia": self.inertia, "com": self.com, "friction": self.friction}


NOMINAL = NominalModel()
"""The default nominal model of the controllers: every link's mass and inertia 5 % above Table 1
(COM distances exact) and the friction of eq 23 (fv, fs, d) 10 % below Table 2. A stated choice,
of the order of the errors of weighing links and of identifying friction (section 4); the paper
does not say how far its model was from its robot."""

PERFECT = NominalModel(1.0, 1.0, 1.0, 1.0)
"""A nominal model equal to the truth."""
