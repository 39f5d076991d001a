"""A run starts only from a pose it knows: BOOTED boards at the homing pose, or a homing step.

The boards zero their counters at power-up, with the robot at the homing pose (the walk's
first pose), and report BOOTED until their first command. The emulated legs sag while
braked before a PC starts (the plant runs from the emulator's start); the PC's angles are
the homing pose plus the counts, so it sees the sag, and a homing step moves the robot back
before the walk. Boards driven since their power-up (a PC killed mid-walk) are refused.
"""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from hw_support import emulator_process, planar6_walk

from biped.actuation.pid import DutyPID, load_gain_set
from biped.hw.transport import open_serial
from biped.hw.truth import read_columns, true_tracking_error
from biped.hw.virtual import VirtualBench
from biped.robots.planar6.board_link import StartPoseError
from biped.robots.planar6.emulator import Planar6Emulator
from biped.robots.planar6.latency import count_rad
from biped.robots.planar6.params import shipped_parameters
from biped.robots.planar6.program import ProgramConfig, RunResult, run_planar6

WALK = planar6_walk(2)


def _pid() -> DutyPID:
    return DutyPID(load_gain_set("pid_II", shipped_parameters()))


class _TruthBench:
    """A virtual bench that keeps the plant's own angles at every sample."""

    def __init__(self) -> None:
        self.emulator = Planar6Emulator(9600, q0_rad=WALK.q[0], open_ptys=False)
        self.bench = VirtualBench(self.emulator)
        self.truth: list[tuple[float, np.ndarray]] = []
        sample = self.emulator._sample

        def recorded(now_s: float) -> list[tuple[int, bytes, float]]:
            out = sample(now_s)
            measurement = self.emulator._measurement
            assert measurement is not None
            self.truth.append((self.bench.t, measurement.q_rad.copy()))
            return out

        self.emulator._sample = recorded  # type: ignore[method-assign]

    def run(self, config: ProgramConfig | None = None) -> RunResult:
        return run_planar6(
            self.bench.ports, WALK, _pid(), count_rad(), config, clock=self.bench.clock
        )


def test_a_robot_that_sagged_is_homed_from_where_it_truly_is() -> None:
    rig = _TruthBench()
    rig.bench.clock.sleep(1.5)  # braked, before any PC: the knees sag under gravity
    sagged_rad = rig.truth[-1][1]
    assert math.degrees(WALK.q[0, 1] - sagged_rad[1]) > 30.0  # the right knee fell
    config = ProgramConfig()
    result = rig.run(config)
    assert result.stop_reason == "completed", result.message
    home = result.home_ticks
    # The homing step starts where the plant is (the PC's first angles are the homing
    # pose plus the counts: within two counts of the plant, which sags on meanwhile).
    start_rad = rig.truth[-1 - result.ticks - 3][1]  # the plant a few samples before
    assert np.abs(result.q[0] - start_rad).max() < math.radians(1.0)
    assert (
        abs(result.home_from_deg - math.degrees(np.abs(WALK.q[0] - result.q_ref[0]).max())) < 1e-9
    )
    assert result.home_from_deg > 30.0
    # Minimum jerk at the peak speed asked, then the settling time at the first pose.
    speed = np.abs(np.diff(result.q_ref[:home], axis=0)).max() / config.period_s
    assert 0.9 * config.home_speed_rad_s < speed <= config.home_speed_rad_s * 1.0001
    settle = round(config.home_settle_s / config.period_s)
    np.testing.assert_array_equal(
        result.q_ref[home - settle : home + 1], np.tile(WALK.q[0], (settle + 1, 1))
    )
    assert result.ticks == home + WALK.t.shape[0]
    np.testing.assert_array_equal(result.q_ref[home:], WALK.q)
    # The PC's angles are the plant's: at the end, within the frame's age of motion.
    end_rad = np.array([q for _, q in rig.truth[-5:]])
    assert np.abs(end_rad - result.q[-1]).min(axis=0).max() < math.radians(1.0)


def test_a_start_off_the_first_pose_is_refused_without_the_homing_step() -> None:
    rig = _TruthBench()
    rig.bench.clock.sleep(1.0)
    with pytest.raises(StartPoseError, match=r"deg from the walk's first pose") as caught:
        rig.run(ProgramConfig(home_speed_rad_s=0.0))
    message = str(caught.value)
    assert "\n" not in message and "r_knee" in message and "l_ankle" in message
    rig.bench.clock.sleep(0.2)
    assert not any(s.applied or s.driving for s in rig.bench.trace)  # nothing commanded


