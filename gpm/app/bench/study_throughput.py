"""Study throughput: closed-loop runs per second of a Monte Carlo study, per backend.

:func:`measure` runs the same study (:func:`gpm.app.studies.montecarlo.montecarlo`, ``runs``
samples of one controller on one trajectory, default 100 runs of ``apd-qp`` on circle-0.5) on:

- 1 worker: in the calling process (``workers=1``), the reference;
- 2 local worker processes (``workers=2``) in a process whose forkserver already runs (warm), and
  the first study of a fresh process (cold: it starts the forkserver, which imports gpm, while the
  study's process runs tasks itself), timed in a subprocess from the call to the end;
- a Dask ``LocalCluster`` of 2 worker processes of 1 thread, started beforehand as an existing
  cluster would be (its start-up is reported apart): the first study on it (cold: the Dask workers
  import gpm with their first task) and the next ones (warm).

Each figure is a study's wall time from the call to the last row (engine start-up included), the
median over ``repeats`` rounds, the backends taking turns in each round so that they see the same
machine. Parallel efficiency = throughput / (workers x the 1-worker throughput); the *paired*
efficiency takes each study against the 1-worker study of its own round (the machine's speed
drifts between rounds). ``busy`` is the
time the workers spent in tasks over workers x wall time (what start-up, dispatch and the tail
cost, free of the machine's speed); ``slowdown`` is the mean task time over the 1-worker one (what
running two at once costs the machine itself: a shared host, other processes; no scheduler wins it
back). On a shared machine a study during which other processes took CPU says little about the
backend: ``others`` is the machine's busy cores (/proc/stat) less this process tree's CPU (/proc,
sampled every 0.2 s), and the medians are over the *quiet* studies (others < :data:`QUIET` cores)
when there are any (the column ``quiet`` says how many of how many). Rounds are added, up to
``minutes``, until every backend has ``quiet`` of them; ``wait`` waits before each study up to that
many seconds for an idle second. The 1-minute load average is shown beside.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import statistics
import subprocess
import sys
import time
from dataclasses import dataclass, field
from typing import Any

from gpm.app.bench.machine_load import TreeCPU, machine_busy, wait_idle
from gpm.app.studies.montecarlo import MonteCarloOptions, montecarlo
from gpm.app.studies.progress import Progress

RUNS = 100
"""Runs of the measured study (the issue's 100-run study)."""

TARGET_EFFICIENCY = 0.85
"""Target: parallel efficiency of 2 workers on this 2-core machine (issue 11)."""

QUIET = 0.15
"""Most CPU [cores] other processes may take during a study that counts as quiet."""


@dataclass(frozen=True)
class Sample:
    """One timed study.

    Attributes:
        wall: Wall time from the call to the last row [s].
        task_seconds: Sum of the tasks' times in their workers [s].
        load: 1-minute load average when it started.
        machine: Busy cores of the whole machine during it (nan off Linux).
        others: Cores that other processes took during it: machine less this process tree's CPU
            per second (nan off Linux).
        round: The round it was timed in (the 1-worker study of the same round is its pair).
    """

    wall: float
    task_seconds: float
    load: float
    machine: float
    others: float = float("nan")
    round: int = 0

    @property
    def quiet(self) -> bool:
        """Whether other processes took less than :data:`QUIET` cores (True where unknown)."""
        return not self.others >= QUIET


@dataclass(frozen=True)
class StudyThroughput:
    """The measured studies per backend (module docstring).

    Attributes:
        runs: Runs per study.
        trajectory: The trajectory; controller: the controller of every run.
        workers: Worker count per backend.
        samples: Timed studies per backend.
        dask_startup_s: Start-up of the Dask LocalCluster [s] (not counted), nan without Dask.
    """

    runs: int
    trajectory: str
    controller: str
    workers: dict[str, int]
    samples: dict[str, list[Sample]] = field(default_factory=dict)
    dask_startup_s: float = float("nan")

    def counted(self, backend: str) -> list[Sample]:
        """The backend's quiet studies, or all of them if none was quiet."""
        quiet = [s for s in self.samples[backend] if s.quiet]
        return quiet or self.samples[backend]

    def throughput(self, backend: str) -> float:
        """Median runs per second of a backend (over :meth:`counted`)."""
        return statistics.median(self.runs / s.wall for s in self.counted(backend))

    def efficiency(self, backend: str) -> float:
        """Throughput over workers x the 1-worker throughput."""
        return self.throughput(backend) / (self.workers[backend] * self.throughput(SERIAL))

    def paired_efficiency(self, backend: str) -> float:
        """Median over rounds of the efficiency against the 1-worker study of the same round (the
        machine's speed drifts between rounds), over the rounds where both were quiet if any."""
        serial = {s.round: s for s in self.samples[SERIAL]}
        pairs = [(s, serial[s.round]) for s in self.samples[backend] if s.round in serial]
        quiet = [(s, r) for s, r in pairs if s.quiet and r.quiet]
        ratios = [r.wall / (self.workers[backend] * s.wall) for s, r in quiet or pairs]
        return statistics.median(ratios) if ratios else float("nan")

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: per backend its runs/s, efficiency, and the timed samples."""
        rows = {}
        for name, samples in self.samples.items():
            rows[name] = {
                "workers": self.workers[name],
                "runs_per_s": self.throughput(name),
                "efficiency": self.efficiency(name),
                "paired_efficiency": self.paired_efficiency(name),
                "samples": [vars(s) for s in samples],
            }
        return {
            "runs": self.runs,
            "trajectory": self.trajectory,
            "controller": self.controller,
            "target_efficiency": TARGET_EFFICIENCY,
            "dask_startup_s": self.dask_startup_s,
            "backends": rows,
        }

    def table(self) -> str:
        """For humans: per backend runs/s (median, range), efficiency, busy, slowdown, load, others."""
        per_task = statistics.median(s.task_seconds / self.runs for s in self.counted(SERIAL))
        lines = [
            f"study throughput: {self.runs} closed-loop runs of {self.controller} on {self.trajectory} "
            f"({per_task * 1e3:.0f} ms each in one process); medians over the quiet studies",
            f"{'backend':<28}{'runs/s':>8}{'range (all)':>13}{'effic.':>8}{'paired':>8}{'busy':>7}"
            f"{'slowdown':>9}{'load':>6}{'others':>7}{'quiet':>7}  target",
        ]
        for name, everything in self.samples.items():
            samples, n = self.counted(name), self.workers[name]
            rates = [self.runs / s.wall for s in everything]
            busy = statistics.median(s.task_seconds / (n * s.wall) for s in samples)
            slow = statistics.median(s.task_seconds / self.runs for s in samples) / per_task
            load = statistics.median(s.load for s in samples)
            others = max(s.others for s in samples)
            quiet = sum(s.quiet for s in everything)
            eff = self.efficiency(name)
            met = "yes" if eff >= TARGET_EFFICIENCY else "NO"
            target = "" if n == 1 else f"  >={TARGET_EFFICIENCY:.0%} {met}"
            lines.append(
                f"{name:<28}{self.throughput(name):8.2f}{f'{min(rates):.1f}-{max(rates):.1f}':>13}"
                f"{eff:8.1%}{self.paired_efficiency(name):8.1%}{busy:7.1%}{slow:9.3f}{load:6.2f}{others:7.2f}"
                f"{f'{quiet}/{len(everything)}':>7}"
                f"{target}"
            )
        if self.dask_startup_s == self.dask_startup_s:
            lines.append(f"(Dask LocalCluster start-up {self.dask_startup_s:.2f} s, not counted)")
        lines.append(
            "paired: efficiency against the 1-worker study of the same round (median); "
            "busy: task time / (workers x wall); slowdown: mean task time / the 1-worker one; load: "
            "1-min load average; others: the most CPU [cores] other processes took in the counted "
            f"studies; quiet: studies with others < {QUIET} cores (none: all are counted)"
        )
        return "\n".join(lines)


SERIAL = "1 worker (in-process)"
LOCAL = "2 local workers"
LOCAL_COLD = "2 local workers, cold"
DASK = "Dask 2 processes"
DASK_COLD = "Dask 2 processes, cold"


def _timed(trajectory: str, options: MonteCarloOptions, **backend: Any) -> Sample:
    seconds: list[float] = []

    def progress(p: Progress) -> None:
        seconds.append(p.seconds)

    load, busy0 = os.getloadavg()[0], machine_busy()
    with TreeCPU() as tree:
        t0 = time.perf_counter()
        montecarlo(trajectory, options, progress=progress, **backend)
        wall = time.perf_counter() - t0
    machine = (machine_busy() - busy0) / wall
    return Sample(wall, sum(seconds), load, machine, max(0.0, machine - tree.used / wall))


def _cold_local(trajectory: str, runs: int, controller: str) -> Sample:
    """The first 2-worker study of a fresh Python process (timed inside it, imports excluded; its
    others count this process, which sleeps meanwhile)."""
    code = [
        sys.executable,
        "-m",
        "gpm.app.bench.study_throughput",
        "--cold",
        trajectory,
        str(runs),
        controller,
    ]
    out = subprocess.run(code, check=True, capture_output=True, text=True).stdout
    return Sample(**json.loads(out.strip().splitlines()[-1]))


def measure(
    runs: int = RUNS,
    repeats: int = 3,
    *,
    trajectory: str = "circle-0.5",
    controller: str = "apd-qp",
    dask: bool = True,
    wait: float = 0.0,
    quiet: int = 0,
    minutes: float = 10.0,
    progress: Any = None,
) -> StudyThroughput:
    """Time the study on every backend, ``repeats`` rounds (module docstring).

    Args:
        runs: Runs per study.
        repeats: Rounds; each times every backend once.
        trajectory, controller: What every run tracks, and with what.
        dask: Also the Dask LocalCluster (skipped if Dask is not installed).
        wait: Before each study, wait up to this long [s] for an idle second (:func:`wait_idle`).
        quiet: Add rounds until every backend has this many quiet studies, ...
        minutes: ... for at most this long [min] in all.
        progress: Called with a line of text after each timed study.
    """
    options = MonteCarloOptions(samples=runs, controllers=(controller,))
    result = StudyThroughput(runs, trajectory, controller, {SERIAL: 1, LOCAL_COLD: 2, LOCAL: 2})
    backends: dict[str, Any] = {
        SERIAL: lambda: _timed(trajectory, options, workers=1),
        LOCAL_COLD: lambda: _cold_local(trajectory, runs, controller),
        LOCAL: lambda: _timed(trajectory, options, workers=2),
    }
    cluster = None
    if dask:
        try:
            from dask.distributed import Client, LocalCluster
        except ImportError:
            dask = False
    try:
        if dask:
            t0 = time.perf_counter()
            cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0")
            client = Client(cluster)
            object.__setattr__(result, "dask_startup_s", time.perf_counter() - t0)
            result.workers.update({DASK_COLD: 2, DASK: 2})
            result.samples[DASK_COLD] = [_timed(trajectory, options, scheduler=client)]
            backends[DASK] = lambda: _timed(trajectory, options, scheduler=client)
        _timed(
            trajectory, MonteCarloOptions(samples=4, controllers=(controller,)), workers=2
        )  # forkserver up
        deadline = time.monotonic() + 60.0 * minutes
        rounds = 0

        def short(name: str) -> bool:
            return sum(s.quiet for s in result.samples.get(name, [])) < quiet

        while rounds < repeats or (time.monotonic() < deadline and any(short(n) for n in backends)):
            rounds += 1
            for name, run in backends.items():
                if rounds > repeats and not short(name) and name != SERIAL:  # the reference: always
                    continue
                wait_idle(wait)
                result.samples.setdefault(name, []).append(dataclasses.replace(run(), round=rounds))
                if progress is not None:
                    s = result.samples[name][-1]
                    progress(f"{name}: {runs / s.wall:.2f} runs/s (others {s.others:.2f}, load {s.load:.2f})")
    finally:
        if cluster is not None:
            client.close()
            cluster.close()
    order = [SERIAL, LOCAL, LOCAL_COLD, DASK, DASK_COLD]
    samples = {name: result.samples[name] for name in order if name in result.samples}
    result.samples.clear()
    result.samples.update(samples)
    return result


def main() -> None:
    """``python -m gpm.app.bench.study_throughput [--runs 100] [--repeats 3] [--no-dask]``."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=RUNS)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--no-dask", action="store_true")
    parser.add_argument("--wait", type=float, default=0.0, help="wait up to this long for an idle second [s]")
    parser.add_argument("--quiet", type=int, default=0, help="quiet studies wanted per backend")
    parser.add_argument("--minutes", type=float, default=10.0, help="then stop adding rounds")
    parser.add_argument("--json", action="store_true")
    parser.add_argument(
        "--cold", nargs=3, metavar=("TRAJECTORY", "RUNS", "CONTROLLER"), help=argparse.SUPPRESS
    )
    args = parser.parse_args()
    if args.cold:
        trajectory, runs, controller = args.cold
        sample = _timed(
            trajectory, MonteCarloOptions(samples=int(runs), controllers=(controller,)), workers=2
        )
        print(json.dumps(vars(sample)))
        return
    result = measure(
        args.runs,
        args.repeats,
        dask=not args.no_dask,
        wait=args.wait,
        quiet=args.quiet,
        minutes=args.minutes,
        progress=lambda m: print(m, file=sys.stderr),
    )
    print(json.dumps(result.as_dict()) if args.json else result.table())


if __name__ == "__main__":
    main()
