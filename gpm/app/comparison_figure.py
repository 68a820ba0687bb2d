"""The figure of a controller comparison (PNG): RMSE per trajectory and controller, and the
sensitivity to model error. matplotlib's object API on the Agg canvas, as :mod:`gpm.app.figures`."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gpm.app.controller_comparison import ControllerComparison
from gpm.app.experiments import PAPER_RMSE_MM
from gpm.app.figures import figure


def plot_controller_comparison(comparison: ControllerComparison, path: str | Path) -> Path:
    """Top: RMSE (eq 34) [mm] of every controller on every trajectory (log scale), the paper's
    Tables 3-4 as black ticks on its PD and augmented PD; bottom: RMSE against the mass/inertia
    mismatch [%], one panel per trajectory. Returns the path written."""
    from matplotlib.ticker import NullFormatter

    rows = comparison.rows
    trajs = list(dict.fromkeys(r.trajectory for r in rows))
    ctls = list(dict.fromkeys(r.controller for r in rows))
    by = {(r.trajectory, r.controller): r for r in rows}
    fig = figure(1, 6.5)
    grid = fig.add_gridspec(2, max(1, len(trajs)), height_ratios=(1.2, 1.0))
    ax = fig.add_subplot(grid[0, :])
    width = 0.8 / len(ctls)
    x = np.arange(len(trajs))
    for j, c in enumerate(ctls):
        values = [by[(t, c)].rmse_mm if (t, c) in by else np.nan for t in trajs]
        ax.bar(x + (j - (len(ctls) - 1) / 2) * width, values, width, label=c)
        for i, t in enumerate(trajs):
            r = by.get((t, c))
            paper = None if r is None else PAPER_RMSE_MM.get((r.run.trajectory, r.run.speed), {}).get(c)
            if paper is not None:
                xi = x[i] + (j - (len(ctls) - 1) / 2) * width
                ax.plot([xi - width / 2, xi + width / 2], [paper, paper], color="k", lw=2)
    ax.set_xticks(x, trajs)
    ax.set_yscale("log")
    ax.set_ylabel("RMSE (eq 34) [mm]")
    ax.set_title("tracking error (black: the paper's Tables 3-4, real robot)", fontsize=9)
    ax.grid(alpha=0.3, axis="y")
    ax.legend(fontsize=8, ncol=len(ctls))
    ms = 100 * np.asarray(comparison.mismatches)
    first = None
    for i, t in enumerate(trajs):
        sub = fig.add_subplot(grid[1, i], sharey=first)
        first = sub if first is None else first
        for c in ctls:
            r = by.get((t, c))
            if r is not None and len(ms):
                sub.plot(
                    ms, [r.sensitivity[m] * 1e3 for m in comparison.mismatches], marker="o", ms=3, label=c
                )
        sub.set_yscale("log")
        sub.yaxis.set_minor_formatter(NullFormatter())
        sub.set_title(t, fontsize=9)
        sub.set_xlabel("model error [%]", fontsize=8)
        sub.tick_params(labelsize=8)
        sub.grid(alpha=0.3, which="both")
        if i == 0:
            sub.set_ylabel("RMSE [mm] vs mass, inertia error")
        else:
            sub.tick_params(labelleft=False)
    out = Path(path)
    fig.savefig(out, dpi=120)
    return out
