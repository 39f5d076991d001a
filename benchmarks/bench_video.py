"""What the walk report's video costs against the walk it shows, measured in one run.

A spatial10 brisk walk (8 steps) is simulated once; its video is then drawn from the log,
as the report does (:func:`biped.report.video.write_walk_video`), MuJoCo-rendered where an
OpenGL context opens (``MUJOCO_GL=egl``), else by the matplotlib fallback, and once more
with the fallback for comparison. Printed: the closed loop's wall-clock time per logged
sample (the baseline, measured in this run), the drawing and encoding time per frame (wall
clock, and CPU: what an otherwise idle machine takes), their ratio, the video's share of
walk plus video, and the peak memory the video pass added (it streams frames to the
encoder, so this does not grow with the walk).
"""

from __future__ import annotations

import json
import os
import resource
import tempfile
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

from biped.report.free_walk_report import walk_footage
from biped.report.video import write_walk_video
from biped.robots.spatial10.free_walk import brisk_gait, run_free_walk


def _peak_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _cpu_s() -> float:
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def main() -> dict[str, float | str]:
    """Simulate, draw the video both ways, print and return the figures."""
    result = run_free_walk(brisk_gait(8), zmp_passes=1)
    footage = walk_footage(result)
    per_sample_s = result.wall_s / result.t.shape[0]
    figures: dict[str, float | str] = {
        "walk_sim_s": result.sim_time_s,
        "walk_wall_s": result.wall_s,
        "walk_logged_samples": float(result.t.shape[0]),
        "walk_s_per_logged_sample": per_sample_s,
    }
    with tempfile.TemporaryDirectory() as folder:
        for label, no_gl in (("video", os.environ.get("BIPED_NO_GL", "")), ("fallback", "1")):
            os.environ["BIPED_NO_GL"] = no_gl
            before, cpu = _peak_mib(), _cpu_s()
            info = write_walk_video(Path(folder) / label, footage, "mp4")
            cpu = _cpu_s() - cpu
            if info is None:  # pragma: no cover - mp4 is always written
                continue
            per_frame = info.render_s / info.frames
            figures |= {
                f"{label}_renderer": info.renderer,
                f"{label}_frames": float(info.frames),
                f"{label}_speedup": info.speedup,
                f"{label}_render_s": info.render_s,
                f"{label}_s_per_frame": per_frame,
                f"{label}_cpu_s_per_frame": cpu / info.frames,
                f"{label}_frame_over_logged_sample": per_frame / per_sample_s,
                f"{label}_share_of_walk_and_video": info.render_s / (info.render_s + result.wall_s),
                f"{label}_peak_rss_added_mib": _peak_mib() - before,
            }
    print(json.dumps(figures, indent=2))
    return figures


if __name__ == "__main__":
    main()
