"""One unit of a study (:class:`Task`) and its seed (:func:`derive_seed`).

Seeds. Task i of a study whose root seed is ``root`` gets ``derive_seed(root, i)`` unless it
carries its own: the first 63 bits of ``numpy.random.SeedSequence(root, spawn_key=(i,))``, which
is exactly the i-th child of ``SeedSequence(root).spawn(n)`` for any n, computed without state. It
depends on the root and the index only, not on the number of workers, the backend, the worker that
runs it or the order in which tasks finish; tasks appended to the list later get new indices and
leave the seeds of the others unchanged.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from gpm import InputError

SEED_BOUND = 2**63
"""Seeds are ints in [0, SEED_BOUND): they fit a signed 64-bit integer wherever a row goes."""


def dumps(obj: Any) -> str:
    """Compact strict JSON (no NaN), ASCII: the form of every line of a study's file."""
    return json.dumps(obj, allow_nan=False, separators=(",", ":"))


@dataclass(frozen=True)
class Task:
    """One independent unit of a study.

    Attributes:
        key: Stable, unique name of the task in its study (``"mc-0017"``); the output file and
            resume go by it.
        params: What the worker needs, as a small JSON object (numbers, strings, lists, dicts; no
            NaN); written with every row, so the file alone tells what each row is. Kept as the
            file holds it (tuples become lists), in a copy of its own.
        seed: Seed of all the task's randomness, an int in [0, 2**63). ``None`` (the usual case):
            :func:`gpm.app.studies.execution.run_study` sets it to ``derive_seed(root, index)``
            before calling the worker, which therefore always sees an int.

    Raises:
        gpm.InputError: empty key, params not a JSON object, bad seed.
    """

    key: str
    params: Mapping[str, Any] = field(default_factory=dict, hash=False)
    seed: int | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.key, str) or not self.key:
            raise InputError(
                f"Task key must be a non-empty string, got {self.key!r}",
                name="key",
                value=self.key,
                expected="a non-empty string",
            )
        if not isinstance(self.params, Mapping):
            raise InputError(
                f"task {self.key!r}: params must be a mapping, got {type(self.params).__name__}",
                name="params",
                value=self.params,
                expected="a JSON object (dict)",
            )
        try:
            params = json.loads(dumps(dict(self.params)))
        except (TypeError, ValueError) as exc:
            raise InputError(
                f"task {self.key!r}: params are not plain JSON ({exc})",
                name="params",
                value=self.params,
                expected="numbers, strings, lists and dicts; no NaN, no arrays",
            ) from None
        object.__setattr__(self, "params", params)
        if self.seed is not None:
            if (
                isinstance(self.seed, bool)
                or not isinstance(self.seed, int | np.integer)
                or not 0 <= self.seed < SEED_BOUND
            ):
                raise InputError(
                    f"task {self.key!r}: seed={self.seed!r} must be None or an int in [0, 2**63)",
                    name="seed",
                    value=self.seed,
                    expected="None or an int in [0, 2**63)",
                )
            object.__setattr__(self, "seed", int(self.seed))


def derive_seed(root: int, index: int) -> int:
    """The seed of task ``index`` of a study whose root seed is ``root`` (module docstring).

    ``SeedSequence(root, spawn_key=(index,))`` is the index-th child of
    ``SeedSequence(root).spawn(n)`` for every n > index; its first 64-bit word, shifted to 63 bits,
    is the seed.

    Args:
        root: Root seed of the study, int >= 0.
        index: Index of the task in the study's task list, int >= 0.

    Returns:
        An int in [0, 2**63).
    """
    state = np.random.SeedSequence(root, spawn_key=(index,)).generate_state(1, np.uint64)[0]
    return int(state) >> 1
