"""MuJoCo's offscreen renderer drawing logged states: the render-only model, camera, markers.

The walk is not simulated again: each frame sets ``qpos`` to a logged row and runs the
kinematics alone (``mj_kinematics``), then draws.

The scene is drawn from a render-only copy of the walk's model, compiled from its MJCF
through ``mujoco.MjSpec`` with what a video needs and a simulation does not: a floor with a
0.1 m grid, a key light, brighter headlight, the right legs blue and the left ones
orange, and the feet half transparent so the markers under them show. The walk's own model
and the MJCF that ``biped model`` prints are not touched. Shadows are off: a software
renderer (Mesa's llvmpipe, where there is no GPU) takes about three times as long per frame
with them, and a skybox almost doubles the time; the sky is painted instead into the
pixels the renderer left black (nothing lit is pure black: the headlight's ambient light
reaches every surface).

Markers, added to the scene as user geoms after MuJoCo's own: the planned ZMP (green) and
the measured centre of pressure (red) as discs on the floor, each with a trail of dots.
"""

from __future__ import annotations

import functools
import warnings
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "COP_RGBA",
    "GRID_M",
    "ZMP_RGBA",
    "FixedOrTracking",
    "MujocoFrames",
    "render_model",
    "trail_indices",
]

Array = NDArray[np.float64]

GRID_M = 0.1
"""Side of a floor square in [m] (a checker of 2 x 2 squares repeats every 0.2 m)."""

ZMP_RGBA = (0.10, 0.70, 0.20, 1.0)
"""Colour of the planned ZMP marker (green)."""

COP_RGBA = (0.90, 0.10, 0.10, 1.0)
"""Colour of the measured centre-of-pressure marker (red)."""

_RIGHT_RGBA = (0.25, 0.50, 0.90, 1.0)
_LEFT_RGBA = (0.95, 0.55, 0.15, 1.0)
_BODY_RGBA = (0.82, 0.82, 0.85, 1.0)
_FOOT_ALPHA = 0.3
_FOOT_HEIGHT_M = 0.05
"""A geom whose centre is this close to the floor in the first logged pose is a foot's."""
_ZMP_RADIUS_M = 0.03
_COP_RADIUS_M = 0.018
"""The planned ZMP's disc is the larger: where the two agree it rings the COP's."""
_TRAIL_RADIUS_M = 0.006
_MARKER_EMISSION = 0.7
"""The markers glow a little, so they keep their colour under a transparent foot."""
_TRAIL_S = 3.0
"""Length of the markers' trails in [s] of the walk."""
_TRAIL_DOTS = 40
_OFFSAMPLES = 0
"""Multisampling of the offscreen buffer (MuJoCo's default, 4, costs 1.5x on llvmpipe)."""
_PREFIX = "biped_video_"
_SKY_TOP = (165, 195, 230)
_SKY_LOW = (235, 242, 250)


def render_model(mjcf: str, width: int, height: int, qpos0: Array) -> Any:
    """The render-only model (module notes), compiled from the walk model's MJCF.

    Args:
        mjcf: The MJCF text of the model the walk ran on.
        width: Frame width in [px].
        height: Frame height in [px].
        qpos0: The first logged pose, shape (nq,): it picks out the feet.
    """
    import mujoco

    spec = mujoco.MjSpec.from_string(mjcf)
    visual = spec.visual
    visual.global_.offwidth = max(int(visual.global_.offwidth), width)
    visual.global_.offheight = max(int(visual.global_.offheight), height)
    visual.quality.offsamples = _OFFSAMPLES
    visual.headlight.ambient = [0.35, 0.35, 0.35]
    visual.headlight.diffuse = [0.45, 0.45, 0.45]
    visual.headlight.specular = [0.05, 0.05, 0.05]
    spec.add_texture(
        name=_PREFIX + "grid",
        type=mujoco.mjtTexture.mjTEXTURE_2D,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
        rgb1=[0.93, 0.93, 0.92],
        rgb2=[0.84, 0.86, 0.88],
        mark=mujoco.mjtMark.mjMARK_EDGE,
        markrgb=[0.45, 0.50, 0.55],
        width=512,
        height=512,
    )
    floor = spec.add_material(name=_PREFIX + "floor", texuniform=True, reflectance=0.0)
    floor.texrepeat = [0.5 / GRID_M, 0.5 / GRID_M]  # one texture (2 x 2 squares) per 0.2 m
    floor.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = _PREFIX + "grid"
    for geom in spec.geoms:
        if geom.type == mujoco.mjtGeom.mjGEOM_PLANE:
            geom.material = floor.name
            geom.rgba = [1.0, 1.0, 1.0, 1.0]  # the texture's own colours, not tinted
    spec.worldbody.add_light(
        name=_PREFIX + "key",
        type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
        pos=[1.0, -3.0, 4.0],
        dir=[-0.25, 0.6, -0.75],
        diffuse=[0.55, 0.55, 0.55],
        specular=[0.15, 0.15, 0.15],
        castshadow=False,
    )
    model = spec.compile()
    _colour(model, qpos0)
    return model


