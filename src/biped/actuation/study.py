"""The single-joint study of seed 001, section 5.1.5: LQ servo with observer against PID.

spatial10's motor (Table 5.1) tracks a step and a joint trajectory under three controllers:

- ``lq_observer``: the LQ servo (5.12)-(5.13) on the full-order observer (5.8)-(5.10), poles
  0.5 and 0.375 ± j0.32;
- ``pid_unbounded``: the PID (5.14) with k_p = 417.7, k_i = 21915.4, k_d = 0.6;
- ``pid_bounded``: the same PID with its output clipped to ±24 V.

The motor is simulated in its physical state (θ, ω, i), sampled exactly (zero-order hold,
5.7) at the controller's sampling time; observer and servo use the thesis' phase-variable
state (θ, θ̇, θ̈), as section 5.1 does. The thesis' sampling time and LQ weights are lost
from the text; ``spatial10.toml`` [study] states the values used and why.

Figures of merit, for a step from r0 to r1:

- overshoot: ``(max y - r1) / (r1 - r0)`` in [%] (0 when y never passes r1);
- settling time: the first time after which ``|y - r1| <= 2 % |r1 - r0|`` for good;
- peak voltage: ``max |V|`` in [V], and the range [min V, max V];
- observer convergence: the first time after which the observer's output error stays within
  2 % of its initial value, starting the observer ``observer_error`` away from the motor.

A loop whose output leaves ±1000 times the step is reported unstable, with no figures.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from biped.actuation.lq_servo import LQServoController, LQServoDesign, design_lq_servo
from biped.actuation.motor import GearMotor, discretize, gear_motor_from_section
from biped.actuation.pid import DiscretePID, pid_from_section
from biped.errors import ValidationError
from biped.params import ParameterSet

__all__ = [
    "CONTROLLERS",
    "STUDY_FILE",
    "ControllerMetrics",
    "Response",
    "StudyConfig",
    "StudyResult",
    "overshoot_pct",
    "run_study",
    "settling_time_s",
]

STUDY_FILE = "spatial10.toml"
"""The parameter file of the study's robot: the study is seed 001's, on spatial10's motor."""

Array = NDArray[np.float64]

CONTROLLERS: tuple[str, ...] = ("lq_observer", "pid_unbounded", "pid_bounded")
_UNSTABLE_FACTOR = 1e3


