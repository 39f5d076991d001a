"""The walk's video: frame choice, the MP4 as PyAV reads it back, overlay and markers, the
GIF and the drawing without OpenGL."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("av")
pytest.importorskip("mujoco")

import av
import mujoco

from biped.errors import ValidationError
from biped.report.video import (
    SIZES,
    Footage,
    VideoInfo,
    frame_samples,
    video_format,
    write_walk_video,
)
from biped.report.video_encode import write_mp4
from biped.report.video_mujoco import FixedOrTracking, MujocoFrames
from biped.robots.spatial10.model import spatial10_mjcf

LOG_S = 0.01
SPAN_S = 0.2
"""A short log: 0.2 s at 1x is 7 frames at 30 fps (frames at 0, 1/30, ..., 6/30 s)."""


def _decoded(path: Path) -> tuple[list[np.ndarray], object]:
    with av.open(str(path)) as container:
        stream = container.streams.video[0]
        frames = [f.to_ndarray(format="rgb24") for f in container.decode(stream)]
        info = (stream.codec_context.name, stream.width, stream.height, stream.average_rate)
    return frames, info


@pytest.fixture(scope="module")
def footage() -> Footage:
    """spatial10 standing still, a COP in front of it and a planned ZMP behind it."""
    xml = spatial10_mjcf()
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    t = np.arange(0.0, SPAN_S + 1e-9, LOG_S)
    qpos = np.tile(model.qpos0, (t.shape[0], 1))
    mujoco.mj_kinematics(model, data)
    bodies = np.tile(data.xpos, (t.shape[0], 1, 1))
    cop = np.tile([0.3, -0.15], (t.shape[0], 1))
    zmp = np.tile([-0.3, -0.15], (t.shape[0], 1))
    chains = ((1, 2, 3, 4), (1, 5, 6, 7))
    return Footage(t, bodies, chains, xml, qpos, zmp, cop, (0.05, 0.15), "test robot")


@pytest.fixture(scope="module")
def rendered(footage: Footage, tmp_path_factory: pytest.TempPathFactory) -> VideoInfo:
    if os.environ.get("BIPED_NO_GL") == "1":
        pytest.skip("BIPED_NO_GL=1: no MuJoCo rendering asked")
    info = write_walk_video(tmp_path_factory.mktemp("mp4"), footage, "mp4")
    assert info is not None
    if info.renderer != "mujoco":
        pytest.skip("no OpenGL context opens here (MUJOCO_GL=egl needs EGL)")
    return info


def test_frames_show_the_walk_sped_up_by_the_smallest_power_of_two_that_fits() -> None:
    t = np.arange(0.0, 109.0 + 1e-9, 0.01)
    samples, speedup = frame_samples(t, 30, max_video_s=12.0)
    assert speedup == 16.0  # 109 s / 8 = 13.6 s > 12 s; / 16 = 6.8 s
    assert samples.shape == (205,)  # floor(109 / 16 * 30) + 1
    np.testing.assert_allclose(t[samples], np.arange(205) * 16.0 / 30.0, atol=0.005 + 1e-12)
    short, one = frame_samples(t[:101], 30, max_video_s=12.0)
    assert one == 1.0 and short.shape == (31,)


def test_the_video_format_is_checked() -> None:
    assert video_format("MP4") == "mp4"
    assert video_format(True) == "mp4" and video_format(False) == "none"
    with pytest.raises(ValidationError) as error:
        video_format("avi")
    assert error.value.field == "--video"
    assert "mp4, gif, none" in str(error.value)


def test_the_mp4_has_its_stated_frames_rate_size_and_codec(
    rendered: VideoInfo, tmp_path_factory: pytest.TempPathFactory
) -> None:
    assert (rendered.frames, rendered.fps, rendered.speedup) == (7, 30, 1.0)
    assert rendered.codec == "libx264"
    path = next(Path(p) for p in _mp4s(tmp_path_factory))
    frames, (codec, width, height, rate) = _decoded(path)
    assert len(frames) == 7
    assert (codec, width, height, rate) == ("h264", 960, 540, 30)
    summary = rendered.summary()
    assert summary["file"] == "walk.mp4" and summary["frames"] == 7
    assert rendered.row()[1].startswith("walk.mp4, 7 frames at 30 fps, 1x real time, rendered in")


def _mp4s(factory: pytest.TempPathFactory) -> list[Path]:
    return sorted(factory.getbasetemp().glob("mp4*/walk.mp4"))


def test_a_frame_carries_the_overlay_and_the_cop_marker_where_it_projects(
    footage: Footage, rendered: VideoInfo, tmp_path_factory: pytest.TempPathFactory
) -> None:
    frames, _ = _decoded(_mp4s(tmp_path_factory)[0])
    last = frames[-1].astype(float)
    size = SIZES["mp4"]
    samples, _ = frame_samples(footage.t, size.fps)
    assert footage.qpos is not None
    drawn = MujocoFrames(footage.mjcf, size.width, size.height, footage.qpos[samples])
    trunk, height_m = drawn.trunk_and_height()
    camera = FixedOrTracking.framing(
        trunk, height_m, drawn.floor_z_m, size.width / size.height, 45.0
    )
    bare = list(drawn.frames(camera, None, None, [np.array([s]) for s in samples]))[-1]
    difference = np.abs(last - bare.astype(float)).mean(axis=2)
    # The overlay box (top left) darkens the frame; away from it and the markers, the
    # decoded frame is the bare one but for the encoder's loss.
    assert difference[20:120, 20:200].mean() > 40.0
    assert difference[300:, 700:].mean() < 4.0
    for point, channel in ((footage.cop_m, 0), (footage.zmp_plan_m, 1)):
        assert point is not None
        u, v = _pixel(camera, -1, np.array([*point[-1], drawn.floor_z_m]), size.width, size.height)
        patch = last[v - 2 : v + 3, u - 2 : u + 3].reshape(-1, 3).mean(axis=0)
        assert patch[channel] > 120.0  # red for the COP, green for the planned ZMP
        others = [c for c in range(3) if c != channel]
        assert patch[channel] > patch[others].max() + 50.0


def _pixel(
    camera: FixedOrTracking, frame: int, point: np.ndarray, width: int, height: int
) -> tuple[int, int]:
    """Where MuJoCo's free camera draws ``point`` (its look-at, distance, azimuth, elevation
    and a 45 deg field of view)."""
    az, el = np.radians(camera.azimuth_deg), np.radians(camera.elevation_deg)
    forward = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
    up = np.array([-np.sin(el) * np.cos(az), -np.sin(el) * np.sin(az), np.cos(el)])
    right = np.cross(forward, up)
    eye = camera.lookat_m[frame] - camera.distance_m * forward
    d = point - eye
    scale = np.tan(np.radians(22.5))
    x = (d @ right) / (d @ forward) / (scale * width / height)
    y = (d @ up) / (d @ forward) / scale
    return round((1 + x) / 2 * width), round((1 - y) / 2 * height)


def test_the_gif_is_the_smaller_choice(footage: Footage, tmp_path: Path) -> None:
    from PIL import Image

    info = write_walk_video(tmp_path, footage, "gif")
    assert info is not None and info.file == "walk.gif" and info.codec == "gif"
    assert info.frames == 3  # 0.2 s at 10 fps: frames at 0, 0.1 and 0.2 s
    with Image.open(tmp_path / "walk.gif") as gif:
        assert gif.n_frames == 3 and gif.size == (480, 270)
        assert gif.info["duration"] == 100
    assert write_walk_video(tmp_path / "none", footage, "none") is None
    assert not (tmp_path / "none").exists()


def test_without_opengl_the_stick_figure_is_written_as_mp4(
    footage: Footage, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("BIPED_NO_GL", "1")
    info = write_walk_video(tmp_path, footage, "mp4")
    assert info is not None and info.renderer == "matplotlib"
    frames, (codec, width, height, _) = _decoded(tmp_path / "walk.mp4")
    assert len(frames) == info.frames == 7
    assert (codec, width, height) == ("h264", 960, 540)
    # The COP's red dot is drawn on the ground line of the side view (below the overlay,
    # whose legend has a red dot too).
    low = frames[0][250:]
    red = (low[..., 0] > 180) & (low[..., 1] < 80) & (low[..., 2] < 80)
    assert red.sum() > 20


def test_an_odd_frame_size_is_refused_and_nothing_is_left(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="even"):
        write_mp4(tmp_path / "odd.mp4", iter([np.zeros((31, 32, 3), np.uint8)]), 30)
    assert list(tmp_path.iterdir()) == []


def test_the_frame_count_is_known_before_the_walk() -> None:
    from biped.report.video import frame_count

    assert frame_count("none", 109.0) == 0
    assert frame_count("mp4", 109.0) == 205  # 16x: floor(109 / 16 * 30) + 1
    assert frame_count("gif", 4.0) == 41  # 1x at 10 fps
    with pytest.raises(ValidationError):
        frame_count("webm", 4.0)


def test_the_walk_estimate_adds_the_renderer_but_no_memory_per_frame() -> None:
    from biped.jobs.budget import walk_video_estimate
    from biped.jobs.walk import WalkOptions, check_walk_resources

    options = WalkOptions(robot="planar6", steps=3)
    none = check_walk_resources(options, "none")
    mp4 = check_walk_resources(options, "mp4")
    one, many = walk_video_estimate(1), walk_video_estimate(300)
    assert walk_video_estimate(0).memory_bytes == 0.0
    assert one.memory_bytes == many.memory_bytes > 0.0  # frames are streamed
    assert mp4.memory_bytes - none.memory_bytes == pytest.approx(one.memory_bytes, rel=1e-12)
    assert mp4.time_s > none.time_s + one.time_s
