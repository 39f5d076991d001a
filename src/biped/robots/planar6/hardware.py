"""planar6's hardware stack for ``biped emulate`` and ``biped run``: two leg boards, a PC.

The boards are emulated by :class:`biped.robots.planar6.emulator.Planar6Emulator` (Python
firmware, or the C firmware's core); the PC program is
:func:`biped.robots.planar6.program.run_planar6` with one of chapter 6's PID gain sets.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from biped.errors import ValidationError
from biped.hw.emulator import Emulator
from biped.hw.run import ProgramConfig, RunResult
from biped.hw.transport import Transport
from biped.robots.hardware import HardwareStack, check_steps, require_mujoco
from biped.robots.plan_size import PlannedGait
from biped.sim.plant import Plant

if TYPE_CHECKING:
    from biped.robots.planar6.pattern import Planar6GaitParams

__all__ = ["Planar6Hardware"]


class Planar6Hardware(HardwareStack):
    """planar6's two leg boards (right leg, then left leg) and its PC program."""

    # An hour of the default gait: 3600 steps plan in 5 s and 0.33 GB.
    max_steps = 3600
    ports_note = "two (right leg, then left leg)"
    controllers_note = "a chapter-6 gain set (pid_II)"
    firmware_note = (
        "python (emulated), c (the ATmega16 firmware's core, compiled with the system C "
        "compiler) or avr (the ATmega16 image itself on simavr: avr-gcc and libsimavr)"
    )

    def joint_plant(self, dt_s: float) -> Plant:
        from biped.robots.planar6.joint_model import planar6_plant

        return planar6_plant(dt_s=dt_s)

    def mujoco_plant(self, dt_s: float) -> Plant:
        require_mujoco()
        from biped.robots.planar6.stand import planar6_mujoco_plant

        plant: Plant = planar6_mujoco_plant(dt_s)
        return plant

    def emulator(self, baud: int, plant: str, firmware: str) -> Emulator:
        from biped.robots.planar6.emulator import Planar6Emulator

        return Planar6Emulator(baud, self.plant(plant, 0.01), firmware=firmware, eeprom_block=None)

    def check_run(self, ports: Sequence[str], controller: str | None, steps: int) -> str:
        from biped.actuation.pid import GAIN_SETS

        controller = controller or "pid_II"
        if controller not in GAIN_SETS:
            raise ValidationError("--controller", controller, f"one of {list(GAIN_SETS)}")
        if len(ports) != 2:
            raise ValidationError("--port", ports, "two ports for planar6: right leg, left leg")
        check_steps(steps, self.max_steps)
        return controller

    def run_gait(self, steps: int) -> Planar6GaitParams:
        from biped.robots.planar6.pattern import Planar6GaitParams

        return Planar6GaitParams(steps=steps)

    def run(
        self,
        transports: Sequence[Transport],
        gait: PlannedGait,
        baud: int,
        controller: str,
        config: ProgramConfig,
        log: Path | None,
    ) -> RunResult:
        from biped.actuation.pid import DutyPID, load_gain_set
        from biped.robots.planar6 import Planar6Params
        from biped.robots.planar6.gait import plan_walk
        from biped.robots.planar6.latency import count_rad
        from biped.robots.planar6.params import shipped_parameters
        from biped.robots.planar6.pattern import Planar6GaitParams
        from biped.robots.planar6.program import run_planar6

        if not isinstance(gait, Planar6GaitParams):
            raise ValidationError("gait", type(gait).__name__, "a Planar6GaitParams")
        walk = plan_walk(Planar6Params.load(), gait)
        pid = DutyPID(load_gain_set(controller, shipped_parameters()))
        return run_planar6(transports, walk.joints, pid, count_rad(), config, log)
