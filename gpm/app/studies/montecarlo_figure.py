"""The PNG of a Monte Carlo study: per figure of a run, its distribution over the samples for every
controller (box: quartiles, whiskers: 5th and 95th percentiles, points: every sample; the mean's
95 % interval as a bar), with each controller's infeasible fraction and its saturated part."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gpm.app.figures import figure
from gpm.app.studies.montecarlo_result import METRICS, MonteCarloResult

FIGURE = "montecarlo.png"
"""The file name of the figure in a study's output directory."""


def plot_montecarlo(result: MonteCarloResult, path: str | Path) -> Path:
    """Write the figure of ``result`` to ``path`` (PNG); returns the path.

    A panel per figure of :data:`gpm.app.studies.montecarlo_result.METRICS`, logarithmic where the
    controllers' values span more than a factor 20.
    """
    arrays = result.arrays()
    names = [str(n) for n in arrays["controllers"]]
    fig = figure(2, 3.4, width=11.0)
    axes = fig.subplots(2, 2).ravel()
    rng = np.random.default_rng(0)  # the points' horizontal jitter only
    labels = [
        f"{n}\ninfeasible {s.infeasible_fraction:.0%}\nsaturated {s.saturated_fraction:.0%}"
        for n, s in zip(names, result.summaries, strict=True)
    ]
    for ax, (key, title) in zip(axes, METRICS.items(), strict=True):
        table = arrays[key]
        data = [row[np.isfinite(row)] for row in table]
        ax.boxplot(data, whis=(5, 95), showfliers=False, widths=0.5, medianprops={"color": "k"})
        for i, values in enumerate(data, start=1):
            x = i + 0.12 * rng.uniform(-1.0, 1.0, len(values))
            ax.plot(x, values, ".", ms=2.5, alpha=0.35, color=f"C{i - 1}")
            s = result.summaries[i - 1].metrics[key]
            if np.isfinite(s.ci95[0]):
                ax.errorbar(
                    i + 0.32,
                    s.mean,
                    yerr=[[s.mean - s.ci95[0]], [s.ci95[1] - s.mean]],
                    fmt="o",
                    ms=3,
                    color="k",
                    capsize=2,
                    lw=1,
                )
        finite = np.concatenate([d for d in data if len(d)] or [np.ones(1)])
        positive = finite[finite > 0]
        if len(positive) and positive.max() > 20 * positive.min():
            ax.set_yscale("log")
        ax.set_xticks(range(1, len(names) + 1), labels, fontsize=7)
        ax.set_title(title, fontsize=9)
        ax.grid(alpha=0.3, axis="y")
    o = result.options
    fig.suptitle(
        f"{result.trajectory}: {o.samples} samples (seed {result.seed}); model error sigma mass "
        f"{o.error.mass:.0%}, inertia {o.error.inertia:.0%}, COM {o.error.com:.0%}, friction "
        f"{o.error.friction:.0%}"
        + ("" if o.torque_limit is None else f"; torque limit {o.torque_limit:g} N m")
        + ("" if o.failure is None else f"; motor {o.failure.motor or 'any'} fails")
        + "; black: mean and its 95 % interval",
        fontsize=9,
    )
    out = Path(path)
    fig.savefig(out, dpi=110)
    return out
