"""The controller layers of the episode loop: a wrapper's fused path gives its plain numbers."""

from __future__ import annotations

import numpy as np

from biped.sim.episode_control import FeedForward, VoltageTracker
from biped.sim.mujoco_control import VoltagePID

N, K = 40, 3


class _Plain:
    """A tracker FeedForward cannot fuse with: the wrapper adds the feed-forward itself."""

    def __init__(self, tracker: VoltageTracker) -> None:
        self.tracker = tracker

    def reset(self) -> None:
        self.tracker.reset()

    def step(self, k: int, q: np.ndarray, bias: np.ndarray, out: np.ndarray) -> None:
        self.tracker.step(k, q, bias, out)


def _run(controller: FeedForward, q: np.ndarray) -> np.ndarray:
    controller.reset()
    out = np.zeros((N, K))
    bias = np.zeros(K)
    for k in range(N):
        controller.step(k, q[k], bias, out[k])
    return out


def test_feedforward_around_a_voltage_tracker_is_fused_and_exactly_the_plain_sum() -> None:
    rng = np.random.default_rng(7)
    q_ref, dq_ref = rng.normal(size=(N, K)), rng.normal(size=(N, K))
    q = q_ref + 0.05 * rng.normal(size=(N, K))
    v_ff = 3.0 * rng.normal(size=(N, K))

    def tracker() -> VoltageTracker:
        return VoltageTracker(VoltagePID(20.0, 0.5, 5.0, 1e-3, 12.0, K), q_ref, dq_ref)

    fused = FeedForward(tracker(), v_ff)
    plain = FeedForward(_Plain(tracker()), v_ff)  # type: ignore[arg-type]
    assert fused.step.__func__ is VoltageTracker.step  # type: ignore[attr-defined]
    assert plain.step.__func__ is FeedForward.step  # type: ignore[attr-defined]
    got, expected = _run(fused, q), _run(plain, q)
    np.testing.assert_array_equal(got, expected)  # bit for bit: the same sum, same order
    assert np.abs(got).max() == 12.0  # some commands reach the bound, so clipping is seen too
