"""biped: plan, control and simulate two-legged walking robots.

Layers (data flows downward, imports point upward only):

- :mod:`biped.robots`: what a robot is (parameters, kinematics).
- :mod:`biped.control`: robot-agnostic control design.
- :mod:`biped.gait`: walking patterns in task space and joint space.
- :mod:`biped.actuation`: motors, drives, sensors, joint controllers.
- :mod:`biped.sim`: closed-loop simulation back ends.
- :mod:`biped.hw`: the wire to real or emulated microcontrollers.
- :mod:`biped.report`: plots, tables and animations from results.
"""

from biped.errors import BipedError, JointLimitError, UnreachableError, ValidationError

__version__ = "0.1.0"

__all__ = [
    "BipedError",
    "JointLimitError",
    "UnreachableError",
    "ValidationError",
    "__version__",
]
