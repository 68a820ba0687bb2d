"""PNG heat maps of :class:`gpm.app.studies.maps.WorkspaceMaps`, with the workspace boundary and
the paper's four paths drawn."""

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


def _panel(fig, ax, maps: WorkspaceMaps, values: np.ndarray, name: str, title: str) -> None:
    data = np.log10(values) if name in LOG_SCALE else values
    mesh = ax.pcolormesh(maps.x, maps.y, np.ma.masked_invalid(data), shading="nearest", cmap="viridis")
    ax.contour(maps.x, maps.y, maps.valid.astype(float), levels=[0.5], colors="k", linewidths=0.8)
    for preset in sorted(gpm.PRESETS):
        p = gpm.preset(preset).p
        ax.plot(p[:, 0], p[:, 1], lw=0.8, color="w" if preset.startswith("circle") else "0.9")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title, fontsize=8)
    unit = UNITS[name]
    bar = fig.colorbar(mesh, ax=ax, shrink=0.8)
    bar.set_label(f"log10 ({unit})" if name in LOG_SCALE else f"[{unit}]")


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
    return paths
