"""Footstep plans and support polygons (seed 001, §3.1-3.2, Figs. 3.1 and 3.3).

A plan is the sequence of footprints in the order the feet land. The first two are the
standing posture (both feet down); each later one is where the swing foot lands, so feet
alternate. While foot k+1 swings, the robot stands on foot k alone (single support, the
foot's a × b rectangle); while both k and k+1 are down it stands on their convex hull (double
support, Fig. 3.1.b). The stability margin is the signed distance of the ZMP to the boundary
of the support polygon, positive inside (§3.1).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.spatial
from numpy.typing import ArrayLike, NDArray

from biped.errors import ValidationError

__all__ = ["FootstepPlan", "signed_distance_to_polygon", "straight_walk"]

Array = NDArray[np.float64]

_FEET = ("left", "right")


@dataclass(frozen=True)
class FootstepPlan:
    """Footprints in landing order; the first two are the standing posture.

    Attributes:
        x_m: Footprint centres along x in [m], shape (F,), F >= 2.
        y_m: Footprint centres along y in [m], shape (F,).
        foot: Which foot ("left" or "right") each footprint is, alternating.
        foot_length_m: Foot length b along the foot's x axis in [m], > 0.
        foot_width_m: Foot width a across the foot in [m], > 0.
        yaw_rad: Heading of each footprint about z in [rad], shape (F,); zeros by default.
    """

    x_m: Array
    y_m: Array
    foot: tuple[str, ...]
    foot_length_m: float
    foot_width_m: float
    yaw_rad: Array = field(default_factory=lambda: np.zeros(0))

    def __post_init__(self) -> None:
        x = np.asarray(self.x_m, dtype=float)
        y = np.asarray(self.y_m, dtype=float)
        count = x.shape[0] if x.ndim == 1 else -1
        if x.ndim != 1 or count < 2:
            raise ValidationError(
                "footsteps", x.shape, "at least 2 footprints (the standing posture) to stand on"
            )
        if y.shape != x.shape or len(self.foot) != count:
            raise ValidationError(
                "footsteps", (x.shape, y.shape, len(self.foot)), "x, y and foot of equal length"
            )
        yaw = np.zeros(count) if self.yaw_rad.size == 0 else np.asarray(self.yaw_rad, float)
        if yaw.shape != x.shape:
            raise ValidationError("yaw_rad", yaw.shape, f"shape ({count},) or empty")
        for name, value in (("x_m", x), ("y_m", y), ("yaw_rad", yaw)):
            if not np.all(np.isfinite(value)):
                raise ValidationError(name, value.tolist(), "finite values")
        for name in ("foot_length_m", "foot_width_m"):
            size = getattr(self, name)
            if not np.isfinite(size) or size <= 0.0:
                raise ValidationError(name, size, "a foot size > 0 m (a support polygon)")
        for index, which in enumerate(self.foot):
            if which not in _FEET:
                raise ValidationError(f"foot[{index}]", which, f"one of {_FEET}")
            if index and which == self.foot[index - 1]:
                raise ValidationError(
                    f"foot[{index}]",
                    which,
                    f"the other foot than footprint {index - 1}: feet alternate",
                )
        object.__setattr__(self, "x_m", x)
        object.__setattr__(self, "y_m", y)
        object.__setattr__(self, "yaw_rad", yaw)
        object.__setattr__(self, "foot", tuple(self.foot))
        for index in range(count - 1):
            if _rectangles_overlap(self.footprint(index), self.footprint(index + 1)):
                raise ValidationError(
                    f"footsteps[{index}:{index + 2}]",
                    [(float(x[i]), float(y[i])) for i in (index, index + 1)],
                    "footprints that do not overlap (left and right foot side by side, "
                    f"their centres at least one foot width {self.foot_width_m} m apart across)",
                )

    @property
    def count(self) -> int:
        """Number of footprints F."""
        return int(self.x_m.shape[0])

    @property
    def centres(self) -> Array:
        """Footprint centres, shape (F, 2) in [m]."""
        return np.column_stack((self.x_m, self.y_m))

    def footprint(self, index: int) -> Array:
        """Corners of footprint ``index``, counter-clockwise, shape (4, 2) in [m]."""
        half = np.array([self.foot_length_m, self.foot_width_m]) / 2.0
        unit = np.array([[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0]]) * half
        yaw = self.yaw_rad[index]
        rotation = np.array([[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]])
        corners: Array = unit @ rotation.T + np.array([self.x_m[index], self.y_m[index]])
        return corners

    def support_polygon(self, feet: tuple[int, ...]) -> Array:
        """Support polygon on the footprints ``feet``, counter-clockwise, shape (v, 2) in [m].

        One footprint gives its rectangle (single support); two give the convex hull of both
        (double support, Fig. 3.1.b).
        """
        if not feet:
            raise ValidationError("feet", feet, "at least one footprint on the ground")
        points = np.vstack([self.footprint(index) for index in feet])
        if len(feet) == 1:
            return points
        hull = scipy.spatial.ConvexHull(points)
        vertices: Array = points[hull.vertices]  # counter-clockwise in 2-D
        return vertices


def straight_walk(
    n_steps: int,
    step_length_m: float,
    feet_distance_m: float,
    foot_length_m: float,
    foot_width_m: float,
    first_swing: str = "right",
) -> FootstepPlan:
    """A straight walk from standing: ``n_steps`` steps forward, then the feet side by side.

    Footprints 0 and 1 are the standing posture at x = 0, ``feet_distance_m`` apart across;
    step i (1 … n_steps) lands the swing foot ``step_length_m`` ahead of the foot that
    stands; a last step brings the other foot alongside.

    Args:
        n_steps: Number of forward steps, >= 1.
        step_length_m: Distance along x between successive footprints in [m], >= 0.
        feet_distance_m: Distance across between the left and right footprint centres in [m].
        foot_length_m: Foot length b in [m].
        foot_width_m: Foot width a in [m].
        first_swing: Foot that moves first ("right" or "left").

    Returns:
        The plan of n_steps + 3 footprints.
    """
    if isinstance(n_steps, bool) or not isinstance(n_steps, int) or n_steps < 1:
        raise ValidationError("steps", n_steps, "an integer number of steps >= 1")
    if not np.isfinite(step_length_m) or step_length_m < 0.0:
        raise ValidationError("step_length", step_length_m, "a step length >= 0 m")
    if first_swing not in _FEET:
        raise ValidationError("first_swing", first_swing, f"one of {_FEET}")
    stance = "left" if first_swing == "right" else "right"
    side = {"left": 0.5 * feet_distance_m, "right": -0.5 * feet_distance_m}
    feet = [first_swing, stance]
    xs = [0.0, 0.0]
    for step in range(1, n_steps + 1):
        feet.append(feet[-2])
        xs.append(step * step_length_m)
    feet.append(feet[-2])
    xs.append(n_steps * step_length_m)
    return FootstepPlan(
        x_m=np.array(xs),
        y_m=np.array([side[f] for f in feet]),
        foot=tuple(feet),
        foot_length_m=foot_length_m,
        foot_width_m=foot_width_m,
    )


def signed_distance_to_polygon(points_m: ArrayLike, polygon_m: ArrayLike) -> Array:
    """Signed distance from points to the boundary of a convex polygon, positive inside.

    Args:
        points_m: Points in [m], shape (n, 2) (or (2,)).
        polygon_m: Convex polygon vertices in [m], counter-clockwise, shape (v, 2).

    Returns:
        Distances in [m], shape (n,) (or ()): the stability margin of §3.1 for a ZMP.
    """
    points = np.asarray(points_m, dtype=float)
    single = points.ndim == 1
    p = points.reshape(-1, 2)
    start = np.asarray(polygon_m, dtype=float)
    end = np.roll(start, -1, axis=0)
    edge = end - start  # (v, 2)
    rel = p[:, None, :] - start[None, :, :]  # (n, v, 2)
    length2 = np.einsum("vi,vi->v", edge, edge)
    along = np.clip(np.einsum("nvi,vi->nv", rel, edge) / length2, 0.0, 1.0)
    nearest = rel - along[..., None] * edge
    distance = np.sqrt(np.min(np.einsum("nvi,nvi->nv", nearest, nearest), axis=1))
    # Counter-clockwise: inside is to the left of every edge (cross product >= 0).
    cross = edge[None, :, 0] * rel[..., 1] - edge[None, :, 1] * rel[..., 0]
    inside = np.all(cross >= 0.0, axis=1)
    signed: Array = np.where(inside, distance, -distance)
    return signed[0] if single else signed


def _rectangles_overlap(first: Array, second: Array) -> bool:
    """Separating-axis test for two convex quadrilaterals with a common interior."""
    for polygon in (first, second):
        edges = np.roll(polygon, -1, axis=0) - polygon
        normals = np.column_stack((-edges[:, 1], edges[:, 0]))
        for normal in normals:
            a, b = first @ normal, second @ normal
            # Touching edges (a gap of zero) do not count as overlapping.
            if a.max() <= b.min() + 1e-12 or b.max() <= a.min() + 1e-12:
                return False
    return True
