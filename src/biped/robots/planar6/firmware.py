"""The communication program of one planar6 leg's ATmega16 (seed 000, §2.3.1), emulated.

Its modules, as the thesis lists them (Fig. 2.5):

- initialisation: ports, USART, PWM, registers (:meth:`LegFirmware.power_up`);
- counter module: three 16-bit counters of encoder pulses, counted on channel A's rising
  edges by INT2, INT0, INT1 (the counting rule of
  :class:`biped.actuation.sensors.QuadratureEncoder`, applied by the plant), zeroed at
  power-up (:class:`CounterModule`);
- data processing: counters → up frame, down frame → PWM compare values;
- communication module: the USART at the chosen baud, each frame taking its wire time
  (:class:`biped.hw.transport.WireClock`) both ways;
- PWM module: three compare registers and the brake inputs, latched at the start of each
  control period (:class:`PWMModule`).

Additions the thesis does not describe, all assumed and documented here:

- identity and freshness (protocol version 3, :mod:`biped.robots.planar6.protocol`): the board has
  a leg id, numbers its up frames with a 32-bit frame number whose high 16 bits are a block
  kept in EEPROM (:attr:`BoardShell.eeprom_block`, which a reset does not clear: each
  power-up starts at a block no earlier boot used), sends an info frame (leg, protocol,
  number) first after every power-up and when asked, and applies a command only when it
  answers one of its last :data:`~biped.robots.planar6.protocol.MAX_COMMAND_AGE` frames;
  older ones are counted as stale and dropped. So a command is never applied late, whatever
  backlog the line holds, never after a reboot, and after a watchdog trip the board stays
  braked until a fresh command comes;
- a quiet line: once the newest command is older than the freshness window
  (:data:`~biped.robots.planar6.protocol.MAX_COMMAND_AGE` periods without a fresh one), the
  outputs go to 50 % with every brake on at that period's start, so a silent or jammed line
  never holds a duty for the watchdog's whole time; the watchdog's trip (its status bit,
  which stops the PC program) still comes after ``watchdog_s``;

- a watchdog: no fresh command for ``watchdog_s`` (100 ms = 10 periods: it rides through a
  50 ms stall of the link, yet stops a robot whose PC has died before a walking joint runs
  far) brakes all three motors until commands come back;
- a reset (:meth:`LegFirmware.reset`): the board is silent for ``boot_s`` (65 ms, the
  ATmega16's longest start-up delay set by its SUT fuses), then powers up again with its
  counters at zero, its frame number at the start of the block its EEPROM holds, and the
  BOOTED status bit until the first valid command.

The emulated PWM module updates its compare registers at the start of a control period, not
mid-period, because the plant holds each command over whole periods
(:class:`biped.sim.plant.Plant`); a real timer takes a new value at its next PWM cycle.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from biped.errors import ValidationError
from biped.hw.transport import WireClock
from biped.robots.planar6.protocol import (
    BLOCK_FRAMES,
    COUNTER_MODULO,
    LEG_IDS,
    MAX_COMMAND_AGE,
    PROTOCOL_VERSION,
    STATUS_BOOTED,
    STATUS_LINK_ERROR,
    STATUS_NO_COMMAND,
    STATUS_WATCHDOG,
    STOP_DUTY_LEVEL,
    UP_FRAME_BYTES,
    DownFrame,
    InfoFrame,
    UpFrame,
    command_age,
    down_parser,
)

__all__ = ["BoardShell", "CounterModule", "FirmwareCounters", "LegFirmware", "PWMModule"]

Array = NDArray[np.float64]


class CounterModule:
    """Three 16-bit pulse counters, zeroed at power-up, wrapping like the AVR's registers."""

    def __init__(self) -> None:
        self._zero = np.zeros(3, dtype=np.int64)

    def zero(self, pulses: NDArray[np.int64]) -> None:
        """Clear the counters (power-up or reset) at the plant's current pulse counts.

        Args:
            pulses: Pulses counted since the plant's reference, shape (3,).
        """
        self._zero = np.asarray(pulses, dtype=np.int64).copy()

    def registers(self, pulses: NDArray[np.int64]) -> tuple[int, int, int]:
        """The three counter registers as signed 16-bit values.

        Args:
            pulses: Pulses counted since the plant's reference, shape (3,).
        """
        wrapped = (np.asarray(pulses, dtype=np.int64) - self._zero + 32768) % 65536 - 32768
        a, b, c = (int(v) for v in wrapped)
        return (a, b, c)


