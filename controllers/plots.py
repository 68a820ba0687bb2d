"""Figures (PNG): motor torques per distribution strategy, and tracking errors like Figs. 5-8.

matplotlib is imported inside the functions (an optional dependency) and used through its
object-oriented API with the Agg canvas: no pyplot, no global backend state.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from controllers.compare import Comparison, tracking_error


def _figure(rows: int, height: float) -> Any:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8.0, height * rows), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def plot_torques(comparison: Comparison, path: str | Path, title: str | None = None) -> Path:
    """One panel per strategy: the three motors' open-loop torques [N m] against time [s].

    The motor limits are drawn dashed when they are within twice the largest torque.
    Returns the path written.
    """
    names = list(comparison.torques)
    fig = _figure(max(1, len(names)), 2.0)
    axes = fig.subplots(max(1, len(names)), 1, sharex=True, squeeze=False)[:, 0]
    peak = max((float(np.abs(x).max()) for x in comparison.torques.values()), default=1.0)
    for ax, name in zip(axes, names, strict=False):
        tau = comparison.torques[name]
        for i in range(3):
            ax.plot(comparison.t, tau[:, i], lw=1.0, label=f"motor {i + 1}")
        lim = float(np.min(comparison.limit))
        if lim <= 2.0 * peak:
            for sign in (-1.0, 1.0):
                ax.axhline(sign * lim, color="0.5", ls="--", lw=0.8)
        rmse = comparison.stats[name].rmse
        extra = f", RMSE {rmse * 1e3:.4f} mm" if np.isfinite(rmse) else ""
        ax.set_title(f"{name}{extra}", fontsize=9)
        ax.set_ylabel("torque [N m]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, ncol=3, loc="upper right")
    axes[-1].set_xlabel("time [s]")
    if title:
        fig.suptitle(title)
    out = Path(path)
    fig.savefig(out, dpi=120)
    return out


def plot_tracking_errors(
    results: Mapping[str, Any], trajectory: object, path: str | Path, title: str | None = None
) -> Path:
    """X and Y tracking errors [mm] against time [s], one line per run (the paper's Figs. 5-8).

    Args:
        results: Simulation results (``gpm.SimulationResult``, with ``t`` and ``p``) by label,
            e.g. {"PD": ..., "Augmented PD": ...}.
        trajectory: Their common reference (``t``, ``p``, or a ``sample`` method).
        path: PNG file to write.
        title: Figure title.

    Returns:
        The path written.
    """
    fig = _figure(2, 2.2)
    ax_x, ax_y = fig.subplots(2, 1, sharex=True)
    for label, res in results.items():
        e = tracking_error(res, trajectory) * 1e3
        ax_x.plot(res.t, e[:, 0], lw=1.0, label=label)
        ax_y.plot(res.t, e[:, 1], lw=1.0, label=label)
    ax_x.set_ylabel("X error [mm]")
    ax_y.set_ylabel("Y error [mm]")
    ax_y.set_xlabel("time [s]")
    for ax in (ax_x, ax_y):
        ax.grid(alpha=0.3)
    ax_x.legend(fontsize=8)
    if title:
        fig.suptitle(title)
    out = Path(path)
    fig.savefig(out, dpi=120)
    return out
