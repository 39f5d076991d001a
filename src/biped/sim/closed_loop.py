"""Track a whole joint trajectory in closed loop on the joint-level plant.

Two ways to run a loop:

- :func:`simulate`: any controller on any :class:`biped.sim.plant.Plant`, one control
  period at a time (the way a real-time program drives the hardware);
- :func:`simulate_lq_linear`: the LQ servo with observer on a linear plant (spatial10 with
  the thesis' massless legs, no bound, ideal sensor), as one linear time-invariant system
  over the whole trajectory: its state recursion runs compiled
  (:func:`biped.control.kernels.lti_states`) for all joints at once; it gives the numbers of
  :func:`simulate` to rounding (tested) at a fraction of the cost.

:func:`track_planar6` and :func:`track_spatial10` set up the robot's plant and controller and
pick the way to run.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biped.actuation.lq_servo import LQServoController, LQServoDesign
from biped.actuation.motor import discretize
from biped.control.kernels import lti_states
from biped.errors import ValidationError
from biped.gait.trajectory import JointTrajectory
from biped.sim.joint_plant import JointPlant
from biped.sim.plant import Plant

__all__ = [
    "JointController",
    "LQJointController",
    "TrackingResult",
    "simulate",
    "simulate_lq_linear",
]

Array = NDArray[np.float64]


class JointController(Protocol):
    """A controller for k joints, stepped once per control period."""

    def reset(self) -> None:
        """Forget the past."""
        ...

    def step(self, q_ref: ArrayLike, dq_ref: ArrayLike, q_measured: ArrayLike) -> Array:
        """Commands (duties or volts) from the reference and the measured angles.

        Args:
            q_ref: Desired angles in [rad], shape (k,).
            dq_ref: Desired speeds in [rad/s], shape (k,).
            q_measured: Measured angles in [rad], shape (k,).
        """
        ...


class LQJointController:
    """The LQ servo with observer behind the :class:`JointController` interface.

    Args:
        design: Servo and observer, in the thesis' state (θ, θ̇, θ̈).
        q0_rad: Angles the observer starts from (at rest), shape (k,).
    """

    def __init__(self, design: LQServoDesign, q0_rad: ArrayLike) -> None:
        self.q0 = np.asarray(q0_rad, dtype=float)
        self.inner = LQServoController(design, self.q0.shape[0])
        self.reset()

    def reset(self) -> None:
        """Observer at rest at ``q0_rad``, V(-1) = 0."""
        x_hat0 = np.zeros((self.q0.shape[0], 3))
        x_hat0[:, 0] = self.q0
        self.inner.reset(x_hat0)

    def step(self, q_ref: ArrayLike, dq_ref: ArrayLike, q_measured: ArrayLike) -> Array:
        """Voltages V(k) of (5.12).

        Args:
            q_ref: Desired angles in [rad], shape (k,).
            dq_ref: Desired speeds in [rad/s] (unused: (5.11) takes no future reference).
            q_measured: Measured angles in [rad], shape (k,).
        """
        return self.inner.step(q_ref, q_measured)


@dataclass(frozen=True)
class TrackingResult:
    """A closed-loop run over a joint trajectory.

    Attributes:
        t: Sample times in [s], shape (n,).
        q_ref: Reference angles in [rad], shape (n, k).
        q: True joint angles in [rad], shape (n, k).
        command: Commands (duty fractions or volts), shape (n, k).
        joints: Joint names.
        method: ``"stepped"`` or ``"linear"``.
        wall_s: Wall-clock time of the run in [s].
    """

    t: Array
    q_ref: Array
    q: Array
    command: Array
    joints: tuple[str, ...]
    method: str
    wall_s: float

    @property
    def error(self) -> Array:
        """Tracking error r - q in [rad], shape (n, k)."""
        result: Array = self.q_ref - self.q
        return result

    @property
    def max_abs_error_rad(self) -> Array:
        """Largest |error| of each joint in [rad], shape (k,)."""
        result: Array = np.abs(self.error).max(axis=0)
        return result

    @property
    def real_time_factor(self) -> float:
        """Simulated time over wall-clock time."""
        span = float(self.t[-1] - self.t[0]) + float(self.t[1] - self.t[0])
        return span / self.wall_s if self.wall_s > 0 else float("inf")


def _check(plant: Plant, trajectory: JointTrajectory) -> None:
    if len(trajectory.joints) != len(plant.joints):
        raise ValidationError(
            "trajectory joints", trajectory.joints, f"{len(plant.joints)} joints {plant.joints}"
        )
    if trajectory.t.shape[0] < 2 or abs(trajectory.dt_s - plant.dt_s) > 1e-9 * plant.dt_s:
        raise ValidationError(
            "trajectory dt", trajectory.dt_s, f"the plant's control period {plant.dt_s} s"
        )


def simulate(
    plant: Plant, controller: JointController, trajectory: JointTrajectory
) -> TrackingResult:
    """Run a controller on a plant along a trajectory sampled at the control period.

    The plant starts at rest at the first reference sample; at sample k the controller sees
    the measurement taken at the end of period k-1 and commands period k.

    Args:
        plant: The plant.
        controller: The controller.
        trajectory: The reference, sampled at ``plant.dt_s``.

    Returns:
        The run, ``method = "stepped"``.
    """
    _check(plant, trajectory)
    start = time.perf_counter()
    n, k = trajectory.q.shape
    q = np.empty((n, k))
    commands = np.empty((n, k))
    controller.reset()
    measurement = plant.reset(trajectory.q[0])
    # The joint-level plant also reports the true angles; other plants their sensors.
    simulated = isinstance(plant, JointPlant)
    for i in range(n):
        q[i] = plant.state[:, 0] if simulated else measurement.q_rad  # type: ignore[attr-defined]
        command = controller.step(trajectory.q[i], trajectory.dq[i], measurement.q_rad)
        commands[i] = command
        measurement = plant.step(command)
    wall = time.perf_counter() - start
    return TrackingResult(
        trajectory.t, trajectory.q, q, commands, trajectory.joints, "stepped", wall
    )


def _closed_loop(design: LQServoDesign, plant: JointPlant) -> tuple[Array, Array, Array]:
    """(A_cl, B_cl, C_out) of plant (θ, ω, i) + controller [x̂, s]; outputs θ and V."""
    motor = plant.motors[0]
    a, b, _ = motor.state_space(float(plant.loads.inertia_kgm2[0]))
    phi, gamma = discretize(a, b[:, 0], plant.dt_s)
    c_p = np.array([1.0, 0.0, 0.0])
    a_c, b_r, b_y, c_c, d_r, d_y = design.state_space()
    n_c = a_c.shape[0]
    a_cl = np.zeros((3 + n_c, 3 + n_c))
    a_cl[:3, :3] = phi + float(d_y) * np.outer(gamma, c_p)
    a_cl[:3, 3:] = np.outer(gamma, c_c)
    a_cl[3:, :3] = np.outer(b_y, c_p)
    a_cl[3:, 3:] = a_c
    b_cl = np.concatenate((gamma * float(d_r), b_r))
    c_out = np.zeros((2, 3 + n_c))
    c_out[0, :3] = c_p
    c_out[1, :3] = float(d_y) * c_p
    c_out[1, 3:] = c_c
    return a_cl, b_cl, c_out


def simulate_lq_linear(
    design: LQServoDesign, plant: JointPlant, trajectory: JointTrajectory
) -> TrackingResult:
    """The LQ servo with observer on a linear plant, over the whole trajectory at once.

    Args:
        design: Servo and observer (every joint uses it).
        plant: A linear plant (:attr:`JointPlant.is_linear`) whose joints are identical.
        trajectory: The reference, sampled at ``plant.dt_s``.

    Returns:
        The run, ``method = "linear"``; the command column holds the voltages.

    Raises:
        ValidationError: The plant is not linear or its joints differ.
    """
    _check(plant, trajectory)
    if not plant.is_linear or plant.substeps != 1:
        raise ValidationError("plant", "nonlinear or sub-stepped", "a linear plant, one sub-step")
    first = (plant.motors[0], float(plant.loads.inertia_kgm2[0]))
    if any(
        (m, float(j)) != first for m, j in zip(plant.motors, plant.loads.inertia_kgm2, strict=True)
    ):
        raise ValidationError("plant", "joints differ", "identical joints for one design")
    start = time.perf_counter()
    a_cl, b_cl, c_out = _closed_loop(design, plant)
    ref = trajectory.q
    n, k = ref.shape
    # Initial state: plant and observer at rest at r(0), s(0) = -K1x x̂(0) (V(-1) = 0).
    x0 = np.zeros((a_cl.shape[0], k))
    x0[0] = ref[0]
    x0[3] = ref[0]
    x0[-1] = -design.k_x[0] * ref[0]
    states = lti_states(a_cl, b_cl[:, None], ref[:, :, None], x0.T)
    outputs = np.moveaxis(states.reshape(n * k, -1) @ c_out.T, 1, 0).reshape(2, n, k)
    outputs[1] += float(design.state_space()[4]) * ref  # D_r r(k): K1e r(k) of (5.12)
    wall = time.perf_counter() - start
    return TrackingResult(
        trajectory.t, ref, outputs[0], outputs[1], trajectory.joints, "linear", wall
    )