@dataclass
class PWMModule:
    """Three compare registers and the brake inputs of the bridges.

    Attributes:
        levels: Compare values, 0-255 (duty = level / 255).
        brake: Brake bits of motors 1-3.
    """

    levels: tuple[int, int, int] = (STOP_DUTY_LEVEL,) * 3
    brake: int = 0b111

    def stop(self) -> None:
        """Duties to 50 % and every brake on."""
        self.levels = (STOP_DUTY_LEVEL,) * 3
        self.brake = 0b111

    def duties(self) -> Array:
        """Duty fractions the bridges see; exactly 0.5 (0 V) where braking, shape (3,)."""
        duty = np.array(self.levels, dtype=float) / 255.0
        braked = np.array([(self.brake >> i) & 1 for i in range(3)], dtype=bool)
        result: Array = np.where(braked, 0.5, duty)
        return result


@dataclass
class FirmwareCounters:
    """What a leg board has seen.

    Attributes:
        commands: Fresh commands received (down frames that checked, answering one of the
            board's last ``MAX_COMMAND_AGE`` frames).
        bad_crc: Down frames that failed their check (in sync).
        sync_lost: Times a down frame was expected and no sync byte came.
        missed_periods: Control periods that ended without a new command (after the first).
        watchdog_trips: Times the watchdog braked the motors.
        resets: Resets (power-ups after the first).
        delay_periods: How many periods old each latched command was, counts per age.
        stale: Commands that checked but were too old (or from the future): dropped.
        stops: Key-0 stop frames taken.
        requests: Info requests answered.
    """

    commands: int = 0
    bad_crc: int = 0
    sync_lost: int = 0
    missed_periods: int = 0
    watchdog_trips: int = 0
    resets: int = 0
    delay_periods: dict[int, int] = field(default_factory=dict)
    stale: int = 0
    stops: int = 0
    requests: int = 0


