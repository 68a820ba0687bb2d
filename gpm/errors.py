"""The project's one exception hierarchy; every error carries its data as attributes.

Every error raised on purpose by :mod:`gpm`, :mod:`controllers` or :mod:`identification` derives
from :class:`GpmError`, so ``except gpm.GpmError`` catches them all. Errors caused by bad values
also derive from :class:`ValueError` (or :class:`ImportError` for a missing optional package), so
ordinary validation code keeps working. The message names the value, its unit and the valid range;
the same facts are attributes, for programs::

    try:
        robot.inverse_kinematics([1.0, 0.0])
    except gpm.WorkspaceError as e:
        print(e.point, e.chain, e.distance, e.reach)
"""

from __future__ import annotations

from typing import Any


class GpmError(Exception):
    """Base class of every error raised on purpose by the project.

    Args:
        message: What is wrong, with the value, its unit and the valid range.
        **data: Facts of the error, kept as attributes (those of the subclass are documented there).
    """

    fields: tuple[str, ...] = ()
    """Attribute names every instance of the class has (None when not known)."""

    def __init__(self, message: str, **data: Any) -> None:
        super().__init__(message)
        for name in self.fields:
            setattr(self, name, data.pop(name, None))
        for name, value in data.items():
            setattr(self, name, value)

    @property
    def message(self) -> str:
        """The message given to the constructor."""
        return str(self.args[0]) if self.args else ""


class InputError(GpmError, ValueError):
    """An argument has the wrong type, shape or value, or contains NaN or inf.

    Attributes:
        name: The argument's name.
        value: The offending value (or a short description of it).
        expected: What would be valid (shape, type or range), as text.
    """

    fields = ("name", "value", "expected")


class ParameterError(GpmError, ValueError):
    """A physical parameter record is invalid (negative mass, zero length, wrong type, ...).

    Attributes:
        name: The parameter's name.
        value: The offending value.
        expected: The valid range or type, as text.
    """

    fields = ("name", "value", "expected")


class WorkspaceError(GpmError, ValueError):
    """A point or trajectory is outside the reach (or the regular workspace) of a chain.

    Attributes:
        point: The end-effector point (x, y) [m].
        chain: The chain, 1-based (1, 2 or 3).
        distance: Its distance from the chain's base joint [m] (eq 2), or None.
        reach: The largest reachable distance 2 l [m], or None.
        sample: Index of the offending trajectory sample, None for a single point.
        time: Time of that sample [s], or None.
        sine: |sin(tb_i - ta_i)| at the point when the margin from the boundary is violated.
    """

    fields = ("point", "chain", "distance", "reach", "sample", "time", "sine")


class SingularityError(GpmError, ValueError):
    """A pose is at, or numerically near, a kinematic singularity.

    Attributes:
        chains: The chains involved, 1-based (tuple).
        theta: The pose theta (6,) [rad], if known.
        measure: The singularity measure that fell below its tolerance (a sine or a singular value).
        tolerance: That tolerance.
    """

    fields = ("chains", "theta", "measure", "tolerance")


class InfeasibleError(GpmError):
    """No torque satisfies the constraints (motor limits, rate limits, failed motor).

    Attributes:
        result: The distribution result that was not feasible.
    """

    fields = ("result",)


class IdentificationError(GpmError, ValueError):
    """Identification data are insufficient: too few samples, no excitation, mismatched lengths.

    Attributes:
        parameters: Names of the parameters (or combinations) the data do not identify.
        condition: The condition number of the regressor, when that is what failed.
    """

    fields = ("parameters", "condition")


class DependencyError(GpmError, ImportError):
    """An optional package is needed and not installed.

    Attributes:
        package: The missing package (e.g. "matplotlib", "dask").
        extra: The extra of gpm that installs it (``pip install "gpm[extra]"``).
    """

    fields = ("package", "extra")
