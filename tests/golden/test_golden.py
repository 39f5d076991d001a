"""The reference robots do what they did: every recorded output of ``golden_cases`` again.

A difference fails with the case, the file, the line and the two values. After a change that
is meant to change what a robot does, record again (``python tests/golden/golden_cases.py
--record CASE``) and say why in the commit.
"""

from __future__ import annotations

import pytest
from golden_cases import CASES, GOLDEN
from golden_compare import REL_PLAN, REL_WALK, differs, relative_tolerance, split

pytest.importorskip("mujoco")


def test_the_comparison_catches_a_change_in_the_digits_that_matter() -> None:
    csv = "t,q_knee,steps\n0.0,0.25,3\n0.1,-0.5,3\n"
    assert differs("gait_x", "a.csv", csv, csv) is None
    # 1e-10 of the column's largest magnitude (0.5): within a plan's 1e-9.
    assert differs("gait_x", "a.csv", csv, csv.replace("0.25", "0.25000000005")) is None
    # 4e-9 of it: outside a plan's 1e-9, inside a walk's 1e-8.
    moved = csv.replace("0.25", "0.250000002")
    assert "line 2, q_knee: 0.250000002, recorded 0.25" in str(
        differs("gait_x", "a.csv", csv, moved)
    )
    assert differs("walk_x", "a.csv", csv, moved) is None
    assert differs("walk_x", "a.csv", csv, csv.replace("0.25", "0.25000001")) is not None
    # A number near zero is judged against its column's scale, not its own size.
    assert differs("gait_x", "a.csv", csv, csv.replace("0.0,0.25", "1e-13,0.25")) is None
    assert "integers must be equal" in str(
        differs("walk_x", "a.csv", csv, csv.replace(",3\n", ",4\n", 1))
    )
    assert differs("gait_x", "a.csv", csv, csv + "0.2,0.1,3\n") is not None
    assert differs("gait_x", "a.json", '{"fell": false}', '{"fell": true}') is not None
    assert differs("gait_x", "a.json", '{"x_m": 1e-13}', '{"x_m": 5e-13}') is None
    assert differs("gait_x", "a.json", '{"x_m": 1e-13}', '{"x_m": 5e-12}') is not None
    assert differs("gait_x", "a.json", '{"x_mm": 1e-13}', '{"x_mm": 5e-10}') is None
    assert relative_tolerance("walk_planar6_free") == REL_WALK
    assert relative_tolerance("bench_planar6") == REL_WALK
    assert relative_tolerance("zmp_compare") == REL_PLAN


def test_one_sample_of_shift_in_a_recorded_trajectory_is_caught() -> None:
    recorded = (GOLDEN / "gait_spatial10" / "joints.csv").read_text(encoding="utf-8")
    header, *rows = recorded.splitlines(keepends=True)
    times = [row.split(",", 1)[0] for row in rows]
    values = [row.split(",", 1)[1] for row in rows]
    # Every joint one sample late, the time column kept.
    late = [f"{t},{v}" for t, v in zip(times[1:], values[:-1], strict=True)]
    where = differs("gait_spatial10", "joints.csv", recorded, header + rows[0] + "".join(late))
    # The robot stands still for its first 1.7 s: the first sample that moves is the first caught.
    assert where is not None and where.startswith("line 343, dq_r_ankle_roll: ")


def test_the_recordings_split_into_text_and_numbers_of_named_quantities() -> None:
    text, numbers = split("stdout.json", (GOLDEN / "zmp_compare" / "stdout.json").read_text())
    assert numbers and all(n.quantity.startswith(".") for n in numbers)
    assert any(n.quantity == ".rows[].x.ramp_error_m" for n in numbers)
    text, numbers = split("joints.csv", (GOLDEN / "gait_planar6" / "joints.csv").read_text())
    assert text[0].startswith("t,q_")
    assert {n.quantity for n in numbers} == set(text[0].split(","))


@pytest.mark.slow
@pytest.mark.parametrize("case", sorted(CASES))
def test_the_outputs_are_what_was_recorded(case: str) -> None:
    recorded = {p.name: p.read_text(encoding="utf-8") for p in (GOLDEN / case).iterdir()}
    now = CASES[case]()
    assert sorted(now) == sorted(recorded), f"{case}: files {sorted(now)}"
    for name, text in now.items():
        where = differs(case, name, recorded[name], text)
        assert where is None, f"{case}/{name}: {where}"


@pytest.mark.slow
def test_a_preview_gain_changed_by_one_part_in_a_million_is_caught(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """The tolerance is tight enough for a real change: K2(1) of spatial10's servo × (1 + 1e-6)."""
    import dataclasses

    from biped.control.preview import PreviewServo
    from biped.gait import com_pattern

    design = com_pattern.design_preview_servo

    def perturbed(*args: object, **kwargs: object) -> PreviewServo:
        servo = design(*args, **kwargs)  # type: ignore[arg-type]
        gains = servo.k_preview.copy()
        gains[0] *= 1.0 + 1e-6
        return dataclasses.replace(servo, k_preview=gains)

    monkeypatch.setattr(com_pattern, "design_preview_servo", perturbed)
    now = CASES["gait_spatial10"]()
    recorded = (GOLDEN / "gait_spatial10" / "com_zmp.csv").read_text(encoding="utf-8")
    where = differs("gait_spatial10", "com_zmp.csv", recorded, now["com_zmp.csv"])
    assert where is not None and "allowed" in where
