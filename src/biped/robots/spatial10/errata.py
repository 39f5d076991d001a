"""The misprints, inconsistencies and missing values of seed 001, with the reading we use.

Each is checked where it is tested (named in "how"); the §3.5.2 gains are recomputed here
when the report runs, so their numbers come from the library.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from biped.report.reproduce import Erratum
from biped.robots.spatial10.reproduce import printed_plant_servo, project_servo
from biped.robots.theses import printed

if TYPE_CHECKING:
    from biped.control.preview import PreviewServo

__all__ = ["errata"]

THESIS = "seed 001"


def _gains_erratum() -> Erratum:
    on_printed = printed_plant_servo()
    exact = project_servo()
    at_012 = project_servo(q_e=printed("s001_sec_3_5_2", "q"))

    def show(servo: PreviewServo) -> str:
        k_e, k_x = servo.k_e, -servo.k_x
        return f"K1e = {k_e:.5f}, -K1x = [{', '.join(f'{v:.5g}' for v in k_x)}]"

    return Erratum(
        thesis=THESIS,
        where="§3.5.2, B_d of (3.48)-(3.49) and the gains, p. 72",
        printed="B_d = [0.00000001667 0.0000005 1]^T; Q = 0.12, R = 1; K1e = 0.3142, "
        "-K1x = [144.6 33.096 0.21025]",
        consistent="eq. (3.9) gives B_d = [T³/6, T²/2, T] = [1.667e-10, 5e-7, 0.001]; the "
        "gains were designed on the B_d as printed, with the printed Q = 0.12; -K1x(1) is "
        "144.06",
        how=f"design on the printed B_d, Q = 0.12, R = 1: {show(on_printed)} (all four printed "
        f"gains, 144.6 read as 144.06). On the exact B_d: Q_e = 0.1 gives {show(exact)}; "
        f"Q_e = 0.12 gives {show(at_012)}. The earlier reading (Q = 0.12 read as Q_e = 0.1 "
        "'because it reproduces K1e = 0.3142') was wrong: it gives K1e = 0.31432 and a -K1x "
        "far from the printed one. Simulated on the printed plant, the thesis' servo gives the "
        "ZMP errors of the same order as those §3.5.2 and §4.3 print (rows "
        "s001.sec_3_5_2.errors, s001.sec_4_3.zmp_errors), 10-40 times smaller than the exact "
        "plant's.",
        reading="The walk keeps Q_e = 0.1, R = 1 on the exact plant (spatial10.toml [gait]): "
        "the thesis' gains are unstable on the exact plant (row "
        "s001.sec_3_5_2.gains_exact_plant), and every walk of the project was measured with "
        "Q_e = 0.1.",
    )


_FIXED = (
    Erratum(
        THESIS,
        "Table 3.1, p. 52, against C_d of §3.5.2 and Table 3.2",
        "height of COM z_cd = 0.6 m; C_d = [1 0 -0.05]",
        "-z_c / g = -0.05 means z_c = 0.5 m with g = 10 (Table 4.1's z_cd)",
        "Table 3.2's gains come out with z_c = 0.5 m to 5 digits (rows s001.table_3_2.*), "
        "not with 0.6 m",
        "the gains are checked with z_c = 0.5 m (zmp_study.toml [gain_check]); the §3.5 study "
        "runs Table 3.1's 0.6 m",
    ),
    Erratum(
        THESIS,
        "Table 3.2, p. 53, Q_ec = 1e5",
        "K2c = 254.75",
        "K2c = 354.75",
        "every other digit of the row and all other 19 gains agree to 5 digits "
        "(row s001.table_3_2.q_ec_1e5; tests/control/test_servo.py)",
        "354.75",
    ),
    Erratum(
        THESIS,
        "Fig. 3.4, p. 37",
        "the segment times t1 … t10 of the rectangular reference",
        "missing: not legible in the text",
        "—",
        "half of T_w in double support, 4 s standing before and after (zmp_study.toml [walk])",
    ),
    Erratum(
        THESIS,
        "§4.3, p. 115",
        "the preview servo's weights and T of the walk",
        "missing: §4.3 gives only N = 1200",
        "with §3.5.2's design the walk's ZMP errors come near the printed ones "
        "(row s001.sec_4_3.zmp_errors)",
        "T = 1 ms, Q_e = 0.1, R = 1 (spatial10.toml [gait])",
    ),
    Erratum(
        THESIS,
        "(4.10), (4.13): leg roll",
        "divides by the whole hip-ankle distance",
        "the projection on the y-z plane: φ = atan2(dy, dz)",
        "the printed form is exact only with the pelvis above the ankle in x (5 mm off for "
        "a 15 cm offset; tests/robots/test_spatial10_ik.py)",
        "atan2(dy, dz)",
    ),
    Erratum(
        THESIS,
        "(4.28): left ankle roll",
        "the sign opposite to (4.1) and (4.13)",
        "θ9 = -θ6",
        "feet stay flat in FK(IK) (tests/robots/test_spatial10_ik.py)",
        "θ9 = -θ6",
    ),
    Erratum(
        THESIS,
        "(2.1): right knee",
        "l1 sin θ2",
        "l1 cos θ1 sin θ2 (the shank keeps its length)",
        "FK(IK) identity (tests/robots/test_contract.py)",
        "l1 cos θ1 sin θ2",
    ),
    Erratum(
        THESIS,
        "(2.5)/(2.14), (2.6), (2.15): left leg",
        "the thigh's lateral term with the shank's opposite sign; sin θ2 in (2.6) where (2.3) "
        "has cos θ2; (2.15)'s z positive for a hanging leg",
        "mirror of the right leg",
        "FK(IK) identity and the MuJoCo model agree to 1e-9 m (tests/robots/test_contract.py)",
        "the right leg's forms, mirrored",
    ),
    Erratum(
        THESIS,
        "§2, before (2.22); Table 4.1",
        "point masses m_b … m_e named, no values; joint ranges none",
        "missing",
        "—",
        "4 kg at the pelvis, legs massless for the plan; assumed ranges (spatial10.toml)",
    ),
    Erratum(
        THESIS,
        "§5.1.5, p. 134",
        "the LQ weights and the sampling time (the sentence before the observer poles is cut); "
        "the PID's T; the step's amplitude; L = [-0.153 0.00009 0.00000012]",
        "missing; L needs T (L1 = -0.153 at T = 9.4 ms, where L2, L3 are far from the printed "
        "ones and the observer converges in 0.056 s, not about 0.01 s); the PID's voltage range "
        "-2000 … 4100 V fixes its T (0.25 ms) and step (1.45 rad)",
        "rows s001.sec_5_1_5.* (judged at those T and steps)",
        "the walk and the project's study keep T = 1 ms, Bryson weights, PID at 0.1 ms, 1 rad "
        "step (spatial10.toml [study])",
    ),
    Erratum(
        THESIS,
        "§3.5.2, p. 73",
        "largest corner errors x 0.3 mm, y 0.2 mm",
        "the y move (0.3 m) is larger than the x one (0.2 m); the error scales with the move, "
        "so y should be the larger",
        "row s001.sec_3_5_2.errors: ours and the printed plant's errors are larger in y",
        "reported as printed",
    ),
)


def errata() -> tuple[Erratum, ...]:
    """seed 001's errata, the §3.5.2 gains computed now."""
    return (_gains_erratum(), *_FIXED)
