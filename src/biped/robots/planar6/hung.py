"""planar6 hung from its track, as in the experiment of seed 000, chapter 6 (Fig. 6.1).

The trunk rides a frictionless track (a slide along x at the gait's hip height, pitch held),
so the legs carry only themselves; the feet meet the floor as the gait brings them down and
push the trunk along. The gait of Table 4.1 (:func:`biped.robots.planar6.gait.plan_walk`) is
tracked at 100 Hz (seed 000, section 2.3) through the serial link's delay: the command
computed from the sample taken at t_k reaches the bridges at t_(k+1) and holds until t_(k+2)
(``planar6.toml`` [experiment] says why one sample).

Controllers (:data:`CONTROLLERS`):

- ``pd_I``, ``pd_II``, ``pid_I``, ``pid_II``: the thesis' duty-cycle PD and PID of eq. (5.4),
  u0 = 50 %, with the gain sets of sections 6.1-6.2 (:func:`biped.actuation.pid.load_gain_set`),
  speed from the backward difference of the encoder angle;
- ``pid_ff``: a voltage PID with gravity and friction feed-forward (the motor's back EMF
  counted as the drive's viscous friction);
- ``computed_torque``: a PD (the same gains, no integral) around the inverse dynamics of the
  reference motion (:mod:`biped.sim.mujoco_control`).

The two feed-forward controllers know the delay: their feed-forward is taken one sample
ahead, at the time the command will act. The feedback always sees the delayed sample.

Steady state: the thesis reports the largest error "after the biped robot reaches the steady
state", its first step being a start-up. Here the steady window is every step after the
first ``transient_steps`` and before the closing half step: t in [T_c, (K - 1) T_c].
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import mujoco
import numpy as np

from biped.actuation.drive import HBridge
from biped.actuation.pid import DutyPID, load_gain_set
from biped.actuation.sensors import QuadratureEncoder
from biped.errors import ValidationError
from biped.params import ParameterSet
from biped.robots.planar6 import JOINTS, Planar6Params
from biped.robots.planar6.gait import Planar6Walk, plan_walk
from biped.robots.planar6.hung_result import HungResult, error_table, thesis_tables_deg
from biped.robots.planar6.model import planar6_mjcf, planar6_motors, planar6_names
from biped.robots.planar6.params import shipped_parameters
from biped.robots.planar6.pattern import Planar6GaitParams
from biped.sim.episode_control import (
    Controller,
    Delayed,
    DutyTracker,
    FeedForward,
    InDuty,
    VoltageTracker,
)
from biped.sim.measures import SaturationRule, tracking_error_deg
from biped.sim.mujoco_control import InverseDynamics, VoltagePID, feedforward_voltage
from biped.sim.mujoco_plant import MujocoPlant
from biped.sim.walk_runner import TrackMounting, walk_on_track

__all__ = ["CONTROLLERS", "HungResult", "error_table", "run_hung", "thesis_tables_deg"]

CONTROLLERS: tuple[str, ...] = ("pd_I", "pd_II", "pid_I", "pid_II", "pid_ff", "computed_torque")
"""Controllers of the hung experiment: the thesis' four gain sets, then the better two."""

_FEEDFORWARD = ("pid_ff", "computed_torque")


def _walk(params: ParameterSet, steps: int, rate_hz: float) -> Planar6Walk:
    gait = Planar6GaitParams.from_parameters(params, steps=steps, rate_hz=rate_hz)
    return plan_walk(Planar6Params.from_parameters(params), gait)


