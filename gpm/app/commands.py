"""The subcommands of ``gpm`` (:mod:`gpm.app.cli`): each a ``register(subparsers)`` function in
:data:`REGISTRY` and the command function it binds. Flags, subcommands and JSON keys are a contract
with users: add, never rename silently."""

from __future__ import annotations

import argparse
from collections.abc import Callable
from typing import Any

import numpy as np

import controllers
import gpm
import identification
from gpm.app.animate_command import register_animate
from gpm.app.cli_common import add_parser as _add
from gpm.app.cli_common import emit, model_options, nominal_model, output_dir, progress
from gpm.app.compare_command import register_compare
from gpm.app.study_command import register_study
from gpm.trajectory_specs import SPEC_HELP


# ---------------------------------------------------------------------------- info
def cmd_info(args: argparse.Namespace) -> int:
    """The model's figures at the centre of the paper's circle."""
    robot = gpm.Robot()
    p = np.array([0.2165, 0.250])
    theta = robot.inverse_kinematics(p)
    M = robot.mass_matrix(theta)
    sing = robot.singularity(theta)
    residual = robot.constraint_residual(theta)
    obj = {
        "model": robot.model.name,
        "nq": robot.model.nq,
        "p_m": p,
        "theta_rad": theta,
        "mass_matrix": M,
        "constraint_residual_m": residual,
        "cond_active": sing.cond_active,
        "cond_pairs": sing.cond_pairs,
    }
    text = "\n".join(
        [
            f"GPM2002 Pinocchio model '{robot.model.name}': nq={robot.model.nq}, 2 loop closures",
            f"at p = {p} m: theta = {np.round(theta, 4)} rad",
            f"M (paper coordinates, kg m^2):\n{np.round(M, 5)}",
            f"|H| = {np.abs(residual).max():.2e} m, "
            f"cond(G_a) = {sing.cond_active:.3f}, pairs = {np.round(sing.cond_pairs, 3)}",
        ]
    )
    emit(obj, args.json, text)
    return 0


def register_info(sub: Any) -> None:
    _add(sub, "info", cmd_info, "print the model's figures")


# ---------------------------------------------------------------------------- track, distribute
def cmd_track(args: argparse.Namespace) -> int:
    """One experiment under one controller."""
    from gpm.app import experiments, figures

    out = output_dir(args.out)
    run = experiments.track(args.trajectory, args.controller, nominal=nominal_model(args), seed=args.seed)
    obj = run.as_dict()
    text = run.table()
    if out is not None:
        paths = figures.write_figures([run], out)
        obj["figures"] = [str(p) for p in paths]
        text += "\nfigures:\n" + "\n".join(str(p) for p in paths)
    emit(obj, args.json, text)
    return 0


def register_track(sub: Any) -> None:
    p = _add(sub, "track", cmd_track, "one paper experiment under one controller (RMSE of eq 34)")
    p.add_argument("trajectory", nargs="?", default="circle-0.2", help=f"the reference: {SPEC_HELP}")
    p.add_argument(
        "--controller",
        default="apd-qp",
        help="pd, apd (eq 32), apd-qp, apd-<strategy>, or the computed torque ctc, ctc-task, "
        "ctc[-task]-<strategy> (default apd-qp)",
    )
    p.add_argument("--out", metavar="DIR", help="write the PNG figures into DIR")
    model_options(p)


def cmd_distribute(args: argparse.Namespace) -> int:
    """The torque-distribution comparison along a trajectory."""
    from gpm.app import experiments, figures

    out = output_dir(args.out)
    comparison = experiments.distribute(
        args.trajectory,
        args.strategies,
        closed_loop=args.closed_loop,
        nominal=nominal_model(args),
        seed=args.seed,
    )
    obj = comparison.as_dict()
    text = f"distribution along {comparison.trajectory}:\n{comparison.table()}"
    if out is not None:
        paths = figures.write_figures([], out, [comparison])
        obj["figures"] = [str(p) for p in paths]
        text += "\nfigures:\n" + "\n".join(str(p) for p in paths)
    emit(obj, args.json, text)
    return 0


