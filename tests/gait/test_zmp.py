"""Footstep plans, ZMP references and the stability margin (seed 001, §3.1-3.2, §4.3)."""

from __future__ import annotations

import itertools
import math
from fractions import Fraction

import numpy as np
import pytest

from biped.errors import ValidationError
from biped.gait.footsteps import FootstepPlan, signed_distance_to_polygon, straight_walk
from biped.gait.zmp import SupportPhase, ZmpReference, stability_margin, zmp_reference


def _plan() -> FootstepPlan:
    return straight_walk(4, 0.2, 0.3, foot_length_m=0.25, foot_width_m=0.2)


def test_signed_distance_of_known_points() -> None:
    square = np.array([[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0]])
    points = np.array([[0.0, 0.0], [0.5, 0.2], [2.0, 0.0], [2.0, 3.0], [1.0, 0.5], [-1.5, -1.0]])
    expected = [1.0, 0.5, -1.0, -np.hypot(1.0, 2.0), 0.0, -0.5]
    np.testing.assert_allclose(signed_distance_to_polygon(points, square), expected, atol=1e-15)


def test_double_support_polygon_is_the_hull_of_both_feet() -> None:
    plan = _plan()
    hull = plan.support_polygon((0, 1))  # both feet at x = 0, y = ∓0.15
    assert hull.shape == (4, 2)
    np.testing.assert_allclose(np.sort(hull[:, 1]), [-0.25, -0.25, 0.25, 0.25])
    # Midway between the feet: 0.125 m to the heel/toe line, 0.25 m to the outer edges.
    assert signed_distance_to_polygon([0.0, 0.0], hull) == pytest.approx(0.125, abs=1e-15)
    # A staggered pair: the hull's diagonal edge, hand-computed.
    staggered = plan.support_polygon((1, 2))  # left at (0, 0.15), right at (0.2, -0.15)
    # Midway between the centres, nearest to the diagonal edge (0.125, 0.25)-(0.325, -0.05):
    # |(-0.025)(-0.3) - (-0.25)(0.2)| / |(0.2, -0.3)| = 0.0575 / sqrt(0.13).
    expected = 0.0575 / np.sqrt(0.13)
    assert signed_distance_to_polygon([0.1, 0.0], staggered) == pytest.approx(expected, abs=1e-12)
    assert len(staggered) == 6


def test_rectangular_reference_follows_figs_3_3_3_4() -> None:
    plan = _plan()
    reference = zmp_reference(plan, 16.0, 0.5, 1e-3, "rectangular", hold_s=2.0)
    # Single support on footprint 2 (x = 0.2): x ramps 0.1 → 0.3 at y = -0.15.
    start, end = 2.0 + 8.0 + 8.0 + 8.0, 2.0 + 8.0 + 8.0 + 8.0 + 8.0
    during = (reference.t > start) & (reference.t < end)
    np.testing.assert_allclose(reference.zmp[during, 1], -0.15, atol=1e-15)
    assert reference.zmp[during, 0].min() >= 0.1 - 1e-12
    assert reference.zmp[during, 0].max() <= 0.3 + 1e-12
    mid = np.argmin(np.abs(reference.t - 0.5 * (start + end)))
    assert reference.zmp[mid, 0] == pytest.approx(0.2, abs=1e-12)
    # During double support only y moves.
    ds = (reference.t > end) & (reference.t < end + 8.0)
    np.testing.assert_allclose(reference.zmp[ds, 0], 0.3, atol=1e-15)
    np.testing.assert_allclose(reference.zmp[[0, -1]], [[0.0, 0.0], [0.8, 0.0]], atol=1e-15)
    # The ZMP reference stays 2.5 cm inside toe and heel: margin >= 0.025 m throughout.
    margin = stability_margin(plan, reference, reference.zmp)
    assert margin.min() == pytest.approx(0.025, abs=1e-9)


def test_zigzag_reference_sits_at_foot_centres_in_single_support() -> None:
    plan = _plan()
    reference = zmp_reference(plan, 10.0, 0.5, 1e-3, "zigzag", hold_s=0.0)
    index = reference.phase_index()
    for number, phase in enumerate(reference.phases):
        if len(phase.feet) == 1:
            chosen = (index == number) & (reference.t > phase.start_s + 1e-6)
            np.testing.assert_allclose(
                reference.zmp[chosen],
                np.broadcast_to(plan.centres[phase.feet[0]], reference.zmp[chosen].shape),
                atol=1e-15,
            )
    corners = reference.corner_times_s(0)
    # x moves only in double support between footprints at different x: from t = 10 s.
    np.testing.assert_allclose(corners[:4], [10.0, 15.0, 20.0, 25.0])


