"""planar6 hung from its track, as in the experiment of seed 000, chapter 6 (Fig. 6.1).

The trunk rides a frictionless track (a slide along x at the gait's hip height, pitch held),
so the legs carry only themselves; the feet meet the floor as the gait brings them down and
push the trunk along. The gait of Table 4.1 (:func:`biped.robots.planar6.gait.plan_walk`) is
tracked at 100 Hz (seed 000, section 2.3) through the serial link's delay: the command
computed from the sample taken at t_k reaches the bridges at t_(k+1) and holds until t_(k+2)
(``physics.toml`` [planar6_experiment] says why one sample).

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

import time
from collections.abc import Callable
from dataclasses import dataclass, replace

import mujoco
import numpy as np
from numpy.typing import NDArray

from biped.actuation.drive import HBridge
from biped.actuation.pid import DutyPID, load_gain_set
from biped.actuation.sensors import QuadratureEncoder
from biped.errors import ValidationError
from biped.robots.planar6 import JOINTS, Planar6Params
from biped.robots.planar6.gait import Planar6Walk, plan_walk
from biped.robots.planar6.pattern import Planar6GaitParams
from biped.sim.free_support import ContactReader
from biped.sim.mjcf import PhysicsParams, planar6_mjcf, planar6_motors
from biped.sim.mujoco_control import InverseDynamics, VoltagePID, feedforward_voltage
from biped.sim.mujoco_plant import MujocoPlant

__all__ = ["CONTROLLERS", "THESIS_TABLES_DEG", "HungResult", "error_table", "run_hung"]

Array = NDArray[np.float64]

CONTROLLERS: tuple[str, ...] = ("pd_I", "pd_II", "pid_I", "pid_II", "pid_ff", "computed_torque")
"""Controllers of the hung experiment: the thesis' four gain sets, then the better two."""

THESIS_TABLES_DEG: dict[str, dict[str, tuple[float, float]]] = {
    "pd_I": {"ankle": (12.48, 14.05), "knee": (21.65, 21.75), "hip": (9.511, 9.33)},
    "pd_II": {"ankle": (5.825, 6.972), "knee": (20.40, 21.35), "hip": (7.42, 9.445)},
    "pid_I": {"ankle": (8.682, 9.104), "knee": (28.28, 30.05), "hip": (9.725, 11.21)},
    "pid_II": {"ankle": (5.755, 5.059), "knee": (17.18, 17.52), "hip": (5.975, 7.69)},
}
"""Maximum steady-state errors (right, left) in [deg] of seed 000, Tables 6.1 and 6.2."""

_FEEDFORWARD = ("pid_ff", "computed_torque")


@dataclass(frozen=True)
class HungResult:
    """One hung run: the log and its figures of merit.

    Attributes:
        controller: Controller name (:data:`CONTROLLERS`).
        t: Control sample times in [s], shape (n,).
        q_ref: Reference joint angles in [rad], shape (n, 6), order :data:`JOINTS`.
        q: Measured (encoder) joint angles in [rad], shape (n, 6).
        voltage_v: Armature voltage applied in each period in [V], shape (n, 6).
        current_a: Armature current at each sample in [A], shape (n, 6).
        trunk_x_m: Trunk position on the track in [m], shape (n,).
        sole_load_n: Normal force of the floor on the right and left sole in [N], (n, 2).
        bodies_m: World positions of every body (for drawing) in [m], shape (n, nbody, 3).
        steady_window_s: (start, end) of the steady-state window in [s].
        max_steady_error_deg: Largest |error| in the window per joint in [deg], shape (6,).
        max_error_deg: Largest |error| over the whole walk per joint in [deg], shape (6,).
        saturated_pct: Share of samples with the bridge at its current limit or the duty at
            0 / 100 %, per joint, in [%], shape (6,).
        wall_s: Wall-clock time of the simulation in [s].
    """

    controller: str
    t: Array
    q_ref: Array
    q: Array
    voltage_v: Array
    current_a: Array
    trunk_x_m: Array
    sole_load_n: Array
    bodies_m: Array
    steady_window_s: tuple[float, float]
    max_steady_error_deg: Array
    max_error_deg: Array
    saturated_pct: Array
    wall_s: float

    @property
    def real_time_factor(self) -> float:
        """Simulated time over wall-clock time."""
        return float(self.t[-1] - self.t[0]) / max(self.wall_s, 1e-9)

    def steady_errors_deg(self) -> dict[str, float]:
        """Largest steady-state error per joint in [deg], keyed by joint name."""
        return {j: float(e) for j, e in zip(JOINTS, self.max_steady_error_deg, strict=True)}


