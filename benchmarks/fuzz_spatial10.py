"""Fuzz spatial10's frame parser: the working tree's and git HEAD's, on the same streams.

``python benchmarks/fuzz_spatial10.py [--frames N] [--seed S] [--json] [--replays]``

Streams of random valid frames of every type (:mod:`biped.robots.spatial10.protocol`) are cut
into trials: two intact frames, one corruption, four intact frames, fed to a fresh
:class:`~biped.robots.spatial10.protocol.MessageParser` in random chunks of 1-64 bytes (what a
serial port's reads look like). The corruptions, one campaign each:

- ``clean``: none (the baseline: every frame out, nothing held back);
- ``bit_flips``: one frame with 1-3 bits flipped anywhere (sync, header, payload, CRCs);
- ``truncation``: one frame cut short (its head only; the next frame follows at once);
- ``false_sync``: 1-12 random bytes, each a sync byte 0xC3 with probability 1/2;
- ``fake_header``: a 5-byte header with a valid CRC-8 and no frame behind it: half of them
  with a random type and length (<= 200), half with a known type and the one length it
  can have (the hardest for the parser: it must wait for the payload, or see past it);
- ``foreign``: 1-4 planar6 frames (:mod:`biped.robots.planar6.protocol`, sync 0xA5 or 0x5A), or
  bytes
  starting with 0xA5/0x5A when those cannot be imported;
- ``splice``: the head of one frame joined to the tail of another (a concatenation of two
  broken frames).

Counted, per campaign and parser:

- ``crc_fail_accepted``: frames returned whose bytes (header CRC-8 and CRC-16 included)
  are nowhere in the stream fed: a frame accepted although its CRC failed (must be 0);
- ``false_accepted``: frames returned that were not sent intact (cut from corrupted or
  foreign bytes and passing both CRCs by chance), also per corruption;
- ``lost``: intact frames not returned;
- ``resync`` [bytes]: from the end of the corruption to the start of the first intact
  frame after it that is returned (0: the frame right behind it comes out); ``never``:
  trials where none of the four comes out;
- ``hold_back`` [bytes]: for each returned intact frame, the bytes fed after the chunk that
  completed it before it came out (0 when it comes out with the chunk holding its last
  byte), mean and max; and ``held``, how many frames were held back at all.

After the campaigns, the exact hold-back behind one fake header (fed one byte at a time):
for each announced length, the bytes of valid frames delayed.

Then the keyed CRC (protocol version 2): ``--frames`` / 4 PC frames of random types (HELLO
and STOP aside, which any master takes with the plain CRC), each keyed to a random session,
fed to a master's parser keyed to another random session: how many it takes (by chance,
about 2^-16 each), and, as the control, how many of the same frames it takes keyed to its
own session (all). ``--replays`` also prints the replays of
:mod:`biped.robots.spatial10.attacks` (a recorded 2-step walk played back after a reset, a
power cycle, to a fresh emulator and into a new session, at 115200 and 9600 bit/s).

The HEAD parser is ``git show HEAD:src/biped/robots/spatial10/protocol.py`` loaded as a module
(skipped, with a note, outside a git checkout). Its ``crc16`` is swapped for
:func:`binascii.crc_hqx`, the same CRC in C (checked equal first), so that both parsers run
at the same speed; no count depends on it.
"""

from __future__ import annotations

import argparse
import binascii
import bisect
import json
import random
import struct
import subprocess
import sys
import time
import types
from collections.abc import Callable
from pathlib import Path
from typing import Any

from biped.robots.planar6.protocol import crc8
from biped.robots.spatial10 import protocol as current

ROOT = Path(__file__).resolve().parents[1]
SYNC = 0xC3
PRE, POST = 2, 4  # intact frames before and after each corruption
CHUNK_MAX = 64  # bytes of the largest read
PAD = 207 + CHUNK_MAX  # idle bytes after each trial: the longest frame and one read
CAMPAIGNS = (
    "clean",
    "bit_flips",
    "truncation",
    "false_sync",
    "fake_header",
    "foreign",
    "splice",
)

