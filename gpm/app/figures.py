"""Figures (PNG): motor torques per distribution strategy, and tracking errors like Figs. 5-8.

matplotlib is imported inside the functions (an optional dependency) and used through its
object-oriented API with the Agg canvas: no pyplot, no global backend state.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from controllers import Comparison
from gpm import DependencyError


def figure(rows: int, height: float, width: float = 8.0) -> Any:
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ModuleNotFoundError as exc:
        raise DependencyError(
            'figures need matplotlib: pip install "gpm[plots]" (or run without figures)',
            package="matplotlib",
            extra="plots",
        ) from exc

    fig = Figure(figsize=(width, height * rows), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def plot_torque_panels(
    t: np.ndarray,
    torques: Mapping[str, np.ndarray],
    path: str | Path,
    limit: float | None = None,
    notes: Mapping[str, str] | None = None,
    title: str | None = None,
) -> Path:
    """One panel per label: three motor torques (N, 3) [N m] against time t (N,) [s].

    The motor limit [N m] is drawn dashed when it is within twice the largest torque; ``notes``
    are appended to the panels' titles. Returns the path written.
    """
    names = list(torques)
    fig = figure(max(1, len(names)), 2.0)
    axes = fig.subplots(max(1, len(names)), 1, sharex=True, squeeze=False)[:, 0]
    peak = max((float(np.abs(x).max()) for x in torques.values()), default=1.0)
    for ax, name in zip(axes, names, strict=False):
        tau = torques[name]
        for i in range(3):
            ax.plot(t[: len(tau)], tau[:, i], lw=1.0, label=f"motor {i + 1}")
        if limit is not None and limit <= 2.0 * peak:
            for sign in (-1.0, 1.0):
                ax.axhline(sign * limit, color="0.5", ls="--", lw=0.8)
        ax.set_title(f"{name}{(notes or {}).get(name, '')}", fontsize=9)
        ax.set_ylabel("torque [N m]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, ncol=3, loc="upper right")
    axes[-1].set_xlabel("time [s]")
    if title:
        fig.suptitle(title)
    out = Path(path)
    fig.savefig(out, dpi=120)
    return out


def plot_torques(comparison: Comparison, path: str | Path, title: str | None = None) -> Path:
    """One panel per strategy: the three motors' open-loop torques [N m] against time [s].

    The motor limits are drawn dashed when they are within twice the largest torque.
    Returns the path written.
    """
    notes = {
        name: f", RMSE {s.rmse * 1e3:.4f} mm" for name, s in comparison.stats.items() if np.isfinite(s.rmse)
    }
    limit = float(np.min(comparison.limit))
    return plot_torque_panels(comparison.t, comparison.torques, path, limit, notes, title)


def plot_tracking_errors(
    results: Mapping[str, Any], trajectory: object, path: str | Path, title: str | None = None
) -> Path:
    """X and Y tracking errors [mm] against time [s], one line per run (the paper's Figs. 5-8).

    Args:
        results: Simulation results (``gpm.SimulationResult``, with ``t`` and ``p``) by label,
            e.g. {"PD": ..., "Augmented PD": ...}.
        trajectory: Their common reference (``gpm.Trajectory``).
        path: PNG file to write.
        title: Figure title.

    Returns:
        The path written.
    """
    fig = figure(2, 2.2)
    ax_x, ax_y = fig.subplots(2, 1, sharex=True)
    for label, res in results.items():
        e = res.tracking_error(trajectory) * 1e3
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


def write_figures(
    runs: Sequence[Any], out_dir: str | Path, comparisons: Sequence[Comparison] = ()
) -> list[Path]:
    """PNG figures of tracking runs and distribution comparisons into ``out_dir`` (created).

    Per trajectory of ``runs`` (records with ``preset``, ``controller``, ``result`` and
    ``reference``, e.g. :class:`gpm.app.tracking_run.TrackingRun`): ``tracking-<preset>.png``,
    the X and Y errors of every controller against time (the paper's Figs. 5-8), and
    ``torques-<preset>.png``, the motor torques applied in each run. Per comparison:
    ``distribution-<trajectory>.png`` (:func:`plot_torques`).

    Returns:
        The paths written, in that order.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    groups: dict[str, list[Any]] = {}
    for r in runs:
        groups.setdefault(r.preset, []).append(r)
    paths = []
    for name, group in groups.items():
        label = {r.controller: r.result for r in group}
        ref = group[0].reference
        title = f"{name}: tracking error (desired - actual)"
        paths.append(plot_tracking_errors(label, ref, out / f"tracking-{name}.png", title))
        torques = {r.controller: np.asarray(r.result.tau) for r in group}
        notes = {r.controller: f", RMSE {r.rmse_mm:.4f} mm" for r in group}
        limit = float(group[0].result.plant.torque_limit)
        t = np.asarray(group[0].result.t)
        path = out / f"torques-{name}.png"
        paths.append(plot_torque_panels(t, torques, path, limit, notes, f"{name}: motor torques"))
    for c in comparisons:
        title = f"{c.trajectory}: open-loop feed-forward per distribution strategy"
        paths.append(plot_torques(c, out / f"distribution-{c.trajectory}.png", title))
    return paths
