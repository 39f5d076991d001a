"""Swing-ankle trajectories: the arc of eqs. (4.30)-(4.31) of seed 001 and smooth profiles."""

from __future__ import annotations

import math

import numpy as np
import pytest

from biped.errors import ValidationError
from biped.gait.swing import SwingProfile, SwingTrajectory, swing_trajectory

L3_M = 0.2
START = np.array([-0.1, L3_M, 0.0])  # eq. (4.30) in Σa: from x_aa = -0.1 m ...
END = np.array([0.1, L3_M, 0.0])  # ... to x_aa = 0.1 m, at y_aa = l3


def _grid(lift_off_s: float = 5.0, touchdown_s: float = 10.0) -> np.ndarray:
    return np.linspace(lift_off_s, touchdown_s, 5001)


@pytest.mark.parametrize("profile", list(SwingProfile))
def test_every_profile_starts_and_ends_on_the_footholds(profile: SwingProfile) -> None:
    swing = swing_trajectory(_grid(), START, END, 5.0, 10.0, profile)
    np.testing.assert_allclose(swing.position_m[0], START, atol=1e-15)
    np.testing.assert_allclose(swing.position_m[-1], END, atol=1e-15)
    # The apex is 0.1 m, the radius of (4.30), at mid-swing.
    np.testing.assert_allclose(swing.position_m[2500], (0.0, L3_M, 0.1), atol=1e-15)
    assert swing.position_m[:, 2].max() == pytest.approx(0.1, abs=1e-15)


def test_arc_lies_on_the_circle_of_4_30() -> None:
    swing = swing_trajectory(_grid(), START, END, 5.0, 10.0, SwingProfile.ARC)
    x, y, z = swing.position_m.T
    np.testing.assert_allclose(x**2 + z**2, 0.01, atol=1e-15)
    np.testing.assert_allclose(y, L3_M, atol=0.0)
    assert z.min() >= 0.0
    # Uniform angular rate: speed π r / T all along, vertical at lift-off and touchdown.
    speed = np.linalg.norm(swing.velocity_m_s, axis=1)
    np.testing.assert_allclose(speed, math.pi * 0.1 / 5.0, rtol=1e-12)
    np.testing.assert_allclose(swing.velocity_m_s[0], (0.0, 0.0, math.pi * 0.1 / 5.0), atol=1e-15)


def test_arc_quintic_keeps_the_circle() -> None:
    swing = swing_trajectory(_grid(), START, END, 5.0, 10.0, SwingProfile.ARC_QUINTIC)
    x, _, z = swing.position_m.T
    np.testing.assert_allclose(x**2 + z**2, 0.01, atol=1e-15)


@pytest.mark.parametrize("profile", [SwingProfile.ARC_QUINTIC, SwingProfile.QUINTIC])
def test_smooth_profiles_start_and_stop_at_rest(profile: SwingProfile) -> None:
    swing = swing_trajectory(
        _grid(0.3, 0.9), START, END + np.array([0.0, 0.0, 0.02]), 0.3, 0.9, profile
    )
    for sample in (0, -1):
        np.testing.assert_allclose(swing.velocity_m_s[sample], 0.0, atol=1e-9)
        np.testing.assert_allclose(swing.acceleration_m_s2[sample], 0.0, atol=1e-9)
    assert np.abs(swing.acceleration_m_s2).max() > 1.0  # they do accelerate in between


@pytest.mark.parametrize("profile", list(SwingProfile))
def test_rates_match_finite_differences(profile: SwingProfile) -> None:
    start, end = np.array([0.05, -0.12, 0.0]), np.array([0.45, -0.08, 0.03])
    t = np.linspace(1.0, 1.8, 801)[1:-1]
    delta_s = 1e-6
    swing = swing_trajectory(t, start, end, 1.0, 1.8, profile, height_m=0.06)
    after = swing_trajectory(t + delta_s, start, end, 1.0, 1.8, profile, height_m=0.06)
    before = swing_trajectory(t - delta_s, start, end, 1.0, 1.8, profile, height_m=0.06)
    velocity = (after.position_m - before.position_m) / (2 * delta_s)
    acceleration = (after.velocity_m_s - before.velocity_m_s) / (2 * delta_s)
    np.testing.assert_allclose(swing.velocity_m_s, velocity, rtol=1e-6, atol=1e-8)
    np.testing.assert_allclose(swing.acceleration_m_s2, acceleration, rtol=1e-6, atol=1e-7)
    # The path stays in the vertical plane through the footholds.
    chord = (end - start)[:2]
    offset = swing.position_m[:, :2] - start[:2]
    np.testing.assert_allclose(offset[:, 0] * chord[1] - offset[:, 1] * chord[0], 0.0, atol=1e-15)


def test_foot_rests_outside_the_swing() -> None:
    t = np.array([0.0, 0.2, 1.0, 1.5])
    swing = swing_trajectory(t, START, END, 0.3, 0.9, "arc")
    np.testing.assert_allclose(swing.position_m, [START, START, END, END], atol=1e-15)
    np.testing.assert_allclose(swing.velocity_m_s, 0.0, atol=0.0)
    np.testing.assert_allclose(swing.acceleration_m_s2, 0.0, atol=0.0)
    assert isinstance(swing, SwingTrajectory)
    assert len(swing) == 4


def test_height_scales_the_path() -> None:
    swing = swing_trajectory(_grid(), START, END, 5.0, 10.0, SwingProfile.QUINTIC, height_m=0.04)
    assert swing.position_m[:, 2].max() == pytest.approx(0.04, abs=1e-15)
    flat = swing_trajectory(_grid(), START, END, 5.0, 10.0, SwingProfile.ARC, height_m=0.0)
    np.testing.assert_allclose(flat.position_m[:, 2], 0.0, atol=1e-15)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"touchdown_s": 0.3}, "touchdown_s"),
        ({"lift_off_s": math.inf}, "lift_off_s, touchdown_s"),
        ({"profile": "hop"}, "profile"),
        ({"height_m": -0.01}, "height_m"),
        ({"start_m": (0.0, 0.0)}, "start_m"),
        ({"end_m": (0.0, math.nan, 0.0)}, "end_m"),
        ({"t_s": np.zeros((2, 2))}, "t_s"),
    ],
)
def test_bad_arguments_are_rejected(kwargs: dict[str, object], field: str) -> None:
    arguments: dict[str, object] = {
        "t_s": np.linspace(0.0, 1.0, 11),
        "start_m": START,
        "end_m": END,
        "lift_off_s": 0.3,
        "touchdown_s": 0.9,
    }
    arguments.update(kwargs)
    with pytest.raises(ValidationError) as raised:
        swing_trajectory(**arguments)  # type: ignore[arg-type]
    assert raised.value.field == field