# Payload lengths of each type (docs/protocol.md); COM and ARC: 3 + 4 × count, count 1-48.
_FIXED = {0x01: 23, 0x02: 18, 0x05: 0, 0x06: 0, 0x07: 2, 0x08: 4, 0x81: 3, 0x82: 26, 0x84: 17}
_KNOTS = (0x03, 0x04)


def load_head_protocol() -> types.ModuleType | None:
    """The spatial10 protocol module as of git HEAD, or None when git cannot give it."""
    try:
        source = subprocess.run(
            ["git", "show", "HEAD:src/biped/robots/spatial10/protocol.py"],
            cwd=ROOT,
            check=True,
            capture_output=True,
            text=True,
        ).stdout
    except (OSError, subprocess.CalledProcessError):
        return None
    module = types.ModuleType("spatial10_protocol_head")
    module.__dict__["__file__"] = "HEAD:src/biped/robots/spatial10/protocol.py"
    sys.modules[module.__name__] = module  # dataclasses look their module up
    exec(compile(source, module.__dict__["__file__"], "exec"), module.__dict__)
    probe = random.Random(7)
    slow = module.__dict__["crc16"]
    for _ in range(200):
        data = probe.randbytes(probe.randrange(0, 210))
        if slow(data) != binascii.crc_hqx(data, 0xFFFF):
            return module  # keep its own CRC (never seen: crc_hqx is CRC-16/CCITT-FALSE)
    module.__dict__["crc16"] = lambda data, initial=0xFFFF: binascii.crc_hqx(data, initial)
    return module


def _frame(kind: int, seq: int, payload: bytes) -> bytes:
    head = bytes((SYNC, kind, seq, len(payload)))
    body = head + bytes((crc8(head),)) + payload
    return body + struct.pack("<H", binascii.crc_hqx(body, 0xFFFF))


def random_frame(rng: random.Random, seq: int) -> bytes:
    """A valid frame of a random type with a random payload of its length.

    Args:
        rng: Random source.
        seq: Its sequence number.
    """
    kind = rng.choice((*_FIXED, *_KNOTS))
    if kind in _KNOTS:
        count = rng.randint(1, 48)
        payload = struct.pack("<HB", rng.randrange(1000), count) + rng.randbytes(4 * count)
    else:
        payload = rng.randbytes(_FIXED[kind])
    return _frame(kind, seq & 0xFF, payload)


def fake_header(rng: random.Random) -> bytes:
    """Five bytes that pass as a frame header: sync, type, seq, length, valid CRC-8.

    Args:
        rng: Random source.
    """
    if rng.random() < 0.5:
        kind, length = rng.randrange(256), rng.randint(0, 200)
    else:
        kind = rng.choice((*_FIXED, *_KNOTS))
        length = 3 + 4 * rng.randint(1, 48) if kind in _KNOTS else _FIXED[kind]
    head = bytes((SYNC, kind, rng.randrange(256), length))
    return head + bytes((crc8(head),))


