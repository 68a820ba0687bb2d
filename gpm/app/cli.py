"""The ``gpm`` command line: a thin layer over :mod:`gpm`, :mod:`controllers` and :mod:`identification`.

Every subcommand accepts ``--json`` and then prints exactly one JSON object on stdout (an error
too: ``{"error": ...}``); progress and warnings go to stderr. Bad input ends with
``gpm: error: ...`` on stderr and exit status 2, before any work is done where it can be checked
first (an unwritable ``--out``). The subcommands are defined in :mod:`gpm.app.commands`:

- ``info``: the model's figures at the centre of the paper's circle;
- ``track``: one experiment under one controller (RMSE of eq 34, figures with ``--out``);
- ``distribute``: the torque-distribution comparison along a trajectory;
- ``compare``: controllers (pd, apd, apd-qp, ctc, ctc-task, ...) compared on trajectories, with the
  sensitivity to model error (:mod:`gpm.app.compare_command`);
- ``animate``: one run replayed as a GIF or MP4 (:mod:`gpm.app.animate_command`);
- ``identify``: a simulated identification run (or a real log, ``--log``), both methods;
- ``reproduce``: the paper's four experiments x (pd, apd, apd-qp), the distribution comparison,
  the identification, and the figures into ``--out``;
- ``bench``: the benchmark suite against the closed-form numpy baseline;
- ``study map``, ``study montecarlo``: workspace maps, and Monte Carlo robustness on local worker
  processes or a Dask cluster (:mod:`gpm.app.study_command`).

The plant is always the truth (``gpm.Robot()``: Table 1; ``gpm.PlantParams()``: Table 2
friction, 16-bit commands, 17-bit encoders); the controllers use :data:`controllers.NOMINAL`
unless ``--perfect-model`` or the ``--nominal-*`` factors.
"""

from __future__ import annotations

import argparse
import json
import sys
import warnings
from collections.abc import Sequence

import gpm
from gpm.app import commands
from gpm.json_values import jsonable


class _UsageError(Exception):
    """A command line argparse refuses: the message and the usage of the (sub)command."""

    def __init__(self, message: str, usage: str) -> None:
        super().__init__(message)
        self.usage = usage


class _Parser(argparse.ArgumentParser):
    """argparse whose errors reach :func:`main`, which reports them (JSON too under ``--json``)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise _UsageError(f"{self.prog}: error: {message}", self.format_usage())


DESCRIPTION = (
    "Model, simulate, control and identify the GPM2002 redundantly actuated planar parallel "
    "manipulator (Zhang et al. 2007), and compare how its three motors share the torque."
)
"""What ``gpm --help`` says first (plain text: argparse does not render reST)."""


def build_parser() -> argparse.ArgumentParser:
    """The parser of every subcommand (:mod:`gpm.app.commands`)."""
    parser = _Parser(prog="gpm", description=DESCRIPTION)
    parser.add_argument("--version", action="version", version=f"gpm {gpm.__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for register in commands.REGISTRY:
        register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``gpm`` console script."""
    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        args = build_parser().parse_args(argv)
    except _UsageError as exc:
        if "--json" in argv:
            print(json.dumps({"error": str(exc), "kind": "usage"}))
        print(f"{exc.usage}{exc}", file=sys.stderr)
        return 2
    with warnings.catch_warnings():
        warnings.simplefilter("default")  # identification warnings reach stderr once each
        try:
            return int(args.func(args))
        except gpm.GpmError as exc:
            if getattr(args, "json", False):
                print(json.dumps(jsonable({"error": str(exc), "kind": type(exc).__name__}), allow_nan=False))
            print(f"gpm: error: {exc}", file=sys.stderr)
            return 2


if __name__ == "__main__":
    raise SystemExit(main())
