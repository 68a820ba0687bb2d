"""Plain JSON values for the records' ``as_dict()`` and the command line's ``--json``."""

from __future__ import annotations

import math
from enum import Enum
from typing import Any

import numpy as np


def jsonable(x: Any) -> Any:
    """x with arrays as lists, tuples as lists, numpy scalars as Python numbers and nan/inf as
    None (null), recursively, so that ``json.dumps(..., allow_nan=False)`` is strict JSON.

    Raises:
        TypeError: an object that has no JSON form (named).
    """
    if isinstance(x, Enum):
        return jsonable(x.value)
    if isinstance(x, dict):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return jsonable(x.tolist())
    if isinstance(x, np.generic):
        return jsonable(x.item())
    if isinstance(x, float):
        return x if math.isfinite(x) else None
    if x is None or isinstance(x, str | int | bool):
        return x
    raise TypeError(f"not JSON serialisable: {type(x).__name__}")
