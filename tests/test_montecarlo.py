"""Monte Carlo robustness (gpm.app.studies.montecarlo): identical rows on every backend, statistics
equal to a direct numpy computation from the per-run rows, a killed study resumed without
recomputing, the sampled model against its stated law, the command line.

The runs are short (a 6 cm line at 0.3 m/s: 0.33 s of motion, a few tens of milliseconds each) and
few (3 samples x 3 controllers): what is tested is the study, not the controllers.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import re
import signal
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

import gpm
from gpm.app.cli import main
from gpm.app.studies.errors import StudyMismatchError
from gpm.app.studies.model_error import ModelError, sample_model
from gpm.app.studies.montecarlo import FailureLaw, MonteCarloOptions, montecarlo
from gpm.app.studies.task import derive_seed

SPEC = "line:0.2,0.25,0.26,0.25,0.3,6"
LIMITED = MonteCarloOptions(samples=3, controllers=("pd", "apd-qp", "apd-minmax"), torque_limit=4.4)
"""A torque limit within the spread of the runs' peak torques: some runs infeasible, some not."""


@pytest.fixture(scope="module")
def serial():
    return montecarlo(SPEC, LIMITED, seed=5, workers=1, progress=None)


def test_rows_are_bit_identical_on_every_backend(serial, dask_client) -> None:
    two = montecarlo(SPEC, LIMITED, seed=5, workers=2, progress=None)
    dask = montecarlo(SPEC, LIMITED, seed=5, scheduler=dask_client, progress=None)
    for other in (two, dask):
        assert json.dumps(other.rows()) == json.dumps(serial.rows())
        assert json.dumps(other.runs) == json.dumps(serial.runs)
    assert [r["strategy"] for r in serial.rows()] == ["pd", "apd-qp", "apd-minmax"]
    fractions = [r["infeasible_fraction"] for r in serial.rows()]
    assert any(f > 0 for f in fractions) and any(f < 1 for f in fractions)  # the limit binds, in part
    another = montecarlo(SPEC, LIMITED, seed=6, workers=1, progress=None)
    assert another.rows() != serial.rows()  # the root seed matters


def test_statistics_equal_numpy_on_the_per_run_rows(serial) -> None:
    for row in serial.rows():
        runs = [r for r in serial.runs if r["controller"] == row["strategy"]]
        assert row["n"] == len(runs) == LIMITED.samples
        for key in ("rmse_mm", "max_error_mm", "peak_torque_nm", "tau_squared_n2m2s"):
            v = np.array([r[key] for r in runs])
            mean, std = v.mean(), v.std(ddof=1)
            half = stats.t.ppf(0.975, len(v) - 1) * std / math.sqrt(len(v))
            assert row[f"{key}_mean"] == pytest.approx(mean, rel=1e-14)
            assert row[f"{key}_std"] == pytest.approx(std, rel=1e-12)
            assert row[f"{key}_ci95"] == pytest.approx([mean - half, mean + half], rel=1e-12)
        assert row["infeasible_fraction"] == np.mean([r["infeasible"] for r in runs])
        assert row["saturated_fraction"] == np.mean([r["saturated_steps"] > 0 for r in runs])
        assert row["unsolved_fraction"] == np.mean([r["infeasible_steps"] > 0 for r in runs])
    for r in serial.runs:  # infeasible: some step saturated or found no torque within the limits
        assert r["infeasible"] == (r["saturated_steps"] + r["infeasible_steps"] > 0)
        assert r["peak_torque_nm"] <= LIMITED.torque_limit + 1e-9  # the plant's limit


def test_samples_are_paired_and_drawn_from_the_sample_seed() -> None:
    """Every controller of a sample sees the same failure, drawn from the sample's seed by the
    stated law (second stream of SeedSequence(seed).spawn(3): the motor, then a uniform time)."""
    options = MonteCarloOptions(
        samples=3, controllers=("apd-qp", "apd-minmax"), failure=FailureLaw(None, 0.1, 0.2)
    )
    result = montecarlo(SPEC, options, seed=9, workers=1, progress=None)
    for s in range(3):
        rng = np.random.default_rng(np.random.SeedSequence(derive_seed(9, s)).spawn(3)[1])
        motor, when = int(rng.integers(3)) + 1, float(rng.uniform(0.1, 0.2))
        runs = [r for r in result.runs if r["sample"] == s]
        assert [r["failure"] for r in runs] == [{"motor": motor, "time_s": when}] * 2
    more = montecarlo(SPEC, replace(options, samples=4), seed=9, workers=1, progress=None)
    assert more.runs[:6] == result.runs  # a sample's draws do not depend on the sample count


