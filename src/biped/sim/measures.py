"""What is measured from a whole episode afterwards, one rule each, for every experiment.

- :class:`SaturationRule`: when a joint counts as saturated (below);
- :func:`tracking_error_deg`: joint tracking error;
- :func:`foot_slip_m`: how far a foot drifts while the plan has it down;
- :func:`margin_in_planned_polygons`, :func:`margin_in_planned_interval`: the measured
  centre of pressure against the support the plan gave it.

Saturation rule
---------------
A joint is saturated in a control period when its drive is at a bound, to within
:data:`SATURATION_TOLERANCE` of it: for a motor drive, the armature voltage its command asks
for (before the bridge's current limit) at the drive's voltage bound, or its armature current
at the end of the period at the bridge's current limit; for a torque drive (a model file's
joint motors), the torque commanded at the joint's torque limit. Its share is counted over
the periods the plant applied: all of them, or those before a monitor stopped the episode (a
fall). Every walk counts it by this one rule (:class:`SaturationRule`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from biped.errors import ValidationError
from biped.gait.footsteps import signed_distance_to_polygon
from biped.sim.episode import EpisodeLog
from biped.sim.free_support import foot_slip_m
from biped.sim.mujoco_plant import MujocoPlant
from biped.sim.torque_plant import TorquePlant

__all__ = [
    "SATURATION_TOLERANCE",
    "SaturationRule",
    "foot_slip_m",
    "margin_in_planned_interval",
    "margin_in_planned_polygons",
    "tracking_error_deg",
]

Array = NDArray[np.float64]

SATURATION_TOLERANCE = 1e-3
"""A voltage or current within this share of its bound counts as at the bound."""


@dataclass(frozen=True)
class SaturationRule:
    """The saturation rule (module notes) for one drive.

    Attributes:
        bound_v: A motor drive's voltage bound ± in [V] (the controller's output bound or
            the bridge's supply); None for a torque drive.
        current_limit_a: The bridge's current limit in [A]; None where nothing limits it.
        torque_limit_nm: A torque drive's limit per joint in [N·m]; None for a motor drive.
    """

    bound_v: float | None = None
    current_limit_a: float | None = None
    torque_limit_nm: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        if (self.bound_v is None) == (self.torque_limit_nm is None):
            raise ValidationError(
                "bound_v", self.bound_v, "a voltage bound or torque limits (one of the two)"
            )

    @classmethod
    def of_torque_plant(cls, plant: TorquePlant) -> SaturationRule:
        """The rule for a plant of torque motors: each joint's torque limit in force.

        Args:
            plant: The plant.
        """
        return cls(torque_limit_nm=tuple(float(x) for x in plant.torque_limit_nm))

    @classmethod
    def of_plant(cls, plant: MujocoPlant, bound_v: float | None = None) -> SaturationRule:
        """The rule for a plant's drive.

        Args:
            plant: The plant (its bridge gives the supply and the current limit).
            bound_v: The voltage bound in [V]; the plant's voltage bound, else its bridge's
                supply, when None.

        Raises:
            ValidationError: No bound given and the plant has none.
        """
        bridge = plant.bridge
        if bound_v is None:
            bound_v = plant.voltage_bound_v
        if bound_v is None and bridge is not None:
            bound_v = bridge.supply_voltage_v
        if bound_v is None:
            raise ValidationError("bound_v", None, "a voltage bound (the plant has none)")
        limit = None if bridge is None or bridge.current_limit_a <= 0.0 else bridge.current_limit_a
        return cls(float(bound_v), limit)

    def saturated(self, asked_v: Array, current_a: Array) -> NDArray[np.bool_]:
        """Whether each joint is saturated in each period, shape (n, k).

        Args:
            asked_v: Armature voltage the commands ask for in [V], shape (n, k); for a
                torque drive, the torques commanded in [N·m].
            current_a: Armature current at the end of each period in [A], shape (n, k)
                (not read for a torque drive).
        """
        keep = 1.0 - SATURATION_TOLERANCE
        if self.torque_limit_nm is not None:  # a torque drive: the commands are torques
            at_limit: NDArray[np.bool_] = np.abs(asked_v) >= keep * np.array(self.torque_limit_nm)
            return at_limit
        out: NDArray[np.bool_] = np.abs(asked_v) >= keep * float(self.bound_v or 0.0)
        if self.current_limit_a is not None:
            out |= np.abs(current_a) >= keep * self.current_limit_a
        return out

    def percent(self, plant: MujocoPlant | TorquePlant, log: EpisodeLog) -> Array:
        """Share of the applied periods each joint was saturated in [%], shape (k,).

        Args:
            plant: The episode's plant (turns its commands into the voltages they ask for).
            log: The episode's log.
        """
        ran = log.periods_applied
        commands = log.commands[:ran]
        asked = commands if isinstance(plant, TorquePlant) else asked_voltage(plant, commands)
        share: Array = 100.0 * self.saturated(asked, log.current_a[:ran]).sum(axis=0)
        return share / max(ran, 1)


def asked_voltage(plant: MujocoPlant, commands: Array) -> Array:
    """Armature voltage commands ask of a plant, before the current limit, in [V].

    Args:
        plant: The plant (its command kind, bridge and voltage bound).
        commands: Duties in [0, 1] or volts, shape (n, k).
    """
    c = np.asarray(commands, dtype=float)
    bridge = plant.bridge
    if plant.command_kind == "duty" and bridge is not None:
        volts: Array = bridge.voltage(bridge.quantize(c) if plant.quantize_pwm else c)
        return volts
    if plant.voltage_bound_v is not None:
        bounded: Array = np.clip(c, -plant.voltage_bound_v, plant.voltage_bound_v)
        return bounded
    return c


def tracking_error_deg(q_ref: Array, q: Array) -> Array:
    """|q_ref - q| in [deg], the shape of the inputs.

    Args:
        q_ref: Reference joint angles in [rad].
        q: Joint angles in [rad] (measured or true).
    """
    error: Array = np.degrees(np.abs(q_ref - q))
    return error


def margin_in_planned_polygons(
    cop_m: Array, phase_of: NDArray[np.intp], polygons: Sequence[Array]
) -> Array:
    """Signed distance of the measured centre of pressure to the plan's support polygon.

    Args:
        cop_m: Centre of pressure (x, y) in [m], shape (m, 2); NaN in the air.
        phase_of: The plan's phase at each sample, shape (m,).
        polygons: The plan's support polygon of each phase, (p_i, 2) each in [m].

    Returns:
        The margin in [m], positive inside, shape (m,); NaN in the air.
    """
    margin = np.full(cop_m.shape[0], np.nan)
    for number, polygon in enumerate(polygons):
        chosen = (phase_of == number) & np.isfinite(cop_m[:, 0])
        if np.any(chosen):
            margin[chosen] = signed_distance_to_polygon(cop_m[chosen], polygon)
    return margin


def margin_in_planned_interval(x_m: Array, interval_m: Array) -> Array:
    """Signed distance of the measured centre of pressure to the nearer end of the plan's
    support interval (a robot in the sagittal plane).

    Args:
        x_m: Centre of pressure x in [m], shape (m,); NaN in the air.
        interval_m: The plan's support (rear end, front end) in [m], shape (m, 2).

    Returns:
        The margin in [m], positive inside, shape (m,).
    """
    margin: Array = np.minimum(x_m - interval_m[:, 0], interval_m[:, 1] - x_m)
    return margin
