"""spatial10's emulated master and slaves on one pty, over a plant (seed 001, §5.2).

The master is the only board with a serial link, so ``biped emulate spatial10`` opens one
pty. Its 1 ms samples run in bursts of ten every 10 ms of wall time (see
:mod:`biped.hw.emulator`); after each burst the master sends one telemetry frame if its
USART is free (33 bytes: 34 ms at 9600 bit/s, so every fourth burst there; every burst at
115200). Frames from the PC are handled at the start of the burst after they arrived.

The robot starts at rest standing straight: pelvis at z_cd over the middle of the feet, the
feet l3 apart (the pose every walk of :mod:`biped.robots.spatial10.gait` starts from).

A fault never stops the emulator: the master catches the errors of its own program (see
:mod:`biped.robots.spatial10.firmware`), and an error anywhere else in a burst (the plant, say)
is a fault of the master too (code ``FAULT_PLANT``): the slaves and the plant are braked at
0 V, the plant is no longer stepped if it fails again, and the master goes on answering and
reporting (its FAULT frame, then telemetry with the fault bit).

The slaves' servos are designed for the joints the plant has
(:mod:`biped.robots.spatial10.servo`): seed 001's design over the joint-level plant (Table
5.1's motor driving massless legs directly), the geared design over a plant whose motors
have a gearhead (the MuJoCo stand of :func:`biped.robots.spatial10.stand.spatial10_mujoco_plant`).
"""

from __future__ import annotations

import contextlib

import numpy as np
from numpy.typing import NDArray

from biped.actuation.motor import GearMotor
from biped.actuation.sensors import Potentiometer
from biped.errors import ValidationError
from biped.hw.emulator import Emulator
from biped.hw.transport import WireClock
from biped.robots import spatial10
from biped.robots.spatial10 import Spatial10Params
from biped.robots.spatial10.firmware import FAULT_PLANT, MasterEeprom, Spatial10Master
from biped.robots.spatial10.params import shipped_parameters
from biped.sim.plant import Measurement, Plant

__all__ = ["SAMPLES_PER_BURST", "Spatial10Emulator", "standing_pose"]

Array = NDArray[np.float64]

SAMPLES_PER_BURST = 10
"""1 ms samples run per 10 ms burst."""


def standing_pose(robot: Spatial10Params) -> Array:
    """θ1…θ10 of the standing pose in [rad], shape (10,).

    Args:
        robot: Robot parameters.
    """
    half = 0.5 * robot.l3_m
    q: Array = spatial10.inverse_kinematics(
        robot, [0.0], (0.0, 0.0, robot.z_cd_m), (0.0, -half, 0.0), (0.0, half, 0.0)
    )[0]
    return q


