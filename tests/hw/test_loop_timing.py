"""Nothing the control loop does waits on stderr, a first import or the disk; line trouble
is named when a run stops."""

from __future__ import annotations

import logging
import random
import threading
import time
import warnings
from collections.abc import Iterator
from pathlib import Path

import pytest
from hw_support import planar6_walk

from biped.actuation.pid import DutyPID, load_gain_set
from biped.cli.logs import configure_logging
from biped.hw.datalog import RunLog
from biped.hw.loop_logging import offloaded_logging
from biped.hw.run import line_trouble
from biped.hw.transport import open_serial
from biped.hw.virtual import VirtualBench
from biped.robots.planar6.emulator import Planar6Emulator
from biped.robots.planar6.latency import count_rad
from biped.robots.planar6.params import shipped_parameters
from biped.robots.planar6.program import run_planar6


def _pid() -> DutyPID:
    return DutyPID(load_gain_set("pid_II", shipped_parameters()))


class _Recorder(logging.Handler):
    """Keeps each record's message and the thread that handled it."""

    def __init__(self) -> None:
        super().__init__()
        self.seen: list[tuple[str, str]] = []
        self.warmed = 0

    def warm_up(self) -> None:
        self.warmed += 1

    def emit(self, record: logging.LogRecord) -> None:
        self.seen.append((record.getMessage(), threading.current_thread().name))


@pytest.fixture
def recorder() -> Iterator[_Recorder]:
    logger = logging.getLogger("biped")
    handler = _Recorder()
    logger.addHandler(handler)
    old_level = logger.level
    logger.setLevel(logging.INFO)
    yield handler
    logger.removeHandler(handler)
    logger.setLevel(old_level)


def test_records_and_warnings_are_written_by_another_thread(recorder: _Recorder) -> None:
    logger = logging.getLogger("biped.hw")
    before = warnings.showwarning
    with offloaded_logging():
        assert recorder.warmed == 1  # its one-off work, before the loop
        assert recorder not in logging.getLogger("biped").handlers
        logger.warning("bad_crc:%s", "left leg")
        with warnings.catch_warnings():
            warnings.simplefilter("always")  # not the test run's "error"
            warnings.warn("a warning in the loop", RuntimeWarning, stacklevel=1)
    # Every record was written by the time the block ended, none by the loop's thread.
    messages = [m for m, _ in recorder.seen]
    assert messages[0] == "bad_crc:left leg"
    assert "RuntimeWarning: a warning in the loop" in messages[1]
    loop = threading.current_thread().name
    assert all(thread != loop for _, thread in recorder.seen)
    assert warnings.showwarning is before and recorder in logging.getLogger("biped").handlers


def test_a_background_log_writes_what_an_inline_one_does(tmp_path: Path) -> None:
    rows = [[k, k * 0.01, 1.0 / (k + 3), -2.5e-7 * k] for k in range(300)]
    for background in (False, True):
        log = RunLog(tmp_path / f"{background}.csv", ["a", "b", "c", "d"], ["h"], 0.05, background)
        for k, row in enumerate(rows):
            if k == 7:
                log.event("bad_crc:left")
            log.row(row)
        log.comment("worst tick 1.0 ms")
        log.event("stop:completed")
        log.close()
        assert log.error is None and log.rows == 300
    inline, threaded = ((tmp_path / f"{b}.csv").read_text() for b in (False, True))
    assert threaded == inline
    lines = inline.splitlines()
    assert lines[-2:] == ["# worst tick 1.0 ms", "# events after the last row: stop:completed"]
    assert lines[2 + 7].endswith(",bad_crc:left")


def test_a_background_log_is_on_disk_within_its_flush_interval(tmp_path: Path) -> None:
    path = tmp_path / "r.csv"
    log = RunLog(path, ["a"], (), 0.05, background=True)
    log.row([1.0])
    time.sleep(0.3)  # a killed program leaves what the thread wrote
    assert path.read_text().splitlines()[-1] == "1.0,"
    log.close()