def _foreign_maker() -> Callable[[random.Random], bytes]:
    """planar6 frames of either direction, whichever signature its frames have now."""
    try:
        from biped.robots.planar6 import protocol

        def up(rng: random.Random) -> bytes:
            status = rng.choice((0, 1, 2, 4, 5, 8, 9, 12))  # never BOOTED | WATCHDOG
            counts = tuple(rng.randint(-32768, 32767) for _ in range(3))
            try:
                frame = protocol.UpFrame(rng.randrange(16), status, counts)  # type: ignore[call-arg]
            except TypeError:  # protocol 2: a leg id keys the CRC
                frame = protocol.UpFrame(rng.randrange(16), status, counts, rng.choice((1, 2)))
            return bytes(frame.encode())

        def down(rng: random.Random) -> bytes:
            levels = tuple(rng.randrange(256) for _ in range(3))
            try:
                frame = protocol.DownFrame(rng.randrange(16), rng.randrange(8), levels)  # type: ignore[call-arg]
            except TypeError:  # protocol 2: answers a 16-bit frame number, leg-keyed
                frame = protocol.DownFrame(rng.randrange(65536), rng.randrange(8), levels, 1)
            return bytes(frame.encode())

        def planar6(rng: random.Random) -> bytes:
            return up(rng) if rng.random() < 0.5 else down(rng)

        probe = random.Random(0)
        for _ in range(20):
            planar6(probe)
        return planar6
    except Exception:  # the planar6 frames are changing under us: look-alike bytes

        def lookalike(rng: random.Random) -> bytes:
            return bytes((rng.choice((0xA5, 0x5A)),)) + rng.randbytes(rng.choice((5, 6, 8)))

        return lookalike


