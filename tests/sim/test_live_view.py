"""The live viewer: its pacing arithmetic (on a fake clock), its window (a fake one), the
refusal where there is no display."""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from typing import Any

import mujoco
import numpy as np
import pytest

from biped.errors import ValidationError
from biped.sim.live_view import (
    FRAME_RATE_HZ,
    MAX_LAG_S,
    LiveViewer,
    NoDisplayError,
    Pacer,
    ViewerClosed,
    check_display,
)


class _Clock:
    """A wall clock that moves only when slept on or told to (``work``)."""

    def __init__(self) -> None:
        self.now_s = 100.0
        self.sleeps: list[float] = []

    def __call__(self) -> float:
        return self.now_s

    def sleep(self, seconds: float) -> None:
        self.sleeps.append(seconds)
        self.now_s += seconds

    def work(self, seconds: float) -> None:
        self.now_s += seconds


def test_the_pacer_keeps_simulated_over_wall_time_at_the_speed() -> None:
    for speed in (1.0, 0.25, 4.0):
        clock = _Clock()
        pacer = Pacer(speed, clock=clock, sleep=clock.sleep)
        start = clock.now_s
        step_s = pacer.call_period_s
        for k in range(1000):
            pacer.pace(k * step_s)
            clock.work(0.1 * step_s / speed)  # the simulation is 10 times faster than paced
        # After the last call the wall clock stands where simulated time / speed puts it,
        # plus the last call's work.
        wall_s = clock.now_s - start - 0.1 * step_s / speed
        assert wall_s == pytest.approx(999 * step_s / speed, rel=1e-12)
        assert pacer.slept_s == pytest.approx(0.9 * 999 * step_s / speed, rel=1e-9)


def test_the_pacer_syncs_at_the_frame_rate_of_wall_time() -> None:
    clock = _Clock()
    pacer = Pacer(2.0, clock=clock, sleep=clock.sleep)
    assert pacer.call_period_s == pytest.approx(2.0 / FRAME_RATE_HZ / 2)  # two calls a frame
    due = [pacer.pace(k * pacer.call_period_s) for k in range(600)]  # 5 s of wall time
    assert due[0] and not due[1] and due[2]  # every other call: 1/60 s of wall time apart
    assert sum(due) == 300


def test_a_pacer_too_slow_to_keep_up_shows_as_fast_as_it_runs_and_does_not_hurry_later() -> None:
    clock = _Clock()
    pacer = Pacer(1.0, clock=clock, sleep=clock.sleep)
    pacer.pace(0.0)
    clock.work(1.0)  # one slow second of simulation for 0.01 s simulated
    pacer.pace(0.01)
    assert clock.sleeps == []  # late: no sleep
    clock.work(0.001)
    pacer.pace(0.02)  # paced again from the late call: due 0.01 s after it
    assert clock.sleeps == [pytest.approx(0.01 - 0.001)]
    assert MAX_LAG_S < 1.0


def test_a_pacer_lagging_less_than_the_limit_catches_up_without_sleeping() -> None:
    clock = _Clock()
    pacer = Pacer(1.0, clock=clock, sleep=clock.sleep)
    pacer.pace(0.0)
    clock.work(0.05)  # 50 ms late at the next call: within the limit, the start is kept
    pacer.pace(0.0)
    pacer.pace(0.06)
    assert clock.sleeps == [pytest.approx(0.01)]


def test_a_new_episode_starts_the_pacing_again() -> None:
    clock = _Clock()
    pacer = Pacer(1.0, clock=clock, sleep=clock.sleep)
    pacer.pace(0.0)
    pacer.pace(5.0)  # sleeps 5 s
    pacer.pace(0.0)  # time went back: the next episode, paced from now
    pacer.pace(0.5)
    assert clock.sleeps == [pytest.approx(5.0), pytest.approx(0.5)]


@pytest.mark.parametrize("speed", [0.0, -1.0, float("nan"), float("inf")])
def test_a_speed_must_be_a_positive_number_named_as_the_option(speed: float) -> None:
    with pytest.raises(ValidationError, match="--speed"):
        Pacer(speed)


