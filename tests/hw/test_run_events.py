"""``biped run`` shows the link's faults as they happen (log records on stderr) and counts
each kind at the end: one frame corrupted on its way from an emulated board gives one log
line and a count of 1."""

from __future__ import annotations

import logging
import re

import pytest
from hw_support import emulator_process

from biped.cli.app import main
from biped.cli.logs import configure_logging, log_level
from biped.errors import ValidationError
from biped.hw import transport
from biped.hw.datalog import RunLog, describe_event
from biped.robots.planar6.protocol import UP_SYNC


class _CorruptOnce:
    """A port whose ``at``-th read that brings bytes has one bit flipped in one byte (not
    a sync byte, nor one made into a sync byte): the frame holding it fails its CRC."""

    def __init__(self, inner: transport.Transport, at: int) -> None:
        self.inner = inner
        self.at = at
        self.reads = 0
        self.corrupted = 0

    @property
    def name(self) -> str:
        return self.inner.name

    def fileno(self) -> int:
        return self.inner.fileno()

    def read(self) -> bytes:
        data = self.inner.read()
        if not data or self.corrupted:
            return data
        self.reads += 1
        if self.reads < self.at:
            return data
        for i, byte in enumerate(data):
            if UP_SYNC not in (byte, byte ^ 1):
                self.corrupted += 1
                return data[:i] + bytes([byte ^ 1]) + data[i + 1 :]
        return data

    def write(self, data: bytes) -> None:
        self.inner.write(data)

    def discard_output(self) -> None:
        self.inner.discard_output()

    def close(self) -> None:
        self.inner.close()


@pytest.mark.slow
def test_a_corrupted_frame_is_logged_as_it_happens_and_counted_at_the_end(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setenv("COLUMNS", "200")  # one record, one line
    opened: list[_CorruptOnce] = []
    real_open = transport.open_serial

    def open_serial(path: str, baud: int) -> transport.Transport:
        port = real_open(path, baud)
        if opened:  # the second board's port stays clean
            return port
        opened.append(_CorruptOnce(port, at=30))  # about 0.3 s into the run
        return opened[0]

    monkeypatch.setattr(transport, "open_serial", open_serial)
    with emulator_process("planar6", "--baud", "115200", "--duration", "60") as ports:
        args = ["run", "planar6", "--baud", "115200", "--steps", "2"]
        code = main([*args, *(a for p in ports for a in ("--port", p))])
    out, err = capsys.readouterr()
    # A loaded machine may stall the run after the corruption (a safe stop, 3): the
    # counts are printed all the same.
    assert code in (0, 3), err
    assert opened[0].corrupted == 1
    logged = [line for line in err.splitlines() if "bad_crc:" in line]
    assert len(logged) == 1, err
    assert "WARNING" in logged[0] and "failed its CRC" in logged[0]
    events = re.search(r"link events: (.*)", out, re.S)
    assert events is not None, out
    items = " ".join(events[1].split()).split(", ")
    counts = dict(item.rsplit(" ", 1) for item in items)
    assert counts["bad CRC"] == "1", counts
    assert {"sync lost", "dropped frames", "board resets", "overruns"} <= set(counts)


def test_the_level_of_v_and_log_level() -> None:
    assert [log_level(n, None) for n in (0, 1, 2, 5)] == [
        logging.WARNING,
        logging.INFO,
        logging.DEBUG,
        logging.DEBUG,
    ]
    assert log_level(2, "ERROR") == logging.ERROR  # --log-level wins
    with pytest.raises(ValidationError, match="--log-level"):
        log_level(0, "loud")


def test_a_run_logs_faults_as_warnings_and_the_rest_as_info(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setenv("COLUMNS", "200")
    assert describe_event("bad_crc:left leg board")[0] == logging.WARNING
    assert describe_event("stop:completed")[0] == logging.INFO
    assert describe_event("stop:link_timeout")[0] == logging.WARNING
    configure_logging()  # the default: warnings
    log = RunLog(None, ["t"])
    log.event("bad_crc:left leg board")
    log.event("stop:completed")
    err = capsys.readouterr().err
    assert "bad_crc:left leg board: a frame failed its CRC" in err
    assert "stop:completed" not in err
    configure_logging(1)  # -v: INFO too, through one handler (the first one is replaced)
    log.event("stop:completed")
    assert capsys.readouterr().err.count("stop:completed") == 1


def test_bad_log_level_is_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["--log-level", "loud", "robots"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("biped: error: --log-level = 'loud' is invalid") and err.count("\n") == 1
