"""The ``gpm`` command line: a thin layer over :mod:`gpm`, :mod:`controllers` and :mod:`identification`.

This is the one module allowed to import all three packages. Every subcommand accepts ``--json``
and then prints exactly one JSON object on stdout; progress goes to stderr.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence

import numpy as np

import gpm


def _progress(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def _emit(obj: dict, as_json: bool, text: str) -> None:
    if as_json:
        print(json.dumps(obj, indent=None, default=_json_default))
    else:
        print(text)


def _json_default(x: object) -> object:
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, np.generic):
        return x.item()
    raise TypeError(f"not JSON serialisable: {type(x).__name__}")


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


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="gpm", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"gpm {gpm.__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    p_info = sub.add_parser("info", help="print the model's figures")
    p_info.add_argument("--json", action="store_true", help="print one JSON object")
    p_info.set_defaults(func=cmd_info)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``gpm`` console script."""
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except gpm.GpmError as exc:
        print(f"gpm: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
