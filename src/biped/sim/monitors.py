"""Monitors of an episode (:mod:`biped.sim.episode`): what every experiment watches, one rule each.

A monitor reads the simulation's state at the episode's logged samples, keeps what it read
in arrays allocated once, and may stop the episode. Every experiment composes these instead
of reading the state its own way:

- :class:`SoleContactLog`: the floor's contacts with the soles (centre of pressure, its
  margin in the actual contact polygon, the deepest sole, whether anything else touches);
- :class:`SoleLoadLog`: the floor's normal force on each sole;
- :class:`BodyLog`: where the bodies are (all of them, for drawing; chosen ones, such as the
  feet, for the slip; a subtree's centre of mass) and chosen ``qpos`` coordinates;
- :class:`FallDetector`: the fall rule (below).

Fall rule
---------
The robot has fallen at a logged sample when its trunk body is more than ``drop_m`` below its
planned height, when the trunk is tilted from the vertical by more than ``max_tilt_rad`` (its
z axis; for a trunk that only pitches in the sagittal plane, its pitch joint's angle, read
from ``qpos``: the state at the sample, where the body frames lag it by a physics step), or
when anything but a sole touches the floor (read by the
:class:`SoleContactLog` it is given, which must come before it among the monitors).

What is measured from the whole episode afterwards (saturation, tracking error, slip, the
centre of pressure against the plan) is in :mod:`biped.sim.measures`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

from biped.sim.free_support import ContactReader, support_margin_m
from biped.sim.monitor_kernels import body_sample, sole_contact_sample, sole_loads

__all__ = ["BodyLog", "FallDetector", "SoleContactLog", "SoleLoadLog"]

Array = NDArray[np.float64]


def _ids(model: mujoco.MjModel, kind: mujoco.mjtObj, names: Sequence[str]) -> NDArray[np.intp]:
    return np.array([mujoco.mj_name2id(model, kind, n) for n in names], dtype=np.intp)


def _elliptic(model: mujoco.MjModel) -> bool:
    """Elliptic cones: a contact's normal force is its first constraint force."""
    return int(model.opt.cone) == int(mujoco.mjtCone.mjCONE_ELLIPTIC)


class _ContactBuffers:
    """Scratch for a sample's contacts (normal forces, sole points, their hull), grown on
    demand."""

    def __init__(self) -> None:
        self.normal = np.zeros(0)
        self.points = np.zeros((0, 2))
        self.hull = np.zeros((1, 2))

    def fit(self, contacts: int) -> None:
        """Room for ``contacts`` contacts (twice as many when it grows)."""
        if self.normal.shape[0] < contacts:
            self.normal = np.zeros(2 * contacts)
            self.points = np.zeros((2 * contacts, 2))
            self.hull = np.zeros((4 * contacts + 1, 2))