def test_line_trouble_counts_and_rates() -> None:
    text = line_trouble(
        [
            ("right", {"frames_bad_crc": 0, "commands_missed": 0}),
            ("left", {"link_errors_reported": 40, "commands_missed": 80, "bytes_skipped": 3}),
        ],
        2.0,
    )
    assert text == (
        "line trouble in 2.0 s: left: 3 bytes skipped toward the PC (1.5/s), 40 periods the "
        "board saw bad bytes (20.0/s), 80 periods the board got no command (40.0/s)"
    )
    assert line_trouble([("right", {"frames_bad_crc": 0})], 1.0) == ""
    recent = line_trouble(
        [("left", {"commands_missed": 11, "sync_lost": 1})], 4.0, [{"commands_missed": 10}]
    )
    assert recent == (
        "line trouble in 4.0 s: left: 1 resync toward the PC (0.2/s; 0 in the last 1.0 s), "
        "11 periods the board got no command (2.8/s; 10 in the last 1.0 s)"
    )


def test_a_stop_on_a_noisy_line_toward_a_board_names_the_line() -> None:
    # One random byte every 10 ms toward the left board from 0.5 s on: it loses its
    # commands and brakes; the PC's stop message says what the line did.
    walk = planar6_walk(3)
    emulator = Planar6Emulator(9600, q0_rad=walk.q[0], open_ptys=False)
    bench = VirtualBench(emulator)
    noise = random.Random(5)
    for k in range(50, 400):
        bench.inject_down(1, bytes([noise.randrange(256)]), k * 0.01)
    result = run_planar6(bench.ports, walk, _pid(), count_rad(), clock=bench.clock)
    assert result.stop_reason != "completed"
    assert result.line.startswith("line trouble in ") and "left-leg controller: " in result.line
    assert "right-leg controller" not in result.line  # its line was clean
    assert result.message.endswith(result.line)
    left = result.line.partition("left-leg controller: ")[2]
    assert "periods the board got no command (" in left and " in the last " in left
    # The noise began 0.5 s in: the last second (or the whole run, when shorter) holds
    # what the board missed.
    last = int(left.partition("periods the board got no command (")[2].split("; ")[1].split()[0])
    assert last >= 5 and f"{result.counters['commands_missed']} periods" in left
    missed = result.counters["commands_missed"] + result.counters["link_errors_reported"]
    assert missed >= 5


@pytest.mark.slow
@pytest.mark.realtime
def test_noise_toward_the_pc_costs_the_loop_no_overrun(tmp_path: Path) -> None:
    # The command line's logging (Rich on stderr), and three noise bytes toward the PC:
    # each spoils a frame, whose warning is the run's first (Rich's import, 50-80 ms, in the
    # loop before). Now the loop only queues the records.
    configure_logging()
    walk = planar6_walk(3)
    emulator = Planar6Emulator(baud=115200, q0_rad=walk.q[0], watchdog_s=1.0)
    noise = random.Random(7)
    for at_s in (0.6, 1.2, 1.8):
        link = noise.randrange(2)
        byte = bytes([noise.randrange(256)])
        emulator.at(at_s, lambda link=link, byte=byte: emulator.transports[link].write(byte))
    emulator.start(duration_s=30.0)
    ports = [open_serial(p, 115200) for p in emulator.ports]
    try:
        result = run_planar6(ports, walk, _pid(), count_rad(), log_path=tmp_path / "r.csv")
    finally:
        for port in ports:
            port.close()
        emulator.close()
        for handler in list(logging.getLogger("biped").handlers):
            logging.getLogger("biped").removeHandler(handler)
    assert result.stop_reason == "completed", result.message
    assert result.counters["bytes_skipped"] > 0  # the noise reached the PC
    assert result.counters["overruns"] == 0
    assert result.worst_tick_ms < 10.0  # a period
    # The worst tick is in the log's last lines.
    assert "# worst tick " in (tmp_path / "r.csv").read_text()