def test_no_display_is_refused_with_one_line_naming_the_option(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setattr("sys.platform", "linux")
    with pytest.raises(NoDisplayError, match=r"^--view: no display") as error:
        check_display("--view", {"HOME": "/root"})
    assert "\n" not in str(error.value) and error.value.exit_status == 2
    check_display("--view", {"DISPLAY": ":0"})
    check_display("--view", {"WAYLAND_DISPLAY": "wayland-0"})


_MODEL = """
<mujoco>
  <worldbody>
    <body name="trunk" pos="0 0 0.8">
      <freejoint/>
      <geom type="box" size="0.1 0.1 0.1" mass="1"/>
    </body>
  </worldbody>
</mujoco>
"""


class _Camera:
    def __init__(self) -> None:
        self.type = 0
        self.trackbodyid = -1
        self.distance = 0.0
        self.elevation = 0.0
        self.azimuth = 0.0
        self.lookat = np.zeros(3)


class _Handle:
    """What ``launch_passive`` returns, without a window."""

    def __init__(self, data: mujoco.MjData) -> None:
        self.data = data
        self.cam = _Camera()
        self.running = True
        self.synced: list[float] = []  # the shown state's trunk height at each sync
        self.closed = False

    def is_running(self) -> bool:
        return self.running

    @contextlib.contextmanager
    def lock(self) -> Iterator[None]:
        yield

    def sync(self) -> None:
        self.synced.append(float(self.data.qpos[2]))

    def close(self) -> None:
        self.closed = True


class _Launcher:
    def __init__(self) -> None:
        self.handles: list[_Handle] = []

    def __call__(self, model: mujoco.MjModel, data: mujoco.MjData, **options: Any) -> _Handle:
        assert options == {"show_left_ui": False, "show_right_ui": False}
        self.handles.append(_Handle(data))
        return self.handles[-1]


def _viewer(monkeypatch: pytest.MonkeyPatch) -> tuple[LiveViewer, _Launcher, _Clock]:
    monkeypatch.setenv("DISPLAY", ":99")
    clock = _Clock()
    launcher = _Launcher()
    return (
        LiveViewer(Pacer(1.0, clock=clock, sleep=clock.sleep), "--view", launcher),
        launcher,
        clock,
    )


def test_the_viewer_shows_a_copy_of_the_state_on_due_frames_and_never_writes_it(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    viewer, launcher, _ = _viewer(monkeypatch)
    model = mujoco.MjModel.from_xml_string(_MODEL)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)  # as a plant's reset leaves it: the trunk at 0.8 m
    observer = viewer.observer()
    heights = []
    for k in range(6):
        data.qpos[2] = 0.8 - 0.01 * k
        heights.append(float(data.qpos[2]))
        observer.see(model, data, k * observer.period_s)
    (handle,) = launcher.handles
    assert handle.data is not data  # a copy: a drag in the window moves nothing simulated
    assert handle.synced == [heights[0], heights[2], heights[4]]  # every other call
    assert handle.cam.type == mujoco.mjtCamera.mjCAMERA_TRACKING and handle.cam.trackbodyid == 1
    assert handle.cam.distance == pytest.approx(3.0 * 0.8)
    np.testing.assert_array_equal(handle.cam.lookat, [0.0, 0.0, 0.8])
    viewer.close()
    assert handle.closed


def test_a_closed_window_stops_the_run_as_ctrl_c(monkeypatch: pytest.MonkeyPatch) -> None:
    viewer, launcher, _ = _viewer(monkeypatch)
    model = mujoco.MjModel.from_xml_string(_MODEL)
    data = mujoco.MjData(model)
    viewer.show(model, data, 0.0)
    launcher.handles[0].running = False  # the user closed it
    with pytest.raises(ViewerClosed) as stop:
        viewer.show(model, data, 0.01)
    assert isinstance(stop.value, KeyboardInterrupt)
    assert str(stop.value) == "the viewer window was closed"


def test_a_new_state_opens_a_new_window(monkeypatch: pytest.MonkeyPatch) -> None:
    viewer, launcher, _ = _viewer(monkeypatch)
    model = mujoco.MjModel.from_xml_string(_MODEL)
    with viewer:
        viewer.show(model, mujoco.MjData(model), 0.0)
        viewer.show(model, mujoco.MjData(model), 0.0)  # the next episode
    first, second = launcher.handles
    assert first.closed and second.closed


def test_a_window_that_fails_to_open_passes_on_the_viewers_message(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setenv("DISPLAY", ":99")

    def fails(model: mujoco.MjModel, data: mujoco.MjData, **options: Any) -> None:
        raise mujoco.FatalError("could not initialize GLFW")

    viewer = LiveViewer(Pacer(), "biped view", fails)
    model = mujoco.MjModel.from_xml_string(_MODEL)
    with pytest.raises(NoDisplayError, match=r"^biped view: the viewer did not open: could not"):
        viewer.open(model, mujoco.MjData(model))
    np.testing.assert_equal(viewer.pacer.frames, 0)
