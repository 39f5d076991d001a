"""A live view of a simulation: MuJoCo's passive viewer, paced to a multiple of real time.

:class:`Pacer` is the arithmetic: told the simulated time of each call, it sleeps so that
simulated over wall-clock time stays at ``speed`` (1: real time) and says when a frame is
due (about :data:`FRAME_RATE_HZ` of wall-clock time); a simulation slower than ``speed`` is
shown as fast as it runs, and one that fell behind by more than :data:`MAX_LAG_S` is not
hurried to catch up (the pacing starts again from there). :class:`LiveViewer` opens
``mujoco.viewer.launch_passive`` on a copy of the state and, on each due frame, copies the
state in and syncs the window, so that viewing never changes what is simulated (a drag
with the mouse moves nothing). It is an :class:`biped.sim.episode.Observer` through
:meth:`LiveViewer.observer`. Closing the window raises :class:`ViewerClosed`, a
``KeyboardInterrupt``: the run stops as on Ctrl-C.

The viewer draws with GLFW in a window, so it needs a display: :func:`check_display` refuses
(:class:`NoDisplayError`, one line, exit status 2) where there is none, before MuJoCo is
asked to open one (``launch_passive`` would wait for ever on a window that failed to open).
"""

from __future__ import annotations

import logging
import math
import os
import sys
import threading
import time
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from biped.errors import BipedError, ValidationError

if TYPE_CHECKING:
    import mujoco

    from biped.sim.episode import Observer

__all__ = [
    "FRAME_RATE_HZ",
    "MAX_LAG_S",
    "LiveViewer",
    "NoDisplayError",
    "Pacer",
    "ViewerClosed",
    "check_display",
    "check_speed",
]

LOGGER = logging.getLogger("biped.sim.live_view")

FRAME_RATE_HZ = 60.0
"""Frames the window is synced with per second of wall-clock time (a usual screen's rate)."""

MAX_LAG_S = 0.1
"""Lag behind the paced time in [s] after which the pacing starts again from the present
instead of running fast to catch up (MuJoCo's own viewer re-syncs after 0.1 s)."""

CALLS_PER_FRAME = 2
"""Observer calls per frame: the simulation is looked at twice a frame, so that no frame
is late by more than half of one."""


SIDE_VIEW_HEIGHTS = 3.0
"""The camera's distance from the trunk, in trunk heights: the robot fills about a third of
the window's height."""


CLOSE_TIMEOUT_S = 5.0
"""Longest wait for the viewer's thread to tear its window down after a close [s]."""


class NoDisplayError(BipedError):
    """No window can be opened here (exit status 2)."""


class ViewerClosed(KeyboardInterrupt):
    """The user closed the viewer's window: the run stops as on Ctrl-C."""

    def __str__(self) -> str:
        return "the viewer window was closed"


def check_speed(speed: float) -> float:
    """A ``--speed`` that paces: a finite number > 0.

    Args:
        speed: Simulated seconds per wall-clock second (1: real time).

    Raises:
        ValidationError: It is not.
    """
    if not (math.isfinite(speed) and speed > 0.0):
        raise ValidationError("--speed", speed, "a multiple of real time > 0 (1: real time)")
    return float(speed)


def check_display(option: str, environ: dict[str, str] | None = None) -> None:
    """Refuse where no window can be opened: on Linux, no ``DISPLAY`` nor ``WAYLAND_DISPLAY``.

    Args:
        option: What asked for a window (``"--view"``, ``"biped view"``), for the message.
        environ: The environment; the process's when None.

    Raises:
        NoDisplayError: There is no display.
    """
    env = os.environ if environ is None else environ
    if sys.platform.startswith("linux") and not (env.get("DISPLAY") or env.get("WAYLAND_DISPLAY")):
        raise NoDisplayError(
            f"{option}: no display to open the viewer on (neither DISPLAY nor WAYLAND_DISPLAY "
            "is set); run it on a desktop, or write a video instead"
        )


