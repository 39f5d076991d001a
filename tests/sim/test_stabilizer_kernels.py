"""The stabilizer's compiled period against its laws in numpy (biped.control.stabilizer)."""

from __future__ import annotations

import math

import numpy as np

from biped.control.stabilizer import StabilizerGains, com_shift, dcm_zmp_shift, load_length_rate
from biped.sim.stabilizer_kernels import (
    GAIN_ROWS,
    leg_sensitivity,
    sole_normal_loads,
    stabilizer_step,
)

GAINS = StabilizerGains(enabled=True)
OMEGA = math.sqrt(9.81 / 0.8)
DT = 1e-3
WEIGHT = 535.0


def _packed() -> np.ndarray:
    values = {
        "dcm_rate_1_s": GAINS.dcm_rate_1_s,
        "omega_1_s": OMEGA,
        "zmp_shift_limit_m": GAINS.zmp_shift_limit_m,
        "com_gain": GAINS.com_gain,
        "com_integral_time_s": GAINS.com_integral_time_s,
        "com_shift_limit_m": GAINS.com_shift_limit_m,
        "load_rate_m_s": GAINS.load_length_m / GAINS.load_time_s,
        "load_decay_s": GAINS.load_decay_s,
        "filter_share": DT / (GAINS.velocity_filter_s + DT),
        "dt_s": DT,
        "weight_n": WEIGHT,
    }
    return np.array([values[row] for row in GAIN_ROWS])


def test_the_compiled_period_is_the_laws_in_numpy() -> None:
    rng = np.random.default_rng(11)
    k = 12
    xaxis = rng.normal(size=(13, 3))
    ankle_joints = np.array([[5, 6], [11, 12]], dtype=np.intp)
    ankle_columns = np.array([[4, 5], [10, 11]], dtype=np.intp)
    sensitivity = rng.normal(size=(k, 3))
    kp = rng.uniform(500.0, 1500.0, size=k)
    gains = _packed()
    state = np.zeros(8)
    command = np.zeros(5)
    out = np.zeros(k)
    # The numpy side's own state.
    previous = None
    rate = np.zeros(2)
    integral = np.zeros(2)
    length = 0.0
    alpha = DT / (GAINS.velocity_filter_s + DT)
    for period in range(40):
        com = rng.normal(scale=0.03, size=3)
        com_ref = rng.normal(scale=0.03, size=2)
        share = rng.uniform(0.0, 1.0, size=2) if period % 3 else np.array([1.0, 0.0])
        load = rng.uniform(0.0, 400.0, size=2)
        bias = rng.normal(size=k)
        stabilizer_step(
            com, com_ref, share, load, xaxis, ankle_joints, ankle_columns, sensitivity, kp,
            gains, state, bias, out, command,
        )  # fmt: skip
        error = com[:2] - com_ref
        if previous is not None:
            rate += alpha * ((error - previous) / DT - rate)
        previous = error
        bound = GAINS.com_shift_limit_m * GAINS.com_integral_time_s
        integral = np.clip(integral + DT * error, -bound, bound)
        zmp = np.clip(dcm_zmp_shift(error, rate, OMEGA, GAINS.dcm_rate_1_s), -0.05, 0.05)
        pelvis = com_shift(error, integral, GAINS)
        share_error = 0.0
        if share.min() > 0.0:
            measured = load / load.sum()
            share_error = (share[0] - measured[0]) - (share[1] - measured[1])
        length += DT * load_length_rate(share_error, length, GAINS)
        np.testing.assert_allclose(command, [*zmp, *pelvis, length], rtol=1e-12, atol=1e-15)
        expected = kp * (sensitivity @ command[2:])
        moment = np.array([zmp[1], -zmp[0]])
        for side in range(2):
            force = share[side] * WEIGHT
            if force > 0.0:
                for joint, column in zip(ankle_joints[side], ankle_columns[side], strict=True):
                    expected[column] -= xaxis[joint, :2] @ (moment * force)
        np.testing.assert_allclose(out, expected + bias, rtol=1e-12, atol=1e-9)


def test_the_loads_sum_each_contacts_pyramid_or_its_normal_row() -> None:
    geom = np.array([[0, 3], [0, 4], [5, 0], [0, 9]], dtype=np.int32)
    dim = np.array([3, 3, 1, 3], dtype=np.int32)
    address = np.array([0, 4, 8, -1], dtype=np.int32)
    force = np.arange(1.0, 10.0)  # rows 0-3: contact 0, 4-7: contact 1, 8: contact 2
    load = np.full(2, np.nan)
    sole_normal_loads(geom, dim, address, force, False, np.array([3, 5]), load)
    # Sole 3: the 4 pyramid edges of contact 0 (1+2+3+4); sole 5: contact 2's one row (9).
    assert load.tolist() == [10.0, 9.0]
    sole_normal_loads(geom, dim, address, force, True, np.array([3, 4]), load)
    assert load.tolist() == [1.0, 5.0]  # elliptic: each contact's first row


def test_the_leg_sensitivity_is_the_jacobians_solve() -> None:
    rng = np.random.default_rng(5)
    nv = 18
    for trial in range(20):
        jacp, jacr = rng.normal(size=(3, nv)), rng.normal(size=(3, nv))
        dofs = rng.permutation(np.arange(6, nv))[:6].astype(np.intp)
        columns = rng.permutation(12)[:6].astype(np.intp)
        share = -0.5 if trial % 2 else 0.5
        out = np.full((12, 3), 7.0)
        leg_sensitivity(jacp, jacr, dofs, columns, share, np.zeros((6, 9)), out)
        move = np.zeros((6, 3))
        move[0, 0] = move[1, 1] = -1.0
        move[2, 2] = share
        jac = np.vstack([jacp[:, dofs], jacr[:, dofs]])
        expected = np.linalg.solve(jac, move)
        scale = np.abs(expected).max()
        np.testing.assert_allclose(out[columns], expected, rtol=0, atol=1e-10 * scale)
        others = np.setdiff1d(np.arange(12), columns)
        assert (out[others] == 7.0).all()  # the other leg's rows untouched
