"""The machine's memory, the share one run may take, the refusal, the measurement."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np
import pytest

from biped import resources
from biped.errors import BipedError, ValidationError
from biped.resources import (
    MEMORY_SHARE,
    Estimate,
    ResourceError,
    available_memory_bytes,
    check_memory,
    format_bytes,
    format_duration,
    largest_fitting,
    measure,
    memory_limit_bytes,
)

GIB = 2**30
linux = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")


@linux
def test_available_memory_is_memavailable_at_most() -> None:
    fields = dict(line.split(":", 1) for line in Path("/proc/meminfo").read_text().splitlines())
    total = int(fields["MemTotal"].split()[0]) * 1024
    available = int(fields["MemAvailable"].split()[0]) * 1024
    measured = available_memory_bytes()
    assert 0 < measured <= total
    # Read twice on a busy machine: within 1 GiB of each other (a control group can only
    # lower it).
    assert measured <= available + GIB


def test_without_memavailable_the_free_pages_are_used(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(resources, "_meminfo_available_bytes", lambda: None)
    monkeypatch.setattr(resources, "_cgroup_room_bytes", lambda: None)
    free = os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    assert abs(available_memory_bytes() - free) < GIB  # free pages move on a busy machine


def test_a_control_group_limit_lowers_what_is_available(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(resources, "_cgroup_room_bytes", lambda: 12345)
    assert available_memory_bytes() == 12345


def test_one_run_may_take_half_of_the_available_memory() -> None:
    assert MEMORY_SHARE == 0.5
    assert memory_limit_bytes(available_bytes=22 * GIB) == 11 * GIB


def test_the_refusal_names_option_value_estimate_limit_and_what_fits() -> None:
    per_step = 80 * 2**20  # a run of 80 MiB a step
    with pytest.raises(ResourceError) as caught:
        check_memory(
            "--steps",
            1_000_000,
            1_000_000 * per_step,
            lambda limit: (
                f"at most {largest_fitting(lambda k: k * per_step, 2, 10**6, limit)} steps fit"
            ),
            available_bytes=22 * GIB,
        )
    error = caught.value
    assert isinstance(error, ValidationError) and isinstance(error, BipedError)
    assert (error.field, error.value) == ("--steps", 1_000_000)
    assert error.needed_bytes == 1_000_000 * per_step
    assert error.limit_bytes == 11 * GIB
    assert str(error) == (
        "--steps 1000000 needs about 76.3 TiB of memory; this machine can give 11 GiB (50% of "
        "the 22 GiB available); at most 140 steps fit"
    )


def test_a_run_that_fits_passes_and_what_fits_is_not_computed() -> None:
    def never(limit: float) -> str:
        raise AssertionError("only for a refusal")

    check_memory("--steps", 10, 5 * GIB, never, available_bytes=10 * GIB)


def test_largest_fitting_finds_the_last_size_under_the_limit() -> None:
    def memory_of(k: int) -> float:
        return 1000.0 + 7.0 * k

    assert largest_fitting(memory_of, 2, 10**9, 1000.0 + 7.0 * 123_456) == 123_456
    assert largest_fitting(memory_of, 2, 10**9, 1000.0 + 7.0 * 123_456 - 1) == 123_455
    assert largest_fitting(memory_of, 2, 50, 1e9) == 50
    assert largest_fitting(memory_of, 2, 50, 1000.0) is None


def test_sizes_and_durations_read_as_people_write_them() -> None:
    assert format_bytes(512) == "512 B"
    assert format_bytes(740 * 2**20) == "740 MiB"
    assert format_bytes(74.5 * GIB) == "74.5 GiB"
    assert format_bytes(11 * GIB) == "11 GiB"
    assert format_duration(4.2) == "4.2 s"
    assert format_duration(42.0) == "42 s"
    assert format_duration(720.0) == "12 min"
    assert format_duration(3.5 * 3600) == "3.5 h"
    assert format_duration(41 * 86400) == "41 days"


def test_an_estimate_is_finite_and_not_negative() -> None:
    with pytest.raises(ValidationError):
        Estimate(-1.0, 0.0)
    with pytest.raises(ValidationError):
        Estimate(1.0, float("inf"))


@linux
def test_measure_sees_an_array_the_function_fills() -> None:
    size = 64 * 2**20

    def fill() -> None:
        block = np.ones(size // 8)
        assert block.sum() == size // 8

    measured = measure(fill)
    # The array itself plus the interpreter's few pages: within 10 % above, never below.
    assert size * 0.98 <= measured.memory_bytes <= size * 1.1
    assert measured.time_s > 0.0


@linux
def test_measure_reports_what_the_function_raised() -> None:
    def fail() -> None:
        raise KeyError("no such robot")

    with pytest.raises(RuntimeError, match="KeyError"):
        measure(fail)
