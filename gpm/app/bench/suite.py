"""The benchmark suite behind ``gpm bench``: gpm against the hand-written closed form, on this machine.

:func:`run` measures, on the paper's longest experiment (the 0.2 m/s circle, 3 laps):

1. one control step of ``apd-qp`` (:class:`controllers.AugmentedPD` with the QP distribution:
   measured angles and the desired sample in, three commands out) beside the paper's augmented
   PD in closed form (:class:`gpm.app.bench.baseline.BaselineAPD`), and gpm's own eq 32 controller;
2. ``mass_matrix``, ``coriolis_matrix``, ``constraint_jacobian`` and ``forward_dynamics`` of
   :class:`gpm.Robot` beside :class:`gpm.app.bench.baseline.ClosedFormModel`, at poses along the path;
3. ``QPDistribution.solve`` alone, warm-started along the path and cold (after ``reset()``), as
   configured by default (exact on the solution line) and with ``solver="proxsuite"`` (proxsuite
   at every sample), also in item 1;
4. the real-time factor of :func:`gpm.simulate` under ``apd-qp`` (plant 0.5 ms, control 2 ms);
5. identification (``from_log`` then ``identify_paper`` or ``identify_full``) from 10 s and
   100 s of 2 ms data: the simulated run's log, repeated end to end (each run starts and ends at
   rest on the same point, so the repeated log is continuous up to the final tracking error);
6. the peak memory of those identifications (``tracemalloc``, a separate untimed pass);
7. the control step's p50 / p99 / max per strategy and status (:mod:`gpm.app.bench.control_step`);
8. the closed-loop and plant-alone real-time factors per friction law (:mod:`gpm.app.bench.plant_speed`);
9. the throughput of a 100-run Monte Carlo study on 1 and 2 local workers and on a 2-worker Dask
   LocalCluster when the ``dask`` extra is installed (:mod:`gpm.app.bench.study_throughput`).

Timing: ``time.perf_counter_ns`` around batches of consecutive calls (per-call time = batch time /
batch size), garbage collector off, the first pass (warm-up) discarded; the figure is the median
over all batches of all repetitions. Whole runs (simulation, identification) are timed whole,
median over repetitions after one warm-up run. ``quick=True``: few repetitions, the short circle
and 2 s / 10 s logs, for a smoke test.
"""

from __future__ import annotations

import gc
import math
import os
import platform
import time
import tracemalloc
import warnings
from collections.abc import Callable, Mapping, Sequence
from datetime import datetime, timezone
from typing import Any, NamedTuple

import numpy as np
import pinocchio as pin
import proxsuite

import gpm
from controllers import AugmentedPD, QPDistribution, make_distribution
from gpm.app.bench import control_step, plant_speed, study_throughput
from gpm.app.bench.baseline import BaselineAPD, ClosedFormModel
from gpm.app.bench.report import BenchReport
from identification import RunLog, from_log, identify_full, identify_paper

Progress = Callable[[str], None]

BATCH = 50
"""Consecutive calls per timed batch."""


class Timed(NamedTuple):
    """Calls to time in order, and what to run (untimed) before each pass over them."""

    calls: Sequence[Callable[[], object]]
    reset: Callable[[], object] = lambda: None


def _median_per_call_us(cases: Mapping[Any, Timed], passes: int) -> dict[Any, float]:
    """Median per-call time [us] of each case, its calls run in order in batches of :data:`BATCH`.

    The cases take turns pass by pass (so that they see the same machine load); the first pass
    of each is the warm-up. Garbage collection is off while timing.
    """
    clock = time.perf_counter_ns
    per_call: dict[Any, list[float]] = {name: [] for name in cases}
    enabled = gc.isenabled()
    gc.disable()
    try:
        for p in range(passes + 1):
            for name, case in cases.items():
                case.reset()
                calls = case.calls
                for start in range(0, len(calls) - BATCH + 1, BATCH):
                    batch = calls[start : start + BATCH]
                    t0 = clock()
                    for f in batch:
                        f()
                    if p:
                        per_call[name].append((clock() - t0) / BATCH)
    finally:
        if enabled:
            gc.enable()
    return {name: float(np.median(v)) / 1e3 for name, v in per_call.items()}


