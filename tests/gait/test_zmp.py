"""Footstep plans, ZMP references and the stability margin (seed 001, §3.1-3.2, §4.3)."""

from __future__ import annotations

import numpy as np
import pytest

from biped.errors import ValidationError
from biped.gait.footsteps import FootstepPlan, signed_distance_to_polygon, straight_walk
from biped.gait.zmp import stability_margin, zmp_reference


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
