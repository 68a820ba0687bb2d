"""The ``gpm`` command line: a thin layer over :mod:`gpm`, :mod:`controllers` and :mod:`identification`.

This is the one module allowed to import all three packages (and :mod:`benchmarks`). Every
subcommand accepts ``--json`` and then prints exactly one JSON object on stdout; progress and
warnings go to stderr. Subcommands:

- ``info``: the model's figures at the centre of the paper's circle;
- ``track``: one experiment under one controller (RMSE of eq 34, figures with ``--out``);
- ``distribute``: the torque-distribution comparison along a trajectory;
- ``identify``: a simulated identification run (or a real log, ``--log``), both methods;
- ``reproduce``: the paper's four experiments x (pd, apd, apd-qp), the distribution comparison,
  the identification, and the figures into ``--out``;
- ``bench``: the benchmark suite against the closed-form numpy baseline.

The plant is always the truth (``gpm.Robot()``: Table 1; ``gpm.PlantParams()``: Table 2
friction, 16-bit commands, 17-bit encoders); the controllers use
:data:`controllers.nominal.NOMINAL` unless ``--perfect-model`` or the ``--nominal-*`` factors.
"""

from __future__ import annotations

import argparse
import json
import sys
import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np

import gpm
from gpm._json import jsonable


def _progress(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def _emit(obj: dict, as_json: bool, text: str) -> None:
    if as_json:
        print(json.dumps(jsonable(obj), allow_nan=False))
    else:
        print(text)


def _nominal(args: argparse.Namespace) -> Any:
    from controllers.nominal import NOMINAL, PERFECT, NominalModel

    if args.perfect_model:
        return PERFECT
    f = {
        k: getattr(args, f"nominal_{k}")
        for k in ("mass", "inertia", "com", "friction")
        if getattr(args, f"nominal_{k}") is not None
    }
    return NominalModel(**{**NOMINAL.as_dict(), **f}) if f else NOMINAL


def _model_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("controllers' model (default: controllers.nominal.NOMINAL)")
    g.add_argument("--perfect-model", action="store_true", help="controllers use the plant's truth")
    for name, what in (("mass", "link masses"), ("inertia", "link inertias"), ("com", "COM distances")):
        g.add_argument(f"--nominal-{name}", type=float, metavar="F", help=f"factor on the true {what}")
    g.add_argument("--nominal-friction", type=float, metavar="F", help="factor on the true friction (eq 23)")
    p.add_argument("--seed", type=int, default=0, help="seed of every random element (default 0)")


def cmd_info(args: argparse.Namespace) -> int:
    """The model's figures at the centre of the paper's circle."""
    robot = gpm.Robot()
    p = np.array([0.2165, 0.250])
    theta = robot.inverse_kinematics(p)
    M = robot.mass_matrix(theta)
    sing = robot.singularity(theta)
    obj = {
        "model": robot.model.name,
        "nq": robot.model.nq,
        "p_m": p,
        "theta_rad": theta,
        "mass_matrix": M,
        "constraint_residual_m": robot.constraint_residual(theta),
        "cond_active": sing.cond_active,
        "cond_pairs": sing.cond_pairs,
    }
    text = "\n".join(
        [
            f"GPM2002 Pinocchio model '{robot.model.name}': nq={robot.model.nq}, 2 loop closures",
            f"at p = {p} m: theta = {np.round(theta, 4)} rad",
            f"M (paper coordinates, kg m^2):\n{np.round(M, 5)}",
            f"|H| = {np.abs(robot.constraint_residual(theta)).max():.2e} m, "
            f"cond(G_a) = {sing.cond_active:.3f}, pairs = {np.round(sing.cond_pairs, 3)}",
        ]
    )
    _emit(obj, args.json, text)
    return 0


def cmd_track(args: argparse.Namespace) -> int:
    """One experiment under one controller."""
    from controllers import experiments

    run = experiments.track(args.trajectory, args.controller, nominal=_nominal(args), seed=args.seed)
    obj = run.as_dict()
    text = run.table()
    if args.out:
        paths = experiments.write_figures([run], args.out)
        obj["figures"] = [str(p) for p in paths]
        text += "\nfigures:\n" + "\n".join(str(p) for p in paths)
    _emit(obj, args.json, text)
    return 0


def cmd_distribute(args: argparse.Namespace) -> int:
    """The torque-distribution comparison along a trajectory."""
    from controllers import experiments

    comparison = experiments.distribute(
        args.trajectory,
        args.strategies,
        closed_loop=args.closed_loop,
        nominal=_nominal(args),
        seed=args.seed,
    )
    obj = comparison.as_dict()
    text = f"distribution along {comparison.trajectory}:\n{comparison.table()}"
    if args.out:
        paths = experiments.write_figures([], args.out, [comparison])
        obj["figures"] = [str(p) for p in paths]
        text += "\nfigures:\n" + "\n".join(str(p) for p in paths)
    _emit(obj, args.json, text)
    return 0


def _identify_log(args: argparse.Namespace) -> tuple[dict, str]:
    """Both methods on a real (or saved) log: no truth to compare with."""
    import identification as ident

    report = ident.identify_log(ident.RunLog.load(args.log), cutoff=args.cutoff, source=str(args.log))
    return report.as_dict(), report.table()


def _identify_sim(args: argparse.Namespace, progress: Any) -> Any:
    import controllers
    import identification as ident

    factory = controllers.AugmentedPD if args.controller == "apd" else controllers.PD
    return ident.identify(
        None, factory, excitation=args.excitation, exact=args.exact, seed=args.seed, progress=progress
    )


def cmd_identify(args: argparse.Namespace) -> int:
    """A simulated identification run on the GPM2002 (or a log file), both methods."""
    if args.log:
        obj, text = _identify_log(args)
    else:
        report = _identify_sim(args, _progress)
        obj, text = report.as_dict(), report.table()
    _emit(obj, args.json, text)
    return 0


def cmd_reproduce(args: argparse.Namespace) -> int:
    """The paper's experiments, the distribution comparison, the identification, the figures."""
    from controllers.reproduce import reproduce

    out = None if args.no_figures else args.out
    rep = reproduce(_progress, out=out, failures=args.failures, nominal=_nominal(args), seed=args.seed)
    obj = rep.as_dict()
    text = rep.table()
    if not args.no_identify:
        args.exact, args.controller = False, "apd"
        for key, args.excitation, what in (
            ("identification", False, "the paper's circle"),
            ("identification_excitation", True, "the optimized Fourier excitation"),
        ):
            report = _identify_sim(args, _progress)
            obj[key] = report.as_dict()
            text += f"\n\nidentification along {what} (simulated, quantized encoders):\n{report.table()}"
    _emit(obj, args.json, text)
    return 0


def cmd_bench(args: argparse.Namespace) -> int:
    """The benchmark suite (medians; targets of issue 6)."""
    from benchmarks.suite import run

    report = run(quick=args.quick, progress=_progress)
    _emit(report.as_dict(), args.json, report.table())
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="gpm", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"gpm {gpm.__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    presets = sorted(gpm.PRESETS)

    def add(name: str, func: Any, help: str) -> argparse.ArgumentParser:
        p = sub.add_parser(name, help=help, description=help)
        p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
        p.set_defaults(func=func)
        return p

    add("info", cmd_info, "print the model's figures")

    p = add("track", cmd_track, "one paper experiment under one controller (RMSE of eq 34)")
    p.add_argument("trajectory", nargs="?", default="circle-0.2", choices=presets)
    p.add_argument(
        "--controller", default="apd-qp", help="pd, apd (eq 32), apd-qp, or apd-<strategy> (default apd-qp)"
    )
    p.add_argument("--out", metavar="DIR", help="write the PNG figures into DIR")
    _model_options(p)

    p = add("distribute", cmd_distribute, "compare the torque-distribution strategies along a trajectory")
    p.add_argument("trajectory", nargs="?", default="circle-0.2", choices=presets)
    p.add_argument("--strategies", nargs="+", metavar="S", help="strategies (default: all)")
    p.add_argument("--closed-loop", action="store_true", help="also run each in closed loop (tracking RMSE)")
    p.add_argument("--out", metavar="DIR", help="write the PNG figure into DIR")
    _model_options(p)

    p = add("identify", cmd_identify, "identify friction and dynamics from a simulated run or a log")
    p.add_argument("--log", metavar="FILE", help="identify from a log (CSV or NPZ, identification.RunLog)")
    p.add_argument("--cutoff", type=float, default=20.0, help="low-pass cut-off for --log [Hz] (default 20)")
    p.add_argument("--excitation", action="store_true", help="the optimized Fourier excitation")
    p.add_argument("--exact", action="store_true", help="identify from the simulator's true states")
    p.add_argument("--controller", choices=("pd", "apd"), default="apd", help="controller of the run")
    p.add_argument("--seed", type=int, default=0, help="seed of every random element (default 0)")

    p = add("reproduce", cmd_reproduce, "the paper's experiments, distribution comparison, identification")
    p.add_argument("--out", metavar="DIR", default="results", help="figures directory (default results)")
    p.add_argument("--no-figures", action="store_true", help="write no figures")
    p.add_argument("--no-identify", action="store_true", help="skip the identification run")
    p.add_argument("--failures", action="store_true", help="also fail each motor in turn (apd-qp)")
    _model_options(p)

    p = add("bench", cmd_bench, "benchmarks against the closed-form numpy baseline")
    p.add_argument("--quick", action="store_true", help="few repetitions (a smoke run)")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``gpm`` console script."""
    args = build_parser().parse_args(argv)
    with warnings.catch_warnings():
        warnings.simplefilter("default")  # identification warnings reach stderr once each
        try:
            return int(args.func(args))
        except gpm.GpmError as exc:
            print(f"gpm: error: {exc}", file=sys.stderr)
            return 2
        except ModuleNotFoundError as exc:
            if exc.name != "matplotlib":
                raise
            msg = 'figures need matplotlib: pip install "gpm[plots]" (or run without figures)'
            print(f"gpm: error: {msg}", file=sys.stderr)
            return 2


if __name__ == "__main__":
    raise SystemExit(main())
