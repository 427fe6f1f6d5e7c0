"""The capture frame → model frame transform (P 2.12–2.13, P 2.2).

P 2.12: x_model = 1e−3 · R · x_Vicon + (O_model − 1e−3 O_Vicon), R = [[1,0,0],[0,0,1],[0,−1,0]]
(mm → m, y and z swapped, z inverted: a left arm recorded, a right arm modelled), with the
offset O_model − 1e−3 O_Vicon = (0.17, 0.25, 0.05) m in the model frame (P 2.13: y up).
The readers have already converted the file's units to metres, so here
x_model = R · x_m + offset; R and the offset are parameters (the mapping file's ``frame``).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .recording import MocapError

#: P 2.12's axis matrix (Vicon → model), applied to metres.
P212_MATRIX = ((1.0, 0.0, 0.0), (0.0, 0.0, 1.0), (0.0, -1.0, 0.0))
#: P 2.13's offset O_model − 1e−3 O_Vicon, m, model frame.
P213_OFFSET = (0.17, 0.25, 0.05)
ORTHONORMAL_TOL = 1e-9


@dataclass(frozen=True)
class FrameTransform:
    """x_model = matrix · x + offset (x in metres in the capture frame).

    Attributes:
        matrix: (3, 3), orthonormal (a rotation, or a mirror with det −1).
        offset: (3,), m, model frame.
    """

    matrix: np.ndarray
    offset: np.ndarray

    @classmethod
    def from_values(cls, matrix, offset, where: str = "frame") -> "FrameTransform":
        """Checked: ``matrix`` 3×3 orthonormal within 1e−9, ``offset`` 3 finite numbers."""
        try:
            r = np.array(matrix, dtype=np.float64)
            o = np.array(offset, dtype=np.float64)
        except (TypeError, ValueError):
            raise MocapError(f"{where}: matrix {matrix!r} / offset {offset!r} are not numbers") from None
        if r.shape != (3, 3) or not np.all(np.isfinite(r)):
            raise MocapError(f"{where}: matrix must be 3×3 finite numbers, got {matrix!r}")
        if np.abs(r @ r.T - np.eye(3)).max() > ORTHONORMAL_TOL:
            raise MocapError(f"{where}: matrix {r.tolist()} is not orthonormal (R Rᵀ ≠ I): "
                             "an axis permutation with signs, or a rotation, is expected")
        if o.shape != (3,) or not np.all(np.isfinite(o)):
            raise MocapError(f"{where}: offset must be 3 finite numbers (m), got {offset!r}")
        return cls(r, o)

    @classmethod
    def p212(cls) -> "FrameTransform":
        """The seed's transform (P 2.12–2.13)."""
        return cls(np.array(P212_MATRIX), np.array(P213_OFFSET))

    def apply(self, positions_m: np.ndarray) -> np.ndarray:
        """(..., 3) metres capture frame → (..., 3) metres model frame (NaN stays NaN)."""
        return np.asarray(positions_m, dtype=np.float64) @ self.matrix.T + self.offset

    def inverse(self, model_m: np.ndarray) -> np.ndarray:
        """(..., 3) model frame → capture frame, metres: Rᵀ (x − offset)."""
        return (np.asarray(model_m, dtype=np.float64) - self.offset) @ self.matrix


def vicon_to_model(x_vicon_mm: np.ndarray, matrix=P212_MATRIX, offset=P213_OFFSET) -> np.ndarray:
    """P 2.12 as printed: x_model = 1e−3 R x_Vicon + offset; (..., 3) mm → (..., 3) m."""
    return FrameTransform.from_values(matrix, offset).apply(1e-3 * np.asarray(x_vicon_mm, float))
