"""spatial10 on the MuJoCo stand: the model, its sensors, the geared slave servo, a walk."""

from __future__ import annotations

import struct

import numpy as np
import pytest
from hw_support import emulator_process, max_error_deg

from biped.actuation.motor import gear_motor_from_section
from biped.actuation.sensors import Potentiometer
from biped.hw.transport import open_serial
from biped.hw.virtual import VirtualBench
from biped.robots.registry import make_plant
from biped.robots.spatial10 import JOINTS, Spatial10Params
from biped.robots.spatial10.emulator import Spatial10Emulator, standing_pose
from biped.robots.spatial10.firmware import Spatial10Master
from biped.robots.spatial10.gait import Spatial10GaitParams
from biped.robots.spatial10.gait import plan_walk as plan_spatial10
from biped.robots.spatial10.model import spatial10_mjcf, spatial10_motors
from biped.robots.spatial10.program import run_spatial10, upload_frames
from biped.robots.spatial10.protocol import HELLO, KEEPALIVE, START, STOP, MessageFrame
from biped.robots.spatial10.servo import (
    closed_loop_poles,
    geared_link_inertias_kgm2,
    geared_observer_poles,
    spatial10_servo_designs,
)

mujoco = pytest.importorskip("mujoco")

from biped.robots.spatial10.params import shipped_parameters as spatial10_parameters  # noqa: E402
from biped.robots.spatial10.stand import spatial10_mujoco_plant  # noqa: E402


def test_the_stand_model_is_the_free_model_without_its_free_joint() -> None:
    free = spatial10_mjcf()
    assert free == spatial10_mjcf(stand=False)
    assert '<freejoint name="root" />' in free
    assert spatial10_mjcf(stand=True) == free.replace('<freejoint name="root" />', "")


def test_the_plant_reads_mujocos_joint_angles_through_the_adc() -> None:
    plant = spatial10_mujoco_plant()
    potentiometer = Potentiometer.from_section(spatial10_parameters().section("potentiometer"))
    first = plant.reset(standing_pose(Spatial10Params.load()))
    readings = [first]
    volts = np.linspace(-3.0, 3.0, len(JOINTS))
    for _ in range(50):
        readings.append(plant.step(volts))
        q = plant.data.qpos[plant.qpos_index]
        codes = np.rint((q / potentiometer.range_rad + 0.5) * potentiometer.codes)
        assert np.array_equal(readings[-1].raw, codes.astype(np.int64))
        assert np.array_equal(readings[-1].q_rad, potentiometer.angle(codes))
    # The joints moved by several ADC steps, so the readings are not a constant.
    assert np.abs(readings[-1].raw - first.raw).max() >= 3
    assert np.abs(plant.q_rad - readings[-1].q_rad).max() <= potentiometer.resolution_rad / 2


def test_the_servos_link_inertias_are_the_stand_models_at_the_standing_pose() -> None:
    plant = spatial10_mujoco_plant()
    plant.reset(standing_pose(Spatial10Params.load()))
    # The diagonal of the mass matrix: M e_i, column by column (no version-specific layout).
    dofs = plant.dof_index
    diagonal = np.zeros(len(dofs))
    for i, dof in enumerate(dofs):
        unit = np.zeros(plant.model.nv)
        unit[dof] = 1.0
        column = np.zeros(plant.model.nv)
        mujoco.mj_mulM(plant.model, plant.data, column, unit)
        diagonal[i] = column[dof]
    links = diagonal - plant.model.dof_armature[dofs]
    np.testing.assert_allclose(geared_link_inertias_kgm2(), links, rtol=0.01)


def test_the_geared_servo_is_stable_and_its_observer_has_the_requested_poles() -> None:
    geared = spatial10_servo_designs("geared")
    thesis = spatial10_servo_designs("thesis")
    motor = spatial10_motors()[0]
    requested = np.sort_complex(np.array(geared_observer_poles()))
    for design, inertia in zip(geared, geared_link_inertias_kgm2(), strict=True):
        placed = np.sort_complex(np.linalg.eigvals(design.observer.error_matrix))
        np.testing.assert_allclose(placed, requested, atol=1e-9)
        # Stable at its nominal inertia and for half or twice the links' (other postures):
        # measured |z| <= 0.933 nominal, <= 0.991 at twice the hip's inertia.
        assert np.abs(closed_loop_poles(design, motor, inertia)).max() < 0.94
        for scale in (0.5, 2.0):
            assert np.abs(closed_loop_poles(design, motor, scale * inertia)).max() < 0.995
    # The thesis' design: stable on the massless direct drive it was made for (|z| = 0.784),
    # unstable on a geared knee or hip (|z| = 1.003-1.007): why the stand needs another.
    direct = gear_motor_from_section(spatial10_parameters().section("motor"), "spatial10_motor")
    assert np.abs(closed_loop_poles(thesis[0], direct, 0.0)).max() < 0.79
    links = geared_link_inertias_kgm2()
    for j in (2, 3, 4):
        assert np.abs(closed_loop_poles(thesis[j], motor, links[j])).max() > 1.0


def test_the_mujoco_plant_gets_the_geared_servo_and_the_joint_plant_the_thesis_one() -> None:
    stand = Spatial10Emulator(plant=make_plant("spatial10", "mujoco", 1e-3))
    joint = Spatial10Emulator()
    try:
        assert stand.master.servo == "geared"
        assert joint.master.servo == "thesis"
    finally:
        stand.close()
        joint.close()


