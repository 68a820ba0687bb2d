"""Bad input, as a new user would give it: every case raises the project's error naming the value
and the valid range (or, on the command line, ``gpm: error: ...`` and exit status 2, with a JSON
error object under ``--json``), never a dependency's traceback or a silent number."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import controllers
import gpm
import identification as ident
from gpm.app.cli import main

ROBOT = gpm.Robot()
P = (0.2165, 0.25)


def theta_at(p=P):
    return ROBOT.inverse_kinematics(p)


@pytest.mark.parametrize(
    ("make", "error", "match"),
    [
        (
            lambda: gpm.RobotParams(length="0.244"),
            gpm.ParameterError,
            r"length must be a number \[m\], got '0\.244'",
        ),
        (
            lambda: controllers.PDGains(kp="8e5"),
            gpm.ParameterError,
            r"PD gain kp must be a number \[counts/rad\]",
        ),
        (lambda: gpm.Board(k="1481.6"), gpm.ParameterError, r"board k must be a number \[counts/\(N m\)\]"),
        (
            lambda: controllers.make_distribution("qp", ROBOT, limit="big"),
            gpm.InputError,
            r"limit must be numeric",
        ),
        (
            lambda: controllers.make_distribution("qp", ROBOT, weights="I"),
            gpm.InputError,
            r"weights='I' must be 3",
        ),
        (
            lambda: controllers.AugmentedPD(gpm.preset("line-0.2"), ROBOT, lead="x"),
            gpm.InputError,
            r"lead must be a",
        ),
        (lambda: gpm.Robot(singular_tol="x"), gpm.InputError, r"singular_tol must be a number"),
        (
            lambda: controllers.make_distribution("qp", ROBOT, singular_tol="x"),
            gpm.InputError,
            r"singular_tol must",
        ),
        (
            lambda: controllers.MotorFailure(0, "1"),
            gpm.InputError,
            r"failure time must be a number \[s\], got '1'",
        ),
        (
            lambda: controllers.MotorFailure(1.0),
            gpm.InputError,
            r"failure motor \(0-based\)=1\.0 must be an integer",
        ),
        (
            lambda: controllers.MotorFailure(True),
            gpm.InputError,
            r"failure motor \(0-based\)=True must be an integer",
        ),
        (lambda: controllers.MotorFailure(3), gpm.InputError, r"failure motor=3 must be 0, 1 or 2"),
        (lambda: gpm.preset(["circle-0.2"]), gpm.InputError, r"unknown trajectory preset \['circle-0\.2'\]"),
        (
            lambda: gpm.circle(laps=1e9),
            gpm.InputError,
            r"trajectory samples=\d+ samples is above the largest",
        ),
        (lambda: gpm.line(vmax="fast"), gpm.InputError, r"vmax must be a number \[m/s\], got 'fast'"),
        (
            lambda: gpm.RobotParams(base=((0.0, 0.25), (0.0, 0.25), (0.433, 0.5))),
            gpm.ParameterError,
            r"base joints A1=\(0\.0, 0\.25\) and A2=\(0\.0, 0\.25\) m coincide",
        ),
        (
            lambda: gpm.RobotParams(length=1e300),
            gpm.ParameterError,
            r"length=1e\+300 m with these links overflows",
        ),
        (
            lambda: ROBOT.inverse_kinematics([0.2 + 1e-3j, 0.25]),
            gpm.InputError,
            r"p must be numeric, .*complex",
        ),
        (
            lambda: ROBOT.mass_matrix(np.array([True] * 6)),
            gpm.InputError,
            r"theta must be numeric, .*booleans",
        ),
        (lambda: ROBOT.forward_kinematics(["a", "b", "c"]), gpm.InputError, r"theta_a must be numeric"),
        (
            lambda: ROBOT.forward_dynamics(theta_at(), np.full(6, 1e200), np.zeros(3)),
            gpm.InputError,
            r"forward_dynamics is not finite for max \|dtheta\| = 1e\+200",
        ),
        (
            lambda: ROBOT.forward_dynamics(
                theta_at() + np.array([0, 0, 0, 1.0, 0, 0]), np.zeros(6), np.zeros(3)
            ),
            gpm.InputError,
            r"does not close the loops: \|H\|=0\.\d+ m > 1e-05 m",
        ),
        (
            lambda: controllers.make_distribution("qp", ROBOT)(theta_at(), np.full(6, 1e200), np.zeros(6)),
            gpm.InputError,
            r"the feed-forward of sample 0 is not finite",
        ),
        (
            lambda: controllers.make_distribution("minmax", ROBOT)(
                theta_at() + np.array([0, 0, 0, 1.0, 0, 0]), np.zeros(6), np.zeros(6)
            ),
            gpm.InputError,
            r"does not close the loops",
        ),
        (
            lambda: gpm.simulate(ROBOT, lambda t, y: (0, 0, 0), gpm.preset("line-0.2"), p0=P),
            gpm.InputError,
            r"^duration must be a number \[s\], got a Trajectory: pass its duration "
            r"\(trajectory.duration = 1\.\d+ s\)$",
        ),
        (
            lambda: gpm.simulate(ROBOT, lambda t, y: (0, 0, 0), np.arange(5000.0).reshape(-1, 2), p0=P),
            gpm.InputError,
            r"^duration must be a number \[s\], got array\(\[[\s\S]{20,90}\) \(ndarray\)$",  # cut
        ),
        (
            lambda: controllers.PD(gpm.preset("line-0.2"), ROBOT, gains="paper"),
            gpm.InputError,
            r"^gains must be a controllers.PDGains, got str$",
        ),
        (
            lambda: gpm.simulate(ROBOT, lambda t, y: (0, 0, 0), 1e9, p0=P),
            gpm.InputError,
            r"duration=1000000000\.0 s is 500000000000 control periods, above the largest accepted 10000000",
        ),
        (
            lambda: ident.from_log(LOG, ROBOT, cutoff="20"),
            gpm.InputError,
            r"cutoff must be a number \[Hz\], got '20'",
        ),
        (
            lambda: gpm.PlantParams(encoder_noise="x"),
            gpm.ParameterError,
            r"encoder_noise must be a number \[rad\]",
        ),
        (
            lambda: gpm.PlantParams(dt=2e-12),
            gpm.ParameterError,
            r"dt=2e-12 s makes 1000000000 steps per control",
        ),
        (lambda: gpm.Board().to_torque("x"), gpm.InputError, r"command must be numeric, got 'x'"),
        (lambda: gpm.Board().gains_to_si("x", 1), gpm.InputError, r"kp must be a number \[counts/rad\]"),
        (lambda: gpm.PlantParams().motor_torque("x"), gpm.InputError, r"must be numeric"),
        (lambda: gpm.PlantParams().quantize([math.nan, 0, 0]), gpm.InputError, r"contains NaN or inf"),
        (lambda: gpm.TABLE2.command("x"), gpm.InputError, r"velocity must be numeric"),
        (
            lambda: gpm.TABLE2.command([0.0, 0.0, 0.0], band=-1.0),
            gpm.InputError,
            r"band .*=-1\.0 rad/s must be",
        ),
        (lambda: gpm.scaled_friction(gpm.TABLE2, fv="x"), gpm.ParameterError, r"factor fv must be a number"),
        (lambda: gpm.scaled(gpm.GPM2002, mass="x"), gpm.ParameterError, r"factor mass must be a number"),
        (
            lambda: controllers.PAPER_GAINS.to_si("x"),
            gpm.ParameterError,
            r"board must be a gpm\.Board, got str",
        ),
        (lambda: gpm.check_workspace(ROBOT, [[5, 5]]), gpm.InputError, r"needs a trajectory with t \(N,\)"),
        (
            lambda: gpm.preset("line-0.2").joints(ROBOT, min_sine="x"),
            gpm.InputError,
            r"min_sine must be a number",
        ),
        (
            lambda: ident.RunLog.from_simulation("x"),
            gpm.InputError,
            r"result must be a gpm\.SimulationResult",
        ),
        (lambda: RUN.rmse("x"), gpm.InputError, r"reference must be a gpm\.Trajectory"),
        (
            lambda: controllers.PD(gpm.preset("line-0.2"), ROBOT)(0.0, None),
            gpm.InputError,
            r"theta_a must be numeric",
        ),
        (
            lambda: controllers.PD(gpm.preset("line-0.2"), ROBOT)(math.nan, theta_at()[:3]),
            gpm.InputError,
            r"t=nan s must be finite",
        ),
        (
            lambda: controllers.AugmentedPD(gpm.preset("line-0.2"), ROBOT)(0.0, [0.0, 0.0]),
            gpm.InputError,
            r"theta_a must have shape \(3,\), got \(2,\)",
        ),
        (
            lambda: controllers.make_distribution("qp", ROBOT, weights=[[1, 0, 0], [0, 1], [0, 0, 1]]),
            gpm.InputError,
            r"weights=.* must be 3 positive values",
        ),
        (
            lambda: controllers.compare_distributions(ROBOT, gpm.preset("line-0.2"), "qp", simulate=False),
            gpm.InputError,
            r"strategies must be a sequence of names",
        ),
    ],
)
def test_wrong_values_and_types_are_named(make, error, match):
    with pytest.raises(error, match=match) as info:
        make()
    assert isinstance(info.value, gpm.GpmError)


def _run_log() -> ident.RunLog:
    traj = gpm.preset("circle-0.2")
    run = gpm.simulate(ROBOT, controllers.AugmentedPD(traj, ROBOT), traj.duration, p0=traj.p[0])
    return ident.RunLog.from_simulation(run)


LOG = _run_log()
RUN = gpm.simulate(ROBOT, lambda t, y: (0.0, 0.0, 0.0), 0.01, p0=P)


@pytest.mark.parametrize(
    ("name", "content", "match"),
    [
        ("empty.csv", "", r"has no data rows"),
        ("header.csv", ident.runlog.CSV_HEADER + "\n", r"has no data rows"),
        (
            "short.csv",
            ident.runlog.CSV_HEADER + "\n0,1,2,3,4,5\n",
            r"line 2: '0,1,2,3,4,5': every row must have 7",
        ),
        ("text.npz", "not an archive", r"is not a readable NPZ archive"),
    ],
)
def test_broken_log_files(tmp_path, name, content, match):
    path = tmp_path / name
    path.write_text(content)
    with pytest.raises(gpm.InputError, match=match):
        ident.RunLog.load(path)


def test_log_files_without_header_truncated_with_objects_or_a_directory(tmp_path):
    rows = np.column_stack([LOG.t, LOG.theta_a, LOG.command])[:50]
    np.savetxt(tmp_path / "bare.csv", rows, delimiter=",", fmt="%.17g")  # no header line
    bare = ident.RunLog.load(tmp_path / "bare.csv")
    assert len(bare) == 50  # the first data row is not taken for a header
    np.testing.assert_array_equal(bare.command, LOG.command[:50])
    good = LOG.save(tmp_path / "good.npz")
    (tmp_path / "cut.npz").write_bytes(good.read_bytes()[:200])
    with pytest.raises(gpm.InputError, match=r"cut\.npz' is not a readable NPZ archive"):
        ident.RunLog.load(tmp_path / "cut.npz")
    np.savez(
        tmp_path / "obj.npz",
        t=np.array([0.0, {"a": 1}], dtype=object),
        theta_a=LOG.theta_a,
        command=LOG.command,
    )
    with pytest.raises(gpm.InputError, match=r"holds object arrays \(pickled data, not loaded for safety\)"):
        ident.RunLog.load(tmp_path / "obj.npz")
    (tmp_path / "x.csv").mkdir()
    with pytest.raises(gpm.InputError, match=r"x\.csv' is a directory, not a file"):
        ident.RunLog.load(tmp_path / "x.csv")


def test_log_with_a_corrupt_command_or_no_commands(tmp_path):
    command = LOG.command.copy()
    command[100, 1] = 1e300
    path = ident.RunLog(LOG.t, LOG.theta_a, command).save(tmp_path / "spike.csv")
    with pytest.raises(
        gpm.InputError, match=r"command u2=1e\+300 counts of sample 100 .* beyond the board's range"
    ):
        ident.RunLog.load(path)
    assert main(["identify", "--log", str(path)]) == 2
    zero = ident.RunLog(LOG.t, LOG.theta_a, np.zeros_like(LOG.command))
    samples = ident.from_log(zero, ROBOT)
    for method in (ident.identify_paper, ident.identify_full):
        with pytest.raises(gpm.IdentificationError, match=r"every command of the log is zero"):
            method(ROBOT, samples)
    flipped = ident.from_log(ident.RunLog(LOG.t, LOG.theta_a, -LOG.command), ROBOT)
    with pytest.raises(gpm.IdentificationError, match=r"identified k=-\d+.* is not a positive scale"):
        ident.identify_paper(ROBOT, flipped)


def test_cli_refuses_a_bad_out_before_any_work(tmp_path, capsys):
    file = tmp_path / "taken"
    file.write_text("x")
    for argv in (
        ["reproduce", "--out", str(file)],
        ["track", "line-0.2", "--out", str(file / "sub")],
        ["animate", "line-0.2", "--out", str(tmp_path / "none" / "run.gif")],
        ["animate", "line-0.2", "--out", str(tmp_path / "run.png")],
    ):
        assert main([*argv, "--json"]) == 2
        out, err = capsys.readouterr()
        assert json.loads(out)["error"].startswith("--out ") and "gpm: error: --out" in err
        assert "Traceback" not in err and "[1/" not in err  # no run started (no progress line)


def test_cli_bad_values_exit_2_with_a_json_error(capsys):
    assert main(["track", "square-0.2", "--json"]) == 2
    out, err = capsys.readouterr()
    obj = json.loads(out)
    assert obj["kind"] == "InputError" and "unknown trajectory 'square-0.2'" in obj["error"]
    assert main(["track", "--controller", "lqr"]) == 2
    assert "unknown controller 'lqr'" in capsys.readouterr().err
    assert main(["track", "--seed", "x", "--json"]) == 2
    out, err = capsys.readouterr()
    assert json.loads(out)["kind"] == "usage" and "invalid int value: 'x'" in err


def test_no_silent_nan_from_the_simulator():
    def nan_controller(t, theta_a):
        return (math.nan, 0.0, 0.0) if t > 0.01 else (0.0, 0.0, 0.0)

    with pytest.raises(
        gpm.InputError, match=r"controller returned non-finite commands \(nan, 0\.0, 0\.0\) at t=0\.012"
    ):
        gpm.simulate(ROBOT, nan_controller, 0.05, p0=P)


def test_csv_trajectory_keeps_its_end_and_its_size_is_bounded(tmp_path):
    """t = 0 and 0.005 s: the grid reaches the end (0.006 s, at rest at the last point), it is not
    cut at 0.004 s while still moving; a file spanning 1e9 s is refused by name."""
    path = tmp_path / "short.csv"
    path.write_text("t,x,y\n0,0.2,0.25\n0.005,0.201,0.25\n")
    traj = gpm.from_csv(path)
    assert traj.duration == pytest.approx(0.006)
    np.testing.assert_allclose(traj.p[-1], (0.201, 0.25), rtol=0, atol=1e-15)
    np.testing.assert_allclose(traj.dp[-1], 0.0, atol=1e-12)
    path.write_text("t,x,y\n0,0.2,0.25\n1e9,0.201,0.25\n")
    with pytest.raises(gpm.InputError, match=r"trajectory samples=\d+ samples is above the largest accepted"):
        gpm.from_csv(path)


def test_log_saved_into_a_missing_directory(tmp_path):
    with pytest.raises(gpm.InputError, match=r"its directory .* does not exist"):
        LOG.save(tmp_path / "none" / "run.csv")
