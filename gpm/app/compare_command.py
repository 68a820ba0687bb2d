"""``gpm compare``: controllers compared on trajectories (:mod:`gpm.app.controller_comparison`)."""

from __future__ import annotations

import argparse
from typing import Any

from controllers import CTC_GAINS, CTCGains
from gpm.app.cli_common import add_parser, emit, model_options, nominal_model, output_dir, progress
from gpm.app.comparison_figure import plot_controller_comparison
from gpm.app.controller_comparison import COMPARED, MISMATCHES, compare_controllers
from gpm.app.experiments import EXPERIMENTS
from gpm.trajectory_specs import SPEC_HELP

FIGURE = "controller-comparison.png"
"""The figure ``--out DIR`` writes."""


def ctc_options(p: argparse.ArgumentParser) -> None:
    """``--ctc-bandwidth``, ``--ctc-damping``, ``--ctc-observer`` (:class:`controllers.CTCGains`)."""
    g = p.add_argument_group("computed-torque gains (default: controllers.CTC_GAINS)")
    g.add_argument(
        "--ctc-bandwidth", type=float, metavar="W", help=f"wn [rad/s] (default {CTC_GAINS.bandwidth:g})"
    )
    g.add_argument("--ctc-damping", type=float, metavar="Z", help=f"zeta (default {CTC_GAINS.damping:g})")
    g.add_argument(
        "--ctc-observer",
        type=float,
        metavar="W",
        help=f"observer bandwidth [rad/s] (default {CTC_GAINS.observer:g})",
    )


def ctc_gains(args: argparse.Namespace) -> CTCGains:
    """The gains of :func:`ctc_options` (the defaults where not given)."""
    return CTCGains(
        CTC_GAINS.bandwidth if args.ctc_bandwidth is None else args.ctc_bandwidth,
        CTC_GAINS.damping if args.ctc_damping is None else args.ctc_damping,
        CTC_GAINS.observer if args.ctc_observer is None else args.ctc_observer,
    )


def cmd_compare(args: argparse.Namespace) -> int:
    """The comparison's table (or JSON), and its figure with ``--out``."""
    out = output_dir(args.out)
    comparison = compare_controllers(
        args.trajectories,
        args.controllers,
        mismatches=[m / 100.0 for m in args.mismatches],
        nominal=nominal_model(args),
        ctc_gains=ctc_gains(args),
        seed=args.seed,
        progress=progress,
    )
    obj = comparison.as_dict()
    text = comparison.table()
    if out is not None:
        path = plot_controller_comparison(comparison, out / FIGURE)
        obj["figures"] = [str(path)]
        text += f"\nfigure: {path}"
    emit(obj, args.json, text)
    return 0


def register_compare(sub: Any) -> None:
    p = add_parser(
        sub,
        "compare",
        cmd_compare,
        "compare controllers on trajectories: RMSE (eq 34), max error, peak torque, int tau^2, and the "
        "sensitivity to a mass/inertia error",
    )
    p.add_argument(
        "trajectories",
        nargs="*",
        metavar="TRAJECTORY",
        default=list(EXPERIMENTS),
        help=f"the references (default the paper's four): {SPEC_HELP}",
    )
    p.add_argument(
        "--controllers",
        nargs="+",
        metavar="C",
        default=list(COMPARED),
        help=f"controllers (default {' '.join(COMPARED)}; also apd-<strategy>, ctc[-task]-<strategy>)",
    )
    p.add_argument(
        "--mismatches",
        nargs="*",
        type=float,
        metavar="PCT",
        default=[100 * m for m in MISMATCHES],
        help="mass and inertia errors of the sensitivity [%%] (default 0 5 10 20; none: no sensitivity)",
    )
    p.add_argument("--out", metavar="DIR", help=f"write {FIGURE} into DIR")
    ctc_options(p)
    model_options(p)
