"""Every robot the registry knows, through the one interface the rest of biped uses.

For each robot: its joints and models, a round trip of its kinematics, its MuJoCo model
edited as a spec (a step added on the floor), and its model written as MJCF for the viewer
(``python -m mujoco.viewer --mjcf OUT_DIR/<robot>.xml``). A robot another installed package
registers under the entry-point group ``biped.robots`` shows here without any change.
Run: ``python examples/robots_registry.py [OUT_DIR]``.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import mujoco
import numpy as np

from biped.robots import registry


def main(out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    for name, entry in registry.registered().items():
        robot = entry.robot
        print(f"{name}: {robot.title} ({robot.dof} joints; models {robot.model_variants})")
        params = robot.load_params()
        # Joint angles → task space → joint angles again: the robot's own FK and IK.
        q = robot.sample_joint_angles(params, np.random.default_rng(0), 100)
        again = robot.joint_angles(params, robot.task_pose(params, q))
        error = float(np.abs(again - q).max())
        print(f"  FK(IK) round trip over 100 poses: largest error {error:.1e} rad")
        assert error < 1e-9
        model = robot.model()
        # The spec is the model to edit: a 5 cm step 0.5 m ahead of the robot.
        spec = model.spec
        spec.worldbody.add_geom(
            name="step", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.1, 0.3, 0.025], pos=[0.5, 0, 0]
        )
        compiled = spec.compile()
        trunk = model.names.trunk
        print(f"  model: {compiled.nbody} bodies, {compiled.nu} actuators, trunk {trunk!r}")
        path = out / f"{name}.xml"
        path.write_text(model.xml, encoding="utf-8")
        print(f"wrote {path}")
    for failure in registry.failures():
        print(f"not loaded: {failure}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp()))
