"""Emulated boards on ptys + the PC program through pyserial, for both robots."""

from __future__ import annotations

import csv
import time
from pathlib import Path

import numpy as np
import pytest
from hw_support import emulator_process, max_error_deg, planar6_walk

from biped.actuation.pid import DutyPID, load_gain_set
from biped.hw.transport import open_serial
from biped.robots.planar6.emulator import Planar6Emulator
from biped.robots.planar6.latency import count_rad
from biped.robots.planar6.params import shipped_parameters as planar6_parameters
from biped.robots.planar6.program import ProgramConfig, run_planar6
from biped.robots.spatial10 import Spatial10Params
from biped.robots.spatial10.emulator import Spatial10Emulator
from biped.robots.spatial10.gait import Spatial10GaitParams
from biped.robots.spatial10.gait import plan_walk as plan_spatial10
from biped.robots.spatial10.program import run_spatial10, upload_frames
from biped.robots.spatial10.protocol import HELLO, MessageFrame


@pytest.mark.slow
def test_planar6_walks_over_ptys_and_stops_cleanly(tmp_path: Path) -> None:
    walk = planar6_walk(2)
    # A loaded machine can stall this process for more than the boards' 100 ms watchdog;
    # the watchdog itself is tested in test_faults, so here it waits a second.
    emulator = Planar6Emulator(baud=115200, q0_rad=walk.q[0], watchdog_s=1.0)
    emulator.start(duration_s=30.0)  # bounded even if the test fails
    ports = [open_serial(p, 115200) for p in emulator.ports]
    try:
        result = run_planar6(
            ports,
            walk,
            DutyPID(load_gain_set("pid_II", planar6_parameters())),
            count_rad(),
            log_path=tmp_path / "r.csv",
        )
        time.sleep(0.05)  # the stop frames' wire time and the next sample
    finally:
        for port in ports:
            port.close()
        emulator.close()
    n = walk.t.shape[0]
    assert result.stop_reason == "completed"
    assert result.ticks == n
    assert result.counters["frames_bad_crc"] == 0 and result.counters["frames_dropped"] == 0
    # Nearly every tick saw fresh frames from both boards; a loaded machine may delay some
    # (2 % or fewer when idle, up to 6 % seen with other jobs running).
    assert result.counters["held_ticks"] <= 0.10 * n
    # The chapter-6 PID's error on this walk is 18 deg at the knee (in process, 1 period).
    assert max_error_deg(result.q_ref, result.q).max() < 25.0
    # The clean stop reached both boards: 50 % and brake.
    for board in emulator.boards:
        assert board.pwm.brake == 0b111 and board.pwm.levels == (128, 128, 128)
        assert board.counters.watchdog_trips == 0
    with (tmp_path / "r.csv").open() as stream:
        rows = [r for r in csv.reader(stream) if r and not r[0].startswith("#")]
    assert len(rows) == n + 1  # header + one row a tick
    assert rows[0][-1] == "event"


def test_the_masters_ik_from_the_upload_matches_the_plan() -> None:
    robot = Spatial10Params.load()
    gait = Spatial10GaitParams.load(
        steps=2, step_period_s=1.0, double_support_s=0.4, hold_s=0.5, n_preview=600
    )
    walk = plan_spatial10(robot, gait)
    emulator = Spatial10Emulator(baud=115200)
    try:
        # A session first (HELLO): every upload frame's CRC carries its key.
        emulator.master.handle(MessageFrame(HELLO, 0, bytes(4)).encode(), 0.0)
        key = emulator.master.parser.key
        for frame in upload_frames(walk):
            emulator.master.handle(frame.encode(key), 0.0)
        assert emulator.master.uploaded and not emulator.master.error
        # The master's own IK from the upload matches the PC's plan (COM knots every 10 ms).
        refs = emulator.master.references(np.arange(walk.joints.t.shape[0]))
        assert np.degrees(np.abs(refs - walk.joints.q)).max() < 0.05
    finally:
        emulator.close()


@pytest.mark.slow
def test_spatial10_uploads_and_walks_over_a_pty() -> None:
    robot = Spatial10Params.load()
    gait = Spatial10GaitParams.load(
        steps=2, step_period_s=1.0, double_support_s=0.4, hold_s=0.5, n_preview=600
    )
    walk = plan_spatial10(robot, gait)
    # The emulated master keeps its 1 ms samples in real time only on an idle machine; with
    # both cores busy (another make test) it reached sample 2549 of 3401 by the planned end
    # plus 1 s. A real-time smoke test: the PC waits up to 3 times the walk for DONE.
    config = ProgramConfig(finish_margin_s=3.0 * float(walk.joints.t[-1]))
    with emulator_process("spatial10", "--baud", "115200", "--duration", "60") as ports:
        port = open_serial(ports[0], 115200)
        try:
            result = run_spatial10(port, walk, 115200, config)
        finally:
            port.close()
    assert result.stop_reason == "completed", result.message  # the master reported done
    # The slaves' LQ servos track within 3 deg (ADC steps of 0.29 deg, 3 ms old status).
    assert result.q.shape[0] > 0.8 * walk.joints.t[-1] / 0.01
    assert max_error_deg(result.q_ref, result.q).max() < 3.0
    assert result.counters["frames_bad_crc"] == 0
