"""How a recording and a new output are compared: text exactly, numbers within what CPUs move.

The same code gives numbers that differ in their last bits from one machine to another: the
BLAS kernel OpenBLAS picks for the CPU (``OPENBLAS_CORETYPE``) and the instructions numba
compiles the kernels for (``NUMBA_CPU_NAME``) change the order of the sums. What that moves
was measured on every recorded case, under OpenBLAS's Haswell, Sandybridge and Prescott
kernels and with numba compiling for a generic x86-64 (``docs/golden.md`` has the figures),
as the largest difference of a quantity over the largest magnitude of that quantity in the
file (a column of a CSV file, a key of a JSON file at any list index):

- plans and studies (no simulation: ``gait_*``, ``zmp_compare``, ``motor_compare``): at most
  6.6e-11;
- walks and benches (closed loop, MuJoCo contacts: ``walk_*``, ``bench_*``): at most 3.1e-10 on
  the logged trajectories, and 4e-14 m absolute on millimetre-small figures (foot slip).

Each number must be within ``rel × scale + floor`` of its recording, where ``scale`` is that
largest magnitude and ``floor`` is 1e-12 in the quantity's unit (SI, or the unit its name
ends in). ``rel`` is 1e-9 for a plan and 1e-8 for a walk: 15 and 12 times the largest spread
measured (a walk's summary minimum, such as its smallest planned margin, moves by up to
8.2e-10 of itself). A real change still fails: spatial10's first preview gain K2(1) times
(1 + 1e-6) moves its plan (``gait_spatial10``) by 8e-9 of scale, 8 times that case's
tolerance (the 4-step walk moves by 6.7e-9, inside a walk's); one sample of shift moves a
joint rate by up to 1.3 times its scale. Integers (counts, samples, steps) and every piece
of text must be equal.
"""

from __future__ import annotations

import csv
import io
import json
import re
from collections.abc import Iterator
from dataclasses import dataclass

# Tolerance relative to a quantity's largest magnitude, by kind of case.
REL_PLAN = 1e-9
REL_WALK = 1e-8
# An absolute floor in the quantity's own unit (named by the end of its name), for
# quantities whose recorded magnitude is itself at rounding level.
FLOOR_SI = 1e-12
_FLOOR_BY_SUFFIX = (("_mm", 1e-9), ("_deg", 1e-10), ("_deg_s", 1e-10), ("_pct", 1e-10))

# A number as Python, numpy's CSV writer or JSON prints it.
_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|nan|inf")
_INTEGER = re.compile(r"[-+]?\d+")


def relative_tolerance(case: str) -> float:
    """``REL_WALK`` for a case that simulates (``walk_*``, ``bench_*``), else ``REL_PLAN``."""
    return REL_WALK if case.startswith(("walk_", "bench_")) else REL_PLAN


def floor_of(quantity: str) -> float:
    """The absolute floor of a quantity, in the unit its name ends in."""
    name = quantity.rstrip("]").rstrip("[")
    for suffix, floor in _FLOOR_BY_SUFFIX:
        if name.endswith(suffix):
            return floor
    return FLOOR_SI


@dataclass(frozen=True)
class Number:
    """One number of a file: its quantity, where it is, its text."""

    quantity: str
    where: str
    text: str


def _json_items(value: object, path: str) -> Iterator[tuple[str, object]]:
    """Every leaf of a JSON value with its key path (list indices written ``[]``)."""
    if isinstance(value, dict):
        yield path, "{" + ",".join(sorted(value)) + "}"
        for key in sorted(value):
            yield from _json_items(value[key], f"{path}.{key}")
    elif isinstance(value, list):
        yield path, f"[{len(value)}]"
        for item in value:
            yield from _json_items(item, f"{path}[]")
    else:
        yield path, value


def split(name: str, text: str) -> tuple[list[str], list[Number]]:
    """A file as its text with the numbers taken out, and its numbers.

    A JSON file is read as JSON (keys, strings, booleans and nulls are its text); a CSV file
    by column (the header and any text cells); any other file line by line, all its numbers
    one quantity.
    """
    skeleton: list[str] = []
    numbers: list[Number] = []
    if name.endswith(".json"):
        for path, leaf in _json_items(json.loads(text), ""):
            if isinstance(leaf, int | float) and not isinstance(leaf, bool):
                numbers.append(Number(path, path, json.dumps(leaf)))
            else:
                skeleton.append(f"{path}={json.dumps(leaf)}")
        return skeleton, numbers
    if name.endswith(".csv"):
        rows = list(csv.reader(io.StringIO(text)))
        header = rows[0] if rows else []
        skeleton.append(",".join(header))
        for row_number, row in enumerate(rows[1:], start=2):
            skeleton.append(str(len(row)))
            for column, cell in zip(header, row, strict=False):
                if _NUMBER.fullmatch(cell.strip()):
                    numbers.append(Number(column, f"line {row_number}", cell.strip()))
                else:
                    skeleton.append(f"{column}={cell}")
        return skeleton, numbers
    for line_number, line in enumerate(text.splitlines(), start=1):
        skeleton.append(_NUMBER.sub("#", line))
        numbers += [Number("", f"line {line_number}", n) for n in _NUMBER.findall(line)]
    return skeleton, numbers


def differs(case: str, name: str, recorded: str, now: str) -> str | None:
    """Where ``now`` differs from ``recorded`` beyond the tolerance of its quantity, or None."""
    if recorded == now:
        return None
    old_text, old = split(name, recorded)
    new_text, new = split(name, now)
    if old_text != new_text:
        for index, (a, b) in enumerate(zip(old_text, new_text, strict=False)):
            if a != b:
                return f"text item {index}: {b!r}, recorded {a!r}"
        return f"{len(new_text)} text items, recorded {len(old_text)}"
    if len(old) != len(new):
        return f"{len(new)} numbers, recorded {len(old)}"
    scale: dict[str, float] = {}
    for number in old:
        value = abs(float(number.text))
        if value == value and value != float("inf"):
            scale[number.quantity] = max(scale.get(number.quantity, 0.0), value)
    rel = relative_tolerance(case)
    for a, b in zip(old, new, strict=True):
        if a.text == b.text:
            continue
        where = f"{a.where}, {a.quantity.lstrip('.') or 'value'}"
        if _INTEGER.fullmatch(a.text) and _INTEGER.fullmatch(b.text):
            return f"{where}: {b.text}, recorded {a.text} (integers must be equal)"
        x, y = float(a.text), float(b.text)
        if x == y:
            continue
        allowed = rel * scale.get(a.quantity, 0.0) + floor_of(a.quantity)
        if not abs(x - y) <= allowed:
            return (
                f"{where}: {b.text}, recorded {a.text}: off by {abs(x - y):.3g}, allowed "
                f"{allowed:.3g} ({rel:g} of the quantity's largest magnitude "
                f"{scale.get(a.quantity, 0.0):.6g} + {floor_of(a.quantity):g})"
            )
    return None
