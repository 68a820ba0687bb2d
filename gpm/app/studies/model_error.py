"""Random model error of the controllers: per-link and per-joint factors on the plant's truth.

:class:`controllers.NominalModel` scales every link by the same four global factors. A Monte Carlo
study needs each link's error drawn on its own, so :class:`ModelError` states a distribution of
independent factors, and :func:`sample_model` draws one :class:`SampledModel` from it:

- for each of the six links (La_1..3, Lb_1..3, Table 1): a factor on its mass, one on its inertia
  about the centre of mass, one on its COM distance;
- for each active joint: a factor on fv, one on fs and one on d of eq 23 (Table 2).

Every factor is 1 + sigma Z, sigma the parameter's spread (default 5 % for masses, inertias and COM
distances, 10 % for friction: the magnitudes of :data:`controllers.NOMINAL`, as errors of weighing
links and identifying friction, section 4), Z either a standard normal truncated at |Z| <= 3
(``law="normal"``, redrawn beyond; factors stay > 0 for sigma < 1/3) or uniform on
[-sqrt 3, sqrt 3] (``law="uniform"``, the same standard deviation). The errors are centred on the
truth (mean factor 1): NOMINAL's systematic +5 % / -10 % is one draw of about one sigma.

The nominal mechanism is a :class:`gpm.Robot` built from the truth's :class:`gpm.RobotParams` with
each :class:`gpm.LinkParams` scaled (geometry and working modes unchanged), the nominal friction a
:class:`gpm.Friction` with each joint's parameters scaled; the plant stays the truth.
:class:`SampledModel` has :class:`controllers.NominalModel`'s interface (``robot(truth)``,
``friction_of(true)``, ``as_dict()``), so that :func:`gpm.app.experiments.track` takes it as the
controllers' model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from gpm import Friction, LinkParams, Robot
from gpm.validation import choice, in_range

LAWS = ("normal", "uniform")
"""The laws of Z: standard normal truncated at 3, or uniform of unit variance."""

TRUNCATION = 3.0
"""|Z| at which the normal law is truncated (redrawn beyond)."""


@dataclass(frozen=True)
class ModelError:
    """The spreads of the controllers' model error (module docstring).

    Attributes:
        mass: Standard deviation sigma of the factor on each link mass [-] (0.05: 5 %).
        inertia: The same on each link inertia about its centre of mass [-].
        com: The same on each COM distance [-].
        friction: The same on each active joint's fv, fs and d (eq 23) [-].
        law: "normal" (truncated at 3 sigma) or "uniform".

    Raises:
        gpm.InputError: a spread outside [0, 1/3) ("normal") or [0, 1/sqrt 3) ("uniform"), where
            a factor could reach 0, or an unknown law.
    """

    mass: float = 0.05
    inertia: float = 0.05
    com: float = 0.05
    friction: float = 0.10
    law: str = "normal"

    def __post_init__(self) -> None:
        choice("law", self.law, LAWS)
        top = 1.0 / (TRUNCATION if self.law == "normal" else math.sqrt(3.0))
        for name in ("mass", "inertia", "com", "friction"):
            value = in_range(
                f"{name} error",
                getattr(self, name),
                0.0,
                top,
                "",
                meaning="a standard deviation: 0.05 is 5 %",
            )
            object.__setattr__(self, name, value)

    def as_dict(self) -> dict[str, Any]:
        """The spreads and the law (JSON-ready; ``ModelError(**d)`` rebuilds it)."""
        return {
            "mass": self.mass,
            "inertia": self.inertia,
            "com": self.com,
            "friction": self.friction,
            "law": self.law,
        }


@dataclass(frozen=True)
class SampledModel:
    """One draw of the controllers' model: factors on the truth (module docstring).

    Attributes:
        mass: Factors on the link masses, La_1..3 then Lb_1..3 (6,) [-].
        inertia: Factors on the link inertias (6,) [-].
        com: Factors on the COM distances (6,) [-].
        fv: Factors on the viscous friction of the active joints (3,) [-].
        fs: Factors on their Coulomb friction (3,) [-].
        d: Factors on their zero drift (3,) [-].
    """

    mass: tuple[float, ...]
    inertia: tuple[float, ...]
    com: tuple[float, ...]
    fv: tuple[float, ...]
    fs: tuple[float, ...]
    d: tuple[float, ...]

    def robot(self, truth: Robot) -> Robot:
        """The nominal mechanism: the truth's geometry and modes, each link's parameters scaled."""
        links = (*truth.params.links_a, *truth.params.links_b)
        scaled = [
            LinkParams(mass=link.mass * m, com=link.com * c, inertia=link.inertia * j)
            for link, m, j, c in zip(links, self.mass, self.inertia, self.com, strict=True)
        ]
        params = replace(truth.params, links_a=tuple(scaled[:3]), links_b=tuple(scaled[3:]))
        return Robot(params, truth.modes)

    def friction_of(self, true: Friction) -> Friction:
        """The nominal friction (board units): each joint's fv, fs, d of the true one scaled."""
        return Friction(
            fv=tuple(x * f for x, f in zip(true.fv, self.fv, strict=True)),
            fs=tuple(x * f for x, f in zip(true.fs, self.fs, strict=True)),
            d=tuple(x * f for x, f in zip(true.d, self.d, strict=True)),
        )

    def as_dict(self) -> dict[str, list[float]]:
        """The factors by parameter (JSON-ready)."""
        return {name: list(getattr(self, name)) for name in ("mass", "inertia", "com", "fv", "fs", "d")}


def sample_model(error: ModelError, rng: np.random.Generator) -> SampledModel:
    """One draw of the factors of ``error`` from ``rng``: the 18 link factors (mass, inertia, COM of
    La_1..3, Lb_1..3), then the 9 friction factors (fv, fs, d of joints 1..3), each 1 + sigma Z."""
    z = _standard(error.law, rng, 27)
    sigma = np.repeat(
        [error.mass, error.inertia, error.com, error.friction, error.friction, error.friction],
        [6, 6, 6, 3, 3, 3],
    )
    f = (1.0 + sigma * z).tolist()
    return SampledModel(
        mass=tuple(f[0:6]),
        inertia=tuple(f[6:12]),
        com=tuple(f[12:18]),
        fv=tuple(f[18:21]),
        fs=tuple(f[21:24]),
        d=tuple(f[24:27]),
    )


def _standard(law: str, rng: np.random.Generator, n: int) -> np.ndarray:
    """n draws of Z: truncated standard normal (redrawn beyond :data:`TRUNCATION`) or uniform of
    unit variance."""
    if law == "uniform":
        return rng.uniform(-math.sqrt(3.0), math.sqrt(3.0), n)
    z = rng.standard_normal(n)
    while True:
        out = np.abs(z) > TRUNCATION
        if not out.any():
            return z
        z[out] = rng.standard_normal(int(out.sum()))
