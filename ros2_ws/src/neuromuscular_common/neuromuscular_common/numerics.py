"""Numerical derivatives shared by the model layers (ROS-free).

:func:`numerical_jacobian` is the one central-difference Jacobian of the project: the torso's
linearization (K 5.10, Tables 5.2/5.3, :func:`cns_controller.linear_analysis.linearize`), the
forearm's Table 4.2 analysis and the moment arms ∂L/∂θ of the torso muscles use it.
"""
from __future__ import annotations

from typing import Callable

import numpy as np

#: ε^(1/3) for float64 (≈ 6.06e-6): the relative step that balances the O(h²) truncation
#: error of a central difference against its O(ε/h) round-off error.
CUBE_ROOT_EPS = float(np.finfo(np.float64).eps ** (1.0 / 3.0))


def central_difference_steps(x0: np.ndarray, step: float = CUBE_ROOT_EPS,
                             absolute: bool = False) -> np.ndarray:
    """Step h_i per component of x0 (shape of x0): step · max(1, |x0_i|), or ``step`` itself
    for every component when ``absolute``."""
    x0 = np.asarray(x0, dtype=np.float64)
    if absolute:
        return np.full(x0.shape, float(step))
    return step * np.maximum(1.0, np.abs(x0))


def numerical_jacobian(f: Callable[[np.ndarray], np.ndarray], x0: np.ndarray,
                       step: float = CUBE_ROOT_EPS, absolute: bool = False) -> np.ndarray:
    """∂f/∂x at x0 by central differences.

    Column i is (f(x0 + h_i e_i) − f(x0 − h_i e_i)) / (2 h_i), with the step rule of
    :func:`central_difference_steps`: h_i = step · max(1, |x0_i|) (relative, the default, with
    step = ε^(1/3)), or h_i = step (``absolute=True``). Only component i is moved.

    Args:
        f: x (n,) → y, any array shape (m,) or (…); called 2 n times.
        x0: the point, shape (n,) (n = 0 gives J of shape y.shape + (0,)).
    Returns:
        J of shape y.shape + (n,), float64: (m, n) for a vector-valued f.
    """
    x0 = np.asarray(x0, dtype=np.float64)
    if x0.size == 0:
        return np.zeros(np.shape(f(x0)) + (0,))
    h = central_difference_steps(x0, step, absolute)
    columns = []
    for i in range(x0.size):
        dx = np.zeros(x0.size)
        dx[i] = h[i]
        columns.append((np.asarray(f(x0 + dx)) - np.asarray(f(x0 - dx))) / (2.0 * h[i]))
    return np.stack(columns, axis=-1).astype(np.float64, copy=False)
