"""Controllers of an episode (:mod:`biped.sim.episode`), built in layers.

A controller is stepped once per control period with the period's index k, the latest
measured joint angles and a *bias*: commands its outer layers add to its own before its
output bound (a feed-forward, later a balance stabilizer's correction). It writes its
commands into an array the episode owns, so that nothing is allocated per period, and keeps
its state in arrays (a batch of episodes can later be stepped together, one row each).

- :class:`VoltageTracker`: a voltage PID (:class:`biped.sim.mujoco_control.VoltagePID`)
  tracking a joint reference and adding its feed-forward; the bias enters before the bound
  and the anti-windup;
- :class:`DutyTracker`: planar6's duty-cycle PD/PID (:class:`biped.actuation.pid.DutyPID`)
  tracking a joint reference (it takes no bias);
- :class:`FeedForward`: wraps a controller and adds a precomputed feed-forward to its bias;
- :class:`InDuty`: wraps a voltage controller and turns its volts into an H-bridge's duty;
- :class:`Delayed`: wraps a controller and holds its commands for a number of periods (a
  serial link's delay).
"""

from __future__ import annotations

from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from biped.actuation.drive import HBridge
from biped.actuation.pid import DutyPID
from biped.sim.mujoco_control import VoltagePID

__all__ = [
    "Controller",
    "Delayed",
    "DutyTracker",
    "FeedForward",
    "InDuty",
    "VoltageTracker",
]

Array = NDArray[np.float64]


class Controller(Protocol):
    """Commands of k joints, stepped once per control period."""

    def reset(self) -> None:
        """Forget the past."""
        ...

    def step(self, k: int, q: Array, bias: Array, out: Array) -> None:
        """Write the commands of period ``k`` into ``out``.

        Args:
            k: Period index.
            q: Measured joint angles in [rad], shape (k,).
            bias: Commands to add before the output bound, shape (k,).
            out: The commands (duties or volts), shape (k,); written.
        """
        ...


class VoltageTracker:
    """A voltage PID tracking a joint reference.

    Wrapped in :class:`FeedForward`, it adds the feed-forward inside its compiled PID call
    (:meth:`with_feedforward`), the same sum in the same order as the wrapper's own.

    Args:
        pid: The PID (gains, period, bound).
        q_ref: Reference angles in [rad], shape (n, k).
        dq_ref: Reference speeds in [rad/s], shape (n, k).
    """

    def __init__(self, pid: VoltagePID, q_ref: Array, dq_ref: Array) -> None:
        self.pid = pid
        self.q_ref = np.ascontiguousarray(q_ref, dtype=float)
        self.dq_ref = np.ascontiguousarray(dq_ref, dtype=float)
        self.feedforward: Array | None = None

    def with_feedforward(self, feedforward: Array) -> VoltageTracker:
        """This tracker with voltages added to its bias per period, in one compiled call.

        Args:
            feedforward: Voltages in [V], shape (n, k).
        """
        fused = VoltageTracker(self.pid, self.q_ref, self.dq_ref)
        fused.feedforward = np.ascontiguousarray(feedforward, dtype=float)
        return fused

    def reset(self) -> None:
        """Forget the integral and the previous measurement."""
        self.pid.reset()

    def step(self, k: int, q: Array, bias: Array, out: Array) -> None:
        """Bounded volts of period ``k`` (see :class:`Controller`).

        Args:
            k: Period index.
            q: Measured joint angles in [rad], shape (k,).
            bias: Commands to add before the output bound, shape (k,).
            out: The commands, shape (k,); written.
        """
        if self.feedforward is None:
            self.pid.step_into(self.q_ref[k], self.dq_ref[k], q, bias, out)
        else:
            self.pid.step_into(self.q_ref[k], self.dq_ref[k], q, self.feedforward[k], out, bias)


