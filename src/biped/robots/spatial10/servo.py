"""The slave boards' joint servos of spatial10 (seed 001, §5.1): which joint they are designed on.

Both designs have the thesis' structure: the LQ servo (5.12)-(5.13) on the state of a
full-order observer (5.8)-(5.10), placed by Ackermann's formula, 1 ms samples, one design per
joint.

- ``"thesis"``: seed 001's design, on Table 5.1's motor driving the joint directly with
  massless legs (:func:`biped.robots.spatial10.joint_model.spatial10_lq_design`: the
  weights of [study], the observer poles of §5.1.5), the same at every joint.
  It is the slaves' servo over the joint-level plant, which models that robot.
- ``"geared"``: designed on the joint the MuJoCo model has: the same motor behind the 50:1
  gearhead of [drive], carrying the links below it, whose inertia about the joint at the
  standing pose ([servo]) is added to the reflected rotor's
  (:meth:`biped.actuation.motor.GearMotor.thesis_state_space`). Its error weight and
  observer poles are those of [servo] (``spatial10.toml`` says why).

Why the thesis' design fails on the geared joint: it is a model mismatch, not a torque
limit. Its closed loop on the geared joint has a pole at |z| = 0.9991 without links (a 1.1 s
time constant) and is unstable with them (|z| = 1.003 at a knee, 1.007 at a hip pitch); on a
direct drive the legs' inertia alone destabilises it (|z| = 1.009-1.023). Gravity does not
matter through the gearhead (at most 0.19 N·m at a knee on the stand, 0.24 V), and the
summed error of (5.12) already removes a constant load, so there is no gravity feed-forward
and no added integral action.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from biped.actuation.lq_servo import LQServoDesign, design_lq_servo
from biped.actuation.motor import GearMotor, discretize
from biped.errors import ValidationError
from biped.params import ParameterSet
from biped.robots.spatial10 import JOINTS
from biped.robots.spatial10.joint_model import spatial10_lq_design, spatial10_plant
from biped.robots.spatial10.model import spatial10_motors
from biped.robots.spatial10.params import shipped_parameters

__all__ = [
    "SERVO_DESIGNS",
    "closed_loop_poles",
    "geared_link_inertias_kgm2",
    "geared_observer_poles",
    "spatial10_servo_designs",
]

SERVO_DESIGNS: tuple[str, ...] = ("thesis", "geared")
"""Slave servo designs: seed 001's (massless, direct drive) or the geared model's."""


def geared_link_inertias_kgm2(params: ParameterSet | None = None) -> tuple[float, ...]:
    """Link inertia each joint carries at the standing pose, in [kg·m²], shape (10,).

    Args:
        params: spatial10's parameters (``[servo]``); the shipped ones when None.
    """
    params = params or shipped_parameters()
    # Joint names are "r_knee", "l_hip_roll", …: both sides share one entry.
    return tuple(params.value("servo", f"{name[2:]}_link_inertia") for name in JOINTS)


def geared_observer_poles(params: ParameterSet | None = None) -> tuple[complex, ...]:
    """The geared design's observer poles, eigenvalues of Φ - L C (5.9).

    Args:
        params: spatial10's parameters (``[servo]``); the shipped ones when None.
    """
    params = params or shipped_parameters()
    return tuple(
        complex(params.value("servo", f"pole{i}_re"), params.value("servo", f"pole{i}_im"))
        for i in (1, 2, 3)
    )


def spatial10_servo_designs(
    kind: str = "thesis", dt_s: float = 1e-3, params: ParameterSet | None = None
) -> tuple[LQServoDesign, ...]:
    """One LQ servo and observer per joint, in the order of :data:`biped.robots.spatial10.JOINTS`.

    Args:
        kind: One of :data:`SERVO_DESIGNS`.
        dt_s: Sample time T in [s].
        params: spatial10's parameters; the shipped ones when None.

    Raises:
        ValidationError: An unknown kind.
    """
    if kind not in SERVO_DESIGNS:
        raise ValidationError("servo design", kind, f"one of {list(SERVO_DESIGNS)}")
    params = params or shipped_parameters()
    if kind == "thesis":
        plant = spatial10_plant(dt_s=dt_s, params=params)
        return (spatial10_lq_design(plant, params),) * len(JOINTS)
    r = params.value("study", "r")
    q_e = params.value("servo", "q_e")
    poles = geared_observer_poles(params)
    motor = spatial10_motors(params)[0]
    inertias = geared_link_inertias_kgm2(params)
    designs: dict[float, LQServoDesign] = {}
    for inertia in inertias:
        if inertia not in designs:
            a_m, b_m, c_m = motor.thesis_state_space(inertia)
            phi, gamma = discretize(a_m, b_m, dt_s)
            designs[inertia] = design_lq_servo(phi, gamma, c_m, q_e, r, poles, dt_s)
    return tuple(designs[j] for j in inertias)


def closed_loop_poles(
    design: LQServoDesign, motor: GearMotor, load_inertia_kgm2: float
) -> NDArray[np.complex128]:
    """Eigenvalues of a servo design closed around a linear joint, shape (7,).

    The joint is ``motor`` carrying ``load_inertia_kgm2`` (states θ, ω, i, sampled at the
    design's T with a zero-order hold), read without quantisation; the controller's states
    are the observer's x̂ and the summed error (:meth:`LQServoDesign.state_space`).

    Args:
        design: The servo and observer.
        motor: The joint's gear-motor.
        load_inertia_kgm2: Inertia of the links it carries in [kg·m²], >= 0.
    """
    a, b, _ = motor.state_space(load_inertia_kgm2)
    phi, gamma = discretize(a, b[:, 0], design.dt_s)
    c_p = np.array([1.0, 0.0, 0.0])
    a_c, _, b_y, c_c, _, d_y = design.state_space()
    n_c = a_c.shape[0]
    a_cl = np.zeros((3 + n_c, 3 + n_c))
    a_cl[:3, :3] = phi + float(d_y) * np.outer(gamma, c_p)
    a_cl[:3, 3:] = np.outer(gamma, c_c)
    a_cl[3:, :3] = np.outer(b_y, c_p)
    a_cl[3:, 3:] = a_c
    result: NDArray[np.complex128] = np.linalg.eigvals(a_cl).astype(np.complex128)
    return result
