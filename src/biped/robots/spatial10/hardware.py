"""spatial10's hardware stack for ``biped emulate`` and ``biped run``: a master, three slaves.

The boards are emulated by :class:`biped.robots.spatial10.emulator.Spatial10Emulator`
(Python firmware only); the PC program, :func:`biped.robots.spatial10.program.run_spatial10`,
uploads the walk to the master's EEPROM over its one link and starts it; the slaves run
their LQ servo.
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
    from biped.robots.spatial10.gait import Spatial10GaitParams, Spatial10Walk

__all__ = ["Spatial10Hardware", "check_fits_the_master"]


def check_fits_the_master(walk: Spatial10Walk, steps: int) -> None:
    """Refuse a walk the master's EEPROM cannot hold.

    Args:
        walk: The planned walk.
        steps: Its steps, as ``--steps`` gave them.
    """
    from biped.robots.spatial10.program import upload_frames
    from biped.robots.spatial10.protocol import EEPROM_BYTES, WalkHeader, upload_bytes

    needed = upload_bytes(WalkHeader.decode(upload_frames(walk)[0].payload))
    if needed > EEPROM_BYTES:
        raise ValidationError(
            "--steps",
            steps,
            f"a walk the master's {EEPROM_BYTES}-byte EEPROM holds ({steps} steps need "
            f"{needed} bytes)",
        )


class Spatial10Hardware(HardwareStack):
    """spatial10's master (the one serial link) and slaves, and its PC program."""

    # The master holds at most 7 steps of its gait in its EEPROM.
    max_steps = 7
    steps_note = "the master's 4 KB EEPROM"
    controllers_note = "lq_servo (on the slaves)"

    def joint_plant(self, dt_s: float) -> Plant:
        from biped.robots.spatial10.joint_model import spatial10_plant

        return spatial10_plant(dt_s=dt_s, potentiometer=True)

    def mujoco_plant(self, dt_s: float) -> Plant:
        require_mujoco()
        from biped.robots.spatial10.stand import spatial10_mujoco_plant

        plant: Plant = spatial10_mujoco_plant(dt_s)
        return plant

    def emulator(self, baud: int, plant: str, firmware: str) -> Emulator:
        from biped.robots.spatial10.emulator import Spatial10Emulator

        if firmware != "python":
            raise ValidationError("--firmware", firmware, "'python' for spatial10")
        return Spatial10Emulator(baud, self.plant(plant, 1e-3))

    def check_run(self, ports: Sequence[str], controller: str | None, steps: int) -> str:
        if controller not in (None, "lq_servo"):
            raise ValidationError("--controller", controller, "lq_servo (on the slaves)")
        if len(ports) != 1:
            raise ValidationError("--port", ports, "one port for spatial10: the master")
        check_steps(steps, self.max_steps)
        return "lq_servo"

    def run_gait(self, steps: int) -> Spatial10GaitParams:
        from biped.robots.spatial10.gait import Spatial10GaitParams

        return Spatial10GaitParams.load(
            steps=steps, step_period_s=1.0, double_support_s=0.4, hold_s=0.5, n_preview=600
        )

    def run(
        self,
        transports: Sequence[Transport],
        gait: PlannedGait,
        baud: int,
        controller: str,
        config: ProgramConfig,
        log: Path | None,
    ) -> RunResult:
        from biped.robots.spatial10 import Spatial10Params
        from biped.robots.spatial10.gait import Spatial10GaitParams, plan_walk
        from biped.robots.spatial10.program import run_spatial10

        if not isinstance(gait, Spatial10GaitParams):
            raise ValidationError("gait", type(gait).__name__, "a Spatial10GaitParams")
        walk = plan_walk(Spatial10Params.load(), gait)
        check_fits_the_master(walk, gait.steps)
        return run_spatial10(transports[0], walk, baud, config, log)