class BoardShell:
    """What every emulated leg board does around its program: power, resets and a USART.

    The program itself (:class:`LegFirmware` in Python, :class:`biped.robots.planar6.c_firmware.
    CLegFirmware` in C) provides :meth:`power_up` and :meth:`brake`; the shell
    holds the bytes the PC wrote until their wire time has passed and keeps the board silent
    for ``boot_s`` after a reset.

    Args:
        name: The board, for messages (e.g. ``"left-leg controller"``).
        baud: Line rate in [bit/s].
        watchdog_s: Brake after this long without a valid command in [s].
        boot_s: Silent time after a reset in [s].
    """

    def __init__(self, name: str, baud: float, watchdog_s: float, boot_s: float) -> None:
        if not (math.isfinite(watchdog_s) and watchdog_s > 0.0):
            raise ValidationError("watchdog_s", watchdog_s, "a time > 0 s")
        if not (math.isfinite(boot_s) and boot_s >= 0.0):
            raise ValidationError("boot_s", boot_s, "a time >= 0 s")
        self.name = name
        self.baud = float(baud)
        self.watchdog_s = float(watchdog_s)
        self.boot_s = float(boot_s)
        self.rx_wire = WireClock(baud)
        self.tx_wire = WireClock(baud)
        self._arriving: deque[tuple[float, bytes]] = deque()
        self._powered = False
        self._off_until = -math.inf
        self._ever_powered = False
        self.eeprom_block = 0
        """The block the next power-up starts at: the board's EEPROM, kept over resets."""

    def power_up(self, pulses: NDArray[np.int64], now_s: float) -> None:
        """Power-up: the program starts from scratch (provided by the program).

        Args:
            pulses: Plant pulse counts of the board's three motors, shape (3,).
            now_s: Time of the power-up in [s].
        """
        raise NotImplementedError

    def brake(self) -> None:
        """All three outputs braked at 50 % (provided by the program)."""
        raise NotImplementedError

    def reset(self, now_s: float) -> None:
        """A reset: outputs off (braked) and silent for ``boot_s``, then a fresh power-up.

        Args:
            now_s: Time of the reset in [s].
        """
        self._powered = False
        self._off_until = now_s + self.boot_s
        self.brake()

    @property
    def powered(self) -> bool:
        """Whether the board runs (not booting after a reset)."""
        return self._powered

    def receive(self, data: bytes, now_s: float) -> None:
        """Bytes the PC wrote; they count as received once their wire time has passed.

        Args:
            data: Bytes read from the link.
            now_s: When they were read in [s].
        """
        if data:
            self._arriving.append((self.rx_wire.send(len(data), now_s), data))

    def discard_pending(self, now_s: float) -> None:
        """The PC's driver drops what it has not sent yet (``tcflush``): only bytes already
        on the wire by ``now_s`` still arrive.

        Args:
            now_s: Time of the flush in [s].
        """
        byte_s = self.rx_wire.byte_time_s()
        kept: deque[tuple[float, bytes]] = deque()
        for when, data in self._arriving:
            start = when - len(data) * byte_s
            sent = len(data) if when <= now_s else max(0, math.floor((now_s - start) / byte_s))
            if sent:
                kept.append((start + sent * byte_s, data[:sent]))
        self._arriving = kept
        self.rx_wire.free_at_s = max(now_s, kept[-1][0]) if kept else now_s

    def _booting(self, pulses: NDArray[np.int64], now_s: float) -> bool:
        """At a period's start: True while the board is still silent after a reset."""
        if not self._powered:
            if now_s < self._off_until:
                self._arriving.clear()  # a booting USART hears nothing
                return True
            self.power_up(pulses, now_s)
        return False

    def _arrived(self, now_s: float) -> list[bytes]:
        """The chunks of bytes whose wire time has passed by ``now_s``, oldest first."""
        chunks = []
        while self._arriving and self._arriving[0][0] <= now_s:
            chunks.append(self._arriving.popleft()[1])
        return chunks


