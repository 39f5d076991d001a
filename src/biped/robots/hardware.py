"""A robot's hardware stack as ``biped emulate`` and ``biped run`` reach it: its boards'
emulator, its plants, and its PC program, without the commands naming the robot.

A robot that has boards returns a :class:`HardwareStack` from
:meth:`biped.robots.robot.Robot.hardware`. The commands check what every robot shares (the
line rate, the ports being different, the tracking limit against the robot's narrowest
joint range, the log file), then ask the stack for the rest: which firmware and plants it
emulates, how many ports and steps and which controllers it takes, the gait it walks (whose
size the memory check prices), and the run itself over ports already open.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from pathlib import Path
from typing import ClassVar

from biped.errors import ValidationError
from biped.hw.emulator import PLANTS, Emulator
from biped.hw.run import ProgramConfig, RunResult
from biped.hw.transport import Transport
from biped.robots.plan_size import PlannedGait
from biped.sim.plant import Plant

__all__ = ["FIRMWARES", "HardwareStack", "check_steps", "require_mujoco"]

FIRMWARES: tuple[str, ...] = ("python", "c", "avr")
"""Firmware an emulator may run: its program in Python, or the boards' C core compiled."""


def require_mujoco() -> None:
    """Check that MuJoCo loads, for a robot's plant on a test stand.

    Raises:
        ValidationError: MuJoCo cannot be loaded (the message offers ``--plant joint``).
    """
    try:
        import mujoco  # noqa: F401
    except ImportError as error:
        raise ValidationError(
            "--plant", "mujoco", f"'joint': the MuJoCo plant cannot be loaded ({error})"
        ) from error


def check_steps(steps: int, largest: int) -> None:
    """``--steps`` of ``biped run``: an integer in [2, ``largest``].

    Args:
        steps: Steps asked for.
        largest: The most steps the robot's run walks.
    """
    if not 2 <= steps <= largest:
        raise ValidationError("--steps", steps, f"an integer in [2, {largest}]")


class HardwareStack(ABC):
    """A robot's boards: their emulator, the plants under it, and the PC program.

    Attributes:
        max_steps: The most steps ``biped run`` walks.
        ports_note: What ``--port`` takes for this robot (``biped run --help``), or "".
        steps_note: Why :attr:`max_steps` (``biped run --help``), or "".
        controllers_note: The controllers ``--controller`` takes (``biped run --help``).
        firmware_note: The firmware ``--firmware`` picks (``biped emulate --help``), or ""
            where the robot emulates only its Python firmware.
    """

    max_steps: ClassVar[int]
    ports_note: ClassVar[str] = ""
    steps_note: ClassVar[str] = ""
    controllers_note: ClassVar[str]
    firmware_note: ClassVar[str] = ""

    @abstractmethod
    def joint_plant(self, dt_s: float) -> Plant:
        """The joint-level plant the emulated boards read and drive.

        Args:
            dt_s: Control period in [s].
        """

    @abstractmethod
    def mujoco_plant(self, dt_s: float) -> Plant:
        """The robot on a test stand in MuJoCo (:func:`require_mujoco` first).

        Args:
            dt_s: Control period in [s].

        Raises:
            ValidationError: MuJoCo cannot be loaded.
        """

    def plant(self, kind: str, dt_s: float) -> Plant:
        """The plant an emulator drives: ``"joint"`` or ``"mujoco"`` (:data:`PLANTS`).

        ``"mujoco"`` is the robot on a test stand: the emulator needs a plant whose sensors
        read like the boards' and that cannot fall over.

        Args:
            kind: One of :data:`biped.hw.emulator.PLANTS`.
            dt_s: Control period in [s].

        Raises:
            ValidationError: An unknown plant, or MuJoCo cannot be loaded.
        """
        if kind == "joint":
            return self.joint_plant(dt_s)
        if kind != "mujoco":
            raise ValidationError("--plant", kind, f"one of {list(PLANTS)}")
        return self.mujoco_plant(dt_s)

    @abstractmethod
    def emulator(self, baud: int, plant: str, firmware: str) -> Emulator:
        """The robot's boards on ptys (``biped emulate``), over a plant of ``plant``'s kind.

        Args:
            baud: Line rate in [bit/s].
            plant: One of :data:`biped.hw.emulator.PLANTS`.
            firmware: One of :data:`FIRMWARES`.

        Raises:
            ValidationError: A plant or firmware the robot's boards cannot have.
        """

    @abstractmethod
    def check_run(self, ports: Sequence[str], controller: str | None, steps: int) -> str:
        """Check ``biped run``'s robot-specific options; return the controller to run.

        Args:
            ports: The ``--port`` paths, all different.
            controller: ``--controller``; the robot's default when None.
            steps: ``--steps``.

        Raises:
            ValidationError: A controller, a number of ports or of steps the robot does not
                take, named by its option.
        """

    @abstractmethod
    def run_gait(self, steps: int) -> PlannedGait:
        """The gait ``biped run`` walks in ``steps`` steps (its size is checked first).

        Args:
            steps: Number of steps.
        """

    @abstractmethod
    def run(
        self,
        transports: Sequence[Transport],
        gait: PlannedGait,
        baud: int,
        controller: str,
        config: ProgramConfig,
        log: Path | None,
    ) -> RunResult:
        """Plan ``gait`` and walk it through the boards on ``transports`` (open).

        Args:
            transports: One open link per port, in the order given.
            gait: The gait of :meth:`run_gait`.
            baud: Line rate in [bit/s].
            controller: The controller of :meth:`check_run`.
            config: The PC program's settings (tracking limit).
            log: CSV log of every tick, or None.

        Raises:
            ValidationError: The planned walk does not fit the boards.
        """