def test_jumping_reference_with_no_double_support() -> None:
    reference = zmp_reference(_plan(), 1.0, 0.0, 1e-3, "zigzag", hold_s=0.5)
    just_after = np.searchsorted(reference.t, 0.5 + 1e-9)
    np.testing.assert_allclose(reference.zmp[just_after], [0.0, 0.15], atol=1e-15)


@pytest.mark.parametrize(
    ("build", "field"),
    [
        (lambda: straight_walk(0, 0.2, 0.3, 0.25, 0.2), "steps"),
        (lambda: straight_walk(2, 0.2, 0.1, 0.25, 0.2), "footsteps[0:2]"),
        (
            lambda: FootstepPlan(np.array([0.0]), np.array([0.1]), ("left",), 0.25, 0.2),
            "footsteps",
        ),
        (lambda: straight_walk(2, 0.2, 0.3, 0.0, 0.2), "foot_length_m"),
        (
            lambda: FootstepPlan(np.zeros(2), np.array([0.2, -0.2]), ("left", "left"), 0.2, 0.1),
            "foot[1]",
        ),
        (lambda: zmp_reference(_plan(), 0.0, 0.5, 1e-3), "step_period"),
        (lambda: zmp_reference(_plan(), 1.0, 1.0, 1e-3), "double_support"),
        (lambda: zmp_reference(_plan(), 1.0, 0.5, -1e-3), "dt_s"),
        (lambda: zmp_reference(_plan(), 1.0, 0.5, 1e-3, "wavy"), "pattern"),  # type: ignore[arg-type]
    ],
)
def test_bad_input_names_the_value(build: object, field: str) -> None:
    with pytest.raises(ValidationError) as raised:
        build()  # type: ignore[operator]
    assert raised.value.field == field
    assert "must be" in str(raised.value)


def _exact_phase_starts(
    count: int, period: Fraction, share: Fraction, hold: Fraction
) -> list[Fraction]:
    """Phase starts of the module's timeline, in exact arithmetic."""
    t_ds = share * period
    starts, now = [Fraction(0), hold], hold
    for _ in range(1, count - 1):
        now += t_ds
        starts.append(now)
        now += period - t_ds
        starts.append(now)
    starts.append(now + t_ds)
    return starts


def test_every_sample_is_in_the_phase_that_holds_it_exactly() -> None:
    # With T = 0.7 s, 30 % double support, a 0.1 s hold and dt = 0.1 s, the sample 36 · 0.1
    # rounds to 3.6 while the phase it starts, summed in floating point, starts at
    # 3.6000000000000005: it belongs to that phase all the same.
    plan = _plan()
    reference = zmp_reference(plan, 0.7, 0.3, 0.1, "zigzag", hold_s=0.1)
    starts = _exact_phase_starts(plan.count, Fraction("0.7"), Fraction("0.3"), Fraction("0.1"))
    expected = [
        min(sum(start <= k * Fraction("0.1") for start in starts) - 1, len(starts) - 1)
        for k in range(reference.t.size)
    ]
    np.testing.assert_array_equal(reference.phase_index(), expected)
    assert reference.t[36] < reference.phases[expected[36]].start_s  # the case above
    # Samples run to the end of the last hold (3.91 s): t = 0, 0.1, ..., 3.9.
    end = starts[-1] + Fraction("0.1")
    assert reference.t.size == math.floor(end / Fraction("0.1")) + 1 == 40


def test_phases_tile_the_walk_with_their_durations() -> None:
    plan = _plan()
    reference = zmp_reference(plan, 0.8, 0.25, 0.01, "rectangular")  # default hold: 1 s
    phases = reference.phases
    durations = [phase.end_s - phase.start_s for phase in phases]
    np.testing.assert_allclose(
        durations, [1.0] + [0.2, 0.6] * (plan.count - 2) + [0.2, 1.0], rtol=0, atol=1e-12
    )
    for before, after in itertools.pairwise(phases):
        assert before.end_s == after.start_s
    assert [len(phase.feet) for phase in phases[1:-2]] == [2, 1] * (plan.count - 2)
    assert reference.t[-1] == pytest.approx(phases[-1].end_s, abs=1e-9)


