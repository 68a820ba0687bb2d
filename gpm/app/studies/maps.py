"""Workspace maps: where the three motors share the load well, and what a failed motor leaves.

On a grid over the regular workspace (every chain within reach and |sin(tb_i - ta_i)| at least a
margin, :func:`gpm.check_workspace`'s rule), each map is a closed form of the active rows g_i of
the velocity map (G_a, :func:`gpm.kinematics.jacobian_rows`) and of the internal-force direction n
(:func:`gpm.kinematics.null_direction`). A static end-effector force F [N] is produced by the motor
torques tau [N m] with G_a^T tau = F (the statics of dtheta_a = G_a dp by virtual work), whose
solutions are the line tau_p(F) + s n:

- ``cond_active``: the condition number of G_a (3x2), the three-motor mechanism's isotropy;
- ``cond_pair[j]``: the condition number of the 2x2 rows of the two chains other than j, what a
  failure of motor j leaves (inf at their direct singularity, distal links parallel); and
  ``null_share[j]`` = |n_j|, the distribution's measure of the same (|n_j| < 1e-2 is reported
  "singular"; the two-motor torque is up to sqrt(1 + 1/n_j^2) times the three motors');
- ``minnorm_peak``: the largest |tau_p(F)| over unit forces in every direction [N m/N], the
  minimum-norm torque's worst direction: 1 / sigma_min(G_a);
- ``failed_peak[j]``: the same with motor j failed, where the two remaining motors have the unique
  torque (G_r^T)^-1 F of their 2x2 rows G_r: 1 / sigma_min(G_r) [N m/N] (inf at their singularity);
  over ``minnorm_peak`` it is what the failure costs in torque there;
- ``minmax_peak``: the smallest achievable peak torque max_i |tau_i| for a unit force, in its
  worst direction [N m/N]. The forces that torques |tau_i| <= 1 produce form the zonotope
  Z = {sum_i t_i g_i : |t_i| <= 1}; the least peak for F is Z's gauge of F, so the worst direction
  gives 1 / (inradius of Z), and the inradius is the least support sum_i |u_j . g_i| over the
  facet normals u_j (unit, orthogonal to g_j): exact, no search;
- ``preload``: the largest antagonistic preload that fits the torque limit L at rest (F = 0):
  tau = s n with every sign(n_i) tau_i >= m and |tau_i| <= L, so m = L min_i |n_i| / max_i |n_i|
  [N m] (:mod:`controllers.preload`'s margin).

Points outside the regular workspace are NaN. The figures are :mod:`gpm.app.studies.map_figures`'.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

import gpm
from controllers import SINGULAR_TOL
from gpm import kinematics as kin
from gpm.json_values import jsonable
from gpm.validation import positive

MAPS = ("cond_active", "cond_pair", "null_share", "minnorm_peak", "failed_peak", "minmax_peak", "preload")
"""The names of the maps (``cond_pair``, ``null_share`` and ``failed_peak`` have one layer per failed
motor)."""

UNITS = {
    "cond_active": "-",
    "cond_pair": "-",
    "null_share": "-",
    "minnorm_peak": "N m/N",
    "failed_peak": "N m/N",
    "minmax_peak": "N m/N",
    "preload": "N m",
}


@dataclass(frozen=True, eq=False)
class WorkspaceMaps:
    """The maps on a grid (module docstring).

    Attributes:
        x: Grid abscissae (nx,) [m].
        y: Grid ordinates (ny,) [m].
        valid: (ny, nx) True inside the regular workspace.
        cond_active, minnorm_peak, minmax_peak, preload: (ny, nx) maps (NaN outside).
        cond_pair, null_share, failed_peak: (3, ny, nx), layer j for a failure of motor j (0-based).
        limit: Torque limit of the preload map [N m].
        min_sine: Margin |sin(tb_i - ta_i)| of the regular workspace.
    """

    x: np.ndarray
    y: np.ndarray
    valid: np.ndarray
    cond_active: np.ndarray
    cond_pair: np.ndarray
    null_share: np.ndarray
    minnorm_peak: np.ndarray
    failed_peak: np.ndarray
    minmax_peak: np.ndarray
    preload: np.ndarray
    limit: float
    min_sine: float

    def summary(self) -> dict[str, Any]:
        """Per map its range over the workspace (min, median, max; per layer for failures)."""

        def stats(a: np.ndarray) -> dict[str, float]:
            v = a[np.isfinite(a)]
            return {"min": float(v.min()), "median": float(np.median(v)), "max": float(v.max())}

        out: dict[str, Any] = {}
        for name in MAPS:
            a = getattr(self, name)
            out[name] = [stats(layer) for layer in a] if a.ndim == 3 else stats(a)
        return out

    def failure_summary(self) -> list[dict[str, float]]:
        """What a failed motor costs over the workspace, per motor j (1-based ``motor``): the
        fraction of the workspace where the strategies report its two remaining chains singular
        (|n_j| < :data:`controllers.SINGULAR_TOL`, ``singular_fraction``), and the ratio
        ``failed_peak / minnorm_peak`` (worst-direction torque per unit force with two motors over
        three): its median, 95th percentile, and the fraction where it exceeds 2
        (``over_2_fraction``)."""
        inside = self.valid
        out = []
        for j in range(3):
            ratio = self.failed_peak[j][inside] / self.minnorm_peak[inside]
            out.append(
                {
                    "motor": j + 1,
                    "singular_fraction": float(np.mean(self.null_share[j][inside] < SINGULAR_TOL)),
                    "ratio_median": float(np.median(ratio)),
                    "ratio_p95": float(np.percentile(ratio, 95)),
                    "over_2_fraction": float(np.mean(ratio > 2.0)),
                }
            )
        return out

    def table(self) -> str:
        """For humans: each map's range over the workspace, and :meth:`failure_summary`."""
        summary = self.summary()
        lines = [
            f"workspace maps: {int(self.valid.sum())} grid points in the regular workspace "
            f"(|sin(tb_i - ta_i)| >= {self.min_sine:g}), torque limit {self.limit:.4g} N m",
            f"{'map':<30}{'unit':>7}{'min':>11}{'median':>11}{'max':>11}",
        ]
        for name in MAPS:
            layers = summary[name] if isinstance(summary[name], list) else [summary[name]]
            for j, s in enumerate(layers):
                label = name if len(layers) == 1 else f"{name} (motor {j + 1} failed)"
                lines.append(
                    f"{label:<30}{UNITS[name]:>7}{s['min']:>11.4g}{s['median']:>11.4g}{s['max']:>11.4g}"
                )
        lines.append("a failed motor: two-motor over three-motor worst-direction torque per unit force")
        lines.append(f"{'motor':<8}{'singular':>10}{'median':>9}{'p95':>9}{'> 2x':>8}")
        for f in self.failure_summary():
            lines.append(
                f"{f['motor']:<8}{f['singular_fraction']:>10.1%}{f['ratio_median']:>9.3f}"
                f"{f['ratio_p95']:>9.3f}{f['over_2_fraction']:>8.1%}"
            )
        return "\n".join(lines)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: the grid, the maps (nested lists, null outside), units, summary."""
        return {
            "x_m": self.x,
            "y_m": self.y,
            "limit_nm": self.limit,
            "min_sine": self.min_sine,
            "units": UNITS,
            "summary": self.summary(),
            "maps": {name: getattr(self, name) for name in MAPS},
        }

    def save(self, directory: str | Path) -> list[Path]:
        """``maps.npz`` (every array) and ``maps.json`` (:meth:`as_dict`) into ``directory``."""
        out = Path(directory)
        out.mkdir(parents=True, exist_ok=True)
        arrays = {name: getattr(self, name) for name in ("x", "y", "valid", *MAPS)}
        np.savez(out / "maps.npz", limit=self.limit, min_sine=self.min_sine, **arrays)
        (out / "maps.json").write_text(json.dumps(jsonable(self.as_dict()), allow_nan=False))
        return [out / "maps.npz", out / "maps.json"]


def grid(robot: gpm.Robot, step: float) -> tuple[np.ndarray, np.ndarray]:
    """x, y [m] every ``step`` over the bounding box of the three reach disks' intersection."""
    base = np.asarray(robot.params.base)
    r = robot.params.reach
    lo = np.max(base - r, axis=0)
    hi = np.min(base + r, axis=0)
    return np.arange(lo[0], hi[0] + 0.5 * step, step), np.arange(lo[1], hi[1] + 0.5 * step, step)