def run_hung(
    controller: str = "computed_torque",
    steps: int = 10,
    progress: Callable[[float], None] | None = None,
    current_limit_a: float | None = None,
    params: ParameterSet | None = None,
) -> HungResult:
    """Track the planar6 gait with the trunk hung from the track.

    Args:
        controller: One of :data:`CONTROLLERS`.
        steps: Number of steps K of the walk (>= 3, so that a steady window exists).
        progress: Called now and then with the fraction of the walk simulated.
        current_limit_a: The bridges' current limit in [A]; [h_bridge] of ``params``
            (3 A continuous, seed 000) when None.
        params: planar6's parameters (geometry, gait, motors, bridges, encoders, gains,
            the experiment's timing, physics); the shipped ones when None.

    Returns:
        The log and the tracking errors.

    Raises:
        ValidationError: An unknown controller or too few steps.
    """
    if controller not in CONTROLLERS:
        raise ValidationError("controller", controller, f"one of {list(CONTROLLERS)}")
    if isinstance(steps, bool) or not isinstance(steps, int) or steps < 3:
        raise ValidationError("steps", steps, "an integer >= 3 (a start-up, a steady step, a stop)")
    physics = params or shipped_parameters()
    experiment = physics.section("experiment")
    dt_s = experiment["control_period"].value
    delay = round(experiment["serial_delay"].value / dt_s)
    walk = _walk(physics, steps, 1.0 / dt_s)
    xml = planar6_mjcf(physics)
    model = mujoco.MjModel.from_xml_string(xml)
    motors = planar6_motors(physics)
    bridge = HBridge.from_section(physics.section("h_bridge"))
    if current_limit_a is not None:
        bridge = replace(bridge, current_limit_a=current_limit_a)
    encoder = physics.section("encoder")
    encoders = [QuadratureEncoder.from_section(encoder, m.gear.ratio) for m in motors]
    track = int(model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "track")])
    hip_x = walk.pattern.pose.hip_xz[:, 0]
    hip_v = walk.pattern.velocity.hip_xz[:, 0]
    base = np.array(model.qpos0)
    base[track] = hip_x[0]
    plant = MujocoPlant(model, JOINTS, motors, dt_s, "duty", bridge, encoders, base_qpos=base)
    q_ref, dq_ref, ddq_ref = walk.joints.q, walk.joints.dq, walk.joints.ddq
    n = q_ref.shape[0]
    u0 = experiment["u0"].value
    v_ff = np.zeros((n, len(JOINTS)))
    if controller in _FEEDFORWARD:
        dynamics = InverseDynamics(model, plant.qpos_index, plant.dof_index)
        base_rows = np.tile(base, (n, 1))
        base_rows[:, track] = hip_x
        if controller == "computed_torque":
            vel = np.zeros((n, model.nv))
            acc = np.zeros((n, model.nv))
            vel[:, track] = walk.pattern.velocity.hip_xz[:, 0]
            acc[:, track] = walk.pattern.acceleration.hip_xz[:, 0]
            tau = dynamics.torques(q_ref, dq_ref, ddq_ref, base_rows, vel, acc)
        else:
            tau = dynamics.torques(q_ref, None, None, base_rows)
        v_ff = feedforward_voltage(motors, tau, dq_ref)
        # Known delay: the command from sample k acts over [t_(k+delay), t_(k+delay+1)];
        # its feed-forward is the mean of the two ends.
        ahead = np.vstack([v_ff, np.repeat(v_ff[-1:], delay + 1, axis=0)])
        v_ff = 0.5 * (ahead[delay : delay + n] + ahead[delay + 1 : delay + 1 + n])
        gains = physics.section("control")
        pid = VoltagePID(
            gains["kp"].value,
            gains["kd"].value,
            gains["ki"].value if controller == "pid_ff" else 0.0,
            dt_s,
            bridge.supply_voltage_v,
            len(JOINTS),
        )
        inner: Controller = InDuty(FeedForward(VoltageTracker(pid, q_ref, dq_ref), v_ff), bridge)
    else:
        inner = DutyTracker(DutyPID(load_gain_set(controller, physics), dt_s, u0), q_ref, dq_ref)
    # The trolley is set to where the plan has the hip at the period's end.
    following = np.minimum(np.arange(n) + 1, n - 1)
    mounting = TrackMounting(
        track,
        ("track_position", "track_velocity"),
        np.column_stack([hip_x, hip_v])[following],
        planar6_names(free=False).soles,
    )
    control = Delayed(inner, delay, np.full(len(JOINTS), u0))
    run = walk_on_track(
        plant, control, q_ref[0], mounting, SaturationRule.of_plant(plant), progress
    )
    t = walk.joints.t
    period = walk.pattern.gait.period_s
    transient = experiment["transient_steps"].value
    window = (transient * period, (steps - 1) * period)
    inside = (t >= window[0] - 1e-9) & (t <= window[1] + 1e-9)
    error = tracking_error_deg(q_ref, run.measured)
    return HungResult(
        controller=controller,
        t=t,
        q_ref=q_ref,
        q=run.measured,
        voltage_v=run.voltage_v,
        current_a=run.current_a,
        trunk_x_m=run.trunk_x_m,
        sole_load_n=run.sole_load_n,
        bodies_m=run.bodies_m,
        steady_window_s=window,
        max_steady_error_deg=error[inside].max(axis=0),
        max_error_deg=error.max(axis=0),
        saturated_pct=run.saturated_pct,
        mjcf=xml,
        step_starts_s=tuple(float(knots.t_s[0]) for knots in walk.pattern.foot_knots),
        wall_s=run.wall_s,
        model=model,
    )