def _walk(steps: int, rate_hz: float) -> Planar6Walk:
    return plan_walk(Planar6Params.load(), Planar6GaitParams.load(steps=steps, rate_hz=rate_hz))


def run_hung(
    controller: str = "computed_torque",
    steps: int = 10,
    progress: Callable[[float], None] | None = None,
    current_limit_a: float | None = None,
) -> HungResult:
    """Track the planar6 gait with the trunk hung from the track.

    Args:
        controller: One of :data:`CONTROLLERS`.
        steps: Number of steps K of the walk (>= 3, so that a steady window exists).
        progress: Called now and then with the fraction of the walk simulated.
        current_limit_a: The bridges' current limit in [A]; ``motors.toml`` [h_bridge]
            (3 A continuous, seed 000) when None.

    Returns:
        The log and the tracking errors.

    Raises:
        ValidationError: An unknown controller or too few steps.
    """
    if controller not in CONTROLLERS:
        raise ValidationError("controller", controller, f"one of {list(CONTROLLERS)}")
    if isinstance(steps, bool) or not isinstance(steps, int) or steps < 3:
        raise ValidationError("steps", steps, "an integer >= 3 (a start-up, a steady step, a stop)")
    physics = PhysicsParams.load()
    experiment = physics.sections["planar6_experiment"]
    dt_s = experiment["control_period"].value
    delay = round(experiment["serial_delay"].value / dt_s)
    walk = _walk(steps, 1.0 / dt_s)
    xml = planar6_mjcf(physics=physics)
    model = mujoco.MjModel.from_xml_string(xml)
    motors = planar6_motors()
    bridge = HBridge.load()
    if current_limit_a is not None:
        bridge = replace(bridge, current_limit_a=current_limit_a)
    encoders = [QuadratureEncoder.load(m.gear.ratio) for m in motors]
    track = int(model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "track")])
    hip_x = walk.pattern.pose.hip_xz[:, 0]
    hip_v = walk.pattern.velocity.hip_xz[:, 0]
    trolley = [
        mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, name)
        for name in ("track_position", "track_velocity")
    ]
    base = np.array(model.qpos0)
    base[track] = hip_x[0]
    plant = MujocoPlant(model, JOINTS, motors, dt_s, "duty", bridge, encoders, base_qpos=base)
    q_ref, dq_ref, ddq_ref = walk.joints.q, walk.joints.dq, walk.joints.ddq
    n = q_ref.shape[0]
    u0 = experiment["u0"].value
    v_ff = np.zeros((n, len(JOINTS)))
    if controller in _FEEDFORWARD:
        dynamics = InverseDynamics(xml, plant.qpos_index, plant.dof_index)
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
        gains = physics.sections["planar6_control"]
        pid = VoltagePID(
            gains["kp"].value,
            gains["kd"].value,
            gains["ki"].value if controller == "pid_ff" else 0.0,
            dt_s,
            bridge.supply_voltage_v,
            len(JOINTS),
        )
    else:
        duty_pid = DutyPID(load_gain_set(controller), dt_s, u0)
    measured = np.empty_like(q_ref)
    volts = np.empty_like(q_ref)
    current = np.empty_like(q_ref)
    trunk = np.empty(n)
    load = np.empty((n, 2))
    bodies = np.empty((n, model.nbody, 3))
    soles = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"{s}_sole") for s in "rl"]
    pending = [np.full(len(JOINTS), u0)] * delay
    meas = plant.reset(q_ref[0])
    data = plant.data
    qpos, xpos, ctrl = data.qpos, data.xpos, data.ctrl
    loads = _SoleLoads(model, soles)
    start = time.perf_counter()
    report_every = max(1, n // 50)
    for k in range(n):
        measured[k] = meas.q_rad
        current[k] = plant.current_a
        trunk[k] = qpos[track]
        loads.read(data, load[k])
        bodies[k] = xpos
        if controller in _FEEDFORWARD:
            v = pid.step(q_ref[k], dq_ref[k], meas.q_rad, v_ff[k])
            command = bridge.duty(v)
        else:
            command = duty_pid.step(q_ref[k], dq_ref[k], meas.q_rad)
        pending.append(command)
        ctrl[trolley] = (hip_x[min(k + 1, n - 1)], hip_v[min(k + 1, n - 1)])
        meas = plant.step(pending.pop(0))
        volts[k] = plant.last_voltage
        if progress is not None and k % report_every == 0:
            progress(k / n)
    wall = time.perf_counter() - start
    if progress is not None:
        progress(1.0)
    t = walk.joints.t
    period = walk.pattern.gait.period_s
    transient = experiment["transient_steps"].value
    window = (transient * period, (steps - 1) * period)
    inside = (t >= window[0] - 1e-9) & (t <= window[1] + 1e-9)
    error = np.degrees(np.abs(q_ref - measured))
    span = bridge.current_limit_a * 0.999
    saturated = (np.abs(current) >= span) | (np.abs(volts) >= bridge.supply_voltage_v * 0.999)
    return HungResult(
        controller=controller,
        t=t,
        q_ref=q_ref,
        q=measured,
        voltage_v=volts,
        current_a=current,
        trunk_x_m=trunk,
        sole_load_n=load,
        bodies_m=bodies,
        steady_window_s=window,
        max_steady_error_deg=error[inside].max(axis=0),
        max_error_deg=error.max(axis=0),
        saturated_pct=100.0 * saturated.mean(axis=0),
        wall_s=wall,
    )


class _SoleLoads:
    """Normal force of the floor on each sole in [N] (sum over its contacts)."""

    def __init__(self, model: mujoco.MjModel, soles: list[int]) -> None:
        self.soles = soles
        self.reader = ContactReader(model, tuple(soles), -1)

    def read(self, data: mujoco.MjData, out: Array) -> None:
        """Write the two soles' loads into ``out``, shape (2,)."""
        out[:] = 0.0
        if not data.ncon:
            return
        normal = self.reader.normal_forces(data)
        geom = data.contact.geom
        for i in range(data.ncon):
            g1, g2 = geom[i]
            for j, sole in enumerate(self.soles):
                if sole in (g1, g2):
                    out[j] += normal[i]


def error_table(results: list[HungResult], thesis: bool = True) -> str:
    """Maximum steady-state errors in the layout of seed 000, Tables 6.1-6.2, as Markdown.

    One pair of columns (right leg, left leg) per controller; rows ankle, knee, hip. With
    ``thesis``, the thesis' own numbers follow each of its gain sets in brackets.

    Args:
        results: Runs to tabulate, in column order.
        thesis: Add the thesis' values next to the sets it reports.
    """
    header = "| joint [deg] |" + "".join(
        f" {r.controller} right | {r.controller} left |" for r in results
    )
    rule = "|---|" + "---|---|" * len(results)
    lines = [header, rule]
    for part in ("ankle", "knee", "hip"):
        cells = []
        for r in results:
            errors = r.steady_errors_deg()
            for side, index in (("r", 0), ("l", 1)):
                cell = f"{errors[f'{side}_{part}']:.2f}"
                if thesis and r.controller in THESIS_TABLES_DEG:
                    cell += f" ({THESIS_TABLES_DEG[r.controller][part][index]:.2f})"
                cells.append(cell)
        lines.append(f"| {part.capitalize()} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