def test_the_sampled_model_follows_its_law() -> None:
    """Per-link and per-joint factors: mean 1, standard deviation sigma, |Z| <= 3 (normal) or
    uniform of the same deviation; the nominal robot's links are the truth's times the factors."""
    error = ModelError(mass=0.05, inertia=0.08, com=0.02, friction=0.1)
    rng = np.random.default_rng(0)
    draws = [sample_model(error, rng) for _ in range(4000)]
    for name, sigma in (("mass", 0.05), ("inertia", 0.08), ("com", 0.02), ("fv", 0.1), ("d", 0.1)):
        f = np.array([getattr(d, name) for d in draws])  # (4000, 6 or 3)
        assert np.abs(f.mean(axis=0) - 1).max() < 4 * sigma / math.sqrt(4000)
        assert np.abs(f.std(axis=0) / sigma - 0.9866).max() < 0.05  # truncated at 3: std 0.9866 sigma
        assert np.abs(f - 1).max() <= 3 * sigma + 1e-12
    uniform = [sample_model(replace(error, law="uniform"), rng).mass for _ in range(4000)]
    assert np.abs(np.array(uniform) - 1).max() <= math.sqrt(3) * 0.05 + 1e-12
    truth, model = gpm.Robot(), draws[0]
    nominal = model.robot(truth)
    links = (*nominal.params.links_a, *nominal.params.links_b)
    true = (*truth.params.links_a, *truth.params.links_b)
    for i, (a, b) in enumerate(zip(links, true, strict=True)):
        assert (a.mass, a.inertia, a.com) == pytest.approx(
            (b.mass * model.mass[i], b.inertia * model.inertia[i], b.com * model.com[i]), rel=1e-12
        )
    assert nominal.params.base == truth.params.base
    friction = model.friction_of(gpm.TABLE2)
    assert friction.fs == pytest.approx(np.multiply(gpm.TABLE2.fs, model.fs), rel=1e-12)
    with pytest.raises(gpm.InputError, match=r"mass error=0\.4 must be in \[0, 0\.333333\)"):
        ModelError(mass=0.4)


def test_bad_options_are_refused_by_name() -> None:
    with pytest.raises(gpm.InputError, match="samples=0 must be an integer >= 1"):
        MonteCarloOptions(samples=0)
    with pytest.raises(gpm.InputError, match=r"torque limit=30 N m must be in \(0, 22\.1"):
        MonteCarloOptions(torque_limit=30.0)
    with pytest.raises(gpm.InputError, match="'pd' does not model a failed motor"):
        MonteCarloOptions(controllers=("pd",), failure=FailureLaw(1))
    with pytest.raises(gpm.InputError, match="unknown controller 'apd-magic'"):
        MonteCarloOptions(controllers=("apd-magic",))
    with pytest.raises(gpm.InputError, match=r"failure window \[0, 5\] s must lie within the trajectory's"):
        montecarlo(SPEC, MonteCarloOptions(failure=FailureLaw(1, 0.0, 5.0)), progress=None)
    with pytest.raises(gpm.WorkspaceError):
        montecarlo("line:0.2,0.25,0.9,0.25", progress=None)


