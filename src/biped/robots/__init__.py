"""What a robot is: parameters (data files with provenance), kinematics, joint limits.

One module per robot: :mod:`biped.robots.planar6` (seed 000), :mod:`biped.robots.spatial10`
(seed 001). Parameter files live in ``biped/robots/data`` and name their source.
"""
