"""Linearization, eigenstructure and pole placement (K 3.80-3.81, K 5.4-5.5, Tables 5.2-5.3).

:func:`linearize` turns any model ẋ = f(x, u) (x (n,), u (m,) → ẋ (n,)) into ẋ ≈ A δx + B δu
about an operating point by central differences
(:func:`neuromuscular_common.numerics.numerical_jacobian`). Step for component i:
    h_i = ε^(1/3) · max(1, |z_i|) ≈ 6.06e-6 · max(1, |z_i|),   ε = 2.22e-16 (float64),
the step that balances the O(h²) truncation error of the central difference against the
O(ε/h) round-off error; a different absolute step may be given. Models with kinks at the
operating point (muscles that go slack, one-sided spindles) are linearized correctly by the
central difference as long as they are linear on each side with the same slope (the pairs of
antagonists of the torso make them odd); the result is then the slope of the smooth model
the seed linearized.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Optional, Sequence

import numpy as np

from neuromuscular_common.numerics import CUBE_ROOT_EPS, numerical_jacobian

Model = Callable[[np.ndarray, np.ndarray], np.ndarray]


@dataclass(frozen=True)
class LinearModel:
    """ẋ ≈ A (x − x0) + B (u − u0) about (x0, u0); A (n, n), B (n, m)."""

    A: np.ndarray
    B: np.ndarray
    x0: np.ndarray
    u0: np.ndarray

    @property
    def eigenvalues(self) -> np.ndarray:
        """Eigenvalues of A (n,), complex, sorted by real part then imaginary part."""
        return eigenstructure(self.A)[0]

    @property
    def eigenvectors(self) -> np.ndarray:
        """Right eigenvectors of A as columns (n, n), in the order of :attr:`eigenvalues`."""
        return eigenstructure(self.A)[1]


def linearize(f: Model, x0: Sequence[float], u0: Sequence[float],
              step: Optional[float] = None) -> LinearModel:
    """A = ∂f/∂x, B = ∂f/∂u at (x0, u0) by central differences (step: see module doc)."""
    x0 = np.asarray(x0, dtype=np.float64)
    u0 = np.asarray(u0, dtype=np.float64)
    h, absolute = (CUBE_ROOT_EPS, False) if step is None else (float(step), True)
    A = numerical_jacobian(lambda x: f(x, u0), x0, h, absolute)
    B = numerical_jacobian(lambda u: f(x0, u), u0, h, absolute)
    return LinearModel(A=A, B=B, x0=x0, u0=u0)


def eigenstructure(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues (n,) and right eigenvectors (columns, (n, n)) of a, sorted by (Re, Im)."""
    values, vectors = np.linalg.eig(np.asarray(a, dtype=np.float64))
    order = np.lexsort((values.imag, values.real))
    return values[order], vectors[:, order]


def closed_loop_matrix(a: np.ndarray, b: np.ndarray, gains: np.ndarray) -> np.ndarray:
    """A − B K for the state feedback u = −K x (K (m, n))."""
    return np.asarray(a, dtype=np.float64) - np.asarray(b, dtype=np.float64) @ np.asarray(gains)


def _ackermann(a: np.ndarray, b: np.ndarray, poles: np.ndarray) -> np.ndarray:
    n = a.shape[0]
    ctrb = np.column_stack([np.linalg.matrix_power(a, k) @ b[:, 0] for k in range(n)])
    coefficients = np.real(np.poly(poles))          # s^n + c1 s^(n-1) + ... + cn
    phi = sum(c * np.linalg.matrix_power(a, n - k) for k, c in enumerate(coefficients))
    last_row = np.zeros(n)
    last_row[-1] = 1.0
    return (last_row @ np.linalg.solve(ctrb, phi))[None, :]


def pole_placement_gains(a: np.ndarray, b: np.ndarray, poles: Sequence[complex]) -> np.ndarray:
    """K (m, n) with eig(A − B K) = ``poles``, for the feedback u = −K x (K 5.5, Fig. 5.8).

    Uses scipy.signal.place_poles (method "YT"). place_poles refuses a pole repeated more
    often than rank(B); for a single input (the per-plane model of K 5.10, where K places the
    double pole −2.128) Ackermann's formula is used instead, which has no such limit.
    """
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    if b.ndim == 1:
        b = b[:, None]
    poles = np.asarray(poles, dtype=complex)
    _, counts = np.unique(np.round(poles, 12), return_counts=True)
    if b.shape[1] == 1 and counts.max() > 1:
        return _ackermann(a, b, poles)
    from scipy.signal import place_poles
    return place_poles(a, b, poles, method="YT").gain_matrix
