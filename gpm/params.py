"""Physical parameters of the GPM2002 (SPEC.md section 1 and Table 1), in SI units."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from gpm.errors import ParameterError
from gpm.validation import as_array, finite, instance, positive, shown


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
        object.__setattr__(self, "mass", positive("link mass", self.mass, "kg", error=ParameterError))
        object.__setattr__(self, "com", finite("link com", self.com, "m", error=ParameterError))
        inertia = positive("link inertia", self.inertia, "kg m^2", error=ParameterError)
        object.__setattr__(self, "inertia", inertia)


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
        try:
            base = as_array(self.base, (3, 2), "base", ParameterError)
        except ParameterError as exc:
            finite = exc.expected == "finite"  # type: ignore[attr-defined]
            raise ParameterError(
                f"base={shown(self.base)} must {'be finite' if finite else 'hold three (x, y) points [m]'}",
                name="base",
                value=self.base,
                expected="three finite (x, y) points [m]",
            ) from exc
        object.__setattr__(self, "base", tuple((float(x), float(y)) for x, y in base))
        length = positive("length", self.length, "m", error=ParameterError)
        object.__setattr__(self, "length", length)
        for name in ("links_a", "links_b"):
            links = getattr(self, name)
            if (
                not isinstance(links, tuple | list)
                or len(links) != 3
                or not all(isinstance(x, LinkParams) for x in links)
            ):
                raise ParameterError(
                    f"links_a and links_b must each hold three LinkParams, got {name}={shown(links)}",
                    name=name,
                    value=links,
                    expected="three LinkParams",
                )
            object.__setattr__(self, name, tuple(links))
        try:
            constants = np.array(self.chain_constants())
        except OverflowError:
            constants = np.array([math.inf])
        if not (np.all(np.isfinite(constants)) and math.isfinite(length * length)):
            raise ParameterError(
                f"length={length!r} m with these links overflows the dynamics (the constants alpha, beta, "
                f"gamma of eqs 9 and 14 are not finite)",
                name="length",
                value=length,
                expected="a length whose squared value times the masses is finite",
            )
        for i in range(3):
            for j in range(i + 1, 3):
                gap = math.dist(self.base[i], self.base[j])
                if gap < 1e-9 * length:
                    raise ParameterError(
                        f"base joints A{i + 1}={self.base[i]} and A{j + 1}={self.base[j]} m coincide: "
                        f"the chains would be one",
                        name="base",
                        value=self.base,
                        expected="three distinct points",
                    )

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
    instance("params", params, RobotParams, ParameterError)
    mass, inertia = (
        positive(f"factor {k}", x, "", error=ParameterError)
        for k, x in (("mass", mass), ("inertia", inertia))
    )
    com = finite("factor com", com, "", error=ParameterError)

    def one(link: LinkParams) -> LinkParams:
        return LinkParams(mass=link.mass * mass, com=link.com * com, inertia=link.inertia * inertia)

    return replace(
        params,
        links_a=tuple(one(x) for x in params.links_a),
        links_b=tuple(one(x) for x in params.links_b),
    )
