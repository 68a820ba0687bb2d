"""Animated replay of a simulated run (any :class:`gpm.SimulationResult`): GIF, or MP4 with ffmpeg.

Each frame shows, at one instant of the run, the three chains A_i - B_i - O_i drawn at their
simulated angles (elbows and tips from :func:`gpm.kinematics.elbows` and
:func:`gpm.kinematics.tips`, eq 4), the desired path and the actual path up to that instant, the
tracking error magnified in an inset (a window centred on the desired point, whose half-width is
2.5 times the run's largest error), and the three motor torques as bars.

Timing: frame i shows the recorded sample nearest to t_i = i speed / fps [s], i = 0 .. n - 1,
n = round(duration fps / speed); played at ``fps`` frames per second the replay runs ``speed``
times real time. A GIF stores frame delays in hundredths of a second, so it plays exactly in real
time when 100 / fps is an integer (fps = 10, 20, 25, 50). Frames are rendered one at a time on
matplotlib's Agg canvas and kept as 8-bit palette images (width x height bytes each: about
0.26 MB at the default 640 x 400 pixels) until Pillow writes the GIF; an MP4 is piped to ffmpeg
frame by frame (matplotlib's ``FFMpegWriter``).
"""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Any

import numpy as np

from gpm import DependencyError, InputError, Robot, SimulationResult, Trajectory
from gpm import kinematics as kin
from gpm.validation import instance, positive

ERROR_WINDOW = 2.5
"""Half-width of the error inset, in units of the run's largest tracking error."""


def _matplotlib() -> tuple[Any, Any]:
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ModuleNotFoundError as exc:
        raise DependencyError(
            'the replay needs matplotlib: pip install "gpm[plots]"', package="matplotlib", extra="plots"
        ) from exc
    return Figure, FigureCanvasAgg


