"""COM patterns along x and y by ZMP tracking control (seed 001, §3.3-3.5, Fig. 3.5).

Each horizontal axis is the ZMP system (3.1)-(3.2) with the jerk as input; a servo makes its
ZMP output track the reference, and its state is the COM pattern. Two servos:

- :func:`plan_com_preview`: the discrete LQ preview servo (3.46)-(3.47) on the exact
  zero-order-hold model (3.5)-(3.9), the thesis' choice (§3.5.3). Defaults R = 1, Q_e = 0.1 and
  N = 1200 samples at T = 1 ms (§3.5.2: R = 1 and N = 1200, chosen there and in §4.3; its
  printed Q = 0.12 and gains belong to a design on its misprinted B_d, unstable on the exact
  plant, so Q_e = 0.1 is the project's weight: see ``biped reproduce``'s errata).
- :func:`plan_com_servo`: the continuous LQ servo with the double integral of the error
  (3.21), default Q_ec = 1e10 and R_c = 1 (§3.5.1 chooses Q_ec = 1e10), sampled at the
  reference's period with the reference linear between samples.

Both start from rest at the reference's first point.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biped.control.preview import PreviewRun, design_preview_servo, run_preview
from biped.control.servo import continuous_lq_servo, simulate_servo
from biped.errors import ValidationError
from biped.gait.lipm import STANDARD_GRAVITY, ZmpModel

__all__ = [
    "DEFAULT_N_PREVIEW",
    "DEFAULT_Q_E",
    "DEFAULT_Q_EC",
    "DEFAULT_R",
    "DEFAULT_R_C",
    "ComPattern",
    "plan_com_preview",
    "plan_com_servo",
]

Array = NDArray[np.float64]

DEFAULT_Q_E = 0.1
"""Preview servo weight on e² (seed 001, §3.5.2; see module docs)."""
DEFAULT_R = 1.0
"""Preview servo weight on Δu² (seed 001, §3.5.2)."""
DEFAULT_N_PREVIEW = 1200
"""Number of previewed samples (seed 001, §3.5.2 and §4.3, at T = 1 ms)."""
DEFAULT_Q_EC = 1e10
"""Continuous servo weight on e² (seed 001, §3.5.1)."""
DEFAULT_R_C = 1.0
"""Continuous servo weight on ü² (seed 001, §3.5.1)."""


@dataclass(frozen=True)
class ComPattern:
    """A COM pattern on a uniform time grid, with the ZMP it produces.

    Attributes:
        t: Sample times in [s], shape (n,).
        com: COM position (x, y) in [m], shape (n, 2).
        com_velocity: COM velocity in [m/s], shape (n, 2).
        com_acceleration: COM acceleration in [m/s²], shape (n, 2).
        zmp: ZMP of the ZMP system (the controller's output) in [m], shape (n, 2).
        zmp_reference: Reference ZMP in [m], shape (n, 2).
        jerk: Input u (COM jerk) in [m/s³], shape (n, 2).
        z_c_m: COM height in [m].
        g: Gravitational acceleration in [m/s²].
    """

    t: Array
    com: Array
    com_velocity: Array
    com_acceleration: Array
    zmp: Array
    zmp_reference: Array
    jerk: Array
    z_c_m: float
    g: float

    def __post_init__(self) -> None:
        n = self.t.shape[0]
        for name in ("com", "com_velocity", "com_acceleration", "zmp", "zmp_reference", "jerk"):
            if getattr(self, name).shape != (n, 2):
                raise ValidationError(name, getattr(self, name).shape, f"shape ({n}, 2)")

    @property
    def dt_s(self) -> float:
        """Sample period in [s]."""
        return float(self.t[1] - self.t[0]) if self.t.shape[0] > 1 else 0.0

    @property
    def zmp_error(self) -> Array:
        """Tracking error e = reference - ZMP in [m], shape (n, 2) (3.23)."""
        result: Array = self.zmp_reference - self.zmp
        return result


def plan_com_preview(
    zmp_ref_xy: ArrayLike,
    dt_s: float,
    z_c_m: float,
    g: float = STANDARD_GRAVITY,
    q_e: float = DEFAULT_Q_E,
    r: float = DEFAULT_R,
    n_preview: int = DEFAULT_N_PREVIEW,
) -> ComPattern:
    """COM pattern from a ZMP reference by the discrete LQ preview servo (3.46)-(3.47).

    Args:
        zmp_ref_xy: Reference ZMP (x, y) at t = k · dt in [m], shape (n, 2).
        dt_s: Sample period T in [s], > 0.
        z_c_m: COM height z_c in [m], > 0.
        g: Gravitational acceleration in [m/s²].
        q_e: Weight Q_e on e² (3.29), > 0.
        r: Weight R on Δu² (3.29), > 0.
        n_preview: Number N >= 0 of future reference samples; beyond the reference's end it
            holds its last value.

    Returns:
        The COM pattern, starting at rest at the first reference point.
    """
    reference = _reference(zmp_ref_xy)
    model = ZmpModel(z_c_m, g)
    servo = design_preview_servo(*model.discrete(dt_s), q_e=q_e, r=r, n_preview=n_preview)
    run = run_preview(servo, reference, x0=_rest(reference))
    return _pattern(run, reference, dt_s, model)


def plan_com_servo(
    zmp_ref_xy: ArrayLike,
    dt_s: float,
    z_c_m: float,
    g: float = STANDARD_GRAVITY,
    q_e: float = DEFAULT_Q_EC,
    r: float = DEFAULT_R_C,
) -> ComPattern:
    """COM pattern from a ZMP reference by the continuous LQ servo (3.21).

    Args:
        zmp_ref_xy: Reference ZMP (x, y) at t = k · dt in [m], shape (n, 2); linear between
            samples.
        dt_s: Sample period in [s], > 0.
        z_c_m: COM height z_c in [m], > 0.
        g: Gravitational acceleration in [m/s²].
        q_e: Weight Q_ec on e² (3.18), > 0.
        r: Weight R_c on ü² (3.18), > 0.

    Returns:
        The COM pattern, starting at rest at the first reference point.
    """
    reference = _reference(zmp_ref_xy)
    model = ZmpModel(z_c_m, g)
    servo = continuous_lq_servo(*model.continuous(), q_e=q_e, r=r)
    # The servo tracks the reference relative to its start, so that it starts at rest with
    # empty integrals (3.21).
    start = reference[0]
    run = simulate_servo(servo, reference - start, dt_s)
    shifted = PreviewRun(
        x=run.x + np.concatenate(([1.0], np.zeros(2)))[None, None, :] * start[None, :, None],
        u=run.u,
        y=run.y + start,
        reference=reference,
    )
    return _pattern(shifted, reference, dt_s, model)


def _reference(zmp_ref_xy: ArrayLike) -> Array:
    reference = np.asarray(zmp_ref_xy, dtype=float)
    if reference.ndim != 2 or reference.shape[1] != 2 or reference.shape[0] < 2:
        raise ValidationError("zmp_ref_xy", reference.shape, "shape (n, 2) with n >= 2")
    if not np.all(np.isfinite(reference)):
        raise ValidationError("zmp_ref_xy", "non-finite values", "finite positions in m")
    return reference


def _rest(reference: Array) -> Array:
    """States [c, 0, 0] at the first reference point, shape (2, 3)."""
    x0 = np.zeros((2, 3))
    x0[:, 0] = reference[0]
    return x0


def _pattern(run: PreviewRun, reference: Array, dt_s: float, model: ZmpModel) -> ComPattern:
    n = reference.shape[0]
    return ComPattern(
        t=np.arange(n, dtype=np.float64) * dt_s,
        com=run.x[:, :, 0],
        com_velocity=run.x[:, :, 1],
        com_acceleration=run.x[:, :, 2],
        zmp=run.y,
        zmp_reference=reference,
        jerk=run.u,
        z_c_m=model.z_c_m,
        g=model.g,
    )