class Pacer:
    """Keeps simulated over wall-clock time at ``speed`` and says when a frame is due.

    Args:
        speed: Simulated seconds per wall-clock second, > 0 (1: real time).
        frame_rate_hz: Frames per wall-clock second.
        clock: Wall-clock time in [s] (``time.perf_counter``).
        sleep: Waits for the given time in [s] (``time.sleep``).

    Raises:
        ValidationError: ``speed`` is not a number > 0 (named as ``--speed``).
    """

    def __init__(
        self,
        speed: float = 1.0,
        frame_rate_hz: float = FRAME_RATE_HZ,
        clock: Callable[[], float] = time.perf_counter,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        self.speed = check_speed(speed)
        self.frame_s = 1.0 / frame_rate_hz
        self._clock = clock
        self._sleep = sleep
        self._anchor: tuple[float, float] | None = None  # (simulated, wall) at the start
        self._last_sim_s = -math.inf
        self._last_frame_s = -math.inf
        self.slept_s = 0.0
        self.frames = 0

    @property
    def call_period_s(self) -> float:
        """Simulated time between two calls in [s]: :data:`CALLS_PER_FRAME` calls a frame."""
        return self.speed * self.frame_s / CALLS_PER_FRAME

    def pace(self, t_sim_s: float) -> bool:
        """Wait until the wall-clock time of ``t_sim_s``; return whether a frame is due.

        The first call (and one whose time goes back: a new episode) sets the start; a
        frame is due at it and then whenever :attr:`frame_s` of wall-clock time has passed
        since the last one.

        Args:
            t_sim_s: The simulated time shown [s].
        """
        now = self._clock()
        if self._anchor is None or t_sim_s < self._last_sim_s:
            self._anchor = (t_sim_s, now)
        self._last_sim_s = t_sim_s
        sim0, wall0 = self._anchor
        due_s = wall0 + (t_sim_s - sim0) / self.speed
        if due_s > now:
            self._sleep(due_s - now)
            self.slept_s += due_s - now
            now = self._clock()
        elif now - due_s > MAX_LAG_S:
            self._anchor = (t_sim_s, now)  # too slow to keep up: go on from here
        if now - self._last_frame_s >= self.frame_s * (1.0 - 1e-9):  # to rounding
            self._last_frame_s = now
            self.frames += 1
            return True
        return False


class LiveViewer:
    """MuJoCo's passive viewer on a copy of the state, synced on the :class:`Pacer`'s frames.

    The window opens at the first :meth:`show` (on the model it is given; a later call with
    another model or state, the next episode of a run, opens a new one) and closes with
    :meth:`close` (or the ``with`` block).

    Args:
        pacer: The pacing.
        option: What asked for the viewer, for the messages (``"--view"``).
        launch: Opens the window: ``mujoco.viewer.launch_passive`` when None (tests give a
            fake).
    """

    def __init__(
        self, pacer: Pacer, option: str = "--view", launch: Callable[..., Any] | None = None
    ) -> None:
        self.pacer = pacer
        self.option = option
        self._launch = launch
        self._handle: Any = None
        self._source: Any = None  # the MjData the window shows a copy of
        self._shown: Any = None
        self._threads: set[threading.Thread] = set()

    def observer(self) -> Observer:
        """This viewer as an episode's observer, called twice a frame."""
        from biped.sim.episode import Observer

        return Observer(self.show, self.pacer.call_period_s)

    def open(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Open the window on a copy of ``data`` (closing one already open).

        Args:
            model: The model.
            data: The state to show a copy of.

        Raises:
            NoDisplayError: No window can be opened; the viewer's own message is given.
        """
        import mujoco

        self.close()
        check_display(self.option)
        launch = self._launch
        try:
            if launch is None:
                import mujoco.viewer

                launch = mujoco.viewer.launch_passive
            shown = mujoco.MjData(model)
            mujoco.mj_copyData(shown, model, data)
            before = set(threading.enumerate())
            handle = launch(model, shown, show_left_ui=False, show_right_ui=False)
            self._threads = set(threading.enumerate()) - before
        except (ImportError, RuntimeError, mujoco.FatalError) as error:
            raise NoDisplayError(f"{self.option}: the viewer did not open: {error}") from None
        self._handle, self._source, self._shown = handle, data, shown
        _track_trunk(handle, model, shown)

    def show(self, model: mujoco.MjModel, data: mujoco.MjData, t_s: float) -> None:
        """Pace to ``t_s``, and on a due frame show the state (an episode's observer).

        Args:
            model: The model.
            data: The simulation's state; only read.
            t_s: Its simulated time [s].

        Raises:
            ViewerClosed: The user closed the window.
        """
        if self._handle is None or data is not self._source:
            self.open(model, data)
        handle = self._handle
        if not handle.is_running():
            raise ViewerClosed
        if self.pacer.pace(t_s):
            import mujoco

            with handle.lock():
                mujoco.mj_copyData(self._shown, model, data)
            handle.sync()

    def hold(self, duration_s: float | None = None) -> None:
        """Keep the window (state unchanged) until it is closed, or for ``duration_s``.

        Args:
            duration_s: How long in [s]; until the user closes the window when None.
        """
        handle = self._handle
        if handle is None:
            return
        start = time.monotonic()
        while handle.is_running():
            if duration_s is not None and time.monotonic() - start >= duration_s:
                return
            handle.sync()
            time.sleep(self.pacer.frame_s)

    def close(self) -> None:
        """Close the window, if open, and wait for the viewer's thread to end.

        The thread tears the window down after the close is asked; a program that ended
        meanwhile would crash in it.
        """
        handle, self._handle, self._source = self._handle, None, None
        if handle is not None:
            handle.close()
            pacer = self.pacer
            LOGGER.info(
                "viewer closed: %d frames shown, %.2f s slept to pace at %g x real time",
                pacer.frames,
                pacer.slept_s,
                pacer.speed,
            )
        threads, self._threads = self._threads, set()
        for thread in threads:
            thread.join(CLOSE_TIMEOUT_S)

    def __enter__(self) -> LiveViewer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _track_trunk(handle: Any, model: mujoco.MjModel, data: mujoco.MjData) -> None:
    """Have the camera follow the first body under the world (the trunk, or a track's
    trolley) from the front left, so that a walk stays in view; the user may still turn and zoom."""
    import mujoco

    if model.nbody < 2 or not hasattr(handle, "cam"):
        return
    height_m = max(float(data.xpos[1][2]), 0.1)
    with handle.lock():
        handle.cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
        handle.cam.trackbodyid = 1
        handle.cam.lookat[:] = data.xpos[1]  # from the start (the tracking eases towards it)
        handle.cam.distance = SIDE_VIEW_HEIGHTS * height_m
        handle.cam.elevation = -15.0
        handle.cam.azimuth = 120.0  # from the front left: both legs, and the floor passing