@dataclass(frozen=True)
class StudyConfig:
    """Settings of the study (defaults: ``spatial10.toml`` [study]).

    Attributes:
        sample_time_s: Sampling time of the LQ servo and observer in [s].
        pid_sample_time_s: Sampling time of the PID in [s].
        q_e: Weight on e² (3.29).
        r: Weight on ΔV² (3.29).
        step_rad: Step amplitude in [rad].
        duration_s: Length of each run in [s].
        observer_error_rad: Initial angle error of the observer in [rad].
        observer_poles: Eigenvalues of Φ - L C.
        voltage_bound_v: Bound of the bounded PID in [V].
    """

    sample_time_s: float = 1e-3
    pid_sample_time_s: float = 1e-4
    q_e: float = 1.0
    r: float = 1.0 / 24.0**2
    step_rad: float = 1.0
    duration_s: float = 0.3
    observer_error_rad: float = 0.2
    observer_poles: tuple[complex, ...] = (0.5, 0.375 + 0.32j, 0.375 - 0.32j)
    voltage_bound_v: float = 24.0

    def __post_init__(self) -> None:
        for name in ("sample_time_s", "pid_sample_time_s", "duration_s", "voltage_bound_v"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValidationError(name, value, "a finite value > 0")
        if not (math.isfinite(self.step_rad) and self.step_rad != 0.0):
            raise ValidationError("step_rad", self.step_rad, "a finite, non-zero step")
        for name in ("sample_time_s", "pid_sample_time_s"):
            if getattr(self, name) * 10 > self.duration_s:
                raise ValidationError(name, getattr(self, name), "at most a tenth of duration_s")

    @classmethod
    def load(cls, params: ParameterSet | None = None, **changes: float) -> StudyConfig:
        """The settings of a parameter set, with keyword changes (``sample_time_s=2e-3``).

        Args:
            params: The robot's parameters (``[study]``, ``[observer]``, ``[pid]``);
                spatial10's shipped file when None.
            **changes: Fields to replace.
        """
        data = (params or ParameterSet.shipped(STUDY_FILE)).sections
        study, poles, pid = data["study"], data["observer"], data["pid"]
        values: dict[str, object] = {
            "sample_time_s": study["sample_time"].value,
            "q_e": study["q_e"].value,
            "r": study["r"].value,
            "step_rad": study["step"].value,
            "duration_s": study["duration"].value,
            "observer_error_rad": study["observer_error"].value,
            "observer_poles": tuple(
                complex(poles[f"pole{i}_re"].value, poles[f"pole{i}_im"].value) for i in (1, 2, 3)
            ),
            "voltage_bound_v": pid["voltage_bound"].value,
        }
        values.update(changes)
        return cls(**values)  # type: ignore[arg-type]


@dataclass(frozen=True)
class Response:
    """One closed-loop run of the motor.

    Attributes:
        controller: Controller name.
        t: Sample times in [s], shape (n,).
        reference: r(k) in [rad], shape (n,).
        y: Motor angle in [rad], shape (n,).
        voltage: V(k) in [V], shape (n,).
        state: Motor state in the thesis' basis (θ, θ̇, θ̈), shape (n, 3).
        estimate: Observer estimate in the same basis, shape (n, 3); None without observer.
    """

    controller: str
    t: Array
    reference: Array
    y: Array
    voltage: Array
    state: Array
    estimate: Array | None = None

    @property
    def stable(self) -> bool:
        """False when the output ran away (see module docs)."""
        scale = _UNSTABLE_FACTOR * max(1.0, float(np.abs(self.reference).max()))
        return bool(np.all(np.isfinite(self.y)) and np.abs(self.y).max() < scale)


@dataclass(frozen=True)
class ControllerMetrics:
    """Figures of merit of one controller (None where the loop is unstable).

    Attributes:
        controller: Controller name.
        sample_time_s: Its sampling time in [s].
        stable: Whether the step response stayed bounded.
        overshoot_pct: Step overshoot in [%].
        settling_s: 2 % settling time of the step in [s].
        peak_voltage_v: Largest |V| on the step in [V].
        min_voltage_v: Smallest V on the step in [V].
        max_voltage_v: Largest V on the step in [V].
        trajectory_max_error_rad: Largest |r - y| on the joint trajectory in [rad].
        trajectory_peak_voltage_v: Largest |V| on the joint trajectory in [V].
    """

    controller: str
    sample_time_s: float
    stable: bool
    overshoot_pct: float | None
    settling_s: float | None
    peak_voltage_v: float | None
    min_voltage_v: float | None
    max_voltage_v: float | None
    trajectory_max_error_rad: float | None
    trajectory_peak_voltage_v: float | None

    def as_dict(self) -> dict[str, object]:
        """A JSON-ready mapping."""
        return {
            "sample_time_s": self.sample_time_s,
            "stable": self.stable,
            "overshoot_pct": self.overshoot_pct,
            "settling_s": self.settling_s,
            "peak_voltage_v": self.peak_voltage_v,
            "voltage_range_v": [self.min_voltage_v, self.max_voltage_v],
            "trajectory_max_error_rad": self.trajectory_max_error_rad,
            "trajectory_peak_voltage_v": self.trajectory_peak_voltage_v,
        }


@dataclass(frozen=True)
class StudyResult:
    """Everything the study computed.

    Attributes:
        config: The settings.
        design: The LQ servo and observer.
        metrics: Figures of merit per controller, keyed by :data:`CONTROLLERS`.
        observer_convergence_s: Observer convergence time in [s] (None if it never does).
        observer_run: The run with the observer started off the motor's state.
        steps: Step responses per controller.
        trajectories: Joint-trajectory responses per controller.
    """

    config: StudyConfig
    design: LQServoDesign
    metrics: dict[str, ControllerMetrics]
    observer_convergence_s: float | None
    observer_run: Response
    steps: dict[str, Response] = field(repr=False)
    trajectories: dict[str, Response] = field(repr=False)

    def as_dict(self) -> dict[str, object]:
        """A JSON-ready mapping: per controller figures plus the observer's convergence."""
        c = self.config
        return {
            "sample_time_s": c.sample_time_s,
            "pid_sample_time_s": c.pid_sample_time_s,
            "q_e": c.q_e,
            "r": c.r,
            "step_rad": c.step_rad,
            "observer_poles": [[p.real, p.imag] for p in c.observer_poles],
            "observer_gain": self.design.observer.gain.tolist(),
            "k_e": self.design.k_e,
            "k_x": self.design.k_x.tolist(),
            "observer_convergence_s": self.observer_convergence_s,
            "controllers": {name: m.as_dict() for name, m in self.metrics.items()},
        }


def overshoot_pct(y: Array, start: float, target: float) -> float:
    """Overshoot of a step response in [%], 0 when the output never passes the target.

    Args:
        y: Output samples.
        start: Value before the step.
        target: Value after the step.
    """
    span = target - start
    beyond = (np.asarray(y, dtype=float) - target) / span
    return float(max(0.0, beyond.max()) * 100.0)


def settling_time_s(t: Array, y: Array, start: float, target: float, band: float = 0.02) -> float:
    """First time after which ``|y - target| <= band |target - start|`` for good, in [s].

    Args:
        t: Sample times in [s].
        y: Output samples.
        start: Value before the step.
        target: Value after the step.
        band: Relative band (2 % by default).
    """
    outside = np.flatnonzero(np.abs(np.asarray(y) - target) > band * abs(target - start))
    if outside.size == 0:
        return float(t[0])
    if outside[-1] == len(t) - 1:
        return math.inf
    return float(t[outside[-1] + 1])


def _trajectory_reference(t: Array, amplitude: float) -> Array:
    """A joint swing: minimum-jerk rise 0 → A in 0.1 s, hold 0.05 s, back in 0.1 s.

    A smooth reference of a gait's joint speed (about 10 rad/s peak for A = 1 rad); a
    synthetic stand-in for the IK angles of Figs. 5.19-5.28.
    """

    def blend(s: Array) -> Array:
        s = np.clip(s, 0.0, 1.0)
        result: Array = s**3 * (10.0 - 15.0 * s + 6.0 * s * s)
        return result

    rise = blend((t - 0.02) / 0.1)
    fall = blend((t - 0.17) / 0.1)
    result: Array = amplitude * (rise - fall)
    return result


class _Simulator:
    """The motor sampled at T, stepped under a controller."""

    def __init__(self, motor: GearMotor, dt_s: float) -> None:
        a, b, _ = motor.state_space()
        self.phi, gamma = discretize(a, b[:, 0], dt_s)
        self.gamma = np.asarray(gamma)
        self.transform = motor.thesis_transform()
        self.dt_s = dt_s

    def run_lq(
        self, controller: LQServoController, reference: Array, name: str, x_hat0: Array
    ) -> Response:
        controller.reset(x_hat0)
        n = reference.shape[0]
        x = np.zeros(3)
        states, estimates = np.empty((n, 3)), np.empty((n, 3))
        voltage = np.empty(n)
        for k in range(n):
            states[k] = x
            estimates[k] = controller.estimate[0]
            v = controller.step(reference[k : k + 1], x[:1])[0]
            voltage[k] = v
            x = self.phi @ x + self.gamma * v
        return self._response(name, reference, voltage, states, estimates)

    def run_pid(self, pid: DiscretePID, reference: Array, name: str) -> Response:
        controller = pid.controller(1)
        n = reference.shape[0]
        x = np.zeros(3)
        states = np.empty((n, 3))
        voltage = np.empty(n)
        limit = _UNSTABLE_FACTOR * max(1.0, float(np.abs(reference).max()))
        for k in range(n):
            states[k] = x
            v = controller.step(reference[k : k + 1], x[:1])[0]
            voltage[k] = v
            x = self.phi @ x + self.gamma * v
            if not abs(x[0]) < limit:
                states[k + 1 :] = np.nan
                voltage[k + 1 :] = np.nan
                break
        return self._response(name, reference, voltage, states, None)

    def _response(
        self,
        name: str,
        reference: Array,
        voltage: Array,
        states: Array,
        estimates: Array | None,
    ) -> Response:
        t = np.arange(reference.shape[0], dtype=np.float64) * self.dt_s
        thesis = states @ self.transform.T
        return Response(name, t, reference, states[:, 0], voltage, thesis, estimates)


def _metrics(
    name: str, dt_s: float, step: Response, trajectory: Response, target: float
) -> ControllerMetrics:
    stable = step.stable
    if not stable:
        return ControllerMetrics(name, dt_s, False, None, None, None, None, None, None, None)
    settle = settling_time_s(step.t, step.y, 0.0, target)
    traj_ok = trajectory.stable
    return ControllerMetrics(
        controller=name,
        sample_time_s=dt_s,
        stable=True,
        overshoot_pct=overshoot_pct(step.y, 0.0, target),
        settling_s=settle if math.isfinite(settle) else None,
        peak_voltage_v=float(np.abs(step.voltage).max()),
        min_voltage_v=float(step.voltage.min()),
        max_voltage_v=float(step.voltage.max()),
        trajectory_max_error_rad=float(np.abs(trajectory.reference - trajectory.y).max())
        if traj_ok
        else None,
        trajectory_peak_voltage_v=float(np.abs(trajectory.voltage).max()) if traj_ok else None,
    )


def _convergence_s(run: Response) -> float | None:
    if run.estimate is None:
        return None
    error = np.abs(run.estimate[:, 0] - run.state[:, 0])
    initial = error[0]
    if initial == 0.0:
        return 0.0
    outside = np.flatnonzero(error > 0.02 * initial)
    if outside.size == 0:
        return 0.0
    if outside[-1] == error.size - 1:
        return None
    return float(run.t[outside[-1] + 1])


def run_study(
    config: StudyConfig | None = None,
    motor: GearMotor | None = None,
    params: ParameterSet | None = None,
) -> StudyResult:
    """Run the three controllers on the step and on the joint trajectory.

    Args:
        config: Settings; :meth:`StudyConfig.load` when None.
        motor: The motor; the ``[motor]`` of ``params`` (Table 5.1's) when None.
        params: The robot's parameters (its ``[motor]`` and ``[pid]``); spatial10's shipped
            file when None.

    Returns:
        Responses and figures of merit.
    """
    params = params or ParameterSet.shipped(STUDY_FILE)
    cfg = config or StudyConfig.load(params)
    plant = motor or gear_motor_from_section(params.section("motor"), "spatial10_motor")
    a_m, b_m, c_m = plant.thesis_state_space()
    phi_m, gamma_m = discretize(a_m, b_m, cfg.sample_time_s)
    design = design_lq_servo(
        phi_m, gamma_m, c_m, cfg.q_e, cfg.r, np.array(cfg.observer_poles), cfg.sample_time_s
    )
    lq_sim = _Simulator(plant, cfg.sample_time_s)
    pid_sim = _Simulator(plant, cfg.pid_sample_time_s)
    n_lq = round(cfg.duration_s / cfg.sample_time_s)
    n_pid = round(cfg.duration_s / cfg.pid_sample_time_s)
    step_lq = np.full(n_lq, cfg.step_rad)
    step_pid = np.full(n_pid, cfg.step_rad)
    t_lq = np.arange(n_lq, dtype=np.float64) * cfg.sample_time_s
    t_pid = np.arange(n_pid, dtype=np.float64) * cfg.pid_sample_time_s
    traj_lq = _trajectory_reference(t_lq, cfg.step_rad)
    traj_pid = _trajectory_reference(t_pid, cfg.step_rad)
    controller = LQServoController(design)
    wrong = np.array([cfg.observer_error_rad, 0.0, 0.0])
    observer_run = lq_sim.run_lq(controller, step_lq, "lq_observer", wrong)
    steps = {"lq_observer": lq_sim.run_lq(controller, step_lq, "lq_observer", np.zeros(3))}
    trajectories = {"lq_observer": lq_sim.run_lq(controller, traj_lq, "lq_observer", np.zeros(3))}
    for name, bounded in (("pid_unbounded", False), ("pid_bounded", True)):
        pid = pid_from_section(params.section("pid"), cfg.pid_sample_time_s, bounded)
        if bounded:
            pid = DiscretePID(pid.kp, pid.ki, pid.kd, pid.dt_s, cfg.voltage_bound_v)
        steps[name] = pid_sim.run_pid(pid, step_pid, name)
        trajectories[name] = pid_sim.run_pid(pid, traj_pid, name)
    metrics = {
        name: _metrics(
            name,
            cfg.sample_time_s if name == "lq_observer" else cfg.pid_sample_time_s,
            steps[name],
            trajectories[name],
            cfg.step_rad,
        )
        for name in CONTROLLERS
    }
    return StudyResult(
        config=cfg,
        design=design,
        metrics=metrics,
        observer_convergence_s=_convergence_s(observer_run),
        observer_run=observer_run,
        steps=steps,
        trajectories=trajectories,
    )
