"""The hardware-safety attacks on planar6, replayed on the virtual-time bench: what happened.

    python benchmarks/attacks_planar6.py [--firmware python|c|avr]

For each attack of the safety review (docs/protocol.md, "Faults and what happens"), the PC
program runs the default 3-step walk at 9600 bit/s against the emulated boards
(:mod:`biped.hw.virtual`), and the bench goes on 15 s after the program has returned.
Printed per attack: the PC's stop reason and exit status, how long after the attack each
board's motors were all braked, and the samples after the PC's last command at which a
board still applied a command or drove a motor (both must be 0). Then the replays of a
recorded walk (after a reset, after 655.36 s, into a new run:
:func:`biped.robots.planar6.attacks.replay`) and, for each way the commands stop, how far the
plant's joints went (:func:`biped.robots.planar6.attacks.stop_excursion`, worst of six
instants).
"""

from __future__ import annotations

import argparse
import sys

from biped.actuation.pid import DutyPID, load_gain_set
from biped.errors import BipedError
from biped.hw.virtual import VirtualBench
from biped.robots.planar6 import Planar6Params
from biped.robots.planar6.attacks import REPLAYS, STOP_CAUSES, replay, stop_excursion
from biped.robots.planar6.emulator import Planar6Emulator
from biped.robots.planar6.gait import plan_walk
from biped.robots.planar6.latency import count_rad
from biped.robots.planar6.params import shipped_parameters as planar6_parameters
from biped.robots.planar6.pattern import Planar6GaitParams
from biped.robots.planar6.program import run_planar6
from biped.robots.planar6.protocol import STATUS_BOOTED, InfoFrame, UpFrame

ATTACK_S = 1.0
INSTANTS_S = (0.5, 0.9, 1.3, 1.7, 2.1, 2.5)


def _attacks() -> dict[str, tuple[str, object]]:
    return {
        "10 kB garbage toward the right board": ("down", bytes(range(256)) * 40),
        "PC paused 300 ms": ("pause", 0.3),
        "PC paused 2 s": ("pause", 2.0),
        "ports swapped": ("swap", None),
        "forged reboot info frame toward the PC": ("up", InfoFrame(1, 3, 0, 1).encode()),
        "forged BOOTED frame, counts +540": ("up", UpFrame(0, STATUS_BOOTED, (540, 0, 0)).encode()),
        "right board resets (a real reboot)": ("reset", None),
    }


def run(firmware: str) -> list[dict[str, object]]:
    """Every attack once; return the figures.

    Args:
        firmware: ``"python"``, ``"c"`` or ``"avr"`` (the AVR image on simavr).
    """
    walk = plan_walk(Planar6Params.load(), Planar6GaitParams(steps=3)).joints
    rows = []
    for name, (kind, arg) in _attacks().items():
        emulator = Planar6Emulator(9600, q0_rad=walk.q[0], firmware=firmware, open_ptys=False)
        bench = VirtualBench(emulator)
        ports = bench.ports
        if kind == "down":
            bench.inject_down(0, arg, ATTACK_S)  # type: ignore[arg-type]
        elif kind == "up":
            bench.inject_up(0, arg, ATTACK_S + 0.0051)  # type: ignore[arg-type]
        elif kind == "pause":
            bench.pause_pc(ATTACK_S, float(arg))  # type: ignore[arg-type]
        elif kind == "swap":
            ports = ports[::-1]
        else:
            bench.reset_board(0, ATTACK_S)
        controller = DutyPID(load_gain_set("pid_II", planar6_parameters()))
        try:
            result = run_planar6(ports, walk, controller, count_rad(), clock=bench.clock)
            outcome, status = result.stop_reason, 0 if result.stop_reason == "completed" else 3
        except BipedError as error:
            outcome, status = f"refused: {error}", 2
        last_command = bench.t
        bench.clock.sleep(15.0)
        braked_after = []
        for board in (0, 1):
            samples = [s for s in bench.trace if s.board == board and s.t_s >= ATTACK_S]
            first = next((s.t_s for s in samples if s.brake == 0b111), None)
            braked_after.append(None if first is None else round((first - ATTACK_S) * 1e3))
        late = [s for s in bench.trace if s.t_s > last_command + 0.025]
        rows.append(
            {
                "attack": name,
                "outcome": outcome,
                "exit": status,
                "braked_after_ms": braked_after,
                "applied_after_pc": sum(s.applied for s in late),
                "driving_after_pc": sum(s.driving for s in late),
            }
        )
    return rows


def main(argv: list[str] | None = None) -> int:
    """Print the table.

    Args:
        argv: Command-line arguments (``--firmware``).
    """
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--firmware", choices=("python", "c", "avr"), default="python")
    args = parser.parse_args(argv)
    for row in run(args.firmware):
        print(
            f"{row['attack']:42s} exit {row['exit']}  {str(row['outcome'])[:60]:60s} "
            f"braked after {row['braked_after_ms']} ms; after the PC's last command: "
            f"{row['applied_after_pc']} applied, {row['driving_after_pc']} driving"
        )
    for kind in REPLAYS:
        result = replay(kind, args.firmware)
        print(
            f"replay {kind:12s}: {result.played} of {result.recorded} recorded commands "
            f"played, {result.applied} applied, {result.driving} samples driving"
        )
    for cause in STOP_CAUSES:
        rows = [stop_excursion(cause, args.firmware, at_s=a) for a in INSTANTS_S]
        print(
            f"stop {cause:20s}: quiet after {max(r.quiet_after_ms for r in rows):.0f} ms; "
            f"beyond a stop at that instant {max(r.beyond_stop_deg for r in rows):.1f} deg, "
            f"moved {max(r.excursion_deg for r in rows):.1f} deg in 2 s "
            f"({', '.join(sorted({r.outcome for r in rows}))})"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