def _colour(model: Any, qpos0: Array) -> None:
    """Right legs blue, left orange, the rest light grey; the feet half transparent."""
    import mujoco

    data = mujoco.MjData(model)
    data.qpos[:] = qpos0
    mujoco.mj_kinematics(model, data)
    planes = model.geom_type == mujoco.mjtGeom.mjGEOM_PLANE
    floor_z = float(model.geom_pos[planes, 2].max()) if planes.any() else 0.0
    for geom in range(model.ngeom):
        if planes[geom] or model.geom_bodyid[geom] == 0:
            continue
        if model.geom_matid[geom] < 0:
            model.geom_rgba[geom] = _side_rgba(model, int(model.geom_bodyid[geom]))
        if data.geom_xpos[geom, 2] - floor_z < _FOOT_HEIGHT_M:
            if model.geom_matid[geom] >= 0:
                model.geom_rgba[geom] = model.mat_rgba[model.geom_matid[geom]]
                model.geom_matid[geom] = -1
            model.geom_rgba[geom, 3] = _FOOT_ALPHA


def _side_rgba(model: Any, body: int) -> tuple[float, float, float, float]:
    """The colour of a body's side, from its own or an ancestor's name."""
    while body > 0:
        name = (model.body(body).name or "").lower()
        if name.startswith(("r_", "right")) or name.endswith(("_r", "right")):
            return _RIGHT_RGBA
        if name.startswith(("l_", "left")) or name.endswith(("_l", "left")):
            return _LEFT_RGBA
        body = int(model.body_parentid[body])
    return _BODY_RGBA


