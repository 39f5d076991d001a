"""Streaming parsers of fixed-length frames that start with a sync byte and end with a check.

Shared by every robot's serial protocol; each protocol gives the frame length, the sync
byte and the check that accepts or refuses a candidate frame.
"""

from __future__ import annotations

import struct
from collections.abc import Callable
from dataclasses import dataclass
from typing import Generic, TypeVar

from biped.errors import ValidationError

__all__ = ["FrameParser", "ParserCounters"]

F = TypeVar("F")


@dataclass
class ParserCounters:
    """What a parser has seen so far.

    Attributes:
        frames: Frames accepted.
        bad_crc: Frames that started where one was expected, with the sync byte, but failed
            the CRC (corrupted in transit).
        sync_lost: Times the byte where a frame was expected was not a sync byte.
        bytes_skipped: Bytes discarded while hunting for a frame.
        unconfirmed: Windows that checked while hunting but were not followed by a sync
            byte, so were not taken (most are chance matches inside other bytes).
    """

    frames: int = 0
    bad_crc: int = 0
    sync_lost: int = 0
    bytes_skipped: int = 0
    unconfirmed: int = 0


class FrameParser(Generic[F]):
    """Streaming parser of fixed-length frames that start with a sync byte.

    Hunting (at the start, and after a failed check or a missing sync byte), a window that
    checks is taken only once the byte after it is a sync byte too: a chance match inside
    garbage then also needs the next frame to start where it should, which cuts false
    frames about 256-fold (``benchmarks/fuzz_planar6.py`` measures it). In sync, the frame
    where the last one ended is taken as soon as it checks; with ``strict``, only when
    nothing but a sync byte follows it in what has arrived. A reader that reads whole frames
    (the PC reads once a tick, after the boards' frames have arrived) so also refuses the
    window of a truncated frame and the start of the next one, which checks by chance
    1 time in 256; a reader fed byte by byte (a board's USART) cannot tell, and does not
    use it.

    Args:
        sync: The sync byte.
        length: Frame length in [bytes], sync and check included (>= 3).
        check: The frame in ``length`` bytes that start with ``sync``, or None if they do
            not check. It may read state of its owner (a board's counter) at call time.
        strict: Apply the in-sync rule above.
    """

    def __init__(
        self, sync: int, length: int, check: Callable[[bytes], F | None], strict: bool = False
    ) -> None:
        if length < 3:
            raise ValidationError("length", length, "a frame of >= 3 bytes")
        self.sync = sync
        self.length = length
        self.strict = strict
        self._check = check
        self._buffer = bytearray()
        self.in_sync = False
        self.counters = ParserCounters()

    def feed(self, data: bytes) -> list[F]:
        """Add bytes; return every frame completed by them, oldest first. Never raises.

        Args:
            data: Bytes as they came off the line, any length.
        """
        buffer = self._buffer
        buffer += data
        frames: list[F] = []
        n = self.length
        start = 0
        counters = self.counters
        while len(buffer) - start >= n:
            if buffer[start] != self.sync:
                if self.in_sync:
                    counters.sync_lost += 1
                    self.in_sync = False
                found = buffer.find(self.sync, start + 1)
                stop = len(buffer) if found < 0 else found
                counters.bytes_skipped += stop - start
                start = stop
                continue
            frame = self._checked(bytes(buffer[start : start + n]))
            if frame is not None:
                ends = len(buffer) - start == n
                if self.in_sync and (not self.strict or ends):
                    frames.append(frame)
                    counters.frames += 1
                    start += n
                    continue
                if ends:
                    break  # hunting: wait for the byte after it
                if buffer[start + n] == self.sync:
                    frames.append(frame)
                    counters.frames += 1
                    self.in_sync = True
                    start += n
                    continue
                counters.unconfirmed += 1
                self.in_sync = False
            elif self.in_sync:
                counters.bad_crc += 1
                self.in_sync = False
            counters.bytes_skipped += 1
            start += 1
        del buffer[:start]
        return frames

    def _checked(self, candidate: bytes) -> F | None:
        try:
            return self._check(candidate)
        except (ValueError, struct.error):
            # A check that refuses a field is treated like a bad CRC.
            return None
