"""Fuzz planar6's two frame parsers, protocol versions 1 and 2 (before) against 3 (now).

    python benchmarks/fuzz_planar6.py [--frames N] [--only up|down] [--versions 1,2,3]

For each parser (the PC's up parser, a board's down parser) and each protocol, N frames
(default 1,000,000 per parser) go through four kinds of stream, fed as the PC or a board
reads them, a period at a time:

- corrupted: each frame with 1-8 random bits flipped anywhere, then an intact frame;
- truncated: each frame cut at a random byte (the rest lost), then an intact frame;
- lost_last: each frame without its last byte, then an intact frame;
- foreign: only frames of the other direction (a looped-back line, a crossed cable);
- garbage: 1-40 random bytes (a third of them sync bytes), then intact frames.

Counted: frames accepted that were never sent intact and whose CRC fails by a reference
computation (must be 0), false frames (accepted, never sent) per corrupted, truncated and
foreign frame, and the resynchronisation distance after garbage (bytes from the end of the
garbage to the end of the first frame taken again). Versions 1 and 2 are read from git (the
last commit with each) into temporary modules.
"""

from __future__ import annotations

import argparse
import importlib.util
import random
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from types import ModuleType
from typing import Any

from biped.robots.planar6 import protocol as now

# Where each earlier version's frames were last defined: (revision, path).
BEFORE = {
    1: ("47e086b", "src/biped/hw/protocol.py"),
    2: ("9e1e9c0", "src/biped/robots/planar6/protocol.py"),
}
ROOT = Path(__file__).resolve().parents[1]