@dataclass(frozen=True)
class FixedOrTracking:
    """A side camera: fixed where one view frames the whole walk, else following the trunk.

    Attributes:
        lookat_m: The point looked at in each frame in [m], shape (frames, 3).
        distance_m: Distance from the point looked at in [m].
        azimuth_deg: Azimuth in [deg] (90: looking along +y, the walk going right).
        elevation_deg: Elevation in [deg] (negative: from above).
        tracking: Whether the camera follows the trunk.
    """

    lookat_m: Array
    distance_m: float
    azimuth_deg: float
    elevation_deg: float
    tracking: bool

    @classmethod
    def framing(
        cls, trunk_m: Array, height_m: float, floor_z_m: float, aspect: float, fovy_deg: float
    ) -> FixedOrTracking:
        """The camera for a walk whose trunk goes through ``trunk_m``.

        Fixed when the whole walk fits with the robot at least 30 % of the frame's height;
        else it follows the trunk's x (smoothed over a second's worth of frames).

        Args:
            trunk_m: Trunk position at each frame in [m], shape (frames, 3).
            height_m: Height of the robot above the floor in [m].
            floor_z_m: Height of the floor in [m].
            aspect: Frame width over height.
            fovy_deg: The camera's vertical field of view in [deg].
        """
        x = trunk_m[:, 0]
        y = float(np.nanmean(trunk_m[:, 1]))
        span_x = float(np.nanmax(x) - np.nanmin(x)) + 1.0 * height_m
        view = max(1.9 * height_m, (span_x + 0.5 * height_m) / aspect)
        tracking = view > 3.5 * height_m
        if tracking:
            view = 2.2 * height_m
            width = min(31, x.shape[0])
            padded = np.pad(x, (width // 2, width - 1 - width // 2), mode="edge")
            centre = np.convolve(padded, np.ones(width) / width, mode="valid")
        else:
            centre = np.full(x.shape[0], 0.5 * (float(np.nanmax(x)) + float(np.nanmin(x))))
        lookat = np.column_stack(
            [centre, np.full(x.shape, y), np.full(x.shape, floor_z_m + 0.42 * height_m)]
        )
        distance = 0.5 * view / np.tan(np.radians(0.5 * fovy_deg))
        return cls(lookat, float(distance), 105.0, -12.0, tracking)


class MujocoFrames:
    """Frames of logged states drawn by MuJoCo; made only where an OpenGL context opens.

    Args:
        mjcf: The MJCF text of the walk's model.
        width: Frame width in [px].
        height: Frame height in [px].
        qpos: The logged ``qpos`` rows to draw, shape (frames, nq).

    Raises:
        Exception: Whatever MuJoCo raises when no OpenGL context opens (the caller falls
            back to another drawing).
    """

    def __init__(self, mjcf: str, width: int, height: int, qpos: Array) -> None:
        import mujoco

        self.model = render_model(mjcf, width, height, qpos[0])
        self.data = mujoco.MjData(self.model)
        self.qpos = qpos
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            self.renderer = mujoco.Renderer(self.model, height, width)
        planes = self.model.geom_type == mujoco.mjtGeom.mjGEOM_PLANE
        self.floor_z_m = float(self.model.geom_pos[planes, 2].max()) if planes.any() else 0.0

    def trunk_and_height(self) -> tuple[Array, float]:
        """The trunk's (first moving body's) position at each frame in [m], and the
        robot's height above the floor in its first pose (its geoms' bounding spheres) in
        [m]."""
        import mujoco

        trunk = np.empty((self.qpos.shape[0], 3))
        top = self.floor_z_m
        for row, q in enumerate(self.qpos):
            self.data.qpos[:] = q
            mujoco.mj_kinematics(self.model, self.data)
            trunk[row] = self.data.xpos[1]
            if row == 0:  # the top of the highest geom's bounding sphere
                solid = self.model.geom_type != mujoco.mjtGeom.mjGEOM_PLANE
                tops = self.data.geom_xpos[solid, 2] + self.model.geom_rbound[solid]
                top = float(tops.max()) if tops.size else float(self.data.xpos[1:, 2].max())
        return trunk, max(top - self.floor_z_m, 0.1)

    def frames(
        self,
        camera: FixedOrTracking,
        zmp_m: Array | None,
        cop_m: Array | None,
        trail: list[NDArray[np.intp]],
    ) -> Iterator[NDArray[np.uint8]]:
        """Draw each row of ``qpos``, the markers on the floor.

        Args:
            camera: The camera at each frame.
            zmp_m: Planned ZMP (x, y) at each logged sample in [m], shape (m, 2); none when
                None.
            cop_m: Measured centre of pressure (x, y) at each logged sample in [m], shape
                (m, 2), NaN in the air; none when None.
            trail: For each frame, the logged samples of its trail, the last one its own.
        """
        import mujoco

        view = mujoco.MjvCamera()
        view.distance = camera.distance_m
        view.azimuth = camera.azimuth_deg
        view.elevation = camera.elevation_deg
        option = mujoco.MjvOption()
        try:
            for frame, q in enumerate(self.qpos):
                self.data.qpos[:] = q
                mujoco.mj_kinematics(self.model, self.data)
                mujoco.mj_camlight(self.model, self.data)
                view.lookat[:] = camera.lookat_m[frame]
                self.renderer.update_scene(self.data, view, option)
                scene = self.renderer.scene
                scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
                scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0
                samples = trail[frame]
                for points, rgba, radius, lift in (
                    (zmp_m, ZMP_RGBA, _ZMP_RADIUS_M, 1e-3),
                    (cop_m, COP_RGBA, _COP_RADIUS_M, 2e-3),
                ):
                    if points is not None:
                        z_m = self.floor_z_m + lift
                        self._markers(scene, points[samples], rgba, radius, z_m)
                yield _with_sky(self.renderer.render())
        finally:
            self.renderer.close()

    @staticmethod
    def _markers(
        scene: Any, points: Array, rgba: tuple[float, ...], radius_m: float, z_m: float
    ) -> None:
        """A trail of dots and a disc at the last point (points with NaN are skipped)."""
        import mujoco

        eye = np.eye(3).ravel()
        colour = np.array(rgba, dtype=np.float32)
        faded = np.array((*rgba[:3], 0.6), dtype=np.float32)
        last = len(points) - 1
        for index, point in enumerate(points):
            if not np.isfinite(point).all() or scene.ngeom >= scene.maxgeom:
                continue
            radius = radius_m if index == last else _TRAIL_RADIUS_M
            mujoco.mjv_initGeom(
                scene.geoms[scene.ngeom],
                mujoco.mjtGeom.mjGEOM_CYLINDER,
                np.array([radius, 5e-4, 0.0]),
                np.array([point[0], point[1], z_m]),
                eye,
                colour if index == last else faded,
            )
            scene.geoms[scene.ngeom].emission = _MARKER_EMISSION
            scene.ngeom += 1


def _with_sky(image: NDArray[np.uint8]) -> NDArray[np.uint8]:
    """The frame with its black (empty) pixels painted a sky: light blue at the top, paler
    down to the horizon."""
    empty = (image[..., 0] | image[..., 1] | image[..., 2]) == 0
    np.copyto(image, _sky(image.shape[0], image.shape[1]), where=empty[..., None])
    return image


@functools.cache
def _sky(height: int, width: int) -> NDArray[np.uint8]:
    rows = np.linspace(0.0, 1.0, height)[:, None, None]
    column = np.array(_SKY_TOP) * (1.0 - rows) + np.array(_SKY_LOW) * rows
    return np.broadcast_to(column.astype(np.uint8), (height, width, 3))


def trail_indices(chosen: NDArray[np.intp], t: Array) -> list[NDArray[np.intp]]:
    """For each frame's logged sample, the samples of its trail: about :data:`_TRAIL_DOTS`
    spread over the last :data:`_TRAIL_S` seconds, ending with its own.

    Args:
        chosen: The logged sample of each frame, shape (frames,).
        t: Log times in [s], shape (m,).
    """
    trails = []
    for sample in chosen:
        first = int(np.searchsorted(t, t[sample] - _TRAIL_S))
        dots = np.unique(np.linspace(first, sample, _TRAIL_DOTS).astype(np.intp))
        trails.append(dots)
    return trails