class DutyTracker:
    """planar6's duty PD/PID tracking a joint reference (the bias is not used).

    Args:
        pid: The duty PID.
        q_ref: Reference angles in [rad], shape (n, k).
        dq_ref: Reference speeds in [rad/s], shape (n, k).
    """

    def __init__(self, pid: DutyPID, q_ref: Array, dq_ref: Array) -> None:
        self.pid = pid
        self.q_ref = q_ref
        self.dq_ref = dq_ref

    def reset(self) -> None:
        """Forget the integral and the previous measurement."""
        self.pid.reset()

    def step(self, k: int, q: Array, bias: Array, out: Array) -> None:
        """Duties of period ``k`` in [0, 1] (see :class:`Controller`).

        Args:
            k: Period index.
            q: Measured joint angles in [rad], shape (k,).
            bias: Commands to add before the output bound, shape (k,).
            out: The commands, shape (k,); written.
        """
        out[:] = self.pid.step(self.q_ref[k], self.dq_ref[k], q)


class FeedForward:
    """A controller with a precomputed feed-forward added to its bias.

    Args:
        inner: The wrapped controller.
        feedforward: The commands to add, per period, shape (n, k).
    """

    def __init__(self, inner: Controller, feedforward: Array) -> None:
        self.inner = inner
        self.feedforward = np.ascontiguousarray(feedforward, dtype=float)
        self._bias = np.zeros(self.feedforward.shape[1])
        # A controller that can add it in its own compiled call does (same sum, same order):
        # one Python call per period fewer, on the loop's hottest path.
        fuse = getattr(inner, "with_feedforward", None)
        if fuse is not None:
            self.step = fuse(self.feedforward).step  # type: ignore[method-assign]

    def reset(self) -> None:
        """Reset the wrapped controller."""
        self.inner.reset()

    def step(self, k: int, q: Array, bias: Array, out: Array) -> None:
        """The wrapped controller's commands with the feed-forward in its bias.

        Args:
            k: Period index.
            q: Measured joint angles in [rad], shape (k,).
            bias: Commands to add before the output bound, shape (k,).
            out: The commands, shape (k,); written.
        """
        np.add(bias, self.feedforward[k], out=self._bias)
        self.inner.step(k, q, self._bias, out)


class InDuty:
    """A voltage controller behind an H-bridge: its volts as duties.

    Args:
        inner: The wrapped controller (volts).
        bridge: The H-bridge.
    """

    def __init__(self, inner: Controller, bridge: HBridge) -> None:
        self.inner = inner
        self.bridge = bridge

    def reset(self) -> None:
        """Reset the wrapped controller."""
        self.inner.reset()

    def step(self, k: int, q: Array, bias: Array, out: Array) -> None:
        """Duties in [0, 1] of the wrapped controller's volts.

        Args:
            k: Period index.
            q: Measured joint angles in [rad], shape (k,).
            bias: Commands to add before the output bound, shape (k,).
            out: The commands, shape (k,); written.
        """
        self.inner.step(k, q, bias, out)
        out[:] = self.bridge.duty(out)


class Delayed:
    """A controller whose commands act ``delay`` periods after they are computed.

    Args:
        inner: The wrapped controller.
        delay: Periods of delay, >= 0.
        initial: Commands held before the first computed one arrives, shape (k,).
    """

    def __init__(self, inner: Controller, delay: int, initial: Array) -> None:
        self.inner = inner
        self.delay = int(delay)
        self.initial = np.asarray(initial, dtype=float)
        self._pending = np.zeros((self.delay + 1, self.initial.shape[0]))
        self._next = 0

    def reset(self) -> None:
        """Reset the wrapped controller; the link holds ``initial``."""
        self.inner.reset()
        self._pending[:] = self.initial
        self._next = 0

    def step(self, k: int, q: Array, bias: Array, out: Array) -> None:
        """The commands computed ``delay`` periods ago (``initial`` before).

        Args:
            k: Period index.
            q: Measured joint angles in [rad], shape (k,).
            bias: Commands to add before the output bound, shape (k,).
            out: The commands, shape (k,); written.
        """
        slot = self._next
        self.inner.step(k, q, bias, self._pending[slot])
        oldest = (slot + 1) % (self.delay + 1)
        out[:] = self._pending[oldest]
        self._next = oldest
