"""The planar pattern's parts beyond planar6's: a leaning trunk, hips ahead of the ankle, and
the hip replanned on kept feet."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest

from biped.errors import ValidationError
from biped.gait.planar_pattern import PlanarGait, plan_pattern, with_hip_ratios


@dataclass(frozen=True)
class Feet:
    l_an: float
    l_af: float
    l_ab: float


FEET = Feet(l_an=0.06, l_af=0.23, l_ab=0.03)  # walker2d's soles


def test_the_hip_replanned_on_kept_feet_is_the_pattern_planned_whole() -> None:
    gait = PlanarGait(steps=4, step_length_m=0.15, hip_height_m=0.97, hip_ratio_min=-0.6)
    kept = with_hip_ratios(plan_pattern(FEET, gait), -0.54, 0.98 - 0.1)
    whole = plan_pattern(FEET, gait.with_options(x_sd_ratio=-0.54, x_ed_ratio=0.88))
    for name in ("pose", "velocity", "acceleration"):
        for part in ("hip_xz", "right_ankle_xz", "left_ankle_xz", "left_foot_pitch"):
            np.testing.assert_allclose(
                getattr(getattr(kept, name), part),
                getattr(getattr(whole, name), part),
                rtol=0,
                atol=1e-12,
            )
    np.testing.assert_allclose(kept.hip_knot_x_m, whole.hip_knot_x_m, rtol=0, atol=1e-15)
    assert kept.gait == whole.gait


def test_a_leaning_trunk_keeps_its_pitch_and_no_rate() -> None:
    gait = PlanarGait(steps=3, trunk_pitch_rad=math.radians(-35.0))
    pattern = plan_pattern(FEET, gait)
    np.testing.assert_array_equal(pattern.pose.trunk_pitch, math.radians(-35.0))
    np.testing.assert_array_equal(pattern.velocity.trunk_pitch, 0.0)
    np.testing.assert_array_equal(pattern.acceleration.trunk_pitch, 0.0)


def test_hips_ahead_of_the_ankle_need_a_lower_bound_and_forward_motion() -> None:
    with pytest.raises(ValidationError, match=r"x_sd_ratio \(/D_s\) = -0\.2 is invalid: must "
                       r"be in \[0, 1\)"):  # fmt: skip
        PlanarGait(x_sd_ratio=-0.2)
    assert PlanarGait(x_sd_ratio=-0.2, hip_ratio_min=-0.5).x_sd_ratio == -0.2
    with pytest.raises(ValidationError, match=r"x_sd_ratio \+ x_ed_ratio = -0\.25 is invalid"):
        PlanarGait(x_sd_ratio=-0.5, x_ed_ratio=0.25, hip_ratio_min=-0.5)
    with pytest.raises(ValidationError, match=r"hip_ratio_min = -1\.0 is invalid"):
        PlanarGait(hip_ratio_min=-1.0)
