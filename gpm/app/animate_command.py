"""``gpm animate``: one run replayed as a GIF (or an MP4 with ffmpeg), :mod:`gpm.app.animation`."""

from __future__ import annotations

import argparse
import time
from typing import Any

from gpm.app.animation import Replay
from gpm.app.cli_common import add_parser, emit, model_options, nominal_model, output_file
from gpm.app.compare_command import ctc_gains, ctc_options
from gpm.app.experiments import track
from gpm.trajectory_specs import SPEC_HELP


def cmd_animate(args: argparse.Namespace) -> int:
    """Simulate the trajectory under the controller (as ``gpm track``) and write its replay."""
    out = output_file(args.out, (".gif", ".mp4"))
    run = track(
        args.trajectory,
        args.controller,
        nominal=nominal_model(args),
        ctc_gains=ctc_gains(args),
        seed=args.seed,
    )
    t0 = time.perf_counter()
    title = f"{run.controller} on {run.preset}: RMSE {run.rmse_mm:.4f} mm"
    replay = Replay(run.result, run.reference, speed=args.speed, fps=args.fps, title=title)
    path = replay.save(out)
    wall = time.perf_counter() - t0
    frames = len(replay)
    obj = {
        "path": str(path),
        "format": path.suffix.lstrip("."),
        "frames": frames,
        "fps": args.fps,
        "speed": args.speed,
        "duration_s": run.result.duration,
        "render_time_s": wall,
        "run": run.as_dict(),
    }
    text = (
        f"{run.table()}\nreplay: {path} ({frames} frames at {args.fps:g} fps, x{args.speed:g}, {wall:.1f} s)"
    )
    emit(obj, args.json, text)
    return 0


def register_animate(sub: Any) -> None:
    p = add_parser(
        sub,
        "animate",
        cmd_animate,
        "replay one run as an animation: chains, paths, magnified error, motor torques",
    )
    p.add_argument("trajectory", nargs="?", default="circle-0.2", help=f"the reference: {SPEC_HELP}")
    p.add_argument("--controller", default="apd-qp", help="as gpm track --controller (default apd-qp)")
    p.add_argument(
        "--out",
        metavar="FILE",
        default="run.gif",
        help="a .gif, or .mp4 when ffmpeg is installed (default run.gif)",
    )
    p.add_argument("--speed", type=float, default=1.0, help="multiple of real time (default 1)")
    p.add_argument("--fps", type=float, default=25.0, help="frames per second (default 25)")
    ctc_options(p)
    model_options(p)
