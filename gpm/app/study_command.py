"""``gpm study``: studies beyond one trajectory (:mod:`gpm.app.studies`).

- ``gpm study map``: the workspace maps (:func:`gpm.app.studies.maps.workspace_maps`), their
  summary, and with ``--out DIR`` the arrays (NPZ, JSON) and the heat maps (PNG). They take a
  fraction of a second at the default 5 mm grid, so they run here, in one process: no ``--workers``
  or ``--scheduler`` (and nothing random: no ``--seed``).
- ``gpm study montecarlo TRAJECTORY --samples N``: the Monte Carlo robustness study
  (:func:`gpm.app.studies.montecarlo.montecarlo`) on local worker processes (``--workers``, default
  the cores) or a Dask cluster (``--scheduler ADDRESS``); with ``--out DIR`` every finished run is
  appended to ``DIR/runs.jsonl`` (run the same command again to resume an interrupted study), and
  the statistics, arrays and figure are written there.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from typing import Any

from gpm import InputError
from gpm.app.cli_common import add_parser, emit, output_dir
from gpm.app.studies.progress import Progress
from gpm.trajectory_specs import SPEC_HELP
from gpm.validation import in_range

RUNS_FILE = "runs.jsonl"
"""The study's file of finished runs in ``--out DIR`` (resume)."""


# ---------------------------------------------------------------------------- map
def cmd_map(args: argparse.Namespace) -> int:
    """The workspace maps: summary, arrays and figures."""
    from gpm.app.studies.map_figures import write_map_figures
    from gpm.app.studies.maps import workspace_maps

    out = output_dir(args.out)
    maps = workspace_maps(step=args.step, limit=args.limit, min_sine=args.min_sine)
    obj: dict[str, Any] = {
        "step_m": args.step,
        "grid": [len(maps.y), len(maps.x)],
        "valid_points": int(maps.valid.sum()),
        "limit_nm": maps.limit,
        "min_sine": maps.min_sine,
        "summary": maps.summary(),
        "failure": maps.failure_summary(),
    }
    text = maps.table()
    if out is not None:
        paths = [*maps.save(out), *write_map_figures(maps, out)]
        obj["files"] = [str(p) for p in paths]
        text += "\nfiles:\n" + "\n".join(str(p) for p in paths)
    emit(obj, args.json, text)
    return 0


# ---------------------------------------------------------------------------- montecarlo
class _Printer:
    """Progress on stderr at most once a second (and the last run)."""

    def __init__(self) -> None:
        self.last = 0.0

    def __call__(self, p: Progress) -> None:
        now = time.monotonic()
        if p.done == p.total or now - self.last >= 1.0:
            resumed = f", {p.resumed} read back from the file" if p.resumed else ""
            print(f"{p}{resumed}", file=sys.stderr, flush=True)
            self.last = now


def montecarlo_options(args: argparse.Namespace) -> Any:
    """The :class:`gpm.app.studies.montecarlo.MonteCarloOptions` of the command line."""
    from gpm.app.studies.model_error import TRUNCATION, ModelError
    from gpm.app.studies.montecarlo import FailureLaw, MonteCarloOptions

    top = 100.0 / (TRUNCATION if args.law == "normal" else math.sqrt(3.0))  # factors stay > 0
    errors = {
        name: in_range(f"--{name}-error", getattr(args, f"{name}_error"), 0.0, top, "%") / 100.0
        for name in ("mass", "inertia", "com", "friction")
    }
    failure = None
    if args.fail_motor is not None or args.fail_time is not None:
        times = args.fail_time or []
        if len(times) > 2:
            raise InputError(
                f"--fail-time takes one time or a window T0 T1 [s], got {times}",
                name="--fail-time",
                value=times,
                expected="T or T0 T1",
            )
        motor = None if args.fail_motor in (None, "any") else int(args.fail_motor)
        start = times[0] if times else 0.0
        end = times[-1] if len(times) == 2 else (start if times else None)
        failure = FailureLaw(motor, start, end)
    return MonteCarloOptions(
        samples=args.samples,
        controllers=tuple(args.controllers) if args.controllers else None,
        error=ModelError(**errors, law=args.law),
        encoder_noise=args.encoder_noise,
        failure=failure,
        torque_limit=args.torque_limit,
    )