def test_the_pc_program_walks_the_boards_over_the_mujoco_stand() -> None:
    # In virtual time (biped.hw.virtual): the same run on any machine.
    robot = Spatial10Params.load()
    gait = Spatial10GaitParams.load(
        steps=2, step_period_s=1.0, double_support_s=0.4, hold_s=0.5, n_preview=600
    )
    walk = plan_spatial10(robot, gait)
    plant = make_plant("spatial10", "mujoco", 1e-3)
    emulator = Spatial10Emulator(baud=115200, plant=plant, open_ptys=False)
    bench = VirtualBench(emulator)
    result = run_spatial10(bench.ports[0], walk, 115200, clock=bench.clock)
    bench.clock.sleep(0.1)
    assert result.stop_reason == "completed", result.message
    assert emulator.master.done and not emulator.master.error and emulator.master.braked
    assert result.q.shape[0] > 0.8 * walk.joints.t[-1] / 0.01
    error = max_error_deg(result.q_ref, result.q)
    # 0.46-3.45 deg per joint on the bench (telemetry: ADC readings a few samples old),
    # 2.7 deg on the true angles in process; the thesis' servo stops here at 45 deg.
    assert error.max() < 4.0
    assert np.all(error > 0.1)  # a real plant, not a copy of the reference


@pytest.mark.slow
def test_the_mujoco_stand_over_a_pty_in_real_time() -> None:
    # The emulator in a process of its own, as `biped emulate` is run (hw_support). A smoke
    # test: the MuJoCo stand costs about 9 ms of CPU per 10 ms burst here, so on a slow or
    # busy machine the master may fall behind real time; the PC then says so
    # ("incomplete", never "completed"), and that is the outcome accepted besides success.
    robot = Spatial10Params.load()
    gait = Spatial10GaitParams.load(
        steps=2, step_period_s=1.0, double_support_s=0.4, hold_s=0.5, n_preview=600
    )
    walk = plan_spatial10(robot, gait)
    args = ("spatial10", "--plant", "mujoco", "--baud", "115200", "--duration", "60")
    with emulator_process(*args) as ports:
        port = open_serial(ports[0], 115200)
        try:
            result = run_spatial10(port, walk, 115200)
        finally:
            port.close()
    assert result.stop_reason in ("completed", "incomplete"), result.message
    assert result.counters["frames_received"] > 100 and result.counters["frames_bad_crc"] == 0
    assert max_error_deg(result.q_ref, result.q).max() < 45.0


def test_the_stand_holds_the_idle_robot_and_every_walk_starts_standing() -> None:
    # Idle, braked legs would sag on the stand and the next walk would start far from its
    # first pose (a 46 deg error at sample 0 after 20 s idle, seen before).
    robot = Spatial10Params.load()
    gait = Spatial10GaitParams.load(
        steps=2, step_period_s=1.0, double_support_s=0.4, hold_s=0.5, n_preview=600
    )
    upload = upload_frames(plan_spatial10(robot, gait))
    emulator = Spatial10Emulator(plant=make_plant("spatial10", "mujoco", 1e-3))
    try:
        t = 0.0

        def bursts(count: int, *data: bytes) -> None:
            nonlocal t
            for k in range(count):
                t += 0.01
                # Keep-alives feed the master's watchdog while it walks.
                sent = b"".join(data) if k == 0 else _keepalive(k, emulator.master)
                emulator._receive(0, sent, t - 0.005)
                emulator._sample(t)

        emulator._start(t)
        standing = _angles(emulator)
        bursts(30, MessageFrame(HELLO, 0, bytes(4)).encode())  # idle for 0.3 s: held still
        assert np.array_equal(_angles(emulator), standing)
        key = emulator.master.parser.key  # the session's: every frame's CRC carries it
        frames = [f.encode(key) for f in upload]
        bursts(5, *frames)
        bursts(60, MessageFrame(START, len(frames) % 256).encode(key))  # 0.6 s of walking
        assert emulator.master.walking and not np.array_equal(_angles(emulator), standing)
        bursts(5, MessageFrame(STOP, 1).encode(key))
        stopped = _angles(emulator)
        bursts(200)  # 2 s idle after the stop: held where it stopped
        assert emulator.master.braked and np.array_equal(_angles(emulator), stopped)
        bursts(1, MessageFrame(START, 2).encode(key))  # a new walk: from standing, at rest
        assert emulator.master.walking
        # 10 ms into the new walk the joints are next to the standing pose, not where they
        # stopped (the first ten entries are the angles).
        moved = np.abs(_angles(emulator) - standing)[:10].max()
        assert moved < 0.1 * np.abs(stopped - standing)[:10].max()
    finally:
        emulator.close()


def _keepalive(k: int, master: Spatial10Master) -> bytes:
    """A keep-alive of the master's session that answers its newest telemetry."""
    seen = struct.pack("<H", max(master.sample - 1, 0))
    return MessageFrame(KEEPALIVE, k % 256, seen).encode(master.parser.key)


def _angles(emulator: Spatial10Emulator) -> np.ndarray:
    plant = emulator.plant
    return np.concatenate([plant.q_rad, plant.dq_rad_s])  # type: ignore[attr-defined]
