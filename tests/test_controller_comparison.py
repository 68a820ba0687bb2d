"""The controller comparison (gpm.app.controller_comparison, ``gpm compare``) and ``gpm track`` with
the computed torque: rows equal separate ``track`` runs, a user's own controller is rebuilt on
every model, the JSON contract.

A short line (0.15 s, 75 control periods) keeps every run fast. Runs are deterministic (same seed,
no noise), so a row and its separate run agree exactly; the integral of tau^2 is checked against
the run's RMS torques, a separate computation (N T sum_i rms_i^2), to round-off.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from PIL import Image

import controllers
import gpm
from controllers import NOMINAL, PD, NominalModel
from gpm import InputError
from gpm.app.cli import main
from gpm.app.controller_comparison import compare_controllers
from gpm.app.controller_specs import ControllerSpec
from gpm.app.experiments import track

SHORT = "line:0.2,0.25,0.23,0.25,0.3,6"  # 30 mm at 0.3 m/s, 6 m/s^2: 0.15 s


@pytest.fixture(scope="module")
def comparison():
    return compare_controllers([SHORT], ("pd", "apd-qp", "ctc", "ctc-task"), mismatches=(0.0, 0.05, 0.2))


def test_rows_equal_separate_track_runs(comparison):
    assert [r.controller for r in comparison.rows] == ["pd", "apd-qp", "ctc", "ctc-task"]
    for row in comparison.rows:
        run = track(SHORT, row.controller)
        assert row.trajectory == SHORT
        assert (row.rmse_mm, row.max_error_mm, row.peak_torque_nm) == (
            run.rmse_mm,
            run.max_error_m * 1e3,
            run.peak_torque_nm,
        )
        heavy = track(SHORT, row.controller, nominal=NominalModel(1.2, 1.2, NOMINAL.com, NOMINAL.friction))
        assert row.sensitivity[0.2] == heavy.rmse_m
        assert row.sensitivity[0.05] == run.rmse_m  # NOMINAL is the 5 % mismatch: its own run
        n = len(run.result.t) - 1  # applied commands
        expected = n * 0.002 * float(np.sum(np.square(run.rms_torque_nm)))
        np.testing.assert_allclose(row.tau_squared_integral, expected, rtol=1e-12)


def test_model_based_controllers_track_better_than_the_pd_and_ignore_no_model_error(comparison):
    pd, ctc = comparison.row("pd", SHORT), comparison.row("ctc", SHORT)
    assert ctc.rmse_mm < 0.25 * pd.rmse_mm
    assert len(set(pd.sensitivity.values())) == 1  # the PD has no model
    assert len(set(ctc.sensitivity.values())) == 3


def test_a_users_controller_object_is_rebuilt_on_every_model():
    """A controller written by a user (SI PD through gpm.Board), given as a factory: called for
    the main run and once per mismatch, with the nominal robot of that mismatch."""
    built = []

    class Stiff:
        """tau = K (theta_d - theta_a) [N m] about the first reference point, as board counts."""

        def __init__(self, trajectory, robot, board, friction):
            self.target = robot.inverse_kinematics(trajectory.p[0])[:3]
            self.board = board
            built.append(robot.params.links_a[0].mass)

        def __call__(self, t, theta_a):
            return self.board.to_command(50.0 * (self.target - theta_a))

    spec = ControllerSpec("stiff", Stiff)
    c = compare_controllers([SHORT], [spec, "ctc"], mismatches=(0.0, 0.1))
    row = c.row("stiff", SHORT)
    assert np.isfinite(row.rmse_mm) and row.rmse_mm > 1.0  # it holds the start: the line's 30 mm
    m = gpm.GPM2002.links_a[0].mass
    np.testing.assert_allclose(built, [1.05 * m, 1.0 * m, 1.1 * m], rtol=1e-12)
    assert track(SHORT, spec).rmse_mm == row.rmse_mm
    with pytest.raises(InputError, match="failed motor"):
        track(SHORT, spec, failure=controllers.MotorFailure(0, 0.1))


def test_a_library_controller_class_is_a_factory_too():
    spec = ControllerSpec("my-pd", lambda traj, robot, board, friction: PD(traj, robot, board))
    assert track(SHORT, spec).rmse_mm == track(SHORT, "pd").rmse_mm


def test_bad_comparisons_are_refused():
    with pytest.raises(InputError, match="labels must differ"):
        compare_controllers([SHORT], ["pd", "pd"])
    with pytest.raises(InputError, match="mismatch"):
        compare_controllers([SHORT], ["pd"], mismatches=(1.5,))
    with pytest.raises(InputError, match="at least one"):
        compare_controllers([], ["pd"])
    with pytest.raises(InputError, match="unknown controller 'ctc-bogus'"):
        compare_controllers([SHORT], ["ctc-bogus"])
    with pytest.raises(InputError, match="label"):
        ControllerSpec("", PD)


def run_json(capsys, *argv):
    assert main([*argv, "--json"]) == 0
    out = capsys.readouterr().out
    assert out.count("\n") == 1
    return json.loads(out)


def test_compare_cli_json_rows_and_figure(capsys, tmp_path):
    obj = run_json(
        capsys, "compare", SHORT, "--controllers", "pd", "ctc", "--mismatches", "0", "--out", str(tmp_path)
    )
    rows = obj["rows"]
    assert [r["controller"] for r in rows] == ["pd", "ctc"]
    for r in rows:
        assert {"controller", "trajectory", "rmse_mm", "max_error_mm", "peak_torque_nm"} <= set(r)
        assert r["trajectory"] == SHORT and len(r["peak_torque_nm"]) == 3
        assert set(r["sensitivity_rmse_mm"]) == {"0"}
        assert r["rmse_mm"] == pytest.approx(track(SHORT, r["controller"]).rmse_mm, rel=1e-12)
    (png,) = obj["figures"]
    with Image.open(png) as im:
        assert im.format == "PNG" and im.size[0] > 500


def test_track_cli_runs_the_computed_torque(capsys):
    for name in ("ctc", "ctc-task", "ctc-minmax"):
        obj = run_json(capsys, "track", SHORT, "--controller", name)
        assert obj["controller"] == name
        assert obj["rmse_mm"] == pytest.approx(track(SHORT, name).rmse_mm, rel=1e-12)
        assert obj["statuses"] == {"optimal": 76}  # 75 periods and the final sample


def test_compare_cli_errors_exit_2(capsys):
    assert main(["compare", SHORT, "--controllers", "ctc-bogus"]) == 2
    assert "unknown controller 'ctc-bogus'" in capsys.readouterr().err
    assert main(["compare", SHORT, "--mismatches", "150"]) == 2
    assert "mismatch" in capsys.readouterr().err
