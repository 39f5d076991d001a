"""The compiled per-sample kernels against plain numpy references on random inputs.

The kernels replace numpy expressions operation for operation (no fast-math), so the
elementwise ones must agree bit for bit (a tolerance of zero); the ones that sum over
contacts or measure a hull agree to 1e-12 relative against references that sum or measure
in another order.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from biped.actuation.drive import HBridge
from biped.actuation.sensors import count_pulses
from biped.gait.footsteps import signed_distance_to_polygon
from biped.sim.loop_kernels import (
    CONDUCTANCE,
    DECAY,
    EMF,
    MEAN,
    SPAN,
    TORQUE_PER_AMP,
    armature_substep,
    bounded_voltage,
    duty_voltage,
    period_end,
    voltage_pid,
)
from biped.sim.monitor_kernels import body_sample, sole_contact_sample, sole_loads

EXACT = {"rtol": 0.0, "atol": 0.0}
SUMMED = {"rtol": 1e-12, "atol": 1e-15}
K = 6


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20260115)


@pytest.mark.parametrize("limited", [False, True])
def test_armature_substep_is_the_numpy_current_update(
    rng: np.random.Generator, limited: bool
) -> None:
    nv, nu = 12, 9
    motor = rng.uniform(0.1, 2.0, (6, K))
    motor[DECAY] = rng.uniform(0.0, 1.0, K)
    address = np.array([rng.permutation(nv)[:K], rng.permutation(nu)[:K]], dtype=np.intp)
    qvel = rng.normal(0.0, 5.0, nv)
    volts = rng.normal(0.0, 8.0, K)
    state = rng.normal(0.0, 2.0, (2, K))
    ctrl = rng.normal(size=nu)
    current = state[0].copy()
    expected_ctrl = ctrl.copy()
    armature_substep(volts, qvel, ctrl, address, motor, limited, state)
    back = motor[EMF] * qvel[address[0]]
    v = np.clip(volts, back - motor[SPAN], back + motor[SPAN]) if limited else volts
    steady = (v - back) * motor[CONDUCTANCE]
    change = current - steady
    expected_ctrl[address[1]] = (steady + change * motor[MEAN]) * motor[TORQUE_PER_AMP]
    np.testing.assert_allclose(ctrl, expected_ctrl, **EXACT)
    np.testing.assert_allclose(state[0], steady + change * motor[DECAY], **EXACT)
    np.testing.assert_allclose(state[1], v, **EXACT)


def test_bounded_voltage_is_np_clip(rng: np.random.Generator) -> None:
    commands = rng.normal(0.0, 10.0, K)
    volts = np.zeros(K)
    bounded_voltage(commands, 6.0, volts)
    np.testing.assert_allclose(volts, np.clip(commands, -6.0, 6.0), **EXACT)


@pytest.mark.parametrize("quantize", [False, True])
def test_duty_voltage_is_the_bridge_s_quantize_then_voltage(
    rng: np.random.Generator, quantize: bool
) -> None:
    bridge = HBridge(supply_voltage_v=12.0, current_limit_a=3.0, pwm_bits=8)
    duty = np.concatenate([[0.0, 1.0, 0.5], rng.uniform(0.0, 1.0, 97)])
    volts = np.zeros(duty.shape)
    assert duty_voltage(duty, 12.0, float(bridge.pwm_levels), quantize, volts)
    expected = bridge.voltage(bridge.quantize(duty) if quantize else duty)
    np.testing.assert_allclose(volts, expected, **EXACT)


@pytest.mark.parametrize("bad", [-1e-9, 1.0 + 1e-9, np.nan])
def test_duty_voltage_refuses_a_duty_outside_0_1_and_writes_nothing(bad: float) -> None:
    volts = np.full(3, 7.0)
    assert not duty_voltage(np.array([0.5, bad, 0.5]), 12.0, 255.0, True, volts)
    np.testing.assert_array_equal(volts, 7.0)


def test_period_end_reads_true_angles_and_copies_the_armature_state(
    rng: np.random.Generator,
) -> None:
    qpos = rng.normal(size=15)
    index = rng.permutation(15)[:K].astype(np.intp)
    state = rng.normal(size=(2, K))
    q, electric = np.zeros(K), np.zeros((2, K))
    period_end(qpos, index, np.zeros(0), np.zeros(K, np.int64), True, state, q, electric)
    np.testing.assert_allclose(q, qpos[index], **EXACT)
    np.testing.assert_allclose(electric, state, **EXACT)


def test_period_end_counts_like_the_encoder_rule_over_a_random_walk(
    rng: np.random.Generator,
) -> None:
    count_rad = 2.0 * np.pi / (500.0 * rng.uniform(20.0, 200.0, K))
    index = np.arange(K, dtype=np.intp)
    counts = np.zeros(K, dtype=np.int64)
    state = np.zeros((2, K))
    q, electric = np.zeros(K), np.zeros((2, K))
    angles = np.cumsum(rng.normal(0.0, 3e-3, (400, K)), axis=0)
    expected = None
    for step, qpos in enumerate(angles):
        period_end(qpos, index, count_rad, counts, step == 0, state, q, electric)
        expected = count_pulses(expected, qpos / count_rad)
        np.testing.assert_array_equal(counts, expected)
        np.testing.assert_allclose(q, expected * count_rad, **EXACT)


def _pid_reference(
    q_ref: np.ndarray,
    dq_ref: np.ndarray,
    q: np.ndarray,
    v_ff: np.ndarray,
    gains: np.ndarray,
    dt_s: float,
    bound_v: float,
    state: np.ndarray,
    started: bool,
) -> np.ndarray:
    """The PID in numpy; ``state`` is updated."""
    speed = (q - state[1]) / dt_s if started else dq_ref
    state[1] = q
    error = q_ref - q
    candidate = state[0] + error * dt_s
    raw = v_ff + gains[0] * error + gains[1] * (dq_ref - speed) + gains[2] * candidate
    pushing_out = ((raw > bound_v) & (error > 0.0)) | ((raw < -bound_v) & (error < 0.0))
    state[0] = np.where(pushing_out, state[0], candidate)
    out: np.ndarray = np.clip(raw, -bound_v, bound_v)
    return out


@pytest.mark.parametrize("biased", [False, True])
def test_voltage_pid_is_the_numpy_pid_over_many_periods(
    rng: np.random.Generator, biased: bool
) -> None:
    gains = rng.uniform(0.0, 60.0, (3, K))
    state, expected_state = np.zeros((2, K)), np.zeros((2, K))
    out = np.zeros(K)
    for period in range(200):
        q_ref, dq_ref, q = rng.normal(0.0, 0.3, (3, K))
        v_ff, bias = rng.normal(0.0, 3.0, (2, K))
        started = period > 0
        assert voltage_pid(
            q_ref,
            dq_ref,
            q,
            bias if biased else np.zeros(0),
            v_ff,
            gains,
            0.001,
            6.0,
            state,
            started,
            out,
        )
        feedforward = bias + v_ff if biased else v_ff
        expected = _pid_reference(
            q_ref, dq_ref, q, feedforward, gains, 0.001, 6.0, expected_state, started
        )
        np.testing.assert_allclose(out, expected, **EXACT)
        np.testing.assert_allclose(state, expected_state, **EXACT)


FLOOR, LEFT, RIGHT, SHIN = 0, 3, 5, 7
SOLES = np.array([LEFT, RIGHT], dtype=np.intp)


def _contacts(rng: np.random.Generator, c: int) -> dict[str, np.ndarray]:
    """Random contacts: the floor with a sole or a shin, and a sole with a shin."""
    pairs = np.array([[FLOOR, LEFT], [RIGHT, FLOOR], [FLOOR, SHIN], [LEFT, SHIN]])
    geom = pairs[rng.choice(4, c, p=[0.45, 0.45, 0.05, 0.05])].astype(np.int32)
    address = np.where(rng.uniform(size=c) < 0.1, -1, 3 * np.arange(c)).astype(np.int32)
    return {
        "geom": geom,
        "pos": np.column_stack([rng.uniform(-0.2, 0.2, (c, 2)), np.zeros(c)]),
        "dist": rng.uniform(-2e-3, 1e-3, c),
        "efc_address": address,
        "efc_force": rng.uniform(-1.0, 30.0, 3 * c),
    }


def _sample(
    contacts: dict[str, np.ndarray], along_x: bool
) -> tuple[int, np.ndarray, np.ndarray, np.ndarray]:
    c = contacts["geom"].shape[0]
    cop, result, points = np.zeros(2), np.zeros(6), np.zeros((c, 2))
    segment = sole_contact_sample(
        contacts["geom"],
        contacts["pos"],
        contacts["dist"],
        contacts["efc_address"],
        contacts["efc_force"],
        True,
        np.zeros(c),
        SOLES,
        FLOOR,
        along_x,
        points,
        np.zeros((2 * c + 1, 2)),
        cop,
        result,
    )
    return segment, cop, result, points


def _normal(contacts: dict[str, np.ndarray]) -> np.ndarray:
    address = contacts["efc_address"]
    return np.where(address >= 0, contacts["efc_force"][np.maximum(address, 0)], 0.0)


@pytest.mark.parametrize("along_x", [False, True])
def test_sole_contact_sample_is_the_centre_of_pressure_and_its_margin(
    rng: np.random.Generator, along_x: bool
) -> None:
    checked = 0
    for _ in range(50):
        contacts = _contacts(rng, int(rng.integers(4, 24)))
        segment, cop, result, _ = _sample(contacts, along_x)
        geom, normal = contacts["geom"], _normal(contacts)
        on_floor = (geom == FLOOR).any(axis=1)
        sole = on_floor & np.isin(geom, SOLES).any(axis=1)
        assert result[4] == float((on_floor & ~sole).any())
        xy = contacts["pos"][sole, :2]
        total = normal[sole].sum()
        loaded = xy[normal[sole] > 0.0]
        if total <= 1e-6 or loaded.shape[0] < 3:
            continue  # rare with these odds; the cases below cover the air and a segment
        np.testing.assert_allclose(result[0], total, **SUMMED)
        expected_cop = (normal[sole, None] * xy).sum(axis=0) / total
        np.testing.assert_allclose(cop, expected_cop, **SUMMED)
        np.testing.assert_allclose(result[3], max(0.0, -contacts["dist"][sole].min()), **EXACT)
        if along_x:
            x = loaded[:, 0]
            expected = min(cop[0] - x.min(), x.max() - cop[0])
        else:
            assert segment == 0  # random points are never all on a line
            hull = loaded[ConvexHull(loaded).vertices]  # counter-clockwise
            expected = float(signed_distance_to_polygon(cop, hull))
        np.testing.assert_allclose(result[5], expected, **SUMMED)
        checked += 1
    assert checked >= 40


def test_sole_contact_sample_leaves_a_segment_to_the_caller() -> None:
    contacts = {
        "geom": np.array([[FLOOR, LEFT], [FLOOR, LEFT], [FLOOR, LEFT]], dtype=np.int32),
        "pos": np.array([[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.05, 0.0, 0.0]]),
        "dist": np.zeros(3),
        "efc_address": np.array([0, 1, 2], dtype=np.int32),
        "efc_force": np.array([1.0, 1.0, 2.0]),
    }
    segment, cop, result, points = _sample(contacts, along_x=False)
    assert segment == 3  # three collinear points: a hull of two vertices
    np.testing.assert_allclose(cop, [0.05, 0.0], **EXACT)
    np.testing.assert_allclose(points[:3], contacts["pos"][:, :2], **EXACT)
    assert np.isnan(result[5])


def test_sole_contact_sample_in_the_air_gives_nan() -> None:
    contacts = {
        "geom": np.array([[FLOOR, SHIN]], dtype=np.int32),
        "pos": np.zeros((1, 3)),
        "dist": np.zeros(1),
        "efc_address": np.array([0], dtype=np.int32),
        "efc_force": np.array([5.0]),
    }
    segment, cop, result, _ = _sample(contacts, along_x=False)
    assert segment == 0 and np.isnan(cop).all() and np.isnan(result[5]) and result[4] == 1.0


def test_sole_loads_add_each_contact_to_the_soles_it_touches(
    rng: np.random.Generator,
) -> None:
    for _ in range(20):
        contacts = _contacts(rng, int(rng.integers(1, 24)))
        load = rng.uniform(size=2)
        expected = load.copy()
        c = contacts["geom"].shape[0]
        sole_loads(
            contacts["geom"],
            contacts["efc_address"],
            contacts["efc_force"],
            True,
            np.zeros(c),
            SOLES,
            load,
        )
        normal = _normal(contacts)
        for j, sole in enumerate(SOLES):
            expected[j] += normal[(contacts["geom"] == sole).any(axis=1)].sum()
        np.testing.assert_allclose(load, expected, **SUMMED)


@pytest.mark.parametrize("com_body", [-1, 2])
def test_body_sample_copies_the_chosen_rows(rng: np.random.Generator, com_body: int) -> None:
    xpos, subtree_com = rng.normal(size=(2, 9, 3))
    qpos = rng.normal(size=14)
    bodies = np.array([4, 1, 7], dtype=np.intp)
    index = np.array([0, 13, 2], dtype=np.intp)
    all_m, chosen_m = np.zeros((9, 3)), np.zeros((3, 3))
    chosen_qpos, com_m = np.zeros(3), np.full(3, np.nan)
    body_sample(
        xpos, qpos, subtree_com, bodies, index, com_body, all_m, chosen_m, chosen_qpos, com_m
    )
    np.testing.assert_array_equal(all_m, xpos)
    np.testing.assert_array_equal(chosen_m, xpos[bodies])
    np.testing.assert_array_equal(chosen_qpos, qpos[index])
    if com_body >= 0:
        np.testing.assert_array_equal(com_m, subtree_com[com_body])
    else:
        assert np.isnan(com_m).all()


@pytest.mark.parametrize("short", ["q_ref", "dq_ref", "q", "bias_v", "v_ff", "gains", "state"])
def test_voltage_pid_refuses_arrays_of_other_sizes_and_writes_nothing(short: str) -> None:
    arrays = {
        "q_ref": np.zeros(K),
        "dq_ref": np.zeros(K),
        "q": np.zeros(K),
        "bias_v": np.zeros(K),
        "v_ff": np.ones(K),
        "gains": np.ones((3, K)),
        "state": np.zeros((2, K)),
    }
    arrays[short] = arrays[short][..., :-1]
    out = np.full(K, 9.0)
    a = arrays
    ok = voltage_pid(
        a["q_ref"],
        a["dq_ref"],
        a["q"],
        a["bias_v"],
        a["v_ff"],
        a["gains"],
        0.001,
        6.0,
        a["state"],
        True,
        out,
    )
    assert not ok
    np.testing.assert_array_equal(out, 9.0)
    np.testing.assert_array_equal(a["state"], 0.0)
