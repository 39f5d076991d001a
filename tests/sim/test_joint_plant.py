"""The joint-level plant: gravity, integration, and closed-loop tracking of planar6."""

from __future__ import annotations

import math

import numpy as np
import pytest

from biped.errors import ValidationError
from biped.gait.trajectory import JointTrajectory
from biped.robots.planar6 import Planar6Params
from biped.robots.planar6.gait import plan_walk
from biped.robots.planar6.joint_model import planar6_loads, planar6_plant, track_planar6
from biped.robots.planar6.pattern import Planar6GaitParams
from biped.robots.spatial10.joint_model import spatial10_plant, track_spatial10
from biped.sim.joint_loads import JointLoads
from biped.sim.plant import Plant


def _potential(loads: JointLoads, q: np.ndarray) -> float:
    """Σ m g z of every link COM, walking each chain from the pelvis (z up)."""
    total = 0.0
    for chain in loads.chains:
        angle, joint_z = 0.0, 0.0
        for link in chain:
            angle += link.sign * q[link.joint] + link.offset_rad
            com_z = joint_z + link.com_h_m * math.sin(angle) + link.com_z_m * math.cos(angle)
            total += link.mass_kg * loads.gravity_m_s2 * com_z
            joint_z += link.next_h_m * math.sin(angle) + link.next_z_m * math.cos(angle)
    return total


def test_gravity_is_minus_the_gradient_of_the_potential() -> None:
    loads = planar6_loads()
    rng = np.random.default_rng(0)
    for q in rng.uniform(-0.8, 0.8, size=(5, 6)):
        h = 1e-6
        gradient = np.array(
            [
                (_potential(loads, q + h * e) - _potential(loads, q - h * e)) / (2 * h)
                for e in np.eye(6)
            ]
        )
        np.testing.assert_allclose(loads.gravity_torque(q), -gradient, rtol=1e-6, atol=1e-8)


def test_hanging_straight_leg_feels_no_gravity_torque_but_the_foot_offset() -> None:
    torque = planar6_loads().gravity_torque(np.zeros(6))
    foot = 0.12 * 9.81 * 0.015  # the foot COM sits 15 mm ahead of the ankle
    # A COM ahead (+x) of a joint falls under a positive pitch (which turns it down).
    np.testing.assert_allclose(torque, foot, rtol=1e-12)


def test_plant_implements_the_interface() -> None:
    assert isinstance(planar6_plant(), Plant)
    assert planar6_plant().substeps == 10  # 100 Hz control, 1 kHz integration


def test_sweeps_equal_to_substeps_is_sequential_substepping() -> None:
    plant = planar6_plant(sweeps=10)
    ref = planar6_plant(sweeps=10)
    q0 = np.array([0.1, 0.4, -0.3, 0.2, 0.5, -0.1])
    plant.reset(q0)
    x = ref.reset(q0) and ref.state
    duty = np.array([0.7, 0.3, 0.55, 0.45, 0.62, 0.5])
    for _ in range(5):
        plant.step(duty)
        volts = ref._voltage(duty)
        for _ in range(ref.substeps):
            u = ref._inputs(volts, x)
            x = np.einsum("kab,kb->ka", ref.phi, x) + np.einsum("kab,kb->ka", ref.gamma, u)
    np.testing.assert_allclose(plant.state, x, rtol=1e-9, atol=1e-12)


def test_default_sweeps_stay_close_to_sequential_substepping_on_a_walk() -> None:
    joints = plan_walk(Planar6Params.load(), Planar6GaitParams.load(steps=4, rate_hz=100.0)).joints
    exact = track_planar6(joints, "pid_II", plant=planar6_plant(sweeps=10))
    fast = track_planar6(joints, "pid_II")
    difference_deg = np.degrees(np.abs(fast.q - exact.q).max(axis=0))
    # Ankles (light loads, stick-slip in the Coulomb friction) differ most.
    assert difference_deg.max() < 1.0
    assert difference_deg[1:5].max() < 0.1


def test_planar6_walk_is_tracked_on_the_joint_level_plant() -> None:
    walk = plan_walk(Planar6Params.load(), Planar6GaitParams.load(steps=4, rate_hz=100.0))
    result = track_planar6(walk.joints, "pid_II")
    error_deg = np.degrees(result.max_abs_error_rad)
    # Errors of the order of seed 000's Table 6.2 (5-18 deg with parameters II), bounded
    # and far from a runaway; the knees carry the most.
    assert np.all(error_deg < 25.0)
    assert error_deg.max() > 2.0
    assert np.all((result.command >= 0.0) & (result.command <= 1.0))


def _synthetic(n: int, dt: float, k: int = 10) -> JointTrajectory:
    t = np.arange(n) * dt
    phase = np.arange(k)
    q = 0.3 * np.sin(2 * np.pi * t[:, None] + phase) * np.minimum(1.0, t[:, None])
    dq = np.gradient(q, dt, axis=0)
    return JointTrajectory(t, q, dq, np.gradient(dq, dt, axis=0), tuple(f"j{i}" for i in phase))


def test_spatial10_linear_loop_equals_the_stepped_loop() -> None:
    trajectory = _synthetic(1500, 1e-3)
    linear = track_spatial10(trajectory, method="linear")
    stepped = track_spatial10(trajectory, method="stepped")
    assert linear.method == "linear" and stepped.method == "stepped"
    np.testing.assert_allclose(linear.q, stepped.q, rtol=0, atol=1e-12)
    np.testing.assert_allclose(linear.command, stepped.command, rtol=0, atol=1e-9)
    assert np.abs(linear.error).max() < 0.02


def test_spatial10_plant_is_linear_with_the_thesis_massless_legs() -> None:
    plant = spatial10_plant()
    assert plant.is_linear
    assert not spatial10_plant(voltage_bound_v=24.0).is_linear


def test_wrong_trajectory_rate_is_rejected() -> None:
    plant = spatial10_plant(dt_s=1e-3)
    with pytest.raises(ValidationError, match="control period"):
        track_spatial10(_synthetic(100, 2e-3), plant=plant)