class LegFirmware(BoardShell):
    """One leg's board: counters, data processing, USART and PWM, stepped by the emulator.

    Args:
        name: The board, for messages (e.g. ``"left-leg controller"``).
        baud: Line rate in [bit/s].
        watchdog_s: Brake after this long without a fresh command in [s].
        boot_s: Silent time after a reset in [s].
        leg: Its leg id (:data:`biped.robots.planar6.protocol.LEG_IDS`).
    """

    def __init__(
        self,
        name: str,
        baud: float,
        watchdog_s: float = 0.1,
        boot_s: float = 0.065,
        *,
        leg: int,
    ) -> None:
        super().__init__(name, baud, watchdog_s, boot_s)
        if leg not in LEG_IDS:
            raise ValidationError("leg", leg, f"one of {sorted(LEG_IDS)}")
        self.leg = leg
        self.counter = CounterModule()
        self.pwm = PWMModule()
        self.counters = FirmwareCounters()
        self._counter = 0
        self._idle_periods = 0
        self._parser = down_parser(leg, self._period_counter)
        self._parser.in_sync = True
        self._booted = True
        self._last_command_s = -math.inf
        self._status_errors = 0
        self._new_command = False
        self._watchdog = False
        self._info_due = True

    def _period_counter(self) -> int:
        return self._counter

    def frame_number(self) -> int:
        """Full number of the next up frame."""
        return self._counter

    def brake(self) -> None:
        """All three outputs braked at 50 % (the PWM module's stop)."""
        self.pwm.stop()

    def power_up(self, pulses: NDArray[np.int64], now_s: float) -> None:
        """Initialisation module: counters zeroed, PWM at 50 % braked, frame counter 0.

        Args:
            pulses: Plant pulse counts of the board's three motors, shape (3,).
            now_s: Time in [s].
        """
        if self._ever_powered:
            self.counters.resets += 1
        self._ever_powered = True
        self._powered = True
        self.counter.zero(pulses)
        self.pwm.stop()
        self._parser = down_parser(self.leg, self._period_counter)
        # A USART that has just started expects a frame in its first byte (the line is idle
        # during the boot), so the first command after a reset is not held back a period.
        self._parser.in_sync = True
        self._arriving.clear()
        # A block no boot has used; the EEPROM gets the one after the next before any frame
        # goes out, so a power loss now or mid-block never starts a later boot on it.
        block = self.eeprom_block % (COUNTER_MODULO // BLOCK_FRAMES)
        self._counter = block * BLOCK_FRAMES
        self.eeprom_block = block + 2
        self._idle_periods = 0
        self._booted = True
        self._watchdog = False
        self._last_command_s = now_s
        self._status_errors = 0
        self._new_command = False
        self._info_due = True

    def sample(self, pulses: NDArray[np.int64], now_s: float) -> tuple[bytes, float] | None:
        """One control period starts: latch the newest command, run the watchdog, report.

        Args:
            pulses: Plant pulse counts of the board's three motors, shape (3,).
            now_s: Time of the period's start in [s].

        Returns:
            The up frame and when its last byte reaches the PC [s]; None while booting.
        """
        if self._booting(pulses, now_s):
            return None
        self._deliver(now_s)
        if self._new_command:
            self._last_command_s = now_s
            self._idle_periods = 0
        else:
            self._idle_periods += 1
            if not self._booted:
                self.counters.missed_periods += 1
            if self._idle_periods == MAX_COMMAND_AGE:
                self.pwm.stop()  # a quiet line: the last command is no longer fresh
        # Before the first command the outputs are braked already: nothing to trip.
        stale = now_s - self._last_command_s > self.watchdog_s
        if stale and not self._booted and not self._watchdog:
            self._watchdog = True
            self.counters.watchdog_trips += 1
            self.pwm.stop()
        status = (
            (STATUS_BOOTED if self._booted else 0)
            | (STATUS_WATCHDOG if self._watchdog else 0)
            | (STATUS_LINK_ERROR if self._status_errors else 0)
            | (STATUS_NO_COMMAND if not self._new_command else 0)
        )
        self._status_errors = 0
        self._new_command = False
        frame: bytes
        if self._info_due:
            self._info_due = False
            info = InfoFrame(self.leg, PROTOCOL_VERSION, self._counter, status)
            frame = info.encode()
        else:
            counts = self.counter.registers(pulses)
            frame = UpFrame(self._counter % 16, status, counts).encode()
        self._counter = (self._counter + 1) % COUNTER_MODULO
        if self._counter % BLOCK_FRAMES == 0:  # a new block: reserve the one after it
            self.eeprom_block = self._counter // BLOCK_FRAMES + 2
        if self.tx_wire.busy(now_s):
            return None  # the USART is still sending the last frame: skip this one
        return frame, self.tx_wire.send(UP_FRAME_BYTES, now_s)

    def _deliver(self, now_s: float) -> None:
        parser = self._parser
        before = (parser.counters.bad_crc, parser.counters.sync_lost)
        newest: DownFrame | None = None
        age = 0
        for data in self._arrived(now_s):
            for frame in parser.feed(data):
                if frame.request:
                    self.counters.requests += 1
                    self._info_due = True
                elif frame.is_stop:
                    self.counters.stops += 1
                    newest = frame
                else:
                    frame_age = command_age(self._counter, frame.seq)
                    if 1 <= frame_age <= MAX_COMMAND_AGE:
                        self.counters.commands += 1
                        newest, age = frame, frame_age
                    else:
                        self.counters.stale += 1
                        self._status_errors += 1
        bad = parser.counters.bad_crc - before[0]
        lost = parser.counters.sync_lost - before[1]
        self.counters.bad_crc += bad
        self.counters.sync_lost += lost
        self._status_errors += bad + lost
        if newest is None:
            return
        if newest.is_stop:  # brakes, but is no command: the watchdog and BOOTED stay
            self.pwm.stop()
            return
        self.counters.delay_periods[age] = self.counters.delay_periods.get(age, 0) + 1
        self.pwm.levels = newest.levels
        self.pwm.brake = newest.brake
        self._new_command = True
        self._booted = False
        self._watchdog = False
