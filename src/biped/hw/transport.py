"""Byte links to the microcontrollers: one interface, serial ports and pseudo-terminals behind it.

The PC program and the emulators see a link only through :class:`Transport`: a non-blocking
``read``, a ``write`` that hands the bytes to the operating system, and a ``fileno`` to wait
on with ``select``. Two back ends:

- :class:`SerialTransport`: a pyserial port (a real RS-232 adapter, or the slave side of a
  pty, which pyserial opens like any tty);
- :class:`PtyTransport`: a raw file descriptor, the emulator's (master) side of a pty made by
  :func:`open_pty`.

A pty moves bytes as fast as the kernel copies them; a UART does not. :class:`WireClock`
gives each frame the time the last of its bytes would need on an 8N1 line at a given baud
rate (10 bits a byte: start, 8 data, stop; seed 000 §2.2.3 runs the link at 9600 bit/s), and
queues frames behind each other while the line is busy. The emulators use it in both
directions, so that over a pty the PC sees the timing of the real link.

Nothing here listens on a network: ports and ptys only.
"""

from __future__ import annotations

import contextlib
import errno
import math
import os
import termios
import tty
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

from biped.errors import BipedError, ValidationError

__all__ = [
    "BITS_PER_BYTE",
    "LinkTimeoutError",
    "PtyTransport",
    "SerialTransport",
    "Transport",
    "TransportError",
    "WireClock",
    "open_pty",
    "open_serial",
    "wire_time_s",
]

BITS_PER_BYTE = 10
"""Bits on the line per byte in 8N1 framing: one start bit, eight data bits, one stop bit."""

# Largest chunk one read returns [bytes]; a frame is at most a few hundred bytes.
_READ_CHUNK = 4096


class TransportError(BipedError):
    """A link failed: the port vanished, or it could not be opened.

    Attributes:
        port: The port's name (a device path).
    """

    def __init__(self, port: str, message: str) -> None:
        self.port = port
        super().__init__(message)


class LinkTimeoutError(BipedError):
    """No frame came from a board for too long.

    Attributes:
        link: The board, e.g. ``"left-leg controller"``.
        waited_s: How long nothing came in [s].
    """

    def __init__(self, link: str, waited_s: float, hint: str = "is the emulator running?") -> None:
        self.link = link
        self.waited_s = waited_s
        super().__init__(f"no frame from the {link} for {waited_s * 1e3:.0f} ms: {hint}")


def wire_time_s(n_bytes: int, baud: float) -> float:
    """Time the last of ``n_bytes`` needs to cross an 8N1 line, in [s].

    Args:
        n_bytes: Number of bytes, >= 0.
        baud: Line rate in [bit/s], > 0.
    """
    if not (math.isfinite(baud) and baud > 0.0):
        raise ValidationError("baud", baud, "a line rate > 0 bit/s")
    return n_bytes * BITS_PER_BYTE / baud


@runtime_checkable
class Transport(Protocol):
    """A byte link to one microcontroller."""

    @property
    def name(self) -> str:
        """The port's name, for messages (a device path)."""
        ...

    def fileno(self) -> int:
        """A file descriptor that ``select`` reports readable when bytes arrive."""
        ...

    def read(self) -> bytes:
        """Every byte that has arrived, without waiting (empty when none).

        Raises:
            TransportError: The port has gone.
        """
        ...

    def write(self, data: bytes) -> None:
        """Hand bytes to the line.

        Args:
            data: The bytes (one frame).

        Raises:
            TransportError: The port has gone.
        """
        ...

    def discard_output(self) -> None:
        """Throw away bytes written but not yet sent (so that a stop frame goes out next).

        Raises:
            TransportError: The port has gone.
        """
        ...

    def close(self) -> None:
        """Release the port (idempotent)."""
        ...


class PtyTransport:
    """A raw, non-blocking file descriptor: the emulator's side of a pty.

    Args:
        fd: The descriptor (owned: closed by :meth:`close`).
        name: Name for messages.
    """

    def __init__(self, fd: int, name: str) -> None:
        os.set_blocking(fd, False)
        self._fd = fd
        self._name = name
        self._closed = False

    @property
    def name(self) -> str:
        """The name given at construction."""
        return self._name

    def fileno(self) -> int:
        """The descriptor."""
        return self._fd

    def read(self) -> bytes:
        """Every byte available now (empty when none, or when the other side is not open)."""
        if self._closed:
            raise TransportError(self._name, f"port {self._name} is closed")
        chunks = []
        while True:
            try:
                chunk = os.read(self._fd, _READ_CHUNK)
            except BlockingIOError:
                break
            except OSError as error:
                # EIO on a pty master: no process holds the slave side open (yet).
                if error.errno == errno.EIO:
                    break
                raise TransportError(self._name, f"port {self._name} failed: {error}") from error
            if not chunk:
                break
            chunks.append(chunk)
        return b"".join(chunks)

    def write(self, data: bytes) -> None:
        """Write all bytes (the pty buffer is far larger than a frame).

        Args:
            data: The bytes.
        """
        if self._closed:
            raise TransportError(self._name, f"port {self._name} is closed")
        view = memoryview(data)
        while view:
            try:
                written = os.write(self._fd, view)
            except BlockingIOError:
                return  # buffer full: nobody reads the other side; the bytes are lost
            except OSError as error:
                raise TransportError(self._name, f"port {self._name} failed: {error}") from error
            view = view[written:]

    def discard_output(self) -> None:
        """Drop what is written but not yet read by the other side (``tcflush``)."""
        if self._closed:
            raise TransportError(self._name, f"port {self._name} is closed")
        try:
            termios.tcflush(self._fd, termios.TCOFLUSH)
        except (OSError, termios.error) as error:
            raise TransportError(self._name, f"port {self._name} failed: {error}") from error

    def close(self) -> None:
        """Close the descriptor."""
        if not self._closed:
            self._closed = True
            os.close(self._fd)


