"""Discrete full-order state observer placed by Ackermann's formula (seed 001, eqs. 5.8-5.10).

The observer (5.8) runs beside the sampled motor (5.7)::

    x̂(k+1) = Φ x̂(k) + Γ u(k) + L (y(k) - C x̂(k))

so the estimation error obeys x̃(k+1) = (Φ - L C) x̃(k) (5.9). L is chosen so that Φ - L C has
the requested eigenvalues; seed 001 uses Ackermann's formula with the observability matrix
(5.10), which is Ackermann's controller formula on the dual pair (Φᵀ, Cᵀ): python-control's
``acker`` computes exactly that.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

import control
from biped.errors import BipedError, ValidationError

__all__ = ["Observer", "UnobservableError", "design_observer"]

Array = NDArray[np.float64]

# A pair whose observability matrix has a singular value below this fraction of its largest
# is treated as unobservable: Ackermann's formula inverts that matrix.
_OBSERVABILITY_TOLERANCE = 1e-12


class UnobservableError(BipedError):
    """The output does not see every state, so no observer can place all poles.

    Attributes:
        rank: Numerical rank of the observability matrix.
        states: Number of states n.
        singular_values: Singular values of the observability matrix.
    """

    def __init__(self, rank: int, states: int, singular_values: list[float]) -> None:
        self.rank = rank
        self.states = states
        self.singular_values = singular_values
        super().__init__(
            f"(Φ, C) is not observable: the observability matrix has rank {rank} of {states} "
            f"(singular values {', '.join(f'{s:.3g}' for s in singular_values)}); measure "
            "another output or observe a smaller model"
        )


@dataclass(frozen=True)
class Observer:
    """A designed observer (5.8) and the sampled plant it runs beside.

    Attributes:
        phi: Plant state matrix Φ, shape (n, n).
        gamma: Plant input vector Γ, shape (n,).
        c: Output row C, shape (n,).
        gain: Observer gain L, shape (n,).
        poles: Requested eigenvalues of Φ - L C.
    """

    phi: Array
    gamma: Array
    c: Array
    gain: Array
    poles: tuple[complex, ...]

    @property
    def error_matrix(self) -> Array:
        """A_cd = Φ - L C of (5.9), shape (n, n)."""
        result: Array = self.phi - np.outer(self.gain, self.c)
        return result

    def step(self, x_hat: ArrayLike, u: ArrayLike, y: ArrayLike) -> Array:
        """One observer update (5.8); vectorised over leading axes.

        Args:
            x_hat: Estimate x̂(k), shape (..., n).
            u: Input u(k), shape (...).
            y: Measured output y(k), shape (...).

        Returns:
            The estimate x̂(k+1), shape (..., n).
        """
        xh = np.asarray(x_hat, dtype=float)
        innovation = np.asarray(y, dtype=float) - xh @ self.c
        result: Array = (
            xh @ self.phi.T
            + np.asarray(u, dtype=float)[..., None] * self.gamma
            + innovation[..., None] * self.gain
        )
        return result


def design_observer(phi: ArrayLike, gamma: ArrayLike, c: ArrayLike, poles: ArrayLike) -> Observer:
    """Observer gain by Ackermann's formula (5.10).

    Args:
        phi: Sampled state matrix Φ, shape (n, n).
        gamma: Sampled input vector Γ, shape (n,).
        c: Output row C, shape (n,).
        poles: n requested eigenvalues of Φ - L C, inside the unit circle; complex ones in
            conjugate pairs.

    Returns:
        The observer.

    Raises:
        ValidationError: Wrong shapes, a pole count other than n, a pole on or outside the
            unit circle, or complex poles without their conjugates.
        UnobservableError: (Φ, C) is not observable.
    """
    a = np.asarray(phi, dtype=float)
    n = a.shape[0] if a.ndim == 2 else 0
    if a.ndim != 2 or a.shape != (n, n) or n == 0:
        raise ValidationError("phi", a.shape, "a square matrix (n, n)")
    g = np.asarray(gamma, dtype=float).reshape(-1)
    row = np.asarray(c, dtype=float).reshape(-1)
    if g.shape != (n,) or row.shape != (n,):
        raise ValidationError("gamma, c", (g.shape, row.shape), f"shapes ({n},) and ({n},)")
    p = np.atleast_1d(np.asarray(poles, dtype=complex))
    if p.shape != (n,):
        raise ValidationError("poles", p.tolist(), f"{n} poles, one per state")
    outside = np.flatnonzero(~(np.abs(p) < 1.0))
    if outside.size:
        bad = complex(p[outside[0]])
        raise ValidationError(
            "observer pole", bad, f"inside the unit circle (|z| = {abs(bad):.4g} is not < 1)"
        )
    if not np.allclose(np.sort_complex(p), np.sort_complex(p.conj()), rtol=0.0, atol=1e-12):
        raise ValidationError("poles", p.tolist(), "real or in complex-conjugate pairs")
    singular = np.linalg.svd(control.obsv(a, row[None, :]), compute_uv=False)
    rank = int(np.count_nonzero(singular > _OBSERVABILITY_TOLERANCE * singular[0]))
    if rank < n:
        raise UnobservableError(rank, n, [float(s) for s in singular])
    # eq. (5.10) is Ackermann's formula on the dual pair: eig(Φᵀ - Cᵀ Lᵀ) = poles.
    gain = np.asarray(control.acker(a.T, row[:, None], p), dtype=float).reshape(n)
    return Observer(a.copy(), g.copy(), row.copy(), gain, tuple(complex(z) for z in p))
