"""spatial10's joints at the joint level: the loads they carry, the plant, the LQ servo.

The joint-level plant (:class:`biped.sim.joint_plant.JointPlant`) of the ten joints: Table
5.1's motor at each (seed 001), the loads of the point masses (:mod:`biped.sim.joint_loads`),
optionally the 10-bit potentiometer readings; the LQ servo with observer of section 5.1.5
designed for that joint, and tracking a joint trajectory with it. Every number comes from
spatial10's parameter set.
"""

from __future__ import annotations

import math

import numpy as np

from biped.actuation.lq_servo import LQServoDesign, design_lq_servo
from biped.actuation.motor import discretize, gear_motor_from_section
from biped.actuation.sensors import Potentiometer
from biped.errors import ValidationError
from biped.gait.trajectory import JointTrajectory
from biped.params import ParameterSet
from biped.robots.spatial10.params import JOINT_SIGNS, JOINTS, Spatial10Params, shipped_parameters
from biped.sim.closed_loop import (
    LQJointController,
    TrackingResult,
    simulate,
    simulate_lq_linear,
)
from biped.sim.joint_loads import ChainLink, JointLoads, chain_loads
from biped.sim.joint_plant import JointPlant

__all__ = ["spatial10_loads", "spatial10_lq_design", "spatial10_plant", "track_spatial10"]


def spatial10_loads(params: ParameterSet | None = None) -> JointLoads:
    """spatial10 hung by its pelvis: the point masses of ``spatial10.toml``.

    Seed 001 puts all the mass at the pelvis and takes the legs' masses as negligible (text
    before eq. 2.22), so with the shipped file every load is zero and each joint carries only
    its motor. Knee and ankle point masses, if given, load the pitch joints in the sagittal
    plane and the roll joints in the frontal plane (planes treated separately: exact for
    small roll angles), with the inertia at the standing posture of Table 4.1.

    Args:
        params: spatial10's parameters; the shipped ones when None.
    """
    p = Spatial10Params.from_parameters(params or shipped_parameters())
    m = dict(zip(("m_b", "m_1", "m_2", "m_c", "m_3", "m_4", "m_e"), p.masses_kg, strict=True))
    q0 = np.asarray(p.initial_q_rad)
    s = JOINT_SIGNS
    chains: list[tuple[ChainLink, ...]] = []
    for hip_p, knee, ankle_p, hip_r, ankle_r, m_knee, m_ankle, upper, lower in (
        (4, 2, 0, 3, 1, m["m_1"], m["m_b"], p.l2_m, p.l1_m),
        (6, 7, 9, 5, 8, m["m_4"], m["m_e"], p.l4_m, p.l5_m),
    ):
        chains.append(
            (
                ChainLink(hip_p, s[hip_p], 0.0, -upper, 0.0, -upper, m_knee),
                ChainLink(knee, s[knee], 0.0, -lower, 0.0, -lower, m_ankle),
                ChainLink(ankle_p, s[ankle_p], 0.0, 0.0, 0.0, 0.0, 0.0),
            )
        )
        thigh_pitch = s[hip_p] * q0[hip_p]
        depth_knee = upper * math.cos(thigh_pitch)
        depth_ankle = depth_knee + lower * math.cos(thigh_pitch + s[knee] * q0[knee])
        total = m_knee + m_ankle
        com = (m_knee * depth_knee + m_ankle * depth_ankle) / total if total > 0 else 0.0
        chains.append(
            (
                ChainLink(hip_r, s[hip_r], 0.0, -depth_ankle, 0.0, -com, total),
                ChainLink(ankle_r, s[ankle_r], 0.0, 0.0, 0.0, 0.0, 0.0),
            )
        )
    return chain_loads(JOINTS, tuple(chains), q0)


def spatial10_plant(
    dt_s: float = 1e-3,
    substep_s: float = 1e-3,
    voltage_bound_v: float | None = None,
    potentiometer: bool = False,
    params: ParameterSet | None = None,
) -> JointPlant:
    """spatial10's ten joints: Table 5.1's motor at each, loads from ``spatial10.toml``.

    Args:
        dt_s: Control period in [s].
        substep_s: Longest integration sub-step in [s].
        voltage_bound_v: Clip the voltages to ± this in [V]; None for no bound.
        potentiometer: Read the joints through the 10-bit ADC (else ideal angles).
        params: spatial10's parameters ([motor], [potentiometer], the masses); the shipped
            ones when None.
    """
    params = params or shipped_parameters()
    motor = gear_motor_from_section(params.section("motor"), "spatial10_motor")
    loads = spatial10_loads(params)
    return JointPlant(
        [motor] * len(loads.joints),
        loads,
        dt_s,
        substep_s,
        "voltage",
        voltage_bound_v=voltage_bound_v,
        potentiometer=(
            Potentiometer.from_section(params.section("potentiometer")) if potentiometer else None
        ),
    )


def spatial10_lq_design(plant: JointPlant, params: ParameterSet | None = None) -> LQServoDesign:
    """The LQ servo and observer of [study] and [observer] for a plant's joint.

    Args:
        plant: A plant of identical joints; the design uses joint 0's motor and load.
        params: spatial10's parameters; the shipped ones when None.
    """
    data = (params or shipped_parameters()).sections
    study, poles = data["study"], data["observer"]
    motor = plant.motors[0]
    a_m, b_m, c_m = motor.thesis_state_space(float(plant.loads.inertia_kgm2[0]))
    phi, gamma = discretize(a_m, b_m, plant.dt_s)
    p = [complex(poles[f"pole{i}_re"].value, poles[f"pole{i}_im"].value) for i in (1, 2, 3)]
    return design_lq_servo(phi, gamma, c_m, study["q_e"].value, study["r"].value, p, plant.dt_s)


def track_spatial10(
    trajectory: JointTrajectory,
    plant: JointPlant | None = None,
    method: str = "auto",
    params: ParameterSet | None = None,
) -> TrackingResult:
    """spatial10's LQ servo with observer at every joint, tracking a joint trajectory.

    Args:
        trajectory: The reference, sampled at the plant's control period.
        plant: The plant; :func:`spatial10_plant` of ``params`` at the trajectory's
            sampling period when None.
        method: ``"linear"``, ``"stepped"`` or ``"auto"`` (linear when the plant allows).
        params: spatial10's parameters; the shipped ones when None.
    """
    if method not in ("auto", "linear", "stepped"):
        raise ValidationError("method", method, "'auto', 'linear' or 'stepped'")
    params = params or shipped_parameters()
    p = plant or spatial10_plant(dt_s=trajectory.dt_s, params=params)
    design = spatial10_lq_design(p, params)
    if method == "linear" or (method == "auto" and p.is_linear and p.substeps == 1):
        return simulate_lq_linear(design, p, trajectory)
    return simulate(p, LQJointController(design, trajectory.q[0]), trajectory)