def test_a_fresh_start_at_the_first_pose_walks_without_homing() -> None:
    rig = _TruthBench()
    result = rig.run()
    assert result.stop_reason == "completed" and result.home_ticks == 0
    assert result.home_from_deg < 1.0  # sagged for the few samples of the start only
    assert result.ticks == WALK.t.shape[0]


def _biped(*args: str) -> list[str]:
    return [sys.executable, "-m", "biped.cli.app", *args]


def _rows(path: Path) -> int:
    if not path.exists():
        return 0
    return sum(1 for line in path.read_text().splitlines() if line[:1].isdigit())


@pytest.mark.slow
@pytest.mark.realtime
def test_a_pc_killed_mid_walk_and_restarted_is_refused(tmp_path: Path) -> None:
    plant = tmp_path / "plant.csv"
    with emulator_process("planar6", "--duration", "60", "--log", str(plant)) as ports:
        run = ["run", "planar6", "--port", ports[0], "--port", ports[1], "--steps", "3"]
        first = subprocess.Popen(
            _biped(*run, "--log", str(tmp_path / "first.csv")),
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        try:
            deadline = time.monotonic() + 60.0
            # Killed once it has walked (past its homing step) for a while.
            while _rows(tmp_path / "first.csv") < 550 and time.monotonic() < deadline:
                time.sleep(0.02)
            os.kill(first.pid, signal.SIGKILL)
            first.wait(timeout=10)
        finally:
            if first.poll() is None:
                first.kill()
        assert _rows(tmp_path / "first.csv") >= 550
        restarted_unix_s = time.time()
        second = subprocess.run(
            _biped(*run), capture_output=True, text=True, timeout=120, check=False
        )
        time.sleep(0.6)  # the plant log's next flush
    assert second.returncode == 2, second.stdout + second.stderr
    err = second.stderr.strip()
    assert err.count("\n") == 0 and "has been driven since it powered up" in err, err
    assert all(f"{joint} " in err for joint in ("r_ankle", "r_knee", "r_hip"))
    # The second run drove nothing: the boards held the killed run's last duties until
    # their 100 ms watchdog braked them (50 %), and stayed braked.
    log = read_columns(plant)
    duties = np.column_stack([v for k, v in log.items() if k.startswith("duty_")])
    after = log["unix_s"] > restarted_unix_s
    braked = log["unix_s"] > restarted_unix_s + 0.15
    assert braked.sum() > 50 and np.all(duties[braked] == 0.5)
    for joint in duties[after].T:
        assert len(set(joint[joint != 0.5])) <= 1  # the held duty, or none


@pytest.mark.slow
@pytest.mark.realtime
def test_the_true_tracking_error_is_the_programs_own(tmp_path: Path) -> None:
    # The emulator's plant log against the run's log: the PC's idea of the pose is the
    # plant's (before the start check it was off by the sag, 50 deg at the knees).
    emulator = Planar6Emulator(baud=115200, q0_rad=WALK.q[0], watchdog_s=1.0)
    emulator.record_plant(tmp_path / "plant.csv")
    emulator.start(duration_s=60.0)
    time.sleep(1.0)  # the legs sag before the PC starts
    ports = [open_serial(p, 115200) for p in emulator.ports]
    try:
        result = run_planar6(ports, WALK, _pid(), count_rad(), log_path=tmp_path / "run.csv")
        time.sleep(0.6)
    finally:
        for port in ports:
            port.close()
        emulator.close()
    assert result.stop_reason == "completed", result.message
    assert result.home_ticks > 0 and result.home_from_deg > 20.0
    truth = true_tracking_error(tmp_path / "run.csv", tmp_path / "plant.csv")
    assert truth.joints == WALK.joints
    # Each joint: the plant at each tick's wall time against the PC's measurement of a
    # frame 1-2 periods old: the median gap is the frame's age of motion, no offset.
    assert truth.belief_deg.max() < 2.0
    assert np.all(np.abs(truth.true_deg - truth.believed_deg) < 5.0)
