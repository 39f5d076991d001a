"""planar6's emulated leg boards on two ptys, over one plant (seed 000).

Two leg boards (:class:`biped.robots.planar6.firmware.LegFirmware`), the right leg's motors
1-3 being r_ankle, r_knee, r_hip and the left leg's l_hip, l_knee, l_ankle (the order of
:data:`biped.robots.planar6.JOINTS`, so the two frames concatenate into the joint vector).
Both boards share one plant, so they sample on one clock, every 10 ms (the loop of
:class:`biped.hw.emulator.BoardsEmulator`).

The robot starts at rest in the pose where the default gait starts (placed there by hand,
as the thesis' robot is hung at its start pose), with its counters zeroed there.
"""

from __future__ import annotations

import secrets

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biped.errors import ValidationError
from biped.hw.emulator import Board, BoardsEmulator
from biped.robots.planar6.avr_firmware import AvrLegFirmware
from biped.robots.planar6.c_firmware import CLegFirmware
from biped.robots.planar6.firmware import LegFirmware
from biped.robots.planar6.protocol import LEG_LEFT, LEG_RIGHT
from biped.sim.plant import Plant

__all__ = ["PLANAR6_BOARDS", "Planar6Emulator"]

Array = NDArray[np.float64]

PLANAR6_BOARDS: tuple[tuple[str, slice, int], ...] = (
    ("right-leg controller", slice(0, 3), LEG_RIGHT),
    ("left-leg controller", slice(3, 6), LEG_LEFT),
)
"""Each planar6 board's name, the joints (of :data:`biped.robots.planar6.JOINTS`) it drives
and its leg id."""


def _default_planar6_pose() -> Array:
    from biped.robots.planar6 import Planar6Params
    from biped.robots.planar6.gait import plan_walk
    from biped.robots.planar6.pattern import Planar6GaitParams

    q0: Array = plan_walk(Planar6Params.load(), Planar6GaitParams(steps=2)).joints.q[0]
    return q0


class Planar6Emulator(BoardsEmulator):
    """planar6's two leg boards over one plant, one pty each.

    Args:
        baud: Line rate in [bit/s].
        plant: A duty-driven plant of the six joints with encoders; the joint-level plant
            at 100 Hz when None.
        q0_rad: Start pose in [rad], shape (6,); the default gait's first pose when None.
        watchdog_s: Board watchdog in [s].
        boot_s: Board start-up time after a reset in [s].
        firmware: ``"python"`` (:class:`~biped.robots.planar6.firmware.LegFirmware`) or
            ``"c"`` (the C firmware's core, :class:`~biped.robots.planar6.c_firmware.
            CLegFirmware`, built on demand) or ``"avr"`` (the ATmega16 image on simavr,
            :class:`~biped.robots.planar6.avr_firmware.AvrLegFirmware`, stepped with the
            plant on the emulator's clock).
        open_ptys: Open the two ptys (False for :mod:`biped.hw.virtual`).
        eeprom_block: The frame-number block each board's EEPROM holds at the start; None
            for a random one (``biped emulate``: a process keeps no EEPROM, so a restarted
            emulator repeats an earlier one's numbers only by a 1-in-65,536 chance).
    """

    def __init__(
        self,
        baud: float = 9600,
        plant: Plant | None = None,
        q0_rad: ArrayLike | None = None,
        watchdog_s: float = 0.1,
        boot_s: float = 0.065,
        firmware: str = "python",
        open_ptys: bool = True,
        eeprom_block: int | None = 0,
    ) -> None:
        if plant is None:
            from biped.robots.planar6.joint_model import planar6_plant

            plant = planar6_plant(dt_s=0.01)
        if plant.command_kind != "duty" or len(plant.joints) != 6:
            raise ValidationError("plant", plant.joints, "six duty-driven joints")
        q0 = _default_planar6_pose() if q0_rad is None else np.asarray(q0_rad, float)
        shells: list[LegFirmware | CLegFirmware | AvrLegFirmware]
        if firmware == "python":
            shells = [
                LegFirmware(n, baud, watchdog_s, boot_s, leg=leg) for n, _, leg in PLANAR6_BOARDS
            ]
        elif firmware == "c":
            shells = [
                CLegFirmware(n, baud, watchdog_s, boot_s, plant.dt_s, leg=leg)
                for n, _, leg in PLANAR6_BOARDS
            ]
        elif firmware == "avr":
            shells = [
                AvrLegFirmware(n, baud, watchdog_s, boot_s, plant.dt_s, leg=leg)
                for n, _, leg in PLANAR6_BOARDS
            ]
        else:
            raise ValidationError("--firmware", firmware, "'python', 'c' or 'avr'")
        if eeprom_block is not None and not 0 <= eeprom_block < 1 << 16:
            raise ValidationError("eeprom_block", eeprom_block, "a block in [0, 65535]")
        for shell in shells:
            shell.eeprom_block = (
                secrets.randbelow(1 << 16) if eeprom_block is None else eeprom_block
            )
        boards: list[Board] = list(shells)
        named = [(n, joints, b) for (n, joints, _), b in zip(PLANAR6_BOARDS, boards, strict=True)]
        super().__init__(named, plant, q0, baud, open_ptys)
