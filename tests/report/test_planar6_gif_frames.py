"""The planar6 animation holds at most its frames, however long the walk."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

from biped.robots.planar6 import Planar6Params
from biped.robots.planar6.animation import frame_count, save_walk_gif
from biped.robots.planar6.gait import plan_walk, stick_points
from biped.robots.planar6.pattern import Planar6GaitParams

ROBOT = Planar6Params.load()
WALK = plan_walk(ROBOT, Planar6GaitParams.load(steps=2, rate_hz=60.0))


def test_a_long_walk_is_subsampled_to_the_most_frames(tmp_path: Path) -> None:
    n = WALK.joints.t.size
    assert frame_count(n, WALK.joints.dt_s) == -(-n // 3)  # 20 frames/s of a 60 Hz walk
    path = save_walk_gif(WALK, tmp_path / "walk.gif", max_frames=5, dpi=30)
    with Image.open(path) as gif:
        assert gif.n_frames == frame_count(n, WALK.joints.dt_s, max_frames=5) == 5
        assert gif.info["duration"] == 50  # shown at the 20 frames/s pace


def test_stick_points_of_some_samples_are_those_of_the_whole_walk() -> None:
    every = stick_points(ROBOT, WALK)
    some = np.array([0, 7, 8, 50, WALK.joints.t.size - 1])
    for part, rows in (
        (stick_points(ROBOT, WALK, some), some),
        (stick_points(ROBOT, WALK, slice(3, 40)), slice(3, 40)),
    ):
        assert part.keys() == every.keys()
        for name, points in part.items():
            np.testing.assert_allclose(points, every[name][rows], rtol=0, atol=1e-15)
