"""Worker functions for the tests of :mod:`gpm.app.studies.execution`, top level in a module that
worker processes import (the tests folder is on their sys.path, as on the test run's)."""

from __future__ import annotations

import os
import sys
import time
import uuid
from pathlib import Path
from typing import Any

import numpy as np

from gpm.app.studies.execution import run_study
from gpm.app.studies.task import Task


def seeded_work(task: Task) -> dict[str, Any]:
    """Cheap and deterministic given the task: draws ``params["draws"]`` normals from the task's seed,
    sleeps ``params["sleep"]`` seconds; leaves a marker file per execution in ``params["markers"]``
    (name ``key.pid.random``) when given; raises if ``params["fail"]``, kills its process if
    ``params["crash"]``."""
    p = task.params
    if p.get("markers"):
        Path(p["markers"], f"{task.key}.{os.getpid()}.{uuid.uuid4().hex}").touch()
    if p.get("crash"):
        os._exit(3)
    if p.get("fail"):
        raise RuntimeError(f"task {task.key} was told to fail")
    rng = np.random.default_rng(task.seed)
    x = rng.standard_normal(int(p.get("draws", 3)))
    time.sleep(float(p.get("sleep", 0.002)))
    return {"x": x.tolist(), "sum": float(x.sum()), "seed": task.seed, "gain": p.get("gain", 1.0)}


def cpu_work(task: Task) -> dict[str, Any]:
    """CPU-bound (pure numpy and Python): ``params["steps"]`` steps of a 6x6 solve; another worker
    function, for the refusal of a file written by another study."""
    rng = np.random.default_rng(task.seed)
    a = rng.standard_normal((6, 6)) + 6.0 * np.eye(6)
    b = rng.standard_normal(6)
    s = 0.0
    for k in range(int(task.params["steps"])):
        x = np.linalg.solve(a, b)
        b = 0.5 * b + 0.1 * x
        s += float(x @ x) * 1e-3 + (k % 7) * 1e-9
    return {"s": s}


def study_tasks(n: int, **params: Any) -> list[Task]:
    """n tasks ``t000 ..`` of :func:`seeded_work` with the same params and a gain each."""
    return [Task(f"t{i:03d}", {**params, "gain": 0.5 * i}) for i in range(n)]


def main() -> None:
    """``python study_helpers.py OUT MARKERS N SLEEP WORKERS``: a study in its own process (the
    interrupted-study test kills it)."""
    out, markers, n, sleep, workers = sys.argv[1:6]
    run_study(
        study_tasks(int(n), sleep=float(sleep), markers=markers),
        seeded_work,
        seed=7,
        out=out,
        workers=int(workers),
        progress=None,
    )


if __name__ == "__main__":
    main()
