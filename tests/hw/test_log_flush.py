"""A run killed at any moment leaves at most one second of its log unwritten."""

from __future__ import annotations

import csv
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

_SCRIPT = """
from pathlib import Path
import sys
from biped.actuation.pid import DutyPID, load_gain_set
from biped.robots.planar6.pattern import Planar6GaitParams
from biped.robots.planar6.gait import plan_walk
from biped.robots.planar6.program import run_planar6
from biped.robots.planar6.emulator import Planar6Emulator
from biped.robots.planar6.latency import count_rad
from biped.hw.transport import open_serial
from biped.robots.planar6 import Planar6Params
from biped.robots.planar6.params import shipped_parameters as planar6_parameters

walk = plan_walk(Planar6Params.load(), Planar6GaitParams(steps=12)).joints
emulator = Planar6Emulator(baud=115200, q0_rad=walk.q[0])
emulator.start(duration_s=30.0)
ports = [open_serial(p, 115200) for p in emulator.ports]
pid = DutyPID(load_gain_set("pid_II", planar6_parameters()))
run_planar6(ports, walk, pid, count_rad(), log_path=Path(sys.argv[1]))
"""


def _rows(path: Path) -> list[list[str]]:
    if not path.exists():
        return []
    with path.open() as stream:
        return [r for r in csv.reader(stream) if r and not r[0].startswith("#")][1:]


@pytest.mark.slow
def test_killed_run_loses_at_most_one_second(tmp_path: Path) -> None:
    log = tmp_path / "killed.csv"
    process = subprocess.Popen([sys.executable, "-c", _SCRIPT, str(log)])
    try:
        deadline = time.monotonic() + 40.0
        while len(_rows(log)) < 150 and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(0.37)  # somewhere between two flushes
        killed_at = time.time()
        os.kill(process.pid, signal.SIGKILL)
        process.wait(timeout=10)
    finally:
        if process.poll() is None:
            process.kill()
    rows = _rows(log)
    complete = [r for r in rows if len(r) == len(rows[0])]
    assert len(complete) >= 150
    last_row_unix_s = float(complete[-1][2])
    assert killed_at - last_row_unix_s <= 1.0