def open_pty(name: str) -> tuple[PtyTransport, str, int]:
    """Make a pseudo-terminal pair in raw mode (no echo, no line editing).

    The emulator keeps the slave descriptor open too, so the pty lives until it is closed,
    whether or not the PC program has opened the path yet.

    Args:
        name: Name of the link for messages (e.g. ``"left-leg controller"``).

    Returns:
        The master side as a transport, the slave's device path (for ``--port``) and the
        slave descriptor (close it after the master).
    """
    master, slave = os.openpty()
    tty.setraw(slave)
    tty.setraw(master)
    path = os.ttyname(slave)
    return PtyTransport(master, f"{name} ({path})"), path, slave


class SerialTransport:
    """A pyserial port, non-blocking; drives real RS-232 adapters and pty slaves alike.

    Args:
        port: An open ``serial.Serial`` (``timeout=0``).
    """

    def __init__(self, port: object) -> None:
        self._port = port
        self._name = str(getattr(port, "port", "serial port"))

    @property
    def name(self) -> str:
        """The device path."""
        return self._name

    def fileno(self) -> int:
        """The port's descriptor (POSIX)."""
        return int(self._port.fileno())  # type: ignore[attr-defined]

    def read(self) -> bytes:
        """Every byte waiting in the driver's buffer."""
        try:
            waiting = int(self._port.in_waiting)  # type: ignore[attr-defined]
            return bytes(self._port.read(max(waiting, 1)))  # type: ignore[attr-defined]
        except Exception as error:  # pyserial raises SerialException or OSError
            raise TransportError(
                self._name, f"port {self._name} disappeared ({error}): is it still plugged in?"
            ) from error

    def write(self, data: bytes) -> None:
        """Queue bytes in the driver (it sends them at the line's baud rate).

        Args:
            data: The bytes.
        """
        try:
            self._port.write(data)  # type: ignore[attr-defined]
        except Exception as error:
            raise TransportError(
                self._name, f"port {self._name} disappeared ({error}): is it still plugged in?"
            ) from error

    def discard_output(self) -> None:
        """Drop the bytes still queued in the driver (pyserial ``reset_output_buffer``)."""
        try:
            self._port.reset_output_buffer()  # type: ignore[attr-defined]
        except Exception as error:
            raise TransportError(
                self._name, f"port {self._name} disappeared ({error}): is it still plugged in?"
            ) from error

    def close(self) -> None:
        """Close the port."""
        # Closing a vanished port may fail; nothing is left to release then.
        with contextlib.suppress(Exception):
            self._port.close()  # type: ignore[attr-defined]


def open_serial(path: str, baud: int) -> SerialTransport:
    """Open a serial port (or a pty path) 8N1, raw, non-blocking, no flow control.

    Args:
        path: Device path, e.g. ``/dev/ttyUSB0`` or a path printed by ``biped emulate``.
        baud: Line rate in [bit/s].

    Raises:
        TransportError: pyserial is missing, or the port cannot be opened.
    """
    try:
        import serial
    except ImportError as error:
        raise TransportError(path, "pyserial is not installed: pip install pyserial") from error
    try:
        # exclusive: a second program on the same port is refused (TIOCEXCL and an flock),
        # so two PC programs can never both command one board.
        port = serial.Serial(path, baudrate=baud, timeout=0, write_timeout=0.5, exclusive=True)
    except (serial.SerialException, OSError, ValueError) as error:
        busy = "busy" in str(error).lower() or "lock" in str(error).lower()
        hint = "is another program using it?" if busy else "is the path right?"
        raise TransportError(
            path, f"cannot open port {path} at {baud} baud ({error}): {hint}"
        ) from error
    return SerialTransport(port)


@dataclass
class WireClock:
    """The timing of one direction of an 8N1 line: frames queue while the line is busy.

    Attributes:
        baud: Line rate in [bit/s], > 0.
        free_at_s: Time the line finishes its last frame, on the caller's clock in [s].
    """

    baud: float
    free_at_s: float = -math.inf

    def __post_init__(self) -> None:
        wire_time_s(0, self.baud)  # validates the rate

    def byte_time_s(self) -> float:
        """Time of one byte on the line in [s]."""
        return BITS_PER_BYTE / self.baud

    def send(self, n_bytes: int, now_s: float) -> float:
        """Put ``n_bytes`` on the line at ``now_s``; return when the last one has arrived.

        Args:
            n_bytes: Frame length in [bytes].
            now_s: When the sender starts (or queues) it, in [s].
        """
        start = max(now_s, self.free_at_s)
        self.free_at_s = start + n_bytes * self.byte_time_s()
        return self.free_at_s

    def busy(self, now_s: float) -> bool:
        """Whether a frame is still on the line at ``now_s``.

        Args:
            now_s: Time in [s].
        """
        return now_s < self.free_at_s
