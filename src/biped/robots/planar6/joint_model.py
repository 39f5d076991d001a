"""planar6's joints at the joint level: the loads they carry hung, the plant, the tracking.

The joint-level plant (:class:`biped.sim.joint_plant.JointPlant`) of the six joints with the
robot hung by its upright trunk (seed 000, Fig. 6.1): the gear-motors of section 2.2, the
LMD18200 bridges and the 500-pulse encoders, each joint carrying the links below it
(:mod:`biped.sim.joint_loads`); and the chapter-6 PD/PID (5.4) tracking a joint trajectory on
it. Every number comes from planar6's parameter set.
"""

from __future__ import annotations

import numpy as np

from biped.actuation.drive import HBridge
from biped.actuation.pid import DutyPID, load_gain_set
from biped.actuation.sensors import QuadratureEncoder
from biped.gait.trajectory import JointTrajectory
from biped.params import ParameterSet
from biped.robots.planar6.model import planar6_motors
from biped.robots.planar6.params import JOINTS, Planar6Params, shipped_parameters
from biped.sim.closed_loop import TrackingResult, simulate
from biped.sim.joint_loads import ChainLink, JointLoads, chain_loads
from biped.sim.joint_plant import JointPlant

__all__ = ["planar6_loads", "planar6_plant", "track_planar6"]


def planar6_loads(params: ParameterSet | None = None) -> JointLoads:
    """planar6 hung by its upright trunk: the geometry and the masses of [links].

    Inertias are taken with the legs straight (all joint angles 0).

    Args:
        params: planar6's parameters; the shipped ones when None.
    """
    params = params or shipped_parameters()
    p = Planar6Params.from_parameters(params)
    links = params.section("links")

    def value(key: str) -> float:
        return links[key].value

    foot_len = p.l_af + p.l_ab

    def leg(hip: int, knee: int, ankle: int, thigh: float, shank: float) -> tuple[ChainLink, ...]:
        m_t, m_s, m_f = value("thigh_mass"), value("shank_mass"), value("foot_mass")
        return (
            ChainLink(hip, 1.0, 0.0, -thigh, 0.0, -value("thigh_com"), m_t, m_t * thigh**2 / 12),
            ChainLink(knee, 1.0, 0.0, -shank, 0.0, -value("shank_com"), m_s, m_s * shank**2 / 12),
            # h = -x for a pitch about +y: the foot's COM ahead of the ankle is at -h.
            ChainLink(
                ankle,
                1.0,
                0.0,
                0.0,
                -value("foot_com_forward"),
                -value("foot_com_down"),
                m_f,
                m_f * foot_len**2 / 12,
            ),
        )

    chains = (leg(2, 1, 0, p.l2, p.l1), leg(3, 4, 5, p.l4, p.l5))
    return chain_loads(JOINTS, chains, np.zeros(6))


def planar6_plant(
    dt_s: float = 0.01,
    substep_s: float = 1e-3,
    encoders: bool = True,
    quantize_pwm: bool = True,
    sweeps: int = 2,
    params: ParameterSet | None = None,
) -> JointPlant:
    """planar6's six joints: gear-motors of §2.2, LMD18200 bridges, 500-pulse encoders.

    Args:
        dt_s: Control period in [s] (seed 000: 100 Hz).
        substep_s: Longest integration sub-step in [s].
        encoders: Read the joints through the encoders (else ideal angles).
        quantize_pwm: Round duties to the timer's resolution.
        sweeps: Fixed-point sweeps per control period.
        params: planar6's parameters (motors, bridges, encoders, links); the shipped ones
            when None.
    """
    params = params or shipped_parameters()
    motors = list(planar6_motors(params))
    encoder = params.section("encoder")
    encs = (
        [QuadratureEncoder.from_section(encoder, m.gear.ratio) for m in motors]
        if encoders
        else None
    )
    return JointPlant(
        motors,
        planar6_loads(params),
        dt_s,
        substep_s,
        "duty",
        HBridge.from_section(params.section("h_bridge")),
        encs,
        quantize_pwm=quantize_pwm,
        sweeps=sweeps,
    )


def track_planar6(
    trajectory: JointTrajectory,
    gain_set: str = "pid_II",
    plant: JointPlant | None = None,
    anti_windup: bool = False,
    derivative_filter_s: float | None = None,
    params: ParameterSet | None = None,
) -> TrackingResult:
    """planar6's PD/PID on duty (5.4) tracking a joint trajectory on the joint-level plant.

    Args:
        trajectory: The reference (e.g. ``plan_walk(...).joints``), sampled at the plant's
            control period.
        gain_set: One of :data:`biped.actuation.pid.GAIN_SETS`.
        plant: The plant; :func:`planar6_plant` of ``params`` at the trajectory's sampling
            period when None.
        anti_windup: Conditional integration.
        derivative_filter_s: Speed filter time constant in [s].
        params: planar6's parameters (the gain sets, the plant); the shipped ones when None.
    """
    params = params or shipped_parameters()
    p = plant or planar6_plant(dt_s=trajectory.dt_s, params=params)
    controller = DutyPID(
        load_gain_set(gain_set, params),
        p.dt_s,
        anti_windup=anti_windup,
        derivative_filter_s=derivative_filter_s,
    )
    return simulate(p, controller, trajectory)
