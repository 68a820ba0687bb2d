"""PNG heat maps of :class:`gpm.app.studies.maps.WorkspaceMaps`, with the workspace boundary and
the paper's four paths drawn: one per map, and an overview of what matters to choose a strategy
(``map-overview.png``: isotropy, least peak torque, room for a preload, what the worst single motor
failure costs)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

import gpm
from gpm.app.figures import figure
from gpm.app.studies.maps import UNITS, WorkspaceMaps

TITLES = {
    "cond_active": "condition number of G_a (three motors)",
    "cond_pair": "condition number of the two chains left by a failed motor",
    "null_share": "|n_j|: share of motor j in the internal force (0: singular if it fails)",
    "minnorm_peak": "minimum-norm torque per unit force, worst direction",
    "failed_peak": "two-motor torque per unit force, worst direction",
    "minmax_peak": "least peak motor torque per unit force, worst direction",
    "preload": "largest preload within the torque limit at rest",
}
LOG_SCALE = {"cond_active", "cond_pair", "failed_peak"}


def _panel(
    fig,
    ax,
    maps: WorkspaceMaps,
    values: np.ndarray,
    name: str,
    title: str,
    log: bool | None = None,
    vmax: float | None = None,
) -> None:
    log = name in LOG_SCALE if log is None else log
    data = np.log10(values) if log else values
    top = None if vmax is None else (np.log10(vmax) if log else vmax)
    mesh = ax.pcolormesh(
        maps.x, maps.y, np.ma.masked_invalid(data), shading="nearest", cmap="viridis", vmax=top
    )
    ax.contour(maps.x, maps.y, maps.valid.astype(float), levels=[0.5], colors="k", linewidths=0.8)
    for preset in sorted(gpm.PRESETS):
        p = gpm.preset(preset).p
        ax.plot(p[:, 0], p[:, 1], lw=0.8, color="w" if preset.startswith("circle") else "0.9")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title, fontsize=8)
    unit = UNITS.get(name, "-")
    bar = fig.colorbar(mesh, ax=ax, shrink=0.8)
    bar.set_label(f"log10 ({unit})" if log else f"[{unit}]")


def write_map_figures(maps: WorkspaceMaps, directory: str | Path) -> list[Path]:
    """One PNG per map into ``directory`` (``map-<name>.png``); the failure maps have a panel per
    failed motor. Returns the paths written."""
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, title in TITLES.items():
        values = getattr(maps, name)
        layers = values if values.ndim == 3 else values[None]
        fig = figure(1, 4.2, width=5.0 * len(layers))
        axes = fig.subplots(1, len(layers), squeeze=False)[0]
        for j, (ax, layer) in enumerate(zip(axes, layers, strict=True)):
            label = title if len(layers) == 1 else f"{title}\nmotor {j + 1} failed"
            _panel(fig, ax, maps, layer, name, label)
        path = out / f"map-{name}.png"
        fig.savefig(path, dpi=110)
        paths.append(path)
    paths.append(write_overview(maps, out / "map-overview.png"))
    return paths


def write_overview(maps: WorkspaceMaps, path: str | Path) -> Path:
    """Four panels: cond(G_a) (log), the least peak torque per unit force (min-max), the largest
    preload, and the worst single motor failure's cost, max_j failed_peak[j] / minnorm_peak (log,
    the contour where it doubles the torque). Returns the path written."""
    fig = figure(2, 4.2, width=10.0)
    axes = fig.subplots(2, 2).ravel()
    worst = np.max(maps.failed_peak / maps.minnorm_peak[None], axis=0)
    _panel(fig, axes[0], maps, maps.cond_active, "cond_active", TITLES["cond_active"])
    _panel(fig, axes[1], maps, maps.minmax_peak, "minmax_peak", TITLES["minmax_peak"] + " [N m/N]")
    _panel(
        fig, axes[2], maps, maps.preload, "preload", f"largest preload within {maps.limit:.3g} N m at rest"
    )
    _panel(
        fig,
        axes[3],
        maps,
        worst,
        "failure_cost",
        "worst single motor failure: two-motor / three-motor torque\n(worst direction; white: x2; "
        "colours stop at x10)",
        log=True,
        vmax=10.0,
    )
    axes[3].contour(maps.x, maps.y, np.nan_to_num(worst, nan=0.0), levels=[2.0], colors="w", linewidths=0.8)
    out = Path(path)
    fig.savefig(out, dpi=110)
    return out
