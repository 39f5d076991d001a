"""The contract every registered robot keeps; a robot added later gets these tests as it is.

Parametrised over :func:`biped.robots.registry.names`: built-ins and plug-ins alike.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from biped.errors import ValidationError
from biped.robots import registry
from biped.robots.robot import Robot

mujoco = pytest.importorskip("mujoco")

# The example model-file robots join the built-ins where their model packages are installed
# (the `models` extra): the contract holds for a robot read from a URDF or MJCF too.
EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "robots"
_MODEL_PACKAGES = {"walker2d": "gymnasium", "gr1t2": "fourier_robot_descriptions"}
ROBOT_FILES = {
    name: EXAMPLES / f"{name}.toml"
    for name, package in _MODEL_PACKAGES.items()
    if importlib.util.find_spec(package) is not None
}
ROBOTS = (*registry.names(), *ROBOT_FILES)


def _get(name: str) -> Robot:
    """A robot by name; a robot file's is registered again where a test cleared the registry."""
    if name in ROBOT_FILES and name not in registry.names():
        registry.load_file(ROBOT_FILES[name])
    return registry.get(name)


N_SAMPLES = 200
# Round trips and anchors agree to rounding: the kinematics are closed forms [rad], [m].
TOL_RAD = 1e-9
TOL_M = 1e-9


@pytest.fixture(params=ROBOTS)
def robot(request: pytest.FixtureRequest) -> Robot:
    return _get(request.param)


def test_the_built_in_robots_are_registered_and_none_failed() -> None:
    assert {"planar6", "spatial10"} <= set(registry.names())
    assert registry.failures() == ()


def test_an_unknown_robot_is_refused_with_the_names_that_exist() -> None:
    with pytest.raises(
        ValidationError, match="robot = 'walker' is invalid: must be one of planar6"
    ):
        registry.get("walker")


def test_fk_of_ik_is_the_identity(robot: Robot) -> None:
    params = robot.load_params()
    q = robot.sample_joint_angles(params, np.random.default_rng(1), N_SAMPLES)
    assert q.shape == (N_SAMPLES, robot.dof)
    again = robot.joint_angles(params, robot.task_pose(params, q))
    np.testing.assert_allclose(again, q, atol=robot.ik_tolerance_rad, rtol=0)
    assert robot.ik_tolerance_rad <= 1e-7
    assert np.ptp(q, axis=0).min() > 0.05  # the samples move every joint [rad]


def test_the_samples_keep_inside_the_joint_limits(robot: Robot) -> None:
    params = robot.load_params()
    lower, upper = robot.joint_limits_rad(params)
    q = robot.sample_joint_angles(params, np.random.default_rng(2), N_SAMPLES)
    assert np.all(q >= lower) and np.all(q <= upper)


def test_every_name_a_run_needs_is_in_the_compiled_model(robot: Robot) -> None:
    for variant in robot.model_variants:
        built = robot.model(variant)
        model = built.compile()
        names = built.names
        kinds = [
            (mujoco.mjtObj.mjOBJ_BODY, [names.trunk, *names.feet]),
            (mujoco.mjtObj.mjOBJ_JOINT, [*names.base_joints, *names.leg_joints]),
            (mujoco.mjtObj.mjOBJ_GEOM, list(names.soles)),
            (mujoco.mjtObj.mjOBJ_ACTUATOR, list(names.actuators)),
            (mujoco.mjtObj.mjOBJ_SITE, list(names.sites)),
        ]
        for kind, wanted in kinds:
            for name in wanted:
                assert mujoco.mj_name2id(model, kind, name) >= 0, f"{variant}: no {kind} {name}"
        assert sorted(names.leg_joints) == sorted(robot.joints)
        assert len(names.actuators) == robot.dof


def test_the_models_joint_ranges_are_the_robots(robot: Robot) -> None:
    params = robot.load_params()
    lower, upper = robot.joint_limits_rad(params)
    built = robot.model()
    model = built.compile()
    for i, joint in enumerate(robot.joints):
        jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, joint)
        assert model.jnt_limited[jid], joint
        np.testing.assert_allclose(model.jnt_range[jid], (lower[i], upper[i]), atol=1e-9)


def _leg_vectors_in_model(robot: Robot, q: np.ndarray) -> np.ndarray:
    """From each leg's first joint's anchor to its last's, in trunk axes, from MuJoCo."""
    built = robot.model()
    model = built.compile()
    data = mujoco.MjData(model)
    address = [
        model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j)]
        for j in robot.joints
    ]
    trunk = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, built.names.trunk)
    legs = [
        [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in (leg[0], leg[-1])]
        for leg in built.names.legs
    ]
    out = np.empty((len(q), 2, 3))
    for k, angles in enumerate(q):
        data.qpos[:] = model.qpos0
        data.qpos[address] = angles
        mujoco.mj_kinematics(model, data)
        rotation = data.xmat[trunk].reshape(3, 3)
        for side, (first, last) in enumerate(legs):
            out[k, side] = rotation.T @ (data.xanchor[last] - data.xanchor[first])
    return out


