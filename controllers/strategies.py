"""The distribution strategies by name: :data:`STRATEGIES` and :func:`make_distribution`."""

from __future__ import annotations

import inspect

import numpy.typing as npt

from controllers.distribution import Distribution, MotorFailure
from controllers.minmax import MinMaxDistribution
from controllers.paper_distribution import PaperDistribution
from controllers.pinv import PinvDistribution
from controllers.preload import PreloadDistribution
from controllers.qp import QPDistribution
from gpm import Board, Friction, InputError, Robot
from gpm.validation import shown

CLASSES: dict[str, type[Distribution]] = {
    "paper": PaperDistribution,
    "pinv": PinvDistribution,
    "qp": QPDistribution,
    "preload": PreloadDistribution,
    "minmax": MinMaxDistribution,
}
"""Strategy name -> class (each class's ``name`` is its key)."""

STRATEGIES = tuple(CLASSES)
"""The strategies' names: paper (eq 32), pinv, qp, preload, minmax."""


def options_of(name: str) -> tuple[str, ...]:
    """The keyword options a strategy's constructor takes (after robot, board, friction)."""
    params = inspect.signature(CLASSES[name]).parameters.values()
    return tuple(p.name for p in params if p.kind is inspect.Parameter.KEYWORD_ONLY)


def make_distribution(
    name: str,
    robot: Robot,
    board: Board | None = None,
    friction: Friction | None = None,
    *,
    limit: npt.ArrayLike | None = None,
    failure: MotorFailure | None = None,
    **options: object,
) -> Distribution:
    """A strategy by name (one of :data:`STRATEGIES`) on the nominal model.

    Args:
        name: The strategy.
        robot, board, friction: The nominal model (:class:`controllers.distribution.Distribution`).
        limit: Motor torque limits [N m], scalar or (3,) (default: the DAC's).
        failure: A failed motor (qp, preload and minmax honour one).
        **options: The strategy's own keyword options (:func:`options_of`), e.g. ``rate_limit``,
            ``weights``, ``margin``, ``solver``; one it does not take is refused by name.

    Raises:
        InputError: unknown strategy, an option it does not take, or a bad value.
    """
    if not isinstance(name, str) or name not in CLASSES:
        raise InputError(
            f"unknown distribution strategy {name!r}; valid: {', '.join(STRATEGIES)}",
            name="strategy",
            value=name,
            expected=f"one of {list(STRATEGIES)}",
        )
    valid = options_of(name)
    unknown = sorted(set(options) - set(valid))
    if unknown:
        raise InputError(
            f"strategy {name!r} takes no option {', '.join(map(repr, unknown))}; "
            f"its options: {', '.join(valid)}",
            name=unknown[0],
            value=options[unknown[0]],
            expected=f"one of {list(valid)}",
        )
    kwargs = {k: v for k, v in (("limit", limit), ("failure", failure)) if v is not None}
    return CLASSES[name](robot, board, friction, **kwargs, **options)  # type: ignore[arg-type]


def resolve_distribution(
    distribution: str | Distribution, robot: Robot, board: Board, friction: Friction
) -> Distribution:
    """A strategy by name (built with its defaults), or a given one if it works on the same robot,
    board and friction (the controller's nominal model), else :class:`gpm.InputError`."""
    if isinstance(distribution, str):
        return make_distribution(distribution, robot, board, friction)
    if not isinstance(distribution, Distribution):
        raise InputError(
            f"distribution must be a strategy name or a controllers.Distribution, got {shown(distribution)}",
            name="distribution",
            value=distribution,
        )
    ff = distribution.feedforward
    if ff.robot is not robot or ff.board != board or ff.friction_model != friction:
        raise InputError(
            "a Distribution given to a controller must use the controller's robot, board and friction",
            name="distribution",
            value=distribution,
        )
    return distribution