def _load(version: int) -> ModuleType:
    if version == now.PROTOCOL_VERSION:
        return now
    rev, file = BEFORE[version]
    source = subprocess.run(
        ["git", "-C", str(ROOT), "show", f"{rev}:{file}"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    name = f"protocol_v{version}"
    path = Path(tempfile.mkdtemp()) / f"{name}.py"
    path.write_text(source)
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


class _Proto:
    """What the fuzzer needs of one protocol version and direction."""

    def __init__(self, version: int, direction: str, module: ModuleType) -> None:
        self.version, self.direction, self.m = version, direction, module
        self.counter = 100  # a board's frame counter (v2 down parser)

    def parser(self) -> Any:
        m = self.m
        if self.direction == "up":
            return m.up_parser()
        if self.version == 1:
            return m.down_parser()
        return m.down_parser(m.LEG_RIGHT, lambda: self.counter)

    def frame(self, rng: random.Random) -> bytes:
        m = self.m
        if self.direction == "up":
            counts = (rng.randrange(-32768, 32768), rng.randrange(-900, 900), rng.randrange(256))
            return m.UpFrame(rng.randrange(16), rng.choice((0, 1, 4, 8)), counts).encode()
        levels = (rng.randrange(256), rng.randrange(256), rng.randrange(256))
        if self.version == 1:
            return m.DownFrame(rng.randrange(16), 0, levels).encode()
        age = rng.randrange(1, 3)  # a fresh command on this board
        return m.DownFrame((self.counter - age) % 65536, 0, levels, m.LEG_RIGHT).encode()

    def foreign(self, rng: random.Random) -> bytes:
        other = _Proto(self.version, "down" if self.direction == "up" else "up", self.m)
        return other.frame(rng)

    @property
    def crc_bytes(self) -> int:
        """Length of the frame's CRC [bytes]."""
        return 2 if self.direction == "down" and self.version >= 2 else 1

    def crc_ok(self, raw: bytes) -> bool:
        """Whether accepted bytes pass their CRC, recomputed here from the definition."""
        if self.direction == "up" or self.version == 1:
            return _crc(raw[:-1], 8, 0x2F, 0xFF) == raw[-1]
        m = self.m
        return m.check_down(raw, m.LEG_RIGHT, self.counter) is not None or (
            m.check_down(raw, 0, 0) is not None
        )


def _crc(data: bytes, width: int, polynomial: int, initial: int) -> int:
    top, mask = 1 << (width - 1), (1 << width) - 1
    crc = initial
    for byte in data:
        crc ^= byte << (width - 8)
        for _ in range(8):
            crc = ((crc << 1) ^ polynomial) & mask if crc & top else (crc << 1) & mask
    return crc


def _fuzz(proto: _Proto, frames: int, seed: int) -> dict[str, float]:
    rng = random.Random(seed)
    share = frames // 4
    result: dict[str, float] = {}
    for kind in ("corrupted", "truncated", "lost_last", "foreign", "garbage"):
        parser = proto.parser()
        sent: set[bytes] = set()
        bodies: set[bytes] = set()  # the first bytes of every frame put on the line
        false = bad_crc = made_up = 0
        distances: list[int] = []
        for _ in range(share):
            good = proto.frame(rng)
            sent.add(good)
            if kind == "corrupted":
                bad = bytearray(proto.frame(rng))
                for _ in range(rng.randrange(1, 9)):
                    bad[rng.randrange(len(bad))] ^= 1 << rng.randrange(8)
                chunks = [bytes(bad), good]
            elif kind in ("truncated", "lost_last"):
                whole = proto.frame(rng)
                bodies.add(whole[: -proto.crc_bytes])
                cut = rng.randrange(1, len(whole)) if kind == "truncated" else len(whole) - 1
                chunks = [whole[:cut], good]
            elif kind == "foreign":
                chunks = [proto.foreign(rng)]
            else:
                garbage = bytes(
                    rng.choice((proto.m.UP_SYNC if proto.direction == "up" else proto.m.DOWN_SYNC,))
                    if rng.random() < 1 / 3
                    else rng.randrange(256)
                    for _ in range(rng.randrange(1, 41))
                )
                chunks = [garbage, good, proto.frame(rng), proto.frame(rng)]
            taken = 0
            fed = 0
            for chunk in chunks:
                fed += len(chunk)
                for frame in parser.feed(chunk):
                    raw = frame.encode()
                    if raw not in sent and not any(raw == c for c in chunks):
                        false += 1
                        bad_crc += not proto.crc_ok(raw)
                        made_up += raw[: -proto.crc_bytes] not in bodies
                    elif kind == "garbage" and not taken:
                        taken = fed - len(chunks[0])
                if kind == "garbage":
                    sent.update(chunks[1:])
            if kind == "garbage" and taken:
                distances.append(taken)
        result[f"{kind}_false"] = false
        result[f"{kind}_bad_crc_accepted"] = bad_crc
        # False frames whose content (all but the CRC's bytes) no sender ever sent: the
        # rest are a frame that lost its last byte, read with the next frame's sync.
        result[f"{kind}_made_up"] = made_up
        if kind == "garbage":
            result["resync_mean_bytes"] = sum(distances) / max(len(distances), 1)
            result["resync_max_bytes"] = max(distances, default=0)
            result["resync_missing"] = share - len(distances)
    result["frames"] = 4 * share  # per kind: frames / 4 (lost_last is on top)
    return result


def main(argv: list[str] | None = None) -> dict[str, dict[str, float]]:
    """Fuzz both parsers of both versions; print a table and return the figures.

    Args:
        argv: Command-line arguments (``--frames``, ``--only``, ``--versions``, ``--seed``).
    """
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=1_000_000, help="frames per parser")
    parser.add_argument("--only", choices=("up", "down"), help="one parser only")
    parser.add_argument("--versions", default="1,2,3", help="protocol versions, e.g. 2,3")
    parser.add_argument("--seed", type=int, default=7, help="seed of the random streams")
    args = parser.parse_args(argv)
    modules = {int(v): _load(int(v)) for v in args.versions.split(",")}
    out: dict[str, dict[str, float]] = {}
    for direction in ("up", "down") if args.only is None else (args.only,):
        for version, module in modules.items():
            begin = time.monotonic()
            figures = _fuzz(_Proto(version, direction, module), args.frames, seed=args.seed)
            figures["seconds"] = time.monotonic() - begin
            out[f"{direction} v{version}"] = figures
            n = figures["frames"] / 4
            print(
                f"{direction:4s} parser v{version}: {int(figures['frames']):,} frames; "
                f"bad CRC accepted {int(sum(v for k, v in figures.items() if 'bad_crc' in k))}; "
                f"false per corrupted {figures['corrupted_false'] / n:.2e}, "
                f"per truncated {figures['truncated_false'] / n:.2e} "
                f"({int(figures['truncated_false'])}), "
                f"per lost last byte {figures['lost_last_false'] / n:.2e}, "
                f"per foreign {figures['foreign_false'] / n:.2e}; made-up content "
                f"{int(sum(v for k, v in figures.items() if 'made_up' in k))}; "
                f"resync mean {figures['resync_mean_bytes']:.1f} B, "
                f"max {figures['resync_max_bytes']} B ({figures['seconds']:.0f} s)",
                flush=True,
            )
    return out


if __name__ == "__main__":
    sys.exit(0 if main() else 1)