def workspace_maps(
    robot: gpm.Robot | None = None,
    *,
    step: float = 0.005,
    limit: float | None = None,
    min_sine: float = gpm.workspace.MIN_SINE,
) -> WorkspaceMaps:
    """The maps of the module docstring on a grid of ``step`` [m].

    Args:
        robot: The mechanism (default the GPM2002).
        step: Grid resolution [m] (5 mm: about 80 x 100 points).
        limit: Torque limit of the preload map [N m] (default the DAC's, 22.1 N m).
        min_sine: Margin of the regular workspace (default 0.1, as :func:`gpm.check_workspace`).
    """
    robot = gpm.Robot() if robot is None else robot
    step = positive("step", step, "m")
    limit = gpm.Board().torque_limit(gpm.DAC_LIMIT) if limit is None else positive("limit", limit, "N m")
    min_sine = positive("min_sine", min_sine, "")
    xs, ys = grid(robot, step)
    X, Y = np.meshgrid(xs, ys)
    p = np.column_stack([X.ravel(), Y.ravel()])
    inside = kin.reachable(robot.params, p)
    inside &= np.all(kin.base_distances(robot.params, p) > 1e-9 * robot.params.length, axis=1)
    theta = np.full((p.shape[0], 6), np.nan)
    if np.any(inside):
        theta[inside] = robot.inverse_kinematics(p[inside])
    with np.errstate(invalid="ignore"):
        valid = inside & np.all(np.abs(kin.chain_sines(theta)) >= min_sine, axis=1)
    fields = _closed_forms(robot, theta[valid], limit)
    shape = X.shape

    def unpack(values: np.ndarray) -> np.ndarray:
        layers = values.shape[1:] if values.ndim > 1 else ()
        full = np.full((p.shape[0], *layers), np.nan)
        full[valid] = values
        if layers:
            return np.moveaxis(full, 1, 0).reshape(layers[0], *shape)
        return full.reshape(shape)

    return WorkspaceMaps(
        x=xs,
        y=ys,
        valid=valid.reshape(shape),
        **{name: unpack(v) for name, v in fields.items()},
        limit=limit,
        min_sine=min_sine,
    )


