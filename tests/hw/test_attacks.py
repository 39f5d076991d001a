"""The PC program and the leg boards against an adversary (issue: hardware safety).

Each attack of the review, replayed in virtual time (:mod:`biped.hw.virtual`) on both the
Python boards and the C firmware's core, asserting what the motors did (each board's PWM
and brake state at every sample, :attr:`VirtualBench.trace`) and what the PC reported.
The rule under test: a board never drives a motor on a stale, foreign or unverified
command, and a run reports ``completed`` only when it completed.
"""

from __future__ import annotations

import errno
import os
from pathlib import Path

import numpy as np
import pytest
from hw_support import planar6_walk

from biped.actuation.pid import DutyPID, load_gain_set
from biped.hw import datalog
from biped.hw.transport import TransportError, open_serial
from biped.hw.virtual import VirtualBench
from biped.robots.planar6 import firmware
from biped.robots.planar6.board_link import BoardIdentityError, StartPoseError
from biped.robots.planar6.emulator import Planar6Emulator
from biped.robots.planar6.latency import count_rad
from biped.robots.planar6.params import shipped_parameters as planar6_parameters
from biped.robots.planar6.program import ProgramConfig, RunResult, run_planar6
from biped.robots.planar6.protocol import STATUS_BOOTED, InfoFrame, UpFrame


def _bench(firmware_kind: str, baud: int = 9600, steps: int = 3) -> VirtualBench:
    walk = planar6_walk(steps)
    emulator = Planar6Emulator(baud, q0_rad=walk.q[0], firmware=firmware_kind, open_ptys=False)
    return VirtualBench(emulator)


def _walk(bench: VirtualBench, steps: int = 3, log: Path | None = None) -> RunResult:
    controller = DutyPID(load_gain_set("pid_II", planar6_parameters()))
    return run_planar6(
        bench.ports, planar6_walk(steps), controller, count_rad(), log_path=log, clock=bench.clock
    )


def _after(bench: VirtualBench, t_s: float) -> list[tuple[float, int, bool, bool]]:
    """(time, board, applied a command, driving) of every sample after ``t_s``."""
    return [(s.t_s, s.board, s.applied, s.driving) for s in bench.trace if s.t_s > t_s]


def test_a_garbage_backlog_never_plays_old_commands_back(firmware_kind: str) -> None:
    # 10 kB written toward the right board at 0.5 s: 10.4 s of line time at 9600 bit/s,
    # with the PC's commands queued behind it.
    bench = _bench(firmware_kind)
    bench.inject_down(0, bytes(range(256)) * 40, 0.5)
    result = _walk(bench)
    stopped = bench.t
    bench.clock.sleep(15.0)  # the backlog drains long after the PC has gone
    assert result.stop_reason == "board_watchdog" and "right-leg controller" in result.message
    right = [s for s in bench.trace if s.board == 0]
    trip = next(s.t_s for s in right if s.t_s > 0.5 and s.brake == 0b111)
    assert trip - 0.5 < 0.13  # its watchdog braked within 100 ms and a period or two
    # Braked from then on: nothing applied, nothing driven, ever again.
    assert not any(s.applied or s.driving for s in right if s.t_s >= trip)
    # The PC stopped on the board's report and dropped its own backlog before its stop
    # frames, so the left board took them at once and stayed braked.
    left_after = [s for s in bench.trace if s.board == 1 and s.t_s > stopped + 0.03]
    assert left_after and all(s.brake == 0b111 and not s.applied for s in left_after)
    assert bench.emulator.boards[1].counters.stops >= 1
    assert bench.emulator.boards[0].counters.watchdog_trips == 1


def test_a_stalled_pc_is_not_ridden_through(firmware_kind: str) -> None:
    for pause_s in (0.3, 2.0):
        bench = _bench(firmware_kind)
        bench.pause_pc(1.0, pause_s)
        result = _walk(bench)
        bench.clock.sleep(1.0)
        assert result.stop_reason == "stalled", result.message
        # The gap between two ticks: the pause and the tick it fell in.
        gap_ms = round(pause_s * 1e3) + 10
        assert f"stalled for {gap_ms} ms" in result.message
        assert f"stalled:{gap_ms}ms" in result.events
        # No command was applied after the stall began (but the last ones sent before it,
        # within two periods), and every motor was braked by the watchdog meanwhile.
        assert not any(applied for t, _, applied, _ in _after(bench, 1.0 + 0.03))
        assert not any(driving for t, _, _, driving in _after(bench, 1.0 + 0.12))


