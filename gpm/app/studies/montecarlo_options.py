"""What a Monte Carlo study draws and runs (:mod:`gpm.app.studies.montecarlo`): the options, the
failure law, the default controllers and encoder noise."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from controllers.strategies import CLASSES
from gpm import DAC_LIMIT, ENCODER_COUNTS, Board, InputError
from gpm.app.controller_specs import controller_names, parse_controller
from gpm.app.studies.model_error import ModelError
from gpm.validation import integer, positive

CONTROLLERS = ("pd", "apd", "apd-pinv", "apd-qp", "apd-preload", "apd-minmax")
"""The controllers of a study by default: the paper's PD and augmented PD (eq 32), and the augmented
PD with its exact feed-forward shared by each strategy (apd-paper equals apd)."""

FAILURE_CONTROLLERS = ("apd-qp", "apd-preload", "apd-minmax")
"""The default with a failed motor: the strategies that model one (pd, apd, pinv cannot)."""

ENCODER_NOISE = 2.0 * math.pi / ENCODER_COUNTS
"""Default encoder noise: one count of the 17-bit encoders rms [rad] (4.8e-5 rad)."""


@dataclass(frozen=True)
class FailureLaw:
    """Which motor fails in each sample, and when.

    Attributes:
        motor: The failed motor, 1-based (the paper's 1, 2, 3); None: drawn with equal
            probability among the three in each sample.
        start: Earliest failure time [s] (>= 0).
        end: Latest failure time [s] (None: the trajectory's end); the time is uniform on
            [start, end], fixed if they are equal.
    """

    motor: int | None = None
    start: float = 0.0
    end: float | None = None

    def __post_init__(self) -> None:
        if self.motor is not None:
            motor = integer("failed motor", self.motor, minimum=1)
            if motor > 3:
                raise InputError(
                    f"failed motor={motor} must be 1, 2 or 3 (or None: drawn per sample)",
                    name="motor",
                    value=motor,
                    expected="1, 2, 3 or None",
                )
        object.__setattr__(self, "start", positive("failure start", self.start, "s", allow_zero=True))
        if self.end is not None:
            end = positive("failure end", self.end, "s", allow_zero=True)
            if end < self.start:
                raise InputError(
                    f"failure window [{self.start:g}, {end:g}] s: the end must not precede the start",
                    name="end",
                    value=end,
                    expected=f">= {self.start:g} s",
                )
            object.__setattr__(self, "end", end)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: ``motor`` (1-based or null), ``start_s``, ``end_s`` (null: the trajectory's end)."""
        return {"motor": self.motor, "start_s": self.start, "end_s": self.end}


@dataclass(frozen=True)
class MonteCarloOptions:
    """What a Monte Carlo study draws and runs (module docstring).

    Attributes:
        samples: Number of samples N (each runs every controller).
        controllers: Controller names (:func:`gpm.app.controller_specs.controller_names`); None:
            :data:`CONTROLLERS`, or :data:`FAILURE_CONTROLLERS` with a failure.
        error: The controllers' model error (default: 5 % masses, inertias, COM, 10 % friction).
        encoder_noise: Encoder noise before quantization [rad rms] (default one count, 0: none).
        failure: A failed motor per sample (None: none).
        torque_limit: Motor torque limit [N m] of the plant and the strategies (None: the DAC's,
            22.1 N m).
    """

    samples: int = 100
    controllers: tuple[str, ...] | None = None
    error: ModelError = field(default_factory=ModelError)
    encoder_noise: float = ENCODER_NOISE
    failure: FailureLaw | None = None
    torque_limit: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "samples", integer("samples", self.samples, minimum=1))
        object.__setattr__(
            self, "encoder_noise", positive("encoder noise", self.encoder_noise, "rad", allow_zero=True)
        )
        if not isinstance(self.error, ModelError):
            raise InputError(
                f"error must be a gpm.app.studies.model_error.ModelError, got {self.error!r}",
                name="error",
                value=self.error,
            )
        if self.failure is not None and not isinstance(self.failure, FailureLaw):
            raise InputError(
                f"failure must be a FailureLaw or None, got {self.failure!r}",
                name="failure",
                value=self.failure,
            )
        if self.torque_limit is not None:
            top = Board().torque_limit(DAC_LIMIT)
            limit = positive("torque limit", self.torque_limit, "N m")
            if limit > top:
                raise InputError(
                    f"torque limit={limit:g} N m must be in (0, {top:.4g}] N m (the 16-bit DAC's)",
                    name="torque_limit",
                    value=limit,
                    expected=f"(0, {top:.4g}] N m",
                )
            object.__setattr__(self, "torque_limit", limit)
        names = self.controllers
        if names is None:
            names = CONTROLLERS if self.failure is None else FAILURE_CONTROLLERS
        if isinstance(names, str) or not names:
            raise InputError(
                f"controllers must be a non-empty sequence of names, got {names!r}",
                name="controllers",
                value=names,
                expected=f"names of {list(controller_names())}",
            )
        names = tuple(names)
        if len(set(names)) != len(names):
            raise InputError(f"controllers must differ, got {list(names)}", name="controllers", value=names)
        for name in names:
            _, strategy = parse_controller(name)
            if self.failure is not None and (strategy is None or not CLASSES[strategy].honours_failure):
                raise InputError(
                    f"controller {name!r} does not model a failed motor; with a failure use "
                    f"{', '.join(FAILURE_CONTROLLERS)} (or ctc[-task]-<qp|preload|minmax>)",
                    name="controllers",
                    value=name,
                    expected="a controller whose strategy honours a failure",
                )
        object.__setattr__(self, "controllers", names)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: every field (``error`` and ``failure`` as dicts, limits in N m, noise in rad)."""
        return {
            "samples": self.samples,
            "controllers": list(self.controllers or ()),
            "error": self.error.as_dict(),
            "encoder_noise_rad": self.encoder_noise,
            "failure": None if self.failure is None else self.failure.as_dict(),
            "torque_limit_nm": self.torque_limit,
        }