def _median_wall_s(fn: Callable[[], object], repeats: int) -> float:
    """Median wall time [s] of ``fn()`` over ``repeats`` runs after one warm-up run."""
    fn()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def _peak_mb(fn: Callable[[], object]) -> float:
    """Peak memory traced by ``tracemalloc`` during ``fn()`` [MB] (numpy buffers included)."""
    gc.collect()
    tracemalloc.start()
    try:
        tracemalloc.reset_peak()
        fn()
        return tracemalloc.get_traced_memory()[1] / 1e6
    finally:
        tracemalloc.stop()


def _measured_angles(theta_a: np.ndarray) -> np.ndarray:
    """Encoder readings near the desired active angles: a few tenths of a milliradian off."""
    k = np.arange(theta_a.shape[0])[:, None]
    return theta_a + 3e-4 * np.sin(0.01 * k + np.array([0.0, 2.0, 4.0]))


def _solver_qp(robot: gpm.Robot) -> QPDistribution:
    """A QPDistribution that calls proxsuite at every sample (``solver="proxsuite"``)."""
    return QPDistribution(robot, solver="proxsuite")


def _control_steps(robot: gpm.Robot, traj: gpm.Trajectory, passes: int) -> dict[str, float]:
    """Item 1: per-step times [us] of apd-qp (exact, and proxsuite at every step), gpm's apd
    and the two baselines, on the same inputs."""
    period = gpm.Board().period
    qp = AugmentedPD(traj, robot, distribution="qp")
    readings = _measured_angles(qp.reference.theta[: qp.reference.last, :3])
    times = [k * period for k in range(readings.shape[0])]
    controllers = {
        "apd-qp": qp,
        "apd-qp-solver": AugmentedPD(traj, robot, distribution=_solver_qp(robot)),
        "apd": AugmentedPD(traj, robot),
        "baseline": BaselineAPD(traj, ClosedFormModel(robot.params)),
        "baseline-matrix": BaselineAPD(traj, ClosedFormModel(robot.params), matrices=True),
    }
    cases = {
        name: Timed([lambda c=c, t=t, y=y: c(t, y) for t, y in zip(times, readings, strict=True)], c.reset)
        for name, c in controllers.items()
    }
    return _median_per_call_us(cases, passes)


def _model_functions(robot: gpm.Robot, traj: gpm.Trajectory, passes: int) -> tuple[dict, dict]:
    """Item 2: per-call times [us] of the four model functions, gpm and closed form, at path poses."""
    jt = traj.joints(robot)
    idx = np.linspace(0, jt.theta.shape[0] - 1, 10 * BATCH).astype(int)
    poses = [(jt.theta[i].copy(), jt.dtheta[i].copy()) for i in idx]
    tau = np.array([0.5, -0.3, 0.2])
    cf = ClosedFormModel(robot.params)
    cases = {}
    for tag, m in (("gpm", robot), ("baseline", cf)):
        funcs: dict[str, Callable[[np.ndarray, np.ndarray], Any]] = {
            "mass_matrix": lambda th, _, m=m: m.mass_matrix(th),
            "coriolis_matrix": lambda th, dth, m=m: m.coriolis_matrix(th, dth),
            "constraint_jacobian": lambda th, _, m=m: m.constraint_jacobian(th),
            "forward_dynamics": lambda th, dth, m=m: m.forward_dynamics(th, dth, tau),
        }
        for name, f in funcs.items():
            cases[tag, name] = Timed([lambda f=f, th=th, dth=dth: f(th, dth) for th, dth in poses])
    times = _median_per_call_us(cases, passes)
    names = ("mass_matrix", "coriolis_matrix", "constraint_jacobian", "forward_dynamics")
    return {n: times["gpm", n] for n in names}, {n: times["baseline", n] for n in names}


