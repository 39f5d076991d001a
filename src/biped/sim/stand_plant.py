"""A robot on a test stand in MuJoCo: its model with the floor's contacts switched off.

Each robot's package builds its own stand plant on this (``robots/<name>/stand.py``), for
the emulated boards of ``biped emulate --plant mujoco``.
"""

from __future__ import annotations

import mujoco

__all__ = ["on_stand"]


def on_stand(xml: str) -> mujoco.MjModel:
    """The compiled model of ``xml`` with contacts disabled: nothing touches the floor.

    Args:
        xml: The robot's MJCF (held by its trunk: hung or on a stand).
    """
    model = mujoco.MjModel.from_xml_string(xml)
    model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    return model