def test_one_step_and_a_moved_plan() -> None:
    # The smallest plan: standing, one step, nothing more. Moving every footprint moves the
    # reference by as much.
    x, y = np.array([0.0, 0.0, 0.2]), np.array([-0.15, 0.15, -0.15])
    one = FootstepPlan(x, y, ("right", "left", "right"), 0.25, 0.2)
    moved = FootstepPlan(x + 0.4, y + 0.1, one.foot, 0.25, 0.2)
    for pattern in ("rectangular", "zigzag"):
        base = zmp_reference(one, 0.8, 0.25, 0.01, pattern, hold_s=0.3)
        shifted = zmp_reference(moved, 0.8, 0.25, 0.01, pattern, hold_s=0.3)
        offset = np.broadcast_to([0.4, 0.1], base.zmp.shape)
        np.testing.assert_allclose(shifted.zmp - base.zmp, offset, rtol=0, atol=1e-15)
        np.testing.assert_allclose(shifted.zmp[0], [0.4, 0.1], atol=1e-15)  # midway, 0 and 1
        np.testing.assert_allclose(shifted.zmp[-1], [0.5, 0.1], atol=1e-15)  # midway, 1 and 2


@pytest.mark.parametrize("hold_s", [-0.1, float("nan")])
def test_a_bad_hold_is_named(hold_s: float) -> None:
    with pytest.raises(ValidationError) as raised:
        zmp_reference(_plan(), 1.0, 0.5, 1e-3, hold_s=hold_s)
    assert raised.value.field == "hold_s"


def test_corners_of_a_brisk_rectangular_reference() -> None:
    # Segments shorter than 1 s: x ramps in single support and holds in double support, so its
    # corners are the ends of every single support; y moves only in double support.
    plan = _plan()
    reference = zmp_reference(plan, 0.8, 0.25, 0.01, "rectangular", hold_s=0.5)
    ss = [p for p in reference.phases if len(p.feet) == 1]
    ds = [p for p in reference.phases[1:-1] if len(p.feet) == 2]
    x_corners = sorted({p.start_s for p in ss} | {p.end_s for p in ss})
    np.testing.assert_allclose(reference.corner_times_s(0), x_corners, atol=1e-12)
    # y: the standing centre is y = 0 and the last footprints pair at the end, so y moves in
    # every double support.
    y_corners = sorted({p.start_s for p in ds} | {p.end_s for p in ds})
    np.testing.assert_allclose(reference.corner_times_s(1), y_corners, atol=1e-12)


def test_a_jump_between_ramps_of_its_own_slope_is_a_corner() -> None:
    # x ramps at 0.5 m/s, jumps by 0.5 m at t = 1 s and ramps on at 0.5 m/s: a jump's rise
    # over "1 s" equals the slopes beside it, and it is still a corner.
    times = np.array([0.0, 1.0, 1.0, 2.0])
    knots = np.column_stack(([0.0, 0.5, 1.0, 1.5], np.zeros(4)))
    t = np.linspace(0.0, 2.0, 5)
    reference = ZmpReference(
        t, np.zeros((5, 2)), times, knots, (SupportPhase(0.0, 2.0, (0, 1)),), 0.5
    )
    np.testing.assert_array_equal(reference.corner_times_s(0), [1.0])


def _reference_through(times: list[float], x: list[float]) -> ZmpReference:
    knots = np.column_stack((x, np.zeros(len(x))))
    t = np.linspace(0.0, times[-1], 5)
    phase = (SupportPhase(0.0, times[-1], (0, 1)),)
    return ZmpReference(t, np.zeros((5, 2)), np.array(times), knots, phase, t[1])


def test_a_knot_on_a_straight_line_is_no_corner() -> None:
    # 0.5 m/s for 1 s, then 0.5 m/s for 0.5 s: one line, whatever the segments' lengths.
    straight = _reference_through([0.0, 1.0, 1.5], [0.0, 0.5, 0.75])
    assert straight.corner_times_s(0).size == 0


def test_a_jump_at_the_start_is_a_corner_and_only_it() -> None:
    # No hold and no double support: the reference jumps at t = 0, then ramps at 0.5 m/s
    # over two segments.
    jumping = _reference_through([0.0, 0.0, 1.0, 2.0], [0.0, 0.5, 1.0, 1.5])
    np.testing.assert_array_equal(jumping.corner_times_s(0), [0.0])


def test_the_last_sample_is_the_end_of_the_walk_despite_rounding() -> None:
    # T = 0.7 s, 10 % double support, no hold: the walk ends at 3.57 s, which summed in
    # floating point is 356.99999999999994 samples of 10 ms; sample 357 is still taken.
    reference = zmp_reference(_plan(), 0.7, 0.1, 0.01, "zigzag", hold_s=0.0)
    assert reference.phases[-1].end_s / 0.01 < 357
    assert reference.t.size == 358