def _qp_solve(robot: gpm.Robot, traj: gpm.Trajectory, passes: int) -> dict[str, float]:
    """Item 3: QPDistribution.solve [us] along the path, warm-started and cold (after reset()),
    as configured by default ("warm", "cold") and with proxsuite at every sample ("solver_...")."""
    jt = traj.joints(robot)
    period = gpm.Board().period
    cases = {}
    for tag, dist in (("", QPDistribution(robot)), ("solver_", _solver_qp(robot))):
        eqs = dist.feedforward.equations(jt.theta, jt.dtheta, jt.ddtheta)
        warm = [lambda d=dist, e=e, t=k * period: d.solve(e, t) for k, e in enumerate(eqs)]
        cold = [lambda d=dist, e=e, t=k * period: (d.reset(), d.solve(e, t)) for k, e in enumerate(eqs)]
        cases[tag + "warm"] = Timed(warm, dist.reset)
        cases[tag + "cold"] = Timed(cold[::4], dist.reset)
    return _median_per_call_us(cases, passes)


def _simulate(robot: gpm.Robot, traj: gpm.Trajectory) -> gpm.SimulationResult:
    """Item 4's run: apd-qp on ``traj`` from rest on its first point (plant 0.5 ms, control 2 ms)."""
    plant = gpm.PlantParams(dt=0.5e-3)
    qp = make_distribution("qp", robot, plant.board, limit=plant.torque_limit)
    ctl = AugmentedPD(traj, robot, plant.board, distribution=qp)
    return gpm.simulate(robot, ctl, traj.duration, p0=traj.p[0], plant=plant)


class _Replay:
    """A controller replaying recorded commands: the simulation's cost without the controller's."""

    def __init__(self, command: np.ndarray, period: float) -> None:
        self.command = [tuple(u) for u in np.asarray(command).tolist()]
        self.period = period

    def __call__(self, t: float, theta_a: np.ndarray) -> tuple[float, float, float]:
        return self.command[min(round(t / self.period), len(self.command) - 1)]


def _simulation(
    robot: gpm.Robot, traj: gpm.Trajectory, repeats: int
) -> tuple[float, float, gpm.SimulationResult]:
    """Item 4: median wall times [s] of the apd-qp run and of the plant alone (replayed commands)."""
    walls, plant_walls = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = _simulate(robot, traj)
        walls.append(time.perf_counter() - t0)
        replay = _Replay(result.command, result.plant.period)
        t0 = time.perf_counter()
        gpm.simulate(robot, replay, traj.duration, p0=traj.p[0], plant=result.plant)
        plant_walls.append(time.perf_counter() - t0)
    return float(np.median(walls)), float(np.median(plant_walls)), result


def _repeated_log(result: gpm.SimulationResult, duration: float) -> RunLog:
    """``duration`` [s] of 2 ms log: the run's log (without its last sample) repeated end to end."""
    log = RunLog.from_simulation(result)
    period = log.period
    n = round(duration / period) + 1
    reps = math.ceil(n / (len(log) - 1))
    theta_a = np.tile(log.theta_a[:-1], (reps, 1))[:n]
    command = np.tile(log.command[:-1], (reps, 1))[:n]
    return RunLog(t=np.arange(n) * period, theta_a=theta_a, command=command)


def _identification(
    robot: gpm.Robot, result: gpm.SimulationResult, durations: tuple[float, float], repeats: int
) -> dict[str, tuple[float, float]]:
    """Items 5 and 6: wall time [s] and peak memory [MB] of both methods on both log lengths."""
    methods = {"paper": identify_paper, "full": identify_full}
    out: dict[str, list[float]] = {f"{m}_{q}": [] for m in methods for q in ("s", "mb")}
    for duration in durations:
        log = _repeated_log(result, duration)
        for name, method in methods.items():

            def job(method=method, log=log) -> object:
                return method(robot, from_log(log, robot))

            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # conditioning warnings: not what is measured
                out[f"{name}_s"].append(_median_wall_s(job, repeats))
                out[f"{name}_mb"].append(_peak_mb(job))
    return {k: (v[0], v[1]) for k, v in out.items()}