def _closed_forms(robot: gpm.Robot, theta: np.ndarray, limit: float) -> dict[str, np.ndarray]:
    """Every map at the poses theta (N, 6) (module docstring)."""
    Ga = kin.jacobian_rows(robot.params, theta)[:, :3]  # (N, 3, 2)
    n = kin.null_direction(theta)  # (N, 3)
    sv = np.linalg.svd(Ga, compute_uv=False)  # (N, 2)
    rests = ((1, 2), (0, 2), (0, 1))
    pair = np.stack([np.linalg.cond(Ga[:, [i, k]]) for i, k in rests], axis=1)
    with np.errstate(divide="ignore"):
        failed = np.stack(
            [1.0 / np.linalg.svd(Ga[:, [i, k]], compute_uv=False)[:, 1] for i, k in rests], axis=1
        )
    # facet normals of the zonotope sum t_i g_i: u_j orthogonal to g_j; support sum_i |u_j . g_i|
    u = np.stack([-Ga[..., 1], Ga[..., 0]], axis=-1)
    u /= np.linalg.norm(u, axis=-1, keepdims=True)
    support = np.abs(np.einsum("njc,nic->nji", u, Ga)).sum(axis=2)  # (N, 3): per facet j
    a = np.abs(n)
    return {
        "cond_active": sv[:, 0] / sv[:, 1],
        "cond_pair": pair,
        "null_share": a,
        "minnorm_peak": 1.0 / sv[:, 1],
        "failed_peak": failed,
        "minmax_peak": 1.0 / support.min(axis=1),
        "preload": limit * a.min(axis=1) / a.max(axis=1),
    }
