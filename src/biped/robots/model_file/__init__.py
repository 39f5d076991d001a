"""Robots described by a model file: a URDF or MJCF plus a TOML that names its parts.

- :mod:`biped.robots.model_file.description`: the robot file, read and checked;
- :mod:`biped.robots.model_file.model`: its MuJoCo model with a base, soles, floor, motors;
- :mod:`biped.robots.model_file.file_robot`: the robot behind the ``Robot`` interface.

``biped.robots.registry.load_file`` registers one for the process.
"""
