"""`dynlab record`: lecture clips drawn by MuJoCo's renderer offscreen (EGL), decoded back.

Each clip is decoded by an independent reader (ffmpeg through imageio-ffmpeg for MP4, Pillow
for GIF) and checked for the frame count the settings imply, the size asked for, and motion:
consecutive frames differ below the caption (the caption's clock alone would differ too).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg")


@pytest.fixture
def egl(monkeypatch):
    """MuJoCo's EGL context for the tool's subprocess (the suite runs with rendering off)."""
    monkeypatch.setenv("MUJOCO_GL", "egl")


def _expected_frames(simulated: float, fps: float, speed: float) -> int:
    # frame k shows simulated time k speed / fps, from the first sample to the last
    return math.floor(simulated * fps / speed + 1e-9) + 1


def _mp4_frames(path, width, height):
    reader = imageio_ffmpeg.read_frames(str(path))
    meta = next(reader)
    frames = [np.frombuffer(f, np.uint8).reshape(height, width, 3) for f in reader]
    return meta, frames


def _moves(frames, caption_rows):
    """Each frame differs from the next below the caption band."""
    below = [f[caption_rows:].astype(int) for f in frames]
    return [float(np.abs(a - b).mean()) for a, b in zip(below[:-1], below[1:], strict=True)]


def test_mp4_has_the_frames_and_size_asked_for_and_moves(dynlab, tmp_path, egl):
    out = tmp_path / "pendulum.mp4"
    result = dynlab(
        "record", "simple_pendulum", "--set", "amplitude=2.5", "--set", "periods=1",
        "--out", str(out), "--width", "320", "--height", "240", "--fps", "12", "--json",
    )  # fmt: skip
    assert result.code == 0, result.stderr
    document = result.json()
    run = dynlab(
        "run", "simple_pendulum", "--set", "amplitude=2.5", "--set", "periods=1", "--json"
    ).json()
    assert document["simulated_seconds"] == pytest.approx(run["duration"], abs=run["timestep"])
    expected = _expected_frames(document["simulated_seconds"], 12, 1)
    assert document["frames"] == expected
    meta, frames = _mp4_frames(out, 320, 240)
    assert meta["size"] == (320, 240) and meta["fps"] == 12
    assert len(frames) == expected
    moves = _moves(frames, caption_rows=60)
    assert min(moves) > 0.05, moves  # the bob moves in every frame
    assert list(tmp_path.iterdir()) == [out]  # no temporary file left beside it


def test_gif_slow_motion_doubles_the_frames(dynlab, tmp_path, egl):
    from PIL import Image

    out = tmp_path / "top.gif"
    result = dynlab(
        "record", "simple_pendulum", "--set", "periods=1", "--out", str(out),
        "--width", "200", "--height", "150", "--fps", "10", "--speed", "0.5", "--json",
    )  # fmt: skip
    assert result.code == 0, result.stderr
    document = result.json()
    expected = _expected_frames(document["simulated_seconds"], 10, 0.5)
    assert document["frames"] == expected
    assert document["seconds"] == pytest.approx(2 * document["simulated_seconds"], abs=0.1)
    with Image.open(out) as image:
        assert image.size == (200, 150) and image.n_frames == expected
        frames = []
        for k in range(image.n_frames):
            image.seek(k)
            frames.append(np.asarray(image.convert("RGB")))
    # interpolated between samples, so slow motion still moves in every frame
    assert min(_moves(frames, caption_rows=40)) > 0.01


@pytest.mark.parametrize(
    "out,extra,needle",
    [
        ("clip.avi", [], ".mp4 or .gif"),
        ("no/such/folder/clip.mp4", [], "no such folder"),
        ("a_file.txt/clip.mp4", [], "no such folder"),
        (".", [], ".mp4 or .gif"),
        ("clip.mp4", ["--width", "321"], "even"),
        ("clip.gif", ["--fps", "0"], "--fps"),
        ("clip.gif", ["--speed", "-1"], "--speed"),
        ("clip.gif", ["--set", "amplitude=9"], "out of range"),
    ],
)
def test_bad_output_or_settings_exit_2_and_write_nothing(dynlab, tmp_path, egl, out, extra, needle):
    (tmp_path / "a_file.txt").write_text("not a folder")
    before = sorted(p.name for p in tmp_path.iterdir())
    result = dynlab("record", "simple_pendulum", "--out", str(tmp_path / out), *extra)
    assert result.code == 2, result.stderr
    assert needle in result.stderr and result.stderr.count("\n") == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == before


def test_rendering_turned_off_is_refused_with_the_choices(dynlab, tmp_path, monkeypatch):
    monkeypatch.setenv("MUJOCO_GL", "disable")
    result = dynlab("record", "simple_pendulum", "--out", str(tmp_path / "clip.mp4"))
    assert result.code == 2
    assert "MUJOCO_GL=egl or osmesa" in result.stderr
    assert not (tmp_path / "clip.mp4").exists()


def test_frame_times_and_interpolation():
    from labs.view.clip import ClipSettings, frame_times, interpolated_qpos

    times = frame_times(0.5, 2.0, ClipSettings(fps=30, speed=0.25))
    assert len(times) == 241 and times[0] == 0.5 and times[-1] == pytest.approx(2.5)
    t = np.array([0.0, 0.1, 0.2])
    q = np.array([[0.0, 1.0], [1.0, 3.0], [3.0, 7.0]])
    np.testing.assert_allclose(
        interpolated_qpos(t, q, np.array([0.0, 0.05, 0.15, 0.2])),
        [[0.0, 1.0], [0.5, 2.0], [2.0, 5.0], [3.0, 7.0]],
    )