class Spatial10Emulator(Emulator):
    """The master and its three slaves over one plant, one pty.

    The robot is on a stand: while the master is idle (nothing started, or braked) the stand
    holds the legs still (the plant is not stepped), and each walk starts from the standing
    pose at rest, as if placed there by hand, however long the emulator has waited.

    Args:
        baud: Line rate in [bit/s].
        plant: A voltage-driven plant of the ten joints read through potentiometers; the
            joint-level plant at 1 ms when None.
        watchdog_s: The master's watchdog in [s].
        servo: The slaves' servo design (:data:`biped.robots.spatial10.servo.SERVO_DESIGNS`);
            when None, ``"geared"`` if the plant's motors have a gearhead, else ``"thesis"``.
        open_ptys: Open the pty (False for the virtual-time bench, :mod:`biped.hw.virtual`).
        eeprom: The master's EEPROM (its boot counter) from an earlier emulator: a power
            cycle; a blank one when None (the emulator keeps it in memory only).
    """

    def __init__(
        self,
        baud: float = 115200,
        plant: Plant | None = None,
        watchdog_s: float = 0.1,
        servo: str | None = None,
        open_ptys: bool = True,
        eeprom: MasterEeprom | None = None,
    ) -> None:
        if plant is None:
            from biped.robots.spatial10.joint_model import spatial10_plant

            plant = spatial10_plant(dt_s=1e-3, potentiometer=True)
        self.plant = plant
        if self.plant.command_kind != "voltage" or len(self.plant.joints) != 10:
            raise ValidationError("plant", self.plant.joints, "ten voltage-driven joints")
        self.robot = Spatial10Params.load()
        if servo is None:
            motors: tuple[GearMotor, ...] = tuple(getattr(self.plant, "motors", ()))
            servo = "geared" if any(m.gear.ratio != 1.0 for m in motors) else "thesis"
        self.master = Spatial10Master(
            self.robot,
            Potentiometer.from_section(shipped_parameters().section("potentiometer")),
            self.plant.dt_s,
            watchdog_s,
            servo,
            eeprom,
        )
        super().__init__(("master controller",), SAMPLES_PER_BURST * self.plant.dt_s, open_ptys)
        self.baud = float(baud)
        self.rx_wire = WireClock(baud)
        self.tx_wire = WireClock(baud)
        self._arriving: list[tuple[float, bytes]] = []
        self._measurement: Measurement | None = None
        self.plant_error = ""  # why the plant is no longer stepped ("" while it runs)

    def reset_master(self) -> None:
        """Reset the master (a new power-up on the same EEPROM: the next boot number, a new
        random value, no session, no upload, the slaves braked); the plant stays where it is.
        Over ptys, call it between bursts (:meth:`biped.hw.emulator.Emulator.at`)."""
        old = self.master
        self.master = Spatial10Master(
            old.robot,
            old.potentiometer,
            old.sample_s,
            old.watchdog_s,
            old.servo,
            old.eeprom,
            old.keepalive_window_s,
        )

    def _codes(self) -> NDArray[np.int64]:
        raw = None if self._measurement is None else self._measurement.raw
        if raw is None:
            raise ValidationError("plant", "ideal sensors", "a plant read through its ADC")
        return np.asarray(raw, dtype=np.int64)

    def _start(self, now_s: float) -> None:
        self._measurement = self.plant.reset(standing_pose(self.robot))

    def _receive(self, link: int, data: bytes, now_s: float) -> None:
        self._arriving.append((self.rx_wire.send(len(data), now_s), data))

    def discard_pending(self, link: int, now_s: float) -> None:
        """The PC's driver drops the frames not wholly on the wire yet (virtual bench).

        Args:
            link: Index of the link (0: the master's).
            now_s: Time of the flush in [s].
        """
        self._arriving = [(when, data) for when, data in self._arriving if when <= now_s]
        self.rx_wire.free_at_s = max(now_s, self._arriving[-1][0]) if self._arriving else now_s

    def _sample(self, now_s: float) -> list[tuple[int, bytes, float]]:
        out: list[tuple[int, bytes, float]] = []
        try:
            self._burst(now_s, out)
        except Exception as error:  # never the emulator's thread: a braked, reporting master
            self.master.record_fault(FAULT_PLANT, error)
        report = self.master.fault_report()
        if report is not None:
            out.append((0, report, self.tx_wire.send(len(report), now_s)))
        if not self.tx_wire.busy(now_s):
            frame = self.master.telemetry()
            if frame:
                out.append((0, frame, self.tx_wire.send(len(frame), now_s)))
        return out

    def _burst(self, now_s: float, out: list[tuple[int, bytes, float]]) -> None:
        """The frames that have arrived, then ten samples of master, slaves and plant."""
        ready = [data for when, data in self._arriving if when <= now_s]
        self._arriving = [(when, data) for when, data in self._arriving if when > now_s]
        was_walking = self.master.walking
        for answer in self.master.handle(b"".join(ready), now_s):
            out.append((0, answer, self.tx_wire.send(len(answer), now_s)))
        if self.master.walking and not was_walking:
            # Every walk starts as the first: the robot placed on the stand at its standing
            # pose, at rest (as by hand; braked legs would have sagged while it waited).
            self._measurement = self.plant.reset(standing_pose(self.robot))
        refs = self.master.run_samples(self._codes(), SAMPLES_PER_BURST, now_s)
        idle = self.master.braked or not (self.master.walking or self.master.done)
        for i in range(SAMPLES_PER_BURST):
            row = refs[i] if i < refs.shape[0] else refs[:0].reshape(-1)
            volts = self.master.slave_voltages(row, self._codes())
            if not idle:
                self._step(volts)  # idle, the stand holds the braked legs still

    def _step(self, volts: Array) -> None:
        """Step the plant; if it fails: a fault and a step at 0 V, and if that fails too, no
        more steps (the ADC codes stay at the last reading)."""
        if self.plant_error:
            return
        try:
            self._measurement = self.plant.step(volts)
        except Exception as error:
            self.plant_error = f"{type(error).__name__}: {error}"
            self.master.record_fault(FAULT_PLANT, error)
            with contextlib.suppress(Exception):
                self._measurement = self.plant.step(np.zeros(len(volts)))
                self.plant_error = ""  # it runs again, braked (the master sends 0 V now)