def register_distribute(sub: Any) -> None:
    p = _add(
        sub, "distribute", cmd_distribute, "compare the torque-distribution strategies along a trajectory"
    )
    p.add_argument("trajectory", nargs="?", default="circle-0.2", help=f"the reference: {SPEC_HELP}")
    p.add_argument("--strategies", nargs="+", metavar="S", help="strategies (default: all)")
    p.add_argument("--closed-loop", action="store_true", help="also run each in closed loop (tracking RMSE)")
    p.add_argument("--out", metavar="DIR", help="write the PNG figure into DIR")
    model_options(p)


# ---------------------------------------------------------------------------- identify
def cmd_identify(args: argparse.Namespace) -> int:
    """A simulated identification run on the GPM2002 (or a log file), both methods."""
    if args.log:
        report: Any = identification.identify_log(
            identification.RunLog.load(args.log), cutoff=args.cutoff, source=str(args.log)
        )
    else:
        factory = controllers.AugmentedPD if args.controller == "apd" else controllers.PD
        report = identification.identify(
            None, factory, excitation=args.excitation, exact=args.exact, seed=args.seed, progress=progress
        )
    emit(report.as_dict(), args.json, report.table())
    return 0


def register_identify(sub: Any) -> None:
    p = _add(sub, "identify", cmd_identify, "identify friction and dynamics from a simulated run or a log")
    p.add_argument("--log", metavar="FILE", help="identify from a log (CSV or NPZ, identification.RunLog)")
    p.add_argument("--cutoff", type=float, default=20.0, help="low-pass cut-off for --log [Hz] (default 20)")
    p.add_argument("--excitation", action="store_true", help="the optimized Fourier excitation")
    p.add_argument("--exact", action="store_true", help="identify from the simulator's true states")
    p.add_argument("--controller", choices=("pd", "apd"), default="apd", help="controller of the run")
    p.add_argument("--seed", type=int, default=0, help="seed of every random element (default 0)")


# ---------------------------------------------------------------------------- reproduce, bench
def cmd_reproduce(args: argparse.Namespace) -> int:
    """The paper's experiments, the distribution comparison, the identification, the figures."""
    from gpm.app.reproduction import reproduce

    out = None if args.no_figures else output_dir(args.out)
    rep = reproduce(
        progress,
        out=out,
        failures=args.failures,
        identify=not args.no_identify,
        nominal=nominal_model(args),
        seed=args.seed,
    )
    emit(rep.as_dict(), args.json, rep.table())
    return 0


def register_reproduce(sub: Any) -> None:
    p = _add(
        sub, "reproduce", cmd_reproduce, "the paper's experiments, distribution comparison, identification"
    )
    p.add_argument("--out", metavar="DIR", default="results", help="figures directory (default results)")
    p.add_argument("--no-figures", action="store_true", help="write no figures")
    p.add_argument("--no-identify", action="store_true", help="skip the identification run")
    p.add_argument("--failures", action="store_true", help="also fail each motor in turn (apd-qp)")
    model_options(p)


def cmd_bench(args: argparse.Namespace) -> int:
    """The benchmark suite (medians; the targets are printed beside the figures)."""
    from gpm.app.bench.suite import run

    report = run(quick=args.quick, progress=progress)
    emit(report.as_dict(), args.json, report.table())
    return 0


def register_bench(sub: Any) -> None:
    p = _add(sub, "bench", cmd_bench, "benchmarks against the closed-form numpy baseline")
    p.add_argument("--quick", action="store_true", help="few repetitions (a smoke run)")


REGISTRY: tuple[Callable[[Any], None], ...] = (
    register_info,
    register_track,
    register_distribute,
    register_compare,
    register_animate,
    register_identify,
    register_reproduce,
    register_bench,
    register_study,
)
"""The subcommands in the order of ``gpm --help``."""