def machine() -> str:
    """Processor, logical cores, memory, 1-minute load average (other processes skew the times)
    and the versions that matter."""
    try:
        mem = f"{os.sysconf('SC_PAGE_SIZE') * os.sysconf('SC_PHYS_PAGES') / 2**30:.0f} GiB"
    except (ValueError, OSError, AttributeError):
        mem = "? GiB"
    cpu = platform.processor() or platform.machine()
    try:
        load = f", load average {os.getloadavg()[0]:.2f}"
    except (OSError, AttributeError):
        load = ""
    return (
        f"{cpu}, {os.cpu_count()} logical cores, {mem}{load}; Python {platform.python_version()}, "
        f"numpy {np.__version__}, pin {pin.__version__}, proxsuite {proxsuite.__version__}"
    )


def _has_dask() -> bool:
    """Whether the optional Dask extra is installed (its backend is then timed too)."""
    import importlib.util

    return importlib.util.find_spec("distributed") is not None


def run(quick: bool = False, progress: Progress | None = None) -> BenchReport:
    """Run the benchmark suite (module docstring) and return its figures.

    Args:
        quick: Few repetitions and short runs (a few seconds in all), for a smoke test.
        progress: Called with a short message before each item (e.g. print to stderr).

    Returns:
        The :class:`BenchReport` (``.as_dict()``, ``.table()``).
    """
    say = progress if progress is not None else (lambda _msg: None)
    robot = gpm.Robot()
    longest = max(gpm.PRESETS, key=lambda name: gpm.preset(name).duration)
    sim_name = "circle-0.5" if quick else longest
    path = gpm.preset(sim_name)
    passes = 1 if quick else 10
    say(f"control steps along {sim_name} ({passes} passes)")
    steps = _control_steps(robot, path, passes)
    say("model functions")
    lib, base = _model_functions(robot, path, 2 if quick else 20)
    say("QP solve, warm and cold")
    qp = _qp_solve(robot, path, passes)
    say(f"simulation of {sim_name} ({path.duration:.3g} s) under apd-qp")
    wall, plant_wall, result = _simulation(robot, path, 1 if quick else 3)
    durations = (2.0, 10.0) if quick else (10.0, 100.0)
    say(f"identification from {durations[0]:g} s and {durations[1]:g} s of 2 ms data, both methods")
    ident = _identification(robot, result, durations, 1 if quick else 3)
    say("plant speed per friction law")
    speeds = plant_speed.plant_speeds(sim_name, repeats=1 if quick else 5)
    say("control step per strategy and status: p50 / p99 / max")
    cases = control_step.CASES[:3] if quick else control_step.CASES + control_step.SOLVER_CASES
    steps_table = tuple(control_step.time_cases(cases, passes=1 if quick else 3))
    say("study throughput: a Monte Carlo study on 1 and 2 local workers and on a Dask LocalCluster")
    studies = study_throughput.measure(
        8 if quick else study_throughput.RUNS, 1 if quick else 3, dask=not quick and _has_dask(), quiet=0
    )
    return BenchReport(
        control_step_us=steps["apd-qp"],
        baseline_step_us=steps["baseline"],
        baseline_matrix_step_us=steps["baseline-matrix"],
        apd_step_us=steps["apd"],
        model_us=lib,
        model_baseline_us=base,
        control_step_solver_us=steps["apd-qp-solver"],
        qp_warm_us=qp["warm"],
        qp_cold_us=qp["cold"],
        qp_solver_warm_us=qp["solver_warm"],
        qp_solver_cold_us=qp["solver_cold"],
        realtime_factor=path.duration / wall,
        plant_realtime_factor=path.duration / plant_wall,
        simulation=sim_name,
        simulation_s=path.duration,
        simulation_wall_s=wall,
        identify_durations_s=durations,
        identify_paper_s=ident["paper_s"],
        identify_full_s=ident["full_s"],
        identify_paper_mb=ident["paper_mb"],
        identify_full_mb=ident["full_mb"],
        quick=quick,
        machine=machine(),
        date=datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        control_steps=steps_table,
        plant_speeds=speeds,
        study_throughput=studies,
    )