def test_the_models_joint_angles_are_the_robots_own(robot: Robot) -> None:
    # The same angles put each ankle at the same place relative to its hip, in MuJoCo and
    # in the robot's own kinematics: same joint order, signs, zeros and link lengths.
    params = robot.load_params()
    q = robot.sample_joint_angles(params, np.random.default_rng(3), 40)
    np.testing.assert_allclose(
        _leg_vectors_in_model(robot, q), robot.leg_vectors_m(params, q), atol=TOL_M, rtol=0
    )


def test_an_unknown_model_variant_names_the_valid_ones(robot: Robot) -> None:
    with pytest.raises(ValidationError, match=robot.model_variants[0]):
        robot.model("upside_down")


def _a_length(robot: Robot) -> tuple[str, str, float]:
    """The first entry of the robot's parameters that is a length: section, key, value [m]."""
    params = robot.parameters()
    for section, entries in params.sections.items():
        for key, quantity in entries.items():
            if quantity.unit == "m" and quantity.value > 0.0:
                return section, key, quantity.value
    raise AssertionError(f"{robot.name} has no length among its parameters")


def test_an_override_is_recorded_with_its_origin(robot: Robot, tmp_path: Path) -> None:
    section, name, shipped_m = _a_length(robot)
    path = tmp_path / "mine.toml"
    mine_mm = round(1010.0 * shipped_m, 3)  # 1 % longer, written in mm
    path.write_text(f'[{section}]\n{name} = {{ value = {mine_mm}, unit = "mm" }}\n', "utf-8")
    mine = robot.parameters(path)
    assert mine.overridden == (f"{section}.{name}",)
    assert mine.section(section)[name].source == str(path)
    assert mine.value(section, name) == mine_mm * 1e-3
    assert mine.section(section)[name].value_as_written == mine_mm
    assert robot.parameters().value(section, name) == shipped_m


def test_an_override_in_a_unit_of_another_kind_names_the_key(robot: Robot, tmp_path: Path) -> None:
    section, name, _ = _a_length(robot)
    path = tmp_path / "bad.toml"
    path.write_text(f'[{section}]\n{name} = {{ value = 17, unit = "deg" }}\n', encoding="utf-8")
    key = f"{section}.{name}"
    with pytest.raises(ValidationError, match=rf"{key} = 17 deg is invalid: must be a length"):
        robot.parameters(path)


def test_the_spec_to_edit_compiles_to_the_runs_model(robot: Robot) -> None:
    built = robot.model()
    run, edited = built.compile(), built.spec.compile()
    for name in ("body_pos", "body_mass", "jnt_range", "dof_armature", "geom_size"):
        np.testing.assert_array_equal(getattr(edited, name), getattr(run, name), name)
    spec = built.spec  # a fresh one: a terrain or a push added to it leaves the robot's alone
    spec.worldbody.add_geom(name="bump", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.1, 0.1, 0.01])
    assert spec.compile().ngeom == run.ngeom + 1 and built.compile().ngeom == run.ngeom


# Every robot keeps every number in its one file; these sections every MuJoCo run reads.
SHARED_SECTIONS = ("simulation", "contact", "fall", "verdict")


def test_the_parameter_set_holds_the_sections_every_run_reads(robot: Robot) -> None:
    params = robot.parameters()
    assert params.file == robot.parameter_file and params.overridden == ()
    assert set(SHARED_SECTIONS) <= set(params.sections)
    assert params.timestep_s == params.value("simulation", "timestep") > 0.0
    with pytest.raises(ValidationError, match=rf"{robot.parameter_file} section = 'gains'"):
        params.section("gains")
    with pytest.raises(ValidationError, match=r"\[contact\] = 'grip' is invalid: must be one of"):
        params.value("contact", "grip")


def test_physics_overrides_reach_the_compiled_model(robot: Robot, tmp_path: Path) -> None:
    path = tmp_path / "physics.toml"
    path.write_text(
        '[contact]\nfriction = 0.55\n[simulation]\ntimestep = { value = 0.5, unit = "ms" }\n',
        encoding="utf-8",
    )
    params = robot.parameters(path)
    assert params.overridden == ("contact.friction", "simulation.timestep")
    assert params.section("contact")["friction"].source == str(path)
    shipped = robot.model().compile()
    mine = robot.model(params=params).compile()
    assert mine.opt.timestep == 5e-4 and shipped.opt.timestep == 1e-3
    floor = mine.geom("floor").id
    assert mine.geom_friction[floor, 0] == 0.55
    assert shipped.geom_friction[floor, 0] == robot.parameters().value("contact", "friction")


def test_a_physics_override_of_another_kind_names_the_key(robot: Robot, tmp_path: Path) -> None:
    path = tmp_path / "bad.toml"
    path.write_text('[simulation]\ntimestep = { value = 5, unit = "m" }\n', "utf-8")
    with pytest.raises(
        ValidationError, match=r"simulation.timestep = 5 m is invalid: must be a time"
    ):
        robot.parameters(path)


def test_another_robots_parameters_are_refused(robot: Robot) -> None:
    others = [name for name in ROBOTS if name != robot.name]
    for other in others:
        with pytest.raises(ValidationError, match=rf"{robot.name}'s own set"):
            robot.check_parameters(_get(other).parameters())
    robot.check_parameters(robot.parameters())
