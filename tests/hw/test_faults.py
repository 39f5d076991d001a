"""Each injected fault is detected, counted and logged; the loop holds or stops safely."""

from __future__ import annotations

import csv
import time
from collections.abc import Callable
from pathlib import Path

import pytest
from hw_support import max_error_deg, planar6_walk

from biped.actuation.pid import DutyPID, load_gain_set
from biped.hw.control_program import ProgramConfig, RunResult, run_planar6
from biped.hw.emulator import Planar6Emulator
from biped.hw.faults import FaultPlan, FaultyTransport
from biped.hw.latency import count_rad
from biped.hw.transport import Transport, open_serial

BAUD = 115200


def _run(
    steps: int,
    pc_plans: tuple[FaultPlan | None, FaultPlan | None],
    log: Path,
    setup: Callable[[Planar6Emulator], None] = lambda e: None,
    config: ProgramConfig | None = None,
) -> tuple[RunResult, Planar6Emulator, list[Transport]]:
    walk = planar6_walk(steps)
    emulator = Planar6Emulator(baud=BAUD, q0_rad=walk.q[0])
    setup(emulator)
    emulator.start(duration_s=30.0)
    ports: list[Transport] = [open_serial(p, BAUD) for p in emulator.ports]
    wrapped: list[Transport] = [
        port if plan is None else FaultyTransport(port, plan)
        for port, plan in zip(ports, pc_plans, strict=True)
    ]
    try:
        result = run_planar6(
            wrapped, walk, DutyPID(load_gain_set("pid_II")), count_rad(), config, log
        )
        time.sleep(0.15)  # past the boards' 100 ms watchdog
    finally:
        for port in ports:
            port.close()
        emulator.close()
    return result, emulator, wrapped


def _rows(path: Path) -> list[list[str]]:
    with path.open() as stream:
        return [r for r in csv.reader(stream) if r and not r[0].startswith("#")][1:]


@pytest.mark.slow
def test_noise_drops_stall_and_reset_are_ridden_through(tmp_path: Path) -> None:
    def setup(emulator: Planar6Emulator) -> None:
        # 5 % of the right board's frames never reach the PC; the left board resets at 1.2 s.
        emulator.wrap(0, lambda t: FaultyTransport(t, FaultPlan(drop_probability=0.05, seed=1)))
        emulator.reset_board(1, 1.2)

    plans = (
        FaultPlan(corrupt_probability=0.01, seed=2),  # 1 % of the bytes the PC reads
        FaultPlan(stall_at_s=0.6, stall_s=0.05),  # the left port hangs for 50 ms
    )
    log = tmp_path / "faults.csv"
    result, emulator, wrapped = _run(3, plans, log, setup)
    counters = result.counters
    assert result.stop_reason == "completed", result.message
    # Drops: every frame the right board lost shows as a sequence gap, plus the frames that
    # the 1 % corruption spoiled (a spoiled frame fails its CRC or loses sync).
    dropped_by_line = emulator.transports[0].counters.frames_dropped  # type: ignore[attr-defined]
    corrupted = wrapped[0].counters.bytes_corrupted  # type: ignore[attr-defined]
    assert dropped_by_line >= 5 and corrupted >= 5
    spoiled = counters["frames_bad_crc"] + counters["sync_lost"]
    assert 1 <= spoiled <= corrupted
    assert dropped_by_line <= counters["frames_dropped"] <= dropped_by_line + spoiled + 6
    # The stall: the left port was silent for 50 ms (< the 100 ms link timeout): held.
    assert wrapped[1].counters.stalls == 1  # type: ignore[attr-defined]
    assert counters["held_ticks"] >= 4
    # The reset: detected once, re-referenced, and the walk went on.
    assert counters["controller_resets"] == 1
    assert emulator.boards[1].counters.resets == 1
    # Held ticks and the re-referenced board cost accuracy, never the 45 deg stop limit.
    assert max_error_deg(result.q_ref, result.q).max() < 45.0
    events = ";".join(result.events)
    for tag in ("bad_crc:", "dropped:right", "reset:left", "stop:completed"):
        assert tag in events
    logged = ";".join(r[-1] for r in _rows(log))
    assert "reset:left" in logged and "dropped:right" in logged
    assert len(_rows(log)) == result.ticks


def test_a_vanishing_port_stops_safely_and_keeps_the_log(tmp_path: Path) -> None:
    log = tmp_path / "vanish.csv"
    result, emulator, _ = _run(2, (None, FaultPlan(vanish_at_s=0.5)), log)
    assert result.stop_reason == "port_lost"
    assert "left-leg controller" in result.message and "plugged" in result.message
    assert 30 <= result.ticks <= 80
    # The right board got the stop frames; the left board's watchdog braked its motors.
    assert emulator.boards[0].pwm.brake == 0b111
    assert emulator.boards[1].counters.watchdog_trips == 1
    assert len(_rows(log)) == result.ticks
    assert "port_lost:left-leg controller" in ";".join(result.events)


def test_a_silent_board_is_a_link_timeout(tmp_path: Path) -> None:
    def silence(emulator: Planar6Emulator) -> None:
        # The right board resets at 0.5 s and takes 10 s to boot: it falls silent.
        board = emulator.boards[0]
        board.boot_s = 10.0
        emulator.reset_board(0, 0.5)

    result, _, _ = _run(2, (None, None), tmp_path / "silent.csv", silence)
    assert result.stop_reason == "link_timeout"
    assert "no frame from the right-leg controller" in result.message
    assert 40 <= result.ticks <= 80  # 0.5 s walked, then 100 ms of silence


def test_a_tracking_error_above_the_limit_stops(tmp_path: Path) -> None:
    config = ProgramConfig(tracking_limit_rad=0.02)
    result, emulator, _ = _run(2, (None, None), tmp_path / "limit.csv", config=config)
    assert result.stop_reason == "tracking_error" and "exceeds the limit" in result.message
    assert result.ticks < 150
    assert all(board.pwm.brake == 0b111 for board in emulator.boards)