class SoleContactLog:
    """The floor's contacts with the soles at each logged sample.

    Args:
        model: The compiled model.
        soles: Geom names of the soles.
        floor: Geom name of the floor.
        rows: Logged samples m.
        along_x: Margins along x alone (a robot that cannot fall sideways).

    Attributes:
        cop_m: Centre of pressure (x, y) in [m], shape (m, 2); NaN in the air.
        support_margin_m: Its margin in the actual contact polygon in [m], shape (m,).
        deepest_m: Deepest sole penetration seen in [m].
        other: Whether, at the last sample read, a geom other than a sole touched the floor.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        soles: Sequence[str],
        floor: str,
        rows: int,
        along_x: bool = False,
    ) -> None:
        geoms = mujoco.mjtObj.mjOBJ_GEOM
        sole_ids = tuple(int(i) for i in _ids(model, geoms, soles))
        self.reader = ContactReader(model, sole_ids, mujoco.mj_name2id(model, geoms, floor))
        self.along_x = along_x
        self.cop_m = np.full((rows, 2), np.nan)
        self.support_margin_m = np.full(rows, np.nan)
        self.deepest_m = 0.0
        self.other = False
        self._direct = _elliptic(model)
        self._buffers = _ContactBuffers()
        self._result = np.zeros(6)

    def observe(self, row: int, k: int, data: mujoco.MjData) -> str:
        """Read the contacts of sample ``row``; never stops the episode.

        Args:
            row: Index of the logged sample.
            k: Control period index.
            data: The simulation's state.
        """
        contact, buffers, result = data.contact, self._buffers, self._result
        buffers.fit(data.ncon)
        normal = buffers.normal if self._direct else self.reader.normal_forces(data)
        cop = self.cop_m[row]
        segment = sole_contact_sample(
            contact.geom,
            contact.pos,
            contact.dist,
            contact.efc_address,
            data.efc_force,
            self._direct,
            normal,
            self.reader.soles,
            self.reader.floor,
            self.along_x,
            buffers.points,
            buffers.hull,
            cop,
            result,
        )
        if segment:
            margin = support_margin_m(buffers.points[:segment], cop, self.along_x)
            self.support_margin_m[row] = margin
        else:
            self.support_margin_m[row] = result[5]
        self.deepest_m = max(self.deepest_m, float(result[3]))
        self.other = bool(result[4])
        return ""


class SoleLoadLog:
    """The floor's normal force on each sole (the sum over its contacts) at each sample.

    Args:
        model: The compiled model.
        soles: Geom names of the soles.
        rows: Logged samples m.

    Attributes:
        load_n: Normal force on each sole in [N], shape (m, len(soles)).
    """

    def __init__(self, model: mujoco.MjModel, soles: Sequence[str], rows: int) -> None:
        self.soles = [int(i) for i in _ids(model, mujoco.mjtObj.mjOBJ_GEOM, soles)]
        self.reader = ContactReader(model, tuple(self.soles), -1)
        self.load_n = np.zeros((rows, len(self.soles)))
        self._direct = _elliptic(model)
        self._buffers = _ContactBuffers()

    def observe(self, row: int, k: int, data: mujoco.MjData) -> str:
        """Read the soles' loads of sample ``row``; never stops the episode.

        Args:
            row: Index of the logged sample.
            k: Control period index.
            data: The simulation's state.
        """
        if not data.ncon:
            return ""
        contact = data.contact
        self._buffers.fit(data.ncon)
        normal = self._buffers.normal if self._direct else self.reader.normal_forces(data)
        sole_loads(
            contact.geom,
            contact.efc_address,
            data.efc_force,
            self._direct,
            normal,
            self.reader.soles,
            self.load_n[row],
        )
        return ""


class BodyLog:
    """Where the bodies are at each logged sample, and chosen ``qpos`` coordinates.

    Args:
        model: The compiled model.
        rows: Logged samples m.
        bodies: Names of the bodies logged on their own (e.g. the feet).
        qpos: ``qpos`` addresses logged (e.g. a track's position).
        com_of: Name of the body whose subtree's centre of mass is logged; none when None.

    Attributes:
        all_m: World position of every body in [m], shape (m, nbody, 3).
        chosen_m: World position of ``bodies`` in [m], shape (m, len(bodies), 3).
        qpos: The chosen coordinates, shape (m, len(qpos)).
        com_m: The subtree's centre of mass in [m], shape (m, 3) (NaN without ``com_of``).
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        rows: int,
        bodies: Sequence[str] = (),
        qpos: ArrayLike = (),
        com_of: str | None = None,
    ) -> None:
        kind = mujoco.mjtObj.mjOBJ_BODY
        self.body_ids = _ids(model, kind, bodies)
        self.qpos_index = np.asarray(qpos, dtype=np.intp)
        self.com_body = -1 if com_of is None else mujoco.mj_name2id(model, kind, com_of)
        self.all_m = np.full((rows, model.nbody, 3), np.nan)
        self.chosen_m = np.full((rows, len(self.body_ids), 3), np.nan)
        self.qpos = np.full((rows, self.qpos_index.shape[0]), np.nan)
        self.com_m = np.full((rows, 3), np.nan)

    def observe(self, row: int, k: int, data: mujoco.MjData) -> str:
        """Log sample ``row``; never stops the episode.

        Args:
            row: Index of the logged sample.
            k: Control period index.
            data: The simulation's state.
        """
        body_sample(
            data.xpos,
            data.qpos,
            data.subtree_com,
            self.body_ids,
            self.qpos_index,
            self.com_body,
            self.all_m[row],
            self.chosen_m[row],
            self.qpos[row],
            self.com_m[row],
        )
        return ""


class FallDetector:
    """The fall rule (module notes); stops the episode at the first sample that breaks it.

    Args:
        model: The compiled model.
        trunk: Name of the trunk body (its origin's height and its z axis are watched).
        planned_height_m: Planned height of the trunk body's origin in [m], per control
            period, shape (n,).
        drop_m: How far below its planned height it may go in [m].
        max_tilt_rad: How far its z axis may tilt from the vertical in [rad].
        contacts: The episode's contact log, read before this monitor at each sample.
        pitch_qpos: ``qpos`` address of the trunk's pitch joint, for a trunk that only
            pitches; None to take the tilt of its z axis.
        planned_pitch_rad: The pitch joint's planned position in [rad]: a trunk planned at
            a lean has tilted when it pitches ``max_tilt_rad`` away from it.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        trunk: str,
        planned_height_m: Array,
        drop_m: float,
        max_tilt_rad: float,
        contacts: SoleContactLog,
        pitch_qpos: int | None = None,
        planned_pitch_rad: float = 0.0,
    ) -> None:
        self.trunk_name = trunk
        self.planned_pitch_rad = float(planned_pitch_rad)
        self.trunk = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, trunk)
        self.planned_height_m = np.asarray(planned_height_m, dtype=float)
        self.drop_m = float(drop_m)
        self.max_tilt_rad = float(max_tilt_rad)
        self.cos_tilt = math.cos(max_tilt_rad)
        self.pitch_qpos = pitch_qpos
        self.contacts = contacts

    def observe(self, row: int, k: int, data: mujoco.MjData) -> str:
        """Why the robot fell at sample ``row`` ("" when it did not).

        Args:
            row: Index of the logged sample.
            k: Control period index.
            data: The simulation's state.
        """
        height = float(data.xpos[self.trunk, 2])
        planned = float(self.planned_height_m[k])
        if height < planned - self.drop_m:
            return f"{self.trunk_name} {planned - height:.3f} m below its planned height"
        if self.pitch_qpos is not None:
            off = float(data.qpos[self.pitch_qpos]) - self.planned_pitch_rad
            if abs(off) > self.max_tilt_rad:
                if self.planned_pitch_rad == 0.0:
                    return f"{self.trunk_name} tilted {math.degrees(abs(off)):.1f} deg"
                return (
                    f"{self.trunk_name} pitched {math.degrees(off):+.1f} deg from its planned pitch"
                )
            upright = 1.0
        else:
            upright = float(data.xmat[self.trunk, 8])
        if upright < self.cos_tilt:
            tilt = math.degrees(math.acos(max(-1.0, min(1.0, upright))))
            return f"{self.trunk_name} tilted {tilt:.1f} deg"
        return "a body other than a sole touched the floor" if self.contacts.other else ""
