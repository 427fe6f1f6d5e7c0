"""The capture frame → model frame transform (P 2.12–2.13, P 2.2).

P 2.12: x_model = 1e−3 · R · x_Vicon + (O_model − 1e−3 O_Vicon), R = [[1,0,0],[0,0,1],[0,−1,0]]
(mm → m, y and z swapped, z inverted: a left arm recorded, a right arm modelled), with the
offset O_model − 1e−3 O_Vicon = (0.17, 0.25, 0.05) m in the model frame (P 2.13: y up).
The readers have already converted the file's units to metres, so here
x_model = R · x_m + offset; R and the offset are parameters (the mapping file's ``frame``).

A segment the model holds fixed but the subject moves (the thorax of a shoulder model whose
thorax coordinates are locked) is registered frame by frame (:func:`register_frames`): every
marker is moved by the rigid motion that puts that segment's recorded frame on its model
frame — the recording expressed in the segment's frame, as shoulder kinematics are reported
relative to the thorax. The segment frame is either the least-squares fit of its markers
(``points``, :func:`rigid_fit`) or the ISB thorax frame of IJ, PX, C7 and T8 (``isb_thorax``,
:func:`isb_thorax_frame`: Wu et al. 2005, J Biomech 38:981, section 2.3.1), which does not
require the recorded landmarks to coincide with the model's (a shoulder model's C7 and T8
recorded at T1 and T10 shift along the spine, not across it).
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


def rigid_fit(source: np.ndarray, target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(R, t), R a rotation (det +1), minimising Σ‖R·source_i + t − target_i‖² over the points
    (n, 3) (Kabsch / Horn; n ≥ 3 not collinear): the SVD of the centred cross-covariance."""
    cs, ct = source.mean(axis=0), target.mean(axis=0)
    u, _, vt = np.linalg.svd((source - cs).T @ (target - ct))
    d = np.sign(np.linalg.det(vt.T @ u.T)) or 1.0
    r = vt.T @ np.diag([1.0, 1.0, d]) @ u.T
    return r, ct - r @ cs


#: the landmarks of the ISB thorax frame, in the order :func:`isb_thorax_frame` takes them
ISB_THORAX = ("ij", "px", "c7", "t8")
REGISTRATION_METHODS = ("points", "isb_thorax")


def isb_thorax_frame(ij: np.ndarray, px: np.ndarray, c7: np.ndarray, t8: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray]:
    """(R, origin) of the ISB thorax frame (Wu et al. 2005, 2.3.1) from its landmarks (3,) m:
    origin IJ; Y from the midpoint of PX and T8 to that of IJ and C7 (up); Z perpendicular to
    the plane of IJ, C7 and the PX–T8 midpoint, to the right; X = Y × Z (forward). R's
    columns are X, Y, Z."""
    lower = 0.5 * (px + t8)
    y = 0.5 * (ij + c7) - lower
    z = np.cross(c7 - ij, lower - ij)
    y, z = y / np.linalg.norm(y), z / np.linalg.norm(z)
    return np.column_stack([np.cross(y, z), y, z]), np.asarray(ij, dtype=float)


def register_frames(positions_m: np.ndarray, names: tuple[str, ...] | list[str],
                    targets: dict[str, np.ndarray], method: str = "points"
                    ) -> tuple[np.ndarray, np.ndarray]:
    """Every frame of ``positions_m`` (T, m, 3; markers ``names``, model frame, no NaN) moved by
    the rigid motion that puts the recorded frame of the markers named in ``targets`` on the
    frame of their target positions (m, model frame): ``points`` the least-squares fit of the
    markers themselves, ``isb_thorax`` the ISB thorax frame of :data:`ISB_THORAX`. Returns
    (registered (T, m, 3), per-frame RMS distance of those markers to their targets, m)."""
    idx = [list(names).index(n) for n in targets]
    goal = np.array([targets[n] for n in targets], dtype=float)
    if method == "isb_thorax":
        order = [list(targets).index(n) for n in ISB_THORAX]
        r_goal, o_goal = isb_thorax_frame(*goal[order])
    out = np.empty_like(positions_m)
    rms = np.empty(positions_m.shape[0])
    for k, frame in enumerate(positions_m):
        if method == "isb_thorax":
            r_k, o_k = isb_thorax_frame(*frame[idx][order])
            r = r_goal @ r_k.T
            t = o_goal - r @ o_k
        else:
            r, t = rigid_fit(frame[idx], goal)
        out[k] = frame @ r.T + t
        rms[k] = np.sqrt(np.mean(np.sum((out[k, idx] - goal) ** 2, axis=1)))
    return out, rms
