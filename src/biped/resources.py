"""What one run may take of the machine, and a check that refuses a run that would not fit.

A command estimates its peak memory from its arguments before any work starts (the cost
models are in :mod:`biped.jobs.budget`) and calls :func:`check_memory`; a run that would need
more than :data:`MEMORY_SHARE` of the memory the machine has available is refused with a
:class:`ResourceError` that names the option, its value, the estimate, the limit and what
would fit, instead of growing until the kernel kills it.
"""

from __future__ import annotations

import json
import math
import os
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from biped.errors import ValidationError

__all__ = [
    "MEMORY_SHARE",
    "Estimate",
    "ResourceError",
    "available_memory_bytes",
    "check_memory",
    "check_size",
    "format_bytes",
    "format_duration",
    "largest_fitting",
    "measure",
    "memory_limit_bytes",
]

MEMORY_SHARE = 0.5
"""Share of the available memory one run may plan to use.

Half: the rest stays with the other programs on the machine (whose use can grow while the run
goes on) and covers the estimate's own error, so that a run that is accepted does not push
the machine into swapping or the kernel's out-of-memory killer."""

_CGROUP = Path("/sys/fs/cgroup")


@dataclass(frozen=True)
class Estimate:
    """What a run will take: its peak memory above the running command, and its time.

    Attributes:
        memory_bytes: Peak resident memory the run adds in [B].
        time_s: Wall time in [s] (on the machine the cost models were measured on).
    """

    memory_bytes: float
    time_s: float

    def __post_init__(self) -> None:
        for name in ("memory_bytes", "time_s"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValidationError(name, value, "a finite number >= 0")


class ResourceError(ValidationError):
    """A run would need more memory than this machine can give it (exit status 2).

    Attributes:
        field: The option that sets the run's size, as the user spells it (``--steps``), or
            the command when no option does.
        value: Its value (``""`` with a command).
        valid: What would fit (``"at most 150000 steps fit"``).
        needed_bytes: The run's estimated peak memory in [B].
        limit_bytes: What one run may take here in [B] (:func:`memory_limit_bytes`).
        available_bytes: The memory the machine has available in [B].
    """

    def __init__(
        self,
        field: str,
        value: object,
        valid: str,
        needed_bytes: float,
        limit_bytes: float,
        available_bytes: float,
    ) -> None:
        super().__init__(field, value, valid)
        self.needed_bytes = needed_bytes
        self.limit_bytes = limit_bytes
        self.available_bytes = available_bytes
        subject = field if value == "" else f"{field} {value}"
        self.args = (
            f"{subject} needs about {format_bytes(needed_bytes)} of memory; this machine "
            f"can give {format_bytes(limit_bytes)} ({MEMORY_SHARE:.0%} of the "
            f"{format_bytes(available_bytes)} available); {valid}",
        )


def _read_int(path: Path) -> int | None:
    try:
        text = path.read_text().split()[0]
    except (OSError, IndexError):
        return None
    return int(text) if text.isdigit() else None


def _cgroup_room_bytes() -> int | None:
    """What the process's control group still allows (cgroup v2, else v1), None if unbounded.

    (v1 counts the page cache as used, so the room it gives errs low.)
    """
    v1 = _CGROUP / "memory"
    for limit_file, usage_file in (
        (_CGROUP / "memory.max", _CGROUP / "memory.current"),
        (v1 / "memory.limit_in_bytes", v1 / "memory.usage_in_bytes"),
    ):
        limit, usage = _read_int(limit_file), _read_int(usage_file)
        # cgroup v1 writes "no limit" as a huge number (about 2**63).
        if limit is not None and usage is not None and limit < 2**60:
            return max(0, limit - usage)
    return None


def _meminfo_available_bytes() -> int | None:
    """``MemAvailable`` of ``/proc/meminfo`` in [B]; None where there is none (not Linux)."""
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemAvailable:"):
                return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        return None
    return None


def available_memory_bytes() -> int:
    """Memory a new allocation can get without swapping, in [B].

    Linux's ``MemAvailable`` (free memory plus the page cache and buffers it can drop), or
    the free pages where ``/proc/meminfo`` is missing; the room left in the process's control
    group (a container's limit) when that is smaller.
    """
    available = _meminfo_available_bytes()
    if available is None:
        available = os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    room = _cgroup_room_bytes()
    return min(available, room) if room is not None else available


def memory_limit_bytes(available_bytes: int | None = None) -> int:
    """What one run may take: :data:`MEMORY_SHARE` of the available memory, in [B].

    Args:
        available_bytes: The available memory in [B]; :func:`available_memory_bytes` when
            None.
    """
    available = available_memory_bytes() if available_bytes is None else available_bytes
    return int(MEMORY_SHARE * available)


def largest_fitting(
    memory_of: Callable[[int], float], low: int, high: int, limit_bytes: float
) -> int | None:
    """Largest ``k`` in ``[low, high]`` with ``memory_of(k) <= limit_bytes``, by bisection.

    Args:
        memory_of: Estimated peak memory in [B] of a run of size ``k``, non-decreasing in k.
        low: Smallest size that is valid.
        high: Largest size to consider.
        limit_bytes: The limit in [B].

    Returns:
        The size, or None when not even ``low`` fits.
    """
    if memory_of(low) > limit_bytes:
        return None
    fits, too_big = low, high + 1
    while too_big - fits > 1:
        middle = (fits + too_big) // 2
        if memory_of(middle) <= limit_bytes:
            fits = middle
        else:
            too_big = middle
    return fits


def check_memory(
    option: str,
    value: object,
    needed_bytes: float,
    what_fits: Callable[[float], str],
    available_bytes: int | None = None,
) -> None:
    """Refuse a run whose estimated peak memory is more than one run may take here.

    Args:
        option: The option that sets the run's size, as the user spells it (``--steps``).
        value: Its value.
        needed_bytes: The run's estimated peak memory in [B].
        what_fits: Given the limit in [B], says what would fit (``"at most 150000 steps
            fit"``); called only when the run is refused.
        available_bytes: The available memory in [B]; :func:`available_memory_bytes` when
            None.

    Raises:
        ResourceError: The run would not fit.
    """
    available = available_memory_bytes() if available_bytes is None else available_bytes
    limit = memory_limit_bytes(available)
    if needed_bytes > limit:
        raise ResourceError(option, value, what_fits(limit), needed_bytes, limit, available)


def check_size(
    option: str,
    value: int,
    estimate_of: Callable[[int], Estimate],
    smallest: int,
    unit: str,
    hint: str,
    available_bytes: int | None = None,
) -> Estimate:
    """Check a run whose size an integer option sets; refuse it, naming what fits, if too big.

    Args:
        option: The option, as the user spells it (``--steps``).
        value: Its value.
        estimate_of: The run's estimate for a value of the option, non-decreasing in it.
        smallest: The smallest valid value.
        unit: What the option counts, plural (``"steps"``).
        hint: What else to change when not even ``smallest`` fits (``"lower --rate"``).
        available_bytes: The available memory in [B]; :func:`available_memory_bytes` when
            None.

    Returns:
        The estimate of the run as asked.

    Raises:
        ResourceError: The run would not fit in memory.
    """
    estimate = estimate_of(value)

    def what_fits(limit_bytes: float) -> str:
        largest = largest_fitting(
            lambda size: estimate_of(size).memory_bytes, smallest, value, limit_bytes
        )
        if largest is None:
            return f"not even {option} {smallest} fits; {hint}"
        return f"at most {largest} {unit} fit"

    check_memory(option, value, estimate.memory_bytes, what_fits, available_bytes)
    return estimate


def format_bytes(size_bytes: float) -> str:
    """A size for people: ``"740 MiB"``, ``"74.5 GiB"`` (binary units, 3 digits).

    Args:
        size_bytes: The size in [B].
    """
    value = float(size_bytes)
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if abs(value) < 1000.0 or unit == "PiB":
            return f"{value:.3g} {unit}" if unit != "B" else f"{value:.0f} B"
        value /= 1024.0
    raise AssertionError("unreachable")  # pragma: no cover


def format_duration(time_s: float) -> str:
    """A duration for people: ``"40 s"``, ``"12 min"``, ``"3.5 h"``, ``"41 days"``.

    Args:
        time_s: The duration in [s].
    """
    if time_s < 120.0:
        return f"{time_s:.2g} s" if time_s < 10.0 else f"{time_s:.0f} s"
    if time_s < 7200.0:
        return f"{time_s / 60.0:.0f} min"
    if time_s < 3 * 86400.0:
        return f"{time_s / 3600.0:.1f} h"
    return f"{time_s / 86400.0:.3g} days"


def _resident_bytes() -> int:
    """The process's resident memory now, in [B] (Linux ``/proc``)."""
    with open("/proc/self/statm", encoding="ascii") as stream:
        return int(stream.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


class _PeakSampler:
    """The largest resident memory seen while a ``with`` block runs, read every 2 ms [B]."""

    def __init__(self) -> None:
        import threading

        self.peak = 0
        self._done = threading.Event()
        self._thread = threading.Thread(target=self._sample, daemon=True)

    def _sample(self) -> None:
        while True:
            self.peak = max(self.peak, _resident_bytes())
            if self._done.wait(0.002):
                return

    def __enter__(self) -> _PeakSampler:
        self._thread.start()
        return self

    def __exit__(self, *_: object) -> None:
        self._done.set()
        self._thread.join()


def measure(function: Callable[[], object]) -> Estimate:
    """Run ``function`` in a forked child and measure it: what the cost models are fitted to.

    The child starts with everything the caller has imported; its peak resident memory
    (``getrusage``'s, or the largest sampled every 2 ms where that is more) above its
    resident memory at the start is the peak the function adds.
    Linux only (``fork``, ``/proc``).

    Args:
        function: The work to measure; what it returns is dropped.

    Returns:
        Its peak memory and wall time.

    Raises:
        RuntimeError: The function raised, or the child died (the message says how).
    """
    import resource  # POSIX only: imported where it is used

    read_end, write_end = os.pipe()
    pid = os.fork()
    if pid == 0:  # pragma: no cover - runs in the child, which reports through the pipe
        status = 1
        try:
            os.close(read_end)
            start = _resident_bytes()
            sampled = _PeakSampler()
            begin = time.perf_counter()
            try:
                with sampled:
                    function()
                elapsed = time.perf_counter() - begin
                # The kernel's high-water mark misses memory given back by madvise (glibc
                # trimming a thread's arena), so the sampled peak stands beside it.
                peak = max(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024, sampled.peak)
                report: dict[str, object] = {
                    "memory_bytes": max(0, peak - start),
                    "time_s": elapsed,
                }
            except BaseException as error:  # reported to the parent
                report = {"error": f"{type(error).__name__}: {error}"}
            os.write(write_end, json.dumps(report).encode())
            status = 0
        finally:
            sys.stdout.flush()
            os._exit(status)
    os.close(write_end)
    with os.fdopen(read_end, "rb") as stream:
        data = stream.read()
    _, status = os.waitpid(pid, 0)
    if not data:
        raise RuntimeError(f"the measured child died (wait status {status})")
    result: dict[str, Any] = json.loads(data)
    if "error" in result:
        raise RuntimeError(f"the measured function raised {result['error']}")
    return Estimate(float(result["memory_bytes"]), float(result["time_s"]))