# ------------------------------------------------------------------------------ interrupted study
def _lines(path: Path) -> list[bytes]:
    return [line for line in path.read_bytes().split(b"\n")[1:] if line]


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="kill -9 of a process group")
def test_a_killed_study_resumes_without_recomputing(tmp_path: Path) -> None:
    options = MonteCarloOptions(samples=8, controllers=("pd", "apd-qp", "apd-minmax"))
    out = tmp_path / "study"
    runs = out / "runs.jsonl"
    cmd = [sys.executable, "-m", "gpm", "study", "montecarlo", SPEC, "--samples", "8", "--seed", "3"]
    cmd += ["--controllers", *options.controllers, "--workers", "2", "--out", str(out)]
    proc = subprocess.Popen(cmd, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 60
        while not runs.exists() or len(_lines(runs)) < 5:
            assert proc.poll() is None and time.monotonic() < deadline, "the study did not write runs"
            time.sleep(0.01)
        os.killpg(proc.pid, signal.SIGKILL)  # the study and its workers, at once
        proc.wait(10)
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
    before = runs.read_bytes()
    written = _lines(runs)
    assert 5 <= len(written) < 24, "the study finished before it was killed: make it longer"

    seen = []
    resumed = montecarlo(SPEC, options, seed=3, out=runs, workers=2, progress=seen.append)
    after = runs.read_bytes()
    whole = before[: before.rfind(b"\n") + 1]  # a torn last line is dropped
    assert after.startswith(whole)  # the finished runs' records are kept as they were ...
    keys = [json.loads(line)["key"] for line in _lines(runs)]
    assert sorted(keys) == sorted(set(keys)) and len(keys) == 24  # ... and none was run again
    finished = len(whole.split(b"\n")) - 2  # the header and the empty tail
    assert {p.resumed for p in seen} == {finished} and len(seen) == 24 - finished

    uninterrupted = montecarlo(SPEC, options, seed=3, workers=1, progress=None)
    assert json.dumps(resumed.rows()) == json.dumps(uninterrupted.rows())
    assert json.dumps(resumed.runs) == json.dumps(uninterrupted.runs)
    with pytest.raises(StudyMismatchError, match="holds another study"):  # same file, other seed
        montecarlo(SPEC, options, seed=4, out=runs, workers=1, progress=None)


# ------------------------------------------------------------------------------ command line
def test_cli_montecarlo_json_and_files(tmp_path: Path, capsys) -> None:
    args = ["study", "montecarlo", SPEC, "--samples", "2", "--controllers", "apd", "apd-qp", "--workers", "1"]
    assert main([*args, "--json", "--out", str(tmp_path)]) == 0
    obj = json.loads(capsys.readouterr().out)
    for row in obj["rows"]:
        assert {"strategy", "n", "rmse_mm_mean", "rmse_mm_std", "rmse_mm_ci95", "peak_torque_nm_mean"} <= set(
            row
        )
        assert "infeasible_fraction" in row and len(row["rmse_mm_ci95"]) == 2 and row["n"] == 2
    names = sorted(Path(p).name for p in obj["files"])
    assert names == ["montecarlo.json", "montecarlo.npz", "montecarlo.png", "runs.jsonl"]
    arrays = np.load(tmp_path / "montecarlo.npz")
    np.testing.assert_array_equal(arrays["rmse_mm"][1], [r["rmse_mm"] for r in obj_runs(tmp_path, "apd-qp")])
    assert main(args) == 0  # without --json: the table
    assert "apd-qp" in capsys.readouterr().out


def obj_runs(directory: Path, controller: str) -> list[dict]:
    runs = json.loads((directory / "montecarlo.json").read_text())["runs"]
    return [r for r in runs if r["controller"] == controller]


def test_cli_refuses_bad_input_before_any_work(tmp_path: Path, capsys) -> None:
    afile = tmp_path / "a-file"
    afile.write_text("")
    cases = [
        (["--out", str(afile)], "is an existing file, not a directory"),
        (["--samples", "0"], "samples=0 must be an integer >= 1"),
        (["--mass-error", "50"], r"--mass-error=50.0 % must be in \[0, 33.3333\)"),
        (["--friction-error", "-1"], r"--friction-error=-1.0 % must be in \[0, 33.3333\)"),
        (["--fail-motor", "2", "--controllers", "pd"], "'pd' does not model a failed motor"),
        (["--fail-time", "0.1", "0.2", "0.3"], "--fail-time takes one time or a window"),
        (["--workers", "2", "--scheduler", "tcp://127.0.0.1:1"], "not both"),
        (["--workers", "0"], "workers=0 must be an integer >= 1"),
    ]
    for extra, message in cases:
        assert main(["study", "montecarlo", SPEC, "--json", *extra]) == 2
        obj = json.loads(capsys.readouterr().out)
        assert obj["kind"] == "InputError" and re.search(message, obj["error"]), (extra, obj)
    assert list(tmp_path.iterdir()) == [afile]  # nothing written


def test_cli_map(tmp_path: Path, capsys) -> None:
    assert main(["study", "map", "--step", "0.02", "--json", "--out", str(tmp_path)]) == 0
    obj = json.loads(capsys.readouterr().out)
    assert obj["valid_points"] > 50 and obj["grid"][0] * obj["grid"][1] > obj["valid_points"]
    assert [f["motor"] for f in obj["failure"]] == [1, 2, 3]
    assert all(f["ratio_median"] >= 1.0 for f in obj["failure"])  # two motors never need less
    names = {Path(p).name for p in obj["files"]}
    assert {"maps.npz", "maps.json", "map-failed_peak.png", "map-minmax_peak.png"} <= names
    assert main(["study", "map", "--step", "-1", "--json"]) == 2
    assert "step" in json.loads(capsys.readouterr().out)["error"]
