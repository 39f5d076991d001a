"""Benchmark: planar6's control tick (read, control six joints, write) and the loop's jitter.

The tick is what :func:`biped.robots.planar6.program.run_planar6` does between its deadline and
its writes: read both links, parse the up frames, step the chapter-6 PID on six joints,
build and write two down frames. It runs here over two pty pairs whose far ends are read by
this process (so nothing blocks), fed by pre-built frames. Target (issue): p99 <= 1 ms, a
tenth of the 10 ms period.

The jitter is the lateness of each tick's start after its absolute deadline, measured by
the same :class:`biped.robots.planar6.program.DeadlineClock` the program uses, over 2 s at
100 Hz. It reports; it asserts nothing (a loaded machine changes it).
"""

from __future__ import annotations

import os
import time

import numpy as np

from biped.actuation.pid import DutyPID, load_gain_set
from biped.hw.datalog import RunLog
from biped.hw.transport import open_pty
from biped.robots.planar6.params import shipped_parameters as planar6_parameters
from biped.robots.planar6.program import DeadlineClock
from biped.robots.planar6.protocol import (
    LEG_LEFT,
    LEG_RIGHT,
    DownFrame,
    UpFrame,
    duty_levels,
    up_parser,
)


def _tick_times(ticks: int) -> np.ndarray:
    links = [open_pty(f"board {i}") for i in range(2)]
    try:
        # Far ends: the slave descriptors, raw; the "board" writes frames into them.
        boards = [slave for _, _, slave in links]
        pcs = [transport for transport, _, _ in links]
        parsers = [up_parser() for _ in links]
        controller = DutyPID(load_gain_set("pid_II", planar6_parameters()))
        count_rad = np.full(6, 2 * np.pi / (500 * 19.5))
        q_ref, dq_ref = np.full(6, 0.1), np.zeros(6)
        log = RunLog(None, [f"c{i}" for i in range(22)])
        times = np.empty(ticks)
        last = [(0, 0, 0), (0, 0, 0)]  # a hunting parser takes the first frame a tick late
        for k in range(ticks):
            for fd in boards:
                os.write(fd, UpFrame(k % 16, 0, (k, -k, 2 * k)).encode())
            begin = time.perf_counter()
            counts: list[int] = []
            for i, (pc, parser) in enumerate(zip(pcs, parsers, strict=True)):
                for frame in parser.feed(pc.read()):
                    if isinstance(frame, UpFrame):
                        last[i] = frame.counts
                counts.extend(last[i])
            q = np.asarray(counts, dtype=float) * count_rad
            duties = controller.step(q_ref, dq_ref, q)
            for i, (pc, leg) in enumerate(zip(pcs, (LEG_RIGHT, LEG_LEFT), strict=True)):
                levels = duty_levels(list(duties[3 * i : 3 * i + 3]))
                pc.write(DownFrame(k, 0, levels, leg).encode())
            times[k] = time.perf_counter() - begin
            log.row([k, *q, *duties, *q_ref, 0.0, 0.0, 0.0])
            for fd in boards:
                os.read(fd, 64)  # drain what the PC wrote
        return times
    finally:
        for transport, _, slave in links:
            transport.close()
            os.close(slave)


def _jitter(seconds: float, period_s: float = 0.01) -> np.ndarray:
    clock = DeadlineClock(period_s, time.monotonic() + period_s)
    late = []
    while True:
        k, lateness = clock.wait()
        if k * period_s >= seconds:
            break
        late.append(lateness)
    return np.array(late)


def main() -> dict[str, float]:
    """Time 5000 ticks and 2 s of the 100 Hz loop; print and return the figures."""
    ticks = _tick_times(5000)[100:]  # without the warm-up
    late = _jitter(2.0)
    figures = {
        "tick_p50_ms": float(np.percentile(ticks, 50) * 1e3),
        "tick_p99_ms": float(np.percentile(ticks, 99) * 1e3),
        "tick_max_ms": float(ticks.max() * 1e3),
        "jitter_p50_ms": float(np.percentile(late, 50) * 1e3),
        "jitter_p99_ms": float(np.percentile(late, 99) * 1e3),
        "jitter_max_ms": float(late.max() * 1e3),
    }
    print(
        f"control tick (read 2 links, PID on 6 joints, write 2 frames): "
        f"p50 {figures['tick_p50_ms']:.3f} ms, p99 {figures['tick_p99_ms']:.3f} ms "
        f"(target <= 1 ms), max {figures['tick_max_ms']:.3f} ms"
    )
    print(
        f"100 Hz loop on absolute deadlines, lateness of the tick start: "
        f"p50 {figures['jitter_p50_ms']:.3f} ms, p99 {figures['jitter_p99_ms']:.3f} ms, "
        f"max {figures['jitter_max_ms']:.3f} ms"
    )
    return figures


if __name__ == "__main__":
    main()
