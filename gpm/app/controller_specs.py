"""The application's controllers by name, and a user's own: what :func:`gpm.app.experiments.track` runs.

Names (:func:`controller_names`):

- "pd": the paper's PD (eqs 29-30);
- "apd": the paper's augmented PD (eqs 31-33); "apd-<strategy>": its exact feed-forward shared by
  a strategy of :data:`controllers.STRATEGIES` ("apd-qp", ...);
- "ctc", "ctc-<strategy>": joint-space computed torque (:class:`controllers.ComputedTorque`),
  its torque shared by the strategy (default qp);
- "ctc-task", "ctc-task-<strategy>": task-space computed torque
  (:class:`controllers.TaskSpaceComputedTorque`).

A user's controller is a :class:`ControllerSpec`: a label and a factory called with the trajectory
and the nominal model, so that a comparison can rebuild it for every trajectory and every model
error (:mod:`gpm.app.controller_comparison`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from controllers import (
    PD,
    STRATEGIES,
    AugmentedPD,
    ComputedTorque,
    CTCGains,
    MotorFailure,
    PDGains,
    TaskSpaceComputedTorque,
    make_distribution,
)
from gpm import Board, Controller, Friction, InputError, PlantParams, Robot, Trajectory

Factory = Callable[[Trajectory, Robot, Board, Friction], Controller]
"""build(trajectory, robot, board, friction) -> a controller of the simulator's protocol, for the
nominal robot and friction (board units) and the plant's board."""

MODEL_BASED = {"ctc": ComputedTorque, "ctc-task": TaskSpaceComputedTorque}
"""The computed-torque families by name."""


@dataclass(frozen=True)
class ControllerSpec:
    """A user's controller for :func:`gpm.app.experiments.track` and the comparison.

    Attributes:
        label: Its name in tables and JSON (a non-empty text).
        build: :data:`Factory`, called once per run with the trajectory and the nominal model.
    """

    label: str
    build: Factory

    def __post_init__(self) -> None:
        if not isinstance(self.label, str) or not self.label:
            raise InputError(
                f"controller label must be a non-empty text, got {self.label!r}",
                name="label",
                value=self.label,
            )
        if not callable(self.build):
            raise InputError(
                f"controller {self.label!r}: build must be callable as build(trajectory, robot, board, "
                f"friction), got {self.build!r}",
                name="build",
                value=self.build,
            )


def controller_names() -> tuple[str, ...]:
    """Every controller name (module docstring)."""
    apd = [f"apd-{s}" for s in STRATEGIES]
    ctc = [f"{f}-{s}" for f in MODEL_BASED for s in STRATEGIES]
    return ("pd", "apd", *apd, *MODEL_BASED, *ctc)


def parse_controller(name: str) -> tuple[str, str | None]:
    """(family, strategy) of a controller name: ("pd", None), ("apd", None or the strategy),
    ("ctc" or "ctc-task", the strategy, default "qp"); :class:`gpm.InputError` for another."""
    if name in ("pd", "apd"):
        return name, None
    if name in MODEL_BASED:
        return name, "qp"
    for family in ("ctc-task", "ctc", "apd"):  # "ctc-task" before its prefix "ctc"
        prefix = f"{family}-"
        if isinstance(name, str) and name.startswith(prefix) and name[len(prefix) :] in STRATEGIES:
            return family, name[len(prefix) :]
    raise InputError(
        f"unknown controller {name!r}; valid: {', '.join(controller_names())}",
        name="controller",
        value=name,
        expected=f"one of {list(controller_names())}",
    )


def make_controller(
    controller: str | ControllerSpec,
    trajectory: Trajectory,
    robot: Robot,
    plant: PlantParams,
    friction: Friction,
    *,
    gains: PDGains,
    ctc_gains: CTCGains,
    failure: MotorFailure | None = None,
    lead: float = 0.0,
) -> tuple[Controller, str]:
    """The controller and its label, on the nominal ``robot`` and ``friction``, for ``plant``.

    The strategies get the plant's torque limit and the failed motor. ``gains`` are the PD's and
    the augmented PD's (board units), ``ctc_gains`` the computed torque's (SI), ``lead`` the
    augmented PD's feed-forward lead [s].

    Raises:
        InputError: an unknown name, or a failure with "pd", "apd" or a :class:`ControllerSpec`.
    """
    if isinstance(controller, ControllerSpec):
        if failure is not None:
            raise InputError(
                f"a failed motor needs a named controller with a strategy, not {controller.label!r}",
                name="controller",
                value=controller.label,
            )
        return controller.build(trajectory, robot, plant.board, friction), controller.label
    if not isinstance(controller, str):
        raise InputError(
            f"controller must be a name or a gpm.app.controller_specs.ControllerSpec, got {controller!r}",
            name="controller",
            value=controller,
        )
    family, strategy = parse_controller(controller)
    if failure is not None and strategy is None:
        raise InputError(
            f"a failed motor needs an apd-<strategy> controller, not {controller!r}",
            name="controller",
            value=controller,
        )
    board = plant.board
    dist = None
    if strategy is not None:
        limit = plant.torque_limit
        dist = make_distribution(strategy, robot, board, friction, limit=limit, failure=failure)
    if family == "pd":
        return PD(trajectory, robot, board, gains), controller
    if family == "apd":
        return AugmentedPD(trajectory, robot, board, friction, gains, dist, lead=lead), controller
    return MODEL_BASED[family](trajectory, robot, board, friction, ctc_gains, dist), controller
