"""The animated replay (gpm.app.animation, ``gpm animate``) against independent truth: the frame count
of its timing rule, the chains' end points from the closed form of tests/closed_form.py (eq 4) at
the recorded angles, and Pillow reading the file back.

Scales: the chains' points are plotted as given (float64 through matplotlib's Line2D), so they
agree with the closed form to round-off (1e-12 m); the chain tips meet at the simulated
end-effector to the closure drift of the plant (below 1e-6 m).
"""

from __future__ import annotations

import json
import shutil

import closed_form as cf
import numpy as np
import pytest
from PIL import Image

import gpm
from gpm import InputError
from gpm.app.animation import Replay, animate
from gpm.app.cli import main
from gpm.app.experiments import track

SHORT = "line:0.2,0.25,0.23,0.25,0.3,6"  # 0.15 s


@pytest.fixture(scope="module")
def run():
    ref = gpm.parse_trajectory(SHORT)
    res = track(ref, "ctc").result
    return res, ref


@pytest.mark.parametrize(("fps", "speed"), [(20.0, 1.0), (40.0, 0.5), (100.0, 2.0), (25.0, 1.0)])
def test_frame_count_is_duration_times_fps_over_speed(run, fps, speed):
    res, ref = run
    replay = Replay(res, ref, fps=fps, speed=speed)
    assert len(replay) == round(res.duration * fps / speed)
    np.testing.assert_allclose(np.diff(replay.frame_times), speed / fps, rtol=1e-12)
    np.testing.assert_allclose(res.t[replay.samples], replay.frame_times, rtol=0, atol=0.5 * 0.002 + 1e-12)


def test_drawn_links_end_where_the_closed_form_puts_the_recorded_angles(run):
    res, ref = run
    replay = Replay(res, ref, fps=40.0)
    P = gpm.GPM2002
    for i in (0, len(replay) // 2, len(replay) - 1):
        replay.draw(i)
        k = int(replay.samples[i])
        th = res.theta[k]
        tips = cf.tips(P, th)
        for c, line in enumerate(replay.chains):
            base = np.asarray(P.base[c])
            elbow = base + P.length * np.array([np.cos(th[c]), np.sin(th[c])])
            np.testing.assert_allclose(line.get_xydata(), [base, elbow, tips[c]], rtol=0, atol=1e-12)
            np.testing.assert_allclose(tips[c], res.p[k], rtol=0, atol=1e-6)
        heights = [bar.get_height() for bar in replay.bars]
        np.testing.assert_allclose(heights, res.tau[k], rtol=0, atol=1e-12)
    img = replay.image()
    assert img.shape == (400, 640, 4) and img.dtype == np.uint8


def test_the_gif_is_readable_with_one_image_per_frame(run, tmp_path):
    res, ref = run
    path = animate(res, tmp_path / "run.gif", ref, fps=20.0)
    with Image.open(path) as im:
        assert im.format == "GIF" and im.size == (640, 400)
        assert im.n_frames == round(res.duration * 20.0)
        assert im.info["duration"] == 50  # [ms] 1 / 20 fps: real time


def test_mp4_without_ffmpeg_falls_back_to_a_gif(run, tmp_path, monkeypatch):
    res, ref = run
    monkeypatch.setattr(shutil, "which", lambda name: None)  # no ffmpeg on the PATH
    path = animate(res, tmp_path / "run.mp4", ref, fps=20.0)
    assert path == tmp_path / "run.gif" and path.exists()
    with pytest.raises(InputError, match=r"\.gif or \.mp4"):
        animate(res, tmp_path / "run.avi", ref)
    with pytest.raises(InputError, match="fps"):
        Replay(res, ref, fps=0.0)
    with pytest.raises(InputError, match="result"):
        Replay(ref)


def test_animate_cli(capsys, tmp_path):
    out = tmp_path / "replay.gif"
    argv = ["animate", SHORT, "--controller", "ctc-task", "--out", str(out), "--fps", "20", "--speed", "0.5"]
    assert main([*argv, "--json"]) == 0
    obj = json.loads(capsys.readouterr().out)
    assert obj["path"] == str(out) and obj["format"] == "gif"
    assert obj["frames"] == round(0.15 * 20 / 0.5)
    with Image.open(out) as im:
        assert im.n_frames == obj["frames"]