def cmd_montecarlo(args: argparse.Namespace) -> int:
    """The Monte Carlo study: table (or JSON), and with ``--out`` its runs, arrays and figure."""
    from gpm.app.studies.montecarlo import montecarlo
    from gpm.app.studies.montecarlo_figure import FIGURE, plot_montecarlo

    out = output_dir(args.out)
    if args.workers is not None and args.scheduler is not None:
        raise InputError(
            "--workers is for local worker processes: give --workers or --scheduler, not both",
            name="--workers",
            value=args.workers,
            expected="no --workers with --scheduler",
        )
    result = montecarlo(
        args.trajectory,
        montecarlo_options(args),
        seed=args.seed,
        out=None if out is None else out / RUNS_FILE,
        workers=args.workers,
        scheduler=args.scheduler,
        progress=_Printer(),
    )
    obj = result.as_dict()
    text = result.table()
    if out is not None:
        paths = [out / RUNS_FILE, *result.save(out), plot_montecarlo(result, out / FIGURE)]
        obj["files"] = [str(p) for p in paths]
        text += "\nfiles:\n" + "\n".join(str(p) for p in paths)
    emit(obj, args.json, text)
    return 0


# ---------------------------------------------------------------------------- parsers
def register_study(sub: Any) -> None:
    """``gpm study map`` and ``gpm study montecarlo``."""
    from gpm.app.studies.montecarlo import CONTROLLERS, ENCODER_NOISE, FAILURE_CONTROLLERS

    study = sub.add_parser(
        "study",
        help="studies: workspace maps, Monte Carlo robustness",
        description="studies beyond one trajectory: 'gpm study map' (the workspace maps, in one process: "
        "they take a fraction of a second) and 'gpm study montecarlo' (many closed-loop runs on local "
        "worker processes or a Dask cluster; --out DIR keeps every finished run and resumes)",
    )
    kinds = study.add_subparsers(dest="study", required=True, metavar="{map,montecarlo}")

    p = add_parser(
        kinds,
        "map",
        cmd_map,
        "workspace maps: conditioning, what a failed motor leaves, least peak and minimum-norm torque per "
        "unit force, largest preload (a fraction of a second: one process)",
    )
    p.add_argument("--step", type=float, default=0.005, help="grid resolution [m] (default 0.005)")
    p.add_argument("--limit", type=float, help="torque limit of the preload map [N m] (default the DAC's)")
    p.add_argument(
        "--min-sine", type=float, default=0.1, help="margin of the regular workspace (default 0.1)"
    )
    p.add_argument("--out", metavar="DIR", help="write maps.npz, maps.json and the PNG heat maps into DIR")

    p = add_parser(
        kinds,
        "montecarlo",
        cmd_montecarlo,
        "Monte Carlo robustness: every controller closed loop on a trajectory under random model error, "
        "encoder noise, optional motor failure and torque limit; mean, std, 95-percent interval each",
    )
    p.add_argument("trajectory", help=f"the reference: {SPEC_HELP}")
    p.add_argument("--samples", type=int, default=100, help="number of samples N (default 100)")
    p.add_argument(
        "--controllers",
        nargs="+",
        metavar="C",
        help=f"controllers (default {' '.join(CONTROLLERS)}; with a failure {' '.join(FAILURE_CONTROLLERS)})",
    )
    g = p.add_argument_group("what each sample draws")
    for name, default, what in (
        ("mass", 5.0, "each link mass"),
        ("inertia", 5.0, "each link inertia"),
        ("com", 5.0, "each COM distance"),
        ("friction", 10.0, "each joint's fv, fs, d"),
    ):
        g.add_argument(
            f"--{name}-error",
            type=float,
            default=default,
            metavar="PCT",
            help=f"std of the controllers' factor on {what} [%%] (default {default:g})",
        )
    g.add_argument("--law", choices=("normal", "uniform"), default="normal", help="law of the factors")
    g.add_argument(
        "--encoder-noise",
        type=float,
        default=ENCODER_NOISE,
        metavar="RAD",
        help=f"encoder noise before quantization [rad rms] (default one count, {ENCODER_NOISE:.3g})",
    )
    g.add_argument("--fail-motor", choices=("1", "2", "3", "any"), help="a motor fails in every sample")
    g.add_argument(
        "--fail-time",
        type=float,
        nargs="+",
        metavar="T",
        help="its failure time [s], or a window T0 T1 of uniform times (default the whole trajectory)",
    )
    g.add_argument(
        "--torque-limit", type=float, metavar="NM", help="motor torque limit [N m] (default the DAC's)"
    )
    e = p.add_argument_group("execution")
    e.add_argument("--workers", type=int, help="local worker processes (default: the cores)")
    e.add_argument(
        "--scheduler", metavar="ADDRESS", help="run on this Dask scheduler instead (tcp://host:8786)"
    )
    e.add_argument("--seed", type=int, default=0, help="root seed of the study (default 0)")
    e.add_argument(
        "--out",
        metavar="DIR",
        help=f"write {RUNS_FILE} (every finished run: rerun to resume), montecarlo.json, .npz, .png into DIR",
    )
