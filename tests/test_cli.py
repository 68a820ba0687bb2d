"""The ``gpm`` command line: JSON contracts of the issues, error exit codes, a real-log round trip.

The numbers themselves are tested where they are computed; here the command line must carry them
unchanged (e.g. the log round trip identifies the same parameters as the library call).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import controllers
import gpm
from gpm.app.cli import main
from identification import RunLog, from_log, identify_paper


def run_json(capsys: pytest.CaptureFixture[str], *argv: str) -> dict:
    assert main([*argv, "--json"]) == 0
    out = capsys.readouterr().out
    assert out.count("\n") == 1, "--json prints exactly one line: one JSON object"
    return json.loads(out)


def test_info_json(capsys):
    obj = run_json(capsys, "info")
    assert obj["nq"] == 6
    M = np.asarray(obj["mass_matrix"])
    np.testing.assert_allclose(M, M.T, rtol=0, atol=1e-15)
    assert max(abs(h) for h in obj["constraint_residual_m"]) < 1e-12


def test_track_json_keys_and_paper_order(capsys):
    pd = run_json(capsys, "track", "line-0.5", "--controller", "pd")
    apd = run_json(capsys, "track", "line-0.5", "--controller", "apd")
    assert (pd["trajectory"], pd["speed"], pd["controller"]) == ("line", 0.5, "pd")
    # Table 3's ordering: the augmented PD tracks the 0.5 m/s line better than the PD
    assert 0 < apd["rmse_mm"] < pd["rmse_mm"] < 5.0


def test_distribute_json_keys(capsys):
    obj = run_json(capsys, "distribute", "line-0.5", "--strategies", "pinv", "qp")
    rows = {r["strategy"]: r for r in obj["strategies"]}
    assert set(rows) == {"pinv", "qp"}
    for r in rows.values():
        assert len(r["rms_torque_nm"]) == 3 and len(r["peak_torque_nm"]) == 3
    # no limit is active on this line: the QP is the minimum-norm solution
    np.testing.assert_allclose(rows["qp"]["rms_torque_nm"], rows["pinv"]["rms_torque_nm"], rtol=1e-6)


@pytest.fixture(scope="module")
def reproduced() -> dict:
    """``gpm reproduce --json --no-figures`` once (about 10 s): the main job's JSON contract."""
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(io.StringIO()):
        assert main(["reproduce", "--json", "--no-figures"]) == 0
    return json.loads(buf.getvalue())


def test_reproduce_json_tracking_holds_the_four_experiments_and_the_papers_order(reproduced):
    rows = {(r["trajectory"], r["speed"], r["controller"]): r["rmse_mm"] for r in reproduced["tracking"]}
    experiments = [("line", 0.2), ("line", 0.5), ("circle", 0.2), ("circle", 0.5)]
    assert set(rows) == {(*e, c) for e in experiments for c in ("pd", "apd", "apd-qp")}
    for e in experiments:
        pd, apd, qp = (rows[(*e, c)] for c in ("pd", "apd", "apd-qp"))
        # Tables 3-4: the augmented PD beats the PD; the exact QP feed-forward is not worse than eq 32
        assert 0.0 < qp <= apd * 1.0001 and apd < pd
    # the paper's PD errors are 0.71-1.22 mm; with the same gains the simulated PD is within 2x
    paper_pd = {
        ("line", 0.2): 0.7140,
        ("line", 0.5): 1.1011,
        ("circle", 0.2): 0.7210,
        ("circle", 0.5): 1.2189,
    }
    for e, ref in paper_pd.items():
        assert 0.5 * ref < rows[(*e, "pd")] < 2.0 * ref


def test_reproduce_json_distribution_rows(reproduced):
    rows = {r["strategy"]: r for r in reproduced["distribution"]}
    assert {"paper", "pinv", "qp", "preload", "minmax"} <= set(rows)
    for r in rows.values():
        assert len(r["rms_torque_nm"]) == 3 and len(r["peak_torque_nm"]) == 3
        assert r["max_residual_nm"] >= 0.0
    # eq 32 misses the exact feed-forward equation; the exact strategies satisfy it
    assert rows["paper"]["max_residual_nm"] > 1e-3
    for name in ("pinv", "qp", "preload", "minmax"):
        assert rows[name]["max_residual_nm"] < 1e-9
    # minimum norm: no strategy that satisfies the equation has a smaller sum of squares
    energy = {k: sum(x * x for x in r["rms_torque_nm"]) for k, r in rows.items()}
    assert all(energy["pinv"] <= energy[k] * (1 + 1e-9) for k in ("qp", "preload", "minmax"))


@pytest.mark.parametrize("key", ["identification", "identification_excitation"])
def test_reproduce_json_identification_against_the_truth(reproduced, key):
    ident = reproduced[key]
    truth = ident["truth"]
    assert truth["k"] == 1481.6 and truth["fv"] == [1425.5, 2363.1, 1947.0]  # Table 2
    est = ident["paper_method"]
    assert est["k"] == pytest.approx(truth["k"], rel=0.02)
    np.testing.assert_allclose(est["fv"], truth["fv"], rtol=0.02)
    np.testing.assert_allclose(est["fs"], truth["fs"], rtol=0.05)
    np.testing.assert_allclose(est["d"], truth["d"], rtol=0.05)


def test_identify_from_a_log_file_equals_the_library(capsys, tmp_path):
    robot = gpm.Robot()
    traj = gpm.preset("circle-0.2")
    result = gpm.simulate(robot, controllers.AugmentedPD(traj, robot), traj.duration, p0=traj.p[0])
    path = RunLog.from_simulation(result).save(tmp_path / "run.csv")
    obj = run_json(capsys, "identify", "--log", str(path))
    expected = identify_paper(robot, from_log(RunLog.load(path), robot, cutoff=20.0))
    assert obj["paper_method"]["k"] == pytest.approx(expected.k, rel=1e-12)
    np.testing.assert_allclose(obj["paper_method"]["fv"], expected.fv, rtol=1e-12)
    # a real log has no truth; the estimate is still near Table 2 (velocity threshold aside)
    assert obj["paper_method"]["k"] == pytest.approx(1481.6, rel=0.05)


def test_errors_exit_2_with_the_message(capsys, tmp_path):
    assert main(["track", "line-0.5", "--controller", "apd-bogus"]) == 2
    err = capsys.readouterr().err
    assert "unknown controller 'apd-bogus'" in err and "apd-qp" in err
    assert main(["identify", "--log", str(tmp_path / "missing.csv")]) == 2
    assert "missing.csv" in capsys.readouterr().err
    assert main(["track", "line-0.5", "--nominal-mass", "-1"]) == 2
    assert "mass=-1.0" in capsys.readouterr().err


def test_jsonable_is_strict_json():
    from gpm.json_values import jsonable

    obj = {"a": np.array([1.0, np.nan]), "b": (np.float64(2.5), math.inf), 3: np.int64(4)}
    assert json.dumps(jsonable(obj), allow_nan=False) == '{"a": [1.0, null], "b": [2.5, null], "3": 4}'
    with pytest.raises(TypeError, match="not JSON serialisable: object"):
        jsonable(object())
