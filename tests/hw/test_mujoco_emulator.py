"""The emulated planar6 boards over MuJoCo's plant (the robot on a test stand)."""

from __future__ import annotations

import time

import numpy as np
import pytest
from hw_support import max_error_deg, planar6_walk

from biped.actuation.pid import DutyPID, load_gain_set
from biped.errors import ValidationError
from biped.hw.transport import open_serial
from biped.hw.virtual import VirtualBench
from biped.robots.planar6.emulator import Planar6Emulator
from biped.robots.planar6.latency import count_rad
from biped.robots.planar6.params import shipped_parameters as planar6_parameters
from biped.robots.planar6.program import run_planar6
from biped.robots.registry import make_plant

pytest.importorskip("mujoco")


def test_planar6_boards_over_the_mujoco_stand_track_the_gait() -> None:
    # In virtual time (biped.hw.virtual): the same run on an idle or a loaded machine.
    walk = planar6_walk(2)
    plant = make_plant("planar6", "mujoco", 0.01)
    emulator = Planar6Emulator(baud=115200, q0_rad=walk.q[0], plant=plant, open_ptys=False)
    bench = VirtualBench(emulator)
    controller = DutyPID(load_gain_set("pid_II", planar6_parameters()))
    result = run_planar6(bench.ports, walk, controller, count_rad(), clock=bench.clock)
    bench.clock.sleep(0.05)
    assert result.stop_reason == "completed"
    assert result.ticks == walk.t.shape[0]
    error = max_error_deg(result.q_ref, result.q)
    # Legs in the air, set II at 115200 bit/s: 2.3-7.4 deg on the bench (the six joints'
    # largest errors; 18 deg with the floor in the loop).
    assert error.max() < 8.0
    assert np.all(error > 1.5)  # a real plant, not a copy of the reference
    assert all(board.pwm.brake == 0b111 for board in emulator.boards)


@pytest.mark.slow
def test_planar6_boards_over_the_mujoco_stand_over_ptys() -> None:
    # The same over ptys in real time: a smoke test (the load adds held ticks and error).
    walk = planar6_walk(2)
    plant = make_plant("planar6", "mujoco", 0.01)
    emulator = Planar6Emulator(baud=115200, q0_rad=walk.q[0], plant=plant, watchdog_s=1.0)
    emulator.start(duration_s=30.0)
    ports = [open_serial(p, 115200) for p in emulator.ports]
    try:
        result = run_planar6(
            ports, walk, DutyPID(load_gain_set("pid_II", planar6_parameters())), count_rad()
        )
        time.sleep(0.05)
    finally:
        for port in ports:
            port.close()
        emulator.close()
    assert result.stop_reason == "completed", result.message
    assert max_error_deg(result.q_ref, result.q).max() < 45.0


def test_spatial10_has_a_mujoco_stand_read_through_its_adc() -> None:
    plant = make_plant("spatial10", "mujoco", 1e-3)
    assert plant.command_kind == "voltage" and len(plant.joints) == 10
    assert plant.reset(np.zeros(10)).raw is not None


def test_an_unknown_plant_is_refused() -> None:
    with pytest.raises(ValidationError, match="one of"):
        make_plant("spatial10", "rigid", 1e-3)
