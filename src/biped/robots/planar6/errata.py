"""The misprints, inconsistencies and missing values of seed 000, with the reading we use.

Each names the test that checks the reading (docs/planar6.md has the derivations).
"""

from __future__ import annotations

from biped.report.reproduce import Erratum

__all__ = ["errata"]

THESIS = "seed 000"

_ERRATA = (
    Erratum(
        THESIS,
        "(3.16), §3.2: knee branch",
        "sin θ3 < 0, with §3.2's 0 ≤ θ3 < 90°",
        "the two contradict: with (3.14)-(3.15) the branch of (3.16) puts the knee behind the "
        "hip-ankle line",
        "on knee_sign = -1 our IK equals (3.16), (3.21)-(3.23) to 1e-12 "
        "(tests/robots/test_planar6.py)",
        "a knee in front of the line (knee_sign = 1); the thesis' branch selectable",
    ),
    Erratum(
        THESIS,
        "(3.24) against (4.13), (4.19): left foot angle",
        "θ8 in (3.24) is minus the left foot's pitch, while (4.13) and (4.19) give θ1 and θ8 "
        "the same values",
        "both feet the same signed pitch; θ8 = -(left pitch) and the arctan term of (3.26) negated",
        "(3.25)-(3.27) then equal our left-leg IK (tests/robots/test_planar6.py)",
        "the same signed pitch for both feet",
    ),
    Erratum(
        THESIS,
        "Table 4.1: l5, l6",
        "l5 = sqrt(l_an² + l_af²); l6 not given",
        "D-H row 8 makes l5 the left shank, and (3.25)-(3.27) assume symmetric legs: l5 = l1 "
        "= 0.3 m; l6 missing",
        "FK(IK) identity (tests/robots/test_contract.py)",
        "l5 = 0.3 m; l6 = 0.1 m, assumed (moves only frames 4 and 5)",
    ),
    Erratum(
        THESIS,
        "Table 4.1: θ_b, θ_f",
        "not given (Table 4.1 gives θ_e = θ_s = 0)",
        "missing",
        "—",
        "θ_b = θ_f = 15°, assumed (planar6.toml [gait])",
    ),
    Erratum(
        THESIS,
        "(4.14): heel strike",
        "l_ab (1 - cos θ_b) at t = (K+1) T_c",
        "l_ab (1 - cos θ_f): the foot turns by θ_f about its heel",
        "the foot knots (4.13)-(4.15) hold to 1e-9 with it (tests/gait/test_planar6_pattern.py)",
        "l_ab (1 - cos θ_f)",
    ),
    Erratum(
        THESIS,
        "§3.2: joint ranges",
        "one-sided bounds, 0 ≤ θ4 ≤ 90° …",
        "cannot hold in a gait where each thigh swings in front of and behind the vertical",
        "Table 4.1's walk sweeps both sides (biped gait planar6)",
        "the 90° magnitudes both ways for hips and ankles, 0-90° of knee flexion",
    ),
    Erratum(
        THESIS,
        "(3.31): the singular configuration",
        "singular at θ3 = -37.886°",
        "on the thesis' knee branch that is where β₁ of (3.29) changes sign (the right shank "
        "vertical), at θ3 ≈ -36.9° on our gait; J itself is singular only with a straight "
        "knee",
        "q̇ from the leg Jacobians matches central differences of the IK at every sample "
        "(tests/robots/test_planar6.py)",
        "joint rates from J q̇ = ẋ, no filter",
    ),
    Erratum(
        THESIS,
        "(5.4): the sixth controller",
        "u6 = u06 + K_p6 … + K_i5 ∫(θ7 - α7) dt",
        "K_i6 (each joint its own gains, as for u1 … u5)",
        "the pattern of (5.4); §6.2's gain sets give every joint its own k_i",
        "K_i6",
    ),
    Erratum(
        THESIS,
        "§6.2: the PID's first-step gains",
        "'In the first step, the controller gains are chosen as' (the gains are not printed)",
        "missing",
        "—",
        "the walk starts from standing with a half step; the steady window of Tables 6.1-6.2 "
        "starts after it (planar6.toml [experiment] transient_steps)",
    ),
    Erratum(
        THESIS,
        "Tables 6.1-6.2: the steady state",
        "'after the biped robot reaches the steady state'; the window is not given",
        "missing",
        "—",
        "steps 2 to K - 1 (t from T_c to (K - 1) T_c)",
    ),
)


def errata() -> tuple[Erratum, ...]:
    """seed 000's errata."""
    return _ERRATA