class Replay:
    """The figure of a run's replay and its artists; :meth:`draw` sets them to one frame.

    Args:
        result: The run.
        reference: Its desired trajectory (for the desired path and the error inset; None: omitted).
        robot: The mechanism of the run (its geometry draws the chains); default ``gpm.Robot()``.
        speed: Replay speed, a multiple of real time, > 0.
        fps: Frames per second, > 0.
        title: Text above the mechanism.
        size: Figure size [inch]; at 80 dots per inch (default 8 x 5: 640 x 400 pixels).

    Attributes:
        frame_times: t_i (n,) [s] (module docstring).
        samples: The recorded sample shown by each frame (n,).
        chains: The three chains' Line2D (each through A_i, B_i, O_i).
        bars: The three torque bars.
    """

    def __init__(
        self,
        result: SimulationResult,
        reference: Trajectory | None = None,
        robot: Robot | None = None,
        *,
        speed: float = 1.0,
        fps: float = 25.0,
        title: str = "",
        size: tuple[float, float] = (8.0, 5.0),
    ) -> None:
        instance("result", result, SimulationResult)
        self.speed = positive("speed", speed, "x real time")
        self.fps = positive("fps", fps, "frames/s")
        self.result = result
        params = (Robot() if robot is None else robot).params
        t = np.asarray(result.t)
        n = max(1, round(result.duration * self.fps / self.speed))
        self.frame_times = np.arange(n) * (self.speed / self.fps)
        nearest = np.rint(self.frame_times / result.plant.period).astype(int)  # t_k = k period
        self.samples = np.minimum(nearest, len(t) - 1)
        theta = np.asarray(result.theta)
        self._elbows = kin.elbows(params, theta[:, :3])  # (N, 3, 2) [m]
        self._tips = kin.tips(params, theta)
        self._base = np.asarray(params.base)
        self._p = np.asarray(result.p)
        self._pd = None if reference is None else reference.sample(t)[0]
        Figure, Canvas = _matplotlib()
        self.figure = Figure(figsize=size, dpi=80)
        self.canvas = Canvas(self.figure)
        self._build(title, float(result.plant.torque_limit))

    # ------------------------------------------------------------------ layout
    def _build(self, title: str, limit: float) -> None:
        fig = self.figure
        w, h = fig.get_size_inches()
        ax = fig.add_axes((0.07, 0.1, 0.5, 0.82))
        pts = np.concatenate([self._base, self._elbows.reshape(-1, 2), self._tips.reshape(-1, 2)])
        lo, hi = pts.min(axis=0) - 0.03, pts.max(axis=0) + 0.03
        # limits with the axes' own aspect ratio, so that one metre is as long in x as in y
        box = 0.5 * w / (0.82 * h)
        span = max(hi[0] - lo[0], (hi[1] - lo[1]) * box)
        mid = 0.5 * (lo + hi)
        ax.set_xlim(mid[0] - span / 2, mid[0] + span / 2)
        ax.set_ylim(mid[1] - span / box / 2, mid[1] + span / box / 2)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_title(title, fontsize=9)
        ax.grid(alpha=0.3)
        ax.plot(self._base[:, 0], self._base[:, 1], "ks", ms=7)
        if self._pd is not None:
            ax.plot(self._pd[:, 0], self._pd[:, 1], color="0.5", lw=1.0, ls="--", label="desired")
        (self._trace,) = ax.plot([], [], color="tab:red", lw=1.2, label="actual")
        colors = ("tab:blue", "tab:orange", "tab:green")
        self.chains = [ax.plot([], [], "o-", color=c, lw=2.5, ms=4)[0] for c in colors]
        ax.legend(fontsize=8, loc="lower right")
        self._time = ax.text(0.02, 0.97, "", transform=ax.transAxes, va="top", fontsize=9)
        self._inset = None
        if self._pd is not None:
            e = np.hypot(*(self._pd - self._p).T)
            self._window = ERROR_WINDOW * max(float(e.max()), 1e-7)  # [m]
            side = 0.38  # a square of 0.38 of the height
            inset = fig.add_axes((0.805 - 0.5 * side * h / w, 0.53, side * h / w, side))
            inset.plot(self._pd[:, 0], self._pd[:, 1], color="0.5", lw=1.0, ls="--")
            inset.plot(self._p[:, 0], self._p[:, 1], color="tab:red", lw=1.0)
            (self._inset_d,) = inset.plot([], [], "kx", ms=7)
            (self._inset_p,) = inset.plot([], [], "o", color="tab:red", ms=4)
            inset.set_xticks([])
            inset.set_yticks([])
            inset.set_title(
                f"error x{span / (2 * self._window):.0f}: {2e3 * self._window:.3g} mm wide", fontsize=8
            )
            self._inset = inset
        bx = fig.add_axes((0.64, 0.1, 0.33, 0.36))
        peak = float(np.abs(self.result.tau).max())
        top = min(limit, 1.15 * peak) if peak > 0 else 1.0
        bx.set_ylim(-top, top)
        bx.axhline(0.0, color="k", lw=0.8)
        self.bars = list(bx.bar([1, 2, 3], [0.0, 0.0, 0.0], color=colors, width=0.6))
        bx.set_xticks([1, 2, 3], ["motor 1", "motor 2", "motor 3"], fontsize=8)
        bx.set_ylabel("torque [N m]", fontsize=8)
        bx.tick_params(labelsize=8)
        bx.grid(alpha=0.3, axis="y")
        self._animated = [*self.chains, self._trace, self._time, *self.bars]
        for a in self._animated:
            a.set_animated(True)
        if self._inset is not None:
            self._inset.set_animated(True)
        self.canvas.draw()  # the static background, once
        self._background = self.canvas.copy_from_bbox(fig.bbox)

    # ------------------------------------------------------------------ frames
    def __len__(self) -> int:
        return len(self.frame_times)

    def draw(self, i: int) -> None:
        """Set every artist to frame i and render it on the canvas (the static background drawn
        once, then only what moves: blitting)."""
        k = int(self.samples[i])
        for c, line in enumerate(self.chains):
            pts = np.array([self._base[c], self._elbows[k, c], self._tips[k, c]])
            line.set_data(pts[:, 0], pts[:, 1])
        self._trace.set_data(self._p[: k + 1, 0], self._p[: k + 1, 1])
        for bar, tau in zip(self.bars, np.asarray(self.result.tau)[k], strict=True):
            bar.set_height(float(tau))
        self._time.set_text(f"t = {self.result.t[k]:.3f} s   (x{self.speed:g} speed)")
        if self._inset is not None:
            c, w = self._pd[k], self._window
            self._inset.set_xlim(c[0] - w, c[0] + w)
            self._inset.set_ylim(c[1] - w, c[1] + w)
            self._inset_d.set_data([c[0]], [c[1]])
            self._inset_p.set_data([self._p[k, 0]], [self._p[k, 1]])
        # blitting: the static background, then the artists that move (the inset whole)
        self.canvas.restore_region(self._background)
        for a in self._animated:
            a.axes.draw_artist(a)
        if self._inset is not None:
            self.figure.draw_artist(self._inset)

    def image(self) -> np.ndarray:
        """The rendered canvas (height, width, 4) RGBA bytes (a copy)."""
        return np.asarray(self.canvas.buffer_rgba()).copy()

    def save(self, path: str | Path) -> Path:
        """Write the replay: ``.mp4`` through ffmpeg when it is on the PATH, else a GIF beside it
        (same name, ``.gif``); ``.gif`` through Pillow. Returns the path written.

        Raises:
            InputError: another suffix.
            DependencyError: Pillow missing for a GIF.
        """
        out = Path(path)
        suffix = out.suffix.lower()
        if suffix not in (".gif", ".mp4"):
            raise InputError(
                f"replay file {str(out)!r} must end in .gif or .mp4", name="path", value=str(path)
            )
        if suffix == ".mp4" and shutil.which("ffmpeg"):
            return self._save_mp4(out)
        return self._save_gif(out.with_suffix(".gif"))

    def _save_gif(self, out: Path) -> Path:
        try:
            from PIL import Image
        except ModuleNotFoundError as exc:
            raise DependencyError("a GIF replay needs Pillow: pip install pillow", package="pillow") from exc
        frames = []
        for i in range(len(self)):
            self.draw(i)
            rgb = Image.fromarray(np.asarray(self.canvas.buffer_rgba())[..., :3])
            frames.append(rgb.quantize(colors=64, method=Image.Quantize.FASTOCTREE))
        duration = 1000.0 / self.fps  # [ms]
        frames[0].save(out, save_all=True, append_images=frames[1:], duration=duration, loop=0)
        return out

    def _save_mp4(self, out: Path) -> Path:
        from matplotlib.animation import FFMpegWriter

        writer = FFMpegWriter(fps=self.fps)
        with writer.saving(self.figure, str(out), dpi=self.figure.dpi):
            for i in range(len(self)):
                self.draw(i)
                writer.grab_frame()
        return out


def animate(
    result: SimulationResult,
    path: str | Path,
    reference: Trajectory | None = None,
    robot: Robot | None = None,
    *,
    speed: float = 1.0,
    fps: float = 25.0,
    title: str = "",
) -> Path:
    """Write the replay of ``result`` to ``path`` (:class:`Replay`, :meth:`Replay.save`); returns
    the path written (a ``.gif`` in place of an ``.mp4`` when ffmpeg is missing)."""
    return Replay(result, reference, robot, speed=speed, fps=fps, title=title).save(path)
