"""spatial10's master and slaves over the MuJoCo stand: tracking error per joint, speed.

The emulated boards (:class:`biped.robots.spatial10.firmware.Spatial10Master` and its slaves)
run here in process, without ptys or wall-clock deadlines: the upload goes straight to the
master, then bursts of ten 1 ms samples run as :class:`biped.robots.spatial10.emulator
.Spatial10Emulator` runs them, as fast as the machine allows. The error is the plant's true
joint angle against the PC's planned angle of the master's sample.

Cases: the thesis' slave servo (massless, direct drive) and the geared one
(:mod:`biped.robots.spatial10.servo`) on the stand, and the thesis' servo on the joint-level
plant it was designed for, over a few steps of Table 4.1's walk and of the brisk walk. A run
whose error passes the PC program's 45 deg limit stops there, as the program would.
"""

from __future__ import annotations

import json
import math
import time

import numpy as np
from numpy.typing import NDArray

from biped.actuation.sensors import Potentiometer
from biped.robots.spatial10 import JOINTS, Spatial10Params
from biped.robots.spatial10.emulator import SAMPLES_PER_BURST, standing_pose
from biped.robots.spatial10.firmware import Spatial10Master
from biped.robots.spatial10.free_walk import brisk_gait, table_4_1_gait
from biped.robots.spatial10.gait import Spatial10Walk, plan_walk
from biped.robots.spatial10.joint_model import spatial10_plant
from biped.robots.spatial10.params import shipped_parameters as spatial10_parameters
from biped.robots.spatial10.program import upload_frames
from biped.robots.spatial10.protocol import START, MessageFrame
from biped.robots.spatial10.stand import spatial10_mujoco_plant
from biped.sim.plant import Plant

LIMIT_RAD = math.radians(45.0)


def _true_angles(plant: Plant) -> NDArray[np.float64]:
    state = getattr(plant, "state", None)
    q = plant.q_rad if state is None else state[:, 0]  # type: ignore[attr-defined]
    return np.array(q, dtype=float)


def track(plant: Plant, walk: Spatial10Walk, servo: str) -> dict[str, object]:
    """Run the boards over a plant along a walk; errors per joint and speed.

    Args:
        plant: A voltage-driven plant of the ten joints read through potentiometers.
        walk: The walk, sampled at 1 ms.
        servo: The slaves' servo design.
    """
    robot = Spatial10Params.load()
    master = Spatial10Master(
        robot,
        Potentiometer.from_section(spatial10_parameters().section("potentiometer")),
        plant.dt_s,
        math.inf,
        servo,
    )
    measurement = plant.reset(standing_pose(robot))
    frames = upload_frames(walk)
    for frame in frames:
        master.handle(frame.encode(), 0.0)
    master.handle(MessageFrame(START, len(frames) % 256).encode(), 0.0)
    n = walk.joints.t.shape[0]
    errors = np.zeros((n, len(JOINTS)))
    k = 0
    start = time.perf_counter()
    while not master.done and k < n:
        refs = master.run_samples(np.asarray(measurement.raw), SAMPLES_PER_BURST, 0.0)
        for row in refs[: n - k]:
            sample = master.sample
            volts = master.slave_voltages(row, np.asarray(measurement.raw))
            measurement = plant.step(volts)
            errors[k] = walk.joints.q[sample] - _true_angles(plant)
            k += 1
        if np.abs(errors[k - 1]).max() > LIMIT_RAD:
            break
    wall = time.perf_counter() - start
    e = np.degrees(errors[:k])
    return {
        "sim_s": k * plant.dt_s,
        "completed": bool(master.done),
        "real_time_factor": k * plant.dt_s / wall,
        "max_deg": dict(zip(JOINTS, np.abs(e).max(axis=0).round(2).tolist(), strict=True)),
        "rms_deg": dict(zip(JOINTS, np.sqrt((e**2).mean(axis=0)).round(2).tolist(), strict=True)),
    }


def main(table_steps: int = 3, brisk_steps: int = 6) -> dict[str, object]:
    """Every case over both walks; prints and returns the figures.

    Args:
        table_steps: Steps of Table 4.1's walk (10 s each).
        brisk_steps: Steps of the brisk walk (1 s each).
    """
    robot = Spatial10Params.load()
    walks = {
        f"table_4_1_{table_steps}_steps": plan_walk(robot, table_4_1_gait(table_steps)),
        f"brisk_{brisk_steps}_steps": plan_walk(robot, brisk_gait(brisk_steps)),
    }
    figures: dict[str, object] = {}
    for name, walk in walks.items():
        figures[f"{name}/stand/geared"] = track(spatial10_mujoco_plant(), walk, "geared")
        figures[f"{name}/stand/thesis"] = track(spatial10_mujoco_plant(), walk, "thesis")
        joint = spatial10_plant(potentiometer=True)
        figures[f"{name}/joint_plant/thesis"] = track(joint, walk, "thesis")
    print(json.dumps(figures, indent=2))
    return figures


if __name__ == "__main__":
    main()
