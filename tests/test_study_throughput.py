"""Smoke test of the study-throughput benchmark (gpm.app.bench.study_throughput): it runs on every
local backend and reports each; no timing is asserted (speed is reported, not tested)."""

from __future__ import annotations

import math

from gpm.app.bench.study_throughput import LOCAL, LOCAL_COLD, SERIAL, measure


def test_the_benchmark_measures_every_local_backend() -> None:
    result = measure(4, 1, trajectory="line:0.2,0.25,0.26,0.25,0.3,6", controller="apd-qp", dask=False)
    assert list(result.samples) == [SERIAL, LOCAL, LOCAL_COLD]
    for name in result.samples:
        assert result.throughput(name) > 0 and math.isfinite(result.efficiency(name))
    assert result.efficiency(SERIAL) == 1.0
    text = result.table()
    assert all(name in text for name in result.samples) and "runs/s" in text
    assert set(result.as_dict()["backends"]) == set(result.samples)
