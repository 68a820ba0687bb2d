"""The project's one exception hierarchy.

Every error raised on purpose by :mod:`gpm`, :mod:`controllers` or :mod:`identification`
derives from :class:`GpmError`, so ``except gpm.GpmError`` catches them all. Errors caused by
bad values also derive from :class:`ValueError`, so ordinary input validation code keeps working.
"""

from __future__ import annotations


class GpmError(Exception):
    """Base class of every error raised on purpose by the project."""


class InputError(GpmError, ValueError):
    """An argument has the wrong shape, type, or contains NaN or inf."""


class ParameterError(GpmError, ValueError):
    """A physical parameter record is invalid (negative mass, zero length, ...)."""


class WorkspaceError(GpmError, ValueError):
    """A point or trajectory is outside the reach of at least one chain."""


class SingularityError(GpmError, ValueError):
    """A pose is at, or numerically near, a kinematic singularity."""


class InfeasibleError(GpmError):
    """No torque satisfies the constraints (motor limits, rate limits, failed motor)."""


class IdentificationError(GpmError, ValueError):
    """Identification data are insufficient: too few samples, no excitation, mismatched lengths."""