def corruption(
    campaign: str, rng: random.Random, seq: int, foreign: Callable[[random.Random], bytes]
) -> tuple[bytes, list[bytes]]:
    """The bytes of one corruption of a campaign, and the frames it spoiled.

    Args:
        campaign: One of :data:`CAMPAIGNS`.
        rng: Random source.
        seq: Sequence number for a frame it spoils.
        foreign: Maker of one foreign frame.
    """
    if campaign == "clean":
        return b"", []
    if campaign == "bit_flips":
        original = random_frame(rng, seq)
        frame = bytearray(original)
        for bit in rng.sample(range(8 * len(frame)), rng.randint(1, 3)):
            frame[bit // 8] ^= 1 << (bit % 8)
        return bytes(frame), [original]
    if campaign == "truncation":
        frame = random_frame(rng, seq)
        return frame[: rng.randrange(1, len(frame))], [frame]
    if campaign == "false_sync":
        n = rng.randint(1, 12)
        return bytes(SYNC if rng.random() < 0.5 else rng.randrange(256) for _ in range(n)), []
    if campaign == "fake_header":
        return fake_header(rng), []
    if campaign == "foreign":
        return b"".join(foreign(rng) for _ in range(rng.randint(1, 4))), []
    if campaign == "splice":
        a, b = random_frame(rng, seq), random_frame(rng, seq + 1)
        # a[:1] + b[1:] (or any cut inside a prefix the two share) is b again: "restored".
        return a[: rng.randrange(1, len(a))] + b[rng.randrange(1, len(b)) :], [a, b]
    raise ValueError(campaign)


def _chunks(rng: random.Random, n: int) -> list[int]:
    """Chunk ends: cumulative read sizes of 1-64 bytes up to n."""
    ends, at = [], 0
    bits = CHUNK_MAX.bit_length() - 1  # CHUNK_MAX is a power of two
    while at < n:
        at = min(n, at + rng.getrandbits(bits) + 1)
        ends.append(at)
    return ends


class Tally:
    """The counts of one campaign for one parser."""

    def __init__(self) -> None:
        self.trials = self.frames = self.corruptions = 0
        self.crc_fail_accepted = self.false_accepted = self.restored = self.lost = 0
        self.resync: list[int] = []
        self.never = 0
        self.hold: list[int] = []

    def as_dict(self) -> dict[str, Any]:
        """The figures."""
        return {
            "trials": self.trials,
            "frames": self.frames,
            "corruptions": self.corruptions,
            "crc_fail_accepted": self.crc_fail_accepted,
            "false_accepted": self.false_accepted,
            "false_per_corruption": self.false_accepted / max(self.corruptions, 1),
            "restored": self.restored,
            "lost": self.lost,
            "resync_mean_bytes": sum(self.resync) / max(len(self.resync), 1),
            "resync_max_bytes": max(self.resync, default=0),
            "never_resynced": self.never,
            "hold_back_mean_bytes": sum(self.hold) / max(len(self.hold), 1),
            "hold_back_max_bytes": max(self.hold, default=0),
            "held": sum(1 for h in self.hold if h),
        }


Key = tuple[int, int, bytes]


def _key(frame: bytes) -> Key:
    return frame[1], frame[2], frame[5:-2]


def run_trial(parser_cls: Callable[[], Any], stream: bytes, chunk_ends: list[int]) -> list[Any]:
    """Feed a stream in chunks; each frame out, with the bytes fed when it came out.

    Args:
        parser_cls: Builds a fresh parser.
        stream: The bytes.
        chunk_ends: Cumulative chunk ends.
    """
    parser = parser_cls()
    out: list[Any] = []
    begin = 0
    for end in chunk_ends:
        for frame in parser.feed(stream[begin:end]):
            out.append((frame, end))
        begin = end
    return out


def tally_trial(
    tally: Tally,
    out: list[Any],
    stream: bytes,
    chunk_ends: list[int],
    frames: list[tuple[bytes, int]],
    spoiled: list[bytes],
    corruption_end: int,
) -> None:
    """Count one trial's outcome.

    Args:
        tally: Where to count.
        out: The parser's output: (frame, bytes fed when it came out).
        stream: The bytes fed.
        chunk_ends: Cumulative chunk ends.
        frames: The intact frames and their start offsets, in order.
        spoiled: The frames the corruption spoiled, as they were.
        corruption_end: Offset just after the corruption.
    """
    index = {_key(frame): i for i, (frame, _) in enumerate(frames)}
    restored = {_key(frame) for frame in spoiled}
    seen: set[int] = set()
    for frame, fed in out:
        key = (frame.kind, frame.seq, frame.payload)
        i = index.get(key)
        if i is None:
            if frame.encode() not in stream:
                tally.crc_fail_accepted += 1  # its CRC bytes are not what the line carried
            elif key in restored:
                tally.restored += 1
            else:
                tally.false_accepted += 1
            continue
        seen.add(i)
        sent, start = frames[i]
        completed = chunk_ends[bisect.bisect_left(chunk_ends, start + len(sent))]
        tally.hold.append(fed - completed)
    tally.lost += len(frames) - len(seen)
    post = [i for i in range(PRE, len(frames)) if i in seen]
    if post:
        tally.resync.append(frames[post[0]][1] - corruption_end)
    else:
        tally.never += 1


def fake_header_sweep(parser_cls: Callable[[], Any]) -> dict[str, int]:
    """Exact hold-back behind one fake header, fed one byte at a time [bytes].

    For the worst announced length of each known type (and 200 for any type), a fake header
    is followed by valid 9-byte KEEPALIVE frames; the bytes that arrive after each of them
    before it comes out, worst over the frames.

    Args:
        parser_cls: Builds a fresh parser.
    """
    cases = {"any type, length 200": (0x7E, 200)}
    cases |= {f"type 0x{k:02X}, length {n}": (k, n) for k, n in _FIXED.items()}
    cases |= {f"type 0x{k:02X}, length 195": (k, 195) for k in _KNOTS}
    result = {}
    for name, (kind, length) in cases.items():
        head = bytes((SYNC, kind, 0x30, length))
        fake = head + bytes((crc8(head),))
        # Sequence numbers 48: a COM/ARC fake header's count byte then agrees (worst case).
        frames = [_frame(0x07, 48, struct.pack("<H", i)) for i in range(30)]
        stream = fake + b"".join(frames)
        ends, at = [], len(fake)
        for frame in frames:
            at += len(frame)
            ends.append(at)
        parser = parser_cls()
        worst, got = 0, 0
        for fed in range(1, len(stream) + 1):
            for _ in parser.feed(stream[fed - 1 : fed]):
                worst = max(worst, fed - ends[got])
                got += 1
        result[name] = worst if got == len(frames) else -1  # -1: frames lost
    return result


def fuzz(frames_wanted: int, seed: int, parsers: dict[str, Callable[[], Any]]) -> dict[str, Any]:
    """Run every campaign on every parser; the tallies by parser and campaign.

    Args:
        frames_wanted: Frames to generate in all (intact, spoiled and foreign).
        seed: Random seed.
        parsers: Parser factories by name.
    """
    rng = random.Random(seed)
    foreign = _foreign_maker()
    tallies = {name: {c: Tally() for c in CAMPAIGNS} for name in parsers}
    # Every campaign's trials carry PRE + POST intact frames and (but clean) one corruption.
    per_round = (PRE + POST + 1) * len(CAMPAIGNS) - 1
    trials = max(1, -(-frames_wanted // per_round))
    seq = 0
    for campaign in CAMPAIGNS:
        for _ in range(trials):
            frames: list[tuple[bytes, int]] = []
            parts: list[bytes] = []
            at = corruption_end = 0
            spoiled: list[bytes] = []
            for i in range(PRE + POST):
                if i == PRE:
                    # Spoiled frames are numbered apart from the intact ones (+128), so that
                    # one put back whole by chance is never taken for an intact frame.
                    bad, spoiled = corruption(campaign, rng, seq + 128, foreign)
                    parts.append(bad)
                    at += len(bad)
                    corruption_end = at
                frame = random_frame(rng, seq)
                seq += 1
                frames.append((frame, at))
                parts.append(frame)
                at += len(frame)
            # Then a line that idles (zeros, no sync byte) as long as the longest frame, so
            # that a parser waiting on a false length lets go of what it holds.
            parts.append(bytes(PAD))
            stream = b"".join(parts)
            chunk_ends = _chunks(rng, len(stream))
            for name, parser_cls in parsers.items():
                tally = tallies[name][campaign]
                tally.trials += 1
                tally.frames += PRE + POST + (campaign != "clean")
                tally.corruptions += campaign != "clean"
                out = run_trial(parser_cls, stream, chunk_ends)
                tally_trial(tally, out, stream, chunk_ends, frames, spoiled, corruption_end)
    return {
        name: {c: t.as_dict() for c, t in by_campaign.items()}
        for name, by_campaign in tallies.items()
    }


def keyed_campaign(frames_wanted: int, seed: int) -> dict[str, int]:
    """PC frames keyed to one session, fed to a parser keyed to another, and to its own.

    Args:
        frames_wanted: Frames.
        seed: Random seed.
    """
    rng = random.Random(seed)
    kinds = [k for k in (0x01, 0x02, 0x03, 0x04, 0x05, 0x07) if k not in current.OPEN_KINDS]
    other = current.MessageParser(keyed=True)
    own = current.MessageParser(keyed=True)
    taken_other = taken_own = 0
    for i in range(frames_wanted):
        kind = rng.choice(kinds)
        if kind in _KNOTS:
            count = rng.randint(1, 48)
            payload = struct.pack("<HB", rng.randrange(1000), count) + rng.randbytes(4 * count)
        else:
            payload = rng.randbytes(_FIXED[kind])
        key = rng.randbytes(16)
        other.key = rng.randbytes(16)
        own.key = key
        raw = current.MessageFrame(kind, i & 0xFF, payload).encode(key)
        taken_other += len(other.feed(raw))
        taken_own += len(own.feed(raw))
    return {"frames": frames_wanted, "taken_other_session": taken_other, "taken_own": taken_own}


def replays() -> list[dict[str, Any]]:
    """The replays of :mod:`biped.robots.spatial10.attacks`, at 115200 and 9600 bit/s."""
    from biped.robots.spatial10 import Spatial10Params
    from biped.robots.spatial10.attacks import REPLAYS, replay
    from biped.robots.spatial10.gait import Spatial10GaitParams, plan_walk

    gait = Spatial10GaitParams.load(
        steps=2, step_period_s=0.6, double_support_s=0.2, hold_s=0.2, n_preview=300
    )
    walk = plan_walk(Spatial10Params.load(), gait)
    rows = []
    for baud in (115200, 9600):
        for kind in REPLAYS:
            result = replay(kind, walk, baud)
            rows.append({"baud": baud, **result.__dict__})
    return rows


def _print(results: dict[str, Any], sweeps: dict[str, dict[str, int]], elapsed: float) -> None:
    for name, by_campaign in results.items():
        total = sum(t["frames"] for t in by_campaign.values())
        print(f"== parser: {name} ({total:,} frames)")
        head = (
            f"{'campaign':12s} {'frames':>9s} {'crc_fail':>8s} {'false':>6s} {'false/c':>8s} "
            f"{'restored':>8s} {'lost':>7s} {'resync':>7s} {'max':>5s} {'never':>6s} "
            f"{'hold':>7s} {'max':>5s} {'held':>7s}"
        )
        print(head)
        for campaign, t in by_campaign.items():
            print(
                f"{campaign:12s} {t['frames']:9d} {t['crc_fail_accepted']:8d} "
                f"{t['false_accepted']:6d} {t['false_per_corruption']:8.2g} {t['restored']:8d} "
                f"{t['lost']:7d} "
                f"{t['resync_mean_bytes']:7.2f} {t['resync_max_bytes']:5d} "
                f"{t['never_resynced']:6d} {t['hold_back_mean_bytes']:7.2f} "
                f"{t['hold_back_max_bytes']:5d} {t['held']:7d}"
            )
    print("== hold-back behind one fake header, byte by byte [bytes of valid frames delayed]")
    names = list(sweeps)
    print(f"{'fake header':26s} " + " ".join(f"{n:>8s}" for n in names))
    for case in next(iter(sweeps.values())):
        print(f"{case:26s} " + " ".join(f"{sweeps[n][case]:8d}" for n in names))
    print(f"({elapsed:.1f} s)")


def main(argv: list[str] | None = None) -> int:
    """Fuzz the parsers and print the counts.

    Args:
        argv: Command-line arguments (``sys.argv[1:]`` when None).
    """
    options = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    options.add_argument("--frames", type=int, default=1_000_000, help="frames in all")
    options.add_argument("--seed", type=int, default=1)
    options.add_argument("--json", action="store_true", help="print JSON")
    options.add_argument("--replays", action="store_true", help="also replay recorded walks")
    args = options.parse_args(argv)
    parsers: dict[str, Callable[[], Any]] = {"current": current.MessageParser}
    head = load_head_protocol()
    if head is None:
        print("note: git HEAD's parser cannot be loaded (not a git checkout?)", file=sys.stderr)
    else:
        parsers["HEAD"] = head.MessageParser
    begin = time.monotonic()
    results = fuzz(args.frames, args.seed, parsers)
    sweeps = {name: fake_header_sweep(cls) for name, cls in parsers.items()}
    keyed = keyed_campaign(max(1, args.frames // 4), args.seed)
    played = replays() if args.replays else []
    elapsed = time.monotonic() - begin
    if args.json:
        everything = {"campaigns": results, "fake_header_hold_back": sweeps, "keyed": keyed}
        print(json.dumps(everything | ({"replays": played} if played else {}), indent=2))
    else:
        _print(results, sweeps, elapsed)
        print(
            f"== keyed CRC: {keyed['frames']:,} PC frames of another session, "
            f"{keyed['taken_other_session']} taken; of their own, {keyed['taken_own']:,} taken"
        )
        for row in played:
            print(
                f"replay {row['replay']:17s} at {row['baud']:6d} bit/s: {row['commands']} "
                f"commands applied, {row['samples']} samples walked, done {row['done']} "
                f"(the recorded run walked {row['recorded_samples']})"
            )
    bad = sum(t["crc_fail_accepted"] for c in results.values() for t in c.values())
    bad += sum(row["commands"] + row["samples"] for row in played)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
