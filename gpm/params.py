"""Physical parameters of the GPM2002 (SPEC.md section 1 and Table 1), in SI units."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from gpm.errors import ParameterError


@dataclass(frozen=True)
class LinkParams:
    """Inertial data of one link (SPEC.md Table 1).

    Attributes:
        mass: Link mass [kg].
        com: Distance of the centre of mass from the link's proximal joint, along the link [m].
        inertia: Moment of inertia about the centre of mass, about the joint axis z [kg m^2].
    """

    mass: float
    com: float
    inertia: float

    def __post_init__(self) -> None:
        for name in ("mass", "com", "inertia"):
            value = getattr(self, name)
            if not math.isfinite(value):
                raise ParameterError(f"link {name}={value!r} must be finite")
        if self.mass <= 0.0:
            raise ParameterError(f"link mass={self.mass!r} kg must be > 0")
        if self.inertia <= 0.0:
            raise ParameterError(f"link inertia={self.inertia!r} kg m^2 must be > 0")


# Table 1 of the paper.
TABLE1_LA = (
    LinkParams(mass=1.2525, com=0.1156, inertia=0.0124),
    LinkParams(mass=1.3663, com=0.0657, inertia=0.0122),
    LinkParams(mass=1.3663, com=0.0657, inertia=0.0122),
)
TABLE1_LB = (
    LinkParams(mass=1.0771, com=0.1621, inertia=0.0098),
    LinkParams(mass=0.4132, com=0.1096, inertia=0.0036),
    LinkParams(mass=0.4132, com=0.1096, inertia=0.0036),
)


@dataclass(frozen=True)
class RobotParams:
    """Geometry and link data of the three-chain mechanism (SPEC.md section 1, Table 1).

    Attributes:
        base: Positions of the active joints A_1, A_2, A_3 in the base frame [m].
        length: Common length l of all six links [m].
        links_a: Inertial data of the proximal links La_1..3.
        links_b: Inertial data of the distal links Lb_1..3.
    """

    base: tuple[tuple[float, float], ...] = ((0.0, 0.250), (0.433, 0.0), (0.433, 0.500))
    length: float = 0.244
    links_a: tuple[LinkParams, ...] = field(default=TABLE1_LA)
    links_b: tuple[LinkParams, ...] = field(default=TABLE1_LB)

    def __post_init__(self) -> None:
        if len(self.base) != 3 or any(len(b) != 2 for b in self.base):
            raise ParameterError(f"base={self.base!r} must hold three (x, y) points [m]")
        if any(not math.isfinite(c) for b in self.base for c in b):
            raise ParameterError(f"base={self.base!r} must be finite")
        if not (math.isfinite(self.length) and self.length > 0.0):
            raise ParameterError(f"length={self.length!r} m must be finite and > 0")
        if len(self.links_a) != 3 or len(self.links_b) != 3:
            raise ParameterError("links_a and links_b must each hold three LinkParams")
        object.__setattr__(self, "base", tuple((float(x), float(y)) for x, y in self.base))
        object.__setattr__(self, "links_a", tuple(self.links_a))
        object.__setattr__(self, "links_b", tuple(self.links_b))

    @property
    def reach(self) -> float:
        """Largest distance 2 l from a base joint that a chain can reach [m] (eq 2)."""
        return 2.0 * self.length

    def chain_constants(self) -> tuple[tuple[float, float, float], ...]:
        """The lumped constants (alpha_i, beta_i, gamma_i) of each chain, eqs 9 and 14.

        alpha = Ja + ma ra^2 + mb l^2, beta = Jb + mb rb^2, gamma = mb l rb [kg m^2].
        """
        out = []
        for la, lb in zip(self.links_a, self.links_b, strict=True):
            alpha = la.inertia + la.mass * la.com**2 + lb.mass * self.length**2
            beta = lb.inertia + lb.mass * lb.com**2
            gamma = lb.mass * self.length * lb.com
            out.append((alpha, beta, gamma))
        return tuple(out)

    def replace(self, **changes: object) -> RobotParams:
        """A copy with some fields changed (``dataclasses.replace``)."""
        return replace(self, **changes)


GPM2002 = RobotParams()
"""The GPM2002 with the paper's geometry (section 1) and Table 1."""


def scaled(params: RobotParams, mass: float = 1.0, inertia: float = 1.0, com: float = 1.0) -> RobotParams:
    """A copy with every link's mass, inertia and COM distance multiplied by the given factors.

    Used to give a controller a nominal model that differs from the plant's truth in a stated way.
    """

    def one(link: LinkParams) -> LinkParams:
        return LinkParams(mass=link.mass * mass, com=link.com * com, inertia=link.inertia * inertia)

    return replace(
        params,
        links_a=tuple(one(x) for x in params.links_a),
        links_b=tuple(one(x) for x in params.links_b),
    )
