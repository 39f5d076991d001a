"""The PC's side of the links: a clock on absolute deadlines and one board's link.

:class:`DeadlineClock` ticks at ``t0 + k T`` (seed 000 §2.3.2's 100 Hz loop) without drift.
:class:`BoardLink` reads one planar6 board: it parses its up frames with the board's leg id
as the key, follows the board's full frame number (from its info frame, then by the 4-bit
numbers), counts gaps, reads the status bits and turns the counters into joint angles. It
takes a board reset only when it looks like one: after a silence of at least
``reset_silence_s``, an info frame from the same leg numbered at the start of a block after
the board's last one (a rebooted board starts a block no boot has used), then counts near
zero; it then re-references the counters on the last angles. Anything else that claims a
reset, an info frame in mid-run or a frame from another leg, is a fault
(:attr:`BoardLink.fault`) that stops the run (see :mod:`biped.robots.planar6.program`).

A start needs a pose the PC knows: the boards zero their counters at power-up, with the robot
placed at its homing pose, and say so (the BOOTED status bit) until their first command. A
board whose frames lack BOOTED has been driven since (by a program that was killed, say),
so its counts say nothing the PC can trust about where the joints are: :meth:`BoardLink.home`
refuses it (:class:`StartPoseError`, naming each joint's counts).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from biped.errors import BipedError
from biped.hw.clock import SYSTEM_CLOCK, Clock, DeadlineClock
from biped.hw.datalog import RunLog
from biped.hw.transport import Transport, TransportError
from biped.robots.planar6.protocol import (
    BLOCK_FRAMES,
    COUNTER_MODULO,
    LEG_IDS,
    PROTOCOL_VERSION,
    SEQ_MODULO,
    STATUS_BOOTED,
    STATUS_LINK_ERROR,
    STATUS_NO_COMMAND,
    STATUS_WATCHDOG,
    DownFrame,
    InfoFrame,
    UpFrame,
    duty_levels,
    up_parser,
)

__all__ = [
    "SYSTEM_CLOCK",
    "BoardIdentityError",
    "BoardLink",
    "Clock",
    "DeadlineClock",
    "StartPoseError",
    "check_identities",
]

Array = NDArray[np.float64]


_REQUEST = DownFrame.info_request().encode()


class BoardIdentityError(BipedError):
    """The boards on the ports are not the ones the program needs where it needs them.

    Attributes:
        port: The port that answered wrongly.
    """

    def __init__(self, port: str, message: str) -> None:
        self.port = port
        super().__init__(message)


class StartPoseError(BipedError):
    """The robot's pose at the start is not one the program knows: nothing was commanded.

    Attributes:
        board: The board whose counts cannot be trusted, or that is not at the pose asked.
        counts: Its three counters.
    """

    def __init__(self, board: str, counts: tuple[int, ...], message: str) -> None:
        self.board = board
        self.counts = counts
        super().__init__(message)


class BoardLink:
    """The PC's side of one board: its port, its parser, its counters, its angles.

    Args:
        name: The board, for messages.
        transport: Its port.
        count_rad: Joint angle of one count of each of its motors in [rad], shape (3,).
        leg: The leg id this port must answer with (:data:`biped.robots.planar6.protocol.LEG_IDS`).
        reset_silence_s: Shortest silence before a board's info frame that is taken as a
            reboot in [s].
        reset_tolerance_rad: Largest angle a joint may have moved from the reboot pose by the
            first frame after it in [rad] (the counters restart at zero there).
    """

    def __init__(
        self,
        name: str,
        transport: Transport,
        count_rad: Array,
        leg: int,
        reset_silence_s: float = 0.04,
        reset_tolerance_rad: float = 0.0873,
    ) -> None:
        self.name = name
        self.transport = transport
        self.count_rad = np.asarray(count_rad, dtype=float)
        self.leg = leg
        self.reset_silence_s = reset_silence_s
        self.reset_tolerance_rad = reset_tolerance_rad
        self.parser = up_parser()
        self.info: InfoFrame | None = None
        self.counter: int | None = None
        self._boot_number = 0  # the number of a rebooted board's first frame
        self.newest: UpFrame | None = None
        self.fresh = False
        self.last_frame_s = -math.inf
        self.offset_rad = np.zeros(3)
        self.commanded = False
        self.rebooting = False
        self.alive = True
        self.fault = ""
        self.armed = False  # a frame showed the board driving on this run's commands
        self.watchdog = False
        self.echoed = False
        self.counts = {"dropped": 0, "resets": 0, "no_command": 0, "link_error": 0, "watchdog": 0}

    def angles(self) -> Array:
        """Joint angles of the newest frame in [rad], shape (3,)."""
        counts = np.zeros(3) if self.newest is None else np.array(self.newest.counts, float)
        result: Array = self.offset_rad + counts * self.count_rad
        return result

    @property
    def booted(self) -> bool:
        """Whether the newest frame says BOOTED: no command has reached the board since it
        powered up (its counters count from the pose it powered up in)."""
        return self.newest is not None and bool(self.newest.status & STATUS_BOOTED)

    def home(self, home_rad: Array, joints: tuple[str, ...] = ("1", "2", "3")) -> None:
        """Take the counters as counting from the homing pose, where the board powered up.

        The angles are then ``home_rad`` plus the counts: the joints that sagged (or were
        moved) since the power-up are where the counts say, not at the homing pose.

        Args:
            home_rad: The homing pose of the board's joints in [rad], shape (3,).
            joints: The joints' names, for the message.

        Raises:
            StartPoseError: The board's frames lack BOOTED (it has been driven since its
                power-up, so its counts are not known to count from the homing pose).
        """
        counts = (0, 0, 0) if self.newest is None else self.newest.counts
        if not self.booted:
            moved = np.degrees(np.array(counts, float) * self.count_rad)
            named = ", ".join(
                f"{j} {c} counts ({d:+.1f} deg)"
                for j, c, d in zip(joints, counts, moved, strict=True)
            )
            raise StartPoseError(
                self.name,
                tuple(counts),
                f"the {self.name} has been driven since it powered up (no BOOTED in its "
                f"frames), so the pose it counts from is not known: {named} from where it "
                "powered up; place the robot at its homing pose and power the boards off "
                "and on, then run again",
            )
        self.offset_rad = np.asarray(home_rad, dtype=float).copy()

    def _reference(self, q_rad: Array) -> None:
        """Take the newest counts as the angles ``q_rad`` (a reboot in a known pose)."""
        counts = np.zeros(3) if self.newest is None else np.array(self.newest.counts, float)
        self.offset_rad = np.asarray(q_rad, dtype=float) - counts * self.count_rad

    @property
    def ready(self) -> bool:
        """Whether the board can be commanded: its number is known and it is not rebooting."""
        return self.counter is not None and self.newest is not None and not self.rebooting

    def poll(self, now_s: float, log: RunLog) -> None:
        """Read the port and take in every complete frame.

        Args:
            now_s: Time of the read in [s].
            log: Where events go.

        Raises:
            TransportError: The port has gone.
        """
        before = (self.parser.counters.bad_crc, self.parser.counters.sync_lost)
        data = self.transport.read()
        if _REQUEST in data:
            self.echoed = True  # our own request came back: a looped-back line
        frames = self.parser.feed(data)
        if self.parser.counters.bad_crc > before[0]:
            log.event(f"bad_crc:{self.name}")
        if self.parser.counters.sync_lost > before[1]:
            log.event(f"sync_lost:{self.name}")
        for frame in frames:
            if isinstance(frame, InfoFrame):
                self._take_info(frame, now_s, log)
            else:
                self._take(frame, log)
            self.last_frame_s = now_s

    def _fault(self, message: str, log: RunLog) -> None:
        if not self.fault:
            self.fault = f"the {self.name} {message}"
            log.event(f"board_fault:{self.name}")

    def _take_info(self, frame: InfoFrame, now_s: float, log: RunLog) -> None:
        if not self.commanded and not self.rebooting:
            self.info = frame  # start-up (checked by check_identities)
            self.counter = frame.counter
            return
        same = frame.leg == self.leg and frame.protocol == PROTOCOL_VERSION
        if same and self.counter is not None and not self.rebooting:
            step = (frame.counter - self.counter) % COUNTER_MODULO
            if 1 <= step <= SEQ_MODULO:  # a reboot jumps to a block two on, at least
                # The answer to a request still on its way at the start: the next numbers.
                if step > 1:
                    self.counts["dropped"] += step - 1
                self.counter = frame.counter
                return
        silence = now_s - self.last_frame_s
        if frame.leg != self.leg or frame.protocol != PROTOCOL_VERSION:
            self._fault(f"answered as board {frame.leg}, protocol {frame.protocol} in mid-run", log)
        elif (
            frame.counter % BLOCK_FRAMES != 0
            or self.counter is None
            or frame.counter // BLOCK_FRAMES <= self.counter // BLOCK_FRAMES
            or silence < self.reset_silence_s
        ):
            self._fault(
                f"sent an info frame numbered {frame.counter} after {silence * 1e3:.0f} ms of "
                f"silence in mid-run: a reboot starts a new block of {BLOCK_FRAMES} numbers "
                f"after >= {self.reset_silence_s * 1e3:.0f} ms (a false frame, or a second "
                "board?)",
                log,
            )
        else:
            self.rebooting = True
            self.counter = frame.counter
            self._boot_number = frame.counter
            self.info = frame
            log.event(f"reboot:{self.name}")

    def _take(self, frame: UpFrame, log: RunLog) -> None:
        if self.counter is None:
            return  # before its info frame the board's full number is unknown
        gap = (frame.seq - self.counter - 1) % SEQ_MODULO
        self.counter = (self.counter + 1 + gap) % COUNTER_MODULO
        if gap:
            self.counts["dropped"] += gap
            log.event(f"dropped:{self.name}:{gap}")
        booted = bool(frame.status & STATUS_BOOTED)
        if self.rebooting:
            moved = np.abs(np.array(frame.counts, float) * self.count_rad)
            since = self.counter - self._boot_number
            if not booted or since > 3 or float(moved.max()) > self.reset_tolerance_rad:
                self._fault(
                    f"rebooted, but its first frame (number {self.counter}, counts "
                    f"{list(frame.counts)}) is not a board that restarted near its pose",
                    log,
                )
                return
            # The board restarted: its counters are zero at the pose it rebooted in.
            last = self.angles()
            self.newest = frame
            self._reference(last)
            self.rebooting = False
            self.commanded = False
            self.counts["resets"] += 1
            log.event(f"reset:{self.name}")
            self.fresh = True
            return
        if booted and self.commanded:
            self._fault("reports BOOTED without a reboot (no info frame after a silence)", log)
            return
        if not booted:
            self.commanded = True
        for bit, key in (
            (STATUS_NO_COMMAND, "no_command"),
            (STATUS_LINK_ERROR, "link_error"),
            (STATUS_WATCHDOG, "watchdog"),
        ):
            if frame.status & bit and self.commanded:
                self.counts[key] += 1
        # A WATCHDOG bit counts once this run's commands have driven the board: a board
        # braked by its watchdog after an earlier run reports it until our first command.
        if frame.status & STATUS_WATCHDOG:
            self.watchdog = self.armed
        elif not booted:
            self.armed = True
        self.newest = frame
        self.fresh = True

    def send(self, frame: DownFrame) -> None:
        """Write a frame (nothing once the port has gone).

        Args:
            frame: The frame.
        """
        if self.alive:
            self.transport.write(frame.encode())

    def command(self, duties: Array) -> None:
        """Send three duties answering the newest frame (nothing while not :attr:`ready`).

        Args:
            duties: Duty fractions of the board's three motors, shape (3,).
        """
        if self.ready and self.counter is not None:
            levels = duty_levels(list(duties))
            self.send(DownFrame(self.counter, 0, levels, self.leg))

    def request_info(self) -> None:
        """Ask the board for an info frame."""
        self.send(DownFrame.info_request())

    def stop(self, frames: int) -> None:
        """Drop pending output, then send the stop frame ``frames`` times; ignore a lost port.

        Args:
            frames: Repetitions.
        """
        try:
            self.transport.discard_output()  # a backlog must not delay the stop
            for _ in range(frames):
                self.send(DownFrame.stop())
        except TransportError:
            self.alive = False


def check_identities(links: list[BoardLink]) -> None:
    """Refuse swapped, duplicated, unknown or outdated boards, and looped-back lines.

    Args:
        links: The links, each with the info frame of its board.

    Raises:
        BoardIdentityError: One line naming the port and what to change.
    """
    names = ", ".join(LEG_IDS[link.leg] for link in links)
    for link in links:
        if link.echoed and link.info is None:
            raise BoardIdentityError(
                link.transport.name,
                f"port {link.transport.name} echoes what the PC sends and no board answers: "
                "a looped-back line, or not a leg board?",
            )
        if link.info is None:
            raise BoardIdentityError(link.transport.name, f"no info frame from {link.name}")
        if link.info.protocol != PROTOCOL_VERSION:
            raise BoardIdentityError(
                link.transport.name,
                f"the board on {link.transport.name} speaks protocol version "
                f"{link.info.protocol}, this program {PROTOCOL_VERSION}: flash the current "
                "firmware (docs/firmware.md)",
            )
        if link.info.leg not in LEG_IDS:
            raise BoardIdentityError(
                link.transport.name,
                f"the board on {link.transport.name} says it is board {link.info.leg}, no "
                f"planar6 leg ({', '.join(f'{k} {v}' for k, v in LEG_IDS.items())})",
            )
    legs = [link.info.leg for link in links if link.info is not None]
    if len(set(legs)) < len(legs):
        ports = " and ".join(link.transport.name for link in links)
        raise BoardIdentityError(
            links[0].transport.name,
            f"{ports} both answer as the {LEG_IDS[legs[0]]}: the same board twice, or two "
            f"boards flashed for one leg? Expected: {names}",
        )
    wrong = [link for link in links if link.info is not None and link.info.leg != link.leg]
    if wrong:
        found = ", ".join(
            f"{link.transport.name} is the {LEG_IDS[link.info.leg]}"
            for link in wrong
            if link.info is not None
        )
        by_leg = {link.info.leg: link.transport.name for link in links if link.info is not None}
        order = " ".join(f"--port {by_leg.get(link.leg, '?')}" for link in links)
        raise BoardIdentityError(
            wrong[0].transport.name,
            f"the ports are in the wrong order: {found}; give them right leg first: {order}",
        )