def test_swapped_duplicated_unknown_or_outdated_boards_are_refused(
    firmware_kind: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    bench = _bench(firmware_kind)
    controller = DutyPID(load_gain_set("pid_II", planar6_parameters()))
    walk = planar6_walk(2)
    with pytest.raises(BoardIdentityError, match="ports are in the wrong order") as caught:
        run_planar6(bench.ports[::-1], walk, controller, count_rad(), clock=bench.clock)
    assert str(caught.value).endswith("--port /dev/virtual0 --port /dev/virtual1")
    assert not any(s.applied or s.driving for s in bench.trace)  # no motor ever moved
    if firmware_kind != "python":
        return  # the boards' identities below are set on the Python boards
    # Two boards flashed for the same leg, a board this program does not know, and a
    # board of an older protocol: each refused in one line, before any command.
    for leg, expected in ((1, "both answer as the right-leg controller"), (7, "board 7, no")):
        other = _bench("python")
        other.emulator.boards[1].leg = leg  # type: ignore[union-attr]
        with pytest.raises(BoardIdentityError, match=expected):
            run_planar6(other.ports, walk, controller, count_rad(), clock=other.clock)
        assert not any(s.applied for s in other.trace)
    monkeypatch.setattr(firmware, "PROTOCOL_VERSION", 2)
    old = _bench("python")
    with pytest.raises(BoardIdentityError, match="protocol version 2, this program 3"):
        run_planar6(old.ports, walk, controller, count_rad(), clock=old.clock)
    assert not any(s.applied for s in old.trace)


def test_a_forged_reset_is_a_fault_and_a_real_one_is_taken(firmware_kind: str) -> None:
    # One info frame numbered 0 (what a rebooted board sends) injected in mid-run, and one
    # count frame with the BOOTED bit and counts 540 off: neither looks like a reboot.
    forged = {
        "info": InfoFrame(1, 3, 0, STATUS_BOOTED).encode(),
        # numbered where a rebooted board would start (a block on), but with no silence
        "info_new_block": InfoFrame(1, 3, 2 << 16, STATUS_BOOTED).encode(),
        "booted": UpFrame(0, STATUS_BOOTED, (540, 0, 0)).encode(),
    }
    for name, frame in forged.items():
        bench = _bench(firmware_kind, baud=115200)
        bench.inject_up(0, frame, 1.0051)
        result = _walk(bench)
        assert result.stop_reason == "board_fault", (name, result.message)
        assert result.counters["controller_resets"] == 0
        assert "right-leg controller" in result.message
    # A real reset (silent 65 ms, info frame 0, counts near zero) is taken and walked on.
    bench = _bench(firmware_kind, baud=115200)
    bench.reset_board(0, 1.0)
    result = _walk(bench)
    assert result.stop_reason == "completed", result.message
    assert result.counters["controller_resets"] == 1


def test_a_firmware_exception_brakes_that_board_and_is_reported(firmware_kind: str) -> None:
    bench = _bench(firmware_kind, baud=115200)
    board = bench.emulator.boards[1]
    original = board.sample

    def failing(pulses: np.ndarray, now_s: float) -> tuple[bytes, float] | None:
        if now_s > 0.8:
            raise ZeroDivisionError("a bug in the board program")
        return original(pulses, now_s)

    board.sample = failing  # type: ignore[method-assign]
    result = _walk(bench)
    assert result.stop_reason == "link_timeout" and "left-leg controller" in result.message
    assert "ZeroDivisionError" in bench.emulator.failures[1]
    assert not any(s.driving for s in bench.trace if s.board == 1 and s.t_s > 0.8)


def test_a_full_disk_stops_the_run_with_the_log_whole(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    log = tmp_path / "run.csv"
    real_write = os.write
    calls = {"n": 0}

    def write(fd: int, data: bytes | memoryview) -> int:
        # The disk fills at the 50th write: it stores part of it, then refuses.
        calls["n"] += 1
        if calls["n"] == 50:
            return real_write(fd, bytes(data)[: len(data) // 2])
        if calls["n"] > 50:
            raise OSError(errno.ENOSPC, "No space left on device")
        return real_write(fd, data)

    monkeypatch.setattr(datalog.os, "write", write)
    bench = _bench("python", baud=115200)
    config = ProgramConfig(flush_interval_s=1e-9)  # a write each row
    controller = DutyPID(load_gain_set("pid_II", planar6_parameters()))
    result = run_planar6(
        bench.ports, planar6_walk(3), controller, count_rad(), config, log, clock=bench.clock
    )
    monkeypatch.undo()
    bench.clock.sleep(0.05)
    assert result.stop_reason == "log_error" and "No space left" in result.message
    text = log.read_text()
    assert text.endswith("\n")  # cut back to the last whole row: nothing torn
    rows = [line for line in text.splitlines() if not line.startswith(("#", "tick"))]
    # Written whole: the header (one write) and 48 rows; the 49th row's write failed, and
    # the run stopped at that tick.
    assert len(rows) == 48 and result.ticks == 49
    assert all(len(r.split(",")) == len(rows[0].split(",")) for r in rows)
    assert all(b.pwm.brake == 0b111 for b in bench.emulator.boards)  # stopped safely


def test_a_second_program_on_the_same_port_is_refused() -> None:
    # Two PC programs on one board would both command it: the ports are opened exclusively.
    master, slave = os.openpty()
    try:
        path = os.ttyname(slave)
        first = open_serial(path, 9600)
        try:
            with pytest.raises(TransportError, match="another program"):
                open_serial(path, 9600)
        finally:
            first.close()
        open_serial(path, 9600).close()  # free again once the first has closed it
    finally:
        os.close(slave)
        os.close(master)


class _LoopedBack:
    """A line whose far end is wired back to its near end: it reads what it writes."""

    def __init__(self) -> None:
        self.pending = bytearray()

    @property
    def name(self) -> str:
        return "/dev/looped"

    def fileno(self) -> int:
        return -1

    def read(self) -> bytes:
        data = bytes(self.pending)
        self.pending.clear()
        return data

    def write(self, data: bytes) -> None:
        self.pending += data

    def discard_output(self) -> None:
        pass

    def close(self) -> None:
        pass


def test_a_looped_back_line_is_refused_and_never_read_as_a_board() -> None:
    bench = _bench("python")
    ports = [_LoopedBack(), bench.ports[1]]
    controller = DutyPID(load_gain_set("pid_II", planar6_parameters()))
    with pytest.raises(BoardIdentityError, match="echoes what the PC sends"):
        run_planar6(ports, planar6_walk(2), controller, count_rad(), clock=bench.clock)
    assert not any(s.applied for s in bench.trace)


def test_a_second_run_on_boards_driven_by_the_first_one_is_refused() -> None:
    # After a run the boards report WATCHDOG, not BOOTED: their counters count from a pose
    # the new run cannot know (a reset re-references them mid-run, and the legs sag while
    # braked), so it refuses to drive them, naming each joint's counts.
    bench = _bench("python", baud=115200)
    first = _walk(bench, steps=2)
    bench.clock.sleep(0.5)
    assert first.stop_reason == "completed"
    assert all(b.counters.watchdog_trips == 1 for b in bench.emulator.boards)
    refused_at_s = bench.t
    with pytest.raises(StartPoseError, match=r"right-leg controller has been driven") as caught:
        _walk(bench, steps=2)
    message = str(caught.value)
    assert "\n" not in message and "power the boards off and on" in message
    assert all(
        f"{joint} {count} counts" in message
        for joint, count in zip(("r_ankle", "r_knee", "r_hip"), caught.value.counts, strict=True)
    )
    bench.clock.sleep(0.2)
    # Nothing was commanded: every board stayed braked from the refusal on.
    after = _after(bench, refused_at_s)
    assert after and not any(applied or driving for _, _, applied, driving in after)
