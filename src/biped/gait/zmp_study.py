"""The ZMP tracking studies of seed 001, §3.5: continuous LQ servo against LQ preview servo.

For each controller setting (Q_ec ∈ {1e5, 1e8, 1e10, 1e12} for the continuous servo (3.21),
N ∈ {0, 10, 500, 1000, 2000} for the preview servo (3.47) at T = 1 ms) the COM pattern of the
rectangular reference (Figs. 3.3-3.4) with Table 3.1's parameters is planned and measured
along x and y (:class:`AxisMetrics`); the table is the numeric side of Table 3.3. The
parameters come from ``zmp_study.toml``.

How the measures read the error e = r - zmp around every ramp of the reference (from r_a at
t_a to r_b at t_b, direction s = sign(r_b - r_a)):

- overshoot: the largest s·(zmp - r_b) after t_b, up to midway to the next ramp;
- undercut: the largest -s·(zmp - r_a) from midway after the previous ramp up to t_b (the
  ZMP first moving against the coming move);
- corner error: the largest |e| within ``corner_window_s`` of a corner (a ramp's start or end);
- ramp error: the largest |e| away from the corners (the tracking of the ramps themselves);
- steady-state error: |e| at the last sample, after the final standing time.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from biped.control.preview import design_preview_servo
from biped.errors import ValidationError
from biped.gait.com_pattern import ComPattern, plan_com_preview, plan_com_servo
from biped.gait.footsteps import FootstepPlan, straight_walk
from biped.gait.lipm import ZmpModel
from biped.gait.zmp import ZmpReference, zmp_reference
from biped.params import Section, load_data_file

__all__ = [
    "AxisMetrics",
    "StudyParameters",
    "StudyRow",
    "ZmpStudy",
    "axis_metrics",
    "load_study_parameters",
    "run_zmp_study",
]

Array = NDArray[np.float64]

CORNER_WINDOW_S = 0.5
"""Half-width of the window about a corner that counts as "at the corner" in [s] (assumed)."""


@dataclass(frozen=True)
class StudyParameters:
    """Parameters of the §3.5 studies (``zmp_study.toml``).

    Attributes:
        step_period_s: Step period T_w in [s].
        step_length_m: Step length in [m].
        feet_distance_m: Distance across between the feet centres in [m].
        foot_length_m: Foot length in [m].
        foot_width_m: Foot width in [m].
        z_c_m: COM height in [m].
        g: Gravitational acceleration in [m/s²].
        n_steps: Forward steps.
        double_support_share: Share of T_w in double support.
        hold_s: Standing time before and after the walk in [s].
        dt_s: Sample period in [s].
        q_ec: Continuous servo weights Q_ec studied.
        r_c: Continuous servo weight R_c.
        n_preview: Preview lengths N studied.
        q_e: Preview servo weight Q_e.
        r: Preview servo weight R.
    """

    step_period_s: float
    step_length_m: float
    feet_distance_m: float
    foot_length_m: float
    foot_width_m: float
    z_c_m: float
    g: float
    n_steps: int
    double_support_share: float
    hold_s: float
    dt_s: float
    q_ec: tuple[float, ...]
    r_c: float
    n_preview: tuple[int, ...]
    q_e: float
    r: float

    def __post_init__(self) -> None:
        if not np.isfinite(self.z_c_m) or self.z_c_m <= 0.0:
            raise ValidationError("z_c", self.z_c_m, "a COM height > 0 m")
        if not np.isfinite(self.step_period_s) or self.step_period_s <= 0.0:
            raise ValidationError("step_period", self.step_period_s, "a step period T > 0 s")
        if not np.isfinite(self.dt_s) or self.dt_s <= 0.0:
            raise ValidationError("dt", self.dt_s, "a sample period T > 0 s")
        for n in self.n_preview:
            if n < 0:
                raise ValidationError("n_preview", n, "integers N >= 0")

    def plan(self) -> FootstepPlan:
        """The footprints of Fig. 3.3."""
        return straight_walk(
            self.n_steps,
            self.step_length_m,
            self.feet_distance_m,
            self.foot_length_m,
            self.foot_width_m,
        )

    def reference(self) -> ZmpReference:
        """The rectangular reference of Fig. 3.4."""
        return zmp_reference(
            self.plan(),
            self.step_period_s,
            self.double_support_share,
            self.dt_s,
            "rectangular",
            self.hold_s,
        )


@dataclass(frozen=True)
class AxisMetrics:
    """Tracking measures along one axis (module docs), all in [m].

    Attributes:
        corner_error_m: Largest |e| near a corner.
        ramp_error_m: Largest |e| away from the corners.
        overshoot_m: Largest overshoot past a ramp's end value (>= 0).
        undercut_m: Largest undercut against a ramp's direction (>= 0).
        steady_state_error_m: |e| at the last sample.
    """

    corner_error_m: float
    ramp_error_m: float
    overshoot_m: float
    undercut_m: float
    steady_state_error_m: float


@dataclass(frozen=True)
class StudyRow:
    """One controller setting of the study.

    Attributes:
        controller: "continuous" (3.21) or "preview" (3.47).
        setting: The varied parameter, e.g. "Q_ec = 1e+10" or "N = 1200".
        x: Measures along x.
        y: Measures along y.
    """

    controller: str
    setting: str
    x: AxisMetrics
    y: AxisMetrics


@dataclass(frozen=True)
class ZmpStudy:
    """The results of the §3.5 studies.

    Attributes:
        parameters: What was run.
        reference: The ZMP reference.
        rows: One row per controller setting, continuous first.
        patterns: The COM pattern of every row, in the same order.
        k_preview: Preview gains K2(1 … N) for the longest N studied (Fig. 3.32).
    """

    parameters: StudyParameters
    reference: ZmpReference
    rows: tuple[StudyRow, ...]
    patterns: tuple[ComPattern, ...]
    k_preview: Array


def load_study_parameters(name: str = "zmp_study.toml") -> StudyParameters:
    """Read the study parameters from a data file shipped with biped."""
    data = load_data_file(name)
    walk, cont, disc = data["walk"], data["continuous"], data["discrete"]
    return StudyParameters(
        step_period_s=walk["step_period"].value,
        step_length_m=walk["step_length"].value,
        feet_distance_m=walk["feet_distance"].value,
        foot_length_m=walk["foot_length"].value,
        foot_width_m=walk["foot_width"].value,
        z_c_m=walk["z_c"].value,
        g=walk["g"].value,
        n_steps=int(walk["n_steps"].value),
        double_support_share=walk["double_support_share"].value,
        hold_s=walk["hold"].value,
        dt_s=disc["dt"].value,
        q_ec=_numbered(cont, "q_ec_"),
        r_c=cont["r_c"].value,
        n_preview=tuple(int(v) for v in _numbered(disc, "n_")),
        q_e=disc["q_e"].value,
        r=disc["r"].value,
    )


def run_zmp_study(parameters: StudyParameters | None = None) -> ZmpStudy:
    """Plan and measure every setting of the §3.5 studies.

    Args:
        parameters: The study; ``zmp_study.toml`` by default.
    """
    p = load_study_parameters() if parameters is None else parameters
    reference = p.reference()
    rows: list[StudyRow] = []
    patterns: list[ComPattern] = []
    for q_ec in p.q_ec:
        pattern = plan_com_servo(reference.zmp, p.dt_s, p.z_c_m, p.g, q_e=q_ec, r=p.r_c)
        rows.append(_row("continuous", f"Q_ec = {q_ec:.0e}", pattern, reference))
        patterns.append(pattern)
    for n_preview in p.n_preview:
        pattern = plan_com_preview(
            reference.zmp, p.dt_s, p.z_c_m, p.g, q_e=p.q_e, r=p.r, n_preview=n_preview
        )
        rows.append(_row("preview", f"N = {n_preview}", pattern, reference))
        patterns.append(pattern)
    longest = max(p.n_preview, default=0)
    servo = design_preview_servo(
        *ZmpModel(p.z_c_m, p.g).discrete(p.dt_s), q_e=p.q_e, r=p.r, n_preview=longest
    )
    return ZmpStudy(
        parameters=p,
        reference=reference,
        rows=tuple(rows),
        patterns=tuple(patterns),
        k_preview=servo.k_preview,
    )


def axis_metrics(
    reference: ZmpReference, zmp_m: Array, axis: int, corner_window_s: float = CORNER_WINDOW_S
) -> AxisMetrics:
    """Measure the tracking of ``reference`` along ``axis`` (0: x, 1: y) by ``zmp_m`` (n,).

    Args:
        reference: The ZMP reference.
        zmp_m: The ZMP along the axis in [m], shape (n,).
        axis: 0 for x, 1 for y.
        corner_window_s: Half-width of the corner windows in [s].
    """
    t = reference.t
    ref = reference.zmp[:, axis]
    error = ref - zmp_m
    corners = reference.corner_times_s(axis)
    near = np.zeros(t.shape[0], dtype=bool)
    if corners.size:
        distance = np.min(np.abs(t[:, None] - corners[None, :]), axis=1)
        near = distance <= corner_window_s
    abs_error = np.abs(error)
    corner_error = float(abs_error[near].max()) if np.any(near) else 0.0
    ramp_error = float(abs_error[~near].max()) if np.any(~near) else 0.0
    overshoot, undercut = 0.0, 0.0
    ramps = _ramps(reference, axis)
    for index, (t_a, t_b, r_a, r_b) in enumerate(ramps):
        direction = np.sign(r_b - r_a)
        previous_end = ramps[index - 1][1] if index else 0.0
        next_start = ramps[index + 1][0] if index + 1 < len(ramps) else t[-1]
        after = (t >= t_b) & (t <= 0.5 * (t_b + next_start))
        before = (t >= 0.5 * (previous_end + t_a)) & (t <= t_b)
        if np.any(after):
            overshoot = max(overshoot, float(np.max(direction * (zmp_m[after] - r_b))))
        if np.any(before):
            undercut = max(undercut, float(np.max(-direction * (zmp_m[before] - r_a))))
    return AxisMetrics(
        corner_error_m=corner_error,
        ramp_error_m=ramp_error,
        overshoot_m=max(overshoot, 0.0),
        undercut_m=max(undercut, 0.0),
        steady_state_error_m=float(abs_error[-1]),
    )


def _ramps(reference: ZmpReference, axis: int) -> list[tuple[float, float, float, float]]:
    """Segments of the reference that move along ``axis``: (t_a, t_b, r_a, r_b)."""
    times, values = reference.knot_times_s, reference.knots_m[:, axis]
    return [
        (float(times[i]), float(times[i + 1]), float(values[i]), float(values[i + 1]))
        for i in range(len(times) - 1)
        if abs(values[i + 1] - values[i]) > 1e-12
    ]


def _row(controller: str, setting: str, pattern: ComPattern, reference: ZmpReference) -> StudyRow:
    return StudyRow(
        controller=controller,
        setting=setting,
        x=axis_metrics(reference, pattern.zmp[:, 0], 0),
        y=axis_metrics(reference, pattern.zmp[:, 1], 1),
    )


def _numbered(section: Section, prefix: str) -> tuple[float, ...]:
    keys = sorted(
        (key for key in section if key.startswith(prefix) and key[len(prefix) :].isdigit()),
        key=lambda key: int(key[len(prefix) :]),
    )
    return tuple(section[key].value for key in keys)
