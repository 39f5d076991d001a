"""The reference robots do what they did: every recorded output of ``golden_cases`` again.

A difference fails with the case, the file, the line and the two values. After a change that
is meant to change what a robot does, record again (``python tests/golden/golden_cases.py
--record CASE``) and say why in the commit.
"""

from __future__ import annotations

import math
import re

import pytest
from golden_cases import ABS_TOL, CASES, GOLDEN, REL_TOL

pytest.importorskip("mujoco")

# A number as Python, numpy's CSV writer or JSON prints it.
_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|nan|inf")


def _differs(recorded: str, now: str) -> str | None:
    """Where ``now`` differs from ``recorded`` beyond REL_TOL on numbers, or None."""
    if recorded == now:
        return None
    old_lines, new_lines = recorded.splitlines(), now.splitlines()
    if len(old_lines) != len(new_lines):
        return f"{len(new_lines)} lines, recorded {len(old_lines)}"
    for number, (old, new) in enumerate(zip(old_lines, new_lines, strict=True), start=1):
        if old == new:
            continue
        if _NUMBER.sub("#", old) != _NUMBER.sub("#", new):
            return f"line {number}: {new!r}, recorded {old!r}"
        for a, b in zip(_NUMBER.findall(old), _NUMBER.findall(new), strict=True):
            x, y = float(a), float(b)
            if not (x == y or math.isclose(x, y, rel_tol=REL_TOL, abs_tol=ABS_TOL)):
                return f"line {number}: {b}, recorded {a} (relative tolerance {REL_TOL:g})"
    return None


def test_the_comparison_catches_a_change_in_the_last_digit_that_matters() -> None:
    assert _differs("t,q\n0.1,0.25\n", "t,q\n0.1,0.25\n") is None
    assert _differs("0.1,0.25\n", "0.1,0.2500000000000001\n") is None  # 4e-16 relative
    assert _differs("0.1,0.25\n", "0.1,0.2500000001\n") is not None  # 4e-10 relative
    assert _differs("0.1,0.25\n", "0.1,0.25\n0.2,0.5\n") is not None
    assert _differs('"fell": false', '"fell": true') is not None


@pytest.mark.slow
@pytest.mark.parametrize("case", sorted(CASES))
def test_the_outputs_are_what_was_recorded(case: str) -> None:
    recorded = {p.name: p.read_text(encoding="utf-8") for p in (GOLDEN / case).iterdir()}
    now = CASES[case]()
    assert sorted(now) == sorted(recorded), f"{case}: files {sorted(now)}"
    for name, text in now.items():
        where = _differs(recorded[name], text)
        assert where is None, f"{case}/{name}: {where}"
